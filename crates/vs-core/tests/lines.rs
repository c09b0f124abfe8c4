//! Lines (ρ, θ), segments (plain and normalized) and cylinder limbs: closed forms, finite differences of
//! the 3-D geometry under camera motion, and ViSP 3.5's records (vpFeatureLine, vpFeatureSegment,
//! vpFeatureSegment_normalized) to 1e-9.

mod common;
use common::*;
use nalgebra::Point3;
use proptest::prelude::*;
use vs_core::Error;
use vs_core::features::cylinder::Cylinder;
use vs_core::features::line::{Line, canonical_planes};
use vs_core::features::segment::{NormalizedSegment, Segment};
use vs_core::features::{Feature, Select};
use vs_core::math::{Pose, Vec3, Vec6};
use vs_core::stack::Stack;

const FD_TOL: f64 = 1e-7;

// ---------------------------------------------------------------------------------------------------------
// Closed forms.

#[test]
fn line_closed_form() {
    // The 3-D line X = 0.2, Z = 1 (along Y): image x = 0.2; plane of 1/Z: 0.2 X + Z = 1.04.
    let l = Line::from_planes(&[1.0, 0.0, 0.0, -0.2], &[0.0, 0.0, 1.0, -1.0]).unwrap();
    assert!(close(l.rho(), 0.2) && l.theta() == 0.0);
    let abc = l.plane_inv_depth();
    assert!(close(abc.x, 0.2 / 1.04) && abc.y.abs() < 1e-15 && close(abc.z, 1.0 / 1.04));
    // λρ = −Aρ − C = −1, λθ = B = 0.
    let want = [[-1.0, 0.0, 0.2, 0.0, -1.04, 0.0], [0.0, 0.0, 0.0, -0.2, 0.0, -1.0]];
    let got = l.interaction();
    for (i, r) in want.iter().enumerate() {
        for (j, &w) in r.iter().enumerate() {
            assert!((got[(i, j)] - w).abs() < 1e-15, "L[{i},{j}] = {} ≠ {w}", got[(i, j)]);
        }
    }
    // Same from the Chaumette-form constructor and from ViSP's plane form.
    let l2 = Line::new(0.2, 0.0, 0.2 / 1.04, 0.0, 1.0 / 1.04).unwrap();
    assert!((dm(&l2.interaction()) - dm(&got)).amax() < 1e-15);
    let l3 = Line::from_plane(0.2, 0.0, &[0.2, 0.0, 1.0, -1.04]).unwrap();
    assert!((dm(&l3.interaction()) - dm(&got)).amax() < 1e-15);
    // Canonical planes: P1 through the centre with unit normal, P2 ⟂ P1, unit, D2 < 0.
    let [p1, p2] = canonical_planes(&[1.0, 0.0, 0.0, -0.2], &[0.0, 0.0, 1.0, -1.0]).unwrap();
    let (n1, n2) = (Vec3::new(p1[0], p1[1], p1[2]), Vec3::new(p2[0], p2[1], p2[2]));
    assert!(p1[3] == 0.0 && close(n1.norm(), 1.0) && close(n2.norm(), 1.0) && n1.dot(&n2).abs() < 1e-15);
    assert!(close(p2[3], -1.04 / 1.04f64.sqrt()));
}

