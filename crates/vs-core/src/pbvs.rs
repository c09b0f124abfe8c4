//! Position-based and 2½-D servoing: the laws in closed form (no SVD: their interaction matrices are block
//! diagonal or block triangular) and the stacks that give the same laws through [`crate::law::Servo`].
//!
//! * [`PbvsKind::CTo`]: `s = (c t_o, θu)`, `s* = (c* t_o, 0)` [6.70]: `ω = −λ L_ω⁻¹ θu = −λ θu`,
//!   `v = −λ ((c* t_o − c t_o) + [c t_o]× θu)`.
//!   Its scene-camera form ([`scene_camera_law`], [6.72]) controls the point of the camera at the object
//!   origin instead: `L = diag(−I, L_ω)`.
//! * [`PbvsKind::CdTc`]: `s = (c* t_c, θu)`, `s* = 0` [6.71], block-diagonal `L = diag(c*Rc, L_ω)`:
//!   `v = −λ cRc* c* t_c`, `ω = −λ θu` (the camera centre moves on a straight line).
//! * [`TwoHalfD`]: `e = (x − x*, y − y*, log Z/Z*, θu)` [6.73], upper block-triangular
//!   `L = [L_v, L_vω; 0, L_ω]` [6.74]: `ω = −λ L_ω⁻¹ θu`, `v = −L_v⁻¹ (λ e_v + L_vω ω)` with
//!   `L_v⁻¹ = −Z [1 0 x; 0 1 y; 0 0 1]`.
//! * [`TwoHalfDSecond`]: `e = (c* t_c, x − x*, y − y*, θu_z)` [6.75], lower block-triangular [6.76]:
//!   `v = −λ cRc* c* t_c`, then `ω` from the three image/rotation rows.
//!
//! `θu` is that of `c*Rc` (ViSP's `vpFeatureThetaU::cdRc`, used by ViSP's runs) unless set otherwise.
//! The gain is evaluated as in [`crate::gain`], at `‖e1‖∞` with `v = −λ e1` by default.

use crate::error::{Error, Result, check_finite};
use crate::features::Select;
use crate::features::point::Point;
use crate::features::pose3d::{LogDepth, ThetaU, Translation, TranslationKind};
use crate::gain::{Gain, GainConfig};
use crate::math::{Mat3, Pose, Vec3, Vec6, skew};
use crate::solve::Solver;
use crate::stack::Stack;
use crate::theta_u::{RotationKind, l_omega, l_omega_inverse};
use nalgebra::Matrix6;

/// Which position-based feature set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum PbvsKind {
    /// `s = (c t_o, θu)`, `s* = (c* t_o, 0)` [6.70].
    CTo,
    /// `s = (c* t_c, θu)`, `s* = 0` [6.71].
    CdTc,
}

impl PbvsKind {
    /// The accepted names, in the order of [`PbvsKind::name`].
    pub const NAMES: &'static str = "\"cto\", \"cdtc\"";

    /// `"cto"` ([6.70]) or `"cdtc"` ([6.71]).
    pub fn name(&self) -> &'static str {
        match self {
            PbvsKind::CTo => "cto",
            PbvsKind::CdTc => "cdtc",
        }
    }
}

impl core::str::FromStr for PbvsKind {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "cto" => Ok(PbvsKind::CTo),
            "cdtc" => Ok(PbvsKind::CdTc),
            _ => Err(Error::UnknownName { input: "position-based kind", accepted: Self::NAMES }),
        }
    }
}

/// What a [`PositionBased`] law is built from.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PbvsConfig {
    /// The gain.
    pub gain: GainConfig,
    /// The feature set.
    pub kind: PbvsKind,
    /// Which `θu`.
    pub rotation: RotationKind,
}

/// The outputs of the last step of a closed-form law ([`PositionBased`], [`TwoHalfD`], [`TwoHalfDSecond`]);
/// a step depends on nothing earlier, so this is their whole state.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ClosedFormState {
    /// `s − s*`.
    pub error: Vec6,
    /// `e1 = L⁻¹ (s − s*)`.
    pub e1: Vec6,
    /// The gain `λ` used.
    pub lambda: f64,
}

