//! Independent checks: Budiansky's half-full circle against the paper's eq. (5) pendulum,
//! and the default vehicle with geometric liquid values as a sanity anchor.

#![allow(clippy::needless_range_loop)]

use super::*;
use anyhow::Result;
use slosh_core::{Cargo, GRAVITY, TankParams};
use std::fmt::Write as _;

// ---------------------------------------------------------------------------------------

pub(super) fn budiansky_section(run: &Ran, rep: &mut Report) -> Result<()> {
    let tank = TankParams::default();
    let p = tank.slosh(GRAVITY)?;
    // The default tank is a circle: its height is its diameter.
    let diameter = tank.section.size().1;
    let r = diameter / 2.0;
    let w = 2.0 * std::f64::consts::PI * p.roll_frequency;
    let k = w * w * r / GRAVITY;
    let l_paper = run.study.base.tank.overrides.pendulum_length_roll;
    let mut body = format!(
        "The single-pendulum model (eq. 5: the first mode of an equivalent rectangular tank of \
         the free-surface width and the same liquid area) for the default tank (D = {} m, fill \
         {}): roll slosh frequency {:.4} Hz, w = {:.4} rad/s, so w^2 R / g = {:.4} with R = {} \
         m, against Budiansky's half-full circular tank value {}: a relative difference of \
         {:+.2} %.\n",
        fmt_num(diameter),
        fmt_num(tank.fill),
        p.roll_frequency,
        w,
        k,
        fmt_num(r),
        fmt_num(BUDIANSKY_HALF_FULL),
        (k / BUDIANSKY_HALF_FULL - 1.0) * 100.0
    );
    if let Some(l) = l_paper {
        let kp = r / l;
        let _ = write!(
            body,
            "\nThe paper's Table 1 roll pendulum ({} m, used by every study here) gives \
             w^2 = g/l and w^2 R / g = R / l = {:.4}, {:+.2} % from Budiansky.\n",
            fmt_num(l),
            kp,
            (kp / BUDIANSKY_HALF_FULL - 1.0) * 100.0
        );
    }
    rep.section("Check of eq. (5) against Budiansky", body);
    Ok(())
}

// ---------------------------------------------------------------------------------------
// Sanity anchor: the default vehicle with geometric liquid values
// ---------------------------------------------------------------------------------------

pub(super) fn anchor_section(run: &Ran, rep: &mut Report) -> Result<()> {
    let st = &run.study;
    let mut body = String::from(
        "Not the paper's vehicle: the default vehicle with the liquid's mass, CG and pendulums \
         from the tank geometry (no Table 1 overrides), braking as in `paper-brake`, \
         computed here so that it can be compared with the check values of docs/model.md, \
         computed independently of this code.\n\n| cargo | R (m) | max LLTR front / rear over the run | \
         max LLTR front / rear up to the stop | lowest front wheel / axle load after the stop (kN) \
         |\n|---|---|---|---|---|\n",
    );
    for cargo in [Cargo::Rigid, Cargo::Sloshing] {
        for r in [PAPER_RADII[0], PAPER_RADII[2]].map(|r| r * READING_B_SCALE) {
            let mut c = st.base.clone();
            c.tank.overrides = Default::default();
            c.cargo = cargo;
            c.maneuver.radius = Some(r);
            let tr = simulate_config(&c, &st.dir(), st.seed, false)?;
            let m = brake_metrics(&tr);
            let _ = writeln!(
                body,
                "| {} | {} | {:.4} / {:.4} | {:.4} / {:.4} | {:.1} / {:.1} |",
                cargo.as_str(),
                fmt_num(r),
                m.front_run,
                m.rear_run,
                m.front_to_stop,
                m.rear_to_stop,
                m.min_front_wheel_after_stop_kn,
                m.min_front_axle_after_stop_kn
            );
        }
    }
    rep.section("Sanity anchor (default vehicle)", body);
    Ok(())
}

// ---------------------------------------------------------------------------------------
