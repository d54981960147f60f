//! Helpers shared by the themes: scratch folders, small studies and the checks of a refused command.

use crate::common::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Columns of a run part after the factor columns.
pub(crate) const METRICS: [&str; 21] = [
    "lltr_max",
    "lltr_front_max",
    "lltr_rear_max",
    "lltr_front_mean",
    "lltr_rear_mean",
    "t_peak",
    "s_peak",
    "peak_axle",
    "wheel_lift",
    "t_lift",
    "s_lift",
    "lift_axle",
    "slosh_angle_roll_max",
    "slosh_angle_pitch_max",
    "outside_linear_range",
    "axle_load_min_front",
    "axle_load_min_rear",
    "axle_unload",
    "speed_mean",
    "speed_cov",
    "status",
];

pub(crate) const LLTR_METRICS: [&str; 5] = [
    "lltr_max",
    "lltr_front_max",
    "lltr_rear_max",
    "lltr_front_mean",
    "lltr_rear_mean",
];

/// The static rollover threshold (rigid, sloshing; g) of the default tank, half full, on
/// the default vehicle, as `slosh pendulum` gives it.
pub(crate) fn default_srt(dir: &Path) -> (f64, f64) {
    let r = slosh(
        dir,
        &[
            "pendulum",
            "--diameter",
            "2.4",
            "--length",
            "6.6",
            "--fill",
            "0.5",
            "--json",
        ],
    );
    r.expect_code(0);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    (
        v["srt_rigid"].as_f64().unwrap(),
        v["srt_sloshing"].as_f64().unwrap(),
    )
}

pub(crate) fn tmp() -> tempfile::TempDir {
    tempfile::tempdir().unwrap()
}

/// 24 winding-road runs (6 cells x 4 replicates) in parts of 5 (the last one short).
pub(crate) fn small_random_study() -> String {
    winding_road_study(
        "small",
        4,
        "\"maneuver.speed_cov\" = [0.0, 0.05, 0.1]\n\"tank.cargo\" = [\"sloshing\", \"rigid\"]",
        5,
    )
}

/// 1000 winding-road runs whose chunks take a while: the interruption tests stop it
/// part-way. Its runs take the RK4 scheme, which steps them one by one (about 8 ms each at
/// one RK4 step per sample), so that faster batched runs cannot make it finish before it
/// is stopped.
pub(crate) fn long_study(chunk_size: u64) -> String {
    winding_road_study(
        "long",
        250,
        "\"maneuver.speed_cov\" = [0.02, 0.05, 0.1, 0.15]",
        chunk_size,
    ) + "\n[solver]\nscheme = \"rk4\"\nrk4_max_step = 0.005\n"
}

/// A three-factor study: log-spaced radius, fill, and cargo by name.
pub(crate) fn three_factor_study() -> String {
    brake_in_turn_study(
        "p",
        "[sweep]\n\"maneuver.radius\" = { logspace = [30.0, 120.0, 3] }\n\
         \"tank.fill\" = [0.4, 0.6]\n\"tank.cargo\" = [\"sloshing\", \"rigid\"]\n",
    )
    .replace("seed = 5\n", "seed = 5\nreplicates = 2\n")
}

pub(crate) fn is_png(path: &Path) -> bool {
    std::fs::read(path).is_ok_and(|b| b.len() > 1000 && b.starts_with(b"\x89PNG\r\n\x1a\n"))
}

