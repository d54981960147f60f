//! The figure of the modal model's lateral mode against the fill: its sloshing-mass fraction
//! and frequency for the tank's circle and two ellipses of the same section area.

use super::*;
use crate::plot::{self, LinePanel};
use anyhow::{Result, anyhow};
use slosh_core::modal::{ModalGeometry, fill_table};
use slosh_core::{GRAVITY, SectionShape, SloshModel};
use std::fmt::Write as _;
use std::path::Path;

/// The ellipses of the figure: width / height, at the circle's section area.
const ELLIPSE_ASPECTS: [f64; 2] = [1.5, 2.0];

/// Draws the lateral mode's sloshing-mass fraction and frequency against the fill for the
/// tank's circle and two ellipses of the same section area; returns the report's text.
pub(super) fn modal_fill_figure(
    tank: &slosh_core::TankParams,
    out: &Path,
    rep: &mut Report,
) -> Result<String> {
    // The paper's circle: its height is its diameter.
    let d = tank.section.size().1;
    let fills: Vec<f64> = (5..=95).map(|i| i as f64 / 100.0).collect();
    let mut sections = vec![(format!("circle (D = {} m)", fmt_num(d)), d, d)];
    for a in ELLIPSE_ASPECTS {
        let (w, h) = (d * a.sqrt(), d / a.sqrt());
        sections.push((
            format!("ellipse {}:1 ({w:.3} m x {h:.3} m)", fmt_num(a)),
            w,
            h,
        ));
    }
    let mut mass = Vec::new();
    let mut freq = Vec::new();
    let mut at_half = Vec::new();
    for (label, w, h) in &sections {
        let geometry = ModalGeometry::new(*w, *h, false, tank.length)?;
        let table = fill_table(&geometry).map_err(|e| anyhow!("{label}: {e}"))?;
        let mut m = Vec::new();
        let mut f = Vec::new();
        for &fill in &fills {
            let modes = table.at(fill).map_err(|e| anyhow!("{label}: {e}"))?;
            m.push(modes.roll.mass_fraction);
            f.push(modes.roll.frequency(GRAVITY));
        }
        let half = table.at(0.5).map_err(|e| anyhow!("{label}: {e}"))?;
        at_half.push((
            label.clone(),
            half.roll.mass_fraction,
            half.roll.frequency(GRAVITY),
        ));
        mass.push((label.clone(), fills.clone(), m));
        freq.push((label.clone(), fills.clone(), f));
    }
    // The paper's pendulum of the circle: the whole liquid, at the equivalent rectangle's
    // frequency.
    let paper_label = format!("paper's pendulum, circle (D = {} m)", fmt_num(d));
    let mut paper_f = Vec::new();
    for &fill in &fills {
        let t = slosh_core::TankParams {
            fill,
            slosh_model: SloshModel::Paper,
            section: SectionShape::Circle { diameter: d },
            overrides: Default::default(),
            longitudinal_baffle: false,
            compartments: 1,
            ..*tank
        };
        paper_f.push(t.slosh(GRAVITY)?.roll_frequency);
    }
    mass.push((paper_label.clone(), fills.clone(), vec![1.0; fills.len()]));
    freq.push((paper_label, fills.clone(), paper_f));
    plot::plot_line_panels(
        &out.join(MODAL_FILL_FIGURE),
        "First lateral (roll-plane) sloshing mode against the fill",
        &[
            LinePanel {
                caption: "Sloshing mass of the first lateral mode",
                x_label: "fill (volume fraction, -)",
                y_label: "m1 / m_liquid (-)",
                series: &mass,
            },
            LinePanel {
                caption: "Frequency of the first lateral mode",
                x_label: "fill (volume fraction, -)",
                y_label: "frequency (Hz)",
                series: &freq,
            },
        ],
    )?;
    rep.figures += 1;
    let mut s = format!(
        "![The first lateral sloshing mode against the fill]({MODAL_FILL_FIGURE})\n\n\
         The figure gives the first lateral mode of the modal model against the fill ({} to \
         {}): its sloshing mass as a fraction of the liquid (top) and its frequency in Hz \
         (bottom), for the tank's circle and for ellipses of width / height {} with the same \
         section area (so the same liquid at every fill), beside the paper's pendulum of the \
         circle (the whole liquid, at the frequency of eq. 5). At half fill ",
        fmt_num(fills[0]),
        fmt_num(fills[fills.len() - 1]),
        ELLIPSE_ASPECTS.map(fmt_num).join(" and ")
    );
    let parts: Vec<String> = at_half
        .iter()
        .map(|(l, m, f)| format!("the {l} swings {m:.3} of the liquid at {f:.3} Hz"))
        .collect();
    let _ = write!(s, "{}.", list(&parts));
    let ordered = |f: &dyn Fn(&(String, f64, f64)) -> f64, up: bool| {
        at_half.windows(2).all(|w| {
            if up {
                f(&w[1]) > f(&w[0])
            } else {
                f(&w[1]) < f(&w[0])
            }
        })
    };
    match (ordered(&|x| x.1, true), ordered(&|x| x.2, false)) {
        (true, true) => {
            s += " The flatter the section, the larger the share of the liquid that sloshes \
                  and the lower its frequency."
        }
        (true, false) => s += " The flatter the section, the larger the share that sloshes.",
        (false, true) => s += " The flatter the section, the lower the frequency.",
        (false, false) => {}
    }
    let falls = mass
        .iter()
        .take(sections.len())
        .all(|(_, _, m)| m.windows(2).all(|w| w[1] <= w[0]));
    if falls {
        s += " In every section the sloshing share falls as the tank fills.";
    }
    s.push('\n');
    Ok(s)
}