impl ClosedFormState {
    /// Checks the fields (finite, `λ ≥ 0`), naming the one that is wrong.
    fn checked(self) -> Result<Self> {
        check_finite("ClosedFormState.error", self.error.as_slice())?;
        check_finite("ClosedFormState.e1", self.e1.as_slice())?;
        if !(self.lambda.is_finite() && self.lambda >= 0.0) {
            return Err(Error::OutOfRange {
                input: "ClosedFormState.lambda",
                why: "must be finite and ≥ 0",
                value: self.lambda,
            });
        }
        Ok(self)
    }
}

/// The image `(x, y, Z)` of the object origin seen from `c_from_o` (the 2½-D laws' reference point).
pub fn origin_point(c_from_o: &Pose) -> Result<Point> {
    check_pose("cMo", c_from_o)?;
    Point::from_camera_point(&c_from_o.translation.vector)
}

/// `θu` of the rotation between the current and desired camera frames, from the two poses of the object.
pub fn theta_u_feature(c_from_o: &Pose, cd_from_o: &Pose, kind: RotationKind) -> ThetaU {
    match kind {
        RotationKind::CdRc => ThetaU::cd_r_c(cd_from_o, c_from_o),
        RotationKind::CRcd => ThetaU::c_r_cd(cd_from_o, c_from_o),
    }
}

/// `e1 = L⁻¹ e` of [6.70] (`v = −λ e1`): `e1_ω = L_ω⁻¹ e_ω`, `e1_v = (c t_o − c* t_o)·(−1) + [c t_o]× e1_ω`.
pub fn e1_cto(t: &Vec3, t_star: &Vec3, tu: &ThetaU) -> Vec6 {
    let w = l_omega_inverse(&tu.s(), tu.kind()) * tu.s();
    let v = -(t - t_star) + skew(t) * w;
    join(&v, &w)
}

/// `e1 = L⁻¹ e` of [6.71]: `e1_v = cRc* (c* t_c − c* t_c*)`, `e1_ω = L_ω⁻¹ θu`.
pub fn e1_cdtc(cd_from_c: &Pose, t_star: &Vec3, tu: &ThetaU) -> Vec6 {
    let w = l_omega_inverse(&tu.s(), tu.kind()) * tu.s();
    let v = cd_from_c.rotation.matrix().transpose() * (cd_from_c.translation.vector - t_star);
    join(&v, &w)
}

/// The scene-camera form of `s = (c t_o, θu)` [6.55]–[6.56], [6.72]: with the twist `(v_o, ω)` of the
/// camera body's point at the object origin (`v_o = v − [c t_o]× ω`, camera axes), the translation rows
/// decouple, `d(c t_o)/dt = −v_o`, so `L = diag(−I, L_ω)` and the law is `v_o = λ (c t_o − c* t_o)`,
/// `ω = −λ L_ω⁻¹ θu` — the object origin then moves on a straight line towards `c* t_o` whatever `ω` does.
/// Returns that scene twist; [`camera_twist_from_scene`] gives the camera twist `(v, ω)` to send, which is
/// the [6.70] law's.
pub fn scene_camera_law(lambda: f64, t: &Vec3, t_star: &Vec3, tu: &ThetaU) -> Vec6 {
    let w = -lambda * (l_omega_inverse(&tu.s(), tu.kind()) * tu.s());
    join(&(lambda * (t - t_star)), &w)
}

/// The camera twist `(v, ω)` (at the camera origin) of a scene twist `(v_o, ω)` given at the point `c t_o`
/// of the camera body: `v = v_o + [c t_o]× ω`.
pub fn camera_twist_from_scene(t: &Vec3, scene: &Vec6) -> Vec6 {
    let w = Vec3::new(scene[3], scene[4], scene[5]);
    let v = Vec3::new(scene[0], scene[1], scene[2]) + t.cross(&w);
    join(&v, &w)
}

