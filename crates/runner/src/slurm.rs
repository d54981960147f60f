//! Slurm support for `slosh submit`: renders the batch scripts for a study and submits
//! them with `sbatch`.
//!
//! A study is split into `N` shards that run as one Slurm job array. Task `i` (0-based,
//! `SLURM_ARRAY_TASK_ID`) runs
//!
//! ```text
//! slosh run STUDY --out OUT_DIR --threads $SLURM_CPUS_PER_TASK --shard $((SLURM_ARRAY_TASK_ID+1))/N --resume --quiet
//! ```
//!
//! so all tasks write disjoint chunk sets of the same results directory, and a task that
//! is preempted or requeued continues its shard where it stopped. A second job, submitted
//! with `--dependency=afterok:<array job id>`, runs `slosh merge OUT_DIR` once every task
//! has succeeded.
//!
//! Everything except [`submit`] is pure, so the scripts are unit-tested here.

use std::ffi::OsStr;
use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, anyhow, bail};

/// Environment variable that overrides the path of the `slosh` binary the batch scripts
/// call (see [`resolve_slosh_exe`]).
pub const SLOSH_EXE_ENV: &str = "SLOSH_EXE";

pub use crate::shard::SLURM_SUBDIR;
/// File name of the array job script under `OUT_DIR/slurm/`.
pub const ARRAY_SCRIPT: &str = "array.sbatch";
/// File name of the merge job script under `OUT_DIR/slurm/`.
pub const MERGE_SCRIPT: &str = "merge.sbatch";

/// Everything needed to render and submit the two batch scripts of a study.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SubmitOptions {
    /// Study file, absolute.
    pub study: PathBuf,
    /// Results directory, absolute (`--out`, else the study's `[output] dir`).
    pub out_dir: PathBuf,
    /// Number of shards = array tasks.
    pub shards: u32,
    /// `--partition` (may be a comma-separated list).
    pub partition: Option<String>,
    /// `--time`, `[D-]HH:MM:SS`.
    pub time: Option<String>,
    /// `--cpus-per-task`; each task runs `slosh run --threads` with that many threads.
    pub cpus_per_task: Option<u32>,
    /// Absolute path of the `slosh` binary the compute nodes run (see [`resolve_slosh_exe`]).
    pub slosh_exe: PathBuf,
    /// Slurm job name of the array job; the merge job is named `<job_name>-merge`.
    pub job_name: String,
}

impl SubmitOptions {
    /// Checks the options before anything is rendered or submitted.
    pub fn validate(&self) -> Result<(), String> {
        if self.shards < 1 {
            return Err("--shards must be at least 1".into());
        }
        if self.cpus_per_task == Some(0) {
            return Err("--cpus-per-task must be at least 1".into());
        }
        if let Some(time) = &self.time
            && !is_valid_time(time)
        {
            return Err(format!(
                "--time {time:?} is not a time limit of the form [D-]HH:MM:SS (e.g. 02:00:00 or 1-12:00:00)"
            ));
        }
        if let Some(partition) = &self.partition {
            let ok = !partition.is_empty() && partition.split(',').all(is_safe_name);
            if !ok {
                return Err(format!(
                    "--partition {partition:?} is not a partition name (letters, digits, '.', '_', '-', comma-separated)"
                ));
            }
        }
        if !is_safe_name(&self.job_name) {
            return Err(format!(
                "job name {:?} may only contain letters, digits, '.', '_' and '-' (at most 100 characters)",
                self.job_name
            ));
        }
        check_path("study file", &self.study)?;
        check_path("slosh binary", &self.slosh_exe)?;
        check_path("results directory", &self.out_dir)?;
        // The log paths go into `#SBATCH` lines, which sbatch parses with its own rules:
        // inside double quotes it still treats `\` as an escape, and a `\` in an output
        // file name switches off the `%A`/`%a` patterns.
        let out = path_str(&self.out_dir)?;
        if out.contains(['"', '\\']) {
            return Err(format!(
                "results directory {out:?} must not contain '\"' or '\\' (Slurm cannot name log files there)"
            ));
        }
        Ok(())
    }

    /// `OUT_DIR/slurm`: scripts and job logs.
    pub fn slurm_dir(&self) -> PathBuf {
        self.out_dir.join(SLURM_SUBDIR)
    }

    /// `OUT_DIR/slurm/array.sbatch`.
    pub fn array_script_path(&self) -> PathBuf {
        self.slurm_dir().join(ARRAY_SCRIPT)
    }

    /// `OUT_DIR/slurm/merge.sbatch`.
    pub fn merge_script_path(&self) -> PathBuf {
        self.slurm_dir().join(MERGE_SCRIPT)
    }

