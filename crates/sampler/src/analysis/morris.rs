//! Morris elementary-effects screening: the trajectory design and its estimators, side by
//! side.
//!
//! # Design
//!
//! `r` trajectories of `D + 1` points each on a `p`-level grid of the unit range of every
//! factor (levels `0, 1/(p-1), .., 1`), with step `Delta = p / (2 (p - 1))`. This is SALib's
//! `morris.sample` convention without trajectory optimisation (Morris 1991, as in SALib's
//! `_generate_trajectory`):
//!
//! * the base point `x*` takes each coordinate at random from the lower levels
//!   `0, 1/(p-1), .., 1 - Delta` (the `p/2` levels from which a step of `Delta` stays inside);
//! * each factor gets a random direction: up (it starts at `x*_i` and moves to
//!   `x*_i + Delta`) or down (it starts at `x*_i + Delta` and moves to `x*_i`);
//! * a random permutation orders the factors: step `s` (1..D) moves the `s`-th factor of the
//!   permutation, one factor per step, so point `s` differs from point `s - 1` in exactly one
//!   coordinate, by `+-Delta`.
//!
//! Trajectory `t`'s base point, directions and permutation are drawn from the ChaCha8 stream
//! seeded from `(study seed, t)`, so a run is computed from its index alone:
//! `run = t (D + 1) + step`. The grid levels map to factor values through the inverse CDF,
//! so the factors must be bounded (uniform, or normal with finite truncation bounds):
//! levels 0 and 1 are the ends of the range. `p` must be even (as SALib recommends; an odd
//! `p` makes `Delta` fall off the grid).
//!
//! # Estimators
//!
//! As SALib's `morris.analyze` (unscaled): `EE_i = (y_high - y_low) / Delta` with `y_high`
//! the output at the trajectory's point where factor `i` sits at its upper position; `mu`,
//! `mu* = mean |EE|` and `sigma` (ddof 1) over the trajectories. The interval of `mu*` is
//! `z * std(replicates, ddof = 1)` over bootstrap replicates that resample the trajectories
//! with replacement (replicate `b` from the ChaCha8 stream of `(seed, b)`; all factors share
//! a replicate's draw, where SALib draws per factor; the interval means the same).

use rand::RngCore;
use rand_chacha::ChaCha8Rng;

use crate::analysis::sensitivity::{
    AnalysisError, bounded, check_options, gather, resample_rng, sample_std,
};
use crate::error::SamplerError;
use crate::factors::{Dist, Distribution, check_keys};
use crate::normal;
use crate::seed::{hash2, rng_from_seed, run_seed};

const SALT_MORRIS: u64 = 0x6D6F_7272_6973_5F74; // "morris_t"

/// A run's place in a Morris design.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct MorrisPlace {
    /// Trajectory, `0..r`.
    pub trajectory: u64,
    /// Point within the trajectory, `0..=D` (step `s > 0` has moved `s` factors).
    pub step: u64,
}

impl std::fmt::Display for MorrisPlace {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "trajectory {}, step {}", self.trajectory, self.step)
    }
}

/// A Morris design as a study describes it.
#[derive(Debug, Clone, PartialEq)]
pub struct MorrisSpec {
    /// Factor keys and (bounded) distributions, in the order of the study file.
    pub factors: Vec<(String, Distribution)>,
    /// Number of trajectories `r` (at least 2).
    pub trajectories: u64,
    /// Number of grid levels `p` (even, at least 2). Default 4.
    pub levels: u32,
}

impl MorrisSpec {
    /// A design of `trajectories` trajectories over `factors`, with `levels = 4`.
    pub fn new(factors: Vec<(String, Distribution)>, trajectories: u64) -> MorrisSpec {
        MorrisSpec {
            factors,
            trajectories,
            levels: 4,
        }
    }
}

/// One trajectory: where it starts and how it moves.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Trajectory {
    /// Grid level (`0..p/2`) of each factor's lower position.
    pub base_level: Vec<u32>,
    /// Whether each factor moves up (`true`) or down.
    pub up: Vec<bool>,
    /// `order[s - 1]` is the factor moved at step `s`.
    pub order: Vec<usize>,
}

