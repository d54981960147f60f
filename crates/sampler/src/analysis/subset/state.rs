//! The saved progress of a subset simulation ([`SubsetState`]): what is needed to go on after
//! its completed levels, every `f64` as its exact bit pattern (see the module docs of
//! [`super`], "Resuming").

use serde::{Deserialize, Serialize};

use super::report::SampleLabel;

/// The progress of a subset simulation after its completed levels: what is needed to go on
/// (serialisable with serde, `f64`s as exact bit patterns) and what has been found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SubsetState {
    pub(super) fingerprint: Fingerprint,
    pub(super) levels: Vec<LevelData>,
    /// The last level's top samples, which seed the next level's chains (by id).
    pub(super) seeds: Vec<ChainSeed>,
    /// The pCN step of the next level.
    #[serde(with = "exact")]
    pub(super) step: f64,
    pub(super) next_sample: u64,
    pub(super) design_point: Option<StoredPoint>,
    pub(super) samples: Vec<StoredLabel>,
}

impl SubsetState {
    /// Levels completed.
    pub fn levels_completed(&self) -> usize {
        self.levels.len()
    }

    /// Runs evaluated so far.
    pub fn runs(&self) -> u64 {
        self.next_sample
    }

    /// Every evaluated sample so far, in id order.
    pub fn samples(&self) -> Vec<SampleLabel> {
        self.samples
            .iter()
            .map(|l| SampleLabel {
                sample: l.sample,
                level: l.level,
                chain: l.chain,
                step: l.step,
                accepted: l.accepted,
                y: l.y,
            })
            .collect()
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(super) struct Fingerprint {
    #[serde(with = "exact")]
    pub(super) threshold: f64,
    pub(super) samples_per_level: u64,
    #[serde(with = "exact")]
    pub(super) p0: f64,
    pub(super) max_levels: u64,
    pub(super) seed: u64,
    pub(super) dim: u64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(super) struct LevelData {
    /// `b_j`.
    #[serde(with = "exact")]
    pub(super) threshold: f64,
    /// `p_j`.
    #[serde(with = "exact")]
    pub(super) p: f64,
    /// Whether `b_j >= y*`.
    pub(super) last: bool,
    /// `#{Y >= b_j}`.
    pub(super) count_ge: usize,
    #[serde(with = "exact")]
    pub(super) gamma: f64,
    #[serde(with = "exact::option")]
    pub(super) rho: Option<f64>,
    pub(super) accepted: u64,
    pub(super) proposed: u64,
    pub(super) runs: u64,
    /// The level's `N` values, chain after chain.
    #[serde(with = "exact::vec")]
    pub(super) y: Vec<f64>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(super) struct ChainSeed {
    pub(super) id: u64,
    #[serde(with = "exact")]
    pub(super) y: f64,
    #[serde(with = "exact::vec")]
    pub(super) u: Vec<f64>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(super) struct StoredPoint {
    pub(super) sample: u64,
    pub(super) level: u32,
    #[serde(with = "exact")]
    pub(super) u_norm: f64,
    #[serde(with = "exact")]
    pub(super) y: f64,
    #[serde(with = "exact::vec")]
    pub(super) u: Vec<f64>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(super) struct StoredLabel {
    pub(super) sample: u64,
    pub(super) level: u32,
    pub(super) chain: u32,
    pub(super) step: u32,
    pub(super) accepted: bool,
    #[serde(with = "exact")]
    pub(super) y: f64,
}

/// `f64` written as the 16 hexadecimal digits of its bit pattern, so that every serde format
/// round-trips it exactly; vectors as one string of such groups.
mod exact {
    use serde::{Deserialize, Deserializer, Serializer, de::Error};

    pub fn serialize<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&format!("{:016x}", x.to_bits()))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        let s = String::deserialize(d)?;
        parse(&s).map_err(D::Error::custom)
    }

    fn parse(s: &str) -> Result<f64, String> {
        if s.len() != 16 {
            return Err(format!("{s:?}: expected 16 hexadecimal digits"));
        }
        u64::from_str_radix(s, 16)
            .map(f64::from_bits)
            .map_err(|e| format!("{s:?}: {e}"))
    }

    pub mod option {
        use super::*;

        pub fn serialize<S: Serializer>(x: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
            match x {
                Some(x) => super::serialize(x, s),
                None => s.serialize_str(""),
            }
        }

        pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
            let s = String::deserialize(d)?;
            if s.is_empty() {
                Ok(None)
            } else {
                parse(&s).map(Some).map_err(D::Error::custom)
            }
        }
    }

    pub mod vec {
        use super::*;

        pub fn serialize<S: Serializer>(x: &[f64], s: S) -> Result<S::Ok, S::Error> {
            let mut out = String::with_capacity(16 * x.len());
            for v in x {
                out.push_str(&format!("{:016x}", v.to_bits()));
            }
            s.serialize_str(&out)
        }

        pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
            let s = String::deserialize(d)?;
            if s.len() % 16 != 0 || !s.is_ascii() {
                return Err(D::Error::custom("expected groups of 16 hexadecimal digits"));
            }
            (0..s.len() / 16)
                .map(|i| parse(&s[16 * i..16 * i + 16]).map_err(D::Error::custom))
                .collect()
        }
    }
}
