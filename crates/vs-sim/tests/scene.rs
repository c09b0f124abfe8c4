//! The scene: visibility (field of view, occlusion by an obstacle and by the target itself), range readings
//! against analytic distances to a plane and a sphere, and the four-sensor planar rest [6.104]–[6.106].

mod common;

use common::random_unit;
use nalgebra::{Point3, Rotation3, SMatrix, Translation3, Unit};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vs_core::math::{Pose, Vec3, Vec6};
use vs_core::se3::exp_se3;
use vs_core::solve::svd_of;
use vs_sim::Error;
use vs_sim::camera::Camera;
use vs_sim::scene::{RangeSensor, Role, Scene, Shape, Visibility};

/// A camera at `eye` looking at `target` (optical axis z towards it, y roughly down).
fn look_at(eye: &Vec3, target: &Vec3) -> Pose {
    let z = (target - eye).normalize();
    let up = if z.cross(&Vec3::z()).norm() > 1e-3 { Vec3::z() } else { Vec3::x() };
    let x = up.cross(&z).normalize();
    let y = z.cross(&x);
    let r = Rotation3::from_matrix_unchecked(nalgebra::Matrix3::from_columns(&[x, y, z]));
    Pose::from_parts(Translation3::from(*eye), r)
}

#[test]
fn an_obstacle_between_the_camera_and_a_point_occludes_it() {
    let cam = Camera::scenario();
    let mut scene = Scene::new();
    let target = scene
        .add_target(
            "plate",
            Shape::Cuboid { half_extents: Vec3::new(0.2, 0.2, 0.01) },
            &Pose::translation(0.0, 0.0, 1.01),
        )
        .unwrap();
    let ball = scene.add_obstacle("ball", Shape::Ball { radius: 0.03 }, &Pose::translation(0.05, 0.05, 0.5)).unwrap();
    let w_from_c = Pose::identity();
    // Feature points on the plate's front face Z = 1.
    let points =
        [Vec3::new(0.1, 0.1, 1.0), Vec3::new(-0.1, 0.1, 1.0), Vec3::new(-0.1, -0.1, 1.0), Vec3::new(0.1, -0.1, 1.0)];
    let vis = scene.visibility_all(&cam, &w_from_c, &points).unwrap();
    assert!(matches!(vis[0], Visibility::Occluded { by, .. } if by == ball), "{:?}", vis[0]);
    assert!(vis[1..].iter().all(Visibility::is_visible), "{vis:?}");
    // Exactly: the ray to (0.1, 0.1, 1) passes through the ball's centre (0.05, 0.05, 0.5).
    let Visibility::Occluded { distance, .. } = vis[0] else { unreachable!() };
    assert!((distance - (Vec3::new(0.05, 0.05, 0.5).norm() - 0.03)).abs() < 1e-12, "{distance}");
    // The ball moves aside: all visible; the plate, moved in front of them, hides them.
    scene.set_pose(ball, &Pose::translation(0.3, 0.3, 0.5)).unwrap();
    assert!(scene.visibility_all(&cam, &w_from_c, &points).unwrap().iter().all(Visibility::is_visible));
    scene.set_pose(target, &Pose::translation(0.0, 0.0, 0.9)).unwrap();
    let vis = scene.visibility_all(&cam, &w_from_c, &points).unwrap();
    assert!(vis.iter().all(|v| matches!(v, Visibility::Occluded { by, .. } if *by == target)), "{vis:?}");
    assert_eq!(scene.body(target).unwrap().role(), Role::Target);
    assert_eq!(scene.body(ball).unwrap().name(), "ball");
    assert_eq!(scene.len(), 2);
}

#[test]
fn behind_the_camera_and_outside_the_image_are_not_visible() {
    let cam = Camera::scenario();
    let scene = Scene::new();
    let w_from_c = Pose::translation(0.0, 0.0, -1.0);
    assert!(scene.visibility(&cam, &w_from_c, &Vec3::new(0.0, 0.0, 0.0)).unwrap().is_visible());
    let v = scene.visibility(&cam, &w_from_c, &Vec3::new(0.0, 0.0, -2.0)).unwrap();
    assert_eq!(v, Visibility::BehindCamera { depth: -1.0 });
    // x = 0.5 → u = 320 + 400 = 720 > 640.
    let v = scene.visibility(&cam, &w_from_c, &Vec3::new(0.5, 0.0, 0.0)).unwrap();
    assert!(matches!(v, Visibility::OutsideImage { pixel } if (pixel.x - 720.0).abs() < 1e-12), "{v:?}");
    assert!(scene.visibility(&cam, &w_from_c, &Vec3::new(f64::NAN, 0.0, 0.0)).is_err());
}

