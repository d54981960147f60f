//! `slosh liquid`: the liquid of each compartment of a tank whose free surface is tilted by
//! given angles (its exact geometry, [`slosh_core::geometry`]), or with `--motion` the
//! tank's response to a prescribed motion ([`super::liquid_response`]).

use super::check_new_file;
use super::tank::TankArgs;
use crate::error::UsageError;
use crate::plot::liquid::{DrawnCompartment, LiquidFigure, plot_liquid};
use anyhow::Result;
use clap::Args;
use slosh_core::SloshModel;
use slosh_core::geometry::{MAX_SURFACE_ANGLE, WallContacts};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  slosh liquid --diameter 2.4 --length 6.6 --fill 0.5 --alpha 0.3 --beta 0\n  slosh liquid --section ellipse --width 2.6 --height 2.0 --length 6.6 --compartments 3 --fills 0.8,0.5,0 --alpha 0 --beta 0.34 --json\n  slosh liquid --diameter 2.4 --length 6.6 --fill 0.5 --alpha 0 --beta 0.6 --plot liquid.png\n  slosh liquid --diameter 2.4 --length 1 --fill 0.5 --motion motion.csv --out response.csv --plot response.png"
)]
pub(super) struct LiquidArgs {
    #[command(flatten)]
    tank: TankArgs,
    /// The free surface's lateral angle relative to the tank, rad (positive: rising toward
    /// +y, the outside of the turn).
    #[arg(
        long,
        allow_negative_numbers = true,
        required_unless_present = "motion",
        conflicts_with = "motion"
    )]
    alpha: Option<f64>,
    /// The free surface's longitudinal angle relative to the tank, rad (positive: rising
    /// toward the front).
    #[arg(
        long,
        allow_negative_numbers = true,
        required_unless_present = "motion",
        conflicts_with = "motion"
    )]
    beta: Option<f64>,
    /// A prescribed motion of the tank, CSV `t,a_p,a_r` (s, m/s^2; linear between rows, a
    /// time given twice a jump): write the liquid's loads on the tank to --out.
    #[arg(long)]
    motion: Option<PathBuf>,
    /// With --motion: the liquid model. By default each plane's chosen liquid as the vehicle
    /// steps it, its chassis held level (the bounded modal pendulum in roll, the dispersive
    /// shallow water in pitch at the vehicle's 24 cells and 10 ms; docs/validation.md);
    /// or one model for both planes: `modal` or `paper` (their pendulums, bounded by the
    /// roof), `geometric` (the flat surface in the exact geometry); or a pitch-plane model:
    /// `shallow` (dispersive shallow water along the compartment, any section) or `surge`
    /// (first-order shallow water along a box).
    #[arg(long, requires = "motion")]
    model: Option<String>,
    /// With --motion: the sampling interval of the response, s.
    #[arg(long, default_value_t = 0.005, requires = "motion")]
    dt: f64,
    /// With --motion, no --model or --model shallow: cells along each compartment of the
    /// shallow water (24 without --model, as the vehicle; 32 with --model shallow, the
    /// validated resolution; docs/model.md §17).
    #[arg(long, requires = "motion")]
    cells: Option<usize>,
    /// With --motion, no --model or --model shallow: the shallow water's step, s (10 ms
    /// without --model, as the vehicle; 5 ms with --model shallow; a step of several samples
    /// holds its loads over them, as the vehicle does).
    #[arg(long, requires = "motion")]
    shallow_step: Option<f64>,
    /// With --motion: the walls' coefficient of restitution of the bounded models.
    #[arg(long, default_value_t = slosh_core::liquid::tank::DEFAULT_RESTITUTION, requires = "motion")]
    restitution: f64,
    /// With --motion: the response file, .csv or .parquet (t, fx, fy, fz, mx, my, cx, cy, cz).
    #[arg(long, requires = "motion")]
    out: Option<PathBuf>,
    /// With --motion: a response CSV (a CFD solution, another model's response) to compare
    /// the model's with, by the CFD validation's measures, and to draw beside it with --plot;
    /// may be given more than once.
    #[arg(long, requires = "motion")]
    reference: Vec<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long, conflicts_with = "motion")]
    json: bool,
    /// Also draw the section and the side view to this file (.png or .svg); with --motion,
    /// the response's forces and moments against time.
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Overwrite --plot (and, with --motion, --out) when it exists.
    #[arg(long)]
    force: bool,
}

