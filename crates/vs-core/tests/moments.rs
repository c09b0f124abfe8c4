//! Image moments: closed forms for simple shapes, finite differences of every moment feature under a
//! camera twist (dense polygons and point sets, orders up to 5), and ViSP 3.5's records matched to 1e-9.

mod common;
use common::*;
use nalgebra::{DMatrix, DVector, Point3};
use proptest::prelude::*;
use serde_json::Value;
use std::f64::consts::{FRAC_PI_2, PI};
use vs_core::Error;
use vs_core::features::moments::{
    AlphaReference, DepthPlane, MAX_INTERACTION_ORDER, MAX_ORDER, MomentAlpha, MomentArea, MomentAreaNormalized,
    MomentBasic, MomentCentered, MomentCentroid, MomentCentroidNormalized, MomentKind, Moments, Normalization,
};
use vs_core::features::{Feature, Select};
use vs_core::math::{Pose, Vec2, Vec3, Vec6, wrap_angle};
use vs_core::stack::Stack;

// ---------------------------------------------------------------------------------------------------
// (a) Closed forms and input validation
// ---------------------------------------------------------------------------------------------------

fn close(what: &str, got: f64, want: f64, tol: f64) {
    assert!((got - want).abs() <= tol * (1.0 + want.abs()), "{what}: got {got:e}, want {want:e}");
}

/// `∫_lo^hi t^k dt`.
fn integral(lo: f64, hi: f64, k: usize) -> f64 {
    (hi.powi(k as i32 + 1) - lo.powi(k as i32 + 1)) / (k + 1) as f64
}

#[test]
fn rectangle_closed_forms() {
    let (x0, x1, y0, y1) = (-0.13, 0.31, 0.07, 0.22);
    let mo = Moments::from_polygon_xy(&[[x0, y0], [x1, y0], [x1, y1], [x0, y1]]).unwrap();
    let (w, h) = (x1 - x0, y1 - y0);
    assert_eq!(mo.kind(), MomentKind::Dense);
    close("area", mo.area(), w * h, 1e-15);
    close("xg", mo.centroid().x, (x0 + x1) / 2.0, 1e-15);
    close("yg", mo.centroid().y, (y0 + y1) / 2.0, 1e-15);
    for i in 0..=MAX_ORDER {
        for j in 0..=MAX_ORDER - i {
            let m = integral(x0, x1, i) * integral(y0, y1, j);
            close(&format!("m{i}{j}"), mo.m(i, j).unwrap(), m, 1e-14);
            let mu = integral(-w / 2.0, w / 2.0, i) * integral(-h / 2.0, h / 2.0, j);
            assert!((mo.mu(i, j).unwrap() - mu).abs() <= 1e-16, "mu{i}{j}: {} vs {mu}", mo.mu(i, j).unwrap());
        }
    }
    close("mu20", mo.mu(2, 0).unwrap(), h * w.powi(3) / 12.0, 1e-14);
    close("mu40", mo.mu(4, 0).unwrap(), h * w.powi(5) / 80.0, 1e-14);
    close("mu22", mo.mu(2, 2).unwrap(), w.powi(3) * h.powi(3) / 144.0, 1e-14);
    assert_eq!(mo.mu(1, 0), Some(0.0));
    assert_eq!(mo.mu(0, 1), Some(0.0));
    assert_eq!(mo.m(MAX_ORDER + 1, 0), None);
    assert_eq!(mo.mu(3, MAX_ORDER), None);
    // Wider than tall: the principal axis is x.
    assert!(mo.alpha().abs() < 1e-12);
    let tall = Moments::from_polygon_xy(&[[0.0, 0.0], [0.1, 0.0], [0.1, 0.3], [0.0, 0.3]]).unwrap();
    assert_eq!(tall.alpha(), FRAC_PI_2);
}

#[test]
fn square_closed_forms() {
    let s = 0.2;
    let sq = [[0.1, 0.1], [0.1 + s, 0.1], [0.1 + s, 0.1 + s], [0.1, 0.1 + s]];
    let mo = Moments::from_polygon_xy(&sq).unwrap();
    close("area", mo.area(), s * s, 1e-15);
    close("xg", mo.centroid().x, 0.2, 1e-15);
    close("yg", mo.centroid().y, 0.2, 1e-15);
    close("mu20", mo.mu(2, 0).unwrap(), s.powi(4) / 12.0, 1e-14);
    close("mu02", mo.mu(0, 2).unwrap(), s.powi(4) / 12.0, 1e-14);
    assert!(mo.mu(1, 1).unwrap().abs() < 1e-18);
    assert!(mo.mu3().iter().all(|m| m.abs() < 1e-18));
    close("mu40", mo.mu(4, 0).unwrap(), s.powi(6) / 80.0, 1e-14);
    close("mu22", mo.mu(2, 2).unwrap(), s.powi(6) / 144.0, 1e-14);
    let plane = DepthPlane::fronto_parallel(0.5).unwrap();
    // A square facing the camera has no orientation.
    assert!(matches!(MomentAlpha::new(&mo, &plane), Err(Error::Degenerate { .. })));
    // Area: L = [0, 0, 2a/Z, 3a yg, −3a xg, 0] when fronto-parallel.
    let l = MomentArea::new(&mo, &plane).unwrap().interaction();
    let a = s * s;
    let want = [0.0, 0.0, 2.0 * a / 0.5, 3.0 * a * 0.2, -3.0 * a * 0.2, 0.0];
    for (c, w) in want.iter().enumerate() {
        close(&format!("L_a[{c}]"), l[(0, c)], *w, 1e-14);
    }
    // Normalized area at the desired pose is Z*.
    let norm = Normalization::from_desired(&mo, 0.5).unwrap();
    close("an", MomentAreaNormalized::new(&mo, &plane, &norm).unwrap().s(), 0.5, 1e-15);
    let xn = MomentCentroidNormalized::new(&mo, &plane, &norm).unwrap().s();
    close("xn", xn.x, 0.5 * 0.2, 1e-15);
}

