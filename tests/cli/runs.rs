//! Runs: bit-identical across threads, shards, interruptions and resumption; failed runs recorded; runs in lanes equal to runs alone.

use crate::common::*;
use crate::support::*;
use polars::prelude::DataFrame;
use std::os::unix::fs::MetadataExt;
use std::os::unix::process::ExitStatusExt;
use std::path::Path;
use std::time::Duration;

#[test]
fn thread_count_does_not_change_results() {
    let dir = tmp();
    // 120 runs in parts of 50, 50 and 20: chunks big enough that both threads work.
    let study = write_study(
        dir.path(),
        "study.toml",
        &winding_road_study(
            "threads",
            20,
            "\"maneuver.speed_cov\" = [0.0, 0.05, 0.1]\n\"tank.cargo\" = [\"sloshing\", \"rigid\"]",
            50,
        ),
    );
    let (one, two) = (dir.path().join("one"), dir.path().join("two"));
    slosh(
        dir.path(),
        &["run", s(&study), "--out", s(&one), "--threads", "1"],
    )
    .expect_code(0);
    slosh(
        dir.path(),
        &["run", s(&study), "--out", s(&two), "--threads", "2"],
    )
    .expect_code(0);
    assert_eq!(part_names(&one).len(), 3);
    assert_eq!(manifest(&two)["timings"]["threads"], 2);
    assert_same_results(&one, &two);
    // The runs do differ from each other (random speed profiles), so the comparison means
    // something.
    let runs = read_runs(&one);
    let mut lltr: Vec<f64> = f64s(&runs, "lltr_max").into_iter().flatten().collect();
    assert_eq!(lltr.len(), 120);
    lltr.sort_by(f64::total_cmp);
    lltr.dedup();
    assert!(lltr.len() > 60, "runs are suspiciously alike: {lltr:?}");
}

#[test]
fn shards_plus_merge_equal_a_single_run() {
    let dir = tmp();
    // 24 runs in parts of 3: 8 parts, shard 1/3 owns parts 0, 3, 6.
    let study = write_study(
        dir.path(),
        "study.toml",
        &small_random_study().replace("chunk_size = 5", "chunk_size = 3"),
    );
    let single = dir.path().join("single");
    let sharded = dir.path().join("sharded");
    slosh(
        dir.path(),
        &["run", s(&study), "--out", s(&single), "--threads", "2"],
    )
    .expect_code(0);

    let shard = |k: &str| {
        slosh(
            dir.path(),
            &[
                "run",
                s(&study),
                "--out",
                s(&sharded),
                "--threads",
                "1",
                "--shard",
                k,
                "--resume",
            ],
        )
    };
    let r = shard("1/3");
    r.expect_code(0);
    assert!(r.stdout.contains("slosh merge"), "{}", r.stdout);
    assert_eq!(
        part_names(&sharded),
        [
            "part-000000.parquet",
            "part-000003.parquet",
            "part-000006.parquet"
        ]
        .map(String::from)
    );
    assert!(
        !sharded.join("summary.parquet").exists(),
        "a shard wrote the summary"
    );
    shard("2/3").expect_code(0);
    // Merging before the last shard is done says so.
    let early = slosh(dir.path(), &["merge", s(&sharded)]);
    early.expect_code(1);
    assert!(
        early.stderr.contains("incomplete: 2 part(s) are missing"),
        "{}",
        early.stderr
    );
    shard("3/3").expect_code(0);
    let m = slosh(dir.path(), &["merge", s(&sharded)]);
    m.expect_code(0);
    assert!(m.stdout.contains("6 cell(s)"), "{}", m.stdout);
    assert_eq!(part_names(&sharded).len(), 8);
    assert_same_results(&single, &sharded);
}

