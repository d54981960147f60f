//! Running a study: chunks of consecutive runs, computed in parallel, written atomically as
//! Parquet parts; sharding, resume, progress and Ctrl-C.
//!
//! A run's result depends only on the study and its index, and chunk `c` always holds runs
//! `c * chunk_size ..`, so the parts on disk are the same whatever the thread count, the
//! shard split or how often the study was interrupted and resumed.

use crate::error::UsageError;
use crate::lock::{Writer, WriterLock};
use crate::manifest::Manifest;
use crate::results::{self, ChunkBuilder, Lift, RunMetricsRow, RunRecord, SteadyMetrics};
use crate::shard::Shard;
use crate::study::{RunConfig, Study};
use crate::summary;
use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use slosh_core::batch::LANES;
use slosh_core::statics::Liquid;
use slosh_core::{Cargo, Simulator, SloshModel, TankerModel};
use slosh_sampler::normals::NormalInputs;
use slosh_sampler::{
    InputBuffers, Maneuver, ManeuverKind, ManeuverSpec, PathMetrics, ProfileStats, RunPoint,
    rng_from_seed, simulate_batch_of,
};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

mod folder;
pub use folder::{PartRules, check_parts_belong, describe_out_dir, require_results_dir};
pub(crate) use folder::{check_resumable, prepare_out_dir};

/// How to run a study.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Results directory.
    pub out: PathBuf,
    /// Worker threads (`None`: one per core).
    pub threads: Option<usize>,
    /// The share of the study to run.
    pub shard: Shard,
    /// Continue an existing results directory.
    pub resume: bool,
    /// Show a progress bar (on a terminal).
    pub progress: bool,
}

/// What a call of [`run_study`] did.
#[derive(Debug, Clone)]
pub struct RunReport {
    /// Runs in this shard.
    pub shard_runs: u64,
    /// Runs computed by this call.
    pub computed: u64,
    /// Runs found already on disk.
    pub skipped: u64,
    /// Failed runs among those computed by this call.
    pub failed_now: u64,
    /// Failed runs in the whole study (from the summary), when a summary was written.
    pub failed_total: Option<u64>,
    /// Stopped by Ctrl-C before the end.
    pub interrupted: bool,
    /// Wall time of this call.
    pub elapsed: Duration,
    /// Whether `summary.parquet` was written.
    pub summary_written: bool,
    /// Worker threads used.
    pub threads: usize,
}

/// Runs (a shard of) a study into `opts.out`.
///
/// Nothing is created before the results directory has been checked: an existing directory
/// needs `resume`, and a resumed one must hold the same study (by fingerprint).
pub fn run_study(study: &Study, opts: &RunOptions, stop: &AtomicBool) -> Result<RunReport> {
    let started = Instant::now();
    let out = &opts.out;
    let threads = worker_threads(
        opts.threads,
        study.output.chunk_size.min(study.design.n_runs()),
    );
    check_resources(study, out, threads, opts.shard)?;
    prepare_out_dir(study, out, opts.resume)?;
    let writer = if opts.shard.count == 1 {
        Writer::Whole
    } else {
        Writer::Shard(opts.shard)
    };
    let mut lock = WriterLock::acquire(out, writer)?;
    // Under the lock: another writer may have written the manifest since the first look.
    check_resumable(study, out)?;
    check_parts_belong(out, &PartRules::of_study(study)?)?;
    results::create_runs_dir(out)?;
    lock.sign(
        writer,
        &format!("run {} --shard {}", study.path.display(), opts.shard),
    );
    let mut manifest = Manifest::new(study, opts.shard, threads);
    manifest.write(out)?;

    let chunk_size = study.output.chunk_size;
    let n_runs = study.design.n_runs();
    let n_chunks = n_runs.div_ceil(chunk_size);
    results::remove_stale_parts(out, |c| opts.shard.owns(c))?;
    let done = results::completed_chunks(out)?;
    let mine: Vec<u64> = (0..n_chunks).filter(|c| opts.shard.owns(*c)).collect();
    let chunk_runs = |c: u64| (c * chunk_size)..((c + 1) * chunk_size).min(n_runs);
    let shard_runs: u64 = mine
        .iter()
        .map(|&c| chunk_runs(c).end - chunk_runs(c).start)
        .sum();
    let todo: Vec<u64> = mine.iter().copied().filter(|c| !done.contains(c)).collect();
    let todo_runs: u64 = todo
        .iter()
        .map(|&c| chunk_runs(c).end - chunk_runs(c).start)
        .sum();

    let progress = progress_bar(opts.progress, todo_runs);
    let computer = Computer::new(study, threads)?;
    let factor_names = study.factor_names();
    let fingerprint = study.fingerprint();
    let (mut computed, mut failed_now) = (0u64, 0u64);
    let mut interrupted = false;
    // Parts are written by a thread of their own while the workers compute the next chunk.
    let (parts, finished) = std::sync::mpsc::sync_channel::<(u64, Vec<RunRecord>)>(1);
    std::thread::scope(|scope| -> Result<()> {
        let writer = scope.spawn(|| -> Result<()> {
            let mut chunk = ChunkBuilder::new(&factor_names, chunk_size as usize)
                .with_labels(study.factors.iter().map(|f| f.labels.clone()).collect())
                .with_places(results::PlaceColumns::of(&study.design))
                .with_fill_columns(study.fill_columns.clone())
                .with_ids(study.point_ids.clone());
            if study.is_steady() {
                chunk = chunk.with_steady_columns();
            }
            for (c, records) in finished {
                chunk.clear();
                for r in &records {
                    chunk.push(r);
                }
                results::write_part(out, c, &chunk, &fingerprint)?;
            }
            Ok(())
        });
        for &c in &todo {
            if stop.load(Ordering::SeqCst) {
                interrupted = true;
                break;
            }
            let records = computer.compute(chunk_runs(c), &progress);
            failed_now += records.iter().filter(|r| r.outcome.is_err()).count() as u64;
            computed += records.len() as u64;
            if parts.send((c, records)).is_err() {
                // The writer stopped on an error, which its join reports.
                break;
            }
        }
        drop(parts);
        writer.join().expect("the part writer does not panic")
    })?;
    progress.finish_and_clear();
    if stop.load(Ordering::SeqCst) && computed < todo_runs {
        interrupted = true;
    }

    let mut summary_written = false;
    let mut failed_total = None;
    if !interrupted && opts.shard.count == 1 {
        let summary = summary::write_summary(
            out,
            &summary::cell_keys(study.point_ids.is_some(), &factor_names),
            study.output.lltr_threshold,
        )?;
        failed_total = Some(summary.failed);
        summary_written = true;
    }
    let elapsed = started.elapsed();
    manifest.finish(elapsed, computed, interrupted);
    manifest.write(out)?;
    Ok(RunReport {
        shard_runs,
        computed,
        skipped: shard_runs - todo_runs,
        failed_now,
        failed_total,
        interrupted,
        elapsed,
        summary_written,
        threads,
    })
}

