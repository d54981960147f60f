//! `slosh pendulum`: the slosh pendulum of a tank and its static rollover threshold.

use crate::error::UsageError;
use anyhow::Result;
use clap::Args;
use slosh_core::{Cargo, GRAVITY, ParamError, Section, SloshModel, TankParams, TankerModel};
use std::process::ExitCode;

#[derive(Debug, Args)]
pub(super) struct PendulumArgs {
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

pub(super) fn cmd_pendulum(a: PendulumArgs) -> Result<ExitCode> {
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
