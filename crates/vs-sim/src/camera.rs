//! The projective camera: pinhole intrinsics and image size, optional radial distortion (ViSP's model),
//! the field-of-view test, and pixel noise and quantisation drawn from a seeded RNG.
#![warn(clippy::indexing_slicing, clippy::arithmetic_side_effects)]

use crate::error::{Error, Result};
use nalgebra::Point3;
use rand::Rng;
use rand_distr::{Distribution, Normal};
use vs_core::features::point::Point;
use vs_core::intrinsics::Intrinsics;
use vs_core::math::{Pose, Vec2, Vec3};

/// Radial distortion, ViSP's `vpCameraParameters` model with two coefficients:
/// `u = u0 + px·x·(1 + k_ud r²)` (normalized → pixel, `r² = x² + y²`) and
/// `x = (u − u0)(1 + k_du r_d²)/px` (pixel → normalized, `r_d² = ((u−u0)/px)² + ((v−v0)/py)²`).
/// The two maps are each other's inverse only to first order, as in ViSP.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RadialDistortion {
    /// Undistorted → distorted coefficient.
    pub k_ud: f64,
    /// Distorted → undistorted coefficient.
    pub k_du: f64,
}

/// Gaussian pixel noise and rounding to whole pixels.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PixelNoise {
    /// Standard deviation of the noise added to `u` and `v` (pixels); 0 for none.
    pub sigma: f64,
    /// Round measurements to whole pixels.
    pub quantize: bool,
}

/// A pinhole camera with an image of `width × height` pixels.
///
/// ```
/// # use vs_sim::camera::Camera;
/// # use vs_core::math::Vec3;
/// let cam = Camera::new(800.0, 800.0, 320.0, 240.0, 640, 480)?;
/// let uv = cam.project(&Vec3::new(0.1, -0.05, 1.0))?;
/// assert_eq!((uv.x, uv.y), (400.0, 200.0));
/// assert!(cam.sees(&Vec3::new(0.1, -0.05, 1.0)));
/// # Ok::<(), vs_sim::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Intrinsics `(px, py, u0, v0)`.
    pub intrinsics: Intrinsics,
    /// Image width (pixels).
    pub width: u32,
    /// Image height (pixels).
    pub height: u32,
    /// Radial distortion, if any.
    pub distortion: Option<RadialDistortion>,
}

impl Camera {
    /// A distortion-free camera; `px, py > 0`, a non-empty image.
    pub fn new(px: f64, py: f64, u0: f64, v0: f64, width: u32, height: u32) -> Result<Self> {
        let cam = Self { intrinsics: Intrinsics::new(px, py, u0, v0)?, width, height, distortion: None };
        cam.validate()?;
        Ok(cam)
    }

    /// Checks what the constructors check (finite intrinsics with `px, py > 0`, a non-empty image, finite
    /// distortion): the fields are public, so every loop checks its camera again before it runs.
    pub fn validate(&self) -> Result<()> {
        let i = self.intrinsics;
        Intrinsics::new(i.px, i.py, i.u0, i.v0)?;
        if self.width == 0 || self.height == 0 {
            return Err(Error::Invalid {
                input: "image size",
                why: format!("must be non-empty, got {}×{}", self.width, self.height),
            });
        }
        if let Some(d) = self.distortion
            && !(d.k_ud.is_finite() && d.k_du.is_finite())
        {
            return Err(Error::Invalid {
                input: "distortion",
                why: format!("must be finite, got ({}, {})", d.k_ud, d.k_du),
            });
        }
        Ok(())
    }

    /// The scenario's camera: `px = py = 800`, `(u0, v0) = (320, 240)`, 640 × 480.
    pub fn scenario() -> Self {
        Self::SCENARIO
    }

    /// The scenario's camera as a constant (the defaults of the Python `Camera`).
    pub const SCENARIO: Self = Self {
        intrinsics: Intrinsics { px: 800.0, py: 800.0, u0: 320.0, v0: 240.0 },
        width: 640,
        height: 480,
        distortion: None,
    };

    /// The same camera with radial distortion.
    pub fn with_distortion(mut self, k_ud: f64, k_du: f64) -> Result<Self> {
        self.distortion = Some(RadialDistortion { k_ud, k_du });
        self.validate()?;
        Ok(self)
    }

    /// The pixel of normalized coordinates `(x, y)`, distorted if the camera has distortion.
    #[inline]
    pub fn pixel(&self, x: f64, y: f64) -> Vec2 {
        let k = self.distortion.map_or(1.0, |d| 1.0 + d.k_ud * (x * x + y * y));
        self.intrinsics.to_pixel(x * k, y * k)
    }

