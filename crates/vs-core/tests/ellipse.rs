//! Ellipses `(xc, yc, n20, n11, n02)` from circles and spheres: closed forms, finite differences of the
//! exact 3-D geometry under camera motion, and ViSP 3.5's records (vpFeatureEllipse,
//! vpFeatureEllipse_from_sphere) to 1e-9.

mod common;
use common::*;
use nalgebra::Point3;
use proptest::prelude::*;
use vs_core::Error;
use vs_core::features::ellipse::Ellipse;
use vs_core::math::{Pose, Vec3};

const FD_TOL: f64 = 1e-7;

/// [`check`] of the ellipse `f` builds from a record, with its plane of `1/Z` also checked.
fn check_ellipse(tag: &str, f: impl Fn(&serde_json::Value) -> Ellipse) -> f64 {
    let mut worst_abc: f64 = 0.0;
    let worst = check(tag, |c| {
        let e = f(c);
        let id = &c["id"];
        let want_abc = row(&nums(&c["inputs"]["plane_inv_depth_ABC"]));
        let got_abc = dm(&e.plane_inv_depth().transpose());
        worst_abc = worst_abc.max(assert_close(&format!("{tag} #{id} ABC"), &got_abc, &want_abc, VISP_TOL));
        (dm(&e.s().transpose()), dm(&e.interaction()))
    });
    println!("{tag} ABC: max |Δ| = {worst_abc:e}");
    worst.max(worst_abc)
}

/// Points of the circle (centre `c`, unit normal `n`, radius `r`) projected, for an independent check.
fn circle_image_points(c: &Vec3, n: &Vec3, r: f64, k: usize) -> Vec<(f64, f64)> {
    let helper = if n.x.abs() < 0.6 { Vec3::x() } else { Vec3::y() };
    let e1 = n.cross(&helper).normalize();
    let e2 = n.cross(&e1);
    (0..k)
        .map(|i| {
            let t = std::f64::consts::TAU * i as f64 / k as f64;
            let p = c + r * (t.cos() * e1 + t.sin() * e2);
            (p.x / p.z, p.y / p.z)
        })
        .collect()
}

// ---------------------------------------------------------------------------------------------------------
// Closed forms.

#[test]
fn fronto_parallel_circle() {
    // A circle facing the camera: a circle of radius R/Z centred on the projection of its centre.
    let (x0, y0, z, r) = (0.1, -0.2, 0.8, 0.12);
    let e = Ellipse::from_circle(&Vec3::new(x0, y0, z), &Vec3::new(0.0, 0.0, -3.0), r).unwrap();
    let s = e.s();
    let n = (r / z) * (r / z) / 4.0;
    assert!(close(s[0], x0 / z) && close(s[1], y0 / z), "{s}");
    assert!(close(s[2], n) && s[3].abs() < 1e-15 && close(s[4], n), "{s}");
    let abc = e.plane_inv_depth();
    assert!(abc.x.abs() < 1e-15 && abc.y.abs() < 1e-15 && close(abc.z, 1.0 / z));
    // Approaching the circle scales it: ṅ20 = 2 n20 vz / Z; a rotation about z leaves the moments alone
    // at the image centre.
    let c = Ellipse::from_circle(&Vec3::new(0.0, 0.0, z), &Vec3::z(), r).unwrap();
    let l = c.interaction();
    assert!(close(l[(2, 2)], 2.0 * n / z) && close(l[(4, 2)], 2.0 * n / z));
    assert!(l[(2, 5)] == 0.0 && l[(3, 5)] == 0.0 && l[(4, 5)] == 0.0);
    assert_eq!(l[(0, 0)], -1.0 / z);
}

