//! `slosh submit`: a study as a Slurm job array plus a merge job.

use super::out_dir;
use crate::error::UsageError;
use crate::slurm;
use crate::study::Study;
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, Args)]
pub(super) struct SubmitArgs {
    /// The study file (TOML).
    study: PathBuf,
    /// Number of array tasks (shards); at most the study's part count (more are capped).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    shards: u32,
    /// Results directory (default: the study's `[output] dir`).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Slurm partition.
    #[arg(long)]
    partition: Option<String>,
    /// Time limit of each array task.
    #[arg(long, value_name = "[D-]HH:MM:SS")]
    time: Option<String>,
    /// CPUs (worker threads) per array task.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    cpus_per_task: Option<u32>,
    /// Print the scripts instead of submitting them.
    #[arg(long)]
    dry_run: bool,
}

pub(super) fn cmd_submit(a: SubmitArgs) -> Result<ExitCode> {
    let study = Study::load(&a.study)?;
    if study.subset.is_some() {
        return Err(UsageError(format!(
            "{}: design.method = \"subset\" runs a level at a time and is not sharded; \
             expected slosh run (with --threads) instead of slosh submit",
            a.study.display()
        ))
        .into());
    }
    let out = out_dir(&study, a.out);
    // A shard runs whole parts: array tasks past the part count would have nothing to do.
    let parts = study.design.n_runs().div_ceil(study.output.chunk_size);
    let shards = if u64::from(a.shards) > parts {
        eprintln!(
            "--shards {}: the study has {parts} part(s) (output.chunk_size = {}), and a shard \
             runs whole parts: submitting {parts} array task(s)",
            a.shards, study.output.chunk_size
        );
        parts as u32
    } else {
        a.shards
    };
    let options = slurm::SubmitOptions {
        study: slurm::absolute(&a.study)?,
        out_dir: slurm::absolute(&out)?,
        slosh_exe: slurm::resolve_slosh_exe()?,
        shards,
        partition: a.partition,
        time: a.time,
        cpus_per_task: a.cpus_per_task,
        job_name: slurm::default_job_name(&study.name),
    };
    options.validate().map_err(UsageError)?;
    // The time a task and the whole array take, at this machine's speed per core.
    let timing = crate::exec::time_runs(
        &study,
        crate::exec::worker_threads(None, study.output.chunk_size.min(parts)),
    )?;
    let cpus = a.cpus_per_task.unwrap_or(1).max(1) as f64;
    let runs = study.design.n_runs() as f64;
    // A task runs whole parts: the largest task has this many runs.
    let task_runs = (parts.div_ceil(u64::from(shards)) * study.output.chunk_size)
        .min(study.design.n_runs()) as f64;
    let per_shard = task_runs * timing.core_seconds_per_run() / cpus;
    let summary = study.design.n_cells() as f64 * crate::budget::SUMMARY_SECONDS_PER_CELL;
    eprintln!(
        "estimate (this machine's speed per core): about {} per task on {} cpu(s), {} shard(s); \
         {} of compute in all{}",
        super::human_duration(per_shard),
        cpus,
        shards,
        super::human_duration(runs * timing.core_seconds_per_run()),
        if summary >= 0.01 {
            format!(
                "; then {} for the merge job's summary",
                super::human_duration(summary)
            )
        } else {
            String::new()
        }
    );
    if a.dry_run {
        print!("{}", slurm::render_dry_run(&options));
        return Ok(ExitCode::SUCCESS);
    }
    let (array_id, merge_id) = slurm::submit(&options)?;
    print!(
        "{}",
        slurm::submitted_message(&options, &array_id, &merge_id)
    );
    Ok(ExitCode::SUCCESS)
}
