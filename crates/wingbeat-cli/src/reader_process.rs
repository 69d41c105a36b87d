//! Files read in a process of their own.
//!
//! Two third-party readers size buffers from counts in a file without
//! checking them: the `openusd` crate (0.6) on a damaged crate file
//! (`.usdc`, or one inside a `.usdz`) and the `c3dio` crate on a damaged
//! C3D header. An allocation that fails ends the process, and no guard
//! inside it can turn that into an error. So `wingbeat` reads such files
//! by running itself again with [`CHILD_ARG`], the reader's name and the
//! file: the options go to the reading process's standard input, the
//! result comes back on its standard output ([`wingbeat_formats::wire`],
//! to the bit), and a damaged file ends that process only, which is
//! reported as an error naming the file.

use std::ffi::OsString;
use std::io::{Read, Write};
use std::path::Path;
use std::process::{Command, ExitCode, Stdio};

use anyhow::{bail, Context, Result};
use wingbeat_core::AnimatedMesh;
use wingbeat_formats::usd::{self, UsdInfo, UsdOptions};
use wingbeat_formats::{input_file, wire};
use wingbeat_mocap::MarkerSet;

/// The first argument that makes `wingbeat` a reading process.
pub(crate) const CHILD_ARG: &str = "__read-in-own-process";

/// How `--max-input-mib` reaches the reading process (bytes).
const LIMIT_VAR: &str = "WINGBEAT_READER_MAX_INPUT_BYTES";

/// The reading process's exit code for a file the reader refused (its
/// message on standard error).
const REFUSED: u8 = 2;

/// The readers run in a process of their own.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Reader {
    Usd,
    C3d,
}

impl Reader {
    fn arg(self) -> &'static str {
        match self {
            Reader::Usd => "usd",
            Reader::C3d => "c3d",
        }
    }

    /// What the file is, for the message when the reader ends its process.
    fn what(self) -> &'static str {
        match self {
            Reader::Usd => "a USD stage that could be read: the USD reader (the openusd crate)",
            Reader::C3d => "a C3D file that could be read: the C3D reader (the c3dio crate)",
        }
    }
}

/// The USD stage at `path`, read in a process of its own.
pub(crate) fn read_usd(path: &Path, options: &UsdOptions) -> Result<(AnimatedMesh, UsdInfo)> {
    let out = run(Reader::Usd, path, &usd::wire::encode_options(options))?;
    usd::wire::decode_result(&out).with_context(|| garbled(path))
}

/// The C3D file at `path`, read in a process of its own.
pub(crate) fn read_c3d(path: &Path) -> Result<MarkerSet> {
    let out = run(Reader::C3d, path, &[])?;
    wire::decode_marker_set(&out).with_context(|| garbled(path))
}

fn garbled(path: &Path) -> String {
    format!(
        "{}: the process that read it answered in a form this wingbeat does not read",
        path.display()
    )
}

/// Runs `reader` on `path` in a process of its own with `input` on its
/// standard input; its standard output.
fn run(reader: Reader, path: &Path, input: &[u8]) -> Result<Vec<u8>> {
    let exe =
        std::env::current_exe().context("finding the wingbeat executable to read a file with")?;
    let mut command = Command::new(exe);
    if let Some(bytes) = input_file::limit_set() {
        command.env(LIMIT_VAR, bytes.to_string());
    }
    let mut child = command
        .arg(CHILD_ARG)
        .arg(reader.arg())
        .arg(path)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .with_context(|| format!("starting a process to read {}", path.display()))?;
    if let Some(mut stdin) = child.stdin.take() {
        // A process that has already ended has closed its input: its exit
        // status says why, below.
        let _ = stdin.write_all(input);
    }
    let out = child
        .wait_with_output()
        .with_context(|| format!("waiting for the process reading {}", path.display()))?;
    let stderr = String::from_utf8_lossy(&out.stderr);
    match out.status.code() {
        Some(0) => Ok(out.stdout),
        Some(c) if c == i32::from(REFUSED) => bail!("{}", stderr.trim_end()),
        _ => {
            let said = stderr.lines().next().unwrap_or("").trim();
            bail!(
                "{}: not {} ended the process reading it ({}{}), as it does on some damaged files",
                path.display(),
                reader.what(),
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

/// The reading process: `args` are the reader's name and the file; the
/// options are on standard input, the result goes to standard output.
pub(crate) fn child(mut args: impl Iterator<Item = OsString>) -> ExitCode {
    let reader = match args.next().as_deref().and_then(|a| a.to_str()) {
        Some("usd") => Reader::Usd,
        Some("c3d") => Reader::C3d,
        _ => {
            eprintln!("{CHILD_ARG}: give `usd` or `c3d` and a file");
            return ExitCode::from(3);
        }
    };
    let Some(path) = args.next() else {
        eprintln!("{CHILD_ARG}: no file given");
        return ExitCode::from(3);
    };
    let path = Path::new(&path);
    if let Some(bytes) = std::env::var(LIMIT_VAR).ok().and_then(|v| v.parse().ok()) {
        input_file::set_limit(Some(bytes));
    }
    let mut input = Vec::new();
    if std::io::stdin().read_to_end(&mut input).is_err() {
        return ExitCode::from(3);
    }
    let result = match reader {
        Reader::Usd => {
            let Some(options) = usd::wire::decode_options(&input) else {
                eprintln!("{CHILD_ARG}: the options on standard input could not be read");
                return ExitCode::from(3);
            };
            usd::read(path, &options).map(|(mesh, info)| usd::wire::encode_result(&mesh, &info))
        }
        Reader::C3d => {
            wingbeat_formats::marker_files::read_c3d(path).map(|s| wire::encode_marker_set(&s))
        }
    };
    match result {
        Ok(bytes) => {
            if std::io::stdout().lock().write_all(&bytes).is_err() {
                return ExitCode::from(3);
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("{e}");
            ExitCode::from(REFUSED)
        }
    }
}

/// The opener the command line reads mesh files with: USD stages in a
/// process of their own.
pub(crate) fn opener() -> wingbeat::Opener {
    wingbeat::Opener { usd: read_usd }
}
