//! `slosh simulate`: the full time history of one run.

use super::check_new_file;
use crate::budget::round_sig;
use crate::error::UsageError;
use crate::exec::Worker;
use crate::study::{Study, level_index};
use crate::{plot, results};
use anyhow::Result;
use clap::Args;
use slosh_core::{Cargo, History};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, Args)]
pub(super) struct SimulateArgs {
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

pub(super) fn cmd_simulate(a: SimulateArgs) -> Result<ExitCode> {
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
