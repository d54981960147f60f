//! A study's random factors: their distributions (parsed as a study file writes them, then
//! validated with what the inverse CDF needs precomputed), the checks of their keys, and the
//! scrambled Sobol' coordinates the quasi-random designs draw from. The designs of
//! [`crate::design`] and of [`crate::analysis`] both build on this module.

use rand::Rng;
use rand_distr::Distribution as _;
use serde::Deserialize;

use crate::error::SamplerError;
use crate::normal;
use crate::seed::open01;

/// The distribution of a random-design factor: `{ uniform = [lo, hi] }`,
/// `{ normal = [mean, sd] }`, `{ normal = [mean, sd], truncate = [lo, hi] }`,
/// `{ lognormal = [mu_log, sd_log] }` (the mean and sd of `ln x`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(try_from = "RawDist")]
pub enum Distribution {
    /// Uniform on `[lo, hi]`.
    Uniform {
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
    },
    /// Normal, optionally truncated to `[lo, hi]`.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation (> 0).
        sd: f64,
        /// Truncation bounds.
        truncate: Option<(f64, f64)>,
    },
    /// Log-normal: `ln x ~ N(mu_log, sd_log^2)`.
    LogNormal {
        /// Mean of `ln x`.
        mu_log: f64,
        /// Standard deviation of `ln x` (> 0).
        sd_log: f64,
    },
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawDist {
    uniform: Option<(f64, f64)>,
    normal: Option<(f64, f64)>,
    lognormal: Option<(f64, f64)>,
    truncate: Option<(f64, f64)>,
}

impl TryFrom<RawDist> for Distribution {
    type Error = String;
    fn try_from(r: RawDist) -> Result<Self, String> {
        match (r.uniform, r.normal, r.lognormal, r.truncate) {
            (Some((lo, hi)), None, None, None) => Ok(Distribution::Uniform { lo, hi }),
            (None, Some((mean, sd)), None, truncate) => {
                Ok(Distribution::Normal { mean, sd, truncate })
            }
            (None, None, Some((mu_log, sd_log)), None) => {
                Ok(Distribution::LogNormal { mu_log, sd_log })
            }
            _ => Err(
                "expected exactly one of { uniform = [lo, hi] }, { normal = [mean, sd] } \
                      (optionally with truncate = [lo, hi]) or { lognormal = [mu_log, sd_log] }"
                    .into(),
            ),
        }
    }
}

impl std::fmt::Display for Distribution {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Distribution::Uniform { lo, hi } => write!(f, "{{ uniform = [{lo}, {hi}] }}"),
            Distribution::Normal {
                mean,
                sd,
                truncate: None,
            } => {
                write!(f, "{{ normal = [{mean}, {sd}] }}")
            }
            Distribution::Normal {
                mean,
                sd,
                truncate: Some((lo, hi)),
            } => {
                write!(f, "{{ normal = [{mean}, {sd}], truncate = [{lo}, {hi}] }}")
            }
            Distribution::LogNormal { mu_log, sd_log } => {
                write!(f, "{{ lognormal = [{mu_log}, {sd_log}] }}")
            }
        }
    }
}

/// A validated distribution with what its inverse CDF needs precomputed.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Dist {
    Uniform(f64, f64),
    Normal(f64, f64),
    Truncated {
        mean: f64,
        sd: f64,
        lo: f64,
        hi: f64,
        pa: f64,
        pb: f64,
    },
    LogNormal(f64, f64),
}

impl Dist {
    pub(crate) fn new(d: &Distribution, key: &str) -> Result<Dist, SamplerError> {
        let bad = |what: &str| SamplerError::invalid(key, d, what);
        let fin = |xs: &[f64]| xs.iter().all(|x| x.is_finite());
        Ok(match *d {
            Distribution::Uniform { lo, hi } => {
                if !fin(&[lo, hi]) {
                    return Err(bad("finite bounds"));
                }
                if lo > hi {
                    return Err(bad("a lower bound that is not above the upper bound"));
                }
                Dist::Uniform(lo, hi)
            }
            Distribution::Normal { mean, sd, truncate } => {
                if !fin(&[mean, sd]) || sd <= 0.0 {
                    return Err(bad("a finite mean and a positive standard deviation"));
                }
                match truncate {
                    None => Dist::Normal(mean, sd),
                    Some((lo, hi)) => {
                        if lo.is_nan() || hi.is_nan() || lo >= hi {
                            return Err(bad(
                                "truncation bounds with the lower one below the upper",
                            ));
                        }
                        let pa = normal::cdf((lo - mean) / sd);
                        let pb = normal::cdf((hi - mean) / sd);
                        if pb <= pa {
                            return Err(bad("truncation bounds that keep some probability"));
                        }
                        Dist::Truncated {
                            mean,
                            sd,
                            lo,
                            hi,
                            pa,
                            pb,
                        }
                    }
                }
            }
            Distribution::LogNormal { mu_log, sd_log } => {
                if !fin(&[mu_log, sd_log]) || sd_log <= 0.0 {
                    return Err(bad("a finite mu_log and a positive sd_log"));
                }
                Dist::LogNormal(mu_log, sd_log)
            }
        })
    }

