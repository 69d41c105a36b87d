//! An output directory that holds the files of exactly one complete run,
//! or of none.
//!
//! A run writes into a staging directory beside `--out`
//! (`.NAME.wingbeat-RUN.tmp`, on the same file system) and nothing in
//! `--out` changes until [`Staged::commit`]. The commit then
//!
//! - writes `wingbeat-manifest.json` into the staging directory: the run
//!   id, the command and every file with its size and SHA-256;
//! - when `--out` holds nothing but the previous run's files (those its
//!   manifest names), swaps the two directories in one atomic step
//!   (`renameat2(RENAME_EXCHANGE)` on Linux) and deletes the old one;
//! - otherwise (files wingbeat did not write are there, or the platform
//!   cannot swap directories) moves each new file into place by rename,
//!   removes the files the previous manifest names that this run did not
//!   write, and renames the manifest into place last.
//!
//! When the directory beside `--out` cannot be written to (`--out .` in a
//! read-only parent), the staging directory is made inside `--out`
//! (`..wingbeat-RUN.tmp`) and the commit goes file by file.
//!
//! While a run holds `--out`, it holds an advisory lock on it; a second run
//! into the same directory is refused at once. A run that fails or is
//! interrupted before its commit leaves `--out` as it was; its staging
//! directory is removed on the way out, or by the next run into the same
//! `--out` if the process was killed.

mod manifest;

use std::fs::File;
use std::path::{Path, PathBuf};

pub use manifest::{Manifest, ManifestFile, MANIFEST};

use crate::error::FormatError;

/// A run's outputs while they are being written: see the module docs.
#[derive(Debug)]
pub struct Staged {
    /// The directory the user named (`--out`), resolved if it is a link.
    out: PathBuf,
    /// Where this run writes.
    staging: PathBuf,
    /// Holds the advisory lock on `out` until the run ends.
    _lock: File,
    run_id: String,
    command: String,
    committed: bool,
    /// `out` did not exist before this run: an uncommitted run removes it.
    created: bool,
    /// Where a resumable command keeps its journal (see [`Staged::journal`]).
    journal: PathBuf,
}

/// How a commit put the new files in place.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CommitKind {
    /// The whole directory was swapped in one step.
    Swapped,
    /// Files were moved in one by one, the manifest last (`--out` holds
    /// files wingbeat did not write, or directories cannot be swapped here).
    FileByFile,
}

impl Staged {
    /// Takes `out` for one run of `command`: creates it if it does not
    /// exist, locks it, removes what killed runs left beside it, and makes
    /// the staging directory this run writes into.
    pub fn begin(out: &Path, command: &str) -> Result<Staged, FormatError> {
        Staged::begin_at(out, command, true)
    }

    /// [`Staged::begin`], staging beside `out` when `beside` and it can,
    /// else inside it.
    fn begin_at(out: &Path, command: &str, beside: bool) -> Result<Staged, FormatError> {
        let created = !out.exists();
        let out = resolve(out)?;
        let lock = lock(&out)?;
        let parent = out.parent().unwrap_or(Path::new(".")).to_path_buf();
        let name = out
            .file_name()
            .ok_or_else(|| FormatError::content(&out, "--out needs a directory name"))?
            .to_string_lossy()
            .into_owned();
        remove_stale(&parent, &name);
        remove_stale(&out, "");
        let run_id = run_id();
        // Beside `out`, so that the two can be swapped; inside it when its
        // parent cannot be written to (`--out .` in a read-only parent),
        // and then the commit goes file by file.
        let next_to = parent.join(format!(".{name}.wingbeat-{run_id}.tmp"));
        let inside = out.join(format!("..wingbeat-{run_id}.tmp"));
        let made = if beside {
            std::fs::create_dir(&next_to)
        } else {
            Err(std::io::ErrorKind::PermissionDenied.into())
        };
        let journal_beside = parent.join(format!(".{name}.wingbeat-{command}.journal"));
        let journal_inside = out.join(format!("..wingbeat-{command}.journal"));
        let (staging, journal) = match made {
            Ok(()) => (next_to, journal_beside),
            Err(_) => match std::fs::create_dir(&inside) {
                Ok(()) => (inside, journal_inside),
                Err(e) => {
                    return Err(FormatError::content(
                        &out,
                        format!(
                            "cannot make a staging directory beside it or in it: {}",
                            crate::error::io_words(&e)
                        ),
                    ))
                }
            },
        };
        Ok(Staged {
            out,
            staging,
            _lock: lock,
            run_id,
            command: command.to_string(),
            committed: false,
            created,
            journal,
        })
    }

    /// The directory to write this run's files into.
    pub fn dir(&self) -> &Path {
        &self.staging
    }

    /// Where a command that can be resumed (`sweep`) keeps what it has
    /// done so far: a directory beside `out` (`.NAME.wingbeat-COMMAND.journal`,
    /// or inside it when the staging directory is), which outlives a killed
    /// run, unlike the staging directory. Nothing here creates or removes
    /// it; the command does, while it holds the lock on `out`.
    pub fn journal(&self) -> &Path {
        &self.journal
    }

