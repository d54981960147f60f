//! Results folders and their locks: the documented layout, never overwritten, resumed only by the same study, one writer at a time, and nothing written into a folder slosh does not own.

use crate::common::*;
use crate::support::*;
use polars::prelude::DataType;
use std::path::Path;
use std::time::Duration;

#[test]
fn run_writes_documented_parts_summary_and_manifest() {
    let dir = tmp();
    let study = write_study(
        dir.path(),
        "schema.toml",
        &brake_in_turn_study(
            "schema",
            r#"[sweep]
"tank.fill" = [0.3, 0.6]
"tank.cargo" = ["sloshing", "rigid"]
"solver.scheme" = ["exact-foh", "rk4"]
"maneuver.direction" = ["left", "right"]
[output]
chunk_size = 7
lltr_threshold = 0.2
"#,
        )
        .replace("seed = 5\n", "seed = 5\nreplicates = 2\n"),
    );
    let out = dir.path().join("res");
    let r = slosh(
        dir.path(),
        &["run", s(&study), "--out", s(&out), "--threads", "2"],
    );
    r.expect_code(0);
    assert!(
        r.stdout.contains("32 runs (32 computed)") && r.stdout.contains("0 failed"),
        "closing line: {}",
        r.stdout
    );

    // Parts: 32 runs in parts of 7.
    assert_eq!(
        run_files(&out),
        (0..5)
            .map(|c| format!("part-{c:06}.parquet"))
            .collect::<Vec<_>>()
    );
    let runs = read_runs(&out);
    let factors = [
        "tank.fill",
        "tank.cargo",
        "solver.scheme",
        "maneuver.direction",
    ];
    let mut expected: Vec<String> = ["run", "cell", "replicate", "seed"]
        .iter()
        .chain(&factors)
        .chain(&METRICS)
        .map(|s| s.to_string())
        .collect();
    assert_eq!(names(&runs), expected);
    assert_eq!(runs.height(), 32);
    for c in ["run", "cell", "replicate", "seed"] {
        assert_eq!(runs.column(c).unwrap().dtype(), &DataType::UInt64, "{c}");
    }
    assert_eq!(
        runs.column("tank.fill").unwrap().dtype(),
        &DataType::Float64
    );
    for (key, levels) in [
        ("tank.cargo", &["sloshing", "rigid"][..]),
        ("solver.scheme", &["exact-foh", "rk4"][..]),
        ("maneuver.direction", &["left", "right"][..]),
    ] {
        assert_eq!(
            runs.column(key).unwrap().dtype(),
            &DataType::String,
            "{key}"
        );
        let values = strs(&runs, key);
        for l in levels {
            assert!(
                values.iter().any(|v| v.as_deref() == Some(l)),
                "{key}: no {l}"
            );
        }
        assert!(
            values
                .iter()
                .all(|v| levels.contains(&v.as_deref().unwrap()))
        );
    }
    let fills = f64s(&runs, "tank.fill");
    assert!(fills.iter().all(|v| *v == Some(0.3) || *v == Some(0.6)));
    for c in [
        "lltr_max",
        "lltr_front_max",
        "lltr_rear_max",
        "lltr_front_mean",
        "lltr_rear_mean",
        "t_peak",
        "s_peak",
        "t_lift",
        "s_lift",
        "slosh_angle_roll_max",
        "slosh_angle_pitch_max",
        "speed_mean",
        "speed_cov",
    ] {
        assert_eq!(runs.column(c).unwrap().dtype(), &DataType::Float64, "{c}");
    }
    for c in ["wheel_lift", "outside_linear_range"] {
        assert_eq!(runs.column(c).unwrap().dtype(), &DataType::Boolean, "{c}");
    }
    for c in ["peak_axle", "lift_axle", "status"] {
        assert_eq!(runs.column(c).unwrap().dtype(), &DataType::String, "{c}");
    }
    assert_eq!(u64s(&runs, "run"), (0..32).collect::<Vec<_>>());
    assert_eq!(
        u64s(&runs, "cell"),
        (0..32).map(|r| r / 2).collect::<Vec<_>>()
    );
    assert_eq!(
        u64s(&runs, "replicate"),
        (0..32).map(|r| r % 2).collect::<Vec<_>>()
    );
    assert!(
        strs(&runs, "status")
            .iter()
            .all(|v| v.as_deref() == Some("ok"))
    );
    let lltr = f64s(&runs, "lltr_max");
    assert!(lltr.iter().all(|v| v.is_some_and(|x| x > 0.0 && x <= 1.0)));
    for a in strs(&runs, "peak_axle") {
        assert!(matches!(a.as_deref(), Some("front" | "rear")), "{a:?}");
    }

    // Summary: one row per cell.
    let summary = read_parquet(&out.join("summary.parquet"));
    expected = vec!["cell".to_string()];
    expected.extend(factors.iter().map(|s| s.to_string()));
    expected.push("n".into());
    for m in LLTR_METRICS {
        for st in ["mean", "std", "p05", "p50", "p95", "max"] {
            expected.push(format!("{m}_{st}"));
        }
    }
    for m in ["axle_load_min_front", "axle_load_min_rear"] {
        for st in ["mean", "std", "p05", "p50", "p95", "min"] {
            expected.push(format!("{m}_{st}"));
        }
    }
    expected.extend(
        [
            "p_exceed",
            "p_exceed_lo",
            "p_exceed_hi",
            "p_wheel_lift",
            "p_wheel_lift_lo",
            "p_wheel_lift_hi",
            "p_axle_unload",
            "p_outside_linear_range",
            "n_failed",
        ]
        .map(String::from),
    );
    assert_eq!(names(&summary), expected);
    assert_eq!(summary.height(), 16);
    assert_eq!(u64s(&summary, "cell"), (0..16).collect::<Vec<_>>());
    assert_eq!(u64s(&summary, "n"), vec![2; 16]);
    assert_eq!(u64s(&summary, "n_failed"), vec![0; 16]);
    assert_eq!(
        summary.column("tank.fill").unwrap().dtype(),
        &DataType::Float64
    );
    // The summary agrees with the runs: factor levels, max and mean of each cell.
    let (sum_max, sum_mean, p_exceed) = (
        f64s(&summary, "lltr_max_max"),
        f64s(&summary, "lltr_max_mean"),
        f64s(&summary, "p_exceed"),
    );
    for cell in 0..16 {
        let (a, b) = (lltr[2 * cell].unwrap(), lltr[2 * cell + 1].unwrap());
        assert_eq!(sum_max[cell], Some(a.max(b)), "cell {cell}");
        assert!((sum_mean[cell].unwrap() - (a + b) / 2.0).abs() < 1e-12);
        let exceed = [a, b].iter().filter(|x| **x > 0.2).count() as f64 / 2.0;
        assert_eq!(p_exceed[cell], Some(exceed), "cell {cell}");
        for key in ["tank.cargo", "solver.scheme", "maneuver.direction"] {
            assert_eq!(
                strs(&summary, key)[cell],
                strs(&runs, key)[2 * cell],
                "{key}"
            );
        }
        assert_eq!(f64s(&summary, "tank.fill")[cell], fills[2 * cell]);
    }
    // Axle-load minima: fractions of the static loads, their worst case the smallest.
    let (front, front_min) = (
        f64s(&runs, "axle_load_min_front"),
        f64s(&summary, "axle_load_min_front_min"),
    );
    let unload = runs.column("axle_unload").unwrap().bool().unwrap().clone();
    let p_unload = f64s(&summary, "p_axle_unload");
    for cell in 0..16 {
        let (a, b) = (front[2 * cell].unwrap(), front[2 * cell + 1].unwrap());
        assert!(a < 1.5 && b < 1.5, "cell {cell}: {a}, {b}");
        assert_eq!(front_min[cell], Some(a.min(b)), "cell {cell}");
        let unloads = (0..2).filter(|r| unload.get(2 * cell + r).unwrap()).count() as f64;
        assert_eq!(p_unload[cell], Some(unloads / 2.0), "cell {cell}");
    }

    // Manifest.
    let m = manifest(&out);
    assert_eq!(m["study"], "schema");
    assert_eq!(m["slosh_model"], "paper");
    assert_eq!(m["liquids"], serde_json::json!(["pendulum", "pendulum"]));
    let (rigid, sloshing) = default_srt(dir.path());
    assert_eq!(m["static_rollover_threshold"]["rigid"], rigid);
    assert_eq!(m["static_rollover_threshold"]["sloshing"], sloshing);
    let fp = m["fingerprint"].as_str().unwrap();
    let digest = fp.strip_prefix("v2-").unwrap_or_default();
    assert!(
        digest.len() == 64 && digest.bytes().all(|b| b.is_ascii_hexdigit()),
        "{fp}"
    );
    assert_eq!(m["version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(m["seed"], 5);
    assert!(!m["generator"].as_str().unwrap().is_empty());
    assert_eq!(m["runs"], 32);
    assert_eq!(m["cells"], 16);
    assert_eq!(m["replicates"], 2);
    assert_eq!(m["chunk_size"], 7);
    assert_eq!(m["chunks"], 5);
    let t = &m["timings"];
    assert_eq!(t["status"], "complete");
    assert_eq!(t["runs_computed"], 32);
    // Asked for 2, but a part of 7 runs is one batch of 8 lanes: more threads would wait.
    assert_eq!(t["threads"], 1);
    assert_eq!(t["shard"], "1/1");
    assert!(t["elapsed_s"].as_f64().unwrap() > 0.0);
    assert!(t["runs_per_s"].as_f64().unwrap() > 0.0);
    // No temporary file is left behind.
    // (The writer's lock files stay: a lock released by the kernel is harmless.)
    assert_eq!(
        listing(&out),
        [
            ".slosh-register.lock",
            ".slosh.lock",
            "manifest.json",
            "runs",
            "summary.parquet"
        ]
        .map(String::from)
    );
}

#[test]
fn existing_results_directory_needs_resume_and_is_left_alone() {
    let dir = tmp();
    let study = write_study(dir.path(), "study.toml", &valid_study());
    let out = dir.path().join("res");
    slosh(dir.path(), &["run", s(&study), "--out", s(&out)]).expect_code(0);
    let before = snapshot(&out);
    let r = slosh(dir.path(), &["run", s(&study), "--out", s(&out)]);
    r.expect_code(2);
    assert!(
        r.stderr.contains("already exists") && r.stderr.contains("--resume"),
        "{}",
        r.stderr
    );
    assert!(before == snapshot(&out), "the results directory changed");

    // An empty folder is an existing folder too.
    let empty = dir.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    slosh(dir.path(), &["run", s(&study), "--out", s(&empty)]).expect_code(2);
    assert!(listing(&empty).is_empty());
}

#[test]
fn resume_refuses_a_directory_of_another_study() {
    let dir = tmp();
    let study = write_study(dir.path(), "study.toml", &valid_study());
    let other = write_study(
        dir.path(),
        "other.toml",
        &valid_study().replace("radius = 50.0", "radius = 60.0"),
    );
    let out = dir.path().join("res");
    slosh(dir.path(), &["run", s(&study), "--out", s(&out)]).expect_code(0);
    let before = snapshot(&out);
    let r = slosh(
        dir.path(),
        &["run", s(&other), "--out", s(&out), "--resume"],
    );
    r.expect_code(2);
    assert!(r.stderr.contains("different study"), "{}", r.stderr);
    assert!(before == snapshot(&out), "the results directory changed");
    // The same study resumes fine (nothing left to compute).
    let r = slosh(
        dir.path(),
        &["run", s(&study), "--out", s(&out), "--resume"],
    );
    r.expect_code(0);
    assert_eq!(computed_and_skipped(&r.stdout), (0, 1));
}

#[test]
fn out_folders_that_are_not_folders_of_this_study() {
    let study = brake("", "");
    let file = |dir: &Path| std::fs::write(dir.join("afile"), "mine").unwrap();
    rejected(
        Some(&study),
        &file,
        &["run", "{study}", "--out", "{dir}/afile", "--quiet"],
        &["--out", "afile"],
    );
    rejected(
        Some(&study),
        &file,
        &["run", "{study}", "--out", "{dir}/afile/sub", "--quiet"],
        &["--out"],
    );
    rejected(
        Some(&study),
        &file,
        &[
            "run",
            "{study}",
            "--out",
            "{dir}/afile",
            "--resume",
            "--quiet",
        ],
        &["afile"],
    );
    let foreign = |dir: &Path| {
        std::fs::create_dir(dir.join("mine")).unwrap();
        std::fs::write(dir.join("mine/notes.txt"), "keep me").unwrap();
    };
    rejected(
        Some(&study),
        &foreign,
        &[
            "run",
            "{study}",
            "--out",
            "{dir}/mine",
            "--resume",
            "--quiet",
        ],
        &["not a results directory", "notes.txt"],
    );
    rejected(
        Some(&study),
        &foreign,
        &["run", "{study}", "--out", "{dir}/mine", "--quiet"],
        &["--resume"],
    );
    rejected(
        Some(&study),
        &|_| {},
        &["run", "{study}", "--out", "/", "--resume", "--quiet"],
        &["not a results directory"],
    );
    rejected(
        Some(&study),
        &foreign,
        &["simulate", "{study}", "--out", "{dir}/mine/notes.txt"],
        &["--out"],
    );
    let existing = |dir: &Path| std::fs::write(dir.join("h.csv"), "mine").unwrap();
    rejected(
        Some(&study),
        &existing,
        &["simulate", "{study}", "--out", "{dir}/h.csv"],
        &["--force"],
    );
}

#[test]
fn results_folders_misused() {
    let other = brake("", "").replace("radius = 50.0", "radius = 60.0");
    // Resuming the results of another study.
    rejected(
        Some(&other),
        &|d| results_folder(d, "t"),
        &[
            "run",
            "{study}",
            "--out",
            "{dir}/res",
            "--resume",
            "--quiet",
        ],
        &["different study"],
    );
    // merge / plot of folders that are not results folders, or not finished ones.
    let none = |_: &Path| {};
    rejected(
        None,
        &none,
        &["merge", "{dir}"],
        &["not a results directory"],
    );
    rejected(
        None,
        &none,
        &["plot", "{dir}"],
        &["not a results directory"],
    );
    let garbage = |d: &Path| {
        results_folder(d, "t");
        std::fs::write(d.join("res/manifest.json"), "{ not json").unwrap();
    };
    rejected(None, &garbage, &["merge", "{dir}/res"], &["manifest"]);
    rejected(
        Some(&folder_study("t")),
        &garbage,
        &[
            "run",
            "{study}",
            "--out",
            "{dir}/res",
            "--resume",
            "--quiet",
        ],
        &["manifest"],
    );
    // A folder without its summary (a running or interrupted study) is drawn from the parts
    // written so far; only the figure is written.
    {
        let tmp = tempfile::tempdir().unwrap();
        results_folder(tmp.path(), "t");
        let res = tmp.path().join("res");
        std::fs::remove_file(res.join("summary.parquet")).unwrap();
        let before = tree(&res);
        let r = slosh(
            tmp.path(),
            &["plot", s(&res), "--out", s(&tmp.path().join("f.png"))],
        );
        r.expect_code(0);
        assert!(r.stderr.contains("written so far"), "{}", r.stderr);
        assert_eq!(tree(&res), before, "plot wrote into the results folder");
    }
    rejected(
        None,
        &|d| results_folder(d, "t"),
        &["plot", "{dir}/res", "--out", "{dir}/x.jpg"],
        &["--out"],
    );
    rejected(
        None,
        &|d| results_folder(d, "t"),
        &["plot", "{dir}/res", "--x", "tank.nothing"],
        &["--x"],
    );
    // A part of another study copied in: merge and resume refuse it.
    let mixed = |d: &Path| {
        results_folder(d, "t");
        let other = d.join("o.toml");
        std::fs::write(
            &other,
            brake("", "").replace("radius = 50.0", "radius = 70.0"),
        )
        .unwrap();
        slosh(d, &["run", s(&other), "--out", s(&d.join("o")), "--quiet"]).expect_code(0);
        std::fs::copy(
            d.join("o/runs/part-000000.parquet"),
            d.join("res/runs/part-000000.parquet"),
        )
        .unwrap();
    };
    rejected(
        None,
        &mixed,
        &["merge", "{dir}/res"],
        &["part-000000.parquet", "does not belong"],
    );
    rejected(
        Some(&folder_study("t")),
        &mixed,
        &[
            "run",
            "{study}",
            "--out",
            "{dir}/res",
            "--resume",
            "--quiet",
        ],
        &["does not belong"],
    );
}

#[test]
fn an_edited_trace_is_another_study() {
    let study = winding(
        "speed_profile = { csv = \"trace.csv\" }",
        "[output]\ndir = \"res\"",
    );
    let setup = |d: &Path| {
        std::fs::write(d.join("trace.csv"), "distance_m,speed_kmh\n0,30\n600,31\n").unwrap();
        std::fs::write(
            d.join("bad.toml"),
            winding(
                "speed_profile = { csv = \"trace.csv\" }",
                "[output]\ndir = \"res\"",
            ),
        )
        .unwrap();
        slosh(d, &["run", s(&d.join("bad.toml")), "--quiet"]).expect_code(0);
        std::fs::write(d.join("trace.csv"), "distance_m,speed_kmh\n0,40\n600,41\n").unwrap();
    };
    rejected(
        Some(&study),
        &setup,
        &["run", "{study}", "--resume", "--quiet"],
        &["different study"],
    );
}

#[test]
fn paper_never_writes_into_a_folder_it_does_not_own() {
    let foreign = |d: &Path| {
        std::fs::create_dir(d.join("mine")).unwrap();
        std::fs::write(d.join("mine/REPORT.md"), "my own report").unwrap();
        std::fs::create_dir(d.join("mine/paper-brake")).unwrap();
        std::fs::write(d.join("mine/paper-brake/notes.txt"), "keep").unwrap();
    };
    let studies = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/paper");
    let args = [
        "paper",
        "--studies",
        s(&studies),
        "--out",
        "{dir}/mine",
        "--replicates",
        "1",
    ];
    rejected(None, &foreign, &args, &["--force"]);
    // With --force, a study folder holding the user's files still stops it, untouched.
    let mut forced = args.to_vec();
    forced.push("--force");
    rejected(None, &foreign, &forced, &["notes.txt"]);
}

#[test]
fn two_writers_on_one_folder_never_mix() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let a = write_study(
        dir,
        "a.toml",
        &winding_road_study("a", 40, "\"maneuver.speed_cov\" = [0.05]", 8),
    );
    let b = write_study(
        dir,
        "b.toml",
        &winding_road_study("b", 40, "\"maneuver.speed_cov\" = [0.10]", 8),
    );
    for attempt in 0..12 {
        let out = dir.join(format!("out{attempt}"));
        let resume: &[&str] = if attempt % 2 == 0 { &[] } else { &["--resume"] };
        let mut args_a = vec!["run", s(&a), "--out", s(&out), "--quiet", "--threads", "1"];
        args_a.extend(resume);
        let mut args_b = vec!["run", s(&b), "--out", s(&out), "--quiet", "--threads", "1"];
        args_b.extend(resume);
        let ca = spawn(dir, &args_a);
        let cb = spawn(dir, &args_b);
        let ra = ca.wait_with_output().unwrap();
        let rb = cb.wait_with_output().unwrap();
        let codes = (ra.status.code(), rb.status.code());
        // Exactly one wins; the other is refused as a user error.
        assert!(
            codes == (Some(0), Some(2)) || codes == (Some(2), Some(0)),
            "attempt {attempt}: exit codes {codes:?}\n{}\n{}",
            String::from_utf8_lossy(&ra.stderr),
            String::from_utf8_lossy(&rb.stderr)
        );
        let winner = if codes.0 == Some(0) { "a" } else { "b" };
        let m = manifest(&out);
        assert_eq!(m["study"], winner, "attempt {attempt}");
        // Every part is the winner's: a resume of the winner finds the study complete.
        let again = slosh(
            dir,
            &[
                "run",
                s(if winner == "a" { &a } else { &b }),
                "--out",
                s(&out),
                "--resume",
                "--quiet",
            ],
        );
        again.expect_code(0);
        let loser = if winner == "a" { &b } else { &a };
        slosh(
            dir,
            &["run", s(loser), "--out", s(&out), "--resume", "--quiet"],
        )
        .expect_code(2);
    }
}

#[test]
fn shards_share_a_folder_but_not_a_part() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let study = write_study(
        dir,
        "s.toml",
        &winding_road_study("s", 60, "\"maneuver.speed_cov\" = [0.05, 0.1]", 10),
    );
    let out = dir.join("out");
    let run = |shard: &str| {
        spawn(
            dir,
            &[
                "run",
                s(&study),
                "--out",
                s(&out),
                "--shard",
                shard,
                "--resume",
                "--quiet",
                "--threads",
                "1",
            ],
        )
    };
    // Two different shards at once both finish; the same shard twice: one is refused.
    let (x, y) = (run("1/2"), run("2/2"));
    assert_eq!(x.wait_with_output().unwrap().status.code(), Some(0));
    assert_eq!(y.wait_with_output().unwrap().status.code(), Some(0));
    slosh(dir, &["merge", s(&out)]).expect_code(0);
    let reference = dir.join("ref");
    slosh(dir, &["run", s(&study), "--out", s(&reference), "--quiet"]).expect_code(0);
    assert_same_results(&reference, &out);
}