#[inline]
fn join(v: &Vec3, w: &Vec3) -> Vec6 {
    Vec6::new(v.x, v.y, v.z, w.x, w.y, w.z)
}

fn finite(v: Vec6) -> Result<Vec6> {
    check_finite("computed velocity", v.as_slice())?;
    Ok(v)
}

/// A position-based servo from the pose of the object in the current and desired camera frames.
///
/// ```
/// # use vs_core::{pbvs::{PbvsKind, PositionBased}, gain::Gain, math::Pose};
/// # use nalgebra::Vector3;
/// let cd_from_o = Pose::new(Vector3::new(0.0, 0.0, 0.5), Vector3::zeros());
/// let c_from_o = Pose::new(Vector3::new(0.1, 0.0, 0.7), Vector3::new(0.0, 0.0, 0.3));
/// let mut pbvs = PositionBased::new(Gain::constant(0.5)?, PbvsKind::CdTc);
/// let v = pbvs.step(&c_from_o, &cd_from_o)?;
/// assert!((v[5] + 0.5 * pbvs.error()[5]).abs() < 1e-15); // ω = −λ θu
/// # Ok::<(), vs_core::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PositionBased {
    gain: Gain,
    kind: PbvsKind,
    rotation: RotationKind,
    error: Vec6,
    e1: Vec6,
    lambda: f64,
}

impl PositionBased {
    /// A law of `kind` with `θu` of `c*Rc`.
    pub fn new(gain: Gain, kind: PbvsKind) -> Self {
        Self { gain, kind, rotation: RotationKind::CdRc, error: Vec6::zeros(), e1: Vec6::zeros(), lambda: 0.0 }
    }

    /// The configuration.
    pub fn config(&self) -> PbvsConfig {
        PbvsConfig { gain: *self.gain.config(), kind: self.kind, rotation: self.rotation }
    }

    /// The outputs of the last step.
    pub fn state(&self) -> ClosedFormState {
        ClosedFormState { error: self.error, e1: self.e1, lambda: self.lambda }
    }

    /// The law restored from `(config, state)` (the gain checked as [`Gain::from_config`], the state's
    /// fields finite).
    pub fn from_parts(config: &PbvsConfig, state: &ClosedFormState) -> Result<Self> {
        let s = state.checked()?;
        let law = Self::new(Gain::from_config(&config.gain)?, config.kind).with_rotation(config.rotation);
        Ok(Self { error: s.error, e1: s.e1, lambda: s.lambda, ..law })
    }

    /// Uses `θu` of `kind` (`c*Rc` or `cRc*`; `s* = 0` either way).
    pub fn with_rotation(mut self, kind: RotationKind) -> Self {
        self.rotation = kind;
        self
    }

    /// One iteration from `cMo` and `c*Mo`: `v = −λ e1`, `e1 = L⁻¹ (s − s*)` in closed form.
    pub fn step(&mut self, c_from_o: &Pose, cd_from_o: &Pose) -> Result<Vec6> {
        check_pose("cMo", c_from_o)?;
        check_pose("c*Mo", cd_from_o)?;
        let tu = theta_u_feature(c_from_o, cd_from_o, self.rotation);
        let (e, e1) = match self.kind {
            PbvsKind::CTo => {
                let (t, t_star) = (c_from_o.translation.vector, cd_from_o.translation.vector);
                (join(&(t - t_star), &tu.s()), e1_cto(&t, &t_star, &tu))
            }
            PbvsKind::CdTc => {
                let cd_from_c = cd_from_o * c_from_o.inverse();
                (join(&cd_from_c.translation.vector, &tu.s()), e1_cdtc(&cd_from_c, &Vec3::zeros(), &tu))
            }
        };
        let lambda = self.gain.evaluate(&e1, e.norm())?;
        self.error = e;
        self.e1 = e1;
        self.lambda = lambda;
        finite(-lambda * e1)
    }

    /// `s − s*` of the last step.
    pub fn error(&self) -> &Vec6 {
        &self.error
    }
    /// `e1 = L⁻¹ (s − s*)` of the last step.
    pub fn e1(&self) -> &Vec6 {
        &self.e1
    }
    /// The gain `λ` of the last step.
    pub fn lambda(&self) -> f64 {
        self.lambda
    }
}

