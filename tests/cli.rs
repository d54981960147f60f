//! End-to-end tests of the `slosh` command line: the real binary on small studies, each test in
//! a fresh temporary folder.

mod common;

use common::*;
use polars::prelude::{DataFrame, DataType};
use std::os::unix::fs::MetadataExt;
use std::os::unix::process::ExitStatusExt;
use std::path::Path;
use std::time::Duration;

/// Columns of a run part after the factor columns.
const METRICS: [&str; 21] = [
    "lltr_max",
    "lltr_front_max",
    "lltr_rear_max",
    "lltr_front_mean",
    "lltr_rear_mean",
    "t_peak",
    "s_peak",
    "peak_axle",
    "wheel_lift",
    "t_lift",
    "s_lift",
    "lift_axle",
    "slosh_angle_roll_max",
    "slosh_angle_pitch_max",
    "outside_linear_range",
    "axle_load_min_front",
    "axle_load_min_rear",
    "axle_unload",
    "speed_mean",
    "speed_cov",
    "status",
];

const LLTR_METRICS: [&str; 5] = [
    "lltr_max",
    "lltr_front_max",
    "lltr_rear_max",
    "lltr_front_mean",
    "lltr_rear_mean",
];

/// The static rollover threshold (rigid, sloshing; g) of the default tank, half full, on
/// the default vehicle, as `slosh pendulum` gives it.
fn default_srt(dir: &Path) -> (f64, f64) {
    let r = slosh(
        dir,
        &[
            "pendulum",
            "--diameter",
            "2.4",
            "--length",
            "6.6",
            "--fill",
            "0.5",
            "--json",
        ],
    );
    r.expect_code(0);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    (
        v["srt_rigid"].as_f64().unwrap(),
        v["srt_sloshing"].as_f64().unwrap(),
    )
}

fn tmp() -> tempfile::TempDir {
    tempfile::tempdir().unwrap()
}

/// 24 winding-road runs (6 cells x 4 replicates) in parts of 5 (the last one short).
fn small_random_study() -> String {
    winding_road_study(
        "small",
        4,
        "\"maneuver.speed_cov\" = [0.0, 0.05, 0.1]\n\"tank.cargo\" = [\"sloshing\", \"rigid\"]",
        5,
    )
}

/// 1000 winding-road runs whose chunks take a while: the interruption tests stop it
/// part-way. Its runs take the RK4 scheme, which steps them one by one (about 8 ms each at
/// one RK4 step per sample), so that faster batched runs cannot make it finish before it
/// is stopped.
fn long_study(chunk_size: u64) -> String {
    winding_road_study(
        "long",
        250,
        "\"maneuver.speed_cov\" = [0.02, 0.05, 0.1, 0.15]",
        chunk_size,
    ) + "\n[solver]\nscheme = \"rk4\"\nrk4_max_step = 0.005\n"
}

