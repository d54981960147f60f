//! Variance-based (Sobol') sensitivity indices: the Saltelli design and its estimators, side
//! by side (sample, then analyse), as SALib keeps `sample/sobol.py` and `analyze/sobol.py`.
//!
//! # Design
//!
//! Two independent `N x D` matrices `A` and `B` are the first and last `D` coordinates of one
//! `2D`-dimensional Owen-scrambled Sobol' sequence (`N` a power of two, so that the points
//! form a net). `AB_i` is `A` with column `i` taken from `B`; `BA_i` is `B` with column `i`
//! taken from `A` (second order only). Each base point `sample` gives the runs
//!
//! ```text
//! A, AB_0, .., AB_{D-1}, [BA_0, .., BA_{D-1},] B
//! ```
//!
//! that is `K = D + 2` runs, or `K = 2 D + 2` with second order. With `R` scrambles the whole
//! design is repeated `R` times with independent scrambles (randomised quasi-Monte Carlo
//! replicates), and
//!
//! ```text
//! run = (scramble * N + sample) * K + offset(block)
//! ```
//!
//! so that, within one scramble, the runs are in the order SALib's `sobol.analyze` expects.
//! [`SaltelliLayout::place`] and [`SaltelliLayout::run_index`] convert either way in O(1).
//! Block labels are `"A"`, `"B"`, `"AB_<i>"` and `"BA_<i>"` with `i` the 0-based factor index
//! in the order of the study file ([`Block`]'s `Display` and `FromStr`).
//!
//! The sequence comes from the `sobol_burley` crate (Joe-Kuo direction numbers, Burley's
//! hash-based Owen scramble): it is already the workspace's Sobol' generator, small and
//! dependency-free, and its scramble is a nested uniform (Owen) scramble, which is what makes
//! independent replicates possible and keeps each replicate a net. Its limits carry over: at
//! most `2^16` base points and `2D <= 256` coordinates (`D <= 128`). Coordinate `c` of
//! scramble `r` is scrambled with a key hashed from `(study seed, r, c)`; points are taken in
//! natural index order (no shuffle), with all 32 bits of the scrambled integer mapped to
//! `(x + 1/2) / 2^32` in (0, 1) and then through each factor's inverse CDF.
//!
//! # Estimators
//!
//! [`sobol_analyze`] follows SALib 1.6 `sobol.analyze` exactly. `Y` is first centred and
//! scaled by its mean and (population) standard deviation over all runs; then, with `f_A`,
//! `f_B`, `f_ABi`, `f_BAi` the outputs of a base point's runs and means over base points,
//!
//! * `V = var([f_A, f_B])` (the `2N` values pooled, population variance);
//! * `S_i = mean(f_B (f_ABi - f_A)) / V` (Saltelli et al. 2010);
//! * `ST_i = mean((f_A - f_ABi)^2) / (2 V)` (Jansen 1999);
//! * `S_ij = mean(f_BAi f_ABj - f_A f_B) / V - S_i - S_j` (Saltelli 2002), for `i < j`.
//!
//! As in SALib, an index is 0 when `[f_A, f_B]` has a range of at most machine epsilon or a
//! variance of at most machine epsilon. With `R > 1` the point estimates use all `R N` base
//! points together (the same as SALib on the concatenated design).
//!
//! A metric that takes the same value in every run has no variance to apportion: its indices
//! and intervals are undefined, NaN, and [`SobolIndices::constant`] says so. (SALib 1.6
//! divides by the zero standard deviation, warns, and then reports 0, which reads as "no
//! influence" with a zero-width interval.)
//!
//! The outputs are keyed by `(scramble, sample, block)`, never by their position, so a
//! sharded, resumed or shuffled table of runs gives the same indices. A run that is missing,
//! duplicated or has a non-finite output makes the estimators refuse, naming the runs:
//! dropping them would bias the indices.
//!
//! # Confidence
//!
//! * **Bootstrap** (as SALib): each replicate draws `R N` base points with replacement and
//!   recomputes every index; the interval half-width is `z * std(replicates, ddof = 1)` with
//!   `z` the standard normal quantile of `(1 + confidence) / 2`. Replicate `b` draws from its
//!   own ChaCha8 stream, seeded from `(seed, b)` ([`resample_indices`] reproduces it), and the
//!   replicates are computed one after another: memory is O(N + resamples), never
//!   `N x resamples`. For a scrambled Sobol' design this interval treats the points as if they
//!   were independent and overstates the error, often many times.
//! * **Scrambles** (`R > 1`): each scramble's indices are computed on their own (its outputs
//!   centred and scaled by its own mean and standard deviation, as SALib would on that
//!   replicate alone); their mean and the Student-t half-width
//!   `t_{R-1}((1 + confidence) / 2) * sd / sqrt(R)` (sd with ddof 1) are reported beside the
//!   bootstrap interval. This is the interval that is honest for randomised quasi-Monte Carlo.
//!
//! # Cost
//!
//! The outputs are gathered into one `f64` per run (plus a flag per run while gathering) and
//! a replicate's draws into one counter per base point; a replicate costs one pass over the
//! base points, `O(R N D)` (`O(R N D^2)` with second order). Time and peak memory at scale:
//! `cargo bench -p slosh-sampler --bench sensitivity` (D = 5, N = 2^14, 1000 resamples) and
//! `/usr/bin/time -v target/release/examples/sensitivity_scale 65536 16 100`
//! (2^20 base points in 16 scrambles).
//!
//! ```
//! use slosh_sampler::Distribution;
//! use slosh_sampler::analysis::sensitivity::{
//!     SaltelliDesign, SaltelliSpec, SobolOptions, sobol_analyze,
//! };
//!
//! let u = Distribution::Uniform { lo: 0.0, hi: 1.0 };
//! let spec = SaltelliSpec::new(vec![("x0".into(), u.clone()), ("x1".into(), u)], 256);
//! let design = SaltelliDesign::new(&spec, 7, &|_| true)?;
//! assert_eq!(design.n_runs(), 256 * 4);
//! // y = x0 + 2 x1: S = ST = (1/5, 4/5).
//! let rows = (0..design.n_runs()).map(|run| {
//!     let p = design.point(run);
//!     (p.place, p.factors[0] + 2.0 * p.factors[1])
//! });
//! let si = sobol_analyze(&design.layout(), rows, &SobolOptions::default()).unwrap();
//! assert!((si.s1[1].value - 0.8).abs() < 0.02 && (si.st[0].value - 0.2).abs() < 0.02);
//! # Ok::<(), slosh_sampler::SamplerError>(())
//! ```

