//! Points designs (`[design] method = "points"`) and `slosh evaluate`: a study as f(X).
//! Each point returns exactly the metrics `slosh run` writes for it, in the points' order,
//! whatever the order, the format or the thread count; a points design runs, resumes,
//! shards and merges like every design; every bad table is named by row and column.

use crate::common::*;
use crate::support::*;
use polars::prelude::*;
use std::io::Write as _;
use std::path::Path;
use std::process::Stdio;

/// A grid on the winding road with random speed profiles (every run's seed matters), a
/// named factor and replicates.
const GRID: &str = r#"name = "grid"
seed = 11
replicates = 2

[solver]
dt = 0.01

[maneuver]
kind = "winding-road"
road = "paper-583m"
mean_speed_kmh = 30.0
speed_cov = 0.12
correlation_length = 50.0

[sweep]
"tank.fill" = [0.3, 0.7]
"maneuver.mean_speed_kmh" = [40.0, 68.0]
"tank.cargo" = ["sloshing", "rigid"]

[output]
dir = "out"
"#;

/// [`GRID`] without its design: what `slosh evaluate` is given.
fn base() -> String {
    let base = GRID.replace("replicates = 2\n", "");
    base[..base.find("[sweep]").unwrap()].to_string()
}

/// The metrics compared (a float, a bool, a string, a float that is null for some runs).
const METRICS: &str = "lltr_max,wheel_lift,peak_axle,t_lift,axle_load_min_rear";

