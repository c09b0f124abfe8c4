//! Blob detection, tracking and matching on synthetic dots drawn with exact-by-supersampling coverage.
use vs_core::image::ImageView;
use vs_sim::Error;
use vs_sim::blob::{
    Blob, BlobConfig, BlobDetector, BlobTracker, Centroid, Connectivity, Polarity, TrackerConfig, match_blobs,
};

const W: usize = 96;
const H: usize = 72;

/// Discs `(u, v, r)` at grey 200 on 10, each pixel's coverage from 16 × 16 samples.
fn dots(discs: &[(f64, f64, f64)]) -> Vec<u8> {
    let mut img = vec![10u8; W * H];
    for (k, px) in img.iter_mut().enumerate() {
        let (u, v) = ((k % W) as f64, (k / W) as f64);
        let mut cover: f64 = 0.0;
        for &(cu, cv, r) in discs {
            let mut inside = 0;
            for a in 0..16 {
                for b in 0..16 {
                    let (x, y) = (u - 0.5 + (a as f64 + 0.5) / 16.0, v - 0.5 + (b as f64 + 0.5) / 16.0);
                    inside += i32::from((x - cu).powi(2) + (y - cv).powi(2) <= r * r);
                }
            }
            cover = cover.max(f64::from(inside) / 256.0);
        }
        *px = (10.0 + 190.0 * cover).round() as u8;
    }
    img
}

fn detector(centroid: Centroid) -> BlobDetector {
    BlobDetector::new(BlobConfig { threshold: 105, centroid, ..BlobConfig::default() }).unwrap()
}

#[test]
fn centroids_are_sub_pixel_and_the_intensity_centroid_is_unbiased() {
    let discs = [(20.3, 15.7, 4.0), (60.55, 40.2, 6.5), (80.0, 60.0, 2.2)];
    let img = dots(&discs);
    let view = ImageView::new(&img, W, H).unwrap();
    let (mut worst_bin, mut worst_int): (f64, f64) = (0.0, 0.0);
    for (centroid, worst) in
        [(Centroid::Binary, &mut worst_bin), (Centroid::Intensity { background: 10 }, &mut worst_int)]
    {
        let blobs = detector(centroid).detect(&view).unwrap();
        assert_eq!(blobs.len(), 3);
        for (b, &(cu, cv, r)) in blobs.iter().zip(&discs) {
            *worst = worst.max((b.centroid[0] - cu).hypot(b.centroid[1] - cv));
            // The area is the disc's, to its pixelated edge.
            assert!((b.area as f64 - std::f64::consts::PI * r * r).abs() < 2.0 * std::f64::consts::PI * r + 2.0);
            // An isotropic dot: μ20 ≈ μ02 ≈ r²/4, μ11 ≈ 0.
            assert!((b.mu[0] - b.mu[2]).abs() < 0.1 * r * r && b.mu[1].abs() < 0.05 * r * r, "{b:?}");
            assert!(!b.touches_border);
        }
    }
    eprintln!("centroid error: binary {worst_bin:.4} px, intensity {worst_int:.5} px");
    assert!(worst_int < 0.01, "intensity centroid error {worst_int}");
    assert!(worst_bin < 0.25 && worst_bin > worst_int, "binary {worst_bin} vs intensity {worst_int}");
}

#[test]
fn area_bounds_polarity_and_connectivity() {
    let img = dots(&[(20.0, 20.0, 1.0), (50.0, 30.0, 5.0)]);
    let view = ImageView::new(&img, W, H).unwrap();
    let mut d = BlobDetector::new(BlobConfig { threshold: 105, min_area: 10, ..BlobConfig::default() }).unwrap();
    let blobs = d.detect(&view).unwrap();
    assert_eq!(blobs.len(), 1, "the 1-pixel-radius dot is noise");
    let inverted: Vec<u8> = img.iter().map(|v| 255 - v).collect();
    d.config.polarity = Polarity::Dark;
    d.config.threshold = 150;
    let dark = d.detect(&ImageView::new(&inverted, W, H).unwrap()).unwrap();
    assert_eq!(dark.len(), 1);
    assert!((dark[0].centroid[0] - blobs[0].centroid[0]).abs() < 1e-12);
    // Two pixels touching at a corner: one blob 8-connected, two 4-connected.
    let mut diag = vec![0u8; 16];
    diag[5] = 255;
    diag[10] = 255;
    let v = ImageView::new(&diag, 4, 4).unwrap();
    let mut d = BlobDetector::new(BlobConfig { min_area: 1, ..BlobConfig::default() }).unwrap();
    assert_eq!(d.detect(&v).unwrap().len(), 1);
    d.config.connectivity = Connectivity::Four;
    assert_eq!(d.detect(&v).unwrap().len(), 2);
    assert!(matches!(
        BlobDetector::new(BlobConfig { min_area: 5, max_area: 4, ..BlobConfig::default() }),
        Err(Error::Invalid { input: "blob area bounds", .. })
    ));
}