#[test]
fn rotated_rectangle_orientation() {
    for k in -12..=12 {
        let theta = k as f64 * PI / 12.0 + 0.01;
        let (c, s) = (theta.cos(), theta.sin());
        let corners = [[-0.2, -0.05], [0.2, -0.05], [0.2, 0.05], [-0.2, 0.05]];
        let v: Vec<Vec2> =
            corners.iter().map(|p| Vec2::new(0.1 + c * p[0] - s * p[1], -0.2 + s * p[0] + c * p[1])).collect();
        let mo = Moments::from_polygon(&v).unwrap();
        let want = wrap_angle(2.0 * theta) / 2.0; // θ modulo π, in (−π/2, π/2]
        close(&format!("α at θ = {theta}"), mo.alpha(), want, 1e-13);
        assert!(mo.alpha() > -FRAC_PI_2 && mo.alpha() <= FRAC_PI_2);
    }
}

#[test]
fn triangle_centroid_and_area() {
    let tri = [[0.1, -0.2], [0.4, 0.05], [-0.1, 0.3]];
    let mo = Moments::from_polygon_xy(&tri).unwrap();
    let twice = (tri[1][0] - tri[0][0]) * (tri[2][1] - tri[0][1]) - (tri[2][0] - tri[0][0]) * (tri[1][1] - tri[0][1]);
    close("area", mo.area(), twice.abs() / 2.0, 1e-15);
    close("xg", mo.centroid().x, (0.1 + 0.4 - 0.1) / 3.0, 1e-15);
    close("yg", mo.centroid().y, (-0.2 + 0.05 + 0.3) / 3.0, 1e-15);
}

#[test]
fn discrete_closed_forms() {
    let pts = [[1.0, 0.0], [-1.0, 0.0], [0.0, 2.0], [0.0, -2.0]];
    let mo = Moments::from_points_xy(&pts).unwrap();
    assert!(mo.is_discrete());
    assert_eq!(mo.m(0, 0), Some(4.0));
    assert_eq!(mo.m(2, 0), Some(2.0));
    assert_eq!(mo.m(0, 4), Some(32.0));
    assert_eq!(mo.centroid(), Vec2::zeros());
    assert_eq!(mo.area(), 10.0); // μ20 + μ02, as ViSP
    assert_eq!(mo.alpha(), FRAC_PI_2);
    let shifted: Vec<Vec2> = pts.iter().map(|p| Vec2::new(p[0] + 0.3, p[1] - 0.1)).collect();
    let ms = Moments::from_points(&shifted).unwrap();
    for i in 0..=MAX_ORDER {
        for j in 0..=MAX_ORDER - i {
            close(&format!("mu{i}{j}"), ms.mu(i, j).unwrap(), mo.mu(i, j).unwrap(), 1e-14);
            let want: f64 = shifted.iter().map(|p| p.x.powi(i as i32) * p.y.powi(j as i32)).sum();
            close(&format!("m{i}{j}"), ms.m(i, j).unwrap(), want, 1e-14);
        }
    }
    // Centroid of a point set: weights 1 instead of 4 in L (ωx = xg yg + n11, ωy = −(1 + xg² + n20)).
    let plane = DepthPlane::fronto_parallel(1.0).unwrap();
    let l = MomentCentroid::new(&ms, &plane).unwrap().interaction();
    let (xg, yg) = (0.3, -0.1);
    close("ωy", l[(0, 4)], -(1.0 + xg * xg + 2.0 / 4.0), 1e-14);
    close("ωx", l[(1, 3)], 1.0 + yg * yg + 8.0 / 4.0, 1e-14);
}

#[test]
fn vertex_order_and_start_change_nothing() {
    let poly = [[0.05, -0.1], [0.3, -0.02], [0.27, 0.2], [0.12, 0.31], [-0.08, 0.1]];
    let mo = Moments::from_polygon_xy(&poly).unwrap();
    let mut rev = poly;
    rev.reverse();
    let mr = Moments::from_polygon_xy(&rev).unwrap();
    assert_eq!(mo, mr, "reversed vertex order must give bit-identical moments");
    assert!(mo.area() > 0.0);
    for shift in 1..poly.len() {
        let mut rot = poly;
        rot.rotate_left(shift);
        let ms = Moments::from_polygon_xy(&rot).unwrap();
        for i in 0..=MAX_ORDER {
            for j in 0..=MAX_ORDER - i {
                close("m", ms.m(i, j).unwrap(), mo.m(i, j).unwrap(), 1e-14);
                close("mu", ms.mu(i, j).unwrap(), mo.mu(i, j).unwrap(), 1e-14);
            }
        }
        rot.reverse();
        let mrs = Moments::from_polygon_xy(&rot).unwrap();
        assert!((mrs.area() - mo.area()).abs() < 1e-16);
    }
    // The features do not see the order either.
    let plane = DepthPlane::new(0.3, -0.2, 1.5).unwrap();
    let (a, b) = (MomentAlpha::new(&mo, &plane).unwrap(), MomentAlpha::new(&mr, &plane).unwrap());
    assert_eq!(a, b);
}

