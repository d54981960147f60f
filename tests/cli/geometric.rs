//! The geometric liquid through the command line: `slosh liquid`, `slosh pendulum --model
//! geometric`, a fill per compartment in studies, and steady-state studies of the exact
//! static rollover threshold.

use crate::common::*;
use crate::support::*;
use std::path::Path;

fn json(r: &Outcome) -> serde_json::Value {
    r.expect_code(0);
    serde_json::from_str(&r.stdout).unwrap_or_else(|e| panic!("{e}: {}", r.stdout))
}

#[test]
fn liquid_reports_each_compartment_and_the_walls_its_surface_meets() {
    let d = tmp();
    let r = slosh(
        d.path(),
        &[
            "liquid",
            "--diameter",
            "2.4",
            "--length",
            "6.6",
            "--compartments",
            "3",
            "--fills",
            "0.8,0.5,0",
            "--alpha",
            "0",
            "--beta",
            "0.6",
            "--json",
        ],
    );
    let v = json(&r);
    let c = v["compartments"].as_array().unwrap();
    assert_eq!(c.len(), 3);
    for (i, fill) in [0.8, 0.5, 0.0].iter().enumerate() {
        assert_eq!(c[i]["index"], i + 1);
        assert_eq!(c[i]["fill"].as_f64().unwrap(), *fill);
        assert_eq!(c[i]["cg"].as_array().unwrap().len(), 3);
    }
    // A 2.2 m compartment: the liquid's mass is its share of the section's area.
    let area = std::f64::consts::PI * 1.2 * 1.2;
    let mass = c[0]["liquid_mass"].as_f64().unwrap();
    assert!((mass - 1000.0 * 0.8 * area * 2.2).abs() < 1e-6 * mass);
    assert_eq!(c[2]["liquid_mass"].as_f64().unwrap(), 0.0);
    // Tilted 0.6 rad along a 2.2 m compartment, the half-full surface rises 1.5 m from end
    // to end: it crosses both ends.
    let meets: Vec<&str> = c[1]["surface_meets"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w.as_str().unwrap())
        .collect();
    assert!(
        meets.contains(&"front end") && meets.contains(&"rear end"),
        "{meets:?}"
    );
    // The half-full single compartment of 6.6 m at the same tilt: roof and a dry bottom.
    let r = slosh(
        d.path(),
        &[
            "liquid",
            "--diameter",
            "2.4",
            "--length",
            "6.6",
            "--fill",
            "0.5",
            "--alpha",
            "0",
            "--beta",
            "0.6",
            "--json",
        ],
    );
    let v = json(&r);
    let meets = v["compartments"][0]["surface_meets"].to_string();
    assert!(
        meets.contains("roof") && meets.contains("dry bottom"),
        "{meets}"
    );
    assert!(v["compartments"][0]["cg"][0].as_f64().unwrap() > 1.0);
}

#[test]
fn liquid_draws_the_section_and_the_side_view() {
    let d = tmp();
    let png = d.path().join("liquid.png");
    let r = slosh(
        d.path(),
        &[
            "liquid",
            "--section",
            "rectangle",
            "--width",
            "2.4",
            "--height",
            "2.0",
            "--length",
            "6.6",
            "--fill",
            "0.5",
            "--alpha",
            "0.2",
            "--beta",
            "0.3",
            "--plot",
            s(&png),
        ],
    );
    r.expect_code(0);
    assert!(is_png(&png));
    // An existing figure is replaced only with --force.
    let again = slosh(
        d.path(),
        &[
            "liquid",
            "--diameter",
            "2.4",
            "--length",
            "6.6",
            "--fill",
            "0.5",
            "--alpha",
            "0",
            "--beta",
            "0",
            "--plot",
            s(&png),
        ],
    );
    again.expect_code(2);
}

