//! Input files are regular files of bounded size, checked before they are
//! read.
//!
//! Every reader opens its files here. A FIFO, a device, a socket or a
//! directory named as a file is refused by name, and so is a link to
//! nothing; a file larger than its kind's limit is refused before a byte of
//! it is read, and reading stops at the limit if the file grows meanwhile.
//! On Unix the file is opened without blocking, so that a FIFO swapped in
//! after the check cannot hang the run either.
//!
//! The limits ([`Kind::default_limit`]) are far above what a real file of
//! each kind holds; [`set_limit`] (the command line's `--max-input-mib`)
//! replaces them all for a run that needs more.

use std::fs::File;
use std::io::Read as _;
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};

use crate::error::FormatError;

const MIB: u64 = 1 << 20;
const GIB: u64 = 1 << 30;

/// What a file is read as, which sets its size limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A scenario (TOML).
    Scenario,
    /// A sweep file (TOML).
    Sweep,
    /// One frame of an OBJ sequence, a feather scan or a point cache's base.
    Obj,
    /// A coefficient table (CSV).
    Coefficients,
    /// A marker table (CSV, DLTdv) or a marker configuration.
    Markers,
    /// A C3D motion-capture file.
    C3d,
    /// A glTF file (`.gltf` JSON or `.glb`) or one of its buffers.
    Gltf,
    /// A PC2 or MDD point cache.
    PointCache,
    /// A USD stage or layer.
    Usd,
    /// A run's `wingbeat-manifest.json`, or a study file read back.
    Record,
}

impl Kind {
    /// The largest file of this kind read without `--max-input-mib` (bytes).
    #[must_use]
    pub fn default_limit(self) -> u64 {
        match self {
            Kind::Scenario | Kind::Sweep => 16 * MIB,
            Kind::Record => 256 * MIB,
            Kind::Coefficients => 64 * MIB,
            Kind::Obj => 2 * GIB,
            Kind::Markers | Kind::C3d => 2 * GIB,
            Kind::Gltf | Kind::Usd => 4 * GIB,
            Kind::PointCache => 16 * GIB,
        }
    }

    /// What the file is, in words, with its article ("an OBJ file").
    #[must_use]
    pub fn what(self) -> &'static str {
        match self {
            Kind::Scenario => "a scenario",
            Kind::Sweep => "a sweep file",
            Kind::Obj => "an OBJ file",
            Kind::Coefficients => "a coefficient table",
            Kind::Markers => "a marker file",
            Kind::C3d => "a C3D file",
            Kind::Gltf => "a glTF file",
            Kind::PointCache => "a point cache",
            Kind::Usd => "a USD file",
            Kind::Record => "a record",
        }
    }

    /// The limit in force: [`set_limit`]'s if set, else the default (bytes).
    #[must_use]
    pub fn limit(self) -> u64 {
        match LIMIT.load(Ordering::Relaxed) {
            0 => self.default_limit(),
            n => n,
        }
    }
}

/// 0: each kind's default.
static LIMIT: AtomicU64 = AtomicU64::new(0);

/// The limit [`set_limit`] set (bytes), if any.
#[must_use]
pub fn limit_set() -> Option<u64> {
    match LIMIT.load(Ordering::Relaxed) {
        0 => None,
        n => Some(n),
    }
}

/// Sets one size limit (bytes) for every kind of input in this process,
/// instead of each kind's default; `None` restores the defaults.
pub fn set_limit(bytes: Option<u64>) {
    LIMIT.store(bytes.unwrap_or(0), Ordering::Relaxed);
}

/// Checks that `path` is a regular file within `kind`'s limit without
/// opening it; returns its size in bytes.
pub fn check(path: &Path, kind: Kind) -> Result<u64, FormatError> {
    let m = std::fs::metadata(path).map_err(|e| not_found(path, e))?;
    regular(path, kind, &m)
}

/// Opens `path` for reading after the checks of [`check`], made on the
/// opened file; returns it and its size in bytes.
pub fn open(path: &Path, kind: Kind) -> Result<(File, u64), FormatError> {
    let file = open_nonblocking(path).map_err(|e| not_found(path, e))?;
    let m = file.metadata().map_err(|e| FormatError::io(path, e))?;
    let len = regular(path, kind, &m)?;
    Ok((file, len))
}

/// The whole of `path`, after the checks of [`open`], reading no more than
/// the limit.
pub fn read(path: &Path, kind: Kind) -> Result<Vec<u8>, FormatError> {
    let (file, len) = open(path, kind)?;
    let limit = kind.limit();
    let mut bytes = Vec::with_capacity(len as usize);
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| FormatError::io(path, e))?;
    if bytes.len() as u64 > limit {
        return Err(too_large(path, kind, bytes.len() as u64));
    }
    Ok(bytes)
}

