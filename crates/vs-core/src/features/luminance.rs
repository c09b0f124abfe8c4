//! Luminance features `s = I(x)` and `L_I = −(I_x L_x + I_y L_y)` (Collewet & Marchand 2011, with `L_x`,
//! `L_y` the rows of [6.16]): ViSP 3.5's `vpFeatureLuminance`, its 7-tap gradient included.
//!
//! `s` holds the pixels inside a border (rows `border..h − border`, columns `border..w − border`, row by
//! row, as `vpFeatureLuminance::buildFrom`), and row `l` of `L_I` is that of pixel `(i, j)` with
//! `I_x = px · ∂I/∂u`, `I_y = py · ∂I/∂v` (ViSP's `vpImageFilter::derivativeFilterX/Y`,
//! `(2047 (I₊₁ − I₋₁) + 913 (I₊₂ − I₋₂) + 112 (I₊₃ − I₋₃)) / 8418`), `x = (j − u0)·(1/px)`,
//! `y = (i − v0)·(1/py)` (ViSP's `vpPixelMeterConversion`, which multiplies by `1/px`), and the depth `Z` of
//! the pixel (a constant, as ViSP, or a per-pixel depth map). Each entry is evaluated in ViSP's order of
//! operations, so that `L_I` agrees to the last bits (`tests/luminance.rs`).
//!
//! The filter reads three pixels on each side, so the border must be at least [`MIN_BORDER`]; ViSP's
//! default is [`DEFAULT_BORDER`]. Everything is written into buffers the caller owns; nothing allocates.
//!
//! ```
//! use vs_core::features::luminance::{Depth, Luminance};
//! use vs_core::{image::ImageView, intrinsics::Intrinsics};
//! let pixels: Vec<u8> = (0..80 * 60).map(|k| ((k % 80) * 3) as u8).collect(); // a ramp along u
//! let image = ImageView::new(&pixels, 80, 60)?;
//! let lum = Luminance::new(Intrinsics::new(200.0, 200.0, 40.0, 30.0)?, 10)?;
//! let n = lum.len(&image)?; // 40 rows of 60 pixels
//! let (mut s, mut l) = (vec![0.0; n], vec![[0.0; 6]; n]);
//! lum.write(&image, Depth::Constant(0.6), &mut s, &mut l)?;
//! assert_eq!((n, s[0]), (2400, 30.0));
//! assert!((l[0][0] - 200.0 * 3.0 / 0.6).abs() < 1e-9); // I_x / Z with I_x = px · 3 grey levels per pixel
//! # Ok::<(), vs_core::Error>(())
//! ```

use crate::error::{Error, Result, check_depth};
use crate::image::ImageView;
use crate::intrinsics::Intrinsics;

/// ViSP's border (`vpFeatureLuminance`'s `bord = 10`): pixels closer than this to an edge are not features.
pub const DEFAULT_BORDER: usize = 10;

/// The smallest border: the gradient filter reads three pixels on each side.
pub const MIN_BORDER: usize = 3;

/// A pixel type the luminance reads (`u8`, `f32`, `f64`): its value, and the difference of two pixels as
/// ViSP's templated filter forms it (`u8` pixels subtract as integers, `f32` pixels in `f32`).
pub trait Pixel: Copy {
    /// The pixel's value as `f64`.
    fn value(self) -> f64;
    /// `a − b` in the arithmetic of the pixel type (exact for `u8`), as `f64`.
    fn diff(a: Self, b: Self) -> f64;
}

impl Pixel for u8 {
    #[inline(always)]
    fn value(self) -> f64 {
        f64::from(self)
    }
    #[inline(always)]
    fn diff(a: Self, b: Self) -> f64 {
        f64::from(i16::from(a) - i16::from(b))
    }
}

impl Pixel for f32 {
    #[inline(always)]
    fn value(self) -> f64 {
        f64::from(self)
    }
    #[inline(always)]
    fn diff(a: Self, b: Self) -> f64 {
        f64::from(a - b)
    }
}

impl Pixel for f64 {
    #[inline(always)]
    fn value(self) -> f64 {
        self
    }
    #[inline(always)]
    fn diff(a: Self, b: Self) -> f64 {
        a - b
    }
}

