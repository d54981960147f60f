//! End-to-end tests of rare-event studies (`[design] method = "subset"`): the files a study
//! writes, the same result for any thread count and after a kill and `--resume`, level 0
//! equal to plain Monte Carlo, the design point rerun by `slosh simulate`, and (ignored by
//! default) the comparison with brute-force Monte Carlo of `docs/rare_events.md`.

use crate::common::*;
use std::path::Path;
use std::time::Duration;

/// The printed-radius winding road at a speed COV of 12.49 % (the paper's Table 1 tanker),
/// with `design` as the body of the `[design]` table.
fn winding(name: &str, seed: u64, design: &str) -> String {
    format!(
        r#"name = "{name}"
seed = {seed}

[vehicle]
preset = "paper-table1"

[tank]
fill = 0.5

[solver]
dt = 0.005

[maneuver]
kind = "winding-road"
road = "paper-583m"
mean_speed_kmh = 30.64
speed_cov = 0.1249
correlation_length = 50.0
v_min_fraction = 0.2

{design}
"#
    )
}

fn subset(name: &str, seed: u64, n: u64, threshold: f64) -> String {
    winding(
        name,
        seed,
        &format!(
            "[design]\nmethod = \"subset\"\nmetric = \"lltr_max\"\nthreshold = {threshold}\n\
             samples_per_level = {n}"
        ),
    )
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn bytes(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The parts and the result of two folders are the same bytes.
#[track_caller]
fn assert_same_estimate(a: &Path, b: &Path) {
    let parts = part_names(a);
    assert!(!parts.is_empty());
    assert_eq!(parts, part_names(b));
    for p in &parts {
        assert!(
            bytes(&a.join("runs").join(p)) == bytes(&b.join("runs").join(p)),
            "runs/{p} differs"
        );
    }
    // The same result, but for the folder named in the design point's command.
    let (mut x, mut y) = (
        json(&a.join("rare_event.json")),
        json(&b.join("rare_event.json")),
    );
    for (v, d) in [(&mut x, a), (&mut y, b)] {
        let command = v["design_point"]["command"].as_str().unwrap().to_string();
        let folder = d.file_name().unwrap().to_str().unwrap();
        assert!(
            command.contains(&format!("--results {folder} ")),
            "{command}"
        );
        v["design_point"].as_object_mut().unwrap().remove("command");
    }
    assert!(
        x == y,
        "rare_event.json differs between {} and {}",
        a.display(),
        b.display()
    );
}

#[test]
fn subset_study_writes_its_runs_estimate_and_figure_and_reruns_its_design_point() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let study = write_study(dir, "s.toml", &subset("rare", 7, 100, 0.25));
    let r = slosh(dir, &["run", s(&study), "--out", "a", "--threads", "1"]);
    r.expect_code(0);
    let out = dir.join("a");
    for f in [
        "manifest.json",
        "rare_event.json",
        "rare_event.png",
        "subset_state.json",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    assert!(!out.join("summary.parquet").exists());
    let v = json(&out.join("rare_event.json"));
    assert_eq!(v["status"], "converged");
    let p = v["probability"].as_f64().unwrap();
    let cov = v["cov"].as_f64().unwrap();
    assert!(p > 0.0 && p < 0.1, "{p}");
    assert!(cov > 0.0);
    let levels = v["levels"].as_array().unwrap();
    assert!(levels.len() >= 2, "{levels:?}");
    assert_eq!(v["gamma"].as_array().unwrap().len(), levels.len());
    let runs = v["runs"].as_u64().unwrap();
    let per_level: u64 = levels.iter().map(|l| l["runs"].as_u64().unwrap()).sum();
    assert_eq!(per_level, runs);
    assert_eq!(levels[0]["runs"], 100);
    assert!(levels[0]["acceptance"].is_null());
    assert!(levels[1]["acceptance"].as_f64().unwrap() > 0.0);
    let mc = v["mc_equivalent_runs"].as_f64().unwrap();
    assert!((mc - (1.0 - p) / (p * cov * cov)).abs() <= 1e-9 * mc);
    // Thresholds rise to y*.
    let thresholds: Vec<f64> = levels
        .iter()
        .map(|l| l["threshold"].as_f64().unwrap())
        .collect();
    assert!(thresholds.windows(2).all(|w| w[0] < w[1]), "{thresholds:?}");
    assert_eq!(*thresholds.last().unwrap(), 0.25);

    // Every evaluated run, with its place in the simulation, one part per level.
    assert_eq!(part_names(&out).len(), levels.len());
    let table = read_runs(&out);
    assert_eq!(table.height() as u64, runs);
    let cols = names(&table);
    assert_eq!(
        &cols[cols.len() - 5..],
        ["status", "level", "chain", "step", "accepted"]
    );
    assert_eq!(u64s(&table, "run"), (0..runs).collect::<Vec<_>>());
    let level = table.column("level").unwrap().u32().unwrap().clone();
    assert_eq!(level.iter().filter(|l| *l == Some(0)).count(), 100);
    // Level-0 runs carry their Monte-Carlo stream; chain runs have none.
    let seeds = u64s(&table, "seed");
    assert!(seeds[..100].iter().all(|&s| s != 0));
    assert!(seeds[100..].iter().all(|&s| s == 0));

    // The design point fails, and its command reproduces its run to the bit.
    let dp = &v["design_point"];
    let run = dp["run"].as_u64().unwrap();
    let y = dp["y"].as_f64().unwrap();
    assert!(y >= 0.25);
    let lltr = f64s(&table, "lltr_max");
    assert_eq!(lltr[run as usize], Some(y));
    let command = dp["command"].as_str().unwrap();
    assert!(command.starts_with(&format!(
        "slosh simulate {} --run {run} --results ",
        s(&study)
    )));
    let words: Vec<&str> = command.split(' ').skip(1).collect();
    let r = slosh(dir, &words);
    r.expect_code(0);
    assert!(
        r.stdout.contains(&format!("max LLTR {y:.4}")),
        "{}",
        r.stdout
    );
    assert!(out.join(format!("run-{run}.png")).is_file());
    let history = read_parquet(&out.join(format!("run-{run}.parquet")));
    let front = f64s(&history, "lltr_front");
    let rear = f64s(&history, "lltr_rear");
    let peak = front
        .iter()
        .chain(&rear)
        .map(|x| x.unwrap().abs())
        .fold(0.0, f64::max);
    assert_eq!(peak, y);
    // A chain run other than the design point cannot be rerun from its index.
    let chain_run = (100..runs).find(|&r| r != run).unwrap();
    let r = slosh(
        dir,
        &[
            "simulate",
            s(&study),
            "--run",
            &chain_run.to_string(),
            "--results",
            "a",
            "--out",
            "x.csv",
        ],
    );
    r.expect_code(2);
    assert!(r.stderr.contains("design point"), "{}", r.stderr);

    // The terminal summary names the estimate, the levels and the command.
    let r2 = slosh(dir, &["run", s(&study), "--out", "b", "--threads", "2"]);
    r2.expect_code(0);
    for m in [
        "P(lltr_max >= 0.25)",
        "c.o.v.",
        "level 1:",
        "slosh simulate",
    ] {
        assert!(r2.stdout.contains(m), "{m}: {}", r2.stdout);
    }
    // 1 and 2 threads: the same bits.
    assert_same_estimate(&out, &dir.join("b"));
    // A resume of a finished study changes nothing.
    slosh(
        dir,
        &["run", s(&study), "--out", "b", "--resume", "--quiet"],
    )
    .expect_code(0);
    assert_same_estimate(&out, &dir.join("b"));
}

#[test]
fn killed_subset_study_resumes_from_its_last_level_to_the_same_result() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let study = write_study(dir, "s.toml", &subset("rare", 11, 300, 0.3));
    slosh(dir, &["run", s(&study), "--out", "whole", "--quiet"]).expect_code(0);
    let whole = json(&dir.join("whole/rare_event.json"));
    let total = whole["runs"].as_u64().unwrap();
    assert!(whole["levels"].as_array().unwrap().len() >= 3);

    let mut child = spawn(dir, &["run", s(&study), "--out", "cut", "--quiet"]);
    wait_for_file(
        &mut child,
        &dir.join("cut/subset_state.json"),
        Duration::from_secs(120),
    );
    child.kill().unwrap();
    child.wait().unwrap();
    let cut = dir.join("cut");
    // Killed within a millisecond of saving level 0, long before the last level.
    assert!(!cut.join("rare_event.json").exists());
    let r = slosh(dir, &["run", s(&study), "--out", "cut", "--resume"]);
    r.expect_code(0);
    assert_same_estimate(&dir.join("whole"), &cut);
    {
        // Only the levels after the last saved one were computed again.
        let line = r.stdout.lines().next().unwrap();
        let computed: u64 = line
            .split("This call: ")
            .nth(1)
            .and_then(|s| s.split(' ').next())
            .unwrap()
            .parse()
            .unwrap();
        assert!(computed < total, "{line}");
    }
}

#[test]
fn ctrl_c_stops_a_subset_study_after_the_level_in_flight_with_exit_130() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let study = write_study(dir, "s.toml", &subset("rare", 11, 300, 0.3));
    let mut child = spawn(dir, &["run", s(&study), "--out", "out"]);
    wait_for_file(
        &mut child,
        &dir.join("out/subset_state.json"),
        Duration::from_secs(120),
    );
    let kill = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(130), "{stderr}");
    assert!(stderr.contains("level in flight"), "{stderr}");
    assert!(stderr.contains("--resume"), "{stderr}");
    assert!(!dir.join("out/rare_event.json").exists());
    slosh(
        dir,
        &["run", s(&study), "--out", "out", "--resume", "--quiet"],
    )
    .expect_code(0);
    slosh(dir, &["run", s(&study), "--out", "whole", "--quiet"]).expect_code(0);
    assert_same_estimate(&dir.join("whole"), &dir.join("out"));
}