#[test]
fn a_lock_file_that_is_a_link_or_a_folder_is_refused_and_nothing_is_written_through_it() {
    let study = folder_study("t");
    // A lock replaced by a link to the user's file, or by a folder.
    for (lock, planted) in [
        (".slosh.lock", "link"),
        (".slosh-register.lock", "link"),
        (".slosh-shard-1-of-2.lock", "link"),
        (".slosh.lock", "folder"),
    ] {
        let plant = |d: &Path| {
            results_folder(d, "t");
            std::fs::write(d.join("victim.txt"), "victim data").unwrap();
            let path = d.join("res").join(lock);
            let _ = std::fs::remove_file(&path);
            match planted {
                "link" => std::os::unix::fs::symlink("../victim.txt", &path).unwrap(),
                _ => std::fs::create_dir(&path).unwrap(),
            }
        };
        let shard = if lock.contains("shard") {
            &["--shard", "1/2"][..]
        } else {
            &[][..]
        };
        let mut resume = vec![
            "run",
            "{study}",
            "--out",
            "{dir}/res",
            "--resume",
            "--quiet",
        ];
        resume.extend_from_slice(shard);
        rejected(Some(&study), &plant, &resume, &[lock, "regular file"]);
        if shard.is_empty() {
            rejected(None, &plant, &["merge", "{dir}/res"], &[lock]);
        }
    }
    // Nor is a part written through a `runs` that is a link to another folder.
    let linked_runs = |d: &Path| {
        results_folder(d, "t");
        std::fs::create_dir(d.join("victim")).unwrap();
        std::fs::write(d.join("victim/mine.txt"), "victim data").unwrap();
        std::fs::remove_dir_all(d.join("res/runs")).unwrap();
        std::os::unix::fs::symlink("../victim", d.join("res/runs")).unwrap();
    };
    rejected(
        Some(&study),
        &linked_runs,
        &[
            "run",
            "{study}",
            "--out",
            "{dir}/res",
            "--resume",
            "--quiet",
        ],
        &["runs", "symbolic link"],
    );
}

