//! Serde for numbers that may be infinite: bounds (`fmax`, torque, position and velocity
//! limits). JSON has no infinity, and `serde_json` would silently write `null`, so a bound is
//! written as a number when finite and as the string `"inf"` or `"-inf"` otherwise. NaN is
//! refused when writing: a NaN bound is a bug upstream, never a value to ship.
//!
//! Use with `#[serde(with = "crate::bound")]` on an `f64` field and
//! `#[serde(with = "crate::bound::vec")]` on a `Vec<f64>` field.

use serde::de::{self, Visitor};
use serde::{Deserializer, Serializer};
use std::fmt;

/// Writes one bound.
pub fn serialize<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
    if x.is_finite() {
        s.serialize_f64(*x)
    } else if *x == f64::INFINITY {
        s.serialize_str("inf")
    } else if *x == f64::NEG_INFINITY {
        s.serialize_str("-inf")
    } else {
        Err(serde::ser::Error::custom("a bound is NaN"))
    }
}

struct BoundVisitor;

impl Visitor<'_> for BoundVisitor {
    type Value = f64;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a number, \"inf\" or \"-inf\"")
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<f64, E> {
        Ok(v)
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<f64, E> {
        Ok(v as f64)
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<f64, E> {
        Ok(v as f64)
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<f64, E> {
        match v {
            "inf" => Ok(f64::INFINITY),
            "-inf" => Ok(f64::NEG_INFINITY),
            _ => Err(E::invalid_value(de::Unexpected::Str(v), &self)),
        }
    }
}

/// Reads one bound.
pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    d.deserialize_any(BoundVisitor)
}

/// The same for a vector of bounds.
pub mod vec {
    use super::BoundVisitor;
    use serde::de::{SeqAccess, Visitor};
    use serde::ser::SerializeSeq;
    use serde::{Deserializer, Serializer};
    use std::fmt;

    struct One(f64);

    impl serde::Serialize for One {
        fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
            super::serialize(&self.0, s)
        }
    }

    /// Writes a vector of bounds.
    pub fn serialize<S: Serializer>(xs: &[f64], s: S) -> Result<S::Ok, S::Error> {
        let mut seq = s.serialize_seq(Some(xs.len()))?;
        for &x in xs {
            seq.serialize_element(&One(x))?;
        }
        seq.end()
    }

    struct Many;

    impl<'de> Visitor<'de> for Many {
        type Value = Vec<f64>;

        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            f.write_str("an array of numbers, \"inf\" or \"-inf\"")
        }

        fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Vec<f64>, A::Error> {
            struct Elem(f64);
            impl<'de> serde::Deserialize<'de> for Elem {
                fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                    d.deserialize_any(BoundVisitor).map(Elem)
                }
            }
            let mut out = Vec::with_capacity(seq.size_hint().unwrap_or(0));
            while let Some(Elem(x)) = seq.next_element()? {
                out.push(x);
            }
            Ok(out)
        }
    }

    /// Reads a vector of bounds.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
        d.deserialize_seq(Many)
    }
}

#[cfg(test)]
mod tests {
    #[derive(Debug, PartialEq, serde::Serialize, serde::Deserialize)]
    struct Limits {
        #[serde(with = "crate::bound")]
        fmax: f64,
        #[serde(with = "crate::bound::vec")]
        lower: Vec<f64>,
    }

    #[test]
    fn infinities_round_trip_as_strings() {
        let l = Limits {
            fmax: f64::INFINITY,
            lower: vec![f64::NEG_INFINITY, -1.5, 2.0],
        };
        let text = serde_json::to_string(&l).unwrap();
        assert_eq!(text, r#"{"fmax":"inf","lower":["-inf",-1.5,2.0]}"#);
        assert_eq!(serde_json::from_str::<Limits>(&text).unwrap(), l);
        // Integers are numbers too.
        let read: Limits = serde_json::from_str(r#"{"fmax":3,"lower":[-2]}"#).unwrap();
        assert_eq!(read.fmax, 3.0);
        assert_eq!(read.lower, [-2.0]);
    }

    #[test]
    fn nan_and_null_are_refused() {
        let nan = Limits {
            fmax: f64::NAN,
            lower: vec![],
        };
        let err = serde_json::to_string(&nan).unwrap_err().to_string();
        assert!(err.contains("NaN"), "{err}");
        assert!(serde_json::from_str::<Limits>(r#"{"fmax":null,"lower":[]}"#).is_err());
        assert!(serde_json::from_str::<Limits>(r#"{"fmax":"huge","lower":[]}"#).is_err());
    }
}
