//! The paper's lagged transition-matrix scheme against the exact one: its amplification
//! factors and where it diverges.

#![allow(clippy::needless_range_loop)]

use super::*;
use crate::study::RunConfig;
use crate::{plot, results};
use anyhow::Result;
use slosh_core::{Cargo, Scheme, SimError, TankerModel, lagged_amplification_factors};
use std::fmt::Write as _;
use std::path::Path;

// ---------------------------------------------------------------------------------------

pub(super) fn lagged_section(run: &Ran, out: &Path, rep: &mut Report) -> Result<()> {
    let st = &run.study;
    let mut body = String::new();
    let dt0 = st.base.solver.dt;
    let cfg_for = |cargo: Cargo| -> Result<RunConfig> {
        let mut c = st.base.clone();
        c.cargo = cargo;
        Ok(c)
    };
    let amp = |cargo: Cargo, dt: f64, zeta: Option<f64>| -> Result<(f64, f64)> {
        let mut c = cfg_for(cargo)?;
        if let Some(z) = zeta {
            c.tank.slosh_damping_ratio = z;
        }
        let model = TankerModel::new(&c.vehicle, &c.tank, c.cargo)?;
        Ok(lagged_amplification_factors(&model, dt))
    };
    let (rs, ps) = amp(Cargo::Sloshing, dt0, None)?;
    let (rs0, ps0) = amp(Cargo::Sloshing, dt0, Some(0.0))?;
    let (rr, pr) = amp(Cargo::Rigid, dt0, None)?;
    let _ = writeln!(
        body,
        "The paper's lagged transfer-matrix scheme (`paper-lagged`) feeds the coupling input of \
         the previous step into the current one. Its one-step amplification factor (spectral \
         radius of the lagged update, `slosh_core::lagged_amplification_factors`) for the Table \
         1 vehicle at dt = {} s: sloshing cargo {rs:.4} (roll) / {ps:.4} (pitch) with slosh \
         damping {}, {rs0:.4} / {ps0:.4} without; rigid cargo {rr:.4} / {pr:.4}. Above 1 the \
         scheme cannot converge: an error grows by that factor every step.\n",
        fmt_num(dt0),
        fmt_num(st.base.tank.slosh_damping_ratio),
    );
    // Divergence times, from the stored runs.
    let _ = writeln!(
        body,
        "Study `{}` ({}), the paper's brake-in-turn cases under both schemes at dt = {} s. For \
         `paper-lagged` the measured difference is the time at which the run diverges and is \
         stopped (the stored run's status, reproduced in-process); for `exact-foh` the run's \
         max LLTR:\n",
        st.name,
        run.file.display(),
        fmt_num(dt0)
    );
    let _ = writeln!(
        body,
        "| cargo | R (m) | paper-lagged | exact-foh max LLTR over the run | largest difference \
         of LLTR (either axle) before the lagged run stopped |\n|---|---|---|---|---|"
    );
    let radii = levels(&run.runs, "maneuver.radius")?;
    for cargo in ["sloshing", "rigid"] {
        for &r in &radii {
            let lag = select(
                &run.runs,
                &[
                    ("solver.scheme", Lv::S("paper-lagged")),
                    ("tank.cargo", Lv::S(cargo)),
                    ("maneuver.radius", Lv::N(r)),
                ],
            )?;
            let status = strs(&lag, "status")?.into_iter().next().unwrap_or_default();
            let by_exact = [
                ("solver.scheme", Lv::S("exact-foh")),
                ("tank.cargo", Lv::S(cargo)),
                ("maneuver.radius", Lv::N(r)),
            ];
            let tr = simulate_run(st, f64s(&lag, "run")?[0] as u64)?;
            let ex = simulate_run(st, run_of(&run.runs, &by_exact)?)?;
            let diff = tr
                .lf
                .iter()
                .zip(&ex.lf)
                .chain(tr.lr.iter().zip(&ex.lr))
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            let lag_text = if status == results::STATUS_OK {
                format!("completed, max LLTR {:.3}", f64s(&lag, "lltr_max")?[0])
            } else {
                match &tr.outcome {
                    Err(SimError::Diverged { time, plane, .. }) => {
                        let (time, plane) = (*time, *plane);
                        format!("diverged in the {plane:?} plane at t = {time:.3} s").to_lowercase()
                    }
                    Err(e) => format!("failed: {e}"),
                    Ok(_) => "completed in-process".into(),
                }
            };
            let exact = one(&run.runs, &by_exact, "lltr_max")?;
            let _ = writeln!(
                body,
                "| {cargo} | {} | {lag_text} | {exact:.3} | {diff:.2e} |",
                fmt_num(r)
            );
        }
    }
    let failed_status: Vec<String> = strs(&run.runs, "status")?
        .into_iter()
        .filter(|s| s != results::STATUS_OK)
        .take(1)
        .collect();
    if let Some(s) = failed_status.first() {
        let _ = writeln!(body, "\nA stored status reads: \"{}\"\n", s);
    }

    // The step size at which the scheme becomes stable.
    let dts = [0.005, 0.002, 0.001, 0.0005, 0.0002, 0.0001];
    let _ = writeln!(
        body,
        "\nAmplification factors against the step (sloshing cargo):\n\n| dt (s) | roll | pitch \
         |\n|---|---|---|"
    );
    let mut stable_roll_dt = None;
    for &dt in &dts {
        let (r, p) = amp(Cargo::Sloshing, dt, None)?;
        let _ = writeln!(body, "| {} | {r:.5} | {p:.5} |", fmt_num(dt));
        if r <= 1.0 && stable_roll_dt.is_none() {
            stable_roll_dt = Some(dt);
        }
    }

    // Divergence figure: chassis angle under both schemes at the paper's dt.
    // The widest radius: its short transition brings the braking (pitch input) early, so
    // both planes are excited before the run diverges.
    let r_tight = radii.last().copied().unwrap_or(f64::NAN);
    let pick = |scheme: &str| -> Result<Trace> {
        let idx = run_of(
            &run.runs,
            &[
                ("solver.scheme", Lv::S(scheme)),
                ("tank.cargo", Lv::S("sloshing")),
                ("maneuver.radius", Lv::N(r_tight)),
            ],
        )?;
        simulate_run(st, idx)
    };
    let (lag, exact) = (pick("paper-lagged")?, pick("exact-foh")?);
    let n = lag.t.len();
    let log_err = |a: &[f64], b: &[f64]| -> Vec<f64> {
        a.iter()
            .zip(b)
            .map(|(x, y)| {
                let d = (x - y).abs();
                if d > 0.0 { d.log10() } else { f64::NAN }
            })
            .collect()
    };
    let file = "lagged_divergence.png";
    plot::plot_lines(
        &out.join(file),
        &format!(
            "Lagged minus exact scheme at dt = {} s: brake in turn, R = {} m, sloshing",
            fmt_num(dt0),
            fmt_num(r_tight)
        ),
        "t (s)",
        "log10 |chassis angle difference| (log10 deg)",
        &[
            (
                "roll angle".into(),
                lag.t.clone(),
                log_err(&lag.theta_roll_deg, &exact.theta_roll_deg[..n]),
            ),
            (
                "pitch angle".into(),
                lag.t.clone(),
                log_err(&lag.theta_pitch_deg, &exact.theta_pitch_deg[..n]),
            ),
        ],
    )?;
    rep.figures += 1;
    let _ = writeln!(
        body,
        "\nThe difference between the lagged and the exact run grows geometrically (a straight \
         line on the log scale) from the moment a plane's input becomes non-zero (the curve's \
         entry for roll, the onset of braking for pitch) until the lagged run is stopped; the \
         exact run's peak chassis angles are {:.3} deg (roll) and {:.3} deg (pitch).",
        exact
            .theta_roll_deg
            .iter()
            .fold(0.0f64, |m, x| m.max(x.abs())),
        exact
            .theta_pitch_deg
            .iter()
            .fold(0.0f64, |m, x| m.max(x.abs()))
    );
    let _ = writeln!(body, "\n![Lagged scheme diverging]({file})\n");

    // A stable case: the roll plane alone at a small step.
    match stable_roll_dt {
        Some(dt) => {
            let mut c = cfg_for(Cargo::Sloshing)?;
            c.maneuver.radius = Some(radii.iter().copied().fold(f64::INFINITY, f64::min));
            c.solver.dt = dt;
            let r_case = c.maneuver.radius.unwrap_or(f64::NAN);
            let mut ce = c.clone();
            c.solver.scheme = Scheme::PaperLagged;
            ce.solver.scheme = Scheme::ExactFoh;
            let lag = simulate_config(&c, &st.dir(), st.seed, true)?;
            let ex = simulate_config(&ce, &st.dir(), st.seed, true)?;
            match (&lag.outcome, &ex.outcome) {
                (Ok(_), Ok(_)) => {
                    let diff = lag
                        .lf
                        .iter()
                        .zip(&ex.lf)
                        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
                    let peak_l = lag.lf.iter().fold(0.0f64, |m, x| m.max(*x));
                    let peak_e = ex.lf.iter().fold(0.0f64, |m, x| m.max(*x));
                    let ang = lag
                        .theta_roll_deg
                        .iter()
                        .zip(&ex.theta_roll_deg)
                        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
                    let ang_peak = ex.theta_roll_deg.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                    let _ = writeln!(
                        body,
                        "A stable case: the roll plane alone (pitch input set to zero, so the \
                         pitch plane stays at rest) at dt = {} s, where the roll factor is at \
                         most 1, brake in turn on R = {} m, sloshing. Measured against \
                         exact-foh at the same step: largest difference of front LLTR {:.2e} \
                         (peak {:.4} lagged vs {:.4} exact, relative {:+.2e}); largest difference of \
                         the chassis roll angle {:.2e} deg (peak {:.3} deg).\n",
                        fmt_num(dt),
                        fmt_num(r_case),
                        diff,
                        peak_l,
                        peak_e,
                        peak_l / peak_e - 1.0,
                        ang,
                        ang_peak
                    );
                    let file = "lagged_stable_roll.png";
                    plot::plot_lines(
                        &out.join(file),
                        &format!(
                            "Roll plane only at dt = {} s: lagged vs exact, R = {} m, sloshing",
                            fmt_num(dt),
                            fmt_num(r_case)
                        ),
                        "t (s)",
                        "LLTR front (-)",
                        &[
                            ("exact-foh".into(), ex.t.clone(), ex.lf.clone()),
                            ("paper-lagged".into(), lag.t.clone(), lag.lf.clone()),
                        ],
                    )?;
                    rep.figures += 1;
                    let _ = writeln!(body, "![Lagged scheme, stable roll case]({file})\n");
                }
                (l, e) => {
                    let _ = writeln!(
                        body,
                        "The roll-only case at dt = {} s did not complete (lagged: {}; exact: \
                         {}).\n",
                        fmt_num(dt),
                        l.as_ref()
                            .map(|_| "ok".to_string())
                            .unwrap_or_else(|e| e.to_string()),
                        e.as_ref()
                            .map(|_| "ok".to_string())
                            .unwrap_or_else(|e| e.to_string())
                    );
                }
            }
        }
        None => {
            let _ = writeln!(
                body,
                "The roll factor stays above 1 at every step tried, so no stable case of this \
                 vehicle was measured.\n"
            );
        }
    }
    rep.section(
        "Lagged TMM (the paper's scheme) against the exact scheme",
        body,
    );
    Ok(())
}

// ---------------------------------------------------------------------------------------
// Budiansky check of eq. (5)