#[test]
fn a_results_folder_reached_through_a_symlink_can_be_resumed_sharded_and_merged() {
    let dir = tmp();
    let d = dir.path();
    let study = write_study(d, "s.toml", &small_random_study());
    // A finished folder moved to another disk and linked back.
    let real = d.join("real");
    slosh(d, &["run", s(&study), "--out", s(&real), "--quiet"]).expect_code(0);
    std::fs::rename(&real, d.join("bigdisk_real")).unwrap();
    std::os::unix::fs::symlink(d.join("bigdisk_real"), &real).unwrap();
    let r = slosh(d, &["run", s(&study), "--out", s(&real), "--resume"]);
    r.expect_code(0);
    assert_eq!(computed_and_skipped(&r.stdout), (0, 24));
    // Shards into a linked empty folder, then merge through the link.
    std::fs::create_dir(d.join("bigdisk_shards")).unwrap();
    let shards = d.join("shards");
    std::os::unix::fs::symlink(d.join("bigdisk_shards"), &shards).unwrap();
    for shard in ["1/2", "2/2"] {
        slosh(
            d,
            &[
                "run",
                s(&study),
                "--out",
                s(&shards),
                "--shard",
                shard,
                "--resume",
                "--quiet",
            ],
        )
        .expect_code(0);
    }
    slosh(d, &["merge", s(&shards)]).expect_code(0);
    assert_same_results(&real, &shards);
    // A link to nothing is named as such.
    std::os::unix::fs::symlink(d.join("nowhere"), d.join("dangling")).unwrap();
    let r = slosh(
        d,
        &["run", s(&study), "--out", s(&d.join("dangling")), "--quiet"],
    );
    r.expect_code(2);
    assert!(r.stderr.contains("dangling"), "{}", r.stderr);
}

