//! Study files' messages: a file read with a size limit, the key and value the user wrote
//! quoted back, tiny and subnormal parameters refused by their key, and the keys every cell
//! is given.

use crate::common::*;
use crate::support::*;
use std::path::Path;

#[test]
fn the_study_file_is_read_with_a_size_limit() {
    // A regular file past the limit (valid TOML: comments only).
    let big = |d: &Path| {
        let line = format!("# {}\n", "x".repeat(1022));
        std::fs::write(d.join("bad.toml"), line.repeat(17 * 1024)).unwrap();
    };
    rejected(None, &big, &["check", "{study}"], &["16 MiB", "bad.toml"]);
    // An endless device is cut at the limit, not read until memory runs out.
    let none = |_: &Path| {};
    let t0 = std::time::Instant::now();
    rejected(
        None,
        &none,
        &["check", "/dev/zero"],
        &["16 MiB", "/dev/zero"],
    );
    // So is a speed trace that never ends.
    rejected(
        Some(&winding("speed_profile = { csv = \"/dev/zero\" }", "")),
        &none,
        &["check", "{study}"],
        &["maneuver.speed_profile.csv", "/dev/zero", "256 MiB"],
    );
    assert!(t0.elapsed() < std::time::Duration::from_secs(30));
}

#[test]
fn messages_quote_the_key_and_value_the_user_wrote() {
    // A section or a baffle the paper's model does not take: the name, not a size.
    for (tables, quoted, wrong) in [
        (
            "[tank]\nslosh_model = \"paper\"\nsection = \"ellipse\"\nwidth = 2.8\nheight = 1.8",
            "tank.section = \"ellipse\"",
            "2.8",
        ),
        (
            "[tank]\nslosh_model = \"paper\"\nlongitudinal_baffle = true",
            "tank.longitudinal_baffle = true",
            "longitudinal_baffle = 1",
        ),
        (
            "[tank]\nslosh_model = \"paper\"\n[design]\nmethod = \"mc\"\nsamples = 4\n\
             [design.factors]\n\"tank.section\" = { levels = [\"circle\", \"ellipse\"] }",
            "\"ellipse\"",
            "2.4",
        ),
    ] {
        let text = brake("", tables);
        bad_study(&text, &[quoted, "modal"]);
        let dir = tmp();
        let study = write_study(dir.path(), "s.toml", &text);
        let r = slosh(dir.path(), &["check", s(&study)]);
        r.expect_code(2);
        assert!(!r.stderr.contains(wrong), "{tables}: {}", r.stderr);
    }
    // Morris has no samples or scrambles.
    let morris = brake(
        "",
        "[design]\nmethod = \"morris\"\ntrajectories = 1000000000\n[design.factors]\n\
         \"tank.fill\" = { uniform = [0.3, 0.9] }\n\
         \"maneuver.radius\" = { uniform = [40.0, 100.0] }\n\
         \"maneuver.deceleration\" = { uniform = [2.0, 4.0] }",
    );
    // Four billion runs: `run` refuses the memory of their analysis, naming the key to
    // change; `check` warns that it will.
    let none = |_: &Path| {};
    rejected(
        Some(&morris),
        &none,
        &["run", "{study}", "--quiet"],
        &["bad.toml", "GB of memory", "design.trajectories"],
    );
    let dir = tmp();
    let study = write_study(dir.path(), "m.toml", &morris);
    let r = slosh(dir.path(), &["run", s(&study), "--quiet"]);
    r.expect_code(2);
    assert!(
        !r.stderr.contains("design.samples") && !r.stderr.contains("scrambles"),
        "{}",
        r.stderr
    );
    let r = slosh(dir.path(), &["check", s(&study)]);
    r.expect_code(0);
    assert!(
        r.stdout.contains("= 4000000000 runs") && r.stdout.contains("slosh run refuses it"),
        "{}",
        r.stdout
    );
    // A degenerate ellipse: the height is at fault, at the user's fill.
    let flat = brake(
        "",
        "[tank]\nslosh_model = \"modal\"\nsection = \"ellipse\"\nheight = 1e-6\nfill = 0.5",
    );
    bad_study(&flat, &["tank.height"]);
    let study = write_study(dir.path(), "flat.toml", &flat);
    let r = slosh(dir.path(), &["check", s(&study)]);
    r.expect_code(2);
    assert!(!r.stderr.contains("0.98978"), "{}", r.stderr);
}