    /// The normalized coordinates of pixel `(u, v)`, undistorted if the camera has distortion.
    #[inline]
    pub fn normalized(&self, u: f64, v: f64) -> Vec2 {
        let n = self.intrinsics.to_normalized(u, v);
        let k = self.distortion.map_or(1.0, |d| 1.0 + d.k_du * n.norm_squared());
        n * k
    }

    /// [`Camera::pixel`] of every row of `xy` (named `input`), appended to `out` as `u, v` pairs; a NaN or
    /// infinite coordinate is an error naming its row.
    pub fn pixels(&self, input: &'static str, xy: &[[f64; 2]], out: &mut Vec<f64>) -> Result<()> {
        self.convert(input, xy, out, |c, [x, y]| c.pixel(x, y))
    }

    /// [`Camera::normalized`] of every row of `uv` (named `input`), appended to `out`; as [`Camera::pixels`].
    pub fn normalized_all(&self, input: &'static str, uv: &[[f64; 2]], out: &mut Vec<f64>) -> Result<()> {
        self.convert(input, uv, out, |c, [u, v]| c.normalized(u, v))
    }

    fn convert(
        &self,
        input: &'static str,
        rows: &[[f64; 2]],
        out: &mut Vec<f64>,
        f: impl Fn(&Self, [f64; 2]) -> Vec2,
    ) -> Result<()> {
        out.reserve(rows.len().saturating_mul(2));
        for (index, &row) in rows.iter().enumerate() {
            if let Some(&value) = row.iter().find(|x| !x.is_finite()) {
                return Err(Error::NonFiniteInput { input, index, value });
            }
            let p = f(self, row);
            out.extend_from_slice(&[p.x, p.y]);
        }
        Ok(())
    }

    /// The pixel of a 3-D point in the camera frame; an error if it is not in front of the camera.
    pub fn project(&self, p_c: &Vec3) -> Result<Vec2> {
        let p = Point::from_camera_point(p_c)?;
        Ok(self.pixel(p.x(), p.y()))
    }

    /// The image point feature (normalized coordinates and depth) of a 3-D point in the camera frame.
    pub fn point_feature(&self, p_c: &Vec3) -> Result<Point> {
        Ok(Point::from_camera_point(p_c)?)
    }

    /// Whether pixel `uv` lies inside the image `[0, width) × [0, height)`.
    #[inline]
    pub fn in_image(&self, uv: &Vec2) -> bool {
        uv.x >= 0.0 && uv.y >= 0.0 && uv.x < f64::from(self.width) && uv.y < f64::from(self.height)
    }

    /// Field-of-view test: in front of the camera and inside the image.
    #[inline]
    pub fn sees(&self, p_c: &Vec3) -> bool {
        p_c.z > 0.0
            && p_c.as_slice().iter().all(|c| c.is_finite())
            && self.in_image(&self.pixel(p_c.x / p_c.z, p_c.y / p_c.z))
    }

    /// A measured pixel: the projection plus noise from `rng`, rounded if asked.
    pub fn measure(&self, p_c: &Vec3, noise: &PixelNoise, rng: &mut impl Rng) -> Result<Vec2> {
        let mut uv = self.project(p_c)?;
        add_noise(&mut uv, noise, rng)?;
        Ok(uv)
    }

    /// The pixels of object points `points_o` seen from `c_from_o`.
    pub fn project_all(&self, c_from_o: &Pose, points_o: &[Vec3]) -> Result<Vec<Vec2>> {
        points_o.iter().map(|p| self.project(&(c_from_o * Point3::from(*p)).coords)).collect()
    }
}

/// Adds Gaussian noise of `noise.sigma` pixels to `uv` and rounds it if asked.
pub fn add_noise(uv: &mut Vec2, noise: &PixelNoise, rng: &mut impl Rng) -> Result<()> {
    if noise.sigma > 0.0 {
        let normal = Normal::new(0.0, noise.sigma)
            .map_err(|e| Error::Invalid { input: "pixel noise sigma", why: e.to_string() })?;
        uv.x += normal.sample(rng);
        uv.y += normal.sample(rng);
    } else if noise.sigma.is_nan() || noise.sigma < 0.0 {
        return Err(Error::Invalid { input: "pixel noise sigma", why: format!("must be ≥ 0, got {}", noise.sigma) });
    }
    if noise.quantize {
        uv.x = uv.x.round();
        uv.y = uv.y.round();
    }
    Ok(())
}
