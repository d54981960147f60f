//! Rare-event studies: `[design] method = "subset"`, the probability `P(Y >= y*)` of a run
//! metric `Y` exceeding a threshold, by subset simulation
//! ([`slosh_sampler::analysis::subset`]) over the run's random inputs written as standard
//! normals ([`slosh_sampler::normals`]).
//!
//! # Execution
//!
//! A level at a time: the engine proposes a batch of `u` (level 0 at once, then one batch
//! per chain step), and the batch's runs are computed across the worker threads, each with
//! its own [`Worker`] (plant and input buffers reused while the plant does not change), 8
//! consecutive runs at a time in SIMD lanes when the study has no factors
//! ([`Worker::run_normals_batch`]). A
//! run's value depends on its `u` alone and the engine decides everything from the seed and
//! the values, so the result is the same bits for any thread count.
//!
//! # Files
//!
//! * `runs/part-NNNNNN.parquet`: one part per level (part `j` = level `j`), one row per
//!   evaluated run, with the usual columns and then `level`, `chain`, `step`, `accepted`
//!   ([`crate::results::SUBSET_COLUMNS`]). `run` is the engine's sample id (level 0 holds
//!   `0..N`, chain runs follow in the order proposed), `cell` the same, `replicate` 0, and
//!   `seed` the run stream of a level-0 run (`run_seed(seed, run)`, as for Monte-Carlo run
//!   `run`), 0 for a chain run (its `u` comes from its chain, not from a stream of its own).
//!   Chain proposals outside the support (a speed profile under `v_min`) are rejected
//!   without a run and appear nowhere.
//! * [`STATE_FILE`]: the engine's state after the last completed level (every `f64` as its
//!   bit pattern), written atomically (temporary file, fsync, rename) after that level's
//!   part. `slosh run --resume` reloads it and goes on from the next level; a part of a level
//!   whose state was not saved is dropped and computed again, to the same bits.
//! * [`RESULT_FILE`]: the estimate (see [`result_json`]); [`FIGURE_FILE`]: the tail curve.
//!
//! A run that fails numerically stops the study (exit code 1, with the run named): its
//! value is unknown, and counting it either way would bias the estimate.
//!
//! # Ends
//!
//! * converged: `rare_event.json` with `"status": "converged"`, exit code 0;
//! * the threshold is not reached ([`SubsetError::Stalled`]: the metric saturates below it;
//!   [`SubsetError::LevelLimit`]: `design.max_levels` levels were not enough): reported after
//!   the level that shows it, with exit code 2 (the study asks for something its metric or
//!   its level limit cannot give), the runs so far kept, and `rare_event.json` written with
//!   `"status": "stalled"` or `"level_limit"`, the highest threshold reached, its probability
//!   and the tail curve up to it, without a `probability`;
//! * interrupted (Ctrl-C, checked between levels): exit code 130, resume with `--resume`.

use crate::error::UsageError;
use crate::exec::{NormalsRun, RunOptions, Worker, catch_panic};
use crate::lock::{Writer, WriterLock};
use crate::manifest::Manifest;
use crate::stats::Z95;

use crate::results::{self, ChunkBuilder, RunMetricsRow, RunRecord, SubsetPlace};
use crate::shard::Shard;
use crate::study::{Study, SubsetSpec};
use anyhow::{Context, Result, bail};
use rayon::prelude::*;
use serde_json::json;
use slosh_core::batch::LANES;
use slosh_sampler::analysis::subset::{
    BoxError, Candidate, LimitState, MAX_SUPPORT_DRAWS, Status, SubsetError, SubsetResult,
    SubsetSimulation, SubsetState, ThresholdEvent,
};
use slosh_sampler::normals::{NormalInputs, draw_normals};
use slosh_sampler::{rng_from_seed, run_seed};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// The engine's state after the last completed level, in a results directory.
pub const STATE_FILE: &str = crate::results::SUBSET_STATE_FILE;
/// The estimate, in a results directory.
pub const RESULT_FILE: &str = "rare_event.json";
/// The figure of the tail curve `P(Y >= y)`, in a results directory.
pub const FIGURE_FILE: &str = "rare_event.png";
/// How a rare-event study ended.
#[derive(Debug, Clone)]
pub enum Ending {
    /// The threshold was reached: the estimate.
    Converged(Box<SubsetResult>),
    /// The threshold was not reached (stalled or level limit): the engine's message.
    NotReached(String),
    /// Stopped by Ctrl-C between levels.
    Interrupted,
}

