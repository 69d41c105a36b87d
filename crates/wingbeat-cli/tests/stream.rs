//! `analyze --stream`: a point cache or an OBJ sequence read from its files
//! frame by frame gives the files it gives held in memory, byte for byte.

use std::path::Path;

use wingbeat_core::synthetic::FlappingWing;

mod common;
use common::{stderr, wingbeat};

/// An OBJ of `positions` (a frame of `mesh`) whose faces are in two groups,
/// `front` (the first half) and `back`.
fn obj_in_halves(positions: &[wingbeat_core::DVec3], mesh: &wingbeat_core::AnimatedMesh) -> String {
    let faces: Vec<&[u32]> = mesh.topology.faces().collect();
    let n = faces.len() as u32;
    let (front, back): (Vec<u32>, Vec<u32>) = ((0..n / 2).collect(), (n / 2..n).collect());
    wingbeat_formats::obj::to_string(positions, &faces, &[("front", &front), ("back", &back)])
}

/// A base OBJ of `mesh`'s first frame, its faces in two groups.
fn base_with_groups(path: &Path, mesh: &wingbeat_core::AnimatedMesh) {
    std::fs::write(path, obj_in_halves(mesh.positions(0), mesh)).unwrap();
}

/// `wingbeat analyze` of a 0.1 kg bird with `args`, into `out`; its JSON
/// summary.
fn analyze(out: &Path, args: &[&str]) -> serde_json::Value {
    common::analyze_json(out, &[&["--mass", "0.1"], args].concat())
}

const STREAMED: &str = "read from the file as the solver needed them";

/// `analyze` with `args` held and with `--stream` (in `dir/name` and
/// `dir/name_s`): only the streamed run's assumptions say `streamed`; both
/// say they kept only `group` when one is given; the summaries are
/// otherwise equal, and forces.csv and the wing's drawings (from frames
/// read from the files too) are the same bytes.
fn held_and_streamed_agree(
    dir: &Path,
    name: &str,
    args: &[&str],
    streamed: &str,
    group: Option<&str>,
) {
    let (held_dir, streamed_dir) = (dir.join(name), dir.join(format!("{name}_s")));
    let mut a = analyze(&held_dir, args);
    let mut s = analyze(&streamed_dir, &[args, &["--stream"]].concat());
    let (na, ns) = (a["assumptions"].to_string(), s["assumptions"].to_string());
    assert!(!na.contains(streamed), "{name}: {na}");
    assert!(
        ns.contains(streamed) && ns.contains("--stream"),
        "{name}: {ns}"
    );
    let kept = group.map(|g| format!("Only the face groups {g}"));
    for notes in [&na, &ns] {
        match &kept {
            Some(k) => assert!(notes.contains(k.as_str()), "{name}: {notes}"),
            None => assert!(!notes.contains("Only the face groups"), "{name}: {notes}"),
        }
    }
    a.as_object_mut().unwrap().remove("assumptions");
    s.as_object_mut().unwrap().remove("assumptions");
    assert_eq!(a, s, "{name}: the summaries");
    let file = |dir: &Path, f: &str| std::fs::read(dir.join(f)).unwrap();
    assert_eq!(
        file(&held_dir, "forces.csv"),
        file(&streamed_dir, "forces.csv"),
        "{name}"
    );
    if !args.contains(&"--no-plots") {
        let png = "plots/snapshots.png";
        assert_eq!(file(&held_dir, png), file(&streamed_dir, png), "{name}");
    }
}

#[test]
fn a_streamed_cache_writes_the_held_caches_files_byte_for_byte() {
    let tmp = tempfile::tempdir().unwrap();
    let mesh = FlappingWing::blackbird_like(3, 6, 30)
        .unwrap()
        .to_mesh()
        .unwrap();
    let base = tmp.path().join("base.obj");
    base_with_groups(&base, &mesh);
    let pc2 = tmp.path().join("wing.pc2");
    std::fs::write(&pc2, wingbeat_formats::pc2::to_bytes(&mesh)).unwrap();
    let mdd = tmp.path().join("wing.mdd");
    // Blender's Rest Frame, which both readings must leave out.
    let to_file = |p: wingbeat_core::DVec3| wingbeat_core::DVec3::new(-p.z, -p.x, p.y);
    std::fs::write(&mdd, wingbeat_formats::mdd::to_bytes(&mesh, to_file, true)).unwrap();
    let dt = mesh.timing.dt.to_string();
    let (b, p, m) = (
        base.to_str().unwrap(),
        pc2.to_str().unwrap(),
        mdd.to_str().unwrap(),
    );
    let cases: [(&str, Vec<&str>); 4] = [
        ("pc2", vec![p, "--base", b, "--dt", &dt]),
        (
            "pc2_front",
            vec![p, "--base", b, "--dt", &dt, "--groups", "front"],
        ),
        ("mdd", vec![m, "--base", b, "--units", "cm"]),
        ("mdd_clip", vec![m, "--base", b, "--clip", "--no-plots"]),
    ];
    for (name, args) in cases {
        let group = (name == "pc2_front").then_some("front");
        held_and_streamed_agree(tmp.path(), name, &args, STREAMED, group);
    }
    // The group cut is a real cut: the front alone is not the whole wing.
    let whole = analyze(&tmp.path().join("x"), &cases_impulse_args(p, b, &dt, None));
    let front = analyze(
        &tmp.path().join("y"),
        &cases_impulse_args(p, b, &dt, Some("front")),
    );
    assert_ne!(whole["impulse_one_wing_n_s"], front["impulse_one_wing_n_s"]);
}

