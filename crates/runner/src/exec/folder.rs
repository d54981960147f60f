//! A results folder before anything is written into it: a new one made with one exclusive
//! `mkdir`, an existing one resumed only by its own study (its manifest's fingerprint, or
//! nothing in it but the files of a shard that started a moment earlier), and every part in
//! it checked to belong to that study before it is read.

use crate::error::UsageError;
use crate::manifest::Manifest;
use crate::results;
use crate::study::Study;
use anyhow::{Result, bail};
use std::path::Path;

/// Checks that `dir` can hold a new study's results (used by `check`).
pub fn describe_out_dir(dir: &Path) -> Option<String> {
    if dir.is_dir() {
        Some(format!(
            "{} already exists: `slosh run` needs --resume to continue it",
            dir.display()
        ))
    } else if dir.exists() {
        Some(format!(
            "{} exists and is not a directory: `slosh run` needs another --out",
            dir.display()
        ))
    } else {
        None
    }
}

/// Fails unless `dir` holds a manifest (used by `merge` and `plot`).
pub fn require_results_dir(dir: &Path) -> Result<()> {
    if !Manifest::path(dir).is_file() {
        bail!(UsageError(format!(
            "{} is not a results directory (no {} in it)",
            dir.display(),
            crate::manifest::MANIFEST_FILE
        )));
    }
    Ok(())
}

/// Checks `out` before anything is written into it, and creates it when it is new.
///
/// A new directory is created with one exclusive `mkdir`, so that of two writers started at
/// once into the same new `--out` exactly one creates it; the other needs `--resume` and then
/// meets the first one's lock. An existing directory needs `--resume` and must be a results
/// directory of the same study, or hold nothing but lock files (a shard that started a
/// moment earlier).
pub(crate) fn prepare_out_dir(study: &Study, out: &Path, resume: bool) -> Result<()> {
    // Through a link: a results folder moved to another disk and linked back is the same
    // folder (its locks and files are inside it, wherever it lies).
    match std::fs::metadata(out) {
        Ok(meta) if !meta.is_dir() => Err(UsageError(format!(
            "--out {}: exists and is not a directory; choose another --out",
            out.display()
        ))
        .into()),
        Ok(_) if !resume => Err(UsageError(format!(
            "results directory {} already exists: pass --resume to continue it, or choose \
             another --out",
            out.display()
        ))
        .into()),
        Ok(_) => check_resumable(study, out),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            if let Ok(target) = std::fs::read_link(out) {
                return Err(UsageError(format!(
                    "--out {}: a symbolic link to {}, which does not exist; create that \
                     folder, or choose another --out",
                    out.display(),
                    target.display()
                ))
                .into());
            }
            if let Some(parent) = out.parent().filter(|p| !p.as_os_str().is_empty()) {
                std::fs::create_dir_all(parent).map_err(|e| {
                    UsageError(format!(
                        "--out {}: cannot create its parent folder {}: {e}",
                        out.display(),
                        parent.display()
                    ))
                })?;
            }
            match std::fs::create_dir(out) {
                Ok(()) => Ok(()),
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists && resume => {
                    check_resumable(study, out)
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    Err(UsageError(format!(
                        "results directory {} was created by another process just now: pass \
                         --resume to join it (as a shard), or choose another --out",
                        out.display()
                    ))
                    .into())
                }
                Err(e) => Err(UsageError(format!(
                    "--out {}: cannot create it: {e}",
                    out.display()
                ))
                .into()),
            }
        }
        Err(e) => Err(UsageError(format!("--out {}: {e}", out.display())).into()),
    }
}

