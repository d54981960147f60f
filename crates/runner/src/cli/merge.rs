//! `slosh merge`: the summary rebuilt from every part.

use crate::error::UsageError;
use crate::exec::{self};
use crate::results;
use anyhow::Result;
use std::path::Path;
use std::process::ExitCode;

pub(super) fn cmd_merge(dir: &Path) -> Result<ExitCode> {
    if dir.join(crate::analysis::rare_event::STATE_FILE).is_file() {
        return Err(UsageError(format!(
            "{}: a subset study, which is not sharded and has no per-cell summary: its result \
             is {}; to finish it, slosh run STUDY --out {} --resume",
            dir.display(),
            dir.join(crate::analysis::rare_event::RESULT_FILE).display(),
            dir.display()
        ))
        .into());
    }
    let (summary, missing, failed) = exec::merge(dir)?;
    println!(
        "{}: summary of {} cell(s) written to {}",
        dir.display(),
        summary.height(),
        results::summary_path(dir).display()
    );
    if missing > 0 {
        eprintln!(
            "incomplete: {missing} part(s) are missing, so the summary covers only the finished \
             runs; rerun the missing shards with --resume, then merge again"
        );
        return Ok(ExitCode::from(1));
    }
    if failed > 0 {
        eprintln!("{failed} run(s) failed; their status column says why");
        return Ok(ExitCode::from(1));
    }
    Ok(ExitCode::SUCCESS)
}
