//! `slosh liquid --motion`: the tank's response to a prescribed motion, its files, its
//! comparison with a reference, and the motion files it refuses.

use crate::common::*;
use crate::support::*;
use std::path::Path;

const STEP: &str = "t,a_p,a_r\n0,0,0\n0,0,2\n3,0,2\n";

/// The response of a half-full 2.4 m circle, 1 m long, to `m.csv`.
const CIRCLE: [&str; 9] = [
    "liquid",
    "--diameter",
    "2.4",
    "--length",
    "1",
    "--fill",
    "0.5",
    "--motion",
    "m.csv",
];

/// The surge model of the suite's half-full 6.6 m x 2.4 m box (1 m wide), moved by `m.csv`.
const SURGE_BOX: [&str; 15] = [
    "liquid",
    "--section",
    "rectangle",
    "--width",
    "1",
    "--height",
    "2.4",
    "--length",
    "6.6",
    "--fill",
    "0.5",
    "--motion",
    "m.csv",
    "--model",
    "surge",
];

fn write_motion(dir: &Path, text: &str) {
    std::fs::write(dir.join("m.csv"), text).unwrap();
}

fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

#[test]
fn a_response_has_a_row_per_dt_with_the_loads_and_the_centroid() {
    let tmp = tmp();
    let dir = tmp.path();
    write_motion(dir, STEP);
    for model in ["geometric", "modal", "paper"] {
        let out = dir.join(format!("{model}.csv"));
        slosh(
            dir,
            &[CIRCLE.as_slice(), &["--model", model, "--out", s(&out)]].concat(),
        )
        .expect_code(0);
        let (header, rows) = read_csv(&out);
        assert_eq!(
            header,
            ["t", "fx", "fy", "fz", "mx", "my", "cx", "cy", "cz"],
            "{model}"
        );
        // 3 s every 5 ms, both ends included.
        assert_eq!(rows.len(), 601, "{model}");
        let weight = 1000.0 * std::f64::consts::PI * 1.44 * 0.5 * 9.81;
        assert!((rows[0][3] + weight).abs() < 1e-6 * weight, "{model}");
        // The lateral step pushes the liquid toward +y: the force is toward +y, never
        // negative, and its mean over the sloshing is the quasi-static m a_r.
        let mean_fy = rows.iter().map(|r| r[2]).sum::<f64>() / rows.len() as f64;
        assert!(rows.iter().all(|r| r[2] > -1e-9), "{model}");
        let m_a = weight / 9.81 * 2.0;
        assert!(
            (mean_fy / m_a - 1.0).abs() < 0.25,
            "{model}: {mean_fy} vs {m_a}"
        );
        assert!(rows.iter().all(|r| r[1].abs() < 1e-9), "{model}: no fx");
    }
    // Parquet with the same columns.
    let pq = dir.join("r.parquet");
    slosh(dir, &[CIRCLE.as_slice(), &["--out", s(&pq)]].concat()).expect_code(0);
    let df = read_parquet(&pq);
    assert_eq!(
        names(&df),
        ["t", "fx", "fy", "fz", "mx", "my", "cx", "cy", "cz"]
    );
    assert_eq!(df.height(), 601);
}

#[test]
fn a_response_compares_itself_with_a_reference_and_draws_both() {
    let tmp = tmp();
    let dir = tmp.path();
    write_motion(dir, STEP);
    let base = CIRCLE;
    let mut args = base.to_vec();
    args.extend(["--model", "modal", "--out", "modal.csv"]);
    slosh(dir, &args).expect_code(0);
    // Against itself every error is 0.
    let mut args = base.to_vec();
    args.extend([
        "--model",
        "modal",
        "--out",
        "again.csv",
        "--reference",
        "modal.csv",
        "--plot",
        "r.png",
    ]);
    let r = slosh(dir, &args);
    r.expect_code(0);
    assert!(
        r.stdout.contains(
            "against modal: peak fy +0.0 %, lag +0.000 s at correlation 1.000, fz extremes \
             +0.000 W / +0.000 W"
        ),
        "{}",
        r.stdout
    );
    assert!(is_png(&dir.join("r.png")));
    // A reference sampled at another interval is refused before anything is written.
    let mut args = base.to_vec();
    args.extend([
        "--dt",
        "0.01",
        "--out",
        "coarse.csv",
        "--reference",
        "modal.csv",
    ]);
    let r = slosh(dir, &args);
    assert_eq!(r.code, Some(2), "{}", r.stderr);
    assert!(r.stderr.contains("--reference"), "{}", r.stderr);
}

