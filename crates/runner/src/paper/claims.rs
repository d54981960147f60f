//! The claim table: each of the paper's claims beside our numbers under both readings.

#![allow(clippy::needless_range_loop)]

use super::*;

// ---------------------------------------------------------------------------------------

pub(super) fn claim_table(
    ctx: &Ctx,
    b: &BrakeData,
    w: &WindingData,
    c: &CovData,
    rep: &mut Report,
) {
    let radii = |k: usize| {
        PAPER_RADII
            .iter()
            .map(|r| fmt_num(radius_for(k, *r)))
            .collect::<Vec<_>>()
            .join(" / ")
    };
    let last = PAPER_RADII.len() - 1;

    // 1. Sloshing vs rigid.
    let inc = |k: usize, j: usize| {
        let (s, r) = b.m[k][j];
        (s.peak_to_stop() / r.peak_to_stop() - 1.0) * 100.0
    };
    let mut cells = Vec::new();
    let mut oks = Vec::new();
    for k in 0..2 {
        let v: Vec<f64> = (0..3).map(|j| inc(k, j)).collect();
        let run_inc: Vec<f64> = (0..3)
            .map(|j| (b.stored[k][j].0 / b.stored[k][j].1 - 1.0) * 100.0)
            .collect();
        oks.push(v.iter().all(|x| close(*x, PAPER_SLOSH_INCREASE_PCT)));
        cells.push(format!(
            "{} % up to the stop; {} % over the run (R = {} m)",
            v.iter()
                .map(|x| format!("{x:+.0}"))
                .collect::<Vec<_>>()
                .join(" / "),
            run_inc
                .iter()
                .map(|x| format!("{x:+.0}"))
                .collect::<Vec<_>>()
                .join(" / "),
            radii(k)
        ));
    }
    rep.claims.push([
        format!(
            "Sloshing raises max LLTR over rigid cargo at {} % fill (brake in turn)",
            fmt_num(ctx.fill * 100.0)
        ),
        format!("about +{} %", fmt_num(PAPER_SLOSH_INCREASE_PCT)),
        cells[0].clone(),
        cells[1].clone(),
        verdict(oks[0]),
        verdict(oks[1]),
        format!(
            "Judged on the braking phase (up to the stop), where both cargo models keep all \
             wheels down. The sloshing liquid adds a dynamic overshoot of {} % (A) and {} % \
             (B) on the braking phase; over the whole run the sloshing runs lift a wheel after \
             the stop (LLTR 1), which inflates the ratio to the values in the second group.",
            range3(|j| inc(0, j)),
            range3(|j| inc(1, j)),
        ),
    ]);

    // 2-3. Magnitudes at the widest and tightest radius.
    for (j, paper, label) in [
        (0usize, PAPER_BRAKE_LLTR_WIDE, "widest"),
        (last, PAPER_BRAKE_LLTR_TIGHT, "tightest"),
    ] {
        let cell = |k: usize| {
            let (s, _) = b.m[k][j];
            format!(
                "{:.3} up to the stop ({} axle); {:.3} over the run (R = {} m, a_lat {:.2} m/s^2)",
                s.peak_to_stop(),
                s.axle_to_stop(),
                b.stored[k][j].0,
                fmt_num(radius_for(k, PAPER_RADII[j])),
                s.a_lat
            )
        };
        let ok = |k: usize| close(b.m[k][j].0.peak_to_stop(), paper);
        rep.claims.push([
            format!(
                "Max LLTR braking at {} m/s^2 from {} km/h, {label} radius (R = {} m printed), \
                 sloshing",
                fmt_num(ctx.decel),
                fmt_num(ctx.v0_kmh),
                fmt_num(PAPER_RADII[j])
            ),
            format!("about {}", fmt_num(paper)),
            cell(0),
            cell(1),
            verdict(ok(0)),
            verdict(ok(1)),
            format!(
                "On the printed radius the lateral acceleration ({:.2} m/s^2) gives a braking-phase \
                 peak of {:.3}, {} the paper's {}; ten times smaller radii give {:.3} ({}). \
                 The over-the-run value is 1 whenever a wheel lifts after the stop, which \
                 happens on both readings (claim 11).",
                b.m[0][j].0.a_lat,
                b.m[0][j].0.peak_to_stop(),
                if ok(0) { "close to" } else { "far from" },
                fmt_num(paper),
                b.m[1][j].0.peak_to_stop(),
                if ok(1) { "within the tolerance" } else { "outside the tolerance" }
            ),
        ]);
    }

    // 4. Cycles to the peak.
    let cyc = |k: usize, j: usize| {
        let s = b.m[k][j].0;
        (s.t_peak_run - s.t_brake) * b.f_mode
    };
    let mut cells = Vec::new();
    let mut oks = Vec::new();
    for k in 0..2 {
        let v: Vec<f64> = (0..3).map(|j| cyc(k, j)).collect();
        oks.push(v.iter().all(|x| close(*x, PAPER_PEAK_CYCLES)));
        cells.push(format!(
            "{} cycles from braking onset to the run's peak (R = {} m)",
            v.iter()
                .map(|x| format!("{x:.1}"))
                .collect::<Vec<_>>()
                .join(" / "),
            radii(k)
        ));
    }
    rep.claims.push([
        "The LLTR peak comes after about 5 chassis-liquid cycles (brake in turn, sloshing)".into(),
        format!("about {}", fmt_num(PAPER_PEAK_CYCLES)),
        cells[0].clone(),
        cells[1].clone(),
        verdict(oks[0]),
        verdict(oks[1]),
        format!(
            "A cycle is the period of the lowest (liquid-dominated) roll mode, {:.2} s. The \
             braking phase itself lasts only {:.2} cycles, so a peak after about 5 cycles can \
             only come after the stop: in our runs the peak of the run is the first wheel \
             lift (LLTR 1) after the stop, driven by the pitch surge.",
            1.0 / b.f_mode,
            (b.m[0][0].0.t_stop - b.m[0][0].0.t_brake) * b.f_mode
        ),
    ]);

    // 5. Worst axle.
    let mut cells = Vec::new();
    let mut oks = Vec::new();
    for k in 0..2 {
        let to_stop: Vec<&str> = (0..3).map(|j| b.m[k][j].0.axle_to_stop()).collect();
        let run: Vec<&str> = (0..3).map(|j| b.m[k][j].0.axle_run()).collect();
        oks.push(to_stop.iter().all(|a| *a == PAPER_WORST_AXLE));
        cells.push(format!(
            "up to the stop: {}; over the run: {} (R = {} m)",
            to_stop.join(" / "),
            run.join(" / "),
            radii(k)
        ));
    }
    rep.claims.push([
        "The front axle is the worst (brake in turn, sloshing)".into(),
        PAPER_WORST_AXLE.into(),
        cells[0].clone(),
        cells[1].clone(),
        verdict(oks[0]),
        verdict(oks[1]),
        {
            let count = |k: usize, run: bool| {
                (0..3)
                    .filter(|&j| {
                        let m = b.m[k][j].0;
                        (if run { m.axle_run() } else { m.axle_to_stop() }) == PAPER_WORST_AXLE
                    })
                    .count()
            };
            format!(
                "Judged on the braking phase: the {PAPER_WORST_AXLE} axle is worst at {} of 3 \
                 radii on A and {} of 3 on B while braking (the liquid's forward surge while \
                 braking loads the front axle, lowering its LLTR on the wide curves), and at {} \
                 of 3 (A) and {} of 3 (B) over the whole run, where the surge after the stop \
                 unloads the front axle (claim 11).",
                count(0, false),
                count(1, false),
                count(0, true),
                count(1, true)
            )
        },
    ]);

    // 6-8. Winding road magnitudes.
    let pct = |c: f64| fmt_num(c * 100.0);
    for (j, paper, what) in [
        (
            0usize,
            PAPER_WINDING_LLTR_CONSTANT,
            format!("constant speed {} km/h", fmt_num(ctx.mean_kmh)),
        ),
        (
            1,
            PAPER_WINDING_LLTR_MEDIUM,
            format!("speed COV {} %", pct(PAPER_COVS[1])),
        ),
        (
            2,
            PAPER_WINDING_LLTR_DISPERSED,
            format!("speed COV {} %", pct(PAPER_COVS[2])),
        ),
    ] {
        let ok = |k: usize| {
            let s = w.stats[k][j];
            let saturated = s[1] >= 1.0 && paper < 1.0;
            !saturated && (close(s[0], paper) || (j > 0 && s[1] <= paper && paper <= s[2]))
        };
        let cell = |k: usize| {
            let s = w.stats[k][j];
            if j == 0 {
                format!("{:.3}", s[0])
            } else {
                format!(
                    "mean {:.3}, 5-95 % {:.3}-{:.3}, largest {:.3}",
                    s[0], s[1], s[2], s[3]
                )
            }
        };
        rep.claims.push([
            format!("Winding road max LLTR, {what}"),
            fmt_num(paper),
            cell(0),
            cell(1),
            verdict(ok(0)),
            verdict(ok(1)),
            format!(
                "At the printed radii the road's lateral acceleration is v^2/R at most \
                 {:.2} m/s^2 at the mean speed, so max LLTR stays at {:.3} (mean); with radii / \
                 {} it is {:.3}. {} A wheel lifts (LLTR exactly 1) in {:.0} % (A) and {:.0} % \
                 (B) of the runs{}",
                (ctx.mean_kmh / 3.6).powi(2) / PAPER_RADII[last],
                w.stats[0][j][0],
                fmt_num(1.0 / READING_B_SCALE),
                w.stats[1][j][0],
                if j == 0 {
                    "The constant-speed case is deterministic."
                } else {
                    "The paper's single value is compared with our distribution over \
                         speed profiles."
                },
                w.lift[0][j] * 100.0,
                w.lift[1][j] * 100.0,
                if w.stats[1][j][0] > 0.999 {
                    "; on B the statistic is saturated at 1, so closeness to the paper's \
                         value there is no match of magnitude."
                } else {
                    "."
                }
            ),
        ]);
    }

    // 9-10. Fig. 13 shape.
    let rel = |k: usize, a: f64, bb: f64| {
        let ya = interp(&c.mean[k], a);
        let yb = interp(&c.mean[k], bb);
        (yb / ya - 1.0) * 100.0
    };
    let flat = |k: usize| rel(k, 0.0, PAPER_FLAT_UP_TO_COV);
    let rise = |k: usize| rel(k, PAPER_FLAT_UP_TO_COV, PAPER_COVS[2]);
    rep.claims.push([
        format!(
            "Mean LLTR nearly flat for speed COV 0 to {} % (Fig. 13)",
            pct(PAPER_FLAT_UP_TO_COV)
        ),
        "nearly flat".into(),
        format!(
            "{:+.1} % from COV 0 to {} %",
            flat(0),
            pct(PAPER_FLAT_UP_TO_COV)
        ),
        format!(
            "{:+.1} % from COV 0 to {} %",
            flat(1),
            pct(PAPER_FLAT_UP_TO_COV)
        ),
        verdict(flat(0).abs() < FLAT_TOL * 100.0),
        verdict(flat(1).abs() < FLAT_TOL * 100.0),
        "Relative change of the mean over the speed profiles of the per-run max LLTR.".into(),
    ]);
    rep.claims.push([
        format!(
            "Mean LLTR rising clearly from {} % to {} % (Fig. 13)",
            pct(PAPER_FLAT_UP_TO_COV),
            pct(PAPER_COVS[2])
        ),
        "rising clearly".into(),
        format!(
            "{:+.1} % from COV {} to {} %",
            rise(0),
            pct(PAPER_FLAT_UP_TO_COV),
            pct(PAPER_COVS[2])
        ),
        format!(
            "{:+.1} % from COV {} to {} %",
            rise(1),
            pct(PAPER_FLAT_UP_TO_COV),
            pct(PAPER_COVS[2])
        ),
        verdict(rise(0) > FLAT_TOL * 100.0 && rise(0) > flat(0)),
        verdict(rise(1) > FLAT_TOL * 100.0 && rise(1) > flat(1)),
        format!(
            "Agree when the rise exceeds the flatness threshold and the change from COV 0 to \
             {} %.",
            pct(PAPER_FLAT_UP_TO_COV)
        ),
    ]);

    // 11. The pitch-surge mechanism.
    let cell = |k: usize| {
        let s = b.m[k][0].0;
        format!(
            "R = {} m: lowest front wheel / axle load after the stop {:.1} / {:.1} kN, first \
             lift at {} s (stop at {:.2} s), front LLTR over the run {:.3} vs {:.3} up to the \
             stop",
            fmt_num(radius_for(k, PAPER_RADII[0])),
            s.min_front_wheel_after_stop_kn,
            s.min_front_axle_after_stop_kn,
            s.lift_time
                .map(|t| format!("{t:.2}"))
                .unwrap_or_else(|| "none".into()),
            s.t_stop,
            s.front_run,
            s.front_to_stop
        )
    };
    let ok = |k: usize| {
        let s = b.m[k][0].0;
        s.min_front_wheel_after_stop_kn <= 0.0 && s.front_run > s.front_to_stop
    };
    rep.claims.push([
        format!(
            "Candidate mechanism (not the paper's words): with the {} m pitch pendulum the \
             liquid's surge after the stop unloads the front axle and inflates front LLTR even \
             on wide curves",
            fmt_num(ctx.pitch_l)
        ),
        format!(
            "front axle worst, LLTR {} even at R = {} m",
            fmt_num(PAPER_BRAKE_LLTR_WIDE),
            fmt_num(PAPER_RADII[0])
        ),
        cell(0),
        cell(1),
        verdict(ok(0)),
        verdict(ok(1)),
        format!(
            "Agree means: after the stop a front wheel load reaches zero or below (a wheel \
             lifts, LLTR 1) and the front LLTR over the run exceeds that of the braking phase. \
             Where it happens it can explain a front-axle-worst finding, but it saturates LLTR \
             at 1 rather than giving the printed {}-{}.",
            fmt_num(PAPER_BRAKE_LLTR_WIDE),
            fmt_num(PAPER_BRAKE_LLTR_TIGHT)
        ),
    ]);
}

/// "lo..hi" of a quantity over the three radii, signed, no decimals.
pub(super) fn range3(f: impl Fn(usize) -> f64) -> String {
    let v: Vec<f64> = (0..3).map(f).collect();
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    format!("{lo:+.0}..{hi:+.0}")
}

// ---------------------------------------------------------------------------------------
// Slosh damping