// ----- results layout -----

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
    let (rigid, sloshing) = default_srt(dir.path());
    assert_eq!(m["static_rollover_threshold"]["rigid"], rigid);
    assert_eq!(m["static_rollover_threshold"]["sloshing"], sloshing);
    let fp = m["fingerprint"].as_str().unwrap();
    assert!(
        fp.len() == 64 && fp.bytes().all(|b| b.is_ascii_hexdigit()),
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

// ----- determinism -----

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

// ----- interruption -----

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

// ----- bad input -----

/// Runs `slosh run` (with `--out` and without, from the folder) and `slosh check` on a bad
/// study; each must exit 2, name the study file and mention every one of `mentions`, and
/// leave the folder as it was.
#[track_caller]
fn assert_rejected(study_text: Option<&str>, extra: &[&str], mentions: &[&str]) {
    let dir = tmp();
    let study = dir.path().join("bad.toml");
    if let Some(text) = study_text {
        std::fs::write(&study, text).unwrap();
    }
    let before = listing(dir.path());
    let out = dir.path().join("out");
    let mut with_out = vec!["run", s(&study), "--out", s(&out)];
    with_out.extend(extra);
    let mut without = vec!["run", s(&study)];
    without.extend(extra);
    let mut attempts = vec![with_out, without];
    if extra.is_empty() {
        attempts.push(vec!["check", s(&study)]);
    }
    for args in attempts {
        let r = slosh(dir.path(), &args);
        r.expect_code(2);
        assert!(r.stderr.starts_with("error: "), "{args:?}: {}", r.stderr);
        if extra.is_empty() {
            assert!(
                r.stderr.contains(s(&study)),
                "{args:?}: the message does not name the file: {}",
                r.stderr
            );
        }
        for m in mentions {
            assert!(
                r.stderr.contains(m),
                "{args:?}: the message does not mention {m:?}: {}",
                r.stderr
            );
        }
        assert!(r.stdout.is_empty(), "{args:?}: {}", r.stdout);
        assert!(!out.exists(), "{args:?}: created {}", out.display());
        assert_eq!(listing(dir.path()), before, "{args:?} created files");
    }
}

fn valid_study() -> String {
    brake_in_turn_study("t", "[output]\ndir = \"out\"")
}

#[test]
fn missing_study_file_is_rejected() {
    assert_rejected(None, &[], &["cannot read"]);
}

#[test]
fn unreadable_study_file_is_rejected() {
    // A folder where the file should be (permissions would not stop root).
    let dir = tmp();
    let study = dir.path().join("study.toml");
    std::fs::create_dir(&study).unwrap();
    let r = slosh(dir.path(), &["run", s(&study)]);
    r.expect_code(2);
    assert!(
        r.stderr.contains(s(&study)) && r.stderr.contains("cannot read"),
        "{}",
        r.stderr
    );
    assert_eq!(listing(dir.path()), ["study.toml"]);
}

#[test]
fn invalid_toml_is_rejected() {
    assert_rejected(
        Some("name = \"t\"\nseed = \n"),
        &[],
        &["TOML parse error", "line 2", "seed"],
    );
}

#[test]
fn unknown_key_is_rejected() {
    assert_rejected(
        Some(&(valid_study() + "[vehicle]\nchasis_mass = 1\n")),
        &[],
        &["chasis_mass", "chassis_mass"],
    );
}

#[test]
fn fill_out_of_range_is_rejected() {
    assert_rejected(
        Some(&(valid_study() + "[tank]\nfill = 1.2\n")),
        &[],
        &["tank.fill = 1.2", "between 0 and 1"],
    );
}

#[test]
fn negative_radius_is_rejected() {
    assert_rejected(
        Some(&valid_study().replace("radius = 50.0", "radius = -50.0")),
        &[],
        &["maneuver.radius = -50"],
    );
}

#[test]
fn negative_tank_diameter_is_rejected() {
    assert_rejected(
        Some(&(valid_study() + "[tank]\ndiameter = -2.0\n")),
        &[],
        &["tank.diameter = -2"],
    );
}

#[test]
fn factor_key_that_names_nothing_is_rejected() {
    assert_rejected(
        Some(&(valid_study() + "[sweep]\n\"tank.colour\" = [1.0]\n")),
        &[],
        &["sweep.\"tank.colour\"", "unknown key"],
    );
}

#[test]
fn sweep_level_out_of_range_is_rejected() {
    assert_rejected(
        Some(&(valid_study() + "[sweep]\n\"tank.fill\" = [0.5, 1.5]\n")),
        &[],
        &["tank.fill = 1.5", "between 0 and 1"],
    );
}

#[test]
fn zero_replicates_are_rejected() {
    assert_rejected(
        Some(&valid_study().replace("seed = 5\n", "seed = 5\nreplicates = 0\n")),
        &[],
        &["replicates = 0", "at least 1"],
    );
    // The key is named as the study file spells it.
    let dir = tmp();
    let study = write_study(
        dir.path(),
        "study.toml",
        &valid_study().replace("seed = 5\n", "seed = 5\nreplicates = 0\n"),
    );
    let r = slosh(dir.path(), &["check", s(&study)]);
    r.expect_code(2);
    assert!(!r.stderr.contains("design.replicates"), "{}", r.stderr);
}

#[test]
fn bad_shards_are_rejected() {
    for shard in ["3/2", "0/2", "x", "1/0", "2"] {
        assert_rejected(
            Some(&valid_study()),
            &["--shard", shard],
            &[&format!("--shard {shard}"), "K/N"],
        );
    }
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

// ----- failed runs -----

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

// ----- other commands -----

#[test]
fn check_prints_the_design_and_warns_about_the_lagged_scheme() {
    let dir = tmp();
    let study = write_study(
        dir.path(),
        "lagged.toml",
        &brake_in_turn_study(
            "lagged",
            "[solver]\nscheme = \"paper-lagged\"\n[sweep]\n\"maneuver.radius\" = [30.0, 60.0]\n",
        )
        .replace("seed = 5\n", "seed = 5\nreplicates = 3\n"),
    );
    let before = listing(dir.path());
    let r = slosh(dir.path(), &["check", s(&study)]);
    r.expect_code(0);
    assert!(
        r.stdout.contains("2 cell(s) x 3 replicate(s) = 6 run(s)"),
        "{}",
        r.stdout
    );
    assert!(
        r.stdout
            .contains("factor maneuver.radius: 2 level(s): 30, 60"),
        "{}",
        r.stdout
    );
    assert!(
        r.stdout.contains("warnings:") && r.stdout.contains("amplification factor"),
        "{}",
        r.stdout
    );
    // The base tanker's static rollover threshold, as `slosh pendulum` gives it for the
    // default tank on the default vehicle.
    let (rigid, sloshing) = default_srt(dir.path());
    let srt = format!(
        "paper slosh model; static rollover threshold {rigid:.4} g rigid, {sloshing:.4} g sloshing"
    );
    assert!(r.stdout.contains(&srt), "{srt}: {}", r.stdout);
    assert_eq!(listing(dir.path()), before, "check created files");

    let clean = write_study(dir.path(), "clean.toml", &valid_study());
    let r = slosh(dir.path(), &["check", s(&clean)]);
    r.expect_code(0);
    assert!(
        r.stdout.contains("1 cell(s) x 1 replicate(s) = 1 run(s)"),
        "{}",
        r.stdout
    );
    assert!(
        r.stdout.contains("no warnings") && !r.stdout.contains("amplification"),
        "{}",
        r.stdout
    );
}

const HISTORY_COLUMNS: [&str; 15] = [
    "t",
    "s",
    "v",
    "a_roll",
    "a_pitch",
    "phi_roll",
    "theta_roll",
    "phi_pitch",
    "theta_pitch",
    "f_fl",
    "f_fr",
    "f_rl",
    "f_rr",
    "lltr_front",
    "lltr_rear",
];

fn is_png(path: &Path) -> bool {
    std::fs::read(path).is_ok_and(|b| b.len() > 1000 && b.starts_with(b"\x89PNG\r\n\x1a\n"))
}

#[test]
fn simulate_writes_one_row_per_sample_to_csv_parquet_and_a_png() {
    let dir = tmp();
    // duration 8 s at dt 0.01 s: 801 samples, t = 0, 0.01, ..., 8.
    let study = write_study(
        dir.path(),
        "b.toml",
        &brake_in_turn_study(
            "b",
            "[solver]\ndt = 0.01\n[sweep]\n\"maneuver.radius\" = [40.0, 80.0]\n",
        ),
    );
    let (csv, pq, png) = (
        dir.path().join("h.csv"),
        dir.path().join("h.parquet"),
        dir.path().join("h.png"),
    );
    let r = slosh(
        dir.path(),
        &[
            "simulate",
            s(&study),
            "--run",
            "1",
            "--out",
            s(&csv),
            "--plot",
            s(&png),
        ],
    );
    r.expect_code(0);
    assert!(r.stdout.contains("801 samples"), "{}", r.stdout);
    assert!(is_png(&png), "no PNG written");
    slosh(
        dir.path(),
        &["simulate", s(&study), "--run", "1", "--out", s(&pq)],
    )
    .expect_code(0);

    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), HISTORY_COLUMNS.join(","));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 801);
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(row.len(), 15);
        assert!(
            (row[0] - i as f64 * 0.01).abs() < 1e-9,
            "t[{i}] = {}",
            row[0]
        );
    }
    assert!((rows[800][0] - 8.0).abs() < 1e-9);

    let df = read_parquet(&pq);
    assert_eq!(names(&df), HISTORY_COLUMNS.map(String::from));
    assert_eq!(df.height(), 801);
    // The two files hold the same numbers.
    for (j, c) in HISTORY_COLUMNS.iter().enumerate() {
        let col = f64s(&df, c);
        for (i, row) in rows.iter().enumerate() {
            assert_eq!(col[i].map(f64::to_bits), Some(row[j].to_bits()), "{c}[{i}]");
        }
    }
    // Run 1 is the 80 m cell: the turn shows as lateral acceleration and load transfer.
    let a_roll = f64s(&df, "a_roll");
    assert!(a_roll.iter().any(|a| a.unwrap().abs() > 0.1));
    assert!(
        f64s(&df, "lltr_rear")
            .iter()
            .any(|l| l.unwrap().abs() > 0.01)
    );

    // Bad requests.
    let r = slosh(
        dir.path(),
        &["simulate", s(&study), "--run", "2", "--out", s(&csv)],
    );
    r.expect_code(2);
    assert!(r.stderr.contains("--run 2"), "{}", r.stderr);
    let txt = dir.path().join("h.txt");
    slosh(dir.path(), &["simulate", s(&study), "--out", s(&txt)]).expect_code(2);
    assert!(!txt.exists());
}