#[test]
fn sphere_on_axis_and_off_axis() {
    // On the axis: a circle of radius tan(asin(R/Z0)) = R/√(Z0² − R²).
    let (z0, r) = (1.5, 0.3);
    let e = Ellipse::from_sphere(&Vec3::new(0.0, 0.0, z0), r).unwrap();
    let rr = r * r / (z0 * z0 - r * r);
    let s = e.s();
    assert!(s[0].abs() < 1e-15 && s[1].abs() < 1e-15 && close(s[2], rr / 4.0) && close(s[4], rr / 4.0), "{s}");
    assert!(close(e.plane_inv_depth().z, z0 / (z0 * z0 - r * r)));
    // Off the axis: the tangent-cone points satisfy the ellipse equation uᵀ N⁻¹ u = 4 with u = p − c.
    let centre = Vec3::new(0.4, -0.25, 1.2);
    let e = Ellipse::from_sphere(&centre, 0.2).unwrap();
    let m = e.moments();
    let nmat = nalgebra::Matrix2::new(m.x, m.y, m.y, m.z);
    let ninv = nmat.try_inverse().unwrap();
    // A tangent direction: rotate the axis by the half-angle around any perpendicular.
    let axis = centre.normalize();
    let half = (0.2 / centre.norm()).asin();
    for k in 0..16 {
        let t = std::f64::consts::TAU * k as f64 / 16.0;
        let p1 = axis.cross(&Vec3::z()).normalize();
        let p2 = axis.cross(&p1);
        let perp = t.cos() * p1 + t.sin() * p2;
        let d = nalgebra::Rotation3::new(perp * half) * axis;
        let u = nalgebra::Vector2::new(d.x / d.z - e.s()[0], d.y / d.z - e.s()[1]);
        let q = (u.transpose() * ninv * u)[0];
        assert!((q - 4.0).abs() < 1e-12, "contour point {k}: uᵀN⁻¹u = {q}");
    }
}

#[test]
fn tilted_circle_matches_its_contour() {
    // Every projected point of a tilted circle lies on the ellipse uᵀ N⁻¹ u = 4.
    let (c, n, r) = (Vec3::new(-0.15, 0.1, 1.1), Vec3::new(0.3, -0.5, 0.8).normalize(), 0.2);
    let e = Ellipse::from_circle(&c, &n, r).unwrap();
    let m = e.moments();
    let ninv = nalgebra::Matrix2::new(m.x, m.y, m.y, m.z).try_inverse().unwrap();
    for (x, y) in circle_image_points(&c, &n, r, 32) {
        let u = nalgebra::Vector2::new(x - e.s()[0], y - e.s()[1]);
        let q = (u.transpose() * ninv * u)[0];
        assert!((q - 4.0).abs() < 1e-12, "uᵀN⁻¹u = {q}");
    }
    assert!(close(e.plane_inv_depth().dot(&Vec3::new(c.x / c.z, c.y / c.z, 1.0)), 1.0 / c.z));
}

#[test]
fn ellipse_errors() {
    let z = Vec3::z();
    let c = Vec3::new(0.0, 0.0, 1.0);
    assert!(matches!(Ellipse::from_circle(&c, &z, 0.0), Err(Error::OutOfRange { .. })));
    assert!(matches!(Ellipse::from_circle(&c, &z, -1.0), Err(Error::OutOfRange { .. })));
    assert!(matches!(Ellipse::from_circle(&c, &Vec3::zeros(), 0.1), Err(Error::Degenerate { .. })));
    assert!(matches!(Ellipse::from_circle(&Vec3::new(f64::NAN, 0.0, 1.0), &z, 0.1), Err(Error::NonFinite { .. })));
    // Partly behind the camera; seen edge-on (plane through the optical centre).
    assert!(matches!(
        Ellipse::from_circle(&Vec3::new(0.0, 0.0, 0.05), &Vec3::x(), 0.1),
        Err(Error::NonPositiveDepth { .. })
    ));
    assert!(matches!(Ellipse::from_circle(&Vec3::new(0.0, 0.0, 1.0), &Vec3::x(), 0.1), Err(Error::Degenerate { .. })));
    // Sphere not entirely in front (also: camera inside).
    assert!(matches!(Ellipse::from_sphere(&Vec3::new(0.0, 0.0, 0.1), 0.2), Err(Error::NonPositiveDepth { .. })));
    assert!(matches!(Ellipse::from_sphere(&Vec3::new(1.0, 0.0, 0.15), 0.2), Err(Error::NonPositiveDepth { .. })));
    // Direct constructor: moments of an ellipse, centre in front.
    let abc = Vec3::new(0.0, 0.0, 1.0);
    assert!(Ellipse::new(0.1, 0.1, 0.01, 0.0, 0.02, &abc).is_ok());
    assert!(matches!(Ellipse::new(0.1, 0.1, 0.01, 0.02, 0.02, &abc), Err(Error::OutOfRange { .. })));
    assert!(matches!(Ellipse::new(0.1, 0.1, -0.01, 0.0, 0.02, &abc), Err(Error::OutOfRange { .. })));
    assert!(matches!(Ellipse::new(0.1, 0.1, 0.01, 0.0, 0.02, &-abc), Err(Error::NonPositiveDepth { .. })));
    assert!(matches!(Ellipse::new(0.1, 0.1, 0.01, 0.0, f64::INFINITY, &abc), Err(Error::NonFinite { .. })));
}

