//! Figures and tables: `plot` and `show`, their options and what they refuse.

use crate::common::*;
use crate::support::*;
use std::path::Path;

#[test]
fn plot_draws_every_variant_at_the_figure_size() {
    let dir = tmp();
    let study = write_study(dir.path(), "p.toml", &three_factor_study());
    let out = dir.path().join("res");
    slosh(dir.path(), &["run", s(&study), "--out", s(&out), "--quiet"]).expect_code(0);
    // The spacing of the levels is recorded in the manifest, for the log axis.
    let factors = manifest(&out)["factors"].clone();
    assert_eq!(factors[0]["log_spaced"], true, "{factors}");
    assert!(factors[1].get("log_spaced").is_none(), "{factors}");

    let r = slosh(dir.path(), &["plot", s(&out)]);
    r.expect_code(0);
    assert_eq!(png_size(&out.join("summary.png")), (1200, 800));
    assert!(r.stdout.contains("summary.png"), "{}", r.stdout);
    let variants: [(&str, &[&str]); 8] = [
        ("lines.png", &["--x", "maneuver.radius"]),
        ("lines.svg", &["--x", "maneuver.radius"]),
        (
            "by.png",
            &[
                "--by",
                "tank.cargo",
                "--at",
                "tank.fill=0.6",
                "--metric",
                "lltr_rear_max",
            ],
        ),
        ("by.svg", &["--by", "tank.fill", "--at", "tank.cargo=rigid"]),
        (
            "cargo.png",
            &[
                "--x",
                "tank.cargo",
                "--by",
                "tank.fill",
                "--at",
                "maneuver.radius=60",
            ],
        ),
        (
            "heat.png",
            &[
                "--heatmap",
                "tank.fill",
                "--at",
                "tank.cargo=sloshing",
                "--stat",
                "p_wheel_lift",
            ],
        ),
        (
            "heat.svg",
            &[
                "--x",
                "tank.fill",
                "--heatmap",
                "maneuver.radius",
                "--at",
                "tank.cargo=rigid",
            ],
        ),
        (
            "cargo-heat.png",
            &[
                "--x",
                "tank.cargo",
                "--heatmap",
                "tank.fill",
                "--at",
                "maneuver.radius=30",
                "--stat",
                "max",
            ],
        ),
    ];
    for (name, args) in variants {
        let file = dir.path().join(name);
        let mut argv = vec!["plot", s(&out), "--out", s(&file)];
        argv.extend_from_slice(args);
        let r = slosh(dir.path(), &argv);
        r.expect_code(0);
        let size = if name.ends_with(".svg") {
            svg_size(&file)
        } else {
            png_size(&file)
        };
        assert_eq!(size, (1200, 800), "{name}: {args:?}");
    }
    for (args, mention) in [
        (&["--x", "tank.colour"][..], "tank.colour"),
        (&["--by", "tank.cargo"][..], "--at tank.fill"),
        (&["--heatmap", "tank.fill"][..], "--at tank.cargo"),
        (&["--at", "tank.fill=0.5"][..], "0.4, 0.6"),
        (&["--metric", "lltr_min"][..], "lltr_front_max"),
        (&["--out", "fig.jpg"][..], ".svg"),
    ] {
        let mut argv = vec!["plot", s(&out)];
        argv.extend_from_slice(args);
        let r = slosh(dir.path(), &argv);
        r.expect_code(2);
        assert!(r.stderr.contains(mention), "{args:?}: {}", r.stderr);
    }
    slosh(dir.path(), &["plot", s(dir.path())]).expect_code(2);
}