#[test]
fn invalid_inputs_are_typed_errors() {
    assert!(matches!(Moments::from_polygon_xy(&[[0.0, 0.0], [1.0, 0.0]]), Err(Error::TooFewVertices { count: 2 })));
    assert!(matches!(Moments::from_polygon(&[]), Err(Error::TooFewVertices { count: 0 })));
    // Collinear vertices: the closing edge folds back over the first.
    assert!(matches!(
        Moments::from_polygon_xy(&[[0.0, 0.0], [0.1, 0.1], [0.3, 0.3]]),
        Err(Error::SelfIntersecting { edges: [0, 2], .. })
    ));
    assert!(matches!(
        Moments::from_polygon_xy(&[[0.1, 0.1], [0.1, 0.1], [0.1, 0.1], [0.1, 0.1]]),
        Err(Error::RepeatedVertex { vertices: [0, 1], .. })
    ));
    // A figure eight (zero signed area) crosses itself.
    assert!(matches!(
        Moments::from_polygon_xy(&[[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]]),
        Err(Error::SelfIntersecting { edges: [0, 2], .. })
    ));
    assert!(matches!(
        Moments::from_polygon_xy(&[[0.0, 0.0], [f64::NAN, 0.0], [0.0, 1.0]]),
        Err(Error::NonFinite { .. })
    ));
    assert!(matches!(
        Moments::from_polygon_xy(&[[0.0, 0.0], [1e300, 0.0], [0.0, 1e300]]),
        Err(Error::NonFinite { .. })
    ));
    assert!(matches!(Moments::from_points(&[]), Err(Error::Degenerate { .. })));
    assert!(matches!(Moments::from_points_xy(&[[0.1, 0.2]; 3]), Err(Error::Degenerate { .. })));
    assert!(matches!(Moments::from_points_xy(&[[0.1, f64::INFINITY]]), Err(Error::NonFinite { .. })));

    let mo = Moments::from_polygon_xy(&[[0.0, 0.0], [0.2, 0.0], [0.2, 0.1], [0.0, 0.1]]).unwrap();
    let plane = DepthPlane::fronto_parallel(1.0).unwrap();
    for (i, j) in [(6, 0), (3, 3), (0, 6), (usize::MAX, 1)] {
        assert!(matches!(MomentBasic::new(&mo, i, j, &plane), Err(Error::OutOfRange { .. })), "m{i}{j}");
        assert!(matches!(MomentCentered::new(&mo, i, j, &plane), Err(Error::OutOfRange { .. })), "mu{i}{j}");
    }
    for i in 0..=MAX_INTERACTION_ORDER {
        for j in 0..=MAX_INTERACTION_ORDER - i {
            assert!(MomentBasic::new(&mo, i, j, &plane).is_ok());
            assert!(MomentCentered::new(&mo, i, j, &plane).is_ok());
        }
    }
    assert!(matches!(DepthPlane::new(0.0, f64::NAN, 1.0), Err(Error::NonFinite { .. })));
    assert!(matches!(DepthPlane::fronto_parallel(0.0), Err(Error::NonPositiveDepth { .. })));
    assert!(DepthPlane::from_point_normal(&Vec3::new(1.0, 0.0, 0.0), &Vec3::new(0.0, 0.0, 1.0)).is_err());
    assert!(DepthPlane::from_point_normal(&Vec3::new(0.0, 0.0, 1.0), &Vec3::zeros()).is_err());
    assert!(matches!(Normalization::new(0.5, 0.0), Err(Error::OutOfRange { .. })));
    assert!(matches!(Normalization::new(-0.5, 1.0), Err(Error::NonPositiveDepth { .. })));
    assert!(AlphaReference::new([0.0, f64::NAN, 0.0, 0.0], 0.0).is_err());
    assert!(AlphaReference::new([0.0; 4], 0.0).unwrap().with_threshold(-1.0).is_err());
    // Huge plane coefficients overflow the matrix: an error, not ∞.
    let huge = DepthPlane::new(1e308, 1e308, 1e308).unwrap();
    assert!(matches!(MomentCentered::new(&mo, 2, 2, &huge), Err(Error::NonFinite { .. })));
}

/// A polygon that is not simple has Green's-theorem moments that are no region's (a bow-tie's lobes cancel,
/// a doubled contour counts twice): refused, naming the two edges (or vertices). Simple polygons, collinear
/// vertices included, in either orientation, are kept.
#[test]
fn non_simple_polygons_are_refused() {
    let poly = |v: &[[f64; 2]]| Moments::from_polygon_xy(v);
    let edges = |r: Result<Moments, Error>| match r {
        Err(e @ Error::SelfIntersecting { input: "polygon", edges }) => {
            assert_eq!(e.kind(), vs_core::error::ErrorKind::Degenerate);
            edges
        }
        other => panic!("expected intersecting edges, got {other:?}"),
    };
    // An asymmetric bow-tie: its signed area is not zero, so the area test alone let it through.
    assert_eq!(edges(poly(&[[0.0, 0.0], [2.0, 1.0], [2.0, 0.0], [0.0, 1.0]])), [0, 2]);
    // A pentagram: every edge crosses two others; the first pair found is reported.
    let star: Vec<[f64; 2]> =
        (0..5).map(|k| k as f64 * 4.0 * PI / 5.0 + FRAC_PI_2).map(|t| [t.cos(), t.sin()]).collect();
    assert_eq!(edges(poly(&star)), [0, 2]);
    // A square traced twice round has repeated vertices.
    let twice = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    assert!(matches!(poly(&twice), Err(Error::RepeatedVertex { vertices: [0, 4], .. })));
    // The first vertex repeated at the end (a closed contour): the contour closes itself.
    let closed = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 0.0]];
    assert!(matches!(poly(&closed), Err(Error::RepeatedVertex { vertices: [0, 3], .. })));
    // A vertex touching a non-adjacent edge, and a spike folding back along its own edge.
    assert_eq!(edges(poly(&[[0.0, 0.0], [2.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.5, 1.0]])), [0, 2]);
    assert_eq!(edges(poly(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [1.0, 0.5]])), [1, 2]);
    assert_eq!(edges(poly(&[[0.5, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.0, 0.0], [0.7, 0.0]])), [0, 4]);
    // Simple: collinear vertices on an edge, concave, either orientation and any start.
    let square = [[0.0, 0.0], [0.5, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    assert_eq!(poly(&square).unwrap().area(), 1.0);
    let concave = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [1.0, 0.5], [0.0, 2.0]];
    let mut reversed = concave;
    reversed.reverse();
    assert_eq!(poly(&concave).unwrap(), poly(&reversed).unwrap());
    reversed.rotate_left(2);
    assert!(poly(&reversed).is_ok());
    // A point set may repeat points.
    assert!(Moments::from_points_xy(&[[0.0, 0.0], [0.0, 0.0], [1.0, 0.5]]).is_ok());
}

