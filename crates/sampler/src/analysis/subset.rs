//! Subset simulation (Au & Beck 2001): the probability `P_F = P(Y >= y*)` of a rare event,
//! `Y = g(u)` with `u` a vector of independent standard normals (a run's random inputs, see
//! [`crate::normals`]).
//!
//! What is asked, how it is estimated and what came out are three types:
//!
//! * [`ThresholdEvent`]: the event `{Y >= y*}`;
//! * [`SubsetSimulation`]: the algorithm with its [`SubsetSettings`], driven one level at a
//!   time by the caller with a [`LimitState`] (the evaluator of `g` on batches of `u`), its
//!   progress held in a serialisable [`SubsetState`];
//! * [`SubsetResult`]: the estimate, its coefficient of variation and the diagnostics.
//!
//! The Markov-chain kernel, [`PcnKernel`], is its own type, tested on its own against the
//! standard normal it must preserve.
//!
//! # The algorithm
//!
//! * **Level 0**: `N` independent samples. Sample `i`'s `u` is drawn from the run stream
//!   `rng_from_seed(run_seed(seed, i))` (the stream of plain Monte-Carlo run `i`), redrawn from
//!   the same stream while it lies outside the support ([`LimitState::in_support`]).
//! * **Threshold of level `j`**: with `N_c = round(p0 N)`, `b_j` is the `N_c`-th largest `Y` of
//!   the level (its `(1 - p0)` quantile), and the level's conditional probability is
//!   `p_j = N_c / N` (`p0`). A chain that rejects repeats its state, so values tie on chain
//!   levels; ties at `b_j` are split by rank (larger `Y`, then smaller sample id, then
//!   place in the level), as Au & Beck do: counting every copy at `b_j` instead would bias
//!   `p_j` upward.
//! * **Stop** when `b_j >= y*`: `P_F = p0^(m-1) N_F / N`, `N_F = #{Y >= y*}` among the last
//!   level's `N` samples (`m` levels).
//! * **Level `j + 1`**: the `N_c` samples of rank `1..N_c`, taken in their order in the
//!   level, seed `N_c` chains; chain `c` has `N / N_c` states
//!   (the first `N mod N_c` chains one more), its seed being its state 0. A step proposes
//!   `u' = rho u + sqrt(1 - rho^2) z` ([`PcnKernel`], `z` from the chain's own stream,
//!   `rng_from_seed(hash(seed, level, chain))`) and accepts it iff `u'` is in the support
//!   and `g(u') >= b_j`; otherwise the chain repeats its state. A `u'` outside the support is
//!   not evaluated. Each step of every chain of a level is one batch for the evaluator.
//! * **Correlation**: `rho` is fixed within a level, so every chain is a time-homogeneous
//!   Markov chain reversible with respect to `N(0, I)` restricted to `{g >= b_j}` and the
//!   support. Between levels its step `s = sqrt(1 - rho^2)` is adapted toward
//!   [`TARGET_ACCEPTANCE`]: level 1 uses [`INITIAL_RHO`], and level `j + 1` uses
//!   `s_{j+1} = clamp(s_j exp(a_j - 0.44), MIN_STEP, 1)`, `a_j` the acceptance rate of level `j`
//!   (proposals outside the support count as rejected).
//! * **Coefficient of variation** (Au & Beck 2001, eq. 29):
//!   `delta^2 = sum_j (1 - p_j) / (p_j N) (1 + gamma_j)`, `gamma_0 = 0` and for a chain level
//!   `gamma_j = 2 sum_{k >= 1} (n_k / N) r_j(k) / r_j(0)`, with `n_k` the pairs of states `k` apart
//!   on the same chain (`N - k N_c` for equal chains), `r_j(k)` the covariance of the level
//!   indicator (rank `<= N_c`, or `Y >= y*` on the last level) at lag `k` over those pairs,
//!   taken as 0 where that sum is negative (noise of a few chains: at `N = 1 / p0` one chain
//!   gives `gamma_j = -1`, which would drop the level's term). The formula ignores the
//!   correlation between levels and under-reads the spread of repeated estimates (by 5-45 %
//!   in the literature): check it against repeats.
//!
//! Everything is decided from the seed and the evaluated values: sample ids, streams and
//! chains do not depend on the order in which the evaluator computes a batch, so a parallel
//! evaluator gives bit-identical results for any thread count.
//!
//! # Ends
//!
//! * converged ([`Status::Converged`]): a [`SubsetResult`];
//! * [`SubsetError::Stalled`]: a level whose threshold cuts off no sample (`b_j` is the
//!   level's smallest `Y`: at least `(1 - p0) N` samples tie there, e.g. a metric that is
//!   constant or saturates below `y*`), so the next level could not get closer to `y*`;
//! * [`SubsetError::LevelLimit`]: `max_levels` levels without reaching `y*`.
//!
//! Both are reported after the level that shows them, with the threshold reached and its
//! probability; the state stays readable ([`SubsetSimulation::tail`]).
//!
//! # Resuming
//!
//! The caller owns the loop. [`SubsetState`] after each completed level is all there is to
//! know: saved (serde; every `f64` is written as its exact bit pattern, so any format
//! round-trips it) and loaded, it continues to the bit-identical final result.
//!
//! ```
//! use slosh_sampler::analysis::subset::{
//!     BoxError, Candidate, LimitState, Status, SubsetSettings, SubsetSimulation, ThresholdEvent,
//! };
//!
//! /// Y = sum of the u_i: P(Y >= 3 sqrt(n)) = Phi(-3) = 1.35e-3.
//! struct Linear;
//! impl LimitState for Linear {
//!     fn evaluate(&mut self, batch: &[Candidate<'_>]) -> Result<Vec<f64>, BoxError> {
//!         Ok(batch.iter().map(|c| c.u.iter().sum()).collect())
//!     }
//! }
//!
//! let n = 10;
//! let event = ThresholdEvent::new(3.0 * (n as f64).sqrt())?;
//! let settings = SubsetSettings { samples_per_level: 500, seed: 1, ..Default::default() };
//! let sim = SubsetSimulation::new(event, n, settings)?;
//! let mut state = sim.start();
//! let result = loop {
//!     if let Status::Converged(result) = sim.status(&state)? {
//!         break result;
//!     }
//!     let report = sim.step(&mut state, &mut Linear)?;
//!     // Here a study saves `state` and writes the level's runs (`report.samples`).
//!     assert_eq!(report.summary.level as usize + 1, state.levels_completed());
//! };
//! assert!(result.probability > 3e-4 && result.probability < 5e-3);
//! assert_eq!(result.levels.len(), 3); // 1e-1, 1e-2, then the last level
//! # Ok::<(), slosh_sampler::analysis::subset::SubsetError>(())
//! ```

