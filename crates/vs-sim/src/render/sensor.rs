//! What the sensor adds to the rendered irradiance: a Gaussian blur of standard deviation `σ_b` pixels
//! (separable, kernel `exp(−k²/2σ_b²)` normalised over `|k| ≤ ⌈3σ_b⌉`, the image's border pixels repeated),
//! then Gaussian noise of standard deviation `σ_n` grey levels drawn from ChaCha8 seeded with `seed`, one
//! stream per row (so rows drawn in parallel give the same image), then rounding to `0..=255`.
#![warn(clippy::indexing_slicing, clippy::arithmetic_side_effects)]

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use rayon::prelude::*;

use super::RenderPixel;

/// The normalised kernel `w_k`, `k = −K..=K`, `K = ⌈3σ⌉` (σ > 0 and finite, checked by the caller).
pub(crate) fn gaussian_kernel(sigma: f64) -> Vec<f32> {
    let half = (3.0 * sigma).ceil() as i32;
    let w: Vec<f64> =
        (half.saturating_neg()..=half).map(|k| (-f64::from(k).powi(2) / (2.0 * sigma * sigma)).exp()).collect();
    let sum: f64 = w.iter().sum();
    w.iter().map(|x| (x / sum) as f32).collect()
}

/// `Σ_k w_k src[clamp(c + k − K)]`, the sum in `k` order.
#[inline]
fn tap(src: impl Fn(usize) -> f32, kernel: &[f32], centre: usize, len: usize) -> f32 {
    let half = kernel.len() / 2;
    let last = len.saturating_sub(1);
    kernel.iter().enumerate().fold(0.0, |acc, (k, w)| {
        let at = centre.saturating_add(k).saturating_sub(half).min(last);
        acc + w * src(at)
    })
}

/// Blurs `image` (`width`-pixel rows) in place with `kernel`, through `scratch` (same length); rows in
/// parallel when `parallel`.
pub(crate) fn blur(image: &mut [f32], scratch: &mut [f32], width: usize, kernel: &[f32], parallel: bool) {
    let height = image.len().checked_div(width).unwrap_or(0);
    {
        let src: &[f32] = image;
        let horizontal = |(i, row): (usize, &mut [f32])| {
            let line = src.get(i.saturating_mul(width)..).unwrap_or(&[]);
            for (j, out) in row.iter_mut().enumerate() {
                *out = tap(|c| line.get(c).copied().unwrap_or(0.0), kernel, j, width);
            }
        };
        if parallel {
            scratch.par_chunks_mut(width).enumerate().for_each(horizontal);
        } else {
            scratch.chunks_mut(width).enumerate().for_each(horizontal);
        }
    }
    let src: &[f32] = scratch;
    let vertical = |(i, row): (usize, &mut [f32])| {
        for (j, out) in row.iter_mut().enumerate() {
            let at = |r: usize| src.get(r.saturating_mul(width).saturating_add(j)).copied().unwrap_or(0.0);
            *out = tap(at, kernel, i, height);
        }
    };
    if parallel {
        image.par_chunks_mut(width).enumerate().for_each(vertical);
    } else {
        image.chunks_mut(width).enumerate().for_each(vertical);
    }
}

/// Adds noise of `sigma` grey levels (stream `seed`, one per row) to `image` and writes it into `out`
/// ([`RenderPixel::from_sensor`]: rounded for `u8`).
pub(crate) fn quantize<P: RenderPixel>(
    image: &[f32],
    out: &mut [P],
    width: usize,
    sigma: f64,
    seed: u64,
    parallel: bool,
) {
    let normal = Normal::new(0.0, sigma).ok().filter(|_| sigma > 0.0);
    let row = |(i, (dst, src)): (usize, (&mut [P], &[f32]))| {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(i as u64);
        for (d, &s) in dst.iter_mut().zip(src) {
            let noisy = match &normal {
                Some(n) => f64::from(s) + n.sample(&mut rng),
                None => f64::from(s),
            };
            *d = P::from_sensor(noisy);
        }
    };
    if parallel {
        out.par_chunks_mut(width).zip(image.par_chunks(width)).enumerate().for_each(row);
    } else {
        out.chunks_mut(width).zip(image.chunks(width)).enumerate().for_each(row);
    }
}
