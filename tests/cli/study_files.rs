//! Study files: what is accepted, what is refused (exit 2, the key named, nothing written), and that no mutation of a shipped study makes `check` panic.

use crate::common::*;
use crate::support::*;
use proptest::prelude::*;
use std::path::Path;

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

#[test]
fn tank_values_out_of_range() {
    bad_study(&brake("", "[tank]\nfill = 1.5"), &["tank.fill"]);
    bad_study(&brake("", "[tank]\nfill = 0.0"), &["tank.fill"]);
    bad_study(&brake("", "[tank]\ndiameter = -1.0"), &["tank.diameter"]);
    bad_study(&brake("", "[tank]\ndensity = 0.0"), &["tank.density"]);
    bad_study(&brake("", "[tank]\ncargo = \"water\""), &["tank.cargo"]);
    bad_study(&brake("", "[tank]\nfill = \"half\""), &["fill"]);
    bad_study(&brake("", "[tank]\nvolume = 3.0"), &["volume"]);
}

#[test]
fn vehicle_values_out_of_range() {
    // A value so large that the model's products overflow is named itself, not the
    // stiffness check it would trip.
    bad_study(
        &brake("", "[vehicle]\nchassis_mass = 1e308"),
        &["vehicle.chassis_mass = 1e308"],
    );
    bad_study(&brake("", "[tank]\ndiameter = 1e300"), &["tank.diameter"]);
    bad_study(
        &brake("", "[vehicle]\nchassis_mass = -1.0"),
        &["vehicle.chassis_mass"],
    );
    bad_study(&brake("", "[vehicle]\ntrack = 0.0"), &["vehicle.track"]);
    bad_study(
        &brake("", "[vehicle]\nfront_load_share = 1.5"),
        &["vehicle.front_load_share"],
    );
    bad_study(
        &brake("", "[vehicle]\npreset = \"bus\""),
        &["vehicle.preset"],
    );
    bad_study(
        &brake("", "[vehicle]\nroll_stiffness = 1.0"),
        &["vehicle.roll_stiffness"],
    );
}

#[test]
fn steps_that_cannot_resolve_the_run_or_exhaust_memory() {
    bad_study(&brake("", "[solver]\ndt = 0.0"), &["solver.dt"]);
    bad_study(&brake("", "[solver]\ndt = -0.01"), &["solver.dt"]);
    bad_study(&brake("", "[solver]\ndt = 1e-9"), &["solver.dt", "samples"]);
    bad_study(&brake("", "[solver]\ndt = 10.0"), &["solver.dt", "tenth"]);
    bad_study(&brake("", "[solver]\ndt = 100.0"), &["solver.dt", "tenth"]);
    bad_study(
        &brake("", "[solver]\nscheme = \"rk4\"\nrk4_max_step = 1e-9"),
        &["solver.rk4_max_step"],
    );
    bad_study(
        &brake("", "[solver]\nscheme = \"euler\""),
        &["solver.scheme"],
    );
    bad_study(
        &brake(
            "",
            "[solver]\ndt = 1e-5\n[sweep]\n\"maneuver.duration\" = [8.0, 1e6]",
        ),
        &["maneuver.duration", "samples"],
    );
}

#[test]
fn runs_too_long_to_hold() {
    bad_study(
        &brake("", "").replace("duration = 8.0", "duration = 1e9"),
        &["samples", "maneuver.duration"],
    );
    bad_study(&winding("mean_speed_kmh = 1e-6", ""), &["samples"]);
    bad_study(
        &brake("", "").replace("duration = 8.0", "duration = -1.0"),
        &["maneuver.duration"],
    );
}

#[test]
fn designs_too_large_to_hold() {
    bad_study(
        &brake("", "").replace("seed = 5", "seed = 5\nreplicates = 1000000000000000"),
        &["replicates"],
    );
    bad_study(
        &brake("", "[output]\nchunk_size = 1000000000000"),
        &["output.chunk_size"],
    );
    bad_study(
        &brake("", "[output]\nchunk_size = 0"),
        &["output.chunk_size"],
    );
    bad_study(
        &brake("", "").replace("seed = 5", "seed = 5\nreplicates = 0"),
        &["replicates"],
    );
    // No cap on cells: a grid of 4 x 10^6 cells passes check (it runs in bounded memory).
    let dir = tmp();
    let grid = write_study(
        dir.path(),
        "grid.toml",
        &brake(
            "",
            "[sweep]\n\"tank.fill\" = { linspace = [0.3, 0.7, 2000] }\n\
             \"maneuver.radius\" = { linspace = [30.0, 60.0, 2000] }",
        ),
    );
    let r = slosh(dir.path(), &["check", s(&grid)]);
    r.expect_code(0);
    assert!(r.stdout.contains("= 4000000 run(s)"), "{}", r.stdout);
}