use rand::Rng;
use rand_distr::StandardNormal;

use crate::seed::{hash2, rng_from_seed, run_seed};

/// Default samples per level, `N`.
pub const DEFAULT_SAMPLES_PER_LEVEL: usize = 2000;
/// Default conditional probability of a level, `p0`.
pub const DEFAULT_P0: f64 = 0.1;
/// Default most levels, level 0 included.
pub const DEFAULT_MAX_LEVELS: usize = 12;
/// The acceptance rate that the chains' correlation is adapted toward.
pub const TARGET_ACCEPTANCE: f64 = 0.44;
/// The pCN correlation of level 1.
pub const INITIAL_RHO: f64 = 0.8;
/// Smallest pCN step `sqrt(1 - rho^2)` the adaptation goes to.
pub const MIN_STEP: f64 = 0.01;
/// Most draws of a level-0 sample before giving up on the support.
pub const MAX_SUPPORT_DRAWS: u32 = 1000;

const SALT_CHAIN: u64 = 0x7063_6E5F_6368_6169; // "pcn_chai"

mod error;
pub use error::{BoxError, SubsetError};

/// The event `{Y >= threshold}`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThresholdEvent {
    threshold: f64,
}

impl ThresholdEvent {
    /// The event `{Y >= threshold}`; `threshold` must be finite.
    pub fn new(threshold: f64) -> Result<ThresholdEvent, SubsetError> {
        if !threshold.is_finite() {
            return Err(SubsetError::InvalidSetting {
                key: "design.threshold",
                value: threshold.to_string(),
                expected: "a finite threshold",
            });
        }
        Ok(ThresholdEvent { threshold })
    }

    /// The threshold `y*`.
    pub fn threshold(&self) -> f64 {
        self.threshold
    }

