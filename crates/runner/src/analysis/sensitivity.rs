//! The sensitivity analysis of a Saltelli or Morris study, from its results directory.
//!
//! The runs are read back from `DIR/runs/` (every part, in any order), keyed by the place
//! each row carries (`scramble`, `sample`, `block`, or `trajectory`, `step`), and handed to
//! the estimators of `slosh_sampler::analysis`: nothing depends on how the study was sharded,
//! resumed or merged. The design's shape and the default settings come from the manifest
//! (see [`crate::manifest::SensitivityRecord`]).
//!
//! # Files
//!
//! * `DIR/sensitivity.parquet` (Saltelli): one row per metric and factor, in the order of
//!   the metrics and of the study's factors: `metric`, `factor`, `S1`, `S1_conf`, `ST`,
//!   `ST_conf` (bootstrap half-widths, NaN without resamples), and with `scrambles > 1`
//!   also `S1_scr_mean`, `S1_scr_conf`, `ST_scr_mean`, `ST_scr_conf` (mean over scrambles
//!   and its Student-t half-width), then `constant`: whether the metric took the same value
//!   in every run, which leaves its indices undefined (NaN);
//! * `DIR/sensitivity_s2.parquet` (Saltelli with `second_order = true`): one row per metric
//!   and pair `i < j`: `metric`, `factor_i`, `factor_j`, `S2`, `S2_conf`, and with
//!   `scrambles > 1` `S2_scr_mean`, `S2_scr_conf`, then `constant`;
//! * `DIR/morris.parquet` (Morris): `metric`, `factor`, `mu`, `mu_star`, `sigma`,
//!   `mu_star_conf`;
//! * `DIR/sensitivity.png`: per metric, bars of S1 and ST with their intervals (the scramble
//!   interval when there are several scrambles, else the bootstrap one); for Morris, `mu*`
//!   against `sigma` per factor.
//!
//! The bootstrap streams are seeded with the study seed, so the intervals are reproducible.
//!
//! # Refusals
//!
//! A run that failed (its `status` is not `ok`) makes the analysis refuse, naming the runs
//! and their errors (exit code 1, as for the failed runs themselves): the estimators need
//! every run, and dropping some would bias the indices. A run missing from the parts (a
//! shard not yet run) is a user error (exit code 2), as are bad `--metric`, `--resamples`
//! or `--confidence` values.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use polars::prelude::{Column, DataFrame, DataType, col};
use serde::Deserialize;
use slosh_sampler::Distribution;
use slosh_sampler::analysis::metric::Metric;
use slosh_sampler::analysis::morris::{
    MorrisDesign, MorrisIndices, MorrisOptions, MorrisPlace, MorrisSpec, morris_analyze,
};
use slosh_sampler::analysis::sensitivity::{
    AnalysisError, Block, IndexEstimate, SaltelliLayout, SaltelliPlace, ScrambleInterval,
    SobolIndices, SobolOptions, sobol_analyze,
};

use crate::error::UsageError;
use crate::lock::{Writer, WriterLock};
use crate::manifest::{Manifest, SensitivityRecord};

use crate::results::{self, STATUS_OK};
use crate::study::AnalysisSettings;

/// File name of the first-order and total indices.
pub const SENSITIVITY_FILE: &str = "sensitivity.parquet";
/// File name of the second-order indices.
pub const SENSITIVITY_S2_FILE: &str = "sensitivity_s2.parquet";
/// File name of the Morris statistics.
pub const MORRIS_FILE: &str = "morris.parquet";
/// File name of the figure.
pub const FIGURE_FILE: &str = "sensitivity.png";

/// Failed runs named at most in a refusal.
const LISTED_FAILURES: usize = 10;

/// The indices of every metric.
#[derive(Debug, Clone, PartialEq)]
pub enum Indices {
    /// Sobol' indices, one entry per metric.
    Sobol(Vec<SobolIndices>),
    /// Morris statistics, one entry per metric.
    Morris(Vec<MorrisIndices>),
}

/// The sensitivity analysis of a results directory.
#[derive(Debug, Clone, PartialEq)]
pub struct Analysis {
    /// Factor keys, in the study's order.
    pub factors: Vec<String>,
    /// The metrics, in the order analysed.
    pub metrics: Vec<Metric>,
    /// Their indices.
    pub indices: Indices,
    /// Scrambles of a Saltelli design (1 for Morris).
    pub scrambles: u64,
    /// Runs analysed.
    pub runs: u64,
}