#[test]
fn a_target_does_not_occlude_its_own_surface_points_but_hides_its_far_side() {
    let cam = Camera::scenario();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut scene = Scene::new();
    let pose = Pose::from_parts(Translation3::new(0.1, -0.05, 0.2), Rotation3::new(Vec3::new(0.3, -0.2, 0.5)));
    let cube = scene.add_target("cube", Shape::Cuboid { half_extents: Vec3::new(0.1, 0.08, 0.06) }, &pose).unwrap();
    let ball_pose = Pose::translation(-0.6, 0.0, 0.0);
    let ball = scene.add_target("ball", Shape::Ball { radius: 0.12 }, &ball_pose).unwrap();
    let cyl_pose = Pose::from_parts(Translation3::new(0.6, 0.1, 0.0), Rotation3::new(Vec3::new(0.4, 0.0, 0.3)));
    let cyl = scene.add_target("can", Shape::Cylinder { half_height: 0.1, radius: 0.05 }, &cyl_pose).unwrap();
    let hull_pose = Pose::translation(0.0, 0.6, 0.0);
    let hull_pts = vec![
        Vec3::new(0.1, 0.0, 0.0),
        Vec3::new(-0.05, 0.09, 0.0),
        Vec3::new(-0.05, -0.09, 0.0),
        Vec3::new(0.0, 0.0, 0.15),
        Vec3::new(0.0, 0.0, -0.1),
    ];
    let hull = scene.add_target("gem", Shape::ConvexHull { points: hull_pts.clone() }, &hull_pose).unwrap();
    let (mut seen, mut gap) = (0, 0.0_f64);
    for _ in 0..200 {
        let eye = random_unit(&mut rng) * rng.random_range(1.5..3.0);
        // Pick one body and a point of its surface by casting a ray at it from outside, from the eye's side.
        let (id, centre) =
            [(cube, pose), (ball, ball_pose), (cyl, cyl_pose), (hull, hull_pose)][rng.random_range(0..4)];
        let centre = centre.translation.vector;
        let w_from_c = look_at(&eye, &centre);
        let dir = (centre + random_unit(&mut rng) * 0.03 - eye).normalize();
        let Some(hit) = scene.cast_ray(&eye, &dir, 10.0).unwrap() else { continue };
        if hit.body != id {
            continue;
        }
        // The point where the ray enters the body is seen...
        let v = scene.visibility(&cam, &w_from_c, &hit.point_w).unwrap();
        assert!(v.is_visible(), "{:?} entry point {:?}: {v:?}", scene.body(id).unwrap().name(), hit.point_w);
        seen += 1;
        // How far parry's own surface is from the point along the visibility ray (what the tolerance absorbs).
        let to = hit.point_w - w_from_c.translation.vector;
        let again = scene.cast_ray(&w_from_c.translation.vector, &to, 10.0).unwrap().unwrap();
        gap = gap.max((again.distance - to.norm()).abs());
        // ... and the point where it leaves (cast back from beyond, at that body alone) is hidden by the body
        // itself.
        let beyond = hit.point_w + dir * 2.0;
        let body = scene.body(id).unwrap();
        let mut solo = Scene::new();
        solo.add_target("solo", body.shape().clone(), body.w_from_b()).unwrap();
        let back = solo.cast_ray(&beyond, &(-dir), 2.0).unwrap().unwrap();
        let v = scene.visibility(&cam, &w_from_c, &back.point_w).unwrap();
        assert!(matches!(v, Visibility::Occluded { by, .. } if by == id), "{v:?}");
    }
    eprintln!(
        "self-occlusion: {seen} entry points visible, their exit points hidden by their own body; max gap between \
         a surface point and parry's hit along its ray {gap:.2e} m (tolerance 1e-6 m)"
    );
    // 198 of the 200 rays hit the body aimed at (seeded).
    assert!(seen > 180, "{seen}");
    assert!(gap < 1e-8, "{gap}");
    // With no tolerance the surface point may hide itself (within rounding); the default is 1e-6 m.
    assert_eq!(scene.occlusion_tolerance(), 1e-6);
    assert!(Scene::new().with_occlusion_tolerance(-1.0).is_err());
}

