//! A borrowed grayscale image: what the photometric features and the dense moments read. Rows of
//! `width` pixels, row-major, row `i` starting at `i · stride` (pixel `(i, j)`: row `i`, column `j`, as
//! ViSP's `I[i][j]`). vs-core owns no image: vs-sim (or the caller) holds the pixels and lends them.

use crate::error::{Error, Result};

/// A read-only view of `height` rows of `width` pixels of type `T` (`u8`, `f32`, `f64`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImageView<'a, T> {
    data: &'a [T],
    width: usize,
    height: usize,
    stride: usize,
}

impl<'a, T: Copy> ImageView<'a, T> {
    /// A view of `data` holding `height` rows of `width` pixels, packed (`data.len() == width · height`).
    pub fn new(data: &'a [T], width: usize, height: usize) -> Result<Self> {
        Self::with_stride(data, width, height, width)
    }

    /// A view whose rows start `stride ≥ width` pixels apart (a sub-image, or padded rows); `data` must hold
    /// `(height − 1) · stride + width` pixels at least.
    pub fn with_stride(data: &'a [T], width: usize, height: usize, stride: usize) -> Result<Self> {
        if width == 0 || height == 0 {
            return Err(Error::OutOfRange {
                input: "image size",
                why: "width and height must be > 0",
                value: width.min(height) as f64,
            });
        }
        if stride < width {
            return Err(Error::OutOfRange {
                input: "image stride", why: "must be ≥ the width", value: stride as f64
            });
        }
        let needed = (height - 1).checked_mul(stride).and_then(|n| n.checked_add(width));
        match needed {
            Some(n) if data.len() >= n && (stride != width || data.len() == n) => {
                Ok(Self { data, width, height, stride })
            }
            _ => Err(Error::SizeMismatch {
                input: "image pixels",
                expected: needed.unwrap_or(usize::MAX),
                got: data.len(),
            }),
        }
    }

    /// Pixels per row.
    #[inline]
    pub fn width(&self) -> usize {
        self.width
    }

    /// Rows.
    #[inline]
    pub fn height(&self) -> usize {
        self.height
    }

    /// Row `i` (`width` pixels), `None` past the last row.
    #[inline]
    pub fn row(&self, i: usize) -> Option<&'a [T]> {
        if i >= self.height {
            return None;
        }
        let start = i * self.stride;
        self.data.get(start..start + self.width)
    }

    /// Pixel `(i, j)` (row `i`, column `j`), `None` outside the image.
    #[inline]
    pub fn get(&self, i: usize, j: usize) -> Option<T> {
        if j >= self.width {
            return None;
        }
        self.row(i).and_then(|r| r.get(j).copied())
    }

    /// The `height × width` sub-image whose top-left pixel is `(i0, j0)` (a view, nothing copied).
    pub fn window(&self, i0: usize, j0: usize, height: usize, width: usize) -> Result<Self> {
        let fits = |start: usize, len: usize, size: usize| start.checked_add(len).is_some_and(|end| end <= size);
        if !(fits(i0, height, self.height) && fits(j0, width, self.width)) {
            return Err(Error::OutOfRange {
                input: "image window",
                why: "must lie inside the image",
                value: (i0.max(j0)) as f64,
            });
        }
        let start = i0 * self.stride + j0;
        let data = self.data.get(start..).unwrap_or(&[]);
        let len = if height == 0 { 0 } else { (height - 1) * self.stride + width };
        Self::with_stride(data.get(..len).unwrap_or(data), width, height, self.stride)
    }

    /// The rows in order.
    pub fn rows(&self) -> impl Iterator<Item = &'a [T]> + '_ {
        (0..self.height).filter_map(|i| self.row(i))
    }
}
