//! Proves that the per-iteration calls of every feature allocate nothing: a counting global allocator
//! counts the heap calls made by this thread while the calls run.

mod counting_alloc;
use counting_alloc::allocations;

use nalgebra::{SMatrix, SVector};
use std::hint::black_box;
use vs_core::features::affine::Affine;
use vs_core::features::cylinder::Cylinder;
use vs_core::features::ellipse::Ellipse;
use vs_core::features::generic::Generic;
use vs_core::features::line::Line;
use vs_core::features::moments::{
    DepthPlane, MomentAlpha, MomentArea, MomentAreaNormalized, MomentBasic, MomentCentered, MomentCentroid,
    MomentCentroidNormalized, Moments, Normalization,
};
use vs_core::features::point::{PixelPoint, Point};
use vs_core::features::polar::PointPolar;
use vs_core::features::pose3d::{LogDepth, Plane, Point3d, ThetaU, Translation};
use vs_core::features::range::Range;
use vs_core::features::segment::{NormalizedSegment, Segment};
use vs_core::features::vanishing::VanishingPoint;
use vs_core::features::{Feature, Select};
use vs_core::intrinsics::Intrinsics;
use vs_core::math::{Pose, Vec3, Vec6};
use vs_core::se3::{exp_se3, log_se3};
use vs_core::stack::Stack;
use vs_core::theta_u::{RotationKind, l_omega, l_omega_inverse, rotation, theta_u};
use vs_core::twist::{force_twist, velocity_twist};

#[test]
fn counting_allocator_counts() {
    assert!(allocations(|| drop(black_box(vec![1u8; 16]))) >= 1);
}