    fn merge_job_name(&self) -> String {
        format!("{}-merge", self.job_name)
    }
}

/// The `slosh` binary the batch scripts should call: `$SLOSH_EXE` if set (for clusters
/// where compute nodes see the binary under another path), else the running binary.
/// The result is made absolute against the current directory.
pub fn resolve_slosh_exe() -> std::io::Result<PathBuf> {
    let exe = match std::env::var_os(SLOSH_EXE_ENV) {
        Some(p) if !p.is_empty() => PathBuf::from(p),
        _ => std::env::current_exe()?,
    };
    absolute(&exe)
}

/// `path` made absolute against the current directory (without touching the file system
/// beyond reading the current directory; `..` components are kept).
pub fn absolute(path: &Path) -> std::io::Result<PathBuf> {
    if path.is_absolute() {
        Ok(path.to_path_buf())
    } else {
        Ok(std::env::current_dir()?.join(path))
    }
}

/// A default job name for a study: `slosh-<study name>` with unsafe characters replaced
/// by `_` (always passes [`SubmitOptions::validate`]).
pub fn default_job_name(study_name: &str) -> String {
    let cleaned: String = study_name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-') {
                c
            } else {
                '_'
            }
        })
        .take(80)
        .collect();
    if cleaned.is_empty() {
        "slosh".to_string()
    } else {
        format!("slosh-{cleaned}")
    }
}

/// The array job script: one task per shard, `#SBATCH --array=0-(N-1)`.
pub fn render_array_script(o: &SubmitOptions) -> String {
    let n = o.shards;
    let out = lossy(&o.out_dir);
    let mut s = String::new();
    s.push_str("#!/bin/bash\n");
    sbatch(&mut s, &format!("--job-name={}", o.job_name));
    sbatch(&mut s, &format!("--array=0-{}", n.saturating_sub(1)));
    sbatch(&mut s, "--ntasks=1");
    if let Some(c) = o.cpus_per_task {
        sbatch(&mut s, &format!("--cpus-per-task={c}"));
    }
    common_sbatch_lines(&mut s, o);
    let log = format!("{}/{}/%x-%A_%a.out", out, SLURM_SUBDIR);
    sbatch(&mut s, &format!("--output={}", sbatch_quote_log(&log)));
    sbatch(&mut s, &format!("--error={}", sbatch_quote_log(&log)));
    let _ = write!(
        s,
        "#\n\
         # Generated by `slosh submit`: shard $((SLURM_ARRAY_TASK_ID+1)) of {n} of a study.\n\
         # Every task resumes its shard, so a requeued or resubmitted task loses nothing.\n\
         # Resubmit failed tasks (here 3 and 5) with: sbatch --array=3,5 THIS_SCRIPT\n\
         # and merge afterwards with: sbatch --dependency=afterok:<new job id> MERGE_SCRIPT\n\
         # (`slosh submit` saves them as {script} and {merge}).\n\
         set -euo pipefail\n\
         \n\
         slosh={exe}\n\
         study={study}\n\
         out_dir={out_q}\n\
         threads=\"${{SLURM_CPUS_PER_TASK:-1}}\"\n\
         \n\
         echo \"slosh: shard $((SLURM_ARRAY_TASK_ID+1))/{n}, job ${{SLURM_ARRAY_JOB_ID:-?}}_${{SLURM_ARRAY_TASK_ID}}, \
         node ${{SLURMD_NODENAME:-?}}, restart ${{SLURM_RESTART_COUNT:-0}}, start $(date -u +%Y-%m-%dT%H:%M:%SZ)\"\n\
         status=0\n\
         \"$slosh\" run \"$study\" --out \"$out_dir\" --threads \"$threads\" --shard $((SLURM_ARRAY_TASK_ID+1))/{n} --resume --quiet || status=$?\n\
         case \"$status\" in\n\
         \x20 0) ;;\n\
         \x20 1) echo \"slosh: warning: some runs of shard $((SLURM_ARRAY_TASK_ID+1))/{n} failed numerically (recorded in the results)\" >&2 ;;\n\
         \x20 *) echo \"slosh: error: shard $((SLURM_ARRAY_TASK_ID+1))/{n} failed: slosh run exited with status $status\" >&2\n\
         \x20    exit \"$status\" ;;\n\
         esac\n\
         echo \"slosh: shard $((SLURM_ARRAY_TASK_ID+1))/{n} done, end $(date -u +%Y-%m-%dT%H:%M:%SZ)\"\n",
        script = shell_quote(&lossy(&o.array_script_path())),
        merge = shell_quote(&lossy(&o.merge_script_path())),
        exe = shell_quote(&lossy(&o.slosh_exe)),
        study = shell_quote(&lossy(&o.study)),
        out_q = shell_quote(&out),
    );
    s
}