/// What a call of [`run_subset`] did.
#[derive(Debug, Clone)]
pub struct RareEventReport {
    /// How it ended.
    pub ending: Ending,
    /// Levels completed (over every call).
    pub levels: usize,
    /// Runs evaluated (over every call).
    pub runs: u64,
    /// Runs computed by this call.
    pub computed: u64,
    /// Wall time of this call.
    pub elapsed: Duration,
    /// Worker threads used.
    pub threads: usize,
}

/// The saved state of a results directory: the study's fingerprint and the engine's state.
#[derive(serde::Serialize, serde::Deserialize)]
struct SavedState {
    fingerprint: String,
    state: SubsetState,
}

/// The engine for `study` and its input layout. An error (exit code 2) for a study that is
/// not a subset study or has no random input.
pub fn simulation(study: &Study) -> Result<(&SubsetSpec, NormalInputs, SubsetSimulation)> {
    let spec = study.subset.as_ref().ok_or_else(|| {
        UsageError(format!(
            "{}: design.method is not \"subset\"",
            study.path.display()
        ))
    })?;
    let file = study.path.display();
    let inputs = study
        .normal_inputs()
        .map_err(|e| UsageError(format!("{file}: {e}")))?;
    let event =
        ThresholdEvent::new(spec.threshold).map_err(|e| UsageError(format!("{file}: {e}")))?;
    let sim = SubsetSimulation::new(event, inputs.len(), spec.settings)
        .map_err(|e| UsageError(format!("{file}: {e}")))?;
    Ok((spec, inputs, sim))
}

