//! ViSP 3.5's own numbers (tests/data/visp_interaction.json) for points, θu, translations, 3-D points,
//! depth, twist transforms, θu of a rotation and the exponential map, matched to 1e-9.

mod common;
use common::*;
use nalgebra::{DMatrix, DVector};
use vs_core::features::point::{PixelPoint, Point};
use vs_core::features::pose3d::{LogDepth, Point3d, ThetaU, Translation};
use vs_core::intrinsics::Intrinsics;
use vs_core::math::{Mat4, Vec3, Vec6, rotation_from_matrix};
use vs_core::se3::{exp_se3, log_se3};
use vs_core::theta_u::{RotationKind, theta_u};
use vs_core::twist::{force_twist, velocity_twist};

#[test]
fn point() {
    check("vpFeaturePoint", |c| {
        let i = &c["inputs"];
        let p = Point::new(num(&i["x"]), num(&i["y"]), num(&i["Z"])).unwrap();
        (dm(&p.s().transpose()), dm(&p.interaction()))
    });
}

#[test]
fn point_from_pixel() {
    check("vpFeaturePoint_from_pixel", |c| {
        let i = &c["inputs"];
        let cam = Intrinsics::new(num(&i["px"]), num(&i["py"]), num(&i["u0"]), num(&i["v0"])).unwrap();
        let p = Point::from_pixel(num(&i["u"]), num(&i["v"]), &cam, num(&i["Z"])).unwrap();
        // ViSP's L stays in normalized units; our PixelPoint's is diag(px, py) times it.
        let pix = PixelPoint::from_point(&p, &cam);
        let mut scaled = p.interaction();
        scaled.row_mut(0).scale_mut(cam.px);
        scaled.row_mut(1).scale_mut(cam.py);
        assert!((pix.interaction() - scaled).abs().max() == 0.0);
        assert!((pix.s() - nalgebra::Vector2::new(num(&i["u"]), num(&i["v"]))).abs().max() < 1e-9);
        (dm(&p.s().transpose()), dm(&p.interaction()))
    });
}

#[test]
fn theta_u_features() {
    for (tag, key, kind) in
        [("vpFeatureThetaU_cdRc", "cdRc", RotationKind::CdRc), ("vpFeatureThetaU_cRcd", "cRcd", RotationKind::CRcd)]
    {
        check(tag, |c| {
            let r = rotation_from_matrix("R", &mat3(&c["inputs"][key])).unwrap();
            let f = ThetaU::from_rotation(&r, kind).unwrap();
            (dm(&f.s().transpose()), dm(&f.interaction()))
        });
    }
}

#[test]
fn translations() {
    check("vpFeatureTranslation_cdMc", |c| {
        let f = Translation::cd_t_c(&pose(&c["inputs"]["cdMc"]));
        (dm(&f.s().transpose()), dm(&f.interaction()))
    });
    check("vpFeatureTranslation_cMo", |c| {
        let f = Translation::c_t_o(&pose(&c["inputs"]["cMo"]));
        (dm(&f.s().transpose()), dm(&f.interaction()))
    });
    check("vpFeatureTranslation_cMcd", |c| {
        let f = Translation::c_t_cd(&pose(&c["inputs"]["cMcd"]));
        (dm(&f.s().transpose()), dm(&f.interaction()))
    });
}

#[test]
fn point_3d() {
    check("vpFeaturePoint3D", |c| {
        let i = &c["inputs"];
        let f = Point3d::new(&Vec3::new(num(&i["X"]), num(&i["Y"]), num(&i["Z"]))).unwrap();
        (dm(&f.s().transpose()), dm(&f.interaction()))
    });
}

#[test]
fn depth() {
    check("vpFeatureDepth", |c| {
        let i = &c["inputs"];
        let f = LogDepth::new(num(&i["x"]), num(&i["y"]), num(&i["Z"]), num(&i["Zstar"])).unwrap();
        (row(&[f.s()]), dm(&f.interaction()))
    });
}

#[test]
fn twist_transforms() {
    let mut worst: f64 = 0.0;
    for c in visp("vpVelocityTwistMatrix") {
        let m = pose(&c["inputs"]["aMb"]);
        worst = worst.max(assert_close("V", &dm(&velocity_twist(&m)), &mat(&c["V"], 6, 6), VISP_TOL));
        worst = worst.max(assert_close("F", &dm(&force_twist(&m)), &mat(&c["F_force_twist"], 6, 6), VISP_TOL));
        // aFb = aVb⁻ᵀ
        let inv_t = velocity_twist(&m).try_inverse().unwrap().transpose();
        assert!((inv_t - force_twist(&m)).abs().max() < 1e-12);
    }
    println!("vpVelocityTwistMatrix: max |Δ| = {worst:e}");
}

#[test]
fn theta_u_of_rotation_every_class() {
    let mut worst: f64 = 0.0;
    for c in visp("vpThetaUVector_from_R") {
        let r = rotation_from_matrix("R", &mat3(&c["inputs"]["R"])).unwrap();
        let tu = theta_u(&r);
        let want = DMatrix::from_row_slice(1, 3, &nums(&c["thetaU"]));
        let what = format!("θu #{} ({})", c["id"], c["inputs"]["class"]);
        worst = worst.max(assert_close(&what, &dm(&tu.transpose()), &want, VISP_TOL));
    }
    println!("vpThetaUVector_from_R: max |Δ| = {worst:e}");
}

#[test]
fn exponential_map() {
    let mut worst: f64 = 0.0;
    for c in visp("vpExponentialMap") {
        let v = Vec6::from_column_slice(&nums(&c["inputs"]["v"]));
        let dt = num(&c["inputs"]["dt"]);
        let m = exp_se3(&v, dt);
        let want = Mat4::from_row_slice(&nums(&c["direct_M"]));
        let got = m.to_homogeneous();
        worst = worst.max(assert_close("exp", &dm(&got), &dm(&want), VISP_TOL));
        let back = DVector::from_column_slice(log_se3(&m, dt).as_slice());
        let want_v = DVector::from_column_slice(&nums(&c["inverse_of_direct_v"]));
        let err = (back - want_v).amax();
        assert!(err < VISP_TOL, "log: {err:e}");
        worst = worst.max(err);
    }
    println!("vpExponentialMap: max |Δ| = {worst:e}");
}
