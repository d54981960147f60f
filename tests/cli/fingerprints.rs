//! The study fingerprint is pinned: every shipped study's is in `tests/fingerprints.csv`, so
//! that a change that moves one (a refactoring of the types that hold a study, a new key) is
//! seen, and a change of format ([`FINGERPRINT_FORMAT`]) refuses the older folders by name.
//! After a deliberate change of what the runs compute, re-derive the table with
//! `SLOSH_BLESS_FINGERPRINTS=1 cargo test --release --test cli fingerprint` and say why.

use crate::common::*;
use crate::support::tmp;
use slosh_runner::study::Study;
use slosh_runner::study::fingerprint::{FINGERPRINT_FORMAT, canonical_text};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn shipped_studies(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            shipped_studies(&path, out);
        } else if path.extension().is_some_and(|e| e == "toml") {
            out.push(path);
        }
    }
}

#[test]
fn every_shipped_study_keeps_its_pinned_fingerprint() {
    let mut paths = Vec::new();
    shipped_studies(&root().join("studies"), &mut paths);
    // Its table of points is written by its bench.sh beside a copy of it.
    paths.retain(|p| !p.ends_with("studies/throughput/evaluate/points.toml"));
    paths.sort();
    let found: BTreeMap<String, String> = paths
        .iter()
        .map(|p| {
            let study = Study::load(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            let name = p.strip_prefix(root()).unwrap().display().to_string();
            (name, study.fingerprint())
        })
        .collect();
    let table = root().join("tests/fingerprints.csv");
    if std::env::var_os("SLOSH_BLESS_FINGERPRINTS").is_some() {
        let mut text = String::from("study,fingerprint\n");
        for (name, fp) in &found {
            text.push_str(&format!("{name},{fp}\n"));
        }
        std::fs::write(&table, text).unwrap();
    }
    let pinned: BTreeMap<String, String> = std::fs::read_to_string(&table)
        .unwrap()
        .lines()
        .skip(1)
        .filter(|l| !l.is_empty())
        .map(|l| {
            let (name, fp) = l.split_once(',').unwrap();
            (name.to_string(), fp.to_string())
        })
        .collect();
    let mut differences = Vec::new();
    for (name, fp) in &found {
        match pinned.get(name) {
            None => differences.push(format!("{name}: not pinned ({fp})")),
            Some(p) if p != fp => differences.push(format!("{name}: {p} -> {fp}")),
            Some(_) => {}
        }
    }
    for name in pinned.keys().filter(|n| !found.contains_key(*n)) {
        differences.push(format!("{name}: pinned but no longer shipped"));
    }
    assert!(
        differences.is_empty(),
        "fingerprints moved:\n{}",
        differences.join("\n")
    );
    assert!(
        found
            .values()
            .all(|fp| fp.starts_with(&format!("v{FINGERPRINT_FORMAT}-")))
    );
}

/// The fingerprint follows what the runs compute, not how the study was written.
#[test]
fn a_fingerprint_follows_the_resolved_study_not_its_spelling() {
    let dir = tmp();
    let base = brake_in_turn_study("fp", "");
    let study = |text: &str| {
        let path = write_study(dir.path(), "s.toml", text);
        Study::load(&path).unwrap()
    };
    let a = study(&base);
    // A default written out (the solver's scheme): the same study.
    let b = study(&format!("{base}\n[solver]\nscheme = \"exact-foh\"\n"));
    assert_eq!(a.fingerprint(), b.fingerprint());
    // A value changed: another study, and the canonical text names the key.
    let c = study(&base.replace("radius = 50.0", "radius = 50.5"));
    assert_ne!(a.fingerprint(), c.fingerprint());
    let text = canonical_text(&c);
    assert!(text.contains("maneuver.radius = 50.5\n"), "{text}");
    assert!(text.contains("tank.fill = "), "{text}");
    assert!(text.contains("vehicle.chassis_mass = "), "{text}");
}

/// A folder written with fingerprints of the format before this one (bare SHA-256 digests of
/// `Debug` text) is refused for `--resume`, for a shard and for `merge`, naming both formats,
/// and is left exactly as it was.
#[test]
fn a_folder_of_an_older_fingerprint_format_is_refused_and_left_alone() {
    let dir = tmp();
    let study = write_study(dir.path(), "s.toml", &brake_in_turn_study("old", ""));
    let out = dir.path().join("res");
    slosh(dir.path(), &["run", s(&study), "--out", s(&out), "--quiet"]).expect_code(0);
    let manifest_path = out.join("manifest.json");
    let mut m = manifest(&out);
    m["fingerprint"] = serde_json::Value::String("ab".repeat(32));
    std::fs::write(&manifest_path, serde_json::to_string_pretty(&m).unwrap()).unwrap();
    let before = snapshot(&out);
    for args in [
        vec!["run", s(&study), "--out", s(&out), "--resume", "--quiet"],
        vec![
            "run",
            s(&study),
            "--out",
            s(&out),
            "--resume",
            "--shard",
            "1/2",
            "--quiet",
        ],
        vec!["merge", s(&out)],
    ] {
        let r = slosh(dir.path(), &args);
        r.expect_code(2);
        assert!(
            r.stderr.contains("format 1")
                && r.stderr.contains(&format!("format {FINGERPRINT_FORMAT}"))
                && r.stderr.contains("manifest.json")
                && r.stderr.contains("new --out"),
            "{args:?}: {}",
            r.stderr
        );
        assert!(before == snapshot(&out), "{args:?} changed the folder");
    }
}