/// `config()`, `state()` and `from_parts` of a closed-form law whose configuration is its gain.
macro_rules! gain_configured {
    ($law:ident) => {
        impl $law {
            /// The configuration: the gain.
            pub fn config(&self) -> GainConfig {
                *self.gain.config()
            }

            /// The outputs of the last step.
            pub fn state(&self) -> ClosedFormState {
                ClosedFormState { error: self.error, e1: self.e1, lambda: self.lambda }
            }

            /// The law restored from `(config, state)` (checked as for [`PositionBased::from_parts`]).
            pub fn from_parts(config: &GainConfig, state: &ClosedFormState) -> Result<Self> {
                let s = state.checked()?;
                Ok(Self { gain: Gain::from_config(config)?, error: s.error, e1: s.e1, lambda: s.lambda })
            }
        }
    };
}

gain_configured!(TwoHalfD);
gain_configured!(TwoHalfDSecond);

/// The reference point in the current and desired views: given, or the image of the object origin.
fn origins(
    c_from_o: &Pose,
    cd_from_o: &Pose,
    origin: Option<&Point>,
    origin_star: Option<&Point>,
) -> Result<(Point, Point)> {
    check_pose("cMo", c_from_o)?;
    check_pose("c*Mo", cd_from_o)?;
    let o = match origin {
        Some(p) => *p,
        None => origin_point(c_from_o)?,
    };
    let od = match origin_star {
        Some(p) => *p,
        None => origin_point(cd_from_o)?,
    };
    Ok((o, od))
}

fn check_pose(input: &'static str, p: &Pose) -> Result<()> {
    check_finite(input, p.translation.vector.as_slice())?;
    check_finite(input, p.rotation.matrix().as_slice())
}

/// The stack of a position-based law, for [`crate::law::Servo`]: `(c t_o, θu)` with `s* = (c* t_o, 0)`
/// [6.70], or `(c* t_c, θu)` with `s* = 0` [6.71] (ViSP's `pbvs_ctoc_tu` and `pbvs_cdtc_tu`).
pub fn pbvs_stack(
    kind: PbvsKind,
    c_from_o: &Pose,
    cd_from_o: &Pose,
    rotation: RotationKind,
    stack: &mut Stack<6>,
) -> Result<()> {
    stack.clear();
    let (t, t_star) = match kind {
        PbvsKind::CTo => {
            (Translation::c_t_o(c_from_o), Translation::desired(&cd_from_o.translation.vector, TranslationKind::CTo)?)
        }
        PbvsKind::CdTc => (
            Translation::cd_t_c(&(cd_from_o * c_from_o.inverse())),
            Translation::desired(&Vec3::zeros(), TranslationKind::CdTc)?,
        ),
    };
    stack.push(&t, &t_star, Select::ALL)?;
    stack.push(&theta_u_feature(c_from_o, cd_from_o, rotation), &ThetaU::zero(rotation), Select::ALL)?;
    Ok(())
}

/// 2½-D servoing [6.73]–[6.74]: `e = (x − x*, y − y*, log Z/Z*, θu)` of one image point (e.g. the object's
/// origin) with its depth, and the rotation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwoHalfD {
    gain: Gain,
    error: Vec6,
    e1: Vec6,
    lambda: f64,
}

impl TwoHalfD {
    /// A 2½-D law.
    pub fn new(gain: Gain) -> Self {
        Self { gain, error: Vec6::zeros(), e1: Vec6::zeros(), lambda: 0.0 }
    }

