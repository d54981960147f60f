//! `slosh show`: the per-cell summary as a table or CSV.

use crate::error::UsageError;
use crate::exec::{self};
use crate::manifest::Manifest;
use crate::{results, show};
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  slosh show results/example\n  slosh show results/example --by tank.cargo --metric lltr_rear_max\n  slosh show results/example --csv > example.csv"
)]
pub(super) struct ShowArgs {
    /// A results directory (complete, or still being written).
    dir: PathBuf,
    /// Sort the rows by these factors first, a blank line between the groups of the first.
    #[arg(long, value_name = "KEY", num_args = 1..)]
    by: Vec<String>,
    /// The summary metric shown: lltr_max, lltr_front_max, lltr_rear_max, lltr_front_mean
    /// or lltr_rear_mean (default lltr_max); srt_g or srt_rigid_g for a steady-state study
    /// (default srt_g).
    #[arg(long)]
    metric: Option<String>,
    /// Print CSV with every digit instead of an aligned table.
    #[arg(long)]
    csv: bool,
}

pub(super) fn cmd_show(a: ShowArgs) -> Result<ExitCode> {
    exec::require_results_dir(&a.dir)?;
    let manifest = Manifest::read(&a.dir)?;
    let names = manifest.factor_names();
    for k in &a.by {
        if !names.contains(k) {
            return Err(UsageError(format!(
                "--by {k}: expected one of the study's factors: {}",
                if names.is_empty() {
                    "(it has none)".to_string()
                } else {
                    names.join(", ")
                }
            ))
            .into());
        }
    }
    let (summary, source) = show::current_summary(&a.dir, &manifest)?;
    let (metric, _) = show::chosen_metric(&summary, a.metric.as_deref())?;
    // A points design's rows are named by their ids first.
    let keys = crate::summary::cell_keys(manifest.point_ids, &names);
    let table = show::table(&summary, &keys, &a.by, &metric, a.csv)?;
    if a.csv {
        print!("{}", table.csv());
    } else {
        print!("{}", table.aligned());
    }
    if let show::Source::Parts { parts, of } = source {
        eprintln!(
            "from the {parts} of {of} part(s) written so far ({} is not up to date)",
            results::SUMMARY_FILE
        );
    }
    Ok(ExitCode::SUCCESS)
}
