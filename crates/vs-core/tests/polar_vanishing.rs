//! Points in polar coordinates and vanishing points: closed forms, finite differences of the 3-D geometry
//! under camera motion, and ViSP 3.5's records (vpFeaturePointPolar, vpFeatureVanishingPoint with
//! select = 31) to 1e-9.

mod common;
use common::*;
use nalgebra::{DMatrix, Point3};
use proptest::prelude::*;
use vs_core::Error;
use vs_core::features::line::Line;
use vs_core::features::polar::PointPolar;
use vs_core::features::vanishing::VanishingPoint;
use vs_core::features::{Feature, Select};
use vs_core::math::{Pose, Vec3, wrap_angle};
use vs_core::stack::Stack;

const FD_TOL: f64 = 1e-7;

fn assert_rows(got: &DMatrix<f64>, want: &[&[f64]]) {
    for (i, r) in want.iter().enumerate() {
        for (j, &w) in r.iter().enumerate() {
            assert!((got[(i, j)] - w).abs() < 1e-14, "L[{i},{j}] = {} ≠ {w}", got[(i, j)]);
        }
    }
}

// ---------------------------------------------------------------------------------------------------------
// Closed forms.

#[test]
fn polar_closed_form() {
    // (x, y) = (0.3, 0.4), Z = 2: ρ = 0.5, cos θ = 0.6, sin θ = 0.8.
    let p = PointPolar::from_point(0.3, 0.4, 2.0).unwrap();
    assert!(close(p.rho(), 0.5) && close(p.theta(), 0.4f64.atan2(0.3)));
    let l = dm(&p.interaction());
    assert_rows(&l, &[&[-0.3, -0.4, 0.25, 1.0, -0.75, 0.0], &[0.8, -0.6, 0.0, 1.2, 1.6, -1.0]]);
    let q = PointPolar::from_camera_point(&Vec3::new(0.6, 0.8, 2.0)).unwrap();
    assert_eq!(q, p);
    assert_eq!(PointPolar::new(0.5, 0.4f64.atan2(0.3), 2.0).unwrap().s(), p.s());
    // Errors: the image centre (θ undefined), depth, non-finite.
    assert!(matches!(PointPolar::from_point(0.0, 0.0, 1.0), Err(Error::OutOfRange { .. })));
    assert!(matches!(PointPolar::from_point(5e-7, 0.0, 1.0), Err(Error::OutOfRange { .. })));
    assert!(matches!(PointPolar::new(-0.1, 0.0, 1.0), Err(Error::OutOfRange { .. })));
    assert!(matches!(PointPolar::from_point(0.1, 0.0, 0.0), Err(Error::NonPositiveDepth { .. })));
    assert!(matches!(PointPolar::from_point(f64::NAN, 0.0, 1.0), Err(Error::NonFinite { .. })));
    // θ wrapped, directly and in a stack.
    let pi = std::f64::consts::PI;
    let a = PointPolar::new(0.2, pi - 0.01, 1.0).unwrap();
    let b = PointPolar::new(0.2, -pi + 0.01, 1.0).unwrap();
    assert!((a.error(&b)[1] + 0.02).abs() < 1e-12);
    let mut stack = Stack::<2>::new();
    stack.push(&a, &b, Select::ALL).unwrap();
    assert!((stack.error()[1] + 0.02).abs() < 1e-12);
}

#[test]
fn vanishing_closed_form() {
    // Direction (1, 0, 1): (x, y) = (1, 0), 1/ρ = 1, α = 0.
    let v = VanishingPoint::from_direction(&Vec3::new(2.0, 0.0, 2.0)).unwrap();
    assert_eq!(v.s().as_slice(), &[1.0, 0.0, 1.0, std::f64::consts::FRAC_PI_4, 0.0]);
    assert_rows(
        &dm(&v.interaction()),
        &[
            &[0.0, 0.0, 0.0, 0.0, -2.0, 0.0],
            &[0.0, 0.0, 0.0, 1.0, 0.0, -1.0],
            &[0.0, 0.0, 0.0, 0.0, 2.0, 0.0],
            &[0.0, 0.0, 0.0, 0.0, 1.0, 0.0],
            &[0.0, 0.0, 0.0, 1.0, 0.0, -1.0],
        ],
    );
    // Two image lines through (1, 0): x = 1 (ρ = 1, θ = 0) and y = 0 through it (ρ = 0, θ = π/2).
    let pi = std::f64::consts::PI;
    let w = VanishingPoint::from_line_params(1.0, 0.0, 0.0, pi / 2.0).unwrap();
    assert!(close(w.x(), 1.0) && w.y().abs() < 1e-15);
    // sin(θ1 − θ2) < 0: ViSP's signed 1/ρ is −1 and α = π, still (x, y) = (cos α, sin α)/(1/ρ).
    assert!(close(w.inv_rho(), -1.0) && close(w.alpha().abs(), pi));
    let u = VanishingPoint::from_line_params(0.0, pi / 2.0, 1.0, 0.0).unwrap();
    assert!(close(u.inv_rho(), 1.0) && u.alpha().abs() < 1e-15);
    assert!(close(u.atan_inv_rho(), pi / 4.0));
    assert!(u.is_angle(4) && !u.is_angle(3));
    // Errors: parallel image lines (mod π), a vanishing point at the image centre, infinity.
    assert!(matches!(VanishingPoint::from_line_params(0.1, 0.3, 0.2, 0.3 + 5e-5), Err(Error::Degenerate { .. })));
    assert!(matches!(VanishingPoint::from_line_params(0.1, 0.3, 0.2, 0.3 - pi), Err(Error::Degenerate { .. })));
    assert!(matches!(VanishingPoint::from_line_params(0.0, 0.3, 0.0, 1.3), Err(Error::OutOfRange { .. })));
    assert!(matches!(VanishingPoint::from_direction(&Vec3::new(1.0, 1.0, 0.0)), Err(Error::Degenerate { .. })));
    assert!(matches!(VanishingPoint::from_image_point(0.0, 0.0), Err(Error::OutOfRange { .. })));
    assert!(matches!(VanishingPoint::from_line_params(f64::NAN, 0.3, 0.0, 1.3), Err(Error::NonFinite { .. })));
    // α error wrapped.
    let a = VanishingPoint::from_image_point(-1.0, 0.001).unwrap();
    let b = VanishingPoint::from_image_point(-1.0, -0.001).unwrap();
    assert!((a.error(&b)[4] + 0.002).abs() < 1e-9);
}