/// A study's workers on a pool of threads: computes runs of its design, in run order.
pub struct Computer<'s> {
    study: &'s Study,
    pool: rayon::ThreadPool,
    /// One worker per thread for the whole study: its buffers (some MB for a batch) and its
    /// plant are reused from chunk to chunk instead of being built for each piece of work.
    /// Each in an allocation of its own, so that no two threads' workers share a cache line.
    #[allow(clippy::vec_box)] // the boxes are the point: one allocation per worker
    workers: Vec<Box<std::sync::Mutex<Worker<'s>>>>,
}

impl<'s> Computer<'s> {
    /// Workers for `study` on `threads` threads.
    pub fn new(study: &'s Study, threads: usize) -> Result<Self> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .context("starting the worker threads")?;
        let workers = (0..threads)
            .map(|_| Box::new(std::sync::Mutex::new(Worker::new(study))))
            .collect();
        Ok(Self {
            study,
            pool,
            workers,
        })
    }

    /// The records of `runs`, in run order (each equal to its single run's, to the bit).
    pub fn compute(
        &self,
        runs: impl IntoIterator<Item = u64>,
        progress: &ProgressBar,
    ) -> Vec<RunRecord> {
        let batches = lane_batches(self.study, runs.into_iter().collect(), &self.pool);
        // Every thread claims the next batch in turn and computes it from the same call
        // depth, so that every batch has its stack frames in the same place. (A
        // work-stealing split runs each piece at a depth of its own, and the lanes'
        // loops once ran up to 1.5x slower at some placements than at others: see the
        // `placement` benchmark.)
        let next = AtomicUsize::new(0);
        let computed_by_thread: Vec<Vec<RunRecord>> = self.pool.broadcast(|_| {
            let thread = rayon::current_thread_index().expect("called on the pool");
            let mut worker = self.workers[thread]
                .lock()
                .unwrap_or_else(|poisoned| poisoned.into_inner());
            let mut mine = Vec::new();
            loop {
                let b = next.fetch_add(1, Ordering::Relaxed);
                let Some(batch) = batches.get(b) else {
                    break mine;
                };
                let r = worker.run_batch(batch);
                progress.inc(r.len() as u64);
                mine.extend(r);
            }
        });
        // In run order (a random design's batches are not consecutive runs).
        let mut records: Vec<RunRecord> = computed_by_thread.into_iter().flatten().collect();
        records.sort_unstable_by_key(|r| r.run);
        records
    }
}