#[test]
fn show_prints_the_cells_also_from_the_parts_of_a_running_study() {
    let dir = tmp();
    let study = write_study(dir.path(), "p.toml", &three_factor_study());
    let out = dir.path().join("res");
    // At most 20 cells: `run` ends with the table.
    let r = slosh(dir.path(), &["run", s(&study), "--out", s(&out)]);
    r.expect_code(0);
    let header = "maneuver.radius  tank.fill  tank.cargo  n  lltr_max_mean  lltr_max_p05  \
                  lltr_max_p95  lltr_max_max  p_wheel_lift  n_failed";
    assert!(r.stdout.contains(header), "{}", r.stdout);
    assert!(
        !slosh(
            dir.path(),
            &[
                "run",
                s(&study),
                "--out",
                s(&dir.path().join("q")),
                "--quiet"
            ]
        )
        .stdout
        .contains("lltr_max_mean")
    );

    let shown = slosh(dir.path(), &["show", s(&out)]);
    shown.expect_code(0);
    let lines: Vec<&str> = shown.stdout.lines().collect();
    assert_eq!(lines[0], header);
    assert_eq!(lines.len(), 13, "{}", shown.stdout);
    // Names as the study writes them, numbers rounded for people (60, not 60.00000000000001).
    assert!(
        lines[1].starts_with("             30        0.4  sloshing    2"),
        "{}",
        lines[1]
    );
    assert!(
        lines.iter().any(|l| l.trim_start().starts_with("60 ")),
        "{}",
        shown.stdout
    );

    // CSV: every digit, the same numbers as summary.parquet.
    let csv = slosh(
        dir.path(),
        &["show", s(&out), "--csv", "--by", "tank.cargo"],
    );
    csv.expect_code(0);
    let rows: Vec<Vec<&str>> = csv.stdout.lines().map(|l| l.split(',').collect()).collect();
    assert_eq!(
        rows[0][..4],
        ["tank.cargo", "maneuver.radius", "tank.fill", "n"]
    );
    assert!(rows[1..7].iter().all(|r| r[0] == "sloshing"));
    assert!(rows[7..].iter().all(|r| r[0] == "rigid"));
    let summary = read_parquet(&out.join("summary.parquet"));
    let means = f64s(&summary, "lltr_max_mean");
    let shown_means: Vec<f64> = rows[1..].iter().map(|r| r[4].parse().unwrap()).collect();
    let mut expected: Vec<f64> = means.iter().map(|m| m.unwrap()).collect();
    // Cells alternate sloshing/rigid in cell order; grouped, the sloshing ones come first.
    let (slosh_cells, rigid): (Vec<_>, Vec<_>) = expected
        .drain(..)
        .enumerate()
        .partition(|(i, _)| i % 2 == 0);
    let expected: Vec<f64> = slosh_cells
        .into_iter()
        .chain(rigid)
        .map(|(_, m)| m)
        .collect();
    assert_eq!(shown_means, expected);

    // While a study runs (here: its summary is missing or older than a part), `show` works
    // from the parts written so far and writes nothing.
    std::fs::remove_file(out.join("summary.parquet")).unwrap();
    let before = snapshot(&out);
    let partial = slosh(dir.path(), &["show", s(&out), "--metric", "lltr_front_max"]);
    partial.expect_code(0);
    assert!(
        partial.stdout.contains("lltr_front_max_p95"),
        "{}",
        partial.stdout
    );
    assert!(
        partial
            .stderr
            .contains("from the 1 of 1 part written so far"),
        "{}",
        partial.stderr
    );
    assert_eq!(snapshot(&out), before, "show wrote into the results folder");
    slosh(
        dir.path(),
        &["plot", s(&out), "--out", s(&dir.path().join("partial.png"))],
    )
    .expect_code(0);

    for (args, mention) in [
        (&["--by", "tank.colour"][..], "tank.colour"),
        (&["--metric", "nope"][..], "lltr_max"),
    ] {
        let mut argv = vec!["show", s(&out)];
        argv.extend_from_slice(args);
        let r = slosh(dir.path(), &argv);
        r.expect_code(2);
        assert!(r.stderr.contains(mention), "{args:?}: {}", r.stderr);
    }
    slosh(dir.path(), &["show", s(dir.path())]).expect_code(2);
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
fn plot_out_never_overwrites_a_file_slosh_did_not_write() {
    let dir = tmp();
    results_folder(dir.path(), "t");
    let res = dir.path().join("res");
    // The user's files are refused without --force, and left as they were.
    for name in ["user.png", "user.svg"] {
        let mine = |d: &Path| {
            results_folder(d, "t");
            std::fs::write(d.join(name), "my precious").unwrap();
        };
        rejected(
            None,
            &mine,
            &["plot", "{dir}/res", "--out", &format!("{{dir}}/{name}")],
            &["--out", name, "--force"],
        );
    }
    let user = dir.path().join("user.png");
    std::fs::write(&user, "my precious").unwrap();
    slosh(dir.path(), &["plot", s(&res), "--out", s(&user), "--force"]).expect_code(0);
    assert!(is_png(&user));
    // plot's own figure in the results folder is redrawn in place, as PNG or SVG.
    for _ in 0..2 {
        slosh(dir.path(), &["plot", s(&res)]).expect_code(0);
        slosh(
            dir.path(),
            &["plot", s(&res), "--out", s(&res.join("summary.svg"))],
        )
        .expect_code(0);
    }
    assert!(is_png(&res.join("summary.png")));
    // A device, a link to one, or a folder of the system: refused even with --force.
    let device = |d: &Path| {
        results_folder(d, "t");
        std::os::unix::fs::symlink("/dev/null", d.join("null.png")).unwrap();
    };
    rejected(
        None,
        &device,
        &["plot", "{dir}/res", "--out", "{dir}/null.png", "--force"],
        &["--out", "null.png", "not a regular file"],
    );
    let existed = Path::new("/dev/null.png").exists();
    for (out, mention) in [("/dev/null.png", "/dev"), ("/proc/self/x.png", "/proc")] {
        let r = slosh(dir.path(), &["plot", s(&res), "--out", out, "--force"]);
        if !existed && Path::new("/dev/null.png").exists() {
            std::fs::remove_file("/dev/null.png").unwrap();
        }
        r.expect_code(2);
        assert!(r.stderr.contains(mention), "{out}: {}", r.stderr);
    }
}

#[test]
fn plot_at_filters_that_leave_no_cell_exit_2() {
    let folder = |d: &Path| {
        let study = write_study(d, "p.toml", &three_factor_study());
        slosh(
            d,
            &["run", s(&study), "--out", s(&d.join("res")), "--quiet"],
        )
        .expect_code(0);
    };
    rejected(
        None,
        &folder,
        &[
            "plot",
            "{dir}/res",
            "--at",
            "tank.fill=0.4",
            "--at",
            "tank.fill=0.6",
            "--out",
            "{dir}/d.png",
        ],
        &["--at", "no cell", "tank.fill = 0.4", "0.6"],
    );
    rejected(
        None,
        &folder,
        &[
            "plot",
            "{dir}/res",
            "--heatmap",
            "tank.fill",
            "--at",
            "tank.cargo=rigid",
            "--at",
            "tank.cargo=sloshing",
            "--out",
            "{dir}/m.png",
        ],
        &["--at", "no cell", "tank.cargo = rigid", "sloshing"],
    );
}

#[test]
fn show_and_plot_refuse_parts_of_another_study() {
    let mixed = |d: &Path| {
        results_folder(d, "t");
        let other = d.join("c.toml");
        std::fs::write(
            &other,
            folder_study("t").replace("duration = 8.0", "duration = 8.0\n[tank]\nfill = 0.9"),
        )
        .unwrap();
        slosh(d, &["run", s(&other), "--out", s(&d.join("c")), "--quiet"]).expect_code(0);
        std::fs::copy(
            d.join("c/runs/part-000000.parquet"),
            d.join("res/runs/part-000000.parquet"),
        )
        .unwrap();
    };
    for args in [
        &["show", "{dir}/res"][..],
        &["show", "{dir}/res", "--csv"][..],
        &["plot", "{dir}/res", "--out", "{dir}/f.png"][..],
        &["plot", "{dir}/res"][..],
    ] {
        rejected(
            None,
            &mixed,
            args,
            &["part-000000.parquet", "does not belong"],
        );
    }
}

/// A study of 5 radii x 16 fills, one run per cell (80 cells): more cells than `show`
/// prints by default, more lines than `plot` tells apart.
fn eighty_cell_study() -> String {
    brake_in_turn_study(
        "wide",
        "[sweep]\n\"maneuver.radius\" = { linspace = [40.0, 120.0, 5] }\n\
         \"tank.fill\" = { linspace = [0.3, 0.9, 16] }\n",
    )
}

#[test]
fn show_prints_a_bounded_table_sorted_and_filtered_and_says_what_it_left_out() {
    let dir = tmp();
    let study = write_study(dir.path(), "w.toml", &eighty_cell_study());
    let out = dir.path().join("res");
    slosh(dir.path(), &["run", s(&study), "--out", s(&out), "--quiet"]).expect_code(0);

    // The default table: 50 rows in cell order, and a word on the other 30.
    let r = slosh(dir.path(), &["show", s(&out)]);
    r.expect_code(0);
    assert_eq!(r.stdout.lines().count(), 1 + 50, "{}", r.stdout);
    assert!(
        r.stderr
            .contains("50 of 80 cells shown, 30 left out: --limit N or --all for more"),
        "{}",
        r.stderr
    );
    let all = slosh(dir.path(), &["show", s(&out), "--all"]);
    all.expect_code(0);
    assert_eq!(all.stdout.lines().count(), 1 + 80);
    // Nothing left out: stderr names the liquids and nothing else.
    assert!(
        all.stderr.lines().count() == 1 && all.stderr.starts_with("liquid: "),
        "{}",
        all.stderr
    );
    assert!(
        all.stdout.starts_with(&r.stdout),
        "the first 50 rows differ"
    );
    // CSV: every row unless limited.
    let csv = slosh(dir.path(), &["show", s(&out), "--csv"]);
    assert_eq!(csv.stdout.lines().count(), 1 + 80);
    let csv = slosh(dir.path(), &["show", s(&out), "--csv", "--limit", "7"]);
    assert_eq!(csv.stdout.lines().count(), 1 + 7);
    assert!(csv.stderr.contains("73 left out"), "{}", csv.stderr);

    // The five worst cells, largest max first: the largest of every cell's max.
    let r = slosh(
        dir.path(),
        &[
            "show",
            s(&out),
            "--csv",
            "--sort",
            "lltr_max_max",
            "--desc",
            "--limit",
            "5",
        ],
    );
    r.expect_code(0);
    let rows: Vec<Vec<&str>> = r.stdout.lines().map(|l| l.split(',').collect()).collect();
    let column = rows[0].iter().position(|c| *c == "lltr_max_max").unwrap();
    let top: Vec<f64> = rows[1..]
        .iter()
        .map(|r| r[column].parse().unwrap())
        .collect();
    let every: Vec<f64> = {
        let whole = slosh(dir.path(), &["show", s(&out), "--csv"]).stdout;
        let rows: Vec<Vec<&str>> = all_csv_rows(&whole);
        let mut v: Vec<f64> = rows[1..]
            .iter()
            .map(|r| r[column].parse().unwrap())
            .collect();
        v.sort_by(|a, b| b.total_cmp(a));
        v
    };
    assert_eq!(top, every[..5], "{}", r.stdout);

    // --where: a factor's level as printed, a statistic by number.
    let r = slosh(
        dir.path(),
        &[
            "show",
            s(&out),
            "--csv",
            "--where",
            "maneuver.radius=60",
            "--where",
            "tank.fill >= 0.5",
        ],
    );
    r.expect_code(0);
    let rows = all_csv_rows(&r.stdout);
    // Fills from 0.5 up among 16 from 0.3 to 0.9 (0.3 + 0.04 k): k = 5 .. 15.
    assert_eq!(rows.len(), 1 + 11, "{}", r.stdout);
    assert!(rows[1..].iter().all(|r| r[0] == "60"), "{}", r.stdout);
    assert!(
        r.stderr
            .contains("11 cells (of 80 cells in all) meeting --where"),
        "{}",
        r.stderr
    );

    for (args, mention) in [
        (&["--where", "tank.fill"][..], "expected KEY OP VALUE"),
        (&["--where", "maneuver.radius=61"][..], "has no level 61"),
        (
            &["--where", "tank.colour=3"][..],
            "tank.colour is not a column",
        ),
        (
            &["--sort", "tank.colour"][..],
            "--sort tank.colour: not a column",
        ),
        (&["--limit", "0"][..], "--limit"),
        (&["--desc"][..], "--sort"),
        (&["--all", "--limit", "3"][..], "--limit"),
    ] {
        let mut argv = vec!["show", s(&out)];
        argv.extend_from_slice(args);
        let r = slosh(dir.path(), &argv);
        r.expect_code(2);
        assert!(r.stderr.contains(mention), "{args:?}: {}", r.stderr);
        assert_eq!(r.stdout, "", "{args:?}");
    }
}

fn all_csv_rows(text: &str) -> Vec<Vec<&str>> {
    text.lines().map(|l| l.split(',').collect()).collect()
}

#[test]
fn plot_pools_more_lines_than_a_legend_tells_apart() {
    let dir = tmp();
    let study = write_study(dir.path(), "w.toml", &eighty_cell_study());
    let out = dir.path().join("res");
    slosh(dir.path(), &["run", s(&study), "--out", s(&out), "--quiet"]).expect_code(0);
    // 16 fills: one line per fill would be 16 lines; they are pooled into one.
    let fig = dir.path().join("pooled.svg");
    let r = slosh(dir.path(), &["plot", s(&out), "--out", s(&fig)]);
    r.expect_code(0);
    let svg = std::fs::read_to_string(&fig).unwrap();
    assert!(
        svg.contains("pooled over tank.fill: 16 cells per point"),
        "no pooling note in the title"
    );
    assert!(svg.contains("lowest p05 to highest p95 of the cells"));
    assert!(
        !svg.contains("tank.fill = 0.3"),
        "a line per fill was drawn"
    );
    // Five fills at one radius are still lines of their own.
    let fig = dir.path().join("lines.svg");
    slosh(
        dir.path(),
        &["plot", s(&out), "--x", "tank.fill", "--out", s(&fig)],
    )
    .expect_code(0);
    let svg = std::fs::read_to_string(&fig).unwrap();
    assert!(svg.contains("maneuver.radius = 40"), "no line per radius");
    assert!(!svg.contains("pooled over"));
}
