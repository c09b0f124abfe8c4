//! The free flyer generic over a FeatureModel: a closure reproduces the points model, the sphere's hybrid
//! task keeps its 3 constraints, a scene hides points, and Config::validate names the bad input.

use std::sync::Arc;
use vs_core::features::point::Point;
use vs_core::hybrid::Projector;
use vs_core::law::InteractionSource;
use vs_core::math::{Pose, Vec3, Vec6};
use vs_sim::camera::PixelNoise;
use vs_sim::feature_model::{EllipseModel, FnModel, Mixed, Points, PolygonLines, PolygonMoments, Rows};
use vs_sim::scene::{Scene, Shape};
use vs_sim::simulator::{Config, Integration, Occlusion, SecondaryTask, Status, simulate, simulate_points};

use vs_sim::scenario::{poses_a as scenario_a, square};

#[test]
fn a_closure_writing_the_points_rows_is_the_points_model() {
    let (c, cd) = scenario_a();
    let cfg = Config { interaction: InteractionSource::Mean, iterations: 200, ..Config::default() };
    let points = simulate_points(&square(), &c, &cd, &cfg).unwrap();
    let pts = square();
    let mut closure = FnModel::new(
        |pose: &Pose, rows: &mut Rows| {
            for p in &pts {
                rows.push_feature(&Point::from_camera_point(&(pose * nalgebra::Point3::from(*p)).coords)?)?;
            }
            Ok(())
        },
        &[],
    );
    let run = simulate(&mut closure, &c, &cd, &cfg).unwrap();
    // Equal up to the pixel round trip of the points model (x → u → x).
    let dv = run.velocities.iter().zip(&points.velocities).map(|(a, b)| (a - b).amax()).fold(0.0, f64::max);
    assert!(dv < 1e-12, "{dv:e}");
    assert_eq!(run.len(), points.len());
    assert_eq!(run.status, Status::Completed);
}

#[test]
fn a_mixed_task_of_lines_and_moments_converges() {
    let (c, cd) = scenario_a();
    let trapezoid =
        [Vec3::new(-0.1, -0.1, 0.0), Vec3::new(0.12, -0.08, 0.0), Vec3::new(0.1, 0.1, 0.0), Vec3::new(-0.06, 0.1, 0.0)];
    let mut task = Mixed::new();
    task.push(PolygonLines::new(&square()).unwrap());
    task.push(PolygonMoments::new(&trapezoid).unwrap());
    let cfg = Config { interaction: InteractionSource::Desired, ..Config::default() };
    let run = simulate(&mut task, &c, &cd, &cfg).unwrap();
    assert_eq!(run.dim, 8 + 4);
    assert_eq!(run.visible.len(), run.len() * 8);
    assert!(run.error_norm(run.len() - 1).unwrap() < 1e-3, "{}", run.error_norm(run.len() - 1).unwrap());
}

#[test]
fn the_sphere_hybrid_task_keeps_three_constraints_while_the_secondary_velocity_turns_the_camera() {
    let c = Pose::translation(0.15, -0.1, 1.3);
    let cd = Pose::translation(0.0, 0.0, 1.0);
    let mut sphere = EllipseModel::sphere(&Vec3::zeros(), 0.1).unwrap();
    let velocity = Vec6::new(0.2, 0.0, 0.0, 0.0, 0.0, 0.0);
    let cfg = Config {
        iterations: 600,
        secondary: Some(SecondaryTask { velocity, projector: Projector::Classic }),
        ..Config::default()
    };
    let run = simulate(&mut sphere, &c, &cd, &cfg).unwrap();
    assert!(run.diagnostics.iter().all(|d| d.rank == 3));
    assert_eq!(run.primary.len(), run.len());
    assert!(run.error_norm(run.len() - 1).unwrap() < 5e-6);
    // The camera turned round the sphere (which stays centred at its distance).
    assert!(run.final_pose.rotation.angle() > 0.3, "{}", run.final_pose.rotation.angle());
    // A secondary task needs the current L_s.
    let bad = Config { interaction: InteractionSource::Desired, ..cfg };
    let err = simulate(&mut sphere, &c, &cd, &bad).unwrap_err();
    assert!(err.to_string().contains("secondary"), "{err}");
}

#[test]
fn a_body_between_the_camera_and_a_point_stops_the_free_flyer() {
    let (c, cd) = scenario_a();
    let mut scene = Scene::new();
    // A small ball just in front of point 2 (object frame), on its line of sight from the start.
    let p = square()[2];
    let camera_centre = c.inverse().translation.vector;
    let at = p + (camera_centre - p).normalize() * 0.05;
    scene.add_obstacle("ball", Shape::Ball { radius: 0.01 }, &Pose::translation(at.x, at.y, at.z)).unwrap();
    let cfg = Config { occlusion: Some(Occlusion(Arc::new(scene))), ..Config::default() };
    let run = simulate_points(&square(), &c, &cd, &cfg).unwrap();
    assert_eq!(run.status, Status::PointOccluded { iteration: 0, point: 2 });
}

#[test]
fn validation_names_the_input() {
    let (c, cd) = scenario_a();
    let bad = [
        (Config { dt: 0.0, ..Config::default() }, "dt"),
        (Config { noise: PixelNoise { sigma: -1.0, quantize: false }, ..Config::default() }, "noise"),
        (Config { stop_error: Some(f64::NAN), ..Config::default() }, "stop_error"),
        (Config { integration: Integration::Continuous { substeps: 0 }, ..Config::default() }, "substeps"),
        (Config { interaction: InteractionSource::UserDefined, ..Config::default() }, "interaction"),
        (Config { target_twist: Some(Vec6::repeat(f64::INFINITY)), ..Config::default() }, "target_twist"),
    ];
    for (cfg, input) in bad {
        let err = simulate_points(&square(), &c, &cd, &cfg).unwrap_err();
        assert!(err.to_string().contains(input), "{input}: {err}");
    }
    assert!(Points::new(&[]).unwrap_err().to_string().contains("points"));
}

/// A feature of `dim` components, whatever `MAX_FEATURE_DIM` says.
struct Wide(usize);

impl vs_core::features::Feature for Wide {
    fn name(&self) -> &'static str {
        "wide"
    }
    fn dim(&self) -> usize {
        self.0
    }
    fn write(&self, s: &mut [f64], l: &mut [[f64; 6]]) {
        s.fill(1.0);
        l.fill([2.0; 6]);
    }
}

#[test]
fn a_feature_wider_than_the_scratch_is_an_error_not_a_panic() {
    let max = vs_core::features::MAX_FEATURE_DIM;
    let mut rows = Rows::default();
    rows.push_feature(&Wide(max)).unwrap();
    assert_eq!((rows.s.len(), rows.l.len(), rows.angles.len()), (max, max, max));
    let err = rows.push_feature(&Wide(max + 1)).unwrap_err();
    assert!(
        matches!(err, vs_core::Error::CapacityExceeded { input: "wide", needed, capacity } if needed == max + 1 && capacity == max),
        "{err:?}"
    );
    assert_eq!(rows.len(), max, "nothing is appended on error");
}
