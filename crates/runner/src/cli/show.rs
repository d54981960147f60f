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
    after_help = "Examples:\n  slosh show results/example\n  slosh show results/example --by tank.cargo --metric lltr_rear_max\n  slosh show results/example --sort lltr_max_max --desc --limit 10\n  slosh show results/example --where 'tank.fill=0.5' --where 'p_wheel_lift>0'\n  slosh show results/example --csv > example.csv"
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
    /// Then sort by these columns (factors or columns of the summary, e.g. lltr_max_max),
    /// smallest first; ties keep cell order.
    #[arg(long, value_name = "KEY", num_args = 1..)]
    sort: Vec<String>,
    /// Sort the --sort columns largest first.
    #[arg(long, requires = "sort")]
    desc: bool,
    /// Keep only the cells where KEY OP VALUE holds, OP one of =, !=, <, <=, >, >=
    /// (repeatable: every one must hold); a factor's = and != compare levels as printed.
    #[arg(long = "where", value_name = "EXPR")]
    conditions: Vec<String>,
    /// Print at most N rows (default 50 for the table; --csv prints every row unless
    /// limited). How many were left out goes to standard error.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    limit: Option<u64>,
    /// Print every row (no --limit).
    #[arg(long, conflicts_with = "limit")]
    all: bool,
    /// Print CSV with every digit instead of an aligned table.
    #[arg(long)]
    csv: bool,
}

/// Rows of the table when no --limit is given: a screenful.
const DEFAULT_LIMIT: u64 = 50;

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
    let conditions = a
        .conditions
        .iter()
        .map(|c| show::Condition::parse(c))
        .collect::<Result<Vec<_>>>()?;
    let summary = show::current_summary(&a.dir, &manifest)?;
    let (metric, _) = show::chosen_metric(&summary, a.metric.as_deref())?;
    if !manifest.steady_state {
        eprintln!("{}", manifest.liquids_line());
    }
    // A points design's rows are named by their ids first.
    let keys = crate::summary::cell_keys(manifest.point_ids, &names);
    let limit = match (a.all, a.limit, a.csv) {
        (true, _, _) | (false, None, true) => None,
        (false, None, false) => Some(DEFAULT_LIMIT),
        (false, Some(n), _) => Some(n),
    };
    let request = show::Request {
        factors: keys.clone(),
        by: a.by.clone(),
        sort: a.sort.clone(),
        descending: a.desc,
        conditions,
        limit,
    };
    let columns = show::table_columns(&summary, &metric);
    let shown = show::shown(&summary, &request, &columns)?;
    let table = show::table(&shown.rows, &keys, &a.by, &metric, a.csv)?;
    if a.csv {
        print!("{}", table.csv());
    } else {
        print!("{}", table.aligned());
    }
    let printed = table.rows.len() as u64;
    let matching = if a.conditions.is_empty() {
        String::new()
    } else {
        format!(" (of {} in all) meeting --where", cells(shown.total))
    };
    if printed < shown.matched {
        eprintln!(
            "{printed} of {}{matching} shown, {} left out: --limit N or --all for more",
            cells(shown.matched),
            shown.matched - printed
        );
    } else if !a.conditions.is_empty() {
        eprintln!("{}{matching}", cells(shown.matched));
    }
    if let show::Source::Parts { parts, of } = summary.source {
        eprintln!(
            "from the {parts} of {} written so far ({} is not up to date)",
            crate::plot::counted(of, "part"),
            results::SUMMARY_FILE
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn cells(n: u64) -> String {
    crate::plot::counted(n, "cell")
}
