//! Pinhole intrinsics and the pixel ↔ normalized conversion [6.17]–[6.18].

use crate::error::{Error, Result, check_finite};
use crate::math::{Mat3, Vec2};

/// Pinhole intrinsics without distortion (ViSP's `vpCameraParameters(px, py, u0, v0)`):
/// `u = u0 + px x`, `v = v0 + py y`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Intrinsics {
    /// Focal length over pixel width (pixels).
    pub px: f64,
    /// Focal length over pixel height (pixels).
    pub py: f64,
    /// Principal point, column (pixels).
    pub u0: f64,
    /// Principal point, row (pixels).
    pub v0: f64,
}

impl Intrinsics {
    /// Checked intrinsics: finite, `px > 0`, `py > 0`.
    pub fn new(px: f64, py: f64, u0: f64, v0: f64) -> Result<Self> {
        for (input, value) in
            [("intrinsics px", px), ("intrinsics py", py), ("intrinsics u0", u0), ("intrinsics v0", v0)]
        {
            check_finite(input, &[value])?;
        }
        for (input, value) in [("px", px), ("py", py)] {
            if value <= 0.0 {
                return Err(Error::OutOfRange { input, why: "must be > 0", value });
            }
        }
        Ok(Self { px, py, u0, v0 })
    }

    /// The intrinsics of a camera matrix `K = [[px, 0, u0], [0, py, v0], [0, 0, 1]]` (OpenCV's layout): every
    /// other entry must be exactly what that layout says, so a transposed or skewed `K` is an error rather
    /// than four entries silently read.
    pub fn from_matrix(k: &Mat3) -> Result<Self> {
        check_finite("camera matrix K", k.as_slice())?;
        const LAYOUT: [((usize, usize), f64); 5] =
            [((0, 1), 0.0), ((1, 0), 0.0), ((2, 0), 0.0), ((2, 1), 0.0), ((2, 2), 1.0)];
        for ((i, j), want) in LAYOUT {
            if k[(i, j)] != want {
                return Err(Error::OutOfRange {
                    input: "camera matrix K",
                    why: "must be [[px, 0, u0], [0, py, v0], [0, 0, 1]] (no skew; a transposed K is rejected)",
                    value: k[(i, j)],
                });
            }
        }
        Self::new(k[(0, 0)], k[(1, 1)], k[(0, 2)], k[(1, 2)])
    }

    /// Normalized coordinates `(x, y)` of pixel `(u, v)`.
    #[inline]
    pub fn to_normalized(&self, u: f64, v: f64) -> Vec2 {
        Vec2::new((u - self.u0) / self.px, (v - self.v0) / self.py)
    }

    /// Pixel `(u, v)` of normalized coordinates `(x, y)`.
    #[inline]
    pub fn to_pixel(&self, x: f64, y: f64) -> Vec2 {
        Vec2::new(self.u0 + self.px * x, self.v0 + self.py * y)
    }
}
