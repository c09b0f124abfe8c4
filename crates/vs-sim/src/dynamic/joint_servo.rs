//! [`DynJointServo`]: vs-core's joint-space [`JointServo`] with its [`Stack`], for `dof ∈ 1..=`[`MAX_JOINTS`]
//! joints and up to [`MAX_ROWS`] feature rows known at run time: `q̇ = −λ J⁺ (s − s*)`, `J = L̂ M` [6.5],
//! [6.9]–[6.11], `M` of one of ViSP's five [`DynConfiguration`]s.
//!
//! The law is one `JointServo<MAX_ROWS, MAX_JOINTS>`: the `dof` joints are the first columns of `M`, the
//! others zero columns. The one-sided Jacobi SVD never rotates a zero column, so `J⁺` has zero rows there
//! and the others are those of `JointServo<K, dof>` (bit for bit: see tests/dynamic_joint_servo.rs). Rows of
//! `s`, `s*`, `L_s`, `L_{s*}` come as [`Rows`], the matrices of the configuration row-major; a step copies
//! them into the stack and allocates nothing.
//!
//! ```
//! use vs_core::gain::Gain;
//! use vs_core::law::InteractionSource;
//! use vs_sim::dynamic::joint_servo::{DynConfiguration, DynJointServo};
//! use vs_sim::dynamic::servo::Rows;
//! use vs_sim::dynamic::tracking::RowMajor;
//! let mut servo = DynJointServo::new(2, Gain::constant(0.5)?, InteractionSource::Current)?;
//! let (l, c_v_e) = ([[-1.0, 0.0, 0.0, 0.0, 0.0, 0.0]], [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0,
//!     0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0,
//!     0.0, 1.0]);
//! let e_j_e = [1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]; // 6 × 2: both joints move along x
//! let configuration = DynConfiguration::EyeInHand {
//!     c_v_e: RowMajor { data: &c_v_e, rows: 6, cols: 6 },
//!     e_j_e: RowMajor { data: &e_j_e, rows: 6, cols: 2 },
//! };
//! let rows = Rows { s: &[0.2], s_star: &[0.0], l: &l, l_star: None, angles: None };
//! let q_dot = servo.step(&rows, &configuration)?;
//! // −λ J⁺ e with J = [−1 −1]: q̇ = (0.05, 0.05).
//! assert!(q_dot.len() == 2 && q_dot.iter().all(|q| (q - 0.05).abs() < 1e-15));
//! # Ok::<(), vs_sim::Error>(())
//! ```

use super::servo::{Rows, fill};
use super::tracking::RowMajor;
use super::{MAX_JOINTS, MAX_ROWS, check_size, row_capacity};
use crate::robot_loop::RobotConfiguration;
use nalgebra::{SMatrix, SVector};
use vs_core::Error;
use vs_core::gain::Gain;
use vs_core::law::InteractionSource;
use vs_core::math::{Interaction, Mat6};
use vs_core::robot::{Configuration, JointInversion, JointServo, JointServoConfig, JointServoState};
use vs_core::stack::Stack;

type Result<T> = vs_core::Result<T>;

/// The law at the front-end's capacity.
type Law = JointServo<MAX_ROWS, MAX_JOINTS>;
/// A `6 × MAX_JOINTS` Jacobian (columns past the dof zero).
type Jacobian = SMatrix<f64, 6, MAX_JOINTS>;

/// vs-core's [`Configuration`] with its matrices row-major: `6 × 6` twist transforms and `6 × dof`
/// Jacobians.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DynConfiguration<'a> {
    /// `q̇` is the camera twist, `M = I` (`dof = 6`).
    CameraVelocity,
    /// `M = cVe eJe` [6.5].
    EyeInHand {
        /// `cVe` (6 × 6).
        c_v_e: RowMajor<'a>,
        /// `eJe` (6 × dof).
        e_j_e: RowMajor<'a>,
    },
    /// `M = −cVe eJe` [6.9]–[6.11].
    EyeToHand {
        /// `cVe` (6 × 6).
        c_v_e: RowMajor<'a>,
        /// `eJe` (6 × dof).
        e_j_e: RowMajor<'a>,
    },
    /// `M = −cVf fVe eJe`.
    EyeToHandFixedFrame {
        /// `cVf` (6 × 6).
        c_v_f: RowMajor<'a>,
        /// `fVe` (6 × 6).
        f_v_e: RowMajor<'a>,
        /// `eJe` (6 × dof).
        e_j_e: RowMajor<'a>,
    },
    /// `M = −cVf fJe`.
    EyeToHandBaseJacobian {
        /// `cVf` (6 × 6).
        c_v_f: RowMajor<'a>,
        /// `fJe` (6 × dof).
        f_j_e: RowMajor<'a>,
    },
}

