//! The outputs a user sees, pinned byte for byte: `wingbeat run`, `wingbeat
//! run --hover`, `analyze` on `examples/flapping_wing` and `markers` on the
//! pigeon trial. Every file each writes, and what it prints, is hashed
//! (SHA-256) and compared with the manifest in `tests/golden/NAME.sha256`;
//! the JSON summaries are kept beside it in full so that a change shows as
//! a readable diff.
//!
//! A restructuring must leave every line of the manifests as it is. A
//! change that is meant to change results (a correction of the model)
//! regenerates them with `WINGBEAT_BLESS=1 cargo test -p wingbeat-cli
//! --test golden` and says in its commit which files changed and why.
//!
//! The numbers are those of an x86-64 processor with FMA (AVX2 or
//! AVX-512, which give the same bits); the baseline x86-64 kernel rounds
//! each product and agrees only to rounding.

use std::path::{Path, PathBuf};
use std::process::Command;

mod common;

use sha2::{Digest, Sha256};
use wingbeat_formats::output::{Manifest, MANIFEST};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .unwrap()
}

fn golden_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden")
}

/// Every file below `dir` but the run's manifest (its run id differs from
/// run to run; [`check`] checks it).
fn files_below(dir: &Path) -> Vec<PathBuf> {
    common::files_below(dir, MANIFEST)
}

fn line(name: &str, bytes: &[u8]) -> String {
    let hash = Sha256::digest(bytes);
    let hex: String = hash.iter().map(|b| format!("{b:02x}")).collect();
    format!("{hex} {:>9} {name}\n", bytes.len())
}

/// Runs `wingbeat` with `args` from the repository's root, writing into
/// `target/golden/NAME`, and checks (or with WINGBEAT_BLESS=1 records) the
/// manifest of what it printed and wrote.
fn check(name: &str, args: &[&str]) {
    let root = root();
    let out_rel = format!("target/golden/{name}");
    let out = root.join(&out_rel);
    let _ = std::fs::remove_dir_all(&out);
    let mut all: Vec<&str> = args.to_vec();
    all.extend(["--out", &out_rel]);
    let o = Command::new(env!("CARGO_BIN_EXE_wingbeat"))
        .args(&all)
        .current_dir(&root)
        .env("NO_COLOR", "1")
        .output()
        .expect("run wingbeat");
    assert!(
        o.status.success(),
        "{name}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let mut manifest = line("(stdout)", &o.stdout);
    let files = files_below(&out);
    assert!(!files.is_empty(), "{name} wrote nothing");
    // The run's own manifest names exactly these files, as they are.
    let run = Manifest::read(&out.join(MANIFEST)).expect("the run wrote its manifest");
    let named: Vec<PathBuf> = run.files.iter().map(|f| PathBuf::from(&f.path)).collect();
    assert_eq!(named, files, "{name}: the manifest names other files");
    run.verify(&out).unwrap();
    assert_eq!(run.command, args[0]);
    for f in &files {
        let bytes = std::fs::read(out.join(f)).unwrap();
        manifest.push_str(&line(&f.to_string_lossy(), &bytes));
    }
    let summaries: Vec<&PathBuf> = files
        .iter()
        .filter(|f| f.extension().is_some_and(|e| e == "json"))
        .collect();
    let manifest_path = golden_dir().join(format!("{name}.sha256"));
    let kept = golden_dir().join(name);
    if std::env::var_os("WINGBEAT_BLESS").is_some() {
        std::fs::create_dir_all(golden_dir()).unwrap();
        std::fs::write(&manifest_path, &manifest).unwrap();
        let _ = std::fs::remove_dir_all(&kept);
        for f in &summaries {
            let to = kept.join(f);
            std::fs::create_dir_all(to.parent().unwrap()).unwrap();
            std::fs::copy(out.join(f), to).unwrap();
        }
        return;
    }
    let expected = std::fs::read_to_string(&manifest_path)
        .unwrap_or_else(|e| panic!("{}: {e}", manifest_path.display()));
    for f in &summaries {
        let want = std::fs::read_to_string(kept.join(f)).unwrap_or_default();
        let got = std::fs::read_to_string(out.join(f)).unwrap();
        assert!(
            want == got,
            "{name}: {} differs from tests/golden/{name}/{}",
            f.display(),
            f.display()
        );
    }
    if expected != manifest {
        let exp: Vec<&str> = expected.lines().collect();
        let got: Vec<&str> = manifest.lines().collect();
        let changed: Vec<String> = got
            .iter()
            .filter(|l| !exp.contains(l))
            .map(|l| format!("now: {l}"))
            .chain(
                exp.iter()
                    .filter(|l| !got.contains(l))
                    .map(|l| format!("was: {l}")),
            )
            .collect();
        panic!(
            "{name}: the outputs differ from tests/golden/{name}.sha256 (output in {}):\n{}",
            out.display(),
            changed.join("\n")
        );
    }
}

#[test]
fn run_writes_the_pinned_study() {
    check("run", &["run"]);
}

#[test]
fn run_hover_writes_the_pinned_hover() {
    check("hover", &["run", "--hover"]);
}

#[test]
fn analyze_writes_the_pinned_flapping_wing() {
    check(
        "analyze",
        &[
            "analyze",
            "examples/flapping_wing",
            "--fps",
            "500",
            "--flight-velocity",
            "4.36,0,0",
            "--mass",
            "0.043",
        ],
    );
}

#[test]
fn markers_writes_the_pinned_pigeon() {
    check(
        "markers",
        &[
            "markers",
            "examples/pigeon/pigeon_M15Deg_43424-43636.csv",
            "--preset",
            "pigeon",
        ],
    );
}
