//! `analyze --stream`: a point cache read from its file frame by frame gives
//! the files it gives held in memory, byte for byte.

use std::path::Path;

use wingbeat_core::synthetic::FlappingWing;

mod common;
use common::{stderr, wingbeat};

/// A base OBJ of `mesh`'s first frame whose faces are in two groups, `front`
/// (the first half) and `back`.
fn base_with_groups(path: &Path, mesh: &wingbeat_core::AnimatedMesh) {
    let mut s = String::new();
    for p in mesh.positions(0) {
        s += &format!("v {:.17e} {:.17e} {:.17e}\n", p.x, p.y, p.z);
    }
    let n = mesh.topology.face_count();
    for (f, face) in mesh.topology.faces().enumerate() {
        if f == 0 {
            s += "g front\n";
        } else if f == n / 2 {
            s += "g back\n";
        }
        let ids: Vec<String> = face.iter().map(|v| (v + 1).to_string()).collect();
        s += &format!("f {}\n", ids.join(" "));
    }
    std::fs::write(path, s).unwrap();
}

/// `wingbeat analyze` with `args`, into `out`; its JSON summary.
fn analyze(out: &Path, args: &[&str]) -> serde_json::Value {
    let mut v = vec![
        "analyze",
        "--flight-velocity",
        "4.36,0,0",
        "--mass",
        "0.1",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ];
    v.extend_from_slice(args);
    let o = wingbeat(&v);
    assert!(o.status.success(), "{}", stderr(&o));
    serde_json::from_slice(&o.stdout).unwrap()
}

const STREAMED: &str = "read from the file as the solver needed them";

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
        let (held, streamed) = (tmp.path().join(name), tmp.path().join(format!("{name}_s")));
        let mut a = analyze(&held, &args);
        let mut s = analyze(&streamed, &[&args[..], &["--stream"]].concat());
        let (na, ns) = (a["assumptions"].to_string(), s["assumptions"].to_string());
        assert!(!na.contains(STREAMED), "{name}: {na}");
        assert!(
            ns.contains(STREAMED) && ns.contains("--stream"),
            "{name}: {ns}"
        );
        assert_eq!(
            na.contains("Only the face groups front"),
            name == "pc2_front"
        );
        assert_eq!(
            ns.contains("Only the face groups front"),
            name == "pc2_front"
        );
        a.as_object_mut().unwrap().remove("assumptions");
        s.as_object_mut().unwrap().remove("assumptions");
        assert_eq!(a, s, "{name}: the summaries");
        let file = |dir: &Path, f: &str| std::fs::read(dir.join(f)).unwrap();
        assert_eq!(
            file(&held, "forces.csv"),
            file(&streamed, "forces.csv"),
            "{name}"
        );
        if !args.contains(&"--no-plots") {
            // The wing's drawings come from frames read from the file too.
            assert_eq!(
                file(&held, "plots/snapshots.png"),
                file(&streamed, "plots/snapshots.png"),
                "{name}"
            );
        }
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
    let r = wingbeat(&[
        "analyze",
        frames.to_str().unwrap(),
        "--fps",
        "500",
        "--out",
        o,
        "--stream",
    ]);
    assert!(!r.status.success());
    assert!(
        stderr(&r).contains("--stream reads a point cache (.pc2 or .mdd)"),
        "{}",
        stderr(&r)
    );
}