#[test]
fn cylinders_stand_along_their_body_z_axis() {
    // Points of the side surface r = 0.05, |z| < 0.1 (body frame) of a cylinder, seen from 1 m along the
    // body's x axis: the near half is visible, the far half hidden by the cylinder itself.
    let cam = Camera::scenario();
    let w_from_b = Pose::from_parts(Translation3::new(0.2, -0.1, 0.3), Rotation3::new(Vec3::new(0.3, 0.5, -0.2)));
    let mut scene = Scene::new();
    let can = scene.add_target("can", Shape::Cylinder { half_height: 0.1, radius: 0.05 }, &w_from_b).unwrap();
    let eye = (w_from_b * Point3::new(1.0, 0.0, 0.0)).coords;
    let w_from_c = look_at(&eye, &w_from_b.translation.vector);
    for k in 0..36 {
        let phi = f64::from(k) * 10f64.to_radians();
        for z in [-0.08, 0.0, 0.08] {
            let p_w = (w_from_b * Point3::new(0.05 * phi.cos(), 0.05 * phi.sin(), z)).coords;
            let v = scene.visibility(&cam, &w_from_c, &p_w).unwrap();
            if phi.cos() > 0.2 {
                assert!(v.is_visible(), "φ = {phi}, z = {z}: {v:?}");
            } else if phi.cos() < -0.2 {
                assert!(matches!(v, Visibility::Occluded { by, .. } if by == can), "φ = {phi}, z = {z}: {v:?}");
            }
        }
    }
    // Down the body's z axis from 1 m: the end cap at z = 0.1; along its y axis, the side at y = 0.05.
    for (from, surface) in [(Vec3::z(), 0.1), (Vec3::y(), 0.05)] {
        let origin = (w_from_b * Point3::from(from)).coords;
        let hit = scene.cast_ray(&origin, &(w_from_b.translation.vector - origin), 3.0).unwrap().unwrap();
        assert!((hit.distance - (1.0 - surface)).abs() < 1e-9, "{from:?}: {}", hit.distance);
        assert!((w_from_b.rotation.inverse() * hit.normal_w - from).norm() < 1e-9);
    }
}

#[test]
fn range_readings_are_the_analytic_distances_to_a_plane_and_a_sphere() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    // A tilted plane (surface of a half-space) through q with outward normal n, and a sphere.
    let n = Vec3::new(0.2, -0.3, -1.0).normalize();
    let q = Vec3::new(0.0, 0.0, 1.2);
    let rot = Rotation3::rotation_between(&Vec3::z(), &n).unwrap();
    let (centre, radius) = (Vec3::new(2.0, 0.0, 1.0), 0.4);
    let mut floor = Scene::new();
    floor
        .add_obstacle(
            "wall",
            Shape::HalfSpace { outward_normal: Vec3::z() },
            &Pose::from_parts(Translation3::from(q), rot),
        )
        .unwrap();
    let mut ball = Scene::new();
    ball.add_target(
        "ball",
        Shape::Ball { radius },
        &Pose::from_parts(Translation3::from(centre), Rotation3::identity()),
    )
    .unwrap();
    let (mut worst_plane, mut worst_sphere, mut worst_normal, mut readings) = (0.0_f64, 0.0_f64, 0.0_f64, [0, 0]);
    for _ in 0..500 {
        let w_from_c = Pose::from_parts(
            Translation3::new(rng.random_range(-0.2..0.2), rng.random_range(-0.2..0.2), rng.random_range(-0.2..0.2)),
            Rotation3::new(random_unit(&mut rng) * rng.random_range(0.0..0.5)),
        );
        let origin_c = Vec3::new(rng.random_range(-0.1..0.1), rng.random_range(-0.1..0.1), 0.0);
        let axis_c = (Vec3::z() + random_unit(&mut rng) * 0.4).normalize();
        let sensor = RangeSensor::new(&origin_c, &axis_c, 5.0).unwrap();
        let p = (w_from_c * Point3::from(origin_c)).coords;
        let a = w_from_c.rotation * axis_c;
        // Plane nᵀX = nᵀq: d = nᵀ(q − p)/(nᵀa).
        let d = n.dot(&(q - p)) / n.dot(&a);
        match floor.range(&w_from_c, &sensor).unwrap() {
            Some(r) => {
                assert!(d > 0.0);
                worst_plane = worst_plane.max((r.distance - d).abs());
                worst_normal = worst_normal.max((w_from_c.rotation * r.normal_c - n).norm());
                readings[0] += 1;
            }
            None => assert!(!(d > 0.0 && d <= 5.0), "missed the plane at {d}"),
        }
        // Sphere: the smallest root of |p + d a − c|² = R².
        let sensor = RangeSensor::new(
            &origin_c,
            &(w_from_c.rotation.inverse() * (centre - p + random_unit(&mut rng) * 0.3)),
            5.0,
        )
        .unwrap();
        let a = w_from_c.rotation * sensor.axis_c();
        let (b, c) = (a.dot(&(p - centre)), (p - centre).norm_squared() - radius * radius);
        let disc = b * b - c;
        match ball.range(&w_from_c, &sensor).unwrap() {
            Some(r) => {
                let d = -b - disc.sqrt();
                worst_sphere = worst_sphere.max((r.distance - d).abs());
                let x_w = p + a * r.distance;
                worst_normal = worst_normal.max((w_from_c.rotation * r.normal_c - (x_w - centre) / radius).norm());
                assert!((r.point_c - (origin_c + sensor.axis_c() * r.distance)).norm() < 1e-15);
                readings[1] += 1;
            }
            None => assert!(disc < 1e-12, "missed the sphere (disc {disc})"),
        }
    }
    eprintln!(
        "range: {} plane readings, max |d − d_plane| = {worst_plane:.2e} m; {} sphere readings, max |d − d_sphere| = \
         {worst_sphere:.2e} m; max normal error {worst_normal:.2e}",
        readings[0], readings[1]
    );
    assert!(readings[0] > 400 && readings[1] > 300, "{readings:?}");
    assert!(worst_plane < 1e-12 && worst_sphere < 1e-12 && worst_normal < 1e-12);
}

