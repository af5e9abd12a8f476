//! A sweep's road seeds: a count N (seeds 1..=N) or a list, read with errors in the sweep
//! file's words.

use serde::Deserialize;

/// The road seeds of a sweep: a list, or a count N (seeds 1..=N).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(untagged)]
pub enum Seeds {
    /// Seeds 1..=N.
    Count(u64),
    /// These seeds.
    List(Vec<u64>),
}

impl<'de> Deserialize<'de> for Seeds {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct Visitor;
        impl<'de> serde::de::Visitor<'de> for Visitor {
            type Value = Seeds;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str(
                    "a count N of road seeds (seeds 1..=N, e.g. seeds = 5) or a list of whole-number seeds (e.g. seeds = [1, 7, 9])",
                )
            }
            fn visit_i64<E: serde::de::Error>(self, n: i64) -> std::result::Result<Seeds, E> {
                u64::try_from(n).map(Seeds::Count).map_err(|_| E::invalid_value(serde::de::Unexpected::Signed(n), &self))
            }
            fn visit_u64<E: serde::de::Error>(self, n: u64) -> std::result::Result<Seeds, E> {
                Ok(Seeds::Count(n))
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> std::result::Result<Seeds, A::Error> {
                let mut out = Vec::new();
                while let Some(s) = seq.next_element::<toml::Value>()? {
                    match s {
                        toml::Value::Integer(n) if n >= 0 => out.push(n as u64),
                        other => {
                            return Err(serde::de::Error::custom(format!(
                                "the seed {other} is not a whole number >= 0; expected a list of whole-number seeds (e.g. seeds = [1, 7, 9])"
                            )));
                        }
                    }
                }
                Ok(Seeds::List(out))
            }
        }
        d.deserialize_any(Visitor)
    }
}