#[test]
fn names_that_are_paths() {
    for name in [
        "../../x",
        "/tmp/x",
        "",
        ".hidden",
        "a/b",
        "a\\\\b",
        "with space",
        "nul\\u0000byte",
        "-dash",
    ] {
        bad_study(
            &brake("", "").replace("name = \"t\"", &format!("name = \"{name}\"")),
            &["name ="],
        );
    }
    let long = "x".repeat(300);
    bad_study(
        &brake("", "").replace("name = \"t\"", &format!("name = \"{long}\"")),
        &["name =", "100 characters"],
    );
}

#[test]
fn every_level_of_a_grid_is_checked() {
    // The invalid level (a negative radius) first appears after more than a million cells:
    // the radius varies slowest.
    bad_study(
        &brake(
            "",
            "[sweep]\n\"maneuver.radius\" = [50.0, 60.0, -5.0]\n\
             \"tank.fill\" = { linspace = [0.3, 0.7, 700] }\n\
             \"maneuver.deceleration\" = { linspace = [2.0, 4.0, 700] }",
        ),
        &["maneuver.radius", "-5"],
    );
    bad_study(&brake("", "[sweep]\n\"tank.fill\" = []"), &["tank.fill"]);
    bad_study(&brake("", "[sweep]\n\"tank.foo\" = [1.0]"), &["tank.foo"]);
    bad_study(
        &brake("", "[sweep]\n\"tank.cargo\" = [\"sloshing\", \"sand\"]"),
        &["tank.cargo", "sand"],
    );
    bad_study(
        &brake("", "[sweep]\n\"tank.fill\" = [0.5, 1.2]"),
        &["tank.fill", "1.2"],
    );
}

#[test]
fn random_designs_are_checked_over_their_ranges() {
    bad_study(
        &brake(
            "",
            "[design]\nmethod = \"mc\"\nsamples = 10\n[design.factors]\n\"tank.fill\" = { normal = [0.5, 0.2] }",
        ),
        &["design.factors.\"tank.fill\""],
    );
    bad_study(
        &brake(
            "",
            "[design]\nmethod = \"lhs\"\nsamples = 10\n[design.factors]\n\"maneuver.radius\" = { uniform = [-10.0, 100.0] }",
        ),
        &["maneuver.radius"],
    );
    bad_study(
        &brake(
            "",
            "[design]\nmethod = \"mc\"\nsamples = 0\n[design.factors]\n\"tank.fill\" = { uniform = [0.3, 0.6] }",
        ),
        &["samples"],
    );
    bad_study(
        &brake(
            "",
            "[design]\nmethod = \"grid\"\nsamples = 10\n[design.factors]\n\"tank.fill\" = { uniform = [0.3, 0.6] }",
        ),
        &["method"],
    );
    bad_study(
        &brake(
            "",
            "[design]\nmethod = \"mc\"\nsamples = 10\n[design.factors]\n\"tank.fill\" = { uniform = [0.6, 0.3] }",
        ),
        &["tank.fill"],
    );
    bad_study(
        &brake(
            "",
            "[sweep]\n\"tank.fill\" = [0.5]\n[design]\nmethod = \"mc\"\nsamples = 10\n[design.factors]\n\"tank.fill\" = { uniform = [0.3, 0.6] }",
        ),
        &["[sweep]", "[design]"],
    );
}

#[test]
fn malformed_files_and_manoeuvres() {
    bad_study("name = \"t\"\nseed = 5\n[maneuver\nkind = ", &["TOML"]);
    bad_study("name = \"t\"\nseed = 5\n", &["maneuver"]);
    bad_study(
        "name = \"t\"\n[maneuver]\nkind = \"brake-in-turn\"\n",
        &["seed"],
    );
    bad_study(&brake("", "").replace("seed = 5", "seed = -5"), &["seed"]);
    bad_study(
        &brake("", "").replace("brake-in-turn", "slalom"),
        &["slalom"],
    );
    bad_study(
        &brake("deceleration = -1.0", ""),
        &["maneuver.deceleration"],
    );
    bad_study(&winding("speed_cov = -0.1", ""), &["maneuver.speed_cov"]);
    bad_study(
        &winding("speed_profile = { csv = \"missing.csv\" }", ""),
        &["missing.csv"],
    );
    bad_study(
        &brake("", "[output]\nlltr_threshold = 2.0"),
        &["output.lltr_threshold"],
    );
    bad_study(&brake("", "surprise = 1"), &["surprise"]);
}

