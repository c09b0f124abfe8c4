//! Blobs: the connected regions of an image brighter (or darker) than a threshold, with sub-pixel centroids
//! and second-order moments (what ViSP's `vpDot`/`vpDot2` measure), a tracker that follows them from frame
//! to frame by searching around their last position, and their matching to the predicted image of model
//! points. A lost blob or two blobs that merge are errors, never guesses.
#![warn(clippy::indexing_slicing, clippy::arithmetic_side_effects)]

use crate::error::{Error, Result};
use vs_core::image::ImageView;

/// Which side of the threshold a blob is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Polarity {
    /// Pixels `> threshold` (a bright dot on a dark background).
    Bright,
    /// Pixels `< threshold` (a dark dot on a bright background).
    Dark,
}

impl std::str::FromStr for Polarity {
    type Err = Error;
    /// `"bright"` or `"dark"`.
    fn from_str(name: &str) -> Result<Self> {
        match name {
            "bright" => Ok(Polarity::Bright),
            "dark" => Ok(Polarity::Dark),
            other => {
                Err(Error::Invalid { input: "polarity", why: format!("must be \"bright\" or \"dark\", got {other:?}") })
            }
        }
    }
}

/// How a blob's centroid weighs its pixels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Centroid {
    /// Every pixel of the component weighs 1 (ViSP's `vpDot`): biased by up to half a pixel on the edges of
    /// an anti-aliased or blurred dot.
    Binary,
    /// Each pixel of the component and of the one-pixel ring around it weighs its contrast to
    /// `background` (`I − background` for bright blobs, `background − I` for dark ones, 0 if negative): the
    /// centroid of the light a blurred or anti-aliased dot spreads, unbiased when its edges are linear in
    /// coverage.
    Intensity {
        /// The background's grey level.
        background: u8,
    },
}

impl Centroid {
    /// The background grey level of [`Centroid::Intensity`] unless told: black.
    pub const DEFAULT_BACKGROUND: u8 = 0;

    /// `"binary"`, or `"intensity"` with the background's grey level.
    pub fn parse(name: &str, background: u8) -> Result<Self> {
        match name {
            "binary" => Ok(Centroid::Binary),
            "intensity" => Ok(Centroid::Intensity { background }),
            other => Err(Error::Invalid {
                input: "centroid",
                why: format!("must be \"binary\" or \"intensity\", got {other:?}"),
            }),
        }
    }
}

/// 4- or 8-connected components.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Connectivity {
    /// Edge neighbours only.
    Four,
    /// Edge and corner neighbours.
    Eight,
}

/// What a detector looks for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BlobConfig {
    /// The grey level that separates blob from background.
    pub threshold: u8,
    /// Bright or dark blobs.
    pub polarity: Polarity,
    /// Components of fewer pixels are noise, skipped.
    pub min_area: usize,
    /// Components of more pixels are not dots, skipped.
    pub max_area: usize,
    /// How pixels connect.
    pub connectivity: Connectivity,
    /// How the centroid weighs the pixels.
    pub centroid: Centroid,
}

impl Connectivity {
    /// From the number of neighbours, 4 or 8.
    pub fn from_neighbours(n: u32) -> Result<Self> {
        match n {
            4 => Ok(Connectivity::Four),
            8 => Ok(Connectivity::Eight),
            _ => Err(Error::InvalidOption { option: "connectivity", why: "must be 4 or 8", value: f64::from(n) }),
        }
    }
}

impl Default for BlobConfig {
    /// Bright blobs over 128, from 4 pixels to a quarter of a VGA image, 8-connected, binary centroids.
    fn default() -> Self {
        Self {
            threshold: 128,
            polarity: Polarity::Bright,
            min_area: 4,
            max_area: 640 * 480 / 4,
            connectivity: Connectivity::Eight,
            centroid: Centroid::Binary,
        }
    }
}

impl BlobConfig {
    /// Checks the area bounds.
    pub fn validate(&self) -> Result<()> {
        if self.min_area == 0 || self.min_area > self.max_area {
            return Err(Error::Invalid {
                input: "blob area bounds",
                why: format!("need 1 ≤ min_area ≤ max_area, got {} and {}", self.min_area, self.max_area),
            });
        }
        Ok(())
    }

    fn inside(&self, v: u8) -> bool {
        match self.polarity {
            Polarity::Bright => v > self.threshold,
            Polarity::Dark => v < self.threshold,
        }
    }