/// The merge job script; submitted with `--dependency=afterok:<array job id>`.
pub fn render_merge_script(o: &SubmitOptions) -> String {
    let out = lossy(&o.out_dir);
    let mut s = String::new();
    s.push_str("#!/bin/bash\n");
    sbatch(&mut s, &format!("--job-name={}", o.merge_job_name()));
    sbatch(&mut s, "--ntasks=1");
    common_sbatch_lines(&mut s, o);
    let log = format!("{}/{}/%x-%j.out", out, SLURM_SUBDIR);
    sbatch(&mut s, &format!("--output={}", sbatch_quote_log(&log)));
    sbatch(&mut s, &format!("--error={}", sbatch_quote_log(&log)));
    let _ = write!(
        s,
        "#\n\
         # Generated by `slosh submit`: merges the parts of all {n} shards into summary.parquet.\n\
         # Submit it after the array job: sbatch --dependency=afterok:<array job id> THIS_SCRIPT\n\
         set -euo pipefail\n\
         \n\
         slosh={exe}\n\
         out_dir={out_q}\n\
         \n\
         echo \"slosh: merge, job ${{SLURM_JOB_ID:-?}}, node ${{SLURMD_NODENAME:-?}}, start $(date -u +%Y-%m-%dT%H:%M:%SZ)\"\n\
         \"$slosh\" merge \"$out_dir\"\n\
         echo \"slosh: merge done, end $(date -u +%Y-%m-%dT%H:%M:%SZ)\"\n",
        n = o.shards,
        exe = shell_quote(&lossy(&o.slosh_exe)),
        out_q = shell_quote(&out),
    );
    s
}

/// What `slosh submit --dry-run` prints: both scripts, with a header saying how to
/// submit them by hand.
pub fn render_dry_run(o: &SubmitOptions) -> String {
    let mut s = String::new();
    let _ = write!(
        s,
        "# slosh submit --dry-run: {n} shard(s), results in {out}\n\
         # Save the two scripts below as array.sh and merge.sh, then submit them by hand:\n\
         #   mkdir -p {logs}\n\
         #   jid=$(sbatch --parsable array.sh); sbatch --dependency=afterok:$jid merge.sh\n\
         # (the log directory must exist before the jobs start).\n\
         \n\
         # ===== array.sh =====\n\
         {array}\n\
         # ===== merge.sh =====\n\
         {merge}",
        n = o.shards,
        out = shell_quote(&lossy(&o.out_dir)),
        logs = shell_quote(&lossy(&o.slurm_dir())),
        array = render_array_script(o),
        merge = render_merge_script(o),
    );
    s
}

/// What `slosh submit` prints after a real submission.
pub fn submitted_message(o: &SubmitOptions, array_id: &str, merge_id: &str) -> String {
    format!(
        "array job {array_id}: {n} task(s) -> {runs}\n\
         merge job {merge_id}: after {array_id} succeeds -> {summary}\n\
         logs: {logs}\n\
         watch: squeue -j {array_id},{merge_id}\n",
        n = o.shards,
        runs = o.out_dir.join("runs").display(),
        summary = o.out_dir.join("summary.parquet").display(),
        logs = o.slurm_dir().display(),
    )
}

/// Writes `OUT_DIR/slurm/array.sbatch` and `OUT_DIR/slurm/merge.sbatch` (creating
/// `OUT_DIR/slurm/`, which must exist before the jobs start since their logs go there).
pub fn write_scripts(o: &SubmitOptions) -> anyhow::Result<(PathBuf, PathBuf)> {
    o.validate().map_err(|e| anyhow!(e))?;
    let dir = o.slurm_dir();
    fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    // The scripts go into a folder of the results folder itself, never through a link.
    if fs::symlink_metadata(&dir).is_ok_and(|m| m.file_type().is_symlink()) {
        bail!(crate::error::UsageError(format!(
            "{}: is a symbolic link: slosh submit writes its scripts only into a folder of the \
             results folder; remove it, or choose another --out",
            dir.display()
        )));
    }
    let array = o.array_script_path();
    let merge = o.merge_script_path();
    write_executable(&array, &render_array_script(o))?;
    write_executable(&merge, &render_merge_script(o))?;
    Ok((array, merge))
}