/// The matrices a configuration may be given by name (`None`: not given).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ConfigurationMatrices<'a> {
    /// `cVe`.
    pub c_v_e: Option<RowMajor<'a>>,
    /// `eJe`.
    pub e_j_e: Option<RowMajor<'a>>,
    /// `cVf`.
    pub c_v_f: Option<RowMajor<'a>>,
    /// `fVe`.
    pub f_v_e: Option<RowMajor<'a>>,
    /// `fJe`.
    pub f_j_e: Option<RowMajor<'a>>,
}

impl<'a> DynConfiguration<'a> {
    /// The configuration `kind` ([`RobotConfiguration::parse`] reads its name) with exactly the matrices it
    /// takes: a missing one is [`Error::NotSet`], one it does not take is refused.
    pub fn from_matrices(kind: RobotConfiguration, m: &ConfigurationMatrices<'a>) -> crate::Result<Self> {
        // Which of cVe, eJe, cVf, fVe, fJe the configuration takes.
        let (takes, names): ([bool; 5], &str) = match kind {
            RobotConfiguration::CameraVelocity => ([false; 5], "no matrix"),
            RobotConfiguration::EyeInHand | RobotConfiguration::EyeToHand => {
                ([true, true, false, false, false], "cVe and eJe")
            }
            RobotConfiguration::EyeToHandFixedFrame => ([false, true, true, true, false], "cVf, fVe and eJe"),
            RobotConfiguration::EyeToHandBaseJacobian => ([false, false, true, false, true], "cVf and fJe"),
        };
        let given = [m.c_v_e, m.e_j_e, m.c_v_f, m.f_v_e, m.f_j_e];
        for (i, input) in ["cVe", "eJe", "cVf", "fVe", "fJe"].into_iter().enumerate() {
            if given[i].is_some() && !takes[i] {
                return Err(crate::Error::Invalid {
                    input,
                    why: format!("configuration {} does not take it (it takes {names})", kind.name()),
                });
            }
        }
        let need = |o: Option<RowMajor<'a>>, input| o.ok_or(Error::NotSet { input, why: missing_why(kind) });
        Ok(match kind {
            RobotConfiguration::CameraVelocity => DynConfiguration::CameraVelocity,
            RobotConfiguration::EyeInHand => {
                DynConfiguration::EyeInHand { c_v_e: need(m.c_v_e, "cVe")?, e_j_e: need(m.e_j_e, "eJe")? }
            }
            RobotConfiguration::EyeToHand => {
                DynConfiguration::EyeToHand { c_v_e: need(m.c_v_e, "cVe")?, e_j_e: need(m.e_j_e, "eJe")? }
            }
            RobotConfiguration::EyeToHandFixedFrame => DynConfiguration::EyeToHandFixedFrame {
                c_v_f: need(m.c_v_f, "cVf")?,
                f_v_e: need(m.f_v_e, "fVe")?,
                e_j_e: need(m.e_j_e, "eJe")?,
            },
            RobotConfiguration::EyeToHandBaseJacobian => {
                DynConfiguration::EyeToHandBaseJacobian { c_v_f: need(m.c_v_f, "cVf")?, f_j_e: need(m.f_j_e, "fJe")? }
            }
        })
    }

    /// vs-core's configuration for `dof` joints padded to [`MAX_JOINTS`] (sizes checked).
    fn padded(&self, dof: usize) -> Result<Configuration<MAX_JOINTS>> {
        Ok(match self {
            DynConfiguration::CameraVelocity => {
                if dof != 6 {
                    return Err(Error::SizeMismatch {
                        input: "configuration camera (q̇ is the camera twist): dof",
                        expected: 6,
                        got: dof,
                    });
                }
                // M = I [I 0]: the products by 1 and 0 are exact, so J = L̂ bit for bit.
                Configuration::EyeInHand { c_v_e: Mat6::identity(), e_j_e: Jacobian::identity() }
            }
            DynConfiguration::EyeInHand { c_v_e, e_j_e } => {
                Configuration::EyeInHand { c_v_e: twist(c_v_e, CVE)?, e_j_e: jacobian(e_j_e, dof, EJE)? }
            }
            DynConfiguration::EyeToHand { c_v_e, e_j_e } => {
                Configuration::EyeToHand { c_v_e: twist(c_v_e, CVE)?, e_j_e: jacobian(e_j_e, dof, EJE)? }
            }
            DynConfiguration::EyeToHandFixedFrame { c_v_f, f_v_e, e_j_e } => Configuration::EyeToHandFixedFrame {
                c_v_f: twist(c_v_f, CVF)?,
                f_v_e: twist(f_v_e, FVE)?,
                e_j_e: jacobian(e_j_e, dof, EJE)?,
            },
            DynConfiguration::EyeToHandBaseJacobian { c_v_f, f_j_e } => {
                Configuration::EyeToHandBaseJacobian { c_v_f: twist(c_v_f, CVF)?, f_j_e: jacobian(f_j_e, dof, FJE)? }
            }
        })
    }
}

