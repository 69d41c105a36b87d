//! `wingbeat analyze` on a USD stage: the example wing written as a `.usda`
//! (y up, points time-sampled per frame; and with its time codes laid out
//! as Blender writes a frame range) analyses to the forces of its OBJ
//! frames.

use std::fmt::Write;

mod common;
use common::wingbeat;

const EXAMPLE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/flapping_wing");

fn summary(args: &[&str], out: &std::path::Path) -> serde_json::Value {
    let mut all = args.to_vec();
    let o = out.to_str().unwrap();
    all.extend_from_slice(&["--mass", "0.043", "--flight-velocity", "4.36,0,0"]);
    all.extend_from_slice(&["--out", o, "--quiet", "--no-plots"]);
    let r = wingbeat(&all);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
}

/// The example wing as USD text: wingbeat's (x, y, z) is the file's
/// (z, y, -x) for a y-up stage, so the file holds (-z, y, x), in
/// centimetres (metersPerUnit 0.01), one time code per frame at 500 per
/// second, the period ending at time code 42.
fn example_usda() -> String {
    example_stage(false)
}

/// [`example_usda`], or with `frame_range` laid out as Blender writes a
/// frame range: time codes 1 to 42, a sample at each, the last pose the
/// one before the first comes round.
fn example_stage(frame_range: bool) -> String {
    let mesh = wingbeat_formats::sequence::read_obj_sequence(
        std::path::Path::new(EXAMPLE),
        &wingbeat_formats::sequence::LoadOptions {
            scale: 1.0,
            flip_normals: false,
            axes: wingbeat_core::AxisMap::IDENTITY,
            allow_gaps: false,
            timing: wingbeat_core::Timing {
                dt: 0.002,
                periodic: true,
            },
        },
    )
    .unwrap();
    let n = mesh.frame_count();
    let mut s = String::new();
    let (first, last) = if frame_range { (1, n) } else { (0, n) };
    writeln!(s, "#usda 1.0\n(\n    startTimeCode = {first}\n    endTimeCode = {last}\n    timeCodesPerSecond = 500\n    metersPerUnit = 0.01\n    upAxis = \"Y\"\n)\n").unwrap();
    let counts: Vec<String> = mesh.topology.faces().map(|f| f.len().to_string()).collect();
    let ids: Vec<String> = mesh
        .topology
        .faces()
        .flatten()
        .map(u32::to_string)
        .collect();
    writeln!(
        s,
        "def Xform \"Bird\"\n{{\n    def Mesh \"RightWing\"\n    {{"
    )
    .unwrap();
    writeln!(
        s,
        "        int[] faceVertexCounts = [{}]",
        counts.join(", ")
    )
    .unwrap();
    writeln!(s, "        int[] faceVertexIndices = [{}]", ids.join(", ")).unwrap();
    writeln!(s, "        point3f[] points.timeSamples = {{").unwrap();
    for k in 0..n {
        let pts: Vec<String> = mesh
            .positions(k)
            .iter()
            .map(|p| format!("({:e}, {:e}, {:e})", -p.z * 100.0, p.y * 100.0, p.x * 100.0))
            .collect();
        writeln!(s, "            {}: [{}],", k + first, pts.join(", ")).unwrap();
    }
    writeln!(s, "        }}\n    }}\n}}").unwrap();
    s
}

/// The two summaries' impulses agree to the 32-bit points' precision.
fn same_impulse(a: &serde_json::Value, b: &serde_json::Value) {
    let (ia, ib) = (&a["impulse_one_wing_n_s"], &b["impulse_one_wing_n_s"]);
    for i in 0..3 {
        let (x, y) = (ia[i].as_f64().unwrap(), ib[i].as_f64().unwrap());
        assert!(
            (x - y).abs() <= 1e-5 * ia[1].as_f64().unwrap().abs(),
            "{i}: {x} vs {y}"
        );
    }
}

#[test]
fn a_stage_of_a_blender_frame_range_keeps_every_frame() {
    // Time codes 1 to 42 with a sample at each: the end is a frame of its
    // own, and the period one time code longer than the range.
    let tmp = tempfile::tempdir().unwrap();
    let usda = tmp.path().join("range.usda");
    std::fs::write(&usda, example_stage(true)).unwrap();
    let a = summary(&["analyze", EXAMPLE, "--fps", "500"], &tmp.path().join("a"));
    let b = summary(&["analyze", usda.to_str().unwrap()], &tmp.path().join("b"));
    assert_eq!(a["frames"], b["frames"]);
    assert_eq!(a["period_s"], b["period_s"]);
    same_impulse(&a, &b);
    let notes = b["assumptions"].to_string();
    assert!(
        notes.contains("as Blender exports a frame range"),
        "{notes}"
    );
}