    /// The output directory (resolved if `--out` was a link).
    pub fn out(&self) -> &Path {
        &self.out
    }

    /// Where `path` (under [`Staged::dir`]) will be once committed, spelled
    /// from `out`: the output directory as the user gave it, or
    /// [`Staged::out`]. Other paths are returned as they are.
    pub fn shown(&self, path: &Path, out: &Path) -> PathBuf {
        match path.strip_prefix(&self.staging) {
            Ok(rel) if rel.as_os_str().is_empty() => out.to_path_buf(),
            Ok(rel) => out.join(rel),
            Err(_) => path.to_path_buf(),
        }
    }

    /// Puts the staged files in place of the previous run's; returns the
    /// manifest and how it was done.
    pub fn commit(mut self) -> Result<(Manifest, CommitKind), FormatError> {
        let manifest = Manifest::of_dir(&self.staging, &self.run_id, &self.command)?;
        manifest.write(&self.staging.join(MANIFEST))?;
        let previous = Manifest::read(&self.out.join(MANIFEST));
        let inside = self.staging.parent() == Some(self.out.as_path());
        let kind = if !inside && only_previous_outputs(&self.out, previous.as_ref())? {
            swap(&self.staging, &self.out)
        } else {
            None
        };
        let kind = match kind {
            Some(old) => {
                // The old tree is now at the staging path. Anything in it that
                // appeared after the check above is not ours: it goes back.
                restore_foreign(&old, &self.out, previous.as_ref());
                let _ = std::fs::remove_dir_all(&old);
                CommitKind::Swapped
            }
            None => {
                file_by_file(&self.staging, &self.out, &manifest, previous.as_ref())?;
                let _ = std::fs::remove_dir_all(&self.staging);
                CommitKind::FileByFile
            }
        };
        self.committed = true;
        Ok((manifest, kind))
    }
}

impl Drop for Staged {
    /// An uncommitted run (an error half way) leaves `out` as it was.
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.staging);
            if self.created {
                // Only if still empty: nothing of anyone's is removed.
                let _ = std::fs::remove_dir(&self.out);
            }
        }
    }
}

/// `out` as a directory path: made if missing, followed if a link; a file
/// is refused in words.
fn resolve(out: &Path) -> Result<PathBuf, FormatError> {
    match std::fs::metadata(out) {
        Ok(m) if m.is_dir() => {}
        Ok(_) => return Err(FormatError::content(
            out,
            "--out names a file that is not a directory; give a directory (it is made if missing)",
        )),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            if std::fs::symlink_metadata(out).is_ok() {
                return Err(FormatError::content(
                    out,
                    "--out is a link to something that does not exist",
                ));
            }
            std::fs::create_dir_all(out).map_err(|e| FormatError::io(out, e))?;
        }
        Err(e) => return Err(FormatError::io(out, e)),
    }
    std::fs::canonicalize(out).map_err(|e| FormatError::io(out, e))
}

/// The advisory lock on the directory `out` (the directory itself on Unix;
/// a lock file in it elsewhere). Checks after locking that `out` is still
/// the directory locked: a run that swapped it in the meantime leaves a new
/// one, which is locked instead.
fn lock(out: &Path) -> Result<File, FormatError> {
    for _ in 0..16 {
        let file = lock_handle(out)?;
        match file.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                return Err(FormatError::content(
                    out,
                    "another wingbeat run is writing into this directory; wait for it to finish or give another --out",
                ))
            }
            Err(std::fs::TryLockError::Error(e)) => return Err(FormatError::io(out, e)),
        }
        if still_same(&file, out) {
            return Ok(file);
        }
    }
    Err(FormatError::content(
        out,
        "the directory keeps being replaced by other runs; give another --out",
    ))
}

#[cfg(unix)]
fn lock_handle(out: &Path) -> Result<File, FormatError> {
    File::open(out).map_err(|e| FormatError::io(out, e))
}

#[cfg(not(unix))]
fn lock_handle(out: &Path) -> Result<File, FormatError> {
    let p = out.join(".wingbeat.lock");
    std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&p)
        .map_err(|e| FormatError::io(&p, e))
}

#[cfg(unix)]
fn still_same(file: &File, out: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), std::fs::metadata(out)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn still_same(_: &File, _: &Path) -> bool {
    true
}

/// Removes the staging and swapped-out directories of killed runs into
/// the same `out` (`.NAME.wingbeat-*.tmp` beside it; with `name` empty,
/// `..wingbeat-*.tmp` inside it): the lock is ours, so no live run owns
/// them.
fn remove_stale(parent: &Path, name: &str) {
    let prefix = format!(".{name}.wingbeat-");
    let Ok(entries) = std::fs::read_dir(parent) else {
        return;
    };
    for e in entries.flatten() {
        let file_name = e.file_name();
        let n = file_name.to_string_lossy();
        if n.starts_with(&prefix) && n.ends_with(".tmp") {
            let _ = std::fs::remove_dir_all(e.path());
        }
    }
}

