//! The projections of 3-D primitives agree with projecting sampled 3-D points of the primitive: points of a
//! line lie on its image line, contour points of a circle (limb points of a sphere) satisfy the ellipse's
//! conic, the limb planes of a cylinder are tangent to it, and a polygon's moments are those of the region
//! its image bounds (checked by rasterising the image through the 3-D plane).

mod common;

use common::random_unit;
use nalgebra::{Matrix2, Point3, Rotation3, Translation3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vs_core::features::moments::Moments;
use vs_core::math::{Pose, Vec2, Vec3};
use vs_sim::Error;
use vs_sim::camera::Camera;
use vs_sim::projection::{Circle3, Cylinder3, Line3, Polygon3, Sphere};
use vs_sim::scenario;

/// A pose placing the object origin 0.8–1.6 m in front of the camera, rotated by up to ~70°.
fn random_pose(rng: &mut ChaCha8Rng) -> Pose {
    let t = Vec3::new(rng.random_range(-0.2..0.2), rng.random_range(-0.2..0.2), rng.random_range(0.8..1.6));
    let axis = Vec3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
    let r = Rotation3::new(axis.normalize() * rng.random_range(0.0..1.2));
    Pose::from_parts(Translation3::from(t), r)
}

fn to_camera(c_from_o: &Pose, p_o: &Vec3) -> Vec3 {
    (c_from_o * Point3::from(*p_o)).coords
}

/// The distance (normalized units, to first order) of `m` from the ellipse of centre `c` and normalized
/// moments `N`, whose contour is `f(m) = (m − c)ᵀ N⁻¹ (m − c)/4 − 1 = 0`: `|f| / |∇f|`.
fn conic_residual(centre: &Vec2, n: &nalgebra::Vector3<f64>, m: &Vec2) -> f64 {
    let inv = Matrix2::new(n[0], n[1], n[1], n[2]).try_inverse().unwrap();
    let d = m - centre;
    let f = (d.transpose() * inv * d)[0] / 4.0 - 1.0;
    f / (inv * d / 2.0).norm()
}

#[test]
fn points_of_a_3d_line_lie_on_its_image_line_and_its_plane() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let (mut worst_line, mut worst_depth, mut lines) = (0.0_f64, 0.0_f64, 0);
    while lines < 300 {
        let c_from_o = random_pose(&mut rng);
        let p = Vec3::new(rng.random_range(-0.2..0.2), rng.random_range(-0.2..0.2), rng.random_range(-0.2..0.2));
        let line3 = Line3::new(&p, &random_unit(&mut rng)).unwrap();
        let Ok(line) = line3.project(&c_from_o) else { continue };
        lines += 1;
        let (s, c) = line.theta().sin_cos();
        let abc = line.plane_inv_depth();
        for k in 0..21 {
            let x = to_camera(&c_from_o, &line3.point_at(-0.5 + 0.05 * f64::from(k)));
            if x.z < 0.05 {
                continue;
            }
            let (xn, yn) = (x.x / x.z, x.y / x.z);
            worst_line = worst_line.max((xn * c + yn * s - line.rho()).abs() / (1.0 + xn.hypot(yn)));
            worst_depth = worst_depth.max(((abc.x * xn + abc.y * yn + abc.z) * x.z - 1.0).abs());
        }
    }
    eprintln!("line: max |x cosθ + y sinθ − ρ|/(1+|m|) = {worst_line:.2e}, max |Z(Ax+By+C) − 1| = {worst_depth:.2e}");
    assert!(worst_line < 1e-12, "{worst_line}");
    assert!(worst_depth < 1e-10, "{worst_depth}");
}

