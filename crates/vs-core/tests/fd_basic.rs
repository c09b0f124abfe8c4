//! Every interaction matrix of points, θu, translations, 3-D points, depth, planes and range sensors
//! against a finite difference of the 3-D geometry under a small camera motion (SE(3) exponential).

mod common;
use common::*;
use nalgebra::DVector;
use proptest::prelude::*;
use vs_core::features::point::{PixelPoint, Point};
use vs_core::features::pose3d::{LogDepth, Plane, Point3d, ThetaU, Translation};
use vs_core::features::range::Range;
use vs_core::intrinsics::Intrinsics;
use vs_core::math::{Pose, Vec3};

const TOL: f64 = 1e-7;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn point_normalized_and_pixel(c_from_o in pose_strategy(), v in twist_strategy(1.0), p_o in vec_strategy(0.2)) {
        let cam = Intrinsics::new(800.0, 780.0, 320.0, 240.0).unwrap();
        let s = |m: &Pose| dv(&Point::from_camera_point(&(m * nalgebra::Point3::from(p_o)).coords).unwrap().s());
        let p = Point::from_camera_point(&(c_from_o * nalgebra::Point3::from(p_o)).coords).unwrap();
        assert_fd("point", s, &dm(&p.interaction()), &c_from_o, &v, TOL);
        let su = |m: &Pose| {
            let q = Point::from_camera_point(&(m * nalgebra::Point3::from(p_o)).coords).unwrap();
            dv(&PixelPoint::from_point(&q, &cam).s())
        };
        assert_fd("pixel point", su, &dm(&PixelPoint::from_point(&p, &cam).interaction()), &c_from_o, &v, TOL);
    }

    #[test]
    fn theta_u_both_kinds(c_from_o in pose_strategy(), cd_from_o in pose_strategy(), v in twist_strategy(1.0)) {
        let f = ThetaU::cd_r_c(&cd_from_o, &c_from_o);
        assert_fd("θu cdRc", |m| dv(&ThetaU::cd_r_c(&cd_from_o, m).s()), &dm(&f.interaction()), &c_from_o, &v, TOL);
        let f = ThetaU::c_r_cd(&cd_from_o, &c_from_o);
        assert_fd("θu cRcd", |m| dv(&ThetaU::c_r_cd(&cd_from_o, m).s()), &dm(&f.interaction()), &c_from_o, &v, TOL);
    }

    #[test]
    fn translations(c_from_o in pose_strategy(), cd_from_o in pose_strategy(), v in twist_strategy(1.0)) {
        let cd_t_c = |m: &Pose| Translation::cd_t_c(&(cd_from_o * m.inverse()));
        assert_fd("cd t c", |m| dv(&cd_t_c(m).s()), &dm(&cd_t_c(&c_from_o).interaction()), &c_from_o, &v, TOL);
        let c_t_o = |m: &Pose| Translation::c_t_o(m);
        assert_fd("c t o", |m| dv(&c_t_o(m).s()), &dm(&c_t_o(&c_from_o).interaction()), &c_from_o, &v, TOL);
        let c_t_cd = |m: &Pose| Translation::c_t_cd(&(m * cd_from_o.inverse()));
        assert_fd("c t cd", |m| dv(&c_t_cd(m).s()), &dm(&c_t_cd(&c_from_o).interaction()), &c_from_o, &v, TOL);
        let o_t_c = |m: &Pose| Translation::o_t_c(&m.inverse());
        assert_fd("o t c", |m| dv(&o_t_c(m).s()), &dm(&o_t_c(&c_from_o).interaction()), &c_from_o, &v, TOL);
    }

    #[test]
    fn point_3d_and_log_depth(c_from_o in pose_strategy(), v in twist_strategy(1.0), p_o in vec_strategy(0.2)) {
        let x_c = |m: &Pose| (m * nalgebra::Point3::from(p_o)).coords;
        let f = Point3d::new(&x_c(&c_from_o)).unwrap();
        assert_fd("3-D point", |m| dv(&Point3d::new(&x_c(m)).unwrap().s()), &dm(&f.interaction()), &c_from_o, &v, TOL);
        let depth = |m: &Pose| {
            let p = x_c(m);
            LogDepth::new(p.x / p.z, p.y / p.z, p.z, 0.7).unwrap()
        };
        let s = |m: &Pose| DVector::from_element(1, depth(m).s());
        assert_fd("log depth", s, &dm(&depth(&c_from_o).interaction()), &c_from_o, &v, TOL);
    }

    #[test]
    fn plane(c_from_o in pose_strategy(), v in twist_strategy(1.0)) {
        // The object plane Z_o = 0 in the camera frame: normal cRo z, uᵀX = D with X any plane point.
        let plane = |m: &Pose| {
            let u = m.rotation * Vec3::z();
            Plane::new(&u, u.dot(&m.translation.vector)).unwrap()
        };
        assert_fd("plane", |m| dv(&plane(m).s()), &dm(&plane(&c_from_o).interaction()), &c_from_o, &v, TOL);
    }

    #[test]
    fn range_sensor(c_from_o in pose_strategy(), v in twist_strategy(1.0), origin in vec_strategy(0.2),
                    axis in prop::array::uniform2(-0.3..0.3f64)) {
        let axis = Vec3::new(axis[0], axis[1], 1.0).normalize();
        // Distance along the ray p + d a to the object plane Z_o = 0, and the plane normal.
        let read = |m: &Pose| {
            let n = m.rotation * Vec3::z();
            let d = (n.dot(&m.translation.vector) - n.dot(&origin)) / n.dot(&axis);
            Range::new(d, &origin, &axis, &n).unwrap()
        };
        let r = read(&c_from_o);
        prop_assume!(r.s() > 0.05);
        let s = |m: &Pose| DVector::from_element(1, read(m).s());
        assert_fd("range", s, &dm(&r.interaction()), &c_from_o, &v, TOL);
    }
}

#[test]
fn range_along_optical_axis_is_6_103() {
    // [6.103]: L = [−nx/nz, −ny/nz, −1, d ny/nz, −d nx/nz, 0] for a sensor at the origin along z.
    let n = Vec3::new(0.2, -0.3, 0.9).normalize();
    let d = 0.8;
    let l = Range::along_optical_axis(d, &n).unwrap().interaction();
    let want = [-n.x / n.z, -n.y / n.z, -1.0, d * n.y / n.z, -d * n.x / n.z, 0.0];
    for j in 0..6 {
        assert!((l[j] - want[j]).abs() < 1e-15, "column {j}");
    }
}