/// What [`merge`] did.
#[derive(Debug)]
pub struct Merged {
    /// The summary written.
    pub cells: u64,
    /// Parts of the study not on disk (0 when it is complete).
    pub missing: u64,
    /// Failed runs in the study.
    pub failed: u64,
    /// The folder's manifest.
    pub manifest: Manifest,
    /// The merge's writer lock, held until this is dropped: what follows the merge (the
    /// analysis of a sensitivity study) runs under it.
    pub lock: WriterLock,
}

/// Rebuilds `summary.parquet` from every part under `dir/runs/`.
pub fn merge(dir: &Path) -> Result<Merged> {
    require_results_dir(dir)?;
    let manifest = Manifest::read(dir)?;
    // Refused before the lock is taken: nothing in the folder is touched.
    crate::study::fingerprint::check_format(&manifest.fingerprint, Manifest::path(dir).display())?;
    let mut lock = WriterLock::acquire(dir, Writer::Whole)?;
    let manifest = Manifest::read(dir)?;
    check_parts_belong(dir, &PartRules::of_manifest(dir, &manifest)?)?;
    lock.sign(Writer::Whole, "merge");
    let done = results::completed_chunks(dir)?;
    let missing = (0..manifest.chunks).filter(|c| !done.contains(c)).count() as u64;
    let summary = summary::write_summary(
        dir,
        &summary::cell_keys(manifest.point_ids, &manifest.factor_names()),
        manifest.lltr_threshold,
    )?;
    let failed = summary.failed;
    Ok(Merged {
        cells: summary.cells,
        missing,
        failed,
        manifest,
        lock,
    })
}

/// The disk a whole study writes (the budget's per-part and per-cell sizes), bytes: its parts and its summary (for a subset study, its
/// levels' parts at most and its saved state and result), with a points design's ids in
/// every part and in the summary.
pub fn study_output_bytes(study: &Study) -> (f64, f64) {
    let d = &study.design;
    if let Some(s) = &study.subset {
        let n = s.settings.samples_per_level as u64;
        let chains = ((s.settings.p0 * n as f64).round() as u64).max(1);
        let levels = s.settings.max_levels as u64;
        let runs = n + (levels - 1) * (n - chains);
        let normals = study.normal_inputs().map_or(0, |i| i.len());
        return crate::budget::subset_output_bytes(runs, levels, chains, normals);
    }
    let (parts, summary) =
        crate::budget::output_bytes(d.n_runs(), d.n_cells(), study.output.chunk_size);
    // A run's id is written with it, and again in its cell's row of the summary.
    let ids = study
        .point_ids
        .as_ref()
        .map_or(0.0, |ids| ids.iter().map(|id| id.len() as f64).sum());
    (parts + ids, summary + ids)
}

/// What a run of `study` into `out` on `threads` threads needs, against what the machine
/// has: its memory ([`crate::budget::Budget::memory_bytes`]) and the disk space of the parts
/// still to write (this shard's, less those already written) and of the summary. A need
/// above what is available is refused (exit code 2) before anything is written.
pub fn check_resources(study: &Study, out: &Path, threads: usize, shard: Shard) -> Result<()> {
    use crate::budget::{available_disk, available_memory, check_available};
    let refuse = |e: String| UsageError(format!("{}: {e}", study.path.display()));
    // The key to change: the analysis's, when it holds most of the memory.
    let b = &study.budget;
    let fix = match (study.design.saltelli(), study.design.morris()) {
        _ if b.analysis_bytes < b.memory_bytes(threads) / 2.0 => {
            "expected fewer --threads, a smaller output.chunk_size, or a design of fewer runs"
        }
        (Some(_), _) => {
            "expected fewer runs of the design: a smaller design.samples or design.scrambles \
             (the analysis holds every run's metrics)"
        }
        _ => {
            "expected fewer runs of the design: fewer design.trajectories (the analysis holds \
             every run's metrics)"
        }
    };
    check_available("memory", b.memory_bytes(threads), available_memory(), fix).map_err(refuse)?;
    let d = &study.design;
    let chunks = d.n_runs().div_ceil(study.output.chunk_size);
    let done = results::completed_chunks(out).unwrap_or_default();
    let to_write = (0..chunks)
        .filter(|c| shard.owns(*c) && !done.contains(c))
        .count() as f64;
    let (parts, summary) = study_output_bytes(study);
    let need =
        parts * to_write / chunks.max(1) as f64 + if shard.count == 1 { summary } else { 0.0 };
    check_available(
        &format!("disk space under {}", out.display()),
        need,
        available_disk(out),
        "expected a results folder (--out) on a file system with more free space, or a \
         design of fewer runs",
    )
    .map_err(refuse)?;
    Ok(())
}

/// How long a study's runs take, timed as `slosh run` runs them ([`time_runs`]).
#[derive(Debug, Clone)]
pub struct RunTiming {
    /// Wall time per run with every thread at work, s.
    pub wall_per_run: f64,
    /// The threads that ran them.
    pub threads: usize,
    /// Runs timed (after the warm-up).
    pub sampled: usize,
    /// The first few failures among them (`run N fails: ...`).
    pub failures: Vec<String>,
}