    /// The centroid weight of a pixel of grey level `v` (binary: 1 inside, 0 outside).
    fn weight(&self, v: u8, inside: bool) -> f64 {
        match (self.centroid, self.polarity) {
            (Centroid::Binary, _) => f64::from(u8::from(inside)),
            (Centroid::Intensity { background }, Polarity::Bright) => f64::from(v.saturating_sub(background)),
            (Centroid::Intensity { background }, Polarity::Dark) => f64::from(background.saturating_sub(v)),
        }
    }
}

/// One blob, in pixel coordinates (`u` column, `v` row, ViSP's convention; pixel centres at integers).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Blob {
    /// Pixels of the component.
    pub area: usize,
    /// The weighted centroid `(u, v)`.
    pub centroid: [f64; 2],
    /// Centred second moments `(μ20, μ11, μ02)` of the weighted pixels, normalized by the total weight
    /// (pixels²): the dot's spread and orientation.
    pub mu: [f64; 3],
    /// Bounding box `(u_min, v_min, u_max, v_max)`, inclusive.
    pub bbox: [usize; 4],
    /// Whether the component touches the border of the image (or of the search window): it may be cut.
    pub touches_border: bool,
}

/// Finds blobs; holds the buffers it reuses, so that detecting in frames of one size allocates nothing
/// after the first.
#[derive(Debug, Clone, Default)]
pub struct BlobDetector {
    /// What to look for.
    pub config: BlobConfig,
    labels: Vec<u32>,
    ring: Vec<u32>,
    todo: Vec<(usize, usize)>,
}

/// Running sums of one component.
#[derive(Default)]
struct Sums {
    w: f64,
    u: f64,
    v: f64,
    uu: f64,
    uv: f64,
    vv: f64,
}

impl Sums {
    fn add(&mut self, w: f64, u: usize, v: usize) {
        if w > 0.0 {
            let (u, v) = (u as f64, v as f64);
            self.w += w;
            self.u += w * u;
            self.v += w * v;
            self.uu += w * u * u;
            self.uv += w * u * v;
            self.vv += w * v * v;
        }
    }
}

impl BlobDetector {
    /// A detector with `config`.
    pub fn new(config: BlobConfig) -> Result<Self> {
        config.validate()?;
        Ok(Self { config, ..Self::default() })
    }

    /// Every blob of `image`, in the order of their first pixel (row by row), into `out` (cleared first).
    pub fn detect_into(&mut self, image: &ImageView<'_, u8>, out: &mut Vec<Blob>) -> Result<()> {
        self.config.validate()?;
        out.clear();
        let (w, h) = (image.width(), image.height());
        let n = w.checked_mul(h).ok_or(Error::Invalid { input: "image", why: "too large".into() })?;
        for buf in [&mut self.labels, &mut self.ring] {
            buf.clear();
            buf.resize(n, 0);
        }
        let mut id: u32 = 0;
        for v0 in 0..h {
            for u0 in 0..w {
                let start = image.get(v0, u0).is_some_and(|p| self.config.inside(p));
                if !start || self.labels.get(at(w, u0, v0)).is_some_and(|&l| l != 0) {
                    continue;
                }
                id = id.checked_add(1).ok_or(Error::Invalid { input: "image", why: "too many blobs".into() })?;
                if let Some(blob) = self.flood(image, u0, v0, id) {
                    out.push(blob);
                }
            }
        }
        Ok(())
    }

    /// [`BlobDetector::detect_into`] into a new vector.
    pub fn detect(&mut self, image: &ImageView<'_, u8>) -> Result<Vec<Blob>> {
        let mut out = Vec::new();
        self.detect_into(image, &mut out)?;
        Ok(out)
    }