// ---------------------------------------------------------------------------------------------------------
// ViSP 3.5's records.

#[test]
fn visp_ellipse_from_circle() {
    let worst = check_ellipse("vpFeatureEllipse", |c| {
        let p = nums(&c["inputs"]["circle_cP_ABC_X0Y0Z0_R"]);
        Ellipse::from_circle(&Vec3::new(p[3], p[4], p[5]), &Vec3::new(p[0], p[1], p[2]), p[6]).unwrap()
    });
    assert!(worst <= VISP_TOL);
}

#[test]
fn visp_ellipse_from_sphere() {
    let worst = check_ellipse("vpFeatureEllipse_from_sphere", |c| {
        let p = nums(&c["inputs"]["sphere_cP_X0Y0Z0_R"]);
        Ellipse::from_sphere(&Vec3::new(p[0], p[1], p[2]), p[3]).unwrap()
    });
    assert!(worst <= VISP_TOL);
}

// ---------------------------------------------------------------------------------------------------------
// Finite differences of the exact 3-D geometry.

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn circle_fd(c_from_o in pose_strategy(), v in twist_strategy(1.0), c in vec_strategy(0.2), n in vec_strategy(1.0),
                 r in 0.03..0.2f64) {
        prop_assume!(n.norm() > 0.2);
        let at = |m: &Pose| Ellipse::from_circle(&(m * Point3::from(c)).coords, &(m.rotation * n), r);
        let e = at(&c_from_o);
        prop_assume!(e.is_ok());
        let e = e.unwrap();
        // Not nearly edge-on (the thin-ellipse limit is ill-conditioned).
        let (cc, nc) = ((c_from_o * Point3::from(c)).coords, (c_from_o.rotation * n).normalize());
        prop_assume!(nc.dot(&cc.normalize()).abs() > 0.2 && cc.z - r > 0.2);
        let s = |m: &Pose| dv(&at(m).unwrap().s());
        assert_fd("ellipse (circle)", s, &dm(&e.interaction()), &c_from_o, &v, FD_TOL);
    }

    #[test]
    fn sphere_fd(c_from_o in pose_strategy(), v in twist_strategy(1.0), c in vec_strategy(0.2), r in 0.03..0.25f64) {
        let at = |m: &Pose| Ellipse::from_sphere(&(m * Point3::from(c)).coords, r);
        let e = at(&c_from_o);
        prop_assume!(e.is_ok());
        prop_assume!((c_from_o * Point3::from(c)).z - r > 0.2);
        let e = e.unwrap();
        let s = |m: &Pose| dv(&at(m).unwrap().s());
        assert_fd("ellipse (sphere)", s, &dm(&e.interaction()), &c_from_o, &v, FD_TOL);
    }
}
