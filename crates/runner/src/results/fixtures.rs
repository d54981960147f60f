//! Test fixtures shared by the results and summary tests: a small dataset of runs
//! (ok, failed, lifted) and helpers to write it as parts and read cells back.

use super::*;

pub(crate) fn factors() -> Vec<String> {
    vec!["tank.fill".to_owned(), "maneuver.speed_cov".to_owned()]
}

pub(crate) fn metrics(lltr_max: f64, lift: bool) -> RunMetricsRow {
    RunMetricsRow {
        lltr_max,
        lltr_front_max: lltr_max * 0.5,
        lltr_rear_max: lltr_max,
        lltr_front_mean: lltr_max * 0.25,
        lltr_rear_mean: lltr_max * 0.5,
        t_peak: 3.5,
        s_peak: 70.0,
        peak_axle: Axle::Rear,
        lift: lift.then_some(Lift {
            t: 3.25,
            s: 65.0,
            axle: Axle::Front,
        }),
        slosh_angle_roll_max: 0.1,
        slosh_angle_pitch_max: 0.02,
        outside_linear_range: lltr_max > 0.7,
        axle_load_min_front: 1.0 - lltr_max,
        axle_load_min_rear: 0.9 - lltr_max,
        axle_unload: lltr_max > 0.75,
        speed_mean: 20.0,
        steady: None,
        speed_cov: 0.01,
    }
}

pub(crate) fn rec(
    run: u64,
    cell: u64,
    replicate: u64,
    outcome: Result<RunMetricsRow, String>,
) -> RunRecord {
    RunRecord {
        run,
        cell,
        replicate,
        seed: 1000 + run,
        factors: vec![0.25 * (cell + 1) as f64, 0.1],
        outcome,
        fills: Vec::new(),
        place: None,
    }
}

/// Cell 0: lltr_max 0.2, 0.4, 0.6, 0.8 and one failed run; cell 1: two failed
/// runs; cell 2: a single ok run.
pub(crate) fn dataset() -> Vec<RunRecord> {
    vec![
        rec(0, 0, 0, Ok(metrics(0.2, false))),
        rec(1, 0, 1, Ok(metrics(0.8, true))),
        rec(2, 0, 2, Err("integrator diverged".to_owned())),
        rec(3, 0, 3, Ok(metrics(0.4, false))),
        rec(4, 0, 4, Ok(metrics(0.6, true))),
        rec(5, 1, 0, Err("bad fill".to_owned())),
        rec(6, 1, 1, Err("bad fill".to_owned())),
        rec(7, 2, 0, Ok(metrics(0.3, false))),
    ]
}

pub(crate) fn write_chunks(dir: &Path, chunks: &[(u64, &[RunRecord])]) {
    let mut b = ChunkBuilder::new(&factors(), 4);
    for (idx, runs) in chunks {
        b.clear();
        for r in *runs {
            b.push(r);
        }
        write_part(dir, *idx, &b, "test").unwrap();
    }
}

pub(crate) fn f64_at(df: &DataFrame, name: &str, i: usize) -> Option<f64> {
    df.column(name).unwrap().f64().unwrap().get(i)
}

pub(crate) fn u64_at(df: &DataFrame, name: &str, i: usize) -> Option<u64> {
    df.column(name).unwrap().u64().unwrap().get(i)
}