#[test]
fn per_iteration_calls_allocate_nothing() {
    let cam = Intrinsics::new(800.0, 800.0, 320.0, 240.0).unwrap();
    let cd_from_o = Pose::translation(0.0, 0.0, 0.5);
    let c_from_o = exp_se3(&Vec6::new(0.1, -0.1, 0.5, 0.4, 0.1, 0.6), 1.0) * cd_from_o;
    let square = [[-0.1, -0.1], [0.1, -0.1], [0.1, 0.1], [-0.1, 0.1]];
    let mut stack = Stack::<32>::new();
    let n = allocations(|| {
        for _ in 0..10 {
            stack.clear();
            for p in square {
                let p_o = nalgebra::Point3::new(p[0], p[1], 0.0);
                let cur = Point::from_camera_point(&(c_from_o * p_o).coords).unwrap();
                let des = Point::from_camera_point(&(cd_from_o * p_o).coords).unwrap();
                black_box(cur.interaction());
                black_box(cur.error(&des));
                stack.push(&cur, &des, Select::ALL).unwrap();
                let (pc, pd) = (PixelPoint::from_point(&cur, &cam), PixelPoint::from_point(&des, &cam));
                black_box(pc.zoom_column(800.0).unwrap());
                stack.push(&pc, &pd, Select::components(&[0])).unwrap();
            }
            let tu = ThetaU::cd_r_c(&cd_from_o, &c_from_o);
            stack.push(&tu, &ThetaU::zero(RotationKind::CdRc), Select::ALL).unwrap();
            let tu2 = ThetaU::c_r_cd(&cd_from_o, &c_from_o);
            stack.push(&tu2, &ThetaU::zero(RotationKind::CRcd), Select::ALL).unwrap();
            let t = Translation::cd_t_c(&(cd_from_o * c_from_o.inverse()));
            let t0 = Translation::cd_t_c(&Pose::identity());
            stack.push(&t, &t0, Select::ALL).unwrap();
            let t = Translation::c_t_o(&c_from_o);
            stack.push(&t, &Translation::c_t_o(&cd_from_o), Select::ALL).unwrap();
            black_box(Translation::o_t_c(&c_from_o.inverse()).interaction());
            black_box(Translation::c_t_cd(&(c_from_o * cd_from_o.inverse())).interaction());
            let x = Point3d::new(&c_from_o.translation.vector).unwrap();
            black_box(x.interaction());
            let d = LogDepth::new(0.1, 0.2, 0.8, 0.5).unwrap();
            stack.push(&d, &LogDepth::zero(), Select::ALL).unwrap();
            let pl = Plane::new(&(c_from_o.rotation * Vec3::z()), 0.6).unwrap();
            black_box(pl.interaction());
            let r = Range::new(0.7, &Vec3::new(0.05, 0.0, 0.0), &Vec3::z(), &Vec3::new(0.1, 0.0, 1.0)).unwrap();
            black_box(r.interaction());
            let g = Generic::<2>::new("user", SVector::from([0.1, 0.2]), SMatrix::<f64, 2, 6>::zeros()).unwrap();
            black_box(g.dim());
            black_box(stack.interaction_full().tr_mul(&stack.error_full()));
            black_box(stack.interaction().tr_mul(&stack.error()));
            let tuv = theta_u(&rotation(&Vec3::new(0.3, 0.2, 0.1)));
            black_box(l_omega(&tuv, RotationKind::CdRc) * l_omega_inverse(&tuv, RotationKind::CdRc));
            black_box(log_se3(&exp_se3(&Vec6::repeat(0.1), 0.04), 0.04));
            black_box(velocity_twist(&c_from_o) * force_twist(&c_from_o));
            let planes = ([0.0, 0.0, 1.0, -0.8], [1.0, 0.2, 0.0, 0.05]);
            let line = Line::from_planes(&planes.0, &planes.1).unwrap();
            black_box((line.s(), line.interaction()));
            let l2 = Line::new(0.1, 0.4, 0.0, 0.0, 2.0).unwrap();
            black_box(line.error(&l2));
            let seg = Segment::new(-0.1, 0.0, 0.8, 0.1, 0.05, 0.9).unwrap();
            black_box(NormalizedSegment::from_segment(&seg).unwrap().interaction());
            let ell = Ellipse::from_circle(&Vec3::new(0.05, 0.0, 0.8), &Vec3::new(0.1, 0.0, 1.0), 0.1).unwrap();
            black_box((ell.s(), ell.interaction()));
            black_box(Ellipse::from_sphere(&Vec3::new(0.0, 0.1, 1.0), 0.1).unwrap().interaction());
            let cyl = Cylinder::new(&Vec3::new(0.0, 0.0, 1.0), &Vec3::new(0.0, 1.0, 0.1), 0.05).unwrap();
            black_box((cyl.s(), cyl.interaction(), cyl.limbs()));
            black_box(PointPolar::from_point(0.1, 0.2, 0.9).unwrap().interaction());
            black_box(VanishingPoint::from_lines(&line, &l2).map(|v| v.interaction()).ok());
            let aff = Affine::new(&[1.01, 0.02, 0.01, -0.01, 0.99, 0.0], &Vec3::new(0.1, 0.0, 2.0)).unwrap();
            black_box(aff.interaction());
            let mo = Moments::from_polygon_xy(&[[-0.2, -0.1], [0.25, -0.2], [0.2, 0.2], [-0.15, 0.15]]).unwrap();
            let mo_star = Moments::from_polygon_xy(&[[-0.2, -0.2], [0.2, -0.2], [0.2, 0.2], [-0.2, 0.2]]).unwrap();
            let plane = DepthPlane::new(0.1, -0.05, 1.8).unwrap();
            let norm = Normalization::from_desired(&mo_star, 0.5).unwrap();
            black_box(MomentBasic::new(&mo, 2, 1, &plane).unwrap().interaction());
            black_box(MomentCentered::new(&mo, 1, 2, &plane).unwrap().interaction());
            black_box(MomentArea::new(&mo, &plane).unwrap().interaction());
            black_box(MomentCentroid::new(&mo, &plane).unwrap().interaction());
            black_box(MomentAlpha::new(&mo, &plane).unwrap().interaction());
            black_box(MomentAreaNormalized::new(&mo, &plane, &norm).unwrap().interaction());
            black_box(MomentCentroidNormalized::new(&mo, &plane, &norm).unwrap().interaction());
            black_box(Moments::from_points_xy(&[[0.1, 0.2], [0.3, -0.1], [-0.2, 0.0]]).unwrap().alpha());
            // Errors are values too: no allocation on the error path.
            black_box(Point::new(0.0, 0.0, -1.0).unwrap_err());
        }
    });
    assert_eq!(n, 0, "per-iteration feature calls made {n} heap allocations");
}
