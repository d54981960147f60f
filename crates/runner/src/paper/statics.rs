//! The geometric liquid's statics beside the paper's pendulum: the exact static rollover
//! threshold (SRT) of the default tanker against the linear models' (§13) at every fill,
//! the roll-over envelope under braking, and a delivery plan's thresholds (unequal fills).

use super::*;
use crate::plot::envelope::{Envelope, EnvelopeLine, plot_envelope};
use anyhow::Result;
use slosh_core::statics::Liquid;
use slosh_core::{Cargo, Preset, SloshModel, TankParams, TankerModel};
use std::fmt::Write as _;
use std::path::Path;

/// The fills of the SRT table.
const FILLS: [f64; 7] = [0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9];

pub(super) fn statics_section(
    envelope: &Ran,
    delivery: &Ran,
    out: &Path,
    rep: &mut Report,
) -> Result<()> {
    let mut body = String::new();
    let (vehicle, tank) = Preset::Default.params();
    let _ = writeln!(
        body,
        "The paper's pendulum and the modal model (§12) are linear: their steady state under a \
         constant lateral acceleration is `K q = F a`, and their static rollover threshold \
         (the steady lateral acceleration at which the first wheel lifts, §13) follows from \
         it. The geometric liquid takes the exact centre of gravity of the liquid at every \
         tilt (the free surface normal to the effective gravity in the tilted tank, walls and \
         roof included), so its steady states are exact hydrostatics. Default vehicle and \
         tank (circle of {} m, {} m long, one compartment); thresholds in g; rigid: the liquid \
         frozen at its rest shape.\n",
        fmt_num(tank.section.size().1),
        fmt_num(tank.length)
    );
    let _ = writeln!(
        body,
        "| fill | paper, sloshing | paper, rigid | modal, sloshing | geometric, sloshing | \
         geometric, rigid | geometric against paper |\n|---|---|---|---|---|---|---|"
    );
    for fill in FILLS {
        let linear = |model: SloshModel| -> Result<(f64, f64)> {
            let t = TankParams {
                fill,
                slosh_model: model,
                ..tank
            };
            let srt = TankerModel::new(&vehicle, &t, Cargo::Sloshing)?.static_rollover_threshold();
            Ok((srt.sloshing, srt.rigid))
        };
        let (paper, paper_rigid) = linear(SloshModel::Paper)?;
        let (modal, _) = linear(SloshModel::Modal)?;
        let geometric = TankParams {
            fill,
            slosh_model: SloshModel::Geometric,
            ..tank
        }
        .geometric_tanker(&vehicle)?;
        let exact = geometric.rollover_threshold(0.0, Liquid::Sloshing)?;
        let frozen = geometric.rollover_threshold(0.0, Liquid::Frozen)?;
        let _ = writeln!(
            body,
            "| {} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {:+.1} % |",
            fmt_num(fill),
            paper,
            paper_rigid,
            modal,
            exact.g,
            frozen.g,
            (exact.g / paper - 1.0) * 100.0
        );
    }
    let _ = writeln!(
        body,
        "\nIn a circle the exact liquid's weight and inertial force pass through the tank axis \
         at every tilt (its centroid moves on a circle about the axis), so the sloshing liquid \
         acts as if it sat on the axis; the paper's pendulum, hinged `r_p` above the liquid's \
         centre of gravity, puts it higher and understates the threshold, and the modal \
         model's fixed mass below the axis overstates it slightly. The rigid thresholds of the \
         linear and exact statics differ only by the small-angle approximation.\n"
    );

    // The envelope: the study's thresholds against deceleration, a line per fill.
    let st = &envelope.study;
    let decelerations = levels(&envelope.summary, "maneuver.deceleration")?;
    let fills = levels(&envelope.summary, "tank.fill")?;
    let mut lines = Vec::new();
    for &f in &fills {
        let mut points = Vec::new();
        for &d in &decelerations {
            let by = [("tank.fill", Lv::N(f)), ("maneuver.deceleration", Lv::N(d))];
            points.push((
                d,
                one(&envelope.runs, &by, "srt_g")?,
                one(&envelope.runs, &by, "srt_rigid_g")?,
            ));
        }
        lines.push(EnvelopeLine {
            label: format!("fill {}", fmt_num(f)),
            points,
        });
    }
    let file = "srt_envelope.png";
    plot_envelope(
        &out.join(file),
        &Envelope {
            title: "Exact static rollover threshold against a steady deceleration".into(),
            x_label: "steady deceleration (m/s²)".into(),
            lines,
        },
    )?;
    rep.figures += 1;
    let _ = writeln!(
        body,
        "Under braking (study `{}`, {}), the liquid surges forward and the front axle gains \
         what the rear loses: the threshold first rises, while the front inner wheel lifts \
         first, then falls once the rear axle's inner wheel does. Rigid cargo, which does not \
         surge, keeps the front axle critical longer.\n\n![The roll-over envelope]({file})\n",
        st.name,
        envelope.file.display()
    );

    // The delivery plan: the two orders of emptying the compartments.
    let d = &delivery.study;
    let n = d.base.tank.compartments as usize;
    let full = d.base.tank.fill_of(0);
    let state = |empty_front: usize, empty_rear: usize| -> Vec<f64> {
        (0..n)
            .map(|i| {
                if i < empty_front || i >= n - empty_rear {
                    0.0
                } else {
                    full
                }
            })
            .collect()
    };
    let _ = writeln!(
        body,
        "A delivery (study `{}`, {}): a tank of {n} equal compartments, each at {} or \
         empty, emptied one compartment at a time from the front or from the rear. Unequal \
         fills pitch the chassis at rest and move load between the axles.\n",
        d.name,
        delivery.file.display(),
        fmt_num(full)
    );
    let decels = levels(&delivery.summary, "maneuver.deceleration")?;
    let mut lowest = [f64::INFINITY; 2];
    let mut header = "| order | fills, front to rear |".to_string();
    let mut rule = "|---|---|".to_string();
    for &a in &decels {
        let _ = write!(header, " SRT at {} m/s² (wheel) | rigid |", fmt_num(a));
        rule += "---|---|";
    }
    let _ = writeln!(body, "{header}\n{rule}");
    for (k, (order, steps)) in [
        (
            "front first",
            (0..=n).map(|k| state(k, 0)).collect::<Vec<_>>(),
        ),
        (
            "rear first",
            (0..=n).map(|k| state(0, k)).collect::<Vec<_>>(),
        ),
    ]
    .into_iter()
    .enumerate()
    {
        for fills in steps {
            let mut by: Vec<(String, Lv<'_>)> = fills
                .iter()
                .enumerate()
                .map(|(i, &f)| (format!("tank.fill_{}", i + 1), Lv::N(f)))
                .collect();
            let mut row = format!(
                "| {order} | {} |",
                fills
                    .iter()
                    .map(|f| fmt_num(*f))
                    .collect::<Vec<_>>()
                    .join(" / ")
            );
            for &a in &decels {
                by.push(("maneuver.deceleration".into(), Lv::N(a)));
                let keys: Vec<(&str, Lv<'_>)> = by.iter().map(|(k, v)| (k.as_str(), *v)).collect();
                let rows = select(&delivery.runs, &keys)?;
                let wheel = rows
                    .column("srt_wheel")?
                    .str()?
                    .get(0)
                    .unwrap_or("")
                    .to_string();
                let srt = one(&delivery.runs, &keys, "srt_g")?;
                lowest[k] = lowest[k].min(srt);
                let _ = write!(
                    row,
                    " {srt:.4} ({wheel}) | {:.4} |",
                    one(&delivery.runs, &keys, "srt_rigid_g")?
                );
                by.pop();
            }
            let _ = writeln!(body, "{row}");
        }
    }
    let (safer, other) = if lowest[1] > lowest[0] {
        ("rear", "front")
    } else {
        ("front", "rear")
    };
    let _ = writeln!(
        body,
        "\nThe lowest sloshing threshold met along the delivery is {:.4} g emptying from the \
         {other} and {:.4} g emptying from the {safer}: emptying from the {other} leaves the \
         load toward the {safer} end, and the lightened {other} axle's inner wheel lifts sooner.",
        lowest[if other == "front" { 0 } else { 1 }],
        lowest[if safer == "front" { 0 } else { 1 }],
    );
    rep.section(
        "The geometric liquid's statics: the exact rollover threshold",
        body,
    );
    Ok(())
}
