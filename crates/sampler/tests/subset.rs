//! Subset simulation: the pCN kernel against the law it must preserve, the estimator on the
//! analytic limit states (linear, and the maximum of ten linear ones), determinism, resuming and its ends.

use rayon::prelude::*;
use slosh_sampler::analysis::subset::{
    BoxError, Candidate, LimitState, PcnKernel, Status, SubsetError, SubsetResult, SubsetSettings,
    SubsetSimulation, SubsetState, ThresholdEvent,
};
use slosh_sampler::normals::{draw_normals, std_normal_cdf};
use slosh_sampler::{rng_from_seed, run_seed};

// ---------------------------------------------------------------- limit states

/// `Y = sum u_i`: `P(Y >= beta sqrt(n)) = Phi(-beta)` (the event `g = beta sqrt(n) - sum u_i <= 0`).
struct Linear;

impl LimitState for Linear {
    fn evaluate(&mut self, batch: &[Candidate<'_>]) -> Result<Vec<f64>, BoxError> {
        Ok(batch.iter().map(|c| linear(c.u)).collect())
    }
}

fn linear(u: &[f64]) -> f64 {
    u.iter().sum()
}

/// `Y = max_k a_k . u` over 10 orthonormal directions (blocks of `n / 10` coordinates):
/// `P(Y >= b) = 1 - Phi(b)^10`.
struct MaxOfTen;

fn max_of_ten(u: &[f64]) -> f64 {
    let w = u.len() / 10;
    u.chunks(w)
        .take(10)
        .map(|c| c.iter().sum::<f64>() / (w as f64).sqrt())
        .fold(f64::NEG_INFINITY, f64::max)
}

impl LimitState for MaxOfTen {
    fn evaluate(&mut self, batch: &[Candidate<'_>]) -> Result<Vec<f64>, BoxError> {
        Ok(batch.iter().map(|c| max_of_ten(c.u)).collect())
    }
}

/// Evaluates any `g` on a rayon pool of `threads` threads.
struct Parallel<'a> {
    pool: rayon::ThreadPool,
    g: &'a (dyn Fn(&[f64]) -> f64 + Sync),
    evaluated: u64,
}

impl<'a> Parallel<'a> {
    fn new(threads: usize, g: &'a (dyn Fn(&[f64]) -> f64 + Sync)) -> Self {
        Parallel {
            pool: rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap(),
            g,
            evaluated: 0,
        }
    }
}

impl LimitState for Parallel<'_> {
    fn evaluate(&mut self, batch: &[Candidate<'_>]) -> Result<Vec<f64>, BoxError> {
        self.evaluated += batch.len() as u64;
        let g = self.g;
        Ok(self
            .pool
            .install(|| batch.par_iter().with_min_len(1).map(|c| g(c.u)).collect()))
    }
}

fn settings(n: usize, seed: u64) -> SubsetSettings {
    SubsetSettings {
        samples_per_level: n,
        seed,
        ..Default::default()
    }
}

fn sim(threshold: f64, dim: usize, s: SubsetSettings) -> SubsetSimulation {
    SubsetSimulation::new(ThresholdEvent::new(threshold).unwrap(), dim, s).unwrap()
}

// ---------------------------------------------------------------- the kernel alone

fn moments(xs: impl Iterator<Item = f64>) -> (f64, f64, f64) {
    let v: Vec<f64> = xs.collect();
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n;
    let kurt = v.iter().map(|x| (x - m).powi(4)).sum::<f64>() / n / (var * var);
    (m, var, kurt)
}

#[test]
fn pcn_kernel_preserves_the_standard_normal() {
    // 20 000 independent N(0, I) starts in 4 dimensions, 30 steps each, all accepted: the
    // end points are N(0, I) again (mean 0, variance 1, kurtosis 3, no correlation).
    let dim = 4;
    let kernel = PcnKernel::new(0.8).unwrap();
    assert!((kernel.step() - 0.6).abs() < 1e-15);
    let n = 20_000;
    let mut ends = Vec::with_capacity(n);
    let mut next = Vec::new();
    for i in 0..n as u64 {
        let mut rng = rng_from_seed(run_seed(5, i));
        let mut u = Vec::new();
        draw_normals(&mut rng, dim, &mut u);
        for _ in 0..30 {
            kernel.propose(&u, &mut rng, &mut next);
            std::mem::swap(&mut u, &mut next);
        }
        ends.push(u);
    }
    let se = (1.0 / n as f64).sqrt();
    for d in 0..dim {
        let (m, var, kurt) = moments(ends.iter().map(|u| u[d]));
        assert!(m.abs() < 4.0 * se, "dim {d}: mean {m}");
        assert!(
            (var - 1.0).abs() < 4.0 * 2f64.sqrt() * se,
            "dim {d}: var {var}"
        );
        assert!((kurt - 3.0).abs() < 0.15, "dim {d}: kurtosis {kurt}");
    }
    let cross = ends.iter().map(|u| u[0] * u[1]).sum::<f64>() / n as f64;
    assert!(cross.abs() < 4.0 * se, "E[u0 u1] = {cross}");

    // From a point far out, one long chain forgets its start: its time averages are those
    // of N(0, 1).
    let kernel = PcnKernel::new(0.5).unwrap();
    let mut rng = rng_from_seed(9);
    let mut u = vec![6.0; 2];
    let (mut s1, mut s2, mut count) = (0.0, 0.0, 0.0);
    for k in 0..200_000 {
        kernel.propose(&u, &mut rng, &mut next);
        std::mem::swap(&mut u, &mut next);
        if k >= 100 {
            s1 += u[0];
            s2 += u[0] * u[0];
            count += 1.0;
        }
    }
    let (m, var) = (s1 / count, s2 / count - (s1 / count).powi(2));
    // Lag-1 correlation 0.5: the effective sample size is a third of the count.
    let se = (3.0 / count).sqrt();
    assert!(m.abs() < 4.0 * se, "long chain mean {m}");
    assert!((var - 1.0).abs() < 6.0 * se, "long chain var {var}");
}

#[test]
fn pcn_with_rejection_preserves_the_normal_restricted_to_a_set() {
    // Target: N(0, I) on {u_0 >= b} in 3 dimensions. Exact: E[u_0] = phi(b) / Phi(-b),
    // Var u_0 = 1 + b E[u_0] - E[u_0]^2; the other coordinates stay N(0, 1).
    let b = 1.5;
    let tail = std_normal_cdf(-b);
    let phi = (-0.5 * b * b).exp() / (2.0 * std::f64::consts::PI).sqrt();
    let mean = phi / tail;
    let var = 1.0 + b * mean - mean * mean;
    let kernel = PcnKernel::new(0.7).unwrap();
    let n = 20_000;
    let mut next = Vec::new();
    let mut ends = Vec::with_capacity(n);
    let mut accepted = 0u64;
    for i in 0..n as u64 {
        let mut rng = rng_from_seed(run_seed(17, i));
        // Start in the set by rejection, then 20 conditional steps.
        let mut u = Vec::new();
        loop {
            draw_normals(&mut rng, 3, &mut u);
            if u[0] >= b {
                break;
            }
        }
        for _ in 0..20 {
            kernel.propose(&u, &mut rng, &mut next);
            if next[0] >= b {
                std::mem::swap(&mut u, &mut next);
                accepted += 1;
            }
        }
        ends.push(u);
    }
    let (m0, v0, _) = moments(ends.iter().map(|u| u[0]));
    let (m1, v1, _) = moments(ends.iter().map(|u| u[1]));
    let se = (var / n as f64).sqrt();
    assert!((m0 - mean).abs() < 4.0 * se, "E[u0] {m0} vs {mean}");
    assert!((v0 - var).abs() < 0.03, "Var u0 {v0} vs {var}");
    assert!(m1.abs() < 4.0 * (1.0 / n as f64).sqrt(), "E[u1] {m1}");
    assert!((v1 - 1.0).abs() < 0.04, "Var u1 {v1}");
    let rate = accepted as f64 / (20 * n) as f64;
    assert!(rate > 0.2 && rate < 0.9, "acceptance {rate}");
}

// ---------------------------------------------------------------- analytic limit states

struct Repeats {
    mean: f64,
    repeat_cov: f64,
    mean_reported_cov: f64,
    mean_runs: f64,
}

fn repeat(
    threshold: f64,
    dim: usize,
    n: usize,
    repeats: u64,
    g: &mut dyn LimitState,
) -> (Repeats, Vec<SubsetResult>) {
    let results: Vec<SubsetResult> = (0..repeats)
        .map(|r| sim(threshold, dim, settings(n, 1000 + r)).run(g).unwrap())
        .collect();
    let k = results.len() as f64;
    let ps: Vec<f64> = results.iter().map(|r| r.probability).collect();
    let mean = ps.iter().sum::<f64>() / k;
    let sd = (ps.iter().map(|p| (p - mean).powi(2)).sum::<f64>() / (k - 1.0)).sqrt();
    (
        Repeats {
            mean,
            repeat_cov: sd / mean,
            mean_reported_cov: results.iter().map(|r| r.cov).sum::<f64>() / k,
            mean_runs: results.iter().map(|r| r.runs as f64).sum::<f64>() / k,
        },
        results,
    )
}

fn check_repeats(name: &str, exact: f64, r: &Repeats, cov_band: (f64, f64)) {
    let err = r.mean / exact - 1.0;
    eprintln!(
        "{name}: exact {exact:.4e}, mean of 50 {:.4e} ({:+.1} %), repeat c.o.v. {:.3}, mean \
         reported c.o.v. {:.3}, mean runs {:.0}",
        r.mean,
        100.0 * err,
        r.repeat_cov,
        r.mean_reported_cov,
        r.mean_runs
    );
    assert!(err.abs() < 0.15, "{name}: mean off by {:.1} %", 100.0 * err);
    assert!(
        r.repeat_cov > cov_band.0 && r.repeat_cov < cov_band.1,
        "{name}: repeat c.o.v. {} outside {cov_band:?}",
        r.repeat_cov
    );
    // The Au-Beck c.o.v. reads low (by 5-45 % on published problems), but not by more than half,
    // nor high by more than half.
    let ratio = r.mean_reported_cov / r.repeat_cov;
    assert!(
        ratio > 0.5 && ratio < 1.5,
        "{name}: reported / repeat c.o.v. = {ratio}"
    );
}

#[test]
fn linear_limit_state_at_1e_4_and_1e_6_in_100_dimensions() {
    let n = 100;
    for (beta, band) in [(3.7190, (0.15, 0.5)), (4.7534, (0.25, 0.8))] {
        let exact = std_normal_cdf(-beta);
        let (r, results) = repeat(beta * (n as f64).sqrt(), n, 1000, 50, &mut Linear);
        check_repeats(&format!("linear beta {beta}"), exact, &r, band);
        let one = &results[0];
        // Plain Monte Carlo at this c.o.v. would need (1 - P) / (P cov^2) runs.
        let mc = (1.0 - one.probability) / (one.probability * one.cov * one.cov);
        assert_eq!(one.mc_equivalent_runs, mc);
        assert!(one.mc_equivalent_runs > 10.0 * one.runs as f64);
        // Runs: N, then N - N_c for each further level; all labelled.
        let levels = one.levels.len() as u64;
        assert_eq!(one.runs, 1000 + (levels - 1) * 900);
        assert_eq!(one.samples.len() as u64, one.runs);
        // Every failing sample has |u| >= beta (Cauchy-Schwarz), and a typical one
        // |u| = sqrt(beta^2 + n - 1) (the 99 directions along the limit state stay N(0, 1)):
        // the design point is in the event, and the closest found.
        let d = &one.design_point;
        assert!(d.y >= beta * 10.0 && linear(&d.u) == d.y);
        let typical = (beta * beta + 99.0).sqrt();
        assert!(
            d.u_norm >= beta - 1e-12 && d.u_norm < typical - 0.5,
            "{}",
            d.u_norm
        );
        assert_eq!(one.samples[d.sample as usize].y, d.y);
        // The tail curve follows Phi(-y / sqrt(n)) within its own band across the levels.
        for pt in one.tail.iter().step_by(97) {
            let want = std_normal_cdf(-pt.y / 10.0);
            assert!(
                (pt.probability / want - 1.0).abs() < 4.0 * pt.cov + 0.05,
                "tail at {}: {} vs {want} (cov {})",
                pt.y,
                pt.probability,
                pt.cov
            );
        }
        assert!(
            one.tail
                .windows(2)
                .all(|w| w[1].y >= w[0].y && w[1].probability <= w[0].probability)
        );
    }
}

#[test]
fn maximum_of_ten_linear_limit_states() {
    // 1 - Phi(b)^10 with b = 4.2649 (Phi(-b) = 1e-5): about 1e-4.
    let b = 4.2649;
    let exact = 1.0 - (1.0 - std_normal_cdf(-b)).powi(10);
    let (r, results) = repeat(b, 100, 1000, 50, &mut MaxOfTen);
    check_repeats("max of 10 linear", exact, &r, (0.15, 0.6));
    // The design points are spread over the ten failure regions, one per repeat.
    let mut regions: Vec<usize> = results
        .iter()
        .map(|res| {
            let u = &res.design_point.u;
            (0..10)
                .max_by(|&a, &c| {
                    let s = |k: usize| u[10 * k..10 * k + 10].iter().sum::<f64>();
                    s(a).total_cmp(&s(c))
                })
                .unwrap()
        })
        .collect();
    regions.sort();
    regions.dedup();
    assert!(
        regions.len() >= 5,
        "design points in {} regions",
        regions.len()
    );
}

// ---------------------------------------------------------------- determinism

#[test]
fn any_thread_count_gives_identical_bits() {
    let g: &(dyn Fn(&[f64]) -> f64 + Sync) = &max_of_ten;
    let s = settings(500, 77);
    let one = sim(3.8, 100, s).run(&mut Parallel::new(1, g)).unwrap();
    let four = sim(3.8, 100, s).run(&mut Parallel::new(4, g)).unwrap();
    assert_eq!(one, four);
    assert_eq!(one.probability.to_bits(), four.probability.to_bits());
    assert_eq!(one.cov.to_bits(), four.cov.to_bits());
    // ... and the serial evaluator.
    assert_eq!(one, sim(3.8, 100, s).run(&mut MaxOfTen).unwrap());
    // Another seed gives another estimate.
    let other = sim(3.8, 100, settings(500, 78)).run(&mut MaxOfTen).unwrap();
    assert_ne!(one.probability, other.probability);
}

#[test]
fn stop_after_any_level_and_resume_gives_the_identical_result() {
    let g: &(dyn Fn(&[f64]) -> f64 + Sync) = &linear;
    let simulation = sim(4.2649 * 10.0, 100, settings(400, 3));
    // Uninterrupted, saving the state after every level as a study would.
    let mut saved: Vec<String> = Vec::new();
    let mut state = simulation.start();
    let mut ls = Parallel::new(2, g);
    let whole = loop {
        if let Status::Converged(r) = simulation.status(&state).unwrap() {
            break *r;
        }
        let report = simulation.step(&mut state, &mut ls).unwrap();
        assert_eq!(report.summary.level as usize + 1, state.levels_completed());
        assert!(
            report
                .samples
                .iter()
                .all(|l| l.level == report.summary.level)
        );
        saved.push(serde_json::to_string(&state).unwrap());
    };
    assert!(whole.levels.len() >= 4, "{} levels", whole.levels.len());
    assert_eq!(saved.len(), whole.levels.len());
    for (k, json) in saved.iter().enumerate() {
        // A fresh process: the simulation rebuilt from the settings, the state loaded.
        let simulation = sim(4.2649 * 10.0, 100, settings(400, 3));
        let mut state: SubsetState = serde_json::from_str(json).unwrap();
        assert_eq!(state.levels_completed(), k + 1);
        let mut ls = Parallel::new(3, g);
        let done_before = state.runs();
        let resumed = loop {
            if let Status::Converged(r) = simulation.status(&state).unwrap() {
                break *r;
            }
            simulation.step(&mut state, &mut ls).unwrap();
        };
        assert_eq!(resumed, whole, "resumed after level {k}");
        assert_eq!(ls.evaluated, whole.runs - done_before);
    }
    // A converged state has nothing left to run.
    let mut last: SubsetState = serde_json::from_str(saved.last().unwrap()).unwrap();
    assert!(matches!(
        simulation.step(&mut last, &mut Linear),
        Err(SubsetError::Finished)
    ));
    // A state does not resume a simulation with other settings.
    let first: SubsetState = serde_json::from_str(&saved[0]).unwrap();
    let e = sim(4.2649 * 10.0, 100, settings(400, 4))
        .status(&first)
        .unwrap_err();
    assert!(
        matches!(e, SubsetError::StateMismatch { what: "seed" }),
        "{e}"
    );
}

#[test]
fn level_zero_is_the_run_streams_and_chains_have_the_labels_of_their_place() {
    // Support {u_0 >= -1}: level-0 samples are the first draws of each run stream inside
    // it; nothing outside it is evaluated. Y = u_1 is independent of the support, so
    // P(Y >= 3 | support) = Phi(-3).
    struct Supported {
        seen: Vec<(u64, u32, u32, u32, Vec<f64>)>,
    }
    impl LimitState for Supported {
        fn evaluate(&mut self, batch: &[Candidate<'_>]) -> Result<Vec<f64>, BoxError> {
            for c in batch {
                assert!(
                    c.u[0] >= -1.0,
                    "sample {} evaluated outside the support",
                    c.sample
                );
                self.seen
                    .push((c.sample, c.level, c.chain, c.step, c.u.to_vec()));
            }
            Ok(batch.iter().map(|c| c.u[1]).collect())
        }
        fn in_support(&mut self, u: &[f64]) -> Result<bool, BoxError> {
            Ok(u[0] >= -1.0)
        }
    }
    let mut ls = Supported { seen: Vec::new() };
    let n = 1000;
    let result = sim(3.0, 3, settings(n, 21)).run(&mut ls).unwrap();
    for (sample, level, chain, step, u) in ls.seen.iter().take(50) {
        assert_eq!((*level, *chain as u64, *step), (0, *sample, 0));
        let mut rng = rng_from_seed(run_seed(21, *sample));
        let mut want = Vec::new();
        loop {
            draw_normals(&mut rng, 3, &mut want);
            if want[0] >= -1.0 {
                break;
            }
        }
        assert_eq!(u, &want, "level-0 sample {sample}");
    }
    let exact = std_normal_cdf(-3.0);
    assert!(
        (result.probability / exact - 1.0).abs() < 4.0 * result.cov,
        "{} vs {exact} (cov {})",
        result.probability,
        result.cov
    );
    // Ids are consecutive, labels match what the evaluator saw, chain steps run 1..=9 on
    // 100 chains, and proposals outside the support were rejected without a run.
    let ids: Vec<u64> = ls.seen.iter().map(|s| s.0).collect();
    assert_eq!(ids, (0..result.runs).collect::<Vec<_>>());
    for (label, seen) in result.samples.iter().zip(&ls.seen) {
        assert_eq!(
            (label.sample, label.level, label.chain, label.step),
            (seen.0, seen.1, seen.2, seen.3)
        );
        if label.level > 0 {
            assert!((1..10).contains(&label.step) && label.chain < 100);
        }
    }
    let chain_levels = &result.levels[1..];
    assert!(chain_levels.iter().any(|l| l.runs < (n - 100) as u64));
    for l in chain_levels {
        let a = l.acceptance.unwrap();
        assert!(a > 0.0 && a < 1.0 && l.rho.unwrap() > 0.0 && l.rho.unwrap() < 1.0);
    }
    // A label is accepted iff its value is at or above the previous level's threshold.
    for label in result.samples.iter().filter(|l| l.level > 0) {
        let b = result.levels[label.level as usize - 1].threshold;
        assert_eq!(label.accepted, label.y >= b);
    }
}

// ---------------------------------------------------------------- ends and bad input

#[test]
fn a_threshold_the_metric_cannot_reach_stalls_with_a_clear_error() {
    // A metric that saturates at 3: a threshold of 5 is never reached.
    let mut saturating = Parallel::new(1, &|u: &[f64]| linear(u).min(3.0));
    let e = sim(5.0, 4, settings(500, 1))
        .run(&mut saturating)
        .unwrap_err();
    match &e {
        SubsetError::Stalled {
            level,
            reached,
            largest,
            ..
        } => {
            assert_eq!(*reached, 3.0);
            assert_eq!(*largest, 3.0);
            assert!(*level >= 1 && *level < 6, "stalled at level {level}");
        }
        other => panic!("{other}"),
    }
    assert!(
        e.to_string()
            .starts_with("the metric cannot be driven to the threshold 5"),
        "{e}"
    );
    assert!(saturating.evaluated < 6 * 500);
    // A metric that does not vary is reported after level 0.
    let mut constant = Parallel::new(1, &|_: &[f64]| 0.0);
    let e = sim(1.0, 4, settings(500, 1))
        .run(&mut constant)
        .unwrap_err();
    assert!(matches!(e, SubsetError::Stalled { level: 0, .. }), "{e}");
    assert_eq!(constant.evaluated, 500);
    // Too few levels for the probability: the level limit, with how far it got.
    let e = SubsetSimulation::new(
        ThresholdEvent::new(4.7534 * 10.0).unwrap(),
        100,
        SubsetSettings {
            max_levels: 3,
            ..settings(500, 1)
        },
    )
    .unwrap()
    .run(&mut Linear)
    .unwrap_err();
    match e {
        SubsetError::LevelLimit {
            levels,
            probability,
            ..
        } => {
            assert_eq!(levels, 3);
            // The tail curve at the last threshold: p0^2 of the levels before it, times the
            // share of the last level's samples at or above it (p0 or a little more).
            assert!((1e-3..1.2e-3).contains(&probability), "{probability}");
        }
        other => panic!("{other}"),
    }
}

#[test]
fn settings_are_validated() {
    let event = ThresholdEvent::new(1.0).unwrap();
    for p0 in [0.0, -0.1, 0.51, 1.0, f64::NAN] {
        let e = SubsetSimulation::new(
            event,
            3,
            SubsetSettings {
                p0,
                ..Default::default()
            },
        )
        .unwrap_err();
        assert!(
            e.to_string()
                .starts_with(&format!("design.p0 = {p0}: expected")),
            "{e}"
        );
    }
    for p0 in [0.5, 0.1, 0.01] {
        let s = SubsetSettings {
            p0,
            ..Default::default()
        };
        assert!(SubsetSimulation::new(event, 3, s).is_ok());
    }
    let too_few = SubsetSettings {
        samples_per_level: 4,
        ..Default::default()
    };
    assert!(matches!(
        SubsetSimulation::new(event, 3, too_few),
        Err(SubsetError::InvalidSetting {
            key: "design.samples_per_level",
            ..
        })
    ));
    let no_levels = SubsetSettings {
        max_levels: 0,
        ..Default::default()
    };
    assert!(SubsetSimulation::new(event, 3, no_levels).is_err());
    assert!(SubsetSimulation::new(event, 0, SubsetSettings::default()).is_err());
    assert!(ThresholdEvent::new(f64::NAN).is_err());
    assert!(ThresholdEvent::new(f64::INFINITY).is_err());
    assert!(PcnKernel::new(1.0).is_err() && PcnKernel::new(-0.1).is_err());
    let d = SubsetSettings::default();
    assert_eq!((d.samples_per_level, d.p0, d.max_levels), (2000, 0.1, 12));
}

#[test]
fn an_evaluator_that_misbehaves_is_an_error_and_leaves_the_state_as_it_was() {
    struct Bad(usize);
    impl LimitState for Bad {
        fn evaluate(&mut self, batch: &[Candidate<'_>]) -> Result<Vec<f64>, BoxError> {
            match self.0 {
                0 => Ok(vec![0.0; batch.len() - 1]),
                1 => Ok(batch
                    .iter()
                    .map(|c| if c.sample == 7 { f64::NAN } else { 0.0 })
                    .collect()),
                _ => Err("the solver diverged".into()),
            }
        }
    }
    let simulation = sim(1.0, 2, settings(100, 0));
    let mut state = simulation.start();
    let fresh = state.clone();
    let e = simulation.step(&mut state, &mut Bad(0)).unwrap_err();
    assert!(
        matches!(
            e,
            SubsetError::BatchLength {
                expected: 100,
                got: 99
            }
        ),
        "{e}"
    );
    let e = simulation.step(&mut state, &mut Bad(1)).unwrap_err();
    assert!(matches!(e, SubsetError::NotANumber { sample: 7 }), "{e}");
    let e = simulation.step(&mut state, &mut Bad(2)).unwrap_err();
    assert_eq!(
        e.to_string(),
        "evaluating the limit state: the solver diverged"
    );
    assert_eq!(state, fresh);
    // A support nothing is drawn in.
    struct Nowhere;
    impl LimitState for Nowhere {
        fn evaluate(&mut self, b: &[Candidate<'_>]) -> Result<Vec<f64>, BoxError> {
            Ok(vec![0.0; b.len()])
        }
        fn in_support(&mut self, _: &[f64]) -> Result<bool, BoxError> {
            Ok(false)
        }
    }
    let e = simulation.step(&mut state, &mut Nowhere).unwrap_err();
    assert!(
        matches!(
            e,
            SubsetError::NoSupport {
                sample: 0,
                draws: 1000
            }
        ),
        "{e}"
    );
}

// ---------------------------------------------------------------- on real speed profiles

/// `Y` = the top speed of the winding road's random profile at COV 0.1 with a floor at 75 %
/// of the mean (which binds in a few per cent of the draws): subset simulation through the
/// standard-normal map, with the floor as the support, agrees with plain Monte Carlo, which
/// redraws.
#[test]
fn subset_on_speed_profiles_agrees_with_monte_carlo() {
    use slosh_sampler::normals::NormalInputs;
    use slosh_sampler::{InputBuffers, ManeuverKind, ManeuverSpec};

    let mut spec = ManeuverSpec::new(ManeuverKind::WindingRoad);
    spec.set_param("speed_cov", 0.1).unwrap();
    spec.set_param("v_min_fraction", 0.75).unwrap();
    let maneuver = spec.build().unwrap();
    let inputs = NormalInputs::new(&spec, std::path::Path::new("."), &[]).unwrap();
    let dt = 0.05;
    let top = |buf: &InputBuffers| buf.v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let threshold = 1.33 * 30.64 / 3.6;

    // Plain Monte Carlo, with its redraws.
    let mc_runs = 40_000u64;
    let mut buf = InputBuffers::default();
    let hits = (0..mc_runs)
        .filter(|&run| {
            maneuver
                .generate(dt, &mut rng_from_seed(run_seed(99, run)), &mut buf)
                .unwrap();
            top(&buf) >= threshold
        })
        .count();
    let p_mc = hits as f64 / mc_runs as f64;
    let se_mc = (p_mc * (1.0 - p_mc) / mc_runs as f64).sqrt();

    struct Profiles<'a> {
        inputs: &'a NormalInputs,
        outside: u64,
    }
    impl LimitState for Profiles<'_> {
        fn evaluate(&mut self, batch: &[Candidate<'_>]) -> Result<Vec<f64>, BoxError> {
            let mut buf = InputBuffers::default();
            batch
                .iter()
                .map(|c| {
                    self.inputs.generate(c.u, 0.05, &mut buf)?;
                    Ok(buf.v.iter().copied().fold(f64::NEG_INFINITY, f64::max))
                })
                .collect()
        }
        fn in_support(&mut self, u: &[f64]) -> Result<bool, BoxError> {
            let inside = self.inputs.in_support(u)?;
            self.outside += u64::from(!inside);
            Ok(inside)
        }
    }
    let mut ls = Profiles {
        inputs: &inputs,
        outside: 0,
    };
    let seeds = 5;
    let results: Vec<SubsetResult> = (0..seeds)
        .map(|seed| {
            sim(threshold, inputs.len(), settings(1000, seed))
                .run(&mut ls)
                .unwrap()
        })
        .collect();
    let p_ss = results.iter().map(|r| r.probability).sum::<f64>() / seeds as f64;
    let cov_ss = results.iter().map(|r| r.cov).sum::<f64>() / seeds as f64 / (seeds as f64).sqrt();
    let runs_ss: u64 = results.iter().map(|r| r.runs).sum();
    eprintln!(
        "top speed >= {threshold:.3} m/s: Monte Carlo {p_mc:.3e} +- {se_mc:.1e} ({mc_runs} runs), \
         subset {p_ss:.3e} (c.o.v. of the mean {cov_ss:.3}, {runs_ss} runs over {seeds} seeds); \
         {} draws and steps outside the support",
        ls.outside
    );
    assert!(
        p_mc > 1e-3 && p_mc < 3e-2,
        "choose another threshold: {p_mc}"
    );
    assert!(ls.outside > 0, "the floor never bound");
    let band = 3.0 * ((cov_ss * p_ss).powi(2) + se_mc * se_mc).sqrt();
    assert!((p_ss - p_mc).abs() < band, "{p_ss} vs {p_mc} (band {band})");
}