/// Overrides of the study's `[analysis]` from the command line.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Overrides {
    /// `--metric` (repeatable): replaces the study's metrics.
    pub metrics: Vec<String>,
    /// `--resamples`.
    pub resamples: Option<usize>,
    /// `--confidence`.
    pub confidence: Option<f64>,
}

/// The settings of an analysis: the manifest's, with `overrides` applied (validated; a bad
/// value is a [`UsageError`] naming the option).
pub fn settings(record: &SensitivityRecord, overrides: &Overrides) -> Result<AnalysisSettings> {
    let metrics = if overrides.metrics.is_empty() {
        record.metrics.clone()
    } else {
        overrides.metrics.clone()
    };
    let keys = if overrides.metrics.is_empty() {
        "analysis.metrics"
    } else {
        "--metric"
    };
    AnalysisSettings::new(
        &metrics,
        overrides.resamples.unwrap_or(record.resamples),
        overrides.confidence.unwrap_or(record.confidence),
        (keys, "--resamples", "--confidence"),
    )
    .map_err(|e| UsageError(e).into())
}

/// The sensitivity design recorded in `dir`'s manifest; a user error for the results of any
/// other study.
fn sensitivity_record<'m>(dir: &Path, manifest: &'m Manifest) -> Result<&'m SensitivityRecord> {
    manifest.sensitivity.as_ref().ok_or_else(|| {
        UsageError(format!(
            "{}: not the results of a sensitivity study (expected [design] method = \
             \"saltelli\" or \"morris\")",
            dir.display()
        ))
        .into()
    })
}

/// Reads the runs of `dir` and computes the indices of every metric of `settings`.
pub fn analyze(dir: &Path, manifest: &Manifest, settings: &AnalysisSettings) -> Result<Analysis> {
    let record = sensitivity_record(dir, manifest)?;
    let factors = manifest.factor_names();
    let saltelli = record.method == "saltelli";
    let place_columns: &[&str] = if saltelli {
        &["scramble", "sample", "block"]
    } else {
        &["trajectory", "step"]
    };
    let mut exprs = vec![col("run"), col("status")];
    exprs.extend(place_columns.iter().map(|c| col(*c)));
    let mut columns: Vec<&str> = Vec::new();
    for m in &settings.metrics {
        if !columns.contains(&m.column()) {
            columns.push(m.column());
        }
    }
    exprs.extend(
        columns
            .iter()
            .map(|c| col(*c).cast(DataType::Float64).alias(*c)),
    );
    let df = results::scan_runs(dir)?
        .select(exprs)
        .collect()
        .with_context(|| format!("reading the runs of {}", dir.display()))?;
    refuse_failed(dir, &df)?;
    let values: Vec<Vec<Option<f64>>> = columns
        .iter()
        .map(|c| f64s(&df, c))
        .collect::<Result<_>>()?;
    let metric_values = |m: &Metric| -> Vec<f64> {
        let k = columns.iter().position(|c| *c == m.column()).expect("read");
        values[k]
            .iter()
            .map(|v| m.eval_row(|_| *v))
            .collect::<Vec<f64>>()
    };
    let runs = df.height() as u64;
    let seed = manifest.seed;
    let indices = if saltelli {
        let layout = SaltelliLayout::new(
            factors.len(),
            record.samples,
            record.second_order,
            record.scrambles,
        )
        .map_err(|e| UsageError(format!("{}: {e}", Manifest::path(dir).display())))?;
        let scramble: Vec<Option<u64>> = u64s(&df, "scramble")?;
        let sample: Vec<Option<u64>> = u64s(&df, "sample")?;
        let blocks = df.column("block")?.str()?.clone();
        let places: Vec<SaltelliPlace> = (0..df.height())
            .map(|i| (i, blocks.get(i)))
            .map(|(i, b)| {
                let block: Block = b.context("a run without a block")?.parse()?;
                Ok(SaltelliPlace {
                    scramble: scramble[i].context("a run without a scramble")?,
                    sample: sample[i].context("a run without a sample")?,
                    block,
                })
            })
            .collect::<Result<_>>()?;
        let options = SobolOptions {
            resamples: settings.resamples,
            confidence: settings.confidence,
            seed,
        };
        let mut all = Vec::new();
        for m in &settings.metrics {
            let y = metric_values(m);
            let si = sobol_analyze(&layout, places.iter().copied().zip(y), &options)
                .map_err(|e| refusal(dir, m, e))?;
            all.push(si);
        }
        Indices::Sobol(all)
    } else {
        let dists = record
            .distributions
            .iter()
            .map(|d| parse_distribution(d))
            .collect::<Result<Vec<_>>>()?;
        let mut spec = MorrisSpec::new(
            factors.iter().cloned().zip(dists).collect(),
            record.trajectories,
        );
        spec.levels = record.levels;
        let design = MorrisDesign::new(&spec, seed, &|_| true)
            .map_err(|e| UsageError(format!("{}: {e}", Manifest::path(dir).display())))?;
        let trajectory: Vec<Option<u64>> = u64s(&df, "trajectory")?;
        let step: Vec<Option<u64>> = u64s(&df, "step")?;
        let places: Vec<MorrisPlace> = trajectory
            .iter()
            .zip(&step)
            .map(|(t, s)| {
                Ok(MorrisPlace {
                    trajectory: t.context("a run without a trajectory")?,
                    step: s.context("a run without a step")?,
                })
            })
            .collect::<Result<_>>()?;
        let options = MorrisOptions {
            resamples: settings.resamples,
            confidence: settings.confidence,
            seed,
        };
        let mut all = Vec::new();
        for m in &settings.metrics {
            let y = metric_values(m);
            let mi = morris_analyze(&design, places.iter().copied().zip(y), &options)
                .map_err(|e| refusal(dir, m, e))?;
            all.push(mi);
        }
        Indices::Morris(all)
    };
    Ok(Analysis {
        factors,
        metrics: settings.metrics.clone(),
        indices,
        scrambles: if saltelli { record.scrambles } else { 1 },
        runs,
    })
}

