//! The `--out` directory of a command: written through a staging
//! directory and put in place whole at the end
//! ([`wingbeat_formats::output`]). Ctrl-C during a run removes the staging
//! directory and leaves `--out` as it was.

use std::path::{Path, PathBuf};
use std::sync::Mutex;

use anyhow::Result;
use wingbeat_formats::output::Staged;

use crate::args::OutputArgs;

/// The staging directory of the run in progress, for the Ctrl-C handler.
static STAGING: Mutex<Option<PathBuf>> = Mutex::new(None);

/// The exit code of a run stopped by Ctrl-C (128 + SIGINT).
const EXIT_INTERRUPTED: i32 = 130;

/// A command's output flags and the directory its files go into until
/// the commit. Derefs to the flags.
pub struct Output<'a> {
    args: &'a OutputArgs,
    staged: Staged,
}

impl<'a> Output<'a> {
    /// Takes `--out` for `command` (`run`, `analyze`, `markers`).
    pub fn begin(args: &'a OutputArgs, command: &str) -> Result<Output<'a>> {
        let staged = Staged::begin(&args.out, command)?;
        *STAGING.lock().unwrap_or_else(|e| e.into_inner()) = Some(staged.dir().to_path_buf());
        on_interrupt();
        Ok(Output { args, staged })
    }

    /// Where this run's files are written.
    pub fn dir(&self) -> &Path {
        self.staged.dir()
    }

    /// Where a resumable command keeps its journal (`Staged::journal`).
    pub fn journal(&self) -> &Path {
        self.staged.journal()
    }

    /// A path under [`Output::dir`] as it will be after the commit, spelled
    /// from `--out` as the user gave it.
    pub fn shown(&self, p: &Path) -> PathBuf {
        self.staged.shown(p, &self.args.out)
    }

    /// Puts the run's files in place.
    /// From here an interrupt no longer removes the staging directory: the
    /// commit finishes or, if the process is killed, the next run into
    /// `--out` clears what is left.
    pub fn commit(self) -> Result<()> {
        STAGING.lock().unwrap_or_else(|e| e.into_inner()).take();
        self.staged.commit()?;
        Ok(())
    }
}

impl std::ops::Deref for Output<'_> {
    type Target = OutputArgs;
    fn deref(&self) -> &OutputArgs {
        self.args
    }
}

/// Ctrl-C (and SIGTERM): the staging directory goes, `--out` stays as it was.
fn on_interrupt() {
    static SET: std::sync::Once = std::sync::Once::new();
    SET.call_once(|| {
        let _ = ctrlc::set_handler(|| {
            if let Some(p) = STAGING.lock().unwrap_or_else(|e| e.into_inner()).take() {
                let _ = std::fs::remove_dir_all(p);
            }
            eprintln!("\ninterrupted: the output directory is as it was before this run");
            std::process::exit(EXIT_INTERRUPTED);
        });
    });
}