    /// Whether `y` lies in the event.
    pub fn contains(&self, y: f64) -> bool {
        y >= self.threshold
    }
}

/// How the probability is estimated. Defaults: `samples_per_level = 2000`, `p0 = 0.1`,
/// `max_levels = 12`, `seed = 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SubsetSettings {
    /// Samples per level `N` (at least `1 / p0`, so that a level seeds a chain).
    pub samples_per_level: usize,
    /// Conditional probability of a level, in (0, 0.5].
    pub p0: f64,
    /// Most levels, level 0 included (at least 1).
    pub max_levels: usize,
    /// The study seed.
    pub seed: u64,
}

impl Default for SubsetSettings {
    fn default() -> Self {
        SubsetSettings {
            samples_per_level: DEFAULT_SAMPLES_PER_LEVEL,
            p0: DEFAULT_P0,
            max_levels: DEFAULT_MAX_LEVELS,
            seed: 0,
        }
    }
}

/// The preconditioned Crank–Nicolson proposal `u' = rho u + sqrt(1 - rho^2) z`,
/// `z ~ N(0, I)`: a Markov kernel that leaves `N(0, I)` invariant (and is reversible with
/// respect to it) in any dimension, so that rejecting the proposals that leave a set makes it
/// leave `N(0, I)` restricted to the set invariant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PcnKernel {
    rho: f64,
    step: f64,
}

impl PcnKernel {
    /// The kernel with correlation `rho` in [0, 1).
    pub fn new(rho: f64) -> Result<PcnKernel, SubsetError> {
        if !(0.0..1.0).contains(&rho) {
            return Err(SubsetError::InvalidSetting {
                key: "rho",
                value: rho.to_string(),
                expected: "a correlation in [0, 1)",
            });
        }
        Ok(PcnKernel {
            rho,
            step: (1.0 - rho * rho).sqrt(),
        })
    }

    /// The kernel with step `s = sqrt(1 - rho^2)` in (0, 1].
    pub fn with_step(step: f64) -> Result<PcnKernel, SubsetError> {
        if !(step > 0.0 && step <= 1.0) {
            return Err(SubsetError::InvalidSetting {
                key: "step",
                value: step.to_string(),
                expected: "a step in (0, 1]",
            });
        }
        Ok(PcnKernel {
            rho: (1.0 - step * step).sqrt(),
            step,
        })
    }

    /// The correlation `rho`.
    pub fn rho(&self) -> f64 {
        self.rho
    }

    /// The step `sqrt(1 - rho^2)`.
    pub fn step(&self) -> f64 {
        self.step
    }

    /// Writes the proposal from `u` into `out`, drawing `u.len()` normals from `rng`.
    pub fn propose<R: Rng + ?Sized>(&self, u: &[f64], rng: &mut R, out: &mut Vec<f64>) {
        out.clear();
        out.extend(u.iter().map(|&x| {
            let z: f64 = rng.sample(StandardNormal);
            self.rho * x + self.step * z
        }));
    }
}

/// One `u` to evaluate, with its place in the simulation.
#[derive(Debug, Clone, Copy)]
pub struct Candidate<'a> {
    /// Sample id: level 0 holds `0..N` (sample `i` = run stream `i`), then ids follow in the
    /// order the engine proposes (level, chain step, chain).
    pub sample: u64,
    /// Level.
    pub level: u32,
    /// Chain (level 0: the sample's index).
    pub chain: u32,
    /// Step along the chain (level 0: 0; chain steps start at 1, state 0 being the seed).
    pub step: u32,
    /// The standard normals.
    pub u: &'a [f64],
}

