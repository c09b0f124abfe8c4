//! The image renderer: ray casting of [`Target`]s (textured planes with ViSP 3.5's `vpImageSimulator`
//! semantics, filled polygons, discs, dots) through a [`Camera`] (its radial distortion included), into a
//! caller-owned buffer.
//!
//! - Pixel `(i, j)` (row `i`, column `j`) is sampled at the ray through its centre `(u, v) = (j, i)`,
//!   `(x, y) = camera.normalized(u, v)` (ViSP's convention and distortion model). Where several targets meet
//!   a ray the nearest (smallest depth `Z > 0`) wins; where none does the pixel is the background, 0.
//! - Anti-aliasing by supersampling of edge pixels: a pixel whose 8 neighbours' centres all see the same
//!   target as its own centre keeps its centre's value; an edge pixel (between two targets, or a target and
//!   the background) is the mean of `s × s` samples on a regular grid over the pixel's square, rounded (each
//!   sample nearest-wins), i.e. its area coverage to `1/s²`. A feature narrower than a pixel spacing that no
//!   centre sees is missed. `s = 1` is ViSP's render: centre samples only, no anti-aliasing.
//! - Then the sensor ([`sensor`]): optional Gaussian blur, seeded Gaussian noise, rounding to `u8`.
//! - The output pixel is generic ([`RenderPixel`]): `u8` grey levels, or `f32` for the values before the
//!   final rounding (a bilinear weighing, an edge pixel's mean coverage, the blurred and noisy irradiance)
//!   through the same code, so that finite differences of renders do not see the quantization.
//! - Rows are drawn in parallel (rayon) for images of [`PARALLEL_MIN_PIXELS`] pixels or more when
//!   [`RenderOptions::parallel`] is set; each pixel depends only on its inputs (noise on its row's stream),
//!   so the image is the same bit for bit either way.
//!
//! One difference from ViSP 3.5: ViSP never draws the image's last row and last column (its `getRoi` clamps
//! the region to `height − 1`, `width − 1`, then loops below those bounds), nor the pixels past the
//! truncated bounding box of the projected corners; every pixel here is drawn.
//!
//! A target behind the camera draws nothing (not an error: a loop may move a target out of view); one that
//! crosses the image plane draws its part in front. Garbage is an error before anything is drawn: a pose
//! that is not rigid or not finite, an output buffer of the wrong size, options out of range.
#![warn(clippy::indexing_slicing, clippy::arithmetic_side_effects)]

pub mod sensor;
pub mod target;
pub mod texture;

pub use target::{Disc, Dot, Polygon, Target, TexturedPlane};
pub use texture::Interpolation;

use crate::camera::Camera;
use crate::error::{Error, Result};
use crate::image::{GrayImage, check_size};
use crate::projection::check_pose;
use rayon::prelude::*;
use target::{Placed, hit, plane_row};
use vs_core::math::Pose;

/// Samples per side of an edge pixel by default (16 samples: coverage to 1/16).
pub const DEFAULT_SAMPLES: u32 = 4;
/// The most samples per side of an edge pixel.
pub const MAX_SAMPLES: u32 = 16;
/// The largest blur standard deviation (pixels).
pub const MAX_BLUR_SIGMA: f64 = 100.0;
/// Images of at least this many pixels are drawn with rows in parallel (when asked).
pub const PARALLEL_MIN_PIXELS: usize = 1 << 16;

/// The id of the background in the per-pixel target buffer.
const BACKGROUND: u32 = u32::MAX;

/// A pixel the renderer writes: `u8` (grey levels, rounded as ViSP rounds) or `f32` (the grey level before
/// that rounding). Sealed: the renderer's arithmetic is defined for these two.
pub trait RenderPixel: Copy + Send + Sync + private::Sealed {
    /// The pixel of a grey level `v ∈ [0, 255]` before rounding (a texel, a bilinear weighing, a target's
    /// level): `u8` rounds half away from zero (ViSP's `vpMath::round` of the bilinear value).
    fn level(v: f64) -> Self;
    /// The pixel of the mean of the `n` samples `levels` of an edge pixel: `u8` rounds each sample, then the
    /// mean of those to nearest (`(Σ + n/2) / n` in integers); `f32` is the mean of the levels.
    fn mean(levels: impl Iterator<Item = f64>, n: u32) -> Self;
    /// The pixel as the sensor's `f32` irradiance.
    fn to_f32(self) -> f32;
    /// The pixel of the sensor's output `v` (blurred, noisy): `u8` rounds and clamps to `0..=255`, `f32`
    /// keeps it.
    fn from_sensor(v: f64) -> Self;
}

mod private {
    pub trait Sealed {}
    impl Sealed for u8 {}
    impl Sealed for f32 {}
}

