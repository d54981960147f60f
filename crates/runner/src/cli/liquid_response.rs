//! `slosh liquid --motion`: the tank's response to a prescribed motion, the loads of its
//! liquid on the tank ([`slosh_core::liquid`]).

use super::check_new_file;
use super::tank::TankArgs;
use crate::error::UsageError;
use crate::plot::lines::{LinePanel, plot_line_panels};
use crate::response::{
    Columns, check_reference, check_response_size, compare, read_motion, read_response_csv,
    response_columns,
};
use anyhow::Result;
use slosh_core::SloshModel;
use slosh_core::coupled::held::{pendulums_response, planes_response};
use slosh_core::liquid::tank::{TankLiquids, shallow_response, surge_response};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The options of a response, as `slosh liquid` parsed them.
pub(super) struct ResponseOptions<'a> {
    pub tank: &'a TankArgs,
    pub motion: &'a Path,
    pub model: Option<&'a str>,
    pub dt: f64,
    pub restitution: f64,
    pub out: Option<&'a Path>,
    pub plot: Option<&'a Path>,
    pub references: &'a [PathBuf],
    pub force: bool,
    pub cells: Option<usize>,
    pub shallow_step: Option<f64>,
}

/// Largest RK4 sub-step of a response, s: a hundredth of the shortest sloshing period the
/// models meet (some 1.5 s) and well inside the impacts' bisection.
const MAX_STEP: f64 = 0.001;

/// Cells along a compartment of the surge model (2.5 cm in a 6.6 m compartment: the CFD
/// suite's mesh).
const SURGE_CELLS: usize = 264;

/// Cells along a compartment of the shallow-water pitch liquid.
const SHALLOW_CELLS: usize = slosh_core::liquid::shallow::CELLS;

/// The liquid a response runs.
#[derive(Debug, Clone, Copy)]
enum Choice {
    /// One slosh model for both planes.
    Slosh(SloshModel),
    /// The pitch plane's first-order shallow water (boxes).
    Surge,
    /// The pitch plane's dispersive shallow water.
    Shallow,
    /// Each plane's chosen liquid, as the vehicle steps it with its chassis held.
    Planes,
}

