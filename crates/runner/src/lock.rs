//! One writer per results directory: operating-system file locks held for a writer's
//! lifetime.
//!
//! A whole-study writer (`slosh run` without `--shard`, `slosh merge`) holds
//! `DIR/.slosh.lock` exclusively. Shards of one study may share a directory but never a part,
//! so a shard writer holds `.slosh.lock` shared and its own `.slosh-shard-K-of-N.lock`
//! exclusively, and refuses while a writer with another split `N` holds its lock (their
//! chunks would overlap). Registration happens under `.slosh-register.lock`, held for the few
//! milliseconds it takes, so that two writers started at the same instant cannot both pass.
//!
//! The locks are the kernel's (`flock` on Unix, `LockFileEx` on Windows, through
//! `std::fs::File::lock`): they are released when the process ends, however it ends, so a
//! killed writer never leaves a stale lock behind. Each lock file names its holder (process,
//! host, command), which the message to a refused writer quotes.
//!
//! A writer also locks the results folder itself (exclusive or shared, as `.slosh.lock`):
//! deleting `.slosh.lock` under a running writer lets no second writer in. A lock file is
//! opened without following a link (`O_NOFOLLOW`) and must be a regular file: one planted as
//! a link to another file, or a folder in its place, is refused (exit code 2), so nothing is
//! ever written through it.

use crate::error::UsageError;
use crate::shard::Shard;
use anyhow::{Context, Result};
use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

/// The whole-directory lock.
pub const DIR_LOCK: &str = ".slosh.lock";
/// Held while a writer registers.
const REGISTER_LOCK: &str = ".slosh-register.lock";

/// Who writes into a results directory.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Writer {
    /// Every part and the summary: an unsharded run, or a merge.
    Whole,
    /// One shard's parts.
    Shard(Shard),
}

/// The locks of one writer; released when dropped or when the process ends.
#[derive(Debug)]
pub struct WriterLock {
    held: Vec<File>,
    /// The results folder, locked as `.slosh.lock` is (exclusive or shared).
    _folder: Option<File>,
}

/// Whether `name` is one of the lock files (which a results directory may hold besides its
/// results).
pub fn is_lock_file(name: &str) -> bool {
    name.starts_with(".slosh") && name.ends_with(".lock")
}

fn shard_lock_name(shard: Shard) -> String {
    format!(".slosh-shard-{}-of-{}.lock", shard.index, shard.count)
}

/// The split `N` of a shard lock file's name.
fn shard_lock_count(name: &str) -> Option<u64> {
    let rest = name.strip_prefix(".slosh-shard-")?.strip_suffix(".lock")?;
    let (_, n) = rest.split_once("-of-")?;
    n.parse().ok()
}

/// Opens (or creates) a lock file: a regular file, never through a link. A lock planted as
/// a link to another file (anyone may write into a shared results folder) would otherwise
/// have this writer sign its name into that file; a folder, a pipe or a device is no lock
/// either. The file is not truncated here: only [`sign`] writes it, once it is held.
fn open_lock(path: &Path) -> Result<File> {
    let mut options = OpenOptions::new();
    options.read(true).write(true).create(true).truncate(false);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        // O_NONBLOCK: opening a pipe planted at the name must not wait for a writer.
        options.custom_flags(libc::O_NOFOLLOW | libc::O_NONBLOCK);
    }
    let not_a_lock = |what: &str| -> anyhow::Error {
        UsageError(format!(
            "the lock file {} is {what}, not a regular file: slosh neither writes through it \
             nor replaces it; remove it and try again (the next writer creates it afresh)",
            path.display()
        ))
        .into()
    };
    let kind = |meta: &std::fs::Metadata| {
        if meta.file_type().is_symlink() {
            "a symbolic link"
        } else if meta.is_dir() {
            "a folder"
        } else {
            "a device, a pipe or a socket"
        }
    };
    let file = match options.open(path) {
        Ok(file) => file,
        Err(e) => {
            return match std::fs::symlink_metadata(path) {
                Ok(meta) if !meta.is_file() => Err(not_a_lock(kind(&meta))),
                _ => Err(e).with_context(|| format!("opening the lock file {}", path.display())),
            };
        }
    };
    let meta = file
        .metadata()
        .with_context(|| format!("reading the lock file {}", path.display()))?;
    if !meta.is_file() {
        return Err(not_a_lock(kind(&meta)));
    }
    Ok(file)
}

/// The results folder itself, opened to be locked: a writer also locks the folder, which no
/// one can delete or replace the way they can `.slosh.lock` (a lock on a deleted lock file
/// keeps nobody out).
/// (Unix only: elsewhere a folder cannot be opened as a file, and only the lock files lock.)
fn open_folder(dir: &Path) -> Result<Option<File>> {
    if cfg!(unix) {
        File::open(dir)
            .map(Some)
            .with_context(|| format!("opening the results folder {}", dir.display()))
    } else {
        Ok(None)
    }
}

