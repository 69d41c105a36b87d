//! USD stages written by hand in the text format, as exporters write them.

use std::path::{Path, PathBuf};

use wingbeat_core::{AxisMap, DVec3};
use wingbeat_formats::usd::{read, UsdOptions};

fn options() -> UsdOptions {
    UsdOptions {
        mesh_name: None,
        fps: None,
        periodic: false,
        scale: None,
        flip_normals: false,
        axes: Some(AxisMap::IDENTITY),
    }
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// A stage with `header` metadata and `body` prims.
fn stage(header: &str, body: &str) -> String {
    format!("#usda 1.0\n(\n{header}\n)\n\n{body}\n")
}

const TIMES: &str = "startTimeCode = 1\n    endTimeCode = 5\n    timeCodesPerSecond = 100\n    metersPerUnit = 1\n    upAxis = \"Z\"";

/// A quad and a triangle over five points, moved 4 units along z from time
/// code 1 to 5, under an Xform translated by (0, 0, 1) and turned by a
/// rotateX going from 0 to 90 degrees.
const WING: &str = r#"def Xform "root"
{
    def Xform "Wing"
    {
        double3 xformOp:translate = (0, 0, 1)
        float xformOp:rotateX.timeSamples = {
            1: 0.0,
            5: 90.0,
        }
        uniform token[] xformOpOrder = ["xformOp:translate", "xformOp:rotateX"]

        def Mesh "WingMesh"
        {
            int[] faceVertexCounts = [4, 3]
            int[] faceVertexIndices = [0, 1, 2, 3, 1, 4, 2]
            point3f[] points.timeSamples = {
                1: [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (2, 0, 0)],
                5: [(0, 0, 4), (1, 0, 4), (1, 1, 4), (0, 1, 4), (2, 0, 4)],
            }
        }
    }
}"#;

fn close(a: DVec3, b: DVec3) -> bool {
    (a - b).length() < 1e-6
}

#[test]
fn points_are_interpolated_and_placed_by_their_transforms() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "wing.usda", &stage(TIMES, WING));
    let (mesh, info) = read(&p, &options()).unwrap();
    assert_eq!(mesh.frame_count(), 5);
    assert!((mesh.timing.dt - 0.01).abs() < 1e-15);
    assert_eq!(
        (info.start, info.end, info.up_axis.as_str()),
        (1.0, 5.0, "Z")
    );
    assert_eq!(info.meshes, ["/root/Wing/WingMesh"]);
    assert_eq!(mesh.topology.groups()[0].name, "/root/Wing/WingMesh");
    let faces: Vec<Vec<u32>> = mesh.topology.faces().map(<[u32]>::to_vec).collect();
    assert_eq!(faces, [vec![0, 1, 2, 3], vec![1, 4, 2]]);
    for k in 0..5 {
        // Point 2 is (1, 1, k) in the mesh at time code 1 + k; the Xform
        // turns it about x by 22.5 k degrees (y towards z), then moves it
        // up z by 1.
        let a = (22.5 * k as f64).to_radians();
        let z = k as f64;
        let want = DVec3::new(1.0, a.cos() - z * a.sin(), a.sin() + z * a.cos() + 1.0);
        let got = mesh.positions(k)[2];
        assert!(close(got, want), "frame {k}: {got} vs {want}");
    }
}

