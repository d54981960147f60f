//! `slosh liquids`: the validated liquids in the vehicle, against the linear pendulums and
//! rigid cargo, on the shipped brake-in-turn studies; writes `OUT/REPORT.md` and
//! `OUT/radius.png`.
//!
//! Every number of the report is computed here from runs made in-process (the same runs
//! `slosh run` makes, to the bit): the radius-sensitivity study
//! (`STUDIES/radius_sensitivity.toml`) with each liquid, the share of brake-in-turn runs at
//! LLTR 1 over the first runs of `STUDIES/sensitivity_brake.toml`'s design (braking at 2 to
//! 5 m/s²), the rise of the load transfer from slosh at half fill on a 500 m curve, and each
//! fill's exact static rollover threshold (docs/model.md §13) beside its dynamic peak.

mod figure;
mod report;

use crate::error::UsageError;
use crate::exec::Computer;
use crate::study::Study;
use anyhow::{Context, Result};
use clap::Args;
use indicatif::ProgressBar;
use slosh_core::SloshModel;
use slosh_core::coupled::Liquids;
use std::path::PathBuf;
use std::process::ExitCode;

/// `slosh liquids` arguments.
#[derive(Debug, Args)]
pub struct LiquidsArgs {
    /// Where the report and its figure go.
    #[arg(long, default_value = "results/liquids")]
    pub out: PathBuf,
    /// The folder of the shipped studies it runs.
    #[arg(long, default_value = "studies")]
    pub studies: PathBuf,
    /// Runs of the braking study's design per liquid (its first runs).
    #[arg(long, default_value_t = 2048)]
    pub brake_runs: u64,
    /// Worker threads (all cores by default).
    #[arg(long)]
    pub threads: Option<usize>,
}

/// A liquid of the comparison: how a study's base is set to run it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Variant {
    pub(crate) name: &'static str,
    pub(crate) slosh_model: SloshModel,
    pub(crate) liquids: Liquids,
}

/// The liquids compared: the chosen ones (the default), and the linear pendulums of the
/// paper's and the modal model.
pub(crate) const VARIANTS: [Variant; 3] = [
    Variant {
        name: "bounded pendulum (roll) + shallow water (pitch), the default",
        slosh_model: SloshModel::Modal,
        liquids: Liquids::CHOSEN,
    },
    Variant {
        name: "the paper's linear pendulum",
        slosh_model: SloshModel::Paper,
        liquids: Liquids::LINEAR,
    },
    Variant {
        name: "the modal model's linear pendulum",
        slosh_model: SloshModel::Modal,
        liquids: Liquids::LINEAR,
    },
];

/// One run's answer, as the report reads it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Answer {
    pub(crate) lltr_max: f64,
    pub(crate) axle_unload: bool,
    pub(crate) axle_load_min_front: f64,
    pub(crate) axle_load_min_rear: f64,
}

/// The runs of `study` with its base set to `variant`, in run order, with their factor
/// values (a failed run is an error: the report's studies have none).
pub(crate) fn answers(
    study: &Study,
    variant: &Variant,
    runs: u64,
    threads: usize,
) -> Result<Vec<(Vec<f64>, Answer)>> {
    let mut study = study.clone();
    study.base.tank.slosh_model = variant.slosh_model;
    study.base.solver.liquids = variant.liquids;
    let computer = Computer::new(&study, threads)?;
    computer
        .compute(0..runs.min(study.design.n_runs()), &ProgressBar::hidden())
        .into_iter()
        .map(|r| {
            let m = r
                .outcome
                .map_err(|e| anyhow::anyhow!("{}: run {}: {e}", study.name, r.run))?;
            Ok((
                r.factors,
                Answer {
                    lltr_max: m.lltr_max,
                    axle_unload: m.axle_unload,
                    axle_load_min_front: m.axle_load_min_front,
                    axle_load_min_rear: m.axle_load_min_rear,
                },
            ))
        })
        .collect()
}

pub(crate) fn cmd_liquids(a: LiquidsArgs) -> Result<ExitCode> {
    let load = |name: &str| -> Result<Study> {
        let path = a.studies.join(name);
        if !path.is_file() {
            return Err(UsageError(format!(
                "--studies {}: no {name} there (the shipped studies folder)",
                a.studies.display()
            ))
            .into());
        }
        Ok(Study::load(&path)?)
    };
    if a.threads == Some(0) {
        return Err(UsageError("--threads 0: expected 1 thread or more".into()).into());
    }
    if a.brake_runs == 0 {
        return Err(UsageError("--brake-runs 0: expected 1 run or more".into()).into());
    }
    let radius = load("radius_sensitivity.toml")?;
    let brake = load("sensitivity_brake.toml")?;
    let threads = crate::exec::worker_threads(a.threads, u64::MAX);
    let t0 = std::time::Instant::now();
    let report = report::Report::compute(&radius, &brake, a.brake_runs, threads)?;
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let figure = a.out.join("radius.png");
    figure::draw(&report, &figure)?;
    let text = report.markdown(t0.elapsed().as_secs_f64(), threads, a.brake_runs);
    crate::atomic::write_bytes(&a.out.join("REPORT.md"), text.as_bytes())?;
    println!(
        "liquids report: {} and {} in {:.1} s",
        a.out.join("REPORT.md").display(),
        figure.display(),
        t0.elapsed().as_secs_f64()
    );
    Ok(ExitCode::SUCCESS)
}
