//! `slosh pendulum`: the slosh pendulum of a tank and its static rollover threshold.

use super::tank::TankArgs;
use crate::error::UsageError;
use anyhow::Result;
use clap::Args;
use slosh_core::statics::Liquid;
use slosh_core::{
    Cargo, GRAVITY, ParamError, SectionShape, SloshModel, TankParams, TankerModel, VehicleParams,
};
use std::process::ExitCode;

#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  slosh pendulum --diameter 2.4 --length 6.6 --fill 0.5\n  slosh pendulum --diameter 2.4 --length 6.6 --fill 0.5 --model modal --json\n  slosh pendulum --model geometric --diameter 2.4 --length 6.6 --compartments 3 --fills 0.8,0.5,0 --deceleration 3.5"
)]
pub(super) struct PendulumArgs {
    #[command(flatten)]
    tank: TankArgs,
    /// The slosh model: `paper` (the whole liquid on the equivalent rectangular tank's
    /// pendulum), `modal` (the tank's own first sloshing mode in each plane) or `geometric`
    /// (the liquid's exact geometry: the exact static rollover threshold).
    #[arg(long, default_value = "paper")]
    model: String,
    /// A full-height central longitudinal baffle (modal).
    #[arg(long)]
    longitudinal_baffle: bool,
    /// A steady deceleration under which the static rollover threshold is computed, m/s^2.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    deceleration: f64,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

pub(super) fn cmd_pendulum(a: PendulumArgs) -> Result<ExitCode> {
    let usage = |m: String| anyhow::Error::from(UsageError(m));
    let slosh_model = SloshModel::from_name(&a.model).ok_or_else(|| {
        usage(format!(
            "--model {}: expected one of {}",
            a.model,
            SloshModel::NAMES.join(", ")
        ))
    })?;
    if !(a.deceleration.is_finite() && (0.0..=MAX_DECELERATION).contains(&a.deceleration)) {
        return Err(usage(format!(
            "--deceleration {}: expected a deceleration from 0 to {MAX_DECELERATION} m/s^2",
            a.deceleration
        )));
    }
    let mut tank = a.tank.tank(slosh_model)?;
    tank.longitudinal_baffle = a.longitudinal_baffle;
    tank.validate().map_err(|e| a.tank.error(&tank, e))?;
    let (vehicle, _) = slosh_core::Preset::Default.params();
    if slosh_model == SloshModel::Geometric {
        return geometric(&a, &tank, &vehicle);
    }
    let tank_error = |e: ParamError| a.tank.error(&tank, e);
    let p = tank.slosh(GRAVITY).map_err(tank_error)?;
    let (vehicle, _) = slosh_core::Preset::Default.params();
    let srt = TankerModel::new(&vehicle, &tank, Cargo::Sloshing)
        .map_err(tank_error)?
        .static_rollover_threshold_braking(a.deceleration);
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
            "deceleration": a.deceleration,
            "srt_g": srt.sloshing,
            "srt_rigid_g": srt.rigid,
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        println!(
            "tank {}, length {} m, fill {}, density {} kg/m^3, {} compartment(s){}; \
             {} slosh model",
            shape(&tank),
            tank.length,
            tank.fill,
            tank.density,
            tank.compartments,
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
            "  static rollover threshold of the default vehicle{}: {:.4} g rigid, {:.4} g \
             sloshing",
            braking(a.deceleration),
            srt.rigid,
            srt.sloshing
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// The largest steady deceleration accepted, m/s^2 (1 g).
const MAX_DECELERATION: f64 = 9.81;

fn braking(deceleration: f64) -> String {
    if deceleration == 0.0 {
        String::new()
    } else {
        format!(" braking at {deceleration} m/s^2")
    }
}

fn shape(tank: &TankParams) -> String {
    match tank.section {
        SectionShape::Circle { diameter } => format!("D = {diameter} m"),
        SectionShape::Ellipse { width, height } => format!("ellipse {width} m x {height} m"),
        SectionShape::Rectangle { width, height } => format!("rectangle {width} m x {height} m"),
    }
}

/// `slosh pendulum --model geometric`: the exact static rollover threshold, sloshing and
/// rigid, and each compartment's liquid with its inertia factors.
fn geometric(a: &PendulumArgs, tank: &TankParams, vehicle: &VehicleParams) -> Result<ExitCode> {
    let tanker = tank
        .geometric_tanker(vehicle)
        .map_err(|e| a.tank.error(tank, e))?;
    let factors = tanker
        .inertia_factors()
        .map_err(|e| a.tank.error(tank, e))?;
    let srt = tanker
        .rollover_threshold(a.deceleration, Liquid::Sloshing)
        .map_err(|e| a.tank.error(tank, e))?;
    let rigid = tanker
        .rollover_threshold(a.deceleration, Liquid::Frozen)
        .map_err(|e| a.tank.error(tank, e))?;
    let compartments: Vec<serde_json::Value> = tanker
        .compartments()
        .iter()
        .zip(&factors)
        .enumerate()
        .map(|(i, (c, f))| {
            let rest = c.geometry.rest();
            serde_json::json!({
                "index": i + 1,
                "fill": c.geometry.fill(),
                "liquid_mass": c.mass,
                "cg_depth": if c.mass > 0.0 { Some(rest.surface_offset - rest.centroid[2]) } else { None },
                "lateral_frequency_hz": f.map(|f| f.lateral_frequency),
                "longitudinal_frequency_hz": f.map(|f| f.longitudinal_frequency),
                "kappa_y": f.map(|f| f.kappa_y),
                "kappa_x": f.map(|f| f.kappa_x),
            })
        })
        .collect();
    if a.json {
        let v = serde_json::json!({
            "model": "geometric",
            "deceleration": a.deceleration,
            "liquid_mass": tanker.liquid_mass(),
            "srt_g": srt.g,
            "srt_wheel": srt.wheel,
            "srt_rigid_g": rigid.g,
            "srt_rigid_wheel": rigid.wheel,
            "compartments": compartments,
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(ExitCode::SUCCESS);
    }
    println!(
        "tank {}, length {} m, {} compartment(s), density {} kg/m^3; geometric slosh model",
        shape(tank),
        tank.length,
        tank.compartments,
        tank.density
    );
    println!(
        "  compartment   fill   liquid mass (kg)   CG depth (m)   lateral (Hz)   longitudinal (Hz)   kappa_y   kappa_x"
    );
    for (i, (c, f)) in tanker.compartments().iter().zip(&factors).enumerate() {
        let rest = c.geometry.rest();
        match f {
            Some(f) => println!(
                "  {:>11}   {:>4}   {:>16.1}   {:>12.4}   {:>12.4}   {:>17.4}   {:>7.4}   {:>7.4}",
                i + 1,
                c.geometry.fill(),
                c.mass,
                rest.surface_offset - rest.centroid[2],
                f.lateral_frequency,
                f.longitudinal_frequency,
                f.kappa_y,
                f.kappa_x
            ),
            None => println!(
                "  {:>11}   {:>4}   {:>16.1}   (empty)",
                i + 1,
                c.geometry.fill(),
                c.mass
            ),
        }
    }
    println!(
        "  exact static rollover threshold of the default vehicle{}: {:.6} g sloshing ({} lifts \
         first), {:.6} g rigid ({})",
        braking(a.deceleration),
        srt.g,
        srt.wheel,
        rigid.g,
        rigid.wheel
    );
    Ok(ExitCode::SUCCESS)
}