#[test]
fn tiny_and_subnormal_parameters_are_refused_by_their_key() {
    for (table, key) in [
        ("[tank]\nfill = 1e-100", "tank.fill = 1e-100"),
        ("[tank]\nfill = 1e-320", "tank.fill"),
        ("[tank]\nlength = 1e-200", "tank.length = 1e-200"),
        ("[tank]\ndensity = 5e-324", "tank.density"),
        (
            "[tank]\nslosh_damping_ratio = 1e-30",
            "tank.slosh_damping_ratio",
        ),
        ("[vehicle]\nchassis_mass = 1e-300", "vehicle.chassis_mass"),
        ("[vehicle]\nroll_damping = 1e-310", "vehicle.roll_damping"),
    ] {
        bad_study(&brake("", table), &[key, "at least 1e-12"]);
    }
    // A manoeuvre's numbers too, both ways.
    for (extra, key) in [
        ("deceleration = 1e-300", "maneuver.deceleration = 1e-300"),
        ("initial_speed_kmh = 5e-324", "maneuver.initial_speed_kmh"),
        ("lead_in = 1e300", "maneuver.lead_in = 1e300"),
    ] {
        bad_study(&brake(extra, ""), &[key, "1e-12 to 1e12"]);
    }
    bad_study(
        &brake("", "[sweep]\n\"maneuver.radius\" = [50.0, 1e-300]"),
        &["maneuver.radius", "1e-12 to 1e12"],
    );
    // And in a sweep and a table of points, by the level or the row.
    bad_study(
        &brake("", "[sweep]\n\"tank.fill\" = [0.5, 1e-60]"),
        &["sweep.\"tank.fill\" = ", "at least 1e-12"],
    );
    for (table, mentions) in [
        (
            "tank.length\n1e-200\n",
            &["X.csv: row 1", "tank.length"][..],
        ),
        (
            "tank.density\n5e-324\n",
            &["X.csv: row 1", "tank.density"][..],
        ),
        (
            "tank.fill\n0.5\n1e-100\n",
            &["X.csv: row 2", "tank.fill"][..],
        ),
    ] {
        rejected(
            Some(&brake("", "")),
            &move |d: &Path| std::fs::write(d.join("X.csv"), table).unwrap(),
            &["evaluate", "{study}", "--points", "X.csv", "--out", "-"],
            mentions,
        );
    }
    // The smallest magnitude accepted still runs.
    let d = tmp();
    let study = write_study(d.path(), "ok.toml", &brake("", "[tank]\nfill = 1e-12"));
    slosh(d.path(), &["check", s(&study)]).expect_code(0);
}

#[test]
fn a_key_that_every_cell_is_given_need_not_be_in_the_base() {
    let d = tmp();
    let sweep_only = "name = \"sweep-only\"\nseed = 1\n[maneuver]\nkind = \"brake-in-turn\"\n\
                      [sweep]\n\"maneuver.radius\" = [30.0, 60.0]\n";
    let study = write_study(d.path(), "r.toml", sweep_only);
    slosh(d.path(), &["check", s(&study)]).expect_code(0);
    let out = d.path().join("R");
    slosh(d.path(), &["run", s(&study), "--out", s(&out), "--quiet"]).expect_code(0);
    // The same runs as with a base radius the sweep replaces.
    let with_base = write_study(
        d.path(),
        "b.toml",
        &sweep_only.replace("brake-in-turn\"\n", "brake-in-turn\"\nradius = 45.0\n"),
    );
    let out_b = d.path().join("B");
    slosh(
        d.path(),
        &["run", s(&with_base), "--out", s(&out_b), "--quiet"],
    )
    .expect_code(0);
    assert_eq!(
        f64s(&read_runs(&out), "lltr_max"),
        f64s(&read_runs(&out_b), "lltr_max")
    );
    // A points table that gives it, too.
    std::fs::write(d.path().join("P.csv"), "maneuver.radius\n40\n").unwrap();
    let points = write_study(
        d.path(),
        "p.toml",
        "name = \"p\"\nseed = 1\n[maneuver]\nkind = \"brake-in-turn\"\n[design]\n\
         method = \"points\"\nfile = \"P.csv\"\n",
    );
    slosh(d.path(), &["check", s(&points)]).expect_code(0);
    // A key that neither the base nor the design gives is still missing.
    bad_study(
        "name = \"t\"\nseed = 1\n[maneuver]\nkind = \"brake-in-turn\"\n\
         [sweep]\n\"tank.fill\" = [0.3, 0.6]\n",
        &["maneuver.radius is missing"],
    );
}

#[test]
fn a_diameter_out_of_range_is_refused_whatever_the_section() {
    // An ellipse given both its sizes does not use the diameter, but a sweep of the section
    // may, and a bad value is the user's to fix.
    for diameter in ["-1.0", "0.0", "1e300"] {
        bad_study(
            &brake(
                "",
                &format!(
                    "[tank]\nslosh_model = \"modal\"\nsection = \"ellipse\"\nwidth = 2.6\n\
                     height = 2.0\ndiameter = {diameter}"
                ),
            ),
            &["tank.diameter", "expected a finite number > 0"],
        );
    }
}
