//! The texel fetch of a textured plane, with ViSP 3.5's `vpImageSimulator::getPixel` semantics: texture
//! coordinates `(u, v) ∈ (0, 1)²` (`u` along top-left → top-right, `v` along top-left → bottom-left) address
//! texel row `i = v (H − 1)`, column `j = u (W − 1)`; `"simple"` reads texel `(⌊i⌋, ⌊j⌋)`, `"bilinear"`
//! weighs the four texels round `(i, j)` in `f64` and rounds half away from zero (ViSP's default simulator,
//! `COLORED`, reads its texture through `vpImage<vpRGBa>::getValue(double, double)`; its neighbour past the
//! last row or column is that row or column again).
//!
//! Not reproduced: that colour path then turns the RGBA value back into grey as `⌊0.2126 g + 0.7152 g +
//! 0.0722 g⌋`, which is `g − 1` for 62 of the 256 grey levels (the three weights sum to just under 1 in
//! `f64`); here a grey texel stays what it is.
#![warn(clippy::indexing_slicing, clippy::arithmetic_side_effects)]

use crate::error::{Error, Result};
use std::str::FromStr;

/// How a textured plane reads its texture (ViSP's `vpImageSimulator::vpInterpolationType`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Interpolation {
    /// The nearest texel below and left of the sample (ViSP's `SIMPLE`).
    Simple,
    /// Bilinear in the four texels around the sample (ViSP's `BILINEAR_INTERPOLATION`).
    #[default]
    Bilinear,
}

impl Interpolation {
    /// The default, bilinear (ViSP's `vpImageSimulator` defaults to `SIMPLE`; the smoother render is the one
    /// a photometric law wants).
    pub const DEFAULT: Self = Self::Bilinear;

    /// The name: `"simple"` or `"bilinear"`.
    pub const fn name(self) -> &'static str {
        match self {
            Interpolation::Simple => "simple",
            Interpolation::Bilinear => "bilinear",
        }
    }
}

impl FromStr for Interpolation {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self> {
        match s {
            "simple" => Ok(Interpolation::Simple),
            "bilinear" => Ok(Interpolation::Bilinear),
            other => Err(Error::Invalid {
                input: "interpolation",
                why: format!("must be \"simple\" or \"bilinear\", got {other:?}"),
            }),
        }
    }
}

/// A texture's texels and sides, read by [`Texels::fetch`]: the texels padded with a copy of the last column
/// and of the last row ([`pad`]), so that the bilinear weighing reads its four texels as two pairs without
/// clamping `r + 1` and `c + 1` (the copies are the texels the clamp would read).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Texels<'a> {
    padded: &'a [u8],
    sides: Sides,
}

/// A texture's sides as the fetch reads them, computed once per texture (the integer-to-float conversions
/// cost more than the fetch on the baseline x86-64 target).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Sides {
    /// `width + 1`, the padded row's length.
    stride: usize,
    /// `width − 1` and `height − 1` as floats, as the fetch scales by them.
    cols: f64,
    rows: f64,
}

impl Sides {
    /// The sides of a `width × height` texture.
    pub(crate) fn new(width: usize, height: usize) -> Self {
        let (last_col, last_row) = (width.saturating_sub(1), height.saturating_sub(1));
        Self { stride: width.saturating_add(1), cols: last_col as f64, rows: last_row as f64 }
    }
}

/// The `width × height` row-major `texels` padded to `(width + 1) × (height + 1)`: each row ends with a copy
/// of its last texel, and a copy of the last padded row ends the rows.
pub(crate) fn pad(texels: &[u8], width: usize) -> Vec<u8> {
    let rows = texels.len().checked_div(width).unwrap_or(0);
    let mut out = Vec::with_capacity(width.saturating_add(1).saturating_mul(rows.saturating_add(1)));
    for row in texels.chunks(width.max(1)) {
        out.extend_from_slice(row);
        out.push(row.last().copied().unwrap_or(0));
    }
    let last = out.len().saturating_sub(width.saturating_add(1));
    out.extend_from_within(last..);
    out
}