fn u64s(df: &DataFrame, name: &str) -> Result<Vec<Option<u64>>> {
    let c = df.column(name)?.u64()?.clone();
    Ok((0..c.len()).map(|i| c.get(i)).collect())
}

fn f64s(df: &DataFrame, name: &str) -> Result<Vec<Option<f64>>> {
    let c = df.column(name)?.f64()?.clone();
    Ok((0..c.len()).map(|i| c.get(i)).collect())
}

/// Refuses an analysis over failed runs, naming them with their errors.
fn refuse_failed(dir: &Path, df: &DataFrame) -> Result<()> {
    let run = u64s(df, "run")?;
    let status = df.column("status")?.str()?.clone();
    let mut failed: Vec<(u64, String)> = Vec::new();
    let mut n_failed = 0u64;
    for (i, r) in run.into_iter().enumerate() {
        let s = status.get(i);
        if s != Some(STATUS_OK) {
            n_failed += 1;
            failed.push((r.unwrap_or(u64::MAX), s.unwrap_or("").to_string()));
        }
    }
    if n_failed == 0 {
        return Ok(());
    }
    failed.sort();
    let mut listed: Vec<String> = failed
        .iter()
        .take(LISTED_FAILURES)
        .map(|(r, s)| format!("run {r} ({s})"))
        .collect();
    if n_failed > LISTED_FAILURES as u64 {
        listed.push(format!("and {} more", n_failed - LISTED_FAILURES as u64));
    }
    bail!(
        "cannot analyse {}: {n_failed} run(s) failed: {}; the indices need every run of the \
         design, and dropping some would bias them: change the study so that every run \
         succeeds (e.g. a smaller solver.dt or narrower factor ranges) and run it again",
        dir.display(),
        listed.join(", ")
    )
}

