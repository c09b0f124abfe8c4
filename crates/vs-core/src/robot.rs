//! The robot side: the task Jacobian of the five configurations ViSP names — the camera velocity itself,
//! eye-in-hand `ṡ = L_s cVe eJe(q) q̇` [6.5], and eye-to-hand, where the camera is fixed and the features
//! move with the end effector, so the sign flips [6.9]–[6.11] — control in joint space for any number of
//! joints `N` (also `N < 6`), with the velocity limits of [`crate::limits`].

use crate::error::{Error, Result, check_finite, check_tolerance};
use crate::gain::Gain;
use crate::law::InteractionSource;
use crate::limits::{check_limits, scale_to_limits};
use crate::math::{Interaction, Mat6};
use crate::solve::{VISP_RANK_TOLERANCE, svd_of};
use crate::stack::Stack;
use nalgebra::{SMatrix, SVector};

/// How the controlled velocity `q̇` (N components) moves the camera relative to the features: `ṡ = L M q̇`.
// The variants hold their matrices by value: no allocation (no `Box` in `no_std`), built once per iteration.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Configuration<const N: usize> {
    /// `q̇` is the camera twist (ViSP's `EYEINHAND_CAMERA`): `M = I` (`N = 6`).
    CameraVelocity,
    /// Eye-in-hand through the end effector (`EYEINHAND_L_cVe_eJe`): `M = cVe eJe` [6.5].
    EyeInHand {
        /// The twist transform from the end effector to the camera.
        c_v_e: Mat6,
        /// The robot Jacobian in the end-effector frame (6 × N).
        e_j_e: SMatrix<f64, 6, N>,
    },
    /// Eye-to-hand (`EYETOHAND_L_cVe_eJe`): `M = −cVe eJe`, `cVe` the end effector seen from the fixed
    /// camera [6.9]–[6.11].
    EyeToHand {
        /// The twist transform from the end effector to the camera (changes with `q`).
        c_v_e: Mat6,
        /// The robot Jacobian in the end-effector frame (6 × N).
        e_j_e: SMatrix<f64, 6, N>,
    },
    /// Eye-to-hand through the robot base (`EYETOHAND_L_cVf_fVe_eJe`): `M = −cVf fVe eJe`.
    EyeToHandFixedFrame {
        /// The (constant) twist transform from the base frame to the camera.
        c_v_f: Mat6,
        /// The twist transform from the end effector to the base frame.
        f_v_e: Mat6,
        /// The robot Jacobian in the end-effector frame (6 × N).
        e_j_e: SMatrix<f64, 6, N>,
    },
    /// Eye-to-hand with the Jacobian in the base frame (`EYETOHAND_L_cVf_fJe`): `M = −cVf fJe`.
    EyeToHandBaseJacobian {
        /// The (constant) twist transform from the base frame to the camera.
        c_v_f: Mat6,
        /// The robot Jacobian in the base frame (6 × N).
        f_j_e: SMatrix<f64, 6, N>,
    },
}

impl<const N: usize> Configuration<N> {
    /// Whether the camera is fixed and sees the end effector (the sign of `M` is flipped).
    pub fn is_eye_to_hand(&self) -> bool {
        !matches!(self, Configuration::CameraVelocity | Configuration::EyeInHand { .. })
    }

    /// `M` (6 × N) with `ṡ = L M q̇`, sign included. `CameraVelocity` needs `N = 6`; every matrix must be
    /// finite.
    pub fn velocity_map(&self) -> Result<SMatrix<f64, 6, N>> {
        let m = match self {
            Configuration::CameraVelocity => {
                if N != 6 {
                    return Err(Error::SizeMismatch {
                        input: "Configuration::CameraVelocity controls the 6 camera velocities: N",
                        expected: 6,
                        got: N,
                    });
                }
                SMatrix::<f64, 6, N>::identity()
            }
            Configuration::EyeInHand { c_v_e, e_j_e } => {
                check_finite("cVe", c_v_e.as_slice())?;
                check_finite("eJe", e_j_e.as_slice())?;
                c_v_e * e_j_e
            }
            Configuration::EyeToHand { c_v_e, e_j_e } => {
                check_finite("cVe", c_v_e.as_slice())?;
                check_finite("eJe", e_j_e.as_slice())?;
                -(c_v_e * e_j_e)
            }
            Configuration::EyeToHandFixedFrame { c_v_f, f_v_e, e_j_e } => {
                check_finite("cVf", c_v_f.as_slice())?;
                check_finite("fVe", f_v_e.as_slice())?;
                check_finite("eJe", e_j_e.as_slice())?;
                -(c_v_f * f_v_e * e_j_e)
            }
            Configuration::EyeToHandBaseJacobian { c_v_f, f_j_e } => {
                check_finite("cVf", c_v_f.as_slice())?;
                check_finite("fJe", f_j_e.as_slice())?;
                -(c_v_f * f_j_e)
            }
        };
        Ok(m)
    }
}