fn missing_why(kind: RobotConfiguration) -> &'static str {
    match kind {
        RobotConfiguration::CameraVelocity => "configuration camera takes no matrix",
        RobotConfiguration::EyeInHand => "configuration eye_in_hand needs cVe (6 × 6) and eJe (6 × dof)",
        RobotConfiguration::EyeToHand => "configuration eye_to_hand needs cVe (6 × 6) and eJe (6 × dof)",
        RobotConfiguration::EyeToHandFixedFrame => {
            "configuration eye_to_hand_cVf_fVe_eJe needs cVf, fVe (6 × 6) and eJe (6 × dof)"
        }
        RobotConfiguration::EyeToHandBaseJacobian => {
            "configuration eye_to_hand_cVf_fJe needs cVf (6 × 6) and fJe (6 × dof)"
        }
    }
}

/// The names of a matrix's rows, columns and entries in the errors.
struct Names {
    rows: &'static str,
    cols: &'static str,
    entries: &'static str,
}

const CVE: &Names = &Names { rows: "cVe rows (6 × 6)", cols: "cVe columns (6 × 6)", entries: "cVe entries" };
const CVF: &Names = &Names { rows: "cVf rows (6 × 6)", cols: "cVf columns (6 × 6)", entries: "cVf entries" };
const FVE: &Names = &Names { rows: "fVe rows (6 × 6)", cols: "fVe columns (6 × 6)", entries: "fVe entries" };
const EJE: &Names = &Names { rows: "eJe rows (6 × dof)", cols: "eJe columns (the dof)", entries: "eJe entries" };
const FJE: &Names = &Names { rows: "fJe rows (6 × dof)", cols: "fJe columns (the dof)", entries: "fJe entries" };

/// Checks that `m` is `rows × cols`.
fn check_shape(m: &RowMajor<'_>, rows: usize, cols: usize, names: &Names) -> Result<()> {
    let check = |input, expected, got| {
        if expected == got { Ok(()) } else { Err(Error::SizeMismatch { input, expected, got }) }
    };
    check(names.rows, rows, m.rows)?;
    check(names.cols, cols, m.cols)?;
    check(names.entries, rows * cols, m.data.len())
}

/// A `6 × 6` twist transform.
fn twist(m: &RowMajor<'_>, names: &Names) -> Result<Mat6> {
    check_shape(m, 6, 6, names)?;
    Ok(Mat6::from_row_slice(m.data))
}

/// A `6 × dof` Jacobian padded with zero columns.
fn jacobian(m: &RowMajor<'_>, dof: usize, names: &Names) -> Result<Jacobian> {
    check_shape(m, 6, dof, names)?;
    Ok(Jacobian::from_fn(|r, c| if c < dof { m.data[r * dof + c] } else { 0.0 }))
}

/// What a [`DynJointServo`] is built from: the number of joints and the law's configuration at the
/// front-end's capacity (limits past `dof` are `+∞`).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct DynJointServoConfig {
    /// Number of joints (`1..=16`).
    pub dof: usize,
    /// The law's configuration.
    pub servo: JointServoConfig<MAX_ROWS, MAX_JOINTS>,
}

/// A [`JointServo`] of `dof ∈ 1..=16` joints and up to [`MAX_ROWS`] feature rows. See the
/// [module documentation](self).
#[derive(Debug, Clone)]
pub struct DynJointServo {
    dof: usize,
    servo: Box<Law>,
    stack: Box<Stack<MAX_ROWS>>,
    q_dot: SVector<f64, MAX_JOINTS>,
}

impl DynJointServo {
    /// A servo of `dof` joints with the pseudo-inverse and ViSP's rank tolerance ([`JointServo::new`]).
    pub fn new(dof: usize, gain: Gain, source: InteractionSource) -> Result<Self> {
        check_size("JointServo dof", dof, MAX_JOINTS)?;
        Ok(Self::of(dof, Law::new(gain, source)?))
    }

    fn of(dof: usize, servo: Law) -> Self {
        Self { dof, servo: Box::new(servo), stack: Box::new(Stack::new()), q_dot: SVector::zeros() }
    }

    /// [`JointServo::with_inversion`].
    pub fn with_inversion(self, inversion: JointInversion) -> Result<Self> {
        Ok(Self { servo: Box::new(self.servo.with_inversion(inversion)?), ..self })
    }