#[test]
fn pendulum_prints_json_and_rejects_a_bad_fill() {
    let dir = tmp();
    let r = slosh(
        dir.path(),
        &[
            "pendulum",
            "--diameter",
            "2.4",
            "--length",
            "6.6",
            "--fill",
            "0.5",
            "--json",
        ],
    );
    r.expect_code(0);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let mut keys: Vec<&str> = v.as_object().unwrap().keys().map(String::as_str).collect();
    keys.sort();
    let mut expected = [
        "depth",
        "free_surface_width",
        "liquid_mass",
        "cg_depth",
        "roll_frequency",
        "roll_pendulum_length",
        "pitch_frequency",
        "pitch_pendulum_length",
        "model",
        "roll_sloshing_mass",
        "roll_fixed_mass",
        "roll_fixed_mass_height",
        "roll_hinge_height",
        "pitch_sloshing_mass",
        "pitch_fixed_mass",
        "pitch_fixed_mass_height",
        "pitch_hinge_height",
        "depth_ratio",
        "srt_rigid",
        "srt_sloshing",
    ];
    expected.sort();
    assert_eq!(keys, expected);
    // The paper's pendulum swings the whole liquid.
    assert_eq!(v["model"], "paper");
    assert_eq!(v["roll_sloshing_mass"], v["liquid_mass"]);
    assert_eq!(v["pitch_fixed_mass"], 0.0);
    let f = |k: &str| v[k].as_f64().unwrap();
    assert!(
        (f("roll_frequency") - 0.5238).abs() < 1e-3,
        "{}",
        f("roll_frequency")
    );
    // Half full: the surface is at the axis, as wide as the tank.
    assert!((f("depth") - 1.2).abs() < 1e-9);
    assert!((f("free_surface_width") - 2.4).abs() < 1e-9);
    let half_volume = std::f64::consts::PI * 1.2 * 1.2 / 2.0 * 6.6 * 1000.0;
    assert!((f("liquid_mass") - half_volume).abs() < 1e-6 * half_volume);

    let r = slosh(
        dir.path(),
        &[
            "pendulum",
            "--diameter",
            "2.4",
            "--length",
            "6.6",
            "--fill",
            "1.5",
            "--json",
        ],
    );
    r.expect_code(2);
    assert!(r.stderr.contains("--fill 1.5"), "{}", r.stderr);
    assert!(r.stdout.is_empty());
}

