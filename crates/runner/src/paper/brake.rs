//! Brake in turn (the paper's Figs. 5-7): sloshing against rigid cargo over the radii of
//! both readings.

#![allow(clippy::needless_range_loop)]

use super::*;
use crate::plot;
use anyhow::Result;
use slosh_core::{Cargo, TankerModel};
use std::fmt::Write as _;
use std::path::Path;

/// Braking-phase metrics of a brake-in-turn trace.
#[derive(Clone, Copy, Debug)]
pub(super) struct BrakeM {
    pub(super) t_brake: f64,
    pub(super) t_stop: f64,
    pub(super) front_to_stop: f64,
    pub(super) rear_to_stop: f64,
    pub(super) front_run: f64,
    pub(super) rear_run: f64,
    pub(super) t_peak_run: f64,
    pub(super) lift_time: Option<f64>,
    pub(super) min_front_wheel_after_stop_kn: f64,
    pub(super) min_front_axle_after_stop_kn: f64,
    pub(super) a_lat: f64,
}

impl BrakeM {
    pub(super) fn peak_to_stop(&self) -> f64 {
        self.front_to_stop.max(self.rear_to_stop)
    }
    pub(super) fn axle_to_stop(&self) -> &'static str {
        if self.front_to_stop >= self.rear_to_stop {
            "front"
        } else {
            "rear"
        }
    }
    pub(super) fn axle_run(&self) -> &'static str {
        if self.front_run >= self.rear_run {
            "front"
        } else {
            "rear"
        }
    }
}

pub(super) fn brake_metrics(tr: &Trace) -> BrakeM {
    let n = tr.t.len();
    let ib = tr.a_pitch.iter().position(|a| *a > 1e-9).unwrap_or(0);
    let is = (ib..n).find(|&i| tr.a_pitch[i] <= 1e-9).unwrap_or(n - 1);
    let max = |v: &[f64], range: std::ops::Range<usize>| {
        v[range].iter().fold(0.0f64, |m, x| m.max(x.abs()))
    };
    let lmax: Vec<f64> = tr.lf.iter().zip(&tr.lr).map(|(a, b)| a.max(*b)).collect();
    let peak = lmax.iter().fold(0.0f64, |m, x| m.max(*x));
    let ip = lmax.iter().position(|x| *x >= peak).unwrap_or(0);
    let min_front = |range: std::ops::Range<usize>| {
        range.fold(f64::INFINITY, |m, i| {
            m.min(tr.forces_kn[0][i]).min(tr.forces_kn[1][i])
        })
    };
    BrakeM {
        t_brake: tr.t[ib],
        t_stop: tr.t[is],
        front_to_stop: max(&tr.lf, 0..is + 1),
        rear_to_stop: max(&tr.lr, 0..is + 1),
        front_run: max(&tr.lf, 0..n),
        rear_run: max(&tr.lr, 0..n),
        t_peak_run: tr.t[ip],
        lift_time: tr
            .outcome
            .as_ref()
            .ok()
            .and_then(|m| m.wheel_lift.map(|l| l.time)),
        min_front_wheel_after_stop_kn: min_front(is..n),
        min_front_axle_after_stop_kn: (is..n).fold(f64::INFINITY, |m, i| {
            m.min(tr.forces_kn[0][i] + tr.forces_kn[1][i])
        }),
        a_lat: tr.a_roll[ib].abs(),
    }
}

// ---------------------------------------------------------------------------------------
// Brake in turn (Figs. 5-7)
// ---------------------------------------------------------------------------------------

/// Per reading (A, B), per printed radius: sloshing and rigid metrics.
pub(super) struct BrakeData {
    /// `[reading][radius index] = (sloshing, rigid)`.
    pub(super) m: [[(BrakeM, BrakeM); 3]; 2],
    /// Lowest roll mode (liquid-dominated, chassis-liquid coupled) of the sloshing model, Hz.
    pub(super) f_mode: f64,
    /// Whole-run maxima from the stored runs (`[reading][radius] = (slosh, rigid)`).
    pub(super) stored: [[(f64, f64); 3]; 2],
}

pub(super) fn reading_name(k: usize) -> &'static str {
    ["A (radius as printed)", "B (radius / 10)"][k]
}

pub(super) fn reading_tag(k: usize) -> &'static str {
    ["A_printed", "B_tenth"][k]
}

pub(super) fn radius_for(k: usize, r: f64) -> f64 {
    if k == 0 { r } else { r * READING_B_SCALE }
}