#[test]
fn bad_liquid_input_is_named_and_writes_nothing() {
    let base = ["liquid", "--length", "6.6"];
    let cases: &[(&[&str], &str)] = &[
        (
            &[
                "--diameter",
                "2.4",
                "--fill",
                "1.0",
                "--alpha",
                "0",
                "--beta",
                "0",
            ],
            "--fill 1",
        ),
        (
            &[
                "--diameter",
                "2.4",
                "--fill",
                "-0.1",
                "--alpha",
                "0",
                "--beta",
                "0",
            ],
            "--fill -0.1",
        ),
        (
            &[
                "--diameter",
                "2.4",
                "--fill",
                "NaN",
                "--alpha",
                "0",
                "--beta",
                "0",
            ],
            "--fill NaN",
        ),
        (
            &[
                "--diameter",
                "2.4",
                "--compartments",
                "3",
                "--fills",
                "0.5,0.5",
                "--alpha",
                "0",
                "--beta",
                "0",
            ],
            "--fills 0.5,0.5",
        ),
        (
            &[
                "--diameter",
                "2.4",
                "--fill",
                "0.5",
                "--alpha",
                "1.5",
                "--beta",
                "0",
            ],
            "--alpha 1.5",
        ),
        (
            &[
                "--diameter",
                "2.4",
                "--fill",
                "0.5",
                "--alpha",
                "0",
                "--beta",
                "inf",
            ],
            "--beta inf",
        ),
        (
            &[
                "--diameter",
                "0",
                "--fill",
                "0.5",
                "--alpha",
                "0",
                "--beta",
                "0",
            ],
            "--diameter 0",
        ),
        (
            &[
                "--section",
                "ellipse",
                "--width",
                "2.4",
                "--fill",
                "0.5",
                "--alpha",
                "0",
                "--beta",
                "0",
            ],
            "--height",
        ),
        (
            &[
                "--diameter",
                "2.4",
                "--compartments",
                "2",
                "--fills",
                "0.5,1.2",
                "--alpha",
                "0",
                "--beta",
                "0",
            ],
            "compartment 2",
        ),
    ];
    for (args, mention) in cases {
        let all: Vec<&str> = base.iter().chain(args.iter()).copied().collect();
        rejected(None, &|_: &Path| {}, &all, &[mention]);
    }
}

#[test]
fn pendulum_gives_the_exact_threshold_and_the_inertia_factors() {
    let d = tmp();
    let r = slosh(
        d.path(),
        &[
            "pendulum",
            "--model",
            "geometric",
            "--diameter",
            "2.4",
            "--length",
            "6.6",
            "--fill",
            "0.5",
            "--json",
        ],
    );
    let v = json(&r);
    for key in ["srt_g", "srt_rigid_g"] {
        let g = v[key].as_f64().unwrap();
        assert!(g > 0.2 && g < 0.8, "{key} = {g}");
    }
    assert!(v["srt_g"].as_f64().unwrap() < v["srt_rigid_g"].as_f64().unwrap());
    assert_eq!(v["srt_wheel"], "FL");
    let c = &v["compartments"][0];
    for key in [
        "index",
        "fill",
        "liquid_mass",
        "cg_depth",
        "lateral_frequency_hz",
        "longitudinal_frequency_hz",
        "kappa_y",
        "kappa_x",
    ] {
        assert!(!c[key].is_null(), "{key} missing: {c}");
    }
    assert!((c["kappa_y"].as_f64().unwrap() - 1.738).abs() < 1e-3, "{c}");
    // The linear models' threshold under braking: braking loads the front axle, which lifts
    // first without it.
    let srt = |args: &[&str]| {
        let mut all = vec![
            "pendulum",
            "--diameter",
            "2.4",
            "--length",
            "6.6",
            "--fill",
            "0.5",
        ];
        all.extend_from_slice(args);
        all.push("--json");
        json(&slosh(d.path(), &all))["srt_g"].as_f64().unwrap()
    };
    assert!(srt(&["--deceleration", "1"]) > srt(&[]));
    assert!(srt(&["--model", "modal", "--deceleration", "1"]) > srt(&["--model", "modal"]));
    // Unequal fills need the geometric model, which the message names.
    let r = slosh(
        d.path(),
        &[
            "pendulum",
            "--model",
            "modal",
            "--diameter",
            "2.4",
            "--length",
            "6.6",
            "--compartments",
            "2",
            "--fills",
            "0.5,0.3",
        ],
    );
    r.expect_code(2);
    assert!(r.stderr.contains("geometric"), "{}", r.stderr);
    let r = slosh(
        d.path(),
        &[
            "pendulum",
            "--model",
            "geometric",
            "--diameter",
            "2.4",
            "--length",
            "6.6",
            "--fill",
            "0.5",
            "--deceleration",
            "-1",
        ],
    );
    r.expect_code(2);
    assert!(r.stderr.contains("--deceleration -1"), "{}", r.stderr);
}

