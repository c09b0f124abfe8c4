//! 3-D features: `θu` [6.45], [6.49]; a 3-D point [6.51]; translations [6.53]–[6.56]; `log(Z/Z*)` [6.73];
//! a plane `(u, D)` [6.58].

use super::{Feature, write_rows, write_vec};
use crate::error::{Result, check_depth, check_finite};
use crate::math::{Interaction, Mat3, Pose, Vec3, skew};
use crate::theta_u::{RotationKind, l_omega, theta_u};
use nalgebra::SVector;

/// `θu` of a rotation between the current and the desired camera frames (ViSP's `vpFeatureThetaU`).
/// Its translational columns are zero and its rotational block is [`l_omega`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThetaU {
    tu: Vec3,
    kind: RotationKind,
}

impl ThetaU {
    /// From the rotation of `kind` (`c*Rc` or `cRc*`).
    pub fn from_rotation(r: &nalgebra::Rotation3<f64>, kind: RotationKind) -> Result<Self> {
        check_finite("rotation", r.matrix().as_slice())?;
        Ok(Self { tu: theta_u(r), kind })
    }

    /// `θu` of `c*Rc` from the two poses of the object: `c*Rc = c*Ro · (cRo)ᵀ`.
    pub fn cd_r_c(cd_from_o: &Pose, c_from_o: &Pose) -> Self {
        let r = cd_from_o.rotation * c_from_o.rotation.inverse();
        Self { tu: theta_u(&r), kind: RotationKind::CdRc }
    }

    /// `θu` of `cRc*`: `cRc* = cRo · (c*Ro)ᵀ`.
    pub fn c_r_cd(cd_from_o: &Pose, c_from_o: &Pose) -> Self {
        let r = c_from_o.rotation * cd_from_o.rotation.inverse();
        Self { tu: theta_u(&r), kind: RotationKind::CRcd }
    }

    /// From a `θu` vector directly. `θ = ‖θu‖ ≤ π` is not required, but `θ < 2π`, where `L_ω` is defined.
    pub fn from_theta_u(tu: &Vec3, kind: RotationKind) -> Result<Self> {
        check_finite("θu", tu.as_slice())?;
        let theta = tu.norm();
        if !(theta < 2.0 * core::f64::consts::PI) {
            return Err(crate::Error::OutOfRange {
                input: "θu", why: "its angle ‖θu‖ must be < 2π", value: theta
            });
        }
        Ok(Self { tu: *tu, kind })
    }

    /// The desired value `s* = 0` of this kind.
    pub fn zero(kind: RotationKind) -> Self {
        Self { tu: Vec3::zeros(), kind }
    }

    /// The kind of rotation.
    pub fn kind(&self) -> RotationKind {
        self.kind
    }

    /// `s = θu`.
    #[inline]
    pub fn s(&self) -> Vec3 {
        self.tu
    }

    /// `[0, L_ω]`.
    #[inline]
    pub fn interaction(&self) -> Interaction<3> {
        let mut l = Interaction::<3>::zeros();
        l.fixed_view_mut::<3, 3>(0, 3).copy_from(&l_omega(&self.tu, self.kind));
        l
    }

    /// `s − s*`.
    #[inline]
    pub fn error(&self, desired: &ThetaU) -> Vec3 {
        self.tu - desired.tu
    }
}

impl Feature for ThetaU {
    fn name(&self) -> &'static str {
        match self.kind {
            RotationKind::CdRc => "theta-u cdRc",
            RotationKind::CRcd => "theta-u cRcd",
        }
    }
    fn dim(&self) -> usize {
        3
    }
    fn write(&self, s: &mut [f64], l: &mut [[f64; 6]]) {
        write_vec(&self.s(), s);
        write_rows(&self.interaction(), l);
    }
}

/// Which translation a [`Translation`] feature is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TranslationKind {
    /// `c*t_c`: the camera origin in the desired camera frame; `L = [c*Rc, 0]` [6.54].
    CdTc,
    /// `c t_o`: the object origin in the camera frame; `L = [−I, [c t_o]×]` [6.55].
    CTo,
    /// `c t_c*`: the desired camera origin in the camera frame; `L = [−I, [c t_c*]×]`.
    CTcd,
    /// `o t_c`: the camera origin in the object frame; `L = [oRc, 0]` [6.53].
    OTc,
}

impl TranslationKind {
    /// The accepted names, in the order of [`TranslationKind::name`], with the pose each is read from.
    pub const NAMES: &'static str = "\"cdtc\" (pose cdMc), \"cto\" (cMo), \"ctcd\" (cMcd), \"otc\" (oMc)";

