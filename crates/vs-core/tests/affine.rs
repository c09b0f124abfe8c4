//! The six affine parameters between the desired and the current image of a planar object [6.32]:
//! closed forms, the rank of the 6×6 matrix (4 for a plane parallel to the image, 6 tilted), and finite
//! differences of the 3-D geometry (the homography of the plane) under camera motion.

mod common;
use common::*;
use nalgebra::Matrix6;
use proptest::prelude::*;
use vs_core::Error;
use vs_core::features::Select;
use vs_core::features::affine::Affine;
use vs_core::math::{Interaction, Mat3, Pose, Vec3};
use vs_core::stack::Stack;
use vs_core::theta_u::rotation;

const FD_TOL: f64 = 1e-7;

/// Numerical rank: singular values above `1e-10 σmax`.
fn rank(l: &Interaction<6>) -> usize {
    let m: Matrix6<f64> = *l;
    let sv = m.svd(false, false).singular_values;
    let max = sv.max();
    sv.iter().filter(|&&s| s > 1e-10 * max).count()
}

/// The object is the plane `z_o = 0`. Its homography from the desired to the current normalized image:
/// `p ~ K(cMo) K(c*Mo)⁻¹` with `K = [r1 r2 t]`.
fn plane_map(m: &Pose) -> Mat3 {
    let r = m.rotation.matrix();
    let t = m.translation.vector;
    Mat3::from_columns(&[r.column(0).into_owned(), r.column(1).into_owned(), t])
}
fn homography(c_from_o: &Pose, cd_from_o: &Pose) -> Mat3 {
    plane_map(c_from_o) * plane_map(cd_from_o).try_inverse().unwrap()
}
/// `(A, B, C)` of `1/Z = A x + B y + C` for the plane `z_o = 0` in the camera frame.
fn plane_abc(c_from_o: &Pose) -> Vec3 {
    let n = c_from_o.rotation * Vec3::z();
    n / n.dot(&c_from_o.translation.vector)
}
fn affine_at(c_from_o: &Pose, cd_from_o: &Pose) -> Affine {
    Affine::from_homography(&homography(c_from_o, cd_from_o), &plane_abc(c_from_o)).unwrap()
}