/// Runs (or resumes) a subset study into `opts.out`, under the results folder's lock and
/// with the same checks of an existing folder as any study (see [`crate::exec::run_study`]).
pub fn run_subset(study: &Study, opts: &RunOptions, stop: &AtomicBool) -> Result<RareEventReport> {
    let started = Instant::now();
    if opts.shard != Shard::ALL {
        bail!(UsageError(format!(
            "--shard {}: a subset study runs a level at a time and is not sharded; run it \
             whole (with --threads)",
            opts.shard
        )));
    }
    let (spec, inputs, sim) = simulation(study)?;
    let out = &opts.out;
    crate::exec::prepare_out_dir(study, out, opts.resume)?;
    let mut lock = WriterLock::acquire(out, Writer::Whole)?;
    crate::exec::check_resumable(study, out)?;
    let fingerprint = study.fingerprint();
    crate::exec::check_parts_belong(out, &crate::exec::PartRules::of_study(study)?)?;
    results::create_runs_dir(out)?;
    lock.sign(Writer::Whole, &format!("run {}", study.path.display()));
    let threads = opts.threads.unwrap_or_else(|| {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    });
    let mut manifest = Manifest::new(study, Shard::ALL, threads);
    manifest.write(out)?;

    let mut state = load_state(out, &fingerprint, &sim)?;
    // Parts of levels whose state was not saved (a kill between the two writes) are
    // computed again.
    results::remove_stale_parts(out, |_| true)?;
    for c in results::completed_chunks(out)? {
        if c >= state.levels_completed() as u64 {
            let part = results::part_path(out, c);
            std::fs::remove_file(&part).with_context(|| format!("removing {}", part.display()))?;
        }
    }

    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("starting the worker threads")?;
    let workers: Vec<Mutex<Worker<'_>>> = (0..threads)
        .map(|_| Mutex::new(Worker::new(study)))
        .collect();
    let mut evaluator = Evaluator {
        study,
        inputs: &inputs,
        pool: &pool,
        workers: &workers,
        metric: &spec.metric,
        seed: study.seed,
        records: Vec::new(),
    };
    let factor_names = study.factor_names();
    let mut computed = 0u64;
    let ending = loop {
        match sim.status(&state) {
            Ok(Status::Converged(result)) => break Ending::Converged(result),
            Ok(Status::Running) => {}
            Err(e @ (SubsetError::Stalled { .. } | SubsetError::LevelLimit { .. })) => {
                break Ending::NotReached(e.to_string());
            }
            Err(e) => return Err(e).context(format!("{}", out.display())),
        }
        if stop.load(Ordering::SeqCst) {
            break Ending::Interrupted;
        }
        evaluator.records.clear();
        let report = sim
            .step(&mut state, &mut evaluator)
            .map_err(|e| anyhow::anyhow!("level {}: {e}", state.levels_completed()))?;
        let level = report.summary.level;
        let records = std::mem::take(&mut evaluator.records);
        anyhow::ensure!(
            records.len() == report.samples.len()
                && records
                    .iter()
                    .zip(&report.samples)
                    .all(|(r, l)| r.run == l.sample),
            "level {level}: the runs computed do not match the samples the engine kept"
        );
        let mut chunk = ChunkBuilder::new(&factor_names, records.len()).with_subset_columns();
        for (r, l) in records.iter().zip(&report.samples) {
            chunk.push_subset(
                r,
                SubsetPlace {
                    level: l.level,
                    chain: l.chain,
                    step: l.step,
                    accepted: l.accepted,
                },
            );
        }
        results::write_part(out, level as u64, &chunk, &fingerprint)?;
        save_state(out, &fingerprint, &state)?;
        computed += records.len() as u64;
        if opts.progress {
            let s = &report.summary;
            eprintln!(
                "level {level}: threshold {:.6}, {} runs{}",
                s.threshold,
                s.runs,
                s.acceptance
                    .map(|a| format!(", acceptance {a:.3}, gamma {:.2}", s.gamma))
                    .unwrap_or_default()
            );
        }
    };

    match &ending {
        Ending::Converged(result) => {
            let text = serde_json::to_string_pretty(&result_json(study, &inputs, out, result))?;
            crate::atomic::write_bytes(&out.join(RESULT_FILE), (text + "\n").as_bytes())?;
            crate::plot::tail::draw_tail(
                &out.join(FIGURE_FILE),
                &format!(
                    "{}: P({} >= y) by subset simulation",
                    study.name, spec.metric
                ),
                &spec.metric,
                &result.tail,
                spec.threshold,
            )?;
        }
        Ending::NotReached(message) => {
            let tail = sim.tail(&state);
            let (status, reached, probability) = match sim.status(&state) {
                Err(SubsetError::Stalled {
                    reached,
                    probability,
                    ..
                }) => ("stalled", reached, probability),
                Err(SubsetError::LevelLimit {
                    reached,
                    probability,
                    ..
                }) => ("level_limit", reached, probability),
                _ => unreachable!("the state ended without reaching the threshold"),
            };
            let v = json!({
                "study": study.name,
                "status": status,
                "message": message,
                "metric": spec.metric,
                "threshold": spec.threshold,
                "reached": reached,
                "reached_probability": probability,
                "levels_completed": state.levels_completed(),
                "runs": state.runs(),
                "samples_per_level": spec.settings.samples_per_level,
                "p0": spec.settings.p0,
                "seed": study.seed,
                "tail": tail,
            });
            crate::atomic::write_bytes(
                &out.join(RESULT_FILE),
                (serde_json::to_string_pretty(&v)? + "\n").as_bytes(),
            )?;
            if tail.len() > 1 {
                crate::plot::tail::draw_tail(
                    &out.join(FIGURE_FILE),
                    &format!(
                        "{}: P({} >= y), threshold not reached",
                        study.name, spec.metric
                    ),
                    &spec.metric,
                    &tail,
                    spec.threshold,
                )?;
            }
        }
        Ending::Interrupted => {}
    }
    let elapsed = started.elapsed();
    manifest.runs = state.runs();
    manifest.cells = state.runs();
    manifest.chunks = state.levels_completed() as u64;
    manifest.finish(elapsed, computed, matches!(ending, Ending::Interrupted));
    manifest.write(out)?;
    Ok(RareEventReport {
        levels: state.levels_completed(),
        runs: state.runs(),
        ending,
        computed,
        elapsed,
        threads,
    })
}

/// The order in which `batch`'s candidates fill the SIMD lanes: as given in a study without
/// factors (every run lasts about as long), and by the length of the run's manoeuvre
/// otherwise ([`slosh_sampler::ManeuverSpec::length_key`]; a factor such as the mean speed
/// makes runs of different lengths, and the lanes of a batch step together only as far as
/// its shortest run). Which runs share a batch changes no run's results.
fn lane_order(
    study: &Study,
    inputs: &NormalInputs,
    batch: &[Candidate<'_>],
    pool: &rayon::ThreadPool,
) -> Vec<usize> {
    if inputs.factor_names().is_empty() {
        return (0..batch.len()).collect();
    }
    let length = |c: &Candidate<'_>| {
        study
            .config_for(&inputs.factor_values(c.u))
            .map_or(f64::INFINITY, |config| config.maneuver.length_key())
    };
    let mut keyed: Vec<(f64, usize)> = pool.install(|| {
        batch
            .par_iter()
            .enumerate()
            .map(|(k, c)| (length(c), k))
            .collect()
    });
    keyed.sort_by(|(ka, a), (kb, b)| ka.total_cmp(kb).then(a.cmp(b)));
    keyed.into_iter().map(|(_, k)| k).collect()
}

