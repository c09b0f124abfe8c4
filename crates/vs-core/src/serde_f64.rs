//! Serde for `f64` values that may be `±∞` or NaN (a condition number, an unlimited velocity): JSON has no
//! such numbers, so they are written as the strings `"inf"`, `"-inf"` and `"nan"`, finite values as numbers.
//! Use with `#[serde(with = "crate::serde_f64")]`; [`option_vector`] does the same for an optional vector of any size.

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

/// The same for an `Option<SVector<f64, N>>` (velocity limits, `+∞`: none).
pub mod option_vector {
    use core::fmt;
    use core::marker::PhantomData;
    use nalgebra::SVector;
    use serde::de::{Deserialize, Deserializer, SeqAccess, Visitor};
    use serde::ser::{Serialize, Serializer};

    #[derive(serde::Serialize, serde::Deserialize)]
    struct Entry(#[serde(with = "crate::serde_f64")] f64);

    struct Entries<'a, const N: usize>(&'a SVector<f64, N>);

    impl<const N: usize> Serialize for Entries<'_, N> {
        fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
            s.collect_seq(self.0.iter().map(|&x| Entry(x)))
        }
    }

    struct Limits<const N: usize>(SVector<f64, N>);

    impl<'de, const N: usize> Deserialize<'de> for Limits<N> {
        fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
            struct Seq<const N: usize>(PhantomData<[f64; N]>);
            impl<'de, const N: usize> Visitor<'de> for Seq<N> {
                type Value = Limits<N>;
                fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                    write!(f, "a list of {N} numbers or \"inf\"")
                }
                fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Limits<N>, A::Error> {
                    let mut v = SVector::<f64, N>::zeros();
                    for i in 0..N {
                        let Entry(x) = seq.next_element()?.ok_or_else(|| serde::de::Error::invalid_length(i, &self))?;
                        v[i] = x;
                    }
                    if seq.next_element::<Entry>()?.is_some() {
                        return Err(serde::de::Error::invalid_length(N + 1, &self));
                    }
                    Ok(Limits(v))
                }
            }
            d.deserialize_seq(Seq::<N>(PhantomData))
        }
    }

    /// Writes `v` as `null` or a list of `N` numbers or strings.
    pub fn serialize<S: Serializer, const N: usize>(v: &Option<SVector<f64, N>>, s: S) -> Result<S::Ok, S::Error> {
        v.as_ref().map(Entries).serialize(s)
    }

    /// Reads what [`serialize`] wrote.
    pub fn deserialize<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<Option<SVector<f64, N>>, D::Error> {
        Ok(Option::<Limits<N>>::deserialize(d)?.map(|l| l.0))
    }
}