/// What a lock file says of its holder.
fn holder(file: &mut File) -> String {
    let mut text = String::new();
    let _ = file.rewind();
    let _ = file.read_to_string(&mut text);
    let text = text.trim();
    if text.is_empty() {
        "another slosh process".to_owned()
    } else {
        text.to_owned()
    }
}

/// Writes this process's identity into a lock it holds.
fn sign(file: &mut File, what: &str) {
    let host = std::env::var("HOSTNAME")
        .ok()
        .or_else(|| std::fs::read_to_string("/etc/hostname").ok())
        .map(|h| h.trim().to_owned())
        .filter(|h| !h.is_empty())
        .unwrap_or_else(|| "this host".to_owned());
    let line = format!("slosh {what} (process {} on {host})\n", std::process::id());
    let _ = file.set_len(0);
    let _ = file.rewind();
    let _ = file.write_all(line.as_bytes());
    let _ = file.flush();
}

fn busy(dir: &Path, what: &str, file: &mut File) -> anyhow::Error {
    UsageError(format!(
        "results directory {} is being written by {}: {what}; wait for it to finish, or choose \
         another --out",
        dir.display(),
        holder(file)
    ))
    .into()
}

impl WriterLock {
    /// Takes the locks of `writer` on `dir` (which must exist), or fails with a user error
    /// naming the writer that holds them. The lock files are created when missing, but not
    /// written: [`WriterLock::sign`] does that once the writer knows it will write.
    pub fn acquire(dir: &Path, writer: Writer) -> Result<WriterLock> {
        let register = open_lock(&dir.join(REGISTER_LOCK))?;
        register
            .lock()
            .with_context(|| format!("locking {}", dir.join(REGISTER_LOCK).display()))?;
        let mut whole = open_lock(&dir.join(DIR_LOCK))?;
        let folder = open_folder(dir)?;
        let folder_lock = match (&folder, writer) {
            (None, _) => Ok(()),
            (Some(f), Writer::Whole) => f.try_lock(),
            (Some(f), Writer::Shard(_)) => f.try_lock_shared(),
        };
        match folder_lock {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                // Also when `.slosh.lock` was removed (or replaced) under a live writer: it
                // still holds the folder.
                let what = match writer {
                    Writer::Whole => "another writer holds it",
                    Writer::Shard(_) => "a whole-study writer holds it",
                };
                let mut shown = busy(dir, what, &mut whole);
                if let Some((_, mut f)) = live_shard_locks(dir, None)?.into_iter().next() {
                    shown = busy(dir, "a shard of the study holds it", &mut f);
                }
                return Err(shown);
            }
            Err(TryLockError::Error(e)) => {
                return Err(e).with_context(|| format!("locking {}", dir.display()));
            }
        }
        let mut held = Vec::new();
        match writer {
            Writer::Whole => match whole.try_lock() {
                Ok(()) => held.push(whole),
                Err(TryLockError::WouldBlock) => {
                    // Name a shard writer if one holds the directory shared.
                    let mut shown = busy(dir, "another writer holds it", &mut whole);
                    if let Some((_, mut f)) = live_shard_locks(dir, None)?.into_iter().next() {
                        shown = busy(dir, "a shard of the study holds it", &mut f);
                    }
                    return Err(shown);
                }
                Err(TryLockError::Error(e)) => {
                    return Err(e).with_context(|| format!("locking {}", dir.display()));
                }
            },
            Writer::Shard(shard) => {
                match whole.try_lock_shared() {
                    Ok(()) => held.push(whole),
                    Err(TryLockError::WouldBlock) => {
                        return Err(busy(dir, "a whole-study writer holds it", &mut whole));
                    }
                    Err(TryLockError::Error(e)) => {
                        return Err(e).with_context(|| format!("locking {}", dir.display()));
                    }
                }
                if let Some((name, mut f)) =
                    live_shard_locks(dir, Some(shard.count))?.into_iter().next()
                {
                    return Err(busy(
                        dir,
                        &format!(
                            "it runs the study split {} ways ({name}), this writer {} ways: \
                             their parts would overlap",
                            shard_lock_count(&name).unwrap_or(0),
                            shard.count
                        ),
                        &mut f,
                    ));
                }
                let path = dir.join(shard_lock_name(shard));
                let mut own = open_lock(&path)?;
                match own.try_lock() {
                    Ok(()) => held.push(own),
                    Err(TryLockError::WouldBlock) => {
                        return Err(busy(
                            dir,
                            &format!("it runs the same shard {shard}"),
                            &mut own,
                        ));
                    }
                    Err(TryLockError::Error(e)) => {
                        return Err(e).with_context(|| format!("locking {}", path.display()));
                    }
                }
            }
        }
        drop(register);
        Ok(WriterLock {
            held,
            _folder: folder,
        })
    }

    /// Writes this writer's identity (`what`, its process and host) into the locks it holds
    /// exclusively, for the message a refused writer gets.
    pub fn sign(&mut self, writer: Writer, what: &str) {
        // A shard holds the directory lock shared: only its own shard lock is its to sign.
        let skip = usize::from(matches!(writer, Writer::Shard(_)));
        for file in self.held.iter_mut().skip(skip) {
            sign(file, what);
        }
    }
}