/// [`read`] as UTF-8 text.
pub fn read_text(path: &Path, kind: Kind) -> Result<String, FormatError> {
    String::from_utf8(read(path, kind)?).map_err(|e| {
        FormatError::content(
            path,
            format!(
                "is not UTF-8 text (byte {} is not valid); is it {}?",
                e.utf8_error().valid_up_to(),
                kind.what()
            ),
        )
    })
}

fn regular(path: &Path, kind: Kind, m: &std::fs::Metadata) -> Result<u64, FormatError> {
    let ft = m.file_type();
    if ft.is_dir() {
        return Err(FormatError::content(
            path,
            format!("is a directory, not {}", kind.what()),
        ));
    }
    if !ft.is_file() {
        return Err(FormatError::content(
            path,
            format!(
                "is {}, not a regular file; give the path of {} on disk",
                special(&ft),
                kind.what()
            ),
        ));
    }
    if m.len() > kind.limit() {
        return Err(too_large(path, kind, m.len()));
    }
    Ok(m.len())
}

fn too_large(path: &Path, kind: Kind, len: u64) -> FormatError {
    FormatError::content(
        path,
        format!(
            "is {} MiB, more than the {} MiB wingbeat reads as {} (raise the limit with --max-input-mib)",
            len.div_ceil(MIB),
            kind.limit() / MIB,
            kind.what()
        ),
    )
}

/// A missing file, and a link to nothing, in words.
fn not_found(path: &Path, e: std::io::Error) -> FormatError {
    if e.kind() == std::io::ErrorKind::NotFound {
        if let Ok(target) = std::fs::read_link(path) {
            return FormatError::content(
                path,
                format!("is a link to {}, which does not exist", target.display()),
            );
        }
    }
    FormatError::io(path, e)
}

#[cfg(unix)]
fn special(ft: &std::fs::FileType) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    if ft.is_fifo() {
        "a FIFO (named pipe)"
    } else if ft.is_char_device() || ft.is_block_device() {
        "a device"
    } else if ft.is_socket() {
        "a socket"
    } else {
        "not a file"
    }
}

#[cfg(not(unix))]
fn special(_: &std::fs::FileType) -> &'static str {
    "not a file"
}

#[cfg(unix)]
fn open_nonblocking(path: &Path) -> std::io::Result<File> {
    use std::os::unix::fs::OpenOptionsExt;
    // O_NONBLOCK: opening a FIFO returns at once instead of waiting for a
    // writer; the file type is checked right after.
    const O_NONBLOCK: i32 = if cfg!(any(target_os = "linux", target_os = "android")) {
        0o4000
    } else {
        0x0004
    };
    std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(O_NONBLOCK)
        .open(path)
}

#[cfg(not(unix))]
fn open_nonblocking(path: &Path) -> std::io::Result<File> {
    File::open(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_directory_a_device_and_a_dangling_link_are_refused_by_name() {
        let dir = tempfile::tempdir().unwrap();
        let e = read(dir.path(), Kind::Scenario).unwrap_err().to_string();
        assert!(e.contains("is a directory, not a scenario"), "{e}");
        #[cfg(unix)]
        {
            let e = read(Path::new("/dev/zero"), Kind::Obj)
                .unwrap_err()
                .to_string();
            assert_eq!(
                e,
                "/dev/zero: is a device, not a regular file; give the path of an OBJ file on disk"
            );
            let link = dir.path().join("gone.obj");
            std::os::unix::fs::symlink(dir.path().join("nothing.obj"), &link).unwrap();
            let e = read(&link, Kind::Obj).unwrap_err().to_string();
            assert!(
                e.contains("is a link to") && e.contains("which does not exist"),
                "{e}"
            );
        }
    }

    #[test]
    fn a_file_over_its_kinds_limit_is_refused_before_reading() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("big.toml");
        // Sparse: no disk is used, and nothing of it may be read.
        File::create(&p)
            .unwrap()
            .set_len(Kind::Scenario.default_limit() + 1)
            .unwrap();
        let e = read(&p, Kind::Scenario).unwrap_err().to_string();
        assert!(e.contains("is 17 MiB, more than the 16 MiB"), "{e}");
        assert!(e.contains("--max-input-mib"), "{e}");
        std::fs::write(&p, "x = 1\n").unwrap();
        assert_eq!(read_text(&p, Kind::Scenario).unwrap(), "x = 1\n");
    }
}
