//! Image-based servoing on points measured in rendered images: each object point is a bright disc on the
//! object's plane; at each control instant the frame is rendered ([`Renderer`]), the discs are found as blobs
//! with intensity-weighted centroids ([`BlobDetector`]), and their pixels become the point features the
//! law reads (through the controller's intrinsics and depth scale, [`Sensor::modelled`], with the true
//! depth of each disc's centre). The loop is the [`crate::simulator`]'s, with every IBVS setting.
//!
//! Association, never a guess: the desired image's blobs are matched to the model points' predicted pixels
//! ([`match_blobs`]: each the other's nearest, within [`DotConfig::match_distance`]); so are the first
//! frame's, which then start a [`BlobTracker`] that follows them (search windows around their last
//! centroids). A lost blob, two merged blobs, a blob cut by the image border or an ambiguous match stops the
//! run with [`Status::Failed`](crate::simulator::Status::Failed) naming the blob.
//!
//! What the centroid measures: the centroid of a disc's image is the centre of its ellipse, which under
//! perspective is not the image of the disc's centre (the part nearer the camera looks larger). The
//! analytic loop ([`crate::simulator::simulate_points`]) servoes on the images of the centres; a
//! [`RenderedRun`] keeps, per iteration, the blob centroids, the ellipse centres and the images of the
//! centres, so that both biases can be measured.
#![warn(clippy::indexing_slicing, clippy::arithmetic_side_effects)]

use crate::blob::{Blob, BlobConfig, BlobDetector, BlobTracker, Centroid, TrackerConfig, match_blobs};
use crate::error::{Error, Result};
use crate::feature_model::{FeatureModel, Observed, Rows, Sensor};
use crate::projection::Circle3;
use crate::render::{DEFAULT_SAMPLES, Disc, RenderOptions, Renderer, Target};
use crate::simulator::{Config, Integration, Run, simulate};
use nalgebra::Point3;
use vs_core::image::ImageView;
use vs_core::math::{Pose, Vec2, Vec3};

/// How the points are drawn and found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DotConfig {
    /// Radius of each disc (m), on the plane `z = 0` of the object frame.
    pub radius: f64,
    /// How the frames are rendered (default: anti-aliased edges, [`DEFAULT_SAMPLES`] per side).
    pub render: RenderOptions,
    /// What a blob is (default: brighter than 128, intensity-weighted centroids against the black
    /// background, at least 4 pixels).
    pub blob: BlobConfig,
    /// Half-size of the tracker's search window (pixels).
    pub search_radius: usize,
    /// Largest distance (pixels) of a blob to its point's predicted pixel when blobs are matched.
    pub match_distance: f64,
}

/// The discs' radius by default (m).
pub const DEFAULT_RADIUS: f64 = 0.02;
/// The tracker's search half-size by default (pixels): larger than a disc of the default radius at 0.5 m with
/// `px = 800` (32 pixels) plus its motion in a period, so that the window does not cut it.
pub const DEFAULT_SEARCH_RADIUS: usize = 60;
/// The largest blob-to-prediction distance of a match by default (pixels).
pub const DEFAULT_MATCH_DISTANCE: f64 = 20.0;

impl Default for DotConfig {
    /// Discs of [`DEFAULT_RADIUS`], drawn in white (255) on black, anti-aliased; blobs brighter than 128
    /// with intensity-weighted centroids; [`DEFAULT_SEARCH_RADIUS`], [`DEFAULT_MATCH_DISTANCE`].
    fn default() -> Self {
        Self {
            radius: DEFAULT_RADIUS,
            render: RenderOptions { samples: DEFAULT_SAMPLES, ..RenderOptions::VISP },
            blob: BlobConfig { centroid: Centroid::Intensity { background: 0 }, ..BlobConfig::default() },
            search_radius: DEFAULT_SEARCH_RADIUS,
            match_distance: DEFAULT_MATCH_DISTANCE,
        }
    }
}

/// The grey level of the discs.
const DISC_VALUE: u8 = 255;

/// A [`FeatureModel`] of points measured in rendered frames (see the [module documentation](self)).
#[derive(Debug, Clone)]
pub struct RenderedPoints {
    points_o: Vec<Vec3>,
    discs: Vec<Circle3>,
    targets: Vec<Target>,
    renderer: Renderer,
    detector: BlobDetector,
    tracker_config: TrackerConfig,
    tracker: Option<BlobTracker>,
    match_distance: f64,
    image: Vec<u8>,
    found: Vec<Blob>,
    /// The centroids of `found`, for the match.
    found_centroids: Vec<[f64; 2]>,
    predicted: Vec<[f64; 2]>,
    matched: Vec<Blob>,
    /// The centroids of the control frames, `n` per frame (pixels).
    centroids: Vec<[f64; 2]>,
    /// The centroids of the desired frame.
    desired: Vec<[f64; 2]>,
}