#[test]
fn line_errors_and_wrapping() {
    let nan = f64::NAN;
    assert!(matches!(Line::new(nan, 0.0, 0.0, 0.0, 1.0), Err(Error::NonFinite { .. })));
    assert!(matches!(Line::new(0.1, 0.0, f64::INFINITY, 0.0, 1.0), Err(Error::NonFinite { .. })));
    // A plane through the optical centre cannot give 1/Z.
    assert!(matches!(Line::from_plane(0.1, 0.3, &[1.0, 2.0, 3.0, 0.0]), Err(Error::Degenerate { .. })));
    assert!(matches!(Line::from_plane(0.1, 0.3, &[1.0, 2.0, 3.0, 1e-7]), Err(Error::Degenerate { .. })));
    assert!(matches!(Line::from_plane(0.1, 0.3, &[0.0, 0.0, 0.0, 1.0]), Err(Error::Degenerate { .. })));
    // Parallel planes, a line through the optical centre, a line in Z = 0 (image at infinity).
    let par = Line::from_planes(&[0.0, 0.0, 1.0, -1.0], &[0.0, 0.0, 2.0, -3.0]);
    assert!(matches!(par, Err(Error::Degenerate { .. })), "{par:?}");
    let through = Line::from_planes(&[1.0, 0.0, 0.0, 0.0], &[0.0, 1.0, 0.0, 0.0]);
    assert!(matches!(through, Err(Error::Degenerate { .. })), "{through:?}");
    let at_infinity = Line::from_planes(&[0.0, 0.0, 1.0, 0.0], &[0.0, 1.0, 0.0, -1.0]);
    assert!(matches!(at_infinity, Err(Error::Degenerate { .. })), "{at_infinity:?}");
    assert!(matches!(Line::from_planes(&[nan, 0.0, 1.0, 0.0], &[0.0, 1.0, 0.0, -1.0]), Err(Error::NonFinite { .. })));
    // Huge but finite inputs: an overflowing L is refused rather than returned.
    assert!(Line::new(1e200, 0.3, 1e200, 1e200, 1e200).is_err());

    // θ error wrapped to (−π, π], directly and in a stack.
    let pi = core::f64::consts::PI;
    let cur = Line::new(0.1, pi - 0.01, 0.0, 0.0, 1.0).unwrap();
    let des = Line::new(0.1, -pi + 0.01, 0.0, 0.0, 1.0).unwrap();
    assert!((cur.error(&des)[1] + 0.02).abs() < 1e-12);
    assert!(cur.is_angle(1) && !cur.is_angle(0));
    let mut stack = Stack::<4>::new();
    stack.push(&cur, &des, Select::ALL).unwrap();
    assert!((stack.error()[1] + 0.02).abs() < 1e-12);
}

#[test]
fn segment_closed_form() {
    // Horizontal segment at equal depths: λ1 = 0, λ2 = 1/Z.
    let s = Segment::new(0.1, 0.0, 1.0, -0.1, 0.0, 1.0).unwrap();
    assert_eq!(s.s().as_slice(), &[0.0, 0.0, 0.2, 0.0]);
    let want = [
        [-1.0, 0.0, 0.0, 0.0, -1.01, 0.0],
        [0.0, -1.0, 0.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 0.2, 0.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, 0.0, 0.0, -1.0],
    ];
    let got = s.interaction();
    for (i, r) in want.iter().enumerate() {
        for (j, &w) in r.iter().enumerate() {
            assert!((got[(i, j)] - w).abs() < 1e-15, "L[{i},{j}] = {} ≠ {w}", got[(i, j)]);
        }
    }
    // α goes from point 2 to point 1.
    let s = Segment::new(0.0, 0.1, 1.0, 0.0, -0.1, 2.0).unwrap();
    assert!(close(s.alpha(), core::f64::consts::FRAC_PI_2));
    let n = NormalizedSegment::from_segment(&s).unwrap();
    assert!(close(n.s()[2], 5.0) && n.s()[0] == 0.0);
    // Errors.
    assert!(matches!(Segment::new(0.1, 0.1, 1.0, 0.1, 0.1, 2.0), Err(Error::Degenerate { .. })));
    assert!(matches!(Segment::new(0.1, 0.1, -1.0, 0.2, 0.1, 2.0), Err(Error::NonPositiveDepth { .. })));
    assert!(matches!(Segment::new(f64::NAN, 0.1, 1.0, 0.2, 0.1, 2.0), Err(Error::NonFinite { .. })));
    let pi = core::f64::consts::PI;
    let a = Segment::new(-0.1, 0.001, 1.0, 0.1, 0.0, 1.0).unwrap(); // α ≈ π
    let b = Segment::new(-0.1, -0.001, 1.0, 0.1, 0.0, 1.0).unwrap(); // α ≈ −π
    assert!(a.alpha() > pi - 0.01 && b.alpha() < -pi + 0.01);
    assert!(a.error(&b)[3].abs() < 0.011);
}