    /// Labels the component of `(u0, v0)` with `id` and measures it (`None` outside the area bounds).
    fn flood(&mut self, image: &ImageView<'_, u8>, u0: usize, v0: usize, id: u32) -> Option<Blob> {
        let (w, h) = (image.width(), image.height());
        let cfg = self.config;
        let eight = cfg.connectivity == Connectivity::Eight;
        let ring = matches!(cfg.centroid, Centroid::Intensity { .. });
        let (mut area, mut sums, mut bbox, mut border) = (0usize, Sums::default(), [u0, v0, u0, v0], false);
        self.todo.clear();
        self.todo.push((u0, v0));
        if let Some(l) = self.labels.get_mut(at(w, u0, v0)) {
            *l = id;
        }
        while let Some((u, v)) = self.todo.pop() {
            area = area.saturating_add(1);
            let value = image.get(v, u).unwrap_or(0);
            sums.add(cfg.weight(value, true), u, v);
            bbox = [bbox[0].min(u), bbox[1].min(v), bbox[2].max(u), bbox[3].max(v)];
            border |= u == 0 || v == 0 || u.saturating_add(1) == w || v.saturating_add(1) == h;
            for (du, dv) in NEIGHBOURS {
                let (Some(nu), Some(nv)) = (u.checked_add_signed(du), v.checked_add_signed(dv)) else { continue };
                let Some(p) = image.get(nv, nu) else { continue };
                let k = at(w, nu, nv);
                if cfg.inside(p) {
                    let diagonal = du != 0 && dv != 0;
                    if (eight || !diagonal) && self.labels.get(k).is_some_and(|&l| l == 0) {
                        if let Some(l) = self.labels.get_mut(k) {
                            *l = id;
                        }
                        self.todo.push((nu, nv));
                    }
                } else if ring && self.ring.get(k).is_some_and(|&r| r != id) {
                    if let Some(r) = self.ring.get_mut(k) {
                        *r = id;
                    }
                    sums.add(cfg.weight(p, false), nu, nv);
                }
            }
        }
        if area < cfg.min_area || area > cfg.max_area || sums.w <= 0.0 {
            return None;
        }
        let (cu, cv) = (sums.u / sums.w, sums.v / sums.w);
        let mu = [sums.uu / sums.w - cu * cu, sums.uv / sums.w - cu * cv, sums.vv / sums.w - cv * cv];
        Some(Blob { area, centroid: [cu, cv], mu, bbox, touches_border: border })
    }
}

/// The index of pixel `(u, v)` in a row-major buffer of width `w` (past the end, never wrapping, when
/// out of range).
#[inline]
fn at(w: usize, u: usize, v: usize) -> usize {
    v.saturating_mul(w).saturating_add(u)
}

/// The eight neighbours `(du, dv)`.
const NEIGHBOURS: [(isize, isize); 8] = [(-1, -1), (0, -1), (1, -1), (-1, 0), (1, 0), (-1, 1), (0, 1), (1, 1)];

/// How a tracker searches.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackerConfig {
    /// What a blob is.
    pub blob: BlobConfig,
    /// Half-size of the square searched around each blob's last centroid (pixels).
    pub search_radius: usize,
    /// A blob whose area grows by more than this factor from one frame to the next has merged with another.
    pub max_growth: f64,
}

impl Default for TrackerConfig {
    /// A 20-pixel search radius; growth beyond 1.8× is a merge.
    fn default() -> Self {
        Self { blob: BlobConfig::default(), search_radius: 20, max_growth: 1.8 }
    }
}

/// Follows a set of blobs across frames (ViSP's dot trackers: each blob is searched for in a window
/// around its last position, and the nearest blob there is taken).
#[derive(Debug, Clone)]
pub struct BlobTracker {
    /// How it searches.
    pub config: TrackerConfig,
    /// The blobs as last seen, in the order they were given.
    pub blobs: Vec<Blob>,
    detector: BlobDetector,
    found: Vec<Blob>,
}

impl BlobTracker {
    /// A tracker of `blobs` (from a first detection, or chosen by the user).
    pub fn new(config: TrackerConfig, blobs: Vec<Blob>) -> Result<Self> {
        if !(config.max_growth > 1.0) {
            return Err(Error::InvalidOption { option: "max_growth", why: "must be > 1", value: config.max_growth });
        }
        if config.search_radius == 0 {
            return Err(Error::InvalidOption { option: "search_radius", why: "must be ≥ 1 pixel", value: 0.0 });
        }
        Ok(Self { detector: BlobDetector::new(config.blob)?, config, blobs, found: Vec::new() })
    }

