//! Every reader, given a FIFO, a device, a directory or a file over its
//! size limit where a file should be, answers at once with an error naming
//! the path, in bounded memory (each run under a 3 GB address-space limit
//! and a 20 s deadline). OBJ sequences with holes in their numbering are
//! refused, or accepted and reported with `--allow-frame-gaps`.
#![cfg(unix)]

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

mod common;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Runs wingbeat with `args` under an address-space limit; exit code and
/// standard error. Fails the test if it runs past the deadline.
fn wingbeat(args: &[&str]) -> (Option<i32>, String) {
    let mut child = Command::new("sh")
        .arg("-c")
        .arg("ulimit -v 3000000 && exec \"$0\" \"$@\"")
        .arg(env!("CARGO_BIN_EXE_wingbeat"))
        .args(args)
        .current_dir(root())
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(20);
    loop {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            panic!("wingbeat {args:?} still running after 20 s");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    let o = child.wait_with_output().unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// The four things that are not a readable file ([`make`] makes them): a
/// FIFO, a link to /dev/zero, a directory, and (under `--max-input-mib 1`)
/// a sparse file of 2 MiB; for each, the extra flags it needs and what the
/// error must say.
fn bad_inputs() -> Vec<(&'static str, Vec<&'static str>, &'static str)> {
    vec![
        ("fifo", vec![], "is a FIFO (named pipe), not a regular file"),
        ("zero", vec![], "is a device, not a regular file"),
        ("dir", vec![], "is a directory"),
        (
            "big",
            vec!["--max-input-mib", "1"],
            "is 2 MiB, more than the 1 MiB",
        ),
    ]
}

fn make(kind: &str, p: &Path) {
    let _ = std::fs::remove_file(p);
    let _ = std::fs::remove_dir_all(p);
    match kind {
        "fifo" => assert!(Command::new("mkfifo").arg(p).status().unwrap().success()),
        "zero" => std::os::unix::fs::symlink("/dev/zero", p).unwrap(),
        "dir" => std::fs::create_dir(p).unwrap(),
        "big" => std::fs::File::create(p).unwrap().set_len(2 << 20).unwrap(),
        _ => unreachable!(),
    }
}

/// For every bad input at `path`: wingbeat with `args` (where `{}` is the
/// path) fails promptly, with exit code 2, naming `named` (the bad path or
/// the file that holds it) and saying what is wrong.
fn refuses(path: &Path, args: &[&str], named: &Path) {
    let p = path.to_str().unwrap();
    for (kind, extra, says) in bad_inputs() {
        make(kind, path);
        let mut all: Vec<&str> = args
            .iter()
            .map(|a| if *a == "{}" { p } else { a })
            .collect();
        all.extend(extra);
        let (code, err) = wingbeat(&all);
        assert_eq!(code, Some(2), "{kind} for {all:?}: {err}");
        assert!(
            err.contains(named.to_str().unwrap()),
            "{kind} for {all:?} does not name it: {err}"
        );
        assert!(err.contains(says), "{kind} for {all:?}: {err}");
    }
    make("dir", path);
}

#[test]
fn scenarios_and_what_they_name() {
    let tmp = tempfile::tempdir().unwrap();
    let bad = tmp.path().join("bad.toml");
    refuses(&bad, &["run", "{}"], &bad);
    // A feather scan and a coefficient table named in a scenario.
    let text = String::from_utf8(
        Command::new(env!("CARGO_BIN_EXE_wingbeat"))
            .arg("scenario")
            .output()
            .unwrap()
            .stdout,
    )
    .unwrap();
    let out = tmp.path().join("o");
    for (file, scenario) in [
        (
            "feather.obj",
            text.replacen(
                "[[bird.feathers]]\n",
                "[[bird.feathers]]\nobj = \"feather.obj\"\n",
                1,
            ),
        ),
        (
            "table.csv",
            text.replace("coefficients = \"thesis\"", "coefficients = \"table.csv\""),
        ),
    ] {
        let named = tmp.path().join(file);
        let s = tmp.path().join(format!("{file}.toml"));
        std::fs::write(&s, scenario).unwrap();
        let args = ["run", s.to_str().unwrap(), "--out", out.to_str().unwrap()];
        refuses(&named, &args, &named);
    }
}

#[test]
fn mesh_files_of_every_kind() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("o");
    let out = out.to_str().unwrap();
    for name in ["bad.gltf", "bad.glb", "bad.usda", "bad.usdc"] {
        let p = tmp.path().join(name);
        refuses(&p, &["analyze", "{}", "--out", out], &p);
    }
    let base = root().join("examples/flapping_wing/wing_0000.obj");
    for name in ["bad.pc2", "bad.mdd"] {
        let p = tmp.path().join(name);
        refuses(
            &p,
            &[
                "analyze",
                "{}",
                "--base",
                base.to_str().unwrap(),
                "--fps",
                "100",
                "--out",
                out,
            ],
            &p,
        );
    }
    // A point cache's base OBJ.
    let cache = tmp.path().join("ok.pc2");
    // A valid header (signature, version 1, 4 points, start 0, rate 1,
    // 3 samples) and its positions: the base is read next.
    let mut bytes = b"POINTCACHE2\0".to_vec();
    bytes.extend(1i32.to_le_bytes());
    bytes.extend(4i32.to_le_bytes());
    bytes.extend(0f32.to_le_bytes());
    bytes.extend(1f32.to_le_bytes());
    bytes.extend(3i32.to_le_bytes());
    bytes.extend(vec![0u8; 3 * 4 * 12]);
    std::fs::write(&cache, bytes).unwrap();
    let p = tmp.path().join("base.obj");
    refuses(
        &p,
        &[
            "analyze",
            cache.to_str().unwrap(),
            "--base",
            "{}",
            "--fps",
            "100",
            "--out",
            out,
        ],
        &p,
    );
}

#[test]
fn a_frame_of_an_obj_sequence() {
    let tmp = tempfile::tempdir().unwrap();
    let frames = common::example_frames(tmp.path());
    let p = frames.join("wing_0020.obj");
    let out = tmp.path().join("o");
    let args = [
        "analyze",
        frames.to_str().unwrap(),
        "--fps",
        "500",
        "--out",
        out.to_str().unwrap(),
    ];
    for (kind, _, says) in bad_inputs().into_iter().filter(|(k, _, _)| *k != "dir") {
        make(kind, &p);
        let mut all = args.to_vec();
        if kind == "big" {
            all.extend(["--max-input-mib", "1"]);
        }
        let (code, err) = wingbeat(&all);
        assert_eq!(code, Some(2), "{kind}: {err}");
        assert!(
            err.contains("wing_0020.obj") && err.contains(says),
            "{kind}: {err}"
        );
    }
}

#[test]
fn marker_files() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("o");
    for name in ["bad.csv", "bad.c3d"] {
        let p = tmp.path().join(name);
        refuses(
            &p,
            &[
                "markers",
                "{}",
                "--panels",
                "A,B,C,D",
                "--out",
                out.to_str().unwrap(),
            ],
            &p,
        );
    }
    let p = tmp.path().join("config.toml");
    refuses(
        &p,
        &["markers", "--config", "{}", "--out", out.to_str().unwrap()],
        &p,
    );
}