pub(super) fn cmd_response(o: ResponseOptions<'_>) -> Result<ExitCode> {
    // No model: each plane's chosen liquid; `shallow` and `surge` are pitch-plane models,
    // the others slosh models of both planes.
    let choice = match o.model {
        None => Choice::Planes,
        Some("shallow") => Choice::Shallow,
        Some("surge") => Choice::Surge,
        Some(name) => Choice::Slosh(SloshModel::from_name(name).ok_or_else(|| {
            UsageError(format!(
                "--model {name}: expected one of geometric, modal, paper, shallow, surge \
                 (or no --model for each plane's chosen liquid)"
            ))
        })?),
    };
    if !(o.dt.is_finite() && (1e-4..=0.1).contains(&o.dt)) {
        return Err(UsageError(format!(
            "--dt {}: expected a sampling interval from 0.0001 to 0.1 s",
            o.dt
        ))
        .into());
    }
    if !(0.0..=1.0).contains(&o.restitution) {
        return Err(UsageError(format!(
            "--restitution {}: expected a coefficient of restitution in [0, 1]",
            o.restitution
        ))
        .into());
    }
    let Some(out) = o.out else {
        return Err(UsageError(
            "--motion needs --out FILE.csv or FILE.parquet for the response".into(),
        )
        .into());
    };
    let ext = out.extension().and_then(|e| e.to_str()).unwrap_or("");
    if !matches!(ext, "parquet" | "csv") {
        return Err(UsageError(format!(
            "--out {}: expected a file name ending in .parquet or .csv",
            out.display()
        ))
        .into());
    }
    check_new_file("--out", out, o.force)?;
    if let Some(path) = o.plot {
        if crate::plot::Format::of(path).is_none() {
            return Err(UsageError(format!(
                "--plot {}: expected a file name ending in .png or .svg",
                path.display()
            ))
            .into());
        }
        check_new_file("--plot", path, o.force)?;
    }
    if (o.cells.is_some() || o.shallow_step.is_some())
        && !matches!(choice, Choice::Shallow | Choice::Planes)
    {
        return Err(UsageError(
            "--cells and --shallow-step: expected --model shallow or no --model (they set the \
             shallow-water liquid's resolution)"
                .into(),
        )
        .into());
    }
    // Without a model, the vehicle's own resolution: the response is its plant's.
    let (default_cells, default_step) = match choice {
        Choice::Planes => (
            slosh_core::run::SHALLOW_CELLS,
            slosh_core::run::SHALLOW_STEP,
        ),
        _ => (SHALLOW_CELLS, slosh_core::liquid::shallow::STEP),
    };
    let cells = o.cells.unwrap_or(default_cells);
    if !(8..=4096).contains(&cells) {
        return Err(UsageError(format!("--cells {cells}: expected 8 to 4096 cells")).into());
    }
    let shallow_step = o.shallow_step.unwrap_or(default_step);
    if !(shallow_step.is_finite() && (1e-4..=0.1).contains(&shallow_step)) {
        return Err(UsageError(format!(
            "--shallow-step {shallow_step}: expected a step of 0.0001 to 0.1 s"
        ))
        .into());
    }
    let motion = read_motion(o.motion)?;
    check_response_size(motion.duration(), o.dt, MAX_STEP)
        .map_err(|e| UsageError(format!("--motion {}: {e}", o.motion.display())))?;
    // The response's last sample: every reference must reach it, and is compared up to it.
    let end = (motion.duration() / o.dt).round() * o.dt;
    let references: Vec<(String, Columns)> = o
        .references
        .iter()
        .map(|p| {
            let label = p
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            let mut columns = read_response_csv(p)?;
            check_reference(&columns, o.dt, end)
                .map_err(|e| UsageError(format!("--reference {}: {e}", p.display())))?;
            let keep = columns
                .iter()
                .find(|(k, _)| k == "t")
                .map_or(0, |(_, t)| t.partition_point(|&t| t <= end + 1e-3 * o.dt));
            for (_, v) in &mut columns {
                v.truncate(keep);
            }
            Ok((label, columns))
        })
        .collect::<Result<_>>()?;
    // Built as the geometric model takes it (every section, any fills); the linear models
    // refuse what they cannot take when their planes are built.
    let tank = o.tank.tank(SloshModel::Geometric)?;
    let (vehicle, _) = slosh_core::Preset::Default.params();
    if tank.compartment_fills().iter().all(|&f| f == 0.0) {
        return Err(
            UsageError("every compartment is empty: there is no liquid to move".into()).into(),
        );
    }
    let motion_error = |e: slosh_core::ParamError| -> anyhow::Error {
        if e.field == "a_r" {
            UsageError(format!("--motion {}: {e}", o.motion.display())).into()
        } else {
            o.tank.error(&tank, e)
        }
    };
    let rows = match choice {
        Choice::Surge => surge_response(&tank, vehicle.gravity, &motion, o.dt, SURGE_CELLS)
            .map_err(motion_error)?,
        Choice::Shallow => {
            shallow_response(&tank, vehicle.gravity, &motion, o.dt, cells, shallow_step)
                .map_err(motion_error)?
        }
        Choice::Planes => planes_response(
            &tank,
            &vehicle,
            o.restitution,
            &motion,
            o.dt,
            MAX_STEP.min(o.dt),
            shallow_step,
            cells,
        )
        .map_err(|e| o.tank.error(&tank, e))?,
        Choice::Slosh(SloshModel::Geometric) => {
            TankLiquids::new(&tank, vehicle.gravity, o.restitution)
                .map_err(|e| o.tank.error(&tank, e))?
                .respond(&motion, o.dt, MAX_STEP.min(o.dt))
        }
        // The paper's or the modal model's bounded pendulums, the vehicle's planes held.
        Choice::Slosh(model) => pendulums_response(
            &tank,
            &vehicle,
            model,
            o.restitution,
            &motion,
            o.dt,
            MAX_STEP.min(o.dt),
        )
        .map_err(|e| o.tank.error(&tank, e))?,
    };
    let model_name = match choice {
        Choice::Surge => "surge",
        Choice::Shallow => "shallow",
        Choice::Planes => "per-plane",
        Choice::Slosh(model) => model.as_str(),
    };
    let columns = response_columns(&rows);
    let view: Vec<(&str, &[f64])> = columns.iter().map(|(k, v)| (*k, v.as_slice())).collect();
    crate::results::write_history(out, &view)?;
    println!("{}", out.display());
    let (a_p_max, a_r_max) = motion.largest_inputs();
    let (width, height) = tank.section.size();
    let own: Vec<(String, Vec<f64>)> = columns
        .iter()
        .map(|(k, v)| (k.to_string(), v.clone()))
        .collect();
    for (label, cols) in &references {
        let c = compare(
            &own,
            cols,
            o.dt,
            a_p_max,
            a_r_max,
            0.5 * width,
            0.5 * height,
            0.5 * tank.length / tank.compartments as f64,
        );
        println!("against {label}: {c}");
    }
    if let Some(path) = o.plot {
        let title = format!(
            "{} liquid, {}: {}",
            model_name,
            crate::plot::compartments_text(&tank.compartment_fills()),
            o.motion
                .file_name()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default()
        );
        let series_of = |names: &[&str]| -> Vec<(String, Vec<f64>, Vec<f64>)> {
            let mut out = Vec::new();
            let own = |n: &str| columns.iter().find(|(k, _)| *k == n).map(|(_, v)| v);
            for n in names {
                if let (Some(t), Some(v)) = (own("t"), own(n)) {
                    out.push((
                        format!("{n} ({})", model_name),
                        t.clone(),
                        v.iter().map(|x| x / 1e3).collect(),
                    ));
                }
                for (label, cols) in &references {
                    let col = |k: &str| cols.iter().find(|(c, _)| c == k).map(|(_, v)| v);
                    if let (Some(t), Some(v)) = (col("t"), col(n)) {
                        out.push((
                            format!("{n} ({label})"),
                            t.clone(),
                            v.iter().map(|x| x / 1e3).collect(),
                        ));
                    }
                }
            }
            out
        };
        // A load that is 0 throughout in every series (fx of a lateral motion) is left out.
        let nonzero = |names: &[&'static str]| -> Vec<&'static str> {
            names
                .iter()
                .copied()
                .filter(|n| {
                    series_of(&[n])
                        .iter()
                        .any(|(_, _, v)| v.iter().any(|x| x.abs() > 1e-9))
                })
                .collect()
        };
        let horizontal = series_of(&nonzero(&["fx", "fy"]));
        let vertical = series_of(&["fz"]);
        let moments = series_of(&nonzero(&["mx", "my"]));
        plot_line_panels(
            path,
            &title,
            &[
                LinePanel {
                    caption: "Horizontal force of the liquid on the tank",
                    x_label: "t (s)",
                    y_label: "force (kN)",
                    series: &horizontal,
                },
                LinePanel {
                    caption: "Vertical force",
                    x_label: "t (s)",
                    y_label: "force (kN)",
                    series: &vertical,
                },
                LinePanel {
                    caption: "Moment about the tank's centre",
                    x_label: "t (s)",
                    y_label: "moment (kN m)",
                    series: &moments,
                },
            ],
        )?;
        println!("{}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}