    pub(crate) fn quantile(&self, u: f64) -> f64 {
        match *self {
            Dist::Uniform(lo, hi) => lo + (hi - lo) * u,
            Dist::Normal(m, s) => m + s * normal::inv_cdf(u),
            Dist::Truncated {
                mean,
                sd,
                lo,
                hi,
                pa,
                pb,
            } => (mean + sd * normal::inv_cdf(pa + u * (pb - pa))).clamp(lo, hi),
            Dist::LogNormal(m, s) => (m + s * normal::inv_cdf(u)).exp(),
        }
    }

    /// The value whose upper-tail probability is `q` in (0, 1), i.e. `quantile(1 - q)`
    /// without rounding `1 - q`.
    pub(crate) fn quantile_upper(&self, q: f64) -> f64 {
        match *self {
            Dist::Uniform(lo, hi) => hi - (hi - lo) * q,
            Dist::Normal(m, s) => m - s * normal::inv_cdf(q),
            Dist::Truncated {
                mean,
                sd,
                lo,
                hi,
                pa,
                pb,
            } => {
                // P(X >= x) = (pb - Phi((x - mean) / sd)) / (pb - pa) = q.
                let p = pb - q * (pb - pa);
                (mean + sd * normal::inv_cdf(p)).clamp(lo, hi)
            }
            Dist::LogNormal(m, s) => (m - s * normal::inv_cdf(q)).exp(),
        }
    }

    pub(crate) fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> f64 {
        match *self {
            Dist::Uniform(lo, hi) => rand::distr::Uniform::new_inclusive(lo, hi)
                .expect("validated bounds")
                .sample(rng),
            Dist::Normal(m, s) => rand_distr::Normal::new(m, s)
                .expect("validated")
                .sample(rng),
            Dist::Truncated { .. } => self.quantile(open01(rng.next_u64())),
            Dist::LogNormal(m, s) => rand_distr::LogNormal::new(m, s)
                .expect("validated")
                .sample(rng),
        }
    }
}

/// A validated factor distribution, for mapping a standard normal `u` onto the factor's value
/// (`Phi(u)`, then the distribution's inverse CDF), as the standard-normal representation of
/// a run's inputs (`crate::normals`) needs.
#[derive(Debug, Clone, PartialEq)]
pub struct FactorDistribution(Dist);

impl FactorDistribution {
    /// Validates `dist`; `key` names the factor in errors (e.g. `design.factors."tank.fill"`).
    pub fn new(dist: &Distribution, key: &str) -> Result<FactorDistribution, SamplerError> {
        Dist::new(dist, key).map(FactorDistribution)
    }

    /// The value at probability `p` in (0, 1): the inverse CDF that the stratified designs
    /// use.
    pub fn quantile(&self, p: f64) -> f64 {
        self.0.quantile(p)
    }

    /// The value whose probability is `Phi(u)`: `quantile(Phi(u))`, written without the
    /// round trip through a probability where the inverse CDF of a normal cancels `Phi`
    /// (normal: `mean + sd u`; log-normal: `exp(mu_log + sd_log u)`), which keeps the far
    /// tails exact (`Phi(u)` rounds to 1 above `u` of about 8.3).
    pub fn from_standard_normal(&self, u: f64) -> f64 {
        match self.0 {
            Dist::Normal(m, s) => m + s * u,
            Dist::LogNormal(m, s) => (m + s * u).exp(),
            Dist::Uniform(..) | Dist::Truncated { .. } => {
                // Use the lower tail on either side so that Phi keeps its relative accuracy.
                if u <= 0.0 {
                    self.0.quantile(normal::cdf(u))
                } else {
                    self.0.quantile_upper(normal::cdf(-u))
                }
            }
        }
    }
}

/// Checks a design's factor keys: each must be a numeric parameter of the study, given once.
pub(crate) fn check_keys<'a, T: std::fmt::Display + 'a>(
    section: &str,
    factors: impl Iterator<Item = (&'a String, &'a T)>,
    known: &dyn Fn(&str) -> bool,
) -> Result<Vec<String>, SamplerError> {
    let mut names: Vec<String> = Vec::new();
    for (k, v) in factors {
        if !known(k) {
            return Err(SamplerError::UnknownKey {
                key: format!("{section}.\"{k}\""),
                value: v.to_string(),
                hint:
                    "; expected a numeric parameter of the study (e.g. maneuver.radius, tank.fill)"
                        .into(),
            });
        }
        if names.contains(k) {
            return Err(SamplerError::Conflict {
                key: format!("{section}.\"{k}\""),
                value: v.to_string(),
                other: "an earlier entry for the same factor".into(),
            });
        }
        names.push(k.clone());
    }
    Ok(names)
}

/// The Owen-scrambled Sobol' coordinate of point `index` in dimension `dim` as 32 bits
/// (`sobol_burley`'s building blocks, in natural index order).
pub(crate) fn sobol_scrambled_u32(index: u32, dim: u32, scramble: u32) -> u32 {
    use sobol_burley::parts::{owen_scramble_rev, sobol_rev};
    owen_scramble_rev(sobol_rev(index.reverse_bits(), dim), scramble).reverse_bits()
}