use rand::RngCore;
use rand_chacha::ChaCha8Rng;

use crate::normal;
use crate::seed::{hash2, rng_from_seed};

const SALT_BOOTSTRAP: u64 = 0x626F_6F74_7374_7270; // "bootstrp"

mod design;
pub use design::{
    Block, SALTELLI_MAX_FACTORS, SALTELLI_MAX_SAMPLES, SaltelliDesign, SaltelliLayout,
    SaltelliPlace, SaltelliPoint, SaltelliSpec,
};

mod error;
pub use error::AnalysisError;
use error::LISTED_RUNS;

/// Gathers `(run index, y)` pairs into a dense vector indexed by run, refusing on missing,
/// duplicated or non-finite outputs. `describe` names a run's place for messages.
pub(crate) fn gather(
    n_runs: u64,
    rows: impl IntoIterator<Item = Result<(u64, f64), AnalysisError>>,
    describe: &dyn Fn(u64) -> String,
) -> Result<Vec<f64>, AnalysisError> {
    let n = n_runs as usize;
    let mut y = vec![0.0; n];
    let mut seen = vec![false; n];
    for row in rows {
        let (run, value) = row?;
        let r = run as usize;
        if seen[r] {
            return Err(AnalysisError::DuplicateRun {
                run,
                place: describe(run),
            });
        }
        seen[r] = true;
        y[r] = value;
    }
    let (mut failed, mut n_failed, mut missing, mut n_missing) = (Vec::new(), 0u64, Vec::new(), 0);
    for r in 0..n {
        if !seen[r] {
            n_missing += 1;
            if missing.len() < LISTED_RUNS {
                missing.push(r as u64);
            }
        } else if !y[r].is_finite() {
            n_failed += 1;
            if failed.len() < LISTED_RUNS {
                failed.push(r as u64);
            }
        }
    }
    if n_failed + n_missing > 0 {
        return Err(AnalysisError::BadRuns {
            failed,
            n_failed,
            missing,
            n_missing,
        });
    }
    Ok(y)
}

