//! `wingbeat-manifest.json`: what one run wrote into its output directory.

use std::io::Read as _;
use std::path::Path;

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::error::FormatError;

/// The manifest's file name, in the output directory.
pub const MANIFEST: &str = "wingbeat-manifest.json";

/// What one run wrote: written last, so that it names a complete run.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// The manifest's format version (1).
    pub manifest_version: u32,
    /// The run: its start time in seconds and nanoseconds since 1970 and
    /// its process id, `SECS-NANOS-PID`.
    pub run_id: String,
    /// The command that wrote the files (`run`, `analyze`, `markers`).
    pub command: String,
    /// The version of wingbeat that wrote them.
    pub wingbeat_version: String,
    /// Every file of the run, sorted by path.
    pub files: Vec<ManifestFile>,
}

/// One file of a run.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ManifestFile {
    /// The path relative to the output directory, `/`-separated.
    pub path: String,
    /// Its size in bytes.
    pub bytes: u64,
    /// Its SHA-256, in hex.
    pub sha256: String,
}

impl Manifest {
    /// The manifest of every file under `dir` (which must not hold one yet).
    pub fn of_dir(dir: &Path, run_id: &str, command: &str) -> Result<Manifest, FormatError> {
        let (files, _) = super::walk(dir).map_err(|e| FormatError::io(dir, e))?;
        let mut out = Vec::with_capacity(files.len());
        for rel in files {
            let p = dir.join(&rel);
            let (bytes, sha256) = hash_file(&p, true).map_err(|e| FormatError::io(&p, e))?;
            out.push(ManifestFile {
                path: slashed(&rel),
                bytes,
                sha256,
            });
        }
        out.sort_by(|a, b| a.path.cmp(&b.path));
        Ok(Manifest {
            manifest_version: 1,
            run_id: run_id.to_string(),
            command: command.to_string(),
            wingbeat_version: env!("CARGO_PKG_VERSION").to_string(),
            files: out,
        })
    }

    /// The manifest at `path`, if there is a readable one.
    pub fn read(path: &Path) -> Option<Manifest> {
        let text = crate::input_file::read_text(path, crate::input_file::Kind::Record).ok()?;
        serde_json::from_str(&text).ok()
    }

    /// Writes it to `path` (and flushes it to the disk).
    pub fn write(&self, path: &Path) -> Result<(), FormatError> {
        let text = serde_json::to_string_pretty(self).expect("a manifest serializes") + "\n";
        std::fs::write(path, text).map_err(|e| FormatError::io(path, e))?;
        std::fs::File::open(path)
            .and_then(|f| f.sync_all())
            .map_err(|e| FormatError::io(path, e))
    }

    /// Whether the run wrote the file `rel` (relative to the directory).
    pub fn names(&self, rel: &Path) -> bool {
        let s = slashed(rel);
        self.files
            .binary_search_by(|f| f.path.as_str().cmp(&s))
            .is_ok()
    }

    /// Checks that `dir` holds this run's files as written: each one there,
    /// of its size and hash. Returns the first that is not, in words.
    pub fn verify(&self, dir: &Path) -> Result<(), String> {
        for f in &self.files {
            let p = dir.join(&f.path);
            match hash_file(&p, false) {
                Ok((bytes, sha)) if bytes == f.bytes && sha == f.sha256 => {}
                Ok(_) => return Err(format!("{} differs from the run's manifest", p.display())),
                Err(e) => return Err(format!("{}: {}", p.display(), crate::io_words(&e))),
            }
        }
        Ok(())
    }
}

/// A relative path with `/` between its parts, on every platform.
fn slashed(rel: &Path) -> String {
    rel.components()
        .map(|c| c.as_os_str().to_string_lossy())
        .collect::<Vec<_>>()
        .join("/")
}

/// Size and SHA-256 of a file; with `sync`, flushes it to the disk on the way.
fn hash_file(p: &Path, sync: bool) -> std::io::Result<(u64, String)> {
    let mut f = std::fs::File::open(p)?;
    let mut h = Sha256::new();
    let mut buf = vec![0u8; 1 << 16];
    let mut bytes = 0u64;
    loop {
        let n = f.read(&mut buf)?;
        if n == 0 {
            break;
        }
        bytes += n as u64;
        h.update(&buf[..n]);
    }
    if sync {
        f.sync_all()?;
    }
    let digest = h.finalize();
    Ok((bytes, digest.iter().map(|b| format!("{b:02x}")).collect()))
}