    /// `e1 = L⁻¹ e` in closed form [6.74]: `e1_ω = L_ω⁻¹ (θu − θu*)`, `e1_v = L_v⁻¹ (e_v − L_vω e1_ω)`.
    /// `current` carries `(x, y, Z)`, `desired` `(x*, y*, Z*)`.
    pub fn e1(current: &Point, desired: &Point, tu: &ThetaU, tu_star: &ThetaU) -> (Vec6, Vec6) {
        let (x, y, z) = (current.x(), current.y(), current.depth());
        let e_v = Vec3::new(x - desired.x(), y - desired.y(), libm::log(z / desired.depth()));
        let e_w = tu.s() - tu_star.s();
        let w = l_omega_inverse(&tu.s(), tu.kind()) * e_w;
        // L_vω: rotational columns of (x, y) and of log Z: [xy, −(1+x²), y; 1+y², −xy, −x; −y, x, 0].
        let l_vw = Mat3::new(x * y, -(1.0 + x * x), y, 1.0 + y * y, -x * y, -x, -y, x, 0.0);
        let r = e_v - l_vw * w;
        // L_v = (1/Z)[−1 0 x; 0 −1 y; 0 0 −1]  ⇒  L_v⁻¹ = −Z [1 0 x; 0 1 y; 0 0 1].
        let v = Vec3::new(-z * (r.x + x * r.z), -z * (r.y + y * r.z), -z * r.z);
        (join(&e_v, &e_w), join(&v, &w))
    }

    /// One iteration: `v = −λ e1`.
    pub fn step(&mut self, current: &Point, desired: &Point, tu: &ThetaU) -> Result<Vec6> {
        let (e, e1) = Self::e1(current, desired, tu, &ThetaU::zero(tu.kind()));
        let lambda = self.gain.evaluate(&e1, e.norm())?;
        self.error = e;
        self.e1 = e1;
        self.lambda = lambda;
        finite(-lambda * e1)
    }

    /// One iteration from the poses `cMo`, `c*Mo` with the object origin as the reference point: its image
    /// `origin` in the current view (default: [`origin_point`] of `cMo`) and in the desired one (default: of
    /// `c*Mo`), `θu` of `c*Rc`.
    pub fn step_poses(
        &mut self,
        c_from_o: &Pose,
        cd_from_o: &Pose,
        origin: Option<&Point>,
        origin_star: Option<&Point>,
    ) -> Result<Vec6> {
        let (o, od) = origins(c_from_o, cd_from_o, origin, origin_star)?;
        self.step(&o, &od, &theta_u_feature(c_from_o, cd_from_o, RotationKind::CdRc))
    }

    /// `s − s*` of the last step.
    pub fn error(&self) -> &Vec6 {
        &self.error
    }
    /// The gain `λ` of the last step.
    pub fn lambda(&self) -> f64 {
        self.lambda
    }

    /// The same law as a stack for [`crate::law::Servo`] (ViSP's `2half_d` run: a point, `log(Z/Z*)`, `θu`).
    pub fn stack(current: &Point, desired: &Point, tu: &ThetaU, stack: &mut Stack<6>) -> Result<()> {
        stack.clear();
        stack.push(current, desired, Select::ALL)?;
        let d = LogDepth::new(current.x(), current.y(), current.depth(), desired.depth())?;
        stack.push(&d, &LogDepth::zero(), Select::ALL)?;
        stack.push(tu, &ThetaU::zero(tu.kind()), Select::ALL)?;
        Ok(())
    }
}

/// The second 2½-D law [6.75]–[6.76]: `e = (c* t_c, x − x*, y − y*, θu_z)`, lower block-triangular:
/// `c*Rc v = −λ c* t_c` gives `v`, then the point and `θu_z` rows give `ω`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwoHalfDSecond {
    gain: Gain,
    error: Vec6,
    e1: Vec6,
    lambda: f64,
}

impl TwoHalfDSecond {
    /// The law.
    pub fn new(gain: Gain) -> Self {
        Self { gain, error: Vec6::zeros(), e1: Vec6::zeros(), lambda: 0.0 }
    }

    /// The full 6×6 `L` [6.76] (rows: `c* t_c`, `x`, `y`, `θu_z`).
    pub fn interaction(cd_from_c: &Pose, current: &Point, tu: &ThetaU) -> Matrix6<f64> {
        let mut l = Matrix6::zeros();
        l.fixed_view_mut::<3, 3>(0, 0).copy_from(cd_from_c.rotation.matrix());
        l.fixed_view_mut::<2, 6>(3, 0).copy_from(&current.interaction());
        let lw = l_omega(&tu.s(), tu.kind());
        l.fixed_view_mut::<1, 3>(5, 3).copy_from(&lw.row(2));
        l
    }

