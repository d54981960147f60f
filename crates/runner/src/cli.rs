//! The `slosh` command line.

use crate::budget::{human_bytes, round_sig};
use crate::error::UsageError;
use crate::exec::{self, RunOptions, Worker};
use crate::manifest::Manifest;
use crate::shard::Shard;
use crate::study::{Study, StudyError, level_index};
use crate::{budget, plot, results, show, slurm};
use anyhow::{Context, Result};
use clap::{Args, Parser, Subcommand};
use polars::prelude::*;
use slosh_core::{
    Cargo, GRAVITY, History, ParamError, Scheme, Section, SloshModel, TankParams, TankerModel,
    lagged_amplification_factors,
};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Rollover risk of partly filled road tankers: parameter sweeps and Monte-Carlo studies.
#[derive(Debug, Parser)]
#[command(name = "slosh", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Validate, expand and run a study; write every run and a per-cell summary.
    Run(RunArgs),
    /// Validate a study and print its design, an estimated run time and warnings.
    Check(StudyArg),
    /// Write the full time history of one run (and optionally plot it).
    Simulate(SimulateArgs),
    /// Print the slosh pendulum of a tank (frequencies, lengths, liquid mass and CG, the
    /// sloshing and fixed masses) and the default vehicle's static rollover threshold.
    Pendulum(PendulumArgs),
    /// (Re)build DIR/summary.parquet from every part under DIR/runs/ (after sharded runs).
    Merge(DirArg),
    /// Draw the summary of a results directory as a figure (PNG or SVG).
    Plot(PlotArgs),
    /// Print the per-cell summary of a results directory as a table or CSV.
    Show(ShowArgs),
    /// (Re)compute the sensitivity indices of a Saltelli or Morris study from DIR/runs/.
    Analyze(AnalyzeArgs),
    /// Run a study on a Slurm cluster as a job array plus a merge job.
    Submit(SubmitArgs),
    /// Reproduce the paper: run its studies, redraw its figures, write REPORT.md.
    Paper(crate::paper::PaperArgs),
}

#[derive(Debug, Args)]
struct StudyArg {
    /// The study file (TOML).
    study: PathBuf,
}

#[derive(Debug, Args)]
struct DirArg {
    /// A results directory.
    dir: PathBuf,
}

#[derive(Debug, Args)]
struct RunArgs {
    /// The study file (TOML).
    study: PathBuf,
    /// Results directory (default: the study's `[output] dir`).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Worker threads (default: one per core).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    threads: Option<u32>,
    /// Run the K-th of N interleaved shares of the study, e.g. 2/8.
    #[arg(long, value_name = "K/N")]
    shard: Option<String>,
    /// Continue an existing results directory, skipping the parts already written.
    #[arg(long)]
    resume: bool,
    /// No progress bar and no closing summary.
    #[arg(long)]
    quiet: bool,
}

#[derive(Debug, Args)]
struct SimulateArgs {
    /// The study file (TOML).
    study: PathBuf,
    /// The run to simulate (its design point and seed; in a subset study, its sample id).
    #[arg(long, default_value_t = 0)]
    run: u64,
    /// A subset study's results directory, whose design point is rerun by `--run` (default:
    /// the study's `[output] dir`).
    #[arg(long)]
    results: Option<PathBuf>,
    /// Output file: .parquet or .csv.
    #[arg(long)]
    out: PathBuf,
    /// Also draw the suspension forces and LLTR to this file (.png or .svg).
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Overwrite `--out` and `--plot` when they exist.
    #[arg(long)]
    force: bool,
}

#[derive(Debug, Args)]
struct PendulumArgs {
    /// Tank diameter, m (a circle's; an ellipse takes --width and --height).
    #[arg(long, allow_negative_numbers = true)]
    diameter: Option<f64>,
    /// Tank length, m.
    #[arg(long)]
    length: f64,
    /// Volume fill fraction, strictly between 0 and 1.
    #[arg(long)]
    fill: f64,
    /// Liquid density, kg/m^3.
    #[arg(long, default_value_t = 1000.0)]
    density: f64,
    /// The slosh model: `paper` (the whole liquid on the equivalent rectangular tank's
    /// pendulum) or `modal` (the tank's own first sloshing mode in each plane).
    #[arg(long, default_value = "paper")]
    model: String,
    /// The tank's section: `circle` (--diameter) or `ellipse` (--width, --height; modal).
    #[arg(long, default_value = "circle")]
    section: String,
    /// Width of an elliptic section, m.
    #[arg(long, allow_negative_numbers = true)]
    width: Option<f64>,
    /// Height of an elliptic section, m.
    #[arg(long, allow_negative_numbers = true)]
    height: Option<f64>,
    /// A full-height central longitudinal baffle (modal).
    #[arg(long)]
    longitudinal_baffle: bool,
    /// Equal compartments along the tank, by transverse bulkheads (modal).
    #[arg(long, default_value_t = 1)]
    compartments: u32,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  slosh plot results/example\n  slosh plot results/radius-sensitivity --x maneuver.radius --by tank.cargo --at tank.fill=0.5\n  slosh plot results/radius-sensitivity --heatmap tank.fill --at tank.cargo=sloshing --stat p_wheel_lift --out map.svg"
)]
struct PlotArgs {
    /// A results directory.
    dir: PathBuf,
    /// The factor on the horizontal axis (default: the first numeric factor).
    #[arg(long)]
    x: Option<String>,
    /// The summary metric drawn: lltr_max, lltr_front_max, lltr_rear_max, lltr_front_mean
    /// or lltr_rear_mean.
    #[arg(long, default_value = "lltr_max")]
    metric: String,
    /// One line per level of this factor, with a legend (default: one line per combination
    /// of the factors other than --x).
    #[arg(long, value_name = "KEY")]
    by: Option<String>,
    /// Draw a map over --x and this factor of one statistic (--stat) instead of lines.
    #[arg(long, value_name = "KEY2")]
    heatmap: Option<String>,
    /// The statistic of a heat map: mean, std, p05, p50, p95, max (of --metric),
    /// p_exceed, p_wheel_lift, p_outside_linear_range or n_failed.
    #[arg(long, default_value = "mean")]
    stat: String,
    /// Keep only the cells where factor KEY has the level VALUE (repeatable).
    #[arg(long, value_name = "KEY=VALUE")]
    at: Vec<String>,
    /// Output file: .png or .svg (default: DIR/summary.png).
    #[arg(long)]
    out: Option<PathBuf>,
}