/// A plane `1/Z = A x + B y + C` that puts the object's centroid on or behind `Z = 0` is refused by every
/// moment feature (the moments do not hold the vertices); `DepthPlane::check_in_front` checks the vertices.
#[test]
fn planes_behind_the_camera_are_refused() {
    let tri = [[0.1, 0.0], [0.3, 0.0], [0.1, 0.2]];
    let behind_err = |r: Result<(), Error>| matches!(r, Err(Error::Degenerate { input: "plane (A, B, C)", why }) if why.contains("behind"));
    for kind in [MomentKind::Dense, MomentKind::Discrete] {
        let mo = Moments::from_xy(kind, &tri).unwrap();
        let norm = Normalization::new(1.0, mo.area()).unwrap();
        for plane in [
            DepthPlane::new(0.0, 0.0, -1.0).unwrap(),
            DepthPlane::new(0.0, 0.0, 0.0).unwrap(),
            DepthPlane::new(-10.0, 0.0, 1.0).unwrap(),
        ] {
            let all = [
                MomentBasic::new(&mo, 1, 0, &plane).map(|_| ()),
                MomentCentered::new(&mo, 2, 0, &plane).map(|_| ()),
                MomentArea::new(&mo, &plane).map(|_| ()),
                MomentCentroid::new(&mo, &plane).map(|_| ()),
                MomentAlpha::new(&mo, &plane).map(|_| ()),
                MomentAreaNormalized::new(&mo, &plane, &norm).map(|_| ()),
                MomentCentroidNormalized::new(&mo, &plane, &norm).map(|_| ()),
            ];
            for (k, r) in all.into_iter().enumerate() {
                assert!(behind_err(r), "{kind:?} feature {k} on {plane:?}");
            }
            assert!(behind_err(plane.check_in_front(&tri)));
        }
        // Tilted so that only the vertex (0.3, 0) is behind: the centroid (0.1667, 0.0667) is in front, so
        // the features accept it and the vertex check does not.
        let cut = DepthPlane::new(-5.0, 0.0, 1.2).unwrap();
        assert!(MomentArea::new(&mo, &cut).is_ok());
        assert!(behind_err(cut.check_in_front(&tri)));
        let front = DepthPlane::new(-2.0, 1.0, 1.0).unwrap();
        assert!(front.check_in_front(&tri).is_ok() && MomentCentroid::new(&mo, &front).is_ok());
    }
}

#[test]
fn features_stack_and_alpha_wraps() {
    let poly = [[0.05, -0.1], [0.3, -0.02], [0.27, 0.2], [0.12, 0.31], [-0.08, 0.1]];
    let mo = Moments::from_polygon_xy(&poly).unwrap();
    let plane = DepthPlane::new(0.2, 0.1, 1.8).unwrap();
    let norm = Normalization::new(0.5, 0.02).unwrap();
    let features: Vec<Box<dyn Feature>> = vec![
        Box::new(MomentBasic::new(&mo, 2, 1, &plane).unwrap()),
        Box::new(MomentCentered::new(&mo, 1, 2, &plane).unwrap()),
        Box::new(MomentArea::new(&mo, &plane).unwrap()),
        Box::new(MomentCentroid::new(&mo, &plane).unwrap()),
        Box::new(MomentAlpha::new(&mo, &plane).unwrap()),
        Box::new(MomentAreaNormalized::new(&mo, &plane, &norm).unwrap()),
        Box::new(MomentCentroidNormalized::new(&mo, &plane, &norm).unwrap()),
    ];
    let mut stack = Stack::<16>::new();
    for f in &features {
        stack.push(f.as_ref(), f.as_ref(), Select::ALL).unwrap();
    }
    assert_eq!(stack.len(), 9);
    assert!(stack.error().iter().all(|e| *e == 0.0));
    assert!(features[4].is_angle(0) && !features[0].is_angle(0));
    assert_eq!(features[0].name(), "moment m21");
    assert_eq!(features[1].name(), "moment mu12");
    // m21 and m12 do not stack against each other.
    let m12 = MomentBasic::new(&mo, 1, 2, &plane).unwrap();
    assert!(matches!(stack.push(features[0].as_ref(), &m12, Select::ALL), Err(Error::InconsistentStack { .. })));

    // α errors wrap to (−π, π]: two orientations 0.2 rad apart across ±π.
    let non_symmetric = AlphaReference::from_moments(&mo);
    assert!(!non_symmetric.is_symmetric());
    let mut turned = [[0.0; 2]; 5];
    let mut back = [[0.0; 2]; 5];
    let (c, s) = (PI - 0.1, -(PI - 0.1));
    for (k, p) in poly.iter().enumerate() {
        turned[k] = [c.cos() * p[0] - c.sin() * p[1], c.sin() * p[0] + c.cos() * p[1]];
        back[k] = [s.cos() * p[0] - s.sin() * p[1], s.sin() * p[0] + s.cos() * p[1]];
    }
    let reference = AlphaReference::from_moments(&mo);
    let a = MomentAlpha::with_reference(&Moments::from_polygon_xy(&turned).unwrap(), &plane, &reference).unwrap();
    let b = MomentAlpha::with_reference(&Moments::from_polygon_xy(&back).unwrap(), &plane, &reference).unwrap();
    close("α turned", a.s(), wrap_angle(mo.alpha() + PI - 0.1), 1e-12);
    close("α back", b.s(), wrap_angle(mo.alpha() - PI + 0.1), 1e-12);
    close("α error", a.error(&b), wrap_angle(a.s() - b.s()), 1e-15);
    assert!(a.error(&b).abs() < 0.2 + 1e-12);
    let mut stack = Stack::<2>::new();
    stack.push(&a, &b, Select::ALL).unwrap();
    close("stacked α error", stack.error()[0], a.error(&b), 0.0);
}

