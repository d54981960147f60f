//! Every file slosh writes is written whole or not at all, by one writer: a new temporary
//! file in the same folder (hidden, named after the file and this process, so that two
//! writers of one file never share it), filled, synced, renamed over the file, and the folder
//! synced. A crash at any moment leaves the old file or the complete new one, never a part of
//! it, and a link planted at the file's name is replaced, never written through.
//!
//! ```
//! let dir = tempfile::tempdir()?;
//! let path = dir.path().join("note.txt");
//! slosh_runner::atomic::write_bytes(&path, b"whole")?;
//! assert_eq!(std::fs::read(&path)?, b"whole");
//! // A failed write leaves the file as it was, and no temporary file behind.
//! let failed = slosh_runner::atomic::replace(&path, |_| anyhow::bail!("no"));
//! assert!(failed.is_err());
//! assert_eq!(std::fs::read(&path)?, b"whole");
//! assert_eq!(std::fs::read_dir(dir.path())?.count(), 1);
//! # Ok::<(), anyhow::Error>(())
//! ```

use anyhow::Context;
use std::fs::{self, File};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The folder `path` is in (`.` for a bare file name).
pub fn parent_dir(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// The temporary file that [`replace`] fills for `path`: `.<name>.<pid>.tmp`, with `suffix`
/// after it (a figure's extension, which picks its encoder).
fn temporary(path: &Path, suffix: &str) -> anyhow::Result<PathBuf> {
    let name = path
        .file_name()
        .and_then(|n| n.to_str())
        .with_context(|| format!("{} has no UTF-8 file name", path.display()))?;
    Ok(parent_dir(path).join(format!(".{name}.{}.tmp{suffix}", std::process::id())))
}

/// Creates the temporary file `path` afresh: a leftover of a killed writer with the same
/// process id is removed first, and `create_new` never opens a file through a link planted at
/// the name (it fails on any existing name, a link included), so a write into a results
/// folder never lands outside it.
pub fn create_new(path: &Path) -> anyhow::Result<File> {
    let _ = fs::remove_file(path);
    fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(path)
        .with_context(|| format!("creating {}", path.display()))
}

/// Makes a rename inside `dir` durable.
pub fn sync_dir(dir: &Path) -> anyhow::Result<()> {
    // Directories can be opened read-only and fsynced on Unix; elsewhere this is a best
    // effort.
    match File::open(dir) {
        Ok(d) => {
            if let Err(e) = d.sync_all()
                && cfg!(unix)
            {
                return Err(e).with_context(|| format!("syncing directory {}", dir.display()));
            }
            Ok(())
        }
        Err(e) if cfg!(unix) => {
            Err(e).with_context(|| format!("opening directory {}", dir.display()))
        }
        Err(_) => Ok(()),
    }
}

/// Renames the filled temporary file `tmp` over `path` (syncing both) or, when `filled`
/// failed, removes it: `path` is then as it was.
fn commit(tmp: &Path, path: &Path, filled: anyhow::Result<()>) -> anyhow::Result<()> {
    let result = filled.and_then(|()| {
        File::open(tmp)
            .and_then(|f| f.sync_all())
            .with_context(|| format!("syncing {}", tmp.display()))?;
        fs::rename(tmp, path)
            .with_context(|| format!("renaming {} to {}", tmp.display(), path.display()))?;
        sync_dir(parent_dir(path))
    });
    if result.is_err() {
        let _ = fs::remove_file(tmp);
    }
    result
}

/// Writes `path` whole or not at all: `write` fills a new temporary file (see the module
/// docs); on an error the temporary file is removed and `path` is as it was.
pub fn replace(
    path: &Path,
    write: impl FnOnce(&mut File) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    let tmp = temporary(path, "")?;
    // A file named in a folder yet to make (`--out new/y.csv`) gets its folder, as results
    // folders and figures do; the commands check before computing that it can be made.
    let parent = parent_dir(path);
    fs::create_dir_all(parent).with_context(|| format!("creating {}", parent.display()))?;
    let filled = create_new(&tmp).and_then(|mut file| {
        write(&mut file).with_context(|| format!("writing {}", tmp.display()))
    });
    commit(&tmp, path, filled)
}

/// [`replace`] for a writer that opens its file by name (a figure's backend, which picks its
/// encoder by the extension): `write` is given the temporary file's path, which ends in
/// `path`'s extension. A folder the temporary file cannot be created in is reported by
/// `refuse`, whose error the caller chooses.
pub fn replace_by_path(
    path: &Path,
    refuse: impl FnOnce(std::io::Error) -> anyhow::Error,
    write: impl FnOnce(&Path) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    let tmp = temporary(
        path,
        &if ext.is_empty() {
            String::new()
        } else {
            format!(".{ext}")
        },
    )?;
    let _ = fs::remove_file(&tmp);
    if let Err(e) = fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&tmp)
    {
        return Err(refuse(e));
    }
    let filled = write(&tmp);
    commit(&tmp, path, filled)
}

/// Writes `bytes` to `path` ([`replace`]).
pub fn write_bytes(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    replace(path, |file| Ok(file.write_all(bytes)?))
}
