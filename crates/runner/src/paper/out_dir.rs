//! The output folder of `slosh paper`: what the command may write and remove there.
//!
//! The folder is the command's when it holds the marker `.slosh-paper` (written the first
//! time the command writes into it), or when it is new or empty; a non-empty folder without
//! the marker needs `--force`. Either way, only files the command writes are ever removed: a
//! study's old results folder loses its manifest, summary, parts and lock files, and is
//! removed only once empty, so a file of the user's inside it stops the command (exit 2)
//! before anything is removed.

use crate::error::UsageError;
use crate::lock::is_lock_file;
use crate::manifest::MANIFEST_FILE;
use crate::results::{RUNS_DIR, SUMMARY_FILE};
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};

/// The marker of a folder that `slosh paper` writes.
pub const MARKER: &str = ".slosh-paper";

/// Whether `name` is a file that `slosh run` writes at the top of a results folder.
fn is_results_file(name: &str) -> bool {
    name == MANIFEST_FILE
        || name == SUMMARY_FILE
        || is_lock_file(name)
        || (name.starts_with('.') && name.ends_with(".tmp"))
}

/// Whether `name` is a file that `slosh run` writes under `runs/`.
fn is_part_file(name: &str) -> bool {
    (name.starts_with("part-") && name.ends_with(".parquet"))
        || (name.starts_with(".part-") && name.ends_with(".tmp"))
}

fn names(dir: &Path) -> Result<Vec<String>> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .with_context(|| format!("listing {}", dir.display()))?
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    Ok(names)
}

/// Checks that the command may write into `out` and replace the results of `studies` there,
/// then removes those results (only the files `slosh run` writes) and marks the folder.
/// Nothing is removed unless every study's folder passes.
pub fn claim(out: &Path, studies: &[&str], force: bool) -> Result<()> {
    if out.exists() && !out.is_dir() {
        return Err(UsageError(format!(
            "--out {}: exists and is not a folder; choose another --out",
            out.display()
        ))
        .into());
    }
    if out.is_dir() && !out.join(MARKER).exists() && !force && !names(out)?.is_empty() {
        return Err(UsageError(format!(
            "--out {}: the folder is not empty and was not written by slosh paper: pass --force \
             to write the report into it (files slosh did not write are never removed), or \
             choose another --out",
            out.display()
        ))
        .into());
    }
    let mut to_remove: Vec<PathBuf> = Vec::new();
    let mut dirs: Vec<PathBuf> = Vec::new();
    for name in studies {
        let dir = out.join(name);
        if !dir.exists() {
            continue;
        }
        let foreign = |what: String| -> anyhow::Error {
            UsageError(format!(
                "{} holds files slosh did not write ({what}): move them, or choose another --out",
                dir.display()
            ))
            .into()
        };
        if !dir.is_dir() {
            return Err(foreign(format!("{name} is a file")));
        }
        let mut others = Vec::new();
        for entry in names(&dir)? {
            if is_results_file(&entry) {
                to_remove.push(dir.join(&entry));
            } else if entry == RUNS_DIR && dir.join(RUNS_DIR).is_dir() {
                let runs = dir.join(RUNS_DIR);
                for part in names(&runs)? {
                    if is_part_file(&part) {
                        to_remove.push(runs.join(&part));
                    } else {
                        others.push(format!("{RUNS_DIR}/{part}"));
                    }
                }
                dirs.push(runs);
            } else {
                others.push(entry);
            }
        }
        if !others.is_empty() {
            return Err(foreign(others.join(", ")));
        }
        if !dir.join(MANIFEST_FILE).exists() {
            return Err(foreign("no manifest: not a results folder".into()));
        }
        dirs.push(dir);
    }
    for path in to_remove {
        std::fs::remove_file(&path).with_context(|| format!("removing {}", path.display()))?;
    }
    for dir in dirs {
        std::fs::remove_dir(&dir).with_context(|| format!("removing {}", dir.display()))?;
    }
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    crate::atomic::write_bytes(
        &out.join(MARKER),
        b"This folder is written by `slosh paper`; the command replaces only the files it \
          writes here.\n",
    )?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(path: &Path) {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, "x").unwrap();
    }

    #[test]
    fn only_the_commands_own_files_are_removed() {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("paper");
        // A foreign folder needs --force.
        write(&out.join("notes.txt"));
        assert!(claim(&out, &["a"], false).is_err());
        claim(&out, &["a"], true).unwrap();
        assert!(out.join("notes.txt").exists() && out.join(MARKER).exists());

        // An old results folder is emptied and removed...
        write(&out.join("a/manifest.json"));
        write(&out.join("a/summary.parquet"));
        write(&out.join("a/runs/part-000000.parquet"));
        claim(&out, &["a"], false).unwrap();
        assert!(!out.join("a").exists());

        // ...unless it holds a file of the user's: then nothing is removed.
        write(&out.join("a/manifest.json"));
        write(&out.join("a/runs/part-000000.parquet"));
        write(&out.join("a/runs/mine.csv"));
        let e = claim(&out, &["a"], false).unwrap_err();
        assert!(e.to_string().contains("runs/mine.csv"), "{e}");
        assert!(out.join("a/manifest.json").exists());
        assert!(out.join("a/runs/part-000000.parquet").exists());
    }
}
