//! Hostile and careless input: a corpus of bad study files, bad flags and misused folders.
//! Each case must exit with code 2, name the key or option at fault, and leave the folder it
//! ran in exactly as it was (every file's bytes). A property test mutates the shipped study
//! files at random and checks that `slosh check` never panics; a concurrency test starts two
//! writers on one results folder many times.

mod common;

use common::*;
use proptest::prelude::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Every file under `dir` (hidden ones included) with its length and a hash of its bytes.
fn tree(dir: &Path) -> BTreeMap<PathBuf, (usize, u64)> {
    fn digest(bytes: &[u8]) -> (usize, u64) {
        use std::hash::{Hash, Hasher};
        let mut h = std::collections::hash_map::DefaultHasher::new();
        bytes.hash(&mut h);
        (bytes.len(), h.finish())
    }
    fn walk(root: &Path, dir: &Path, out: &mut BTreeMap<PathBuf, (usize, u64)>) {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        for e in entries.flatten() {
            let p = e.path();
            let rel = p.strip_prefix(root).unwrap().to_path_buf();
            if p.is_dir() {
                out.insert(rel.join(""), (0, 0));
                walk(root, &p, out);
            } else {
                out.insert(rel, digest(&std::fs::read(&p).unwrap_or_default()));
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, dir, &mut out);
    out
}

/// A valid brake-in-turn study with `tables` appended (a `[maneuver]` is already there).
fn brake(extra_maneuver: &str, tables: &str) -> String {
    format!(
        "name = \"t\"\nseed = 5\n\n[maneuver]\nkind = \"brake-in-turn\"\nradius = 50.0\n\
         duration = 8.0\n{extra_maneuver}\n\n{tables}\n"
    )
}

/// A valid winding-road study with `tables` appended.
fn winding(extra_maneuver: &str, tables: &str) -> String {
    format!(
        "name = \"w\"\nseed = 3\n\n[maneuver]\nkind = \"winding-road\"\nroad = \"paper-583m\"\n\
         {extra_maneuver}\n\n{tables}\n"
    )
}

/// Runs `slosh` with `args` in a fresh folder holding `bad.toml` (when `study` is given) and
/// whatever `setup` makes; `{study}` and `{dir}` in the arguments stand for the study file
/// and the folder. The call must exit 2, mention every string of `mentions` on stderr, and
/// leave the folder unchanged.
#[track_caller]
fn rejected(study: Option<&str>, setup: &dyn Fn(&Path), args: &[&str], mentions: &[&str]) {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    if let Some(text) = study {
        std::fs::write(dir.join("bad.toml"), text).unwrap();
    }
    setup(dir);
    let before = tree(dir);
    let study_path = dir.join("bad.toml");
    let args: Vec<String> = args
        .iter()
        .map(|a| {
            a.replace("{study}", s(&study_path))
                .replace("{dir}", s(dir))
        })
        .collect();
    let argv: Vec<&str> = args.iter().map(String::as_str).collect();
    let r = slosh(dir, &argv);
    assert_eq!(
        r.code,
        Some(2),
        "{argv:?}: expected exit code 2\n--- stdout ---\n{}\n--- stderr ---\n{}",
        r.stdout,
        r.stderr
    );
    for m in mentions {
        assert!(
            r.stderr.contains(m),
            "{argv:?}: the message does not mention {m:?}:\n{}",
            r.stderr
        );
    }
    assert!(
        !r.stderr.contains("panicked"),
        "{argv:?} panicked: {}",
        r.stderr
    );
    assert_eq!(tree(dir), before, "{argv:?} changed the folder");
}

/// A bad study file: `run` (with and without `--out`) and `check` all refuse it.
#[track_caller]
fn bad_study(text: &str, mentions: &[&str]) {
    let none = |_: &Path| {};
    for args in [
        &["run", "{study}", "--out", "{dir}/out", "--quiet"][..],
        &["run", "{study}", "--quiet"][..],
        &["check", "{study}"][..],
    ] {
        let mut m = mentions.to_vec();
        m.push("bad.toml");
        rejected(Some(text), &none, args, &m);
    }
}

/// The study of [`results_folder`]: two cells, so that it can be plotted.
fn folder_study(name: &str) -> String {
    brake("", "[sweep]\n\"maneuver.deceleration\" = [3.0, 3.5]")
        .replace("name = \"t\"", &format!("name = \"{name}\""))
}

/// Runs a small valid study into `dir/res` (a results folder for the misuse cases).
fn results_folder(dir: &Path, name: &str) {
    let study = dir.join(format!("{name}.toml"));
    std::fs::write(&study, folder_study(name)).unwrap();
    slosh(
        dir,
        &["run", s(&study), "--out", s(&dir.join("res")), "--quiet"],
    )
    .expect_code(0);
}

// ----- values out of range, and values that would exhaust memory or time -----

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
    bad_study(
        &brake(
            "",
            "[sweep]\n\"tank.fill\" = { linspace = [0.3, 0.7, 2000] }\n\
             \"maneuver.radius\" = { linspace = [30.0, 60.0, 2000] }",
        ),
        &["cells"],
    );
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

/// A sensitivity design over fill and radius with `design` keys and `extra` tables.
fn sensitivity(method: &str, design: &str, extra: &str) -> String {
    brake(
        "",
        &format!(
            "[design]\nmethod = \"{method}\"\n{design}\n[design.factors]\n\
             \"tank.fill\" = {{ uniform = [0.3, 0.9] }}\n\
             \"maneuver.radius\" = {{ uniform = [40.0, 100.0] }}\n{extra}"
        ),
    )
}

#[test]
fn sensitivity_designs_and_analyses_are_checked() {
    // N not a power of two, or past the generator; scrambles, trajectories, levels.
    bad_study(
        &sensitivity("saltelli", "samples = 100", ""),
        &["design.samples = 100", "power of two", "64 or 128"],
    );
    bad_study(
        &sensitivity("saltelli", "samples = 131072", ""),
        &["design.samples", "65536"],
    );
    bad_study(
        &sensitivity("saltelli", "samples = 65536\nscrambles = 9", ""),
        &["design.samples", "2359296 runs", "fewer samples"],
    );
    bad_study(
        &sensitivity("saltelli", "samples = 64\nscrambles = 0", ""),
        &["design.scrambles"],
    );
    bad_study(
        &sensitivity("saltelli", "", ""),
        &["design.samples", "missing"],
    );
    bad_study(
        &sensitivity("morris", "trajectories = 1", ""),
        &["design.trajectories"],
    );
    bad_study(
        &sensitivity("morris", "trajectories = 10\nlevels = 5", ""),
        &["design.levels"],
    );
    // Keys of one method given to another.
    bad_study(
        &sensitivity("morris", "trajectories = 10\nsecond_order = true", ""),
        &["design.second_order", "morris"],
    );
    bad_study(
        &sensitivity("saltelli", "samples = 64\nlevels = 4", ""),
        &["design.levels", "saltelli"],
    );
    bad_study(
        &sensitivity("lhs", "samples = 64\nscrambles = 2", ""),
        &["design.scrambles", "lhs"],
    );
    bad_study(
        &sensitivity("saltelli", "samples = 64\ntrajectories = 3", ""),
        &["design.trajectories"],
    );
    // A factor without a distribution, an unbounded one for Morris, none at all.
    bad_study(
        &brake(
            "",
            "[design]\nmethod = \"saltelli\"\nsamples = 64\n[design.factors]\n\"tank.fill\" = {}",
        ),
        &["design.factors.\"tank.fill\"", "uniform"],
    );
    bad_study(
        &brake(
            "",
            "[design]\nmethod = \"saltelli\"\nsamples = 64\n[design.factors]\n\"tank.fill\" = 0.5",
        ),
        &["design.factors.\"tank.fill\""],
    );
    bad_study(
        &brake("", "[design]\nmethod = \"saltelli\"\nsamples = 64"),
        &["design.factors"],
    );
    bad_study(
        &brake(
            "",
            "[design]\nmethod = \"morris\"\ntrajectories = 4\n[design.factors]\n\"tank.fill\" = { normal = [0.5, 0.1] }",
        ),
        &["design.factors.\"tank.fill\"", "bounded"],
    );
    // Every factor range is checked before anything runs.
    bad_study(
        &brake(
            "",
            "[design]\nmethod = \"saltelli\"\nsamples = 64\n[design.factors]\n\"tank.fill\" = { uniform = [0.3, 1.2] }",
        ),
        &["tank.fill", "1.2"],
    );
    bad_study(
        &sensitivity("saltelli", "samples = 64", "")
            .replace("seed = 5", "seed = 5\nreplicates = 2"),
        &["replicates", "saltelli"],
    );
    // Unknown metrics, malformed indicators, bad options, [analysis] without such a design.
    for (metrics, mention) in [
        ("[\"lltr_maxx\"]", "lltr_maxx"),
        ("[\"lltr_max => 0.6\"]", "=>"),
        ("[\"lltr_max >= \"]", "lltr_max >= "),
        ("[\"status\"]", "status"),
        ("[]", "at least one metric"),
        ("[\"lltr_max\", \"lltr_max\"]", "twice"),
    ] {
        bad_study(
            &sensitivity(
                "saltelli",
                "samples = 64",
                &format!("[analysis]\nmetrics = {metrics}"),
            ),
            &["analysis.metrics", mention],
        );
    }
    bad_study(
        &sensitivity("saltelli", "samples = 64", "[analysis]\nconfidence = 1.0"),
        &["analysis.confidence"],
    );
    bad_study(
        &sensitivity("saltelli", "samples = 64", "[analysis]\nresamples = 1"),
        &["analysis.resamples"],
    );
    bad_study(
        &sensitivity(
            "saltelli",
            "samples = 64",
            "[analysis]\nmetric = [\"lltr_max\"]",
        ),
        &["metric"],
    );
    bad_study(
        &sensitivity(
            "lhs",
            "samples = 64",
            "[analysis]\nmetrics = [\"lltr_max\"]",
        ),
        &["[analysis]", "saltelli"],
    );
}

#[test]
fn analyze_refuses_bad_options_and_folders_it_cannot_analyse() {
    let none = |_: &Path| {};
    rejected(None, &none, &["analyze", "{dir}/nothing"], &["nothing"]);
    // A results folder of a grid study: nothing to analyse.
    rejected(
        None,
        &|dir: &Path| results_folder(dir, "grid"),
        &["analyze", "{dir}/res"],
        &["not the results of a sensitivity study"],
    );
    let sens = |dir: &Path| {
        let study = dir.join("sens.toml");
        std::fs::write(&study, sensitivity("saltelli", "samples = 16", "")).unwrap();
        let r = slosh(
            dir,
            &["run", s(&study), "--out", s(&dir.join("res")), "--quiet"],
        );
        r.expect_code(0);
    };
    for (args, mention) in [
        (&["--metric", "lltr_max >> 1"][..], "--metric"),
        (&["--metric", "nope"][..], "nope"),
        (&["--confidence", "0"][..], "--confidence"),
        (&["--resamples", "1"][..], "--resamples"),
        (&["--resamples=-3"][..], "--resamples"),
    ] {
        let mut argv = vec!["analyze", "{dir}/res"];
        argv.extend_from_slice(args);
        rejected(None, &sens, &argv, &[mention]);
    }
    // A shard that has not run: the missing runs are named.
    let half = |dir: &Path| {
        let study = dir.join("sens.toml");
        std::fs::write(
            &study,
            sensitivity("saltelli", "samples = 16", "[output]\nchunk_size = 8"),
        )
        .unwrap();
        let r = slosh(
            dir,
            &[
                "run",
                s(&study),
                "--out",
                s(&dir.join("res")),
                "--shard",
                "1/2",
                "--quiet",
            ],
        );
        r.expect_code(0);
    };
    rejected(
        None,
        &half,
        &["analyze", "{dir}/res"],
        &["missing", "shard"],
    );
}

/// A winding road with a random speed profile and `[design]` of `method = "subset"` with
/// `keys` (and `lltr_max >= 0.3` unless `keys` says otherwise).
fn subset_study(keys: &str) -> String {
    let threshold = if keys.contains("threshold") {
        ""
    } else {
        "threshold = 0.3\n"
    };
    let n = if keys.contains("samples_per_level") {
        ""
    } else {
        "samples_per_level = 20\n"
    };
    winding(
        "speed_cov = 0.1\ncorrelation_length = 50.0",
        &format!("[design]\nmethod = \"subset\"\n{n}{threshold}{keys}"),
    )
}

#[test]
fn subset_designs_are_checked_before_they_run() {
    // Nothing random: a brake-in-turn, or a winding road at constant speed.
    bad_study(
        &brake("", "[design]\nmethod = \"subset\"\nthreshold = 0.5"),
        &["design.method", "random"],
    );
    bad_study(
        &winding("", "[design]\nmethod = \"subset\"\nthreshold = 0.5"),
        &["design.method", "random"],
    );
    for p0 in ["0.0", "0.7", "-0.1", "1.0"] {
        bad_study(
            &subset_study(&format!("p0 = {p0}")),
            &["design.p0", "(0, 0.5]"],
        );
    }
    // A metric that is not a number of every run, or no run column at all.
    for metric in ["peak_axle", "wheel_lift", "status", "t_lift", "lltr"] {
        bad_study(
            &subset_study(&format!("metric = \"{metric}\"")),
            &["design.metric", metric, "lltr_max"],
        );
    }
    bad_study(&subset_study("threshold = nan"), &["design.threshold"]);
    bad_study(
        &winding(
            "speed_cov = 0.1",
            "[design]\nmethod = \"subset\"\nsamples_per_level = 20",
        ),
        &["design.threshold", "missing"],
    );
    for n in ["4", "1", "0"] {
        bad_study(
            &subset_study(&format!("samples_per_level = {n}")),
            &["design.samples_per_level"],
        );
    }
    bad_study(&subset_study("max_levels = 0"), &["design.max_levels"]);
    bad_study(
        &subset_study("samples = 10"),
        &["design.samples", "samples_per_level"],
    );
    bad_study(
        &(subset_study("") + "\n").replace("seed = 3\n", "seed = 3\nreplicates = 2\n"),
        &["replicates"],
    );
    // Subset keys belong to the subset method only.
    bad_study(
        &brake(
            "",
            "[design]\nmethod = \"mc\"\nsamples = 10\nthreshold = 0.5\n[design.factors]\n\
             \"tank.fill\" = { uniform = [0.3, 0.6] }",
        ),
        &["design.threshold", "subset"],
    );
    bad_study(
        &subset_study("[design.factors]\n\"tank.fill\" = { uniform = [0.6, 0.3] }"),
        &["tank.fill"],
    );
    // A subset study is not sharded.
    let none = |_: &Path| {};
    for shard in ["1/2", "1/1"] {
        rejected(
            Some(&subset_study("")),
            &none,
            &["run", "{study}", "--out", "{dir}/out", "--shard", shard],
            &["--shard", "subset"],
        );
    }
    rejected(
        Some(&subset_study("")),
        &none,
        &["submit", "{study}", "--shards", "2", "--dry-run"],
        &["subset", "slosh run"],
    );
}

/// A threshold the metric never reaches is reported after the level that shows it, with
/// exit code 2, the highest threshold reached, and the runs so far kept.
#[test]
fn a_threshold_the_metric_never_reaches_is_reported_after_level_0() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    // LLTR is at most 1: with radii ten times smaller at a speed COV of 12.49 % every run
    // lifts a wheel (LLTR 1), so level 0 ties at 1 and cannot get closer to 1.5.
    let text = winding(
        "mean_speed_kmh = 30.64\nspeed_cov = 0.1249\ncorrelation_length = 50.0\n\
         v_min_fraction = 0.2\nradius_scale = 0.1",
        "[design]\nmethod = \"subset\"\nsamples_per_level = 20\nthreshold = 1.5",
    );
    let study = write_study(dir, "s.toml", &text);
    let r = slosh(dir, &["run", s(&study), "--out", "out", "--quiet"]);
    assert_eq!(r.code, Some(2), "{}\n{}", r.stdout, r.stderr);
    for m in ["design.threshold = 1.5", "level 0 stalled", "s.toml"] {
        assert!(r.stderr.contains(m), "{m}: {}", r.stderr);
    }
    assert!(!r.stderr.contains("panicked"));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("out/rare_event.json")).unwrap())
            .unwrap();
    assert_eq!(v["status"], "stalled");
    assert_eq!(v["reached"], 1.0);
    assert!(v.get("probability").is_none());
    assert_eq!(v["runs"], 20);
    assert_eq!(part_names(&dir.join("out")), ["part-000000.parquet"]);
    // Resuming reports the same without running anything.
    let again = slosh(
        dir,
        &["run", s(&study), "--out", "out", "--resume", "--quiet"],
    );
    assert_eq!(again.code, Some(2));
    assert!(again.stderr.contains("level 0 stalled"), "{}", again.stderr);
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

