//! The model side of the CFD validation suite (`tests/cfd/`): every case whose CFD solution
//! is committed is run through `slosh liquid --motion` with every candidate liquid model, and
//! its errors against the CFD, by the validation's measures (peaks of 50 ms running means),
//! must be the ones documented in `tests/cfd/errors.csv`, whose table `docs/validation.md`
//! shows. A model change that moves an error moves this test: re-derive the table with
//! `SLOSH_BLESS_CFD=1 cargo test --release --test cfd_validation` and say why in the docs.
//!
//! CI never runs the CFD itself (`tests/cfd/cfd.py` does, in hours).

#[path = "common/mod.rs"]
mod common;

use common::*;
use slosh_runner::response::{Comparison, compare, read_response_csv};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// One case of `tests/cfd/cases.csv`.
struct Case {
    id: String,
    roll: bool,
    /// A pitch case of a round compartment (three-dimensional CFD), not a box.
    cylinder: bool,
    width: f64,
    height: f64,
    fill: f64,
    motion: String,
    csv: String,
}

fn cases() -> Vec<Case> {
    let text = std::fs::read_to_string(root().join("tests/cfd/cases.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let at = |name: &str| header.iter().position(|h| *h == name).unwrap();
    lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            Case {
                id: f[at("id")].to_string(),
                roll: f[at("plane")] == "roll",
                cylinder: f[at("section")] == "cylinder",
                width: f[at("width")].parse().unwrap(),
                height: f[at("height")].parse().unwrap(),
                fill: f[at("fill")].parse().unwrap(),
                motion: f[at("motion")].to_string(),
                csv: f[at("csv")].to_string(),
            }
        })
        // The suite's cases at its own mesh; the other meshes and the moving-mesh check are
        // the CFD's own convergence checks.
        .filter(|c| !c.id.contains("_m") && !c.id.ends_with("_dyn"))
        .collect()
}

/// The candidates of a case: the roll plane is a circle (the paper's pendulum applies), the
/// pitch plane a box (the surge model and the shallow-water liquid apply) or a round
/// compartment (the surge model is for boxes only).
fn models(case: &Case) -> &'static [&'static str] {
    if case.roll {
        &["geometric", "modal", "paper"]
    } else if case.cylinder {
        &["geometric", "modal", "shallow", VEHICLE_SHALLOW]
    } else {
        &["geometric", "modal", "surge", "shallow", VEHICLE_SHALLOW]
    }
}

/// The shallow-water liquid at the vehicle's resolution (24 cells, 10 ms steps; docs/model.md
/// §17), as a candidate of its own; `shallow-<cells>c-<ms>ms` is the shallow water at that
/// resolution.
const VEHICLE_SHALLOW: &str = "shallow-24c-10ms";

/// The vehicle's own liquids: `slosh liquid --motion` without `--model`, the vehicle's roll
/// and pitch planes with the chassis held (`slosh_core::coupled::held`).
const VEHICLE: &str = "vehicle";

/// The chosen candidate of a plane, whose liquid the vehicle steps.
fn chosen(case: &Case) -> &'static str {
    if case.roll { "modal" } else { VEHICLE_SHALLOW }
}

/// The model and the resolution options of a candidate's name.
fn model_options(model: &str) -> (&str, Vec<String>) {
    let Some(resolution) = model.strip_prefix("shallow-") else {
        return (model, Vec::new());
    };
    let (cells, ms) = resolution
        .strip_suffix("ms")
        .and_then(|r| r.split_once("c-"))
        .expect("shallow-<cells>c-<ms>ms");
    let step = (ms.parse::<f64>().unwrap() / 1000.0).to_string();
    let options = ["--cells", cells, "--shallow-step", &step];
    ("shallow", options.iter().map(|o| o.to_string()).collect())
}

/// The model's response to a case, and how it compares with the CFD.
fn run_case(dir: &Path, case: &Case, model: &str) -> Comparison {
    let out = dir.join(format!("{}_{model}.csv", case.id));
    let motion = root().join(&case.motion);
    let fill = case.fill.to_string();
    let (width, height) = (case.width.to_string(), case.height.to_string());
    let mut args: Vec<&str> = vec!["liquid"];
    if case.roll {
        args.extend(["--diameter", &width, "--length", "1"]);
    } else if case.cylinder {
        // The whole round compartment: `width` is its length, `height` its diameter.
        args.extend(["--diameter", &height, "--length", &width]);
    } else {
        // The 2-D pitch case per metre of width: a box 1 m wide.
        args.extend([
            "--section",
            "rectangle",
            "--width",
            "1",
            "--height",
            &height,
            "--length",
            &width,
        ]);
    }
    let (name, resolution) = model_options(model);
    args.extend(["--fill", &fill, "--motion", s(&motion), "--out", s(&out)]);
    // The vehicle's own liquids are `slosh liquid`'s default.
    if name != VEHICLE {
        args.extend(["--model", name]);
    }
    args.extend(resolution.iter().map(String::as_str));
    slosh(dir, &args).expect_code(0);
    let model_cols = read_response_csv(&out).unwrap();
    let cfd = read_response_csv(&root().join(&case.csv)).unwrap();
    let inputs = std::fs::read_to_string(&motion).unwrap();
    let (mut a_p, mut a_r) = (0.0f64, 0.0f64);
    for l in inputs.lines().skip(1) {
        let f: Vec<f64> = l.split(',').map(|x| x.trim().parse().unwrap()).collect();
        a_p = a_p.max(f[1].abs());
        a_r = a_r.max(f[2].abs());
    }
    // The roll plane is the circle's section; only `a_r` acts there.
    if case.roll {
        a_p = 0.0;
    }
    let half_length = if case.roll { 0.5 } else { 0.5 * case.width };
    let half_width = if case.roll {
        0.5 * case.width
    } else if case.cylinder {
        0.5 * case.height
    } else {
        0.5
    };
    compare(
        &model_cols,
        &cfd,
        0.005,
        a_p,
        a_r,
        half_width,
        0.5 * case.height,
        half_length,
    )
}

