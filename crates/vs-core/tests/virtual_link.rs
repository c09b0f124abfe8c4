//! Virtual links: `Ker L_s`, its class and its name, on the chapter's examples — the sphere seen as an ellipse
//! (pivot ball, [6.88]–[6.89]) and four range sensors on a plane (planar rest, [6.106]) — and on every other
//! row of the table.

use vs_core::Error;
use vs_core::features::Select;
use vs_core::features::ellipse::Ellipse;
use vs_core::features::line::Line;
use vs_core::features::point::Point;
use vs_core::features::pose3d::{Point3d, ThetaU, Translation};
use vs_core::features::range::Range;
use vs_core::math::{Interaction, Pose, Vec3, Vec6, pose_from_parts};
use vs_core::se3::exp_se3;
use vs_core::stack::Stack;
use vs_core::theta_u::{RotationKind, rotation};
use vs_core::virtual_link::{LinkKind, VirtualLink};

fn twist(v: Vec3, w: Vec3) -> Vec6 {
    Vec6::new(v.x, v.y, v.z, w.x, w.y, w.z)
}

/// The ellipse of the sphere of centre `o_c` (in the camera frame) and radius `r`.
fn sphere(o_c: &Vec3, r: f64) -> Ellipse {
    Ellipse::from_sphere(o_c, r).unwrap()
}

#[test]
fn pivot_ball_sphere_kernel_is_the_rotations_about_its_centre() {
    // [6.88]–[6.89]: the sphere centred on the optical axis first, then anywhere in front of the camera.
    for centre in [Vec3::new(0.0, 0.0, 1.0), Vec3::new(0.12, -0.07, 0.8), Vec3::new(-0.3, 0.2, 1.5)] {
        let e = sphere(&centre, 0.1);
        let l = e.interaction();
        let link = VirtualLink::of(&l).unwrap();
        println!(
            "sphere at {:?}: class {} ({}), σ = {:?}",
            centre.as_slice(),
            link.class(),
            link.name(),
            link.singular_values()
        );
        assert_eq!(link.class(), 3);
        assert_eq!(link.rank(), 3);
        assert_eq!(link.kind(), LinkKind::PivotBall);
        assert_eq!((link.translations(), link.rotations()), (0, 3));
        let c = link.rotation_centre().expect("a centre of rotation");
        assert!((c - centre).norm() < 1e-9, "centre {c:?} vs {centre:?}");
        // The kernel is exactly {(X0 × ω, ω)}: a rotation about the centre moves the camera origin with
        // v = ω × (0 − X0) = X0 × ω. For X0 = (0, 0, Z0) that is (0, Z0, 0, 1, 0, 0), (−Z0, 0, 0, 0, 1, 0),
        // (0, 0, 0, 0, 0, 1) [6.89].
        for w in [Vec3::x(), Vec3::y(), Vec3::z()] {
            let k = twist(centre.cross(&w), w);
            assert!((l * k).norm() < 1e-12 * k.norm(), "L k = {:?}", (l * k).as_slice());
            assert!(link.contains(&k, 1e-9));
        }
        // …and nothing else: a translation is not free.
        assert!(!link.contains(&Vec6::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.0), 1e-3));
        // Moving along a kernel twist leaves the image unchanged to second order.
        let c_from_o = pose_from_parts(&centre, &rotation(&Vec3::zeros()));
        let k = link.kernel().column(1).into_owned();
        for h in [1e-3, 1e-4] {
            let moved: Pose = exp_se3(&k, h).inverse() * c_from_o;
            let ds = (sphere(&moved.translation.vector, 0.1).s() - e.s()).norm();
            assert!(ds < 10.0 * h * h, "|Δs| = {ds:e} for h = {h}");
        }
    }
}