// ---------------------------------------------------------------------------------------------------
// (b) Finite differences under a camera twist
// ---------------------------------------------------------------------------------------------------

/// Every feature of one object, through the `Feature` trait: names, values, rows, angle flags.
struct Sample {
    names: Vec<String>,
    s: Vec<f64>,
    l: Vec<[f64; 6]>,
    angle: Vec<bool>,
}

fn sample(mo: &Moments, plane: &DepthPlane, norm: &Normalization, with_alpha: bool) -> Sample {
    let mut feats: Vec<Box<dyn Feature>> = Vec::new();
    for i in 0..=MAX_INTERACTION_ORDER {
        for j in 0..=MAX_INTERACTION_ORDER - i {
            feats.push(Box::new(MomentBasic::new(mo, i, j, plane).unwrap()));
            if i + j != 1 {
                // μ10 = μ01 = 0 identically.
                feats.push(Box::new(MomentCentered::new(mo, i, j, plane).unwrap()));
            }
        }
    }
    feats.push(Box::new(MomentArea::new(mo, plane).unwrap()));
    feats.push(Box::new(MomentCentroid::new(mo, plane).unwrap()));
    feats.push(Box::new(MomentAreaNormalized::new(mo, plane, norm).unwrap()));
    feats.push(Box::new(MomentCentroidNormalized::new(mo, plane, norm).unwrap()));
    if with_alpha {
        feats.push(Box::new(MomentAlpha::new(mo, plane).unwrap()));
    }
    let mut out = Sample { names: vec![], s: vec![], l: vec![], angle: vec![] };
    for f in &feats {
        let (mut s, mut l) = ([0.0; 2], [[0.0; 6]; 2]);
        f.write(&mut s, &mut l);
        for k in 0..f.dim() {
            out.names.push(format!("{}[{k}]", f.name()));
            out.s.push(s[k]);
            out.l.push(l[k]);
            out.angle.push(f.is_angle(k));
        }
    }
    out
}

/// The object: points in its plane z = 0, seen from `c_from_o`.
fn project(points_o: &[Vec3], c_from_o: &Pose) -> (Vec<Vec2>, DepthPlane) {
    let image = points_o
        .iter()
        .map(|p| {
            let q = c_from_o * Point3::from(*p);
            assert!(q.z > 0.05, "point behind the camera");
            Vec2::new(q.x / q.z, q.y / q.z)
        })
        .collect();
    let normal_c = c_from_o.rotation * Vec3::z();
    let plane = DepthPlane::from_point_normal(&c_from_o.translation.vector, &normal_c).unwrap();
    (image, plane)
}

fn moments(kind: MomentKind, image: &[Vec2]) -> Moments {
    match kind {
        MomentKind::Dense => Moments::from_polygon(image).unwrap(),
        MomentKind::Discrete => Moments::from_points(image).unwrap(),
    }
}

fn check_fd(kind: MomentKind, points_o: &[Vec3], c_from_o: &Pose, v: &Vec6) {
    let norm = Normalization::new(0.5, 0.03).unwrap();
    let (image, plane) = project(points_o, c_from_o);
    // The plane really is 1/Z of the projected points.
    for (p, q) in image.iter().zip(points_o) {
        let z = (c_from_o * Point3::from(*q)).z;
        assert!((plane.inverse_depth(p.x, p.y) - 1.0 / z).abs() < 1e-12);
    }
    let mo = moments(kind, &image);
    // α only where the object is clearly anisotropic (its FD is ill-conditioned otherwise).
    let (mu20, mu11, mu02) = (mo.mu(2, 0).unwrap(), mo.mu(1, 1).unwrap(), mo.mu(0, 2).unwrap());
    let with_alpha = ((mu20 - mu02).hypot(2.0 * mu11)) > 0.05 * (mu20 + mu02);
    let nominal = sample(&mo, &plane, &norm, with_alpha);
    let s = |m: &Pose| {
        let (image, plane) = project(points_o, m);
        let now = sample(&moments(kind, &image), &plane, &norm, with_alpha);
        // Angles unwrapped around the nominal value.
        let vals: Vec<f64> = now
            .s
            .iter()
            .zip(&nominal.s)
            .zip(&nominal.angle)
            .map(|((x, x0), &ang)| if ang { x0 + wrap_angle(x - x0) } else { *x })
            .collect();
        DVector::from_vec(vals)
    };
    let fd = fd_rate(s, c_from_o, v, 1e-6);
    for (k, name) in nominal.names.iter().enumerate() {
        let row = nominal.l[k];
        let predicted: f64 = row.iter().zip(v.iter()).map(|(l, v)| l * v).sum();
        let scale: f64 = row.iter().zip(v.iter()).map(|(l, v)| (l * v).abs()).sum();
        let err = (predicted - fd[k]).abs() / scale.max(1e-300);
        assert!(err < 1e-6, "{kind:?} {name}: L v = {predicted:e}, fd = {:e}, rel. err {err:e}", fd[k]);
    }
    // The same through the common helper, with rows scaled to unit size.
    let scales: Vec<f64> =
        nominal.l.iter().map(|r| r.iter().fold(0.0_f64, |m, x| m.max(x.abs())).max(1e-300)).collect();
    let l = DMatrix::from_fn(nominal.l.len(), 6, |r, c| nominal.l[r][c] / scales[r]);
    let scaled = |m: &Pose| s(m).component_div(&DVector::from_vec(scales.clone()));
    assert_fd(&format!("{kind:?} moments"), scaled, &l, c_from_o, v, 1e-6);
}

