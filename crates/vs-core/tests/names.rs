//! Every enum spelled in text parses in vs-core, round-trips through its name, and a bad name is a typed
//! error listing the accepted ones; every error knows its family.

use vs_core::Error;
use vs_core::error::ErrorKind;
use vs_core::features::moments::MomentKind;
use vs_core::features::point::Point;
use vs_core::features::pose3d::TranslationKind;
use vs_core::theta_u::RotationKind;

#[test]
fn names_round_trip_and_bad_names_are_typed_errors() {
    for k in [RotationKind::CdRc, RotationKind::CRcd] {
        assert_eq!(k.name().parse::<RotationKind>().unwrap(), k);
    }
    for k in [TranslationKind::CdTc, TranslationKind::CTo, TranslationKind::CTcd, TranslationKind::OTc] {
        assert_eq!(k.name().parse::<TranslationKind>().unwrap(), k);
    }
    for k in [MomentKind::Dense, MomentKind::Discrete] {
        assert_eq!(k.name().parse::<MomentKind>().unwrap(), k);
    }
    let e = "cdrc".parse::<RotationKind>().unwrap_err();
    assert!(matches!(e, Error::UnknownName { input: "rotation kind", .. }));
    assert_eq!(e.to_string(), "rotation kind must be one of \"cdRc\", \"cRcd\"");
    assert_eq!(e.kind(), ErrorKind::Invalid);
    assert!("blob".parse::<MomentKind>().unwrap_err().to_string().contains("\"polygon\""));
}

#[test]
fn errors_know_their_family() {
    assert_eq!(Point::new(0.0, 0.0, 0.0).unwrap_err().kind(), ErrorKind::Degenerate);
    assert_eq!(Point::new(f64::NAN, 0.0, 1.0).unwrap_err().kind(), ErrorKind::NonFinite);
    assert_eq!(Error::EmptyStack.kind(), ErrorKind::Shape);
    assert_eq!(Error::SizeMismatch { input: "x", expected: 2, got: 3 }.kind(), ErrorKind::Shape);
    assert_eq!(Error::OutOfRange { input: "gain", why: "> 0", value: -1.0 }.kind(), ErrorKind::Invalid);
}