#[test]
fn level_zero_of_a_study_without_factors_is_plain_monte_carlo() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let study = write_study(dir, "s.toml", &subset("rare", 5, 40, 0.2));
    slosh(dir, &["run", s(&study), "--out", "subset", "--quiet"]).expect_code(0);
    let mc = write_study(
        dir,
        "mc.toml",
        &winding("mc", 5, "").replace("seed = 5", "seed = 5\nreplicates = 40"),
    );
    slosh(dir, &["run", s(&mc), "--out", "mc", "--quiet"]).expect_code(0);
    let a = read_runs(&dir.join("subset"));
    let b = read_runs(&dir.join("mc"));
    for col in ["lltr_max", "lltr_front_mean", "speed_cov"] {
        assert_eq!(f64s(&a, col)[..40], f64s(&b, col)[..], "{col}");
    }
    assert_eq!(u64s(&a, "seed")[..40], u64s(&b, "seed")[..]);
}

/// The brute-force check of `docs/rare_events.md`: subset simulation at 20 seeds against
/// plain Monte Carlo on the printed-radius winding road at COV 12.49 %, `lltr_max >= 0.3`
/// (P about 1e-3). Sizes from the environment: `SLOSH_MC_RUNS` (default 10^6),
/// `SLOSH_SUBSET_SEEDS` (default 20), `SLOSH_SUBSET_N` (default 2000).
///
/// ```sh
/// cargo test --release -p slosh --test cli rare_event::subset_agrees -- --ignored --nocapture
/// ```
#[test]
#[ignore = "minutes: the brute-force comparison of docs/rare_events.md"]
fn subset_agrees_with_brute_force_monte_carlo() {
    let env = |k: &str, d: u64| std::env::var(k).ok().map_or(d, |v| v.parse().unwrap());
    let (mc_runs, seeds, n) = (
        env("SLOSH_MC_RUNS", 1_000_000),
        env("SLOSH_SUBSET_SEEDS", 20),
        env("SLOSH_SUBSET_N", 2000),
    );
    let threshold = 0.3;
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let t0 = std::time::Instant::now();
    let mc = write_study(
        dir,
        "mc.toml",
        &(winding("mc", 1, "").replace("seed = 1", &format!("seed = 1\nreplicates = {mc_runs}"))
            + &format!("\n[output]\nlltr_threshold = {threshold}\nchunk_size = 65536\n")),
    );
    slosh(dir, &["run", s(&mc), "--out", "mc", "--quiet"]).expect_code(0);
    let mc_time = t0.elapsed().as_secs_f64();
    // p_exceed counts lltr_max > threshold; the event is lltr_max >= threshold (the same
    // for a continuous metric).
    let summary = read_parquet(&dir.join("mc/summary.parquet"));
    let p_mc = f64s(&summary, "p_exceed")[0].unwrap();
    let (lo, hi) = (
        f64s(&summary, "p_exceed_lo")[0].unwrap(),
        f64s(&summary, "p_exceed_hi")[0].unwrap(),
    );
    let t1 = std::time::Instant::now();
    let (mut ps, mut covs, mut runs) = (Vec::new(), Vec::new(), Vec::new());
    for seed in 1..=seeds {
        let st = write_study(
            dir,
            &format!("s{seed}.toml"),
            &subset("rare", 1000 + seed, n, threshold),
        );
        let out = format!("s{seed}");
        slosh(dir, &["run", s(&st), "--out", &out, "--quiet"]).expect_code(0);
        let v = json(&dir.join(&out).join("rare_event.json"));
        ps.push(v["probability"].as_f64().unwrap());
        covs.push(v["cov"].as_f64().unwrap());
        runs.push(v["runs"].as_u64().unwrap());
    }
    let subset_time = t1.elapsed().as_secs_f64();
    let k = ps.len() as f64;
    let mean = ps.iter().sum::<f64>() / k;
    let sd = (ps.iter().map(|p| (p - mean).powi(2)).sum::<f64>() / (k - 1.0)).sqrt();
    let mean_cov = covs.iter().sum::<f64>() / k;
    let mean_runs = runs.iter().sum::<u64>() as f64 / k;
    println!(
        "plain Monte Carlo: {mc_runs} runs, P = {p_mc:.4e} (Wilson 95 % {lo:.4e} .. {hi:.4e}), \
         {mc_time:.0} s"
    );
    println!(
        "subset simulation: {seeds} seeds x N = {n}: mean P = {mean:.4e}, spread over seeds \
         (c.o.v. of one estimate) {:.3}, mean reported c.o.v. {mean_cov:.3}, mean runs \
         {mean_runs:.0}, {subset_time:.0} s in all",
        sd / mean
    );
    for (i, ((p, c), r)) in ps.iter().zip(&covs).zip(&runs).enumerate() {
        println!("  seed {}: P = {p:.4e}, cov {c:.3}, runs {r}", 1001 + i);
    }
    // The mean of the seeds and Monte Carlo agree within their combined 95 % intervals.
    let se_subset = sd / k.sqrt();
    let half_mc = (hi - lo) / 2.0;
    let combined = (1.96f64.powi(2) * se_subset.powi(2) + half_mc.powi(2)).sqrt();
    assert!(
        (mean - p_mc).abs() <= combined,
        "subset {mean:.4e} vs Monte Carlo {p_mc:.4e}: more than {combined:.2e} apart"
    );
}