/// The limit state of a study: runs computed across the pool, `Y` read from their metrics.
struct Evaluator<'a, 's> {
    study: &'s Study,
    inputs: &'a NormalInputs,
    pool: &'a rayon::ThreadPool,
    workers: &'a [Mutex<Worker<'s>>],
    metric: &'a str,
    seed: u64,
    /// The runs of the level in progress, in the order evaluated (sample id order).
    records: Vec<RunRecord>,
}

impl LimitState for Evaluator<'_, '_> {
    fn evaluate(&mut self, batch: &[Candidate<'_>]) -> Result<Vec<f64>, BoxError> {
        let (study, inputs, workers) = (self.study, self.inputs, self.workers);
        let order = lane_order(study, inputs, batch, self.pool);
        // Runs of 8 candidates of similar lengths share a worker and its SIMD lanes.
        let computed: Vec<NormalsRun> = self.pool.install(|| {
            order
                .par_chunks(LANES)
                .map(|chunk| {
                    let thread = rayon::current_thread_index().expect("called on the pool");
                    let mut worker = workers[thread]
                        .lock()
                        .unwrap_or_else(|poisoned| poisoned.into_inner());
                    let us: Vec<&[f64]> = chunk.iter().map(|&k| batch[k].u).collect();
                    worker.run_normals_batch(inputs, &us)
                })
                .collect::<Vec<_>>()
                .into_iter()
                .flatten()
                .collect()
        });
        // Back in the candidates' order.
        let mut outcomes: Vec<Option<NormalsRun>> = vec![None; batch.len()];
        for (&k, outcome) in order.iter().zip(computed) {
            outcomes[k] = Some(outcome);
        }
        let outcomes = outcomes
            .into_iter()
            .map(|o| o.expect("every candidate run"));
        let mut ys = Vec::with_capacity(batch.len());
        for (c, (factors, outcome)) in batch.iter().zip(outcomes) {
            match &outcome {
                Ok(m) => ys.push(metric_value(self.metric, m)),
                Err(e) => {
                    return Err(format!(
                        "run {} (level {}, chain {}, step {}) failed: {e}",
                        c.sample, c.level, c.chain, c.step
                    )
                    .into());
                }
            }
            self.records.push(RunRecord {
                run: c.sample,
                cell: c.sample,
                replicate: 0,
                seed: if c.level == 0 {
                    run_seed(self.seed, c.sample)
                } else {
                    0
                },
                factors: study.recorded(&factors),
                place: None,
                outcome,
                fills: Vec::new(),
            });
        }
        Ok(ys)
    }

    fn in_support(&mut self, u: &[f64]) -> Result<bool, BoxError> {
        let inputs = self.inputs;
        catch_panic(|| inputs.in_support(u).map_err(|e| e.to_string())).map_err(Into::into)
    }
}

/// The value of a metric column (one of [`crate::metrics::subset_metrics`]) in a run's row.
pub fn metric_value(metric: &str, m: &RunMetricsRow) -> f64 {
    crate::metrics::run_metric(metric, m)
        .and_then(|v| v.as_f64())
        .unwrap_or_else(|| unreachable!("the study checked the metric {metric:?}"))
}

fn state_path(dir: &Path) -> PathBuf {
    dir.join(STATE_FILE)
}

fn load_state(dir: &Path, fingerprint: &str, sim: &SubsetSimulation) -> Result<SubsetState> {
    let path = state_path(dir);
    if !path.is_file() {
        return Ok(sim.start());
    }
    let text =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    let saved: SavedState = serde_json::from_str(&text).map_err(|e| {
        UsageError(format!(
            "{}: not a saved subset simulation ({e}); it was edited or written by something \
             else: remove the folder or choose another --out",
            path.display()
        ))
    })?;
    crate::study::fingerprint::check_format(&saved.fingerprint, path.display())?;
    if saved.fingerprint != fingerprint {
        bail!(UsageError(format!(
            "{} belongs to another study: choose another --out",
            path.display()
        )));
    }
    // The engine checks that the state is its own (settings, dimension).
    if let Err(e @ SubsetError::StateMismatch { .. }) = sim.status(&saved.state) {
        bail!(UsageError(format!("{}: {e}", path.display())));
    }
    Ok(saved.state)
}

fn save_state(dir: &Path, fingerprint: &str, state: &SubsetState) -> Result<()> {
    let saved = SavedState {
        fingerprint: fingerprint.to_string(),
        state: state.clone(),
    };
    crate::atomic::write_bytes(&state_path(dir), serde_json::to_string(&saved)?.as_bytes())
}

/// A path as a shell word (quoted when it holds anything but plain characters).
fn shell_word(p: &Path) -> String {
    let s = p.display().to_string();
    if s.chars()
        .all(|c| c.is_ascii_alphanumeric() || "/._-+:,=".contains(c))
    {
        s
    } else {
        format!("'{}'", s.replace('\'', r"'\''"))
    }
}

/// The `slosh simulate` command that reruns sample `run` of a subset study whose results are
/// in `dir`, writing its history and figure into `dir`.
pub fn simulate_command(study: &Study, dir: &Path, run: u64) -> String {
    let stem = format!("run-{run}");
    format!(
        "slosh simulate {} --run {run} --results {} --out {} --plot {}",
        shell_word(&study.path),
        shell_word(dir),
        shell_word(&dir.join(format!("{stem}.parquet"))),
        shell_word(&dir.join(format!("{stem}.png"))),
    )
}

/// The content of [`RESULT_FILE`] for a converged study:
///
/// * `study`, `status` (`"converged"`), `metric`, `threshold`;
/// * `probability`, `cov` (Au–Beck), beside it `gamma` (the chain-correlation factor
///   `gamma_j` per level) and `cov_squared_terms` (each level's term of `cov^2`), and
///   `band_95` (`P exp(-+1.96 cov)`);
/// * `levels`: per level `level`, `threshold`, `conditional_probability`, `acceptance`
///   (null on level 0), `rho`, `runs`, `gamma`, `cov_squared_term`;
/// * `runs`, `mc_equivalent_runs` (`(1 - P) / (P cov^2)`), `speedup` (their ratio);
/// * `samples_per_level`, `p0`, `max_levels`, `seed`, `dimension` (normals per run);
/// * `design_point`: the failing run with the smallest `|u|`: `run`, `level`, `u_norm`,
///   `y`, `factors` (its factor values), `command` (the `slosh simulate` that reruns and
///   plots it), `u` (its normals) and `u_bits` (the same as 16 hexadecimal digits each, the
///   exact values `slosh simulate --results` reads);
/// * `tail`: the curve `P(Y >= y)` with its c.o.v. (`y`, `probability`, `cov`).
pub fn result_json(
    study: &Study,
    inputs: &NormalInputs,
    dir: &Path,
    r: &SubsetResult,
) -> serde_json::Value {
    let spec = study.subset.as_ref().expect("a subset study");
    let dp = &r.design_point;
    let factors: serde_json::Map<String, serde_json::Value> = inputs
        .factor_names()
        .iter()
        .cloned()
        .zip(
            study
                .recorded(&inputs.factor_values(&dp.u))
                .into_iter()
                .map(|v| json!(v)),
        )
        .collect();
    let u_bits: String =
        dp.u.iter()
            .map(|x| format!("{:016x}", x.to_bits()))
            .collect();
    json!({
        "study": study.name,
        "status": "converged",
        "metric": spec.metric,
        "threshold": r.threshold,
        "probability": r.probability,
        "cov": r.cov,
        "gamma": r.levels.iter().map(|l| l.gamma).collect::<Vec<_>>(),
        "cov_squared_terms": r.levels.iter().map(|l| l.cov_squared_term).collect::<Vec<_>>(),
        "band_95": [
            r.probability * (-Z95 * r.cov).exp(),
            r.probability * (Z95 * r.cov).exp(),
        ],
        "levels": r.levels,
        "runs": r.runs,
        "mc_equivalent_runs": r.mc_equivalent_runs,
        "speedup": r.mc_equivalent_runs / r.runs as f64,
        "samples_per_level": spec.settings.samples_per_level,
        "p0": spec.settings.p0,
        "max_levels": spec.settings.max_levels,
        "seed": study.seed,
        "dimension": inputs.len(),
        "design_point": {
            "run": dp.sample,
            "level": dp.level,
            "u_norm": dp.u_norm,
            "y": dp.y,
            "factors": factors,
            "command": simulate_command(study, dir, dp.sample),
            "u": dp.u,
            "u_bits": u_bits,
        },
        "tail": r.tail,
    })
}

/// The standard normals of run `run` of a subset study, to rerun it: a level-0 run (below
/// `samples_per_level`) from its stream, as the engine draws it (redrawn from the same
/// stream while outside the support); any other run only if it is the design point in
/// `dir/rare_event.json` (a chain state is not determined by its index).
pub fn normals_of_run(
    study: &Study,
    inputs: &NormalInputs,
    dir: &Path,
    run: u64,
) -> Result<Vec<f64>> {
    let spec = study.subset.as_ref().expect("a subset study");
    let n = spec.settings.samples_per_level as u64;
    if run < n {
        let mut rng = rng_from_seed(run_seed(study.seed, run));
        let mut u = Vec::new();
        for _ in 0..MAX_SUPPORT_DRAWS {
            draw_normals(&mut rng, inputs.len(), &mut u);
            if inputs
                .in_support(&u)
                .map_err(|e| anyhow::anyhow!("run {run}: {e}"))?
            {
                return Ok(u);
            }
        }
        bail!("run {run}: no draw inside the support of the random inputs");
    }
    let path = dir.join(RESULT_FILE);
    let chain_run = || {
        UsageError(format!(
            "--run {run}: a chain run of a subset study is rerun from {} (its design point) \
             only; expected a level-0 run below {n} or the design point there",
            path.display()
        ))
    };
    let text = std::fs::read_to_string(&path).map_err(|_| chain_run())?;
    let v: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| UsageError(format!("{}: not a result of slosh ({e})", path.display())))?;
    let dp = &v["design_point"];
    if dp["run"].as_u64() != Some(run) {
        bail!(chain_run());
    }
    let bits = dp["u_bits"].as_str().unwrap_or_default();
    let u: Option<Vec<f64>> = (bits.len() == 16 * inputs.len())
        .then(|| {
            (0..inputs.len())
                .map(|i| {
                    u64::from_str_radix(&bits[16 * i..16 * i + 16], 16)
                        .ok()
                        .map(f64::from_bits)
                })
                .collect()
        })
        .flatten();
    u.ok_or_else(|| {
        UsageError(format!(
            "{}: design_point.u_bits does not hold the {} normals of this study's runs",
            path.display(),
            inputs.len()
        ))
        .into()
    })
}