impl Trajectory {
    /// The grid level (`0..p`) of factor `factor` at point `step`.
    pub fn level(&self, factor: usize, step: u64, levels: u32) -> u32 {
        let moved = self
            .order
            .iter()
            .take(step as usize)
            .any(|&moved| moved == factor);
        self.base_level[factor]
            + if moved == self.up[factor] {
                levels / 2
            } else {
                0
            }
    }
}

/// One run of a Morris design.
#[derive(Debug, Clone, PartialEq)]
pub struct MorrisPoint {
    /// Run index.
    pub run: u64,
    /// Its place in the design.
    pub place: MorrisPlace,
    /// Factor values, in the order of [`MorrisDesign::factor_names`].
    pub factors: Vec<f64>,
    /// The run's seed, `run_seed(study seed, run)`.
    pub seed: u64,
}

/// A validated Morris design, expanded per run index (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct MorrisDesign {
    names: Vec<String>,
    dists: Vec<Dist>,
    trajectories: u64,
    levels: u32,
    study_seed: u64,
}

impl MorrisDesign {
    /// Validates a design: at least one factor, each with a bounded distribution, at least 2
    /// trajectories and an even number of levels `>= 2`.
    pub fn new(
        spec: &MorrisSpec,
        study_seed: u64,
        known_keys: &dyn Fn(&str) -> bool,
    ) -> Result<MorrisDesign, SamplerError> {
        let names = check_keys(
            "design.factors",
            spec.factors.iter().map(|(k, v)| (k, v)),
            known_keys,
        )?;
        if spec.factors.is_empty() {
            return Err(SamplerError::missing(
                "design.factors",
                "at least one factor with a distribution for method = \"morris\"",
            ));
        }
        if spec.trajectories < 2 {
            return Err(SamplerError::invalid(
                "design.trajectories",
                spec.trajectories,
                "at least 2 trajectories (sigma is a standard deviation with ddof 1)",
            ));
        }
        if spec.levels < 2 || !spec.levels.is_multiple_of(2) {
            return Err(SamplerError::invalid(
                "design.levels",
                spec.levels,
                "an even number of levels >= 2 (e.g. 4); with an odd number the step \
                 p / (2 (p - 1)) falls between levels",
            ));
        }
        let dists = spec
            .factors
            .iter()
            .map(|(k, d)| {
                let key = format!("design.factors.\"{k}\"");
                let dist = Dist::new(d, &key)?;
                let bounded = match dist {
                    Dist::Uniform(..) => true,
                    Dist::Truncated { lo, hi, .. } => lo.is_finite() && hi.is_finite(),
                    Dist::Normal(..) | Dist::LogNormal(..) => false,
                };
                if bounded {
                    Ok(dist)
                } else {
                    Err(SamplerError::invalid(
                        key,
                        d,
                        "a bounded distribution for method = \"morris\" ({ uniform = [lo, hi] } \
                         or a normal with finite truncate = [lo, hi]): the levels are fractions \
                         of the factor's range",
                    ))
                }
            })
            .collect::<Result<Vec<_>, _>>()?;
        let d = spec.factors.len() as u64;
        spec.trajectories
            .checked_mul(d + 1)
            .filter(|&n| n <= usize::MAX as u64)
            .ok_or_else(|| {
                SamplerError::invalid(
                    "design.trajectories",
                    spec.trajectories,
                    "a design with fewer runs than this machine can index",
                )
            })?;
        Ok(MorrisDesign {
            names,
            dists,
            trajectories: spec.trajectories,
            levels: spec.levels,
            study_seed,
        })
    }

    /// Factor keys, in the order of [`MorrisPoint::factors`].
    pub fn factor_names(&self) -> &[String] {
        &self.names
    }

    /// Number of trajectories `r`.
    pub fn trajectories(&self) -> u64 {
        self.trajectories
    }

    /// Number of grid levels `p`.
    pub fn levels(&self) -> u32 {
        self.levels
    }

    /// The step `Delta = p / (2 (p - 1))`, in units of the factors' ranges.
    pub fn delta(&self) -> f64 {
        let p = self.levels as f64;
        p / (2.0 * (p - 1.0))
    }

    /// Number of runs, `r (D + 1)`.
    pub fn n_runs(&self) -> u64 {
        self.trajectories * (self.names.len() as u64 + 1)
    }