/// The walls a free surface meets, by name.
fn wall_names(w: &WallContacts) -> Vec<&'static str> {
    [
        (w.shell, "shell"),
        (w.front_end, "front end"),
        (w.rear_end, "rear end"),
        (w.roof, "roof"),
        (w.dry_bottom, "dry bottom"),
    ]
    .into_iter()
    .filter_map(|(met, name)| met.then_some(name))
    .collect()
}

pub(super) fn cmd_liquid(a: LiquidArgs) -> Result<ExitCode> {
    if let Some(motion) = &a.motion {
        return super::liquid_response::cmd_response(super::liquid_response::ResponseOptions {
            tank: &a.tank,
            motion,
            model: a.model.as_deref(),
            dt: a.dt,
            restitution: a.restitution,
            out: a.out.as_deref(),
            plot: a.plot.as_deref(),
            references: &a.reference,
            force: a.force,
            cells: a.cells,
            shallow_step: a.shallow_step,
        });
    }
    let (alpha, beta) = (a.alpha.unwrap_or(0.0), a.beta.unwrap_or(0.0));
    for (option, value) in [("--alpha", alpha), ("--beta", beta)] {
        if !(value.is_finite() && value.abs() <= MAX_SURFACE_ANGLE) {
            return Err(UsageError(format!(
                "{option} {value}: expected a free-surface angle from -{MAX_SURFACE_ANGLE} to \
                 {MAX_SURFACE_ANGLE} rad"
            ))
            .into());
        }
    }
    if let Some(path) = &a.plot {
        if crate::plot::Format::of(path).is_none() {
            return Err(UsageError(format!(
                "--plot {}: expected a file name ending in .png or .svg",
                path.display()
            ))
            .into());
        }
        check_new_file("--plot", path, a.force)?;
    }
    let tank = a.tank.tank(SloshModel::Geometric)?;
    let (vehicle, _) = slosh_core::Preset::Default.params();
    let tanker = tank
        .geometric_tanker(&vehicle)
        .map_err(|e| a.tank.error(&tank, e))?;
    let mut rows = Vec::new();
    for c in tanker.compartments() {
        let state = c
            .geometry
            .liquid(alpha, beta)
            .map_err(|e| UsageError(e.to_string()))?;
        rows.push((c, state));
    }
    if a.json {
        let compartments: Vec<serde_json::Value> = rows
            .iter()
            .enumerate()
            .map(|(i, (c, s))| {
                serde_json::json!({
                    "index": i + 1,
                    "fill": c.geometry.fill(),
                    "liquid_mass": c.mass,
                    "surface_offset": s.surface_offset,
                    "cg": s.centroid,
                    "surface_meets": wall_names(&s.walls),
                })
            })
            .collect();
        let v = serde_json::json!({
            "alpha": alpha,
            "beta": beta,
            "compartments": compartments,
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        println!(
            "free surface at alpha = {} rad, beta = {} rad relative to the tank; centroids \
             from each compartment's centre on the axis (x forward, y toward +alpha, z up)",
            alpha, beta
        );
        println!(
            "  compartment   fill   liquid mass (kg)   surface offset (m)   cg x (m)   cg y (m)   cg z (m)   the surface meets"
        );
        for (i, (c, s)) in rows.iter().enumerate() {
            println!(
                "  {:>11}   {:>4}   {:>16.1}   {:>18.6}   {:>8.5}   {:>8.5}   {:>8.5}   {}",
                i + 1,
                c.geometry.fill(),
                c.mass,
                s.surface_offset,
                s.centroid[0],
                s.centroid[1],
                s.centroid[2],
                wall_names(&s.walls).join(", ")
            );
        }
    }
    if let Some(path) = &a.plot {
        let fig = LiquidFigure {
            title: crate::plot::compartments_text(&tank.compartment_fills()),
            section: tank.section,
            alpha,
            beta,
            compartments: rows
                .iter()
                .map(|(c, s)| DrawnCompartment {
                    x: c.x,
                    length: c.geometry.length(),
                    surface_offset: s.surface_offset,
                    centroid: (c.mass > 0.0).then_some(s.centroid),
                })
                .collect(),
        };
        plot_liquid(path, &fig)?;
        if !a.json {
            println!("{}", path.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}