/// A camera whose optical axis passes through the object origin (so the desired centre, the origin, is seen
/// at the current image centre: c = f = 0).
fn centred_pose_strategy() -> impl Strategy<Value = Pose> {
    (0.6..2.0f64, prop::array::uniform3(-0.6..0.6f64))
        .prop_map(|(z, r)| Pose::from_parts(nalgebra::Translation3::new(0.0, 0.0, z), rotation(&Vec3::from(r))))
}
#[test]
fn closed_form_identity() {
    // Identity at a fronto-parallel plane Z = 0.5 (C = 2).
    let s = Affine::identity(&Vec3::new(0.0, 0.0, 2.0)).unwrap();
    assert_eq!(s.s().as_slice(), &[1.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
    let want = [
        [0.0, 0.0, 2.0, 0.0, 0.0, 0.0],   // ȧ = C vz (scale)
        [0.0, 0.0, 0.0, 0.0, 0.0, 1.0],   // ḃ = ωz (rotation)
        [-2.0, 0.0, 0.0, 0.0, -1.0, 0.0], // ċ = −C vx − ωy
        [0.0, 0.0, 0.0, 0.0, 0.0, -1.0],  // ḋ = −ωz
        [0.0, 0.0, 2.0, 0.0, 0.0, 0.0],   // ė = C vz
        [0.0, -2.0, 0.0, 1.0, 0.0, 0.0],  // ḟ = −C vy + ωx
    ];
    let l = s.interaction();
    for (i, r) in want.iter().enumerate() {
        for (j, &w) in r.iter().enumerate() {
            assert_eq!(l[(i, j)], w, "L[{i},{j}]");
        }
    }
    assert_eq!(s.interaction_perspective(), l);
    // A tilted plane: ȧ = −A vx + C vz, ḋ = −A vy − ωz.
    let t = Affine::identity(&Vec3::new(0.5, -0.3, 2.0)).unwrap().interaction();
    assert_eq!((t[(0, 0)], t[(0, 2)], t[(3, 1)], t[(3, 5)]), (-0.5, 2.0, -0.5, -1.0));
    assert_eq!((t[(1, 0)], t[(4, 1)]), (0.3, 0.3));
}

#[test]
fn rank_four_parallel_six_tilted() {
    let params =
        [[1.0, 0.0, 0.0, 0.0, 1.0, 0.0], [1.2, -0.3, 0.05, 0.25, 0.9, -0.1], [0.8, 0.1, -0.2, -0.15, 1.1, 0.3]];
    for p in params {
        // Parallel to the image: vx and ωy (vy and ωx) act alike in the affine model.
        let par = Affine::new(&p, &Vec3::new(0.0, 0.0, 1.5)).unwrap();
        assert_eq!(rank(&par.interaction()), 4, "A = B = 0, {p:?}");
        let tilted = Affine::new(&p, &Vec3::new(0.4, -0.7, 1.5)).unwrap();
        assert_eq!(rank(&tilted.interaction()), 6, "tilted, {p:?}");
        // The perspective-exact rate separates them off-centre even for a parallel plane.
        if p[2] != 0.0 || p[5] != 0.0 {
            assert_eq!(rank(&par.interaction_perspective()), 6, "perspective, A = B = 0, {p:?}");
        } else {
            assert_eq!(rank(&par.interaction_perspective()), 4);
        }
    }
}

#[test]
fn homography_expansion_and_errors() {
    // Pure translation along z from Z* = 1 to Z = 0.5 over a fronto-parallel plane: x = 2 x*.
    let cd = Pose::from_parts(nalgebra::Translation3::new(0.0, 0.0, 1.0), rotation(&Vec3::zeros()));
    let c = Pose::from_parts(nalgebra::Translation3::new(0.0, 0.0, 0.5), rotation(&Vec3::zeros()));
    let s = affine_at(&c, &cd);
    let p = s.params();
    assert!((p[0] - 2.0).abs() < 1e-15 && (p[4] - 2.0).abs() < 1e-15 && p[1] == 0.0 && p[2] == 0.0);
    // Scale of H does not matter.
    let h = homography(&c, &cd);
    assert_eq!(Affine::from_homography(&(h * -3.0), &plane_abc(&c)).unwrap().params(), p);
    // Errors.
    let mut bad = h;
    bad[(2, 2)] = 0.0;
    assert!(matches!(Affine::from_homography(&bad, &plane_abc(&c)), Err(Error::Degenerate { .. })));
    assert!(matches!(Affine::new(&[f64::NAN, 0.0, 0.0, 0.0, 1.0, 0.0], &Vec3::z()), Err(Error::NonFinite { .. })));
    assert!(matches!(Affine::identity(&Vec3::new(0.0, f64::INFINITY, 1.0)), Err(Error::NonFinite { .. })));
    // In a stack: e = s − s*.
    let des = Affine::identity(&Vec3::new(0.0, 0.0, 1.0)).unwrap();
    let mut stack = Stack::<6>::new();
    stack.push(&s, &des, Select::ALL).unwrap();
    assert_eq!(stack.error()[0], p[0] - 1.0);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    /// The exact rate of the first-order expansion of the homography, at any pose.
    #[test]
    fn perspective_rate_fd(c_from_o in pose_strategy(), cd_from_o in pose_strategy(), v in twist_strategy(1.0)) {
        let s = affine_at(&c_from_o, &cd_from_o);
        let f = |m: &Pose| dv(&affine_at(m, &cd_from_o).s());
        assert_fd("affine (perspective)", f, &dm(&s.interaction_perspective()), &c_from_o, &v, FD_TOL);
    }

    /// The affine-model matrix [6.32] is exact when the desired centre is seen at the current centre.
    #[test]
    fn affine_model_fd_centred(c_from_o in centred_pose_strategy(), cd_from_o in centred_pose_strategy(),
                               v in twist_strategy(1.0)) {
        let s = affine_at(&c_from_o, &cd_from_o);
        let p = s.params();
        prop_assert!(p[2].abs() < 1e-12 && p[5].abs() < 1e-12);
        prop_assert!((dm(&s.interaction()) - dm(&s.interaction_perspective())).amax() < 1e-12);
        let f = |m: &Pose| dv(&affine_at(m, &cd_from_o).s());
        assert_fd("affine model", f, &dm(&s.interaction()), &c_from_o, &v, FD_TOL);
    }
}
