//! `slosh paper`: reproduces the paper's study and writes a report beside its figures.

use anyhow::Result;
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `slosh paper`.
#[derive(Debug, Args)]
pub struct PaperArgs {
    /// Folder of the paper's study files.
    #[arg(long, default_value = "studies/paper")]
    pub studies: PathBuf,
    /// Where the report, its figures and the studies' results land.
    #[arg(long, default_value = "results/paper")]
    pub out: PathBuf,
}

/// Runs the reproduction.
pub fn cmd_paper(_args: PaperArgs) -> Result<ExitCode> {
    anyhow::bail!("not implemented yet")
}