/// The depth the interaction matrix assumes at each pixel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Depth<'a> {
    /// One depth `Z` for every pixel (ViSP's `vpFeatureLuminance::init(h, w, Z)`).
    Constant(f64),
    /// A depth per pixel, the size of the image (only the pixels inside the border are read).
    Map(ImageView<'a, f64>),
}

/// Luminance features of the pixels inside a border, for a camera of given intrinsics (see the
/// [module documentation](self)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Luminance {
    intrinsics: Intrinsics,
    border: usize,
}

impl Luminance {
    /// Luminance features with `border ≥ MIN_BORDER` (ViSP: [`DEFAULT_BORDER`]).
    pub fn new(intrinsics: Intrinsics, border: usize) -> Result<Self> {
        if border < MIN_BORDER {
            return Err(Error::OutOfRange {
                input: "luminance border",
                why: "must be ≥ 3 (the gradient filter reads 3 pixels on each side)",
                value: border as f64,
            });
        }
        Ok(Self { intrinsics, border })
    }

    /// The intrinsics.
    #[inline]
    pub fn intrinsics(&self) -> &Intrinsics {
        &self.intrinsics
    }

    /// The border.
    #[inline]
    pub fn border(&self) -> usize {
        self.border
    }

    /// The region inside the border of a `width × height` image as `(rows, columns)`; an error when it is
    /// empty (the border is too large for the image).
    pub fn region(&self, width: usize, height: usize) -> Result<(usize, usize)> {
        let b2 = 2 * self.border;
        if width <= b2 || height <= b2 {
            return Err(Error::Degenerate {
                input: "luminance image",
                why: "the region inside the border is empty: width and height must exceed 2 · border",
            });
        }
        Ok((height - b2, width - b2))
    }

    /// The number of features `n` (pixels inside the border) of an image: the length `s` and `L` must have.
    pub fn len<P: Pixel>(&self, image: &ImageView<'_, P>) -> Result<usize> {
        let (r, c) = self.region(image.width(), image.height())?;
        Ok(r * c)
    }

    /// Checks the buffers and returns `n`.
    fn check_len(&self, width: usize, height: usize, input: &'static str, got: usize) -> Result<usize> {
        let (r, c) = self.region(width, height)?;
        let n = r * c;
        if got != n {
            return Err(Error::SizeMismatch { input, expected: n, got });
        }
        Ok(n)
    }

    /// `s = I(i, j)` of the pixels inside the border, row by row (the desired side `s*` needs no more).
    /// Returns `n`.
    pub fn write_values<P: Pixel>(&self, image: &ImageView<'_, P>, s: &mut [f64]) -> Result<usize> {
        let n = self.check_len(image.width(), image.height(), "luminance s", s.len())?;
        let (b, w) = (self.border, image.width());
        for (i, out) in (b..image.height() - b).zip(s.chunks_exact_mut(w - 2 * b)) {
            let row = image.row(i).ok_or(Error::Degenerate { input: "luminance image", why: "row missing" })?;
            for (o, p) in out.iter_mut().zip(&row[b..w - b]) {
                *o = p.value();
            }
        }
        Ok(n)
    }