    /// The place of run `run`.
    ///
    /// # Panics
    /// If `run >= n_runs()`.
    pub fn place(&self, run: u64) -> MorrisPlace {
        assert!(
            run < self.n_runs(),
            "run {run} out of range (the design has {} runs)",
            self.n_runs()
        );
        let k = self.names.len() as u64 + 1;
        MorrisPlace {
            trajectory: run / k,
            step: run % k,
        }
    }

    /// The run index of a place, `None` if it is not in the design.
    pub fn run_index(&self, place: &MorrisPlace) -> Option<u64> {
        let k = self.names.len() as u64 + 1;
        (place.trajectory < self.trajectories && place.step < k)
            .then(|| place.trajectory * k + place.step)
    }

    /// Trajectory `t` (O(D), from the seed alone).
    ///
    /// # Panics
    /// If `t >= trajectories()`.
    pub fn trajectory(&self, t: u64) -> Trajectory {
        assert!(t < self.trajectories, "trajectory {t} out of range");
        let d = self.names.len();
        let mut rng: ChaCha8Rng = rng_from_seed(hash2(hash2(self.study_seed, SALT_MORRIS), t));
        let half = (self.levels / 2) as usize;
        let base_level = (0..d).map(|_| bounded(&mut rng, half) as u32).collect();
        let up = (0..d).map(|_| rng.next_u64() >> 63 == 1).collect();
        let mut order: Vec<usize> = (0..d).collect();
        // Fisher-Yates.
        for i in (1..d).rev() {
            let j = bounded(&mut rng, i + 1);
            order.swap(i, j);
        }
        Trajectory {
            base_level,
            up,
            order,
        }
    }

    /// The grid coordinates in [0, 1] of run `run`, before the inverse CDFs.
    pub fn uniforms(&self, run: u64) -> Vec<f64> {
        let place = self.place(run);
        let traj = self.trajectory(place.trajectory);
        let top = (self.levels - 1) as f64;
        (0..self.names.len())
            .map(|j| traj.level(j, place.step, self.levels) as f64 / top)
            .collect()
    }

    /// The run at index `run` (pure; computed without any other run).
    ///
    /// # Panics
    /// If `run >= n_runs()`.
    pub fn point(&self, run: u64) -> MorrisPoint {
        let factors = self
            .uniforms(run)
            .into_iter()
            .zip(&self.dists)
            .map(|(u, d)| d.quantile(u))
            .collect();
        MorrisPoint {
            run,
            place: self.place(run),
            factors,
            seed: run_seed(self.study_seed, run),
        }
    }
}

/// Options of the Morris estimators.
#[derive(Debug, Clone, PartialEq)]
pub struct MorrisOptions {
    /// Bootstrap replicates of `mu*`; 0 skips them (the interval is then NaN), otherwise at
    /// least 2. Default 1000.
    pub resamples: usize,
    /// Confidence level, in (0, 1). Default 0.95.
    pub confidence: f64,
    /// Seed of the bootstrap streams. Default 0.
    pub seed: u64,
}

impl Default for MorrisOptions {
    fn default() -> Self {
        MorrisOptions {
            resamples: 1000,
            confidence: 0.95,
            seed: 0,
        }
    }
}

/// Morris statistics of one factor.
#[derive(Debug, Clone, PartialEq)]
pub struct MorrisIndex {
    /// Mean elementary effect.
    pub mu: f64,
    /// Mean absolute elementary effect.
    pub mu_star: f64,
    /// Standard deviation of the elementary effects (ddof 1).
    pub sigma: f64,
    /// Bootstrap half-width of `mu_star`, `z * std(replicates)`.
    pub mu_star_conf: f64,
}

/// Morris statistics of one metric, one entry per factor in factor order, with the
/// elementary effects they come from.
#[derive(Debug, Clone, PartialEq)]
pub struct MorrisIndices {
    /// Per factor.
    pub factors: Vec<MorrisIndex>,
    /// `effects[t * D + i]`: the elementary effect of factor `i` in trajectory `t`.
    pub effects: Vec<f64>,
    /// The confidence level of the intervals.
    pub confidence: f64,
}