#[test]
fn killed_run_resumes_to_the_same_table_without_recomputing() {
    let dir = tmp();
    let study = write_study(dir.path(), "long.toml", &long_study(50));
    let (reference, killed) = (dir.path().join("reference"), dir.path().join("killed"));
    let total_parts = 20;

    let mut child = spawn(
        dir.path(),
        &[
            "run",
            s(&study),
            "--out",
            s(&killed),
            "--threads",
            "2",
            "--quiet",
        ],
    );
    wait_for_file(
        &mut child,
        &killed.join("runs/part-000000.parquet"),
        Duration::from_secs(60),
    );
    child.kill().unwrap(); // SIGKILL
    let status = child.wait().unwrap();
    assert_eq!(
        status.signal(),
        Some(9),
        "slosh was not killed mid-way but exited with {status}"
    );
    let done = part_names(&killed);
    assert!(
        !done.is_empty() && done.len() < total_parts,
        "the kill did not land mid-way: {} of {total_parts} parts",
        done.len()
    );
    assert!(!killed.join("summary.parquet").exists());
    assert_eq!(manifest(&killed)["timings"]["status"], "running");
    assert!(
        run_files(&killed)
            .iter()
            .all(|n| !n.ends_with(".tmp") || n.starts_with(".part-")),
        "{:?}",
        run_files(&killed)
    );

    // Half-written parts, as a kill during a write leaves them: one for a chunk still to
    // do, one for a chunk already done. Neither may be read.
    let runs = killed.join("runs");
    std::fs::write(
        runs.join(".part-000019.parquet.4242.tmp"),
        b"PAR1 half written",
    )
    .unwrap();
    std::fs::write(
        runs.join(".part-000000.parquet.4243.tmp"),
        b"PAR1 half written",
    )
    .unwrap();
    // A merge now sees only the finished parts (and says the rest is missing).
    let m = slosh(dir.path(), &["merge", s(&killed)]);
    m.expect_code(1);
    let cells = (50 * done.len()).div_ceil(250);
    assert!(
        m.stdout.contains(&format!("summary of {cells} cell(s)")),
        "{}",
        m.stdout
    );
    assert!(
        m.stderr.contains(&format!(
            "incomplete: {} part(s) are missing",
            total_parts - done.len()
        )),
        "{}",
        m.stderr
    );
    let partial = read_parquet(&killed.join("summary.parquet"));
    assert_eq!(
        u64s(&partial, "n").iter().sum::<u64>(),
        50 * done.len() as u64
    );
    let before: Vec<(String, u64, std::time::SystemTime)> = done
        .iter()
        .map(|n| {
            let md = std::fs::metadata(runs.join(n)).unwrap();
            (n.clone(), md.ino(), md.modified().unwrap())
        })
        .collect();

    let r = slosh(
        dir.path(),
        &[
            "run",
            s(&study),
            "--out",
            s(&killed),
            "--threads",
            "2",
            "--resume",
        ],
    );
    r.expect_code(0);
    let on_disk = 50 * done.len() as u64;
    assert_eq!(
        computed_and_skipped(&r.stdout),
        (1000 - on_disk, on_disk),
        "{}",
        r.stdout
    );
    let m = manifest(&killed);
    assert_eq!(m["timings"]["runs_computed"], 1000 - on_disk);
    assert_eq!(m["timings"]["status"], "complete");
    // The parts already on disk were not rewritten.
    for (n, ino, mtime) in before {
        let md = std::fs::metadata(runs.join(&n)).unwrap();
        assert_eq!(
            (md.ino(), md.modified().unwrap()),
            (ino, mtime),
            "{n} was rewritten"
        );
    }

    slosh(
        dir.path(),
        &[
            "run",
            s(&study),
            "--out",
            s(&reference),
            "--threads",
            "2",
            "--quiet",
        ],
    )
    .expect_code(0);
    // Same files (the stale temporary files are gone), same bytes, same table.
    assert_eq!(run_files(&killed), run_files(&reference));
    assert_eq!(part_names(&killed).len(), total_parts);
    assert_same_results(&reference, &killed);
}