impl RenderPixel for u8 {
    /// `f64::round` for `v ≥ 0` (`v − ⌊v⌋` is exact), without the libm call it compiles to on the baseline
    /// x86-64 target; saturating at 0 and 255.
    #[inline]
    fn level(v: f64) -> Self {
        let t = v as u32;
        let up = v - f64::from(t) >= 0.5;
        t.saturating_add(u32::from(up)).min(255) as u8
    }
    #[inline]
    #[allow(clippy::arithmetic_side_effects, reason = "n ≤ 256 samples of ≤ 255 each, so the sum ≤ 2¹⁶; n ≥ 1")]
    fn mean(levels: impl Iterator<Item = f64>, n: u32) -> Self {
        let sum: u32 = levels.map(|v| u32::from(Self::level(v))).sum();
        ((sum + n / 2) / n.max(1)) as u8
    }
    #[inline]
    fn to_f32(self) -> f32 {
        f32::from(self)
    }
    #[inline]
    fn from_sensor(v: f64) -> Self {
        v.round().clamp(0.0, 255.0) as u8
    }
}

impl RenderPixel for f32 {
    #[inline]
    fn level(v: f64) -> Self {
        v as f32
    }
    #[inline]
    fn mean(levels: impl Iterator<Item = f64>, n: u32) -> Self {
        (levels.sum::<f64>() / f64::from(n.max(1))) as f32
    }
    #[inline]
    fn to_f32(self) -> f32 {
        self
    }
    #[inline]
    fn from_sensor(v: f64) -> Self {
        v as f32
    }
}

/// How to render.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RenderOptions {
    /// Samples per side of an edge pixel, `1..=`[`MAX_SAMPLES`]; 1 for no anti-aliasing (ViSP).
    pub samples: u32,
    /// Standard deviation of the Gaussian blur (pixels), `0..=`[`MAX_BLUR_SIGMA`]; 0 for none.
    pub blur_sigma: f64,
    /// Standard deviation of the additive Gaussian noise (grey levels), finite and ≥ 0; 0 for none.
    pub noise_sigma: f64,
    /// Seed of the noise.
    pub seed: u64,
    /// Draw the rows of large images in parallel (the result is the same).
    pub parallel: bool,
}

impl RenderOptions {
    /// ViSP's `vpImageSimulator`: one sample at each pixel centre, no blur, no noise.
    pub const VISP: Self = Self { samples: 1, blur_sigma: 0.0, noise_sigma: 0.0, seed: 0, parallel: true };

    /// Checks every option.
    pub fn validate(&self) -> Result<()> {
        if !(1..=MAX_SAMPLES).contains(&self.samples) {
            return Err(Error::InvalidOption {
                option: "samples",
                why: "must be 1..=16 samples per side of a pixel",
                value: f64::from(self.samples),
            });
        }
        if !(self.blur_sigma >= 0.0 && self.blur_sigma <= MAX_BLUR_SIGMA) {
            return Err(Error::InvalidOption {
                option: "blur",
                why: "the blur's standard deviation must be in [0, 100] pixels",
                value: self.blur_sigma,
            });
        }
        if !(self.noise_sigma >= 0.0 && self.noise_sigma.is_finite()) {
            return Err(Error::InvalidOption {
                option: "noise",
                why: "the noise's standard deviation must be finite and ≥ 0 (grey levels)",
                value: self.noise_sigma,
            });
        }
        Ok(())
    }
}

impl Default for RenderOptions {
    /// [`DEFAULT_SAMPLES`] per side, no blur, no noise, parallel.
    fn default() -> Self {
        Self { samples: DEFAULT_SAMPLES, ..Self::VISP }
    }
}

/// A renderer for one camera: its per-pixel scratch is allocated once, so [`Renderer::render`] allocates
/// nothing per frame (once it has seen as many targets; `tests/render_no_alloc.rs`).
#[derive(Debug, Clone)]
pub struct Renderer {
    camera: Camera,
    options: RenderOptions,
    placed: Vec<Placed>,
    /// Without distortion, `x` of each column and `y` of each row (`camera.normalized` is separable then);
    /// empty with distortion.
    xs: Vec<f64>,
    ys: Vec<f64>,
    ids: Vec<u32>,
    kernel: Vec<f32>,
    work: Vec<f32>,
    scratch: Vec<f32>,
}