#[test]
fn a_trace_too_slow_to_hold_is_refused() {
    let setup = |dir: &Path| {
        std::fs::write(
            dir.join("slow.csv"),
            "distance_m,speed_kmh\n0,0.001\n600,0.001\n",
        )
        .unwrap()
    };
    for args in [
        &["check", "{study}"][..],
        &["run", "{study}", "--quiet"][..],
    ] {
        rejected(
            Some(&winding("speed_profile = { csv = \"slow.csv\" }", "")),
            &setup,
            args,
            &["samples", "bad.toml"],
        );
    }
}

#[test]
fn a_malformed_trace_is_named() {
    let setup = |dir: &Path| {
        std::fs::write(dir.join("trace.csv"), "distance_m,speed_kmh\n0,30\nx,y\n").unwrap()
    };
    rejected(
        Some(&winding("speed_profile = { csv = \"trace.csv\" }", "")),
        &setup,
        &["check", "{study}"],
        &["trace.csv"],
    );
}

#[test]
fn slosh_model_and_section_keys_are_checked() {
    // Names that are not levels, in the [tank] table, a sweep and a random design.
    bad_study(
        &brake("", "[tank]\nslosh_model = \"pendulum\""),
        &["tank.slosh_model", "pendulum", "paper, modal"],
    );
    bad_study(
        &brake("", "[tank]\nsection = \"square\""),
        &["tank.section", "square", "ellipse"],
    );
    bad_study(
        &brake("", "[tank]\nlongitudinal_baffle = \"yes\""),
        &["longitudinal_baffle"],
    );
    bad_study(
        &brake("", "[sweep]\n\"tank.slosh_model\" = [\"paper\", \"exact\"]"),
        &["tank.slosh_model", "exact"],
    );
    bad_study(
        &brake("", "[sweep]\n\"tank.longitudinal_baffle\" = [true, 1]"),
        &["tank.longitudinal_baffle"],
    );
    bad_study(
        &brake(
            "",
            "[design]\nmethod = \"mc\"\nsamples = 4\n[design.factors]\n\"tank.section\" = { uniform = [0.0, 1.0] }",
        ),
        &["design.factors.\"tank.section\"", "levels"],
    );
    bad_study(
        &brake(
            "",
            "[design]\nmethod = \"mc\"\nsamples = 4\n[design.factors]\n\"tank.slosh_model\" = { levels = [\"modal\", \"rigid\"] }",
        ),
        &["tank.slosh_model", "rigid"],
    );
    // Compartments: whole numbers from 1.
    for n in ["0", "2.5", "-1", "1000"] {
        bad_study(
            &brake(
                "",
                &format!("[tank]\nslosh_model = \"modal\"\ncompartments = {n}"),
            ),
            &["tank.compartments", "whole number"],
        );
    }
    bad_study(
        &brake(
            "",
            "[tank]\nslosh_model = \"modal\"\n[sweep]\n\"tank.compartments\" = [1, 3, 1.5]",
        ),
        &["tank.compartments", "1.5"],
    );
    // Ellipse sizes.
    bad_study(
        &brake(
            "",
            "[tank]\nslosh_model = \"modal\"\nsection = \"ellipse\"\nwidth = -2.0",
        ),
        &["tank.width"],
    );
    bad_study(
        &brake(
            "",
            "[tank]\nslosh_model = \"modal\"\nsection = \"ellipse\"\nheight = 5.0",
        ),
        &["tank.center_height", "section height"],
    );
    // The paper's pendulum is for one circular compartment without a baffle.
    bad_study(
        &brake(
            "",
            "[tank]\nslosh_model = \"paper\"\nsection = \"ellipse\"\nwidth = 2.6\nheight = 2.0",
        ),
        &["tank.section", "modal"],
    );
    bad_study(
        &brake(
            "",
            "[tank]\nslosh_model = \"paper\"\nlongitudinal_baffle = true",
        ),
        &["tank.longitudinal_baffle", "modal"],
    );
    bad_study(
        &brake(
            "",
            "[tank]\nslosh_model = \"paper\"\n[sweep]\n\"tank.compartments\" = [1, 3]",
        ),
        &["tank.compartments", "modal"],
    );
    // The liquid overrides belong to the paper's model.
    bad_study(
        &brake(
            "",
            "[tank]\nslosh_model = \"modal\"\npendulum_length_pitch = 4.0",
        ),
        &["tank.pendulum_length_pitch", "modal"],
    );
    bad_study(
        &brake(
            "",
            "[tank]\nliquid_mass = 15000.0\n[sweep]\n\"tank.slosh_model\" = [\"paper\", \"modal\"]",
        ),
        &["tank.liquid_mass", "modal"],
    );
}