/// A three-factor study: log-spaced radius, fill, and cargo by name.
fn three_factor_study() -> String {
    brake_in_turn_study(
        "p",
        "[sweep]\n\"maneuver.radius\" = { logspace = [30.0, 120.0, 3] }\n\
         \"tank.fill\" = [0.4, 0.6]\n\"tank.cargo\" = [\"sloshing\", \"rigid\"]\n",
    )
    .replace("seed = 5\n", "seed = 5\nreplicates = 2\n")
}

#[test]
fn pendulum_of_the_modal_model_gives_the_half_full_circle() {
    let dir = tmp();
    let r = slosh(
        dir.path(),
        &[
            "pendulum",
            "--model",
            "modal",
            "--diameter",
            "2",
            "--length",
            "6",
            "--fill",
            "0.5",
            "--json",
        ],
    );
    r.expect_code(0);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let f = |k: &str| v[k].as_f64().unwrap();
    assert_eq!(v["model"], "modal");
    // Budiansky's half-full circle: w^2 R / g = 1.3557, m_1 / m_l = 0.5692, z_1 = 0.
    let w = 2.0 * std::f64::consts::PI * f("roll_frequency");
    let lambda = w * w * 1.0 / 9.81;
    assert_eq!(format!("{lambda:.4}"), "1.3557", "{lambda}");
    let fraction = f("roll_sloshing_mass") / f("liquid_mass");
    assert_eq!(format!("{fraction:.4}"), "0.5692", "{fraction}");
    assert!(
        f("roll_hinge_height").abs() < 1e-9,
        "{}",
        f("roll_hinge_height")
    );
    // The fixed mass is the rest of the liquid; the depth ratio is h / D.
    let rest = f("liquid_mass") - f("roll_sloshing_mass") - f("roll_fixed_mass");
    assert!(rest.abs() < 1e-9 * f("liquid_mass"));
    assert!((f("depth_ratio") - 0.5).abs() < 1e-12);
    // The static rollover threshold: liquid cargo lowers it.
    assert!(f("srt_sloshing") < f("srt_rigid") && f("srt_rigid") < 1.0);

    // An ellipse with a baffle and three compartments: the table names all of them.
    let r = slosh(
        dir.path(),
        &[
            "pendulum",
            "--model",
            "modal",
            "--section",
            "ellipse",
            "--width",
            "2.6",
            "--height",
            "2.0",
            "--length",
            "6.6",
            "--fill",
            "0.6",
            "--longitudinal-baffle",
            "--compartments",
            "3",
        ],
    );
    r.expect_code(0);
    for text in [
        "ellipse 2.6 m x 2 m",
        "3 compartment(s)",
        "longitudinal baffle",
        "modal",
    ] {
        assert!(r.stdout.contains(text), "{text}: {}", r.stdout);
    }
    assert!(
        r.stdout.contains("static rollover threshold"),
        "{}",
        r.stdout
    );
}