#[test]
fn planar_rest_four_range_sensors() {
    // [6.106]: four range sensors parallel to the optical axis, at (±a, ±a, 0), facing a plane. The readings
    // fix the distance to the plane and its two tilts: the camera may slide on the plane and turn about
    // its normal.
    let a = 0.1;
    let origins = [Vec3::new(a, a, 0.0), Vec3::new(-a, a, 0.0), Vec3::new(-a, -a, 0.0), Vec3::new(a, -a, 0.0)];
    let axis = Vec3::z();
    for normal in [Vec3::new(0.0, 0.0, -1.0), Vec3::new(0.2, -0.1, -1.0).normalize()] {
        // The plane n·X = c through (0, 0, 0.8).
        let c = normal.dot(&Vec3::new(0.0, 0.0, 0.8));
        let mut stack = Stack::<4>::new();
        for o in &origins {
            let d = (c - normal.dot(o)) / normal.dot(&axis);
            let r = Range::new(d, o, &axis, &normal).unwrap();
            stack.push(&r, &Range::desired(0.8).unwrap(), Select::ALL).unwrap();
        }
        let link = VirtualLink::from_stack(&stack).unwrap();
        println!("4 range sensors, normal {:?}: class {} ({})", normal.as_slice(), link.class(), link.name());
        assert_eq!(link.class(), 3);
        assert_eq!(link.kind(), LinkKind::PlanarRest);
        assert_eq!((link.translations(), link.rotations()), (2, 1));
        // The free translations span the plane: both orthogonal to n.
        let t = link.translation_directions();
        assert_eq!(t.ncols(), 2);
        for j in 0..2 {
            assert!(t.column(j).dot(&normal).abs() < 1e-9);
        }
        // The free rotation is about the normal.
        let axis = link.screw_axis(0).unwrap();
        assert!(axis.direction.cross(&normal).norm() < 1e-9, "rotation axis {:?}", axis.direction);
        // The chapter's kernel for a plane facing the camera: (vx, vy, ωz).
        if normal.x == 0.0 {
            for k in [Vec6::x(), Vec6::y(), Vec6::new(0.0, 0.0, 0.0, 0.0, 0.0, 1.0)] {
                assert!(link.contains(&k, 1e-12));
            }
        }
        // v_z and the two tilts are constrained.
        for k in [Vec6::z(), Vec6::new(0.0, 0.0, 0.0, 1.0, 0.0, 0.0), Vec6::new(0.0, 0.0, 0.0, 0.0, 1.0, 0.0)] {
            assert!(!link.contains(&k, 1e-3));
        }
    }
}

