//! The robot side: the task Jacobian of the five configurations ViSP names — the camera velocity itself,
//! eye-in-hand `ṡ = L_s cVe eJe(q) q̇` [6.5], and eye-to-hand, where the camera is fixed and the features
//! move with the end effector, so the sign flips [6.9]–[6.11] — control in joint space for any number of
//! joints `N` (also `N < 6`), with the velocity limits of [`crate::limits`].

use crate::error::{Error, Result, check_finite, check_tolerance};
use crate::gain::{Gain, GainInput};
use crate::law::{InteractionSource, Inversion};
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
                        input: "configuration camera (q̇ is the camera twist): N",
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

/// How the joint-space law inverts its task Jacobian `J = L̂ M`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum JointInversion {
    /// `J⁺` of the SVD with the rank tolerance (ViSP's `PSEUDO_INVERSE`): `q̇ = −λ J⁺ e` [6.5].
    PseudoInverse,
    /// Damped least squares `(JᵀJ + μ²I)⁻¹ Jᵀ` (`μ = damping > 0`), bounded near singular configurations.
    DampedLeastSquares {
        /// The damping `μ`.
        damping: f64,
    },
}

impl JointInversion {
    /// The accepted names.
    pub const NAMES: &'static str = "\"pinv\", \"dls\"";

    /// The inversion named `name`, spelled as [`Inversion::from_name`] spells it (`"pinv"`, or `"dls"` with a
    /// damping); the camera-space inversions `"transpose"` and `"user"` have no joint-space law.
    pub fn from_name(name: &str, damping: Option<f64>) -> Result<Self> {
        match Inversion::from_name(name, damping)? {
            Inversion::PseudoInverse => Ok(JointInversion::PseudoInverse),
            Inversion::DampedLeastSquares { damping } => Ok(JointInversion::DampedLeastSquares { damping }),
            _ => Err(Error::UnknownName { input: "joint-space inversion", accepted: Self::NAMES }),
        }
    }
}

/// The configuration of a [`JointServo`]: everything set before the first step.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct JointServoConfig<const K: usize, const N: usize> {
    /// The gain (evaluated as [`Gain::evaluate`] says, at `‖J⁺e‖∞` by default, like [`crate::law::Servo`]).
    pub gain: Gain,
    /// Which `L̂` the law uses.
    pub source: InteractionSource,
    /// How `J` is inverted.
    pub inversion: JointInversion,
    /// The relative rank tolerance of the pseudo-inverse (`0 ≤ tol < 1`).
    pub tolerance: f64,
    /// Joint-velocity limits (`> 0`, `+∞`: none); `q̇` is scaled as a whole to respect them.
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_f64::option_vector"))]
    pub limits: Option<SVector<f64, N>>,
    /// The matrix of [`InteractionSource::UserDefined`] and its number of rows.
    pub user_interaction: Option<(Interaction<K>, usize)>,
}

/// What a [`JointServo`] carries from one step to the next, and what its last step measured.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct JointServoState<const K: usize, const N: usize> {
    /// `L_{s*}` and its rows, computed at the first step of [`InteractionSource::Desired`].
    pub desired_interaction: Option<(Interaction<K>, usize)>,
    /// Rank of `J` at the last step.
    pub rank: usize,
    /// Singular values of `J` at the last step (decreasing).
    pub singular_values: SVector<f64, N>,
    /// The factor the velocity limits applied at the last step (1: none).
    pub scale: f64,
    /// `λ` of the last step.
    pub lambda: f64,
    /// `e1 = J⁺ (s − s*)` (or its damped counterpart) of the last step.
    pub e1: SVector<f64, N>,
}

impl<const K: usize, const N: usize> Default for JointServoState<K, N> {
    fn default() -> Self {
        Self {
            desired_interaction: None,
            rank: 0,
            singular_values: SVector::zeros(),
            scale: 1.0,
            lambda: 0.0,
            e1: SVector::zeros(),
        }
    }
}