/// Every file under `dir` (hidden ones included) with its length and a hash of its bytes.
pub(crate) fn tree(dir: &Path) -> BTreeMap<PathBuf, (usize, u64)> {
    fn digest(bytes: &[u8]) -> (usize, u64) {
        use std::hash::{Hash, Hasher};
        let mut h = std::collections::hash_map::DefaultHasher::new();
        bytes.hash(&mut h);
        (bytes.len(), h.finish())
    }
    fn walk(root: &Path, dir: &Path, out: &mut BTreeMap<PathBuf, (usize, u64)>) {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        for e in entries.flatten() {
            let p = e.path();
            let rel = p.strip_prefix(root).unwrap().to_path_buf();
            if p.is_dir() {
                out.insert(rel.join(""), (0, 0));
                walk(root, &p, out);
            } else {
                out.insert(rel, digest(&std::fs::read(&p).unwrap_or_default()));
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, dir, &mut out);
    out
}

/// A valid brake-in-turn study with `tables` appended (a `[maneuver]` is already there).
pub(crate) fn brake(extra_maneuver: &str, tables: &str) -> String {
    format!(
        "name = \"t\"\nseed = 5\n\n[maneuver]\nkind = \"brake-in-turn\"\nradius = 50.0\n\
         duration = 8.0\n{extra_maneuver}\n\n{tables}\n"
    )
}

/// A valid winding-road study with `tables` appended.
pub(crate) fn winding(extra_maneuver: &str, tables: &str) -> String {
    format!(
        "name = \"w\"\nseed = 3\n\n[maneuver]\nkind = \"winding-road\"\nroad = \"paper-583m\"\n\
         {extra_maneuver}\n\n{tables}\n"
    )
}

/// Runs `slosh` with `args` in a fresh folder holding `bad.toml` (when `study` is given) and
/// whatever `setup` makes; `{study}` and `{dir}` in the arguments stand for the study file
/// and the folder. The call must exit 2, mention every string of `mentions` on stderr, and
/// leave the folder unchanged.
#[track_caller]
pub(crate) fn rejected(
    study: Option<&str>,
    setup: &dyn Fn(&Path),
    args: &[&str],
    mentions: &[&str],
) {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    if let Some(text) = study {
        std::fs::write(dir.join("bad.toml"), text).unwrap();
    }
    setup(dir);
    let before = tree(dir);
    let study_path = dir.join("bad.toml");
    let args: Vec<String> = args
        .iter()
        .map(|a| {
            a.replace("{study}", s(&study_path))
                .replace("{dir}", s(dir))
        })
        .collect();
    let argv: Vec<&str> = args.iter().map(String::as_str).collect();
    let r = slosh(dir, &argv);
    assert_eq!(
        r.code,
        Some(2),
        "{argv:?}: expected exit code 2\n--- stdout ---\n{}\n--- stderr ---\n{}",
        r.stdout,
        r.stderr
    );
    for m in mentions {
        assert!(
            r.stderr.contains(m),
            "{argv:?}: the message does not mention {m:?}:\n{}",
            r.stderr
        );
    }
    assert!(
        !r.stderr.contains("panicked"),
        "{argv:?} panicked: {}",
        r.stderr
    );
    assert_eq!(tree(dir), before, "{argv:?} changed the folder");
}

/// A bad study file: `run` (with and without `--out`) and `check` all refuse it.
#[track_caller]
pub(crate) fn bad_study(text: &str, mentions: &[&str]) {
    let none = |_: &Path| {};
    for args in [
        &["run", "{study}", "--out", "{dir}/out", "--quiet"][..],
        &["run", "{study}", "--quiet"][..],
        &["check", "{study}"][..],
    ] {
        let mut m = mentions.to_vec();
        m.push("bad.toml");
        rejected(Some(text), &none, args, &m);
    }
}

/// The study of [`results_folder`]: two cells, so that it can be plotted.
pub(crate) fn folder_study(name: &str) -> String {
    brake("", "[sweep]\n\"maneuver.deceleration\" = [3.0, 3.5]")
        .replace("name = \"t\"", &format!("name = \"{name}\""))
}

/// Runs a small valid study into `dir/res` (a results folder for the misuse cases).
pub(crate) fn results_folder(dir: &Path, name: &str) {
    let study = dir.join(format!("{name}.toml"));
    std::fs::write(&study, folder_study(name)).unwrap();
    slosh(
        dir,
        &["run", s(&study), "--out", s(&dir.join("res")), "--quiet"],
    )
    .expect_code(0);
}

/// Runs `slosh run` (with `--out` and without, from the folder) and `slosh check` on a bad
/// study; each must exit 2, name the study file and mention every one of `mentions`, and
/// leave the folder as it was.
#[track_caller]
pub(crate) fn assert_rejected(study_text: Option<&str>, extra: &[&str], mentions: &[&str]) {
    let dir = tmp();
    let study = dir.path().join("bad.toml");
    if let Some(text) = study_text {
        std::fs::write(&study, text).unwrap();
    }
    let before = listing(dir.path());
    let out = dir.path().join("out");
    let mut with_out = vec!["run", s(&study), "--out", s(&out)];
    with_out.extend(extra);
    let mut without = vec!["run", s(&study)];
    without.extend(extra);
    let mut attempts = vec![with_out, without];
    if extra.is_empty() {
        attempts.push(vec!["check", s(&study)]);
    }
    for args in attempts {
        let r = slosh(dir.path(), &args);
        r.expect_code(2);
        assert!(r.stderr.starts_with("error: "), "{args:?}: {}", r.stderr);
        if extra.is_empty() {
            assert!(
                r.stderr.contains(s(&study)),
                "{args:?}: the message does not name the file: {}",
                r.stderr
            );
        }
        for m in mentions {
            assert!(
                r.stderr.contains(m),
                "{args:?}: the message does not mention {m:?}: {}",
                r.stderr
            );
        }
        assert!(r.stdout.is_empty(), "{args:?}: {}", r.stdout);
        assert!(!out.exists(), "{args:?}: created {}", out.display());
        assert_eq!(listing(dir.path()), before, "{args:?} created files");
    }
}

pub(crate) fn valid_study() -> String {
    brake_in_turn_study("t", "[output]\ndir = \"out\"")
}
