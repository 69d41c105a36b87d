//! An `--out` directory holds the files of exactly one complete run, or of
//! none: runs killed at many moments, interrupted with Ctrl-C, run twice at
//! once, and rerun with fewer outputs.
#![cfg(unix)]

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use wingbeat_formats::output::{Manifest, MANIFEST};

mod common;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// `wingbeat analyze` on the example wing into `out`, with `mass` (so that
/// runs differ in their summary) and any `extra` flags.
fn analyze(out: &Path, mass: &str, extra: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_wingbeat"));
    c.current_dir(root())
        .args(["analyze", "examples/flapping_wing", "--fps", "500", "-q"])
        .args(["--mass", mass, "--out"])
        .arg(out)
        .args(extra)
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    c
}

fn files_below(dir: &Path) -> Vec<String> {
    common::files_below(dir, MANIFEST)
        .iter()
        .map(|p| p.to_string_lossy().into_owned())
        .collect()
}

/// `out` holds one complete run: its manifest names exactly the files
/// there, each as written. Returns the manifest.
fn one_complete_run(out: &Path) -> Manifest {
    let m = Manifest::read(&out.join(MANIFEST)).expect("a manifest");
    let named: Vec<String> = m.files.iter().map(|f| f.path.clone()).collect();
    assert_eq!(named, files_below(out), "files of more than one run");
    m.verify(out).unwrap();
    m
}

/// The mass written in `out`'s summary.
fn mass_of(out: &Path) -> f64 {
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    s["mass_kg"].as_f64().unwrap()
}

/// Nothing but `out` itself is left in its parent.
fn nothing_beside(out: &Path) {
    let names: Vec<String> = std::fs::read_dir(out.parent().unwrap())
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, [out.file_name().unwrap().to_string_lossy()]);
}

fn wait(mut c: Child) -> std::process::Output {
    c.stdin.take();
    c.wait_with_output().unwrap()
}

/// Flags that make a quick run (no plots) write many files (every frame as
/// OBJ, the GLB, every face at every frame).
const MANY_FILES: &[&str] = &["--no-plots", "--per-face", "--export-mesh", "--export-glb"];

#[test]
fn a_run_killed_at_any_moment_leaves_the_old_run_or_the_new_one() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("results");
    let t0 = Instant::now();
    assert!(analyze(&out, "0.05", MANY_FILES)
        .status()
        .unwrap()
        .success());
    let full = t0.elapsed();
    let mut old = one_complete_run(&out);
    let mut old_mass = 0.05;
    assert_eq!(mass_of(&out), old_mass);
    let (mut kept, mut replaced) = (0, 0);
    // 40 kills evenly over 1.2 times a run's length: while it reads and
    // solves, while it writes, while it commits, after it has finished.
    for i in 0..40 {
        let mass = format!("0.{:03}", 100 + i);
        let mut child = analyze(&out, &mass, MANY_FILES).spawn().unwrap();
        std::thread::sleep(full.mul_f64(1.2 * f64::from(i) / 40.0));
        let _ = child.kill(); // SIGKILL: no handler runs.
        child.wait().unwrap();
        let now = one_complete_run(&out);
        if now.run_id == old.run_id {
            assert_eq!(now, old);
            assert_eq!(mass_of(&out), old_mass);
            kept += 1;
        } else {
            // The new run committed before the kill: all of it is there.
            old_mass = mass.parse::<f64>().unwrap();
            assert_eq!(mass_of(&out), old_mass);
            old = now;
            replaced += 1;
        }
    }
    eprintln!("40 kills: {kept} left the previous run, {replaced} came after the commit");
    // The next run clears what the killed ones left beside the directory.
    assert!(analyze(&out, "0.07", &[]).status().unwrap().success());
    one_complete_run(&out);
    assert_eq!(mass_of(&out), 0.07);
    nothing_beside(&out);
}