/// A visual servo in joint space: `q̇ = −λ J⁺ (s − s*)` with the task Jacobian `J = L̂ M` (`K × N`) of a
/// [`Configuration`]; any number of joints `N ≤ 16`, also fewer than 6 (then `J⁺` is the least-squares
/// inverse of a `K × N` matrix and the uncontrollable camera motions are simply not commanded). `L̂` is the
/// current, desired (computed once, at the first iteration) or mean interaction matrix. The pseudo-inverse
/// is the SVD's with ViSP's rank tolerance; the optional joint-velocity limits scale the whole `q̇`.
#[derive(Debug, Clone)]
pub struct JointServo<const K: usize, const N: usize> {
    gain: Gain,
    source: InteractionSource,
    tolerance: f64,
    limits: Option<SVector<f64, N>>,
    l_desired: Option<(Interaction<K>, usize)>,
    l_user: Option<(Interaction<K>, usize)>,
    rank: usize,
    singular_values: [f64; N],
    scale: f64,
    e1: SVector<f64, N>,
}

impl<const K: usize, const N: usize> JointServo<K, N> {
    /// A joint-space servo with interaction matrix `source` (`UserDefined`: set it with
    /// [`JointServo::set_user_interaction`]). `N` must be in `1..=16`.
    pub fn new(gain: Gain, source: InteractionSource) -> Result<Self> {
        if N == 0 || N > 16 {
            return Err(Error::SizeMismatch { input: "JointServo joints N (1..=16)", expected: 16, got: N });
        }
        Ok(Self {
            gain,
            source,
            tolerance: VISP_RANK_TOLERANCE,
            limits: None,
            l_desired: None,
            l_user: None,
            rank: 0,
            singular_values: [0.0; N],
            scale: 1.0,
            e1: SVector::zeros(),
        })
    }

    /// The relative rank tolerance of the pseudo-inverse (`0 ≤ tol < 1`).
    pub fn with_tolerance(mut self, tolerance: f64) -> Result<Self> {
        check_tolerance("rank tolerance", tolerance)?;
        self.tolerance = tolerance;
        Ok(self)
    }

    /// Joint-velocity limits (`> 0`, `+∞` for none): `q̇` is scaled as a whole to respect them.
    pub fn with_limits(mut self, limits: SVector<f64, N>) -> Result<Self> {
        check_limits(&limits)?;
        self.limits = Some(limits);
        Ok(self)
    }

    /// The matrix of [`InteractionSource::UserDefined`] (its first `rows` rows; finite).
    pub fn set_user_interaction(&mut self, l: &Interaction<K>, rows: usize) -> Result<()> {
        if rows == 0 || rows > K {
            return Err(Error::SizeMismatch { input: "user interaction matrix rows", expected: K, got: rows });
        }
        check_finite("user interaction matrix", l.as_slice())?;
        let mut m = *l;
        for i in rows..K {
            m.row_mut(i).fill(0.0);
        }
        self.l_user = Some((m, rows));
        Ok(())
    }

    /// Forces the desired interaction matrix to be recomputed at the next step.
    pub fn refresh_desired(&mut self) {
        self.l_desired = None;
    }

    /// One iteration: `q̇ = −λ J⁺ (s − s*)`, `J = L̂ M`, then scaled to the limits.
    pub fn step(&mut self, stack: &Stack<K>, configuration: &Configuration<N>) -> Result<SVector<f64, N>> {
        let rows = stack.len();
        if rows == 0 {
            return Err(Error::EmptyStack);
        }
        let e = stack.error_full();
        check_finite("feature error s − s*", e.as_slice())?;
        let m = configuration.velocity_map()?;
        let j: SMatrix<f64, K, N> = match self.source {
            InteractionSource::Desired => {
                let (l, r) = *self.l_desired.get_or_insert((*stack.interaction_desired_full(), rows));
                if r != rows {
                    return Err(Error::SizeMismatch {
                        input: "stack rows vs the desired L computed at the first iteration (call refresh_desired)",
                        expected: r,
                        got: rows,
                    });
                }
                l * m
            }
            InteractionSource::Mean => (stack.interaction_full() + stack.interaction_desired_full()) * 0.5 * m,
            InteractionSource::Current => stack.interaction_full() * m,
            InteractionSource::UserDefined => {
                let (l, r) = self.l_user.ok_or(Error::NotSet {
                    input: "user-defined interaction matrix",
                    why: "InteractionSource::UserDefined needs JointServo::set_user_interaction",
                })?;
                if r != rows {
                    return Err(Error::SizeMismatch {
                        input: "stack rows vs the user-defined interaction matrix rows",
                        expected: r,
                        got: rows,
                    });
                }
                l * m
            }
        };
        let s = svd_of(&j);
        let e1 = s.solve(e, self.tolerance);
        let q_dot = -self.gain.evaluate(&e1, e.norm()) * e1;
        check_finite("computed joint velocity", q_dot.as_slice())?;
        let (q_dot, scale) = match &self.limits {
            Some(l) => scale_to_limits(&q_dot, l)?,
            None => (q_dot, 1.0),
        };
        self.rank = s.rank(self.tolerance);
        self.singular_values = s.singular_values();
        self.scale = scale;
        self.e1 = e1;
        Ok(q_dot)
    }

    /// Rank of the task Jacobian `J = L̂ M` at the last step.
    pub fn rank(&self) -> usize {
        self.rank
    }
    /// Singular values of `J` at the last step (decreasing).
    pub fn singular_values(&self) -> &[f64; N] {
        &self.singular_values
    }
    /// The factor the limits applied at the last step (1: none).
    pub fn scale(&self) -> f64 {
        self.scale
    }
    /// `J⁺ (s − s*)` of the last step.
    pub fn e1(&self) -> &SVector<f64, N> {
        &self.e1
    }
}