#[test]
fn ctrl_c_finishes_the_chunk_in_flight_and_exits_130_with_a_resume_hint() {
    let dir = tmp();
    // 5 parts of 200 runs each: a chunk takes a good fraction of a second.
    let study = write_study(dir.path(), "long.toml", &long_study(200));
    let (reference, stopped) = (dir.path().join("reference"), dir.path().join("stopped"));

    let mut child = spawn(
        dir.path(),
        &["run", s(&study), "--out", s(&stopped), "--threads", "2"],
    );
    wait_for_file(
        &mut child,
        &stopped.join("runs/part-000000.parquet"),
        Duration::from_secs(60),
    );
    // Past the write of part 0: chunk 1 is in flight.
    std::thread::sleep(Duration::from_millis(30));
    let kill = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(
        out.status.code(),
        Some(130),
        "expected 130 ({}); stderr: {stderr}",
        out.status
    );
    let parts = part_names(&stopped);
    assert!(
        stopped.join("runs/part-000001.parquet").exists(),
        "the chunk in flight was not finished: {parts:?}"
    );
    assert!(parts.len() < 5, "the study ran to the end: {parts:?}");
    assert_eq!(run_files(&stopped), parts, "temporary files left behind");
    let on_disk = 200 * parts.len() as u64;
    assert!(
        stderr.contains(&format!("interrupted: {on_disk} of 1000 runs")),
        "{stderr}"
    );
    let m = manifest(&stopped);
    assert_eq!(m["timings"]["status"], "interrupted");
    assert_eq!(m["timings"]["runs_computed"], on_disk);
    assert!(!stopped.join("summary.parquet").exists());

    // The hint is a command that works.
    let hint = stderr
        .lines()
        .skip_while(|l| !l.contains("resume with"))
        .nth(1)
        .unwrap_or_else(|| panic!("no resume command in {stderr:?}"))
        .trim()
        .to_string();
    let words: Vec<&str> = hint.split_whitespace().collect();
    assert_eq!(words[0], "slosh", "{hint}");
    assert!(
        hint.contains(s(&stopped)) && hint.ends_with("--resume"),
        "{hint}"
    );
    let r = slosh(dir.path(), &words[1..]);
    r.expect_code(0);
    assert_eq!(computed_and_skipped(&r.stdout), (1000 - on_disk, on_disk));

    slosh(
        dir.path(),
        &[
            "run",
            s(&study),
            "--out",
            s(&reference),
            "--threads",
            "2",
            "--quiet",
        ],
    )
    .expect_code(0);
    assert_same_results(&reference, &stopped);
}

