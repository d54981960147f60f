//! End-to-end sensitivity studies: a Saltelli and a Morris study of the tanker run by the
//! real binary, their tables recomputed here from `runs/` alone by an independent
//! implementation of the estimators (from the block labels and factor values the parts
//! carry), a sharded run analysed after `slosh merge`, and the refusal over failed runs.

use crate::common::*;
use std::collections::BTreeMap;
use std::path::Path;

const FACTORS: [&str; 3] = ["maneuver.radius", "tank.fill", "maneuver.deceleration"];

fn saltelli_study(name: &str, extra: &str) -> String {
    brake_in_turn_study(
        name,
        &format!(
            r#"[tank]
slosh_model = "paper"

[design]
method = "saltelli"
samples = 32
second_order = true
scrambles = 3
{extra}
[design.factors]
"maneuver.radius" = {{ uniform = [30.0, 100.0] }}
"tank.fill" = {{ uniform = [0.3, 0.9] }}
"maneuver.deceleration" = {{ uniform = [2.0, 5.0] }}

[analysis]
metrics = ["lltr_max", "lltr_max >= 0.5"]
resamples = 50
"#
        ),
    )
}

/// S1, ST (d each) and S2 (pairs i < j) of outputs `y[g][block]` over base points `g`, with
/// `block` 0 = A, 1..=d = AB_i, d+1..=2d = BA_i, 2d+1 = B: SALib's estimators, written out
/// (outputs centred and scaled by their mean and population standard deviation first).
fn sobol(y: &[Vec<f64>], d: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let all: Vec<f64> = y.iter().flatten().copied().collect();
    let n_all = all.len() as f64;
    let mean = all.iter().sum::<f64>() / n_all;
    let sd = (all.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n_all).sqrt();
    let t = |v: f64| (v - mean) / sd;
    let n = y.len() as f64;
    let ab: Vec<f64> = y.iter().flat_map(|r| [t(r[0]), t(r[2 * d + 1])]).collect();
    let m = ab.iter().sum::<f64>() / ab.len() as f64;
    let var = ab.iter().map(|v| (v - m).powi(2)).sum::<f64>() / ab.len() as f64;
    let (a, b) = (|r: &Vec<f64>| t(r[0]), |r: &Vec<f64>| t(r[2 * d + 1]));
    let s1: Vec<f64> = (0..d)
        .map(|i| y.iter().map(|r| b(r) * (t(r[1 + i]) - a(r))).sum::<f64>() / n / var)
        .collect();
    let st: Vec<f64> = (0..d)
        .map(|i| y.iter().map(|r| (a(r) - t(r[1 + i])).powi(2)).sum::<f64>() / n / (2.0 * var))
        .collect();
    let mut s2 = Vec::new();
    for i in 0..d {
        for j in i + 1..d {
            let v = y
                .iter()
                .map(|r| t(r[1 + d + i]) * t(r[1 + j]) - a(r) * b(r))
                .sum::<f64>()
                / n
                / var;
            s2.push(v - s1[i] - s1[j]);
        }
    }
    (s1, st, s2)
}

fn block_index(block: &str, d: usize) -> usize {
    match block {
        "A" => 0,
        "B" => 2 * d + 1,
        _ => {
            let (kind, i) = block.split_once('_').unwrap();
            let i: usize = i.parse().unwrap();
            if kind == "AB" { 1 + i } else { 1 + d + i }
        }
    }
}

/// A run's output and factor values.
type Run = (f64, Vec<f64>);

