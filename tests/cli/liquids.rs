//! The liquid of each plane (docs/model.md §17): the default a study gets, the keys that
//! choose it, what is refused, and `slosh liquids`.

use crate::common::*;
use crate::support::*;

/// A study that names no liquid and no slosh model runs the validated liquids, and says so in
/// `check`, the manifest and `show`; one that names the paper's model keeps its pendulum,
/// which swings farther.
#[test]
fn a_study_that_names_no_liquid_runs_the_validated_ones() {
    let dir = tmp();
    let default = write_study(
        dir.path(),
        "d.toml",
        &brake("", "[sweep]\n\"tank.fill\" = [0.3, 0.7]"),
    );
    let c = slosh(dir.path(), &["check", s(&default)]);
    c.expect_code(0);
    assert!(
        c.stdout
            .contains("liquid: roll bounded-pendulum, pitch shallow-water (modal parameters)"),
        "{}",
        c.stdout
    );
    let out = dir.path().join("d");
    slosh(
        dir.path(),
        &["run", s(&default), "--out", s(&out), "--quiet"],
    )
    .expect_code(0);
    let m = manifest(&out);
    assert_eq!(m["slosh_model"], "modal");
    assert_eq!(
        m["liquids"],
        serde_json::json!(["bounded-pendulum", "shallow-water"])
    );
    let shown = slosh(dir.path(), &["show", s(&out)]);
    shown.expect_code(0);
    assert!(
        shown.stderr.starts_with("liquid: roll bounded-pendulum"),
        "{}",
        shown.stderr
    );
    // No wheel lifts at 50 m with the validated liquids; the paper's pendulum, named, swings
    // farther (its walls-free liquid).
    let lltr = f64s(&read_runs(&out), "lltr_max");
    assert!(lltr.iter().all(|v| v.unwrap() < 1.0), "{lltr:?}");
    let paper = write_study(
        dir.path(),
        "p.toml",
        &brake("", "[tank]\nslosh_model = \"paper\"\nfill = 0.3"),
    );
    let c = slosh(dir.path(), &["check", s(&paper)]);
    assert!(
        c.stdout
            .contains("liquid: roll pendulum, pitch pendulum (paper parameters)"),
        "{}",
        c.stdout
    );
    let out = dir.path().join("p");
    slosh(dir.path(), &["run", s(&paper), "--out", s(&out), "--quiet"]).expect_code(0);
    let paper_lltr = f64s(&read_runs(&out), "lltr_max")[0].unwrap();
    assert!(
        paper_lltr > lltr[0].unwrap() + 0.01,
        "{paper_lltr} against {lltr:?}"
    );
}

/// The liquid keys, swept like any named key; the runs are the same bits on one thread as on
/// two.
#[test]
fn liquids_sweep_by_name_and_thread_counts_give_the_same_bits() {
    let dir = tmp();
    let study = write_study(
        dir.path(),
        "s.toml",
        &brake(
            "",
            "[sweep]\n\"liquid.roll\" = [\"pendulum\", \"bounded-pendulum\"]\n\
             \"liquid.pitch\" = [\"pendulum\", \"bounded-pendulum\", \"shallow-water\"]",
        ),
    );
    let out = dir.path().join("res");
    slosh(
        dir.path(),
        &[
            "run",
            s(&study),
            "--out",
            s(&out),
            "--quiet",
            "--threads",
            "2",
        ],
    )
    .expect_code(0);
    let runs = read_runs(&out);
    assert_eq!(runs.height(), 6);
    // The runs differ by their liquids.
    let mut values: Vec<f64> = f64s(&runs, "lltr_max").iter().map(|v| v.unwrap()).collect();
    values.sort_by(f64::total_cmp);
    values.dedup();
    assert!(values.len() >= 3, "{values:?}");
    // One thread gives the same bits as two.
    let again = dir.path().join("again");
    slosh(
        dir.path(),
        &[
            "run",
            s(&study),
            "--out",
            s(&again),
            "--quiet",
            "--threads",
            "1",
        ],
    )
    .expect_code(0);
    assert!(read_runs(&out).equals_missing(&read_runs(&again)));
}

/// What the liquids refuse, each naming the key: shallow water in roll, a scheme that steps
/// only the linear pendulums, an unknown liquid, a liquid in a steady state, a fractional
/// cell count.
#[test]
fn liquid_keys_that_cannot_run_are_refused() {
    bad_study(
        &brake("", "[liquid]\nroll = \"shallow-water\""),
        &["liquid.roll", "shallow-water", "bounded-pendulum"],
    );
    bad_study(
        &brake("", "[liquid]\npitch = \"water\""),
        &["liquid.pitch", "water", "shallow-water"],
    );
    bad_study(
        &brake(
            "",
            "[solver]\nscheme = \"rk4\"\n[liquid]\nroll = \"bounded-pendulum\"",
        ),
        &["solver.scheme", "rk4", "liquid.roll"],
    );
    bad_study(
        &brake("", "[solver]\nshallow_cells = 10.5"),
        &["solver.shallow_cells", "whole number"],
    );
    bad_study(
        "name = \"s\"\nseed = 1\n[maneuver]\nkind = \"steady-state\"\ndeceleration = 1.0\n\
         [liquid]\nroll = \"bounded-pendulum\"\n",
        &["liquid.roll", "steady state"],
    );
}

/// `slosh liquids` on the shipped studies: the default liquids' peak LLTR falls with the
/// radius at every fill and lifts no wheel; the paper's pendulum reads LLTR 1 in most cells.
#[test]
fn the_liquids_report_answers_with_the_radius() {
    let dir = tmp();
    let studies = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("studies");
    let out = dir.path().join("report");
    let r = slosh(
        dir.path(),
        &[
            "liquids",
            "--out",
            s(&out),
            "--studies",
            s(&studies),
            "--brake-runs",
            "64",
        ],
    );
    r.expect_code(0);
    let report = std::fs::read_to_string(out.join("REPORT.md")).unwrap();
    let default_section = report
        .split("### Sloshing cargo, the paper's")
        .next()
        .unwrap();
    for m in [
        "0 of 63 cells at LLTR 1; 0 with an axle unloaded",
        "The peak LLTR falls with the radius at every fill.",
    ] {
        assert!(default_section.contains(m), "{m}: {report}");
    }
    assert!(report.contains("| the paper's linear pendulum |"));
    assert!(out.join("radius.png").is_file());
    // Bad options exit 2 and write nothing.
    let none = dir.path().join("none");
    let r = slosh(
        dir.path(),
        &["liquids", "--out", s(&none), "--threads", "0"],
    );
    r.expect_code(2);
    assert!(!none.exists());
}
