//! The feature stack: mixing kinds, selections, angle wrapping, and every way to misuse it.

use core::f64::consts::PI;
use vs_core::Error;
use vs_core::features::generic::{FnFeature, Generic};
use vs_core::features::line::Line;
use vs_core::features::point::Point;
use vs_core::features::pose3d::{LogDepth, ThetaU};
use vs_core::features::{Feature, Select};
use vs_core::math::Vec3;
use vs_core::stack::Stack;
use vs_core::theta_u::RotationKind;

#[test]
fn mixes_kinds_with_selections_in_order() {
    let mut st = Stack::<16>::new();
    let (p, pd) = (Point::new(0.1, 0.2, 1.0).unwrap(), Point::new(0.0, 0.0, 0.5).unwrap());
    let tu = ThetaU::from_theta_u(&Vec3::new(0.1, -0.2, 0.3), RotationKind::CdRc).unwrap();
    assert_eq!(st.push(&p, &pd, Select::ALL).unwrap(), 2);
    assert_eq!(st.push(&tu, &ThetaU::zero(RotationKind::CdRc), Select::components(&[2])).unwrap(), 1);
    let d = LogDepth::new(0.1, 0.2, 1.0, 0.5).unwrap();
    st.push(&d, &LogDepth::zero(), Select::ALL).unwrap();
    assert_eq!(st.len(), 4);
    assert_eq!(st.s().as_slice(), &[0.1, 0.2, 0.3, (2.0f64).ln()]);
    assert_eq!(st.error()[0], 0.1);
    // Rows: the point's two rows, θu's third row, the depth row.
    assert_eq!(
        st.interaction().row(2).iter().copied().collect::<Vec<_>>(),
        tu.interaction().row(2).iter().copied().collect::<Vec<_>>()
    );
    assert_eq!(st.interaction_desired()[(0, 0)], -2.0, "L* uses the desired depth");
    // The full fixed-size matrices are zero past len.
    assert!(st.interaction_full().rows(4, 12).iter().all(|&x| x == 0.0));
    st.clear();
    assert!(st.is_empty() && st.interaction_full().iter().all(|&x| x == 0.0));
}

#[test]
fn angle_errors_are_wrapped() {
    let mut st = Stack::<4>::new();
    let a = Line::new(0.1, PI - 0.05, 0.0, 0.0, 1.0).unwrap();
    let b = Line::new(0.1, -PI + 0.05, 0.0, 0.0, 1.0).unwrap();
    st.push(&a, &b, Select::ALL).unwrap();
    assert!((st.error()[1] - (-0.1)).abs() < 1e-12, "θ error {}", st.error()[1]);
    let g = Generic::<1>::new("angle", [3.0].into(), Default::default()).unwrap().with_angles(&[0]).unwrap();
    let h = Generic::<1>::new("angle", [-3.0].into(), Default::default()).unwrap().with_angles(&[0]).unwrap();
    st.push(&g, &h, Select::ALL).unwrap();
    assert!((st.error()[2] - (6.0 - 2.0 * PI)).abs() < 1e-12);
}

#[test]
fn misuse_is_a_typed_error_and_leaves_the_stack_unchanged() {
    let mut st = Stack::<4>::new();
    let p = Point::new(0.1, 0.2, 1.0).unwrap();
    let tu = ThetaU::zero(RotationKind::CdRc);
    let err = st.push(&p, &tu, Select::ALL).unwrap_err();
    assert!(matches!(err, Error::InconsistentStack { index: 0, .. }), "{err}");
    assert!(err.to_string().contains("`point`") && err.to_string().contains("theta-u"), "{err}");
    let err = st.push(&p, &p, Select::components(&[2])).unwrap_err();
    assert_eq!(err, Error::SelectionOutOfRange { feature: "point", component: 2, dim: 2 });
    let err = st.push(&p, &p, Select::components(&[40])).unwrap_err();
    assert!(matches!(err, Error::SelectionOutOfRange { component: 40, .. }));
    st.push(&p, &p, Select::ALL).unwrap();
    st.push(&p, &p, Select::ALL).unwrap();
    let err = st.push(&p, &p, Select::ALL).unwrap_err();
    assert_eq!(err, Error::CapacityExceeded { input: "stack", needed: 6, capacity: 4 });
    assert_eq!(st.len(), 4);
    // A user feature writing NaN is refused, never stacked.
    let mut st = Stack::<4>::new();
    let nan = FnFeature::new("user", 1, |s: &mut [f64], l: &mut [[f64; 6]]| {
        s[0] = f64::NAN;
        l[0] = [0.0; 6];
    })
    .unwrap();
    let err = st.push(&nan, &nan, Select::ALL).unwrap_err();
    assert!(matches!(err, Error::NonFinite { input: "feature s", .. }), "{err}");
    assert!(st.is_empty());
    assert_eq!(nan.dim(), 1);
    assert!(FnFeature::new("big", 17, |_: &mut [f64], _: &mut [[f64; 6]]| {}).is_err());
}