/// Rewrites part `name` of `dir/res/runs` with `edit` applied to its table, keeping its
/// study fingerprint.
fn edit_part(
    dir: &Path,
    name: &str,
    edit: &dyn Fn(polars::prelude::DataFrame) -> polars::prelude::DataFrame,
) {
    use polars::prelude::*;
    let path = dir.join("res/runs").join(name);
    let mut reader = ParquetReader::new(std::fs::File::open(&path).unwrap());
    let kv: Vec<(String, String)> = reader
        .get_metadata()
        .unwrap()
        .key_value_metadata()
        .as_ref()
        .unwrap()
        .iter()
        .map(|kv| (kv.key.clone(), kv.value.clone().unwrap_or_default()))
        .collect();
    let mut df = edit(reader.finish().unwrap());
    ParquetWriter::new(std::fs::File::create(&path).unwrap())
        .with_key_value_metadata(Some(KeyValueMetadata::from_static(kv)))
        .finish(&mut df)
        .unwrap();
}

#[test]
fn damaged_or_foreign_parts_exit_2_from_every_command() {
    use polars::prelude::*;
    // A Saltelli study of 64 runs in four parts, so that analyze reads them too.
    let text = brake(
        "",
        "[design]\nmethod = \"saltelli\"\nsamples = 16\n[design.factors]\n\
         \"tank.fill\" = { uniform = [0.3, 0.9] }\n\
         \"maneuver.radius\" = { uniform = [40.0, 100.0] }\n\
         [analysis]\nresamples = 0\n[output]\nchunk_size = 16",
    );
    /// A damage done to the results folder under a test folder.
    type Damage<'a> = (&'a str, &'a dyn Fn(&Path));
    let damages: [Damage; 5] = [
        ("truncated", &|d: &Path| {
            let part = d.join("res/runs/part-000001.parquet");
            let bytes = std::fs::read(&part).unwrap();
            std::fs::write(&part, &bytes[..bytes.len() / 2]).unwrap();
        }),
        ("extra column", &|d: &Path| {
            edit_part(d, "part-000001.parquet", &|mut df| {
                let n = df.height();
                df.with_column(Column::new("mine".into(), vec![1.0f64; n]))
                    .unwrap();
                df
            })
        }),
        ("missing metric", &|d: &Path| {
            edit_part(d, "part-000001.parquet", &|df| df.drop("lltr_max").unwrap())
        }),
        ("duplicated rows", &|d: &Path| {
            edit_part(d, "part-000001.parquet", &|df| {
                df.vstack(&df.slice(0, 1)).unwrap()
            })
        }),
        ("duplicated part", &|d: &Path| {
            std::fs::copy(
                d.join("res/runs/part-000000.parquet"),
                d.join("res/runs/part-000001.parquet"),
            )
            .unwrap();
        }),
    ];
    for (what, damage) in damages {
        let setup = |d: &Path| {
            let study = d.join("s.toml");
            std::fs::write(&study, &text).unwrap();
            slosh(
                d,
                &["run", s(&study), "--out", s(&d.join("res")), "--quiet"],
            )
            .expect_code(0);
            damage(d);
        };
        for args in [
            &["merge", "{dir}/res"][..],
            &["show", "{dir}/res"][..],
            &["plot", "{dir}/res", "--out", "{dir}/f.png"][..],
            &["analyze", "{dir}/res"][..],
            &["analyze", "{dir}/res", "--metric", "lltr_max"][..],
        ] {
            let tmp = tempfile::tempdir().unwrap();
            setup(tmp.path());
            let argv: Vec<String> = args
                .iter()
                .map(|a| a.replace("{dir}", s(tmp.path())))
                .collect();
            let argv: Vec<&str> = argv.iter().map(String::as_str).collect();
            let before = tree(tmp.path());
            let r = slosh(tmp.path(), &argv);
            assert_eq!(
                r.code,
                Some(2),
                "{what}: {args:?}\n{}\n{}",
                r.stdout,
                r.stderr
            );
            assert!(
                r.stderr.contains("part-00000"),
                "{what}: {args:?}: {}",
                r.stderr
            );
            assert_eq!(tree(tmp.path()), before, "{what}: {args:?} wrote");
        }
    }
}

