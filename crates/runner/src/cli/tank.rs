//! The tank options that `slosh pendulum` and `slosh liquid` share: section, size,
//! compartments and fills, turned into [`TankParams`] with errors that name the option.

use crate::error::UsageError;
use clap::Args;
use slosh_core::{ParamError, SectionShape, SloshModel, TankParams};

/// A tank as options give it.
#[derive(Debug, Args)]
pub(super) struct TankArgs {
    /// Tank diameter, m (a circle's; an ellipse or a rectangle takes --width and --height).
    #[arg(long, allow_negative_numbers = true)]
    pub(super) diameter: Option<f64>,
    /// The tank's section: `circle` (--diameter), `ellipse` or `rectangle` (--width,
    /// --height).
    #[arg(long, default_value = "circle")]
    pub(super) section: String,
    /// Width of an elliptic or rectangular section, m.
    #[arg(long, allow_negative_numbers = true)]
    pub(super) width: Option<f64>,
    /// Height of an elliptic or rectangular section, m.
    #[arg(long, allow_negative_numbers = true)]
    pub(super) height: Option<f64>,
    /// Tank length, m.
    #[arg(long, allow_negative_numbers = true)]
    pub(super) length: f64,
    /// Equal compartments along the tank, by transverse bulkheads.
    #[arg(long, default_value_t = 1)]
    pub(super) compartments: u32,
    /// Volume fill fraction of every compartment.
    #[arg(long, allow_negative_numbers = true, conflicts_with = "fills")]
    pub(super) fill: Option<f64>,
    /// A fill per compartment, from the front, e.g. 0.8,0.5,0 (the geometric model).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub(super) fills: Option<Vec<f64>>,
    /// Liquid density, kg/m^3.
    #[arg(long, default_value_t = 1000.0, allow_negative_numbers = true)]
    pub(super) density: f64,
}

fn usage(message: String) -> anyhow::Error {
    UsageError(message).into()
}

impl TankArgs {
    /// The section of the options.
    fn section(&self) -> anyhow::Result<SectionShape> {
        match self.section.as_str() {
            "circle" => {
                let d = self.diameter.ok_or_else(|| {
                    usage("--diameter: required for a circular section (--section circle)".into())
                })?;
                for (option, given) in [("--width", self.width), ("--height", self.height)] {
                    if given.is_some() {
                        return Err(usage(format!(
                            "{option}: for an elliptic or rectangular section (--section \
                             ellipse or rectangle); a circle takes --diameter"
                        )));
                    }
                }
                Ok(SectionShape::Circle { diameter: d })
            }
            kind @ ("ellipse" | "rectangle") => {
                let (Some(width), Some(height)) = (self.width, self.height) else {
                    return Err(usage(format!(
                        "--section {kind}: expected --width W and --height H"
                    )));
                };
                if self.diameter.is_some() {
                    return Err(usage(format!(
                        "--diameter: for a circular section; {} takes --width and --height",
                        if kind == "ellipse" {
                            "an ellipse"
                        } else {
                            "a rectangle"
                        }
                    )));
                }
                Ok(if kind == "ellipse" {
                    SectionShape::Ellipse { width, height }
                } else {
                    SectionShape::Rectangle { width, height }
                })
            }
            other => Err(usage(format!(
                "--section {other}: expected circle, ellipse or rectangle"
            ))),
        }
    }

    /// The options as the section's size (`--diameter D` or `--width W --height H`).
    pub(super) fn size(&self) -> String {
        match (self.diameter, self.width, self.height) {
            (Some(d), _, _) => format!("--diameter {d}"),
            (_, Some(w), Some(h)) => format!("--width {w} --height {h}"),
            _ => String::new(),
        }
    }

    /// The tank for `slosh_model` (other fields at their defaults), validated; an error names
    /// the option at fault.
    pub(super) fn tank(&self, slosh_model: SloshModel) -> anyhow::Result<TankParams> {
        let section = self.section()?;
        let mut tank = TankParams {
            length: self.length,
            density: self.density,
            slosh_model,
            section,
            compartments: self.compartments,
            ..TankParams::default()
        };
        match (self.fill, &self.fills) {
            (Some(f), None) => tank.set_fill(f),
            (None, Some(fills)) => {
                if fills.len() != self.compartments as usize {
                    return Err(usage(format!(
                        "--fills {}: {} fill(s) for {} compartment(s); expected one per \
                         compartment (--compartments {})",
                        join(fills),
                        fills.len(),
                        self.compartments,
                        fills.len()
                    )));
                }
                if fills.len() > slosh_core::tank::MAX_COMPARTMENTS {
                    return Err(usage(format!(
                        "--fills: {} fills; expected at most {} compartments",
                        fills.len(),
                        slosh_core::tank::MAX_COMPARTMENTS
                    )));
                }
                tank.set_fill(fills[0]);
                for (i, &f) in fills.iter().enumerate() {
                    tank.set_compartment_fill(i, f);
                }
            }
            _ => return Err(usage("expected --fill F or --fills F1,F2,..".into())),
        }
        tank.validate().map_err(|e| self.error(&tank, e))?;
        Ok(tank)
    }

    /// A tank parameter's error as the option that set it.
    pub(super) fn error(&self, tank: &TankParams, e: ParamError) -> anyhow::Error {
        let option = e.field.trim_start_matches("tank.");
        let value = slosh_core::error::shown(e.value);
        // The model is the option `--model` here, not the study key.
        let expected = e
            .expected
            .replace("(tank.slosh_model = \"geometric\")", "(--model geometric)")
            .replace("(tank.slosh_model = \"modal\")", "(--model modal)");
        let e = ParamError {
            field: e.field.clone(),
            value: e.value,
            expected,
        };
        usage(match option {
            "diameter" | "length" | "fill" | "density" | "width" | "height" | "compartments" => {
                format!("--{option} {value}: expected {}", e.expected)
            }
            // A compartment's fill is `--fills`' when given, otherwise `--fill`'s.
            o if o.starts_with("fill_") => {
                let i: usize = o[5..].parse().unwrap_or(1);
                match &self.fills {
                    Some(fills) => format!(
                        "--fills {}: compartment {i}'s fill is {value}: expected {}",
                        join(fills),
                        e.expected
                    ),
                    None => format!("--fill {value}: expected {}", e.expected),
                }
            }
            "section" => format!("--section {}: expected {}", self.section, e.expected),
            "longitudinal_baffle" => format!("--longitudinal-baffle: expected {}", e.expected),
            // The tank's centre height is fixed here: a tank too large for it is the size's
            // fault.
            "center_height" => format!(
                "{}: expected a section at most {} m high, twice the tank's centre height above \
                 the ground ({} m)",
                self.size(),
                2.0 * tank.center_height,
                tank.center_height
            ),
            other => format!(
                "{} --length {} --density {}: the tank's {other} is {value}: expected {}",
                self.size(),
                self.length,
                self.density,
                e.expected
            ),
        })
    }
}

fn join(values: &[f64]) -> String {
    values
        .iter()
        .map(|&v| slosh_core::error::shown(v))
        .collect::<Vec<_>>()
        .join(",")
}