/// A plane `1/Z = A x + B y + C` that is `≤ 0` all along the image line puts the 3-D line behind the camera
/// (or at infinity): refused, naming the plane in the form the caller gave (they used to give features).
#[test]
fn lines_behind_the_camera_are_refused() {
    let behind = |r: Result<Line, Error>| match r {
        Err(Error::Degenerate { input, why }) if why.contains("behind the camera") => input,
        other => panic!("expected a behind-the-camera error, got {other:?}"),
    };
    // A = B = 0: 1/Z = C everywhere; C < 0 is behind, C = 0 at infinity.
    assert_eq!(behind(Line::new(0.1, 0.3, 0.0, 0.0, -1.0)), "line plane (A, B, C) of 1/Z = Ax + By + C");
    behind(Line::new(0.1, 0.3, 0.0, 0.0, 0.0));
    // A tilt of 1e-12 brings the line in front only beyond 1e12 from its foot: still behind.
    behind(Line::new(0.1, 0.3, 1e-12, -1e-12, -1.0));
    // The plane of the line x = 0.2 at Z = −1, in ViSP's form Z + 1 = 0, and as two planes.
    assert_eq!(behind(Line::from_plane(-0.2, 0.0, &[0.0, 0.0, 1.0, 1.0])), "line plane (A, B, C, D)");
    assert_eq!(behind(Line::from_planes(&[1.0, 0.0, 0.0, -0.2], &[0.0, 0.0, 1.0, 1.0])), "3-D line (two planes)");
    // A line that crosses Z = 0 is in front on one side: its image is that half's, and it is kept. The
    // line y = 0.1 on 1/Z = x − 0.5 is in front for x > 0.5; the 3-D line (t, 0.1, t) for t > 0.
    assert!(Line::new(0.1, core::f64::consts::FRAC_PI_2, 1.0, 0.0, -0.5).is_ok());
    assert!(Line::from_planes(&[0.0, 1.0, 0.0, -0.1], &[1.0, 0.0, -1.0, 0.0]).is_ok());
    // In front, fronto-parallel.
    assert!(Line::new(0.1, 0.3, 0.0, 0.0, 1.0).is_ok());
}

/// A cylinder whose limb (a generator along which the viewing rays are tangent) has `Z ≤ 0` all along has
/// no image there: refused, naming the cylinder.
#[test]
fn cylinder_limbs_behind_the_camera_are_refused() {
    let behind = |r: Result<Cylinder, Error>| matches!(r, Err(Error::Degenerate { input: "cylinder", why }) if why.contains("behind the camera"));
    // The axis parallel to the image plane at Z = −1: both limbs behind.
    assert!(behind(Cylinder::new(&Vec3::new(0.0, 0.0, -1.0), &Vec3::y(), 0.1)));
    // The axis in front (Z = 0.1) but the camera beside the surface: one tangent generator is behind.
    assert!(behind(Cylinder::new(&Vec3::new(0.3, 0.0, 0.1), &Vec3::y(), 0.2)));
    // Tilted towards the camera, the limbs cross Z = 0 and the half in front is seen.
    assert!(Cylinder::new(&Vec3::new(0.0, 0.0, -1.0), &Vec3::new(0.0, 1.0, 1.0), 0.1).is_ok());
    assert!(Cylinder::new(&Vec3::new(0.0, 0.0, 1.0), &Vec3::y(), 0.1).is_ok());
}

