//! `slosh paper`: reproduces the paper's study and writes a report beside its figures.
//!
//! Every study file in `--studies` (default `studies/paper/`) is run from scratch into
//! `OUT/<study name>/` (the old results there are replaced; files the command did not write
//! are never removed, see `out_dir.rs`; nothing outside `OUT` is touched). The time histories are simulated again in-process
//! (the same configuration, inputs and seed as the stored run), the figures are drawn into
//! `OUT/*.png`, the claim table is computed from the runs and summaries (Parquet, read with
//! polars) and `OUT/REPORT.md` is written. No number in the report is typed by hand: the
//! paper's own values are the named constants of `values.rs`, everything else is computed here.
//!
//! Two readings of the paper's radii are run side by side and labelled everywhere:
//! **A** the radii as printed (500 m, 325 m, 287 m), and **B** radii ten times smaller
//! (50 m, 32.5 m, 28.7 m), the reading that fits the printed LLTR magnitudes.
//!
//! The module reads in the order of the report: the paper's values (`values.rs`), the
//! sections (`brake.rs`, `winding.rs`, `cov.rs`), the claim table (`claims.rs`), slosh damping
//! (`damping.rs`), the modal slosh model on the brake in turn (`modal.rs`), the lagged scheme
//! (`lagged.rs`), the geometric liquid's statics (`statics.rs`), the independent checks (`checks.rs`) and the report writer with the
//! assumptions (`report.rs`); `frames.rs` and `trace.rs` serve them all.

// Readings are indexed 0 = A, 1 = B (and radii / COV levels 0..3) throughout.
#![allow(clippy::needless_range_loop)]

mod brake;
mod checks;
mod claims;
mod cov;
mod damping;
mod frames;
mod lagged;
mod modal;
mod modal_fill;
mod out_dir;
mod report;
mod statics;
mod trace;
mod values;
mod winding;

use brake::*;
use checks::*;
use claims::*;
use cov::*;
use damping::*;
use frames::*;
use lagged::*;
use modal::*;
use modal_fill::*;
use report::*;
use statics::*;
use trace::*;
pub use values::*;
use winding::*;

use crate::error::UsageError;
use crate::exec::{self, RunOptions};
use crate::results;
use crate::shard::Shard;
use crate::study::Study;
use anyhow::{Context, Result, bail};
use clap::Args;
use polars::prelude::*;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// The study names the report needs (one file each in `--studies`).
pub(super) const BRAKE: &str = "paper-brake";
pub(super) const WINDING: &str = "paper-winding";
pub(super) const COV: &str = "paper-cov";
pub(super) const DAMPING: &str = "paper-damping";
pub(super) const LAGGED: &str = "paper-lagged";
pub(super) const MODAL: &str = "paper-modal";
pub(super) const ENVELOPE: &str = "paper-srt-envelope";
pub(super) const DELIVERY: &str = "paper-delivery";
pub(super) const NEEDED: [&str; 8] = [
    BRAKE, WINDING, COV, DAMPING, MODAL, LAGGED, ENVELOPE, DELIVERY,
];

/// Arguments of `slosh paper`.
#[derive(Debug, Args)]
pub struct PaperArgs {
    /// Folder of the paper's study files.
    #[arg(long, default_value = "studies/paper")]
    pub studies: PathBuf,
    /// Where the report, its figures and the studies' results land.
    #[arg(long, default_value = "results/paper")]
    pub out: PathBuf,
    /// Override every study's replicates (a quick, reduced report).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub replicates: Option<u64>,
    /// Worker threads (default: one per core).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    pub threads: Option<u32>,
    /// Write into a non-empty `--out` that `slosh paper` did not create (files it did not
    /// write are never removed).
    #[arg(long)]
    pub force: bool,
}

/// The manoeuvre values the report's text quotes, taken from the studies.
#[derive(Clone, Copy)]
pub(super) struct Ctx {
    pub(super) v0_kmh: f64,
    pub(super) decel: f64,
    pub(super) fill: f64,
    pub(super) mean_kmh: f64,
    pub(super) pitch_l: f64,
}

/// One study, run.
pub(super) struct Ran {
    pub(super) study: Study,
    pub(super) file: PathBuf,
    pub(super) runs: DataFrame,
    pub(super) summary: DataFrame,
    pub(super) seconds: f64,
    pub(super) failed: u64,
}

