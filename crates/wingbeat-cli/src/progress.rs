//! Progress on long runs: a bar on stderr when stderr is a terminal and
//! `--quiet`/`--json` are off; nothing otherwise.

use std::io::IsTerminal;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// A progress bar that may be hidden.
pub struct Progress(ProgressBar);

impl Progress {
    /// A bar of `len` steps, shown only on a terminal and when not `quiet`.
    pub fn new(len: u64, quiet: bool) -> Progress {
        let bar = ProgressBar::with_draw_target(
            Some(len),
            if quiet || !std::io::stderr().is_terminal() {
                ProgressDrawTarget::hidden()
            } else {
                ProgressDrawTarget::stderr()
            },
        );
        bar.set_style(
            ProgressStyle::with_template("{spinner} [{bar:30}] {pos}/{len} {msg} ({elapsed})")
                .expect("a valid template")
                .progress_chars("=> "),
        );
        // The spinner and the elapsed time move during a long step too.
        bar.enable_steady_tick(std::time::Duration::from_millis(250));
        Progress(bar)
    }

    /// A bar of `len` cases with the time left, shown only
    /// on a terminal and when not `quiet`.
    pub fn cases(len: u64, quiet: bool) -> Progress {
        let p = Progress::new(len, quiet);
        p.0.set_style(
            ProgressStyle::with_template(
                "{spinner} [{bar:30}] {pos}/{len} cases, {eta} left ({elapsed})",
            )
            .expect("a valid template")
            .progress_chars("=> "),
        );
        p
    }

    /// Starts a step.
    pub fn step(&self, msg: impl Into<String>) {
        self.0.set_message(msg.into());
    }

    /// Ends a step.
    pub fn done_step(&self) {
        self.0.inc(1);
    }

    /// Clears the bar.
    pub fn finish(&self) {
        self.0.finish_and_clear();
    }
}