impl Renderer {
    /// A renderer of `camera`'s image (checked: intrinsics, size ≤ [`crate::image::MAX_PIXELS`]) with
    /// `options` (checked).
    pub fn new(camera: Camera, options: RenderOptions) -> Result<Self> {
        camera.validate()?;
        check_size("image size", camera.width, camera.height)?;
        options.validate()?;
        let n = (camera.width as usize).saturating_mul(camera.height as usize);
        let filtered = options.blur_sigma > 0.0 || options.noise_sigma > 0.0;
        let kernel = if options.blur_sigma > 0.0 { sensor::gaussian_kernel(options.blur_sigma) } else { Vec::new() };
        let float_len = if filtered { n } else { 0 };
        // The same numbers as `camera.normalized(u, v)` at every pixel: `(u − u0)/px` and `(v − v0)/py`,
        // times the distortion factor 1.
        let (xs, ys) = if camera.distortion.is_some() {
            (Vec::new(), Vec::new())
        } else {
            let xs = (0..camera.width).map(|j| camera.normalized(f64::from(j), 0.0).x).collect();
            (xs, (0..camera.height).map(|i| camera.normalized(0.0, f64::from(i)).y).collect())
        };
        Ok(Self {
            camera,
            options,
            placed: Vec::new(),
            xs,
            ys,
            ids: vec![BACKGROUND; n],
            kernel,
            work: vec![0.0; float_len],
            scratch: vec![0.0; if options.blur_sigma > 0.0 { n } else { 0 }],
        })
    }

    /// The camera.
    pub fn camera(&self) -> &Camera {
        &self.camera
    }
    /// The options.
    pub fn options(&self) -> &RenderOptions {
        &self.options
    }

    /// Renders `targets` (object frame) seen from `c_from_o` into `out` (`height` rows of `width` pixels,
    /// row-major): grey levels (`u8`) or the levels before rounding (`f32`, see [`RenderPixel`]).
    ///
    /// Errors, before anything is written: `out` of the wrong length (`LengthMismatch`), a pose that is not
    /// rigid or not finite (naming `cMo`), more than `u32::MAX − 1` targets.
    pub fn render<P: RenderPixel>(&mut self, targets: &[Target], c_from_o: &Pose, out: &mut [P]) -> Result<()> {
        let width = self.camera.width as usize;
        let n = self.ids.len();
        if out.len() != n {
            return Err(Error::LengthMismatch {
                first: "output image pixels",
                first_len: out.len(),
                second: "camera width × height",
                second_len: n,
            });
        }
        check_pose("cMo", c_from_o)?;
        if targets.len() >= BACKGROUND as usize {
            return Err(Error::Invalid { input: "targets", why: format!("at most {} targets", BACKGROUND - 1) });
        }
        let camera = self.camera;
        self.placed.clear();
        self.placed.extend(targets.iter().map(|t| {
            t.place(c_from_o, |x, y| {
                let p = camera.pixel(x, y);
                (p.x, p.y)
            })
        }));
        let parallel = self.options.parallel && n >= PARALLEL_MIN_PIXELS;
        let scene = Scene { camera: &camera, targets, placed: &self.placed };
        let s = self.options.samples;
        // Only the edge pass reads the ids.
        let keep_ids = s > 1;

        // Pass 1: the centre of every pixel.
        let (xs, ys): (&[f64], &[f64]) = (&self.xs, &self.ys);
        // One textured plane alone, no ids to keep: its own row loop (the same numbers, no dispatch).
        let lone_plane = match (self.placed.as_slice(), targets) {
            ([placed @ Placed::Plane { .. }], [Target::Plane(plane)]) if !keep_ids => Some((placed, plane)),
            _ => None,
        };
        let centres = |(i, (row, ids)): (usize, (&mut [P], &mut [u32]))| {
            if let (Some((placed, plane)), Some(&y)) = (lone_plane, ys.get(i))
                && plane_row(placed, plane, xs, y, row)
            {
                return;
            }
            let v = i as f64;
            let put = |(px, id): (&mut P, &mut u32), (k, value): (u32, f64)| {
                *px = P::level(value);
                if keep_ids {
                    *id = k;
                }
            };
            let pixels = row.iter_mut().zip(ids.iter_mut()).enumerate();
            match ys.get(i) {
                // No distortion: the normalized coordinates of the row and of each column.
                // `j < width ≤ 2²⁸`: through `u32`, one conversion instruction (`usize` takes a sequence).
                Some(&y) => {
                    pixels.zip(xs).for_each(|((j, p), &x)| put(p, scene.sample_at(x, y, f64::from(j as u32), v)))
                }
                None => pixels.for_each(|(j, p)| put(p, scene.sample(j as f64, v))),
            }
        };
        if parallel {
            out.par_chunks_mut(width).zip(self.ids.par_chunks_mut(width)).enumerate().for_each(centres);
        } else {
            out.chunks_mut(width).zip(self.ids.chunks_mut(width)).enumerate().for_each(centres);
        }

        // Pass 2: the edge pixels, supersampled.
        if keep_ids {
            let ids: &[u32] = &self.ids;
            let height = camera.height as usize;
            let edges = |(i, row): (usize, &mut [P])| {
                let edge = EdgeRows::new(ids, width, height, i);
                for (j, px) in row.iter_mut().enumerate() {
                    if edge.is_edge(j) {
                        *px = scene.coverage(j as f64, i as f64, s);
                    }
                }
            };
            if parallel {
                out.par_chunks_mut(width).enumerate().for_each(edges);
            } else {
                out.chunks_mut(width).enumerate().for_each(edges);
            }
        }

        // The sensor.
        let o = self.options;
        if o.blur_sigma > 0.0 || o.noise_sigma > 0.0 {
            self.work.iter_mut().zip(out.iter()).for_each(|(w, &p)| *w = p.to_f32());
            if o.blur_sigma > 0.0 {
                sensor::blur(&mut self.work, &mut self.scratch, width, &self.kernel, parallel);
            }
            sensor::quantize(&self.work, out, width, o.noise_sigma, o.seed, parallel);
        }
        Ok(())
    }