#[test]
fn ctrl_c_removes_the_staging_directory_and_keeps_the_old_run() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("results");
    assert!(analyze(&out, "0.05", &[]).status().unwrap().success());
    let old = one_complete_run(&out);
    let child = analyze(&out, "0.06", &["--per-face"]).spawn().unwrap();
    // Wait until the run has taken the directory (its staging one exists).
    let deadline = Instant::now() + Duration::from_secs(20);
    while std::fs::read_dir(tmp.path()).unwrap().count() < 2 {
        assert!(Instant::now() < deadline, "the run never started");
        std::thread::sleep(Duration::from_millis(5));
    }
    std::thread::sleep(Duration::from_millis(200));
    let sent = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let o = wait(child);
    assert_eq!(
        o.status.code(),
        Some(130),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("interrupted"));
    assert_eq!(one_complete_run(&out), old);
    nothing_beside(&out);
}

#[test]
fn a_second_run_into_a_directory_in_use_is_refused_at_once() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("results");
    let first = analyze(&out, "0.05", &["--per-face"]).spawn().unwrap();
    let deadline = Instant::now() + Duration::from_secs(20);
    while std::fs::read_dir(tmp.path()).unwrap().count() < 2 {
        assert!(Instant::now() < deadline, "the first run never started");
        std::thread::sleep(Duration::from_millis(5));
    }
    let t = Instant::now();
    let second = analyze(&out, "0.06", &[]).output().unwrap();
    assert!(
        t.elapsed() < Duration::from_secs(2),
        "refused at once, not after waiting"
    );
    assert_eq!(second.status.code(), Some(2));
    let e = String::from_utf8_lossy(&second.stderr);
    assert!(
        e.contains("another wingbeat run is writing into this directory"),
        "{e}"
    );
    assert!(e.contains("results"), "{e}");
    assert!(wait(first).status.success());
    one_complete_run(&out);
    assert_eq!(mass_of(&out), 0.05);
}

#[test]
fn a_rerun_with_fewer_outputs_leaves_none_of_the_first_runs_extra_files() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("results");
    assert!(analyze(&out, "0.05", &["--per-face", "--export-glb"])
        .status()
        .unwrap()
        .success());
    let first = files_below(&out);
    assert!(first.iter().any(|f| f == "report.html"));
    assert!(first.iter().any(|f| f == "per_face.csv"));
    assert!(first.iter().any(|f| f.starts_with("plots/")));
    // A file of the user's, which must stay.
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    assert!(analyze(&out, "0.06", &["--no-plots"])
        .status()
        .unwrap()
        .success());
    let mut second = files_below(&out);
    assert_eq!(second, ["forces.csv", "notes.txt", "summary.json"]);
    assert!(!out.join("plots").exists());
    second.retain(|f| f != "notes.txt");
    let m = Manifest::read(&out.join(MANIFEST)).unwrap();
    let named: Vec<String> = m.files.iter().map(|f| f.path.clone()).collect();
    assert_eq!(named, second);
    m.verify(&out).unwrap();
}

#[test]
fn a_linked_output_file_is_replaced_and_its_target_kept() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("results");
    std::fs::create_dir_all(&out).unwrap();
    let target = tmp.path().join("precious.csv");
    std::fs::write(&target, "precious").unwrap();
    std::os::unix::fs::symlink(&target, out.join("forces.csv")).unwrap();
    assert!(analyze(&out, "0.05", &["--no-plots"])
        .status()
        .unwrap()
        .success());
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "precious");
    assert!(!std::fs::symlink_metadata(out.join("forces.csv"))
        .unwrap()
        .file_type()
        .is_symlink());
    one_complete_run(&out);
}

#[test]
fn an_out_that_is_a_file_is_named_in_words() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("results");
    std::fs::write(&out, "a file").unwrap();
    let o = analyze(&out, "0.05", &[]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("--out names a file that is not a directory"),
        "{e}"
    );
    assert!(!e.contains("os error"), "{e}");
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "a file");
}
