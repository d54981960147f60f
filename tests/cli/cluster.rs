//! The cluster: shards and `submit`.

use crate::common::*;
use crate::support::*;

#[test]
fn bad_shards_are_rejected() {
    for shard in ["3/2", "0/2", "x", "1/0", "2"] {
        assert_rejected(
            Some(&valid_study()),
            &["--shard", shard],
            &[&format!("--shard {shard}"), "K/N"],
        );
    }
}

#[test]
fn submit_dry_run_prints_the_scripts_and_creates_nothing() {
    let dir = tmp();
    let study = write_study(dir.path(), "study.toml", &small_random_study());
    let out = dir.path().join("res");
    let before = listing(dir.path());
    let r = slosh(
        dir.path(),
        &[
            "submit",
            s(&study),
            "--shards",
            "4",
            "--out",
            s(&out),
            "--dry-run",
        ],
    );
    r.expect_code(0);
    for needle in [
        "#!/bin/bash",
        "#SBATCH --array=0-3",
        "--shard $((SLURM_ARRAY_TASK_ID+1))/4 --resume",
        "--dependency=afterok",
        " merge ",
        s(&study),
        s(&out),
    ] {
        assert!(r.stdout.contains(needle), "no {needle:?} in:\n{}", r.stdout);
    }
    assert!(!out.exists(), "--dry-run created {}", out.display());
    assert_eq!(listing(dir.path()), before, "--dry-run created files");
    slosh(
        dir.path(),
        &["submit", s(&study), "--shards", "0", "--dry-run"],
    )
    .expect_code(2);
}

#[test]
fn the_merge_of_a_sharded_sensitivity_study_computes_its_indices() {
    let dir = tmp();
    let d = dir.path();
    let text = brake(
        "",
        "[design]\nmethod = \"saltelli\"\nsamples = 16\n[design.factors]\n\
         \"tank.fill\" = { uniform = [0.3, 0.9] }\n\
         \"maneuver.radius\" = { uniform = [40.0, 100.0] }\n\
         [analysis]\nresamples = 20\n[output]\nchunk_size = 16",
    );
    let study = write_study(d, "s.toml", &text);
    let out = d.join("res");
    for shard in ["1/2", "2/2"] {
        slosh(
            d,
            &[
                "run",
                s(&study),
                "--out",
                s(&out),
                "--shard",
                shard,
                "--resume",
                "--quiet",
            ],
        )
        .expect_code(0);
    }
    assert!(!out.join("sensitivity.parquet").exists());
    let r = slosh(d, &["merge", s(&out)]);
    r.expect_code(0);
    assert!(r.stdout.contains("Sobol'"), "{}", r.stdout);
    // The same indices as an unsharded run.
    let whole = d.join("whole");
    slosh(d, &["run", s(&study), "--out", s(&whole), "--quiet"]).expect_code(0);
    for file in ["sensitivity.parquet", "sensitivity.png"] {
        assert!(out.join(file).is_file(), "{file}");
    }
    assert!(
        read_parquet(&out.join("sensitivity.parquet"))
            .equals_missing(&read_parquet(&whole.join("sensitivity.parquet")))
    );
    // The merge job of `slosh submit` is that merge.
    let r = slosh(d, &["submit", s(&study), "--shards", "2", "--dry-run"]);
    r.expect_code(0);
    assert!(r.stdout.contains(" merge "), "{}", r.stdout);
}

#[test]
fn submit_caps_the_shards_at_the_parts() {
    let dir = tmp();
    // 24 runs in parts of 5: 5 parts.
    let study = write_study(dir.path(), "study.toml", &small_random_study());
    let r = slosh(
        dir.path(),
        &["submit", s(&study), "--shards", "1000000", "--dry-run"],
    );
    r.expect_code(0);
    assert!(r.stdout.contains("#SBATCH --array=0-4\n"), "{}", r.stdout);
    assert!(r.stdout.contains("/5 --resume"), "{}", r.stdout);
    assert!(
        r.stderr.contains("--shards 1000000") && r.stderr.contains("5 part"),
        "{}",
        r.stderr
    );
}

/// A brake-in-turn study of short runs with `tables` appended.
fn short_runs(tables: &str) -> String {
    format!(
        "name = \"scale\"\nseed = 1\n\n[solver]\ndt = 0.01\n\n[maneuver]\nkind = \
         \"brake-in-turn\"\nradius = 60.0\nduration = 8.0\n\n{tables}\n"
    )
}

#[test]
fn ten_million_cells_and_four_million_saltelli_runs_pass_check() {
    let dir = tmp();
    let grid = write_study(
        dir.path(),
        "grid.toml",
        &short_runs(
            "[sweep]\n\"maneuver.radius\" = { linspace = [40.0, 120.0, 1000] }\n\
             \"tank.fill\" = { linspace = [0.3, 0.9, 100] }\n\
             \"maneuver.deceleration\" = { linspace = [1.0, 4.0, 100] }\n\n\
             [output]\nchunk_size = 65536",
        ),
    );
    let r = slosh(dir.path(), &["check", s(&grid)]);
    r.expect_code(0);
    assert!(r.stdout.contains("= 10000000 run(s)"), "{}", r.stdout);
    // The summary holds a batch of cells at a time, not ten million.
    assert!(
        r.stdout.contains("274.7 MB for the summary"),
        "{}",
        r.stdout
    );
    assert!(r.stdout.contains("needs: about"), "{}", r.stdout);
    let saltelli = write_study(
        dir.path(),
        "saltelli.toml",
        &short_runs(
            "[design]\nmethod = \"saltelli\"\nsamples = 65536\nscrambles = 13\n\n\
             [design.factors]\n\"maneuver.radius\" = { uniform = [40.0, 120.0] }\n\
             \"tank.fill\" = { uniform = [0.3, 0.9] }\n\
             \"maneuver.deceleration\" = { uniform = [1.0, 4.0] }\n\n\
             [output]\nchunk_size = 65536",
        ),
    );
    let r = slosh(dir.path(), &["check", s(&saltelli)]);
    r.expect_code(0);
    assert!(r.stdout.contains("= 4259840 runs"), "{}", r.stdout);
}

#[test]
fn a_study_that_needs_more_disk_than_is_free_is_refused_before_anything_is_written() {
    // 10^12 runs: 74 TB of parts.
    let study = format!(
        "replicates = 999999999999\n{}",
        short_runs("[output]\nchunk_size = 1048576")
    );
    let none = |_: &std::path::Path| {};
    rejected(
        Some(&study),
        &none,
        &["run", "{study}", "--out", "{dir}/out", "--quiet"],
        &["bad.toml", "TB of disk space under", "available", "--out"],
    );
    let dir = tmp();
    let path = write_study(dir.path(), "big.toml", &study);
    let r = slosh(dir.path(), &["check", s(&path)]);
    r.expect_code(0);
    assert!(r.stdout.contains("slosh run refuses it"), "{}", r.stdout);
}