    /// `e = s − s*` and `e1 = L⁻¹ e` (`s* = (0, x*, y*, 0)`): `e1_v = cRc* c* t_c`, then
    /// `M e1_ω = e_r − N e1_v` with `M` the rotational and `N` the translational part of the three lower
    /// rows. Falls back to the pseudo-inverse of the whole `L` when `M` is near singular.
    pub fn e1(cd_from_c: &Pose, current: &Point, desired: &Point, tu: &ThetaU) -> (Vec6, Vec6) {
        let t = cd_from_c.translation.vector;
        let e = Vec6::new(t.x, t.y, t.z, current.x() - desired.x(), current.y() - desired.y(), tu.s().z);
        let v = cd_from_c.rotation.matrix().transpose() * t;
        let lp = current.interaction();
        let lw = l_omega(&tu.s(), tu.kind());
        let mut m = Mat3::zeros();
        m.fixed_view_mut::<2, 3>(0, 0).copy_from(&lp.fixed_view::<2, 3>(0, 3));
        m.fixed_view_mut::<1, 3>(2, 0).copy_from(&lw.row(2));
        let mut n = Mat3::zeros();
        n.fixed_view_mut::<2, 3>(0, 0).copy_from(&lp.fixed_view::<2, 3>(0, 0));
        let r = Vec3::new(e[3], e[4], e[5]) - n * v;
        let det = m.determinant();
        let scale = m.norm();
        if det.abs() > 1e-9 * scale * scale * scale
            && let Some(mi) = m.try_inverse()
        {
            return (e, join(&v, &(mi * r)));
        }
        let l = Self::interaction(cd_from_c, current, tu);
        (e, Solver::new().solve(&l, 6, &e).0)
    }

    /// One iteration from `c*Mc`, the current and desired image of the reference point and `θu`.
    pub fn step(&mut self, cd_from_c: &Pose, current: &Point, desired: &Point, tu: &ThetaU) -> Result<Vec6> {
        check_pose("c*Mc", cd_from_c)?;
        let (e, e1) = Self::e1(cd_from_c, current, desired, tu);
        let lambda = self.gain.evaluate(&e1, e.norm())?;
        self.error = e;
        self.e1 = e1;
        self.lambda = lambda;
        finite(-lambda * e1)
    }

    /// One iteration from the poses, as [`TwoHalfD::step_poses`] (`c*Mc = c*Mo cMo⁻¹`).
    pub fn step_poses(
        &mut self,
        c_from_o: &Pose,
        cd_from_o: &Pose,
        origin: Option<&Point>,
        origin_star: Option<&Point>,
    ) -> Result<Vec6> {
        let (o, od) = origins(c_from_o, cd_from_o, origin, origin_star)?;
        let tu = theta_u_feature(c_from_o, cd_from_o, RotationKind::CdRc);
        self.step(&(cd_from_o * c_from_o.inverse()), &o, &od, &tu)
    }

    /// `s − s*` of the last step.
    pub fn error(&self) -> &Vec6 {
        &self.error
    }
    /// The gain `λ` of the last step.
    pub fn lambda(&self) -> f64 {
        self.lambda
    }

    /// The same law as a stack for [`crate::law::Servo`].
    pub fn stack(cd_from_c: &Pose, current: &Point, desired: &Point, tu: &ThetaU, stack: &mut Stack<6>) -> Result<()> {
        stack.clear();
        let t_star = Translation::desired(&Vec3::zeros(), TranslationKind::CdTc)?;
        stack.push(&Translation::cd_t_c(cd_from_c), &t_star, Select::ALL)?;
        stack.push(current, desired, Select::ALL)?;
        stack.push(tu, &ThetaU::zero(tu.kind()), Select::components(&[2]))?;
        Ok(())
    }
}