#[test]
fn diverged_runs_are_recorded_counted_and_exit_1() {
    let dir = tmp();
    let study = write_study(
        dir.path(),
        "lagged.toml",
        &brake_in_turn_study(
            "lagged",
            r#"[solver]
scheme = "paper-lagged"
[sweep]
"solver.scheme" = ["exact-foh", "paper-lagged"]
"maneuver.radius" = [30.0, 60.0]
"#,
        )
        .replace("seed = 5\n", "seed = 5\nreplicates = 3\n"),
    );
    let out = dir.path().join("res");
    let r = slosh(
        dir.path(),
        &["run", s(&study), "--out", s(&out), "--threads", "2"],
    );
    r.expect_code(1);
    assert!(
        r.stdout.contains("12 runs (12 computed)") && r.stdout.contains("6 failed"),
        "{}",
        r.stdout
    );
    assert!(r.stderr.contains("6 run(s) failed"), "{}", r.stderr);

    let runs = read_runs(&out);
    assert_eq!(runs.height(), 12);
    let schemes = strs(&runs, "solver.scheme");
    let schemes_of_runs = schemes.clone();
    let status = strs(&runs, "status");
    for i in 0..12 {
        let lagged = schemes[i].as_deref() == Some("paper-lagged");
        let st = status[i].as_deref().unwrap();
        if lagged {
            assert!(
                st.contains("diverged") && st.contains("paper-lagged"),
                "run {i}: {st}"
            );
        } else {
            assert_eq!(st, "ok", "run {i}");
        }
        // A failed run has every metric null; an ok run every one but the lift-off's
        // (null when no wheel lifted).
        let lifted = runs.column("wheel_lift").unwrap().bool().unwrap().get(i) == Some(true);
        for m in &METRICS[..17] {
            let v = runs.column(m).unwrap().get(i).unwrap();
            let lift_column = matches!(*m, "t_lift" | "s_lift" | "lift_axle");
            let null = lagged || (lift_column && !lifted);
            assert_eq!(v.is_null(), null, "run {i} {m} = {v:?}");
        }
        for m in LLTR_METRICS {
            if let Some(x) = f64s(&runs, m)[i] {
                assert!(x.is_finite(), "run {i} {m} = {x}");
            }
        }
    }
    let summary = read_parquet(&out.join("summary.parquet"));
    let schemes = strs(&summary, "solver.scheme");
    let (n, failed) = (u64s(&summary, "n"), u64s(&summary, "n_failed"));
    let mean = f64s(&summary, "lltr_max_mean");
    assert_eq!(summary.height(), 4);
    for c in 0..4 {
        if schemes[c].as_deref() == Some("paper-lagged") {
            assert_eq!((n[c], failed[c]), (0, 3), "cell {c}");
            assert_eq!(mean[c], None, "cell {c}");
        } else {
            assert_eq!((n[c], failed[c]), (3, 0), "cell {c}");
            assert!(mean[c].is_some_and(f64::is_finite), "cell {c}");
        }
    }
    assert_eq!(failed.iter().sum::<u64>(), 6);
    // merge counts them too.
    let m = slosh(dir.path(), &["merge", s(&out)]);
    m.expect_code(1);
    assert!(m.stderr.contains("6 run(s) failed"), "{}", m.stderr);

    // simulate of a diverging run: exit 1, the samples before the divergence are written.
    let lagged_run = schemes_of_runs
        .iter()
        .position(|v| v.as_deref() == Some("paper-lagged"))
        .unwrap();
    let history = dir.path().join("h.csv");
    let r = slosh(
        dir.path(),
        &[
            "simulate",
            s(&study),
            "--run",
            &lagged_run.to_string(),
            "--out",
            s(&history),
        ],
    );
    r.expect_code(1);
    assert!(r.stderr.contains("diverged"), "{}", r.stderr);
    let rows = std::fs::read_to_string(&history).unwrap().lines().count() - 1;
    assert!(rows > 0 && rows < 1601, "{rows} samples written");
}

#[test]
fn random_designs_run_one_cell_per_point() {
    // Latin hypercube, Sobol' and plain Monte Carlo over two factors, two runs per point.
    let tmp = tempfile::tempdir().unwrap();
    for method in ["lhs", "sobol", "mc"] {
        let study = write_study(
            tmp.path(),
            &format!("{method}.toml"),
            &format!(
                r#"
name = "design-{method}"
seed = 9
replicates = 2
[maneuver]
kind = "brake-in-turn"
radius = 100.0
duration = 6.0
[design]
method = "{method}"
samples = 16
factors."maneuver.radius" = {{ uniform = [30.0, 300.0] }}
factors."tank.fill" = {{ normal = [0.5, 0.1], truncate = [0.2, 0.8] }}
"#
            ),
        );
        let out = tmp.path().join(method);
        slosh(tmp.path(), &["run", s(&study), "--out", s(&out), "--quiet"]).expect_code(0);
        let runs = read_runs(&out);
        assert_eq!(runs.height(), 32);
        let radius = f64s(&runs, "maneuver.radius");
        let fill = f64s(&runs, "tank.fill");
        for (r, f) in radius.iter().zip(&fill) {
            let (r, f) = (r.unwrap(), f.unwrap());
            assert!(
                (30.0..=300.0).contains(&r) && (0.2..=0.8).contains(&f),
                "{r}, {f}"
            );
        }
        // Replicates of a point share its factor values; points differ.
        assert_eq!(radius[0], radius[1]);
        assert_ne!(radius[0], radius[2]);
        let summary = read_parquet(&out.join("summary.parquet"));
        assert_eq!(summary.height(), 16, "{method}: one summary row per point");
        if method == "lhs" {
            // One point in each of the 16 strata of the radius range.
            let mut strata: Vec<usize> = radius
                .iter()
                .step_by(2)
                .map(|r| ((r.unwrap() - 30.0) / (270.0 / 16.0)) as usize)
                .collect();
            strata.sort();
            assert_eq!(strata, (0..16).collect::<Vec<_>>());
        }
    }
}