/// Shard lock files of `dir` that a live process holds, other than those of split `except`.
fn live_shard_locks(dir: &Path, except: Option<u64>) -> Result<Vec<(String, File)>> {
    let mut live = Vec::new();
    let entries = std::fs::read_dir(dir).with_context(|| format!("listing {}", dir.display()))?;
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let Some(count) = shard_lock_count(&name) else {
            continue;
        };
        if Some(count) == except {
            continue;
        }
        let path: PathBuf = entry.path();
        let Ok(f) = open_lock(&path) else { continue };
        match f.try_lock_shared() {
            Ok(()) => {
                let _ = f.unlock();
            }
            Err(_) => live.push((name, f)),
        }
    }
    Ok(live)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shard(index: u64, count: u64) -> Writer {
        Writer::Shard(Shard { index, count })
    }

    #[test]
    fn one_whole_writer_at_a_time_and_shards_never_share_a_part() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path();
        let mut first = WriterLock::acquire(dir, Writer::Whole).unwrap();
        first.sign(Writer::Whole, "run");
        let e = WriterLock::acquire(dir, Writer::Whole).unwrap_err();
        assert!(
            e.to_string().contains("is being written by slosh run"),
            "{e}"
        );
        assert!(WriterLock::acquire(dir, shard(1, 2)).is_err());
        drop(first);

        let mut a = WriterLock::acquire(dir, shard(1, 2)).unwrap();
        a.sign(shard(1, 2), "run --shard 1/2");
        let b = WriterLock::acquire(dir, shard(2, 2)).unwrap();
        let same = WriterLock::acquire(dir, shard(1, 2)).unwrap_err();
        assert!(same.to_string().contains("same shard 1/2"), "{same}");
        assert!(same.to_string().contains("slosh run --shard 1/2"), "{same}");
        let other = WriterLock::acquire(dir, shard(1, 3)).unwrap_err();
        assert!(other.to_string().contains("overlap"), "{other}");
        let whole = WriterLock::acquire(dir, Writer::Whole).unwrap_err();
        assert!(whole.to_string().contains("shard"), "{whole}");
        drop((a, b));
        // Released with their holders: a new split and a whole writer may start.
        drop(WriterLock::acquire(dir, shard(1, 3)).unwrap());
        drop(WriterLock::acquire(dir, Writer::Whole).unwrap());
    }

    #[test]
    fn the_folder_stays_locked_when_its_lock_file_is_removed() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path();
        let first = WriterLock::acquire(dir, Writer::Whole).unwrap();
        std::fs::remove_file(dir.join(DIR_LOCK)).unwrap();
        let e = WriterLock::acquire(dir, Writer::Whole).unwrap_err();
        assert!(e.to_string().contains("is being written by"), "{e}");
        assert!(WriterLock::acquire(dir, shard(1, 2)).is_err());
        drop(first);
        drop(WriterLock::acquire(dir, Writer::Whole).unwrap());
    }

    #[cfg(unix)]
    #[test]
    fn a_lock_file_that_is_not_a_regular_file_is_refused_and_not_written() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("res");
        std::fs::create_dir(&dir).unwrap();
        let victim = tmp.path().join("victim.txt");
        std::fs::write(&victim, "victim data").unwrap();
        std::os::unix::fs::symlink(&victim, dir.join(DIR_LOCK)).unwrap();
        let e = WriterLock::acquire(&dir, Writer::Whole).unwrap_err();
        assert!(e.is::<UsageError>(), "{e}");
        assert!(e.to_string().contains("symbolic link"), "{e}");
        assert_eq!(std::fs::read_to_string(&victim).unwrap(), "victim data");
        std::fs::remove_file(dir.join(DIR_LOCK)).unwrap();
        std::fs::create_dir(dir.join(DIR_LOCK)).unwrap();
        let e = WriterLock::acquire(&dir, Writer::Whole).unwrap_err();
        assert!(
            e.to_string().contains("a folder, not a regular file"),
            "{e}"
        );
    }

    #[test]
    fn lock_file_names_are_recognised() {
        assert!(is_lock_file(DIR_LOCK));
        assert!(is_lock_file(&shard_lock_name(Shard { index: 3, count: 8 })));
        assert_eq!(shard_lock_count(".slosh-shard-3-of-8.lock"), Some(8));
        assert!(!is_lock_file("manifest.json"));
    }
}
