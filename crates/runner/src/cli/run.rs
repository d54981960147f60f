//! `slosh run`: validate, expand and run a study (a subset study level by level).

use super::{SHOW_AFTER_RUN_CELLS, out_dir, round_2, threads_pool};
use crate::budget::round_sig;
use crate::error::UsageError;
use crate::exec::{self, RunOptions};
use crate::shard::Shard;
use crate::study::Study;
use crate::{results, show};
use anyhow::{Context, Result};
use clap::Args;
use polars::prelude::*;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

#[derive(Debug, Args)]
pub(super) struct RunArgs {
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
    /// No progress bar and no closing summary (warnings about the study are still printed).
    #[arg(long)]
    quiet: bool,
}

pub(super) fn cmd_run(a: RunArgs) -> Result<ExitCode> {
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
    // Warnings are about the results, not the progress: --quiet keeps them (on stderr, so
    // the logs of a cluster's jobs have them).
    for w in &study.warnings {
        eprintln!("warning: {w}");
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
            let metric = show::default_metric(study.is_steady());
            let table = show::table(&summary, &study.factor_names(), &[], metric, false)?;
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
    let threads = crate::exec::worker_threads(opts.threads, study.design.n_runs());
    crate::exec::check_resources(study, &opts.out, threads, opts.shard)?;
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
    if show::is_steady(&summary) {
        let sloshing = summary.column("srt_g_min")?.f64()?.min();
        let rigid = summary.column("srt_rigid_g_min")?.f64()?.min();
        return Ok(format!(
            "Smallest static rollover threshold {} g sloshing, {} g rigid",
            round_sig(sloshing.unwrap_or(f64::NAN)),
            round_sig(rigid.unwrap_or(f64::NAN))
        ));
    }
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
