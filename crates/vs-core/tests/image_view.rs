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
