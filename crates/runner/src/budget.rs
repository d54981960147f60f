//! Resource budgets and step checks of a study, computed from the resolved configurations
//! before anything is written.
//!
//! A run holds its input histories (distance, speed and two accelerations: 32 bytes a
//! sample) in buffers reused from run to run, eight runs at a time per worker thread; a
//! chunk's records are held until its part is written; the summary holds a row per cell.
//! The limits below keep a study's runs finite in time whatever its run count, and a study
//! whose memory or disk need is more than the machine has available ([`Budget::memory_bytes`],
//! [`output_bytes`] against [`available_memory`] and [`available_disk`]) is refused before
//! anything is written: with the numbers and the key to change (exit code 2). `slosh check`
//! prints the estimates.

use slosh_core::batch::LANES;
use slosh_core::plane::LinearPlane;
use slosh_core::{Scheme, SolverSettings, TankerModel};
use slosh_sampler::{Maneuver, SpeedProfile};

/// Most samples of one run's input histories (2 million: 64 MB of inputs per run, 512 MB
/// per worker thread's eight lanes).
pub const MAX_SAMPLES_PER_RUN: f64 = 2.0e6;
/// Most RK4 sub-steps of one run (about 10 s of compute per run).
pub const MAX_RK4_STEPS_PER_RUN: f64 = 2.0e8;
/// RK4 sub-steps of one run above which `check` and `run` warn.
pub const WARN_RK4_STEPS_PER_RUN: f64 = 2.0e6;
/// Most runs per Parquet part (the part's records are held in memory until written).
pub const MAX_CHUNK_SIZE: u64 = 1 << 20;
/// Most Parquet parts of a study (a folder of ten million files is already unwieldy).
pub const MAX_PARTS: u64 = 10_000_000;
/// Most runs of a study (at 10,000 runs/s, about 3 years of compute).
pub const MAX_RUNS: u64 = 1_000_000_000_000;
/// The shortest run a step must resolve, in steps: `dt` at most a tenth of the run.
pub const MIN_STEPS_PER_RUN: f64 = 10.0;
/// A step above this fraction of the fastest ringing mode's period draws a warning.
pub const WARN_STEP_FRACTION_OF_PERIOD: f64 = 1.0 / 20.0;
/// Modes damped more than this do not ring: they decay within about a cycle, so a peak
/// between two samples of theirs is never one the metrics would miss. (The default vehicle's
/// chassis modes, at 5.6 and 23 Hz, are damped at 0.47 and 0.49; its slosh modes at 0.02.)
pub const RINGING_DAMPING_RATIO: f64 = 0.2;

/// Bytes of one input sample (distance, speed, lateral and longitudinal acceleration).
const BYTES_PER_SAMPLE: f64 = 32.0;
/// Bytes of one run's record while its chunk is assembled (metrics, factors, status).
const BYTES_PER_RECORD: f64 = 256.0;
/// Bytes of one summary row while the summary is built (measured: about 0.9 kB per cell).
const BYTES_PER_SUMMARY_ROW: f64 = 1024.0;

/// Bytes of a run's row in a Parquet part, measured on written parts: 606 kB for the 8192
/// winding-road runs of a part of `studies/bench-small.toml`, 100.5 kB for the 1400 runs of
/// `studies/speed_dispersion.toml` (about 74 B a run, plus [`PART_BYTES_FIXED`]).
pub const PART_BYTES_PER_RUN: f64 = 74.0;
/// Bytes of a part besides its rows (schema and metadata; 17.15 kB for the 126-run part of
/// `studies/radius_sensitivity.toml`).
pub const PART_BYTES_FIXED: f64 = 8000.0;
/// Bytes of `summary.parquet` per cell (measured: 12.86 kB for 1 cell, 14.82 kB for 7,
/// 36.44 kB for 126).
pub const SUMMARY_BYTES_PER_CELL: f64 = 185.0;
/// Bytes of `summary.parquet` besides its rows.
pub const SUMMARY_BYTES_FIXED: f64 = 12_700.0;