/// An estimator's refusal: missing runs are the user's to fix (exit 2), anything else is not.
fn refusal(dir: &Path, metric: &Metric, e: AnalysisError) -> anyhow::Error {
    let message = format!("{} (metric {metric}): {e}", dir.display());
    match e {
        AnalysisError::BadRuns {
            n_failed: 0,
            n_missing,
            ..
        } if n_missing > 0 => UsageError(format!(
            "{message}; a shard has not run yet? Run every shard (slosh run STUDY --shard K/N \
             --resume), then slosh merge and slosh analyze"
        ))
        .into(),
        AnalysisError::InvalidOption { .. } => UsageError(message).into(),
        // Rows that repeat a run or lie outside the design: damaged or copied parts.
        AnalysisError::DuplicateRun { .. } | AnalysisError::OutsideDesign { .. } => {
            UsageError(format!(
                "{message}: a damaged or copied part under {}",
                results::runs_dir(dir).display()
            ))
            .into()
        }
        _ => anyhow::anyhow!(message),
    }
}

/// A distribution as the manifest records it (`{ uniform = [lo, hi] }`).
fn parse_distribution(text: &str) -> Result<Distribution> {
    let table: toml::Table = toml::from_str(&format!("d = {text}"))
        .with_context(|| format!("a distribution of the manifest: {text}"))?;
    let value = crate::study::floats(&table["d"]);
    Distribution::deserialize(value)
        .map_err(|e: toml::de::Error| anyhow::anyhow!("a distribution of the manifest: {e}"))
}

/// `NAME`, `NAME_conf` of the estimates, and with `scrambles` after all of them
/// `NAME_scr_mean`, `NAME_scr_conf` (in the same order of names).
fn est_columns(
    cols: &mut Vec<Column>,
    columns: &[(&str, &[&IndexEstimate])],
    scrambles: bool,
) -> Result<()> {
    for (name, estimates) in columns {
        let value: Vec<f64> = estimates.iter().map(|e| e.value).collect();
        let conf: Vec<f64> = estimates.iter().map(|e| e.conf).collect();
        cols.push(Column::new((*name).into(), value));
        cols.push(Column::new(format!("{name}_conf").into(), conf));
    }
    if !scrambles {
        return Ok(());
    }
    for (name, estimates) in columns {
        fn interval(e: &IndexEstimate) -> Result<&ScrambleInterval> {
            e.scrambles.as_ref().context("a scramble interval")
        }
        let mean: Vec<f64> = estimates
            .iter()
            .map(|e| interval(e).map(|s| s.mean))
            .collect::<Result<_>>()?;
        let conf: Vec<f64> = estimates
            .iter()
            .map(|e| interval(e).map(|s| s.conf))
            .collect::<Result<_>>()?;
        cols.push(Column::new(format!("{name}_scr_mean").into(), mean));
        cols.push(Column::new(format!("{name}_scr_conf").into(), conf));
    }
    Ok(())
}