#[test]
fn paper_without_its_study_folder_exits_2() {
    let none = |_: &Path| {};
    rejected(
        None,
        &none,
        &["paper", "--out", "{dir}/out", "--replicates", "1"],
        &["studies/paper"],
    );
}

#[test]
fn a_merge_cannot_take_a_folder_whose_run_still_holds_it() {
    let dir = tmp();
    let study = write_study(dir.path(), "long.toml", &long_study(50));
    let out = dir.path().join("out");
    let mut child = spawn(
        dir.path(),
        &[
            "run",
            s(&study),
            "--out",
            s(&out),
            "--threads",
            "1",
            "--quiet",
        ],
    );
    wait_for_file(
        &mut child,
        &out.join("runs/part-000000.parquet"),
        Duration::from_secs(60),
    );
    // Whatever happened to the lock file, the running writer keeps the folder.
    std::fs::remove_file(out.join(".slosh.lock")).unwrap();
    let merge = slosh(dir.path(), &["merge", s(&out)]);
    let summary = out.join("summary.parquet").exists();
    let still_running = child.try_wait().unwrap().is_none();
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(still_running, "the run ended before the merge was tried");
    merge.expect_code(2);
    assert!(merge.stderr.contains("being written"), "{}", merge.stderr);
    assert!(!summary, "merge wrote a partial summary");
}