#[test]
fn image_line_keeps_the_orientation_of_the_3d_line_and_s_star_is_the_desired_projection() {
    // The line of the object's x axis, seen fronto-parallel 0.5 m away and shifted by 0.1 m in y: y = 0.2.
    let line3 = Line3::through(&Vec3::zeros(), &Vec3::x()).unwrap();
    let c_star_from_o = Pose::translation(0.0, 0.1, 0.5);
    let l = line3.project(&c_star_from_o).unwrap();
    assert!((l.rho().abs() - 0.2).abs() < 1e-15);
    assert!((l.theta().sin().abs() - 1.0).abs() < 1e-15);
    // A small motion moves (ρ, θ) a little (no jump to the (−ρ, θ + π) representation).
    let nudged = Pose::translation(0.001, 0.1, 0.5) * Rotation3::from_euler_angles(0.0, 0.0, 0.01);
    let l2 = line3.project(&nudged).unwrap();
    let e = l2.error(&l);
    assert!(e.norm() < 0.03, "{e}");
    // The reversed line gives the opposite representation, the same image line.
    let rev = Line3::through(&Vec3::x(), &Vec3::zeros()).unwrap().project(&c_star_from_o).unwrap();
    assert!((rev.rho() + l.rho()).abs() < 1e-15);
    assert!((vs_core::math::wrap_angle(rev.theta() - l.theta()).abs() - std::f64::consts::PI).abs() < 1e-12);
}

#[test]
fn contour_points_of_a_circle_satisfy_the_ellipse_conic() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    // `worst_conic` over circles at least ~3° from edge-on (|n·X0|/|X0| > 0.05); `worst_scaled` over all of
    // them, the distance times (n·X0/|X0|)²: a circle seen nearly edge-on is a sliver ellipse whose conic
    // (vs-core's `Ellipse::from_circle`) loses accuracy as the square of that cosine.
    let (mut worst_conic, mut worst_scaled, mut worst_depth, mut circles) = (0.0_f64, 0.0_f64, 0.0_f64, 0);
    while circles < 300 {
        let c_from_o = random_pose(&mut rng);
        let centre = Vec3::new(rng.random_range(-0.1..0.1), rng.random_range(-0.1..0.1), rng.random_range(-0.1..0.1));
        let circle = Circle3::new(&centre, &random_unit(&mut rng), rng.random_range(0.02..0.3)).unwrap();
        let Ok(e) = circle.project(&c_from_o) else { continue };
        circles += 1;
        let x0 = to_camera(&c_from_o, &centre);
        let cos = (c_from_o.rotation * circle.normal()).dot(&x0) / x0.norm();
        let abc = e.plane_inv_depth();
        for k in 0..36 {
            let x = to_camera(&c_from_o, &circle.point_at(f64::from(k) * 10f64.to_radians()));
            let m = Vec2::new(x.x / x.z, x.y / x.z);
            let dist = conic_residual(&e.centre(), &e.moments(), &m).abs();
            if cos.abs() > 0.05 {
                worst_conic = worst_conic.max(dist);
            }
            worst_scaled = worst_scaled.max(dist * cos * cos);
            worst_depth = worst_depth.max(((abc.x * m.x + abc.y * m.y + abc.z) * x.z - 1.0).abs());
        }
    }
    eprintln!(
        "circle: max distance of contour points to the ellipse = {worst_conic:.2e} (|n·X0|/|X0| > 0.05), \
         max distance·cos² = {worst_scaled:.2e} (all), max |Z(Ax+By+C) − 1| = {worst_depth:.2e}"
    );
    assert!(worst_conic < 2e-12, "{worst_conic}");
    assert!(worst_scaled < 1e-13, "{worst_scaled}");
    assert!(worst_depth < 1e-10, "{worst_depth}");
}