/// Options of the estimators.
#[derive(Debug, Clone, PartialEq)]
pub struct SobolOptions {
    /// Bootstrap replicates; 0 skips the bootstrap (its intervals are then NaN), otherwise at
    /// least 2. Default 1000.
    pub resamples: usize,
    /// Confidence level of the intervals, in (0, 1). Default 0.95.
    pub confidence: f64,
    /// Seed of the bootstrap streams. Default 0.
    pub seed: u64,
}

impl Default for SobolOptions {
    fn default() -> Self {
        SobolOptions {
            resamples: 1000,
            confidence: 0.95,
            seed: 0,
        }
    }
}

pub(crate) fn check_options(resamples: usize, confidence: f64) -> Result<(), AnalysisError> {
    if !(confidence > 0.0 && confidence < 1.0) {
        return Err(AnalysisError::InvalidOption {
            key: "analysis.confidence".into(),
            value: confidence.to_string(),
            expected: "a level strictly between 0 and 1, e.g. 0.95".into(),
        });
    }
    if resamples == 1 {
        return Err(AnalysisError::InvalidOption {
            key: "analysis.resamples".into(),
            value: "1".into(),
            expected: "0 (no bootstrap) or at least 2 resamples".into(),
        });
    }
    Ok(())
}

/// The interval around one scramble-replicated index (`R > 1`).
#[derive(Debug, Clone, PartialEq)]
pub struct ScrambleInterval {
    /// Mean of the per-scramble estimates.
    pub mean: f64,
    /// Student-t half-width `t_{R-1}((1 + confidence) / 2) * sd / sqrt(R)`.
    pub conf: f64,
    /// The per-scramble estimates, scramble 0 first.
    pub values: Vec<f64>,
}

/// One index with its intervals.
#[derive(Debug, Clone, PartialEq)]
pub struct IndexEstimate {
    /// Point estimate over all base points of all scrambles.
    pub value: f64,
    /// Bootstrap half-width, `z * std(replicates)`; NaN without resamples.
    pub conf: f64,
    /// Mean and t-interval over scrambles, with `R > 1`.
    pub scrambles: Option<ScrambleInterval>,
}

/// A second-order index of factors `i < j`.
#[derive(Debug, Clone, PartialEq)]
pub struct PairEstimate {
    /// First factor index.
    pub i: usize,
    /// Second factor index (`> i`).
    pub j: usize,
    /// The estimate `S_ij`.
    pub estimate: IndexEstimate,
}

/// Sobol' indices of one metric.
#[derive(Debug, Clone, PartialEq)]
pub struct SobolIndices {
    /// First-order indices `S_i`, in factor order.
    pub s1: Vec<IndexEstimate>,
    /// Total indices `ST_i`, in factor order.
    pub st: Vec<IndexEstimate>,
    /// Second-order indices for `i < j` in row-major order; empty without second order.
    pub s2: Vec<PairEstimate>,
    /// The confidence level of the intervals.
    pub confidence: f64,
    /// Bootstrap replicates used.
    pub resamples: usize,
    /// Whether the metric took the same value in every run: it has no variance to apportion,
    /// so every index (and interval) is undefined, NaN.
    pub constant: bool,
}