/// The outputs of the metric `metric(lltr_max)` grouped by (scramble, sample), with every
/// run's factor values checked against its block's (A's, B's or a mix).
fn grouped(runs: &polars::prelude::DataFrame, metric: &dyn Fn(f64) -> f64) -> Vec<Vec<Vec<f64>>> {
    let d = FACTORS.len();
    let scramble = u64s(runs, "scramble");
    let sample = u64s(runs, "sample");
    let block = strs(runs, "block");
    let y = f64s(runs, "lltr_max");
    let x: Vec<Vec<Option<f64>>> = FACTORS.iter().map(|f| f64s(runs, f)).collect();
    let mut by: BTreeMap<(u64, u64), Vec<Option<Run>>> = BTreeMap::new();
    for r in 0..runs.height() {
        let k = block_index(block[r].as_deref().unwrap(), d);
        let row = by
            .entry((scramble[r], sample[r]))
            .or_insert_with(|| vec![None; 2 * d + 2]);
        assert!(row[k].is_none(), "run {r}: a duplicate place");
        row[k] = Some((y[r].unwrap(), x.iter().map(|c| c[r].unwrap()).collect()));
    }
    let mut out = vec![Vec::new(); 3];
    for ((scr, _), row) in by {
        let row: Vec<(f64, Vec<f64>)> = row.into_iter().map(|c| c.unwrap()).collect();
        let (xa, xb) = (&row[0].1, &row[2 * d + 1].1);
        for i in 0..d {
            for j in 0..d {
                // AB_i takes factor i from B, the rest from A; BA_i the other way round.
                let ab = if i == j { xb[j] } else { xa[j] };
                let ba = if i == j { xa[j] } else { xb[j] };
                assert_eq!(row[1 + i].1[j], ab);
                assert_eq!(row[1 + d + i].1[j], ba);
            }
        }
        out[scr as usize].push(row.iter().map(|(v, _)| metric(*v)).collect());
    }
    out
}

fn close(a: f64, b: f64, what: &str) {
    assert!(
        (a - b).abs() <= 1e-9 * (1.0 + b.abs()),
        "{what}: slosh {a}, independent {b}"
    );
}

fn check_sensitivity(out: &Path) {
    let d = FACTORS.len();
    let runs = read_runs(out);
    assert_eq!(runs.height(), 32 * (2 * d + 2) * 3);
    let table = read_parquet(&out.join("sensitivity.parquet"));
    assert_eq!(
        names(&table),
        [
            "metric",
            "factor",
            "S1",
            "S1_conf",
            "ST",
            "ST_conf",
            "S1_scr_mean",
            "S1_scr_conf",
            "ST_scr_mean",
            "ST_scr_conf",
            "constant"
        ]
    );
    let s2_table = read_parquet(&out.join("sensitivity_s2.parquet"));
    // Both metrics vary over the runs: their indices are defined.
    for t in [&table, &s2_table] {
        let constant = t.column("constant").unwrap().bool().unwrap().clone();
        assert!(constant.iter().all(|c| c == Some(false)), "{t}");
    }
    assert_eq!(table.height(), 2 * d);
    assert_eq!(s2_table.height(), 2 * d * (d - 1) / 2);
    let metric = strs(&table, "metric");
    let factor = strs(&table, "factor");
    let col = |name: &str| f64s(&table, name);
    let (s1, st, s1_conf) = (col("S1"), col("ST"), col("S1_conf"));
    let (s1_scr, st_scr) = (col("S1_scr_mean"), col("ST_scr_mean"));
    let s2 = f64s(&s2_table, "S2");
    let indicator = |v: f64| if v >= 0.5 { 1.0 } else { 0.0 };
    let identity = |v: f64| v;
    let metrics: [(&str, &dyn Fn(f64) -> f64); 2] =
        [("lltr_max", &identity), ("lltr_max >= 0.5", &indicator)];
    for (mi, (name, f)) in metrics.iter().enumerate() {
        let groups = grouped(&runs, *f);
        let pooled: Vec<Vec<f64>> = groups.iter().flatten().cloned().collect();
        let (p1, pt, p2) = sobol(&pooled, d);
        let per: Vec<_> = groups.iter().map(|g| sobol(g, d)).collect();
        for i in 0..d {
            let row = mi * d + i;
            assert_eq!(metric[row].as_deref(), Some(*name));
            assert_eq!(factor[row].as_deref(), Some(FACTORS[i]));
            close(s1[row].unwrap(), p1[i], &format!("{name} S1 {i}"));
            close(st[row].unwrap(), pt[i], &format!("{name} ST {i}"));
            let mean1 = per.iter().map(|p| p.0[i]).sum::<f64>() / 3.0;
            let meant = per.iter().map(|p| p.1[i]).sum::<f64>() / 3.0;
            close(
                s1_scr[row].unwrap(),
                mean1,
                &format!("{name} S1 scrambles {i}"),
            );
            close(
                st_scr[row].unwrap(),
                meant,
                &format!("{name} ST scrambles {i}"),
            );
            let c = s1_conf[row].unwrap();
            assert!(c.is_finite() && c > 0.0, "{name} S1_conf {i} = {c}");
        }
        for (k, v) in p2.iter().enumerate() {
            close(
                s2[mi * p2.len() + k].unwrap(),
                *v,
                &format!("{name} S2 {k}"),
            );
        }
    }
}