/// The poses of these tests: nearer (0.6–1.5 m) and less off-axis (0.2 m) than [`pose_strategy`].
fn moments_pose_strategy() -> impl Strategy<Value = Pose> {
    pose_strategy_in(0.2, 0.6..1.5, 0.6)
}

/// A star-shaped (hence simple) polygon of 3–8 vertices in the object plane z = 0.
fn polygon_strategy() -> impl Strategy<Value = Vec<Vec3>> {
    (3usize..=8, prop::array::uniform2(-0.05..0.05f64))
        .prop_flat_map(|(n, o)| (prop::collection::vec((0.05..0.2f64, -0.4..0.4f64), n), Just(o)))
        .prop_map(|(rj, o)| {
            let n = rj.len() as f64;
            rj.iter()
                .enumerate()
                .map(|(k, (r, j))| {
                    let t = (k as f64 + j) * 2.0 * PI / n;
                    Vec3::new(o[0] + r * t.cos(), o[1] + r * t.sin(), 0.0)
                })
                .collect()
        })
}

fn point_set_strategy() -> impl Strategy<Value = Vec<Vec3>> {
    prop::collection::vec(prop::array::uniform2(-0.2..0.2f64), 3..=10)
        .prop_map(|v| v.iter().map(|p| Vec3::new(p[0], p[1], 0.0)).collect())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn fd_dense_polygons(c_from_o in moments_pose_strategy(), v in twist_strategy(1.0), poly in polygon_strategy()) {
        check_fd(MomentKind::Dense, &poly, &c_from_o, &v);
    }

    #[test]
    fn fd_discrete_point_sets(c_from_o in moments_pose_strategy(), v in twist_strategy(1.0),
                              pts in point_set_strategy()) {
        check_fd(MomentKind::Discrete, &pts, &c_from_o, &v);
    }

    #[test]
    fn either_vertex_order_any_pose(c_from_o in moments_pose_strategy(), poly in polygon_strategy()) {
        let (image, _) = project(&poly, &c_from_o);
        let mut rev = image.clone();
        rev.reverse();
        prop_assert_eq!(Moments::from_polygon(&image).unwrap(), Moments::from_polygon(&rev).unwrap());
    }
}

// ---------------------------------------------------------------------------------------------------
// (c) ViSP 3.5's records
// ---------------------------------------------------------------------------------------------------

/// `"21"` → (2, 1).
fn label(v: &Value) -> (usize, usize) {
    let s = v.as_str().expect("label");
    let d: Vec<usize> = s.chars().map(|c| c.to_digit(10).expect("digit") as usize).collect();
    (d[0], d[1])
}

struct Record {
    mo: Moments,
    plane: DepthPlane,
    norm: Normalization,
    reference: AlphaReference,
}

fn record(c: &Value) -> Record {
    let i = &c["inputs"];
    assert_eq!(i["object_type"], "DENSE_POLYGON");
    let poly: Vec<[f64; 2]> = i["polygon_xy"].as_array().unwrap().iter().map(|p| [num(&p[0]), num(&p[1])]).collect();
    let abc = nums(&i["plane_inv_depth_ABC"]);
    let mu3 = nums(&i["reference_mu3_30_21_12_03"]);
    Record {
        mo: Moments::from_polygon_xy(&poly).unwrap(),
        plane: DepthPlane::new(abc[0], abc[1], abc[2]).unwrap(),
        norm: Normalization::new(num(&i["desired_depth_Zstar"]), num(&i["reference_area"])).unwrap(),
        reference: AlphaReference::new([mu3[0], mu3[1], mu3[2], mu3[3]], num(&i["reference_alpha"])).unwrap(),
    }
}

fn labels() -> Vec<(usize, usize)> {
    let c = visp("moments_values")[0];
    c["ij_labels"].as_array().unwrap().iter().map(label).collect()
}

fn rows(l: &[nalgebra::SMatrix<f64, 1, 6>]) -> DMatrix<f64> {
    DMatrix::from_fn(l.len(), 6, |r, c| l[r][(0, c)])
}

/// [`check`] with the record's object, plane and normalization at hand, and `s` as a slice.
fn check_moments(tag: &str, mut f: impl FnMut(&Value, &Record) -> (Vec<f64>, DMatrix<f64>)) -> f64 {
    check(tag, |c| {
        let (s, l) = f(c, &record(c));
        (row(&s), l)
    })
}

