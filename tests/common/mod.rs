//! Helpers of the end-to-end tests: running the real `slosh` binary, writing study files,
//! reading results back with polars and snapshotting folders.

#![allow(dead_code)]

use polars::prelude::{DataFrame, ParquetReader, SerReader};
use std::collections::BTreeMap;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant, SystemTime};

/// The binary under test.
pub const SLOSH: &str = env!("CARGO_BIN_EXE_slosh");

/// What one `slosh` invocation did.
#[derive(Debug)]
pub struct Outcome {
    /// Exit code (`None`: killed by a signal).
    pub code: Option<i32>,
    pub stdout: String,
    pub stderr: String,
}

impl Outcome {
    /// Panics with the whole output unless the exit code is `code`.
    #[track_caller]
    pub fn expect_code(&self, code: i32) -> &Self {
        assert_eq!(
            self.code,
            Some(code),
            "expected exit code {code}\n--- stdout ---\n{}\n--- stderr ---\n{}",
            self.stdout,
            self.stderr
        );
        self
    }
}

/// A `slosh` command with `cwd` as its working directory (no terminal, no stdin).
pub fn command(cwd: &Path, args: &[&str]) -> Command {
    let mut c = Command::new(SLOSH);
    c.args(args)
        .current_dir(cwd)
        .stdin(Stdio::null())
        .env_remove("SLURM_ARRAY_TASK_ID");
    c
}