    /// [`Renderer::render`] into a new image.
    pub fn render_image(&mut self, targets: &[Target], c_from_o: &Pose) -> Result<GrayImage> {
        let mut out = vec![0u8; self.ids.len()];
        self.render(targets, c_from_o, &mut out)?;
        crate::image::from_pixels("rendered image", self.camera.width, self.camera.height, out)
    }
}

/// One textured plane seen by `camera` from `c_from_o` as ViSP's `vpImageSimulator::getImage(I, cam)` draws
/// it ([`RenderOptions::VISP`]: no anti-aliasing, blur or noise; background 0).
pub fn render_plane(plane: &TexturedPlane, camera: &Camera, c_from_o: &Pose) -> Result<GrayImage> {
    let targets = [Target::Plane(plane.clone())];
    Renderer::new(*camera, RenderOptions::VISP)?.render_image(&targets, c_from_o)
}

/// What a frame samples: the camera and the targets placed for it.
struct Scene<'a> {
    camera: &'a Camera,
    targets: &'a [Target],
    placed: &'a [Placed],
}

impl Scene<'_> {
    /// The nearest target on the ray through pixel `(u, v)` and its grey level before rounding, or the
    /// background.
    #[inline]
    fn sample(&self, u: f64, v: f64) -> (u32, f64) {
        let xy = self.camera.normalized(u, v);
        self.sample_at(xy.x, xy.y, u, v)
    }

    /// [`Scene::sample`] of pixel `(u, v)` whose normalized coordinates `(x, y)` are known.
    #[inline(always)]
    fn sample_at(&self, x: f64, y: f64, u: f64, v: f64) -> (u32, f64) {
        let mut best = (BACKGROUND, 0.0);
        let mut nearest = f64::INFINITY;
        for (k, (placed, target)) in self.placed.iter().zip(self.targets).enumerate() {
            if let Some((z, value)) = hit(placed, target, x, y, u, v)
                && z < nearest
            {
                nearest = z;
                best = (k as u32, value);
            }
        }
        best
    }

    /// The mean of `s × s` samples over the square of pixel `(u, v)` ([`RenderPixel::mean`]).
    fn coverage<P: RenderPixel>(&self, u: f64, v: f64, s: u32) -> P {
        let step = 1.0 / f64::from(s);
        let levels = (0..s).flat_map(|a| {
            let dv = (f64::from(a) + 0.5) * step - 0.5;
            (0..s).map(move |b| {
                let du = (f64::from(b) + 0.5) * step - 0.5;
                self.sample(u + du, v + dv).1
            })
        });
        P::mean(levels, s.saturating_mul(s))
    }
}

/// The rows of ids round row `i` (the row above and below clamped to the image: a clamped row is row `i`
/// itself, whose comparisons are made anyway), to tell the edge pixels of row `i`.
struct EdgeRows<'a> {
    up: &'a [u32],
    mid: &'a [u32],
    down: &'a [u32],
    width: usize,
}

impl<'a> EdgeRows<'a> {
    fn new(ids: &'a [u32], width: usize, height: usize, i: usize) -> Self {
        let line = |r: usize| ids.get(r.saturating_mul(width)..).and_then(|l| l.get(..width)).unwrap_or(&[]);
        let below = i.saturating_add(1).min(height.saturating_sub(1));
        Self { up: line(i.saturating_sub(1)), mid: line(i), down: line(below), width }
    }

    /// Whether a neighbour of pixel `j` of the row (8-connected, inside the image) sees another target than
    /// its centre.
    #[inline]
    fn is_edge(&self, j: usize) -> bool {
        let Some(&own) = self.mid.get(j) else { return false };
        let cols = j.saturating_sub(1)..j.saturating_add(2).min(self.width);
        let differs = |line: &[u32]| line.get(cols.clone()).is_some_and(|w| w.iter().any(|&k| k != own));
        differs(self.up) || differs(self.mid) || differs(self.down)
    }
}
