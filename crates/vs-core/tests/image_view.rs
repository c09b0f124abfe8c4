//! The borrowed image view: sizes and strides are checked, pixels read as ViSP's `I[i][j]`.
use vs_core::Error;
use vs_core::image::ImageView;

#[test]
fn pixels_read_row_by_row() {
    let data: Vec<u8> = (0..12).collect();
    let im = ImageView::new(&data, 4, 3).expect("view");
    assert_eq!((im.width(), im.height()), (4, 3));
    assert_eq!(im.get(1, 2), Some(6));
    assert_eq!(im.get(2, 3), Some(11));
    assert_eq!(im.get(3, 0), None);
    assert_eq!(im.get(0, 4), None);
    assert_eq!(im.rows().map(|r| r[0]).collect::<Vec<_>>(), vec![0, 4, 8]);
}

#[test]
fn strided_views_skip_the_padding() {
    let data: Vec<u8> = (0..10).collect();
    let im = ImageView::with_stride(&data, 2, 3, 4).expect("view");
    assert_eq!(im.row(2), Some(&data[8..10]));
    assert_eq!(im.get(1, 1), Some(5));
}

#[test]
fn bad_sizes_are_typed_errors() {
    let data = [0u8; 12];
    assert!(matches!(
        ImageView::new(&data, 5, 3),
        Err(Error::SizeMismatch { input: "image pixels", expected: 15, got: 12 })
    ));
    assert!(matches!(ImageView::new(&data, 4, 2), Err(Error::SizeMismatch { expected: 8, got: 12, .. })));
    assert!(matches!(ImageView::new(&data[..0], 0, 3), Err(Error::OutOfRange { input: "image size", .. })));
    assert!(matches!(ImageView::with_stride(&data, 4, 3, 3), Err(Error::OutOfRange { input: "image stride", .. })));
    assert!(matches!(ImageView::new(&data, usize::MAX, 2), Err(Error::SizeMismatch { .. })));
}

#[test]
fn windows_are_views_of_the_sub_image() {
    let data: Vec<u8> = (0..20).collect();
    let im = ImageView::new(&data, 5, 4).expect("view");
    let w = im.window(1, 2, 2, 3).expect("window");
    assert_eq!((w.width(), w.height()), (3, 2));
    assert_eq!(w.row(0), Some(&data[7..10]));
    assert_eq!(w.get(1, 2), Some(14));
    assert_eq!(w.get(2, 0), None);
    let ww = w.window(1, 1, 1, 2).expect("window of a window");
    assert_eq!(ww.row(0), Some(&data[13..15]));
    assert_eq!(im.window(0, 0, 4, 5).expect("whole"), im);
    assert!(matches!(im.window(3, 0, 2, 1), Err(Error::OutOfRange { input: "image window", .. })));
    assert!(matches!(im.window(0, 4, 1, 2), Err(Error::OutOfRange { .. })));
    assert!(im.window(0, 0, 0, 1).is_err());
}