/// Morris `mu`, `mu*`, `sigma` and the bootstrap interval of `mu*`, from outputs keyed by
/// their place in `design`, in any order.
///
/// # Errors
/// [`AnalysisError::BadRuns`] naming the runs when some are missing or not finite,
/// [`AnalysisError::DuplicateRun`], [`AnalysisError::OutsideDesign`], or
/// [`AnalysisError::InvalidOption`] for the options.
pub fn morris_analyze(
    design: &MorrisDesign,
    rows: impl IntoIterator<Item = (MorrisPlace, f64)>,
    options: &MorrisOptions,
) -> Result<MorrisIndices, AnalysisError> {
    check_options(options.resamples, options.confidence)?;
    let d = design.names.len();
    let keyed = rows.into_iter().map(|(place, y)| {
        design
            .run_index(&place)
            .map(|run| (run, y))
            .ok_or_else(|| AnalysisError::OutsideDesign {
                place: place.to_string(),
                expected: format!("trajectories 0..{}, steps 0..={d}", design.trajectories),
            })
    });
    let y = gather(design.n_runs(), keyed, &|run| design.place(run).to_string())?;
    let r = design.trajectories as usize;
    let delta = design.delta();
    let mut effects = vec![0.0; r * d];
    for t in 0..r {
        let traj = design.trajectory(t as u64);
        let row = &y[t * (d + 1)..(t + 1) * (d + 1)];
        for (s, &i) in traj.order.iter().enumerate() {
            let (before, after) = (row[s], row[s + 1]);
            let (high, low) = if traj.up[i] {
                (after, before)
            } else {
                (before, after)
            };
            effects[t * d + i] = (high - low) / delta;
        }
    }
    let z = normal::inv_cdf(0.5 + options.confidence / 2.0);
    let mut column = vec![0.0; r];
    let mut factors: Vec<MorrisIndex> = (0..d)
        .map(|i| {
            for t in 0..r {
                column[t] = effects[t * d + i];
            }
            MorrisIndex {
                mu: column.iter().sum::<f64>() / r as f64,
                mu_star: column.iter().map(|e| e.abs()).sum::<f64>() / r as f64,
                sigma: sample_std(&column),
                mu_star_conf: f64::NAN,
            }
        })
        .collect();
    if options.resamples >= 2 {
        let mut replicates = vec![Vec::with_capacity(options.resamples); d];
        let mut sums = vec![0.0; d];
        for b in 0..options.resamples {
            let mut rng = resample_rng(options.seed, b);
            sums.fill(0.0);
            for _ in 0..r {
                let t = bounded(&mut rng, r);
                for (s, e) in sums.iter_mut().zip(&effects[t * d..(t + 1) * d]) {
                    *s += e.abs();
                }
            }
            for (rep, s) in replicates.iter_mut().zip(&sums) {
                rep.push(s / r as f64);
            }
        }
        for (f, rep) in factors.iter_mut().zip(&replicates) {
            f.mu_star_conf = z * sample_std(rep);
        }
    }
    Ok(MorrisIndices {
        factors,
        effects,
        confidence: options.confidence,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit(d: usize) -> Vec<(String, Distribution)> {
        (0..d)
            .map(|i| (format!("x{i}"), Distribution::Uniform { lo: 0.0, hi: 1.0 }))
            .collect()
    }

    #[test]
    fn each_step_moves_one_factor_by_delta() {
        let design = MorrisDesign::new(&MorrisSpec::new(unit(5), 20), 3, &|_| true).unwrap();
        let delta = design.delta();
        assert!((delta - 2.0 / 3.0).abs() < 1e-15);
        for t in 0..20 {
            let traj = design.trajectory(t);
            let mut sorted = traj.order.clone();
            sorted.sort_unstable();
            assert_eq!(sorted, (0..5).collect::<Vec<_>>());
            for s in 1..=5u64 {
                let before = design.uniforms(t * 6 + s - 1);
                let after = design.uniforms(t * 6 + s);
                let moved: Vec<usize> = (0..5).filter(|&j| before[j] != after[j]).collect();
                let i = traj.order[(s - 1) as usize];
                assert_eq!(moved, [i]);
                let step = after[i] - before[i];
                assert!((step.abs() - delta).abs() < 1e-12);
                assert_eq!(step > 0.0, traj.up[i]);
                assert!(after.iter().all(|u| (0.0..=1.0).contains(u)));
            }
        }
    }
}