#[test]
fn a_tracker_follows_moving_dots_then_reports_loss_and_merge() {
    let mut discs = vec![(20.0, 20.0, 4.0), (60.0, 30.0, 4.0)];
    let first = dots(&discs);
    let blobs =
        detector(Centroid::Intensity { background: 10 }).detect(&ImageView::new(&first, W, H).unwrap()).unwrap();
    let cfg = TrackerConfig {
        blob: BlobConfig { threshold: 105, centroid: Centroid::Intensity { background: 10 }, ..BlobConfig::default() },
        search_radius: 10,
        max_growth: 1.8,
    };
    let mut tracker = BlobTracker::new(cfg, blobs).unwrap();
    for step in 1..=10 {
        discs[0].0 += 1.3;
        discs[1].1 += 0.7;
        let img = dots(&discs);
        let tracked = tracker.track(&ImageView::new(&img, W, H).unwrap()).unwrap();
        for (b, d) in tracked.iter().zip(&discs) {
            assert!((b.centroid[0] - d.0).hypot(b.centroid[1] - d.1) < 0.01, "step {step}: {b:?}");
        }
    }
    // A jump beyond the search window: lost, and the last positions are kept.
    let before: Vec<Blob> = tracker.blobs.clone();
    let img = dots(&[(discs[0].0 + 25.0, discs[0].1, 4.0), discs[1]]);
    assert!(matches!(
        tracker.track(&ImageView::new(&img, W, H).unwrap()),
        Err(Error::BlobLost { index: 0, radius: 10, .. })
    ));
    assert_eq!(tracker.blobs, before);
    // The two dots run into each other: merged.
    let (a, b) = (tracker.blobs[0].centroid, tracker.blobs[1].centroid);
    let mid = ((a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0);
    let mut near = TrackerConfig { search_radius: 40, ..cfg };
    near.blob.max_area = 10_000;
    let mut t = BlobTracker::new(near, tracker.blobs.clone()).unwrap();
    let img = dots(&[(mid.0 - 3.0, mid.1, 4.0), (mid.0 + 3.0, mid.1, 4.0)]);
    let err = t.track(&ImageView::new(&img, W, H).unwrap()).unwrap_err();
    assert!(matches!(err, Error::BlobsMerged { first: 0, .. }), "{err}");
    assert_eq!(err.kind(), vs_core::error::ErrorKind::Tracking);
}

#[test]
fn blobs_match_model_points_only_when_unambiguous() {
    let img = dots(&[(20.0, 20.0, 3.0), (60.0, 20.0, 3.0), (60.0, 50.0, 3.0), (20.0, 50.0, 3.0)]);
    let blobs = detector(Centroid::Binary).detect(&ImageView::new(&img, W, H).unwrap()).unwrap();
    let predicted = [[61.0, 51.0], [19.0, 21.0], [58.0, 22.0], [22.0, 49.0]];
    let centroids: Vec<[f64; 2]> = blobs.iter().map(|b| b.centroid).collect();
    let m = match_blobs(&centroids, &predicted, 5.0).unwrap();
    for (k, &b) in m.iter().enumerate() {
        assert!((blobs[b].centroid[0] - predicted[k][0]).abs() < 3.0);
    }
    // Two points nearest the same blob: the second one is refused, not guessed.
    let err = match_blobs(&centroids, &[[20.0, 20.0], [21.0, 21.0]], 5.0).unwrap_err();
    assert!(matches!(err, Error::UnmatchedPoint { index: 1, .. }), "{err}");
    assert!(matches!(
        match_blobs(&centroids, &[[40.0, 35.0]], 5.0),
        Err(Error::UnmatchedPoint { index: 0, nearest: Some(_), .. })
    ));
    assert!(matches!(match_blobs(&[], &[[40.0, 35.0]], 5.0), Err(Error::UnmatchedPoint { nearest: None, .. })));
    assert!(matches!(
        match_blobs(&centroids, &[[f64::NAN, 0.0]], 5.0),
        Err(Error::NonFiniteInput { input: "predicted", .. })
    ));
    assert!(matches!(
        match_blobs(&centroids, &predicted, 0.0),
        Err(Error::InvalidOption { option: "max_distance", .. })
    ));
}