#[test]
fn random_factors_are_part_of_the_inputs_and_of_the_run_table() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let text = subset("rare", 9, 60, 0.2)
        + "\n[design.factors]\n\"tank.fill\" = { uniform = [0.45, 0.55] }\n";
    let study = write_study(dir, "s.toml", &text);
    let r = slosh(dir, &["check", s(&study)]);
    r.expect_code(0);
    assert!(
        r.stdout.contains("subset simulation of P(lltr_max >= 0.2)"),
        "{}",
        r.stdout
    );
    slosh(
        dir,
        &["run", s(&study), "--out", "a", "--threads", "1", "--quiet"],
    )
    .expect_code(0);
    slosh(
        dir,
        &["run", s(&study), "--out", "b", "--threads", "2", "--quiet"],
    )
    .expect_code(0);
    assert_same_estimate(&dir.join("a"), &dir.join("b"));
    let v = json(&dir.join("a/rare_event.json"));
    let fill = v["design_point"]["factors"]["tank.fill"].as_f64().unwrap();
    assert!((0.45..=0.55).contains(&fill), "{fill}");
    let table = read_runs(&dir.join("a"));
    let fills = f64s(&table, "tank.fill");
    assert!(fills.iter().all(|f| (0.45..=0.55).contains(&f.unwrap())));
    // Chains move the factor too.
    let level = table.column("level").unwrap().u32().unwrap().clone();
    let moved = fills
        .iter()
        .zip(level.iter())
        .filter(|(_, l)| *l != Some(0))
        .map(|(f, _)| f.unwrap().to_bits())
        .collect::<std::collections::BTreeSet<_>>();
    assert!(
        moved.len() > 10,
        "{} distinct fills on the chain levels",
        moved.len()
    );
    // Its design point reruns to the same value (the factor applied to the plant).
    let dp = &v["design_point"];
    let words: Vec<String> = dp["command"]
        .as_str()
        .unwrap()
        .split(' ')
        .skip(1)
        .map(String::from)
        .collect();
    let words: Vec<&str> = words.iter().map(String::as_str).collect();
    let r = slosh(dir, &words);
    r.expect_code(0);
    let y = dp["y"].as_f64().unwrap();
    assert!(
        r.stdout.contains(&format!("max LLTR {y:.4}")),
        "{}",
        r.stdout
    );
    // A subset folder has no per-cell summary to merge.
    let r = slosh(dir, &["merge", "a"]);
    r.expect_code(2);
    assert!(r.stderr.contains("subset"), "{}", r.stderr);
}