fn steady_study(name: &str, tank: &str, sweep: &str) -> String {
    format!(
        "name = \"{name}\"\nseed = 1\n[tank]\nslosh_model = \"geometric\"\n{tank}\n\
         [maneuver]\nkind = \"steady-state\"\ndeceleration = 0.0\n[sweep]\n{sweep}\n"
    )
}

#[test]
fn a_steady_state_study_writes_thresholds_and_each_compartments_fill() {
    let d = tmp();
    let study = write_study(
        d.path(),
        "delivery.toml",
        &steady_study(
            "delivery",
            "compartments = 3\nfills = [0.8, 0.5, 0.2]",
            "\"tank.fill_1\" = [0.8, 0.0]\n\"maneuver.deceleration\" = [0.0, 3.5]",
        ),
    );
    let out = d.path().join("out");
    slosh(d.path(), &["run", s(&study), "--out", s(&out), "--quiet"]).expect_code(0);
    let runs = read_runs(&out);
    let columns = names(&runs);
    for c in [
        "tank.fill_1",
        "tank.fill_2",
        "tank.fill_3",
        "srt_g",
        "srt_rigid_g",
        "srt_wheel",
    ] {
        assert!(columns.contains(&c.to_string()), "{c} missing: {columns:?}");
    }
    // The factor column keeps its name once; the others hold the fills as simulated.
    assert_eq!(columns.iter().filter(|c| *c == "tank.fill_1").count(), 1);
    assert!(f64s(&runs, "tank.fill_2").iter().all(|v| *v == Some(0.5)));
    assert!(f64s(&runs, "tank.fill_3").iter().all(|v| *v == Some(0.2)));
    let srt = f64s(&runs, "srt_g");
    assert!(
        srt.iter().all(|v| v.is_some_and(|g| g > 0.0 && g < 1.0)),
        "{srt:?}"
    );
    assert!(f64s(&runs, "lltr_max").iter().all(Option::is_none));
    // The same thresholds as `slosh pendulum` gives.
    let p = json(&slosh(
        d.path(),
        &[
            "pendulum",
            "--model",
            "geometric",
            "--diameter",
            "2.4",
            "--length",
            "6.6",
            "--compartments",
            "3",
            "--fills",
            "0.0,0.5,0.2",
            "--deceleration",
            "3.5",
            "--json",
        ],
    ));
    let fill_1 = f64s(&runs, "tank.fill_1");
    let decel = f64s(&runs, "maneuver.deceleration");
    let k = (0..runs.height())
        .find(|&k| fill_1[k] == Some(0.0) && decel[k] == Some(3.5))
        .unwrap();
    assert_eq!(srt[k].unwrap(), p["srt_g"].as_f64().unwrap());
    // The summary and the table give the thresholds.
    let summary = read_parquet(&out.join("summary.parquet"));
    assert!(names(&summary).contains(&"srt_g_min".to_string()));
    let shown = slosh(d.path(), &["show", s(&out)]);
    shown.expect_code(0);
    assert!(shown.stdout.contains("srt_g_mean"), "{}", shown.stdout);
    let fig = d.path().join("envelope.png");
    slosh(
        d.path(),
        &[
            "plot",
            s(&out),
            "--x",
            "maneuver.deceleration",
            "--by",
            "tank.fill_1",
            "--out",
            s(&fig),
        ],
    )
    .expect_code(0);
    assert!(is_png(&fig));
}