#[test]
fn bad_point_inputs_name_what_was_wrong() {
    for (z, frag) in [(0.0, "got 0"), (-1.0, "got -1"), (f64::NAN, "got NaN"), (f64::INFINITY, "got inf")] {
        let err = Point::new(0.0, 0.0, z).unwrap_err();
        assert!(
            err.to_string().starts_with("depth Z must be finite and > 0") && err.to_string().contains(frag),
            "{err}"
        );
    }
    let err = Point::new(f64::NAN, 0.0, 1.0).unwrap_err();
    assert!(matches!(err, Error::NonFinite { input: "point (x, y)", .. }));
}

#[test]
#[allow(clippy::approx_constant)] // 6.28 is meant: just below 2π, not τ
fn theta_u_beyond_two_pi_is_refused_not_a_nan_matrix() {
    let err = ThetaU::from_theta_u(&Vec3::new(1e308, 0.0, 0.0), RotationKind::CdRc).unwrap_err();
    assert!(err.to_string().contains("< 2π"), "{err}");
    let near = ThetaU::from_theta_u(&Vec3::new(0.0, 0.0, 6.28), RotationKind::CRcd).unwrap();
    assert!(near.interaction().iter().all(|x| x.is_finite()));
}

/// `copy_from` moves a stack to another capacity bit for bit (the wrapped angle errors included), and a
/// stack too small for the rows is an error that leaves it as it was.
#[test]
fn copy_from_another_capacity_is_exact() {
    let mut small = Stack::<4>::new();
    let a = Line::new(0.1, PI - 0.05, 0.0, 0.0, 1.0).unwrap();
    let b = Line::new(0.1, -PI + 0.05, 0.0, 0.0, 1.0).unwrap();
    small.push(&a, &b, Select::ALL).unwrap();
    small.push(&Point::new(0.1, 0.2, 1.0).unwrap(), &Point::new(0.0, 0.0, 0.5).unwrap(), Select::ALL).unwrap();
    let mut big = Stack::<16>::new();
    big.push(&Point::new(0.3, 0.3, 2.0).unwrap(), &Point::new(0.0, 0.0, 0.5).unwrap(), Select::ALL).unwrap();
    big.copy_from(&small).unwrap();
    assert_eq!(big.len(), 4);
    let same = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits());
    assert!(same(big.s().clone_owned().as_slice(), small.s().clone_owned().as_slice()));
    assert!(same(big.s_star().clone_owned().as_slice(), small.s_star().clone_owned().as_slice()));
    assert!(same(big.error().clone_owned().as_slice(), small.error().clone_owned().as_slice()));
    assert!((big.error()[1] - (-0.1)).abs() < 1e-12, "the wrapped θ error");
    assert!(same(big.interaction().clone_owned().as_slice(), small.interaction().clone_owned().as_slice()));
    let (ld, lsd) = (big.interaction_desired().clone_owned(), small.interaction_desired().clone_owned());
    assert!(same(ld.as_slice(), lsd.as_slice()));
    assert!(big.s_full().as_slice()[4..].iter().all(|x| *x == 0.0), "rows past len are zero");
    assert!(big.interaction_full().rows(4, 12).iter().all(|x| *x == 0.0));
    let mut tiny = Stack::<2>::new();
    assert!(matches!(tiny.copy_from(&small), Err(Error::CapacityExceeded { needed: 4, capacity: 2, .. })));
    assert!(tiny.is_empty());
}