#[test]
fn range_interaction_predicts_the_reading_under_motion() {
    // ḋ = L_d v on a sphere: the reading after a small motion, against the first-order prediction.
    let mut scene = Scene::new();
    scene.add_target("ball", Shape::Ball { radius: 0.3 }, &Pose::translation(0.1, -0.05, 1.0)).unwrap();
    let sensor = RangeSensor::new(&Vec3::new(0.05, 0.02, 0.0), &Vec3::new(0.1, -0.05, 1.0), 3.0).unwrap();
    let w_from_c = Pose::identity();
    let r0 = scene.range(&w_from_c, &sensor).unwrap().unwrap().feature().unwrap();
    let v = Vec6::new(0.1, -0.2, 0.3, 0.2, -0.1, 0.3);
    let mut worst: f64 = 0.0;
    for h in [1e-3, 1e-4, 1e-5] {
        let moved = w_from_c * exp_se3(&v, h);
        let d = scene.range(&moved, &sensor).unwrap().unwrap().distance;
        let predicted = r0.s() + (r0.interaction() * v)[0] * h;
        worst = worst.max((d - predicted).abs() / h);
        if h == 1e-5 {
            eprintln!("range: |d(h) − (d + h L_d v)|/h = {:.2e} at h = 1e-5", (d - predicted).abs() / h);
        }
    }
    assert!(worst < 2e-3, "{worst}");
}

#[test]
fn four_range_sensors_on_a_plane_give_rank_3_and_the_planar_rest_kernel() {
    let rig = RangeSensor::planar_rest_rig(0.1, 2.0).unwrap();
    // A plane facing the camera at 0.8 m, then a tilted one.
    for (normal, label) in [(Vec3::z(), "facing"), (Vec3::new(0.3, -0.2, 1.0).normalize(), "tilted")] {
        let mut scene = Scene::new();
        // The solid beyond the plane through (0, 0, 0.8), its outward normal towards the camera.
        scene
            .add_obstacle("table", Shape::HalfSpace { outward_normal: -normal }, &Pose::translation(0.0, 0.0, 0.8))
            .unwrap();
        let ranges = scene.range_features(&Pose::identity(), &rig).unwrap();
        let mut l = SMatrix::<f64, 4, 6>::zeros();
        for (i, r) in ranges.iter().enumerate() {
            l.row_mut(i).copy_from(&r.interaction());
        }
        let svd = svd_of(&l);
        let sv = svd.singular_values();
        assert_eq!(svd.rank(1e-9), 3, "{label}: singular values {sv:?}");
        // The kernel: nᵀv = 0 and ω ∥ n (the plane's normal in the camera frame, −normal here), i.e.
        // (vx, vy, ωz) for the facing plane.
        let n = -normal;
        let t1 = Unit::new_normalize(n.cross(&Vec3::x()));
        let t2 = n.cross(&t1);
        let kernel = [
            Vec6::new(t1.x, t1.y, t1.z, 0.0, 0.0, 0.0),
            Vec6::new(t2.x, t2.y, t2.z, 0.0, 0.0, 0.0),
            Vec6::new(0.0, 0.0, 0.0, n.x, n.y, n.z),
        ];
        let worst = kernel.iter().map(|k| (l * k).norm()).fold(0.0, f64::max);
        // Rank 3 with three independent kernel vectors: the kernel is exactly their span.
        eprintln!("planar rest ({label}): singular values {sv:.3?}, max ‖L k‖ over the kernel = {worst:.2e}");
        assert!(worst < 1e-14, "{worst}");
        assert!(sv[2] > 1e-3, "{sv:?}");
        if label == "facing" {
            // (vx, vy, ωz) exactly, and the readings are all 0.8.
            for r in &ranges {
                assert!((r.s() - 0.8).abs() < 1e-15);
                let row = r.interaction();
                assert!(row[(0, 0)] == 0.0 && row[(0, 1)] == 0.0 && row[(0, 5)] == 0.0, "{row}");
            }
        }
    }
}