#[test]
fn compartment_fills_are_factors_of_random_and_sensitivity_designs() {
    let d = tmp();
    let study = write_study(
        d.path(),
        "random.toml",
        "name = \"random-fills\"\nseed = 3\n[tank]\nslosh_model = \"geometric\"\n\
         compartments = 2\nfill = 0.5\n[maneuver]\nkind = \"steady-state\"\n[design]\n\
         method = \"saltelli\"\nsamples = 8\n[design.factors]\n\
         \"tank.fill_1\" = { uniform = [0.0, 0.9] }\n\"tank.fill_2\" = { uniform = [0.0, 0.9] }\n\
         \"maneuver.deceleration\" = { uniform = [0.0, 4.0] }\n[analysis]\nmetrics = [\"srt_g\"]\n",
    );
    let out = d.path().join("out");
    let r = slosh(d.path(), &["run", s(&study), "--out", s(&out), "--quiet"]);
    r.expect_code(0);
    let runs = read_runs(&out);
    assert_eq!(runs.height(), 8 * 5);
    assert!(out.join("sensitivity.parquet").is_file());
}

#[test]
fn bad_compartment_fills_in_studies_are_refused() {
    let sweep = "\"maneuver.deceleration\" = [0.0]";
    for (tank, mention) in [
        ("compartments = 3\nfills = [0.5, 0.5]", "tank.fills"),
        ("compartments = 2\nfills = [0.5, 1.0]", "tank.fill_2"),
        (
            "compartments = 2\nfill = 0.5\nfills = [0.5, 0.5]",
            "tank.fills",
        ),
    ] {
        bad_study(&steady_study("bad", tank, sweep), &[mention]);
    }
    // A fill factor naming a compartment the tank does not have.
    bad_study(
        &steady_study("bad", "compartments = 2", "\"tank.fill_3\" = [0.5]"),
        &["tank.fill_3"],
    );
    // The pendulum models refuse unequal fills and name the geometric model.
    bad_study(
        "name = \"bad\"\nseed = 1\n[tank]\nslosh_model = \"modal\"\ncompartments = 2\n\
         fills = [0.5, 0.3]\n[maneuver]\nkind = \"brake-in-turn\"\nradius = 50.0\n",
        &["geometric"],
    );
    // The geometric liquid runs steady states.
    bad_study(
        "name = \"bad\"\nseed = 1\n[tank]\nslosh_model = \"geometric\"\n\
         [maneuver]\nkind = \"brake-in-turn\"\nradius = 50.0\n",
        &["steady-state"],
    );
    bad_study(
        &steady_study("bad", "fill = 0.5", "\"maneuver.deceleration\" = [12.0]"),
        &["maneuver.deceleration"],
    );
}