#[test]
fn sphere_limb_points_satisfy_the_conic_and_rays_through_the_contour_are_tangent() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let (mut worst_conic, mut worst_tangent, mut worst_depth) = (0.0_f64, 0.0_f64, 0.0_f64);
    for _ in 0..300 {
        let c_from_o = random_pose(&mut rng);
        let centre = Vec3::new(rng.random_range(-0.2..0.2), rng.random_range(-0.2..0.2), rng.random_range(-0.2..0.2));
        let radius = rng.random_range(0.02..0.3);
        let sphere = Sphere::new(&centre, radius).unwrap();
        let e = sphere.project(&c_from_o).unwrap();
        let c = to_camera(&c_from_o, &centre);
        // The limb circle: centre C(1 − R²/|C|²), radius R√(|C|² − R²)/|C|, normal C.
        let c2 = c.norm_squared();
        let limb =
            Circle3::new(&(c * (1.0 - radius * radius / c2)), &c, radius * (c2 - radius * radius).sqrt() / c2.sqrt())
                .unwrap();
        let abc = e.plane_inv_depth();
        // The contour u = c + 2 L w, N = L Lᵀ, |w| = 1.
        let n = e.moments();
        let l = Matrix2::new(n[0], n[1], n[1], n[2]).cholesky().unwrap().l();
        for k in 0..36 {
            let t = f64::from(k) * 10f64.to_radians();
            let x = limb.point_at(t);
            let m = Vec2::new(x.x / x.z, x.y / x.z);
            worst_conic = worst_conic.max(conic_residual(&e.centre(), &n, &m).abs());
            worst_depth = worst_depth.max(((abc.x * m.x + abc.y * m.y + abc.z) * x.z - 1.0).abs());
            let u = e.centre() + 2.0 * l * Vec2::new(t.cos(), t.sin());
            let ray = Vec3::new(u.x, u.y, 1.0).normalize();
            worst_tangent = worst_tangent.max((c.cross(&ray).norm() - radius).abs() / radius);
        }
    }
    eprintln!(
        "sphere: max distance of limb points to the ellipse = {worst_conic:.2e}, max |ray distance − R|/R = {worst_tangent:.2e}, \
         max |Z(Ax+By+C) − 1| = {worst_depth:.2e}"
    );
    assert!(worst_conic < 1e-12, "{worst_conic}");
    assert!(worst_tangent < 1e-11, "{worst_tangent}");
    assert!(worst_depth < 1e-10, "{worst_depth}");
}

#[test]
fn cylinder_limb_planes_are_tangent_and_generators_lie_on_the_limbs() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let (mut worst_tangent, mut worst_line, mut worst_depth, mut cylinders) = (0.0_f64, 0.0_f64, 0.0_f64, 0);
    while cylinders < 300 {
        let c_from_o = random_pose(&mut rng);
        let p = Vec3::new(rng.random_range(-0.2..0.2), rng.random_range(-0.2..0.2), rng.random_range(-0.2..0.2));
        let radius = rng.random_range(0.02..0.2);
        let cyl = Cylinder3::new(&p, &random_unit(&mut rng), radius).unwrap();
        let Ok(limbs) = cyl.project(&c_from_o) else { continue };
        cylinders += 1;
        let (pc, u) = (to_camera(&c_from_o, &p), c_from_o.rotation * cyl.direction());
        let mut sides = [0.0; 2];
        for (i, line) in limbs.limbs().iter().enumerate() {
            // The interpretation plane X cos θ + Y sin θ − ρ Z = 0 of the limb.
            let (s, c) = line.theta().sin_cos();
            let nn = Vec3::new(c, s, -line.rho()).normalize();
            // Tangent: parallel to the axis, at distance R from it.
            worst_tangent = worst_tangent.max(nn.dot(&u).abs()).max((nn.dot(&pc).abs() - radius).abs() / radius);
            sides[i] = nn.dot(&pc).signum() * nn.dot(&u.cross(&pc)).signum();
            // The generator along which that plane touches the cylinder.
            let foot = pc - nn * nn.dot(&pc).signum() * radius;
            let abc = line.plane_inv_depth();
            for k in 0..21 {
                let x = foot + u * (-0.5 + 0.05 * f64::from(k));
                if x.z < 0.05 {
                    continue;
                }
                let (xn, yn) = (x.x / x.z, x.y / x.z);
                worst_line = worst_line.max((xn * c + yn * s - line.rho()).abs() / (1.0 + xn.hypot(yn)));
                worst_depth = worst_depth.max(((abc.x * xn + abc.y * yn + abc.z) * x.z - 1.0).abs());
            }
        }
        // One limb on each side of the axis.
        assert!(sides[0] != sides[1], "both limbs on one side");
    }
    eprintln!(
        "cylinder: max tangency error = {worst_tangent:.2e}, max generator-to-limb distance = {worst_line:.2e}, \
         max |Z(Ax+By+C) − 1| = {worst_depth:.2e}"
    );
    assert!(worst_tangent < 1e-12, "{worst_tangent}");
    assert!(worst_line < 1e-12, "{worst_line}");
    assert!(worst_depth < 1e-10, "{worst_depth}");
}