#[test]
fn plot_draws_every_variant_at_the_figure_size() {
    let dir = tmp();
    let study = write_study(dir.path(), "p.toml", &three_factor_study());
    let out = dir.path().join("res");
    slosh(dir.path(), &["run", s(&study), "--out", s(&out), "--quiet"]).expect_code(0);
    // The spacing of the levels is recorded in the manifest, for the log axis.
    let factors = manifest(&out)["factors"].clone();
    assert_eq!(factors[0]["log_spaced"], true, "{factors}");
    assert!(factors[1].get("log_spaced").is_none(), "{factors}");

    let r = slosh(dir.path(), &["plot", s(&out)]);
    r.expect_code(0);
    assert_eq!(png_size(&out.join("summary.png")), (1200, 800));
    assert!(r.stdout.contains("summary.png"), "{}", r.stdout);
    let variants: [(&str, &[&str]); 8] = [
        ("lines.png", &["--x", "maneuver.radius"]),
        ("lines.svg", &["--x", "maneuver.radius"]),
        (
            "by.png",
            &[
                "--by",
                "tank.cargo",
                "--at",
                "tank.fill=0.6",
                "--metric",
                "lltr_rear_max",
            ],
        ),
        ("by.svg", &["--by", "tank.fill", "--at", "tank.cargo=rigid"]),
        (
            "cargo.png",
            &[
                "--x",
                "tank.cargo",
                "--by",
                "tank.fill",
                "--at",
                "maneuver.radius=60",
            ],
        ),
        (
            "heat.png",
            &[
                "--heatmap",
                "tank.fill",
                "--at",
                "tank.cargo=sloshing",
                "--stat",
                "p_wheel_lift",
            ],
        ),
        (
            "heat.svg",
            &[
                "--x",
                "tank.fill",
                "--heatmap",
                "maneuver.radius",
                "--at",
                "tank.cargo=rigid",
            ],
        ),
        (
            "cargo-heat.png",
            &[
                "--x",
                "tank.cargo",
                "--heatmap",
                "tank.fill",
                "--at",
                "maneuver.radius=30",
                "--stat",
                "max",
            ],
        ),
    ];
    for (name, args) in variants {
        let file = dir.path().join(name);
        let mut argv = vec!["plot", s(&out), "--out", s(&file)];
        argv.extend_from_slice(args);
        let r = slosh(dir.path(), &argv);
        r.expect_code(0);
        let size = if name.ends_with(".svg") {
            svg_size(&file)
        } else {
            png_size(&file)
        };
        assert_eq!(size, (1200, 800), "{name}: {args:?}");
    }
    for (args, mention) in [
        (&["--x", "tank.colour"][..], "tank.colour"),
        (&["--by", "tank.cargo"][..], "--at tank.fill"),
        (&["--heatmap", "tank.fill"][..], "--at tank.cargo"),
        (&["--at", "tank.fill=0.5"][..], "0.4, 0.6"),
        (&["--metric", "lltr_min"][..], "lltr_front_max"),
        (&["--out", "fig.jpg"][..], ".svg"),
    ] {
        let mut argv = vec!["plot", s(&out)];
        argv.extend_from_slice(args);
        let r = slosh(dir.path(), &argv);
        r.expect_code(2);
        assert!(r.stderr.contains(mention), "{args:?}: {}", r.stderr);
    }
    slosh(dir.path(), &["plot", s(dir.path())]).expect_code(2);
}