// ---------------------------------------------------------------------------------------------------------
// ViSP 3.5's records.

#[test]
fn visp_point_polar() {
    let worst = check("vpFeaturePointPolar", |c| {
        let i = &c["inputs"];
        let p = PointPolar::from_point(num(&i["x"]), num(&i["y"]), num(&i["Z"])).unwrap();
        (dm(&p.s().transpose()), dm(&p.interaction()))
    });
    assert!(worst <= VISP_TOL);
}

#[test]
fn visp_vanishing_point() {
    let worst = check("vpFeatureVanishingPoint", |c| {
        let i = &c["inputs"];
        assert_eq!(i["select"].as_u64(), Some(31));
        let (l1, l2) = (nums(&i["line1_rho_theta"]), nums(&i["line2_rho_theta"]));
        let v = VanishingPoint::from_line_params(l1[0], l1[1], l2[0], l2[1]).unwrap();
        // The same through `Line`s (only (ρ, θ) matter).
        let line = |p: &[f64]| Line::new(p[0], p[1], 0.0, 0.0, 1.0).unwrap();
        assert_eq!(VanishingPoint::from_lines(&line(&l1), &line(&l2)).unwrap(), v);
        (dm(&v.s().transpose()), dm(&v.interaction()))
    });
    assert!(worst <= VISP_TOL);
}

// ---------------------------------------------------------------------------------------------------------
// Finite differences of the 3-D geometry.

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn polar_fd(c_from_o in pose_strategy(), v in twist_strategy(1.0), p in vec_strategy(0.3)) {
        let at = |m: &Pose| PointPolar::from_camera_point(&(m * Point3::from(p)).coords);
        let f = at(&c_from_o);
        prop_assume!(f.is_ok());
        let f = f.unwrap();
        prop_assume!(f.rho() > 1e-2);
        let s = |m: &Pose| dv(&at(m).unwrap().s());
        assert_fd_wrapped("polar point", s, &[1], &dm(&f.interaction()), &c_from_o, &v, FD_TOL);
    }

    #[test]
    fn vanishing_fd(c_from_o in pose_strategy(), v in twist_strategy(1.0), p1 in vec_strategy(0.2),
                    p2 in vec_strategy(0.2), u in vec_strategy(1.0)) {
        prop_assume!(u.norm() > 0.2 && (p1 - p2).cross(&u.normalize()).norm() > 0.05);
        let (a1, b1) = line_planes(&p1, &u);
        let (a2, b2) = line_planes(&p2, &u);
        let lines = |m: &Pose| -> Option<(Line, Line)> {
            let l1 = Line::from_planes(&plane_to_camera(m, &a1), &plane_to_camera(m, &b1)).ok()?;
            let l2 = Line::from_planes(&plane_to_camera(m, &a2), &plane_to_camera(m, &b2)).ok()?;
            Some((l1, l2))
        };
        let at = |m: &Pose| lines(m).and_then(|(l1, l2)| VanishingPoint::from_lines(&l1, &l2).ok());
        let vp = at(&c_from_o);
        prop_assume!(vp.is_some());
        let vp = vp.unwrap();
        // Well-conditioned: clearly non-parallel image lines, a vanishing point not too far out or too close.
        let (l1, l2) = lines(&c_from_o).unwrap();
        let uc = c_from_o.rotation * u;
        prop_assume!(wrap_angle(l1.theta() - l2.theta()).sin().abs() > 0.1 && uc.z.abs() > 0.3 * uc.norm());
        prop_assume!(vp.inv_rho().abs() < 100.0);
        let s = |m: &Pose| dv(&at(m).unwrap().s());
        assert_fd_wrapped("vanishing point (two lines)", s, &[4], &dm(&vp.interaction()), &c_from_o, &v, FD_TOL);
        // The image point agrees with the vanishing point of the direction, whose own L also holds.
        let vd = VanishingPoint::from_direction(&uc).unwrap();
        prop_assert!((vd.x() - vp.x()).abs() < 1e-9 * (1.0 + vd.x().abs()));
        prop_assert!((vd.y() - vp.y()).abs() < 1e-9 * (1.0 + vd.y().abs()));
        prop_assert!((vd.inv_rho().abs() - vp.inv_rho().abs()).abs() < 1e-9 * (1.0 + vd.inv_rho().abs()));
        let sd = |m: &Pose| dv(&VanishingPoint::from_direction(&(m.rotation * u)).unwrap().s());
        assert_fd_wrapped("vanishing point (direction)", sd, &[4], &dm(&vd.interaction()), &c_from_o, &v, FD_TOL);
    }
}