/// Bytes of a run's row in a subset study's part (measured: 1.66 MB for the 19,000 runs of
/// two levels of `studies/rare_wheel_lift.toml` at 10,000 runs per level).
pub const SUBSET_PART_BYTES_PER_RUN: f64 = 95.0;
/// Bytes of a run in a subset study's saved state and result (its label and value, and its
/// point of the tail curve; measured: 5.8 MB and 1.4 MB for the same 19,000 runs).
pub const SUBSET_STATE_BYTES_PER_RUN: f64 = 180.0;

/// The estimated size on disk of a subset study's results: `(parts, saved state and
/// result)` in bytes, for `runs` runs in `levels` levels whose `seeds` chains per level of
/// `normals` standard normals each are saved (16 hexadecimal digits a number).
pub fn subset_output_bytes(runs: u64, levels: u64, seeds: u64, normals: usize) -> (f64, f64) {
    (
        levels as f64 * PART_BYTES_FIXED + runs as f64 * SUBSET_PART_BYTES_PER_RUN,
        runs as f64 * SUBSET_STATE_BYTES_PER_RUN + (seeds * normals as u64) as f64 * 16.0,
    )
}

/// The estimated size on disk of a study's results: `(parts, summary)` in bytes.
pub fn output_bytes(runs: u64, cells: u64, chunk_size: u64) -> (f64, f64) {
    let parts = runs.div_ceil(chunk_size.max(1)) as f64;
    (
        parts * PART_BYTES_FIXED + runs as f64 * PART_BYTES_PER_RUN,
        SUMMARY_BYTES_FIXED + cells as f64 * SUMMARY_BYTES_PER_CELL,
    )
}

/// The estimates of a study (the largest over the configurations checked).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Budget {
    /// Simulated time of the longest run, s.
    pub run_seconds: f64,
    /// Samples of the longest run.
    pub samples_per_run: f64,
    /// RK4 sub-steps of the longest run (0 unless a configuration uses `rk4`).
    pub rk4_steps_per_run: f64,
    /// Memory of one worker thread's input buffers, bytes.
    pub input_bytes_per_thread: f64,
    /// Memory of one chunk's records, bytes.
    pub chunk_bytes: f64,
    /// Memory of the summary while it is built, bytes.
    pub summary_bytes: f64,
    /// Memory of a subset study's levels at most, bytes (0 for other studies).
    pub subset_bytes: f64,
    /// Memory of a Saltelli or Morris study's analysis, bytes (0 for other studies).
    pub analysis_bytes: f64,
    /// Memory of a points design's table (its values and ids), bytes (0 for other studies).
    pub points_bytes: f64,
}

/// The simulated time of a run of `maneuver` (for a random profile, the longest its speed
/// floor allows; for a distance trace, at its lowest speed).
pub fn run_seconds(maneuver: &Maneuver) -> f64 {
    match maneuver {
        Maneuver::BrakeInTurn(b) => b.duration,
        Maneuver::WindingRoad(w) => {
            let length = w.path.length();
            match &w.profile {
                SpeedProfile::Constant(v) => length / v,
                SpeedProfile::Random(r) => {
                    let floor = r.v_min_fraction * r.mean;
                    length / if floor > 0.0 { floor } else { r.mean }
                }
                SpeedProfile::DistanceTrace(h) => length / h.min_value(),
                SpeedProfile::TimeTrace(h) => h.x.last().copied().unwrap_or(0.0) - h.x[0],
            }
        }
    }
}

/// A number of bytes for people (four significant digits, decimal units).
pub fn human_bytes(bytes: f64) -> String {
    const UNITS: [&str; 5] = ["B", "kB", "MB", "GB", "TB"];
    let mut v = bytes;
    let mut unit = 0;
    while v >= 1000.0 && unit < UNITS.len() - 1 {
        v /= 1000.0;
        unit += 1;
    }
    format!("{} {}", round_sig(v), UNITS[unit])
}

/// The size of one run: its simulated time, its samples and its RK4 sub-steps.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RunSize {
    /// Simulated time, s.
    pub seconds: f64,
    /// Samples of its input histories.
    pub samples: f64,
    /// RK4 sub-steps (0 unless it uses `rk4`).
    pub rk4_steps: f64,
}