#[test]
fn show_prints_the_cells_also_from_the_parts_of_a_running_study() {
    let dir = tmp();
    let study = write_study(dir.path(), "p.toml", &three_factor_study());
    let out = dir.path().join("res");
    // At most 20 cells: `run` ends with the table.
    let r = slosh(dir.path(), &["run", s(&study), "--out", s(&out)]);
    r.expect_code(0);
    let header = "maneuver.radius  tank.fill  tank.cargo  n  lltr_max_mean  lltr_max_p05  \
                  lltr_max_p95  lltr_max_max  p_wheel_lift  n_failed";
    assert!(r.stdout.contains(header), "{}", r.stdout);
    assert!(
        !slosh(
            dir.path(),
            &[
                "run",
                s(&study),
                "--out",
                s(&dir.path().join("q")),
                "--quiet"
            ]
        )
        .stdout
        .contains("lltr_max_mean")
    );

    let shown = slosh(dir.path(), &["show", s(&out)]);
    shown.expect_code(0);
    let lines: Vec<&str> = shown.stdout.lines().collect();
    assert_eq!(lines[0], header);
    assert_eq!(lines.len(), 13, "{}", shown.stdout);
    // Names as the study writes them, numbers rounded for people (60, not 60.00000000000001).
    assert!(
        lines[1].starts_with("             30        0.4  sloshing    2"),
        "{}",
        lines[1]
    );
    assert!(
        lines.iter().any(|l| l.trim_start().starts_with("60 ")),
        "{}",
        shown.stdout
    );

    // CSV: every digit, the same numbers as summary.parquet.
    let csv = slosh(
        dir.path(),
        &["show", s(&out), "--csv", "--by", "tank.cargo"],
    );
    csv.expect_code(0);
    let rows: Vec<Vec<&str>> = csv.stdout.lines().map(|l| l.split(',').collect()).collect();
    assert_eq!(
        rows[0][..4],
        ["tank.cargo", "maneuver.radius", "tank.fill", "n"]
    );
    assert!(rows[1..7].iter().all(|r| r[0] == "sloshing"));
    assert!(rows[7..].iter().all(|r| r[0] == "rigid"));
    let summary = read_parquet(&out.join("summary.parquet"));
    let means = f64s(&summary, "lltr_max_mean");
    let shown_means: Vec<f64> = rows[1..].iter().map(|r| r[4].parse().unwrap()).collect();
    let mut expected: Vec<f64> = means.iter().map(|m| m.unwrap()).collect();
    // Cells alternate sloshing/rigid in cell order; grouped, the sloshing ones come first.
    let (slosh_cells, rigid): (Vec<_>, Vec<_>) = expected
        .drain(..)
        .enumerate()
        .partition(|(i, _)| i % 2 == 0);
    let expected: Vec<f64> = slosh_cells
        .into_iter()
        .chain(rigid)
        .map(|(_, m)| m)
        .collect();
    assert_eq!(shown_means, expected);

    // While a study runs (here: its summary is missing or older than a part), `show` works
    // from the parts written so far and writes nothing.
    std::fs::remove_file(out.join("summary.parquet")).unwrap();
    let before = snapshot(&out);
    let partial = slosh(dir.path(), &["show", s(&out), "--metric", "lltr_front_max"]);
    partial.expect_code(0);
    assert!(
        partial.stdout.contains("lltr_front_max_p95"),
        "{}",
        partial.stdout
    );
    assert!(
        partial.stderr.contains("part(s) written so far"),
        "{}",
        partial.stderr
    );
    assert_eq!(snapshot(&out), before, "show wrote into the results folder");
    slosh(
        dir.path(),
        &["plot", s(&out), "--out", s(&dir.path().join("partial.png"))],
    )
    .expect_code(0);

    for (args, mention) in [
        (&["--by", "tank.colour"][..], "tank.colour"),
        (&["--metric", "nope"][..], "lltr_max"),
    ] {
        let mut argv = vec!["show", s(&out)];
        argv.extend_from_slice(args);
        let r = slosh(dir.path(), &argv);
        r.expect_code(2);
        assert!(r.stderr.contains(mention), "{args:?}: {}", r.stderr);
    }
    slosh(dir.path(), &["show", s(dir.path())]).expect_code(2);
}