fn cases_impulse_args<'a>(p: &'a str, b: &'a str, dt: &'a str, g: Option<&'a str>) -> Vec<&'a str> {
    let mut v = vec![p, "--base", b, "--dt", dt, "--stream", "--no-plots"];
    if let Some(g) = g {
        v.extend(["--groups", g]);
    }
    v
}

#[test]
fn stream_refuses_outputs_that_hold_every_frame_and_meshes_that_are_not_caches() {
    let tmp = tempfile::tempdir().unwrap();
    let mesh = FlappingWing::blackbird_like(2, 3, 10)
        .unwrap()
        .to_mesh()
        .unwrap();
    let frames = tmp.path().join("frames");
    let files = wingbeat_formats::sequence::write_obj_sequence(&mesh, &frames, "w").unwrap();
    let pc2 = tmp.path().join("w.pc2");
    std::fs::write(&pc2, wingbeat_formats::pc2::to_bytes(&mesh)).unwrap();
    let out = tmp.path().join("o");
    let (p, b, o) = (
        pc2.to_str().unwrap(),
        files[0].to_str().unwrap(),
        out.to_str().unwrap(),
    );
    let common = [
        "analyze", p, "--base", b, "--fps", "500", "--out", o, "--stream",
    ];
    for extra in [["--export-glb"], ["--export-mesh"], ["--per-face"]] {
        let r = wingbeat(&[&common[..], &extra[..]].concat());
        assert!(!r.status.success());
        let e = stderr(&r);
        assert!(e.contains("need every frame in memory"), "{extra:?}: {e}");
    }
    // Without --stream, a small cache is held, so these work.
    let r = wingbeat(&[
        "analyze",
        p,
        "--base",
        b,
        "--fps",
        "500",
        "--out",
        o,
        "--export-glb",
        "--no-plots",
    ]);
    assert!(r.status.success(), "{}", stderr(&r));
    // A coordinate that is not a number, found by the solver as it reads.
    let mut bytes = std::fs::read(&pc2).unwrap();
    let at = 32 + 12 * (7 * mesh.topology.vertex_count() + 5);
    bytes[at..at + 4].copy_from_slice(&f32::NAN.to_le_bytes());
    let nan = tmp.path().join("nan.pc2");
    std::fs::write(&nan, bytes).unwrap();
    let n = nan.to_str().unwrap();
    for (flag, says) in [
        ("--stream", "frame 7, vertex 5"),
        ("--quiet", "sample 7, point 5"),
    ] {
        let r = wingbeat(&["analyze", n, "--base", b, "--fps", "500", "--out", o, flag]);
        assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
        let e = stderr(&r);
        assert!(
            e.contains("nan.pc2") && e.contains(says) && e.contains("not finite"),
            "{e}"
        );
    }
    // The glTF file the run above wrote cannot be read frame by frame.
    let glb = out.join("wing.glb");
    let r = wingbeat(&["analyze", glb.to_str().unwrap(), "--out", o, "--stream"]);
    assert!(!r.status.success());
    assert!(
        stderr(&r).contains("--stream reads a point cache (.pc2 or .mdd) or an OBJ sequence")
            && stderr(&r).contains("wing.glb is neither"),
        "{}",
        stderr(&r)
    );
    // An OBJ sequence streams, but not into outputs that hold every frame.
    let f = frames.to_str().unwrap();
    let r = wingbeat(&[
        "analyze",
        f,
        "--fps",
        "500",
        "--out",
        o,
        "--stream",
        "--per-face",
    ]);
    assert!(
        stderr(&r).contains("need every frame in memory"),
        "{}",
        stderr(&r)
    );
}