impl RunSize {
    /// Takes the largest of each into `budget`.
    pub fn into_budget(self, budget: &mut Budget) {
        budget.run_seconds = budget.run_seconds.max(self.seconds);
        budget.samples_per_run = budget.samples_per_run.max(self.samples);
        budget.rk4_steps_per_run = budget.rk4_steps_per_run.max(self.rk4_steps);
        budget.input_bytes_per_thread = budget.samples_per_run * BYTES_PER_SAMPLE * LANES as f64;
    }
}

/// The limits of one run, on the combination of its manoeuvre and solver that will run:
/// `solver.dt` at most a tenth of the run, at most [`MAX_SAMPLES_PER_RUN`] samples and
/// [`MAX_RK4_STEPS_PER_RUN`] RK4 sub-steps. A run's size depends on its manoeuvre and
/// solver only, so this is the whole check of a design cell or a random draw; `what` names
/// it in messages (empty for the base).
pub fn check_run(
    maneuver: &Maneuver,
    solver: &SolverSettings,
    what: &str,
) -> Result<RunSize, String> {
    let (dt, scheme, rk4_max_step) = (solver.dt, solver.scheme, solver.rk4_max_step);
    let at = if what.is_empty() {
        String::new()
    } else {
        format!(" ({what})")
    };
    let seconds = run_seconds(maneuver);
    if !(seconds.is_finite() && seconds >= 0.0) {
        return Err(format!(
            "the run's duration{at} is not finite ({seconds} s): expected a manoeuvre that ends"
        ));
    }
    if seconds > 0.0 && dt > seconds / MIN_STEPS_PER_RUN {
        return Err(format!(
            "solver.dt = {} s cannot resolve a run of {} s{at}: expected at most a tenth of \
             the run ({} s)",
            slosh_core::error::shown(dt),
            round_sig(seconds),
            round_sig(seconds / MIN_STEPS_PER_RUN)
        ));
    }
    let samples = (seconds / dt).floor() + 1.0;
    if samples > MAX_SAMPLES_PER_RUN {
        return Err(format!(
            "a run of {} s at solver.dt = {} s has {samples:.3e} samples{at}, more than the \
             {MAX_SAMPLES_PER_RUN:.0e} a run may hold ({} of inputs per run): expected a \
             larger solver.dt, or a shorter run (maneuver.duration, the road or its speed)",
            round_sig(seconds),
            slosh_core::error::shown(dt),
            human_bytes(samples * BYTES_PER_SAMPLE)
        ));
    }
    let rk4_steps = if scheme == Scheme::Rk4 {
        (seconds / dt).ceil() * (dt / rk4_max_step).ceil().max(1.0)
    } else {
        0.0
    };
    if rk4_steps > MAX_RK4_STEPS_PER_RUN {
        return Err(format!(
            "solver.rk4_max_step = {} s needs {rk4_steps:.3e} RK4 steps per run{at}, \
             more than the {MAX_RK4_STEPS_PER_RUN:.0e} allowed: expected a larger \
             solver.rk4_max_step",
            slosh_core::error::shown(rk4_max_step)
        ));
    }
    Ok(RunSize {
        seconds,
        samples,
        rk4_steps,
    })
}

/// One configuration's share of the budget: its run's samples and steps, checked against the
/// limits ([`check_run`]), and the warnings on its steps. `what` names the configuration in
/// messages (empty for the base).
pub fn check_config(
    model: &TankerModel,
    maneuver: &Maneuver,
    solver: &SolverSettings,
    what: &str,
    budget: &mut Budget,
    warnings: &mut Vec<String>,
) -> Result<(), String> {
    let (dt, scheme, rk4_max_step) = (solver.dt, solver.scheme, solver.rk4_max_step);
    let at = if what.is_empty() {
        String::new()
    } else {
        format!(" ({what})")
    };
    let size = check_run(maneuver, solver, what)?;
    let rk4_steps = size.rk4_steps;
    if rk4_steps > WARN_RK4_STEPS_PER_RUN {
        warnings.push(format!(
            "solver.rk4_max_step = {rk4_max_step} s needs {rk4_steps:.2e} RK4 steps per run{at}: \
             runs will be slow"
        ));
    }
    if let Some((name, frequency)) = fastest_mode(model) {
        let limit = WARN_STEP_FRACTION_OF_PERIOD / frequency;
        if dt > limit && scheme != Scheme::Rk4 {
            let warning = format!(
                "solver.dt = {dt} s is more than a twentieth of the period of the fastest \
                 ringing mode ({name}, {} Hz: {} s): peaks between samples may be missed",
                round_sig(frequency),
                round_sig(limit)
            );
            if !warnings.contains(&warning) {
                warnings.push(warning);
            }
        }
    }
    size.into_budget(budget);
    Ok(())
}

