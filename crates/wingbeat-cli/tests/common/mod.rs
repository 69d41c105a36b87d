//! Helpers shared by the command-line tests (each test binary uses some).
#![allow(dead_code)]

use std::path::Path;
use std::process::{Command, Output};

/// Runs the `wingbeat` binary under test with `args`.
pub fn wingbeat(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_wingbeat"))
        .args(args)
        .output()
        .expect("run wingbeat")
}

/// A run's standard error as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The JSON file at `path`.
pub fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}
