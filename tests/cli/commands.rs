//! The single-run commands and flags: `check`, `simulate`, `pendulum`, bad flags, a closed pipe.

use crate::common::*;
use crate::support::*;
use std::os::unix::process::ExitStatusExt;
use std::path::Path;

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
        // The same thresholds under the names the geometric model gives them, and the
        // deceleration they hold for.
        "srt_g",
        "srt_rigid_g",
        "deceleration",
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
fn bad_flags() {
    let study = brake("", "");
    let none = |_: &Path| {};
    rejected(
        Some(&study),
        &none,
        &["run", "{study}", "--threads", "0"],
        &["--threads"],
    );
    rejected(
        Some(&study),
        &none,
        &["run", "{study}", "--shard", "0/2"],
        &["--shard"],
    );
    rejected(
        Some(&study),
        &none,
        &["run", "{study}", "--shard", "3/2"],
        &["--shard"],
    );
    rejected(
        Some(&study),
        &none,
        &["run", "{study}", "--shard", "x"],
        &["--shard"],
    );
    rejected(Some(&study), &none, &["frobnicate"], &["frobnicate"]);
    rejected(
        Some(&study),
        &none,
        &["simulate", "{study}", "--run", "5", "--out", "{dir}/h.csv"],
        &["--run"],
    );
    rejected(
        Some(&study),
        &none,
        &["simulate", "{study}", "--out", "{dir}/h.txt"],
        &["--out"],
    );
    rejected(
        Some(&study),
        &none,
        &[
            "simulate",
            "{study}",
            "--out",
            "{dir}/h.csv",
            "--plot",
            "{dir}/h.jpg",
        ],
        &["--plot"],
    );
    rejected(
        None,
        &none,
        &[
            "pendulum",
            "--diameter",
            "2",
            "--length",
            "6",
            "--fill",
            "1.5",
        ],
        &["--fill"],
    );
    rejected(
        None,
        &none,
        &[
            "pendulum",
            "--diameter",
            "1e308",
            "--length",
            "6",
            "--fill",
            "0.5",
        ],
        &["--diameter"],
    );
    rejected(
        None,
        &none,
        &[
            "pendulum",
            "--diameter",
            "-2",
            "--length",
            "6",
            "--fill",
            "0.5",
        ],
        &["--diameter"],
    );
}

#[test]
fn pendulum_model_and_section_options_are_checked() {
    let none = |_: &Path| {};
    let base = ["pendulum", "--length", "6", "--fill", "0.5"];
    for (extra, mentions) in [
        (
            &["--diameter", "2", "--model", "exact"][..],
            &["--model", "paper, modal"][..],
        ),
        (
            &["--diameter", "2", "--section", "square"],
            &["--section", "ellipse"],
        ),
        (
            &["--section", "ellipse", "--model", "modal", "--width", "2"],
            &["--height"],
        ),
        (
            &["--section", "circle", "--model", "modal"],
            &["--diameter"],
        ),
        (
            &["--diameter", "2", "--width", "2.5"],
            &["--width", "ellipse"],
        ),
        (
            &["--section", "ellipse", "--width", "2.6", "--height", "2"],
            &["--section ellipse", "modal"],
        ),
        (
            &[
                "--model",
                "modal",
                "--section",
                "ellipse",
                "--width=-1",
                "--height",
                "2",
            ],
            &["--width"],
        ),
        (
            &[
                "--model",
                "modal",
                "--section",
                "ellipse",
                "--width",
                "2",
                "--height",
                "9",
            ],
            &["--height 9", "centre height"],
        ),
        (
            &["--diameter", "2", "--longitudinal-baffle"],
            &["--longitudinal-baffle", "modal"],
        ),
        (
            &["--diameter", "2", "--compartments", "3"],
            &["--compartments", "modal"],
        ),
        (
            &["--diameter", "2", "--model", "modal", "--compartments", "0"],
            &["--compartments"],
        ),
        (
            &["--diameter", "2", "--model", "modal", "--compartments=-2"],
            &["--compartments"],
        ),
    ] {
        let args: Vec<&str> = base.iter().chain(extra).copied().collect();
        rejected(None, &none, &args, mentions);
    }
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

#[test]
fn check_of_a_subset_study_gives_the_runs_of_all_its_levels() {
    let dir = tmp();
    // N = 20, p0 = 0.1 (2 chains), at most 12 levels: 20 + 11 x 18 runs at most.
    for (name, factors) in [
        ("plain", ""),
        (
            "factors",
            "[design.factors]\n\"tank.fill\" = { uniform = [0.4, 0.6] }",
        ),
    ] {
        let study = write_study(
            dir.path(),
            &format!("{name}.toml"),
            &winding(
                "speed_cov = 0.1\ncorrelation_length = 50.0",
                &format!(
                    "[design]\nmethod = \"subset\"\nsamples_per_level = 20\nthreshold = 0.3\n\
                     {factors}"
                ),
            ),
        );
        let r = slosh(dir.path(), &["check", s(&study)]);
        r.expect_code(0);
        for needle in [
            "level 0: 20 runs",
            "18 runs per further level",
            "at most 218 run(s) in 12 levels",
            "upper bound",
        ] {
            assert!(r.stdout.contains(needle), "{name}: {needle}: {}", r.stdout);
        }
        assert!(!r.stdout.contains("in all: 1 run(s)"), "{}", r.stdout);
        assert!(!r.stdout.contains("in all: 20 run(s)"), "{}", r.stdout);
    }
}

#[test]
fn tank_option_errors_name_the_options_given() {
    let base = [
        "--diameter",
        "2.4",
        "--length",
        "6.6",
        "--model",
        "geometric",
    ];
    let dir = tmp();
    for command in [
        &["pendulum"][..],
        &["liquid", "--motion", "m.csv", "--out", "r.csv"],
    ] {
        std::fs::write(dir.path().join("m.csv"), "t,a_p,a_r\n0,0,0\n0,0,2\n3,0,2\n").unwrap();
        for fill in ["1e-12", "1e-13"] {
            let args: Vec<&str> = command
                .iter()
                .chain(&base)
                .chain(&["--fill", fill])
                .copied()
                .collect();
            let r = slosh(dir.path(), &args);
            // 1e-12 is a fill the geometric liquid may or may not resolve; 1e-13 is below
            // every parameter's smallest magnitude.
            if r.code == Some(0) && fill == "1e-12" {
                continue;
            }
            r.expect_code(2);
            assert!(
                r.stderr.contains(&format!("--fill {fill}:")) && !r.stderr.contains("--fills"),
                "{args:?}: {}",
                r.stderr
            );
            assert!(!r.stderr.contains("0.0000000000001"), "{}", r.stderr);
            // A ratio below 1 is never printed as 1.
            assert!(!r.stderr.contains("(it is 1.0000"), "{}", r.stderr);
        }
    }
    rejected(
        None,
        &|_: &Path| {},
        &[
            "pendulum",
            "--diameter",
            "2.4",
            "--length",
            "6.6",
            "--model",
            "paper",
            "--compartments",
            "2",
            "--fills",
            "0.8,0.5",
        ],
        &["--fills", "--model geometric"],
    );
    let r = slosh(
        dir.path(),
        &[
            "pendulum",
            "--diameter",
            "2.4",
            "--length",
            "6.6",
            "--model",
            "paper",
            "--compartments",
            "2",
            "--fills",
            "0.8,0.5",
        ],
    );
    assert!(!r.stderr.contains("tank.slosh_model"), "{}", r.stderr);
}

/// The text between `before` and `after` in the first line of `text` that holds `before`.
fn between<'a>(text: &'a str, before: &str, after: &str) -> &'a str {
    let line = text
        .lines()
        .find(|l| l.contains(before))
        .unwrap_or_default();
    let start = line.find(before).map_or(0, |i| i + before.len());
    let rest = &line[start..];
    &rest[..rest.find(after).unwrap_or(rest.len())]
}