#[test]
fn visp_moments_values() {
    let labels = labels();
    let mut worst: f64 = 0.0;
    let mut moved_by_pi = 0;
    for c in visp("moments_values") {
        let r = record(c);
        let id = &c["id"];
        let got: Vec<f64> = labels.iter().map(|&(i, j)| r.mo.m(i, j).unwrap()).collect();
        worst = worst.max(assert_close(&format!("#{id} m_ij"), &row(&got), &row(&nums(&c["m_ij"])), VISP_TOL));
        let got: Vec<f64> = labels.iter().map(|&(i, j)| r.mo.mu(i, j).unwrap()).collect();
        worst = worst.max(assert_close(&format!("#{id} mu_ij"), &row(&got), &row(&nums(&c["mu_ij"])), VISP_TOL));
        let an = r.mo.area_normalized(&r.norm);
        let xn = r.mo.centroid_normalized(&r.norm);
        let alpha = r.mo.alpha_with_reference(&r.reference);
        if (alpha - r.mo.alpha()).abs() > 1.0 {
            moved_by_pi += 1;
        }
        let got = [r.mo.area(), r.mo.centroid().x, r.mo.centroid().y, an, xn.x, xn.y, alpha];
        let want: Vec<f64> = ["area", "xg", "yg", "an", "xn", "yn", "alpha"].iter().map(|k| num(&c[*k])).collect();
        worst = worst.max(assert_close(&format!("#{id} values"), &row(&got), &row(&want), VISP_TOL));
        // The reference object, recomputed from its polygon, gives the record's reference numbers.
        let i = &c["inputs"];
        let poly: Vec<[f64; 2]> =
            i["reference_polygon_xy"].as_array().unwrap().iter().map(|p| [num(&p[0]), num(&p[1])]).collect();
        let reference = Moments::from_polygon_xy(&poly).unwrap();
        close("reference area", reference.area(), num(&i["reference_area"]), 1e-14);
        close("reference α", reference.alpha(), num(&i["reference_alpha"]), 1e-14);
        for (got, want) in reference.mu3().iter().zip(nums(&i["reference_mu3_30_21_12_03"])) {
            assert!((got - want).abs() < 1e-18, "reference μ3 {got:e} vs {want:e}");
        }
        let from_poly = AlphaReference::from_moments(&reference);
        assert_eq!(from_poly.is_symmetric(), r.reference.is_symmetric());
        assert!((r.mo.alpha_with_reference(&from_poly) - alpha).abs() < 1e-12);
    }
    println!("moments_values: max |Δ| = {worst:e} ({moved_by_pi} records with α moved by ±π)");
    assert!(moved_by_pi >= 1, "the ±π disambiguation was never exercised");
}

#[test]
fn visp_basic() {
    let labels = labels();
    check_moments("vpFeatureMomentBasic", |_, r| {
        let f: Vec<MomentBasic> =
            labels.iter().map(|&(i, j)| MomentBasic::new(&r.mo, i, j, &r.plane).unwrap()).collect();
        (f.iter().map(|f| f.s()).collect(), rows(&f.iter().map(|f| f.interaction()).collect::<Vec<_>>()))
    });
}

#[test]
fn visp_centered() {
    let labels = labels();
    check_moments("vpFeatureMomentCentered", |_, r| {
        let f: Vec<MomentCentered> =
            labels.iter().map(|&(i, j)| MomentCentered::new(&r.mo, i, j, &r.plane).unwrap()).collect();
        (f.iter().map(|f| f.s()).collect(), rows(&f.iter().map(|f| f.interaction()).collect::<Vec<_>>()))
    });
}

#[test]
fn visp_gravity_center() {
    check_moments("vpFeatureMomentGravityCenter", |_, r| {
        let f = MomentCentroid::new(&r.mo, &r.plane).unwrap();
        (f.s().as_slice().to_vec(), dm(&f.interaction()))
    });
}

#[test]
fn visp_area() {
    check_moments("vpFeatureMomentArea", |_, r| {
        let f = MomentArea::new(&r.mo, &r.plane).unwrap();
        (vec![f.s()], dm(&f.interaction()))
    });
}

#[test]
fn visp_area_normalized() {
    check_moments("vpFeatureMomentAreaNormalized", |_, r| {
        let f = MomentAreaNormalized::new(&r.mo, &r.plane, &r.norm).unwrap();
        (vec![f.s()], dm(&f.interaction()))
    });
}

#[test]
fn visp_alpha() {
    let mut moved_by_pi = 0;
    check_moments("vpFeatureMomentAlpha", |_, r| {
        let f = MomentAlpha::with_reference(&r.mo, &r.plane, &r.reference).unwrap();
        if (f.s() - r.mo.alpha()).abs() > 1.0 {
            moved_by_pi += 1;
        }
        (vec![f.s()], dm(&f.interaction()))
    });
    println!("vpFeatureMomentAlpha: {moved_by_pi} records with α moved by ±π");
}

/// ViSP's `∂xn/∂vx` is `−an·C − A·xn − B·yn`; the exact derivative has `−A·xn/2`: the record must differ
/// from ours by exactly `−A·xn/2` there, and match everywhere else.
#[test]
fn visp_gravity_center_normalized() {
    let mut worst_dev: f64 = 0.0;
    let mut largest_dev: f64 = 0.0;
    check_moments("vpFeatureMomentGravityCenterNormalized", |c, r| {
        let f = MomentCentroidNormalized::new(&r.mo, &r.plane, &r.norm).unwrap();
        let mut l = dm(&f.interaction());
        let visp_l = record_l(c);
        let deviation = -r.plane.a() * f.s().x / 2.0;
        let diff = visp_l[(0, 0)] - l[(0, 0)];
        assert!((diff - deviation).abs() <= 1e-12, "#{}: ViSP − ours = {diff:e}, −A·xn/2 = {deviation:e}", c["id"]);
        worst_dev = worst_dev.max((diff - deviation).abs());
        largest_dev = largest_dev.max(deviation.abs());
        l[(0, 0)] += deviation; // ViSP's value, to compare the rest
        (f.s().as_slice().to_vec(), l)
    });
    println!(
        "vpFeatureMomentGravityCenterNormalized: L[xn][vx] − ours = −A·xn/2 to {worst_dev:e} (|−A·xn/2| up to {largest_dev:e})"
    );
    assert!(largest_dev > 1e-3, "the records should exercise the deviation");
}

