//! `slosh merge`: the summary rebuilt from every part, and for a Saltelli or Morris study
//! its sensitivity analysis, as the end of an unsharded `slosh run` writes them.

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
    let merged = exec::merge(dir)?;
    println!(
        "{}: summary of {} cell(s) written to {}",
        dir.display(),
        merged.cells,
        results::summary_path(dir).display()
    );
    let analysed = merged.manifest.sensitivity.is_some();
    if merged.missing > 0 {
        eprintln!(
            "incomplete: {} part(s) are missing, so the summary covers only the finished \
             runs; rerun the missing shards with --resume, then merge again",
            merged.missing
        );
        return Ok(ExitCode::from(1));
    }
    if merged.failed > 0 {
        eprintln!(
            "{} run(s) failed; their status column says why",
            merged.failed
        );
        if analysed {
            eprintln!(
                "no sensitivity analysis: the indices need every run of the design (slosh \
                 analyze {} names the failed runs)",
                dir.display()
            );
        }
        return Ok(ExitCode::from(1));
    }
    if analysed {
        // The sharded study's end, under the merge's lock: the indices that an unsharded run
        // writes (so that the merge job of `slosh submit` leaves them too).
        use crate::analysis::sensitivity as sa;
        let (analysis, settings) =
            sa::analyze_held(dir, &merged.manifest, &sa::Overrides::default())?;
        drop(merged);
        print!("{}", sa::table(&analysis, settings.confidence));
        let files = sa::tables(&analysis)?
            .into_iter()
            .map(|(name, _)| dir.join(name).display().to_string())
            .chain(std::iter::once(
                dir.join(sa::FIGURE_FILE).display().to_string(),
            ))
            .collect::<Vec<_>>();
        println!("Wrote {}", files.join(", "));
    }
    Ok(ExitCode::SUCCESS)
}