#[test]
fn a_steady_state_refuses_the_cargo_and_solver_keys_that_would_change_nothing() {
    let sweep = "\"tank.fill\" = [0.4, 0.8]";
    bad_study(
        &steady_study(
            "stc",
            "fill = 0.5",
            "\"tank.cargo\" = [\"sloshing\", \"rigid\"]",
        ),
        &["sweep.\"tank.cargo\"", "srt_rigid_g"],
    );
    bad_study(
        &steady_study("stc", "fill = 0.5\ncargo = \"rigid\"", sweep),
        &["tank.cargo = \"rigid\"", "srt_rigid_g"],
    );
    bad_study(
        &steady_study("stc", "fill = 0.5", "\"solver.dt\" = [0.01, 0.02]"),
        &["sweep.\"solver.dt\"", "steps no time"],
    );
    bad_study(
        &steady_study(
            "stc",
            "fill = 0.5",
            "\"solver.scheme\" = [\"rk4\", \"exact-foh\"]",
        ),
        &["sweep.\"solver.scheme\"", "steps no time"],
    );
    bad_study(
        &format!(
            "{}[solver]\ndt = 0.01\n",
            steady_study("stc", "fill = 0.5", sweep)
        ),
        &["solver.dt = 0.01", "steps no time"],
    );
    // A table's column, by the table's name.
    let geo1 = "name = \"geo1\"\nseed = 1\n[tank]\nslosh_model = \"geometric\"\nfill = 0.6\n\
                [maneuver]\nkind = \"steady-state\"\ndeceleration = 0.0\n";
    rejected(
        Some(geo1),
        &|d: &Path| std::fs::write(d.join("X.csv"), "tank.cargo\nrigid\n").unwrap(),
        &["evaluate", "{study}", "--points", "X.csv", "--out", "-"],
        &["X.csv: column \"tank.cargo\"", "srt_rigid_g"],
    );
}

#[test]
fn a_rectangular_section_takes_its_width_and_height_in_a_study() {
    let d = tmp();
    let rect = |w: &str| {
        format!(
            "name = \"rg\"\nseed = 1\n[tank]\nslosh_model = \"geometric\"\nsection = \
             \"rectangle\"\n{w}fill = 0.5\n[maneuver]\nkind = \"steady-state\"\n\
             deceleration = 0.0\n"
        )
    };
    let study = write_study(d.path(), "rg.toml", &rect("width = 2.4\nheight = 2.0\n"));
    let out = d.path().join("R");
    slosh(d.path(), &["run", s(&study), "--out", s(&out), "--quiet"]).expect_code(0);
    let srt = f64s(&read_runs(&out), "srt_g")[0].unwrap();
    // The threshold of that box, as `slosh pendulum` gives it; a 2.4 m square differs.
    let p = json(&slosh(
        d.path(),
        &[
            "pendulum",
            "--model",
            "geometric",
            "--section",
            "rectangle",
            "--width",
            "2.4",
            "--height",
            "2.0",
            "--length",
            "6.6",
            "--fill",
            "0.5",
            "--json",
        ],
    ));
    assert_eq!(srt, p["srt_g"].as_f64().unwrap());
    let square = write_study(d.path(), "sq.toml", &rect(""));
    let out_sq = d.path().join("SQ");
    slosh(
        d.path(),
        &["run", s(&square), "--out", s(&out_sq), "--quiet"],
    )
    .expect_code(0);
    assert_ne!(srt, f64s(&read_runs(&out_sq), "srt_g")[0].unwrap());
    // A sweep of its width runs.
    let swept = write_study(
        d.path(),
        "sw.toml",
        &format!(
            "{}[sweep]\n\"tank.width\" = [2.0, 2.4]\n",
            rect("height = 2.0\n")
        ),
    );
    slosh(d.path(), &["check", s(&swept)]).expect_code(0);
    // A rectangle on another model names the section and the model it needs.
    for model in ["modal", "paper"] {
        bad_study(
            &brake(
                "",
                &format!(
                    "[tank]\nslosh_model = \"{model}\"\nsection = \"rectangle\"\nwidth = 2.4\n\
                     height = 2.0\n"
                ),
            ),
            &[
                "tank.section = \"rectangle\"",
                &format!("tank.slosh_model = \"{model}\""),
                "geometric",
            ],
        );
    }
    // A circle still refuses them.
    bad_study(
        &steady_study("c", "fill = 0.5\nwidth = 2.0", "\"tank.fill\" = [0.5]"),
        &["tank.width = 2", "rectangular", "tank.diameter"],
    );
}