/// The base points drawn, with replacement, by bootstrap replicate `resample` over `n` base
/// points (`n = R N`, indexing `scramble * N + sample`). Exposed so that the intervals can be
/// reproduced by an independent implementation.
pub fn resample_indices(seed: u64, resample: usize, n: usize) -> impl Iterator<Item = usize> {
    let mut rng = resample_rng(seed, resample);
    (0..n).map(move |_| bounded(&mut rng, n))
}

pub(crate) fn resample_rng(seed: u64, resample: usize) -> ChaCha8Rng {
    rng_from_seed(hash2(hash2(seed, SALT_BOOTSTRAP), resample as u64))
}

/// A draw in `0..n` by multiply-shift (bias below `n / 2^64`), portable and independent of
/// `rand`'s range-sampling algorithm.
pub(crate) fn bounded(rng: &mut ChaCha8Rng, n: usize) -> usize {
    ((rng.next_u64() as u128 * n as u128) >> 64) as usize
}

/// Running sums over a multiset of base points, with the outputs affinely transformed.
struct Sums {
    d: usize,
    second_order: bool,
    k: usize,
    shift: f64,
    scale: f64,
    n: f64,
    sum: f64,
    sum_sq: f64,
    min: f64,
    max: f64,
    first: Vec<f64>,
    total: Vec<f64>,
    pair: Vec<f64>,
}

impl Sums {
    fn new(layout: &SaltelliLayout, shift: f64, scale: f64) -> Sums {
        let d = layout.factors;
        Sums {
            d,
            second_order: layout.second_order,
            k: layout.runs_per_sample() as usize,
            shift,
            scale,
            n: 0.0,
            sum: 0.0,
            sum_sq: 0.0,
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
            first: vec![0.0; d],
            total: vec![0.0; d],
            pair: vec![0.0; if layout.second_order { d * d } else { 0 }],
        }
    }

    fn reset(&mut self) {
        self.n = 0.0;
        self.sum = 0.0;
        self.sum_sq = 0.0;
        self.min = f64::INFINITY;
        self.max = f64::NEG_INFINITY;
        self.first.fill(0.0);
        self.total.fill(0.0);
        self.pair.fill(0.0);
    }

    /// Adds base point `base`, counted `w` times.
    #[inline]
    fn add(&mut self, y: &[f64], base: usize, w: f64) {
        let d = self.d;
        let row = &y[base * self.k..(base + 1) * self.k];
        let t = |v: f64| (v - self.shift) * self.scale;
        let a = t(row[0]);
        let b = t(row[self.k - 1]);
        self.n += w;
        self.sum += w * (a + b);
        self.sum_sq += w * (a * a + b * b);
        self.min = self.min.min(a).min(b);
        self.max = self.max.max(a).max(b);
        for j in 0..d {
            let ab = t(row[1 + j]);
            self.first[j] += w * (b * (ab - a));
            self.total[j] += w * ((a - ab) * (a - ab));
        }
        if self.second_order {
            let ab_b = a * b;
            for i in 0..d {
                let ba = t(row[1 + d + i]);
                for j in i + 1..d {
                    let ab = t(row[1 + j]);
                    self.pair[i * d + j] += w * (ba * ab - ab_b);
                }
            }
        }
    }

    /// Writes `S1` (d), `ST` (d) and `S2` (pairs, row-major `i < j`) into `out`.
    fn finish(&self, out: &mut Vec<f64>) {
        out.clear();
        let d = self.d;
        let m = 2.0 * self.n;
        let mean = self.sum / m;
        let var = (self.sum_sq / m - mean * mean).max(0.0);
        let constant = self.max - self.min <= f64::EPSILON;
        let usable = !constant && var > f64::EPSILON;
        let ratio = |s: f64| if usable { s / self.n / var } else { 0.0 };
        for j in 0..d {
            out.push(ratio(self.first[j]));
        }
        for j in 0..d {
            out.push(if usable {
                0.5 * (self.total[j] / self.n) / var
            } else {
                0.0
            });
        }
        if self.second_order {
            for i in 0..d {
                for j in i + 1..d {
                    out.push(ratio(self.pair[i * d + j]) - out[i] - out[j]);
                }
            }
        }
    }
}

