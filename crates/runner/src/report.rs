//! `slosh paper`: reproduces the paper's study and writes a report beside its figures.
//!
//! Every study file in `--studies` (default `studies/paper/`) is run from scratch into
//! `OUT/<study name>/` (an existing folder of that name inside `OUT` is removed first;
//! nothing outside `OUT` is touched). The time histories are simulated again in-process
//! (the same configuration, inputs and seed as the stored run), the figures are drawn into
//! `OUT/*.png`, the claim table is computed from the runs and summaries (Parquet, read with
//! polars) and `OUT/REPORT.md` is written. No number in the report is typed by hand: the
//! paper's own values are the named constants below, everything else is computed here.
//!
//! Two readings of the paper's radii are run side by side and labelled everywhere:
//! **A** the radii as printed (500 m, 325 m, 287 m), and **B** radii ten times smaller
//! (50 m, 32.5 m, 28.7 m), the reading that fits the printed LLTR magnitudes.

// Readings are indexed 0 = A, 1 = B (and radii / COV levels 0..3) throughout.
#![allow(clippy::needless_range_loop)]

use crate::exec::{self, RunOptions, Shard, UsageError};
use crate::study::{RunConfig, Study};
use crate::{plot, results};
use anyhow::{Context, Result, bail};
use clap::Args;
use polars::prelude::*;
use slosh_core::{
    Cargo, Channel, Excitation, GRAVITY, History, RunMetrics, Scheme, SimError, Simulator,
    TankParams, TankerModel, lagged_amplification_factors,
};
use slosh_sampler::{InputBuffers, rng_from_seed};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

// ---------------------------------------------------------------------------------------
// The paper's own numbers (its Results section; figure numbers are the paper's). These
// are the only values in the report not computed by this command.
// ---------------------------------------------------------------------------------------

/// Figs. 5-7: sloshing raises LLTR by about 100 % over rigid cargo at 50 % fill.
pub const PAPER_SLOSH_INCREASE_PCT: f64 = 100.0;
/// Figs. 5-7: braking at 3.5 m/s^2 from 30 km/h, max LLTR about 0.4 at R = 500 m.
pub const PAPER_BRAKE_LLTR_WIDE: f64 = 0.4;
/// Figs. 5-7: ... rising to about 0.7 at R = 287 m.
pub const PAPER_BRAKE_LLTR_TIGHT: f64 = 0.7;
/// Figs. 5-7: the peak comes after about 5 chassis-liquid cycles.
pub const PAPER_PEAK_CYCLES: f64 = 5.0;
/// Figs. 5-7: the front axle is the worst.
pub const PAPER_WORST_AXLE: &str = "front";
/// Fig. 10: winding road at constant 30.64 km/h, max LLTR 0.4.
pub const PAPER_WINDING_LLTR_CONSTANT: f64 = 0.4;
/// Fig. 11: winding road at speed COV 5 %, max LLTR 0.59.
pub const PAPER_WINDING_LLTR_MEDIUM: f64 = 0.59;
/// Fig. 12: winding road at speed COV 12.49 %, max LLTR 0.88.
pub const PAPER_WINDING_LLTR_DISPERSED: f64 = 0.88;
/// the brake-in-turn radii as printed (Figs. 5, 6, 7), m.
pub const PAPER_RADII: [f64; 3] = [500.0, 325.0, 287.0];
/// the winding road's speed COV levels (Figs. 10, 11, 12).
pub const PAPER_COVS: [f64; 3] = [0.0, 0.05, 0.1249];
/// Fig. 13: the COV below which mean LLTR is "nearly flat" (5 %).
pub const PAPER_FLAT_UP_TO_COV: f64 = 0.05;
/// Budiansky's half-full circular tank: `w^2 R / g` of the first lateral slosh mode.
pub const BUDIANSKY_HALF_FULL: f64 = 1.3557;

/// The alternative reading of the printed radii (the same LLTR reached at this speed on
/// the printed radii), m/s; named in the report, not run.
pub const ALT_READING_SPEED: f64 = 30.0;
/// Reading B: every radius multiplied by this.
pub const READING_B_SCALE: f64 = 0.1;
/// Agreement rule of the claim table: ours within this relative distance of the paper's
/// value (or, for a dispersed case, the paper's value inside our 5-95 % band).
pub const REL_TOL: f64 = 0.25;
/// "Nearly flat" / "rising clearly": a relative change of the mean below / above this.
pub const FLAT_TOL: f64 = 0.10;

/// The study names the report needs (one file each in `--studies`).
const BRAKE: &str = "paper-brake";
const WINDING: &str = "paper-winding";
const COV: &str = "paper-cov";
const DAMPING: &str = "paper-damping";
const LAGGED: &str = "paper-lagged";
const NEEDED: [&str; 5] = [BRAKE, WINDING, COV, DAMPING, LAGGED];

/// Arguments of `slosh paper`.
#[derive(Debug, Args)]
pub struct PaperArgs {
    /// Folder of the paper's study files.
    #[arg(long, default_value = "studies/paper")]
    pub studies: PathBuf,
    /// Where the report, its figures and the studies' results land.
    #[arg(long, default_value = "results/paper")]
    pub out: PathBuf,
    /// Override every study's replicates (a quick, reduced report).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub replicates: Option<u64>,
    /// Worker threads (default: one per core).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    pub threads: Option<u32>,
}

/// The manoeuvre values the report's text quotes, taken from the studies.
#[derive(Clone, Copy)]
struct Ctx {
    v0_kmh: f64,
    decel: f64,
    fill: f64,
    mean_kmh: f64,
    pitch_l: f64,
}

/// One study, run.
struct Ran {
    study: Study,
    file: PathBuf,
    runs: DataFrame,
    summary: DataFrame,
    seconds: f64,
    failed: u64,
}