#[test]
fn a_periodic_clip_leaves_out_the_end_and_a_rate_resamples() {
    use wingbeat_formats::period::PeriodEnd;
    let dir = tempfile::tempdir().unwrap();
    let periodic = UsdOptions {
        periodic: true,
        ..options()
    };
    // A loop that closes: the end time code is the start again, and is
    // left out.
    let looped = WING.replace("5: 90.0", "5: 360.0").replace(
        "5: [(0, 0, 4), (1, 0, 4), (1, 1, 4), (0, 1, 4), (2, 0, 4)]",
        "3: [(0, 0, 2), (1, 0, 2), (1, 1, 2), (0, 1, 2), (2, 0, 2)],\n5: [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (2, 0, 0)]",
    );
    assert_ne!(looped, WING);
    let p = write(dir.path(), "loop.usda", &stage(TIMES, &looped));
    let (mesh, info) = read(&p, &periodic).unwrap();
    assert_eq!(
        (mesh.frame_count(), info.end, info.period_end),
        (4, 4.0, Some(PeriodEnd::LastIsFirst))
    );
    assert!(mesh.timing.periodic);
    // A motion that does not come back (as Blender writes frames 1 to N of
    // an N-frame cycle): the end time code is a frame of its own, the pose
    // before the start comes round again.
    let p = write(dir.path(), "wing.usda", &stage(TIMES, WING));
    let (mesh, info) = read(&p, &periodic).unwrap();
    assert_eq!(
        (mesh.frame_count(), info.end, info.period_end),
        (5, 5.0, Some(PeriodEnd::LastBeforeFirst))
    );
    // At twice the rate, time code 5.5 is half way from the end's pose to
    // the start's: point 0 at (0, 0, 4) turned 90 degrees about x, and at
    // (0, 0, 0), both moved up by 1.
    let twice = UsdOptions {
        fps: Some(200.0),
        ..periodic.clone()
    };
    let (mesh, _) = read(&p, &twice).unwrap();
    assert_eq!(mesh.frame_count(), 10);
    let want = 0.5 * (DVec3::new(0.0, -4.0, 1.0) + DVec3::new(0.0, 0.0, 1.0));
    assert!(
        close(mesh.positions(9)[0], want),
        "{}",
        mesh.positions(9)[0]
    );
    let faster = UsdOptions {
        fps: Some(200.0),
        ..options()
    };
    let (mesh, info) = read(&p, &faster).unwrap();
    assert_eq!(mesh.frame_count(), 9);
    assert!(!info.fps_from_stage && (mesh.timing.dt - 0.005).abs() < 1e-15);
    // Half way between time codes 1 and 2 point 0 is (0, 0, 0.5) in the
    // mesh, turned by 11.25 degrees about x and moved up by 1.
    let a = 11.25f64.to_radians();
    let want = DVec3::new(0.0, -0.5 * a.sin(), 0.5 * a.cos() + 1.0);
    assert!(
        close(mesh.positions(1)[0], want),
        "{}",
        mesh.positions(1)[0]
    );
}

#[test]
fn units_and_up_axis_come_from_the_stage() {
    let dir = tempfile::tempdir().unwrap();
    // No metersPerUnit: USD's fallback is centimetres. upAxis Y maps as glTF
    // does, file (x, y, z) to wingbeat's (z, y, -x).
    let header =
        "startTimeCode = 1\n    endTimeCode = 5\n    timeCodesPerSecond = 100\n    upAxis = \"Y\"";
    let p = write(dir.path(), "wing.usda", &stage(header, WING));
    let o = UsdOptions {
        axes: None,
        ..options()
    };
    let (mesh, info) = read(&p, &o).unwrap();
    assert!(!info.meters_from_stage && info.meters_per_unit == 0.01);
    let f = mesh.positions(0)[4]; // file (2, 0, 1) at time code 1
    assert!(close(f, DVec3::new(0.01, 0.0, -0.02)), "{f}");
    // upAxis Z: z up, -y forward, so file (x, y, z) becomes (-y, z, -x).
    let p = write(dir.path(), "z.usda", &stage(TIMES, WING));
    let (mesh, info) = read(&p, &o).unwrap();
    assert!(info.meters_from_stage && info.meters_per_unit == 1.0);
    let f = mesh.positions(0)[2]; // file (1, 1, 1)
    assert!(close(f, DVec3::new(-1.0, 1.0, -1.0)), "{f}");
    // A scale given overrides the stage's.
    let o = UsdOptions {
        scale: Some(0.001),
        ..options()
    };
    let (mesh, _) = read(&p, &o).unwrap();
    assert!(close(mesh.positions(0)[2], DVec3::new(0.001, 0.001, 0.001)));
}