/// ViSP's closed form of `L_α` (`vpFeatureMomentAlpha`, after Tahri & Chaumette 2005), with its weights
/// `β`, `γ` on the ω columns.
fn visp_alpha_row(mo: &Moments, plane: &DepthPlane, beta: f64, gamma: f64) -> [f64; 6] {
    let mu = |i, j| mo.mu(i, j).unwrap();
    let (mu11, mu20, mu02, mu12, mu21, mu03, mu30) =
        (mu(1, 1), mu(2, 0), mu(0, 2), mu(1, 2), mu(2, 1), mu(0, 3), mu(3, 0));
    let (xg, yg) = (mo.centroid().x, mo.centroid().y);
    let (a, b) = (plane.a(), plane.b());
    let d = (mu20 - mu02) * (mu20 - mu02) + 4.0 * mu11 * mu11;
    let da = mu20 + mu02;
    let avx = mu11 * da * a / d + (da * mu02 + 0.5 * d - 0.5 * da * da) * b / d;
    let avy = (da * mu02 - 0.5 * d - 0.5 * da * da) * a / d - b * mu11 * da / d;
    let awx = (beta * (mu12 * (mu20 - mu02) + mu11 * (mu03 - mu21))
        + gamma * xg * (mu02 * (mu20 - mu02) - 2.0 * mu11 * mu11)
        + gamma * yg * mu11 * (mu20 + mu02))
        / d;
    let awy = (beta * (mu21 * (mu02 - mu20) + mu11 * (mu30 - mu12))
        + gamma * xg * mu11 * (mu20 + mu02)
        + gamma * yg * (mu20 * (mu02 - mu20) - 2.0 * mu11 * mu11))
        / d;
    [avx, avy, b * awx - a * awy, awx, awy, -1.0]
}

/// Dense objects: ViSP's `β = 5, γ = 1` closed form is ours. Point sets: the exact weights (ours, checked
/// by the finite differences above) are `β = 2, γ = 1`; ViSP 3.5 takes `β = 4, γ = 2`, twice the exact
/// `∂α/∂ωx` and `∂α/∂ωy` (no ViSP record covers point sets).
#[test]
fn alpha_closed_form_and_visp_discrete_weights() {
    let pts = [[0.05, -0.1], [0.3, -0.02], [0.27, 0.2], [0.12, 0.31], [-0.08, 0.1], [0.0, 0.0]];
    let dense = Moments::from_polygon_xy(&pts).unwrap();
    let discrete = Moments::from_points_xy(&pts).unwrap();
    for plane in [DepthPlane::new(0.3, -0.2, 1.5).unwrap(), DepthPlane::new(-1.1, 0.4, 2.2).unwrap()] {
        for (mo, beta, gamma) in [(&dense, 5.0, 1.0), (&discrete, 2.0, 1.0)] {
            let l = MomentAlpha::new(mo, &plane).unwrap().interaction();
            let closed = visp_alpha_row(mo, &plane, beta, gamma);
            for (c, want) in closed.iter().enumerate() {
                close(&format!("{:?} L_α[{c}]", mo.kind()), l[(0, c)], *want, 1e-12);
            }
        }
        let l = MomentAlpha::new(&discrete, &plane).unwrap().interaction();
        let visp = visp_alpha_row(&discrete, &plane, 4.0, 2.0);
        close("ViSP discrete ∂α/∂ωx", visp[3], 2.0 * l[(0, 3)], 1e-12);
        close("ViSP discrete ∂α/∂ωy", visp[4], 2.0 * l[(0, 4)], 1e-12);
    }
}

#[test]
fn moments_to_a_lower_order_agree_and_refuse_what_they_cannot_give() {
    let quad = [[-0.2, -0.1], [0.25, -0.2], [0.2, 0.2], [-0.15, 0.15]];
    let full = Moments::from_polygon_xy(&quad).unwrap();
    let three = Moments::from_polygon_xy_to_order(&quad, 3).unwrap();
    assert_eq!(three.order(), 3);
    for i in 0..=3 {
        for j in 0..=3 - i {
            assert_eq!(three.m(i, j), full.m(i, j), "m{i}{j}");
            assert_eq!(three.mu(i, j), full.mu(i, j), "mu{i}{j}");
        }
    }
    assert_eq!(three.m(4, 0), None);
    let plane = DepthPlane::new(0.1, -0.05, 1.8).unwrap();
    assert_eq!(
        MomentAlpha::new(&three, &plane).unwrap().interaction(),
        MomentAlpha::new(&full, &plane).unwrap().interaction()
    );
    assert_eq!(
        MomentArea::new(&three, &plane).unwrap().interaction(),
        MomentArea::new(&full, &plane).unwrap().interaction()
    );
    assert!(MomentBasic::new(&three, 3, 0, &plane).is_err(), "m30's interaction needs order 4");
    let two = Moments::from_polygon_xy_to_order(&quad, 2).unwrap();
    let err = MomentAlpha::new(&two, &plane).unwrap_err();
    assert!(err.to_string().contains("higher order"), "{err}");
    assert!(Moments::from_polygon_xy_to_order(&quad, 0).is_err());
    assert!(Moments::from_polygon_xy_to_order(&quad, 7).is_err());
}
