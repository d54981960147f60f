//! Analyses: sensitivity designs and `analyze`, subset studies, checked before they run.

use crate::common::*;
use crate::support::*;
use std::path::Path;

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
        "[tank]\nslosh_model = \"paper\"\n[design]\nmethod = \"subset\"\nsamples_per_level = 20\n\
         threshold = 1.5",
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

/// The shipped wheel-lift study with its `[design]` keys replaced (`key = value` lines).
fn rare_wheel_lift(keys: &[(&str, &str)]) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/rare_wheel_lift.toml");
    let mut text = std::fs::read_to_string(path).unwrap();
    for (key, value) in keys {
        let start = text.find(&format!("\n{key} = ")).unwrap() + 1;
        let end = start + text[start..].find('\n').unwrap();
        text.replace_range(start..end, &format!("{key} = {value}"));
    }
    text.replace("dir = \"results/rare-wheel-lift\"", "dir = \"out\"")
}

#[test]
fn subset_samples_per_level_are_budgeted() {
    for n in ["3000000", "1000000", "1048577"] {
        let text = rare_wheel_lift(&[("samples_per_level", n)]);
        let none = |_: &Path| {};
        for args in [
            &["check", "{study}"][..],
            &["run", "{study}", "--out", "{dir}/o", "--quiet"][..],
        ] {
            rejected(
                Some(&text),
                &none,
                args,
                &["design.samples_per_level", n, "bad.toml"],
            );
        }
    }
}

/// `rare_event.json` of a results folder.
fn rare_event(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("rare_event.json")).unwrap()).unwrap()
}

#[test]
fn a_stalled_subset_study_reports_the_probability_it_reached() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    // Stalled after level 0 (every run lifts a wheel: P(Y >= 1) = 1), and after the levels
    // have climbed to a wheel lift (the next level's runs all tie at 1).
    let at_level_0 = winding(
        "mean_speed_kmh = 30.64\nspeed_cov = 0.1249\ncorrelation_length = 50.0\n\
         v_min_fraction = 0.2\nradius_scale = 0.1",
        "[tank]\nslosh_model = \"paper\"\n[design]\nmethod = \"subset\"\nsamples_per_level = 20\n\
         threshold = 1.5",
    );
    let climbed = rare_wheel_lift(&[("threshold", "1.5"), ("samples_per_level", "100")]);
    for (name, text) in [("level0", at_level_0), ("climbed", climbed)] {
        let study = write_study(dir, &format!("{name}.toml"), &text);
        let out = dir.join(name);
        let r = slosh(dir, &["run", s(&study), "--out", s(&out), "--quiet"]);
        assert_eq!(r.code, Some(2), "{}", r.stderr);
        let v = rare_event(&out);
        assert_eq!(v["status"], "stalled", "{name}");
        let reached = v["reached"].as_f64().unwrap();
        let p = v["reached_probability"].as_f64().unwrap();
        let last = v["tail"].as_array().unwrap().last().unwrap().clone();
        assert_eq!(last["y"].as_f64(), Some(reached), "{name}");
        assert_eq!(last["probability"].as_f64(), Some(p), "{name}: {v}");
        assert!(
            r.stderr.contains(&format!("P(Y >= {reached}) = {p:.3e}")),
            "{name}: {p:.3e}: {}",
            r.stderr
        );
        if name == "level0" {
            assert_eq!(p, 1.0);
        }
    }
}

#[test]
fn gamma_is_never_below_zero() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    // One chain per level at N = 1 / p0: its correlation cannot be estimated.
    let text = rare_wheel_lift(&[("threshold", "0.3"), ("samples_per_level", "10")]);
    let study = write_study(dir, "g10.toml", &text);
    slosh(dir, &["run", s(&study), "--out", "o", "--quiet"]).expect_code(0);
    let v = rare_event(&dir.join("o"));
    let gamma: Vec<f64> = v["gamma"]
        .as_array()
        .unwrap()
        .iter()
        .map(|g| g.as_f64().unwrap())
        .collect();
    assert!(gamma.len() > 1, "{v}");
    assert!(gamma.iter().all(|g| *g >= 0.0), "{gamma:?}");
    for (level, term) in v["cov_squared_terms"]
        .as_array()
        .unwrap()
        .iter()
        .enumerate()
    {
        assert!(term.as_f64().unwrap() > 0.0, "level {level}: {v}");
    }
}

#[test]
fn a_constant_metric_has_undefined_sobol_indices() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let study = write_study(
        dir,
        "s.toml",
        &sensitivity("saltelli", "samples = 16", "[analysis]\nresamples = 50"),
    );
    let out = dir.join("res");
    slosh(dir, &["run", s(&study), "--out", s(&out), "--quiet"]).expect_code(0);
    for metric in ["lltr_max >= 0", "lltr_max >= 2"] {
        let r = slosh(dir, &["analyze", s(&out), "--metric", metric]);
        r.expect_code(0);
        assert!(r.stdout.contains("constant"), "{metric}: {}", r.stdout);
        assert!(
            !r.stdout.contains("0.0000 +- 0.0000"),
            "{metric}: {}",
            r.stdout
        );
        let df = read_parquet(&out.join("sensitivity.parquet"));
        let constant = df.column("constant").unwrap().bool().unwrap().clone();
        assert!(constant.iter().all(|c| c == Some(true)), "{metric}: {df}");
        for column in ["S1", "ST"] {
            assert!(
                f64s(&df, column).iter().all(|v| v.unwrap().is_nan()),
                "{metric}: {column}: {df}"
            );
        }
    }
    // A metric that varies is not constant; without a bootstrap no interval is printed.
    let r = slosh(dir, &["analyze", s(&out), "--resamples", "0"]);
    r.expect_code(0);
    assert!(!r.stdout.contains("NaN"), "{}", r.stdout);
    assert!(r.stdout.contains("no bootstrap"), "{}", r.stdout);
    let df = read_parquet(&out.join("sensitivity.parquet"));
    let constant = df.column("constant").unwrap().bool().unwrap().clone();
    assert!(constant.iter().all(|c| c == Some(false)), "{df}");
    // Nor for Morris.
    let morris = write_study(
        dir,
        "m.toml",
        &sensitivity("morris", "trajectories = 6", ""),
    );
    let out = dir.join("morris");
    slosh(dir, &["run", s(&morris), "--out", s(&out), "--quiet"]).expect_code(0);
    let r = slosh(dir, &["analyze", s(&out), "--resamples", "0"]);
    r.expect_code(0);
    assert!(!r.stdout.contains("NaN"), "{}", r.stdout);
    assert!(r.stdout.contains("no bootstrap"), "{}", r.stdout);
}