/// The shipped `studies/rare_wheel_lift.toml` against brute force: its P(wheel lift) by
/// subset simulation at seeds `1..=SLOSH_SUBSET_SEEDS` (default 10) against
/// `SLOSH_MC_RUNS` (default 10^6) plain Monte-Carlo runs of the same tanker and road, whose
/// `p_wheel_lift` counts the runs that lift a wheel (`lltr_max >= 1` is the same event).
///
/// ```sh
/// cargo test --release -p slosh --test cli rare_event::wheel_lift -- --ignored --nocapture
/// ```
#[test]
#[ignore = "minutes: the wheel-lift check of docs/rare_events.md"]
fn shipped_wheel_lift_study_agrees_with_brute_force_monte_carlo() {
    let env = |k: &str, d: u64| std::env::var(k).ok().map_or(d, |v| v.parse().unwrap());
    let (mc_runs, seeds) = (
        env("SLOSH_MC_RUNS", 1_000_000),
        env("SLOSH_SUBSET_SEEDS", 10),
    );
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let shipped = std::fs::read_to_string(root.join("studies/rare_wheel_lift.toml")).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    // Monte Carlo: the same study without its [design] table, with replicates.
    let design = shipped.find("[design]").unwrap();
    let output = shipped.find("[output]").unwrap();
    let mc_text = format!(
        "{}{}",
        &shipped[..design],
        &shipped[output..].replace(
            "dir = \"results/rare-wheel-lift\"",
            "dir = \"mc\"\nchunk_size = 65536"
        )
    )
    .replace(
        "seed = 20261215",
        &format!("seed = 1\nreplicates = {mc_runs}"),
    );
    let mc = write_study(dir, "mc.toml", &mc_text);
    let t0 = std::time::Instant::now();
    slosh(dir, &["run", s(&mc), "--quiet"]).expect_code(0);
    let mc_time = t0.elapsed().as_secs_f64();
    let summary = read_parquet(&dir.join("mc/summary.parquet"));
    let get = |c: &str| f64s(&summary, c)[0].unwrap();
    let (p_mc, lo, hi) = (
        get("p_wheel_lift"),
        get("p_wheel_lift_lo"),
        get("p_wheel_lift_hi"),
    );
    println!(
        "plain Monte Carlo: {mc_runs} runs, P(wheel lift) = {p_mc:.4e} (Wilson 95 % {lo:.4e} .. \
         {hi:.4e}), {mc_time:.0} s"
    );
    let (mut ps, mut covs, mut runs) = (Vec::new(), Vec::new(), Vec::new());
    let t1 = std::time::Instant::now();
    for seed in 1..=seeds {
        let text = shipped.replace("seed = 20261215", &format!("seed = {seed}"));
        let st = write_study(dir, &format!("s{seed}.toml"), &text);
        let out = format!("s{seed}");
        slosh(dir, &["run", s(&st), "--out", &out, "--quiet"]).expect_code(0);
        let v = json(&dir.join(&out).join("rare_event.json"));
        ps.push(v["probability"].as_f64().unwrap());
        covs.push(v["cov"].as_f64().unwrap());
        runs.push(v["runs"].as_u64().unwrap());
        println!(
            "  seed {seed}: P = {:.4e}, cov {:.3}, runs {}",
            ps.last().unwrap(),
            covs.last().unwrap(),
            runs.last().unwrap()
        );
    }
    let k = ps.len() as f64;
    let mean = ps.iter().sum::<f64>() / k;
    let sd = (ps.iter().map(|p| (p - mean).powi(2)).sum::<f64>() / (k - 1.0)).sqrt();
    println!(
        "subset simulation: {seeds} seeds: mean P = {mean:.4e}, spread over seeds (c.o.v. of one \
         estimate) {:.3}, mean reported c.o.v. {:.3}, mean runs {:.0}, {:.0} s in all",
        sd / mean,
        covs.iter().sum::<f64>() / k,
        runs.iter().sum::<u64>() as f64 / k,
        t1.elapsed().as_secs_f64()
    );
    let combined = (1.96f64.powi(2) * sd.powi(2) / k + ((hi - lo) / 2.0).powi(2)).sqrt();
    assert!(
        (mean - p_mc).abs() <= combined,
        "subset {mean:.4e} vs Monte Carlo {p_mc:.4e}: more than {combined:.2e} apart"
    );
}