impl RunTiming {
    /// Compute time per run on one core, s.
    pub fn core_seconds_per_run(&self) -> f64 {
        self.wall_per_run * self.threads as f64
    }
}

/// Times runs of `study` as `slosh run` runs them: in SIMD lanes, on `threads` threads, after a
/// warm-up (the first batches build their plants and buffers), for at least a quarter of a
/// second (a few milliseconds of work would time the threads' wake-up as much as the runs).
/// The estimates of `check` and `submit` come from it.
pub fn time_runs(study: &Study, threads: usize) -> Result<RunTiming> {
    let computer = Computer::new(study, threads)?;
    let (warm_up, sample) = sample_runs(study.design.n_runs(), study.design.replicates(), threads);
    let hidden = ProgressBar::hidden();
    let t0 = Instant::now();
    let mut records = computer.compute(warm_up.clone(), &hidden);
    let mut timed = (t0.elapsed().as_secs_f64(), warm_up.len());
    // A warm-up that took this long has measured enough (and the sample would take as long).
    if timed.0 < 0.5 {
        let t1 = Instant::now();
        let mut runs = 0;
        while runs == 0 || (t1.elapsed().as_secs_f64() < 0.25 && runs < 64 * sample.len()) {
            records = computer.compute(sample.clone(), &hidden);
            runs += sample.len();
        }
        timed = (t1.elapsed().as_secs_f64(), runs);
    }
    let failures = records
        .iter()
        .filter_map(|r| {
            r.outcome
                .as_ref()
                .err()
                .map(|e| format!("run {} fails: {e}", r.run))
        })
        .take(3)
        .collect();
    Ok(RunTiming {
        wall_per_run: timed.0 / timed.1.max(1) as f64,
        threads,
        sampled: timed.1,
        failures,
    })
}

/// The runs [`time_runs`] times: a warm-up of a batch of lanes per thread from the start, then
/// blocks of consecutive runs (as `slosh run` batches them) spread over the design, two blocks
/// per thread, each from the first run of a cell. A block is a cell's replicates, between two
/// and sixteen batches of lanes: a cell builds its plant once for all its replicates, and a
/// block that held a few of them would charge the plant to too few runs. A design smaller
/// than that is timed whole, twice.
fn sample_runs(n_runs: u64, replicates: u64, threads: usize) -> (Vec<u64>, Vec<u64>) {
    let lanes = slosh_core::batch::LANES as u64;
    let threads = threads as u64;
    let block = replicates.clamp(2 * lanes, 16 * lanes);
    let blocks = 2 * threads;
    if n_runs <= blocks * block + lanes * threads {
        return ((0..n_runs).collect(), (0..n_runs).collect());
    }
    let warm_up = (0..lanes * threads).collect();
    let sample = (0..blocks)
        .flat_map(|b| {
            let spread = b * (n_runs - block) / blocks;
            let start = (spread - spread % replicates.max(1)).max(lanes * threads);
            start..(start + block).min(n_runs)
        })
        .collect();
    (warm_up, sample)
}

/// The threads that compute pieces of `runs_per_piece` runs: those asked for, or one per
/// core; never more than a piece has batches of lanes (more would only wait).
pub(crate) fn worker_threads(requested: Option<usize>, runs_per_piece: u64) -> usize {
    let batches = runs_per_piece.div_ceil(LANES as u64);
    requested
        .unwrap_or_else(|| {
            std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1)
        })
        .min(batches.max(1) as usize)
}

pub(crate) fn progress_bar(enabled: bool, total: u64) -> ProgressBar {
    let target = if enabled {
        // indicatif hides itself when stderr is not a terminal (logs, pipes, CI).
        ProgressDrawTarget::stderr()
    } else {
        ProgressDrawTarget::hidden()
    };
    let bar = ProgressBar::with_draw_target(Some(total), target);
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {wide_bar} {human_pos}/{human_len} runs  \
             {per_sec}  ETA {eta}",
        )
        .expect("valid template"),
    );
    bar
}