/// `slosh run` computes runs in batches (8 at a time in SIMD lanes), `slosh simulate` one at
/// a time: both give every run the same values to the last bit, here for a study whose
/// cells (5 replicates) straddle batches, with a rigid-cargo cell (a different plant inside
/// a batch) and with runs of different lengths.
#[test]
fn batched_runs_equal_single_runs_simulated_alone() {
    let dir = tmp();
    let study = write_study(
        dir.path(),
        "w.toml",
        &winding_road_study(
            "w",
            5,
            "\"maneuver.mean_speed_kmh\" = [28.0, 33.0]\n\"tank.cargo\" = [\"sloshing\", \"rigid\"]",
            7,
        ),
    );
    slosh(dir.path(), &["run", s(&study), "--quiet"]).expect_code(0);
    let runs = read_runs(&dir.path().join("out"));
    assert_eq!(runs.height(), 20);
    assert_rows_are_simulated_alone(
        dir.path(),
        &study,
        &runs,
        &[0, 3, 4, 5, 7, 8, 9, 12, 15, 19],
    );
}

/// The same for random designs, where every run of a batch has its own plant and its own
/// manoeuvre (fill, slosh model, vehicle, mean speed, speed COV and the road's radii, each
/// drawn per run) and still shares the SIMD lanes; and for braking in a turn at random radii
/// and fills, whose inputs are generated one by one and simulated in lanes.
#[test]
fn random_designs_run_in_lanes_equal_single_runs_simulated_alone() {
    let dir = tmp();
    let factors = "\"tank.fill\" = { uniform = [0.3, 0.8] }\n\
                   \"tank.slosh_model\" = { levels = [\"paper\", \"modal\"] }\n\
                   \"vehicle.chassis_mass\" = { uniform = [9000.0, 12000.0] }\n\
                   \"maneuver.mean_speed_kmh\" = { uniform = [26.0, 34.0] }\n\
                   \"maneuver.speed_cov\" = { uniform = [0.02, 0.12] }\n\
                   \"maneuver.radius_scale\" = { uniform = [0.8, 1.25] }";
    let design = format!("[design]\nmethod = \"mc\"\nsamples = 20\n\n[design.factors]\n{factors}");
    let winding = winding_road_study("w", 1, "", 7)
        .replace("replicates = 1\n", "")
        .replace("[sweep]\n", &design);
    let study = write_study(dir.path(), "w.toml", &winding);
    slosh(dir.path(), &["run", s(&study), "--quiet"]).expect_code(0);
    let runs = read_runs(&dir.path().join("out"));
    assert_eq!(runs.height(), 20);
    assert_rows_are_simulated_alone(dir.path(), &study, &runs, &[0, 1, 6, 7, 8, 13, 19]);

    let brake = brake_in_turn_study(
        "b",
        "[design]\nmethod = \"lhs\"\nsamples = 12\n\n[design.factors]\n\
         \"maneuver.radius\" = { uniform = [30.0, 300.0] }\n\
         \"tank.fill\" = { uniform = [0.2, 0.9] }\n\n[output]\ndir = \"brake\"",
    );
    let study = write_study(dir.path(), "b.toml", &brake);
    slosh(dir.path(), &["run", s(&study), "--quiet"]).expect_code(0);
    let runs = read_runs(&dir.path().join("brake"));
    assert_eq!(runs.height(), 12);
    assert_rows_are_simulated_alone(dir.path(), &study, &runs, &[0, 5, 7, 11]);
}