#[test]
fn a_usd_stage_analyses_like_its_obj_frames() {
    let tmp = tempfile::tempdir().unwrap();
    let usda = tmp.path().join("wing.usda");
    std::fs::write(&usda, example_usda()).unwrap();
    let a = summary(&["analyze", EXAMPLE, "--fps", "500"], &tmp.path().join("a"));
    let b = summary(&["analyze", usda.to_str().unwrap()], &tmp.path().join("b"));
    assert_eq!(a["frames"], b["frames"]);
    // The points are 32-bit floats in USD: agreement to their precision.
    same_impulse(&a, &b);
    let (ra, rb) = (
        a["lift_ratio"].as_f64().unwrap(),
        b["lift_ratio"].as_f64().unwrap(),
    );
    assert!((ra - rb).abs() < 1e-5 * ra, "{ra} vs {rb}");
    let notes = b["assumptions"].to_string();
    assert!(
        notes.contains("USD stage: meshes /Bird/RightWing"),
        "{notes}"
    );
    assert!(
        notes.contains("0.01 m per unit (the stage's metersPerUnit)"),
        "{notes}"
    );
    // --mesh-name picks it; another name is refused with the meshes there are.
    let c = summary(
        &[
            "analyze",
            usda.to_str().unwrap(),
            "--mesh-name",
            "RightWing",
        ],
        &tmp.path().join("c"),
    );
    assert_eq!(b["impulse_one_wing_n_s"], c["impulse_one_wing_n_s"]);
    let e = refused(&["analyze", usda.to_str().unwrap(), "--mesh-name", "LeftWing"]);
    assert!(
        e.contains("wing.usda") && e.contains("/Bird/RightWing"),
        "{e}"
    );
    // --dt does not apply to a stage, which has its own time base.
    let e = refused(&["analyze", usda.to_str().unwrap(), "--dt", "0.002"]);
    assert!(e.contains("not --dt"), "{e}");
}

/// The error output of a run that must fail.
fn refused(args: &[&str]) -> String {
    let r = wingbeat(args);
    assert!(!r.status.success(), "{args:?} succeeded");
    String::from_utf8_lossy(&r.stderr).into_owned()
}

#[test]
fn serve_reads_a_stage_as_a_stage() {
    // Read by the USD reader (whose error names the file), not taken for
    // an OBJ sequence that needs --fps.
    let tmp = tempfile::tempdir().unwrap();
    let bad = tmp.path().join("empty.usda");
    std::fs::write(&bad, "#usda 1.0\ndef Xform \"root\"\n{\n}\n").unwrap();
    let e = refused(&["serve", bad.to_str().unwrap(), "--port", "0"]);
    assert!(
        e.contains("empty.usda") && e.contains("has no Mesh prims"),
        "{e}"
    );
}

/// A pitched rectangular plate (4 x 2 quads, span 0.05..0.25 m along x)
/// revolving about the vertical axis, one turn in 20 frames at 100 frames/s,
/// as a y-up stage: posed by a one-joint skeleton when `skinned`, else by an
/// Xform's rotateY. The rotation is sampled at every time code, so neither
/// needs interpolating.
fn revolving_plate(skinned: bool) -> String {
    let n = 20;
    let (nx, nc) = (4, 2);
    let (pitch_sin, pitch_cos) = 20f64.to_radians().sin_cos();
    let mut points = Vec::new();
    for j in 0..=nc {
        for i in 0..=nx {
            let x = 0.05 + 0.2 * i as f64 / nx as f64;
            let s = -0.025 + 0.05 * j as f64 / nc as f64;
            points.push(format!("({x}, {}, {})", s * pitch_sin, s * pitch_cos));
        }
    }
    let mut ids = Vec::new();
    for j in 0..nc {
        for i in 0..nx {
            let a = j * (nx + 1) + i;
            ids.extend([a, a + 1, a + nx + 2, a + nx + 1].map(|v| v.to_string()));
        }
    }
    let counts = vec!["4"; nx * nc].join(", ");
    let angle = |k: usize| -360.0 * k as f64 / n as f64;
    let mut s = format!("#usda 1.0\n(\n    startTimeCode = 0\n    endTimeCode = {n}\n    timeCodesPerSecond = 100\n    metersPerUnit = 1\n    upAxis = \"Y\"\n)\n\n");
    let mesh = |extra: &str| {
        format!(
            "    def Mesh \"Plate\"{}\n    {{\n        int[] faceVertexCounts = [{counts}]\n        int[] faceVertexIndices = [{}]\n        point3f[] points = [{}]\n{extra}    }}\n",
            if skinned { " (\n        prepend apiSchemas = [\"SkelBindingAPI\"]\n    )" } else { "" },
            ids.join(", "),
            points.join(", ")
        )
    };
    if skinned {
        let identity = "((1, 0, 0, 0), (0, 1, 0, 0), (0, 0, 1, 0), (0, 0, 0, 1))";
        let rotations: Vec<String> = (0..=n)
            .map(|k| {
                let (sn, c) = (angle(k).to_radians() / 2.0).sin_cos();
                format!("            {k}: [({c:.9}, 0, {sn:.9}, 0)],")
            })
            .collect();
        s += &format!(
            "def SkelRoot \"Bird\"\n{{\n    def Skeleton \"Skel\" (\n        prepend apiSchemas = [\"SkelBindingAPI\"]\n    )\n    {{\n        uniform token[] joints = [\"Shoulder\"]\n        uniform matrix4d[] bindTransforms = [{identity}]\n        uniform matrix4d[] restTransforms = [{identity}]\n        rel skel:animationSource = </Bird/Skel/Anim>\n\n        def SkelAnimation \"Anim\"\n        {{\n            uniform token[] joints = [\"Shoulder\"]\n            quatf[] rotations.timeSamples = {{\n{}\n            }}\n        }}\n    }}\n\n",
            rotations.join("\n")
        );
        s += &mesh("        int[] primvars:skel:jointIndices = [0] (\n            elementSize = 1\n            interpolation = \"constant\"\n        )\n        float[] primvars:skel:jointWeights = [1] (\n            elementSize = 1\n            interpolation = \"constant\"\n        )\n        rel skel:skeleton = </Bird/Skel>\n");
    } else {
        let samples: Vec<String> = (0..=n)
            .map(|k| format!("            {k}: {:.9},", angle(k)))
            .collect();
        s += &format!(
            "def Xform \"Bird\"\n{{\n    float xformOp:rotateY.timeSamples = {{\n{}\n    }}\n    uniform token[] xformOpOrder = [\"xformOp:rotateY\"]\n\n",
            samples.join("\n")
        );
        s += &mesh("");
    }
    s + "}\n"
}