    /// `s` and the rows of `L_I` (`n × 6`) of the pixels inside the border, row by row (ViSP's `buildFrom`
    /// then `interaction`). A depth map must have the image's size and a finite, positive depth at every
    /// pixel read. Returns `n`.
    pub fn write<P: Pixel>(
        &self,
        image: &ImageView<'_, P>,
        depth: Depth<'_>,
        s: &mut [f64],
        l: &mut [[f64; 6]],
    ) -> Result<usize> {
        let (w, h) = (image.width(), image.height());
        let n = self.check_len(w, h, "luminance s", s.len())?;
        self.check_len(w, h, "luminance L rows", l.len())?;
        let b = self.border;
        let cols = w - 2 * b;
        let missing = Error::Degenerate { input: "luminance image", why: "row missing" };
        // The depths first: nothing is written from a depth that is not in front of the camera.
        match depth {
            Depth::Constant(z) => check_depth("luminance Z", z)?,
            Depth::Map(map) => {
                if map.width() != w || map.height() != h {
                    return Err(Error::SizeMismatch {
                        input: "luminance depth map (pixels, must match the image)",
                        expected: w * h,
                        got: map.width() * map.height(),
                    });
                }
                for i in b..h - b {
                    for &z in &map.row(i).ok_or(missing)?[b..w - b] {
                        check_depth("luminance depth map", z)?;
                    }
                }
            }
        }
        let k = &self.intrinsics;
        let (px, py) = (k.px, k.py);
        let (inv_px, inv_py) = (1.0 / px, 1.0 / py);
        let rows = s.chunks_exact_mut(cols).zip(l.chunks_exact_mut(cols));
        for (i, (s_row, l_row)) in (b..h - b).zip(rows) {
            let r: [&[P]; 7] = [
                image.row(i - 3).ok_or(missing)?,
                image.row(i - 2).ok_or(missing)?,
                image.row(i - 1).ok_or(missing)?,
                image.row(i).ok_or(missing)?,
                image.row(i + 1).ok_or(missing)?,
                image.row(i + 2).ok_or(missing)?,
                image.row(i + 3).ok_or(missing)?,
            ];
            let y = (i as f64 - k.v0) * inv_py;
            let c = r[3];
            match depth {
                Depth::Constant(z) => {
                    let zinv = 1.0 / z;
                    for (j, (o, lr)) in (b..w - b).zip(s_row.iter_mut().zip(l_row.iter_mut())) {
                        let x = (j as f64 - k.u0) * inv_px;
                        *o = c[j].value();
                        *lr = row(px * derivative_x(c, j), py * derivative_y(&r, j), x, y, zinv);
                    }
                }
                Depth::Map(map) => {
                    let zr = map.row(i).ok_or(missing)?;
                    for (j, (o, lr)) in (b..w - b).zip(s_row.iter_mut().zip(l_row.iter_mut())) {
                        let x = (j as f64 - k.u0) * inv_px;
                        *o = c[j].value();
                        *lr = row(px * derivative_x(c, j), py * derivative_y(&r, j), x, y, 1.0 / zr[j]);
                    }
                }
            }
        }
        Ok(n)
    }
}

/// `derivativeFilterX` at column `j` of a row.
#[inline(always)]
fn derivative_x<P: Pixel>(c: &[P], j: usize) -> f64 {
    (2047.0 * P::diff(c[j + 1], c[j - 1]) + 913.0 * P::diff(c[j + 2], c[j - 2]) + 112.0 * P::diff(c[j + 3], c[j - 3]))
        / 8418.0
}

/// `derivativeFilterY` at column `j` of the centre of seven rows.
#[inline(always)]
fn derivative_y<P: Pixel>(r: &[&[P]; 7], j: usize) -> f64 {
    (2047.0 * P::diff(r[4][j], r[2][j]) + 913.0 * P::diff(r[5][j], r[1][j]) + 112.0 * P::diff(r[6][j], r[0][j]))
        / 8418.0
}

/// Row of `L_I` for gradient `(I_x, I_y)` at `(x, y)` and `1/Z`, in `vpFeatureLuminance::interaction`'s
/// order of operations.
#[inline(always)]
fn row(ix: f64, iy: f64, x: f64, y: f64, zinv: f64) -> [f64; 6] {
    [
        ix * zinv,
        iy * zinv,
        -(x * ix + y * iy) * zinv,
        -ix * x * y - (1.0 + y * y) * iy,
        (1.0 + x * x) * ix + iy * x * y,
        iy * x - ix * y,
    ]
}

/// The error `e = s − s*` of two luminance vectors of the same length (ViSP's `vpFeatureLuminance::error`).
pub fn error(s: &[f64], s_star: &[f64], e: &mut [f64]) -> Result<()> {
    if s_star.len() != s.len() {
        return Err(Error::SizeMismatch { input: "luminance s* (desired)", expected: s.len(), got: s_star.len() });
    }
    if e.len() != s.len() {
        return Err(Error::SizeMismatch { input: "luminance e (output)", expected: s.len(), got: e.len() });
    }
    for ((e, a), b) in e.iter_mut().zip(s).zip(s_star) {
        *e = a - b;
    }
    Ok(())
}
