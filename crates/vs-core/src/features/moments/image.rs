//! Dense moments of an image region, ViSP's `DENSE_FULL_OBJECT` (`vpMomentObject::fromImage`): every pixel
//! `(i, j)` of the region is a sample of area `1/(px·py)` at its normalized coordinates
//! `x = (j − u0)/px`, `y = (i − v0)/py`, so `m_kl = Σ w(i, j) x^k y^l / (px·py)` approximates [6.36].

use super::object::{MomentKind, Moments, Table, ZERO, accumulate_weighted, check_order_arg};
use crate::error::{Error, Result};
use crate::features::luminance::Pixel;
use crate::image::ImageView;
use crate::intrinsics::Intrinsics;

/// The order Python's `vs.moments.image` computes unless told: 3 is enough for the area, centroid and
/// orientation features and their interaction matrices up to order 2.
pub const IMAGE_MOMENTS_ORDER: usize = 3;

/// Which pixels make the region, and how much each weighs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Region {
    /// A binary region: the pixels brighter than the threshold (`I > t`, as ViSP's `fromImage(I, t, cam)`),
    /// each of weight 1.
    Threshold(u8),
    /// A grayscale-weighted region on a black background: weight `I/255` (ViSP's photometric moments,
    /// `fromImage(I, cam, BLACK)`).
    BrightOnDark,
    /// A grayscale-weighted region on a white background: weight `1 − I/255` (`fromImage(I, cam, WHITE)`).
    DarkOnBright,
}

impl Region {
    /// The background [`Region::weighted`] is given unless told: black (a bright object).
    pub const DEFAULT_BACKGROUND: &'static str = "black";

    /// The accepted background names of [`Region::weighted`].
    pub const BACKGROUNDS: &'static str = "\"black\" (bright object), \"white\" (dark object)";

    /// The grayscale-weighted region on a `"black"` ([`Region::BrightOnDark`]) or `"white"`
    /// ([`Region::DarkOnBright`]) background.
    pub fn weighted(background: &str) -> Result<Self> {
        match background {
            "black" => Ok(Region::BrightOnDark),
            "white" => Ok(Region::DarkOnBright),
            _ => Err(Error::UnknownName { input: "background", accepted: Self::BACKGROUNDS }),
        }
    }

    /// The weight of a pixel of intensity `v` (grey levels, `0..=255`).
    #[inline]
    fn weight(&self, v: f64) -> f64 {
        match *self {
            Region::Threshold(t) => f64::from(u8::from(v > f64::from(t))),
            Region::BrightOnDark => v / 255.0,
            Region::DarkOnBright => 1.0 - v / 255.0,
        }
    }
}

impl Moments {
    /// The dense moments (`i + j ≤ order`, `order` in `1..=6`) of the region of `image` that `region`
    /// selects, seen through `intrinsics`; the centred moments `μ_ij` [6.38] from a second pass about the
    /// centroid (not expanded from `m_ij`, which loses digits far from the principal point). The kind is
    /// [`MomentKind::Dense`]: the region is a planar object, and the dense interaction matrices apply.
    ///
    /// The pixels are grey levels: `u8`, or `f32`/`f64` on the same `0..=255` scale (a render before its
    /// rounding, vs-sim's `Renderer::render` into `f32`), weighed by the same [`Region`] rule.
    ///
    /// Errors: a region with no weight ([`Error::Degenerate`], e.g. no pixel above the threshold), an order
    /// outside `1..=6`. Nothing is allocated; `O(width · height · order²)`.
    pub fn from_image<P: Pixel>(
        image: &ImageView<'_, P>,
        region: Region,
        intrinsics: &Intrinsics,
        order: usize,
    ) -> Result<Self> {
        let order = check_order_arg(order)?;
        let sample = |m: &mut Table, xg: f64, yg: f64| {
            for (i, row) in image.rows().enumerate() {
                let y = (i as f64 - intrinsics.v0) / intrinsics.py - yg;
                for (j, &v) in row.iter().enumerate() {
                    let w = region.weight(v.value());
                    if w != 0.0 {
                        accumulate_weighted(m, (j as f64 - intrinsics.u0) / intrinsics.px - xg, y, w, order);
                    }
                }
            }
            let area = 1.0 / (intrinsics.px * intrinsics.py);
            m.iter_mut().flatten().for_each(|v| *v *= area);
        };
        let mut m = ZERO;
        sample(&mut m, 0.0, 0.0);
        if !(m[0][0] > 0.0) {
            return Err(Error::Degenerate { input: "image region", why: "no pixel of the image is in the region" });
        }
        let (xg, yg) = (m[1][0] / m[0][0], m[0][1] / m[0][0]);
        let mut mu = ZERO;
        sample(&mut mu, xg, yg);
        (mu[1][0], mu[0][1]) = (0.0, 0.0);
        Self::checked(MomentKind::Dense, order, m, mu, xg, yg, "image moments")
    }
}