/// The tables of an analysis, with their file names (see the module docs for the columns).
pub fn tables(a: &Analysis) -> Result<Vec<(&'static str, DataFrame)>> {
    let d = a.factors.len();
    let scr = a.scrambles > 1;
    let mut out = Vec::new();
    match &a.indices {
        Indices::Sobol(all) => {
            let (mut metric, mut factor, mut constant) = (Vec::new(), Vec::new(), Vec::new());
            let (mut s1, mut st) = (Vec::new(), Vec::new());
            let (mut metric2, mut fi, mut fj, mut s2, mut constant2) =
                (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
            for (m, si) in a.metrics.iter().zip(all) {
                for i in 0..d {
                    metric.push(m.to_string());
                    factor.push(a.factors[i].clone());
                    s1.push(&si.s1[i]);
                    st.push(&si.st[i]);
                    constant.push(si.constant);
                }
                for p in &si.s2 {
                    metric2.push(m.to_string());
                    fi.push(a.factors[p.i].clone());
                    fj.push(a.factors[p.j].clone());
                    s2.push(&p.estimate);
                    constant2.push(si.constant);
                }
            }
            let mut cols = vec![
                Column::new("metric".into(), metric),
                Column::new("factor".into(), factor),
            ];
            est_columns(&mut cols, &[("S1", &s1), ("ST", &st)], scr)?;
            cols.push(Column::new("constant".into(), constant));
            out.push((SENSITIVITY_FILE, DataFrame::new(s1.len(), cols)?));
            if !s2.is_empty() {
                let mut cols = vec![
                    Column::new("metric".into(), metric2),
                    Column::new("factor_i".into(), fi),
                    Column::new("factor_j".into(), fj),
                ];
                est_columns(&mut cols, &[("S2", &s2)], scr)?;
                cols.push(Column::new("constant".into(), constant2));
                out.push((SENSITIVITY_S2_FILE, DataFrame::new(s2.len(), cols)?));
            }
        }
        Indices::Morris(all) => {
            let (mut metric, mut factor) = (Vec::new(), Vec::new());
            let (mut mu, mut mu_star, mut sigma, mut conf) =
                (Vec::new(), Vec::new(), Vec::new(), Vec::new());
            for (m, mi) in a.metrics.iter().zip(all) {
                for (i, f) in mi.factors.iter().enumerate() {
                    metric.push(m.to_string());
                    factor.push(a.factors[i].clone());
                    mu.push(f.mu);
                    mu_star.push(f.mu_star);
                    sigma.push(f.sigma);
                    conf.push(f.mu_star_conf);
                }
            }
            let n = metric.len();
            let cols = vec![
                Column::new("metric".into(), metric),
                Column::new("factor".into(), factor),
                Column::new("mu".into(), mu),
                Column::new("mu_star".into(), mu_star),
                Column::new("sigma".into(), sigma),
                Column::new("mu_star_conf".into(), conf),
            ];
            out.push((MORRIS_FILE, DataFrame::new(n, cols)?));
        }
    }
    Ok(out)
}

/// Writes the tables and the figure of an analysis into `dir` (the tables atomically,
/// replacing an earlier analysis); returns the files written.
pub fn write(dir: &Path, a: &Analysis) -> Result<Vec<PathBuf>> {
    let mut written = Vec::new();
    let tables = tables(a)?;
    for (name, mut df) in tables {
        let path = dir.join(name);
        results::write_parquet_atomic(&path, &mut df)?;
        written.push(path);
    }
    let figure = dir.join(FIGURE_FILE);
    crate::plot::sensitivity::draw(&figure, &figure_of(a))?;
    written.push(figure);
    Ok(written)
}

/// What the figure of `a` draws.
fn figure_of(a: &Analysis) -> crate::plot::sensitivity::SensitivityFigure<'_> {
    use crate::plot::sensitivity::{FigureIndices, SensitivityFigure};
    SensitivityFigure {
        factors: &a.factors,
        metrics: a.metrics.iter().map(|m| m.to_string()).collect(),
        indices: match &a.indices {
            Indices::Sobol(all) => FigureIndices::Sobol(all),
            Indices::Morris(all) => FigureIndices::Morris(all),
        },
        scrambles: a.scrambles,
    }
}

