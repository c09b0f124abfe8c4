//! Dense moments of image regions against ViSP 3.5's `vpMomentObject::fromImage` (`DENSE_FULL_OBJECT`,
//! `tests/data/visp_images`), and the grayscale-weighted regions against the binary ones.
mod common;

use serde_json::Value;
use vs_core::Error;
use vs_core::features::moments::{MomentKind, Moments, Region};
use vs_core::image::ImageView;
use vs_core::intrinsics::Intrinsics;

fn refs() -> Value {
    serde_json::from_str(&std::fs::read_to_string(format!("{}/images.json", common::VISP_IMAGES)).expect("json"))
        .expect("parse")
}

fn camera(r: &Value) -> Intrinsics {
    let c = &r["camera"];
    let f = |k: &str| c[k].as_f64().expect("camera");
    Intrinsics::new(f("px"), f("py"), f("u0"), f("v0")).expect("intrinsics")
}

#[test]
fn binary_regions_match_visp_dense_full_object() {
    let r = refs();
    let cam = camera(&r);
    let mut worst: f64 = 0.0;
    for case in r["dense_moments"].as_array().expect("cases") {
        let (w, h, px) = common::read_pgm(case["image"].as_str().expect("image"));
        let t = case["threshold"].as_u64().expect("threshold") as u8;
        let order = case["order"].as_u64().expect("order") as usize;
        let mo = Moments::from_image(&ImageView::new(&px, w, h).expect("view"), Region::Threshold(t), &cam, order)
            .expect("moments");
        assert_eq!(mo.kind(), MomentKind::Dense);
        assert_eq!(mo.order(), order);
        for m in case["m_ij"].as_array().expect("m_ij") {
            let (i, j, v) = (m[0].as_u64().unwrap() as usize, m[1].as_u64().unwrap() as usize, m[2].as_f64().unwrap());
            let ours = mo.m(i, j).expect("stored order");
            worst = worst.max((ours - v).abs());
            assert!((ours - v).abs() <= 1e-12, "{} m{i}{j}: {ours} vs ViSP {v}", case["name"]);
        }
        assert!(mo.m(order + 1, 0).is_none());
    }
    eprintln!("largest |m_ij − ViSP| = {worst:.3e}");
}

#[test]
fn centred_moments_agree_with_the_raw_ones() {
    let r = refs();
    let cam = camera(&r);
    let (w, h, px) = common::read_pgm("binary_0.pgm");
    let mo = Moments::from_image(&ImageView::new(&px, w, h).unwrap(), Region::Threshold(128), &cam, 3).unwrap();
    let (m00, xg, yg) = (mo.m(0, 0).unwrap(), mo.centroid().x, mo.centroid().y);
    // μ20 = m20 − m00 xg², μ11 = m11 − m00 xg yg, μ30 = m30 − 3 xg m20 + 2 m00 xg³ [6.38].
    let m = |i, j| mo.m(i, j).unwrap();
    let mu = |i, j| mo.mu(i, j).unwrap();
    assert!((mu(2, 0) - (m(2, 0) - m00 * xg * xg)).abs() < 1e-17);
    assert!((mu(1, 1) - (m(1, 1) - m00 * xg * yg)).abs() < 1e-17);
    assert!((mu(3, 0) - (m(3, 0) - 3.0 * xg * m(2, 0) + 2.0 * m00 * xg.powi(3))).abs() < 1e-17);
    assert_eq!((mu(1, 0), mu(0, 1)), (0.0, 0.0));
    // The binary ellipse of half-axes 18 × 9 pixels (tilted 0.3 rad): area ≈ π·18·9/(px py), within the
    // pixelation error of its contour.
    let exact = std::f64::consts::PI * 18.0 * 9.0 / (200.0 * 200.0);
    assert!((m00 - exact).abs() < 0.03 * exact, "{m00} vs {exact}");
    assert!((mo.alpha() - 0.3).abs() < 0.02, "alpha {}", mo.alpha());
}

#[test]
fn grayscale_weights_generalize_the_binary_region() {
    let r = refs();
    let cam = camera(&r);
    let (w, h, px) = common::read_pgm("binary_1.pgm");
    let view = ImageView::new(&px, w, h).unwrap();
    let binary = Moments::from_image(&view, Region::Threshold(128), &cam, 4).unwrap();
    // 255 weighs exactly 1 and 0 weighs 0: the same sums, bit for bit.
    assert_eq!(Moments::from_image(&view, Region::BrightOnDark, &cam, 4).unwrap(), binary);
    let inverted: Vec<u8> = px.iter().map(|v| 255 - v).collect();
    let dark = Moments::from_image(&ImageView::new(&inverted, w, h).unwrap(), Region::DarkOnBright, &cam, 4).unwrap();
    assert_eq!(dark, binary);
    // Half grey counts half.
    let grey: Vec<u8> = px.iter().map(|&v| if v > 0 { 51 } else { 0 }).collect();
    let g = Moments::from_image(&ImageView::new(&grey, w, h).unwrap(), Region::BrightOnDark, &cam, 4).unwrap();
    assert!((g.m(0, 0).unwrap() - 0.2 * binary.m(0, 0).unwrap()).abs() < 1e-15);
    assert!((g.centroid() - binary.centroid()).norm() < 1e-15);
}

#[test]
fn empty_regions_and_bad_orders_are_errors() {
    let cam = Intrinsics::new(200.0, 200.0, 40.0, 30.0).unwrap();
    let black = vec![0u8; 80 * 60];
    let view = ImageView::new(&black, 80, 60).unwrap();
    assert!(matches!(
        Moments::from_image(&view, Region::Threshold(0), &cam, 3),
        Err(Error::Degenerate { input: "image region", .. })
    ));
    assert!(matches!(
        Moments::from_image(&ImageView::new(&[255u8; 4], 2, 2).unwrap(), Region::DarkOnBright, &cam, 3),
        Err(Error::Degenerate { .. })
    ));
    let white = vec![255u8; 80 * 60];
    let view = ImageView::new(&white, 80, 60).unwrap();
    assert!(Moments::from_image(&view, Region::Threshold(254), &cam, 3).is_ok());
    assert!(matches!(
        Moments::from_image(&view, Region::Threshold(254), &cam, 0),
        Err(Error::OutOfRange { input: "moment order", .. })
    ));
    assert!(matches!(Moments::from_image(&view, Region::Threshold(254), &cam, 7), Err(Error::OutOfRange { .. })));
    // A region saturated at 255 cannot pass threshold 255.
    assert!(Moments::from_image(&view, Region::Threshold(255), &cam, 3).is_err());
}