    /// The name: `"cdtc"`, `"cto"`, `"ctcd"` or `"otc"`.
    pub fn name(&self) -> &'static str {
        match self {
            TranslationKind::CdTc => "cdtc",
            TranslationKind::CTo => "cto",
            TranslationKind::CTcd => "ctcd",
            TranslationKind::OTc => "otc",
        }
    }
    /// The pose the translation is read from, ViSP's spelling (`"cdMc"`, `"cMo"`, `"cMcd"`, `"oMc"`).
    pub fn pose_name(&self) -> &'static str {
        match self {
            TranslationKind::CdTc => "cdMc",
            TranslationKind::CTo => "cMo",
            TranslationKind::CTcd => "cMcd",
            TranslationKind::OTc => "oMc",
        }
    }
}

impl core::str::FromStr for TranslationKind {
    type Err = crate::Error;
    /// Parses [`TranslationKind::name`].
    fn from_str(name: &str) -> Result<Self> {
        match name {
            "cdtc" => Ok(TranslationKind::CdTc),
            "cto" => Ok(TranslationKind::CTo),
            "ctcd" => Ok(TranslationKind::CTcd),
            "otc" => Ok(TranslationKind::OTc),
            _ => Err(crate::Error::UnknownName { input: "translation kind", accepted: Self::NAMES }),
        }
    }
}

/// A 3-D translation feature (ViSP's `vpFeatureTranslation`, plus `o t_c`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Translation {
    t: Vec3,
    /// The rotation of the fixed frame in which the camera origin is expressed (`c*Rc`, `oRc`), or identity.
    r: Mat3,
    kind: TranslationKind,
}

impl Translation {
    /// `c*t_c` from `c*Mc` [6.54].
    pub fn cd_t_c(cd_from_c: &Pose) -> Self {
        Self { t: cd_from_c.translation.vector, r: *cd_from_c.rotation.matrix(), kind: TranslationKind::CdTc }
    }
    /// `c t_o` from `cMo` [6.55].
    pub fn c_t_o(c_from_o: &Pose) -> Self {
        Self { t: c_from_o.translation.vector, r: Mat3::identity(), kind: TranslationKind::CTo }
    }
    /// `c t_c*` from `cMc*`.
    pub fn c_t_cd(c_from_cd: &Pose) -> Self {
        Self { t: c_from_cd.translation.vector, r: Mat3::identity(), kind: TranslationKind::CTcd }
    }
    /// `o t_c` from `oMc` [6.53].
    pub fn o_t_c(o_from_c: &Pose) -> Self {
        Self { t: o_from_c.translation.vector, r: *o_from_c.rotation.matrix(), kind: TranslationKind::OTc }
    }
    /// The translation of `kind` read from the pose that kind names (`c*Mc`, `cMo`, `cMc*` or `oMc`).
    pub fn of(kind: TranslationKind, pose: &Pose) -> Self {
        match kind {
            TranslationKind::CdTc => Self::cd_t_c(pose),
            TranslationKind::CTo => Self::c_t_o(pose),
            TranslationKind::CTcd => Self::c_t_cd(pose),
            TranslationKind::OTc => Self::o_t_c(pose),
        }
    }
    /// A desired value `s* = t` of `kind` (the rotation part is unused by the error).
    pub fn desired(t: &Vec3, kind: TranslationKind) -> Result<Self> {
        check_finite("desired translation", t.as_slice())?;
        Ok(Self { t: *t, r: Mat3::identity(), kind })
    }
    /// The kind.
    pub fn kind(&self) -> TranslationKind {
        self.kind
    }
    /// `s = t`.
    #[inline]
    pub fn s(&self) -> Vec3 {
        self.t
    }
    /// The interaction matrix of the kind.
    #[inline]
    pub fn interaction(&self) -> Interaction<3> {
        let mut l = Interaction::<3>::zeros();
        match self.kind {
            TranslationKind::CdTc | TranslationKind::OTc => l.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.r),
            TranslationKind::CTo | TranslationKind::CTcd => {
                l.fixed_view_mut::<3, 3>(0, 0).copy_from(&(-Mat3::identity()));
                l.fixed_view_mut::<3, 3>(0, 3).copy_from(&skew(&self.t));
            }
        }
        l
    }
    /// `s − s*`.
    #[inline]
    pub fn error(&self, desired: &Translation) -> Vec3 {
        self.t - desired.t
    }
}

impl Feature for Translation {
    fn name(&self) -> &'static str {
        match self.kind {
            TranslationKind::CdTc => "translation cdtc",
            TranslationKind::CTo => "translation cto",
            TranslationKind::CTcd => "translation ctcd",
            TranslationKind::OTc => "translation otc",
        }
    }
    fn dim(&self) -> usize {
        3
    }
    fn write(&self, s: &mut [f64], l: &mut [[f64; 6]]) {
        write_vec(&self.s(), s);
        write_rows(&self.interaction(), l);
    }
}

/// A 3-D point `X` in the camera frame (ViSP's `vpFeaturePoint3D`): `L = [−I, [X]×]` [6.51].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point3d {
    p: Vec3,
}