#[test]
fn submit_dry_run_prints_the_scripts_and_creates_nothing() {
    let dir = tmp();
    let study = write_study(dir.path(), "study.toml", &small_random_study());
    let out = dir.path().join("res");
    let before = listing(dir.path());
    let r = slosh(
        dir.path(),
        &[
            "submit",
            s(&study),
            "--shards",
            "4",
            "--out",
            s(&out),
            "--dry-run",
        ],
    );
    r.expect_code(0);
    for needle in [
        "#!/bin/bash",
        "#SBATCH --array=0-3",
        "--shard $((SLURM_ARRAY_TASK_ID+1))/4 --resume",
        "--dependency=afterok",
        " merge ",
        s(&study),
        s(&out),
    ] {
        assert!(r.stdout.contains(needle), "no {needle:?} in:\n{}", r.stdout);
    }
    assert!(!out.exists(), "--dry-run created {}", out.display());
    assert_eq!(listing(dir.path()), before, "--dry-run created files");
    slosh(
        dir.path(),
        &["submit", s(&study), "--shards", "0", "--dry-run"],
    )
    .expect_code(2);
}

#[test]
fn shipped_studies_pass_check() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut studies: Vec<_> = std::fs::read_dir(root.join("studies"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    studies.sort();
    assert!(!studies.is_empty(), "no studies/*.toml");
    for study in studies {
        let r = slosh(root, &["check", s(&study)]);
        r.expect_code(0);
        assert!(
            r.stdout.contains("run(s)"),
            "{}: {}",
            study.display(),
            r.stdout
        );
    }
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
fn slosh_model_section_baffle_and_compartments_are_factors() {
    let dir = tmp();
    // A grid: the paper's pendulum against the tank's own modes.
    let grid = write_study(
        dir.path(),
        "grid.toml",
        &brake_in_turn_study(
            "grid",
            "[sweep]\n\"tank.slosh_model\" = [\"paper\", \"modal\"]\n\"tank.fill\" = [0.5, 0.7]",
        )
        // Braking from 5.2 s to the stop at 7.6 s, and 8 s after it.
        .replace("duration = 8.0", "duration = 16.0"),
    );
    let out = dir.path().join("grid");
    slosh(dir.path(), &["run", s(&grid), "--out", s(&out), "--quiet"]).expect_code(0);
    let runs = read_runs(&out);
    let models = strs(&runs, "tank.slosh_model");
    assert_eq!(
        models
            .iter()
            .map(|m| m.as_deref().unwrap())
            .collect::<Vec<_>>(),
        ["paper", "paper", "modal", "modal"]
    );
    let front = f64s(&runs, "axle_load_min_front");
    let unload = runs.column("axle_unload").unwrap().bool().unwrap().clone();
    // Half full, the whole liquid on the paper's 4 m pitch pendulum unloads the front axle
    // after the stop; with the sloshing mass of the first longitudinal mode the axle keeps
    // more of its load, at both fills.
    assert!(front[0].unwrap() <= 0.0 && unload.get(0).unwrap());
    for fill in 0..2 {
        let (paper, modal) = (front[fill].unwrap(), front[2 + fill].unwrap());
        assert!(
            modal > paper + 0.1,
            "fill {fill}: modal {modal}, paper {paper}"
        );
        assert!(!unload.get(2 + fill).unwrap(), "fill {fill}");
    }

    // A random design draws the named keys' levels and rounds the compartments.
    let random = write_study(
        dir.path(),
        "random.toml",
        &brake_in_turn_study(
            "random",
            "[tank]\nslosh_model = \"modal\"\nwidth = 2.6\nheight = 2.0\n\
             [design]\nmethod = \"lhs\"\nsamples = 8\n[design.factors]\n\
             \"tank.section\" = { levels = [\"circle\", \"ellipse\"] }\n\
             \"tank.longitudinal_baffle\" = { levels = [false, true] }\n\
             \"tank.compartments\" = { uniform = [0.5, 3.5] }\n\
             \"tank.fill\" = { uniform = [0.3, 0.8] }",
        ),
    );
    let out = dir.path().join("random");
    slosh(
        dir.path(),
        &["run", s(&random), "--out", s(&out), "--quiet"],
    )
    .expect_code(0);
    let runs = read_runs(&out);
    for (key, levels) in [
        ("tank.section", ["circle", "ellipse"]),
        ("tank.longitudinal_baffle", ["false", "true"]),
    ] {
        let values = strs(&runs, key);
        // Latin hypercube: each half of [0, 2] holds half of the 8 draws.
        for level in levels {
            let count = values
                .iter()
                .filter(|v| v.as_deref() == Some(level))
                .count();
            assert_eq!(count, 4, "{key} = {level}");
        }
    }
    assert!(
        strs(&runs, "status")
            .iter()
            .all(|v| v.as_deref() == Some("ok"))
    );
    // `slosh simulate` gives a run the metrics `slosh run` wrote for it.
    let csv = dir.path().join("run5.csv");
    let r = slosh(
        dir.path(),
        &["simulate", s(&random), "--run", "5", "--out", s(&csv)],
    );
    r.expect_code(0);
    let lltr = f64s(&runs, "lltr_max")[5].unwrap();
    assert!(
        r.stdout.contains(&format!("max LLTR {lltr:.4}")),
        "{}",
        r.stdout
    );
}

/// Output into a closed pipe (`slosh show DIR | head`) ends the command quietly, as it ends
/// any Unix filter, rather than with a panic: the pipe's read end is closed before the
/// command starts, so its first line meets a closed pipe.
#[test]
fn a_closed_pipe_ends_the_command_without_a_panic() {
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let out = std::process::Command::new(SLOSH)
        .args(["check", "studies/example.toml"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(writer)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(
        out.status.signal(),
        Some(13),
        "ended by SIGPIPE: {:?}",
        out.status
    );
}
