//! Serde for `f64` values that may be `±∞` or NaN (a condition number, an unlimited velocity): JSON has no
//! such numbers, so they are written as the strings `"inf"`, `"-inf"` and `"nan"`, finite values as numbers.
//! Use with `#[serde(with = "crate::serde_f64")]`; [`vec6`] does the same for an optional 6-vector.

use core::fmt;
use serde::de::{Deserializer, Visitor};
use serde::ser::Serializer;

/// Writes `x`: a number when finite, else `"inf"`, `"-inf"` or `"nan"`.
pub fn serialize<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
    if x.is_finite() {
        s.serialize_f64(*x)
    } else if x.is_nan() {
        s.serialize_str("nan")
    } else if *x > 0.0 {
        s.serialize_str("inf")
    } else {
        s.serialize_str("-inf")
    }
}

struct F64Visitor;

impl Visitor<'_> for F64Visitor {
    type Value = f64;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a number or one of \"inf\", \"-inf\", \"nan\"")
    }
    fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<f64, E> {
        Ok(v)
    }
    fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<f64, E> {
        Ok(v as f64)
    }
    fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<f64, E> {
        Ok(v as f64)
    }
    fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<f64, E> {
        match v {
            "inf" => Ok(f64::INFINITY),
            "-inf" => Ok(f64::NEG_INFINITY),
            "nan" => Ok(f64::NAN),
            _ => Err(E::invalid_value(serde::de::Unexpected::Str(v), &self)),
        }
    }
}

/// Reads what [`serialize`] wrote.
pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    d.deserialize_any(F64Visitor)
}

/// The same for an `Option<Vec6>` (velocity limits, `+∞`: none).
pub mod vec6 {
    use crate::math::Vec6;
    use serde::de::{Deserialize, Deserializer};
    use serde::ser::{Serialize, Serializer};

    #[derive(serde::Serialize, serde::Deserialize)]
    struct Entry(#[serde(with = "crate::serde_f64")] f64);

    /// Writes `v` as `null` or a list of six numbers or strings.
    pub fn serialize<S: Serializer>(v: &Option<Vec6>, s: S) -> Result<S::Ok, S::Error> {
        v.map(|v| core::array::from_fn::<Entry, 6, _>(|i| Entry(v[i]))).serialize(s)
    }

    /// Reads what [`serialize`] wrote.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Vec6>, D::Error> {
        let a = Option::<[Entry; 6]>::deserialize(d)?;
        Ok(a.map(|a| Vec6::from_fn(|i, _| a[i].0)))
    }
}