/// Runs the reproduction.
pub fn cmd_paper(args: PaperArgs) -> Result<ExitCode> {
    let started = Instant::now();
    let mut files: Vec<PathBuf> = std::fs::read_dir(&args.studies)
        .with_context(|| format!("reading the study folder {}", args.studies.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().and_then(|e| e.to_str()) == Some("toml"))
        .collect();
    files.sort();
    let mut studies = Vec::new();
    for f in &files {
        let study = load_study(f, args.replicates)?;
        let name = &study.name;
        if name.is_empty()
            || name.starts_with('.')
            || !name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
        {
            bail!(UsageError(format!(
                "{}: study name {name:?} is not a plain folder name",
                f.display()
            )));
        }
        studies.push((f.clone(), study));
    }
    for need in NEEDED {
        if !studies.iter().any(|(_, s)| s.name == need) {
            bail!(UsageError(format!(
                "{}: no study named {need:?} (the report needs {})",
                args.studies.display(),
                NEEDED.join(", ")
            )));
        }
    }
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;

    let stop = AtomicBool::new(false);
    let mut ran: Vec<Ran> = Vec::new();
    for (file, study) in studies {
        let dir = args.out.join(&study.name);
        if dir.exists() {
            std::fs::remove_dir_all(&dir)
                .with_context(|| format!("removing the old results {}", dir.display()))?;
        }
        let opts = RunOptions {
            out: dir.clone(),
            threads: args.threads.map(|t| t as usize),
            shard: Shard::ALL,
            resume: false,
            progress: false,
        };
        let rep = exec::run_study(&study, &opts, &stop)?;
        let runs = results::read_runs(&dir)?;
        let summary = read_parquet(&results::summary_path(&dir))?;
        eprintln!(
            "{}: {} runs in {:.1} s ({} failed)",
            study.name,
            rep.computed,
            rep.elapsed.as_secs_f64(),
            rep.failed_total.unwrap_or(rep.failed_now)
        );
        ran.push(Ran {
            study,
            file,
            runs,
            summary,
            seconds: rep.elapsed.as_secs_f64(),
            failed: rep.failed_total.unwrap_or(rep.failed_now),
        });
    }
    let runs_seconds = started.elapsed().as_secs_f64();
    let get = |name: &str| ran.iter().find(|r| r.study.name == name).expect("checked");

    let mut command = format!(
        "slosh paper --studies {} --out {}",
        args.studies.display(),
        args.out.display()
    );
    if let Some(n) = args.replicates {
        command += &format!(" --replicates {n}");
    }
    if let Some(t) = args.threads {
        command += &format!(" --threads {t}");
    }

    let bb = &get(BRAKE).study.base;
    let ctx = Ctx {
        v0_kmh: bb.maneuver.initial_speed_kmh.unwrap_or(f64::NAN),
        decel: bb.maneuver.deceleration.unwrap_or(f64::NAN),
        fill: bb.tank.fill,
        mean_kmh: get(WINDING)
            .study
            .base
            .maneuver
            .mean_speed_kmh
            .unwrap_or(f64::NAN),
        pitch_l: bb.tank.overrides.pendulum_length_pitch.unwrap_or(f64::NAN),
    };
    let mut r = Report::default();
    let brake = brake_section(get(BRAKE), &args.out, &mut r)?;
    let winding = winding_section(get(WINDING), &args.out, &mut r)?;
    let cov = cov_section(get(COV), &args.out, &mut r)?;
    claim_table(&ctx, &brake, &winding, &cov, &mut r);
    damping_section(
        get(DAMPING),
        get(BRAKE).study.base.tank.slosh_damping_ratio,
        &args.out,
        &mut r,
    )?;
    lagged_section(get(LAGGED), &args.out, &mut r)?;
    budiansky_section(get(BRAKE), &mut r)?;
    anchor_section(get(BRAKE), &mut r)?;
    assumptions_section(&ran, args.replicates, &mut r);

    let total = started.elapsed().as_secs_f64();
    let md = r.render(&ctx, &command, &ran, args.replicates, runs_seconds, total);
    let path = args.out.join("REPORT.md");
    std::fs::write(&path, md).with_context(|| format!("writing {}", path.display()))?;
    println!(
        "{} written with {} figures in {:.1} s",
        path.display(),
        r.figures,
        total
    );
    Ok(ExitCode::SUCCESS)
}

/// Loads a study, with `replicates` replacing the file's own when given.
fn load_study(path: &Path, replicates: Option<u64>) -> Result<Study> {
    let Some(n) = replicates else {
        return Ok(Study::load(path)?);
    };
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let mut table: toml::Table = toml::from_str(&text)
        .map_err(|e| anyhow::anyhow!("{}: {}", path.display(), e.message()))?;
    table.insert("replicates".into(), toml::Value::Integer(n as i64));
    let text = toml::to_string(&table)?;
    Ok(Study::parse(&text, path)?)
}

fn read_parquet(path: &Path) -> Result<DataFrame> {
    let file = std::fs::File::open(path).with_context(|| format!("opening {}", path.display()))?;
    Ok(ParquetReader::new(file).finish()?)
}

// ---------------------------------------------------------------------------------------
// Report text
// ---------------------------------------------------------------------------------------

#[derive(Default)]
struct Report {
    claims: Vec<[String; 7]>,
    sections: Vec<(String, String)>,
    figures: usize,
}

impl Report {
    fn section(&mut self, title: &str, body: String) {
        self.sections.push((title.to_owned(), body));
    }

    fn render(
        &self,
        ctx: &Ctx,
        command: &str,
        ran: &[Ran],
        replicates: Option<u64>,
        runs_seconds: f64,
        total: f64,
    ) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "# Reproduction of the paper's study\n");
        let _ = writeln!(
            s,
            "Generated by `{command}` (run from the repository root). Every number below is \
             computed by that command from the studies in the study folder; the paper's own \
             values are the named constants of `crates/runner/src/report.rs`. Do not edit by \
             hand: rerun the command.\n"
        );
        match replicates {
            Some(n) => {
                let _ = writeln!(
                    s,
                    "**Reduced report:** `--replicates {n}` replaced every study's replicates, \
                     so the statistics of the random speed profiles are rough.\n"
                );
            }
            None => {
                let _ = writeln!(
                    s,
                    "Replicates as in the study files (no `--replicates` override).\n"
                );
            }
        }
        let _ = writeln!(
            s,
            "Runs took {runs_seconds:.1} s, the whole command {total:.1} s, on {} worker \
             thread(s).\n",
            ran.first()
                .map(|_| rayon::current_num_threads())
                .unwrap_or(1)
        );
        let _ = writeln!(s, "| study | file | runs | failed | wall time (s) |");
        let _ = writeln!(s, "|---|---|---|---|---|");
        for r in ran {
            let _ = writeln!(
                s,
                "| {} | `{}` | {} | {} | {:.1} |",
                r.study.name,
                r.file.display(),
                r.study.design.n_runs(),
                r.failed,
                r.seconds
            );
        }
        let _ = writeln!(
            s,
            "\nFailed runs are expected only in `{LAGGED}`: the paper's lagged scheme diverges \
             for this vehicle (see below).\n"
        );
        let _ = writeln!(s, "## Readings of the radii\n");
        let _ = writeln!(
            s,
            "At {} km/h a curve of radius R gives a lateral acceleration v^2/R: {}. That is \
             far too little for LLTR {}-{} with Table 1's vehicle, so every figure and \
             every claim is computed for two readings:\n",
            fmt_num(ctx.v0_kmh),
            PAPER_RADII
                .iter()
                .map(|r| format!(
                    "{:.3} m/s^2 at {} m",
                    (ctx.v0_kmh / 3.6).powi(2) / r,
                    fmt_num(*r)
                ))
                .collect::<Vec<_>>()
                .join(", "),
            fmt_num(PAPER_BRAKE_LLTR_WIDE),
            fmt_num(PAPER_WINDING_LLTR_DISPERSED)
        );
        let _ = writeln!(
            s,
            "* **A: radii as printed** ({} m);\n* **B: radii / {}** ({} m), the reading that \
             fits the printed LLTR magnitudes (for the winding road: `radius_scale = {}`, \
             i.e. the road `paper-583m-tight`).\n\nThe other candidate explanation, the same \
             LLTR reached at {} m/s on the printed radii, was not run. A further candidate \
             mechanism, the pitch surge of the liquid after the stop unloading the front \
             axle, is examined on both readings (claim 11).\n",
            PAPER_RADII.map(fmt_num).join(", "),
            fmt_num(1.0 / READING_B_SCALE),
            PAPER_RADII.map(|r| fmt_num(r * READING_B_SCALE)).join(", "),
            fmt_num(READING_B_SCALE),
            fmt_num(ALT_READING_SPEED)
        );
        let _ = writeln!(s, "## Claims of the paper beside ours\n");
        let _ = writeln!(
            s,
            "Agreement rule: a magnitude agrees when ours is within {:.0} % of the paper's \
             value (for a random speed profile: or the paper's value lies inside our 5-95 % \
             band of the per-run maximum, unless our 5 % quantile is already 1, i.e. 95 % of the runs \
             lift a wheel); \"nearly flat\" means a relative change of the mean \
             below {:.0} %, \"rising clearly\" above it. \"Up to the stop\" is the braking \
             phase (what the paper's Fig. 5 shows); \"over the run\" includes the time after \
             the stop, in which LLTR is exactly 1 while a wheel is lifted.\n",
            REL_TOL * 100.0,
            FLAT_TOL * 100.0
        );
        let _ = writeln!(
            s,
            "| # | claim | paper | ours, A: radii as printed | ours, B: radii / {} | A | B \
             |\n|---|---|---|---|---|---|---|",
            fmt_num(1.0 / READING_B_SCALE)
        );
        for (i, c) in self.claims.iter().enumerate() {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} | {} |",
                i + 1,
                c[0],
                c[1],
                c[2],
                c[3],
                c[4],
                c[5]
            );
        }
        let _ = writeln!(s, "\nWhy, claim by claim:\n");
        for (i, c) in self.claims.iter().enumerate() {
            let _ = writeln!(s, "{}. {}", i + 1, c[6]);
        }
        s.push('\n');
        for (title, body) in &self.sections {
            let _ = writeln!(s, "## {title}\n\n{}", body.trim_end());
            s.push('\n');
        }
        s
    }
}

/// A number as written in a study (shortest round-trip form, no trailing `.0`).
fn fmt_num(v: f64) -> String {
    let r = (v * 1e9).round() / 1e9;
    format!("{r}")
}

fn verdict(ok: bool) -> String {
    if ok { "agree" } else { "disagree" }.into()
}

fn close(ours: f64, paper: f64) -> bool {
    (ours - paper).abs() <= REL_TOL * paper.abs()
}

// ---------------------------------------------------------------------------------------
// Data access
// ---------------------------------------------------------------------------------------

/// A factor level to select rows by.
#[derive(Clone, Copy)]
enum Lv<'a> {
    N(f64),
    S(&'a str),
}