/// Mean and population standard deviation of a slice, two-pass.
fn mean_std(y: &[f64]) -> (f64, f64) {
    let n = y.len() as f64;
    let mean = y.iter().sum::<f64>() / n;
    let var = y.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n;
    (mean, var.sqrt())
}

/// `1 / std`, or 1 for a constant output (whose indices are then all 0).
fn inverse_scale(std: f64) -> f64 {
    if std > 0.0 && std.is_finite() {
        1.0 / std
    } else {
        1.0
    }
}

/// Sobol' indices S1, ST and (with a second-order layout) S2 of the outputs `rows`, each
/// keyed by its place in the design, in any order (see the module docs for the estimators
/// and intervals).
///
/// # Errors
/// [`AnalysisError::BadRuns`] naming the runs when some are missing or not finite,
/// [`AnalysisError::DuplicateRun`], [`AnalysisError::OutsideDesign`], or
/// [`AnalysisError::InvalidOption`] for the options.
pub fn sobol_analyze(
    layout: &SaltelliLayout,
    rows: impl IntoIterator<Item = (SaltelliPlace, f64)>,
    options: &SobolOptions,
) -> Result<SobolIndices, AnalysisError> {
    check_options(options.resamples, options.confidence)?;
    let expected = format!(
        "scrambles 0..{}, samples 0..{}, blocks A, AB_0..AB_{}{}, B",
        layout.scrambles,
        layout.samples,
        layout.factors - 1,
        if layout.second_order {
            format!(", BA_0..BA_{}", layout.factors - 1)
        } else {
            String::new()
        }
    );
    let keyed = rows.into_iter().map(|(place, y)| {
        layout
            .run_index(&place)
            .map(|run| (run, y))
            .ok_or_else(|| AnalysisError::OutsideDesign {
                place: place.to_string(),
                expected: expected.clone(),
            })
    });
    let mut y = gather(layout.n_runs(), keyed, &|run| layout.place(run).to_string())?;
    let constant = y.iter().all(|v| *v == y[0]);

    // Centre and scale by the mean and standard deviation over all runs, as SALib does.
    let (mean, std) = mean_std(&y);
    let inv = inverse_scale(std);
    for v in &mut y {
        *v = (*v - mean) * inv;
    }

    let d = layout.factors;
    let n_pairs = if layout.second_order {
        d * (d - 1) / 2
    } else {
        0
    };
    let n_idx = 2 * d + n_pairs;
    let bases = (layout.scrambles * layout.samples) as usize;

    // Point estimates over all base points.
    let mut sums = Sums::new(layout, 0.0, 1.0);
    for g in 0..bases {
        sums.add(&y, g, 1.0);
    }
    let mut point = Vec::with_capacity(n_idx);
    sums.finish(&mut point);

    // Bootstrap: one replicate after another; only the replicates' estimates are kept.
    let z = normal::inv_cdf(0.5 + options.confidence / 2.0);
    let mut conf = vec![f64::NAN; n_idx];
    if options.resamples >= 2 && !constant {
        let mut replicates = vec![Vec::with_capacity(options.resamples); n_idx];
        let mut est = Vec::with_capacity(n_idx);
        // A replicate is the multiset of its draws: count them first (random writes into a
        // small array), then sweep the outputs in order, which keeps the large array's reads
        // sequential.
        let mut counts = vec![0u32; bases];
        for b in 0..options.resamples {
            let mut rng = resample_rng(options.seed, b);
            counts.fill(0);
            for _ in 0..bases {
                counts[bounded(&mut rng, bases)] += 1;
            }
            sums.reset();
            for (g, &c) in counts.iter().enumerate() {
                if c > 0 {
                    sums.add(&y, g, c as f64);
                }
            }
            sums.finish(&mut est);
            for (rep, e) in replicates.iter_mut().zip(&est) {
                rep.push(*e);
            }
        }
        let constant = {
            let (lo, hi) = (0..bases).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), g| {
                let k = layout.runs_per_sample() as usize;
                let (a, b) = (y[g * k], y[g * k + k - 1]);
                (lo.min(a).min(b), hi.max(a).max(b))
            });
            hi - lo == 0.0
        };
        for (c, rep) in conf.iter_mut().zip(&replicates) {
            *c = if constant { 0.0 } else { z * sample_std(rep) };
        }
    }

    // Per-scramble estimates and their t-interval.
    let mut per_scramble: Vec<Vec<f64>> = vec![Vec::new(); n_idx];
    if layout.scrambles > 1 {
        let k = layout.runs_per_sample() as usize;
        let n = layout.samples as usize;
        let mut est = Vec::with_capacity(n_idx);
        for r in 0..layout.scrambles as usize {
            let (m, s) = mean_std(&y[r * n * k..(r + 1) * n * k]);
            let mut sums = Sums::new(layout, m, inverse_scale(s));
            for g in r * n..(r + 1) * n {
                sums.add(&y, g, 1.0);
            }
            sums.finish(&mut est);
            for (v, e) in per_scramble.iter_mut().zip(&est) {
                v.push(*e);
            }
        }
    }
    let t = if layout.scrambles > 1 {
        student_t_quantile(
            0.5 + options.confidence / 2.0,
            (layout.scrambles - 1) as f64,
        )
    } else {
        f64::NAN
    };
    let estimate = |idx: usize| {
        let mut e = IndexEstimate {
            value: point[idx],
            conf: conf[idx],
            scrambles: (layout.scrambles > 1).then(|| {
                let values = per_scramble[idx].clone();
                let r = values.len() as f64;
                let mean = values.iter().sum::<f64>() / r;
                ScrambleInterval {
                    mean,
                    conf: t * sample_std(&values) / r.sqrt(),
                    values,
                }
            }),
        };
        if constant {
            // Shares of a variance that is 0: undefined, not "no influence".
            e.value = f64::NAN;
            e.conf = f64::NAN;
            if let Some(s) = &mut e.scrambles {
                s.mean = f64::NAN;
                s.conf = f64::NAN;
                s.values.fill(f64::NAN);
            }
        }
        e
    };
    let s1 = (0..d).map(estimate).collect();
    let st = (d..2 * d).map(estimate).collect();
    let mut s2 = Vec::with_capacity(n_pairs);
    let mut idx = 2 * d;
    if layout.second_order {
        for i in 0..d {
            for j in i + 1..d {
                s2.push(PairEstimate {
                    i,
                    j,
                    estimate: estimate(idx),
                });
                idx += 1;
            }
        }
    }
    Ok(SobolIndices {
        s1,
        st,
        s2,
        confidence: options.confidence,
        resamples: if options.resamples >= 2 {
            options.resamples
        } else {
            0
        },
        constant,
    })
}