#[test]
fn cylinder_closed_form() {
    // Vertical cylinder, axis through (0, 0, 1), R = 0.1: limbs x = ±R/√(Z² − R²), plane of the limbs Z = 0.99.
    let c = Cylinder::new(&Vec3::new(0.0, 0.0, 1.0), &Vec3::new(0.0, 2.0, 0.0), 0.1).unwrap();
    let x = 0.1 / 0.99f64.sqrt();
    let [l1, l2] = c.limbs();
    for l in [l1, l2] {
        // x cos θ + y sin θ = ρ with θ ∈ {0, π}: the image line is x = ρ cos θ.
        assert!(l.theta().sin().abs() < 1e-15);
        assert!(close((l.rho() * l.theta().cos()).abs(), x));
        let abc = l.plane_inv_depth();
        assert!(abc.x.abs() < 1e-15 && abc.y.abs() < 1e-15 && close(abc.z, 1.0 / 0.99));
    }
    assert!(close(l1.rho() * l1.theta().cos(), -l2.rho() * l2.theta().cos()));
    // Approaching (vz = 1) widens the limbs: |ẋ| = R Z/(Z² − R²)^{3/2}.
    let v = Vec6::new(0.0, 0.0, 1.0, 0.0, 0.0, 0.0);
    let rate = c.interaction() * v;
    let want = 0.1 / 0.99f64.powf(1.5);
    assert!(close(rate[0].abs(), want) && close(rate[2].abs(), want), "{rate}");
    assert!(c.is_angle(1) && c.is_angle(3) && !c.is_angle(0) && !c.is_angle(2));
    // Camera inside, zero radius, zero direction.
    assert!(matches!(Cylinder::new(&Vec3::new(0.0, 0.0, 0.05), &Vec3::y(), 0.1), Err(Error::Degenerate { .. })));
    assert!(matches!(Cylinder::new(&Vec3::new(0.0, 0.0, 1.0), &Vec3::y(), 0.0), Err(Error::OutOfRange { .. })));
    assert!(matches!(Cylinder::new(&Vec3::new(0.0, 0.0, 1.0), &Vec3::zeros(), 0.1), Err(Error::Degenerate { .. })));
}

// ---------------------------------------------------------------------------------------------------------
// ViSP 3.5's records.

#[test]
fn visp_line() {
    let mut worst_planes: f64 = 0.0;
    let worst = check("vpFeatureLine", |c| {
        let p = nums(&c["inputs"]["planes_input_A1B1C1D1A2B2C2D2"]);
        let (p1, p2) = ([p[0], p[1], p[2], p[3]], [p[4], p[5], p[6], p[7]]);
        let [q1, q2] = canonical_planes(&p1, &p2).unwrap();
        let canon: Vec<f64> = q1.iter().chain(q2.iter()).copied().collect();
        let want = nums(&c["inputs"]["planes_visp_canonical_cP"]);
        let d = assert_close("canonical planes", &row(&canon), &row(&want), VISP_TOL);
        worst_planes = worst_planes.max(d);
        // The plane used is ViSP's "ABCD" (as 1/Z = −(A x + B y + C)/D).
        let abcd = nums(&c["inputs"]["ABCD"]);
        let l = Line::from_planes(&p1, &p2).unwrap();
        let want_abc = Vec3::new(-abcd[0] / abcd[3], -abcd[1] / abcd[3], -abcd[2] / abcd[3]);
        assert!((l.plane_inv_depth() - want_abc).amax() < 1e-12);
        (dm(&l.s().transpose()), dm(&l.interaction()))
    });
    println!("vpFeatureLine canonical planes: max |Δ| = {worst_planes:e}");
    assert!(worst <= VISP_TOL);
}

#[test]
fn visp_segment() {
    for (tag, normalized) in [("vpFeatureSegment", false), ("vpFeatureSegment_normalized", true)] {
        check(tag, |c| {
            let i = &c["inputs"];
            assert_eq!(i["normalized"].as_bool(), Some(normalized));
            let (x1, y1, z1, x2, y2, z2) =
                (num(&i["x1"]), num(&i["y1"]), num(&i["Z1"]), num(&i["x2"]), num(&i["y2"]), num(&i["Z2"]));
            if normalized {
                let s = NormalizedSegment::new(x1, y1, z1, x2, y2, z2).unwrap();
                (dm(&s.s().transpose()), dm(&s.interaction()))
            } else {
                let s = Segment::new(x1, y1, z1, x2, y2, z2).unwrap();
                (dm(&s.s().transpose()), dm(&s.interaction()))
            }
        });
    }
}