const STREAMED_OBJ: &str =
    "The OBJ sequence's frames were read from their files as the solver needed them";

#[test]
fn a_streamed_obj_sequence_writes_the_held_sequences_files_byte_for_byte() {
    let tmp = tempfile::tempdir().unwrap();
    let mesh = FlappingWing::blackbird_like(3, 6, 24)
        .unwrap()
        .to_mesh()
        .unwrap();
    // Frames in centimetres, in two groups, as a sequence.
    let frames = tmp.path().join("frames");
    std::fs::create_dir(&frames).unwrap();
    for k in 0..mesh.frame_count() {
        let cm: Vec<wingbeat_core::DVec3> = mesh.positions(k).iter().map(|p| *p * 100.0).collect();
        std::fs::write(
            frames.join(format!("wing_{k}.obj")),
            obj_in_halves(&cm, &mesh),
        )
        .unwrap();
    }
    let (f, dt) = (frames.to_str().unwrap(), mesh.timing.dt.to_string());
    let cases: [(&str, Vec<&str>); 3] = [
        ("obj", vec![f, "--dt", &dt, "--units", "cm"]),
        (
            "obj_back",
            vec![f, "--dt", &dt, "--units", "cm", "--groups", "back"],
        ),
        (
            "obj_clip",
            vec![f, "--dt", &dt, "--units", "cm", "--clip", "--no-plots"],
        ),
    ];
    for (name, args) in cases {
        let group = (name == "obj_back").then_some("back");
        held_and_streamed_agree(tmp.path(), name, &args, STREAMED_OBJ, group);
    }
    // The same wing in metres from the cache gives the same forces.
    let pc2 = tmp.path().join("wing.pc2");
    std::fs::write(&pc2, wingbeat_formats::pc2::to_bytes(&mesh)).unwrap();
    let base = frames.join("wing_0.obj");
    let c = analyze(
        &tmp.path().join("pc2"),
        &[
            pc2.to_str().unwrap(),
            "--base",
            base.to_str().unwrap(),
            "--dt",
            &dt,
            "--stream",
        ],
    );
    let o = analyze(
        &tmp.path().join("obj2"),
        &[f, "--dt", &dt, "--units", "cm", "--stream"],
    );
    let (ci, oi) = (&c["impulse_one_wing_n_s"], &o["impulse_one_wing_n_s"]);
    for i in 0..3 {
        let (x, y) = (ci[i].as_f64().unwrap(), oi[i].as_f64().unwrap());
        // The cache holds 32-bit floats; the OBJ text, 17 digits.
        assert!((x - y).abs() <= 1e-5 * y.abs().max(1e-6), "{ci} vs {oi}");
    }
}

#[test]
fn a_bad_frame_of_a_streamed_obj_sequence_is_named() {
    let tmp = tempfile::tempdir().unwrap();
    let mesh = FlappingWing::blackbird_like(2, 3, 12)
        .unwrap()
        .to_mesh()
        .unwrap();
    let frames = tmp.path().join("frames");
    let files = wingbeat_formats::sequence::write_obj_sequence(&mesh, &frames, "w").unwrap();
    let (f, o) = (frames.to_str().unwrap(), tmp.path().join("o"));
    let run = || {
        let r = wingbeat(&[
            "analyze",
            f,
            "--fps",
            "500",
            "--out",
            o.to_str().unwrap(),
            "--stream",
        ]);
        assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
        stderr(&r)
    };
    // Frame 9 loses a face, then frame 4 a vertex coordinate: the first
    // bad frame is the one reported, whichever was read first.
    let text = std::fs::read_to_string(&files[9]).unwrap();
    let last_face = text.rfind("\nf ").unwrap();
    std::fs::write(&files[9], &text[..last_face + 1]).unwrap();
    let e = run();
    assert!(
        e.contains("w_0009.obj") && e.contains("polygon list differs from the first frame"),
        "{e}"
    );
    let text = std::fs::read_to_string(&files[4]).unwrap();
    std::fs::write(&files[4], text.replacen("v ", "v nan ", 1)).unwrap();
    let e = run();
    assert!(e.contains("w_0004.obj:") && !e.contains("w_0009"), "{e}");
    // A frame that cannot be read as text is named too.
    std::fs::write(&files[2], [0xff, 0xfe, 0x00]).unwrap();
    let e = run();
    assert!(e.contains("w_0002.obj") && e.contains("UTF-8"), "{e}");
}
