//! Grayscale images: the `image` crate's [`GrayImage`] as the container, lent to vs-core as an
//! [`ImageView`] (row-major, pixel `(i, j)` = row `i`, column `j`, as ViSP's `I[i][j]`), and read from or
//! written to PGM (binary or ASCII) and PNG files.

use crate::error::{Error, Result};
use std::path::Path;
use vs_core::image::ImageView;

pub use ::image::GrayImage;

/// The largest image (pixels) read, written or rendered: 2²⁸ (16384 × 16384), so that every buffer of
/// an image fits in memory and every index fits in `usize` and `u32`.
pub const MAX_PIXELS: u64 = 1 << 28;

/// A view of `image`'s pixels for vs-core (no copy).
///
/// ```
/// # use vs_sim::image::{GrayImage, view};
/// let img = GrayImage::from_fn(3, 2, |x, y| image::Luma([(10 * y + x) as u8]));
/// let v = view(&img)?;
/// assert_eq!((v.width(), v.height(), v.get(1, 2)), (3, 2, Some(12)));
/// # Ok::<(), vs_sim::Error>(())
/// ```
pub fn view(image: &GrayImage) -> Result<ImageView<'_, u8>> {
    Ok(ImageView::new(image.as_raw(), image.width() as usize, image.height() as usize)?)
}

/// A grayscale image of `width × height` pixels from row-major `pixels`; errors name `input`.
pub fn from_pixels(input: &'static str, width: u32, height: u32, pixels: Vec<u8>) -> Result<GrayImage> {
    check_size(input, width, height)?;
    let expected = (width as usize).saturating_mul(height as usize);
    let got = pixels.len();
    GrayImage::from_raw(width, height, pixels).ok_or(Error::LengthMismatch {
        first: input,
        first_len: got,
        second: "width × height",
        second_len: expected,
    })
}

/// Checks an image size: both sides > 0, at most [`MAX_PIXELS`] pixels.
pub(crate) fn check_size(input: &'static str, width: u32, height: u32) -> Result<()> {
    if width == 0 || height == 0 || u64::from(width) * u64::from(height) > MAX_PIXELS {
        return Err(Error::Invalid {
            input,
            why: format!("must be non-empty and at most {MAX_PIXELS} pixels, got {width} × {height}"),
        });
    }
    Ok(())
}

/// Reads a grayscale image from a PGM (`P2`/`P5`) or PNG file, the format found from the content. A colour
/// or 16-bit file is converted to 8-bit luma (the `image` crate's `to_luma8`: Rec. 709 weights, 16-bit
/// values scaled by 255/65535).
///
/// Errors: [`Error::ImageFile`] naming the path (unreadable file, unknown or corrupt format); an empty image.
pub fn read(path: impl AsRef<Path>) -> Result<GrayImage> {
    let path = path.as_ref();
    let fail = |message: String| Error::ImageFile { path: path.to_path_buf(), operation: "read", message };
    let reader = ::image::ImageReader::open(path)
        .map_err(|e| fail(e.to_string()))?
        .with_guessed_format()
        .map_err(|e| fail(e.to_string()))?;
    let decoded = reader.decode().map_err(|e| fail(e.to_string()))?;
    let gray = decoded.into_luma8();
    check_size("image file", gray.width(), gray.height())?;
    Ok(gray)
}

/// Writes `image` to `path`: binary PGM (`P5`) for a `.pgm` extension, PNG for `.png` (case-insensitive).
///
/// Errors: [`Error::ImageFile`] naming the path (another extension, a file that cannot be written).
pub fn write(path: impl AsRef<Path>, image: &GrayImage) -> Result<()> {
    let path = path.as_ref();
    let fail = |message: String| Error::ImageFile { path: path.to_path_buf(), operation: "write", message };
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    let format = match ext.as_deref() {
        Some("pgm") => ::image::ImageFormat::Pnm,
        Some("png") => ::image::ImageFormat::Png,
        _ => return Err(fail("the extension must be .pgm or .png".into())),
    };
    check_size("image", image.width(), image.height())?;
    image.save_with_format(path, format).map_err(|e| fail(e.to_string()))
}