/// The batches of a chunk's runs that are stepped together in SIMD lanes, [`LANES`] runs
/// each. The runs of a grid cell share a plant and a manoeuvre, so a grid's batches are
/// consecutive runs. A random design's runs each have their own, and runs of different
/// lengths share the lanes only as far as the shortest (each run's remaining samples are
/// stepped alone, several times slower): its batches are runs of similar lengths
/// ([`ManeuverSpec::length_key`]). Which runs share a batch does not change any run's
/// results, which equal its single run's to the bit.
fn lane_batches(study: &Study, runs: Vec<u64>, pool: &rayon::ThreadPool) -> Vec<Batch> {
    use rayon::prelude::*;
    let random = study.design.n_cells() > 1 && study.design.grid_levels().is_none();
    if !random {
        return runs
            .chunks(LANES)
            .map(|b| b.iter().map(|&run| (run, None)).collect())
            .collect();
    }
    // A random design's runs each resolve their configuration here, once: for the length
    // key, then for the run itself.
    let resolve = |run: u64| {
        let config = study.config_for(&study.design.point(run).factors);
        let key = config
            .as_ref()
            .map_or(f64::INFINITY, |c| c.maneuver.length_key());
        (key, run, config)
    };
    let mut keyed: Vec<(f64, u64, Result<RunConfig, String>)> =
        pool.install(|| runs.into_par_iter().map(resolve).collect());
    keyed.sort_by(|(ka, a, _), (kb, b, _)| ka.total_cmp(kb).then(a.cmp(b)));
    let mut batches = Vec::with_capacity(keyed.len().div_ceil(LANES));
    let mut batch = Vec::with_capacity(LANES);
    for (_, run, config) in keyed {
        batch.push((run, Some(config)));
        if batch.len() == LANES {
            batches.push(std::mem::replace(&mut batch, Vec::with_capacity(LANES)));
        }
    }
    if !batch.is_empty() {
        batches.push(batch);
    }
    batches
}

/// A run's metrics, or why it failed.
type Outcome = Result<RunMetricsRow, String>;

/// Up to [`LANES`] runs stepped together, each with its configuration when it was already
/// resolved (a random design's, by [`lane_batches`]).
pub type Batch = Vec<(u64, Option<Result<RunConfig, String>>)>;

/// A subset study's run: its factor values (in the study's factor order) and its metrics,
/// or its error.
pub type NormalsRun = (Vec<f64>, Result<RunMetricsRow, String>);

/// Per-thread scratch: input buffers for a batch of runs, and the last plant and manoeuvre
/// built, reused while consecutive runs share them (replicates of a cell always do).
pub struct Worker<'s> {
    study: &'s Study,
    study_dir: PathBuf,
    /// One per lane of a batch; the first also serves single runs.
    buffers: Vec<InputBuffers>,
    /// Shared with the runs of a batch that wait for the rest of it.
    plant: Option<(RunConfig, Arc<Simulator>)>,
    maneuver: Option<(ManeuverSpec, Arc<Maneuver>)>,
}

/// A run that waits for the rest of its batch, with its own plant and manoeuvre (the runs
/// of a random design each have theirs; a cell's replicates share them).
struct Pending {
    /// Position in the batch.
    index: usize,
    seed: u64,
    plant: Arc<Simulator>,
    maneuver: Arc<Maneuver>,
}

impl<'s> Worker<'s> {
    /// A worker for `study`.
    pub fn new(study: &'s Study) -> Self {
        Self {
            study,
            study_dir: study.dir(),
            buffers: (0..LANES).map(|_| InputBuffers::default()).collect(),
            plant: None,
            maneuver: None,
        }
    }

    /// Runs one run of the design; a failure (numerical or a bad factor value) is recorded in
    /// the outcome, never raised.
    pub fn run(&mut self, run: u64) -> RunRecord {
        let point = self.study.design.point(run);
        let config = self.study.config_for(&point.factors);
        let fills = self.study.fill_values(config.as_ref().ok());
        let outcome = catch_panic(|| self.simulate(&point.factors, point.seed));
        record(self.study, point, outcome, fills)
    }