/// An existing directory may be resumed when its manifest is this study's, or when it holds
/// nothing but lock files, an empty `runs/` (a writer that has just created it) and the
/// `slurm/` folder of `slosh submit`.
pub(crate) fn check_resumable(study: &Study, out: &Path) -> Result<()> {
    // The folder is listed before the manifest is looked for: shards of one study start at
    // once, and each writes the manifest (renamed into place whole) before any part, so a
    // listing taken before the manifest appeared can hold nothing of theirs but lock files,
    // an empty `runs/` and a manifest on its way in. Looking first and listing second would
    // take a shard's fresh manifest for a stranger's file.
    let entries = std::fs::read_dir(out)
        .map_err(|e| UsageError(format!("--out {}: cannot list it: {e}", out.display())))?;
    let foreign: Vec<String> = entries
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|name| {
            // `slosh submit` writes its job scripts and logs under `slurm/` before the
            // shards start, so that folder is the study's own too.
            let ours = crate::lock::is_lock_file(name)
                || name == crate::shard::SLURM_SUBDIR
                || crate::manifest::is_manifest_in_flight(name)
                || (name == results::RUNS_DIR && dir_is_empty(&results::runs_dir(out)));
            !ours
        })
        .collect();
    if Manifest::path(out).exists() {
        let old = Manifest::read(out)?;
        crate::study::fingerprint::check_format(&old.fingerprint, Manifest::path(out).display())?;
        if old.fingerprint != study.fingerprint() {
            return Err(UsageError(format!(
                "{} holds results of a different study (or of this study before it or a file \
                 it reads was edited): --resume would mix them; choose another --out",
                out.display()
            ))
            .into());
        }
        return Ok(());
    }
    if foreign.is_empty() {
        return Ok(());
    }
    let mut shown: Vec<&str> = foreign.iter().map(String::as_str).take(3).collect();
    shown.sort_unstable();
    Err(UsageError(format!(
        "{} is not a results directory (no {}) but holds other files ({}{}): --resume writes \
         only into a results directory of the same study; choose another --out",
        out.display(),
        crate::manifest::MANIFEST_FILE,
        shown.join(", "),
        if foreign.len() > 3 { ", ..." } else { "" }
    ))
    .into())
}

fn dir_is_empty(dir: &Path) -> bool {
    std::fs::read_dir(dir).is_ok_and(|mut e| e.next().is_none())
}

/// What every part of a results folder must be: written by its study (the fingerprint in
/// its metadata), with its study's columns, and holding the runs of its chunk.
#[derive(Debug, Clone)]
pub struct PartRules {
    /// The study fingerprint every part carries.
    pub fingerprint: String,
    /// The columns of a part, in order, with their types.
    pub columns: Vec<(String, polars::prelude::DataType)>,
    /// Runs per part and runs in the study: part `c` holds runs `c * chunk_size ..` (`None`
    /// for a subset study, whose part `j` holds the runs of level `j`).
    pub chunks: Option<(u64, u64)>,
}

impl PartRules {
    /// The parts of `study`.
    pub fn of_study(study: &Study) -> Result<PartRules> {
        let subset = study.subset.is_some();
        Ok(PartRules {
            fingerprint: study.fingerprint(),
            columns: results::expected_part_columns(
                &study.factor_names(),
                study.factors.iter().map(|f| f.labels.clone()).collect(),
                results::PlaceColumns::of(&study.design),
                subset,
                // A subset study's parts carry no fill columns (its runs are drawn normals).
                if subset {
                    Vec::new()
                } else {
                    study.fill_columns.clone()
                },
                study.is_steady(),
                study.point_ids.is_some(),
            )?,
            chunks: (!subset).then_some((study.output.chunk_size, study.design.n_runs())),
        })
    }

    /// The parts of the results folder `dir` whose manifest is `manifest` (a subset study's
    /// folder holds its saved state).
    pub fn of_manifest(dir: &Path, manifest: &Manifest) -> Result<PartRules> {
        let subset = dir.join(results::SUBSET_STATE_FILE).is_file();
        let places = match manifest.sensitivity.as_ref().map(|s| s.method.as_str()) {
            Some("saltelli") => results::PlaceColumns::Saltelli,
            Some("morris") => results::PlaceColumns::Morris,
            _ => results::PlaceColumns::None,
        };
        Ok(PartRules {
            fingerprint: manifest.fingerprint.clone(),
            columns: results::expected_part_columns(
                &manifest.factor_names(),
                manifest.factors.iter().map(|f| f.labels.clone()).collect(),
                places,
                subset,
                manifest.fill_columns.clone(),
                manifest.steady_state,
                manifest.point_ids,
            )?,
            chunks: (!subset).then_some((manifest.chunk_size, manifest.runs)),
        })
    }
}