/// The design's share of the budget: chunk and summary memory, run and cell counts.
pub fn check_design(
    runs: u64,
    cells: u64,
    chunk_size: u64,
    factors: usize,
    budget: &mut Budget,
) -> Result<(), String> {
    if chunk_size > MAX_CHUNK_SIZE {
        return Err(format!(
            "output.chunk_size = {chunk_size}: expected at most {MAX_CHUNK_SIZE} runs per part \
             (a part's records are held in memory until it is written)"
        ));
    }
    if runs > MAX_RUNS {
        return Err(format!(
            "the design has {runs} runs, more than the {MAX_RUNS:.0e} a study may hold: \
             expected fewer replicates or cells"
        ));
    }
    let parts = runs.div_ceil(chunk_size.max(1));
    if parts > MAX_PARTS {
        return Err(format!(
            "output.chunk_size = {chunk_size}: the {runs} runs would be written in {parts} \
             parts, more than the {MAX_PARTS} a results folder may hold: expected a larger \
             output.chunk_size"
        ));
    }
    let record = BYTES_PER_RECORD + 8.0 * factors as f64;
    budget.chunk_bytes = chunk_size.min(runs.max(1)) as f64 * record;
    // The summary is built and written a batch of cells at a time.
    let held = cells.min(crate::summary::SUMMARY_BATCH_CELLS as u64);
    budget.summary_bytes = held as f64 * (BYTES_PER_SUMMARY_ROW + 8.0 * factors as f64);
    Ok(())
}

/// Wall time of a run of a study besides its runs and summary: the results folder, its lock
/// and manifest, the parts' and the summary's fsyncs (measured by tests/estimates.sh: 25 to
/// 53 ms for the shipped studies of a few hundred runs or fewer, varying with the disk from
/// one run to the next).
pub const RUN_FIXED_SECONDS: f64 = 0.04;

/// Wall time of the summary per cell (measured: 15.5 s for `slosh merge` of the 3,000,000
/// cells of a grid of one run per cell, 5.2 us a cell; the parts are read one at a time, so
/// it does not depend on the threads).
pub const SUMMARY_SECONDS_PER_CELL: f64 = 5.2e-6;

/// Bytes of one run of a Saltelli or Morris design while its analysis runs: its place and
/// each metric's value are held for every run of the design (and a copy while they are
/// sorted into blocks).
pub const BYTES_PER_ANALYSED_RUN: f64 = 64.0;
/// Bytes of one metric's value of an analysed run.
pub const BYTES_PER_ANALYSED_VALUE: f64 = 16.0;

/// The memory of a sensitivity analysis of `runs` runs and `metrics` metrics.
pub fn analysis_bytes(runs: u64, metrics: usize) -> f64 {
    runs as f64 * (BYTES_PER_ANALYSED_RUN + BYTES_PER_ANALYSED_VALUE * metrics as f64)
}

impl Budget {
    /// The most memory a run of the study takes on `threads` threads: every thread's input
    /// buffers, the chunk being computed and the one being written, the summary's batch of
    /// cells, a sensitivity analysis's or subset study's held runs, and a points design's
    /// table.
    pub fn memory_bytes(&self, threads: usize) -> f64 {
        threads as f64 * self.input_bytes_per_thread
            + 2.0 * self.chunk_bytes
            + self.summary_bytes
            + self.analysis_bytes
            + self.subset_bytes
            + self.points_bytes
    }
}

/// The memory this machine has available now (`MemAvailable` of `/proc/meminfo`), bytes;
/// `None` where it cannot be read.
pub fn available_memory() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024.0)
}

/// The space free for an unprivileged writer on the file system that holds `dir` (or its
/// nearest existing ancestor), bytes; `None` where it cannot be read.
pub fn available_disk(dir: &std::path::Path) -> Option<f64> {
    let mut at = if dir.as_os_str().is_empty() {
        std::path::Path::new(".")
    } else {
        dir
    };
    while !at.exists() {
        at = match at.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => std::path::Path::new("."),
        };
    }
    free_bytes(at)
}

