//! The modal slosh model on the paper's brake in turn: the paper's cases run again with the
//! tank's own first sloshing mode in each plane (`tank.slosh_model = "modal"`), one and three
//! compartments, beside the paper's pendulum; the static rollover thresholds; and a figure of
//! the lateral mode's sloshing mass and frequency against the fill for three sections.

#![allow(clippy::needless_range_loop)]

use super::*;
use anyhow::{Result, anyhow, bail};
use slosh_core::{Axle, Cargo, LINEAR_RANGE_LIMIT, SectionShape, SloshModel, TankerModel};
use std::fmt::Write as _;
use std::path::Path;

/// The figure of the lateral mode against the fill.
pub(super) const MODAL_FILL_FIGURE: &str = "modal_fill.png";

/// One brake-in-turn run of one model, as the section's table gives it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Case {
    /// Max LLTR up to the stop, front and rear.
    pub(super) to_stop: [f64; 2],
    /// Max LLTR over the run, front and rear.
    pub(super) run: [f64; 2],
    /// When the vehicle stops, s.
    pub(super) t_stop: f64,
    /// The first wheel lift: time (s) and axle.
    pub(super) lift: Option<(f64, Axle)>,
    /// Smallest total axle load over the run, front and rear, as a fraction of static.
    pub(super) load_min: [f64; 2],
    /// The first time an axle's total load reaches zero (s), and the axle.
    pub(super) unload: Option<(f64, Axle)>,
    /// Largest pitch slosh angle, rad.
    pub(super) pitch_angle_max: f64,
}

impl Case {
    /// The axle with the larger max LLTR up to the stop (front on a tie).
    pub(super) fn worst_to_stop(&self) -> Axle {
        if self.to_stop[0] >= self.to_stop[1] {
            Axle::Front
        } else {
            Axle::Rear
        }
    }

    /// The axle with the larger max LLTR over the run; on a tie (both at 1) the axle whose
    /// wheel lifted first, else the front.
    pub(super) fn worst_run(&self) -> Axle {
        if self.run[0] > self.run[1] {
            Axle::Front
        } else if self.run[1] > self.run[0] {
            Axle::Rear
        } else {
            self.lift.map(|(_, a)| a).unwrap_or(Axle::Front)
        }
    }

    /// Whether the first wheel lift (if any) comes after the stop.
    pub(super) fn lift_after_stop(&self) -> Option<bool> {
        self.lift.map(|(t, _)| t > self.t_stop)
    }

    /// Whether the first axle unloading (if any) comes after the stop.
    pub(super) fn unload_after_stop(&self) -> Option<bool> {
        self.unload.map(|(t, _)| t > self.t_stop)
    }
}

/// One model's cases, `[reading][radius index]`.
pub(super) struct ModelCases {
    pub(super) label: String,
    pub(super) cases: [[Case; 3]; 2],
}

impl ModelCases {
    fn all(&self) -> impl Iterator<Item = &Case> {
        self.cases.iter().flatten()
    }
}