const HEADER: &str = "case,model,horizontal_peak_pct,lag_s,correlation,fz_min_w,fz_max_w,\
                      moment_pct,road_moment_pct,inside,passes";

/// `x` with `decimals` decimals, a value that rounds to 0 written without a sign.
fn fixed(x: f64, decimals: usize) -> String {
    let shown = format!("{x:.decimals$}");
    if shown
        .trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        shown.trim_start_matches('-').to_string()
    } else {
        shown
    }
}

fn row(id: &str, model: &str, c: &Comparison) -> String {
    format!(
        "{id},{model},{},{},{},{},{},{},{},{},{}",
        fixed(c.horizontal_peak_pct, 1),
        fixed(c.lag_s, 3),
        fixed(c.correlation, 3),
        fixed(c.fz_min_w, 3),
        fixed(c.fz_max_w, 3),
        fixed(c.moment_pct, 2),
        fixed(c.road_moment_pct, 1),
        c.inside,
        c.passes()
    )
}

/// The markdown table of `rows` (lines of [`HEADER`]'s columns) for one plane.
fn markdown(rows: &[String], roll: bool) -> String {
    let mut out = String::new();
    if roll {
        writeln!(
            out,
            "| case | model | peak fy (%) | lag (s) | correlation | fz min (W) | fz max (W) | \
             peak \\|mx\\| (% of m a R) | gates met |"
        )
        .unwrap();
        writeln!(out, "|---|---|---|---|---|---|---|---|---|").unwrap();
    } else {
        writeln!(
            out,
            "| case | model | peak M_road (%) | peak fx (%) | lag (s) | correlation | \
             fz min (W) | fz max (W) | peak \\|my\\| (%) | gates met |"
        )
        .unwrap();
        writeln!(out, "|---|---|---|---|---|---|---|---|---|---|").unwrap();
    }
    for r in rows {
        let f: Vec<&str> = r.split(',').collect();
        if f[0].starts_with("roll") != roll {
            continue;
        }
        let met = if f[10] == "true" { "yes" } else { "no" };
        if roll {
            writeln!(
                out,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {met} |",
                f[0], f[1], f[2], f[3], f[4], f[5], f[6], f[7]
            )
            .unwrap();
        } else {
            writeln!(
                out,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {met} |",
                f[0], f[1], f[8], f[2], f[3], f[4], f[5], f[6], f[7]
            )
            .unwrap();
        }
    }
    out
}

#[test]
fn every_candidate_has_its_documented_errors_on_every_case() {
    let tmp = tempfile::tempdir().unwrap();
    let mut rows = vec![HEADER.to_string()];
    for case in cases() {
        if !root().join(&case.csv).is_file() {
            continue;
        }
        for model in models(&case) {
            let c = run_case(tmp.path(), &case, model);
            rows.push(row(&case.id, model, &c));
        }
    }
    assert!(rows.len() > 1, "no CFD case has a committed solution");
    let table = rows.join("\n") + "\n";
    let errors = root().join("tests/cfd/errors.csv");
    let tables = format!(
        "{}\n{}",
        markdown(&rows[1..], true),
        markdown(&rows[1..], false)
    );
    if std::env::var_os("SLOSH_BLESS_CFD").is_some() {
        std::fs::write(&errors, &table).unwrap();
        std::fs::write(root().join("tests/cfd/errors.md"), &tables).unwrap();
        return;
    }
    let documented = std::fs::read_to_string(&errors).unwrap();
    assert_eq!(
        documented, table,
        "the candidates' errors against the CFD are not those of tests/cfd/errors.csv"
    );
    // docs/validation.md shows the same tables.
    let docs = std::fs::read_to_string(root().join("docs/validation.md")).unwrap();
    for line in tables.lines() {
        assert!(
            docs.contains(line),
            "docs/validation.md lacks the table line {line:?} of tests/cfd/errors.csv"
        );
    }
}