#[test]
fn saltelli_study_indices_equal_an_independent_computation_from_the_runs() {
    let dir = tempfile::tempdir().unwrap();
    let study = write_study(dir.path(), "s.toml", &saltelli_study("sens", ""));
    let c = slosh(dir.path(), &["check", s(&study)]);
    c.expect_code(0);
    assert!(
        c.stdout.contains("N (2D+2) x R = 32 x 8 x 3 = 768 runs"),
        "{}",
        c.stdout
    );
    let out = dir.path().join("res");
    let r = slosh(
        dir.path(),
        &["run", s(&study), "--out", s(&out), "--threads", "2"],
    );
    r.expect_code(0);
    assert!(
        r.stdout.contains("Sobol' indices of lltr_max"),
        "{}",
        r.stdout
    );
    assert!(out.join("sensitivity.png").is_file());
    check_sensitivity(&out);
    let first = std::fs::read(out.join("sensitivity.parquet")).unwrap();

    // Sharded, merged, then analysed: the same indices to the bit.
    let sharded = dir.path().join("sharded");
    for k in ["1/2", "2/2"] {
        let r = slosh(
            dir.path(),
            &[
                "run",
                s(&study),
                "--out",
                s(&sharded),
                "--shard",
                k,
                "--threads",
                "1",
                "--resume",
            ],
        );
        r.expect_code(0);
        assert!(r.stdout.contains("slosh analyze"), "{}", r.stdout);
    }
    assert!(!sharded.join("sensitivity.parquet").exists());
    slosh(dir.path(), &["merge", s(&sharded)]).expect_code(0);
    let a = slosh(dir.path(), &["analyze", s(&sharded)]);
    a.expect_code(0);
    check_sensitivity(&sharded);
    assert!(
        read_parquet(&sharded.join("sensitivity.parquet"))
            .equals_missing(&read_parquet(&out.join("sensitivity.parquet")))
    );
    assert_eq!(
        first,
        std::fs::read(out.join("sensitivity.parquet")).unwrap()
    );

    // Another metric and level from the command line.
    let a = slosh(
        dir.path(),
        &[
            "analyze",
            s(&out),
            "--metric",
            "wheel_lift",
            "--resamples",
            "0",
            "--confidence",
            "0.9",
        ],
    );
    a.expect_code(0);
    let t = read_parquet(&out.join("sensitivity.parquet"));
    assert_eq!(t.height(), FACTORS.len());
    assert!(
        strs(&t, "metric")
            .iter()
            .all(|m| m.as_deref() == Some("wheel_lift"))
    );
    assert!(f64s(&t, "S1_conf").iter().all(|c| c.unwrap().is_nan()));
}