    /// Runs runs of the design (up to [`LANES`] of them), generating and stepping them
    /// together in SIMD lanes, each with its own plant and manoeuvre ([`simulate_batch_of`]);
    /// each record is the one [`Worker::run`] gives.
    pub fn run_batch(
        &mut self,
        batch: &[(u64, Option<Result<RunConfig, String>>)],
    ) -> Vec<RunRecord> {
        let points: Vec<RunPoint> = batch
            .iter()
            .map(|(r, _)| self.study.design.point(*r))
            .collect();
        match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            self.simulate_batch(&points, batch)
        })) {
            Ok((outcomes, fills)) => points
                .into_iter()
                .zip(outcomes)
                .zip(fills)
                .map(|((p, o), f)| record(self.study, p, o, f))
                .collect(),
            // Find the run that panicked, and record it alone.
            Err(_) => batch.iter().map(|&(r, _)| self.run(r)).collect(),
        }
    }

    fn simulate_batch(
        &mut self,
        points: &[RunPoint],
        batch: &[(u64, Option<Result<RunConfig, String>>)],
    ) -> (Vec<Outcome>, Vec<Vec<Option<f64>>>) {
        let mut outcomes: Vec<Option<Result<RunMetricsRow, String>>> = vec![None; points.len()];
        let mut fills = Vec::with_capacity(points.len());
        let mut pending: Vec<Pending> = Vec::with_capacity(LANES);
        for (index, (point, (_, resolved))) in points.iter().zip(batch).enumerate() {
            let config = match resolved {
                Some(config) => config.clone(),
                None => self.study.config_for(&point.factors),
            };
            fills.push(self.study.fill_values(config.as_ref().ok()));
            let config = match config {
                Ok(config) => config,
                Err(e) => {
                    outcomes[index] = Some(Err(e));
                    continue;
                }
            };
            if config.maneuver.kind == ManeuverKind::SteadyState {
                outcomes[index] = Some(steady_row(&config));
                continue;
            }
            if let Err(e) = self.prepare_config(&config) {
                outcomes[index] = Some(Err(e));
                continue;
            }
            let (Some((_, plant)), Some((_, maneuver))) = (&self.plant, &self.maneuver) else {
                unreachable!("prepared")
            };
            pending.push(Pending {
                index,
                seed: point.seed,
                plant: Arc::clone(plant),
                maneuver: Arc::clone(maneuver),
            });
            if pending.len() == LANES {
                self.flush(&mut pending, &mut outcomes);
            }
        }
        self.flush(&mut pending, &mut outcomes);
        let outcomes = outcomes
            .into_iter()
            .map(|o| o.expect("every run has an outcome"))
            .collect();
        (outcomes, fills)
    }

    /// Generates and simulates the pending runs together (in `buffers[..pending.len()]`),
    /// each with the plant and manoeuvre it came with.
    fn flush(
        &mut self,
        pending: &mut Vec<Pending>,
        outcomes: &mut [Option<Result<RunMetricsRow, String>>],
    ) {
        if pending.is_empty() {
            return;
        }
        let lanes: Vec<(&Maneuver, &Simulator)> =
            pending.iter().map(|p| (&*p.maneuver, &*p.plant)).collect();
        let mut rngs: Vec<_> = pending.iter().map(|p| rng_from_seed(p.seed)).collect();
        let buffers = &mut self.buffers[..pending.len()];
        let runs = simulate_batch_of(&lanes, &mut rngs, buffers);
        for (p, run) in pending.iter().zip(runs) {
            outcomes[p.index] = Some(match run {
                Ok(run) => run
                    .outcome
                    .map(|m| metrics_row(&m, &run.stats))
                    .map_err(|e| e.to_string()),
                Err(e) => Err(e.to_string()),
            });
        }
        pending.clear();
    }

    fn has_plant(&self, config: &RunConfig) -> bool {
        self.plant
            .as_ref()
            .is_some_and(|(c, _)| c.same_plant(config))
    }

    /// Builds the plant of `config` unless the last one built is its.
    fn prepare_plant(&mut self, config: &RunConfig) -> Result<(), String> {
        if !self.has_plant(config) {
            let model = TankerModel::new(&config.vehicle, &config.tank, config.cargo)
                .map_err(|e| e.to_string())?;
            let sim = Simulator::new(&model, config.solver).map_err(|e| e.to_string())?;
            self.plant = Some((config.clone(), Arc::new(sim)));
        }
        Ok(())
    }

    /// Builds the plant and the manoeuvre of `config` unless the last ones built are its.
    fn prepare_config(&mut self, config: &RunConfig) -> Result<(), String> {
        self.prepare_plant(config)?;
        if self
            .maneuver
            .as_ref()
            .is_none_or(|(m, _)| *m != config.maneuver)
        {
            let built = config
                .maneuver
                .build_in(&self.study_dir)
                .map_err(|e| e.to_string())?;
            self.maneuver = Some((config.maneuver.clone(), Arc::new(built)));
        }
        Ok(())
    }

    /// Generates a run's inputs into `buffers[slot]` (after [`Self::prepare_config`]).
    fn generate(
        &mut self,
        config: &RunConfig,
        seed: u64,
        slot: usize,
    ) -> Result<ProfileStats, String> {
        let (_, maneuver) = self.maneuver.as_ref().expect("prepared");
        let mut rng = rng_from_seed(seed);
        maneuver
            .generate(config.solver.dt, &mut rng, &mut self.buffers[slot])
            .map_err(|e| e.to_string())
    }

    /// Prepares the plant and inputs of one run (factors applied) without running it.
    pub fn prepare(&mut self, factors: &[f64], seed: u64) -> Result<ProfileStats, String> {
        let config = self.study.config_for(factors)?;
        self.prepare_config(&config)?;
        self.generate(&config, seed, 0)
    }

    fn simulate(&mut self, factors: &[f64], seed: u64) -> Result<RunMetricsRow, String> {
        let config = self.study.config_for(factors)?;
        if config.maneuver.kind == ManeuverKind::SteadyState {
            return steady_row(&config);
        }
        let stats = self.prepare(factors, seed)?;
        let (_, sim) = self.plant.as_ref().expect("prepared");
        let m = sim
            .run(&self.buffers[0].excitation(), &mut ())
            .map_err(|e| e.to_string())?;
        Ok(metrics_row(
            &PathMetrics::locate(m, &self.buffers[0]),
            &stats,
        ))
    }

    /// Prepares the plant and inputs of the run whose randomness is the standard normals `u`
    /// (a subset study: [`NormalInputs`] maps `u` to the speed profile and the factor
    /// values) without running it. Returns the factor values (in the study's factor order)
    /// and the profile's statistics. A `u` outside the support is an error.
    pub fn prepare_normals(
        &mut self,
        inputs: &NormalInputs,
        u: &[f64],
    ) -> Result<(Vec<f64>, ProfileStats), String> {
        let values = inputs.factor_values(u);
        let config = self.study.config_for(&values)?;
        self.prepare_plant(&config)?;
        let maneuver = inputs.maneuver(u).map_err(|e| e.to_string())?;
        let stats = inputs
            .generate_on(&maneuver, u, config.solver.dt, &mut self.buffers[0])
            .map_err(|e| e.to_string())?;
        Ok((values, stats))
    }

    /// Runs the run whose randomness is `u` (see [`Worker::prepare_normals`]): its factor
    /// values and its metrics, or the error (a failure is returned, never raised).
    pub fn run_normals(&mut self, inputs: &NormalInputs, u: &[f64]) -> NormalsRun {
        let mut values = Vec::new();
        let outcome = catch_panic(|| {
            let (v, stats) = self.prepare_normals(inputs, u)?;
            values = v;
            let (_, sim) = self.plant.as_ref().expect("prepared");
            let m = sim
                .run(&self.buffers[0].excitation(), &mut ())
                .map_err(|e| e.to_string())?;
            Ok(metrics_row(
                &PathMetrics::locate(m, &self.buffers[0]),
                &stats,
            ))
        });
        if values.is_empty() {
            values = inputs.factor_values(u);
        }
        (values, outcome)
    }

    /// Runs the runs whose randomness is `us[k]` (up to [`LANES`]), each giving exactly what
    /// [`Worker::run_normals`] gives it. Each run has its own plant and manoeuvre (those of
    /// its factor values; in a study without factors they share the study's), and their
    /// speed profiles are marched and simulated side by side in SIMD lanes
    /// ([`NormalInputs::simulate_batch_of`]).
    pub fn run_normals_batch(&mut self, inputs: &NormalInputs, us: &[&[f64]]) -> Vec<NormalsRun> {
        let singles = |w: &mut Self| us.iter().map(|u| w.run_normals(inputs, u)).collect();
        if us.is_empty() || us.len() > LANES {
            return singles(self);
        }
        let batched = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            self.simulate_normals_batch(inputs, us)
        }));
        match batched {
            Ok(runs) => runs,
            // A panic: find the run, each on its own.
            Err(_) => singles(self),
        }
    }

    fn simulate_normals_batch(&mut self, inputs: &NormalInputs, us: &[&[f64]]) -> Vec<NormalsRun> {
        let values: Vec<Vec<f64>> = us.iter().map(|u| inputs.factor_values(u)).collect();
        let mut outcomes: Vec<Option<Result<RunMetricsRow, String>>> = vec![None; us.len()];
        // Without factors the runs share the study's manoeuvre, built once.
        let build = |u: &[f64]| inputs.maneuver(u).map(Arc::new).map_err(|e| e.to_string());
        let shared = inputs.factor_names().is_empty().then(|| build(us[0]));
        let mut lanes: Vec<(usize, Arc<Simulator>, Arc<Maneuver>)> = Vec::with_capacity(LANES);
        for (k, u) in us.iter().enumerate() {
            // The steps and errors of `prepare_normals`, in its order.
            let prepared = self
                .study
                .config_for(&values[k])
                .and_then(|config| self.prepare_plant(&config))
                .and_then(|()| shared.clone().unwrap_or_else(|| build(u)));
            match prepared {
                Ok(maneuver) => {
                    let (_, plant) = self.plant.as_ref().expect("prepared");
                    lanes.push((k, Arc::clone(plant), maneuver));
                }
                Err(e) => outcomes[k] = Some(Err(e)),
            }
        }
        let runs: Vec<(&Maneuver, &Simulator)> =
            lanes.iter().map(|(_, sim, m)| (&**m, &**sim)).collect();
        let lane_us: Vec<&[f64]> = lanes.iter().map(|(k, _, _)| us[*k]).collect();
        let buffers = &mut self.buffers[..lanes.len()];
        let simulated = inputs.simulate_batch_of(&runs, &lane_us, buffers);
        for ((k, _, _), run) in lanes.iter().zip(simulated) {
            outcomes[*k] = Some(match run {
                Ok(run) => run
                    .outcome
                    .map(|m| metrics_row(&m, &run.stats))
                    .map_err(|e| e.to_string()),
                Err(e) => Err(e.to_string()),
            });
        }
        values
            .into_iter()
            .zip(outcomes)
            .map(|(v, o)| (v, o.expect("every run has an outcome")))
            .collect()
    }

    /// The inputs prepared by the last [`Worker::prepare`].
    pub fn inputs(&self) -> &InputBuffers {
        &self.buffers[0]
    }

    /// The simulator prepared by the last [`Worker::prepare`].
    pub fn simulator(&self) -> Option<&Simulator> {
        self.plant.as_ref().map(|(_, s)| &**s)
    }
}