/// The limit state `Y = g(u)`, evaluated on batches.
pub trait LimitState {
    /// `g` at every candidate, in the order given. The values must depend on `u` alone
    /// (not on the batch or its order); NaN is an error, `+-inf` are allowed.
    fn evaluate(&mut self, batch: &[Candidate<'_>]) -> Result<Vec<f64>, BoxError>;

    /// Whether `u` lies in the support of the inputs (default: everywhere). A level-0 draw
    /// outside it is redrawn from the same stream and a chain step that lands outside it is
    /// rejected without evaluating it; both keep the law `N(0, I)` conditioned on the
    /// support.
    fn in_support(&mut self, u: &[f64]) -> Result<bool, BoxError> {
        let _ = u;
        Ok(true)
    }
}

/// A validated subset simulation: the event, the dimension of `u` and the settings. It does
/// not change while it runs; the progress lives in a [`SubsetState`].
#[derive(Debug, Clone, PartialEq)]
pub struct SubsetSimulation {
    event: ThresholdEvent,
    dim: usize,
    settings: SubsetSettings,
    n_chains: usize,
}

mod report;
mod state;
pub use report::{
    DesignPoint, LevelReport, LevelSummary, SampleLabel, Status, SubsetResult, TailPoint,
};
pub use state::SubsetState;
use state::{ChainSeed, Fingerprint, LevelData, StoredLabel, StoredPoint};

impl SubsetSimulation {
    /// Validates the settings for `u` of dimension `dim`.
    pub fn new(
        event: ThresholdEvent,
        dim: usize,
        settings: SubsetSettings,
    ) -> Result<SubsetSimulation, SubsetError> {
        let p0 = settings.p0;
        if !(p0 > 0.0 && p0 <= 0.5) {
            return Err(SubsetError::InvalidSetting {
                key: "design.p0",
                value: p0.to_string(),
                expected: "a conditional probability in (0, 0.5]",
            });
        }
        let n = settings.samples_per_level;
        let n_chains = (p0 * n as f64).round() as usize;
        if n_chains < 1 || n > u32::MAX as usize {
            return Err(SubsetError::InvalidSetting {
                key: "design.samples_per_level",
                value: n.to_string(),
                expected: "at least 1 / p0 samples (so that p0 N rounds to a chain or more), \
                           and fewer than 2^32",
            });
        }
        if settings.max_levels < 1 || settings.max_levels > 1000 {
            return Err(SubsetError::InvalidSetting {
                key: "design.max_levels",
                value: settings.max_levels.to_string(),
                expected: "1 to 1000 levels",
            });
        }
        if dim < 1 {
            return Err(SubsetError::InvalidSetting {
                key: "design.method",
                value: "\"subset\" with no random input".into(),
                expected: "at least one standard normal input",
            });
        }
        Ok(SubsetSimulation {
            event,
            dim,
            settings,
            n_chains,
        })
    }

    /// The event.
    pub fn event(&self) -> ThresholdEvent {
        self.event
    }

    /// The settings.
    pub fn settings(&self) -> SubsetSettings {
        self.settings
    }

    /// Dimension of `u`.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Chains per level, `N_c = round(p0 N)`.
    pub fn chains_per_level(&self) -> usize {
        self.n_chains
    }

    /// The state before level 0.
    pub fn start(&self) -> SubsetState {
        SubsetState {
            fingerprint: self.fingerprint(),
            levels: Vec::new(),
            seeds: Vec::new(),
            step: PcnKernel::new(INITIAL_RHO).expect("valid").step,
            next_sample: 0,
            design_point: None,
            samples: Vec::new(),
        }
    }

    fn fingerprint(&self) -> Fingerprint {
        Fingerprint {
            threshold: self.event.threshold,
            samples_per_level: self.settings.samples_per_level as u64,
            p0: self.settings.p0,
            max_levels: self.settings.max_levels as u64,
            seed: self.settings.seed,
            dim: self.dim as u64,
        }
    }

    fn check(&self, state: &SubsetState) -> Result<(), SubsetError> {
        let (a, b) = (&state.fingerprint, &self.fingerprint());
        let what = if a.threshold.to_bits() != b.threshold.to_bits() {
            "threshold"
        } else if a.samples_per_level != b.samples_per_level {
            "samples_per_level"
        } else if a.p0.to_bits() != b.p0.to_bits() {
            "p0"
        } else if a.max_levels != b.max_levels {
            "max_levels"
        } else if a.seed != b.seed {
            "seed"
        } else if a.dim != b.dim {
            "the number of random inputs"
        } else {
            return Ok(());
        };
        Err(SubsetError::StateMismatch { what })
    }

    /// Where `state` stands: running, converged (with the result), or an end that is an error
    /// ([`SubsetError::Stalled`], [`SubsetError::LevelLimit`]). Pure: the same state always
    /// gives the same answer.
    pub fn status(&self, state: &SubsetState) -> Result<Status, SubsetError> {
        self.check(state)?;
        let Some(last) = state.levels.last() else {
            return Ok(Status::Running);
        };
        let n = self.settings.samples_per_level;
        if last.last {
            return Ok(Status::Converged(Box::new(self.result(state))));
        }
        // `P(Y >= b_j)` of the last level: the levels before it, times the share of its
        // samples at or above `b_j` (all of them when it stalled, `p0` without ties), as the
        // tail curve gives it at `b_j`.
        let below = &state.levels[..state.levels.len() - 1];
        let reached_p =
            below.iter().map(|l| l.p).product::<f64>() * (last.count_ge as f64 / n as f64);
        if last.count_ge == n {
            let largest = state
                .levels
                .iter()
                .flat_map(|l| l.y.iter().copied())
                .fold(f64::NEG_INFINITY, f64::max);
            return Err(SubsetError::Stalled {
                level: state.levels.len() as u32 - 1,
                reached: last.threshold,
                probability: reached_p,
                tied: last.count_ge,
                samples: n,
                largest,
                threshold: self.event.threshold,
            });
        }
        if state.levels.len() >= self.settings.max_levels {
            return Err(SubsetError::LevelLimit {
                levels: state.levels.len(),
                reached: last.threshold,
                probability: reached_p,
                threshold: self.event.threshold,
            });
        }
        Ok(Status::Running)
    }

    /// Runs the next level on `state`, evaluating its samples with `limit_state`. `state` is
    /// changed only when the level completes: after an error it is as it was.
    pub fn step<L: LimitState + ?Sized>(
        &self,
        state: &mut SubsetState,
        limit_state: &mut L,
    ) -> Result<LevelReport, SubsetError> {
        if let Status::Converged(_) = self.status(state)? {
            return Err(SubsetError::Finished);
        }
        let level = state.levels.len() as u32;
        let first_id = state.next_sample;
        let drawn = if level == 0 {
            self.level_zero(limit_state)?
        } else {
            self.chain_level(state, level, limit_state)?
        };
        let LevelDraw {
            samples,
            labels,
            accepted,
            proposed,
            rho,
            best,
        } = drawn;
        let n = self.settings.samples_per_level;
        debug_assert_eq!(samples.len(), n);
        // The threshold: the n_chains-th largest value. The sort is stable, so the copies of
        // a state that a chain repeated keep their chain order.
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| {
            samples[b]
                .y
                .total_cmp(&samples[a].y)
                .then(samples[a].id.cmp(&samples[b].id))
        });
        let b = samples[order[self.n_chains - 1]].y;
        let count_ge = samples.iter().filter(|s| s.y >= b).count();
        let y_star = self.event.threshold;
        let last = b >= y_star;
        let mut top = vec![false; n];
        for &i in &order[..self.n_chains] {
            top[i] = true;
        }
        let (p, indicator): (f64, Vec<bool>) = if last {
            let ind: Vec<bool> = samples.iter().map(|s| s.y >= y_star).collect();
            let n_f = ind.iter().filter(|&&i| i).count();
            (n_f as f64 / n as f64, ind)
        } else {
            (self.n_chains as f64 / n as f64, top.clone())
        };
        let gamma = if level == 0 {
            0.0
        } else {
            self.gamma(&indicator)
        };
        // Commit.
        let runs = labels.len() as u64;
        let acceptance = (proposed > 0).then(|| accepted as f64 / proposed as f64);
        if let Some(a) = acceptance {
            state.step = (state.step * (a - TARGET_ACCEPTANCE).exp()).clamp(MIN_STEP, 1.0);
        }
        state.seeds = (0..n)
            .filter(|&i| top[i])
            .map(|i| ChainSeed {
                id: samples[i].id,
                y: samples[i].y,
                u: samples[i].u.clone(),
            })
            .collect();
        if let Some(best) = best
            && state
                .design_point
                .as_ref()
                .is_none_or(|d| (best.u_norm, best.sample) < (d.u_norm, d.sample))
        {
            state.design_point = Some(best);
        }
        state.levels.push(LevelData {
            threshold: b,
            p,
            last,
            count_ge,
            gamma,
            rho,
            accepted,
            proposed,
            runs,
            y: samples.iter().map(|s| s.y).collect(),
        });
        state.next_sample = first_id + runs;
        state.samples.extend(labels.iter().map(|l| StoredLabel {
            sample: l.sample,
            level: l.level,
            chain: l.chain,
            step: l.step,
            accepted: l.accepted,
            y: l.y,
        }));
        Ok(LevelReport {
            summary: self.summaries(state).pop().expect("a level"),
            samples: labels,
        })
    }

    /// Runs levels from the start until the end: the result, or the error that ended it.
    pub fn run<L: LimitState + ?Sized>(
        &self,
        limit_state: &mut L,
    ) -> Result<SubsetResult, SubsetError> {
        let mut state = self.start();
        loop {
            if let Status::Converged(result) = self.status(&state)? {
                return Ok(*result);
            }
            self.step(&mut state, limit_state)?;
        }
    }

    fn level_zero<L: LimitState + ?Sized>(
        &self,
        limit_state: &mut L,
    ) -> Result<LevelDraw, SubsetError> {
        let n = self.settings.samples_per_level;
        let mut us = Vec::with_capacity(n);
        for i in 0..n as u64 {
            let mut rng = rng_from_seed(run_seed(self.settings.seed, i));
            let mut u = Vec::with_capacity(self.dim);
            let mut draws = 0;
            loop {
                if draws == MAX_SUPPORT_DRAWS {
                    return Err(SubsetError::NoSupport { sample: i, draws });
                }
                draws += 1;
                u.clear();
                u.extend((0..self.dim).map(|_| -> f64 { rng.sample(StandardNormal) }));
                if limit_state
                    .in_support(&u)
                    .map_err(SubsetError::Evaluation)?
                {
                    break;
                }
            }
            us.push(u);
        }
        let batch: Vec<Candidate<'_>> = us
            .iter()
            .enumerate()
            .map(|(i, u)| Candidate {
                sample: i as u64,
                level: 0,
                chain: i as u32,
                step: 0,
                u,
            })
            .collect();
        let ys = evaluate(limit_state, &batch)?;
        drop(batch);
        let labels = ys
            .iter()
            .enumerate()
            .map(|(i, &y)| SampleLabel {
                sample: i as u64,
                level: 0,
                chain: i as u32,
                step: 0,
                accepted: true,
                y,
            })
            .collect();
        let mut best = None;
        for (i, (u, &y)) in us.iter().zip(&ys).enumerate() {
            consider(&mut best, self.event, i as u64, 0, y, u);
        }
        let samples = us
            .into_iter()
            .zip(ys)
            .enumerate()
            .map(|(i, (u, y))| LevelSample { id: i as u64, y, u })
            .collect();
        Ok(LevelDraw {
            samples,
            labels,
            accepted: 0,
            proposed: 0,
            rho: None,
            best,
        })
    }

    /// Lengths of the chains of a level: `N / N_c`, the first `N mod N_c` one more.
    fn chain_lengths(&self) -> Vec<usize> {
        let n = self.settings.samples_per_level;
        let (q, r) = (n / self.n_chains, n % self.n_chains);
        (0..self.n_chains).map(|c| q + usize::from(c < r)).collect()
    }

    fn chain_level<L: LimitState + ?Sized>(
        &self,
        state: &SubsetState,
        level: u32,
        limit_state: &mut L,
    ) -> Result<LevelDraw, SubsetError> {
        let kernel = PcnKernel::with_step(state.step).expect("a step in (0, 1]");
        let b = state.levels.last().expect("a previous level").threshold;
        let lengths = self.chain_lengths();
        let stream = hash2(hash2(self.settings.seed, SALT_CHAIN), level as u64);
        let mut rngs: Vec<_> = (0..self.n_chains as u64)
            .map(|c| rng_from_seed(hash2(stream, c)))
            .collect();
        // The current state of each chain, and its states so far.
        let mut current: Vec<LevelSample> = state
            .seeds
            .iter()
            .map(|s| LevelSample {
                id: s.id,
                y: s.y,
                u: s.u.clone(),
            })
            .collect();
        let mut chains: Vec<Vec<LevelSample>> = current.iter().map(|s| vec![s.clone()]).collect();
        let mut next_id = state.next_sample;
        let (mut accepted, mut proposed) = (0u64, 0u64);
        let mut labels = Vec::new();
        let max_len = lengths[0];
        let mut proposal = Vec::with_capacity(self.dim);
        let mut best = None;
        for step in 1..max_len {
            // Propose for every chain that goes on; keep those inside the support.
            let mut pending: Vec<(usize, Vec<f64>)> = Vec::new();
            for c in 0..self.n_chains {
                if lengths[c] <= step {
                    continue;
                }
                kernel.propose(&current[c].u, &mut rngs[c], &mut proposal);
                proposed += 1;
                if limit_state
                    .in_support(&proposal)
                    .map_err(SubsetError::Evaluation)?
                {
                    pending.push((c, proposal.clone()));
                }
            }
            let batch: Vec<Candidate<'_>> = pending
                .iter()
                .enumerate()
                .map(|(k, (c, u))| Candidate {
                    sample: next_id + k as u64,
                    level,
                    chain: *c as u32,
                    step: step as u32,
                    u,
                })
                .collect();
            let ys = evaluate(limit_state, &batch)?;
            drop(batch);
            for (k, ((c, u), y)) in pending.into_iter().zip(ys).enumerate() {
                let id = next_id + k as u64;
                let ok = y >= b;
                labels.push(SampleLabel {
                    sample: id,
                    level,
                    chain: c as u32,
                    step: step as u32,
                    accepted: ok,
                    y,
                });
                if ok {
                    accepted += 1;
                    consider(&mut best, self.event, id, level, y, &u);
                    current[c] = LevelSample { id, y, u };
                }
            }
            next_id = state.next_sample + labels.len() as u64;
            for c in 0..self.n_chains {
                if lengths[c] > step {
                    chains[c].push(current[c].clone());
                }
            }
        }
        Ok(LevelDraw {
            samples: chains.into_iter().flatten().collect(),
            labels,
            accepted,
            proposed,
            rho: Some(kernel.rho()),
            best,
        })
    }

    /// `gamma_j` of a chain level from its indicators, stored chain after chain.
    fn gamma(&self, indicator: &[bool]) -> f64 {
        let n = indicator.len();
        let ind: Vec<f64> = indicator.iter().map(|&i| f64::from(u8::from(i))).collect();
        let p = ind.iter().sum::<f64>() / n as f64;
        let r0 = p * (1.0 - p);
        if r0 <= 0.0 {
            return 0.0;
        }
        let lengths = self.chain_lengths();
        let mut starts = Vec::with_capacity(lengths.len());
        let mut at = 0;
        for &len in &lengths {
            starts.push(at);
            at += len;
        }
        let mut gamma = 0.0;
        for k in 1..lengths[0] {
            let (mut sum, mut pairs) = (0.0, 0usize);
            for (&s, &len) in starts.iter().zip(&lengths) {
                for t in 0..len.saturating_sub(k) {
                    sum += ind[s + t] * ind[s + t + k];
                    pairs += 1;
                }
            }
            if pairs == 0 {
                break;
            }
            let r = sum / pairs as f64 - p * p;
            gamma += 2.0 * (pairs as f64 / n as f64) * r / r0;
        }
        // A negative sum is estimation noise (states along a chain of an MCMC level are
        // not anti-correlated in any study here): below 0 it would shrink the level's term
        // of the c.o.v., at `gamma = -1` to nothing (one chain at N = 1 / p0).
        gamma.max(0.0)
    }

    fn summaries(&self, state: &SubsetState) -> Vec<LevelSummary> {
        let n = self.settings.samples_per_level as f64;
        state
            .levels
            .iter()
            .enumerate()
            .map(|(j, l)| LevelSummary {
                level: j as u32,
                threshold: if l.last {
                    self.event.threshold
                } else {
                    l.threshold
                },
                conditional_probability: l.p,
                acceptance: (l.proposed > 0).then(|| l.accepted as f64 / l.proposed as f64),
                rho: l.rho,
                runs: l.runs,
                gamma: l.gamma,
                cov_squared_term: (1.0 - l.p) / (l.p * n) * (1.0 + l.gamma),
            })
            .collect()
    }

    /// The tail curve `P(Y >= y)` of the levels completed so far, by increasing `y`: level
    /// `j`'s samples below `b_j` (all of the last level's) with
    /// `P = p_0 ... p_{j-1} #{Y >= y} / N`.
    pub fn tail(&self, state: &SubsetState) -> Vec<TailPoint> {
        let n = self.settings.samples_per_level as f64;
        let mut out = Vec::new();
        let (mut prefix, mut prefix_d2) = (1.0, 0.0);
        let count = state.levels.len();
        for (j, l) in state.levels.iter().enumerate() {
            let mut y = l.y.clone();
            y.sort_by(|a, b| b.total_cmp(a));
            let mut k = 0;
            while k < y.len() {
                // The last of a run of ties: #{Y >= y[k]}.
                let mut e = k;
                while e + 1 < y.len() && y[e + 1] == y[k] {
                    e += 1;
                }
                let keep = j + 1 == count || y[k] < l.threshold;
                if keep {
                    let p = (e + 1) as f64 / n;
                    let d2 = prefix_d2 + (1.0 - p) / (p * n) * (1.0 + l.gamma);
                    out.push(TailPoint {
                        y: y[k],
                        probability: prefix * p,
                        cov: d2.max(0.0).sqrt(),
                    });
                }
                k = e + 1;
            }
            prefix *= l.p;
            prefix_d2 += (1.0 - l.p) / (l.p * n) * (1.0 + l.gamma);
        }
        out.sort_by(|a, b| {
            a.y.total_cmp(&b.y)
                .then(b.probability.total_cmp(&a.probability))
        });
        out
    }

    fn result(&self, state: &SubsetState) -> SubsetResult {
        let levels = self.summaries(state);
        let probability = state.levels.iter().map(|l| l.p).product::<f64>();
        let cov = levels
            .iter()
            .map(|l| l.cov_squared_term)
            .sum::<f64>()
            .sqrt();
        let runs = levels.iter().map(|l| l.runs).sum();
        SubsetResult {
            threshold: self.event.threshold,
            probability,
            cov,
            levels,
            runs,
            mc_equivalent_runs: (1.0 - probability) / (probability * cov * cov),
            design_point: self.design_point(state),
            tail: self.tail(state),
            samples: state.samples(),
        }
    }

    fn design_point(&self, state: &SubsetState) -> DesignPoint {
        // A converged state's last level holds at least N_c samples in the event, and every
        // sample was considered when it was evaluated.
        let d = state
            .design_point
            .as_ref()
            .expect("a converged simulation has a sample in the event");
        DesignPoint {
            sample: d.sample,
            level: d.level,
            u_norm: d.u_norm,
            y: d.y,
            u: d.u.clone(),
        }
    }
}

fn evaluate<L: LimitState + ?Sized>(
    limit_state: &mut L,
    batch: &[Candidate<'_>],
) -> Result<Vec<f64>, SubsetError> {
    if batch.is_empty() {
        return Ok(Vec::new());
    }
    let ys = limit_state
        .evaluate(batch)
        .map_err(SubsetError::Evaluation)?;
    if ys.len() != batch.len() {
        return Err(SubsetError::BatchLength {
            expected: batch.len(),
            got: ys.len(),
        });
    }
    if let Some(k) = ys.iter().position(|y| y.is_nan()) {
        return Err(SubsetError::NotANumber {
            sample: batch[k].sample,
        });
    }
    Ok(ys)
}

/// A sample of a level being built.
#[derive(Debug, Clone)]
struct LevelSample {
    id: u64,
    y: f64,
    u: Vec<f64>,
}

struct LevelDraw {
    /// The level's `N` states, chain after chain.
    samples: Vec<LevelSample>,
    labels: Vec<SampleLabel>,
    accepted: u64,
    proposed: u64,
    rho: Option<f64>,
    /// The level's failing sample with the smallest `|u|`.
    best: Option<StoredPoint>,
}

/// Keeps in `best` the sample in `event` with the smallest `|u|` (then the smallest id).
fn consider(
    best: &mut Option<StoredPoint>,
    event: ThresholdEvent,
    sample: u64,
    level: u32,
    y: f64,
    u: &[f64],
) {
    if !event.contains(y) {
        return;
    }
    let u_norm = u.iter().map(|x| x * x).sum::<f64>().sqrt();
    if best
        .as_ref()
        .is_none_or(|b| (u_norm, sample) < (b.u_norm, b.sample))
    {
        *best = Some(StoredPoint {
            sample,
            level,
            u_norm,
            y,
            u: u.to_vec(),
        });
    }
}