impl<'a> Texels<'a> {
    /// The `width × height` row-major `texels`, padded here (tests).
    #[cfg(test)]
    pub(crate) fn new(padded: &'a mut Vec<u8>, texels: &[u8], width: usize, height: usize) -> Self {
        *padded = pad(texels, width);
        Self { padded, sides: Sides::new(width, height) }
    }

    /// The [`pad`]ded texels of a texture of `sides`.
    #[inline]
    pub(crate) fn with_sides(padded: &'a [u8], sides: Sides) -> Self {
        Self { padded, sides }
    }

    /// The grey level at texture coordinates `(u, v) ∈ (0, 1)²`, before rounding: a texel for
    /// [`Interpolation::Simple`], the bilinear weighing in `f64` for [`Interpolation::Bilinear`] (which
    /// ViSP rounds half away from zero, as [`super::RenderPixel`] for `u8` does).
    ///
    /// `⌊i⌋` is `i as u32` here (`i ≥ 0`): the same number as `f64::floor`, which compiles to a libm call
    /// on the baseline x86-64 target.
    #[inline]
    #[allow(
        clippy::arithmetic_side_effects,
        reason = "u, v ∈ (0, 1) keep r, c below the sides, so r · stride + c + stride + 2 ≤ (width + 1)(height + 1) \
                  ≤ 2²⁹ does not overflow"
    )]
    pub(crate) fn fetch(&self, interpolation: Interpolation, u: f64, v: f64) -> f64 {
        let i = v * self.sides.rows;
        let j = u * self.sides.cols;
        // Through `u32` (the sides are below 2²⁸): one conversion instruction each way, where `usize` takes
        // an unsigned 64-bit sequence on the baseline target.
        let (r32, c32) = (i as u32, j as u32);
        let k = r32 as usize * self.sides.stride + c32 as usize;
        // Texels `k` and `k + 1` (0 if not there).
        let pair = |k: usize| -> [f64; 2] {
            match self.padded.get(k..k + 2) {
                Some(&[a, b]) => [f64::from(a), f64::from(b)],
                _ => [0.0; 2],
            }
        };
        match interpolation {
            Interpolation::Simple => self.padded.get(k).map_or(0.0, |&t| f64::from(t)),
            Interpolation::Bilinear => {
                let (row_w, col_w) = (i - f64::from(r32), j - f64::from(c32));
                let (row_f, col_f) = (1.0 - row_w, 1.0 - col_w);
                // (r, c), (r, c + 1) and (r + 1, c), (r + 1, c + 1), the padding standing in for the clamp.
                let ([t00, t01], [t10, t11]) = (pair(k), pair(k + self.sides.stride));
                (t00 * row_f + t10 * row_w) * col_f + (t01 * row_f + t11 * row_w) * col_w
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::RenderPixel;

    #[test]
    fn bilinear_rounds_like_visp() {
        // 2 × 2 texture 0 10 / 20 30: the centre is 15; 14.9 rounds to 15, 14.4 to 14.
        let mut buf = Vec::new();
        let t = Texels::new(&mut buf, &[0, 10, 20, 30], 2, 2);
        let grey = |i, u, v| u8::level(t.fetch(i, u, v));
        assert_eq!(grey(Interpolation::Bilinear, 0.5, 0.5), 15);
        assert_eq!(grey(Interpolation::Bilinear, 0.49, 0.5), 15);
        assert_eq!(grey(Interpolation::Bilinear, 0.44, 0.5), 14);
        assert_eq!(grey(Interpolation::Simple, 0.99, 0.99), 0);
        // One row: the horizontal branch.
        let mut buf = Vec::new();
        assert_eq!(u8::level(Texels::new(&mut buf, &[0, 100], 2, 1).fetch(Interpolation::Bilinear, 0.25, 0.5)), 25);
        assert_eq!(pad(&[1, 2, 3, 4, 5, 6], 3), vec![1, 2, 3, 3, 4, 5, 6, 6, 4, 5, 6, 6]);
    }
}