pub(super) fn brake_section(run: &Ran, out: &Path, rep: &mut Report) -> Result<BrakeData> {
    let st = &run.study;
    let mut m = [[(None, None); 3]; 2];
    let mut stored = [[(0.0, 0.0); 3]; 2];
    let mut body = String::new();
    let _ = writeln!(
        body,
        "Study `{}` ({}), braking from {} km/h at {} m/s^2. Up to the stop = from the start \
         to the instant the vehicle stops; over the run = the whole {} s. Peak LLTR is the \
         larger of the two axles. The lateral acceleration is v0^2/R on the arc.\n",
        st.name,
        run.file.display(),
        fmt_num(st.base.maneuver.initial_speed_kmh.unwrap_or(f64::NAN)),
        fmt_num(st.base.maneuver.deceleration.unwrap_or(f64::NAN)),
        fmt_num(st.base.maneuver.duration.unwrap_or(f64::NAN)),
    );
    let _ = writeln!(
        body,
        "| reading | R (m) | a_lat (m/s^2) | cargo | max LLTR front / rear up to the stop | \
         worst axle up to the stop | max LLTR front / rear over the run | first wheel lift \
         (s) | lowest front wheel / axle load after the stop (kN) |\n|---|---|---|---|---|---|---|---|---|"
    );
    let figs = ["5", "6", "7"];
    for k in 0..2 {
        for (j, &r0) in PAPER_RADII.iter().enumerate() {
            let r = radius_for(k, r0);
            let mut pair = [None, None];
            for (c, cargo) in ["sloshing", "rigid"].into_iter().enumerate() {
                let by = [("maneuver.radius", Lv::N(r)), ("tank.cargo", Lv::S(cargo))];
                let idx = run_of(&run.runs, &by)?;
                let tr = simulate_run(st, idx)?;
                let bm = brake_metrics(&tr);
                let stored_max = one(&run.runs, &by, "lltr_max")?;
                if c == 0 {
                    stored[k][j].0 = stored_max;
                    draw_history(
                        out,
                        &format!(
                            "fig{}_brake_R{}_{}.png",
                            figs[j],
                            fmt_num(r),
                            reading_tag(k)
                        ),
                        &format!(
                            "Fig. {}, reading {}: brake in turn, R = {} m, sloshing",
                            figs[j],
                            reading_name(k),
                            fmt_num(r)
                        ),
                        &tr,
                        rep,
                    )?;
                } else {
                    stored[k][j].1 = stored_max;
                }
                let _ = writeln!(
                    body,
                    "| {} | {} | {:.3} | {} | {:.3} / {:.3} | {} | {:.3} / {:.3} | {} | {:.1} / {:.1} |",
                    reading_name(k),
                    fmt_num(r),
                    bm.a_lat,
                    cargo,
                    bm.front_to_stop,
                    bm.rear_to_stop,
                    bm.axle_to_stop(),
                    bm.front_run,
                    bm.rear_run,
                    bm.lift_time
                        .map(|t| format!("{t:.2}"))
                        .unwrap_or_else(|| "none".into()),
                    bm.min_front_wheel_after_stop_kn,
                    bm.min_front_axle_after_stop_kn
                );
                pair[c] = Some(bm);
            }
            m[k][j] = (pair[0], pair[1]);
        }
    }
    let m = m.map(|row| row.map(|(a, b)| (a.expect("filled"), b.expect("filled"))));
    // Summary figures: max LLTR up to the stop against R, per reading.
    let mut fig_lines = String::new();
    for k in 0..2 {
        let xs: Vec<f64> = PAPER_RADII.iter().map(|r| radius_for(k, *r)).collect();
        let pick =
            |f: &dyn Fn(&(BrakeM, BrakeM)) -> f64| -> Vec<f64> { m[k].iter().map(f).collect() };
        let series = vec![
            (
                "sloshing, front".to_owned(),
                xs.clone(),
                pick(&|p| p.0.front_to_stop),
            ),
            (
                "sloshing, rear".to_owned(),
                xs.clone(),
                pick(&|p| p.0.rear_to_stop),
            ),
            (
                "rigid, front".to_owned(),
                xs.clone(),
                pick(&|p| p.1.front_to_stop),
            ),
            (
                "rigid, rear".to_owned(),
                xs.clone(),
                pick(&|p| p.1.rear_to_stop),
            ),
        ];
        let file = format!("fig5-7_summary_{}.png", reading_tag(k));
        plot::plot_lines_with_markers(
            &out.join(&file),
            &format!(
                "Figs. 5-7, reading {}: max LLTR up to the stop against turn radius",
                reading_name(k)
            ),
            "turn radius R (m)",
            "max LLTR up to the stop (-)",
            &series,
        )?;
        rep.figures += 1;
        let _ = writeln!(
            fig_lines,
            "![Figs. 5-7 summary, reading {}]({file})\n",
            reading_name(k)
        );
    }
    let cfg = st
        .config_for(
            &st.design
                .point(run_of(&run.runs, &[("tank.cargo", Lv::S("sloshing"))])?)
                .factors,
        )
        .map_err(anyhow::Error::msg)?;
    let model = TankerModel::new(&cfg.vehicle, &cfg.tank, Cargo::Sloshing)?;
    let modes = model.linear_planes().0.modes();
    let f_mode = modes.first().map(|m| m.frequency).unwrap_or(f64::NAN);
    let _ = writeln!(
        body,
        "\nThe roll plane of the sloshing model has modes at {} Hz (the lowest is the \
         liquid-dominated chassis-liquid mode; its period {:.2} s is the \"cycle\" of claim 4). \
         Braking from v0 at d lasts v0/d = {:.2} s, i.e. {:.2} such cycles.\n",
        modes
            .iter()
            .map(|m| format!("{:.3} (damping ratio {:.3})", m.frequency, m.damping_ratio))
            .collect::<Vec<_>>()
            .join(", "),
        1.0 / f_mode,
        m[0][0].0.t_stop - m[0][0].0.t_brake,
        (m[0][0].0.t_stop - m[0][0].0.t_brake) * f_mode
    );
    let mut figs_md = String::new();
    for (j, fig) in figs.iter().enumerate() {
        for k in 0..2 {
            let r = radius_for(k, PAPER_RADII[j]);
            let _ = writeln!(
                figs_md,
                "![Fig. {fig}, reading {}](fig{fig}_brake_R{}_{}.png)\n",
                reading_name(k),
                fmt_num(r),
                reading_tag(k)
            );
        }
    }
    body += "\nTime histories (sloshing cargo; suspension forces and LLTR of each axle), one \
             per paper figure and reading:\n\n";
    body += &figs_md;
    body += "Summary (both cargo models):\n\n";
    body += &fig_lines;
    rep.section("Brake in turn (Figs. 5-7)", body);
    Ok(BrakeData { m, f_mode, stored })
}

// ---------------------------------------------------------------------------------------
// Winding road (Figs. 10-12)