fn shipped_studies() -> Vec<(String, String)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies");
    let mut files = Vec::new();
    for dir in [root.clone(), root.join("paper")] {
        for e in std::fs::read_dir(&dir).unwrap().flatten() {
            let p = e.path();
            if p.extension().is_some_and(|x| x == "toml") {
                files.push((
                    p.display().to_string(),
                    std::fs::read_to_string(&p).unwrap(),
                ));
            }
        }
    }
    files.sort();
    files
}

/// One random edit of a study's text: a value replaced by another type or an extreme, a key
/// renamed, a line dropped or the file cut short.
#[derive(Debug, Clone)]
enum Mutation {
    Value(usize, &'static str),
    Key(usize),
    Drop(usize),
    Truncate(usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let values = prop::sample::select(vec![
        "-1",
        "0",
        "1e308",
        "-1e308",
        "nan",
        "inf",
        "\"x\"",
        "[]",
        "{}",
        "true",
        "1e-300",
        "18446744073709551615",
        "[1.0, \"a\"]",
        "{ linspace = [1.0, 0.0, 0] }",
    ]);
    prop_oneof![
        (any::<usize>(), values).prop_map(|(i, v)| Mutation::Value(i, v)),
        any::<usize>().prop_map(Mutation::Key),
        any::<usize>().prop_map(Mutation::Drop),
        any::<usize>().prop_map(Mutation::Truncate),
    ]
}

fn apply(text: &str, m: &Mutation) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let assignments: Vec<usize> = (0..lines.len())
        .filter(|&i| lines[i].contains(" = ") && !lines[i].trim_start().starts_with('#'))
        .collect();
    match *m {
        Mutation::Value(i, v) if !assignments.is_empty() => {
            let i = assignments[i % assignments.len()];
            let mut out: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
            let key = lines[i].split(" = ").next().unwrap();
            out[i] = format!("{key} = {v}");
            out.join("\n")
        }
        Mutation::Key(i) if !assignments.is_empty() => {
            let i = assignments[i % assignments.len()];
            let mut out: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
            out[i] = format!("zz_{}", lines[i].trim_start());
            out.join("\n")
        }
        Mutation::Drop(i) if !lines.is_empty() => {
            let i = i % lines.len();
            lines
                .iter()
                .enumerate()
                .filter(|(j, _)| *j != i)
                .map(|(_, l)| *l)
                .collect::<Vec<_>>()
                .join("\n")
        }
        Mutation::Truncate(i) => {
            let cut = i % (text.len() + 1);
            let mut cut = cut;
            while !text.is_char_boundary(cut) {
                cut -= 1;
            }
            text[..cut].to_owned()
        }
        _ => text.to_owned(),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn check_never_panics_on_a_mutated_shipped_study(which in any::<usize>(), m in mutation()) {
        let studies = shipped_studies();
        let (path, text) = &studies[which % studies.len()];
        let mutated = apply(text, &m);
        // Beside the original, so that relative paths (traces) resolve as they would.
        let tmp = tempfile::tempdir().unwrap();
        let file = tmp.path().join("mutated.toml");
        std::fs::write(&file, &mutated).unwrap();
        let r = slosh(tmp.path(), &["check", s(&file)]);
        prop_assert!(
            matches!(r.code, Some(0) | Some(2)),
            "{path} with {m:?}: exit {:?}\n{}\n{}", r.code, r.stdout, r.stderr
        );
        prop_assert!(!r.stderr.contains("panicked"), "{path} with {m:?}: {}", r.stderr);
        if r.code == Some(2) {
            prop_assert!(r.stderr.starts_with("error: "), "{}", r.stderr);
        }
    }
}

/// A brake in turn of `duration` s at `dt` s with `tables` appended.
fn braking(dt: f64, duration: f64, tables: &str) -> String {
    format!(
        "name = \"b\"\nseed = 1\n[tank]\nfill = 0.5\n[solver]\ndt = {dt}\n[maneuver]\n\
         kind = \"brake-in-turn\"\ninitial_speed_kmh = 30.0\ndeceleration = 3.5\nradius = 60.0\n\
         direction = \"left\"\nduration = {duration}\n{tables}\n"
    )
}

/// `check` first (it refuses without running anything), then `run`, with and without
/// `--out`: every one exits 2, names the keys, and writes nothing.
#[track_caller]
fn refused_by_check_and_run(text: &str, mentions: &[&str]) {
    let none = |_: &Path| {};
    let mut m = mentions.to_vec();
    m.push("bad.toml");
    for args in [
        &["check", "{study}"][..],
        &["run", "{study}", "--out", "{dir}/out", "--quiet"][..],
        &["run", "{study}", "--quiet"][..],
    ] {
        rejected(Some(text), &none, args, &m);
    }
}

#[test]
fn a_swept_dt_and_duration_are_budgeted_per_cell() {
    // Each level alone is within the budget; the cell (1e-5 s, 3000 s) has 3e8 samples.
    refused_by_check_and_run(
        &braking(
            0.005,
            10.0,
            "[sweep]\n\"solver.dt\" = [0.005, 1e-5]\n\"maneuver.duration\" = [10.0, 3000.0]",
        ),
        &["solver.dt", "maneuver.duration", "samples", "2e6"],
    );
    // The same in a random design: each factor at its ends is fine, not both at once.
    refused_by_check_and_run(
        &braking(
            0.005,
            10.0,
            "[design]\nmethod = \"mc\"\nsamples = 8\n[design.factors]\n\
             \"solver.dt\" = { uniform = [1e-5, 0.005] }\n\
             \"maneuver.duration\" = { uniform = [10.0, 3000.0] }",
        ),
        &["solver.dt", "maneuver.duration", "samples", "2e6"],
    );
    // RK4 sub-steps too: a swept rk4_max_step with a swept duration.
    refused_by_check_and_run(
        &braking(
            0.005,
            10.0,
            "[sweep]\n\"solver.rk4_max_step\" = [0.005, 2e-7]\n\
             \"maneuver.duration\" = [10.0, 100.0]",
        )
        .replace("dt = 0.005\n", "dt = 0.005\nscheme = \"rk4\"\n"),
        &["solver.rk4_max_step", "maneuver.duration", "RK4"],
    );
}

#[test]
fn the_dt_rule_holds_for_every_cell_and_draw() {
    // Every level alone resolves its run; the cell (1.5 s, 10 s) does not.
    refused_by_check_and_run(
        &braking(
            0.005,
            20.0,
            "[sweep]\n\"solver.dt\" = [0.005, 1.5]\n\"maneuver.duration\" = [20.0, 10.0]",
        ),
        &["solver.dt = 1.5", "10 s", "tenth", "maneuver.duration"],
    );
    refused_by_check_and_run(
        &braking(
            0.005,
            20.0,
            "[sweep]\n\"solver.dt\" = [1.5]\n\"maneuver.duration\" = [10.0]",
        ),
        &["solver.dt = 1.5", "tenth"],
    );
    // A random design: dt up to 1.9 s resolves the 20 s run, not a 5 s one.
    refused_by_check_and_run(
        &braking(
            0.005,
            20.0,
            "[design]\nmethod = \"mc\"\nsamples = 16\n[design.factors]\n\
             \"solver.dt\" = { uniform = [0.005, 1.9] }\n\
             \"maneuver.duration\" = { uniform = [5.0, 20.0] }",
        ),
        &["solver.dt", "tenth", "maneuver.duration"],
    );
    // What the rule allows still runs.
    let dir = tmp();
    let ok = write_study(
        dir.path(),
        "ok.toml",
        &braking(
            0.005,
            20.0,
            "[sweep]\n\"solver.dt\" = [0.005, 0.5]\n\"maneuver.duration\" = [20.0, 10.0]",
        ),
    );
    slosh(dir.path(), &["check", s(&ok)]).expect_code(0);
}

#[test]
fn a_circle_given_a_width_or_height_is_refused() {
    for keys in [
        "section = \"circle\"\nwidth = 2.8\nheight = 1.8",
        "section = \"circle\"\nwidth = 2.8",
        "height = 1.8",
    ] {
        bad_study(
            &brake(
                "",
                &format!("[tank]\nslosh_model = \"modal\"\nfill = 0.5\n{keys}"),
            ),
            &["tank.", "ellipse", "tank.diameter"],
        );
    }
    // A swept width of a tank that is never an ellipse.
    bad_study(
        &brake(
            "",
            "[tank]\nslosh_model = \"modal\"\n[sweep]\n\"tank.width\" = [2.4, 2.8]",
        ),
        &["tank.width", "ellipse"],
    );
    // A study that switches between the two sections keeps the ellipse's sizes.
    let dir = tmp();
    let both = write_study(
        dir.path(),
        "both.toml",
        &brake(
            "",
            "[tank]\nslosh_model = \"modal\"\nwidth = 2.6\nheight = 2.0\n\
             [sweep]\n\"tank.section\" = [\"circle\", \"ellipse\"]",
        ),
    );
    slosh(dir.path(), &["check", s(&both)]).expect_code(0);
}
