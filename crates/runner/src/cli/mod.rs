//! The `slosh` command line: one module per command, and here the command enum, its
//! dispatch, the exit codes and the small helpers the commands share.
//!
//! A command's module holds its arguments (`clap` derive) and its `cmd_*` function. To add
//! a command, add a module, a variant of `Command` and a line of `dispatch`.

mod analyze;
mod check;
mod evaluate;
mod liquid;
mod liquid_response;
mod merge;
mod pendulum;
mod plot;
mod run;
mod show;
mod simulate;
mod submit;
mod tank;

use analyze::{AnalyzeArgs, cmd_analyze};
use check::cmd_check;
use evaluate::{EvaluateArgs, cmd_evaluate};
use liquid::{LiquidArgs, cmd_liquid};
use merge::cmd_merge;
use pendulum::{PendulumArgs, cmd_pendulum};
use plot::{PlotArgs, cmd_plot};
use run::{RunArgs, cmd_run};
use show::{ShowArgs, cmd_show};
use simulate::{SimulateArgs, cmd_simulate};
use submit::{SubmitArgs, cmd_submit};

use crate::budget::round_sig;
use crate::error::UsageError;
use crate::study::{Study, StudyError};
use anyhow::{Context, Result};
use clap::{Args, Parser, Subcommand};
use slosh_core::ParamError;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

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
    /// Run a study at each point of a table (CSV, Parquet or standard input) and write the
    /// chosen metrics, a row per point: the study as a function f(X).
    Evaluate(EvaluateArgs),
    /// Write the full time history of one run (and optionally plot it).
    Simulate(SimulateArgs),
    /// Print the slosh pendulum of a tank (frequencies, lengths, liquid mass and CG, the
    /// sloshing and fixed masses) and the default vehicle's static rollover threshold.
    Pendulum(PendulumArgs),
    /// The liquid of each compartment at a tilted free surface: its mass, surface offset,
    /// centre of gravity and the walls the surface meets (exact geometry); with --motion, the
    /// tank's response to a prescribed motion (the loads of its liquid on the tank).
    Liquid(LiquidArgs),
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
    /// The validated liquids in the vehicle against the linear pendulums and rigid cargo:
    /// run the shipped brake-in-turn studies with each, write REPORT.md and a figure.
    Liquids(crate::liquids::LiquidsArgs),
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
        Command::Evaluate(a) => cmd_evaluate(a),
        Command::Simulate(a) => cmd_simulate(a),
        Command::Pendulum(a) => cmd_pendulum(a),
        Command::Liquid(a) => cmd_liquid(a),
        Command::Merge(a) => cmd_merge(&a.dir),
        Command::Plot(a) => cmd_plot(a),
        Command::Show(a) => cmd_show(a),
        Command::Analyze(a) => cmd_analyze(a),
        Command::Submit(a) => cmd_submit(a),
        Command::Paper(a) => crate::paper::cmd_paper(a),
        Command::Liquids(a) => crate::liquids::cmd_liquids(a),
    }
}

pub(super) fn out_dir(study: &Study, out: Option<PathBuf>) -> PathBuf {
    out.unwrap_or_else(|| study.output.dir.clone())
}

/// `slosh run` ends with the summary table when the design has at most this many cells.
pub(super) const SHOW_AFTER_RUN_CELLS: u64 = 20;

/// A pool of `threads` threads, at most one per core (default: one per core), for the
/// parallel work of a command before it starts its own pool.
pub(super) fn threads_pool(threads: Option<u32>) -> Result<rayon::ThreadPool> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let threads = threads.map_or(cores, |t| (t as usize).min(cores));
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("starting the worker threads")
}

/// `x` to two significant digits (for estimates).
pub(super) fn round_2(x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let scale = 10f64.powf(x.abs().log10().floor() - 1.0);
    (x / scale).round() * scale
}

pub(super) fn human_duration(s: f64) -> String {
    if s < 120.0 {
        format!("{} s", round_sig(round_2(s)))
    } else if s < 7200.0 {
        format!("{:.1} min", s / 60.0)
    } else {
        format!("{:.1} h", s / 3600.0)
    }
}

/// Folders of the system that no command writes into: devices and the kernel's views.
const SYSTEM_FOLDERS: [&str; 3] = ["/dev", "/proc", "/sys"];

/// A file a command is about to write: its folder must exist or be creatable (its nearest
/// existing ancestor a folder this process may write; the writer creates the rest), and be
/// none of [`SYSTEM_FOLDERS`], and an existing file is replaced only with `force` and only when it
/// is a regular file (never a device, a pipe, a socket or a link to nothing, not even with
/// `--force`).
pub(super) fn check_new_file(option: &str, path: &Path, force: bool) -> Result<()> {
    let refuse = |why: String| -> anyhow::Error {
        UsageError(format!("{option} {}: {why}", path.display())).into()
    };
    if path.is_dir() {
        return Err(refuse("is a directory; expected a file name".into()));
    }
    match (std::fs::metadata(path), std::fs::symlink_metadata(path)) {
        (Ok(meta), _) if !meta.is_file() => {
            return Err(refuse(
                "exists and is not a regular file (a device, a pipe or a socket); expected the \
                 name of a file to write"
                    .into(),
            ));
        }
        (Ok(_), _) if !force => {
            return Err(refuse(
                "exists; pass --force to overwrite it, or choose another name".into(),
            ));
        }
        (Err(_), Ok(link)) if link.file_type().is_symlink() => {
            return Err(refuse(
                "is a symbolic link to nothing; expected the name of a file to write".into(),
            ));
        }
        _ => {}
    }
    let parent = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let mut ancestor = Some(parent);
    while let Some(a) = ancestor {
        if a.exists() {
            if !a.is_dir() {
                return Err(refuse(format!("{} is a file, not a folder", a.display())));
            }
            let real = a.canonicalize().unwrap_or_else(|_| a.to_path_buf());
            if let Some(system) = SYSTEM_FOLDERS.iter().find(|s| real.starts_with(s)) {
                return Err(refuse(format!(
                    "lies under {system}, a folder of the system (devices and the kernel's \
                     views); expected a file in a folder of yours"
                )));
            }
            // Checked before any work: a folder that cannot be written would lose it.
            if !writable(a) {
                return Err(refuse(format!(
                    "{} cannot be written to; expected a file in a folder you may write",
                    a.display()
                )));
            }
            break;
        }
        ancestor = a.parent();
    }
    Ok(())
}

/// Whether this process may create files in the folder `dir`.
#[cfg(unix)]
fn writable(dir: &Path) -> bool {
    use std::os::unix::ffi::OsStrExt;
    let Ok(c) = std::ffi::CString::new(dir.as_os_str().as_bytes()) else {
        return false;
    };
    // SAFETY: `c` is a valid NUL-terminated path for the duration of the call.
    unsafe { libc::access(c.as_ptr(), libc::W_OK | libc::X_OK) == 0 }
}

/// Whether this process may create files in the folder `dir`.
#[cfg(not(unix))]
fn writable(dir: &Path) -> bool {
    std::fs::metadata(dir).is_ok_and(|m| !m.permissions().readonly())
}