/// The space `fs4` (statvfs) reports free to an unprivileged writer at `path`.
fn free_bytes(path: &std::path::Path) -> Option<f64> {
    fs4::available_space(path).ok().map(|b| b as f64)
}

/// Refuses a need above what is available, with the numbers: `what` names the need
/// (`memory`, `disk space under DIR`), `fix` says what to change.
pub fn check_available(
    what: &str,
    need: f64,
    available: Option<f64>,
    fix: &str,
) -> Result<(), String> {
    match available {
        Some(have) if need > have => Err(format!(
            "the study needs about {} of {what}, more than the {} available: {fix}",
            human_bytes(need),
            human_bytes(have)
        )),
        _ => Ok(()),
    }
}

/// Most memory a subset study's level may take while it runs (its runs' standard normals,
/// their records, and the labels of every run so far that the saved state holds).
pub const MAX_SUBSET_BYTES: f64 = 2.0e9;
/// Bytes of one standard normal of a subset level's run, counting the copies held while a
/// level runs (the level's samples, its chains' states and the next level's seeds).
const BYTES_PER_SUBSET_NORMAL: f64 = 3.0 * 8.0;
/// Bytes of one subset run's record while its level's part is assembled, besides its normals.
const BYTES_PER_SUBSET_RECORD: f64 = 512.0;
/// Bytes of one run's label in a subset study's saved state, held for every run of every
/// level and written as JSON after each level (measured: about 110 B a run on disk).
const BYTES_PER_SUBSET_LABEL: f64 = 200.0;

/// The memory a subset study takes at most: `runs_per_level` runs of `normals` standard
/// normals (and `factors` factors) a level, over at most `max_levels` levels.
pub fn subset_bytes(runs_per_level: u64, normals: usize, factors: usize, max_levels: u64) -> f64 {
    let n = runs_per_level as f64;
    let per_run =
        normals as f64 * BYTES_PER_SUBSET_NORMAL + BYTES_PER_SUBSET_RECORD + 8.0 * factors as f64;
    n * per_run + n * max_levels as f64 * BYTES_PER_SUBSET_LABEL
}

/// A subset study's share of the budget: level `j` is part `j`, so a level holds at most
/// [`MAX_CHUNK_SIZE`] runs, and its memory ([`subset_bytes`]) is at most
/// [`MAX_SUBSET_BYTES`].
pub fn check_subset(
    runs_per_level: u64,
    normals: usize,
    factors: usize,
    max_levels: u64,
    budget: &mut Budget,
) -> Result<(), String> {
    if runs_per_level > MAX_CHUNK_SIZE {
        return Err(format!(
            "design.samples_per_level = {runs_per_level}: expected at most {MAX_CHUNK_SIZE} \
             runs per level (a level is one part, whose records are held in memory until it \
             is written)"
        ));
    }
    let bytes = subset_bytes(runs_per_level, normals, factors, max_levels);
    if bytes > MAX_SUBSET_BYTES {
        let one = subset_bytes(1, normals, factors, max_levels);
        return Err(format!(
            "design.samples_per_level = {runs_per_level}: levels of {runs_per_level} runs of \
             {normals} standard normals each take about {} while they run (with \
             design.max_levels = {max_levels}), more than the {} a study may take: expected \
             at most about {} runs per level, or fewer levels",
            human_bytes(bytes),
            human_bytes(MAX_SUBSET_BYTES),
            (MAX_SUBSET_BYTES / one).floor()
        ));
    }
    budget.subset_bytes = bytes;
    Ok(())
}

/// The fastest ringing mode (damping ratio below [`RINGING_DAMPING_RATIO`]) of the
/// configuration's two planes: its name and frequency, Hz.
fn fastest_mode(model: &TankerModel) -> Option<(String, f64)> {
    let mut best: Option<(String, f64)> = None;
    for (plane, params) in [("roll", &model.roll), ("pitch", &model.pitch)] {
        for mode in LinearPlane::new(params, model.cargo).modes() {
            if mode.frequency.is_finite()
                && mode.damping_ratio < RINGING_DAMPING_RATIO
                && best.as_ref().is_none_or(|b| mode.frequency > b.1)
            {
                best = Some((format!("{plane} plane"), mode.frequency));
            }
        }
    }
    best
}