/// The terminal summary of a converged study.
pub fn summary_text(
    study: &Study,
    dir: &Path,
    report: &RareEventReport,
    r: &SubsetResult,
) -> String {
    let spec = study.subset.as_ref().expect("a subset study");
    let mut s = format!(
        "{}: P({} >= {}) = {:.3e}, c.o.v. {:.3} (95 % band {:.3e} .. {:.3e}), from {} runs in \
         {} levels; plain Monte Carlo would need {:.3e} runs for the same c.o.v. ({:.0}x). \
         This call: {} runs in {:.1} s on {} threads.\n",
        study.name,
        spec.metric,
        r.threshold,
        r.probability,
        r.cov,
        r.probability * (-Z95 * r.cov).exp(),
        r.probability * (Z95 * r.cov).exp(),
        r.runs,
        r.levels.len(),
        r.mc_equivalent_runs,
        r.mc_equivalent_runs / r.runs as f64,
        report.computed,
        report.elapsed.as_secs_f64(),
        report.threads,
    );
    for l in &r.levels {
        s += &format!(
            "  level {}: threshold {:.6}, P = {:.3}, {} runs{}\n",
            l.level,
            l.threshold,
            l.conditional_probability,
            l.runs,
            match (l.acceptance, l.rho) {
                (Some(a), Some(rho)) =>
                    format!(", acceptance {a:.3} (rho {rho:.3}), gamma {:.2}", l.gamma),
                _ => String::new(),
            }
        );
    }
    let dp = &r.design_point;
    s += &format!(
        "Most likely failure found: run {} (level {}, |u| = {:.2}, {} = {:.4}); rerun and plot \
         it with:\n  {}\nResult: {}; figure: {}",
        dp.sample,
        dp.level,
        dp.u_norm,
        spec.metric,
        dp.y,
        simulate_command(study, dir, dp.sample),
        dir.join(RESULT_FILE).display(),
        dir.join(FIGURE_FILE).display(),
    );
    s
}