/// Writes both scripts (see [`write_scripts`]) and submits them with `sbatch --parsable`,
/// the merge job with `--dependency=afterok:<array job id>`. Returns
/// `(array_job_id, merge_job_id)`. Errors carry sbatch's stderr.
pub fn submit(o: &SubmitOptions) -> anyhow::Result<(String, String)> {
    submit_with(o, OsStr::new("sbatch"))
}

/// [`submit`] with another `sbatch` program (a path, or a name looked up in `PATH`).
pub fn submit_with(o: &SubmitOptions, sbatch_program: &OsStr) -> anyhow::Result<(String, String)> {
    let (array, merge) = write_scripts(o)?;
    let array_id = run_sbatch(sbatch_program, &[], &array).context("submitting the array job")?;
    let dependency = format!("--dependency=afterok:{array_id}");
    let merge_id = run_sbatch(sbatch_program, &[&dependency], &merge).with_context(|| {
        format!(
            "array job {array_id} was submitted, but the merge job was not; submit it by hand with: \
             sbatch {dependency} {}",
            shell_quote(&lossy(&merge))
        )
    })?;
    Ok((array_id, merge_id))
}

fn run_sbatch(program: &OsStr, extra: &[&str], script: &Path) -> anyhow::Result<String> {
    let output = Command::new(program)
        .arg("--parsable")
        .args(extra)
        .arg(script)
        .output()
        .with_context(|| {
            format!(
                "cannot run {} (is Slurm installed and on PATH?)",
                Path::new(program).display()
            )
        })?;
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    if !output.status.success() {
        bail!(
            "sbatch {} failed ({}): {}",
            script.display(),
            output.status,
            stderr.trim()
        );
    }
    parse_parsable(&stdout).ok_or_else(|| {
        anyhow!(
            "sbatch {} printed no job id (stdout: {:?}, stderr: {:?})",
            script.display(),
            stdout.trim(),
            stderr.trim()
        )
    })
}

/// The job id from `sbatch --parsable` output: `<id>` or `<id>;<cluster>` on the last
/// non-empty line.
pub fn parse_parsable(stdout: &str) -> Option<String> {
    let line = stdout.lines().map(str::trim).rfind(|l| !l.is_empty())?;
    let id = line.split(';').next()?.trim();
    (!id.is_empty() && id.bytes().all(|b| b.is_ascii_digit())).then(|| id.to_string())
}

/// Writes a script through a new temporary file renamed over `path`, so that a link planted
/// at the script's name in a shared results folder is replaced, never written through.
fn write_executable(path: &Path, contents: &str) -> anyhow::Result<()> {
    crate::atomic::replace(path, |file| {
        std::io::Write::write_all(file, contents.as_bytes())?;
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            file.set_permissions(fs::Permissions::from_mode(0o755))
                .with_context(|| format!("making {} executable", path.display()))?;
        }
        Ok(())
    })
}

fn common_sbatch_lines(s: &mut String, o: &SubmitOptions) {
    if let Some(p) = &o.partition {
        sbatch(s, &format!("--partition={p}"));
    }
    if let Some(t) = &o.time {
        sbatch(s, &format!("--time={t}"));
    }
    sbatch(s, "--requeue");
    sbatch(s, "--open-mode=append");
    sbatch(s, &format!("--chdir={}", sbatch_quote(&lossy(&o.out_dir))));
}

fn sbatch(s: &mut String, option: &str) {
    s.push_str("#SBATCH ");
    s.push_str(option);
    s.push('\n');
}

/// Quotes a value for an `#SBATCH` line. sbatch splits those lines itself (not the
/// shell): double quotes group, `\` escapes. [`SubmitOptions::validate`] rejects `"` and
/// `\` in the results directory, so plain double quotes suffice.
fn sbatch_quote(value: &str) -> String {
    format!("\"{value}\"")
}

/// Like [`sbatch_quote`] for an output file name pattern, where Slurm expands `%x`, `%A`,
/// ...: a literal `%` in the directory part becomes `%%`.
fn sbatch_quote_log(pattern: &str) -> String {
    let (dir, file) = pattern.rsplit_once('/').unwrap_or(("", pattern));
    sbatch_quote(&format!("{}/{}", dir.replace('%', "%%"), file))
}

/// Quotes `s` as one POSIX shell word: `'...'`, with `'` written as `'\''`.
pub fn shell_quote(s: &str) -> String {
    if !s.is_empty()
        && s.bytes()
            .all(|b| b.is_ascii_alphanumeric() || b"/._-+:=,@".contains(&b))
    {
        return s.to_string();
    }
    format!("'{}'", s.replace('\'', r"'\''"))
}

fn lossy(p: &Path) -> String {
    p.to_string_lossy().into_owned()
}