/// A visual servo in joint space: `q̇ = −λ J⁺ (s − s*)` with the task Jacobian `J = L̂ M` (`K × N`) of a
/// [`Configuration`] [6.5], [6.9]–[6.11]; any number of joints `N ≤ 16`, also fewer than 6 (then `J⁺` is the
/// least-squares inverse of a `K × N` matrix and the uncontrollable camera motions are simply not
/// commanded). `L̂` is the current, desired (computed once, at the first iteration), mean or a user-defined
/// interaction matrix. `J⁺` is the SVD's with ViSP's rank tolerance, or damped least squares
/// ([`JointInversion`]); `λ` is evaluated like [`crate::law::Servo`]'s ([`Gain::evaluate`]); the optional
/// joint-velocity limits scale the whole `q̇`. Zero columns of `M` (unused joints) give zero rows of `J⁺`,
/// so a chain may be padded to a larger `N` without changing the law.
#[derive(Debug, Clone)]
pub struct JointServo<const K: usize, const N: usize> {
    config: JointServoConfig<K, N>,
    state: JointServoState<K, N>,
}

impl<const K: usize, const N: usize> JointServo<K, N> {
    /// A joint-space servo with interaction matrix `source` (`UserDefined`: set it with
    /// [`JointServo::set_user_interaction`]). `N` must be in `1..=16`.
    pub fn new(gain: Gain, source: InteractionSource) -> Result<Self> {
        let config = JointServoConfig {
            gain,
            source,
            inversion: JointInversion::PseudoInverse,
            tolerance: VISP_RANK_TOLERANCE,
            limits: None,
            user_interaction: None,
        };
        Self::from_parts(config, JointServoState::default())
    }

    /// A servo from a configuration and a state (e.g. saved with [`JointServo::config`] and
    /// [`JointServo::state`]), validated as the constructor and the setters validate them.
    pub fn from_parts(config: JointServoConfig<K, N>, state: JointServoState<K, N>) -> Result<Self> {
        if N == 0 || N > 16 {
            return Err(Error::SizeMismatch { input: "JointServo joints N (1..=16)", expected: 16, got: N });
        }
        check_tolerance("rank tolerance", config.tolerance)?;
        check_inversion(&config.inversion)?;
        if let Some(l) = &config.limits {
            check_limits(l)?;
        }
        if let Some((l, rows)) = &config.user_interaction {
            check_interaction("user interaction matrix", l, *rows)?;
        }
        if let Some((l, rows)) = &state.desired_interaction {
            check_interaction("desired interaction matrix", l, *rows)?;
        }
        if state.rank > N {
            return Err(Error::SizeMismatch { input: "JointServo state rank (≤ N)", expected: N, got: state.rank });
        }
        check_finite("JointServo state singular values", state.singular_values.as_slice())?;
        check_finite("JointServo state e1", state.e1.as_slice())?;
        check_finite("JointServo state scale and λ", &[state.scale, state.lambda])?;
        Ok(Self { config, state })
    }

    /// The configuration.
    pub fn config(&self) -> &JointServoConfig<K, N> {
        &self.config
    }

    /// The state.
    pub fn state(&self) -> &JointServoState<K, N> {
        &self.state
    }

    /// The relative rank tolerance of the pseudo-inverse (`0 ≤ tol < 1`).
    pub fn with_tolerance(mut self, tolerance: f64) -> Result<Self> {
        check_tolerance("rank tolerance", tolerance)?;
        self.config.tolerance = tolerance;
        Ok(self)
    }

    /// How `J` is inverted (a damping must be finite and `> 0`).
    pub fn with_inversion(mut self, inversion: JointInversion) -> Result<Self> {
        check_inversion(&inversion)?;
        self.config.inversion = inversion;
        Ok(self)
    }

    /// Joint-velocity limits (`> 0`, `+∞` for none): `q̇` is scaled as a whole to respect them.
    pub fn with_limits(mut self, limits: SVector<f64, N>) -> Result<Self> {
        check_limits(&limits)?;
        self.config.limits = Some(limits);
        Ok(self)
    }

    /// The matrix of [`InteractionSource::UserDefined`] (its first `rows` rows; finite).
    pub fn set_user_interaction(&mut self, l: &Interaction<K>, rows: usize) -> Result<()> {
        check_interaction("user interaction matrix", l, rows)?;
        let mut m = *l;
        for i in rows..K {
            m.row_mut(i).fill(0.0);
        }
        self.config.user_interaction = Some((m, rows));
        Ok(())
    }

    /// Forces the desired interaction matrix to be recomputed at the next step.
    pub fn refresh_desired(&mut self) {
        self.state.desired_interaction = None;
    }