/// Whether `p` is inside the polygon `poly` (even-odd rule).
fn inside(poly: &[Vec2], p: &Vec2) -> bool {
    let mut c = false;
    for k in 0..poly.len() {
        let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
        if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y) {
            c = !c;
        }
    }
    c
}

#[test]
fn polygon_moments_are_those_of_its_image_region() {
    // A non-convex pentagon in the object plane Z_o = 0, tilted by 35° about an oblique axis.
    let outline = [
        Vec2::new(-0.1, -0.08),
        Vec2::new(0.12, -0.1),
        Vec2::new(0.1, 0.09),
        Vec2::new(0.0, 0.02),
        Vec2::new(-0.11, 0.1),
    ];
    let vertices: Vec<Vec3> = outline.iter().map(|v| Vec3::new(v.x, v.y, 0.0)).collect();
    let poly = Polygon3::new(&vertices).unwrap();
    let cam = Camera::scenario();
    let c_from_o = Pose::from_parts(
        Translation3::new(0.03, -0.02, 0.7),
        Rotation3::new(Vec3::new(1.0, 0.6, 0.2).normalize() * 35f64.to_radians()),
    );
    let img = poly.project(&cam, &c_from_o).unwrap();
    assert!(img.inside_image());

    // Equal to the moments of the independently projected vertices.
    let projected: Vec<Vec2> =
        vertices.iter().map(|v| cam.point_feature(&to_camera(&c_from_o, v)).unwrap().s()).collect();
    let direct = Moments::from_polygon(&projected).unwrap();
    for (i, j) in [(0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (0, 2), (3, 0), (2, 1)] {
        let (a, b) = (img.moments().m(i, j).unwrap(), direct.m(i, j).unwrap());
        assert!((a - b).abs() <= 1e-15 * b.abs().max(1e-3), "m{i}{j}: {a} vs {b}");
    }
    // Pixels, depths and the plane.
    for (k, v) in vertices.iter().enumerate() {
        let x = to_camera(&c_from_o, v);
        assert!((img.pixels()[k] - cam.project(&x).unwrap()).norm() < 1e-12);
        assert!((img.depths()[k] - x.z).abs() < 1e-15);
        let m = img.normalized()[k];
        assert!((img.plane().inverse_depth(m.x, m.y) * x.z - 1.0).abs() < 1e-13);
    }

    // Rasterise the image: a normalized point is in the region iff its ray meets the 3-D plane inside the
    // 3-D polygon (tested in the object frame).
    let o_from_c = c_from_o.inverse();
    let n_c = c_from_o.rotation * Vec3::z();
    let d = n_c.dot(&c_from_o.translation.vector);
    let (lo, hi) = img
        .normalized()
        .iter()
        .fold((Vec2::repeat(f64::MAX), Vec2::repeat(f64::MIN)), |(lo, hi), m| (lo.inf(m), hi.sup(m)));
    let cells = 1200;
    let h = (hi - lo) / f64::from(cells);
    let mut m = [[0.0; 3]; 3];
    for i in 0..cells {
        for j in 0..cells {
            let q = lo + Vec2::new((f64::from(i) + 0.5) * h.x, (f64::from(j) + 0.5) * h.y);
            let ray = Vec3::new(q.x, q.y, 1.0);
            let x_o = o_from_c * Point3::from(ray * (d / n_c.dot(&ray)));
            if inside(&outline, &Vec2::new(x_o.x, x_o.y)) {
                for (a, row) in m.iter_mut().enumerate() {
                    for (b, v) in row.iter_mut().enumerate() {
                        if a + b <= 2 {
                            *v += q.x.powi(a as i32) * q.y.powi(b as i32) * h.x * h.y;
                        }
                    }
                }
            }
        }
    }
    let mo = img.moments();
    let area_err = (m[0][0] / mo.area() - 1.0).abs();
    let xg = Vec2::new(m[1][0], m[0][1]) / m[0][0];
    let centroid_err = (xg - mo.centroid()).norm() / mo.area().sqrt();
    let mu = [m[2][0] / m[0][0] - xg.x * xg.x, m[1][1] / m[0][0] - xg.x * xg.y, m[0][2] / m[0][0] - xg.y * xg.y];
    let mu_exact = [mo.mu(2, 0).unwrap(), mo.mu(1, 1).unwrap(), mo.mu(0, 2).unwrap()].map(|v| v / mo.area());
    let mu_err = (0..3).map(|k| (mu[k] - mu_exact[k]).abs()).fold(0.0, f64::max) / (mu_exact[0] + mu_exact[2]);
    eprintln!(
        "polygon ({cells}² raster): area rel. err {area_err:.2e}, centroid err / √a {centroid_err:.2e}, \
         μ2/a rel. err {mu_err:.2e}"
    );
    assert!(area_err < 5e-5, "{area_err}");
    assert!(centroid_err < 5e-5, "{centroid_err}");
    assert!(mu_err < 5e-5, "{mu_err}");
}

#[test]
fn polygon_pixels_follow_the_camera_distortion_but_not_its_features() {
    let poly = Polygon3::new(&scenario::square()).unwrap();
    let c_from_o = Pose::translation(0.05, 0.0, 0.5);
    let plain = poly.project(&Camera::scenario(), &c_from_o).unwrap();
    let cam = Camera::scenario().with_distortion(-0.2, 0.2).unwrap();
    let distorted = poly.project(&cam, &c_from_o).unwrap();
    assert_eq!(plain.normalized(), distorted.normalized());
    assert_eq!(plain.moments(), distorted.moments());
    for (k, m) in distorted.normalized().iter().enumerate() {
        assert_eq!(distorted.pixels()[k], cam.pixel(m.x, m.y));
        assert!((distorted.pixels()[k] - plain.pixels()[k]).norm() > 1.0);
    }
    // Fronto-parallel at 0.5 m: area (0.2/0.5)², the plane 1/Z = 2.
    assert!((plain.moments().area() - 0.16).abs() < 1e-15);
    assert_eq!((plain.plane().a(), plain.plane().b(), plain.plane().c()), (0.0, 0.0, 2.0));
    // Far off to the side: not inside the image.
    assert!(!poly.project(&Camera::scenario(), &Pose::translation(0.5, 0.0, 0.5)).unwrap().inside_image());
}

#[test]
fn bad_inputs_are_errors_that_name_them() {
    let msg = |e: Error| e.to_string();
    // Behind the camera.
    let poly = Polygon3::new(&scenario::square()).unwrap();
    let tilted = Pose::from_parts(Translation3::new(0.0, 0.0, 0.05), Rotation3::from_euler_angles(1.2, 0.0, 0.0));
    let e = poly.project(&Camera::scenario(), &tilted).unwrap_err();
    assert!(matches!(e, Error::PointBehindCamera { input: "polygon vertices", index: 0, .. }), "{e}");
    let e =
        Circle3::new(&Vec3::zeros(), &Vec3::z(), 0.1).unwrap().project(&Pose::translation(0.0, 0.0, -1.0)).unwrap_err();
    assert!(msg(e).contains("lowest depth of the circle"));
    let e = Sphere::new(&Vec3::zeros(), 0.1).unwrap().project(&Pose::translation(0.0, 0.0, 0.05)).unwrap_err();
    assert!(msg(e).contains("sphere"));
    // A line parallel to the image plane behind the camera; a line through the optical centre.
    let e = Line3::new(&Vec3::zeros(), &Vec3::x()).unwrap().project(&Pose::translation(0.0, 0.1, -1.0)).unwrap_err();
    assert!(msg(e).contains("Z of the 3-D line"), "line behind");
    let e = Line3::new(&Vec3::zeros(), &Vec3::z()).unwrap().project(&Pose::translation(0.0, 0.0, 1.0)).unwrap_err();
    assert!(msg(e).contains("optical centre"));
    // Camera inside the cylinder.
    let e = Cylinder3::new(&Vec3::zeros(), &Vec3::y(), 0.5)
        .unwrap()
        .project(&Pose::translation(0.1, 0.0, 0.1))
        .unwrap_err();
    assert!(msg(e).contains("outside the cylinder"));
    // Bad primitives.
    assert!(msg(Line3::new(&Vec3::zeros(), &Vec3::zeros()).unwrap_err()).contains("3-D line direction"));
    assert!(msg(Circle3::new(&Vec3::zeros(), &Vec3::z(), -1.0).unwrap_err()).contains("circle radius"));
    assert!(msg(Sphere::new(&Vec3::new(f64::NAN, 0.0, 0.0), 1.0).unwrap_err()).contains("sphere centre"));
    assert!(msg(Cylinder3::new(&Vec3::zeros(), &Vec3::z(), 0.0).unwrap_err()).contains("cylinder radius"));
    let e = Polygon3::new(&[Vec3::zeros(), Vec3::x(), Vec3::new(1.0, 1.0, 0.001), Vec3::y()]).unwrap_err();
    assert!(msg(e).contains("not coplanar: vertex"));
    assert!(matches!(
        Polygon3::new(&scenario::square()[..2]).unwrap_err(),
        Error::Core(vs_core::Error::TooFewVertices { count: 2 })
    ));
    assert!(msg(Polygon3::new(&[Vec3::zeros(), Vec3::x(), Vec3::x() * 2.0]).unwrap_err()).contains("area is zero"));
    let e = Polygon3::new(&[Vec3::zeros(), Vec3::x(), Vec3::new(0.0, f64::INFINITY, 0.0)]).unwrap_err();
    assert!(matches!(e, Error::NonFiniteInput { input: "polygon vertices", index: 2, .. }));
    // A pose that is not rigid.
    let mut bad = Pose::translation(0.0, 0.0, 1.0);
    bad.rotation = Rotation3::from_matrix_unchecked(nalgebra::Matrix3::identity() * 2.0);
    assert!(msg(Sphere::new(&Vec3::zeros(), 0.1).unwrap().project(&bad).unwrap_err()).contains("cMo"));
    // The polygon's plane through the optical centre: its image is a segment.
    let edge_on = Pose::from_parts(
        Translation3::new(0.0, 0.0, 1.0),
        Rotation3::from_euler_angles(std::f64::consts::FRAC_PI_2, 0.0, 0.0),
    );
    let side =
        [Vec3::new(-0.1, 0.0, 0.0), Vec3::new(0.1, 0.0, 0.0), Vec3::new(0.1, 0.2, 0.0), Vec3::new(-0.1, 0.2, 0.0)];
    assert!(Polygon3::new(&side).unwrap().project(&Camera::scenario(), &edge_on).is_err());
}