    /// Finds every blob in `image` near its last position and updates [`BlobTracker::blobs`].
    ///
    /// Errors: [`Error::BlobLost`] when no blob is in a window, [`Error::BlobsMerged`] when two tracked
    /// blobs land on the same one or one grows beyond `max_growth`. On error the blobs keep their last
    /// positions.
    pub fn track(&mut self, image: &ImageView<'_, u8>) -> Result<&[Blob]> {
        let mut next = self.blobs.clone();
        let r = self.config.search_radius;
        for (index, (last, new)) in self.blobs.iter().zip(next.iter_mut()).enumerate() {
            let [cu, cv] = last.centroid;
            let lost = || Error::BlobLost { index, u: cu, v: cv, radius: r };
            // The window, clipped to the image (float-to-usize casts saturate at 0).
            let (rf, last_u, last_v) = (r as f64, image.width() as f64 - 1.0, image.height() as f64 - 1.0);
            let (u0, v0) = ((cu.round() - rf).max(0.0) as usize, (cv.round() - rf).max(0.0) as usize);
            let (u1, v1) = ((cu.round() + rf).min(last_u) as usize, (cv.round() + rf).min(last_v) as usize);
            if !(cu.is_finite() && cv.is_finite())
                || cu.round() + rf < 0.0
                || cv.round() + rf < 0.0
                || u0 > u1
                || v0 > v1
            {
                return Err(lost());
            }
            let window = image
                .window(v0, u0, v1.saturating_sub(v0).saturating_add(1), u1.saturating_sub(u0).saturating_add(1))
                .map_err(Error::from)?;
            self.detector.detect_into(&window, &mut self.found)?;
            let d2 = |b: &Blob| (b.centroid[0] + u0 as f64 - cu).powi(2) + (b.centroid[1] + v0 as f64 - cv).powi(2);
            let best = self.found.iter().min_by(|a, b| d2(a).total_cmp(&d2(b))).ok_or_else(lost)?;
            if best.area as f64 > self.config.max_growth * last.area as f64 {
                return Err(Error::BlobsMerged { first: index, second: None, area: best.area, last_area: last.area });
            }
            *new = Blob {
                centroid: [best.centroid[0] + u0 as f64, best.centroid[1] + v0 as f64],
                bbox: {
                    let [a, b, c, d] = best.bbox;
                    [a.saturating_add(u0), b.saturating_add(v0), c.saturating_add(u0), d.saturating_add(v0)]
                },
                touches_border: best.touches_border,
                ..*best
            };
        }
        for (i, a) in next.iter().enumerate() {
            if let Some(j) =
                next.iter().skip(i.saturating_add(1)).position(|b| b.bbox == a.bbox && b.centroid == a.centroid)
            {
                return Err(Error::BlobsMerged {
                    first: i,
                    second: Some(i.saturating_add(1).saturating_add(j)),
                    area: a.area,
                    last_area: a.area,
                });
            }
        }
        self.blobs = next;
        Ok(&self.blobs)
    }
}

/// Matches blob centroids (e.g. [`Blob::centroid`]) to the predicted pixels of model points: point `k` gets
/// blob `b` when each is the other's nearest and they are within `max_distance` pixels. Returns, for each
/// point, its blob's index.
///
/// Errors: [`Error::UnmatchedPoint`] for the first point without such a blob (none near, or a blob nearer
/// to another point: the match would be a guess).
pub fn match_blobs(blobs: &[[f64; 2]], predicted: &[[f64; 2]], max_distance: f64) -> Result<Vec<usize>> {
    if !(max_distance > 0.0) {
        return Err(Error::InvalidOption { option: "max_distance", why: "must be > 0 pixels", value: max_distance });
    }
    let d2 = |b: &[f64; 2], p: &[f64; 2]| (b[0] - p[0]).powi(2) + (b[1] - p[1]).powi(2);
    for (k, p) in predicted.iter().enumerate() {
        if let Some(&value) = p.iter().find(|c| !c.is_finite()) {
            return Err(Error::NonFiniteInput { input: "predicted", index: k, value });
        }
    }
    let nearest =
        |p: &[f64; 2]| blobs.iter().enumerate().map(|(b, blob)| (b, d2(blob, p))).min_by(|a, b| a.1.total_cmp(&b.1));
    let nearest_point = |blob: &[f64; 2]| {
        predicted.iter().enumerate().map(|(k, p)| (k, d2(blob, p))).min_by(|a, b| a.1.total_cmp(&b.1)).map(|m| m.0)
    };
    predicted
        .iter()
        .enumerate()
        .map(|(k, p)| match nearest(p) {
            Some((b, d)) if d <= max_distance * max_distance && blobs.get(b).and_then(nearest_point) == Some(k) => {
                Ok(b)
            }
            found => Err(Error::UnmatchedPoint { index: k, u: p[0], v: p[1], nearest: found.map(|m| m.1.sqrt()) }),
        })
        .collect()
}
