//! `wingbeat analyze` on the files Blender itself wrote of one flapping wing
//! (`examples/blender_bird/`, made by `scripts/blender/export_fixtures.py`),
//! with the README's commands for each format: OBJ frames, glTF, PC2 and
//! MDD must give the same forces.

use std::path::{Path, PathBuf};

use serde_json::Value;

fn example(name: &str) -> String {
    let p: PathBuf = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/blender_bird");
    p.join(name).to_str().unwrap().to_string()
}

/// The summary of `wingbeat analyze ARGS --json` with the study's flight
/// speed and mass.
fn analyze(args: &[&str], extra: &[&str]) -> Value {
    let out = tempfile::tempdir().unwrap();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_wingbeat"))
        .arg("analyze")
        .args(args)
        .args(["--flight-velocity", "4.36,0,0", "--mass", "0.043", "--json"])
        .args(extra)
        .arg("--out")
        .arg(out.path())
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap()
}

fn vector(v: &Value) -> [f64; 3] {
    [0, 1, 2].map(|i| v[i].as_f64().unwrap())
}

/// `a` and `b` agree to `rel` of `scale`, component by component.
fn agree(a: [f64; 3], b: [f64; 3], rel: f64, scale: f64, what: &str) {
    for i in 0..3 {
        assert!(
            (a[i] - b[i]).abs() <= rel * scale,
            "{what}, component {i}: {} vs {}",
            a[i],
            b[i]
        );
    }
}

fn term(s: &Value, name: &str) -> [f64; 3] {
    vector(&s["terms"][name]["impulse_one_wing_n_s"])
}

/// The README's command for the OBJ frames (the wing alone of the bird).
fn obj_args() -> Vec<String> {
    let flags = "--fps 480 --up y --forward z --groups RightWing";
    std::iter::once(example("obj"))
        .chain(flags.split(' ').map(String::from))
        .collect()
}

/// The glTF's, the wing alone.
fn glb_args() -> Vec<String> {
    vec![
        example("bird.glb"),
        "--mesh-name".into(),
        "RightWing".into(),
    ]
}

