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
