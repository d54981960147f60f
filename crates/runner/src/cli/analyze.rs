//! `slosh analyze`: the sensitivity indices of a Saltelli or Morris study.

use anyhow::Result;
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, Args)]
pub(super) struct AnalyzeArgs {
    /// A results directory of a Saltelli or Morris study.
    dir: PathBuf,
    /// A metric to analyse instead of the study's (repeatable): a run column such as
    /// lltr_max, or an indicator such as "lltr_max >= 0.6".
    #[arg(long = "metric", value_name = "EXPR")]
    metrics: Vec<String>,
    /// Bootstrap resamples (0: none).
    #[arg(long)]
    resamples: Option<usize>,
    /// Confidence level of the intervals, e.g. 0.95.
    #[arg(long)]
    confidence: Option<f64>,
}

pub(super) fn cmd_analyze(a: AnalyzeArgs) -> Result<ExitCode> {
    use crate::analysis::sensitivity as sa;
    let overrides = sa::Overrides {
        metrics: a.metrics,
        resamples: a.resamples,
        confidence: a.confidence,
    };
    let (analysis, settings) = sa::analyze_dir(&a.dir, &overrides)?;
    print!("{}", sa::table(&analysis, settings.confidence));
    let files = sa::tables(&analysis)?
        .into_iter()
        .map(|(name, _)| a.dir.join(name).display().to_string())
        .chain(std::iter::once(
            a.dir.join(sa::FIGURE_FILE).display().to_string(),
        ))
        .collect::<Vec<_>>();
    println!("Wrote {}", files.join(", "));
    Ok(ExitCode::SUCCESS)
}