/// A brake-in-turn run of `ran` (the first selected by `by`) as a [`Case`]: the whole-run
/// metrics from the stored run, the timings (stop, unloading) from its time history.
fn case_of(ran: &Ran, by: &[(&str, Lv<'_>)]) -> Result<Case> {
    let idx = run_of(&ran.runs, by)?;
    let tr = simulate_run(&ran.study, idx)?;
    let bm = brake_metrics(&tr);
    let stored = |name: &str| one(&ran.runs, by, name);
    let rows = select(&ran.runs, by)?;
    let lift_axle = strs(&rows, "lift_axle")?;
    let t_lift = stored("t_lift")?;
    let lift = if t_lift.is_finite() {
        let axle = match lift_axle.first().map(String::as_str) {
            Some("front") => Axle::Front,
            Some("rear") => Axle::Rear,
            other => bail!("run {idx}: a wheel lift on axle {other:?}"),
        };
        Some((t_lift, axle))
    } else {
        None
    };
    let axle_sum = |i: usize, a: usize| tr.forces_kn[2 * a][i] + tr.forces_kn[2 * a + 1][i];
    let unload = (0..tr.t.len()).find_map(|i| {
        [Axle::Front, Axle::Rear]
            .into_iter()
            .enumerate()
            .find(|&(a, _)| axle_sum(i, a) <= 0.0)
            .map(|(_, axle)| (tr.t[i], axle))
    });
    if (stored("axle_unload")? > 0.5) != unload.is_some() {
        bail!("run {idx}: the stored axle_unload and the time history disagree");
    }
    Ok(Case {
        to_stop: [bm.front_to_stop, bm.rear_to_stop],
        run: [stored("lltr_front_max")?, stored("lltr_rear_max")?],
        t_stop: bm.t_stop,
        lift,
        load_min: [
            stored("axle_load_min_front")?,
            stored("axle_load_min_rear")?,
        ],
        unload,
        pitch_angle_max: stored("slosh_angle_pitch_max")?,
    })
}

/// "all 6", "none of the 6" or "2 of 6".
fn of(n: usize, total: usize) -> String {
    if n == 0 {
        format!("none of the {total}")
    } else if n == total {
        format!("all {total}")
    } else {
        format!("{n} of {total}")
    }
}

/// "all of them", "none of them" or "2 of them".
fn of_them(n: usize, total: usize) -> String {
    if n == total {
        "all of them".into()
    } else if n == 0 {
        "none of them".into()
    } else {
        format!("{n} of them")
    }
}

/// "lo" or "lo to hi" of values, to `d` decimals.
fn span(values: impl Iterator<Item = f64>, d: usize) -> String {
    let v: Vec<f64> = values.collect();
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let (a, b) = (format!("{lo:.d$}"), format!("{hi:.d$}"));
    if a == b { a } else { format!("{a} to {b}") }
}

/// Per reading, how many of a model's cases satisfy `f`: "A 3, B 1".
fn per_reading(m: &ModelCases, f: impl Fn(&Case) -> bool) -> String {
    format!(
        "A {}, B {}",
        m.cases[0].iter().filter(|c| f(c)).count(),
        m.cases[1].iter().filter(|c| f(c)).count()
    )
}

/// The section's findings, computed from the cases: one bullet each on wheel lifts,
/// axle unloading, the worst axle and the braking phase. `models[0]` is the paper's pendulum.
pub(super) fn findings(models: &[ModelCases]) -> String {
    let mut s = String::new();
    let total = models.first().map(|m| m.all().count()).unwrap_or(0);

    // Wheel lifts.
    let lifts: Vec<String> = models
        .iter()
        .map(|m| {
            let n = m.all().filter(|c| c.lift.is_some()).count();
            let after: Vec<&Case> = m
                .all()
                .filter(|c| c.lift_after_stop() == Some(true))
                .collect();
            let mut t = format!("with the {} in {} cases", m.label, of(n, total));
            if n > 0 {
                let _ = write!(
                    t,
                    " ({}), {} after the stop",
                    per_reading(m, |c| c.lift.is_some()),
                    of_them(after.len(), n),
                );
                if !after.is_empty() {
                    let _ = write!(
                        t,
                        " ({} s after it)",
                        span(
                            after
                                .iter()
                                .map(|c| c.lift.map(|l| l.0).unwrap_or(f64::NAN) - c.t_stop),
                            2
                        )
                    );
                }
                let _ = write!(
                    t,
                    ", on the {} axle",
                    axles(m.all().filter_map(|c| c.lift.map(|l| l.1)))
                );
            }
            t
        })
        .collect();
    let _ = writeln!(s, "* **Wheel lifts.** A wheel lifts {}.", lifts.join("; "));

    // Axle unloading.
    let unloads: Vec<String> = models
        .iter()
        .map(|m| {
            let n = m.all().filter(|c| c.unload.is_some()).count();
            let after = m
                .all()
                .filter(|c| c.unload_after_stop() == Some(true))
                .count();
            let mut t = format!("with the {} in {} cases", m.label, of(n, total));
            if n > 0 {
                let _ = write!(
                    t,
                    " ({}), the {} axle, {} after the stop",
                    per_reading(m, |c| c.unload.is_some()),
                    axles(m.all().filter_map(|c| c.unload.map(|u| u.1))),
                    of_them(after, n)
                );
            }
            let _ = write!(
                t,
                ", the smallest front axle load {} of static",
                span(m.all().map(|c| c.load_min[0]), 3)
            );
            t
        })
        .collect();
    let _ = writeln!(
        s,
        "* **Axle unloading.** An axle's total load reaches zero (it lifts as a whole, which \
         makes its LLTR 1 without any roll-over) {}.",
        unloads.join("; ")
    );

    // Worst axle.
    let worst: Vec<String> = models
        .iter()
        .map(|m| {
            format!(
                "with the {} in {} cases over the run and {} up to the stop",
                m.label,
                of(
                    m.all().filter(|c| c.worst_run() == Axle::Front).count(),
                    total
                ),
                of(
                    m.all().filter(|c| c.worst_to_stop() == Axle::Front).count(),
                    total
                )
            )
        })
        .collect();
    let _ = writeln!(
        s,
        "* **Worst axle.** The paper names the {PAPER_WORST_AXLE} axle. The front axle is the \
         worst {}.",
        worst.join("; ")
    );

    // The braking phase.
    if let Some(paper) = models.first() {
        let changes: Vec<String> = models[1..]
            .iter()
            .map(|m| {
                let rel = paper.all().zip(m.all()).map(|(p, c)| {
                    (c.to_stop[0].max(c.to_stop[1]) / p.to_stop[0].max(p.to_stop[1]) - 1.0) * 100.0
                });
                format!("{} % with the {}", span(rel, 0), m.label)
            })
            .collect();
        if !changes.is_empty() {
            let _ = writeln!(
                s,
                "* **Braking phase.** Up to the stop, against the {}, the peak LLTR (larger \
                 axle) changes by {}.",
                paper.label,
                list(&changes)
            );
        }
    }
    s
}

/// The distinct axles named, "front", "rear" or "front and rear".
fn axles(it: impl Iterator<Item = Axle>) -> String {
    let v: Vec<Axle> = it.collect();
    match (v.contains(&Axle::Front), v.contains(&Axle::Rear)) {
        (true, true) => "front and rear".into(),
        (false, true) => "rear".into(),
        _ => "front".into(),
    }
}

/// "a", "a and b", "a, b and c".
pub(super) fn list(items: &[String]) -> String {
    match items {
        [] => String::new(),
        [a] => a.clone(),
        [rest @ .., last] => format!("{} and {last}", rest.join(", ")),
    }
}

fn lift_cell(c: &Case) -> String {
    match c.lift {
        None => "none".into(),
        Some((t, axle)) => format!(
            "{} at {t:.2} s ({:.2} s {} the stop)",
            axle.as_str(),
            (t - c.t_stop).abs(),
            if t > c.t_stop { "after" } else { "before" }
        ),
    }
}

fn unload_cell(c: &Case) -> String {
    match c.unload {
        None => "no".into(),
        Some((t, axle)) => format!(
            "{} at {t:.2} s ({})",
            axle.as_str(),
            if t > c.t_stop {
                "after the stop"
            } else {
                "before the stop"
            }
        ),
    }
}

/// Builds the section: the paper's pendulum from `brake` (`tank.cargo = "sloshing"`), the
/// modal model from `modal` at each of its `tank.compartments` levels.
pub(super) fn modal_section(brake: &Ran, modal: &Ran, out: &Path, rep: &mut Report) -> Result<()> {
    let st = &modal.study;
    if st.base.tank.slosh_model != SloshModel::Modal {
        bail!(
            "{}: the study {} must set tank.slosh_model = \"modal\"",
            modal.file.display(),
            st.name
        );
    }
    let compartments = levels(&modal.summary, "tank.compartments")
        .unwrap_or_else(|_| vec![st.base.tank.compartments as f64]);
    let mut models: Vec<ModelCases> = Vec::new();
    let cases = |ran: &Ran, label: String, extra: &[(&str, Lv<'_>)]| -> Result<ModelCases> {
        let mut c = [[None; 3]; 2];
        for k in 0..2 {
            for (j, &r0) in PAPER_RADII.iter().enumerate() {
                let mut by = vec![("maneuver.radius", Lv::N(radius_for(k, r0)))];
                by.extend_from_slice(extra);
                c[k][j] = Some(case_of(ran, &by)?);
            }
        }
        Ok(ModelCases {
            label,
            cases: c.map(|row| row.map(|x| x.expect("filled"))),
        })
    };
    models.push(cases(
        brake,
        "paper's pendulum".into(),
        &[("tank.cargo", Lv::S("sloshing"))],
    )?);
    let has_compartments = modal
        .summary
        .get_column_names()
        .iter()
        .any(|c| c.as_str() == "tank.compartments");
    for &n in &compartments {
        let extra: Vec<(&str, Lv<'_>)> = if has_compartments {
            vec![("tank.compartments", Lv::N(n))]
        } else {
            Vec::new()
        };
        let label = format!(
            "modal model ({} compartment{})",
            fmt_num(n),
            if n == 1.0 { "" } else { "s" }
        );
        models.push(cases(modal, label, &extra)?);
    }

    // The equivalent models and static rollover thresholds at the fills of the studies.
    let config = |ran: &Ran, by: &[(&str, Lv<'_>)]| -> Result<crate::study::RunConfig> {
        let p = ran.study.design.point(run_of(&ran.runs, by)?);
        ran.study.config_for(&p.factors).map_err(anyhow::Error::msg)
    };
    let mut fills = vec![brake.study.base.tank.fill, st.base.tank.fill];
    for ran in [brake, modal] {
        if let Ok(v) = levels(&ran.summary, "tank.fill") {
            fills.extend(v);
        }
    }
    fills.sort_by(|a, b| a.total_cmp(b));
    fills.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
    let mut configs = vec![(
        "paper's pendulum, Table 1 liquid".to_owned(),
        config(brake, &[("tank.cargo", Lv::S("sloshing"))])?,
    )];
    for (i, &n) in compartments.iter().enumerate() {
        let by: Vec<(&str, Lv<'_>)> = if has_compartments {
            vec![("tank.compartments", Lv::N(n))]
        } else {
            Vec::new()
        };
        configs.push((
            format!("{}, liquid from the geometry", models[1 + i].label),
            config(modal, &by)?,
        ));
    }
    let mut body = String::new();
    let tank = &st.base.tank;
    let _ = writeln!(
        body,
        "Not a paper figure. Study `{}` ({}) runs the paper's brake in turn (the cases of \
         `{BRAKE}`: {} km/h, {} m/s^2 to the stop, the radii of both readings, fill {}) with \
         the modal slosh model (docs/model.md, section 12) in place of the paper's pendulum: \
         the same vehicle and the same {} m x {} m tank, {} section, {} baffle, with {} \
         compartments. The modal model swings only the first mode's sloshing mass in each \
         plane and carries the rest of the liquid with the tank; it takes the liquid's mass, \
         centre of gravity and pendulums from the tank's geometry, of which Table 1's liquid \
         values are the rounded form.\n",
        st.name,
        modal.file.display(),
        fmt_num(st.base.maneuver.initial_speed_kmh.unwrap_or(f64::NAN)),
        fmt_num(st.base.maneuver.deceleration.unwrap_or(f64::NAN)),
        fmt_num(tank.fill),
        fmt_num(tank.section.size().1),
        fmt_num(tank.length),
        match tank.section {
            SectionShape::Circle { .. } => "circular",
            SectionShape::Ellipse { .. } => "elliptic",
            SectionShape::Rectangle { .. } => "rectangular",
        },
        if tank.longitudinal_baffle { "a" } else { "no" },
        compartments
            .iter()
            .map(|n| fmt_num(*n))
            .collect::<Vec<_>>()
            .join(" and "),
    );
    let _ = writeln!(
        body,
        "The equivalent models and the static rollover threshold (SRT: the steady lateral \
         acceleration at which the first wheel lifts, `TankerModel::static_rollover_threshold`; \
         rigid = the liquid frozen at its centre of gravity):\n"
    );
    let _ = writeln!(
        body,
        "| fill | model | liquid mass (kg) | roll: sloshing mass / liquid, Hz | pitch: \
         sloshing mass / liquid, Hz | SRT rigid (g) | SRT sloshing (g) |\n\
         |---|---|---|---|---|---|---|"
    );
    let mut srt_rows = Vec::new();
    for &fill in &fills {
        for (label, cfg) in &configs {
            let mut t = cfg.tank;
            t.fill = fill;
            let model = TankerModel::new(&cfg.vehicle, &t, Cargo::Sloshing)?;
            let p = &model.slosh;
            let srt = model.static_rollover_threshold();
            let _ = writeln!(
                body,
                "| {} | {label} | {:.0} | {:.4}, {:.4} | {:.4}, {:.4} | {:.4} | {:.4} |",
                fmt_num(fill),
                p.liquid_mass,
                p.roll.sloshing_mass / p.liquid_mass,
                p.roll_frequency,
                p.pitch.sloshing_mass / p.liquid_mass,
                p.pitch_frequency,
                srt.rigid,
                srt.sloshing
            );
            srt_rows.push((fill, label.clone(), srt));
        }
    }
    if let (Some(paper), Some(modal1)) = (srt_rows.first(), srt_rows.get(1)) {
        let _ = writeln!(
            body,
            "\nAt fill {} the paper's pendulum lowers the SRT from {:.4} g (rigid) to {:.4} g \
             ({:+.1} %), the modal model from {:.4} g to {:.4} g ({:+.1} %).\n",
            fmt_num(paper.0),
            paper.2.rigid,
            paper.2.sloshing,
            (paper.2.sloshing / paper.2.rigid - 1.0) * 100.0,
            modal1.2.rigid,
            modal1.2.sloshing,
            (modal1.2.sloshing / modal1.2.rigid - 1.0) * 100.0
        );
    }

    // The cases, one table per reading.
    let _ = writeln!(
        body,
        "The cases. \"Up to the stop\" and \"over the run\" as in the brake-in-turn section; the \
         smallest axle load is the smallest total load of the axle over the run as a fraction of \
         its static load (below 0: the axle lifts as a whole); the worst axle is the one with \
         the larger max LLTR (over the run: on a tie, the axle whose wheel lifts first). The \
         paper's values (`values.rs`) where it gives one.\n"
    );
    for k in 0..2 {
        let _ = writeln!(
            body,
            "Reading {}:\n\n| R (m) | model | max LLTR front / rear up to the stop | max LLTR \
             front / rear over the run | first wheel lift | smallest axle load front / rear (of \
             static) | axle unloads | worst axle up to the stop / over the run |\n\
             |---|---|---|---|---|---|---|---|",
            reading_name(k)
        );
        for (j, &r0) in PAPER_RADII.iter().enumerate() {
            let r = fmt_num(radius_for(k, r0));
            let published = if j == 0 {
                Some(PAPER_BRAKE_LLTR_WIDE)
            } else if j == PAPER_RADII.len() - 1 {
                Some(PAPER_BRAKE_LLTR_TIGHT)
            } else {
                None
            };
            let _ = writeln!(
                body,
                "| {r} | paper (published) | {} | - | - | - | - | {PAPER_WORST_AXLE} |",
                published
                    .map(|v| format!("about {} (larger axle)", fmt_num(v)))
                    .unwrap_or_else(|| "-".into()),
            );
            for m in &models {
                let c = &m.cases[k][j];
                let _ = writeln!(
                    body,
                    "| {r} | {} | {:.3} / {:.3} | {:.3} / {:.3} | {} | {:.3} / {:.3} | {} | {} / {} |",
                    m.label,
                    c.to_stop[0],
                    c.to_stop[1],
                    c.run[0],
                    c.run[1],
                    lift_cell(c),
                    c.load_min[0],
                    c.load_min[1],
                    unload_cell(c),
                    c.worst_to_stop().as_str(),
                    c.worst_run().as_str()
                );
            }
        }
        body.push('\n');
    }
    // The paper's pendulum with the liquid from the geometry: how much of the difference is
    // Table 1's rounding.
    let mut d_peak = 0.0f64;
    let mut d_load = 0.0f64;
    for k in 0..2 {
        for (j, &r0) in PAPER_RADII.iter().enumerate() {
            let by: Vec<(&str, Lv<'_>)> = if has_compartments {
                vec![
                    ("maneuver.radius", Lv::N(radius_for(k, r0))),
                    ("tank.compartments", Lv::N(compartments[0])),
                ]
            } else {
                vec![("maneuver.radius", Lv::N(radius_for(k, r0)))]
            };
            let idx = run_of(&modal.runs, &by)?;
            let p = st.design.point(idx);
            let mut cfg = st.config_for(&p.factors).map_err(anyhow::Error::msg)?;
            cfg.tank.slosh_model = SloshModel::Paper;
            cfg.tank.compartments = 1;
            let tr = simulate_config(&cfg, &st.dir(), p.seed, false)?;
            let bm = brake_metrics(&tr);
            let m = tr
                .outcome
                .as_ref()
                .map_err(|e| anyhow!("the paper's pendulum with the geometric liquid: {e}"))?;
            let table1 = &models[0].cases[k][j];
            d_peak = d_peak
                .max((bm.peak_to_stop() / table1.to_stop[0].max(table1.to_stop[1]) - 1.0).abs());
            d_load = d_load.max((m.axle_load_min_front - table1.load_min[0]).abs());
        }
    }
    let _ = writeln!(
        body,
        "With the paper's pendulum and the liquid from the geometry (as the modal model takes \
         it) instead of Table 1's rounded values, the peak LLTR up to the stop moves by at most \
         {:.1} % and the smallest front axle load by at most {:.4} of static in these cases, \
         so the differences in the tables come from the model, not from Table 1's rounding.\n",
        d_peak * 100.0,
        d_load
    );
    let _ = writeln!(
        body,
        "What changes with the modal model, from the tables:\n\n{}",
        findings(&models)
    );
    let angles: Vec<String> = models
        .iter()
        .map(|m| {
            format!(
                "{} rad with the {}",
                span(m.all().map(|c| c.pitch_angle_max), 2),
                m.label
            )
        })
        .collect();
    let beyond: usize = models
        .iter()
        .map(|m| {
            m.all()
                .filter(|c| c.pitch_angle_max > LINEAR_RANGE_LIMIT)
                .count()
        })
        .sum();
    let _ = writeln!(
        body,
        "The largest pitch slosh angle of a run is {}: beyond the linear models' range of {} \
         rad in {} runs.\n",
        list(&angles),
        fmt_num(LINEAR_RANGE_LIMIT),
        of(
            beyond,
            models.iter().map(|m| m.all().count()).sum::<usize>()
        ),
    );

    // The figure.
    body += &modal_fill_figure(tank, out, rep)?;
    rep.section("The modal slosh model on the brake in turn", body);
    Ok(())
}

#[cfg(test)]
mod tests;