/// A run id unique on this machine: the start time and the process.
fn run_id() -> String {
    let t = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap_or_default();
    format!(
        "{}-{:09}-{}",
        t.as_secs(),
        t.subsec_nanos(),
        std::process::id()
    )
}

/// Every entry of `dir`, recursively, as paths relative to it: files and
/// links, then directories.
fn walk(dir: &Path) -> std::io::Result<(Vec<PathBuf>, Vec<PathBuf>)> {
    let mut files = Vec::new();
    let mut dirs = Vec::new();
    let mut todo = vec![PathBuf::new()];
    while let Some(rel) = todo.pop() {
        for e in std::fs::read_dir(dir.join(&rel))? {
            let e = e?;
            let r = rel.join(e.file_name());
            if e.file_type()?.is_dir() {
                dirs.push(r.clone());
                todo.push(r);
            } else {
                files.push(r);
            }
        }
    }
    files.sort();
    dirs.sort();
    Ok((files, dirs))
}

/// Whether `out` holds nothing but the files `previous` names (and its
/// manifest, and directories of them): then it may be swapped whole.
fn only_previous_outputs(out: &Path, previous: Option<&Manifest>) -> Result<bool, FormatError> {
    let (files, _) = walk(out).map_err(|e| FormatError::io(out, e))?;
    Ok(files
        .iter()
        .all(|f| f == Path::new(MANIFEST) || previous.is_some_and(|m| m.names(f))))
}

/// Swaps `staging` and `out`; returns where the old tree now is, or `None`
/// if this platform or file system cannot.
#[cfg(target_os = "linux")]
fn swap(staging: &Path, out: &Path) -> Option<PathBuf> {
    use rustix::fs::{renameat_with, RenameFlags, CWD};
    if let Ok(m) = std::fs::metadata(out) {
        let _ = std::fs::set_permissions(staging, m.permissions());
    }
    renameat_with(CWD, staging, CWD, out, RenameFlags::EXCHANGE)
        .ok()
        .map(|()| staging.to_path_buf())
}

#[cfg(not(target_os = "linux"))]
fn swap(_: &Path, _: &Path) -> Option<PathBuf> {
    None
}

/// Moves back into `out` what is in the swapped-out tree `old` and is not
/// the previous run's.
fn restore_foreign(old: &Path, out: &Path, previous: Option<&Manifest>) {
    let Ok((files, _)) = walk(old) else {
        return;
    };
    for f in files {
        if f == Path::new(MANIFEST) || previous.is_some_and(|m| m.names(&f)) {
            continue;
        }
        let to = out.join(&f);
        if let Some(p) = to.parent() {
            let _ = std::fs::create_dir_all(p);
        }
        let _ = std::fs::rename(old.join(&f), to);
    }
}

/// The commit when the directory cannot be swapped: see the module docs.
fn file_by_file(
    staging: &Path,
    out: &Path,
    manifest: &Manifest,
    previous: Option<&Manifest>,
) -> Result<(), FormatError> {
    for f in &manifest.files {
        let rel = Path::new(&f.path);
        let to = out.join(rel);
        make_parents(out, rel)?;
        std::fs::rename(staging.join(rel), &to).map_err(|e| FormatError::io(&to, e))?;
    }
    if let Some(old) = previous {
        for f in &old.files {
            let rel = Path::new(&f.path);
            if manifest.names(rel) {
                continue;
            }
            let p = out.join(rel);
            if std::fs::symlink_metadata(&p).is_ok_and(|m| !m.is_dir()) {
                let _ = std::fs::remove_file(&p);
            }
            // Directories the old run made and nothing else fills.
            let mut dir = rel.parent();
            while let Some(d) = dir.filter(|d| !d.as_os_str().is_empty()) {
                if std::fs::remove_dir(out.join(d)).is_err() {
                    break;
                }
                dir = d.parent();
            }
        }
    }
    let m = out.join(MANIFEST);
    std::fs::rename(staging.join(MANIFEST), &m).map_err(|e| FormatError::io(&m, e))
}

/// Makes the directories of `rel` under `out`; a link or a file where a
/// directory must be is replaced, not followed.
fn make_parents(out: &Path, rel: &Path) -> Result<(), FormatError> {
    let mut at = out.to_path_buf();
    let Some(parent) = rel.parent() else {
        return Ok(());
    };
    for part in parent.components() {
        at.push(part);
        match std::fs::symlink_metadata(&at) {
            Ok(m) if m.is_dir() => continue,
            Ok(_) => std::fs::remove_file(&at).map_err(|e| FormatError::io(&at, e))?,
            Err(_) => {}
        }
        std::fs::create_dir(&at).map_err(|e| FormatError::io(&at, e))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests;