#[test]
fn the_surge_model_is_the_pitch_plane_of_a_box() {
    let tmp = tmp();
    let dir = tmp.path();
    write_motion(dir, "t,a_p,a_r\n0,0,0\n0,3.5,0\n2,3.5,0\n");
    let mut args = SURGE_BOX.to_vec();
    args.extend(["--out", "surge.csv"]);
    slosh(dir, &args).expect_code(0);
    let (_, rows) = read_csv(&dir.join("surge.csv"));
    assert_eq!(rows.len(), 401);
    // The bore reaches the front head: the force is forward and exceeds m a_p on its way.
    let m = 1000.0 * 6.6 * 2.4 * 0.5;
    assert!(rows.iter().map(|r| r[1]).fold(0.0, f64::max) > m * 3.5);
}

/// The column `name` of a response CSV.
fn column(path: &Path, name: &str) -> Vec<f64> {
    let (header, rows) = read_csv(path);
    let k = header.iter().position(|h| h == name).unwrap();
    rows.iter().map(|r| r[k]).collect()
}

#[test]
fn the_shallow_water_liquid_is_the_pitch_plane_of_any_section() {
    let tmp = tmp();
    let dir = tmp.path();
    write_motion(dir, "t,a_p,a_r\n0,0,0\n0,3.5,0\n2,3.5,0\n");
    for section in [
        &["--section", "circle", "--diameter", "2.4"][..],
        &["--section", "ellipse", "--width", "2.6", "--height", "2.0"],
        &["--section", "rectangle", "--width", "1", "--height", "2.4"],
    ] {
        let mut args = vec!["liquid"];
        args.extend_from_slice(section);
        args.extend([
            "--length", "3.3", "--fill", "0.5", "--motion", "m.csv", "--model", "shallow", "--out",
            "s.csv", "--force",
        ]);
        slosh(dir, &args).expect_code(0);
        let fx = column(&dir.join("s.csv"), "fx");
        let fz = column(&dir.join("s.csv"), "fz");
        assert_eq!(fx.len(), 401, "{section:?}");
        // The braked liquid pushes the front head: on average about m a_p.
        let m = -fz[0] / 9.81;
        let mean = fx[1..].iter().sum::<f64>() / (fx.len() - 1) as f64;
        assert!(
            (mean / (m * 3.5) - 1.0).abs() < 0.2,
            "{section:?}: {mean} vs {}",
            m * 3.5
        );
    }
}

/// Whether two columns agree to `1e-9` of their peak.
fn agree(a: &[f64], b: &[f64]) -> bool {
    let peak = a.iter().chain(b).fold(0.0f64, |m, v| m.max(v.abs()));
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-9 * peak)
}

#[test]
fn without_a_model_each_plane_takes_its_chosen_liquid_as_the_vehicle_steps_it() {
    let tmp = tmp();
    let dir = tmp.path();
    // Pitch: the default's fx and my are the shallow-water liquid's at the vehicle's
    // resolution (24 cells, 10 ms), stepped by the vehicle's pitch plane with its chassis
    // held.
    write_motion(dir, "t,a_p,a_r\n0,0,0\n0,3.5,0\n2,3.5,0\n");
    let box_args = &SURGE_BOX[..SURGE_BOX.len() - 2];
    slosh(dir, &[box_args, &["--out", "default.csv"]].concat()).expect_code(0);
    let shallow = ["--model", "shallow", "--out", "shallow.csv"];
    let vehicle_resolution = ["--cells", "24", "--shallow-step", "0.01"];
    slosh(dir, &[box_args, &shallow, &vehicle_resolution].concat()).expect_code(0);
    // At another resolution, another answer: the options reach the default too.
    let finer = [
        "--cells",
        "32",
        "--shallow-step",
        "0.005",
        "--out",
        "finer.csv",
    ];
    slosh(dir, &[box_args, &finer].concat()).expect_code(0);
    for name in ["fx", "my", "cx"] {
        let default = column(&dir.join("default.csv"), name);
        assert!(
            agree(&default, &column(&dir.join("shallow.csv"), name)),
            "{name}"
        );
        assert!(
            !agree(&default, &column(&dir.join("finer.csv"), name)),
            "{name}"
        );
    }
    // Roll: the default's fy and mx are the bounded modal pendulum's.
    write_motion(dir, STEP);
    slosh(dir, &[CIRCLE.as_slice(), &["--out", "roll.csv"]].concat()).expect_code(0);
    slosh(
        dir,
        &[
            CIRCLE.as_slice(),
            &["--model", "modal", "--out", "modal.csv"],
        ]
        .concat(),
    )
    .expect_code(0);
    for name in ["fy", "mx", "fz", "cy"] {
        assert!(
            agree(
                &column(&dir.join("roll.csv"), name),
                &column(&dir.join("modal.csv"), name)
            ),
            "{name}"
        );
    }
}