impl RenderedPoints {
    /// Discs of `dots.radius` centred on `points_o` (object frame, on its plane `z = 0`, normal `z`), seen
    /// by `camera`.
    ///
    /// Errors: no point, a non-finite one, a point off the plane `z = 0`, a radius that is not finite and
    /// `> 0`, bad render, blob or tracker options, a match distance that is not `> 0`.
    pub fn new(points_o: &[Vec3], camera: &crate::camera::Camera, dots: &DotConfig) -> Result<Self> {
        if points_o.is_empty() {
            return Err(Error::Invalid { input: "points", why: "at least one point is needed".into() });
        }
        let normal = Vec3::z();
        let mut discs = Vec::with_capacity(points_o.len());
        let mut targets = Vec::with_capacity(points_o.len());
        for (i, p) in points_o.iter().enumerate() {
            vs_core::error::check_finite("points", p.as_slice())?;
            if p.z != 0.0 {
                return Err(Error::Invalid {
                    input: "points",
                    why: format!("point {i} must lie on the object plane z = 0 (its disc's plane), z = {}", p.z),
                });
            }
            let disc = Disc::new(p, &normal, dots.radius, DISC_VALUE)?;
            discs.push(*disc.circle());
            targets.push(Target::Disc(disc));
        }
        if !(dots.match_distance > 0.0 && dots.match_distance.is_finite()) {
            return Err(Error::InvalidOption {
                option: "match_distance",
                why: "must be finite and > 0 pixels",
                value: dots.match_distance,
            });
        }
        let tracker_config =
            TrackerConfig { blob: dots.blob, search_radius: dots.search_radius, ..TrackerConfig::default() };
        // Checks the tracker's options now rather than at the first frame.
        BlobTracker::new(tracker_config, Vec::new())?;
        let renderer = Renderer::new(*camera, dots.render)?;
        let n = (camera.width as usize).saturating_mul(camera.height as usize);
        Ok(Self {
            points_o: points_o.to_vec(),
            discs,
            targets,
            renderer,
            detector: BlobDetector::new(dots.blob)?,
            tracker_config,
            tracker: None,
            match_distance: dots.match_distance,
            image: vec![0; n],
            found: Vec::new(),
            found_centroids: Vec::new(),
            predicted: Vec::with_capacity(points_o.len()),
            matched: Vec::with_capacity(points_o.len()),
            centroids: Vec::new(),
            desired: Vec::new(),
        })
    }

    /// The blobs of the frame just rendered, in model order: matched to the predicted pixels (the desired
    /// frame, the first control frame) or tracked.
    fn blobs(&mut self, c_from_o: &Pose, sensor: &Sensor, track: bool) -> Result<()> {
        let (w, h) = (self.renderer.camera().width as usize, self.renderer.camera().height as usize);
        let view = ImageView::new(&self.image, w, h)?;
        self.matched.clear();
        match (&mut self.tracker, track) {
            (Some(tracker), true) => self.matched.extend_from_slice(tracker.track(&view)?),
            (tracker, _) => {
                self.detector.detect_into(&view, &mut self.found)?;
                self.predicted.clear();
                for p in &self.points_o {
                    let p_c = (c_from_o * Point3::from(*p)).coords;
                    let uv = sensor.camera().pixel(p_c.x / p_c.z, p_c.y / p_c.z);
                    self.predicted.push([uv.x, uv.y]);
                }
                self.found_centroids.clear();
                self.found_centroids.extend(self.found.iter().map(|b| b.centroid));
                for b in match_blobs(&self.found_centroids, &self.predicted, self.match_distance)? {
                    let blob = self.found.get(b).ok_or(Error::UnmatchedPoint {
                        index: self.matched.len(),
                        u: f64::NAN,
                        v: f64::NAN,
                        nearest: None,
                    })?;
                    self.matched.push(*blob);
                }
                if track {
                    *tracker = Some(BlobTracker::new(self.tracker_config, self.matched.clone())?);
                }
            }
        }
        if let Some(i) = self.matched.iter().position(|b| b.touches_border) {
            return Err(Error::Invalid {
                input: "blob",
                why: format!("blob {i} touches the image border: it may be cut, its centroid is not the disc's"),
            });
        }
        Ok(())
    }
}