fn path_str(p: &Path) -> Result<&str, String> {
    p.to_str()
        .ok_or_else(|| format!("path {} is not valid UTF-8", p.display()))
}

fn check_path(what: &str, p: &Path) -> Result<(), String> {
    let s = path_str(p)?;
    if !p.is_absolute() {
        return Err(format!("{what} {s:?} must be an absolute path"));
    }
    if s.chars().any(char::is_control) {
        return Err(format!("{what} {s:?} contains a control character"));
    }
    Ok(())
}

fn is_safe_name(name: &str) -> bool {
    !name.is_empty()
        && name.len() <= 100
        && name
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || matches!(b, b'.' | b'_' | b'-'))
}

/// `[D-]HH:MM:SS`: days any number of digits, hours 1-2 digits (below 24 when days are
/// given), minutes and seconds exactly 2 digits below 60.
fn is_valid_time(t: &str) -> bool {
    fn digits(s: &str, min: usize, max: usize) -> Option<u64> {
        (s.len() >= min && s.len() <= max && s.bytes().all(|b| b.is_ascii_digit()))
            .then(|| s.parse().ok())
            .flatten()
    }
    let (days, hms) = match t.split_once('-') {
        Some((d, rest)) => (Some(d), rest),
        None => (None, t),
    };
    if let Some(d) = days
        && digits(d, 1, 5).is_none()
    {
        return false;
    }
    let parts: Vec<&str> = hms.split(':').collect();
    let [h, m, s] = parts.as_slice() else {
        return false;
    };
    let max_hour_digits = if days.is_some() { 2 } else { 4 };
    match (
        digits(h, 1, max_hour_digits),
        digits(m, 2, 2),
        digits(s, 2, 2),
    ) {
        (Some(h), Some(m), Some(s)) => m < 60 && s < 60 && (days.is_none() || h < 24),
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn opts() -> SubmitOptions {
        SubmitOptions {
            study: PathBuf::from("/home/ana/studies/brake turn.toml"),
            out_dir: PathBuf::from("/scratch/ana/my results/run1"),
            shards: 4,
            partition: None,
            time: None,
            cpus_per_task: None,
            slosh_exe: PathBuf::from("/home/ana/.cargo/bin/slosh"),
            job_name: "slosh-brake".into(),
        }
    }

    fn sbatch_lines(script: &str) -> Vec<&str> {
        script
            .lines()
            .filter(|l| l.starts_with("#SBATCH "))
            .collect()
    }

    /// Every `#SBATCH` line comes before the first command (sbatch stops reading
    /// options at the first non-comment line).
    fn assert_sbatch_header(script: &str) {
        assert!(script.starts_with("#!/bin/bash\n"));
        let first_cmd = script
            .lines()
            .position(|l| !l.starts_with('#') && !l.trim().is_empty())
            .unwrap();
        let lines: Vec<&str> = script.lines().collect();
        let last_sbatch = lines
            .iter()
            .rposition(|l| l.starts_with("#SBATCH"))
            .unwrap();
        assert!(last_sbatch < first_cmd, "{script}");
    }

    #[test]
    fn array_script_has_array_size_and_shard_expression() {
        let s = render_array_script(&opts());
        assert_sbatch_header(&s);
        let lines = sbatch_lines(&s);
        assert!(lines.contains(&"#SBATCH --array=0-3"), "{s}");
        assert!(lines.contains(&"#SBATCH --job-name=slosh-brake"));
        assert!(lines.contains(&"#SBATCH --requeue"));
        assert!(lines.contains(&"#SBATCH --open-mode=append"));
        assert!(s.contains("set -euo pipefail\n"));
        assert!(s.contains(
            r#""$slosh" run "$study" --out "$out_dir" --threads "$threads" --shard $((SLURM_ARRAY_TASK_ID+1))/4 --resume --quiet"#
        ));
        assert!(s.contains(r#"threads="${SLURM_CPUS_PER_TASK:-1}""#));
        assert_eq!(
            s.matches("--shard $((SLURM_ARRAY_TASK_ID+1))/4 --resume")
                .count(),
            1
        );
        // Exit 1 (numerical failures, results written) keeps the task successful; any
        // other failure fails the task and so blocks the merge.
        assert!(s.contains("exit \"$status\""));
    }

    #[test]
    fn one_shard_is_array_zero_to_zero() {
        let o = SubmitOptions {
            shards: 1,
            ..opts()
        };
        let s = render_array_script(&o);
        assert!(sbatch_lines(&s).contains(&"#SBATCH --array=0-0"));
        assert!(s.contains("--shard $((SLURM_ARRAY_TASK_ID+1))/1 --resume"));
    }

    #[test]
    fn logs_go_under_out_dir_slurm_quoted() {
        let s = render_array_script(&opts());
        let lines = sbatch_lines(&s);
        assert!(
            lines
                .contains(&r#"#SBATCH --output="/scratch/ana/my results/run1/slurm/%x-%A_%a.out""#),
            "{s}"
        );
        assert!(
            lines.contains(&r#"#SBATCH --error="/scratch/ana/my results/run1/slurm/%x-%A_%a.out""#)
        );
        assert!(lines.contains(&r#"#SBATCH --chdir="/scratch/ana/my results/run1""#));
        let m = render_merge_script(&opts());
        assert!(
            sbatch_lines(&m)
                .contains(&r#"#SBATCH --output="/scratch/ana/my results/run1/slurm/%x-%j.out""#)
        );
    }

    #[test]
    fn percent_in_out_dir_is_escaped_in_log_pattern() {
        let o = SubmitOptions {
            out_dir: PathBuf::from("/scratch/100%/r"),
            ..opts()
        };
        let s = render_array_script(&o);
        assert!(
            s.contains(r#"#SBATCH --output="/scratch/100%%/r/slurm/%x-%A_%a.out""#),
            "{s}"
        );
    }

    #[test]
    fn paths_with_spaces_and_quotes_are_shell_quoted() {
        let o = SubmitOptions {
            study: PathBuf::from("/home/ana/it's here/study.toml"),
            slosh_exe: PathBuf::from("/opt/my tools/slosh"),
            ..opts()
        };
        let s = render_array_script(&o);
        assert!(s.contains("\nslosh='/opt/my tools/slosh'\n"), "{s}");
        assert!(
            s.contains("\nstudy='/home/ana/it'\\''s here/study.toml'\n"),
            "{s}"
        );
        assert!(
            s.contains("\nout_dir='/scratch/ana/my results/run1'\n"),
            "{s}"
        );
        let m = render_merge_script(&o);
        assert!(m.contains("\nslosh='/opt/my tools/slosh'\n"));
        assert!(m.contains("\nout_dir='/scratch/ana/my results/run1'\n"));
        assert!(m.contains("\"$slosh\" merge \"$out_dir\"\n"));
        // Unquoted expansions of the variables never appear.
        for script in [&s, &m] {
            for var in ["$slosh", "$study", "$out_dir"] {
                for (i, _) in script.match_indices(var) {
                    assert_eq!(&script[i - 1..i], "\"", "unquoted {var} in {script}");
                }
            }
        }
    }

    #[test]
    fn shell_quote_cases() {
        assert_eq!(shell_quote("/a/b-c_d.e"), "/a/b-c_d.e");
        assert_eq!(shell_quote("a b"), "'a b'");
        assert_eq!(shell_quote(""), "''");
        assert_eq!(shell_quote("it's"), r"'it'\''s'");
        assert_eq!(shell_quote("$HOME"), "'$HOME'");
    }

    #[test]
    fn optional_lines_only_when_given() {
        let plain_array = render_array_script(&opts());
        let plain_merge = render_merge_script(&opts());
        for s in [&plain_array, &plain_merge] {
            assert!(!s.contains("--partition"), "{s}");
            assert!(!s.contains("--time"), "{s}");
            assert!(!s.contains("--cpus-per-task"), "{s}");
        }
        let o = SubmitOptions {
            partition: Some("long".into()),
            time: Some("1-02:03:04".into()),
            cpus_per_task: Some(8),
            ..opts()
        };
        let a = render_array_script(&o);
        let lines = sbatch_lines(&a);
        assert!(lines.contains(&"#SBATCH --partition=long"));
        assert!(lines.contains(&"#SBATCH --time=1-02:03:04"));
        assert!(lines.contains(&"#SBATCH --cpus-per-task=8"));
        assert_sbatch_header(&a);
        let m = render_merge_script(&o);
        let lines = sbatch_lines(&m);
        assert!(lines.contains(&"#SBATCH --partition=long"));
        assert!(lines.contains(&"#SBATCH --time=1-02:03:04"));
        // The merge is a single small process.
        assert!(!m.contains("--cpus-per-task"));
    }

    #[test]
    fn merge_script_merges_and_is_not_an_array() {
        let m = render_merge_script(&opts());
        assert_sbatch_header(&m);
        let lines = sbatch_lines(&m);
        assert!(lines.contains(&"#SBATCH --job-name=slosh-brake-merge"));
        assert!(lines.contains(&"#SBATCH --requeue"));
        assert!(!m.contains("--array"));
        assert!(!m.contains("--shard"));
        assert!(m.contains("set -euo pipefail\n"));
        assert!(m.contains("\"$slosh\" merge \"$out_dir\"\n"));
    }

    #[test]
    fn dry_run_has_both_scripts_and_dependency_instructions() {
        let d = render_dry_run(&opts());
        assert!(d.contains(
            "jid=$(sbatch --parsable array.sh); sbatch --dependency=afterok:$jid merge.sh"
        ));
        assert!(d.contains("mkdir -p '/scratch/ana/my results/run1/slurm'"));
        assert!(d.contains(&render_array_script(&opts())));
        assert!(d.contains(&render_merge_script(&opts())));
        assert!(d.find("===== array.sh").unwrap() < d.find("===== merge.sh").unwrap());
    }

    #[test]
    fn validation_errors() {
        assert!(opts().validate().is_ok());
        let bad = |o: SubmitOptions, needle: &str| {
            let e = o.validate().unwrap_err();
            assert!(e.contains(needle), "{e:?} should mention {needle:?}");
        };
        bad(
            SubmitOptions {
                shards: 0,
                ..opts()
            },
            "--shards",
        );
        bad(
            SubmitOptions {
                cpus_per_task: Some(0),
                ..opts()
            },
            "--cpus-per-task",
        );
        for t in [
            "1:00",
            "10",
            "24:00",
            "00:60:00",
            "00:00:60",
            "1-24:00:00",
            "x-01:00:00",
            "01:00:00 ",
            "-01:00:00",
            "1-1:0:00",
            "",
        ] {
            bad(
                SubmitOptions {
                    time: Some(t.into()),
                    ..opts()
                },
                "--time",
            );
        }
        for p in ["", "a b", "gpu;rm", "a,,b", "$(x)"] {
            bad(
                SubmitOptions {
                    partition: Some(p.into()),
                    ..opts()
                },
                "--partition",
            );
        }
        for j in ["", "a b", "x/y", "a'b"] {
            bad(
                SubmitOptions {
                    job_name: j.into(),
                    ..opts()
                },
                "job name",
            );
        }
        bad(
            SubmitOptions {
                study: "rel/study.toml".into(),
                ..opts()
            },
            "absolute",
        );
        bad(
            SubmitOptions {
                out_dir: "results".into(),
                ..opts()
            },
            "absolute",
        );
        bad(
            SubmitOptions {
                slosh_exe: "slosh".into(),
                ..opts()
            },
            "absolute",
        );
        bad(
            SubmitOptions {
                out_dir: "/a\"b".into(),
                ..opts()
            },
            "must not contain",
        );
        bad(
            SubmitOptions {
                out_dir: "/a\\b".into(),
                ..opts()
            },
            "must not contain",
        );
        bad(
            SubmitOptions {
                study: "/a\nb".into(),
                ..opts()
            },
            "control",
        );
    }

    #[test]
    fn valid_times_and_partitions() {
        for t in [
            "00:30:00",
            "2:00:00",
            "48:00:00",
            "1-00:00:00",
            "14-23:59:59",
        ] {
            let o = SubmitOptions {
                time: Some(t.into()),
                ..opts()
            };
            assert!(o.validate().is_ok(), "{t}");
        }
        for p in ["debug", "long,short", "gpu-a100.x_1"] {
            let o = SubmitOptions {
                partition: Some(p.into()),
                ..opts()
            };
            assert!(o.validate().is_ok(), "{p}");
        }
    }

    #[test]
    fn default_job_names_are_valid() {
        assert_eq!(default_job_name("slurm-check"), "slosh-slurm-check");
        assert_eq!(default_job_name("brake in turn/ø"), "slosh-brake_in_turn__");
        assert_eq!(default_job_name(""), "slosh");
        for name in ["x", "a b c", &"y".repeat(500)] {
            let o = SubmitOptions {
                job_name: default_job_name(name),
                ..opts()
            };
            assert!(o.validate().is_ok(), "{name}");
        }
    }

    #[test]
    fn parsable_output() {
        assert_eq!(parse_parsable("123\n").as_deref(), Some("123"));
        assert_eq!(parse_parsable("123;cluster1\n").as_deref(), Some("123"));
        assert_eq!(parse_parsable("warning\n456\n\n").as_deref(), Some("456"));
        assert_eq!(parse_parsable(""), None);
        assert_eq!(parse_parsable("Submitted batch job 12"), None);
    }

    #[test]
    fn submitted_message_names_both_jobs() {
        let m = submitted_message(&opts(), "11", "12");
        assert!(m.starts_with("array job 11: 4 task(s)"), "{m}");
        assert!(m.contains("\nmerge job 12: after 11 succeeds"), "{m}");
    }

    /// A scratch directory under the system temp dir, removed on drop.
    struct Scratch(PathBuf);
    impl Scratch {
        fn new(tag: &str) -> Scratch {
            let d = std::env::temp_dir().join(format!(
                "slosh-slurm-test-{tag}-{}-{:?}",
                std::process::id(),
                std::time::SystemTime::now()
                    .duration_since(std::time::UNIX_EPOCH)
                    .unwrap()
                    .as_nanos()
            ));
            fs::create_dir_all(&d).unwrap();
            Scratch(d)
        }
    }
    impl Drop for Scratch {
        fn drop(&mut self) {
            let _ = fs::remove_dir_all(&self.0);
        }
    }

    #[cfg(unix)]
    fn fake_sbatch(dir: &Path, body: &str) -> PathBuf {
        let p = dir.join("fake sbatch");
        write_executable(&p, &format!("#!/bin/sh\n{body}\n")).unwrap();
        p
    }

    #[cfg(unix)]
    #[test]
    fn submit_writes_scripts_and_chains_dependency() {
        let t = Scratch::new("ok");
        let log = t.0.join("calls.log");
        // Prints job id 100 for the first call, 101 for the second; logs the arguments.
        let sb = fake_sbatch(
            &t.0,
            &format!(
                "echo \"$@\" >> '{log}'\nn=$(wc -l < '{log}')\necho \"$((99 + n));cluster\"",
                log = log.display()
            ),
        );
        let o = SubmitOptions {
            out_dir: t.0.join("out dir"),
            ..opts()
        };
        let (a, m) = submit_with(&o, sb.as_os_str()).unwrap();
        assert_eq!((a.as_str(), m.as_str()), ("100", "101"));
        let calls = fs::read_to_string(&log).unwrap();
        let calls: Vec<&str> = calls.lines().collect();
        let array = o.array_script_path();
        let merge = o.merge_script_path();
        assert_eq!(calls[0], format!("--parsable {}", array.display()));
        assert_eq!(
            calls[1],
            format!("--parsable --dependency=afterok:100 {}", merge.display())
        );
        assert_eq!(fs::read_to_string(&array).unwrap(), render_array_script(&o));
        assert_eq!(fs::read_to_string(&merge).unwrap(), render_merge_script(&o));
        use std::os::unix::fs::PermissionsExt;
        assert_eq!(
            fs::metadata(&array).unwrap().permissions().mode() & 0o777,
            0o755
        );
    }

    #[cfg(unix)]
    #[test]
    fn submit_error_carries_sbatch_stderr() {
        let t = Scratch::new("err");
        let sb = fake_sbatch(
            &t.0,
            "echo 'sbatch: error: invalid partition specified: nope' >&2; exit 1",
        );
        let o = SubmitOptions {
            out_dir: t.0.join("out"),
            ..opts()
        };
        let e = format!("{:#}", submit_with(&o, sb.as_os_str()).unwrap_err());
        assert!(e.contains("invalid partition specified: nope"), "{e}");
        assert!(e.contains("array job"), "{e}");
    }

    #[cfg(unix)]
    #[test]
    fn submit_merge_failure_says_how_to_submit_by_hand() {
        let t = Scratch::new("merge");
        let sb = fake_sbatch(
            &t.0,
            "case \"$*\" in *afterok*) echo 'sbatch: error: boom' >&2; exit 1;; esac; echo 77",
        );
        let o = SubmitOptions {
            out_dir: t.0.join("out"),
            ..opts()
        };
        let e = format!("{:#}", submit_with(&o, sb.as_os_str()).unwrap_err());
        assert!(e.contains("array job 77 was submitted"), "{e}");
        assert!(e.contains("--dependency=afterok:77"), "{e}");
        assert!(e.contains("boom"), "{e}");
    }

    #[test]
    fn submit_rejects_invalid_options_before_running_sbatch() {
        let o = SubmitOptions {
            shards: 0,
            ..opts()
        };
        let e = submit_with(&o, OsStr::new("/nonexistent/sbatch")).unwrap_err();
        assert!(e.to_string().contains("--shards"), "{e}");
    }

    #[test]
    fn missing_sbatch_is_a_clear_error() {
        let t = Scratch::new("missing");
        let o = SubmitOptions {
            out_dir: t.0.join("out"),
            ..opts()
        };
        let e = format!(
            "{:#}",
            submit_with(&o, OsStr::new("/nonexistent/sbatch")).unwrap_err()
        );
        assert!(e.contains("is Slurm installed"), "{e}");
    }
}