/// Runs `f`, turning a panic into an error naming it.
pub(crate) fn catch_panic<T>(f: impl FnOnce() -> Result<T, String>) -> Result<T, String> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).unwrap_or_else(|panic| {
        let what = panic
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| panic.downcast_ref::<String>().cloned())
            .unwrap_or_default();
        Err(format!("internal error: {what}"))
    })
}

/// A run's record: its factor values as simulated ([`Study::recorded`]) and its
/// compartments' fills.
fn record(
    study: &Study,
    point: RunPoint,
    outcome: Result<RunMetricsRow, String>,
    fills: Vec<Option<f64>>,
) -> RunRecord {
    RunRecord {
        run: point.run,
        cell: point.cell,
        replicate: point.replicate,
        seed: point.seed,
        factors: study.recorded(&point.factors),
        outcome,
        place: point.place,
        fills,
    }
}

/// The metrics of a steady-state run: the static rollover threshold under its deceleration,
/// sloshing and rigid, exact for the geometric liquid ([`slosh_core::statics`]) and from the
/// linear steady state for the pendulum models.
pub fn steady_row(config: &RunConfig) -> Result<RunMetricsRow, String> {
    config.check_fills()?;
    let a_p = config
        .maneuver
        .steady_deceleration()
        .map_err(|e| e.to_string())?;
    let steady = if config.tank.slosh_model == SloshModel::Geometric {
        let tanker = config
            .tank
            .geometric_tanker(&config.vehicle)
            .map_err(|e| e.to_string())?;
        let sloshing = tanker
            .rollover_threshold(a_p, Liquid::Sloshing)
            .map_err(|e| e.to_string())?;
        let rigid = tanker
            .rollover_threshold(a_p, Liquid::Frozen)
            .map_err(|e| e.to_string())?;
        SteadyMetrics {
            srt_g: sloshing.g,
            srt_rigid_g: rigid.g,
            srt_wheel: sloshing.wheel,
            srt_rigid_wheel: rigid.wheel,
        }
    } else {
        let model = TankerModel::new(&config.vehicle, &config.tank, Cargo::Sloshing)
            .map_err(|e| e.to_string())?;
        let srt = model.static_rollover_threshold_braking(a_p);
        let (sloshing, rigid) = model.static_rollover_wheels(a_p);
        SteadyMetrics {
            srt_g: srt.sloshing,
            srt_rigid_g: srt.rigid,
            srt_wheel: sloshing,
            srt_rigid_wheel: rigid,
        }
    };
    Ok(RunMetricsRow {
        lltr_max: f64::NAN,
        lltr_front_max: f64::NAN,
        lltr_rear_max: f64::NAN,
        lltr_front_mean: f64::NAN,
        lltr_rear_mean: f64::NAN,
        t_peak: f64::NAN,
        s_peak: f64::NAN,
        peak_axle: slosh_core::Axle::Front,
        lift: None,
        slosh_angle_roll_max: f64::NAN,
        slosh_angle_pitch_max: f64::NAN,
        outside_linear_range: false,
        axle_load_min_front: f64::NAN,
        axle_load_min_rear: f64::NAN,
        axle_unload: false,
        speed_mean: 0.0,
        speed_cov: 0.0,
        steady: Some(steady),
    })
}

/// A run's row of metrics.
fn metrics_row(located: &PathMetrics, stats: &ProfileStats) -> RunMetricsRow {
    let m = &located.metrics;
    RunMetricsRow {
        lltr_max: m.lltr_max,
        lltr_front_max: m.lltr_front_max,
        lltr_rear_max: m.lltr_rear_max,
        lltr_front_mean: m.lltr_front_mean,
        lltr_rear_mean: m.lltr_rear_mean,
        t_peak: m.t_peak,
        s_peak: located.s_peak,
        peak_axle: m.peak_axle,
        lift: m.wheel_lift.zip(located.s_lift).map(|(l, s)| Lift {
            t: l.time,
            s,
            axle: l.axle,
        }),
        slosh_angle_roll_max: m.slosh_angle_roll_max,
        slosh_angle_pitch_max: m.slosh_angle_pitch_max,
        outside_linear_range: m.outside_linear_range,
        axle_load_min_front: m.axle_load_min_front,
        axle_load_min_rear: m.axle_load_min_rear,
        axle_unload: m.axle_unload,
        steady: None,
        speed_mean: stats.speed_mean,
        speed_cov: stats.speed_cov,
    }
}