#[test]
fn the_rest_of_the_table() {
    let tu0 = ThetaU::zero(RotationKind::CdRc);
    let t_on_axis = Translation::c_t_o(&pose_from_parts(&Vec3::new(0.0, 0.0, 0.7), &rotation(&Vec3::zeros())));
    let t_star = Translation::desired(&Vec3::new(0.0, 0.0, 0.5), t_on_axis.kind()).unwrap();

    // Rigid: four points.
    let mut s8 = Stack::<8>::new();
    for (x, y) in [(-0.1, -0.1), (0.1, -0.1), (0.1, 0.1), (-0.1, 0.12)] {
        let p = Point::new(x, y, 0.7).unwrap();
        s8.push(&p, &p, Select::ALL).unwrap();
    }
    let link = VirtualLink::from_stack(&s8).unwrap();
    assert_eq!((link.class(), link.kind()), (0, LinkKind::Rigid));

    // Annular linear: one image point — the camera may move along the ray and turn about the 3-D point.
    let p = Point::new(0.1, -0.2, 0.8).unwrap();
    let link = VirtualLink::of(&p.interaction()).unwrap();
    assert_eq!((link.class(), link.kind()), (4, LinkKind::AnnularLinear));
    let ray = Vec3::new(0.1, -0.2, 1.0).normalize();
    assert!(link.translation_directions().column(0).cross(&ray).norm() < 1e-9);
    // The centre found is the point of the ray closest to the origin: the origin itself (any point of the
    // ray is a centre modulo the free translation along it).
    let c = link.rotation_centre().unwrap();
    assert!(c.cross(&ray).norm() < 1e-9, "centre {c:?} not on the ray");

    // Rectilinear: an image line (two translations in the interpretation plane, two rotations).
    let line = Line::from_planes(&[1.0, 0.0, 0.0, -0.2], &[0.0, 0.0, 1.0, -1.0]).unwrap();
    let link = VirtualLink::of(&line.interaction()).unwrap();
    assert_eq!((link.class(), link.kind()), (4, LinkKind::Rectilinear));

    // Punctual: one range sensor (slide on the surface, turn about the point touched).
    let r = Range::along_optical_axis(0.6, &Vec3::new(0.0, 0.0, -1.0)).unwrap();
    let link = VirtualLink::of(&r.interaction()).unwrap();
    assert_eq!((link.class(), link.kind()), (5, LinkKind::Punctual));
    // Modulo the free translations in the tangent plane, any point of the normal through the point touched
    // is a centre: the one closest to the origin is on the optical axis.
    let c = link.rotation_centre().unwrap();
    assert!(c.cross(&Vec3::z()).norm() < 1e-9, "centre {c:?} not on the normal through the point touched");

    // Pivot ball again from 3-D data: the object origin c t_o.
    let link = VirtualLink::of(&t_on_axis.interaction()).unwrap();
    assert_eq!(link.kind(), LinkKind::PivotBall);
    assert!((link.rotation_centre().unwrap() - Vec3::new(0.0, 0.0, 0.7)).norm() < 1e-12);

    // Prismatic: c t_o (x, y) and θu: only v_z is free.
    let mut s5 = Stack::<5>::new();
    s5.push(&t_on_axis, &t_star, Select::components(&[0, 1])).unwrap();
    s5.push(&tu0, &tu0, Select::ALL).unwrap();
    let link = VirtualLink::from_stack(&s5).unwrap();
    assert_eq!((link.class(), link.kind()), (1, LinkKind::Prismatic));
    assert!(link.contains(&Vec6::z(), 1e-12));

    // Sliding pivot: c t_o (x, y) and θu (x, y): v_z and ω_z.
    let mut s4 = Stack::<4>::new();
    s4.push(&t_on_axis, &t_star, Select::components(&[0, 1])).unwrap();
    s4.push(&tu0, &tu0, Select::components(&[0, 1])).unwrap();
    let link = VirtualLink::from_stack(&s4).unwrap();
    assert_eq!((link.class(), link.kind()), (2, LinkKind::SlidingPivot));
    let axis = link.screw_axis(0).unwrap();
    assert!(axis.direction.cross(&Vec3::z()).norm() < 1e-12 && axis.point.norm() < 1e-12);

    // Rotoid: two 3-D points — only the rotation about the line through them is free.
    let (p1, p2) = (Vec3::new(0.1, 0.0, 0.6), Vec3::new(0.1, 0.3, 0.9));
    let mut s6 = Stack::<6>::new();
    for q in [p1, p2] {
        let f = Point3d::new(&q).unwrap();
        s6.push(&f, &f, Select::ALL).unwrap();
    }
    let link = VirtualLink::from_stack(&s6).unwrap();
    assert_eq!((link.class(), link.kind()), (1, LinkKind::Rotoid));
    let axis = link.screw_axis(0).unwrap();
    let d = (p2 - p1).normalize();
    assert!(axis.direction.cross(&d).norm() < 1e-9);
    assert!((axis.point - p1).cross(&d).norm() < 1e-9, "axis point {:?} not on the line", axis.point);
    assert!(axis.pitch.abs() < 1e-9);

    // Helical: a hand-made L whose kernel is the screw (0, 0, h, 0, 0, 1).
    let h = 0.05;
    let mut l = Interaction::<5>::zeros();
    for (i, j) in [(0, 0), (1, 1), (2, 3), (3, 4)] {
        l[(i, j)] = 1.0;
    }
    l[(4, 2)] = 1.0;
    l[(4, 5)] = -h;
    let link = VirtualLink::of(&l).unwrap();
    assert_eq!((link.class(), link.kind()), (1, LinkKind::Helical));
    assert!((link.screw_axis(0).unwrap().pitch.abs() - h).abs() < 1e-12);

    // θu alone: the three translations, a link the table does not name.
    let link =
        VirtualLink::of(&ThetaU::from_theta_u(&Vec3::new(0.1, 0.2, -0.3), RotationKind::CdRc).unwrap().interaction())
            .unwrap();
    assert_eq!(link.kind(), LinkKind::Other { translations: 3, rotations: 0 });
    assert!(link.rotation_centre().is_none() && link.screw_axis(0).is_none());

    // Free: no constraint.
    let link = VirtualLink::of(&Interaction::<2>::zeros()).unwrap();
    assert_eq!((link.class(), link.kind(), link.name()), (6, LinkKind::Free, "free"));
}

#[test]
fn bad_input_is_a_typed_error() {
    let mut l = Interaction::<2>::zeros();
    l[(1, 3)] = f64::NAN;
    assert!(matches!(VirtualLink::of(&l), Err(Error::NonFinite { .. })));
    assert!(matches!(VirtualLink::with_tolerance(&Interaction::<2>::zeros(), 1.5), Err(Error::OutOfRange { .. })));
    assert!(matches!(VirtualLink::from_stack(&Stack::<4>::new()), Err(Error::EmptyStack)));
}