/// The liquid's error in the vehicle's terms: the chosen liquid of each plane (the bounded
/// modal pendulum in roll, shallow water at the vehicle's resolution in pitch) and the CFD's
/// loads, each put on the
/// default vehicle's chassis one way (`slosh_runner::vehicle_reading`), on every case; the
/// differences in the peak LLTR and in each axle's smallest load (fraction of static) must
/// be those of `tests/cfd/vehicle.csv`, which docs/validation.md shows.
#[test]
fn the_chosen_liquids_errors_in_the_vehicles_terms_are_documented() {
    use slosh_runner::response::read_motion;
    use slosh_runner::vehicle_reading::vehicle_reading;
    let tmp = tempfile::tempdir().unwrap();
    let mut rows = vec![
        "case,model,lltr_max_cfd,lltr_max_model,lltr_max_diff,front_min_cfd,front_min_model,\
         front_min_diff,rear_min_cfd,rear_min_model,rear_min_diff,within_gate"
            .to_string(),
    ];
    for case in cases() {
        if !root().join(&case.csv).is_file() {
            continue;
        }
        let model = chosen(&case);
        run_case(tmp.path(), &case, model);
        let model_cols =
            read_response_csv(&tmp.path().join(format!("{}_{model}.csv", case.id))).unwrap();
        let cfd = read_response_csv(&root().join(&case.csv)).unwrap();
        let motion = read_motion(&root().join(&case.motion)).unwrap();
        let at = |cols| vehicle_reading(cols, &motion, case.roll, case.fill, 0.005).unwrap();
        let (c, m) = (at(&cfd), at(&model_cols));
        let diffs = [
            m.lltr_max - c.lltr_max,
            m.axle_load_min[0] - c.axle_load_min[0],
            m.axle_load_min[1] - c.axle_load_min[1],
        ];
        let within = diffs.iter().all(|d| d.abs() <= 0.05);
        rows.push(format!(
            "{},{model},{},{},{},{},{},{},{},{},{},{within}",
            case.id,
            fixed(c.lltr_max, 3),
            fixed(m.lltr_max, 3),
            fixed(diffs[0], 3),
            fixed(c.axle_load_min[0], 3),
            fixed(m.axle_load_min[0], 3),
            fixed(diffs[1], 3),
            fixed(c.axle_load_min[1], 3),
            fixed(m.axle_load_min[1], 3),
            fixed(diffs[2], 3),
        ));
    }
    let table = rows.join("\n") + "\n";
    let mut md = String::from(
        "| case | model | peak LLTR, CFD | model | difference | front axle min, CFD | model | \
         difference | rear axle min, CFD | model | difference | within 0.05 |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in &rows[1..] {
        let f: Vec<&str> = r.split(',').collect();
        let within = if f[11] == "true" { "yes" } else { "no" };
        writeln!(md, "| {} | {within} |", f[..11].join(" | ")).unwrap();
    }
    let path = root().join("tests/cfd/vehicle.csv");
    if std::env::var_os("SLOSH_BLESS_CFD").is_some() {
        std::fs::write(&path, &table).unwrap();
        std::fs::write(root().join("tests/cfd/vehicle.md"), &md).unwrap();
        return;
    }
    let documented = std::fs::read_to_string(&path).unwrap();
    assert_eq!(
        documented, table,
        "the chosen liquids' errors in the vehicle's terms are not those of tests/cfd/vehicle.csv"
    );
    let docs = std::fs::read_to_string(root().join("docs/validation.md")).unwrap();
    for line in md.lines() {
        assert!(
            docs.contains(line),
            "docs/validation.md lacks the line {line:?}"
        );
    }
}

/// The vehicle's own liquids, its planes with the chassis held (`slosh liquid` without
/// `--model`), have on every case the errors documented for the chosen candidate of the
/// plane in `tests/cfd/errors.csv`, to the digits shown: they are the same liquids, stepped
/// by the vehicle's input walk and sub-steps. One case differs, and `tests/cfd/held.csv`
/// keeps the vehicle's rows of every case: `pitch_f50_bit_ap3p5`, whose brake release falls
/// inside a 10 ms step of the shallow water, which the vehicle takes under the step's mean
/// deceleration (the exact impulse) where the candidate takes its middle value.
#[test]
fn the_vehicles_own_liquids_have_the_chosen_candidates_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let documented = std::fs::read_to_string(root().join("tests/cfd/errors.csv")).unwrap();
    let mut rows = vec![HEADER.to_string()];
    let mut differ = vec![];
    for case in cases() {
        if !root().join(&case.csv).is_file() {
            continue;
        }
        let c = run_case(tmp.path(), &case, VEHICLE);
        let own = row(&case.id, chosen(&case), &c);
        if !documented.lines().any(|l| l == own) {
            differ.push(case.id.clone());
        }
        rows.push(row(&case.id, VEHICLE, &c));
    }
    let table = rows.join("\n") + "\n";
    let path = root().join("tests/cfd/held.csv");
    if std::env::var_os("SLOSH_BLESS_CFD").is_some() {
        std::fs::write(&path, &table).unwrap();
    }
    assert_eq!(
        differ,
        ["pitch_f50_bit_ap3p5"],
        "the cases whose errors differ"
    );
    assert_eq!(
        std::fs::read_to_string(&path).unwrap(),
        table,
        "the vehicle's liquids' errors are not those of tests/cfd/held.csv"
    );
}