fn strs(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

fn readme_commands() -> Vec<(&'static str, Vec<String>)> {
    let base = example("wing.obj");
    vec![
        ("OBJ frames", obj_args()),
        (
            "PC2",
            vec![
                example("wing.pc2"),
                "--base".into(),
                base.clone(),
                "--fps".into(),
                "480".into(),
                "--up".into(),
                "y".into(),
                "--forward".into(),
                "z".into(),
            ],
        ),
        (
            "MDD",
            vec![
                example("wing.mdd"),
                "--base".into(),
                base.clone(),
                "--fps".into(),
                "480".into(),
            ],
        ),
        (
            "MDD with its Rest Frame",
            vec![
                example("wing_rest.mdd"),
                "--base".into(),
                base,
                "--fps".into(),
                "480".into(),
            ],
        ),
        ("glTF", glb_args()),
    ]
}

#[test]
fn every_export_of_the_blender_bird_gives_the_same_forces() {
    let runs: Vec<(&str, Value)> = readme_commands()
        .into_iter()
        .map(|(name, args)| (name, analyze(&strs(&args), &[])))
        .collect();
    let obj = &runs[0].1;
    let i_obj = vector(&obj["impulse_one_wing_n_s"]);
    // Today's value, pinned (thesis preset, square elements).
    assert!(
        (i_obj[1] - 6.0496e-3).abs() < 1e-7,
        "vertical impulse {}",
        i_obj[1]
    );
    let scale = i_obj[1].abs();
    for (name, s) in &runs {
        assert_eq!(s["frames"], 40, "{name}: frames");
        let period = s["period_s"].as_f64().unwrap();
        assert!(
            (period - 40.0 / 480.0).abs() < 1e-9,
            "{name}: period {period}"
        );
        assert_eq!(s["warnings"], serde_json::json!([]), "{name}: warnings");
        assert!(s["lift_ratio"].as_f64().unwrap() > 0.0, "{name}");
        let i = vector(&s["impulse_one_wing_n_s"]);
        if *name == "glTF" {
            // Triangles, not quads: the same translational forces to the
            // quads' non-planarity, while square elements' added mass and
            // rotational lift, which grow as A^(3/2), differ.
            for t in ["lift", "drag"] {
                let size = term(obj, t).iter().map(|c| c * c).sum::<f64>().sqrt();
                agree(term(s, t), term(obj, t), 3e-3, size, &format!("glTF {t}"));
            }
        } else {
            // 32-bit caches against six-decimal OBJ frames.
            agree(i, i_obj, 1e-4, scale, name);
        }
    }
}

#[test]
fn strip_elements_make_the_triangulated_glb_agree_with_the_quads() {
    let strip = ["--element", "strip", "--model", "thin-plate"];
    let (obj_args, glb_args) = (obj_args(), glb_args());
    let obj = analyze(&strs(&obj_args), &strip);
    let glb = analyze(&strs(&glb_args), &strip);
    let scale = vector(&obj["impulse_one_wing_n_s"])[1].abs();
    for t in ["lift", "drag", "added_mass", "rotational"] {
        agree(term(&glb, t), term(&obj, t), 1e-2, scale, t);
    }
    // Square elements do not: the triangles' unsteady terms are about
    // 1/sqrt(2) of the quads'.
    let square = |s: &Value| term(s, "added_mass")[2] + term(s, "rotational")[2];
    let thin = ["--model", "thin-plate"];
    let obj_sq = analyze(&strs(&obj_args), &thin);
    let glb_sq = analyze(&strs(&glb_args), &thin);
    let ratio = square(&glb_sq) / square(&obj_sq);
    assert!((ratio - 0.5f64.sqrt()).abs() < 0.05, "ratio {ratio}");
}

#[test]
fn an_mdd_read_at_its_own_frame_times_says_where_the_rate_came_from() {
    let s = analyze(&[&example("wing.mdd"), "--base", &example("wing.obj")], &[]);
    let period = s["period_s"].as_f64().unwrap();
    assert!((period - 40.0 / 120.0).abs() < 1e-6, "{period}");
    let notes = s["assumptions"].to_string();
    assert!(notes.contains("from its frame times"), "{notes}");
    assert!(notes.contains("give --fps"), "{notes}");
    let glb = analyze(&strs(&glb_args()), &[]);
    let notes = glb["assumptions"].to_string();
    assert!(
        notes.contains("as Blender exports a frame range"),
        "{notes}"
    );
}

#[test]
fn the_same_flap_written_by_pixars_usd_library_gives_blenders_forces() {
    // examples/usd_wing holds the same wing and joint motion, built with
    // Pixar's USD library (scripts/usd/make_fixtures.py) rather than
    // Blender: skinned, and baked by UsdSkel. Two programs' skinning, read
    // by two readers, give one answer.
    let usd = |f: &str| {
        let p: PathBuf = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/usd_wing");
        p.join(f).to_str().unwrap().to_string()
    };
    let obj = analyze(&strs(&obj_args()), &[]);
    let i_obj = vector(&obj["impulse_one_wing_n_s"]);
    for f in ["skinned.usdc", "baked.usdc"] {
        let s = analyze(&[&usd(f)], &[]);
        assert_eq!(s["frames"], 40, "{f}");
        assert_eq!(s["warnings"], serde_json::json!([]), "{f}");
        // Blender's OBJ frames have six decimals; USD's points 32 bits.
        agree(
            vector(&s["impulse_one_wing_n_s"]),
            i_obj,
            1e-4,
            i_obj[1].abs(),
            f,
        );
    }
}

#[test]
fn the_whole_bird_read_at_once_warns_of_its_closed_body() {
    // Without --mesh-name the glTF's body box is analysed with the wing.
    let s = analyze(&[&example("bird.glb")], &[]);
    let w = s["warnings"].to_string();
    assert!(
        w.contains("12 of the faces (the face groups Body/Body) form closed pieces"),
        "{w}"
    );
}
