//! Helpers shared by the command-line tests (each test binary uses some).
#![allow(dead_code)]

use std::path::{Path, PathBuf};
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

/// Every file below `dir`, relative to it, sorted, but those named `skip`.
pub fn files_below(dir: &Path, skip: &str) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push(p.strip_prefix(dir).unwrap().to_path_buf());
            }
        }
    }
    out.retain(|f| f != Path::new(skip));
    out.sort();
    out
}

/// A copy of the example OBJ sequence (`examples/flapping_wing`, 42 frames
/// at 500 frames/s) in `dir/frames`, to damage; its path.
pub fn example_frames(dir: &Path) -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let frames = dir.join("frames");
    std::fs::create_dir(&frames).unwrap();
    for e in std::fs::read_dir(root.join("examples/flapping_wing")).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), frames.join(e.file_name())).unwrap();
    }
    frames
}