#[test]
fn a_left_handed_mesh_is_rewound_and_several_meshes_are_groups() {
    let dir = tempfile::tempdir().unwrap();
    let left = WING.replace(
        "int[] faceVertexCounts",
        "uniform token orientation = \"leftHanded\"\n            int[] faceVertexCounts",
    );
    let two = left.replace(
        "def Mesh \"WingMesh\"",
        "def Mesh \"Other\"\n        {\n            int[] faceVertexCounts = [3]\n            int[] faceVertexIndices = [0, 1, 2]\n            point3f[] points = [(0, 0, 0), (1, 0, 0), (0, 1, 0)]\n        }\n\n        def Mesh \"WingMesh\"",
    );
    let p = write(dir.path(), "two.usda", &stage(TIMES, &two));
    let (mesh, info) = read(&p, &options()).unwrap();
    assert_eq!(info.meshes, ["/root/Wing/Other", "/root/Wing/WingMesh"]);
    let faces: Vec<Vec<u32>> = mesh.topology.faces().map(<[u32]>::to_vec).collect();
    // The static triangle first, then the left-handed wing reversed, its
    // points numbered after the triangle's three.
    assert_eq!(faces, [vec![0, 1, 2], vec![6, 5, 4, 3], vec![5, 7, 4]]);
    let names: Vec<&str> = mesh
        .topology
        .groups()
        .iter()
        .map(|g| g.name.as_str())
        .collect();
    assert_eq!(names, ["/root/Wing/Other", "/root/Wing/WingMesh"]);
    // One of them by name, or by path.
    for name in ["WingMesh", "/root/Wing/WingMesh"] {
        let o = UsdOptions {
            mesh_name: Some(name.into()),
            ..options()
        };
        let (mesh, info) = read(&p, &o).unwrap();
        assert_eq!((mesh.topology.face_count(), info.meshes.len()), (2, 1));
    }
    let o = UsdOptions {
        mesh_name: Some("Tail".into()),
        ..options()
    };
    let e = read(&p, &o).unwrap_err().to_string();
    assert!(
        e.contains("no Mesh prim named `Tail`") && e.contains("/root/Wing/Other"),
        "{e}"
    );
}

#[test]
fn bad_stages_are_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "no-mesh.usda",
            stage(TIMES, "def Xform \"root\"\n{\n}"),
            "has no Mesh prims",
        ),
        (
            "index.usda",
            stage(
                TIMES,
                &WING.replace("[0, 1, 2, 3, 1, 4, 2]", "[0, 1, 2, 3, 1, 9, 2]"),
            ),
            "face 1 refers to point 9, but it has 5 points",
        ),
        (
            "counts.usda",
            stage(TIMES, &WING.replace("[4, 3]", "[4, 4]")),
            "add up to more than the 7 faceVertexIndices",
        ),
        (
            "small.usda",
            stage(TIMES, &WING.replace("[4, 3]", "[5, 2]")),
            "face 1 has 2 vertices",
        ),
        (
            "points.usda",
            stage(TIMES, &WING.replace("(0, 1, 4), (2, 0, 4)]", "(0, 1, 4)]")),
            "has 4 points at time code",
        ),
        (
            "short.usda",
            stage(&TIMES.replace("endTimeCode = 5", "endTimeCode = 2"), WING),
            "at least 3 are needed",
        ),
        (
            "long.usda",
            stage(&TIMES.replace("endTimeCode = 5", "endTimeCode = 2e7"), WING),
            "more than 1000000",
        ),
        (
            "topology.usda",
            stage(
                TIMES,
                &WING.replace(
                    "int[] faceVertexIndices = [0, 1, 2, 3, 1, 4, 2]",
                    "int[] faceVertexIndices.timeSamples = {\n                1: [0, 1, 2, 3, 1, 4, 2],\n                3: [0, 1, 2, 3, 2, 4, 1],\n            }",
                ),
            ),
            "its faceVertexIndices change over time (at time code 3)",
        ),
        (
            "garbage.usda",
            "#usda 1.0\ndef Mesh \"x\" { int[] faceVertexCounts = [3".to_string(),
            "garbage.usda",
        ),
        (
            "binary.usdc",
            "PXR-USDC\u{1}\u{2}nonsense".to_string(),
            "binary.usdc",
        ),
        (
            "held.usda",
            stage(
                TIMES,
                &WING
                    .replace("1: 0.0,", "1: 0,")
                    .replace("5: 90.0,", "5: 90,"),
            ),
            "written as whole numbers",
        ),
    ];
    for (name, text, want) in cases {
        let p = write(dir.path(), name, &text);
        let e = read(&p, &options()).unwrap_err().to_string();
        assert!(e.contains(want), "{name}: {e}");
        assert!(e.contains(name), "{name}: the message names the file: {e}");
    }
    let e = read(&dir.path().join("missing.usda"), &options())
        .unwrap_err()
        .to_string();
    assert!(e.contains("missing.usda"), "{e}");
}