/// Runs `slosh ARGS` in `cwd` to the end.
pub fn slosh(cwd: &Path, args: &[&str]) -> Outcome {
    let out = command(cwd, args)
        .output()
        .unwrap_or_else(|e| panic!("cannot start {SLOSH}: {e}"));
    Outcome {
        code: out.status.code(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// Starts `slosh ARGS` in `cwd` in the background, output piped.
pub fn spawn(cwd: &Path, args: &[&str]) -> Child {
    command(cwd, args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("cannot start {SLOSH}: {e}"))
}

/// A path as a `&str` (temporary paths are UTF-8).
pub fn s(p: &Path) -> &str {
    p.to_str().expect("UTF-8 path")
}

/// Writes `text` to `dir/name` and returns the path.
pub fn write_study(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// A winding-road study: random speed profiles, so every run differs.
/// `sweep` is the body of the `[sweep]` table.
pub fn winding_road_study(name: &str, replicates: u64, sweep: &str, chunk_size: u64) -> String {
    format!(
        r#"name = "{name}"
seed = 3
replicates = {replicates}

[maneuver]
kind = "winding-road"
road = "paper-583m"
mean_speed_kmh = 30.64
speed_cov = 0.08
correlation_length = 50.0

[sweep]
{sweep}

[output]
dir = "out"
chunk_size = {chunk_size}
"#
    )
}

/// A brake-in-turn study (deterministic, well under a millisecond per run) with `extra`
/// appended (more tables; `[maneuver]` keys must not be repeated).
pub fn brake_in_turn_study(name: &str, extra: &str) -> String {
    format!(
        r#"name = "{name}"
seed = 5

[maneuver]
kind = "brake-in-turn"
radius = 50.0
duration = 8.0

{extra}
"#
    )
}

/// Reads one Parquet file.
pub fn read_parquet(path: &Path) -> DataFrame {
    let file = File::open(path).unwrap_or_else(|e| panic!("opening {}: {e}", path.display()));
    ParquetReader::new(file)
        .finish()
        .unwrap_or_else(|e| panic!("reading {}: {e}", path.display()))
}

/// File names in `dir/runs/`, sorted (hidden files included).
pub fn run_files(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = match std::fs::read_dir(dir.join("runs")) {
        Ok(rd) => rd
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect(),
        Err(_) => Vec::new(),
    };
    names.sort();
    names
}

/// Completed part files (`part-*.parquet`) in `dir/runs/`, sorted.
pub fn part_names(dir: &Path) -> Vec<String> {
    run_files(dir)
        .into_iter()
        .filter(|n| n.starts_with("part-") && n.ends_with(".parquet"))
        .collect()
}

/// Every part of a results directory, in chunk (and so run) order, as one table.
pub fn read_runs(dir: &Path) -> DataFrame {
    let names = part_names(dir);
    assert!(!names.is_empty(), "no parts in {}", dir.display());
    let mut df: Option<DataFrame> = None;
    for n in names {
        let part = read_parquet(&dir.join("runs").join(n));
        df = Some(match df {
            None => part,
            Some(d) => d.vstack(&part).unwrap(),
        });
    }
    df.unwrap()
}

/// `DIR/manifest.json` as JSON.
pub fn manifest(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("manifest.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// Column names of a frame.
pub fn names(df: &DataFrame) -> Vec<String> {
    df.get_column_names()
        .iter()
        .map(|n| n.to_string())
        .collect()
}

/// An f64 column as options.
pub fn f64s(df: &DataFrame, name: &str) -> Vec<Option<f64>> {
    let ca = df
        .column(name)
        .unwrap()
        .f64()
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    (0..ca.len()).map(|i| ca.get(i)).collect()
}

/// A u64 column (no nulls).
pub fn u64s(df: &DataFrame, name: &str) -> Vec<u64> {
    let ca = df
        .column(name)
        .unwrap()
        .u64()
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    (0..ca.len())
        .map(|i| ca.get(i).unwrap_or_else(|| panic!("{name} holds a null")))
        .collect()
}

/// A string column as options.
pub fn strs(df: &DataFrame, name: &str) -> Vec<Option<String>> {
    let ca = df
        .column(name)
        .unwrap()
        .str()
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    (0..ca.len())
        .map(|i| ca.get(i).map(str::to_owned))
        .collect()
}

/// Asserts that two results directories hold byte-identical parts (the same set of part
/// files) and summaries, and equal run tables.
#[track_caller]
pub fn assert_same_results(a: &Path, b: &Path) {
    let (pa, pb) = (part_names(a), part_names(b));
    assert!(!pa.is_empty(), "no parts in {}", a.display());
    assert_eq!(pa, pb, "different part files");
    for n in &pa {
        let (x, y) = (
            std::fs::read(a.join("runs").join(n)).unwrap(),
            std::fs::read(b.join("runs").join(n)).unwrap(),
        );
        assert!(
            x == y,
            "runs/{n} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
    let (ra, rb) = (read_runs(a), read_runs(b));
    assert!(ra.equals_missing(&rb), "run tables differ:\n{ra}\n{rb}");
    let (sa, sb) = (a.join("summary.parquet"), b.join("summary.parquet"));
    assert!(
        std::fs::read(&sa).unwrap() == std::fs::read(&sb).unwrap(),
        "summary.parquet differs"
    );
    assert!(read_parquet(&sa).equals_missing(&read_parquet(&sb)));
}

/// Every file under `dir` (recursively, hidden ones included) with its contents.
pub fn snapshot(dir: &Path) -> BTreeMap<PathBuf, (Vec<u8>, SystemTime)> {
    fn walk(root: &Path, dir: &Path, out: &mut BTreeMap<PathBuf, (Vec<u8>, SystemTime)>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let e = e.unwrap();
            let p = e.path();
            if e.file_type().unwrap().is_dir() {
                out.insert(
                    p.strip_prefix(root).unwrap().to_path_buf(),
                    (Vec::new(), e.metadata().unwrap().modified().unwrap()),
                );
                walk(root, &p, out);
            } else {
                out.insert(
                    p.strip_prefix(root).unwrap().to_path_buf(),
                    (
                        std::fs::read(&p).unwrap(),
                        e.metadata().unwrap().modified().unwrap(),
                    ),
                );
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, dir, &mut out);
    out
}

/// Names of the entries directly in `dir`, sorted.
pub fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Waits until `path` exists; panics if `child` exits first or after `limit`.
pub fn wait_for_file(child: &mut Child, path: &Path, limit: Duration) {
    let t0 = Instant::now();
    while !path.exists() {
        if let Some(status) = child.try_wait().unwrap() {
            panic!("slosh exited ({status}) before {} appeared", path.display());
        }
        assert!(
            t0.elapsed() < limit,
            "{} did not appear within {limit:?}",
            path.display()
        );
        std::thread::sleep(Duration::from_millis(1));
    }
}

/// Parses `... (X computed, Y already on disk) ...` of a closing line.
pub fn computed_and_skipped(stdout: &str) -> (u64, u64) {
    let start = stdout
        .find(" computed, ")
        .unwrap_or_else(|| panic!("no `computed, ... already on disk` in {stdout:?}"));
    let before = &stdout[..start];
    let x = before[before.rfind('(').unwrap() + 1..]
        .trim()
        .parse()
        .unwrap();
    let after = &stdout[start + " computed, ".len()..];
    let y = after[..after.find(' ').unwrap()].parse().unwrap();
    (x, y)
}

/// The width and height of a PNG, from its IHDR chunk (panics unless it is a PNG).
pub fn png_size(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(
        bytes.len() > 24 && &bytes[..8] == b"\x89PNG\r\n\x1a\n" && &bytes[12..16] == b"IHDR",
        "{} is not a PNG",
        path.display()
    );
    let be = |i: usize| u32::from_be_bytes(bytes[i..i + 4].try_into().unwrap());
    (be(16), be(20))
}

/// The width and height of an SVG, from its root element, after parsing the whole file as
/// XML (panics when it does not parse, or its root is not an `svg`).
pub fn svg_size(path: &Path) -> (u32, u32) {
    use quick_xml::events::Event;
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut reader = quick_xml::Reader::from_str(&text);
    reader.config_mut().check_end_names = true;
    let mut size = None;
    let mut depth = 0usize;
    let mut elements = 0usize;
    loop {
        match reader.read_event() {
            Ok(Event::Start(e)) | Ok(Event::Empty(e)) if size.is_none() => {
                assert_eq!(
                    e.name().as_ref(),
                    b"svg",
                    "{}: root is not svg",
                    path.display()
                );
                let attr = |name: &[u8]| -> u32 {
                    let a = e
                        .try_get_attribute(name)
                        .unwrap()
                        .unwrap_or_else(|| panic!("{}: no {name:?} on svg", path.display()));
                    String::from_utf8_lossy(&a.value).parse().unwrap()
                };
                size = Some((attr(b"width"), attr(b"height")));
                depth += 1;
                elements += 1;
            }
            Ok(Event::Start(_)) => {
                depth += 1;
                elements += 1;
            }
            Ok(Event::Empty(_)) => elements += 1,
            Ok(Event::End(_)) => depth -= 1,
            Ok(Event::Eof) => break,
            Ok(_) => {}
            Err(e) => panic!("{} is not well-formed XML: {e}", path.display()),
        }
    }
    assert_eq!(depth, 0, "{}: unclosed elements", path.display());
    assert!(
        elements > 100,
        "{}: only {elements} elements",
        path.display()
    );
    size.unwrap_or_else(|| panic!("{}: no svg element", path.display()))
}