#[test]
fn bad_inputs_are_errors_that_name_them() {
    let msg = |e: Error| e.to_string();
    let mut scene = Scene::new();
    let id = Pose::identity();
    assert!(msg(scene.add_target("b", Shape::Ball { radius: 0.0 }, &id).unwrap_err()).contains("ball radius"));
    assert!(
        msg(scene.add_target("b", Shape::Cuboid { half_extents: Vec3::new(1.0, f64::NAN, 1.0) }, &id).unwrap_err())
            .contains("cuboid half extent y")
    );
    assert!(
        msg(scene.add_target("c", Shape::Cylinder { half_height: -1.0, radius: 1.0 }, &id).unwrap_err())
            .contains("cylinder half height")
    );
    let flat = Shape::ConvexHull { points: vec![Vec3::zeros(), Vec3::x(), Vec3::y(), Vec3::new(1.0, 1.0, 0.0)] };
    assert!(msg(scene.add_target("h", flat, &id).unwrap_err()).contains("convex hull points"));
    let few = Shape::ConvexHull { points: vec![Vec3::zeros(), Vec3::x(), Vec3::y()] };
    assert!(matches!(scene.add_target("h", few, &id).unwrap_err(), Error::TooFewInputs { needed: 4, got: 3, .. }));
    assert!(
        msg(scene.add_obstacle("p", Shape::HalfSpace { outward_normal: Vec3::zeros() }, &id).unwrap_err())
            .contains("half-space normal")
    );
    let mut bad = id;
    bad.rotation = Rotation3::from_matrix_unchecked(nalgebra::Matrix3::identity() * 2.0);
    assert!(msg(scene.add_target("b", Shape::Ball { radius: 1.0 }, &bad).unwrap_err()).contains("wMb"));
    assert!(scene.is_empty());
    // Sensors.
    assert!(msg(RangeSensor::new(&Vec3::zeros(), &Vec3::zeros(), 1.0).unwrap_err()).contains("range sensor axis"));
    assert!(msg(RangeSensor::new(&Vec3::zeros(), &Vec3::z(), f64::NAN).unwrap_err()).contains("max_range"));
    assert!(RangeSensor::planar_rest_rig(0.0, 1.0).is_err());
    // A sensor inside a body; a sensor that reads nothing; an unknown body.
    let b = scene.add_target("ball", Shape::Ball { radius: 1.0 }, &id).unwrap();
    let s = RangeSensor::optical_axis(10.0).unwrap();
    assert!(msg(scene.range(&id, &s).unwrap_err()).contains("inside body `ball`"));
    let far = Pose::translation(0.0, 0.0, 5.0);
    assert!(scene.range(&far, &s).unwrap().is_none());
    assert!(msg(scene.range_features(&far, &[s]).unwrap_err()).contains("sensor 0 meets no surface"));
    let mut other = Scene::new();
    other.add_target("x", Shape::Ball { radius: 1.0 }, &id).unwrap();
    let b2 = other.add_target("y", Shape::Ball { radius: 1.0 }, &id).unwrap();
    assert!(msg(scene.set_pose(b2, &id).unwrap_err()).contains("body id"));
    assert!(scene.set_pose(b, &id).is_ok());
    assert!(scene.cast_ray(&Vec3::zeros(), &Vec3::zeros(), 1.0).is_err());
    assert!(scene.cast_ray(&Vec3::zeros(), &Vec3::z(), 0.0).is_err());
}