/// Runs `slosh ARGS` in `cwd` with `input` on its standard input.
fn slosh_with_stdin(cwd: &Path, args: &[&str], input: &str) -> Outcome {
    let mut child = command(cwd, args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    Outcome {
        code: out.status.code(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// A run's metric as `slosh evaluate` writes it in CSV (booleans as 1 and 0, a null as an
/// empty field, floats in the shortest form that reads back exactly).
fn csv_value(df: &DataFrame, column: &str, row: usize) -> String {
    match df.column(column).unwrap().get(row).unwrap() {
        AnyValue::Null => String::new(),
        AnyValue::Boolean(b) => u8::from(b).to_string(),
        AnyValue::Float64(x) => format!("{x:?}"),
        AnyValue::String(s) => s.to_string(),
        other => other.to_string(),
    }
}

/// A deterministic shuffle of `0..n` (a fixed LCG; any permutation will do).
fn shuffled(n: usize) -> Vec<usize> {
    let mut order: Vec<usize> = (0..n).collect();
    let mut x: u64 = 0x2545_F491_4F6C_DD1D;
    for i in (1..n).rev() {
        x = x.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
        order.swap(i, (x >> 33) as usize % (i + 1));
    }
    order
}

#[test]
fn evaluate_returns_each_point_the_metrics_run_wrote_for_it_shuffled() {
    let dir = tmp();
    let d = dir.path();
    let grid = write_study(d, "grid.toml", GRID);
    slosh(d, &["run", s(&grid), "--quiet"]).expect_code(0);
    let runs = read_runs(&d.join("out"));
    let n = runs.height();
    assert_eq!(n, 16);
    write_study(d, "base.toml", &base());

    // The grid's points, shuffled, with their runs' seeds and the run index as id.
    let order = shuffled(n);
    let factors = ["tank.fill", "maneuver.mean_speed_kmh", "tank.cargo", "seed"];
    let mut table = format!("id,{}\n", factors.join(","));
    for &r in &order {
        let values: Vec<String> = factors.iter().map(|f| csv_value(&runs, f, r)).collect();
        table.push_str(&format!("{r},{}\n", values.join(",")));
    }
    std::fs::write(d.join("X.csv"), &table).unwrap();
    let expected: String = std::iter::once(format!("id,{METRICS}\n"))
        .chain(order.iter().map(|&r| {
            let values: Vec<String> = METRICS.split(',').map(|m| csv_value(&runs, m, r)).collect();
            format!("{r},{}\n", values.join(","))
        }))
        .collect();
    assert!(
        expected.contains(",1,") && expected.contains(",0,"),
        "the grid should both lift a wheel and not:\n{expected}"
    );

    // From a file, with every thread and with one; from standard input to standard output.
    for threads in ["2", "1"] {
        let out = format!("Y{threads}.csv");
        slosh(
            d,
            &[
                "evaluate",
                "base.toml",
                "--points",
                "X.csv",
                "--metrics",
                METRICS,
                "--out",
                &out,
                "--threads",
                threads,
                "--quiet",
            ],
        )
        .expect_code(0);
        assert_eq!(std::fs::read_to_string(d.join(&out)).unwrap(), expected);
    }
    let piped = slosh_with_stdin(
        d,
        &[
            "evaluate",
            "base.toml",
            "--points",
            "-",
            "--metrics",
            METRICS,
            "--out",
            "-",
        ],
        &table,
    );
    piped.expect_code(0);
    assert_eq!(piped.stdout, expected);

    // Parquet in and out: the same values, with their types.
    let pick = |name: &str| -> Column {
        let c = runs.column(name).unwrap();
        let idx = IdxCa::from_vec("i".into(), order.iter().map(|&r| r as IdxSize).collect());
        c.take(&idx).unwrap()
    };
    let mut points = DataFrame::new(
        n,
        vec![
            Column::new(
                "id".into(),
                order.iter().map(|&r| r as i64).collect::<Vec<_>>(),
            ),
            pick("tank.fill"),
            pick("maneuver.mean_speed_kmh"),
            pick("tank.cargo"),
            pick("seed"),
        ],
    )
    .unwrap();
    ParquetWriter::new(std::fs::File::create(d.join("X.parquet")).unwrap())
        .finish(&mut points)
        .unwrap();
    slosh(
        d,
        &[
            "evaluate",
            "base.toml",
            "--points",
            "X.parquet",
            "--metrics",
            METRICS,
            "--out",
            "Y.parquet",
            "--quiet",
        ],
    )
    .expect_code(0);
    let y = read_parquet(&d.join("Y.parquet"));
    assert_eq!(
        strs(&y, "id"),
        order
            .iter()
            .map(|r| Some(r.to_string()))
            .collect::<Vec<_>>()
    );
    for m in METRICS.split(',') {
        let want = pick(m);
        assert!(
            y.column(m).unwrap().equals_missing(&want),
            "{m}: {y}\n{want:?}"
        );
    }
}

#[test]
fn points_without_seeds_are_the_runs_of_the_grid_in_their_order() {
    // A row's seed derives from the study seed and the row index, as every design's run: the
    // grid's cells in the grid's order (one replicate) are the grid's runs.
    let dir = tmp();
    let d = dir.path();
    let grid = GRID.replace("replicates = 2\n", "");
    write_study(d, "grid.toml", &grid);
    slosh(d, &["run", "grid.toml", "--quiet"]).expect_code(0);
    let runs = read_runs(&d.join("out"));
    let mut table = "tank.fill,maneuver.mean_speed_kmh,tank.cargo\n".to_string();
    for r in 0..runs.height() {
        table.push_str(&format!(
            "{},{},{}\n",
            csv_value(&runs, "tank.fill", r),
            csv_value(&runs, "maneuver.mean_speed_kmh", r),
            csv_value(&runs, "tank.cargo", r)
        ));
    }
    std::fs::write(d.join("P.csv"), &table).unwrap();
    let points = base().replace("name = \"grid\"", "name = \"points\"")
        + "[design]\nmethod = \"points\"\nfile = \"P.csv\"\n\n[output]\ndir = \"pts\"\n";
    write_study(d, "points.toml", &points);
    slosh(d, &["run", "points.toml", "--quiet"]).expect_code(0);
    let ran = read_runs(&d.join("pts"));
    assert_eq!(u64s(&ran, "seed"), u64s(&runs, "seed"));
    for m in ["lltr_max", "axle_load_min_rear", "speed_cov"] {
        assert_eq!(f64s(&ran, m), f64s(&runs, m), "{m}");
    }
}

/// A brake-in-turn points study of 30 points with ids, in parts of 4 runs.
fn points_study(d: &Path) -> std::path::PathBuf {
    let mut table = "id,maneuver.radius,tank.fill,tank.cargo\n".to_string();
    for i in 0..30 {
        let cargo = if i % 3 == 0 { "rigid" } else { "sloshing" };
        table.push_str(&format!(
            "p{i},{},{},{cargo}\n",
            40.0 + 2.75 * i as f64,
            0.3 + 0.02 * i as f64
        ));
    }
    std::fs::write(d.join("P.csv"), table).unwrap();
    write_study(
        d,
        "points.toml",
        &brake(
            "",
            "[design]\nkind = \"points\"\nfile = \"P.csv\"\n\n[output]\ndir = \"out\"\nchunk_size = 4",
        ),
    )
}

#[test]
fn a_points_design_runs_resumes_shards_and_merges_like_every_design() {
    let dir = tmp();
    let d = dir.path();
    let study = points_study(d);
    let check = slosh(d, &["check", s(&study)]);
    check.expect_code(0);
    assert!(
        check.stdout.contains("points design: 30 row(s) of P.csv")
            && check.stdout.contains("factor tank.cargo: sloshing, rigid"),
        "{}",
        check.stdout
    );
    slosh(d, &["run", s(&study), "--out", "whole", "--quiet"]).expect_code(0);
    let runs = read_runs(&d.join("whole"));
    assert_eq!(
        names(&runs)[..5],
        ["run", "cell", "replicate", "seed", "id"]
    );
    assert_eq!(strs(&runs, "id")[7], Some("p7".into()));
    let summary = read_parquet(&d.join("whole/summary.parquet"));
    assert_eq!(names(&summary)[..3], ["cell", "id", "maneuver.radius"]);

    // Shards, then a merge; and an interrupted run (a part lost) resumed.
    for k in 1..=3 {
        let shard = format!("{k}/3");
        let mut args = vec!["run", s(&study), "--out", "sharded", "--shard", &shard];
        if k > 1 {
            args.push("--resume");
        }
        args.push("--quiet");
        slosh(d, &args).expect_code(0);
    }
    slosh(d, &["merge", "sharded"]).expect_code(0);
    assert_same_results(&d.join("whole"), &d.join("sharded"));
    std::fs::remove_file(d.join("sharded/runs/part-000003.parquet")).unwrap();
    std::fs::remove_file(d.join("sharded/summary.parquet")).unwrap();
    slosh(
        d,
        &["run", s(&study), "--out", "sharded", "--resume", "--quiet"],
    )
    .expect_code(0);
    assert_same_results(&d.join("whole"), &d.join("sharded"));

    // `simulate --run k` is row k's run; evaluate of the table is the study's runs.
    let sim = slosh(d, &["simulate", s(&study), "--run", "7", "--out", "h.csv"]);
    sim.expect_code(0);
    let text = std::fs::read_to_string(d.join("h.csv")).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let (f, r) = (
        header.iter().position(|h| *h == "lltr_front").unwrap(),
        header.iter().position(|h| *h == "lltr_rear").unwrap(),
    );
    let history_max = text
        .lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            v[f].abs().max(v[r].abs())
        })
        .fold(0.0_f64, f64::max);
    assert_eq!(Some(history_max), f64s(&runs, "lltr_max")[7]);
    let y = slosh(
        d,
        &["evaluate", s(&study), "--points", "P.csv", "--out", "-"],
    );
    y.expect_code(0);
    let lltr = f64s(&runs, "lltr_max");
    for (i, line) in y.stdout.lines().skip(1).enumerate() {
        let (id, value) = line.split_once(',').unwrap();
        assert_eq!(id, format!("p{i}"));
        assert_eq!(Some(value.parse::<f64>().unwrap()), lltr[i]);
    }

    // An edited table is another study: resume, shards and merge refuse it.
    let mut table = std::fs::read_to_string(d.join("P.csv")).unwrap();
    table = table.replace("p29,", "p30,");
    std::fs::write(d.join("P.csv"), table).unwrap();
    let before = tree(d);
    let r = slosh(d, &["run", s(&study), "--out", "whole", "--resume"]);
    r.expect_code(2);
    assert!(r.stderr.contains("different study"), "{}", r.stderr);
    assert_eq!(tree(d), before);
}

#[test]
fn bad_points_are_named_by_row_and_column_and_write_nothing() {
    let study = brake("", "");
    let table = |text: &'static str| move |d: &Path| std::fs::write(d.join("X.csv"), text).unwrap();
    let evaluate = ["evaluate", "{study}", "--points", "X.csv", "--out", "Y.csv"];
    for (text, mentions) in [
        (
            "maneuver.radius,tank.fil\n40,0.5\n",
            &["X.csv", "column \"tank.fil\"", "not a key"][..],
        ),
        (
            "maneuver.radius,tank.fill\n40,0.5\n50,1.5\n",
            &["X.csv", "row 2", "tank.fill = 1.5"][..],
        ),
        (
            "maneuver.radius,tank.fill\n40,NaN\n",
            &["row 1 (line 2)", "column \"tank.fill\"", "finite"][..],
        ),
        (
            "maneuver.radius,tank.fill\n40,\n",
            &["row 1 (line 2)", "column \"tank.fill\"", "missing value"][..],
        ),
        ("", &["X.csv", "empty"][..]),
        (
            "maneuver.radius,tank.fill\n",
            &["X.csv", "a header only"][..],
        ),
        (
            "id,maneuver.radius\na,40\nb,50\na,60\n",
            &["row 3", "column \"id\"", "repeats that of row 1"][..],
        ),
        (
            "maneuver.radius,seed\n40,-1\n",
            &["row 1", "column \"seed\"", "whole number"][..],
        ),
        (
            "maneuver.radius,tank.cargo\n40,water\n",
            &["row 1", "column \"tank.cargo\"", "sloshing, rigid"][..],
        ),
        (
            "maneuver.radius,maneuver.radius\n40,50\n",
            &["column \"maneuver.radius\" appears twice"][..],
        ),
        ("id,seed\na,1\n", &["no factor column"][..]),
        (
            "maneuver.radius,tank.fill\n40,0.5,3\n",
            &["row 1 (line 2)", "3 field(s)"][..],
        ),
    ] {
        rejected(Some(&study), &table(text), &evaluate, mentions);
    }
    let good = table("maneuver.radius\n40\n");
    // A metric that does not exist; an output that is no table; a study with its own design.
    rejected(
        Some(&study),
        &good,
        &[
            "evaluate",
            "{study}",
            "--points",
            "X.csv",
            "--metrics",
            "lltr_max,lltr",
            "--out",
            "Y.csv",
        ],
        &["--metrics \"lltr\"", "lltr_max"],
    );
    rejected(
        Some(&study),
        &good,
        &["evaluate", "{study}", "--points", "X.csv", "--out", "Y.txt"],
        &["--out Y.txt", ".csv or .parquet"],
    );
    rejected(
        Some(&brake("", "[sweep]\n\"maneuver.radius\" = [40.0, 50.0]")),
        &good,
        &evaluate,
        &["bad.toml", "[sweep]", "without [sweep] or [design]"],
    );
    rejected(
        Some(&brake(
            "",
            "[design]\nmethod = \"lhs\"\nsamples = 4\n[design.factors]\n\"tank.fill\" = { uniform = [0.3, 0.6] }",
        )),
        &good,
        &evaluate,
        &["bad.toml", "method = \"lhs\""],
    );
    rejected(
        Some(&study),
        &good,
        &["evaluate", "{study}", "--points", "Z.csv", "--out", "Y.csv"],
        &["--points Z.csv", "cannot read"],
    );
    // A study file's points design, refused by run and check alike.
    for (design, mentions) in [
        (
            "[design]\nmethod = \"points\"",
            &["design.file: missing"][..],
        ),
        (
            "[design]\nmethod = \"points\"\nfile = \"X.csv\"\nsamples = 3",
            &["design.samples", "method = \"points\""][..],
        ),
        (
            "[design]\nmethod = \"points\"\nfile = \"X.csv\"\n[design.factors]\n\"tank.fill\" = { uniform = [0.3, 0.6] }",
            &["design.factors.\"tank.fill\"", "columns of design.file"][..],
        ),
        (
            "[design]\nmethod = \"mc\"\nsamples = 3\nfile = \"X.csv\"\n[design.factors]\n\"tank.fill\" = { uniform = [0.3, 0.6] }",
            &["design.file", "method = \"mc\""][..],
        ),
    ] {
        for args in [
            &["run", "{study}", "--quiet"][..],
            &["check", "{study}"][..],
        ] {
            rejected(Some(&brake("", design)), &good, args, mentions);
        }
    }
    rejected(
        Some(&format!(
            "replicates = 2\n{}",
            brake("", "[design]\nmethod = \"points\"\nfile = \"X.csv\"")
        )),
        &table("maneuver.radius,seed\n40,3\n"),
        &["check", "{study}"],
        &["replicates", "1 for method = \"points\""],
    );
}

/// `slosh evaluate STUDY --points X.csv --metrics METRICS --out -` in `d`: its rows, split.
fn evaluate_rows(d: &Path, study: &Path, table: &str, metrics: &str) -> Vec<Vec<String>> {
    std::fs::write(d.join("X.csv"), table).unwrap();
    let r = slosh(
        d,
        &[
            "evaluate",
            s(study),
            "--points",
            "X.csv",
            "--metrics",
            metrics,
            "--out",
            "-",
            "--quiet",
        ],
    );
    r.expect_code(0);
    r.stdout
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

#[test]
fn ids_are_kept_verbatim_even_when_they_start_with_a_hash() {
    let d = tmp();
    let study = write_study(d.path(), "b.toml", &brake("", ""));
    let table = "id,maneuver.radius,tank.fill\na,40,0.5\n#b,50,0.6\n\" c \",60,0.7\n";
    let rows = evaluate_rows(d.path(), &study, table, "lltr_max");
    let ids: Vec<&str> = rows.iter().map(|r| r[0].as_str()).collect();
    assert_eq!(ids, ["a", "#b", " c "]);
    // The row that starts with '#' is a run like the others: the same as alone.
    let alone = evaluate_rows(
        d.path(),
        &study,
        "maneuver.radius,tank.fill\n50,0.6\n",
        "lltr_max",
    );
    assert_eq!(rows[1][1], alone[0][1]);
    // A header that starts with '#' is a header, not a comment.
    std::fs::write(d.path().join("H.csv"), "#id,tank.fill\n1,0.5\n").unwrap();
    let r = slosh(
        d.path(),
        &["evaluate", s(&study), "--points", "H.csv", "--out", "-"],
    );
    r.expect_code(2);
    assert!(r.stderr.contains("column \"#id\""), "{}", r.stderr);
    // A study's table counts the row too.
    std::fs::write(d.path().join("P.csv"), table).unwrap();
    let points = write_study(
        d.path(),
        "p.toml",
        &brake("", "[design]\nmethod = \"points\"\nfile = \"P.csv\""),
    );
    let r = slosh(d.path(), &["check", s(&points)]);
    r.expect_code(0);
    assert!(r.stdout.contains("3 row(s) of P.csv"), "{}", r.stdout);
}

#[test]
fn a_whole_tank_fill_never_undoes_a_compartments_fill_whatever_the_order() {
    let d = tmp();
    let geo = write_study(
        d.path(),
        "geo.toml",
        "name = \"geo3\"\nseed = 1\n[tank]\nslosh_model = \"geometric\"\ncompartments = 3\n\
         fills = [0.8, 0.8, 0.8]\n[maneuver]\nkind = \"steady-state\"\ndeceleration = 0.0\n",
    );
    let metrics = "srt_g,tank.fill_2";
    let after = evaluate_rows(
        d.path(),
        &geo,
        "id,tank.fill_2,tank.fill\na,0.0,0.8\n",
        metrics,
    );
    let before = evaluate_rows(
        d.path(),
        &geo,
        "id,tank.fill,tank.fill_2\na,0.8,0.0\n",
        metrics,
    );
    let full = evaluate_rows(d.path(), &geo, "id,tank.fill\na,0.8\n", metrics);
    assert_eq!(after, before);
    assert_eq!(after[0][2], "0.0");
    assert_ne!(
        after[0][1], full[0][1],
        "the empty middle compartment was not simulated"
    );
    // A sweep with the keys in that order: two cells, two thresholds.
    let sweep = write_study(
        d.path(),
        "sweep.toml",
        "name = \"geo3s\"\nseed = 1\n[tank]\nslosh_model = \"geometric\"\ncompartments = 3\n\
         fills = [0.8, 0.8, 0.8]\n[maneuver]\nkind = \"steady-state\"\ndeceleration = 0.0\n\
         [sweep]\n\"tank.fill_2\" = [0.0, 0.8]\n\"tank.fill\" = [0.8]\n",
    );
    let out = d.path().join("S");
    slosh(d.path(), &["run", s(&sweep), "--out", s(&out), "--quiet"]).expect_code(0);
    let runs = read_runs(&out);
    let srt = f64s(&runs, "srt_g");
    let fill_2 = f64s(&runs, "tank.fill_2");
    let k = |f: f64| (0..runs.height()).find(|&k| fill_2[k] == Some(f)).unwrap();
    assert_eq!(srt[k(0.0)].unwrap().to_string(), after[0][1]);
    assert_eq!(srt[k(0.8)].unwrap().to_string(), full[0][1]);
}

#[test]
fn a_tables_rows_decide_its_compartments_and_their_fills() {
    let d = tmp();
    let geo1 = write_study(
        d.path(),
        "geo1.toml",
        "name = \"geo1\"\nseed = 1\n[tank]\nslosh_model = \"geometric\"\nfill = 0.6\n\
         [maneuver]\nkind = \"steady-state\"\ndeceleration = 0.0\n",
    );
    let rows = evaluate_rows(
        d.path(),
        &geo1,
        "tank.compartments,tank.fill_3\n3,0.5\n3,0.2\n",
        "srt_g,tank.fill_3",
    );
    assert_eq!(rows.len(), 2);
    assert_eq!((rows[0][2].as_str(), rows[1][2].as_str()), ("0.5", "0.2"));
    // A row that names a compartment its tank lacks is refused by its row.
    rejected(
        Some(
            "name = \"geo1\"\nseed = 1\n[tank]\nslosh_model = \"geometric\"\nfill = 0.6\n\
             [maneuver]\nkind = \"steady-state\"\ndeceleration = 0.0\n",
        ),
        &|d: &Path| {
            std::fs::write(
                d.join("X.csv"),
                "tank.compartments,tank.fill_3\n3,0.5\n1,0.2\n",
            )
            .unwrap()
        },
        &["evaluate", "{study}", "--points", "X.csv", "--out", "Y.csv"],
        &["X.csv: row 2", "tank.compartments = 1.0", "tank.fill_3"],
    );
    // A sweep checks a compartment's fill on the largest tank it has.
    let sweep = write_study(
        d.path(),
        "sweep.toml",
        "name = \"geo3s\"\nseed = 1\n[tank]\nslosh_model = \"geometric\"\nfill = 0.6\n\
         [maneuver]\nkind = \"steady-state\"\ndeceleration = 0.0\n\
         [sweep]\n\"tank.compartments\" = [3, 4]\n\"tank.fill_3\" = [0.2, 0.5]\n",
    );
    slosh(d.path(), &["check", s(&sweep)]).expect_code(0);
}

#[test]
fn table_errors_name_the_table_the_row_and_the_line_it_starts_on() {
    let study = brake("", "");
    let table = |text: &'static str| move |d: &Path| std::fs::write(d.join("X.csv"), text).unwrap();
    let evaluate = ["evaluate", "{study}", "--points", "X.csv", "--out", "Y.csv"];
    for (text, mentions) in [
        (
            "id,tank.fill\na,0.5\n\n\nb,0.6\nc,\n",
            &["X.csv: row 3 (line 6)", "column \"tank.fill\"", "missing"][..],
        ),
        (
            "id,tank.fill\n\"a\nb\",0.5\nc,x\n",
            &["X.csv: row 2 (line 4)", "\"x\""][..],
        ),
        (
            "id,tank.fill\na,0.5\n\nb,0.6\na,0.7\n",
            &["X.csv: row 3 (line 5)", "repeats that of row 1"][..],
        ),
        (
            "tank.density\n1e300\n",
            &["X.csv: row 1 (tank.density = 1e300)"][..],
        ),
    ] {
        rejected(Some(&study), &table(text), &evaluate, mentions);
    }
    // A value its key refuses is named by the table's row and column.
    let geo = "name = \"geo1\"\nseed = 1\n[tank]\nslosh_model = \"geometric\"\nfill = 0.6\n\
               [maneuver]\nkind = \"steady-state\"\ndeceleration = 0.0\n";
    rejected(
        Some(geo),
        &table("tank.compartments\n2\n2.5\n"),
        &evaluate,
        &["X.csv: row 2", "tank.compartments = 2.5", "whole number"],
    );
}

#[test]
fn a_studys_table_is_a_file_never_standard_input() {
    for args in [
        &["check", "{study}"][..],
        &["run", "{study}", "--out", "{dir}/R", "--quiet"][..],
    ] {
        rejected(
            Some(&brake("", "[design]\nmethod = \"points\"\nfile = \"-\"")),
            &|_: &Path| {},
            args,
            &["design.file = \"-\"", "slosh evaluate --points -"],
        );
    }
}

#[test]
fn evaluate_refuses_what_it_could_only_fail_on_after_computing() {
    let study = brake("", "");
    let good = |d: &Path| std::fs::write(d.join("X.csv"), "maneuver.radius\n40\n").unwrap();
    rejected(
        Some(&study),
        &good,
        &[
            "evaluate",
            "{study}",
            "--points",
            "X.csv",
            "--metrics",
            "lltr_max,lltr_max",
            "--out",
            "-",
        ],
        &["--metrics \"lltr_max\"", "given twice"],
    );
    rejected(
        Some(&study),
        &good,
        &[
            "evaluate",
            "{study}",
            "--points",
            "X.csv",
            "--out",
            "-",
            "--threads",
            "0",
        ],
        &["--threads", "0"],
    );
    // A folder yet to make is made, once the points are computed.
    let d = tmp();
    let path = write_study(d.path(), "b.toml", &study);
    good(d.path());
    slosh(
        d.path(),
        &[
            "evaluate",
            s(&path),
            "--points",
            "X.csv",
            "--out",
            "nodir/sub/y.csv",
            "--quiet",
        ],
    )
    .expect_code(0);
    let text = std::fs::read_to_string(d.path().join("nodir/sub/y.csv")).unwrap();
    assert!(text.starts_with("id,lltr_max\n0,"), "{text}");
}