/// Every completed part of `dir` must follow `rules`: parts of another study (copied in, or
/// left by an edited study), damaged parts (truncated, with columns added or removed) and
/// parts that do not hold the runs of their chunk (rows repeated or dropped, a part copied
/// under another name) are refused, naming the part, rather than mixed into a summary or an
/// analysis. Reads each part's footer and its `run` column.
pub fn check_parts_belong(dir: &Path, rules: &PartRules) -> Result<()> {
    let refuse = |part: &Path, why: String| -> anyhow::Error {
        UsageError(format!(
            "{} does not belong to the study of {}: {why}; remove it or choose another --out",
            part.display(),
            Manifest::path(dir).display(),
        ))
        .into()
    };
    let mut seen = std::collections::BTreeSet::new();
    for part in results::part_paths(dir)? {
        let name = part
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or_default();
        if !seen.insert(results::parse_part_name(name)) {
            return Err(refuse(
                &part,
                "another file holds the same part (a copy under a longer number)".into(),
            ));
        }
        let found = results::part_fingerprint(&part)?;
        if let Some(found) = &found
            && crate::study::fingerprint::format_of(found)
                != crate::study::fingerprint::format_of(&rules.fingerprint)
        {
            crate::study::fingerprint::check_format(found, part.display())?;
        }
        if found.as_deref() != Some(rules.fingerprint.as_str()) {
            return Err(refuse(
                &part,
                match found {
                    Some(_) => "it was written by another study (or by this study before it \
                                was edited)"
                        .into(),
                    None => "it carries no study fingerprint".into(),
                },
            ));
        }
        let columns = results::part_columns(&part)?;
        if columns != rules.columns {
            let name = |c: &(String, polars::prelude::DataType)| c.0.clone();
            let unexpected: Vec<String> = columns
                .iter()
                .filter(|c| !rules.columns.iter().any(|e| e.0 == c.0))
                .map(name)
                .collect();
            let missing: Vec<String> = rules
                .columns
                .iter()
                .filter(|e| !columns.iter().any(|c| c.0 == e.0))
                .map(name)
                .collect();
            let why = if !unexpected.is_empty() {
                format!(
                    "it has columns its study does not write ({})",
                    unexpected.join(", ")
                )
            } else if !missing.is_empty() {
                format!("it lacks columns of its study ({})", missing.join(", "))
            } else {
                "its columns are not in the order or of the types its study writes".into()
            };
            return Err(refuse(&part, format!("a damaged part: {why}")));
        }
        if let Some((chunk_size, n_runs)) = rules.chunks {
            let c = results::parse_part_name(name).unwrap_or(u64::MAX);
            let start = c.saturating_mul(chunk_size).min(n_runs);
            let end = c.saturating_add(1).saturating_mul(chunk_size).min(n_runs);
            if start == end {
                return Err(refuse(
                    &part,
                    format!(
                        "the study has {} parts, and this is not one of them",
                        n_runs.div_ceil(chunk_size.max(1))
                    ),
                ));
            }
            let runs = results::part_runs(&part)?;
            if !runs.iter().copied().eq(start..end) {
                return Err(refuse(
                    &part,
                    format!(
                        "a damaged or copied part: it should hold runs {start} to {} in order, \
                         and holds {} row(s){}",
                        end - 1,
                        runs.len(),
                        match (runs.first(), runs.last()) {
                            (Some(a), Some(b)) => format!(" of runs {a} to {b}"),
                            _ => String::new(),
                        }
                    ),
                ));
            }
        }
    }
    Ok(())
}
