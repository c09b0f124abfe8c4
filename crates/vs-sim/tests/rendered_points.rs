//! 4-point IBVS through rendered images (`vs_sim::rendered_points`) against the analytic run of the same
//! task (`simulate_points`): the centroid bias and the final-pose difference; tracking loss as a status.

use vs_core::law::InteractionSource;
use vs_core::math::{Pose, Vec3};
use vs_sim::photometric_loop::pose_error;
use vs_sim::rendered_points::{DotConfig, RenderedRun, simulate_rendered_points};
use vs_sim::scenario;
use vs_sim::simulator::{Config, Law, Status, simulate_points};

fn max_dist(a: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
    a.iter().zip(b).map(|(p, q)| (p[0] - q[0]).hypot(p[1] - q[1])).fold(0.0, f64::max)
}

fn mean_dist(a: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
    a.iter().zip(b).map(|(p, q)| (p[0] - q[0]).hypot(p[1] - q[1])).sum::<f64>() / a.len() as f64
}

/// Scenario A at half the resolution (320 × 240, `px = py = 400`: the same field of view) and `λ = 1.5` for
/// 150 iterations, so that the debug-build test renders fewer pixels and frames.
fn cfg(interaction: InteractionSource) -> Config {
    let camera = vs_sim::camera::Camera::new(400.0, 400.0, 160.0, 120.0, 320, 240).unwrap();
    Config {
        interaction,
        camera,
        gain: vs_core::gain::Gain::constant(1.5).unwrap(),
        iterations: 150,
        ..Config::default()
    }
}

fn run(interaction: InteractionSource, c_from_o: &Pose) -> (RenderedRun, vs_sim::simulator::Run) {
    let cfg = cfg(interaction);
    let (_, cd_from_o) = scenario::poses_a();
    let square = scenario::square();
    let rendered = simulate_rendered_points(&square, c_from_o, &cd_from_o, &cfg, &DotConfig::default()).unwrap();
    let analytic = simulate_points(&square, c_from_o, &cd_from_o, &cfg).unwrap();
    (rendered, analytic)
}

#[test]
fn scenario_a_through_rendered_discs_matches_the_analytic_run() {
    let (c_from_o, cd_from_o) = scenario::poses_a();
    for interaction in [InteractionSource::Current, InteractionSource::Desired] {
        let (r, a) = run(interaction, &c_from_o);
        assert_eq!(r.run.status, Status::Completed, "{interaction:?}");
        assert_eq!((r.run.len(), a.len()), (150, 150));
        assert_eq!(r.centroids.len(), 150 * 4);
        // The centroid against the centre of each disc's image ellipse: sub-pixel (anti-aliased edges).
        let to_ellipse = max_dist(&r.centroids, &r.ellipse_centres);
        let to_ellipse_mean = mean_dist(&r.centroids, &r.ellipse_centres);
        // Against the image of the disc's centre (what the analytic run servoes on): the perspective bias.
        let to_centre = max_dist(&r.centroids, &r.centre_images);
        let persp = max_dist(&r.ellipse_centres, &r.centre_images);
        let (dt, dr) = pose_error(&r.run.final_pose, &a.final_pose);
        let (gt, gr) = pose_error(&r.run.final_pose, &cd_from_o);
        let first = |run: &vs_sim::simulator::Run| run.first_below(1e-3);
        eprintln!(
            "{interaction:?}: centroid − ellipse centre max {to_ellipse:.3} px (mean {to_ellipse_mean:.3}); centroid − \
             image of centre max {to_centre:.3} px; ellipse centre − image of centre max {persp:.3} px; final pose vs \
             analytic {:.3e} mm / {:.3e}°, vs c*Mo {:.3e} mm / {:.3e}°; ‖e‖ < 1e-3 at {:?} (analytic {:?})",
            dt * 1e3,
            dr.to_degrees(),
            gt * 1e3,
            gr.to_degrees(),
            first(&r.run),
            first(&a)
        );
        assert!(to_ellipse < 0.1, "{to_ellipse}");
        assert!(persp > 0.1 && to_centre > to_ellipse, "the perspective bias is measured");
        assert!(dt < 1e-4 && dr.to_degrees() < 0.01, "{dt} {dr}");
        // The image trajectories stay within a pixel of the analytic ones.
        let analytic_uv: Vec<[f64; 2]> = a
            .poses
            .iter()
            .flat_map(|p| {
                scenario::square().map(|q| {
                    let c = p * nalgebra::Point3::from(q);
                    let uv = cfg(interaction).camera.pixel(c.x / c.z, c.y / c.z);
                    [uv.x, uv.y]
                })
            })
            .collect();
        assert!(max_dist(&r.centroids, &analytic_uv) < 2.0, "{}", max_dist(&r.centroids, &analytic_uv));
    }
}

#[test]
fn a_tracking_loss_is_a_status_naming_the_blob() {
    // A target that jumps 16 cm (about 130 pixels) per control period, beyond the 20-pixel search window.
    let (_, cd_from_o) = scenario::poses_a();
    let cfg = Config {
        target_twist: Some(vs_core::math::Vec6::new(4.0, 0.0, 0.0, 0.0, 0.0, 0.0)),
        ..cfg(InteractionSource::Current)
    };
    let c_from_o = cd_from_o;
    let r = simulate_rendered_points(&scenario::square(), &c_from_o, &cd_from_o, &cfg, &DotConfig::default()).unwrap();
    let Status::Failed { iteration, message } = &r.run.status else { panic!("{:?}", r.run.status) };
    assert!(message.contains("blob") && message.contains("lost"), "{message}");
    assert_eq!(*iteration, 1, "frame 0 is matched, frame 1 is searched 130 px from the disc");
    assert_eq!(r.run.len(), *iteration);
    assert_eq!(r.centroids.len(), 4 * iteration);
}

#[test]
fn bad_input_is_refused_before_the_run() {
    let (c_from_o, cd_from_o) = scenario::poses_a();
    let sq = scenario::square();
    let err = |pts: &[Vec3], cfg: &Config, dots: &DotConfig| {
        simulate_rendered_points(pts, &c_from_o, &cd_from_o, cfg, dots).unwrap_err().to_string()
    };
    let d = DotConfig::default();
    let cfg = Config::default();
    assert!(err(&[], &cfg, &d).contains("points"));
    assert!(err(&[Vec3::new(0.0, 0.0, 0.1)], &cfg, &d).contains("z = 0"));
    assert!(err(&sq, &cfg, &DotConfig { radius: -1.0, ..d }).contains("radius"));
    assert!(err(&sq, &cfg, &DotConfig { match_distance: 0.0, ..d }).contains("match_distance"));
    assert!(err(&sq, &cfg, &DotConfig { search_radius: 0, ..d }).contains("search_radius"));
    let noisy = Config { noise: vs_sim::camera::PixelNoise { sigma: 0.5, quantize: false }, ..Config::default() };
    assert!(err(&sq, &noisy, &d).contains("noise"));
    let pbvs = Config { law: Law::PbvsCdTc, ..Config::default() };
    assert!(err(&sq, &pbvs, &d).contains("law"));
    // Two discs that overlap in the desired image: no unambiguous match.
    let close =
        [Vec3::new(0.0, 0.0, 0.0), Vec3::new(0.01, 0.0, 0.0), Vec3::new(0.1, 0.1, 0.0), Vec3::new(-0.1, 0.1, 0.0)];
    assert!(err(&close, &cfg, &d).contains("matches no blob"), "{}", err(&close, &cfg, &d));
}