#[test]
fn bad_motions_and_options_are_named_and_write_nothing() {
    let base = CIRCLE;
    let with = |extra: &[&'static str]| -> Vec<&'static str> {
        let mut v = base.to_vec();
        v.extend_from_slice(extra);
        v
    };
    let out = ["--out", "r.csv"];
    let cases: Vec<(&str, Vec<&str>, Vec<&str>)> = vec![
        ("", with(&out), vec!["m.csv", "empty"]),
        ("t,a_p,a_r\n", with(&out), vec!["m.csv", "no rows"]),
        (
            "t,a_p,a_r\n0,0,0\n2,0,1\n1,0,1\n",
            with(&out),
            vec!["m.csv", "row 3, column t", "increasing"],
        ),
        (
            "t,a_p,a_r\n0,0,0\n1,NaN,0\n",
            with(&out),
            vec!["m.csv", "row 2, column a_p"],
        ),
        (
            "t,a_p,a_r,speed\n0,0,0,0\n",
            with(&out),
            vec!["m.csv", "unknown column \"speed\""],
        ),
        (
            "t,a_p,a_r\n0,0,0\n1,0,12\n",
            with(&out),
            vec!["m.csv", "row 2, column a_r", "9.81"],
        ),
        (
            "t,a_p,a_r\n1,0,0\n2,0,1\n",
            with(&out),
            vec!["m.csv", "row 1, column t"],
        ),
        (STEP, base.to_vec(), vec!["--out"]),
        (STEP, with(&["--out", "r.txt"]), vec!["--out r.txt"]),
        (
            STEP,
            with(&["--out", "r.csv", "--model", "sph"]),
            vec!["--model sph"],
        ),
        (STEP, with(&["--out", "r.csv", "--dt", "0"]), vec!["--dt 0"]),
        (
            STEP,
            with(&["--out", "r.csv", "--restitution", "1.5"]),
            vec!["--restitution 1.5"],
        ),
        (
            STEP,
            with(&["--out", "r.csv", "--model", "surge"]),
            vec!["rectangular section"],
        ),
        (
            STEP,
            with(&["--out", "r.csv", "--reference", "missing.csv"]),
            vec!["--reference missing.csv"],
        ),
        (STEP, with(&["--out", "r.csv", "--json"]), vec!["--json"]),
        (
            STEP,
            with(&["--out", "r.csv", "--reference", "/dev/zero"]),
            vec!["--reference /dev/zero", "MiB"],
        ),
        (
            STEP,
            with(&["--out", "r.csv", "--alpha", "0.1"]),
            vec!["--alpha"],
        ),
        (
            STEP,
            with(&["--out", "r.csv", "--model", "modal", "--cells", "24"]),
            vec!["--cells", "--model shallow or no --model"],
        ),
        (
            STEP,
            with(&["--out", "r.csv", "--cells", "4"]),
            vec!["--cells 4", "8 to 4096"],
        ),
    ];
    for (motion, args, mentions) in cases {
        let text = motion.to_string();
        rejected(
            None,
            &move |dir: &Path| write_motion(dir, &text),
            &args,
            &mentions,
        );
    }
    // A lateral motion for the pitch-plane models.
    for model in ["surge", "shallow"] {
        let mut args = SURGE_BOX.to_vec();
        args.pop();
        args.extend([model, "--out", "r.csv"]);
        rejected(
            None,
            &|dir: &Path| write_motion(dir, STEP),
            &args,
            &["m.csv", "pitch plane"],
        );
    }
    // An existing --out is kept unless --force.
    rejected(
        None,
        &|dir: &Path| {
            write_motion(dir, STEP);
            std::fs::write(dir.join("r.csv"), "keep").unwrap();
        },
        &with(&out),
        &["r.csv"],
    );
}

/// The modal response of [`CIRCLE`] to [`STEP`] in `dir/r.csv` (sampled every 5 ms), as
/// header and rows of text.
fn own_response(dir: &Path) -> (String, Vec<String>) {
    write_motion(dir, STEP);
    let mut args = CIRCLE.to_vec();
    args.extend(["--model", "modal", "--out", "r.csv"]);
    slosh(dir, &args).expect_code(0);
    let text = std::fs::read_to_string(dir.join("r.csv")).unwrap();
    let mut lines = text.lines().map(str::to_string);
    let header = lines.next().unwrap();
    (header, lines.collect())
}

#[test]
fn references_that_cannot_be_compared_are_refused_before_anything_is_written() {
    let tmp = tmp();
    let (header, rows) = own_response(tmp.path());
    let fy = header.split(',').position(|c| c == "fy").unwrap();
    let fz = header.split(',').position(|c| c == "fz").unwrap();
    let set = |row: &str, col: usize, value: &str| {
        let mut f: Vec<&str> = row.split(',').collect();
        f[col] = value;
        f.join(",")
    };
    let join = |rows: Vec<String>| format!("{header}\n{}\n", rows.join("\n"));
    let mut one_nan = rows.clone();
    one_nan[40] = set(&one_nan[40], fy, "NaN");
    let huge: Vec<String> = rows.iter().map(|r| set(r, fy, "1e308")).collect();
    let infinite: Vec<String> = rows.iter().map(|r| set(r, fy, "inf")).collect();
    let mut weightless = rows.clone();
    weightless[0] = set(&weightless[0], fz, "0");
    // Its first two rows, then every third step: a sampling the first step does not show.
    let thinned: Vec<String> = rows[..2]
        .iter()
        .cloned()
        .chain(rows[2..].iter().step_by(3).cloned())
        .collect();
    let cases: Vec<(String, Vec<&str>)> = vec![
        (format!("{header}\n"), vec!["0 row(s)", "at least two rows"]),
        (join(rows[..1].to_vec()), vec!["1 row(s)"]),
        (join(one_nan), vec!["row 41, column fy", "finite"]),
        (join(huge), vec!["column fy", "at most 1e12"]),
        (join(infinite), vec!["column fy", "finite"]),
        (
            join(rows[..10].to_vec()),
            vec!["ends at t = ", "up to t = 3"],
        ),
        (join(weightless), vec!["fz = 0 at t = 0", "weight"]),
        (join(thinned), vec!["row 4", "sampled every", "--dt 0.005"]),
        (join(rows[5..].to_vec()), vec!["starts at t = "]),
    ];
    for (reference, mentions) in cases {
        let mut mentions = mentions;
        mentions.push("--reference ref.csv");
        let mut args = CIRCLE.to_vec();
        args.extend([
            "--model",
            "modal",
            "--out",
            "a.csv",
            "--plot",
            "a.png",
            "--reference",
            "ref.csv",
        ]);
        rejected(
            None,
            &move |dir: &Path| {
                write_motion(dir, STEP);
                std::fs::write(dir.join("ref.csv"), &reference).unwrap();
            },
            &args,
            &mentions,
        );
    }
    // A longer reference is compared over the response's span: against itself, 0.
    let dir = tmp.path();
    let longer: Vec<String> = rows
        .iter()
        .cloned()
        .chain((1..50).map(|k| {
            let t = 3.0 + 0.005 * k as f64;
            let last = rows.last().unwrap();
            let mut f: Vec<String> = last.split(',').map(str::to_string).collect();
            f[0] = format!("{t}");
            f[fy] = "1e6".into();
            f.join(",")
        }))
        .collect();
    std::fs::write(dir.join("longer.csv"), join(longer)).unwrap();
    let mut args = CIRCLE.to_vec();
    args.extend([
        "--model",
        "modal",
        "--out",
        "b.csv",
        "--reference",
        "longer.csv",
    ]);
    let r = slosh(dir, &args);
    r.expect_code(0);
    assert!(r.stdout.contains("peak fy +0.0 %"), "{}", r.stdout);
}

#[test]
fn a_reference_at_another_step_is_refused_before_the_response_is_written() {
    let tmp = tmp();
    let dir = tmp.path();
    let (header, rows) = own_response(dir);
    let every_other: Vec<String> = rows.iter().step_by(2).cloned().collect();
    std::fs::write(
        dir.join("ref2.csv"),
        format!("{header}\n{}\n", every_other.join("\n")),
    )
    .unwrap();
    let before = tree(dir);
    let mut args = CIRCLE.to_vec();
    args.extend([
        "--model",
        "modal",
        "--out",
        "a8.csv",
        "--reference",
        "ref2.csv",
    ]);
    let r = slosh(dir, &args);
    r.expect_code(2);
    assert!(
        r.stderr.contains("--reference ref2.csv") && r.stderr.contains("sampled every 0.01"),
        "{}",
        r.stderr
    );
    assert!(r.stdout.is_empty(), "{}", r.stdout);
    assert_eq!(tree(dir), before, "a refused response wrote a file");
}

#[test]
fn a_motion_too_long_for_its_step_is_refused_before_it_is_computed() {
    for (motion, dt, mentions) in [
        (
            "t,a_p,a_r\n0,0,0\n1e9,0,2\n",
            "0.1",
            vec!["samples", "larger --dt"],
        ),
        ("t,a_p,a_r\n0,0,0\n1e5,0,2\n", "0.0001", vec!["samples"]),
        ("t,a_p,a_r\n0,0,0\n1e5,0,2\n", "0.1", vec!["sub-steps"]),
    ] {
        let mut args = CIRCLE.to_vec();
        args.extend(["--out", "r.csv", "--dt", dt]);
        let mut mentions = mentions;
        mentions.push("--motion m.csv");
        rejected(
            None,
            &move |dir: &Path| write_motion(dir, motion),
            &args,
            &mentions,
        );
    }
}

#[test]
fn motions_and_references_read_as_csv_with_a_bom_and_quoted_headers() {
    let tmp = tmp();
    let dir = tmp.path();
    let (header, rows) = own_response(dir);
    let plain = std::fs::read(dir.join("r.csv")).unwrap();
    for (i, motion) in [
        "\u{feff}t,a_p,a_r\n0,0,0\n0,0,2\n3,0,2\n".to_string(),
        "\"t\",\"a_p\",\"a_r\"\n0,0,0\n0,0,2\n3,0,2\n".to_string(),
        "t,a_p,a_r\r\n0,0,0\r\n0,0,2\r\n3,0,2\r\n".to_string(),
    ]
    .into_iter()
    .enumerate()
    {
        write_motion(dir, &motion);
        let out = format!("m{i}.csv");
        let mut args = CIRCLE.to_vec();
        args.extend(["--model", "modal", "--out", &out]);
        slosh(dir, &args).expect_code(0);
        assert_eq!(std::fs::read(dir.join(&out)).unwrap(), plain, "{motion:?}");
    }
    // A reference with a BOM and quoted names compares as the plain one.
    write_motion(dir, STEP);
    let quoted: Vec<String> = header.split(',').map(|h| format!("\"{h}\"")).collect();
    std::fs::write(
        dir.join("q.csv"),
        format!("\u{feff}{}\n{}\n", quoted.join(","), rows.join("\n")),
    )
    .unwrap();
    let mut args = CIRCLE.to_vec();
    args.extend([
        "--model",
        "modal",
        "--out",
        "q_out.csv",
        "--reference",
        "q.csv",
    ]);
    let r = slosh(dir, &args);
    r.expect_code(0);
    assert!(r.stdout.contains("peak fy +0.0 %"), "{}", r.stdout);
}

#[test]
fn a_forced_response_replaces_a_link_at_its_name_rather_than_writing_through_it() {
    let tmp = tmp();
    let dir = tmp.path();
    write_motion(dir, STEP);
    std::fs::write(dir.join("victim.csv"), "keep").unwrap();
    std::os::unix::fs::symlink(dir.join("victim.csv"), dir.join("r.csv")).unwrap();
    let mut args = CIRCLE.to_vec();
    args.extend(["--model", "modal", "--out", "r.csv", "--force"]);
    slosh(dir, &args).expect_code(0);
    assert_eq!(
        std::fs::read_to_string(dir.join("victim.csv")).unwrap(),
        "keep"
    );
    let meta = std::fs::symlink_metadata(dir.join("r.csv")).unwrap();
    assert!(meta.file_type().is_file(), "{meta:?}");
    let (header, rows) = read_csv(&dir.join("r.csv"));
    assert_eq!(header[0], "t");
    assert_eq!(rows.len(), 601);
}