/// Runs the reproduction.
pub fn cmd_paper(args: PaperArgs) -> Result<ExitCode> {
    let started = Instant::now();
    let mut files: Vec<PathBuf> = std::fs::read_dir(&args.studies)
        .map_err(|e| {
            // A missing input: the user's to point at (exit code 2).
            crate::error::UsageError(format!(
                "--studies {}: cannot read the study folder: {e}; expected the folder of the \
                 paper's study files (run from the repository, or pass --studies)",
                args.studies.display()
            ))
        })?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().and_then(|e| e.to_str()) == Some("toml"))
        .collect();
    files.sort();
    let mut studies = Vec::new();
    for f in &files {
        let study = load_study(f, args.replicates)?;
        let name = &study.name;
        if name.is_empty()
            || name.starts_with('.')
            || !name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
        {
            bail!(UsageError(format!(
                "{}: study name {name:?} is not a plain folder name",
                f.display()
            )));
        }
        studies.push((f.clone(), study));
    }
    for need in NEEDED {
        if !studies.iter().any(|(_, s)| s.name == need) {
            bail!(UsageError(format!(
                "{}: no study named {need:?} (the report needs {})",
                args.studies.display(),
                NEEDED.join(", ")
            )));
        }
    }
    let names: Vec<&str> = studies.iter().map(|(_, s)| s.name.as_str()).collect();
    out_dir::claim(&args.out, &names, args.force)?;

    let stop = AtomicBool::new(false);
    let mut ran: Vec<Ran> = Vec::new();
    for (file, study) in studies {
        let dir = args.out.join(&study.name);
        let opts = RunOptions {
            out: dir.clone(),
            threads: args.threads.map(|t| t as usize),
            shard: Shard::ALL,
            resume: false,
            progress: false,
        };
        let rep = exec::run_study(&study, &opts, &stop)?;
        let runs = results::read_runs(&dir)?;
        let summary = read_parquet(&results::summary_path(&dir))?;
        eprintln!(
            "{}: {} runs in {:.1} s ({} failed)",
            study.name,
            rep.computed,
            rep.elapsed.as_secs_f64(),
            rep.failed_total.unwrap_or(rep.failed_now)
        );
        ran.push(Ran {
            study,
            file,
            runs,
            summary,
            seconds: rep.elapsed.as_secs_f64(),
            failed: rep.failed_total.unwrap_or(rep.failed_now),
        });
    }
    let runs_seconds = started.elapsed().as_secs_f64();
    let get = |name: &str| ran.iter().find(|r| r.study.name == name).expect("checked");

    let mut command = format!(
        "slosh paper --studies {} --out {}",
        args.studies.display(),
        args.out.display()
    );
    if let Some(n) = args.replicates {
        command += &format!(" --replicates {n}");
    }
    if let Some(t) = args.threads {
        command += &format!(" --threads {t}");
    }

    let bb = &get(BRAKE).study.base;
    let ctx = Ctx {
        v0_kmh: bb.maneuver.initial_speed_kmh.unwrap_or(f64::NAN),
        decel: bb.maneuver.deceleration.unwrap_or(f64::NAN),
        fill: bb.tank.fill,
        mean_kmh: get(WINDING)
            .study
            .base
            .maneuver
            .mean_speed_kmh
            .unwrap_or(f64::NAN),
        pitch_l: bb.tank.overrides.pendulum_length_pitch.unwrap_or(f64::NAN),
    };
    let mut r = Report::default();
    let brake = brake_section(get(BRAKE), &args.out, &mut r)?;
    let winding = winding_section(get(WINDING), &args.out, &mut r)?;
    let cov = cov_section(get(COV), &args.out, &mut r)?;
    claim_table(&ctx, &brake, &winding, &cov, &mut r);
    damping_section(
        get(DAMPING),
        get(BRAKE).study.base.tank.slosh_damping_ratio,
        &args.out,
        &mut r,
    )?;
    modal_section(get(BRAKE), get(MODAL), &args.out, &mut r)?;
    lagged_section(get(LAGGED), &args.out, &mut r)?;
    statics_section(get(ENVELOPE), get(DELIVERY), &args.out, &mut r)?;
    budiansky_section(get(BRAKE), &mut r)?;
    anchor_section(get(BRAKE), &mut r)?;
    assumptions_section(&ran, args.replicates, &mut r);

    let total = started.elapsed().as_secs_f64();
    let md = r.render(&ctx, &command, &ran, args.replicates, runs_seconds, total);
    let path = args.out.join("REPORT.md");
    crate::atomic::write_bytes(&path, md.as_bytes())?;
    println!(
        "{} written with {} figures in {:.1} s",
        path.display(),
        r.figures,
        total
    );
    Ok(ExitCode::SUCCESS)
}

/// Loads a study, with `replicates` replacing the file's own when given.
pub(super) fn load_study(path: &Path, replicates: Option<u64>) -> Result<Study> {
    let Some(n) = replicates else {
        return Ok(Study::load(path)?);
    };
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let mut table: toml::Table = toml::from_str(&text)
        .map_err(|e| anyhow::anyhow!("{}: {}", path.display(), e.message()))?;
    table.insert("replicates".into(), toml::Value::Integer(n as i64));
    let text = toml::to_string(&table)?;
    Ok(Study::parse(&text, path)?)
}

pub(super) fn read_parquet(path: &Path) -> Result<DataFrame> {
    let file = std::fs::File::open(path).with_context(|| format!("opening {}", path.display()))?;
    Ok(ParquetReader::new(file).finish()?)
}
