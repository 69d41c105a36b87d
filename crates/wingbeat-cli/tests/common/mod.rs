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

/// `wingbeat analyze` flying at 4.36 m/s with `args` (the mesh among
/// them), into `out`, which must succeed: its JSON summary.
pub fn analyze_json(out: &Path, args: &[&str]) -> serde_json::Value {
    let o = out.to_str().unwrap();
    let head = [
        "analyze",
        "--flight-velocity",
        "4.36,0,0",
        "--json",
        "--out",
        o,
    ];
    let r = wingbeat(&[&head[..], args].concat());
    assert!(r.status.success(), "{}", stderr(&r));
    serde_json::from_slice(&r.stdout).unwrap()
}

/// The JSON file at `path`.
pub fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}