#[test]
fn corrupted_stages_give_a_result_or_an_error() {
    // Every truncation, and every byte replaced by a digit, a quote, a
    // brace or a space: a mesh with finite positions, or an error naming
    // the file (never a panic, a hang or a NaN).
    let dir = tempfile::tempdir().unwrap();
    let text = stage(TIMES, WING).into_bytes();
    let p = dir.path().join("c.usda");
    let check = |bytes: &[u8], what: &str| {
        std::fs::write(&p, bytes).unwrap();
        match read(&p, &options()) {
            Ok((mesh, _)) => assert!(
                (0..mesh.frame_count()).all(|k| mesh.positions(k).iter().all(|q| q.is_finite())),
                "{what}"
            ),
            Err(e) => assert!(e.to_string().contains("c.usda"), "{what}: {e}"),
        }
    };
    for n in (0..text.len()).step_by(3) {
        check(&text[..n], &format!("cut at {n}"));
    }
    for i in 0..text.len() {
        for b in [b'9', b'"', b'{', b' '] {
            let mut t = text.clone();
            t[i] = b;
            check(&t, &format!("byte {i} as {}", b as char));
        }
    }
}

#[test]
fn binary_and_packaged_stages_read_as_the_text() {
    // The text stage saved by the USD library as a crate file (.usdc, and
    // .usd, which is binary by default) and a package (.usdz).
    let dir = tempfile::tempdir().unwrap();
    let text = write(dir.path(), "wing.usda", &stage(TIMES, WING));
    let (want, _) = read(&text, &options()).unwrap();
    let layer = openusd::usd::Stage::open(text.to_str().unwrap()).unwrap();
    for ext in ["usdc", "usd", "usdz"] {
        let p = dir.path().join(format!("wing.{ext}"));
        layer.root_layer().export(p.to_str().unwrap()).unwrap();
        let bytes = std::fs::read(&p).unwrap();
        assert_ne!(&bytes[..8], b"#usda 1.", "{ext} is not text");
        let (got, info) = read(&p, &options()).unwrap();
        assert_eq!(got.frame_count(), want.frame_count(), "{ext}");
        assert_eq!(info.meshes, ["/root/Wing/WingMesh"], "{ext}");
        for k in 0..want.frame_count() {
            for (a, b) in got.positions(k).iter().zip(want.positions(k)) {
                assert!(close(*a, *b), "{ext} frame {k}: {a} vs {b}");
            }
        }
    }
}

#[test]
fn a_transform_matrix_acts_on_row_vectors_as_usd_writes_it() {
    // Blender writes each object's transform as one matrix4d, row by row,
    // acting on row vectors: here a quarter turn about z (x to y) and then a
    // move by (10, 20, 30), which sits in the last row.
    let dir = tempfile::tempdir().unwrap();
    let body = WING
        .replace(
            "double3 xformOp:translate = (0, 0, 1)",
            "matrix4d xformOp:transform = ( (0, 1, 0, 0), (-1, 0, 0, 0), (0, 0, 1, 0), (10, 20, 30, 1) )",
        )
        .replace(
            "uniform token[] xformOpOrder = [\"xformOp:translate\", \"xformOp:rotateX\"]",
            "uniform token[] xformOpOrder = [\"xformOp:transform\"]",
        );
    let p = write(dir.path(), "m.usda", &stage(TIMES, &body));
    let (mesh, _) = read(&p, &options()).unwrap();
    // Point 4 is (2, 0, 0) at time code 1: turned to (0, 2, 0), then moved.
    let got = mesh.positions(0)[4];
    assert!(close(got, DVec3::new(10.0, 22.0, 30.0)), "{got}");
}

#[test]
fn meshes_inside_instances_are_read_where_each_instance_puts_them() {
    // Two instanceable references to one feather (a class, which is not
    // itself a mesh of the stage), each moved by its own transform.
    let body = r#"class Xform "_Feather"
{
    def Mesh "Vane"
    {
        int[] faceVertexCounts = [4]
        int[] faceVertexIndices = [0, 1, 2, 3]
        point3f[] points.timeSamples = {
            1: [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)],
            5: [(0, 0, 4), (1, 0, 4), (1, 1, 4), (0, 1, 4)],
        }
    }
}