    /// [`JointServo::with_tolerance`].
    pub fn with_tolerance(self, tolerance: f64) -> Result<Self> {
        Ok(Self { servo: Box::new(self.servo.with_tolerance(tolerance)?), ..self })
    }

    /// Joint-velocity limits, `dof` of them (`> 0`, `+∞`: none; [`JointServo::with_limits`]).
    pub fn with_limits(self, limits: &[f64]) -> Result<Self> {
        if limits.len() != self.dof {
            return Err(Error::SizeMismatch {
                input: "joint velocity limits (dof)",
                expected: self.dof,
                got: limits.len(),
            });
        }
        let l = SVector::<f64, MAX_JOINTS>::from_fn(|i, _| limits.get(i).copied().unwrap_or(f64::INFINITY));
        Ok(Self { servo: Box::new(self.servo.with_limits(l)?), ..self })
    }

    /// The servo that continues from `(config, state)` ([`JointServo::from_parts`]; the padding past `dof`
    /// must be that of a step: `+∞` limits, zero `e1` and singular values, a rank `≤ dof`).
    pub fn from_parts(config: &DynJointServoConfig, state: &JointServoState<MAX_ROWS, MAX_JOINTS>) -> Result<Self> {
        let dof = config.dof;
        check_size("JointServoConfig.dof", dof, MAX_JOINTS)?;
        if let Some(&value) =
            config.servo.limits.as_ref().and_then(|l| l.iter().skip(dof).find(|x| **x != f64::INFINITY))
        {
            return Err(Error::OutOfRange { input: "JointServoConfig.limits past dof", why: "must be +∞", value });
        }
        for (input, v) in [
            ("JointServoState.e1 past dof", &state.e1),
            ("JointServoState.singular_values past dof", &state.singular_values),
        ] {
            if let Some(&value) = v.iter().skip(dof).find(|x| **x != 0.0) {
                return Err(Error::OutOfRange { input, why: "must be 0", value });
            }
        }
        if state.rank > dof {
            return Err(Error::CapacityExceeded {
                input: "JointServoState.rank (≤ dof)",
                needed: state.rank,
                capacity: dof,
            });
        }
        Ok(Self::of(dof, Law::from_parts(config.servo.clone(), state.clone())?))
    }

    /// The configuration.
    pub fn config(&self) -> DynJointServoConfig {
        DynJointServoConfig { dof: self.dof, servo: self.servo.config().clone() }
    }

    /// The state (vectors past `dof` are zero).
    pub fn state(&self) -> &JointServoState<MAX_ROWS, MAX_JOINTS> {
        self.servo.state()
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// One iteration ([`JointServo::step`]): `q̇` (`dof`) for the rows of `s`, `s*`, `L_s`, `L_{s*}` (checked
    /// against `s`) and `configuration` (its matrices checked against `dof`).
    pub fn step(&mut self, rows: &Rows<'_>, configuration: &DynConfiguration<'_>) -> Result<&[f64]> {
        row_capacity("JointServo feature rows", rows.s.len())?;
        let l_star = rows.l_star_checked(self.servo.config().source)?;
        let m = configuration.padded(self.dof)?;
        fill(&mut self.stack, rows, l_star)?;
        self.q_dot = self.servo.step(&self.stack, &m)?;
        Ok(&self.q_dot.as_slice()[..self.dof])
    }

    /// Sets `L̂` of [`InteractionSource::UserDefined`] (k rows, `1 ≤ k ≤` [`MAX_ROWS`]).
    pub fn set_user_interaction(&mut self, l: &[[f64; 6]]) -> Result<()> {
        let m = Interaction::<MAX_ROWS>::from_fn(|i, j| l.get(i).map_or(0.0, |r| r[j]));
        self.servo.set_user_interaction(&m, l.len())
    }

    /// [`JointServo::refresh_desired`].
    pub fn refresh_desired(&mut self) {
        self.servo.refresh_desired();
    }

    /// Rank of `J` at the last step.
    pub fn rank(&self) -> usize {
        self.servo.rank()
    }
    /// The `dof` singular values of `J` at the last step (decreasing).
    pub fn singular_values(&self) -> &[f64] {
        &self.servo.singular_values().as_slice()[..self.dof]
    }
    /// The factor the limits applied at the last step (1: none).
    pub fn scale(&self) -> f64 {
        self.servo.scale()
    }
    /// `λ` of the last step.
    pub fn lambda(&self) -> f64 {
        self.servo.lambda()
    }
    /// `e1 = J⁺ (s − s*)` of the last step (`dof`).
    pub fn e1(&self) -> &[f64] {
        &self.servo.e1().as_slice()[..self.dof]
    }
}
