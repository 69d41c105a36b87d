//! USD stages read in a process of their own.
//!
//! The `openusd` crate (0.6) sizes some buffers from counts in a crate file
//! (`.usdc`, or one inside a `.usdz`) without checking them, and an
//! allocation that fails ends the process: no guard inside it can turn that
//! into an error. So `wingbeat` reads a stage by running itself again with
//! [`CHILD_ARG`]: the options go to the reading process's standard input,
//! the mesh comes back on its standard output
//! ([`wingbeat_formats::usd::wire`], to the bit), and a damaged file ends
//! that process only, which is reported as an error naming the file.

use std::ffi::OsString;
use std::io::{Read, Write};
use std::path::Path;
use std::process::{Command, ExitCode, Stdio};

use anyhow::{bail, Context, Result};
use wingbeat_core::AnimatedMesh;
use wingbeat_formats::usd::{self, wire, UsdInfo, UsdOptions};

/// The first argument that makes `wingbeat` the reading process.
pub(crate) const CHILD_ARG: &str = "__read-usd-stage";

/// The reading process's exit code for a file the reader refused (its
/// message on standard error).
const REFUSED: i32 = 2;

/// Reads the stage at `path` in a process of its own.
pub(crate) fn read(path: &Path, options: &UsdOptions) -> Result<(AnimatedMesh, UsdInfo)> {
    let exe = std::env::current_exe()
        .context("finding the wingbeat executable to read a USD stage with")?;
    let mut child = Command::new(exe)
        .arg(CHILD_ARG)
        .arg(path)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .context("starting a process to read the USD stage")?;
    if let Some(mut stdin) = child.stdin.take() {
        // A process that has already ended has closed its input: its exit
        // status says why, below.
        let _ = stdin.write_all(&wire::encode_options(options));
    }
    let out = child
        .wait_with_output()
        .context("waiting for the process reading the USD stage")?;
    let stderr = String::from_utf8_lossy(&out.stderr);
    match out.status.code() {
        Some(0) => match wire::decode_result(&out.stdout) {
            Some(r) => Ok(r),
            None => bail!(
                "{}: the process that read the USD stage answered in a form this wingbeat does not read",
                path.display()
            ),
        },
        Some(REFUSED) => bail!("{}", stderr.trim_end()),
        _ => {
            let said = stderr.lines().next().unwrap_or("").trim();
            bail!(
                "{}: not a USD stage that could be read: the USD reader (the openusd crate) ended the process reading it ({}{}), as it does on some damaged crate files",
                path.display(),
                out.status,
                if said.is_empty() {
                    String::new()
                } else {
                    format!(": {said}")
                }
            )
        }
    }
}

/// The reading process: the stage named by `path`, read with the options
/// on standard input, written to standard output.
pub(crate) fn child(path: Option<OsString>) -> ExitCode {
    let Some(path) = path else {
        eprintln!("{CHILD_ARG}: no stage given");
        return ExitCode::from(3);
    };
    let mut bytes = Vec::new();
    let options = std::io::stdin()
        .read_to_end(&mut bytes)
        .ok()
        .and_then(|_| wire::decode_options(&bytes));
    let Some(options) = options else {
        eprintln!("{CHILD_ARG}: the options on standard input could not be read");
        return ExitCode::from(3);
    };
    match usd::read(Path::new(&path), &options) {
        Ok((mesh, info)) => {
            let out = wire::encode_result(&mesh, &info);
            if std::io::stdout().lock().write_all(&out).is_err() {
                return ExitCode::from(3);
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("{e}");
            ExitCode::from(REFUSED as u8)
        }
    }
}