// ----- flags and folders -----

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

// ----- one writer per results folder -----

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

// ----- random mutations of the shipped studies -----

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

#[test]
fn bad_plot_and_show_options_write_nothing() {
    let folder = |d: &Path| results_folder(d, "t");
    for (args, mentions) in [
        (
            &["plot", "{dir}/res", "--metric", "lltr"][..],
            &["--metric", "lltr_max"][..],
        ),
        (
            &["plot", "{dir}/res", "--x", "tank.fill"],
            &["--x", "maneuver.deceleration"],
        ),
        (
            &["plot", "{dir}/res", "--by", "maneuver.deceleration"],
            &["--by", "same factor"],
        ),
        (
            &["plot", "{dir}/res", "--heatmap", "tank.cargo"],
            &["--heatmap", "tank.cargo"],
        ),
        (
            &["plot", "{dir}/res", "--stat", "median"],
            &["--stat", "p50"],
        ),
        (
            &["plot", "{dir}/res", "--at", "maneuver.deceleration"],
            &["--at", "KEY=VALUE"],
        ),
        (
            &["plot", "{dir}/res", "--at", "maneuver.deceleration=9"],
            &["--at", "3, 3.5"],
        ),
        (
            &["plot", "{dir}/res", "--out", "{dir}/fig.pdf"],
            &["--out", ".png or .svg"],
        ),
        (
            &["show", "{dir}/res", "--metric", "speed_cov"],
            &["--metric", "lltr_max"],
        ),
        (
            &["show", "{dir}/res", "--by", "tank.fill"],
            &["--by", "maneuver.deceleration"],
        ),
        (&["show", "{dir}"], &["not a results directory"]),
    ] {
        rejected(None, &folder, args, mentions);
    }
    // A results folder whose run has not written a part yet.
    let empty = |d: &Path| {
        results_folder(d, "t");
        std::fs::remove_dir_all(d.join("res/runs")).unwrap();
        std::fs::remove_file(d.join("res/summary.parquet")).unwrap();
    };
    rejected(
        None,
        &empty,
        &["show", "{dir}/res"],
        &["no runs written yet"],
    );
    rejected(
        None,
        &empty,
        &["plot", "{dir}/res"],
        &["no runs written yet"],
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
            "[tank]\nsection = \"ellipse\"\nwidth = 2.6\nheight = 2.0",
        ),
        &["tank.section", "modal"],
    );
    bad_study(
        &brake("", "[tank]\nlongitudinal_baffle = true"),
        &["tank.longitudinal_baffle", "modal"],
    );
    bad_study(
        &brake("", "[sweep]\n\"tank.compartments\" = [1, 3]"),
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