/// `x` to four significant digits, without trailing zeros (for messages).
pub fn round_sig(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    // Huge and tiny values in scientific notation (1e13, not fourteen digits).
    if !(1e-6..1e12).contains(&x.abs()) {
        let s = format!("{x:.3e}");
        let (mantissa, exponent) = s.split_once('e').expect("an exponent");
        let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
        return format!("{mantissa}e{exponent}");
    }
    let digits = 4 - 1 - x.abs().log10().floor() as i32;
    if digits <= 0 {
        return format!("{:.0}", x);
    }
    let s = format!("{x:.*}", digits as usize);
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_for_people() {
        assert_eq!(round_sig(0.6000000000000001), "0.6");
        assert_eq!(round_sig(36.3636), "36.36");
        assert_eq!(round_sig(12345.0), "12345");
        assert_eq!(round_sig(1e13), "1e13");
        assert_eq!(round_sig(-2.5e-300), "-2.5e-300");
        assert_eq!(round_sig(1.23456e20), "1.235e20");
        assert_eq!(human_bytes(512.0), "512 B");
        assert_eq!(human_bytes(64.0e6), "64 MB");
        assert_eq!(human_bytes(1.5e9), "1.5 GB");
    }

    #[test]
    fn subset_levels_are_budgeted() {
        let mut b = Budget::default();
        // The shipped wheel-lift study: 2000 runs of 236 normals, 12 levels.
        check_subset(2000, 236, 0, 12, &mut b).unwrap();
        assert!(
            b.subset_bytes > 1e7 && b.subset_bytes < 1e8,
            "{}",
            b.subset_bytes
        );
        let e = check_subset(MAX_CHUNK_SIZE + 1, 1, 0, 1, &mut b).unwrap_err();
        assert!(e.contains("design.samples_per_level = 1048577"), "{e}");
        let e = check_subset(1_000_000, 236, 0, 12, &mut b).unwrap_err();
        assert!(
            e.contains("design.max_levels = 12") && e.contains("2 GB"),
            "{e}"
        );
    }

    #[test]
    fn a_need_above_what_is_available_is_refused_with_the_numbers() {
        let e = check_available("memory", 3e9, Some(2e9), "expected fewer threads").unwrap_err();
        assert!(
            e.contains("3 GB of memory") && e.contains("2 GB available"),
            "{e}"
        );
        assert!(e.contains("expected fewer threads"), "{e}");
        check_available("memory", 1e9, Some(2e9), "").unwrap();
        // Unknown: not refused.
        check_available("memory", 1e18, None, "").unwrap();
        assert!(available_memory().is_some_and(|m| m > 0.0));
        assert!(available_disk(std::path::Path::new("no/such/folder")).is_some_and(|d| d > 0.0));
    }

    #[test]
    fn design_limits_name_their_keys() {
        let mut b = Budget::default();
        let e = check_design(10, 10, MAX_CHUNK_SIZE + 1, 1, &mut b).unwrap_err();
        assert!(e.contains("output.chunk_size"), "{e}");
        let e = check_design(MAX_RUNS + 1, 1, 4096, 1, &mut b).unwrap_err();
        assert!(e.contains("replicates"), "{e}");
        // Ten million cells pass: the summary holds a batch of them at a time.
        check_design(10_000_000, 10_000_000, 4096, 3, &mut b).unwrap();
        let batch = crate::summary::SUMMARY_BATCH_CELLS as f64;
        assert_eq!(b.summary_bytes, batch * (BYTES_PER_SUMMARY_ROW + 24.0));
        check_design(1000, 10, 4096, 2, &mut b).unwrap();
        let (parts, summary) = output_bytes(8192 * 2 + 1, 3, 8192);
        assert_eq!(parts, 3.0 * PART_BYTES_FIXED + 16385.0 * PART_BYTES_PER_RUN);
        assert_eq!(summary, SUMMARY_BYTES_FIXED + 3.0 * SUMMARY_BYTES_PER_CELL);
        assert_eq!(b.chunk_bytes, 1000.0 * (BYTES_PER_RECORD + 16.0));
    }
}