#[test]
fn check_gives_one_disk_need_and_one_thread_count_for_every_study() {
    let dir = tmp();
    // A subset study: its needs are the levels' at most, on the threads it was timed on.
    let study = write_study(
        dir.path(),
        "subset.toml",
        &winding(
            "speed_cov = 0.1\ncorrelation_length = 50.0",
            "[design]\nmethod = \"subset\"\nsamples_per_level = 20\nthreshold = 0.3\n",
        ),
    );
    let r = slosh(dir.path(), &["check", s(&study)]);
    r.expect_code(0);
    // One figure, to the two digits the totals are rounded to.
    let size = |text: &str| -> (f64, String) {
        let (x, unit) = text.split_once(' ').unwrap();
        (x.parse().unwrap(), unit.to_string())
    };
    let (at_most, unit) = size(between(
        &r.stdout,
        "thread(s) at most, about ",
        " on disk at most",
    ));
    let needs = between(&r.stdout, "needs: about ", " on disk (");
    let (needs, needs_unit) = size(&needs[needs.rfind("about ").map_or(0, |i| i + 6)..]);
    assert_eq!(unit, needs_unit, "{}", r.stdout);
    assert!(
        (needs - at_most).abs() <= 0.05 * at_most,
        "{needs} against {at_most}: {}",
        r.stdout
    );
    let timed = between(&r.stdout, "per further level on ", " thread(s)");
    let total = between(&r.stdout, "run(s) in 12 levels", " thread(s) at most");
    assert!(total.ends_with(&format!(" on {timed}")), "{}", r.stdout);
    // A points design's ids are written with every run and in the summary.
    let long_id = "x".repeat(20_000);
    let mut table = "id,maneuver.radius\n".to_string();
    for i in 0..200 {
        table.push_str(&format!("{long_id}{i},{}\n", 40 + i));
    }
    std::fs::write(dir.path().join("P.csv"), table).unwrap();
    let points = write_study(
        dir.path(),
        "p.toml",
        &brake("", "[design]\nmethod = \"points\"\nfile = \"P.csv\""),
    );
    let r = slosh(dir.path(), &["check", s(&points)]);
    r.expect_code(0);
    let needs = between(&r.stdout, "needs: about ", " on disk (");
    let (disk, unit) = size(&needs[needs.rfind("about ").map_or(0, |i| i + 6)..]);
    // 200 ids of 20 kB, twice: 8 MB, and a few kB of numbers.
    assert_eq!(unit, "MB", "{}", r.stdout);
    assert!((8.0..8.2).contains(&disk), "{}", r.stdout);
}