#[test]
fn morris_study_effects_equal_an_independent_computation_from_the_runs() {
    let dir = tempfile::tempdir().unwrap();
    let text = brake_in_turn_study(
        "morris",
        r#"[design]
method = "morris"
trajectories = 12
levels = 4

[design.factors]
"maneuver.radius" = { uniform = [30.0, 100.0] }
"tank.fill" = { uniform = [0.3, 0.9] }
"maneuver.deceleration" = { uniform = [2.0, 5.0] }
"#,
    );
    let study = write_study(dir.path(), "m.toml", &text);
    let out = dir.path().join("res");
    slosh(dir.path(), &["run", s(&study), "--out", s(&out)]).expect_code(0);
    let runs = read_runs(&out);
    let d = FACTORS.len();
    assert_eq!(runs.height(), 12 * (d + 1));
    let (traj, step) = (u64s(&runs, "trajectory"), u64s(&runs, "step"));
    let y = f64s(&runs, "lltr_max");
    let x: Vec<Vec<Option<f64>>> = FACTORS.iter().map(|f| f64s(&runs, f)).collect();
    let ranges = [(30.0, 100.0), (0.3, 0.9), (2.0, 5.0)];
    let delta = 4.0 / (2.0 * 3.0);
    let mut effects = vec![Vec::new(); d];
    for t in 0..12u64 {
        let mut rows: Vec<usize> = (0..runs.height()).filter(|&r| traj[r] == t).collect();
        rows.sort_by_key(|&r| step[r]);
        assert_eq!(rows.len(), d + 1);
        for w in rows.windows(2) {
            let moved: Vec<usize> = (0..d).filter(|&j| x[j][w[0]] != x[j][w[1]]).collect();
            assert_eq!(moved.len(), 1, "one factor moves per step");
            let j = moved[0];
            let dx = x[j][w[1]].unwrap() - x[j][w[0]].unwrap();
            let (lo, hi) = ranges[j];
            close(dx.abs(), delta * (hi - lo), "step size");
            let dy = y[w[1]].unwrap() - y[w[0]].unwrap();
            effects[j].push(dy * dx.signum() / delta);
        }
    }
    let table = read_parquet(&out.join("morris.parquet"));
    assert_eq!(
        names(&table),
        ["metric", "factor", "mu", "mu_star", "sigma", "mu_star_conf"]
    );
    let (mu, mu_star, sigma) = (
        f64s(&table, "mu"),
        f64s(&table, "mu_star"),
        f64s(&table, "sigma"),
    );
    for (j, e) in effects.iter().enumerate() {
        let n = e.len() as f64;
        let m = e.iter().sum::<f64>() / n;
        let ms = e.iter().map(|v| v.abs()).sum::<f64>() / n;
        let sd = (e.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        close(mu[j].unwrap(), m, "mu");
        close(mu_star[j].unwrap(), ms, "mu_star");
        close(sigma[j].unwrap(), sd, "sigma");
    }
    assert!(out.join("sensitivity.png").is_file());
}

#[test]
fn failed_runs_make_the_analysis_refuse_naming_them() {
    let dir = tempfile::tempdir().unwrap();
    let text = saltelli_study("lagged", "").replace(
        "[design]",
        "[solver]\nscheme = \"paper-lagged\"\n\n[design]",
    );
    let study = write_study(dir.path(), "l.toml", &text);
    let out = dir.path().join("res");
    let r = slosh(dir.path(), &["run", s(&study), "--out", s(&out)]);
    r.expect_code(1);
    assert!(r.stderr.contains("no sensitivity analysis"), "{}", r.stderr);
    assert!(!out.join("sensitivity.parquet").exists());
    let a = slosh(dir.path(), &["analyze", s(&out)]);
    a.expect_code(1);
    assert!(
        a.stderr.contains("run(s) failed: run ") && a.stderr.contains("diverged"),
        "{}",
        a.stderr
    );
    assert!(!out.join("sensitivity.parquet").exists());
}