/// Each of `which` (run numbers) has, in the rows `slosh run` wrote (`runs`), the LLTR
/// maxima and peak distance that `slosh simulate --run` computes from its time history, to
/// the last bit.
fn assert_rows_are_simulated_alone(dir: &Path, study: &Path, runs: &DataFrame, which: &[u64]) {
    let order = u64s(runs, "run");
    for &run in which {
        let row = order.iter().position(|r| *r == run).unwrap();
        let history = dir.join(format!("h{run}.parquet"));
        slosh(
            dir,
            &[
                "simulate",
                s(study),
                "--run",
                &run.to_string(),
                "--out",
                s(&history),
                "--force",
            ],
        )
        .expect_code(0);
        let h = read_parquet(&history);
        let column =
            |c: &str| -> Vec<f64> { f64s(&h, c).into_iter().map(Option::unwrap).collect() };
        let max = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let (front, rear) = (column("lltr_front"), column("lltr_rear"));
        let (front_max, rear_max) = (max(&front), max(&rear));
        let worst = front_max.max(rear_max);
        // The first sample at the peak, as the metrics take it.
        let peak = front
            .iter()
            .zip(&rear)
            .position(|(f, r)| f.max(*r) == worst)
            .unwrap();
        let s_peak = column("s")[peak];
        for (column, single) in [
            ("lltr_front_max", front_max),
            ("lltr_rear_max", rear_max),
            ("lltr_max", worst),
            ("s_peak", s_peak),
        ] {
            let batched = f64s(runs, column)[row].unwrap();
            assert_eq!(
                batched.to_bits(),
                single.to_bits(),
                "run {run}, {column}: {batched} written by `run`, {single} by `simulate`"
            );
        }
    }
}

#[test]
fn a_drawn_compartment_count_is_written_as_simulated() {
    let dir = tmp();
    let text = brake(
        "",
        "[tank]\nslosh_model = \"modal\"\n[design]\nmethod = \"mc\"\nsamples = 12\n\
         [design.factors]\n\"tank.compartments\" = { uniform = [0.5, 3.4] }",
    );
    let study = write_study(dir.path(), "c.toml", &text);
    let out = dir.path().join("c");
    slosh(dir.path(), &["run", s(&study), "--out", s(&out), "--quiet"]).expect_code(0);
    let runs = read_runs(&out);
    let drawn = f64s(&runs, "tank.compartments");
    for n in &drawn {
        let n = n.unwrap();
        assert!(n.fract() == 0.0 && (1.0..=3.0).contains(&n), "{n}");
    }
    let summary = read_parquet(&out.join("summary.parquet"));
    assert_eq!(f64s(&summary, "tank.compartments"), drawn);
    // The value written is the one simulated: a swept study of that count gives the run's
    // metrics bit for bit.
    let swept = write_study(
        dir.path(),
        "s.toml",
        &brake(
            "",
            "[tank]\nslosh_model = \"modal\"\n[sweep]\n\"tank.compartments\" = [1, 2, 3]",
        ),
    );
    let grid = dir.path().join("s");
    slosh(
        dir.path(),
        &["run", s(&swept), "--out", s(&grid), "--quiet"],
    )
    .expect_code(0);
    let reference = f64s(&read_runs(&grid), "lltr_max");
    for (n, lltr) in drawn.iter().zip(f64s(&runs, "lltr_max")) {
        assert_eq!(lltr, reference[n.unwrap() as usize - 1], "{n:?}");
    }
    let r = slosh(dir.path(), &["show", s(&out), "--csv"]);
    r.expect_code(0);
    for line in r.stdout.lines().skip(1) {
        let n = line.split(',').next().unwrap();
        assert!(["1", "2", "3"].contains(&n), "{line}");
    }
}

#[test]
fn quiet_keeps_the_warnings_about_the_results() {
    let dir = tmp();
    let study = write_study(dir.path(), "coarse.toml", &brake("", "[solver]\ndt = 0.5"));
    let r = slosh(
        dir.path(),
        &[
            "run",
            s(&study),
            "--out",
            s(&dir.path().join("o")),
            "--quiet",
        ],
    );
    r.expect_code(0);
    assert!(r.stdout.is_empty(), "{}", r.stdout);
    assert!(
        r.stderr.contains("warning:") && r.stderr.contains("peaks between samples may be missed"),
        "{}",
        r.stderr
    );
}
