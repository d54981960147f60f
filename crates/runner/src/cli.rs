//! The `slosh` command line.

use crate::budget::{human_bytes, round_sig};
use crate::error::UsageError;
use crate::exec::{self, RunOptions, Worker};
use crate::manifest::Manifest;
use crate::shard::Shard;
use crate::study::{Study, StudyError, level_index};
use crate::{plot, results, slurm};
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
    /// Draw the summary of a results directory as a figure.
    Plot(PlotArgs),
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
    /// The run to simulate (its design point and seed).
    #[arg(long, default_value_t = 0)]
    run: u64,
    /// Output file: .parquet or .csv.
    #[arg(long)]
    out: PathBuf,
    /// Also draw the suspension forces and LLTR to this PNG.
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
struct PlotArgs {
    /// A results directory.
    dir: PathBuf,
    /// The factor on the horizontal axis (default: the first factor).
    #[arg(long)]
    x: Option<String>,
    /// Output PNG (default: DIR/summary.png).
    #[arg(long)]
    out: Option<PathBuf>,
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
        Command::Submit(a) => cmd_submit(a),
        Command::Paper(a) => crate::paper::cmd_paper(a),
    }
}

fn out_dir(study: &Study, out: Option<PathBuf>) -> PathBuf {
    out.unwrap_or_else(|| study.output.dir.clone())
}

fn cmd_run(a: RunArgs) -> Result<ExitCode> {
    // Everything is validated before the results directory is touched.
    let shard: Shard = match &a.shard {
        Some(s) => s.parse().map_err(UsageError)?,
        None => Shard::ALL,
    };
    let study = Study::load(&a.study)?;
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
        // First Ctrl-C: finish the chunk in flight, then stop; a second one stops at once.
        ctrlc::set_handler(move || {
            if stop.swap(true, Ordering::SeqCst) {
                eprintln!("\nstopped; resume with: {resume_hint}");
                std::process::exit(130);
            }
            eprintln!("\nstopping after the chunk in flight (Ctrl-C again to stop now)...");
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
            "{}: {} runs{} ({} computed{}) in {:.1} s on {} threads ({:.0} runs/s); {} failed. \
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
            report.elapsed.as_secs_f64(),
            threads,
            rate,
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
    }
    if failed > 0 {
        eprintln!("{failed} run(s) failed; their status column says why (e.g. a diverged scheme)");
        return Ok(ExitCode::from(1));
    }
    Ok(ExitCode::SUCCESS)
}

/// One sentence on the worst cell of a summary.
fn headline(dir: &Path) -> Result<String> {
    let summary = read_summary(dir)?;
    let worst = summary.column("lltr_max_max")?.f64()?.max();
    let mean = summary.column("lltr_max_mean")?.f64()?.max();
    let lift = summary.column("p_wheel_lift")?.f64()?.max();
    Ok(format!(
        "Largest max LLTR {:.3}; largest cell mean of max LLTR {:.3}; largest wheel-lift \
         probability {:.3}",
        worst.unwrap_or(f64::NAN),
        mean.unwrap_or(f64::NAN),
        lift.unwrap_or(f64::NAN)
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
                        None => format!("{v}"),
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
    println!(
        "  {} cell(s) x {} replicate(s) = {} run(s), in {} part(s) of up to {} runs",
        d.n_cells(),
        d.replicates(),
        runs,
        chunks,
        study.output.chunk_size
    );
    println!("  output: {}", study.output.dir.display());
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
    let sample: Vec<u64> = (0..d.n_cells().min(3))
        .map(|c| c * d.replicates())
        .collect();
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
        "  estimated run time: {} on {threads} threads ({:.2} ms per run, from {} sample run(s))",
        human_duration(total),
        per_run * 1e3,
        sample.len()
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

fn human_duration(s: f64) -> String {
    if s < 120.0 {
        format!("{s:.1} s")
    } else if s < 7200.0 {
        format!("{:.1} min", s / 60.0)
    } else {
        format!("{:.1} h", s / 3600.0)
    }
}

fn cmd_simulate(a: SimulateArgs) -> Result<ExitCode> {
    let study = Study::load(&a.study)?;
    let n_runs = study.design.n_runs();
    if a.run >= n_runs {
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
        && p.extension().and_then(|e| e.to_str()) != Some("png")
    {
        return Err(UsageError(format!("--plot {}: expected a .png file", p.display())).into());
    }
    for (option, path) in [("--out", Some(&a.out)), ("--plot", a.plot.as_ref())] {
        if let Some(path) = path {
            check_new_file(option, path, a.force)?;
        }
    }
    let point = study.design.point(a.run);
    let config = study.config_for(&point.factors).map_err(UsageError)?;
    let mut worker = Worker::new(&study);
    worker
        .prepare(&point.factors, point.seed)
        .map_err(|e| anyhow::anyhow!("run {}: {e}", a.run))?;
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
            describe_point(&study, &point.factors)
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
                "run {}: {} samples to {}; max LLTR {:.4} ({} axle at t = {:.2} s){}; \
                 smallest axle loads {:.3} (front) and {:.3} (rear) of static{}",
                a.run,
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
            None => format!(", {} = {v}", f.key),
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
                format!("--{option} {}: expected {}", e.value, e.expected)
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
    let x = match a.x {
        Some(x) if names.contains(&x) => x,
        Some(x) => {
            return Err(UsageError(format!(
                "--x {x}: expected one of the study's factors: {}",
                names.join(", ")
            ))
            .into());
        }
        None => manifest
            .factors
            .iter()
            .find(|f| f.labels.is_none())
            .unwrap_or(&manifest.factors[0])
            .key
            .clone(),
    };
    let others: Vec<String> = names.iter().filter(|n| **n != x).cloned().collect();
    if !results::summary_path(&a.dir).is_file() {
        return Err(UsageError(format!(
            "{}: no {} yet (the study is running, was interrupted or is sharded): finish it \
             with slosh run --resume, or slosh merge {} after sharded runs",
            a.dir.display(),
            results::SUMMARY_FILE,
            a.dir.display()
        ))
        .into());
    }
    let summary = read_summary(&a.dir)?;
    let out = a.out.unwrap_or_else(|| a.dir.join("summary.png"));
    if out.extension().and_then(|e| e.to_str()) != Some("png") {
        return Err(UsageError(format!(
            "--out {}: expected a file name ending in .png",
            out.display()
        ))
        .into());
    }
    check_new_file("--out", &out, true)?;
    plot::plot_summary(
        &out,
        &format!("{}: LLTR against {x}", manifest.study),
        &summary,
        &x,
        &others,
        &[
            ("lltr_max_mean", "mean of max LLTR (-)"),
            ("lltr_max_max", "largest max LLTR (-)"),
        ],
    )?;
    println!("{}", out.display());
    Ok(ExitCode::SUCCESS)
}

fn cmd_submit(a: SubmitArgs) -> Result<ExitCode> {
    let study = Study::load(&a.study)?;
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