#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  slosh show results/example\n  slosh show results/example --by tank.cargo --metric lltr_rear_max\n  slosh show results/example --csv > example.csv"
)]
struct ShowArgs {
    /// A results directory (complete, or still being written).
    dir: PathBuf,
    /// Sort the rows by these factors first, a blank line between the groups of the first.
    #[arg(long, value_name = "KEY", num_args = 1..)]
    by: Vec<String>,
    /// The summary metric shown: lltr_max, lltr_front_max, lltr_rear_max, lltr_front_mean
    /// or lltr_rear_mean.
    #[arg(long, default_value = "lltr_max")]
    metric: String,
    /// Print CSV with every digit instead of an aligned table.
    #[arg(long)]
    csv: bool,
}

#[derive(Debug, Args)]
struct AnalyzeArgs {
    /// A results directory of a Saltelli or Morris study.
    dir: PathBuf,
    /// A metric to analyse instead of the study's (repeatable): a run column such as
    /// lltr_max, or an indicator such as "lltr_max >= 0.6".
    #[arg(long = "metric", value_name = "EXPR")]
    metrics: Vec<String>,
    /// Bootstrap resamples (0: none).
    #[arg(long)]
    resamples: Option<usize>,
    /// Confidence level of the intervals, e.g. 0.95.
    #[arg(long)]
    confidence: Option<f64>,
}

#[derive(Debug, Args)]
struct SubmitArgs {
    /// The study file (TOML).
    study: PathBuf,
    /// Number of array tasks (shards).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    shards: u32,
    /// Results directory (default: the study's `[output] dir`).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Slurm partition.
    #[arg(long)]
    partition: Option<String>,
    /// Time limit of each array task.
    #[arg(long, value_name = "[D-]HH:MM:SS")]
    time: Option<String>,
    /// CPUs (worker threads) per array task.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    cpus_per_task: Option<u32>,
    /// Print the scripts instead of submitting them.
    #[arg(long)]
    dry_run: bool,
}

/// Runs the command line; returns the process exit code (0 ok, 1 failed runs or an
/// internal error, 2 bad input, 130 interrupted).
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    match dispatch(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            if is_user_error(&e) {
                ExitCode::from(2)
            } else {
                ExitCode::from(1)
            }
        }
    }
}

fn is_user_error(e: &anyhow::Error) -> bool {
    e.chain()
        .any(|c| c.is::<StudyError>() || c.is::<UsageError>() || c.is::<ParamError>())
}

fn dispatch(cli: Cli) -> Result<ExitCode> {
    match cli.command {
        Command::Run(a) => cmd_run(a),
        Command::Check(a) => cmd_check(&a.study),
        Command::Simulate(a) => cmd_simulate(a),
        Command::Pendulum(a) => cmd_pendulum(a),
        Command::Merge(a) => cmd_merge(&a.dir),
        Command::Plot(a) => cmd_plot(a),
        Command::Show(a) => cmd_show(a),
        Command::Analyze(a) => cmd_analyze(a),
        Command::Submit(a) => cmd_submit(a),
        Command::Paper(a) => crate::paper::cmd_paper(a),
    }
}

fn out_dir(study: &Study, out: Option<PathBuf>) -> PathBuf {
    out.unwrap_or_else(|| study.output.dir.clone())
}

/// `slosh run` ends with the summary table when the design has at most this many cells.
const SHOW_AFTER_RUN_CELLS: u64 = 20;

/// A pool of `threads` threads, at most one per core (default: one per core), for the
/// parallel work of a command before it starts its own pool.
fn threads_pool(threads: Option<u32>) -> Result<rayon::ThreadPool> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let threads = threads.map_or(cores, |t| (t as usize).min(cores));
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("starting the worker threads")
}

