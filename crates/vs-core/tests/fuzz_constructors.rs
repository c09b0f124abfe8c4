//! Property-based fuzzing of the feature constructors: inputs drawn from the values careless callers give
//! (NaN, ±∞, 0, ±tiny, ±huge, negative, ordinary). A constructor either returns a typed error or a feature
//! whose `s` and `L` are finite — never a panic, never a NaN. Each case is checked for both outcomes.

use proptest::prelude::*;
use vs_core::features::Feature;
use vs_core::features::cylinder::Cylinder;
use vs_core::features::ellipse::Ellipse;
use vs_core::features::line::Line;
use vs_core::features::moments::Moments;
use vs_core::features::point::Point;
use vs_core::features::polar::PointPolar;
use vs_core::features::segment::Segment;
use vs_core::features::vanishing::VanishingPoint;
use vs_core::math::Vec3;

/// A hostile `f64`: special values half of the time, an ordinary one otherwise.
fn hostile() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(0.0),
        Just(-0.0),
        Just(1e-320),
        Just(-1e-300),
        Just(1e300),
        Just(-1e300),
        Just(f64::MAX),
        -2.0..2.0f64,
        -2.0..2.0f64,
        -2.0..2.0f64,
        -2.0..2.0f64,
    ]
}

fn vec3() -> impl Strategy<Value = Vec3> {
    (hostile(), hostile(), hostile()).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

/// `Ok` features have finite `s` and `L`; errors are typed (their message is not empty).
fn check<F: Feature>(what: &str, r: vs_core::Result<F>) -> Result<(), TestCaseError> {
    match r {
        Ok(f) => {
            let mut s = [0.0; 64];
            let mut l = [[0.0; 6]; 64];
            let k = f.dim();
            prop_assert!(k <= 64);
            f.write(&mut s[..k], &mut l[..k]);
            prop_assert!(s[..k].iter().all(|x| x.is_finite()), "{what}: s = {:?}", &s[..k]);
            prop_assert!(l[..k].iter().flatten().all(|x| x.is_finite()), "{what}: L not finite");
        }
        Err(e) => prop_assert!(!e.to_string().is_empty()),
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn points(x in hostile(), y in hostile(), z in hostile(), p in vec3()) {
        check("Point::new", Point::new(x, y, z))?;
        check("Point::from_camera_point", Point::from_camera_point(&p))?;
        check("PointPolar::new", PointPolar::new(x, y, z))?;
        check("PointPolar::from_point", PointPolar::from_point(x, y, z))?;
    }

    #[test]
    fn lines_and_segments(a in hostile(), b in hostile(), c in hostile(), d in hostile(), e in hostile(),
                          p1 in vec3(), p2 in vec3()) {
        check("Line::new", Line::new(a, b, c, d, e))?;
        check("Line::from_plane", Line::from_plane(a, b, &[c, d, e, a]))?;
        check("Line::from_planes", Line::from_planes(&[a, b, c, d], &[e, a, b, c]))?;
        check("Segment::from_camera_points", Segment::from_camera_points(&p1, &p2))?;
        check("VanishingPoint::from_line_params", VanishingPoint::from_line_params(a, b, c, d))?;
        check("VanishingPoint::from_direction", VanishingPoint::from_direction(&p1))?;
    }

    #[test]
    fn ellipses_and_cylinders(c in vec3(), n in vec3(), r in hostile(), x in hostile(), y in hostile(),
                              m in hostile()) {
        check("Ellipse::from_circle", Ellipse::from_circle(&c, &n, r))?;
        check("Ellipse::from_sphere", Ellipse::from_sphere(&c, r))?;
        check("Ellipse::new", Ellipse::new(x, y, m, r, m, &n))?;
        check("Cylinder::new", Cylinder::new(&c, &n, r))?;
    }

    #[test]
    fn moments_of_polygons(v in proptest::collection::vec((hostile(), hostile()), 0..9)) {
        let xy: Vec<[f64; 2]> = v.into_iter().map(|(x, y)| [x, y]).collect();
        match Moments::from_polygon_xy(&xy) {
            Ok(m) => prop_assert!(m.area().is_finite() && m.area() != 0.0, "area {}", m.area()),
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }
}

#[test]
fn skew_of_a_caller_vector_is_checked() {
    let m = vs_core::math::try_skew(&Vec3::new(1.0, 2.0, 3.0)).unwrap();
    assert_eq!(m, vs_core::math::skew(&Vec3::new(1.0, 2.0, 3.0)));
    let err = vs_core::math::try_skew(&Vec3::new(f64::NAN, 0.0, 0.0)).unwrap_err();
    assert_eq!(err.to_string(), "v must be finite, got NaN");
}