    /// The task Jacobian `J = L̂ M` of this step for `stack` (the desired `L̂` is kept from the first step);
    /// `L̂` is multiplied where it lies, never copied.
    fn task_jacobian(&mut self, stack: &Stack<K>, m: &SMatrix<f64, 6, N>) -> Result<SMatrix<f64, K, N>> {
        let rows = stack.len();
        let check = |stored_rows: usize, input: &'static str| {
            if stored_rows == rows {
                Ok(())
            } else {
                Err(Error::SizeMismatch { input, expected: stored_rows, got: rows })
            }
        };
        match self.config.source {
            InteractionSource::Current => Ok(stack.interaction_full() * m),
            InteractionSource::Mean => Ok((stack.interaction_full() + stack.interaction_desired_full()) * 0.5 * m),
            InteractionSource::Desired => {
                let (l, r) = self.state.desired_interaction.get_or_insert((stack.interaction_desired_full(), rows));
                check(*r, "stack rows vs the desired L computed at the first iteration (call refresh_desired)")?;
                Ok(*l * m)
            }
            InteractionSource::UserDefined => {
                let (l, r) = self.config.user_interaction.as_ref().ok_or(Error::NotSet {
                    input: "user-defined interaction matrix",
                    why: "interaction \"user\" needs L̂: call set_interaction(L) (Rust: set_user_interaction) before stepping",
                })?;
                check(*r, "stack rows vs the user-defined interaction matrix rows")?;
                Ok(l * m)
            }
        }
    }

    /// One iteration: `q̇ = −λ J⁺ (s − s*)`, `J = L̂ M`, then scaled to the limits.
    pub fn step(&mut self, stack: &Stack<K>, configuration: &Configuration<N>) -> Result<SVector<f64, N>> {
        if stack.is_empty() {
            return Err(Error::EmptyStack);
        }
        let e = &stack.error_full();
        check_finite("feature error s − s*", e.as_slice())?;
        let m = configuration.velocity_map()?;
        let j = self.task_jacobian(stack, &m)?;
        let s = svd_of(&j);
        let e1 = match self.config.inversion {
            JointInversion::PseudoInverse => s.solve(e, self.config.tolerance),
            JointInversion::DampedLeastSquares { damping } => s.solve_damped(e, damping),
        };
        // ‖s − s*‖ only when the gain reads it (the default input is ‖J⁺e‖∞).
        let error_norm = if self.config.gain.input() == GainInput::ErrorNorm { e.norm() } else { 0.0 };
        let lambda = self.config.gain.evaluate(&e1, error_norm)?;
        let q_dot = -lambda * e1;
        check_finite("computed joint velocity", q_dot.as_slice())?;
        let (q_dot, scale) = match &self.config.limits {
            Some(l) => scale_to_limits(&q_dot, l)?,
            None => (q_dot, 1.0),
        };
        self.state.rank = s.rank(self.config.tolerance);
        self.state.singular_values = SVector::from(s.singular_values());
        self.state.scale = scale;
        self.state.lambda = lambda;
        self.state.e1 = e1;
        Ok(q_dot)
    }

    /// Rank of the task Jacobian `J = L̂ M` at the last step.
    pub fn rank(&self) -> usize {
        self.state.rank
    }
    /// Singular values of `J` at the last step (decreasing).
    pub fn singular_values(&self) -> &SVector<f64, N> {
        &self.state.singular_values
    }
    /// The factor the limits applied at the last step (1: none).
    pub fn scale(&self) -> f64 {
        self.state.scale
    }
    /// `λ` of the last step.
    pub fn lambda(&self) -> f64 {
        self.state.lambda
    }
    /// `J⁺ (s − s*)` of the last step.
    pub fn e1(&self) -> &SVector<f64, N> {
        &self.state.e1
    }
}

/// A damping must be finite and `> 0`.
fn check_inversion(inversion: &JointInversion) -> Result<()> {
    match *inversion {
        JointInversion::PseudoInverse => Ok(()),
        JointInversion::DampedLeastSquares { damping } if damping.is_finite() && damping > 0.0 => Ok(()),
        JointInversion::DampedLeastSquares { damping } => {
            Err(Error::OutOfRange { input: "damping μ", why: "must be finite and > 0", value: damping })
        }
    }
}

/// A stored interaction matrix: `1 ≤ rows ≤ K`, finite.
fn check_interaction<const K: usize>(input: &'static str, l: &Interaction<K>, rows: usize) -> Result<()> {
    if rows == 0 || rows > K {
        return Err(Error::SizeMismatch { input, expected: K, got: rows });
    }
    check_finite(input, l.as_slice())
}