fn cmd_run(a: RunArgs) -> Result<ExitCode> {
    // Everything is validated before the results directory is touched.
    let shard: Shard = match &a.shard {
        Some(s) => s.parse().map_err(UsageError)?,
        None => Shard::ALL,
    };
    // Loading checks every cell of the design, in parallel: on the study's threads.
    let study = threads_pool(a.threads)?.install(|| Study::load(&a.study))?;
    if study.subset.is_some() && a.shard.is_some() {
        return Err(UsageError(format!(
            "--shard: {} is a subset study (design.method = \"subset\"), which runs a level \
             at a time and is not sharded; run it whole (with --threads)",
            a.study.display()
        ))
        .into());
    }
    if !a.quiet {
        for w in &study.warnings {
            eprintln!("warning: {w}");
        }
    }
    let out = out_dir(&study, a.out);
    let resume_hint = format!(
        "slosh run {} --out {}{} --resume",
        a.study.display(),
        out.display(),
        a.shard
            .as_ref()
            .map(|s| format!(" --shard {s}"))
            .unwrap_or_default()
    );
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        let resume_hint = resume_hint.clone();
        let unit = if study.subset.is_some() {
            "level"
        } else {
            "chunk"
        };
        // First Ctrl-C: finish the chunk in flight, then stop; a second one stops at once.
        ctrlc::set_handler(move || {
            if stop.swap(true, Ordering::SeqCst) {
                eprintln!("\nstopped; resume with: {resume_hint}");
                std::process::exit(130);
            }
            eprintln!("\nstopping after the {unit} in flight (Ctrl-C again to stop now)...");
        })
        .context("installing the Ctrl-C handler")?;
    }
    let opts = RunOptions {
        out: out.clone(),
        threads: a.threads.map(|t| t as usize),
        shard,
        resume: a.resume,
        progress: !a.quiet && std::env::var_os("CI").is_none(),
    };
    if study.subset.is_some() {
        return run_rare_event(&study, &opts, &stop, &resume_hint, a.quiet);
    }
    let report = exec::run_study(&study, &opts, &stop)?;
    let rate = report.computed as f64 / report.elapsed.as_secs_f64().max(1e-9);
    if report.interrupted {
        eprintln!(
            "interrupted: {} of {} runs of this shard are on disk; resume with:\n  {resume_hint}",
            report.skipped + report.computed,
            report.shard_runs,
        );
        return Ok(ExitCode::from(130));
    }
    let failed = report.failed_total.unwrap_or(report.failed_now);
    if !a.quiet {
        let threads = report.threads;
        let mut text = format!(
            "{}: {} runs{} ({} computed{}) in {} s on {} threads ({} runs/s); {} failed. \
             Runs: {}",
            study.name,
            report.shard_runs,
            if shard.count > 1 {
                format!(" in shard {shard}")
            } else {
                String::new()
            },
            report.computed,
            if report.skipped > 0 {
                format!(", {} already on disk", report.skipped)
            } else {
                String::new()
            },
            round_sig(round_2(report.elapsed.as_secs_f64())),
            threads,
            round_sig(round_2(rate)),
            failed,
            results::runs_dir(&out).display(),
        );
        if report.summary_written {
            text += &format!("; summary: {}", results::summary_path(&out).display());
            if let Ok(line) = headline(&out) {
                text += &format!(". {line}");
            }
            text += &format!(". Figures: slosh plot {}", out.display());
        } else {
            text += &format!(
                "; after every shard has finished: slosh merge {}",
                out.display()
            );
        }
        println!("{text}.");
        if report.summary_written && study.design.n_cells() <= SHOW_AFTER_RUN_CELLS {
            let summary = read_summary(&out)?;
            let table = show::table(&summary, &study.factor_names(), &[], "lltr_max", false)?;
            print!("{}", table.aligned());
        }
    }
    if failed > 0 {
        eprintln!("{failed} run(s) failed; their status column says why (e.g. a diverged scheme)");
        if study.analysis.is_some() && report.summary_written {
            eprintln!(
                "no sensitivity analysis: the indices need every run of the design (slosh \
                 analyze {} names the failed runs)",
                out.display()
            );
        }
        return Ok(ExitCode::from(1));
    }
    if study.analysis.is_some() {
        if report.summary_written {
            let (analysis, settings) = crate::analysis::sensitivity::analyze_dir(
                &out,
                &crate::analysis::sensitivity::Overrides::default(),
            )?;
            if !a.quiet {
                print!(
                    "{}",
                    crate::analysis::sensitivity::table(&analysis, settings.confidence)
                );
                println!(
                    "Sensitivity: {} and {}",
                    out.join(crate::analysis::sensitivity::FIGURE_FILE)
                        .display(),
                    out.join(match analysis.indices {
                        crate::analysis::sensitivity::Indices::Sobol(_) => {
                            crate::analysis::sensitivity::SENSITIVITY_FILE
                        }
                        crate::analysis::sensitivity::Indices::Morris(_) => {
                            crate::analysis::sensitivity::MORRIS_FILE
                        }
                    })
                    .display()
                );
            }
        } else if !a.quiet {
            println!(
                "Sensitivity indices: after every shard has finished, slosh merge {0} then \
                 slosh analyze {0}",
                out.display()
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn cmd_analyze(a: AnalyzeArgs) -> Result<ExitCode> {
    use crate::analysis::sensitivity as sa;
    let overrides = sa::Overrides {
        metrics: a.metrics,
        resamples: a.resamples,
        confidence: a.confidence,
    };
    let (analysis, settings) = sa::analyze_dir(&a.dir, &overrides)?;
    print!("{}", sa::table(&analysis, settings.confidence));
    let files = sa::tables(&analysis)?
        .into_iter()
        .map(|(name, _)| a.dir.join(name).display().to_string())
        .chain(std::iter::once(
            a.dir.join(sa::FIGURE_FILE).display().to_string(),
        ))
        .collect::<Vec<_>>();
    println!("Wrote {}", files.join(", "));
    Ok(ExitCode::SUCCESS)
}

/// `slosh run` on a subset study: the levels, then the estimate.
fn run_rare_event(
    study: &Study,
    opts: &RunOptions,
    stop: &AtomicBool,
    resume_hint: &str,
    quiet: bool,
) -> Result<ExitCode> {
    use crate::analysis::rare_event::{self, Ending};
    let opts = RunOptions {
        // One line per level instead of a bar.
        progress: !quiet,
        ..opts.clone()
    };
    let report = rare_event::run_subset(study, &opts, stop)?;
    match &report.ending {
        Ending::Converged(result) => {
            if !quiet {
                println!(
                    "{}",
                    rare_event::summary_text(study, &opts.out, &report, result)
                );
            }
            Ok(ExitCode::SUCCESS)
        }
        Ending::NotReached(message) => {
            eprintln!(
                "error: {}: design.threshold = {}: {message}. The {} runs of the {} level(s) \
                 and the tail curve up to the highest threshold reached are in {}",
                study.path.display(),
                study.subset.as_ref().map_or(f64::NAN, |s| s.threshold),
                report.runs,
                report.levels,
                opts.out.join(rare_event::RESULT_FILE).display()
            );
            Ok(ExitCode::from(2))
        }
        Ending::Interrupted => {
            eprintln!(
                "interrupted after {} completed level(s) ({} runs); resume with:\n  \
                 {resume_hint}",
                report.levels, report.runs
            );
            Ok(ExitCode::from(130))
        }
    }
}

/// One sentence on the worst cell of a summary.
fn headline(dir: &Path) -> Result<String> {
    let summary = read_summary(dir)?;
    let worst = summary.column("lltr_max_max")?.f64()?.max();
    let mean = summary.column("lltr_max_mean")?.f64()?.max();
    let lift = summary.column("p_wheel_lift")?.f64()?.max();
    Ok(format!(
        "Largest max LLTR {}; largest cell mean of max LLTR {}; largest wheel-lift \
         probability {}",
        round_sig(worst.unwrap_or(f64::NAN)),
        round_sig(mean.unwrap_or(f64::NAN)),
        round_sig(lift.unwrap_or(f64::NAN))
    ))
}

fn read_summary(dir: &Path) -> Result<DataFrame> {
    let path = results::summary_path(dir);
    let file = std::fs::File::open(&path).with_context(|| format!("opening {}", path.display()))?;
    Ok(ParquetReader::new(file).finish()?)
}

fn cmd_check(path: &Path) -> Result<ExitCode> {
    let study = Study::load(path)?;
    let d = &study.design;
    println!("study {} ({})", study.name, path.display());
    if let Some(desc) = &study.description {
        println!("  {}", desc.trim());
    }
    let base = &study.base;
    println!(
        "  cargo {}, scheme {}, dt {} s, fill {}, maneuver {}",
        base.cargo.as_str(),
        base.solver.scheme.as_str(),
        round_sig(base.solver.dt),
        round_sig(base.tank.fill),
        base.maneuver.kind.as_str()
    );
    if let Some(srt) = study.static_rollover_threshold() {
        println!(
            "  {} slosh model; static rollover threshold {:.4} g rigid, {:.4} g sloshing",
            base.tank.slosh_model.as_str(),
            srt.rigid,
            srt.sloshing
        );
    }
    if study.factors.is_empty() {
        println!("  no factors: one cell");
    }
    if let Some(s) = &study.subset {
        let inputs = study.normal_inputs().map_err(UsageError)?;
        println!(
            "  subset simulation of P({} >= {}): {} runs per level, p0 {}, at most {} levels; \
             {} standard normals per run ({} of speed noise)",
            s.metric,
            s.threshold,
            s.settings.samples_per_level,
            s.settings.p0,
            s.settings.max_levels,
            inputs.len(),
            inputs.profile_len()
        );
        println!(
            "  about {} runs per factor of {} in probability after level 0",
            (s.settings.samples_per_level as f64 * (1.0 - s.settings.p0)).round(),
            round_sig(1.0 / s.settings.p0)
        );
    }
    match &study.design_spec {
        slosh_sampler::DesignSpec::Random {
            method,
            samples,
            factors,
        } => {
            let method = format!("{method:?}").to_lowercase();
            println!("  random design: {method}, {samples} point(s)");
            for ((key, dist), factor) in factors.iter().zip(&study.factors) {
                match &factor.labels {
                    Some(levels) => println!(
                        "  factor {key}: one of {}, each equally likely",
                        levels.join(", ")
                    ),
                    None => println!("  factor {key}: {dist}"),
                }
            }
        }
        slosh_sampler::DesignSpec::Saltelli(spec) => {
            let dim = spec.factors.len() as u64;
            let (k, formula) = if spec.second_order {
                (2 * dim + 2, "N (2D+2)")
            } else {
                (dim + 2, "N (D+2)")
            };
            println!(
                "  saltelli design: N = {} base points, D = {dim} factors, R = {} scramble(s){}: \
                 {formula} x R = {} x {k} x {} = {} runs",
                spec.samples,
                spec.scrambles,
                if spec.second_order {
                    ", second order"
                } else {
                    ""
                },
                spec.samples,
                spec.scrambles,
                d.n_runs()
            );
            for (key, dist) in &spec.factors {
                println!("  factor {key}: {dist}");
            }
        }
        slosh_sampler::DesignSpec::Morris(spec) => {
            let dim = spec.factors.len() as u64;
            println!(
                "  morris design: r = {} trajectories on {} levels, D = {dim} factors: \
                 r (D+1) = {} runs",
                spec.trajectories,
                spec.levels,
                d.n_runs()
            );
            for (key, dist) in &spec.factors {
                println!("  factor {key}: {dist}");
            }
        }
        _ => {
            for (i, f) in study.factors.iter().enumerate() {
                let mut seen: Vec<f64> = Vec::new();
                for c in 0..d.n_cells().min(100_000) {
                    let v = d.cell_factors(c)[i];
                    if !seen.contains(&v) {
                        seen.push(v);
                    }
                }
                let levels: Vec<String> = seen
                    .iter()
                    .map(|v| match &f.labels {
                        Some(l) => l[level_index(*v, l.len())].clone(),
                        None => round_sig(*v),
                    })
                    .collect();
                println!(
                    "  factor {}: {} level(s): {}",
                    f.key,
                    levels.len(),
                    levels.join(", ")
                );
            }
        }
    }
    let runs = d.n_runs();
    let chunks = runs.div_ceil(study.output.chunk_size);
    if study.subset.is_none() {
        println!(
            "  {} cell(s) x {} replicate(s) = {} run(s), in {} part(s) of up to {} runs",
            d.n_cells(),
            d.replicates(),
            runs,
            chunks,
            study.output.chunk_size
        );
    }
    println!("  output: {}", study.output.dir.display());
    if let Some(an) = &study.analysis {
        let metrics: Vec<String> = an.metrics.iter().map(|m| format!("\"{m}\"")).collect();
        println!(
            "  analysis: metrics {}, {} bootstrap resamples, confidence {}",
            metrics.join(", "),
            an.resamples,
            an.confidence
        );
    }
    let b = &study.budget;
    println!(
        "  per run: {} s simulated, {} samples{}; memory: {} of inputs per thread, {} per \
         part, {} for the summary",
        round_sig(b.run_seconds),
        b.samples_per_run,
        if b.rk4_steps_per_run > 0.0 {
            format!(", {:.3e} RK4 steps", b.rk4_steps_per_run)
        } else {
            String::new()
        },
        human_bytes(b.input_bytes_per_thread),
        human_bytes(b.chunk_bytes),
        human_bytes(b.summary_bytes)
    );

    // Time a few runs to estimate the whole.
    let mut worker = Worker::new(&study);
    let sample: Vec<u64> = if d.place(0).is_some() {
        // A sensitivity design's neighbouring runs share most factors (and often a plant):
        // time runs spread over the whole design, as the study will meet them.
        let n = d.n_runs().min(8);
        (0..n).map(|k| k * d.n_runs() / n).collect()
    } else {
        (0..d.n_cells().min(3))
            .map(|c| c * d.replicates())
            .collect()
    };
    let t0 = Instant::now();
    let mut failed = Vec::new();
    for &r in &sample {
        if let Err(e) = worker.run(r).outcome {
            failed.push(format!("run {r} fails: {e}"));
        }
    }
    let per_run = t0.elapsed().as_secs_f64() / sample.len().max(1) as f64;
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let total = per_run * runs as f64 / threads as f64;
    println!(
        "  estimated run time: {}{} on {threads} threads ({} ms per run, from {} sample \
         run(s))",
        human_duration(total),
        if study.subset.is_some() {
            " per level"
        } else {
            ""
        },
        round_sig(round_2(per_run * 1e3)),
        sample.len()
    );
    let (part_bytes, summary_bytes) =
        crate::budget::output_bytes(runs, d.n_cells(), study.output.chunk_size);
    println!(
        "  in all: {runs} run(s), about {} on {threads} threads, about {} on disk ({} of \
         parts, {} of summary)",
        human_duration(total),
        human_bytes(round_2(part_bytes + summary_bytes)),
        human_bytes(round_2(part_bytes)),
        human_bytes(round_2(summary_bytes))
    );

    let mut warnings = failed;
    warnings.extend(study.warnings.iter().cloned());
    if let Some(w) = exec::describe_out_dir(&study.output.dir) {
        warnings.push(w);
    }
    let mut plants_checked = 0;
    for c in 0..d.n_cells().min(1000) {
        let Ok(config) = study.config_for(&d.cell_factors(c)) else {
            continue;
        };
        if config.solver.scheme != Scheme::PaperLagged {
            continue;
        }
        plants_checked += 1;
        if let Ok(model) = TankerModel::new(&config.vehicle, &config.tank, config.cargo) {
            let (r, p) = lagged_amplification_factors(&model, config.solver.dt);
            if r > 1.0 || p > 1.0 {
                warnings.push(format!(
                    "cell {c}: the paper-lagged scheme's amplification factor is {r:.4} (roll), \
                     {p:.4} (pitch) at dt = {} s: above 1 every run will diverge; use exact-foh",
                    config.solver.dt
                ));
                if warnings.len() > 5 {
                    break;
                }
            }
        }
        if plants_checked > 50 {
            break;
        }
    }
    if base.solver.scheme == Scheme::ExactZoh {
        warnings.push("exact-zoh holds inputs constant over a step: first order in dt".into());
    }
    if base.cargo == Cargo::Sloshing && base.solver.scheme == Scheme::Rk4 {
        warnings.push("rk4 integrates the nonlinear equations: much slower than exact-foh".into());
    }
    if warnings.is_empty() {
        println!("no warnings");
    } else {
        println!("warnings:");
        for w in warnings {
            println!("  - {w}");
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// `x` to two significant digits (for estimates).
fn round_2(x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let scale = 10f64.powf(x.abs().log10().floor() - 1.0);
    (x / scale).round() * scale
}

fn human_duration(s: f64) -> String {
    if s < 120.0 {
        format!("{} s", round_sig(round_2(s)))
    } else if s < 7200.0 {
        format!("{:.1} min", s / 60.0)
    } else {
        format!("{:.1} h", s / 3600.0)
    }
}

fn cmd_simulate(a: SimulateArgs) -> Result<ExitCode> {
    let study = Study::load(&a.study)?;
    let n_runs = study.design.n_runs();
    if a.results.is_some() && study.subset.is_none() {
        return Err(UsageError(format!(
            "--results: only for a subset study (design.method = \"subset\"); {} is not one",
            a.study.display()
        ))
        .into());
    }
    if a.run >= n_runs && study.subset.is_none() {
        return Err(UsageError(format!(
            "--run {}: expected a run index below {n_runs}, the study's run count",
            a.run
        ))
        .into());
    }
    let ext = a.out.extension().and_then(|e| e.to_str()).unwrap_or("");
    if !matches!(ext, "parquet" | "csv") {
        return Err(UsageError(format!(
            "--out {}: expected a file name ending in .parquet or .csv",
            a.out.display()
        ))
        .into());
    }
    if let Some(p) = &a.plot
        && plot::Format::of(p).is_none()
    {
        return Err(UsageError(format!(
            "--plot {}: expected a .png or .svg file",
            p.display()
        ))
        .into());
    }
    for (option, path) in [("--out", Some(&a.out)), ("--plot", a.plot.as_ref())] {
        if let Some(path) = path {
            check_new_file(option, path, a.force)?;
        }
    }
    let mut worker = Worker::new(&study);
    let factors = if study.subset.is_some() {
        // A subset run: its standard normals, from its stream or the results folder.
        let (_, inputs, _) = crate::analysis::rare_event::simulation(&study)?;
        let dir = a
            .results
            .clone()
            .unwrap_or_else(|| study.output.dir.clone());
        let u = crate::analysis::rare_event::normals_of_run(&study, &inputs, &dir, a.run)?;
        worker
            .prepare_normals(&inputs, &u)
            .map_err(|e| anyhow::anyhow!("run {}: {e}", a.run))?
            .0
    } else {
        let point = study.design.point(a.run);
        worker
            .prepare(&point.factors, point.seed)
            .map_err(|e| anyhow::anyhow!("run {}: {e}", a.run))?;
        point.factors
    };
    let config = study.config_for(&factors).map_err(UsageError)?;
    let sim = worker.simulator().expect("prepared");
    let inputs = worker.inputs();
    let mut history = History::default();
    let outcome = sim.run(&inputs.excitation(), &mut history);
    let h = &history.samples;
    let n = h.len();
    let col =
        |f: &dyn Fn(&slosh_core::StepOutput) -> f64| -> Vec<f64> { h.iter().map(f).collect() };
    let rigid = config.cargo == Cargo::Rigid;
    let t = col(&|s| s.t);
    let forces: Vec<Vec<f64>> = (0..4).map(|k| col(&|s| s.forces[k])).collect();
    let forces_kn: Vec<Vec<f64>> = forces
        .iter()
        .map(|f| f.iter().map(|x| x / 1e3).collect())
        .collect();
    let lltr_front = col(&|s| s.lltr_front);
    let lltr_rear = col(&|s| s.lltr_rear);
    let columns: Vec<(&str, Vec<f64>)> = vec![
        ("t", t.clone()),
        ("s", inputs.s[..n].to_vec()),
        ("v", inputs.v[..n].to_vec()),
        ("a_roll", inputs.a_roll[..n].to_vec()),
        ("a_pitch", inputs.a_pitch[..n].to_vec()),
        (
            "phi_roll",
            col(&|s| if rigid { s.roll[2] } else { s.roll[0] }),
        ),
        ("theta_roll", col(&|s| s.roll[2])),
        (
            "phi_pitch",
            col(&|s| if rigid { s.pitch[2] } else { s.pitch[0] }),
        ),
        ("theta_pitch", col(&|s| s.pitch[2])),
        ("f_fl", forces[0].clone()),
        ("f_fr", forces[1].clone()),
        ("f_rl", forces[2].clone()),
        ("f_rr", forces[3].clone()),
        ("lltr_front", lltr_front.clone()),
        ("lltr_rear", lltr_rear.clone()),
    ];
    let view: Vec<(&str, &[f64])> = columns.iter().map(|(k, v)| (*k, v.as_slice())).collect();
    results::write_history(&a.out, &view)?;
    if let Some(png) = &a.plot {
        let title = format!(
            "{} run {} ({} cargo{})",
            study.name,
            a.run,
            config.cargo.as_str(),
            describe_point(&study, &factors)
        );
        plot::plot_history(
            png,
            &title,
            &t,
            [&forces_kn[0], &forces_kn[1], &forces_kn[2], &forces_kn[3]],
            &lltr_front,
            &lltr_rear,
        )?;
    }
    match outcome {
        Ok(m) => {
            println!(
                "run {}{}: {} samples to {}; max LLTR {:.4} ({} axle at t = {:.2} s){}; \
                 smallest axle loads {:.3} (front) and {:.3} (rear) of static{}",
                a.run,
                {
                    let point = describe_point(&study, &factors);
                    match point.strip_prefix(", ") {
                        Some(p) => format!(" ({p})"),
                        None => String::new(),
                    }
                },
                n,
                a.out.display(),
                m.lltr_max,
                m.peak_axle.as_str(),
                m.t_peak,
                m.wheel_lift
                    .map(|l| format!("; a {} wheel lifts at t = {:.2} s", l.axle.as_str(), l.time))
                    .unwrap_or_default(),
                m.axle_load_min_front,
                m.axle_load_min_rear,
                if m.axle_unload {
                    ": an axle unloads"
                } else {
                    ""
                }
            );
            Ok(ExitCode::SUCCESS)
        }
        Err(e) => {
            eprintln!(
                "run {} failed: {e}; the {n} samples before it were written",
                a.run
            );
            Ok(ExitCode::from(1))
        }
    }
}

/// A file a command is about to write: its folder must exist (or be creatable), and an
/// existing file is replaced only with `--force`.
fn check_new_file(option: &str, path: &Path, force: bool) -> Result<()> {
    if path.is_dir() {
        return Err(UsageError(format!(
            "{option} {}: is a directory; expected a file name",
            path.display()
        ))
        .into());
    }
    if path.exists() && !force {
        return Err(UsageError(format!(
            "{option} {}: exists; pass --force to overwrite it, or choose another name",
            path.display()
        ))
        .into());
    }
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        let mut ancestor = Some(parent);
        while let Some(a) = ancestor {
            if a.exists() {
                if !a.is_dir() {
                    return Err(UsageError(format!(
                        "{option} {}: {} is a file, not a folder",
                        path.display(),
                        a.display()
                    ))
                    .into());
                }
                break;
            }
            ancestor = a.parent();
        }
    }
    Ok(())
}

fn describe_point(study: &Study, values: &[f64]) -> String {
    study
        .factors
        .iter()
        .zip(values)
        .map(|(f, v)| match &f.labels {
            Some(l) => format!(", {} = {}", f.key, l[level_index(*v, l.len())]),
            None => format!(", {} = {}", f.key, round_sig(*v)),
        })
        .collect()
}

fn cmd_pendulum(a: PendulumArgs) -> Result<ExitCode> {
    let usage = |m: String| anyhow::Error::from(UsageError(m));
    let slosh_model = SloshModel::from_name(&a.model).ok_or_else(|| {
        usage(format!(
            "--model {}: expected one of {}",
            a.model,
            SloshModel::NAMES.join(", ")
        ))
    })?;
    let (section, diameter) = match a.section.as_str() {
        "circle" => {
            let d = a.diameter.ok_or_else(|| {
                usage("--diameter: required for a circular section (--section circle)".into())
            })?;
            for (option, given) in [("--width", a.width), ("--height", a.height)] {
                if given.is_some() {
                    return Err(usage(format!(
                        "{option}: for an elliptic section (--section ellipse); a circle takes \
                         --diameter"
                    )));
                }
            }
            (Section::Circle, d)
        }
        "ellipse" => {
            let (Some(width), Some(height)) = (a.width, a.height) else {
                return Err(usage(
                    "--section ellipse: expected --width W and --height H".into(),
                ));
            };
            if a.diameter.is_some() {
                return Err(usage(
                    "--diameter: for a circular section; an ellipse takes --width and --height"
                        .into(),
                ));
            }
            // The diameter is not used by an ellipse; the height keeps it meaningful.
            (Section::Ellipse { width, height }, height)
        }
        other => {
            return Err(usage(format!(
                "--section {other}: expected circle or ellipse"
            )));
        }
    };
    let tank = TankParams {
        diameter,
        length: a.length,
        fill: a.fill,
        density: a.density,
        slosh_model,
        section,
        longitudinal_baffle: a.longitudinal_baffle,
        compartments: a.compartments,
        ..TankParams::default()
    };
    let size = match section {
        Section::Circle => format!("--diameter {diameter}"),
        Section::Ellipse { width, height } => format!("--width {width} --height {height}"),
    };
    let tank_error = |e: ParamError| {
        let option = e.field.trim_start_matches("tank.");
        usage(match option {
            "diameter" | "length" | "fill" | "density" | "width" | "height" | "compartments" => {
                format!(
                    "--{option} {}: expected {}",
                    slosh_core::error::shown(e.value),
                    e.expected
                )
            }
            "section" => format!("--section {}: expected {}", a.section, e.expected),
            "longitudinal_baffle" => format!("--longitudinal-baffle: expected {}", e.expected),
            // The tank's centre height is fixed here: a tank too large for it is the
            // size's fault.
            "center_height" => format!(
                "{size}: expected a section at most {} m high, twice the tank's centre height \
                 above the ground ({} m)",
                2.0 * tank.center_height,
                tank.center_height
            ),
            other => format!(
                "{size} --length {} --fill {} --density {}: the tank's {other} is {}: \
                 expected {}",
                a.length, a.fill, a.density, e.value, e.expected
            ),
        })
    };
    let p = tank.slosh(GRAVITY).map_err(tank_error)?;
    let (vehicle, _) = slosh_core::Preset::Default.params();
    let srt = TankerModel::new(&vehicle, &tank, Cargo::Sloshing)
        .map_err(tank_error)?
        .static_rollover_threshold();
    let depth_ratio = p.depth / p.section_height;
    if a.json {
        let v = serde_json::json!({
            "depth": p.depth,
            "free_surface_width": p.free_surface_width,
            "liquid_mass": p.liquid_mass,
            "cg_depth": p.cg_depth,
            "roll_frequency": p.roll_frequency,
            "roll_pendulum_length": p.roll_pendulum_length,
            "pitch_frequency": p.pitch_frequency,
            "pitch_pendulum_length": p.pitch_pendulum_length,
            "model": p.model.as_str(),
            "roll_sloshing_mass": p.roll.sloshing_mass,
            "roll_fixed_mass": p.roll.fixed_mass,
            "roll_fixed_mass_height": p.roll.fixed_mass_height,
            "roll_hinge_height": p.roll.hinge_height,
            "pitch_sloshing_mass": p.pitch.sloshing_mass,
            "pitch_fixed_mass": p.pitch.fixed_mass,
            "pitch_fixed_mass_height": p.pitch.fixed_mass_height,
            "pitch_hinge_height": p.pitch.hinge_height,
            "depth_ratio": depth_ratio,
            "srt_rigid": srt.rigid,
            "srt_sloshing": srt.sloshing,
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        let shape = match section {
            Section::Circle => format!("D = {diameter} m"),
            Section::Ellipse { width, height } => format!("ellipse {width} m x {height} m"),
        };
        println!(
            "tank {shape}, length {} m, fill {}, density {} kg/m^3, {} compartment(s){}; \
             {} slosh model",
            a.length,
            a.fill,
            a.density,
            a.compartments,
            if a.longitudinal_baffle {
                ", longitudinal baffle"
            } else {
                ""
            },
            p.model.as_str()
        );
        println!(
            "  liquid depth            {:10.4} m ({:.4} of the section height)",
            p.depth, depth_ratio
        );
        println!("  free-surface width      {:10.4} m", p.free_surface_width);
        println!("  liquid mass             {:10.1} kg", p.liquid_mass);
        println!("  CG below the surface    {:10.4} m", p.cg_depth);
        for (name, frequency, length, plane) in [
            ("roll ", p.roll_frequency, p.roll_pendulum_length, &p.roll),
            (
                "pitch",
                p.pitch_frequency,
                p.pitch_pendulum_length,
                &p.pitch,
            ),
        ] {
            println!("  {name} slosh frequency   {frequency:10.4} Hz");
            println!("  {name} pendulum length   {length:10.4} m");
            println!(
                "  {name} sloshing mass     {:10.1} kg ({:.4} of the liquid)",
                plane.sloshing_mass,
                plane.sloshing_mass / p.liquid_mass
            );
            println!(
                "  {name} hinge height      {:10.4} m above the tank axis",
                plane.hinge_height
            );
            println!(
                "  {name} fixed mass        {:10.1} kg at {:.4} m above the tank axis",
                plane.fixed_mass, plane.fixed_mass_height
            );
        }
        println!(
            "  static rollover threshold of the default vehicle: {:.4} g rigid, {:.4} g \
             sloshing",
            srt.rigid, srt.sloshing
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn cmd_merge(dir: &Path) -> Result<ExitCode> {
    if dir.join(crate::analysis::rare_event::STATE_FILE).is_file() {
        return Err(UsageError(format!(
            "{}: a subset study, which is not sharded and has no per-cell summary: its result \
             is {}; to finish it, slosh run STUDY --out {} --resume",
            dir.display(),
            dir.join(crate::analysis::rare_event::RESULT_FILE).display(),
            dir.display()
        ))
        .into());
    }
    let (summary, missing, failed) = exec::merge(dir)?;
    println!(
        "{}: summary of {} cell(s) written to {}",
        dir.display(),
        summary.height(),
        results::summary_path(dir).display()
    );
    if missing > 0 {
        eprintln!(
            "incomplete: {missing} part(s) are missing, so the summary covers only the finished \
             runs; rerun the missing shards with --resume, then merge again"
        );
        return Ok(ExitCode::from(1));
    }
    if failed > 0 {
        eprintln!("{failed} run(s) failed; their status column says why");
        return Ok(ExitCode::from(1));
    }
    Ok(ExitCode::SUCCESS)
}

fn cmd_plot(a: PlotArgs) -> Result<ExitCode> {
    exec::require_results_dir(&a.dir)?;
    let manifest = Manifest::read(&a.dir)?;
    let names = manifest.factor_names();
    if names.is_empty() {
        return Err(UsageError(format!(
            "{}: the study has no factors, so there is nothing to plot against",
            a.dir.display()
        ))
        .into());
    }
    show::check_metric("--metric", &a.metric)?;
    let factor = |option: &str, key: &str| -> Result<&crate::study::Factor> {
        manifest
            .factors
            .iter()
            .find(|f| f.key == key)
            .ok_or_else(|| {
                UsageError(format!(
                    "{option} {key}: expected one of the study's factors: {}",
                    names.join(", ")
                ))
                .into()
            })
    };
    let x = match &a.x {
        Some(x) => factor("--x", x)?,
        None => manifest
            .factors
            .iter()
            .find(|f| f.labels.is_none() && Some(&f.key) != a.heatmap.as_ref())
            .unwrap_or(&manifest.factors[0]),
    };
    let by = a.by.as_deref().map(|k| factor("--by", k)).transpose()?;
    let second = a
        .heatmap
        .as_deref()
        .map(|k| factor("--heatmap", k))
        .transpose()?;
    for (option, f) in [("--by", by), ("--heatmap", second)] {
        if let Some(f) = f
            && f.key == x.key
        {
            return Err(UsageError(format!(
                "{option} {}: the same factor as --x; expected another of: {}",
                f.key,
                names.join(", ")
            ))
            .into());
        }
    }
    if by.is_some() && second.is_some() {
        return Err(UsageError(
            "--by and --heatmap: expected one of them (a heat map has no lines)".into(),
        )
        .into());
    }
    let stat_column = if [
        "p_exceed",
        "p_wheel_lift",
        "p_outside_linear_range",
        "n_failed",
    ]
    .contains(&a.stat.as_str())
    {
        a.stat.clone()
    } else if crate::results::STAT_SUFFIXES.contains(&a.stat.as_str()) {
        format!("{}_{}", a.metric, a.stat)
    } else {
        return Err(UsageError(format!(
            "--stat {}: expected one of {}, p_exceed, p_wheel_lift, p_outside_linear_range, \
             n_failed",
            a.stat,
            crate::results::STAT_SUFFIXES.join(", ")
        ))
        .into());
    };
    let out = a.out.unwrap_or_else(|| a.dir.join("summary.png"));
    if plot::Format::of(&out).is_none() {
        return Err(UsageError(format!(
            "--out {}: expected a file name ending in .png or .svg",
            out.display()
        ))
        .into());
    }
    check_new_file("--out", &out, true)?;
    let (summary, source) = show::current_summary(&a.dir, &manifest)?;
    let texts: Vec<(String, Vec<String>)> = names
        .iter()
        .map(|k| Ok((k.clone(), plot::factor_texts(&summary, k)?)))
        .collect::<Result<_>>()?;
    let levels = |key: &str| -> Vec<String> {
        let mut seen: Vec<String> = Vec::new();
        for t in &texts.iter().find(|(k, _)| k == key).expect("a factor").1 {
            if !seen.contains(t) {
                seen.push(t.clone());
            }
        }
        seen
    };
    // --at KEY=VALUE: keep the rows at that level (compared as printed: names, or numbers
    // to four significant digits).
    let mut fixed: Vec<String> = Vec::new();
    let mut rows: Vec<usize> = (0..summary.height()).collect();
    for at in &a.at {
        let Some((key, value)) = at.split_once('=') else {
            return Err(UsageError(format!("--at {at}: expected KEY=VALUE")).into());
        };
        let f = factor("--at", key.trim())?;
        let value = value.trim();
        let shown = match value.parse::<f64>() {
            Ok(v) if f.labels.is_none() => budget::round_sig(v),
            _ => value.to_string(),
        };
        let column = &texts.iter().find(|(k, _)| *k == f.key).expect("a factor").1;
        if !column.contains(&shown) {
            return Err(UsageError(format!(
                "--at {at}: {} has no level {value}; its levels are {}",
                f.key,
                levels(&f.key).join(", ")
            ))
            .into());
        }
        rows.retain(|&r| column[r] == shown);
        fixed.push(f.key.clone());
    }
    let used: Vec<&str> = [Some(x), by, second]
        .into_iter()
        .flatten()
        .map(|f| f.key.as_str())
        .chain(fixed.iter().map(String::as_str))
        .collect();
    let free: Vec<String> = names
        .iter()
        .filter(|k| !used.contains(&k.as_str()) && levels(k).len() > 1)
        .cloned()
        .collect();
    if (by.is_some() || second.is_some()) && !free.is_empty() {
        let f = &free[0];
        return Err(UsageError(format!(
            "{}: the study also varies {f} ({}): fix it with --at {f}=VALUE",
            if by.is_some() { "--by" } else { "--heatmap" },
            levels(f).join(", ")
        ))
        .into());
    }
    let at_text: Vec<String> = fixed
        .iter()
        .map(|k| {
            format!(
                "{k} = {}",
                texts.iter().find(|(n, _)| n == k).unwrap().1[rows[0]]
            )
        })
        .collect();
    let runs_per_cell = {
        let n = plot::f64_column(&summary, "n")?;
        let (lo, hi) = rows
            .iter()
            .map(|&r| n[r])
            .fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
        if lo == hi {
            format!("{lo} run{} per cell", if lo == 1.0 { "" } else { "s" })
        } else {
            format!("{lo}-{hi} runs per cell")
        }
    };
    let mut title = format!("{}: ", manifest.study);
    let x_axis = plot::Axis::of(x);
    if let Some(y) = second {
        title += &format!("{stat_column} over {} and {}", x.key, y.key);
        let mut notes = at_text.clone();
        notes.push(runs_per_cell);
        title += &format!(" ({})", notes.join(", "));
        let y_axis = plot::Axis::of(y);
        let xs = x_axis.values(&summary)?;
        let ys = y_axis.values(&summary)?;
        let vs = plot::f64_column(&summary, &stat_column)?;
        let map = plot::Heatmap {
            title,
            x: x_axis,
            y: y_axis,
            value_label: stat_label(&stat_column),
            cells: rows.iter().map(|&r| (xs[r], ys[r], vs[r])).collect(),
        };
        plot::plot_heatmap(&out, &map)?;
    } else {
        let by_keys: Vec<String> = match by {
            Some(f) => vec![f.key.clone()],
            None => free.clone(),
        };
        title += &format!("{} against {}", a.metric, x.key);
        let mut notes = at_text.clone();
        notes.push(runs_per_cell);
        title += &format!(" ({})", notes.join(", "));
        let lines = plot::summary_lines(&summary, &rows, &x_axis, &by_keys, &a.metric)?;
        let fig = plot::SummaryFigure {
            title,
            x: x_axis,
            metric_label: stat_label(&a.metric),
            exceed_label: format!(
                "P(lltr_max > {})",
                budget::round_sig(manifest.lltr_threshold)
            ),
            lines,
        };
        plot::plot_summary_figure(&out, &fig)?;
    }
    if let show::Source::Parts { parts, of } = source {
        eprintln!("drawn from the {parts} of {of} part(s) written so far");
    }
    println!("{}", out.display());
    Ok(ExitCode::SUCCESS)
}

/// An axis or colour-bar title for a summary column, with its unit.
fn stat_label(column: &str) -> String {
    if column == "n_failed" {
        "n_failed (runs)".into()
    } else {
        // LLTR and probabilities are ratios.
        format!("{column} (-)")
    }
}

fn cmd_show(a: ShowArgs) -> Result<ExitCode> {
    exec::require_results_dir(&a.dir)?;
    let manifest = Manifest::read(&a.dir)?;
    show::check_metric("--metric", &a.metric)?;
    let names = manifest.factor_names();
    for k in &a.by {
        if !names.contains(k) {
            return Err(UsageError(format!(
                "--by {k}: expected one of the study's factors: {}",
                if names.is_empty() {
                    "(it has none)".to_string()
                } else {
                    names.join(", ")
                }
            ))
            .into());
        }
    }
    let (summary, source) = show::current_summary(&a.dir, &manifest)?;
    let table = show::table(&summary, &names, &a.by, &a.metric, a.csv)?;
    if a.csv {
        print!("{}", table.csv());
    } else {
        print!("{}", table.aligned());
    }
    if let show::Source::Parts { parts, of } = source {
        eprintln!(
            "from the {parts} of {of} part(s) written so far ({} is not up to date)",
            results::SUMMARY_FILE
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn cmd_submit(a: SubmitArgs) -> Result<ExitCode> {
    let study = Study::load(&a.study)?;
    if study.subset.is_some() {
        return Err(UsageError(format!(
            "{}: design.method = \"subset\" runs a level at a time and is not sharded; \
             expected slosh run (with --threads) instead of slosh submit",
            a.study.display()
        ))
        .into());
    }
    let out = out_dir(&study, a.out);
    let options = slurm::SubmitOptions {
        study: slurm::absolute(&a.study)?,
        out_dir: slurm::absolute(&out)?,
        slosh_exe: slurm::resolve_slosh_exe()?,
        shards: a.shards,
        partition: a.partition,
        time: a.time,
        cpus_per_task: a.cpus_per_task,
        job_name: slurm::default_job_name(&study.name),
    };
    options.validate().map_err(UsageError)?;
    if a.dry_run {
        print!("{}", slurm::render_dry_run(&options));
        return Ok(ExitCode::SUCCESS);
    }
    let (array_id, merge_id) = slurm::submit(&options)?;
    print!(
        "{}",
        slurm::submitted_message(&options, &array_id, &merge_id)
    );
    Ok(ExitCode::SUCCESS)
}