/// The analysis as a short text table (one block per metric).
pub fn table(a: &Analysis, confidence: f64) -> String {
    let width = a.factors.iter().map(|f| f.len()).max().unwrap_or(6).max(6);
    let pct = confidence * 100.0;
    let mut s = String::new();
    match &a.indices {
        Indices::Sobol(all) => {
            for (m, si) in a.metrics.iter().zip(all) {
                let bootstrap = if si.resamples >= 2 {
                    format!("+- {pct} % bootstrap")
                } else {
                    "no bootstrap".to_string()
                };
                let _ = writeln!(
                    s,
                    "Sobol' indices of {m} ({} runs; {bootstrap}{}):",
                    a.runs,
                    if a.scrambles > 1 {
                        format!(", and mean +- t-interval over {} scrambles", a.scrambles)
                    } else {
                        String::new()
                    }
                );
                if si.constant {
                    let _ = writeln!(
                        s,
                        "  {m} is constant: every run gives the same value, so there is no \
                         variance to apportion and its indices are undefined (NaN)"
                    );
                    continue;
                }
                let _ = write!(s, "  {:width$}  {:>17}  {:>17}", "factor", "S1", "ST");
                if a.scrambles > 1 {
                    let _ = write!(s, "  {:>17}  {:>17}", "S1 (scrambles)", "ST (scrambles)");
                }
                s.push('\n');
                for (i, f) in a.factors.iter().enumerate() {
                    // Without an interval (no bootstrap), the value alone.
                    let pm = |v: f64, c: f64| {
                        if c.is_nan() {
                            format!("{v:>7.4}{:10}", "")
                        } else {
                            format!("{v:>7.4} +- {c:<6.4}")
                        }
                    };
                    let _ = write!(
                        s,
                        "  {f:width$}  {}  {}",
                        pm(si.s1[i].value, si.s1[i].conf),
                        pm(si.st[i].value, si.st[i].conf)
                    );
                    if let (Some(a1), Some(at)) = (&si.s1[i].scrambles, &si.st[i].scrambles) {
                        let _ = write!(s, "  {}  {}", pm(a1.mean, a1.conf), pm(at.mean, at.conf));
                    }
                    s.push('\n');
                }
                for p in &si.s2 {
                    let _ = write!(
                        s,
                        "  S2 {} x {}: {:.4}",
                        a.factors[p.i], a.factors[p.j], p.estimate.value
                    );
                    if !p.estimate.conf.is_nan() {
                        let _ = write!(s, " +- {:.4}", p.estimate.conf);
                    }
                    s.push('\n');
                }
            }
        }
        Indices::Morris(all) => {
            for (m, mi) in a.metrics.iter().zip(all) {
                // Without resamples the intervals are NaN: no interval is printed.
                let bootstrap = mi.factors.iter().any(|x| !x.mu_star_conf.is_nan());
                let _ = writeln!(
                    s,
                    "Morris elementary effects of {m} ({} runs; {}):",
                    a.runs,
                    if bootstrap {
                        format!("mu* +- {pct} % bootstrap")
                    } else {
                        "no bootstrap".to_string()
                    }
                );
                let _ = writeln!(
                    s,
                    "  {:width$}  {:>11}  {:>22}  {:>11}",
                    "factor", "mu", "mu*", "sigma"
                );
                for (f, x) in a.factors.iter().zip(&mi.factors) {
                    let conf = if x.mu_star_conf.is_nan() {
                        format!("{:11}", "")
                    } else {
                        format!(" +- {:<8.2e}", x.mu_star_conf)
                    };
                    let _ = writeln!(
                        s,
                        "  {f:width$}  {:>11.4e}  {:>11.4e}{conf}  {:>11.4e}",
                        x.mu, x.mu_star, x.sigma
                    );
                }
            }
        }
    }
    s
}

/// `slosh analyze`: recomputes the analysis of a complete results directory from its parts,
/// writes its files and returns it with the settings used.
pub fn analyze_dir(dir: &Path, overrides: &Overrides) -> Result<(Analysis, AnalysisSettings)> {
    crate::exec::require_results_dir(dir)?;
    let manifest = Manifest::read(dir)?;
    let record = manifest.sensitivity.clone().ok_or_else(|| {
        UsageError(format!(
            "{}: not the results of a sensitivity study (expected [design] method = \
             \"saltelli\" or \"morris\")",
            dir.display()
        ))
    })?;
    settings(&record, overrides)?;
    let mut lock = WriterLock::acquire(dir, Writer::Whole)?;
    let manifest = Manifest::read(dir)?;
    let settings = analyze_checked(dir, &manifest, overrides)?;
    let analysis = analyze(dir, &manifest, &settings)?;
    // Signed only once there is something to write: a refusal leaves the folder as it was.
    lock.sign(Writer::Whole, "analyze");
    write(dir, &analysis)?;
    Ok((analysis, settings))
}

/// [`analyze_dir`] by a writer that already holds the folder's lock (`slosh merge` of a
/// Saltelli or Morris study), with its manifest.
pub fn analyze_held(
    dir: &Path,
    manifest: &Manifest,
    overrides: &Overrides,
) -> Result<(Analysis, AnalysisSettings)> {
    let settings = analyze_checked(dir, manifest, overrides)?;
    let analysis = analyze(dir, manifest, &settings)?;
    write(dir, &analysis)?;
    Ok((analysis, settings))
}

/// The settings of an analysis of `dir`, once its parts are checked as its study's
/// ([`crate::exec::check_parts_belong`]).
fn analyze_checked(
    dir: &Path,
    manifest: &Manifest,
    overrides: &Overrides,
) -> Result<AnalysisSettings> {
    let record = sensitivity_record(dir, manifest)?;
    let settings = settings(record, overrides)?;
    crate::exec::check_parts_belong(dir, &crate::exec::PartRules::of_manifest(dir, manifest)?)?;
    Ok(settings)
}