impl FeatureModel for RenderedPoints {
    /// Renders the frame at `c_from_o` and measures the discs' centroids. `noisy` marks a control frame (the
    /// loop's); the one observation without it is the desired frame, which is matched, not tracked.
    fn observe(&mut self, c_from_o: &Pose, sensor: &mut Sensor, noisy: bool, rows: &mut Rows) -> Result<Observed> {
        let depth = |p: &Vec3| (c_from_o * Point3::from(*p)).z;
        if let Some(i) = self.points_o.iter().position(|p| !(depth(p) > 0.0)) {
            return Ok(Observed::Behind(i));
        }
        self.renderer.render(&self.targets, c_from_o, &mut self.image)?;
        self.blobs(c_from_o, sensor, noisy)?;
        if !noisy {
            self.desired.clear();
        }
        for (blob, p) in self.matched.iter().zip(&self.points_o) {
            let [u, v] = blob.centroid;
            rows.push_feature(&sensor.modelled(&Vec2::new(u, v), depth(p))?)?;
        }
        let out = if noisy { &mut self.centroids } else { &mut self.desired };
        crate::simulator::grow(out, self.matched.len(), 0)?;
        out.extend(self.matched.iter().map(|b| b.centroid));
        Ok(Observed::Seen)
    }

    fn points(&self) -> &[Vec3] {
        &self.points_o
    }
}

/// A run on rendered points: the loop's [`Run`] and, per recorded iteration and point (`N × n`, row-major,
/// pixels), what was measured and the two references it can be compared with.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderedRun {
    /// The loop's record (features, errors, velocities, poses, status).
    pub run: Run,
    /// The blob centroids.
    pub centroids: Vec<[f64; 2]>,
    /// The centres of the discs' image ellipses (what an unbiased area centroid gives).
    pub ellipse_centres: Vec<[f64; 2]>,
    /// The images of the discs' centres (what the analytic loop servoes on).
    pub centre_images: Vec<[f64; 2]>,
    /// The blob centroids in the desired frame (`n`).
    pub desired_centroids: Vec<[f64; 2]>,
}

/// Runs image-based servoing of a free-flying camera on the discs round `points_o` (see the
/// [module documentation](self)) with `cfg`'s law, gain, interaction matrix, camera and controller model.
///
/// Errors, before anything runs: those of [`RenderedPoints::new`] and of [`simulate`]; pixel noise in `cfg`
/// (the frames carry the renderer's noise, [`RenderOptions::noise_sigma`]); a continuous integration (frames
/// are taken at the control instants only); no unambiguous match of the desired frame's blobs.
pub fn simulate_rendered_points(
    points_o: &[Vec3],
    c_from_o: &Pose,
    cd_from_o: &Pose,
    cfg: &Config,
    dots: &DotConfig,
) -> Result<RenderedRun> {
    if cfg.noise.sigma != 0.0 || cfg.noise.quantize {
        return Err(Error::Invalid {
            input: "noise",
            why: "a rendered run measures pixels in images: give the noise to the renderer (render noise_sigma)".into(),
        });
    }
    if cfg.integration != Integration::Exponential {
        return Err(Error::Invalid {
            input: "integration",
            why: "a rendered run takes frames at the control instants: only \"exponential\" integration".into(),
        });
    }
    let mut model = RenderedPoints::new(points_o, &cfg.camera, dots)?;
    let run = simulate(&mut model, c_from_o, cd_from_o, cfg)?;
    let n = points_o.len();
    let rows = run.poses.len().saturating_mul(n);
    let (mut ellipse_centres, mut centre_images) = (Vec::with_capacity(rows), Vec::with_capacity(rows));
    for pose in &run.poses {
        for (disc, p) in model.discs.iter().zip(&model.points_o) {
            let c = disc.project(pose)?.centre();
            let uv = cfg.camera.pixel(c.x, c.y);
            ellipse_centres.push([uv.x, uv.y]);
            let p_c = (pose * Point3::from(*p)).coords;
            let uv = cfg.camera.pixel(p_c.x / p_c.z, p_c.y / p_c.z);
            centre_images.push([uv.x, uv.y]);
        }
    }
    // The frame whose observation failed left no row in the run; its centroids, if any, are dropped.
    model.centroids.truncate(rows);
    Ok(RenderedRun {
        run,
        centroids: model.centroids,
        ellipse_centres,
        centre_images,
        desired_centroids: model.desired,
    })
}