/// Standard deviation with ddof 1 (two-pass); NaN for fewer than two values.
pub(crate) fn sample_std(v: &[f64]) -> f64 {
    let n = v.len() as f64;
    if v.len() < 2 {
        return f64::NAN;
    }
    let mean = v.iter().sum::<f64>() / n;
    (v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1.0)).sqrt()
}

/// `ln Gamma(x)` for `x > 0`, Lanczos (g = 7, 9 terms), about 1e-15 relative.
// The coefficients are the published ones, digit for digit.
#[allow(clippy::excessive_precision)]
fn ln_gamma(x: f64) -> f64 {
    const G: [f64; 9] = [
        0.999_999_999_999_809_93,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_13,
        -176.615_029_162_140_59,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_571_6e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection.
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = G[0];
    let t = x + 7.5;
    for (i, g) in G.iter().enumerate().skip(1) {
        a += g / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// Regularised incomplete beta `I_x(a, b)` by its continued fraction (modified Lentz).
fn inc_beta(x: f64, a: f64, b: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let ln_front = ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln();
    if x > (a + 1.0) / (a + b + 2.0) {
        return 1.0 - inc_beta(1.0 - x, b, a);
    }
    let tiny = 1e-300;
    let mut c = 1.0;
    let mut dd = 1.0 - (a + b) * x / (a + 1.0);
    if dd.abs() < tiny {
        dd = tiny;
    }
    dd = 1.0 / dd;
    let mut f = dd;
    for m in 1..=300 {
        let m = m as f64;
        for num in [
            m * (b - m) * x / ((a + 2.0 * m - 1.0) * (a + 2.0 * m)),
            -(a + m) * (a + b + m) * x / ((a + 2.0 * m) * (a + 2.0 * m + 1.0)),
        ] {
            dd = 1.0 + num * dd;
            if dd.abs() < tiny {
                dd = tiny;
            }
            c = 1.0 + num / c;
            if c.abs() < tiny {
                c = tiny;
            }
            dd = 1.0 / dd;
            f *= dd * c;
        }
        if (dd * c - 1.0).abs() < 1e-16 {
            break;
        }
    }
    ln_front.exp() * f / a
}

/// Quantile of Student's t with `df` degrees of freedom at `p` in [0.5, 1), by bisection on
/// `x = df / (df + t^2)`, where `P(T > t) = I_x(df/2, 1/2) / 2`.
pub fn student_t_quantile(p: f64, df: f64) -> f64 {
    let tail = 1.0 - p;
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if 0.5 * inc_beta(mid, df / 2.0, 0.5) < tail {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let x = 0.5 * (lo + hi);
    (df * (1.0 - x) / x).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn student_t_quantiles_match_tables() {
        // scipy.stats.t.ppf values.
        let cases = [
            (0.975, 1.0, 12.706_204_736_174_694),
            (0.975, 2.0, 4.302_652_729_749_462),
            (0.975, 4.0, 2.776_445_105_197_793_4),
            (0.975, 9.0, 2.262_157_162_798_205),
            (0.975, 30.0, 2.042_272_456_301_237_8),
            (0.95, 4.0, 2.131_846_786_326_649_5),
            (0.95, 30.0, 1.697_260_886_593_957),
        ];
        for (p, df, want) in cases {
            let got = student_t_quantile(p, df);
            assert!(
                ((got - want) / want).abs() < 1e-10,
                "t({p}, {df}) = {got}, want {want}"
            );
        }
    }

    #[test]
    fn layout_places_round_trip() {
        for second_order in [false, true] {
            let l = SaltelliLayout::new(3, 4, second_order, 2).unwrap();
            for run in 0..l.n_runs() {
                let p = l.place(run);
                assert_eq!(l.run_index(&p), Some(run));
                assert_eq!(p.block.to_string().parse::<Block>().unwrap(), p.block);
            }
            assert_eq!(l.place(0).block, Block::A);
            assert_eq!(l.place(1).block, Block::AB(0));
            assert_eq!(l.place(l.runs_per_sample() - 1).block, Block::B);
        }
        let l = SaltelliLayout::new(3, 4, false, 1).unwrap();
        let ba = SaltelliPlace {
            scramble: 0,
            sample: 0,
            block: Block::BA(0),
        };
        assert_eq!(l.run_index(&ba), None);
        assert!("AB_".parse::<Block>().is_err());
        assert!("AB_x".parse::<Block>().is_err());
        assert!("C".parse::<Block>().is_err());
        assert!("AB_+1".parse::<Block>().is_err());
    }
}