def Xform "Bird"
{
    def "F1" (
        instanceable = true
        references = </_Feather>
    )
    {
        double3 xformOp:translate = (10, 0, 0)
        uniform token[] xformOpOrder = ["xformOp:translate"]
    }
    def "F2" (
        instanceable = true
        references = </_Feather>
    )
    {
        double3 xformOp:translate = (20, 0, 0)
        uniform token[] xformOpOrder = ["xformOp:translate"]
    }
}"#;
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "instances.usda", &stage(TIMES, body));
    let (mesh, info) = read(&p, &options()).unwrap();
    assert_eq!(info.meshes, ["/Bird/F1/Vane", "/Bird/F2/Vane"]);
    for k in 0..5 {
        let z = k as f64;
        let pos = mesh.positions(k);
        assert!(close(pos[2], DVec3::new(11.0, 1.0, z)), "{k}: {}", pos[2]);
        assert!(close(pos[6], DVec3::new(21.0, 1.0, z)), "{k}: {}", pos[6]);
    }
}

#[test]
fn polygons_sampled_over_time_are_read_when_they_stay_the_same() {
    let body = WING.replace(
        "int[] faceVertexIndices = [0, 1, 2, 3, 1, 4, 2]",
        "int[] faceVertexIndices.timeSamples = {\n                1: [0, 1, 2, 3, 1, 4, 2],\n                3: [0, 1, 2, 3, 1, 4, 2],\n            }",
    );
    assert_ne!(body, WING);
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "same.usda", &stage(TIMES, &body));
    let (mesh, _) = read(&p, &options()).unwrap();
    let (want, _) = read(
        &write(dir.path(), "wing.usda", &stage(TIMES, WING)),
        &options(),
    )
    .unwrap();
    assert_eq!(mesh.frame_count(), want.frame_count());
    for k in 0..mesh.frame_count() {
        assert_eq!(mesh.positions(k), want.positions(k));
    }
}

/// The example stages handed between processes come back to the bit: the
/// polygons, groups, time base, every position and what was read.
#[test]
fn a_read_stage_survives_the_wire_to_the_bit() {
    use wingbeat_formats::usd::wire;
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/usd_wing");
    let mut some = UsdOptions {
        mesh_name: Some("Wing".into()),
        fps: Some(240.0),
        periodic: true,
        scale: Some(0.01),
        flip_normals: true,
        axes: Some(AxisMap::from_up_forward("z", "-y").unwrap()),
    };
    for o in [options(), some.clone()] {
        assert_eq!(wire::decode_options(&wire::encode_options(&o)), Some(o));
    }
    some.mesh_name = None;
    for name in [
        "skinned.usda",
        "xforms.usdc",
        "shapes.usdc",
        "baked.usdc",
        "skinned.usdz",
    ] {
        for o in [options(), some.clone()] {
            let (mesh, info) = read(&dir.join(name), &o).unwrap();
            let bytes = wire::encode_result(&mesh, &info);
            let (m, i) = wire::decode_result(&bytes).expect(name);
            assert_eq!(i, info, "{name}");
            assert_eq!(m.timing, mesh.timing, "{name}");
            assert_eq!(m.topology.vertex_count(), mesh.topology.vertex_count());
            assert!(m.topology.faces().eq(mesh.topology.faces()), "{name}");
            assert_eq!(m.topology.groups(), mesh.topology.groups(), "{name}");
            assert_eq!(m.frame_count(), mesh.frame_count(), "{name}");
            for k in 0..mesh.frame_count() {
                let bits = |p: &[DVec3]| -> Vec<[u64; 3]> {
                    p.iter()
                        .map(|v| [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()])
                        .collect()
                };
                assert_eq!(bits(m.positions(k)), bits(mesh.positions(k)), "{name} {k}");
            }
        }
    }
}

/// Bytes that are not a whole answer are refused, never a panic: every
/// truncation, and each byte of the counts made huge.
#[test]
fn a_damaged_answer_is_refused() {
    use wingbeat_formats::usd::wire;
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/usd_wing");
    let (mesh, info) = read(&dir.join("xforms.usdc"), &options()).unwrap();
    let bytes = wire::encode_result(&mesh, &info);
    for n in 0..bytes.len() {
        assert!(wire::decode_result(&bytes[..n]).is_none(), "{n} bytes");
    }
    for i in 0..bytes.len().min(512) {
        let mut b = bytes.clone();
        b[i] = 0xff;
        let _ = wire::decode_result(&b);
    }
    let mut longer = bytes.clone();
    longer.push(0);
    assert!(wire::decode_result(&longer).is_none());
    let o = wire::encode_options(&options());
    for n in 0..o.len() {
        assert!(wire::decode_options(&o[..n]).is_none(), "{n} bytes");
    }
}