#[test]
fn holes_in_an_obj_sequence_are_named_or_accepted_and_reported() {
    let tmp = tempfile::tempdir().unwrap();
    let frames = common::example_frames(tmp.path());
    for k in [20, 31, 32] {
        std::fs::remove_file(frames.join(format!("wing_{k:04}.obj"))).unwrap();
    }
    let out = tmp.path().join("o");
    let args = [
        "analyze",
        frames.to_str().unwrap(),
        "--fps",
        "500",
        "--out",
        out.to_str().unwrap(),
    ];
    let (code, err) = wingbeat(&args);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("3 frame(s) missing"), "{err}");
    assert!(err.contains("wing_0020.obj (frame 20)"), "{err}");
    assert!(
        err.contains("wing_0031.obj and what follows it (frames 31 to 32)"),
        "{err}"
    );
    assert!(err.contains("--allow-frame-gaps"), "{err}");
    assert!(!out.exists(), "a refused run writes nothing");
    let mut accepted = args.to_vec();
    accepted.push("--allow-frame-gaps");
    let (code, err) = wingbeat(&accepted);
    assert_eq!(code, Some(0), "{err}");
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    let s: serde_json::Value = serde_json::from_str(&summary).unwrap();
    assert_eq!(s["frames"], 39);
    let said = s["assumptions"].to_string();
    assert!(
        said.contains("3 frame(s) are missing from the OBJ sequence"),
        "{said}"
    );
    // Two files for one frame number are refused too.
    std::fs::copy(frames.join("wing_0001.obj"), frames.join("wing_1.obj")).unwrap();
    let (code, err) = wingbeat(&accepted);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("is frame 1, and so is"), "{err}");
}