#[test]
fn a_skinned_wing_analyses_like_the_same_motion_as_a_transform() {
    let tmp = tempfile::tempdir().unwrap();
    let (skin, xform) = (tmp.path().join("skin.usda"), tmp.path().join("xform.usda"));
    std::fs::write(&skin, revolving_plate(true)).unwrap();
    std::fs::write(&xform, revolving_plate(false)).unwrap();
    let a = summary(&["analyze", skin.to_str().unwrap()], &tmp.path().join("a"));
    let b = summary(&["analyze", xform.to_str().unwrap()], &tmp.path().join("b"));
    assert_eq!(a["frames"], 20);
    let (ia, ib) = (&a["impulse_one_wing_n_s"], &b["impulse_one_wing_n_s"]);
    let scale = ia[1].as_f64().unwrap().abs();
    assert!(scale > 0.0, "the revolving plate lifts: {ia}");
    for i in 0..3 {
        let (x, y) = (ia[i].as_f64().unwrap(), ib[i].as_f64().unwrap());
        assert!((x - y).abs() <= 1e-5 * scale, "{i}: {x} vs {y}");
    }
    let notes = a["assumptions"].to_string();
    assert!(
        notes.contains("posed by their skeletons (UsdSkel): /Bird/Plate by skeleton /Bird/Skel (1 joint, animation /Bird/Skel/Anim)"),
        "{notes}"
    );
    assert!(!b["assumptions"].to_string().contains("skinning"));
}

/// A crate file whose count the USD reader trusts (two of its bytes moved
/// four places along, as a fuzzer found) makes that reader ask for
/// petabytes and end its process: wingbeat reads stages in a process of
/// its own, so it reports the file instead, with its exit code for bad
/// input, and the undamaged file still analyses.
#[test]
fn a_crate_file_that_ends_the_usd_reader_is_reported_by_name() {
    let tmp = tempfile::tempdir().unwrap();
    let good = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/usd_wing/xforms.usdc"
    );
    let mut bytes = std::fs::read(good).unwrap();
    assert_eq!(&bytes[2877..2883], &[0, 0, 0, 240, 10, 1]);
    bytes[2877..2883].copy_from_slice(&[10, 1, 0, 240, 0, 0]);
    let bad = tmp.path().join("damaged.usdc");
    std::fs::write(&bad, &bytes).unwrap();
    let out = tmp.path().join("out");
    let r = wingbeat(&[
        "analyze",
        bad.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(r.status.code(), Some(2));
    let e = String::from_utf8_lossy(&r.stderr);
    assert!(
        e.contains("damaged.usdc: not a USD stage that could be read")
            && e.contains("ended the process reading it"),
        "{e}"
    );
    assert!(!out.join("summary.json").exists());
    let s = summary(&["analyze", good], &tmp.path().join("good"));
    assert!(s["impulse_one_wing_n_s"][1].as_f64().unwrap().is_finite());
}
