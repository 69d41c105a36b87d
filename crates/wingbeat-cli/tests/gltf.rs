//! `wingbeat analyze` on glTF, and `--export-glb` read back through it.

mod common;
use common::{json, wingbeat};

const EXAMPLE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/flapping_wing");

fn analyze(input: &str, out: &std::path::Path, extra: &[&str]) -> serde_json::Value {
    let mut args = vec![
        "analyze",
        input,
        "--mass",
        "0.043",
        "--flight-velocity",
        "4.36,0,0",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--no-plots",
        "--export-glb",
    ];
    args.extend_from_slice(extra);
    let o = wingbeat(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    json(&out.join("summary.json"))
}

fn term(s: &serde_json::Value, t: &str) -> f64 {
    s["terms"][t]["impulse_one_wing_n_s"][1].as_f64().unwrap()
}

#[test]
fn an_exported_glb_analyses_to_the_same_forces() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b, c) = (
        tmp.path().join("a"),
        tmp.path().join("b"),
        tmp.path().join("c"),
    );
    let sa = analyze(EXAMPLE, &a, &["--fps", "500"]);
    let glb = a.join("wing.glb");
    assert!(
        !a.join("per_face.csv").exists(),
        "the colours need no per-face file"
    );
    let bytes = std::fs::read(&glb).unwrap();
    assert_eq!(&bytes[..4], b"glTF");
    assert!(String::from_utf8_lossy(&bytes).contains("N/m^2"));
    // Read back: glTF axes and the keys' rate are the defaults. The quads
    // come back as triangles (a fan each), so read back and export again
    // to compare like with like.
    let sb = analyze(glb.to_str().unwrap(), &b, &[]);
    let sc = analyze(b.join("wing.glb").to_str().unwrap(), &c, &[]);
    assert_eq!(sa["frames"], sb["frames"]);
    assert_eq!(sb["frames"], sc["frames"]);
    // Key times are f32 in glTF: the period to single precision.
    let (ta, tb) = (
        sa["period_s"].as_f64().unwrap(),
        sb["period_s"].as_f64().unwrap(),
    );
    assert!((ta - tb).abs() < 1e-6 * ta, "{ta} vs {tb}");
    let scale = sb["impulse_one_wing_n_s"][1].as_f64().unwrap().abs();
    for i in 0..3 {
        let (x, y) = (
            sb["impulse_one_wing_n_s"][i].as_f64().unwrap(),
            sc["impulse_one_wing_n_s"][i].as_f64().unwrap(),
        );
        // Positions go through f32: forces agree to single precision.
        assert!((x - y).abs() < 1e-5 * scale, "component {i}: {x} vs {y}");
    }
    // Quads against their triangles: the translational terms hardly change;
    // the thesis's square elements (c = l = sqrt(A)) scale the added mass
    // as A^(3/2), so halving every face divides it by sqrt(2), as expected.
    for t in ["lift", "drag"] {
        let (x, y) = (term(&sa, t), term(&sb, t));
        assert!((x - y).abs() < 5e-3 * x.abs(), "{t}: {x} vs {y}");
    }
    let ratio = term(&sb, "added_mass") / term(&sa, "added_mass");
    assert!(
        (ratio - 0.5f64.sqrt()).abs() < 0.01,
        "added-mass ratio {ratio}"
    );
    let assumed = sb["assumptions"].to_string();
    assert!(
        assumed.contains("glTF animation `wingbeat`") && assumed.contains("500.000 frames/s"),
        "{assumed}"
    );
}

#[test]
fn gltf_flags_are_checked() {
    let tmp = tempfile::tempdir().unwrap();
    let a = tmp.path().join("a");
    let o = wingbeat(&[
        "analyze",
        EXAMPLE,
        "--fps",
        "500",
        "--out",
        a.to_str().unwrap(),
        "--quiet",
        "--no-plots",
        "--export-glb",
        "--color-by",
        "alpha",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let glb = a.join("wing.glb");
    assert!(String::from_utf8_lossy(&std::fs::read(&glb).unwrap()).contains("angle of attack"));
    let run = |extra: &[&str]| {
        let mut args = vec![
            "analyze",
            glb.to_str().unwrap(),
            "--out",
            a.to_str().unwrap(),
            "--quiet",
            "--no-plots",
        ];
        args.extend_from_slice(extra);
        let o = wingbeat(&args);
        assert_eq!(o.status.code(), Some(2), "{extra:?}");
        String::from_utf8(o.stderr).unwrap()
    };
    let e = run(&["--animation", "glide"]);
    assert!(
        e.contains("wing.glb")
            && e.contains("no animation named `glide`")
            && e.contains("0 (wingbeat)"),
        "{e}"
    );
    let e = run(&["--mesh-name", "tail"]);
    assert!(e.contains("no mesh or node named `tail`"), "{e}");
    let e = run(&["--dt", "0.002"]);
    assert!(e.contains("not --dt"), "{e}");
    let o = wingbeat(&[
        "analyze",
        EXAMPLE,
        "--fps",
        "500",
        "--animation",
        "x",
        "--out",
        a.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--animation chooses within a glTF file"));
    let o = wingbeat(&["analyze", EXAMPLE, "--fps", "500", "--mesh-name", "x"]);
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("--mesh-name chooses within a glTF file (.gltf or .glb) or a USD stage"),
        "{e}"
    );
}