impl Point3d {
    /// A 3-D point in the camera frame (finite; any depth sign).
    pub fn new(p_c: &Vec3) -> Result<Self> {
        check_finite("3-D point", p_c.as_slice())?;
        Ok(Self { p: *p_c })
    }
    /// `s = X`.
    #[inline]
    pub fn s(&self) -> Vec3 {
        self.p
    }
    /// `[−I, [X]×]` [6.51].
    #[inline]
    pub fn interaction(&self) -> Interaction<3> {
        let mut l = Interaction::<3>::zeros();
        l.fixed_view_mut::<3, 3>(0, 0).copy_from(&(-Mat3::identity()));
        l.fixed_view_mut::<3, 3>(0, 3).copy_from(&skew(&self.p));
        l
    }
    /// `s − s*`.
    #[inline]
    pub fn error(&self, desired: &Point3d) -> Vec3 {
        self.p - desired.p
    }
}

impl Feature for Point3d {
    fn name(&self) -> &'static str {
        "3-D point"
    }
    fn dim(&self) -> usize {
        3
    }
    fn write(&self, s: &mut [f64], l: &mut [[f64; 6]]) {
        write_vec(&self.s(), s);
        write_rows(&self.interaction(), l);
    }
}

/// `log(Z/Z*)` of an image point for 2½-D servoing [6.73] (ViSP's `vpFeatureDepth`):
/// `L = [0, 0, −1/Z, −y, x, 0]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LogDepth {
    x: f64,
    y: f64,
    z: f64,
    value: f64,
}

impl LogDepth {
    /// From the point's image `(x, y)`, its depth `Z` and the desired depth `Z*` (both > 0).
    pub fn new(x: f64, y: f64, z: f64, z_star: f64) -> Result<Self> {
        check_finite("point (x, y)", &[x, y])?;
        check_depth("Z", z)?;
        check_depth("Z*", z_star)?;
        Ok(Self { x, y, z, value: libm::log(z / z_star) })
    }
    /// The desired value `s* = 0`.
    pub fn zero() -> Self {
        Self { x: 0.0, y: 0.0, z: 1.0, value: 0.0 }
    }
    /// `s = log(Z/Z*)`.
    #[inline]
    pub fn s(&self) -> f64 {
        self.value
    }
    /// `[0, 0, −1/Z, −y, x, 0]`.
    #[inline]
    pub fn interaction(&self) -> Interaction<1> {
        Interaction::<1>::new(0.0, 0.0, -1.0 / self.z, -self.y, self.x, 0.0)
    }
    /// `s − s*`.
    #[inline]
    pub fn error(&self, desired: &LogDepth) -> f64 {
        self.value - desired.value
    }
}

impl Feature for LogDepth {
    fn name(&self) -> &'static str {
        "log depth"
    }
    fn dim(&self) -> usize {
        1
    }
    fn write(&self, s: &mut [f64], l: &mut [[f64; 6]]) {
        s[0] = self.value;
        write_rows(&self.interaction(), l);
    }
}

/// A plane of the scene in the camera frame, `uᵀX = D` with `u` a unit normal and `D` its distance
/// [6.58]: `s = (u, D)`, `u̇ = [u]× ω`, `Ḋ = −uᵀv`, so `L = [0, [u]×; −uᵀ, 0]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    u: Vec3,
    d: f64,
}

impl Plane {
    /// From a normal (normalised here; must be non-zero) and the signed distance `D` with `uᵀX = D`.
    pub fn new(normal_c: &Vec3, d: f64) -> Result<Self> {
        check_finite("plane (normal, d)", &[normal_c.x, normal_c.y, normal_c.z, d])?;
        let n = normal_c.norm();
        if n < 1e-12 {
            return Err(crate::Error::Degenerate { input: "plane normal", why: "zero vector" });
        }
        Ok(Self { u: normal_c / n, d: d / n })
    }
    /// `s = (u, D)`.
    #[inline]
    pub fn s(&self) -> SVector<f64, 4> {
        SVector::<f64, 4>::new(self.u.x, self.u.y, self.u.z, self.d)
    }
    /// `[0, [u]×; −uᵀ, 0]` (4×6).
    #[inline]
    pub fn interaction(&self) -> Interaction<4> {
        let mut l = Interaction::<4>::zeros();
        l.fixed_view_mut::<3, 3>(0, 3).copy_from(&skew(&self.u));
        l.fixed_view_mut::<1, 3>(3, 0).copy_from(&(-self.u.transpose()));
        l
    }
    /// `s − s*`.
    #[inline]
    pub fn error(&self, desired: &Plane) -> SVector<f64, 4> {
        self.s() - desired.s()
    }
}

impl Feature for Plane {
    fn name(&self) -> &'static str {
        "plane"
    }
    fn dim(&self) -> usize {
        4
    }
    fn write(&self, s: &mut [f64], l: &mut [[f64; 6]]) {
        write_vec(&self.s(), s);
        write_rows(&self.interaction(), l);
    }
}