// ---------------------------------------------------------------------------------------------------------
// Finite differences of the 3-D geometry.

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn line_fd(c_from_o in pose_strategy(), v in twist_strategy(1.0), p in vec_strategy(0.2), u in dir_strategy(0.2)) {
        let (p1, p2) = line_planes(&p, &u);
        let line_at = |m: &Pose| Line::from_planes(&plane_to_camera(m, &p1), &plane_to_camera(m, &p2));
        let l = line_at(&c_from_o);
        prop_assume!(l.is_ok());
        let l = l.unwrap();
        // Keep away from the optical centre (ill-conditioned 1/D).
        let [_, q2] = canonical_planes(&plane_to_camera(&c_from_o, &p1), &plane_to_camera(&c_from_o, &p2)).unwrap();
        prop_assume!(q2[3].abs() > 0.05 && l.rho().abs() < 5.0);
        let s = |m: &Pose| dv(&line_at(m).unwrap().s());
        assert_fd_wrapped("line", s, &[1], &dm(&l.interaction()), &c_from_o, &v, FD_TOL);
    }

    #[test]
    fn segment_fd(c_from_o in pose_strategy(), v in twist_strategy(1.0), p1 in vec_strategy(0.2),
                  p2 in vec_strategy(0.2)) {
        prop_assume!((p1 - p2).norm() > 0.05);
        let ends = |m: &Pose| ((m * Point3::from(p1)).coords, (m * Point3::from(p2)).coords);
        let (a, b) = ends(&c_from_o);
        let seg = Segment::from_camera_points(&a, &b).unwrap();
        prop_assume!(seg.length() > 0.02);
        let s = |m: &Pose| { let (a, b) = ends(m); dv(&Segment::from_camera_points(&a, &b).unwrap().s()) };
        assert_fd_wrapped("segment", s, &[3], &dm(&seg.interaction()), &c_from_o, &v, FD_TOL);
        let nseg = NormalizedSegment::from_segment(&seg).unwrap();
        let sn = |m: &Pose| { let (a, b) = ends(m); dv(&NormalizedSegment::from_camera_points(&a, &b).unwrap().s()) };
        assert_fd_wrapped("normalized segment", sn, &[3], &dm(&nseg.interaction()), &c_from_o, &v, FD_TOL);
    }

    #[test]
    fn cylinder_fd(c_from_o in pose_strategy(), v in twist_strategy(1.0), p in vec_strategy(0.2),
                   u in dir_strategy(0.2), r in 0.03..0.15f64) {
        let cyl_at = |m: &Pose| Cylinder::new(&(m * Point3::from(p)).coords, &(m.rotation * u), r);
        let cyl = cyl_at(&c_from_o);
        prop_assume!(cyl.is_ok());
        let cyl = cyl.unwrap();
        // Camera well outside the cylinder and limbs well inside the image.
        let pc = (c_from_o * Point3::from(p)).coords;
        let uc = (c_from_o.rotation * u).normalize();
        prop_assume!((pc - uc * uc.dot(&pc)).norm() > r + 0.1);
        prop_assume!(cyl.s()[0].abs() < 5.0 && cyl.s()[2].abs() < 5.0);
        let s = |m: &Pose| dv(&cyl_at(m).unwrap().s());
        assert_fd_wrapped("cylinder", s, &[1, 3], &dm(&cyl.interaction()), &c_from_o, &v, FD_TOL);
        // Each limb's own matrix is the corresponding block.
        let [l1, l2] = cyl.limbs();
        prop_assert!((dm(&l1.interaction()) - dm(&cyl.interaction()).rows(0, 2)).amax() == 0.0);
        prop_assert!((dm(&l2.interaction()) - dm(&cyl.interaction()).rows(2, 2)).amax() == 0.0);
    }
}