/// The rows of `df` whose factor columns take the given levels (numbers to 1e-9).
fn select(df: &DataFrame, by: &[(&str, Lv<'_>)]) -> Result<DataFrame> {
    let mut e: Option<Expr> = None;
    for (k, v) in by {
        let c = match *v {
            Lv::N(x) => {
                let eps = 1e-9 * x.abs().max(1.0);
                col(*k).gt(lit(x - eps)).and(col(*k).lt(lit(x + eps)))
            }
            Lv::S(s) => col(*k).eq(lit(s)),
        };
        e = Some(match e {
            Some(p) => p.and(c),
            None => c,
        });
    }
    let lf = df.clone().lazy();
    let lf = match e {
        Some(e) => lf.filter(e),
        None => lf,
    };
    Ok(lf.collect()?)
}

fn f64s(df: &DataFrame, name: &str) -> Result<Vec<f64>> {
    let c = df
        .column(name)
        .map_err(|e| anyhow::anyhow!("no column {name:?}: {e}"))?
        .cast(&DataType::Float64)?;
    Ok(c.f64()?.iter().map(|v| v.unwrap_or(f64::NAN)).collect())
}

fn strs(df: &DataFrame, name: &str) -> Result<Vec<String>> {
    let c = df
        .column(name)
        .map_err(|e| anyhow::anyhow!("no column {name:?}: {e}"))?;
    Ok(c.str()?
        .iter()
        .map(|v| v.unwrap_or("").to_owned())
        .collect())
}

/// The single value of `name` in the one summary row selected by `by`.
fn one(df: &DataFrame, by: &[(&str, Lv<'_>)], name: &str) -> Result<f64> {
    let rows = select(df, by)?;
    let v = f64s(&rows, name)?;
    match v.first() {
        Some(x) => Ok(*x),
        None => bail!("no row for the selection in column {name}"),
    }
}

/// The first run index of the rows selected by `by`.
fn run_of(df: &DataFrame, by: &[(&str, Lv<'_>)]) -> Result<u64> {
    let rows = select(df, by)?;
    let v = f64s(&rows, "run")?;
    match v.first() {
        Some(x) => Ok(*x as u64),
        None => bail!("no run for the selection"),
    }
}

// ---------------------------------------------------------------------------------------
// In-process simulation
// ---------------------------------------------------------------------------------------

/// One run's full time history.
struct Trace {
    t: Vec<f64>,
    a_pitch: Vec<f64>,
    a_roll: Vec<f64>,
    forces_kn: [Vec<f64>; 4],
    lf: Vec<f64>,
    lr: Vec<f64>,
    theta_roll_deg: Vec<f64>,
    theta_pitch_deg: Vec<f64>,
    outcome: Result<RunMetrics, SimError>,
}

/// Simulates one configuration, as a study run does (same plant, inputs and seed).
/// `zero_pitch` replaces the pitch input by zeros (a roll-plane-only run).
fn simulate_config(config: &RunConfig, dir: &Path, seed: u64, zero_pitch: bool) -> Result<Trace> {
    let (model, maneuver) = config.build(dir).map_err(anyhow::Error::msg)?;
    let sim = Simulator::new(&model, config.solver)?;
    let mut buf = InputBuffers::default();
    let mut rng = rng_from_seed(seed);
    maneuver.generate(config.solver.dt, &mut rng, &mut buf)?;
    let zeros = vec![0.0; buf.len()];
    let mut exc = buf.excitation();
    if zero_pitch {
        exc = Excitation {
            dt: exc.dt,
            roll: exc.roll,
            pitch: Channel::smooth(&zeros),
        };
    }
    let mut h = History::default();
    let outcome = sim.run(&exc, &mut h);
    let s = &h.samples;
    let n = s.len();
    let col =
        |f: &dyn Fn(&slosh_core::StepOutput) -> f64| -> Vec<f64> { s.iter().map(f).collect() };
    Ok(Trace {
        t: col(&|o| o.t),
        a_pitch: if zero_pitch {
            zeros[..n].to_vec()
        } else {
            buf.a_pitch[..n].to_vec()
        },
        a_roll: buf.a_roll[..n].to_vec(),
        forces_kn: std::array::from_fn(|k| col(&|o| o.forces[k] / 1e3)),
        lf: col(&|o| o.lltr_front),
        lr: col(&|o| o.lltr_rear),
        theta_roll_deg: col(&|o| o.roll[2].to_degrees()),
        theta_pitch_deg: col(&|o| o.pitch[2].to_degrees()),
        outcome,
    })
}

fn simulate_run(study: &Study, run: u64) -> Result<Trace> {
    let p = study.design.point(run);
    let config = study.config_for(&p.factors).map_err(anyhow::Error::msg)?;
    simulate_config(&config, &study.dir(), p.seed, false)
}

fn draw_history(out: &Path, file: &str, title: &str, tr: &Trace, r: &mut Report) -> Result<()> {
    let f = &tr.forces_kn;
    plot::plot_history(
        &out.join(file),
        title,
        &tr.t,
        [&f[0], &f[1], &f[2], &f[3]],
        &tr.lf,
        &tr.lr,
    )?;
    r.figures += 1;
    Ok(())
}

/// Braking-phase metrics of a brake-in-turn trace.
#[derive(Clone, Copy, Debug)]
struct BrakeM {
    t_brake: f64,
    t_stop: f64,
    front_to_stop: f64,
    rear_to_stop: f64,
    front_run: f64,
    rear_run: f64,
    t_peak_run: f64,
    lift_time: Option<f64>,
    min_front_wheel_after_stop_kn: f64,
    min_front_axle_after_stop_kn: f64,
    a_lat: f64,
}

impl BrakeM {
    fn peak_to_stop(&self) -> f64 {
        self.front_to_stop.max(self.rear_to_stop)
    }
    fn axle_to_stop(&self) -> &'static str {
        if self.front_to_stop >= self.rear_to_stop {
            "front"
        } else {
            "rear"
        }
    }
    fn axle_run(&self) -> &'static str {
        if self.front_run >= self.rear_run {
            "front"
        } else {
            "rear"
        }
    }
}

fn brake_metrics(tr: &Trace) -> BrakeM {
    let n = tr.t.len();
    let ib = tr.a_pitch.iter().position(|a| *a > 1e-9).unwrap_or(0);
    let is = (ib..n).find(|&i| tr.a_pitch[i] <= 1e-9).unwrap_or(n - 1);
    let max = |v: &[f64], range: std::ops::Range<usize>| {
        v[range].iter().fold(0.0f64, |m, x| m.max(x.abs()))
    };
    let lmax: Vec<f64> = tr.lf.iter().zip(&tr.lr).map(|(a, b)| a.max(*b)).collect();
    let peak = lmax.iter().fold(0.0f64, |m, x| m.max(*x));
    let ip = lmax.iter().position(|x| *x >= peak).unwrap_or(0);
    let min_front = |range: std::ops::Range<usize>| {
        range.fold(f64::INFINITY, |m, i| {
            m.min(tr.forces_kn[0][i]).min(tr.forces_kn[1][i])
        })
    };
    BrakeM {
        t_brake: tr.t[ib],
        t_stop: tr.t[is],
        front_to_stop: max(&tr.lf, 0..is + 1),
        rear_to_stop: max(&tr.lr, 0..is + 1),
        front_run: max(&tr.lf, 0..n),
        rear_run: max(&tr.lr, 0..n),
        t_peak_run: tr.t[ip],
        lift_time: tr
            .outcome
            .as_ref()
            .ok()
            .and_then(|m| m.wheel_lift.map(|l| l.time)),
        min_front_wheel_after_stop_kn: min_front(is..n),
        min_front_axle_after_stop_kn: (is..n).fold(f64::INFINITY, |m, i| {
            m.min(tr.forces_kn[0][i] + tr.forces_kn[1][i])
        }),
        a_lat: tr.a_roll[ib].abs(),
    }
}

// ---------------------------------------------------------------------------------------
// Brake in turn (Figs. 5-7)
// ---------------------------------------------------------------------------------------

/// Per reading (A, B), per printed radius: sloshing and rigid metrics.
struct BrakeData {
    /// `[reading][radius index] = (sloshing, rigid)`.
    m: [[(BrakeM, BrakeM); 3]; 2],
    /// Lowest roll mode (liquid-dominated, chassis-liquid coupled) of the sloshing model, Hz.
    f_mode: f64,
    /// Whole-run maxima from the stored runs (`[reading][radius] = (slosh, rigid)`).
    stored: [[(f64, f64); 3]; 2],
}

fn reading_name(k: usize) -> &'static str {
    ["A (radius as printed)", "B (radius / 10)"][k]
}

fn reading_tag(k: usize) -> &'static str {
    ["A_printed", "B_tenth"][k]
}

fn radius_for(k: usize, r: f64) -> f64 {
    if k == 0 { r } else { r * READING_B_SCALE }
}

fn brake_section(run: &Ran, out: &Path, rep: &mut Report) -> Result<BrakeData> {
    let st = &run.study;
    let mut m = [[(None, None); 3]; 2];
    let mut stored = [[(0.0, 0.0); 3]; 2];
    let mut body = String::new();
    let _ = writeln!(
        body,
        "Study `{}` ({}), braking from {} km/h at {} m/s^2. Up to the stop = from the start \
         to the instant the vehicle stops; over the run = the whole {} s. Peak LLTR is the \
         larger of the two axles. The lateral acceleration is v0^2/R on the arc.\n",
        st.name,
        run.file.display(),
        fmt_num(st.base.maneuver.initial_speed_kmh.unwrap_or(f64::NAN)),
        fmt_num(st.base.maneuver.deceleration.unwrap_or(f64::NAN)),
        fmt_num(st.base.maneuver.duration.unwrap_or(f64::NAN)),
    );
    let _ = writeln!(
        body,
        "| reading | R (m) | a_lat (m/s^2) | cargo | max LLTR front / rear up to the stop | \
         worst axle up to the stop | max LLTR front / rear over the run | first wheel lift \
         (s) | lowest front wheel / axle load after the stop (kN) |\n|---|---|---|---|---|---|---|---|---|"
    );
    let figs = ["5", "6", "7"];
    for k in 0..2 {
        for (j, &r0) in PAPER_RADII.iter().enumerate() {
            let r = radius_for(k, r0);
            let mut pair = [None, None];
            for (c, cargo) in ["sloshing", "rigid"].into_iter().enumerate() {
                let by = [("maneuver.radius", Lv::N(r)), ("tank.cargo", Lv::S(cargo))];
                let idx = run_of(&run.runs, &by)?;
                let tr = simulate_run(st, idx)?;
                let bm = brake_metrics(&tr);
                let stored_max = one(&run.runs, &by, "lltr_max")?;
                if c == 0 {
                    stored[k][j].0 = stored_max;
                    draw_history(
                        out,
                        &format!(
                            "fig{}_brake_R{}_{}.png",
                            figs[j],
                            fmt_num(r),
                            reading_tag(k)
                        ),
                        &format!(
                            "Fig. {}, reading {}: brake in turn, R = {} m, sloshing",
                            figs[j],
                            reading_name(k),
                            fmt_num(r)
                        ),
                        &tr,
                        rep,
                    )?;
                } else {
                    stored[k][j].1 = stored_max;
                }
                let _ = writeln!(
                    body,
                    "| {} | {} | {:.3} | {} | {:.3} / {:.3} | {} | {:.3} / {:.3} | {} | {:.1} / {:.1} |",
                    reading_name(k),
                    fmt_num(r),
                    bm.a_lat,
                    cargo,
                    bm.front_to_stop,
                    bm.rear_to_stop,
                    bm.axle_to_stop(),
                    bm.front_run,
                    bm.rear_run,
                    bm.lift_time
                        .map(|t| format!("{t:.2}"))
                        .unwrap_or_else(|| "none".into()),
                    bm.min_front_wheel_after_stop_kn,
                    bm.min_front_axle_after_stop_kn
                );
                pair[c] = Some(bm);
            }
            m[k][j] = (pair[0], pair[1]);
        }
    }
    let m = m.map(|row| row.map(|(a, b)| (a.expect("filled"), b.expect("filled"))));
    // Summary figures: max LLTR up to the stop against R, per reading.
    let mut fig_lines = String::new();
    for k in 0..2 {
        let xs: Vec<f64> = PAPER_RADII.iter().map(|r| radius_for(k, *r)).collect();
        let pick =
            |f: &dyn Fn(&(BrakeM, BrakeM)) -> f64| -> Vec<f64> { m[k].iter().map(f).collect() };
        let series = vec![
            (
                "sloshing, front".to_owned(),
                xs.clone(),
                pick(&|p| p.0.front_to_stop),
            ),
            (
                "sloshing, rear".to_owned(),
                xs.clone(),
                pick(&|p| p.0.rear_to_stop),
            ),
            (
                "rigid, front".to_owned(),
                xs.clone(),
                pick(&|p| p.1.front_to_stop),
            ),
            (
                "rigid, rear".to_owned(),
                xs.clone(),
                pick(&|p| p.1.rear_to_stop),
            ),
        ];
        let file = format!("fig5-7_summary_{}.png", reading_tag(k));
        plot::plot_lines_with_markers(
            &out.join(&file),
            &format!(
                "Figs. 5-7, reading {}: max LLTR up to the stop against turn radius",
                reading_name(k)
            ),
            "turn radius R (m)",
            "max LLTR up to the stop (-)",
            &series,
        )?;
        rep.figures += 1;
        let _ = writeln!(
            fig_lines,
            "![Figs. 5-7 summary, reading {}]({file})\n",
            reading_name(k)
        );
    }
    let cfg = st
        .config_for(
            &st.design
                .point(run_of(&run.runs, &[("tank.cargo", Lv::S("sloshing"))])?)
                .factors,
        )
        .map_err(anyhow::Error::msg)?;
    let model = TankerModel::new(&cfg.vehicle, &cfg.tank, Cargo::Sloshing)?;
    let modes = model.linear_planes().0.modes();
    let f_mode = modes.first().map(|m| m.frequency).unwrap_or(f64::NAN);
    let _ = writeln!(
        body,
        "\nThe roll plane of the sloshing model has modes at {} Hz (the lowest is the \
         liquid-dominated chassis-liquid mode; its period {:.2} s is the \"cycle\" of claim 4). \
         Braking from v0 at d lasts v0/d = {:.2} s, i.e. {:.2} such cycles.\n",
        modes
            .iter()
            .map(|m| format!("{:.3} (damping ratio {:.3})", m.frequency, m.damping_ratio))
            .collect::<Vec<_>>()
            .join(", "),
        1.0 / f_mode,
        m[0][0].0.t_stop - m[0][0].0.t_brake,
        (m[0][0].0.t_stop - m[0][0].0.t_brake) * f_mode
    );
    let mut figs_md = String::new();
    for (j, fig) in figs.iter().enumerate() {
        for k in 0..2 {
            let r = radius_for(k, PAPER_RADII[j]);
            let _ = writeln!(
                figs_md,
                "![Fig. {fig}, reading {}](fig{fig}_brake_R{}_{}.png)\n",
                reading_name(k),
                fmt_num(r),
                reading_tag(k)
            );
        }
    }
    body += "\nTime histories (sloshing cargo; suspension forces and LLTR of each axle), one \
             per paper figure and reading:\n\n";
    body += &figs_md;
    body += "Summary (both cargo models):\n\n";
    body += &fig_lines;
    rep.section("Brake in turn (Figs. 5-7)", body);
    Ok(BrakeData { m, f_mode, stored })
}

// ---------------------------------------------------------------------------------------
// Winding road (Figs. 10-12)
// ---------------------------------------------------------------------------------------

/// Per reading, per paper COV: (mean, p05, p95, max) of the per-run max LLTR.
struct WindingData {
    stats: [[[f64; 4]; 3]; 2],
    /// Per reading, per paper COV: fraction of runs that lift a wheel.
    lift: [[f64; 3]; 2],
}

const SCALE_KEY: &str = "maneuver.radius_scale";
const COV_KEY: &str = "maneuver.speed_cov";

fn scale_for(k: usize) -> f64 {
    if k == 0 { 1.0 } else { READING_B_SCALE }
}

fn winding_section(run: &Ran, out: &Path, rep: &mut Report) -> Result<WindingData> {
    let st = &run.study;
    let mut stats = [[[0.0; 4]; 3]; 2];
    let mut lift = [[0.0; 3]; 2];
    let mut body = String::new();
    let _ = writeln!(
        body,
        "Study `{}` ({}): the 583 m road `{}` at a mean of {} km/h, {} speed profile(s) per \
         cell. Statistics of the per-run max LLTR (the larger axle over the whole road); the \
         history shown is the replicate whose max LLTR is the median of its cell.\n",
        st.name,
        run.file.display(),
        st.base.maneuver.road.as_deref().unwrap_or("paper-583m"),
        fmt_num(st.base.maneuver.mean_speed_kmh.unwrap_or(f64::NAN)),
        st.design.replicates()
    );
    let _ = writeln!(
        body,
        "| reading | speed COV | runs | mean | p05 | p50 | p95 | max | P(wheel lift) | measured \
         speed COV (mean) |\n|---|---|---|---|---|---|---|---|---|---|"
    );
    let figs = ["10", "11", "12"];
    let mut figs_md = String::new();
    for k in 0..2 {
        for (j, &cov) in PAPER_COVS.iter().enumerate() {
            let by = [(COV_KEY, Lv::N(cov)), (SCALE_KEY, Lv::N(scale_for(k)))];
            let g = |c: &str| one(&run.summary, &by, c);
            let s = [
                g("lltr_max_mean")?,
                g("lltr_max_p05")?,
                g("lltr_max_p95")?,
                g("lltr_max_max")?,
            ];
            stats[k][j] = s;
            lift[k][j] = g("p_wheel_lift")?;
            let rows = select(&run.runs, &by)?;
            let ok = strs(&rows, "status")?;
            let lm = f64s(&rows, "lltr_max")?;
            let idx = f64s(&rows, "run")?;
            let cv = f64s(&rows, "speed_cov")?;
            let mut good: Vec<(f64, f64)> = lm
                .iter()
                .zip(&idx)
                .zip(&ok)
                .filter(|(_, s)| s.as_str() == results::STATUS_OK)
                .map(|((l, i), _)| (*l, *i))
                .collect();
            good.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
            let cv_mean = cv.iter().sum::<f64>() / cv.len().max(1) as f64;
            let _ = writeln!(
                body,
                "| {} | {} % | {} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.2} % |",
                reading_name(k),
                fmt_num(cov * 100.0),
                g("n")?,
                s[0],
                s[1],
                g("lltr_max_p50")?,
                s[2],
                s[3],
                g("p_wheel_lift")?,
                cv_mean * 100.0
            );
            let Some(&(_, median_run)) = good.get(good.len() / 2) else {
                bail!("{}: no successful run at COV {cov}", st.name);
            };
            let tr = simulate_run(st, median_run as u64)?;
            let file = format!(
                "fig{}_winding_cov{}_{}.png",
                figs[j],
                fmt_num(cov * 100.0),
                reading_tag(k)
            );
            draw_history(
                out,
                &file,
                &format!(
                    "Fig. {}, reading {}: winding road, speed COV {} %, run {}",
                    figs[j],
                    reading_name(k),
                    fmt_num(cov * 100.0),
                    median_run
                ),
                &tr,
                rep,
            )?;
            let _ = writeln!(
                figs_md,
                "![Fig. {}, reading {}]({file})\n",
                figs[j],
                reading_name(k)
            );
        }
    }
    body += "\n";
    body += &figs_md;
    rep.section("Winding road (Figs. 10-12)", body);
    Ok(WindingData { stats, lift })
}

// ---------------------------------------------------------------------------------------
// Speed COV (Fig. 13)
// ---------------------------------------------------------------------------------------

struct CovData {
    /// Per reading: (cov, mean of per-run max LLTR) in COV order.
    mean: [Vec<(f64, f64)>; 2],
}

fn cov_section(run: &Ran, out: &Path, rep: &mut Report) -> Result<CovData> {
    let st = &run.study;
    let mut body = String::new();
    let _ = writeln!(
        body,
        "Study `{}` ({}): {} speed profile(s) per COV level. \"Mean LLTR\" is read as the mean \
         over the profiles of the per-run max LLTR; the mean over the profiles of the \
         time-mean LLTR (front axle) is shown too.\n",
        st.name,
        run.file.display(),
        st.design.replicates()
    );
    let _ = writeln!(
        body,
        "| reading | speed COV | mean of max LLTR | p95 of max LLTR | largest max LLTR | mean of \
         time-mean LLTR front |\n|---|---|---|---|---|---|"
    );
    let mut mean: [Vec<(f64, f64)>; 2] = [vec![], vec![]];
    let mut figs_md = String::new();
    for k in 0..2 {
        let rows = select(&run.summary, &[(SCALE_KEY, Lv::N(scale_for(k)))])?;
        let covs = f64s(&rows, COV_KEY)?;
        let mut order: Vec<usize> = (0..covs.len()).collect();
        order.sort_by(|a, b| covs[*a].total_cmp(&covs[*b]));
        let col = |c: &str| -> Result<Vec<f64>> {
            let v = f64s(&rows, c)?;
            Ok(order.iter().map(|&i| v[i]).collect())
        };
        let xs: Vec<f64> = order.iter().map(|&i| covs[i] * 100.0).collect();
        let (mm, p95, mx, tm) = (
            col("lltr_max_mean")?,
            col("lltr_max_p95")?,
            col("lltr_max_max")?,
            col("lltr_front_mean_mean")?,
        );
        for i in 0..xs.len() {
            let _ = writeln!(
                body,
                "| {} | {} % | {:.3} | {:.3} | {:.3} | {:.4} |",
                reading_name(k),
                fmt_num(xs[i]),
                mm[i],
                p95[i],
                mx[i],
                tm[i]
            );
        }
        mean[k] = xs
            .iter()
            .map(|x| x / 100.0)
            .zip(mm.iter().copied())
            .collect();
        let file = format!("fig13_cov_{}.png", reading_tag(k));
        plot::plot_lines_with_markers(
            &out.join(&file),
            &format!(
                "Fig. 13, reading {}: LLTR against speed COV (mean {} km/h)",
                reading_name(k),
                fmt_num(st.base.maneuver.mean_speed_kmh.unwrap_or(f64::NAN))
            ),
            "speed COV (%)",
            "LLTR (-)",
            &[
                ("mean of max LLTR".into(), xs.clone(), mm),
                ("95th percentile of max LLTR".into(), xs.clone(), p95),
                ("largest max LLTR".into(), xs.clone(), mx),
                ("mean of time-mean LLTR, front".into(), xs.clone(), tm),
            ],
        )?;
        rep.figures += 1;
        let _ = writeln!(figs_md, "![Fig. 13, reading {}]({file})\n", reading_name(k));
    }
    body += "\n";
    body += &figs_md;
    rep.section("Speed dispersion (Fig. 13)", body);
    Ok(CovData { mean })
}

fn interp(points: &[(f64, f64)], x: f64) -> f64 {
    for w in points.windows(2) {
        let ((x0, y0), (x1, y1)) = (w[0], w[1]);
        if x >= x0 - 1e-12 && x <= x1 + 1e-12 {
            return if x1 > x0 {
                y0 + (y1 - y0) * (x - x0) / (x1 - x0)
            } else {
                y0
            };
        }
    }
    f64::NAN
}

// ---------------------------------------------------------------------------------------
// The claim table
// ---------------------------------------------------------------------------------------

fn claim_table(ctx: &Ctx, b: &BrakeData, w: &WindingData, c: &CovData, rep: &mut Report) {
    let radii = |k: usize| {
        PAPER_RADII
            .iter()
            .map(|r| fmt_num(radius_for(k, *r)))
            .collect::<Vec<_>>()
            .join(" / ")
    };
    let last = PAPER_RADII.len() - 1;

    // 1. Sloshing vs rigid.
    let inc = |k: usize, j: usize| {
        let (s, r) = b.m[k][j];
        (s.peak_to_stop() / r.peak_to_stop() - 1.0) * 100.0
    };
    let mut cells = Vec::new();
    let mut oks = Vec::new();
    for k in 0..2 {
        let v: Vec<f64> = (0..3).map(|j| inc(k, j)).collect();
        let run_inc: Vec<f64> = (0..3)
            .map(|j| (b.stored[k][j].0 / b.stored[k][j].1 - 1.0) * 100.0)
            .collect();
        oks.push(v.iter().all(|x| close(*x, PAPER_SLOSH_INCREASE_PCT)));
        cells.push(format!(
            "{} % up to the stop; {} % over the run (R = {} m)",
            v.iter()
                .map(|x| format!("{x:+.0}"))
                .collect::<Vec<_>>()
                .join(" / "),
            run_inc
                .iter()
                .map(|x| format!("{x:+.0}"))
                .collect::<Vec<_>>()
                .join(" / "),
            radii(k)
        ));
    }
    rep.claims.push([
        format!(
            "Sloshing raises max LLTR over rigid cargo at {} % fill (brake in turn)",
            fmt_num(ctx.fill * 100.0)
        ),
        format!("about +{} %", fmt_num(PAPER_SLOSH_INCREASE_PCT)),
        cells[0].clone(),
        cells[1].clone(),
        verdict(oks[0]),
        verdict(oks[1]),
        format!(
            "Judged on the braking phase (up to the stop), where both cargo models keep all \
             wheels down. The sloshing liquid adds a dynamic overshoot of {} % (A) and {} % \
             (B) on the braking phase; over the whole run the sloshing runs lift a wheel after \
             the stop (LLTR 1), which inflates the ratio to the values in the second group.",
            range3(|j| inc(0, j)),
            range3(|j| inc(1, j)),
        ),
    ]);

    // 2-3. Magnitudes at the widest and tightest radius.
    for (j, paper, label) in [
        (0usize, PAPER_BRAKE_LLTR_WIDE, "widest"),
        (last, PAPER_BRAKE_LLTR_TIGHT, "tightest"),
    ] {
        let cell = |k: usize| {
            let (s, _) = b.m[k][j];
            format!(
                "{:.3} up to the stop ({} axle); {:.3} over the run (R = {} m, a_lat {:.2} m/s^2)",
                s.peak_to_stop(),
                s.axle_to_stop(),
                b.stored[k][j].0,
                fmt_num(radius_for(k, PAPER_RADII[j])),
                s.a_lat
            )
        };
        let ok = |k: usize| close(b.m[k][j].0.peak_to_stop(), paper);
        rep.claims.push([
            format!(
                "Max LLTR braking at {} m/s^2 from {} km/h, {label} radius (R = {} m printed), \
                 sloshing",
                fmt_num(ctx.decel),
                fmt_num(ctx.v0_kmh),
                fmt_num(PAPER_RADII[j])
            ),
            format!("about {}", fmt_num(paper)),
            cell(0),
            cell(1),
            verdict(ok(0)),
            verdict(ok(1)),
            format!(
                "On the printed radius the lateral acceleration ({:.2} m/s^2) gives a braking-phase \
                 peak of {:.3}, {} the paper's {}; ten times smaller radii give {:.3} ({}). \
                 The over-the-run value is 1 whenever a wheel lifts after the stop, which \
                 happens on both readings (claim 11).",
                b.m[0][j].0.a_lat,
                b.m[0][j].0.peak_to_stop(),
                if ok(0) { "close to" } else { "far from" },
                fmt_num(paper),
                b.m[1][j].0.peak_to_stop(),
                if ok(1) { "within the tolerance" } else { "outside the tolerance" }
            ),
        ]);
    }

    // 4. Cycles to the peak.
    let cyc = |k: usize, j: usize| {
        let s = b.m[k][j].0;
        (s.t_peak_run - s.t_brake) * b.f_mode
    };
    let mut cells = Vec::new();
    let mut oks = Vec::new();
    for k in 0..2 {
        let v: Vec<f64> = (0..3).map(|j| cyc(k, j)).collect();
        oks.push(v.iter().all(|x| close(*x, PAPER_PEAK_CYCLES)));
        cells.push(format!(
            "{} cycles from braking onset to the run's peak (R = {} m)",
            v.iter()
                .map(|x| format!("{x:.1}"))
                .collect::<Vec<_>>()
                .join(" / "),
            radii(k)
        ));
    }
    rep.claims.push([
        "The LLTR peak comes after about 5 chassis-liquid cycles (brake in turn, sloshing)".into(),
        format!("about {}", fmt_num(PAPER_PEAK_CYCLES)),
        cells[0].clone(),
        cells[1].clone(),
        verdict(oks[0]),
        verdict(oks[1]),
        format!(
            "A cycle is the period of the lowest (liquid-dominated) roll mode, {:.2} s. The \
             braking phase itself lasts only {:.2} cycles, so a peak after about 5 cycles can \
             only come after the stop: in our runs the peak of the run is the first wheel \
             lift (LLTR 1) after the stop, driven by the pitch surge.",
            1.0 / b.f_mode,
            (b.m[0][0].0.t_stop - b.m[0][0].0.t_brake) * b.f_mode
        ),
    ]);

    // 5. Worst axle.
    let mut cells = Vec::new();
    let mut oks = Vec::new();
    for k in 0..2 {
        let to_stop: Vec<&str> = (0..3).map(|j| b.m[k][j].0.axle_to_stop()).collect();
        let run: Vec<&str> = (0..3).map(|j| b.m[k][j].0.axle_run()).collect();
        oks.push(to_stop.iter().all(|a| *a == PAPER_WORST_AXLE));
        cells.push(format!(
            "up to the stop: {}; over the run: {} (R = {} m)",
            to_stop.join(" / "),
            run.join(" / "),
            radii(k)
        ));
    }
    rep.claims.push([
        "The front axle is the worst (brake in turn, sloshing)".into(),
        PAPER_WORST_AXLE.into(),
        cells[0].clone(),
        cells[1].clone(),
        verdict(oks[0]),
        verdict(oks[1]),
        {
            let count = |k: usize, run: bool| {
                (0..3)
                    .filter(|&j| {
                        let m = b.m[k][j].0;
                        (if run { m.axle_run() } else { m.axle_to_stop() }) == PAPER_WORST_AXLE
                    })
                    .count()
            };
            format!(
                "Judged on the braking phase: the {PAPER_WORST_AXLE} axle is worst at {} of 3 \
                 radii on A and {} of 3 on B while braking (the liquid's forward surge while \
                 braking loads the front axle, lowering its LLTR on the wide curves), and at {} \
                 of 3 (A) and {} of 3 (B) over the whole run, where the surge after the stop \
                 unloads the front axle (claim 11).",
                count(0, false),
                count(1, false),
                count(0, true),
                count(1, true)
            )
        },
    ]);

    // 6-8. Winding road magnitudes.
    let pct = |c: f64| fmt_num(c * 100.0);
    for (j, paper, what) in [
        (
            0usize,
            PAPER_WINDING_LLTR_CONSTANT,
            format!("constant speed {} km/h", fmt_num(ctx.mean_kmh)),
        ),
        (
            1,
            PAPER_WINDING_LLTR_MEDIUM,
            format!("speed COV {} %", pct(PAPER_COVS[1])),
        ),
        (
            2,
            PAPER_WINDING_LLTR_DISPERSED,
            format!("speed COV {} %", pct(PAPER_COVS[2])),
        ),
    ] {
        let ok = |k: usize| {
            let s = w.stats[k][j];
            let saturated = s[1] >= 1.0 && paper < 1.0;
            !saturated && (close(s[0], paper) || (j > 0 && s[1] <= paper && paper <= s[2]))
        };
        let cell = |k: usize| {
            let s = w.stats[k][j];
            if j == 0 {
                format!("{:.3}", s[0])
            } else {
                format!(
                    "mean {:.3}, 5-95 % {:.3}-{:.3}, largest {:.3}",
                    s[0], s[1], s[2], s[3]
                )
            }
        };
        rep.claims.push([
            format!("Winding road max LLTR, {what}"),
            fmt_num(paper),
            cell(0),
            cell(1),
            verdict(ok(0)),
            verdict(ok(1)),
            format!(
                "At the printed radii the road's lateral acceleration is v^2/R at most \
                 {:.2} m/s^2 at the mean speed, so max LLTR stays at {:.3} (mean); with radii / \
                 {} it is {:.3}. {} A wheel lifts (LLTR exactly 1) in {:.0} % (A) and {:.0} % \
                 (B) of the runs{}",
                (ctx.mean_kmh / 3.6).powi(2) / PAPER_RADII[last],
                w.stats[0][j][0],
                fmt_num(1.0 / READING_B_SCALE),
                w.stats[1][j][0],
                if j == 0 {
                    "The constant-speed case is deterministic."
                } else {
                    "The paper's single value is compared with our distribution over \
                         speed profiles."
                },
                w.lift[0][j] * 100.0,
                w.lift[1][j] * 100.0,
                if w.stats[1][j][0] > 0.999 {
                    "; on B the statistic is saturated at 1, so closeness to the paper's \
                         value there is no match of magnitude."
                } else {
                    "."
                }
            ),
        ]);
    }

    // 9-10. Fig. 13 shape.
    let rel = |k: usize, a: f64, bb: f64| {
        let ya = interp(&c.mean[k], a);
        let yb = interp(&c.mean[k], bb);
        (yb / ya - 1.0) * 100.0
    };
    let flat = |k: usize| rel(k, 0.0, PAPER_FLAT_UP_TO_COV);
    let rise = |k: usize| rel(k, PAPER_FLAT_UP_TO_COV, PAPER_COVS[2]);
    rep.claims.push([
        format!(
            "Mean LLTR nearly flat for speed COV 0 to {} % (Fig. 13)",
            pct(PAPER_FLAT_UP_TO_COV)
        ),
        "nearly flat".into(),
        format!(
            "{:+.1} % from COV 0 to {} %",
            flat(0),
            pct(PAPER_FLAT_UP_TO_COV)
        ),
        format!(
            "{:+.1} % from COV 0 to {} %",
            flat(1),
            pct(PAPER_FLAT_UP_TO_COV)
        ),
        verdict(flat(0).abs() < FLAT_TOL * 100.0),
        verdict(flat(1).abs() < FLAT_TOL * 100.0),
        "Relative change of the mean over the speed profiles of the per-run max LLTR.".into(),
    ]);
    rep.claims.push([
        format!(
            "Mean LLTR rising clearly from {} % to {} % (Fig. 13)",
            pct(PAPER_FLAT_UP_TO_COV),
            pct(PAPER_COVS[2])
        ),
        "rising clearly".into(),
        format!(
            "{:+.1} % from COV {} to {} %",
            rise(0),
            pct(PAPER_FLAT_UP_TO_COV),
            pct(PAPER_COVS[2])
        ),
        format!(
            "{:+.1} % from COV {} to {} %",
            rise(1),
            pct(PAPER_FLAT_UP_TO_COV),
            pct(PAPER_COVS[2])
        ),
        verdict(rise(0) > FLAT_TOL * 100.0 && rise(0) > flat(0)),
        verdict(rise(1) > FLAT_TOL * 100.0 && rise(1) > flat(1)),
        format!(
            "Agree when the rise exceeds the flatness threshold and the change from COV 0 to \
             {} %.",
            pct(PAPER_FLAT_UP_TO_COV)
        ),
    ]);

    // 11. The pitch-surge mechanism.
    let cell = |k: usize| {
        let s = b.m[k][0].0;
        format!(
            "R = {} m: lowest front wheel / axle load after the stop {:.1} / {:.1} kN, first \
             lift at {} s (stop at {:.2} s), front LLTR over the run {:.3} vs {:.3} up to the \
             stop",
            fmt_num(radius_for(k, PAPER_RADII[0])),
            s.min_front_wheel_after_stop_kn,
            s.min_front_axle_after_stop_kn,
            s.lift_time
                .map(|t| format!("{t:.2}"))
                .unwrap_or_else(|| "none".into()),
            s.t_stop,
            s.front_run,
            s.front_to_stop
        )
    };
    let ok = |k: usize| {
        let s = b.m[k][0].0;
        s.min_front_wheel_after_stop_kn <= 0.0 && s.front_run > s.front_to_stop
    };
    rep.claims.push([
        format!(
            "Candidate mechanism (not the paper's words): with the {} m pitch pendulum the \
             liquid's surge after the stop unloads the front axle and inflates front LLTR even \
             on wide curves",
            fmt_num(ctx.pitch_l)
        ),
        format!(
            "front axle worst, LLTR {} even at R = {} m",
            fmt_num(PAPER_BRAKE_LLTR_WIDE),
            fmt_num(PAPER_RADII[0])
        ),
        cell(0),
        cell(1),
        verdict(ok(0)),
        verdict(ok(1)),
        format!(
            "Agree means: after the stop a front wheel load reaches zero or below (a wheel \
             lifts, LLTR 1) and the front LLTR over the run exceeds that of the braking phase. \
             Where it happens it can explain a front-axle-worst finding, but it saturates LLTR \
             at 1 rather than giving the printed {}-{}.",
            fmt_num(PAPER_BRAKE_LLTR_WIDE),
            fmt_num(PAPER_BRAKE_LLTR_TIGHT)
        ),
    ]);
}

/// "lo..hi" of a quantity over the three radii, signed, no decimals.
fn range3(f: impl Fn(usize) -> f64) -> String {
    let v: Vec<f64> = (0..3).map(f).collect();
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    format!("{lo:+.0}..{hi:+.0}")
}

// ---------------------------------------------------------------------------------------
// Slosh damping
// ---------------------------------------------------------------------------------------

fn damping_section(run: &Ran, base_zeta: f64, out: &Path, rep: &mut Report) -> Result<()> {
    let st = &run.study;
    let zetas = levels(&run.summary, "tank.slosh_damping_ratio")?;
    let radii = levels(&run.summary, "maneuver.radius")?;
    let mut body = String::new();
    let _ = writeln!(
        body,
        "The paper gives no slosh damping; everything else here uses {}. Study `{}` ({}): \
         peak LLTR (larger axle) of the sloshing tanker braking in a turn, against the slosh \
         damping ratio.\n",
        fmt_num(base_zeta),
        st.name,
        run.file.display()
    );
    let _ = writeln!(
        body,
        "| R (m) | slosh damping ratio | max LLTR up to the stop | max LLTR over the run | \
         first wheel lift (s) |\n|---|---|---|---|---|"
    );
    let mut series = Vec::new();
    for &r in &radii {
        let mut ys = Vec::new();
        for &z in &zetas {
            let by = [
                ("maneuver.radius", Lv::N(r)),
                ("tank.slosh_damping_ratio", Lv::N(z)),
            ];
            let tr = simulate_run(st, run_of(&run.runs, &by)?)?;
            let m = brake_metrics(&tr);
            let _ = writeln!(
                body,
                "| {} | {} | {:.3} | {:.3} | {} |",
                fmt_num(r),
                fmt_num(z),
                m.peak_to_stop(),
                one(&run.runs, &by, "lltr_max")?,
                m.lift_time
                    .map(|t| format!("{t:.2}"))
                    .unwrap_or_else(|| "none".into())
            );
            ys.push(m.peak_to_stop());
        }
        let reading = if PAPER_RADII.iter().any(|p| (p - r).abs() < 1e-9) {
            "A"
        } else {
            "B"
        };
        series.push((
            format!("R = {} m ({reading})", fmt_num(r)),
            zetas.clone(),
            ys,
        ));
    }
    let rel: Vec<String> = series
        .iter()
        .map(|(l, _, ys)| {
            format!(
                "{l}: {:+.1} % from {} to {}",
                (ys[ys.len() - 1] / ys[0] - 1.0) * 100.0,
                fmt_num(zetas[0]),
                fmt_num(zetas[zetas.len() - 1])
            )
        })
        .collect();
    let _ = writeln!(
        body,
        "\nChange of the braking-phase peak across the damping range: {}.\n",
        rel.join("; ")
    );
    let file = "slosh_damping.png";
    plot::plot_lines_with_markers(
        &out.join(file),
        "Effect of slosh damping: brake in turn, sloshing cargo",
        "slosh damping ratio (-)",
        "max LLTR up to the stop (-)",
        &series,
    )?;
    rep.figures += 1;
    let _ = writeln!(body, "![Slosh damping]({file})\n");
    rep.section("Effect of the slosh damping ratio", body);
    Ok(())
}

/// The distinct values of a numeric summary column, sorted.
fn levels(df: &DataFrame, name: &str) -> Result<Vec<f64>> {
    let mut v = f64s(df, name)?;
    v.sort_by(|a, b| a.total_cmp(b));
    v.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
    Ok(v)
}

// ---------------------------------------------------------------------------------------
// Lagged TMM vs exact
// ---------------------------------------------------------------------------------------

fn lagged_section(run: &Ran, out: &Path, rep: &mut Report) -> Result<()> {
    let st = &run.study;
    let mut body = String::new();
    let dt0 = st.base.solver.dt;
    let cfg_for = |cargo: Cargo| -> Result<RunConfig> {
        let mut c = st.base.clone();
        c.cargo = cargo;
        Ok(c)
    };
    let amp = |cargo: Cargo, dt: f64, zeta: Option<f64>| -> Result<(f64, f64)> {
        let mut c = cfg_for(cargo)?;
        if let Some(z) = zeta {
            c.tank.slosh_damping_ratio = z;
        }
        let model = TankerModel::new(&c.vehicle, &c.tank, c.cargo)?;
        Ok(lagged_amplification_factors(&model, dt))
    };
    let (rs, ps) = amp(Cargo::Sloshing, dt0, None)?;
    let (rs0, ps0) = amp(Cargo::Sloshing, dt0, Some(0.0))?;
    let (rr, pr) = amp(Cargo::Rigid, dt0, None)?;
    let _ = writeln!(
        body,
        "The paper's lagged transfer-matrix scheme (`paper-lagged`) feeds the coupling input of \
         the previous step into the current one. Its one-step amplification factor (spectral \
         radius of the lagged update, `slosh_core::lagged_amplification_factors`) for the Table \
         1 vehicle at dt = {} s: sloshing cargo {rs:.4} (roll) / {ps:.4} (pitch) with slosh \
         damping {}, {rs0:.4} / {ps0:.4} without; rigid cargo {rr:.4} / {pr:.4}. Above 1 the \
         scheme cannot converge: an error grows by that factor every step.\n",
        fmt_num(dt0),
        fmt_num(st.base.tank.slosh_damping_ratio),
    );
    // Divergence times, from the stored runs.
    let _ = writeln!(
        body,
        "Study `{}` ({}), the paper's brake-in-turn cases under both schemes at dt = {} s. For \
         `paper-lagged` the measured difference is the time at which the run diverges and is \
         stopped (the stored run's status, reproduced in-process); for `exact-foh` the run's \
         max LLTR:\n",
        st.name,
        run.file.display(),
        fmt_num(dt0)
    );
    let _ = writeln!(
        body,
        "| cargo | R (m) | paper-lagged | exact-foh max LLTR over the run | largest difference \
         of LLTR (either axle) before the lagged run stopped |\n|---|---|---|---|---|"
    );
    let radii = levels(&run.runs, "maneuver.radius")?;
    for cargo in ["sloshing", "rigid"] {
        for &r in &radii {
            let lag = select(
                &run.runs,
                &[
                    ("solver.scheme", Lv::S("paper-lagged")),
                    ("tank.cargo", Lv::S(cargo)),
                    ("maneuver.radius", Lv::N(r)),
                ],
            )?;
            let status = strs(&lag, "status")?.into_iter().next().unwrap_or_default();
            let by_exact = [
                ("solver.scheme", Lv::S("exact-foh")),
                ("tank.cargo", Lv::S(cargo)),
                ("maneuver.radius", Lv::N(r)),
            ];
            let tr = simulate_run(st, f64s(&lag, "run")?[0] as u64)?;
            let ex = simulate_run(st, run_of(&run.runs, &by_exact)?)?;
            let diff = tr
                .lf
                .iter()
                .zip(&ex.lf)
                .chain(tr.lr.iter().zip(&ex.lr))
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            let lag_text = if status == results::STATUS_OK {
                format!("completed, max LLTR {:.3}", f64s(&lag, "lltr_max")?[0])
            } else {
                match &tr.outcome {
                    Err(SimError::Diverged { time, plane, .. }) => {
                        let (time, plane) = (*time, *plane);
                        format!("diverged in the {plane:?} plane at t = {time:.3} s").to_lowercase()
                    }
                    Err(e) => format!("failed: {e}"),
                    Ok(_) => "completed in-process".into(),
                }
            };
            let exact = one(&run.runs, &by_exact, "lltr_max")?;
            let _ = writeln!(
                body,
                "| {cargo} | {} | {lag_text} | {exact:.3} | {diff:.2e} |",
                fmt_num(r)
            );
        }
    }
    let failed_status: Vec<String> = strs(&run.runs, "status")?
        .into_iter()
        .filter(|s| s != results::STATUS_OK)
        .take(1)
        .collect();
    if let Some(s) = failed_status.first() {
        let _ = writeln!(body, "\nA stored status reads: \"{}\"\n", s);
    }

    // The step size at which the scheme becomes stable.
    let dts = [0.005, 0.002, 0.001, 0.0005, 0.0002, 0.0001];
    let _ = writeln!(
        body,
        "\nAmplification factors against the step (sloshing cargo):\n\n| dt (s) | roll | pitch \
         |\n|---|---|---|"
    );
    let mut stable_roll_dt = None;
    for &dt in &dts {
        let (r, p) = amp(Cargo::Sloshing, dt, None)?;
        let _ = writeln!(body, "| {} | {r:.5} | {p:.5} |", fmt_num(dt));
        if r <= 1.0 && stable_roll_dt.is_none() {
            stable_roll_dt = Some(dt);
        }
    }

    // Divergence figure: chassis angle under both schemes at the paper's dt.
    // The widest radius: its short transition brings the braking (pitch input) early, so
    // both planes are excited before the run diverges.
    let r_tight = radii.last().copied().unwrap_or(f64::NAN);
    let pick = |scheme: &str| -> Result<Trace> {
        let idx = run_of(
            &run.runs,
            &[
                ("solver.scheme", Lv::S(scheme)),
                ("tank.cargo", Lv::S("sloshing")),
                ("maneuver.radius", Lv::N(r_tight)),
            ],
        )?;
        simulate_run(st, idx)
    };
    let (lag, exact) = (pick("paper-lagged")?, pick("exact-foh")?);
    let n = lag.t.len();
    let log_err = |a: &[f64], b: &[f64]| -> Vec<f64> {
        a.iter()
            .zip(b)
            .map(|(x, y)| {
                let d = (x - y).abs();
                if d > 0.0 { d.log10() } else { f64::NAN }
            })
            .collect()
    };
    let file = "lagged_divergence.png";
    plot::plot_lines(
        &out.join(file),
        &format!(
            "Lagged minus exact scheme at dt = {} s: brake in turn, R = {} m, sloshing",
            fmt_num(dt0),
            fmt_num(r_tight)
        ),
        "t (s)",
        "log10 |chassis angle difference| (log10 deg)",
        &[
            (
                "roll angle".into(),
                lag.t.clone(),
                log_err(&lag.theta_roll_deg, &exact.theta_roll_deg[..n]),
            ),
            (
                "pitch angle".into(),
                lag.t.clone(),
                log_err(&lag.theta_pitch_deg, &exact.theta_pitch_deg[..n]),
            ),
        ],
    )?;
    rep.figures += 1;
    let _ = writeln!(
        body,
        "\nThe difference between the lagged and the exact run grows geometrically (a straight \
         line on the log scale) from the moment a plane's input becomes non-zero (the curve's \
         entry for roll, the onset of braking for pitch) until the lagged run is stopped; the \
         exact run's peak chassis angles are {:.3} deg (roll) and {:.3} deg (pitch).",
        exact
            .theta_roll_deg
            .iter()
            .fold(0.0f64, |m, x| m.max(x.abs())),
        exact
            .theta_pitch_deg
            .iter()
            .fold(0.0f64, |m, x| m.max(x.abs()))
    );
    let _ = writeln!(body, "\n![Lagged scheme diverging]({file})\n");

    // A stable case: the roll plane alone at a small step.
    match stable_roll_dt {
        Some(dt) => {
            let mut c = cfg_for(Cargo::Sloshing)?;
            c.maneuver.radius = Some(radii.iter().copied().fold(f64::INFINITY, f64::min));
            c.solver.dt = dt;
            let r_case = c.maneuver.radius.unwrap_or(f64::NAN);
            let mut ce = c.clone();
            c.solver.scheme = Scheme::PaperLagged;
            ce.solver.scheme = Scheme::ExactFoh;
            let lag = simulate_config(&c, &st.dir(), st.seed, true)?;
            let ex = simulate_config(&ce, &st.dir(), st.seed, true)?;
            match (&lag.outcome, &ex.outcome) {
                (Ok(_), Ok(_)) => {
                    let diff = lag
                        .lf
                        .iter()
                        .zip(&ex.lf)
                        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
                    let peak_l = lag.lf.iter().fold(0.0f64, |m, x| m.max(*x));
                    let peak_e = ex.lf.iter().fold(0.0f64, |m, x| m.max(*x));
                    let ang = lag
                        .theta_roll_deg
                        .iter()
                        .zip(&ex.theta_roll_deg)
                        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
                    let ang_peak = ex.theta_roll_deg.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                    let _ = writeln!(
                        body,
                        "A stable case: the roll plane alone (pitch input set to zero, so the \
                         pitch plane stays at rest) at dt = {} s, where the roll factor is at \
                         most 1, brake in turn on R = {} m, sloshing. Measured against \
                         exact-foh at the same step: largest difference of front LLTR {:.2e} \
                         (peak {:.4} lagged vs {:.4} exact, relative {:+.2e}); largest difference of \
                         the chassis roll angle {:.2e} deg (peak {:.3} deg).\n",
                        fmt_num(dt),
                        fmt_num(r_case),
                        diff,
                        peak_l,
                        peak_e,
                        peak_l / peak_e - 1.0,
                        ang,
                        ang_peak
                    );
                    let file = "lagged_stable_roll.png";
                    plot::plot_lines(
                        &out.join(file),
                        &format!(
                            "Roll plane only at dt = {} s: lagged vs exact, R = {} m, sloshing",
                            fmt_num(dt),
                            fmt_num(r_case)
                        ),
                        "t (s)",
                        "LLTR front (-)",
                        &[
                            ("exact-foh".into(), ex.t.clone(), ex.lf.clone()),
                            ("paper-lagged".into(), lag.t.clone(), lag.lf.clone()),
                        ],
                    )?;
                    rep.figures += 1;
                    let _ = writeln!(body, "![Lagged scheme, stable roll case]({file})\n");
                }
                (l, e) => {
                    let _ = writeln!(
                        body,
                        "The roll-only case at dt = {} s did not complete (lagged: {}; exact: \
                         {}).\n",
                        fmt_num(dt),
                        l.as_ref()
                            .map(|_| "ok".to_string())
                            .unwrap_or_else(|e| e.to_string()),
                        e.as_ref()
                            .map(|_| "ok".to_string())
                            .unwrap_or_else(|e| e.to_string())
                    );
                }
            }
        }
        None => {
            let _ = writeln!(
                body,
                "The roll factor stays above 1 at every step tried, so no stable case of this \
                 vehicle was measured.\n"
            );
        }
    }
    rep.section(
        "Lagged TMM (the paper's scheme) against the exact scheme",
        body,
    );
    Ok(())
}

// ---------------------------------------------------------------------------------------
// Budiansky check of eq. (5)
// ---------------------------------------------------------------------------------------

fn budiansky_section(run: &Ran, rep: &mut Report) -> Result<()> {
    let tank = TankParams::default();
    let p = tank.slosh(GRAVITY)?;
    let r = tank.diameter / 2.0;
    let w = 2.0 * std::f64::consts::PI * p.roll_frequency;
    let k = w * w * r / GRAVITY;
    let l_paper = run.study.base.tank.overrides.pendulum_length_roll;
    let mut body = format!(
        "The single-pendulum model (eq. 5: the first mode of an equivalent rectangular tank of \
         the free-surface width and the same liquid area) for the default tank (D = {} m, fill \
         {}): roll slosh frequency {:.4} Hz, w = {:.4} rad/s, so w^2 R / g = {:.4} with R = {} \
         m, against Budiansky's half-full circular tank value {}: a relative difference of \
         {:+.2} %.\n",
        fmt_num(tank.diameter),
        fmt_num(tank.fill),
        p.roll_frequency,
        w,
        k,
        fmt_num(r),
        fmt_num(BUDIANSKY_HALF_FULL),
        (k / BUDIANSKY_HALF_FULL - 1.0) * 100.0
    );
    if let Some(l) = l_paper {
        let kp = r / l;
        let _ = write!(
            body,
            "\nThe paper's Table 1 roll pendulum ({} m, used by every study here) gives \
             w^2 = g/l and w^2 R / g = R / l = {:.4}, {:+.2} % from Budiansky.\n",
            fmt_num(l),
            kp,
            (kp / BUDIANSKY_HALF_FULL - 1.0) * 100.0
        );
    }
    rep.section("Check of eq. (5) against Budiansky", body);
    Ok(())
}

// ---------------------------------------------------------------------------------------
// Sanity anchor: the default vehicle with geometric liquid values
// ---------------------------------------------------------------------------------------

fn anchor_section(run: &Ran, rep: &mut Report) -> Result<()> {
    let st = &run.study;
    let mut body = String::from(
        "Not the paper's vehicle: the default vehicle with the liquid's mass, CG and pendulums \
         from the tank geometry (no Table 1 overrides), braking as in `paper-brake`, \
         computed here so that it can be compared with the check values of docs/model.md, \
         computed independently of this code.\n\n| cargo | R (m) | max LLTR front / rear over the run | \
         max LLTR front / rear up to the stop | lowest front wheel / axle load after the stop (kN) \
         |\n|---|---|---|---|---|\n",
    );
    for cargo in [Cargo::Rigid, Cargo::Sloshing] {
        for r in [PAPER_RADII[0], PAPER_RADII[2]].map(|r| r * READING_B_SCALE) {
            let mut c = st.base.clone();
            c.tank.overrides = Default::default();
            c.cargo = cargo;
            c.maneuver.radius = Some(r);
            let tr = simulate_config(&c, &st.dir(), st.seed, false)?;
            let m = brake_metrics(&tr);
            let _ = writeln!(
                body,
                "| {} | {} | {:.4} / {:.4} | {:.4} / {:.4} | {:.1} / {:.1} |",
                cargo.as_str(),
                fmt_num(r),
                m.front_run,
                m.rear_run,
                m.front_to_stop,
                m.rear_to_stop,
                m.min_front_wheel_after_stop_kn,
                m.min_front_axle_after_stop_kn
            );
        }
    }
    rep.section("Sanity anchor (default vehicle)", body);
    Ok(())
}

// ---------------------------------------------------------------------------------------
// Assumptions
// ---------------------------------------------------------------------------------------

fn assumptions_section(ran: &[Ran], replicates: Option<u64>, rep: &mut Report) {
    let mut body = String::new();
    let base = &ran
        .iter()
        .find(|r| r.study.name == BRAKE)
        .expect("checked")
        .study
        .base;
    let v = &base.vehicle;
    let t = &base.tank;
    let o = &t.overrides;
    let _ = writeln!(
        body,
        "Every study uses `vehicle.preset = \"paper-table1\"`: the paper's Table 1 values \
         (chassis mass {} kg, roll / pitch inertia {} / {} kg m^2, wheelbase {} m, roll / pitch \
         stiffness {} / {} N m/rad) and its rounded liquid values (liquid mass {} kg, CG {} m \
         below the free surface, pendulums {} m roll / {} m pitch), at fill {}.\n",
        fmt_num(v.chassis_mass),
        fmt_num(v.chassis_inertia_roll),
        fmt_num(v.chassis_inertia_pitch),
        fmt_num(v.wheelbase),
        fmt_num(v.roll_stiffness),
        fmt_num(v.pitch_stiffness),
        o.liquid_mass.map(fmt_num).unwrap_or_default(),
        o.cg_depth.map(fmt_num).unwrap_or_default(),
        o.pendulum_length_roll.map(fmt_num).unwrap_or_default(),
        o.pendulum_length_pitch.map(fmt_num).unwrap_or_default(),
        fmt_num(t.fill),
    );
    let _ = writeln!(
        body,
        "Values the paper does not give, chosen here:\n\n\
         * chassis CG height above the ground pivot {} m; track {} m; tank axis height {} m \
         (tank diameter {} m, length {} m, density {} kg/m^3);\n\
         * roll / pitch damping {} / {} N m s/rad; static front load share {}; front roll \
         stiffness share {}; g = {} m/s^2;\n\
         * slosh damping ratio {} (its effect is measured above);\n\
         * brake in turn: straight lead-in {} m, clothoid transition `auto` = v^3/(0.5 R), \
         braking from the start of the constant-radius arc, left turn, {} s simulated;\n\
         * winding road: the built-in `paper-583m` layout (curves of 325 / 287 / 287 / 325 m, \
         15 m transitions, 70 m arcs; see `crates/sampler/src/path.rs`), random speed profiles \
         along the road with correlation length {} m and a floor of {} x the mean speed;\n\
         * solver `{}` (exact first-order-hold discretisation) at dt = {} s, except the \
         lagged-scheme comparison.\n",
        fmt_num(v.chassis_cg_height),
        fmt_num(v.track),
        fmt_num(t.center_height),
        fmt_num(t.diameter),
        fmt_num(t.length),
        fmt_num(t.density),
        fmt_num(v.roll_damping),
        fmt_num(v.pitch_damping),
        fmt_num(v.front_load_share),
        fmt_num(v.front_roll_stiffness_share),
        fmt_num(v.gravity),
        fmt_num(t.slosh_damping_ratio),
        fmt_num(base.maneuver.lead_in.unwrap_or(f64::NAN)),
        fmt_num(base.maneuver.duration.unwrap_or(f64::NAN)),
        ran.iter()
            .find(|r| r.study.name == WINDING)
            .and_then(|r| r.study.base.maneuver.correlation_length)
            .map(fmt_num)
            .unwrap_or_default(),
        ran.iter()
            .find(|r| r.study.name == WINDING)
            .and_then(|r| r.study.base.maneuver.v_min_fraction)
            .map(fmt_num)
            .unwrap_or_default(),
        base.solver.scheme.as_str(),
        fmt_num(base.solver.dt),
    );
    let _ = writeln!(
        body,
        "Seeds and replicates{}:\n\n| study | seed | replicates | cells | dt (s) | scheme \
         |\n|---|---|---|---|---|---|",
        if replicates.is_some() {
            " (replicates overridden by --replicates)"
        } else {
            ""
        }
    );
    for r in ran {
        let s = &r.study;
        let _ = writeln!(
            body,
            "| {} | {} | {} | {} | {} | {} |",
            s.name,
            s.seed,
            s.design.replicates(),
            s.design.n_cells(),
            fmt_num(s.base.solver.dt),
            if s.factors.iter().any(|f| f.key == "solver.scheme") {
                "swept".to_string()
            } else {
                s.base.solver.scheme.as_str().to_string()
            }
        );
    }
    let _ = writeln!(
        body,
        "\nEach run's seed is derived from the study seed and the run index, so a rerun gives \
         the same numbers. Results of each study are in `<out>/<study name>/` (runs and \
         summary as Parquet; not committed)."
    );
    rep.section("Assumptions", body);
}
