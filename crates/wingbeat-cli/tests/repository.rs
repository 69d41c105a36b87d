//! The repository stands on its own: no tracked file refers to a path
//! outside it (the project's reference folder beside the clone, or an
//! absolute path of the machine it was written on), so a clone on any
//! machine finds everything its code, tests and documentation name.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Every file git tracks, or, outside a git checkout, every file below the
/// root except build output.
fn tracked_files(root: &Path) -> Vec<PathBuf> {
    let git = Command::new("git")
        .arg("-C")
        .arg(root)
        .args(["ls-files", "-z"])
        .output();
    if let Ok(out) = git {
        if out.status.success() && !out.stdout.is_empty() {
            return out
                .stdout
                .split(|&b| b == 0)
                .filter(|s| !s.is_empty())
                .map(|s| root.join(String::from_utf8_lossy(s).as_ref()))
                .collect();
        }
    }
    let mut files = Vec::new();
    let mut dirs = vec![root.to_path_buf()];
    while let Some(d) = dirs.pop() {
        for entry in std::fs::read_dir(&d).unwrap().flatten() {
            let p = entry.path();
            let name = entry.file_name();
            if name == "target" || name == ".git" || name == "node_modules" {
                continue;
            }
            if p.is_dir() {
                dirs.push(p);
            } else {
                files.push(p);
            }
        }
    }
    files
}

/// The ways a file can point outside the repository. Built from pieces so
/// that this file does not match itself.
fn outside_patterns() -> Vec<String> {
    let shared = ["sha", "red"].concat();
    let mut p = vec![format!("../{shared}")];
    for sub in ["docs", "data", "seed"] {
        p.push(format!("{shared}/{sub}"));
    }
    p.push(["/wo", "rk/"].concat());
    p
}

#[test]
fn no_tracked_file_refers_to_a_path_outside_the_repository() {
    let root = root();
    let patterns = outside_patterns();
    let mut found = Vec::new();
    let files = tracked_files(&root);
    assert!(files.len() > 100, "only {} files found", files.len());
    for f in files {
        let Ok(bytes) = std::fs::read(&f) else {
            continue;
        };
        let text = String::from_utf8_lossy(&bytes);
        for (n, line) in text.lines().enumerate() {
            for p in &patterns {
                if line.contains(p.as_str()) {
                    found.push(format!(
                        "{}:{}: `{p}`",
                        f.strip_prefix(&root).unwrap_or(&f).display(),
                        n + 1
                    ));
                }
            }
        }
    }
    assert!(
        found.is_empty(),
        "tracked files refer to paths outside the repository:\n{}",
        found.join("\n")
    );
}

#[test]
fn the_patterns_catch_a_reference_outside() {
    let line = format!("see ../{}/data/pigeon/x.csv", ["sha", "red"].concat());
    assert!(outside_patterns().iter().any(|p| line.contains(p.as_str())));
    assert!(!outside_patterns()
        .iter()
        .any(|p| "examples/pigeon/x.csv".contains(p.as_str())));
}
