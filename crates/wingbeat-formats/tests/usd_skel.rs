//! USD stages with a mesh skinned to a skeleton (UsdSkel), written by hand
//! in the text format as Blender writes an armature-driven mesh: the posed
//! points are checked against the skinning worked out by hand.

use std::path::{Path, PathBuf};

use glam::DMat3;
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

const HEADER: &str = "#usda 1.0\n(\n    startTimeCode = 1\n    endTimeCode = 5\n    timeCodesPerSecond = 100\n    metersPerUnit = 1\n    upAxis = \"Z\"\n)\n\n";

/// A two-joint arm under a SkelRoot moved up by 1 along z: the shoulder at
/// the origin, the wrist 1 along x. From time code 1 to 5 the shoulder turns
/// about x from 0 to 90 degrees and the wrist, about its own z, from 0 to
/// 45 (quaternion samples, interpolated spherically; the two turns do not
/// commute with each other or with the wrist's offset, so an order mixed
/// up shows). Four points (bind
/// positions given through a geomBindTransform that moves them 0.5 along
/// x): A on the shoulder, B on the wrist, C shared (weights 0.25 and 0.25,
/// normalised to halves), D on no joint. The mesh's own transform (a move by
/// 5) is not used, as UsdSkel defines skinning.
const RIG: &str = r#"def SkelRoot "root"
{
    double3 xformOp:translate = (0, 0, 1)
    uniform token[] xformOpOrder = ["xformOp:translate"]

    def Skeleton "Skel" (
        prepend apiSchemas = ["SkelBindingAPI"]
    )
    {
        uniform token[] joints = ["Shoulder", "Shoulder/Wrist"]
        uniform matrix4d[] bindTransforms = [((1, 0, 0, 0), (0, 1, 0, 0), (0, 0, 1, 0), (0, 0, 0, 1)), ((1, 0, 0, 0), (0, 1, 0, 0), (0, 0, 1, 0), (1, 0, 0, 1))]
        uniform matrix4d[] restTransforms = [((1, 0, 0, 0), (0, 1, 0, 0), (0, 0, 1, 0), (0, 0, 0, 1)), ((1, 0, 0, 0), (0, 1, 0, 0), (0, 0, 1, 0), (1, 0, 0, 1))]
        rel skel:animationSource = </root/Skel/Anim>

        def SkelAnimation "Anim"
        {
            uniform token[] joints = ["Shoulder", "Shoulder/Wrist"]
            quatf[] rotations.timeSamples = {
                1: [(1, 0, 0, 0), (1, 0, 0, 0)],
                5: [(0.70710678, 0.70710678, 0, 0), (0.92387953, 0, 0, 0.38268343)],
            }
            half3[] scales = [(1, 1, 1), (1, 1, 1)]
            float3[] translations = [(0, 0, 0), (1, 0, 0)]
        }
    }

    def Mesh "Wing" (
        prepend apiSchemas = ["SkelBindingAPI"]
    )
    {
        double3 xformOp:translate = (5, 5, 5)
        uniform token[] xformOpOrder = ["xformOp:translate"]
        int[] faceVertexCounts = [4]
        int[] faceVertexIndices = [0, 2, 1, 3]
        point3f[] points = [(0, 1, 0), (1, 1, 0), (0.5, 1, 0), (0, 2, 0)]
        int[] primvars:skel:jointIndices = [0, 0, 1, 1, 0, 1, 0, 0] (
            elementSize = 2
            interpolation = "vertex"
        )
        float[] primvars:skel:jointWeights = [1, 0, 1, 0, 0.25, 0.25, 0, 0] (
            elementSize = 2
            interpolation = "vertex"
        )
        matrix4d primvars:skel:geomBindTransform = ((1, 0, 0, 0), (0, 1, 0, 0), (0, 0, 1, 0), (0.5, 0, 0, 1))
        rel skel:skeleton = </root/Skel>
    }
}
"#;

fn rx(deg: f64) -> DMat3 {
    DMat3::from_rotation_x(deg.to_radians())
}

fn rz(deg: f64) -> DMat3 {
    DMat3::from_rotation_z(deg.to_radians())
}

/// The four points at frame `k` (time code 1 + k), worked out by hand.
fn expected(k: usize) -> [DVec3; 4] {
    let (shoulder, wrist) = (rx(22.5 * k as f64), rz(11.25 * k as f64));
    let up = DVec3::new(0.0, 0.0, 1.0);
    let x = DVec3::X;
    // Bind positions (after the geomBindTransform).
    let (a, b, c, d) = (
        DVec3::new(0.5, 1.0, 0.0),
        DVec3::new(1.5, 1.0, 0.0),
        DVec3::new(1.0, 1.0, 0.0),
        DVec3::new(0.5, 2.0, 0.0),
    );
    // A joint-space point on the wrist is p - x in the bind pose; posed, it
    // is shoulder (x + wrist (p - x)).
    let on_wrist = |p: DVec3| shoulder * (x + wrist * (p - x));
    [
        shoulder * a + up,
        on_wrist(b) + up,
        0.5 * (shoulder * c) + 0.5 * on_wrist(c) + up,
        d + up,
    ]
}

/// Each case (file name, a variant of `good`, what its error must say) is
/// refused with that message, which names the file.
fn refused(good: &str, cases: Vec<(&str, String, &str)>) {
    let dir = tempfile::tempdir().unwrap();
    for (name, body, want) in cases {
        assert_ne!(body, good, "{name}: the case changes the stage");
        let p = write(dir.path(), name, &format!("{HEADER}{body}"));
        let e = read(&p, &options()).unwrap_err().to_string();
        assert!(e.contains(want), "{name}: {e}");
        assert!(e.contains(name), "{name}: the message names the file: {e}");
    }
}

fn check(got: &[DVec3], want: &[DVec3], what: &str) {
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!((*g - *w).length() < 1e-6, "{what}, point {i}: {g} vs {w}");
    }
}

#[test]
fn a_skinned_mesh_follows_its_joints() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "rig.usda", &format!("{HEADER}{RIG}"));
    let (mesh, info) = read(&p, &options()).unwrap();
    assert_eq!(mesh.frame_count(), 5);
    assert_eq!(info.meshes, ["/root/Wing"]);
    assert_eq!(
        info.skinned,
        ["/root/Wing by skeleton /root/Skel (2 joints, animation /root/Skel/Anim)"]
    );
    for k in 0..5 {
        check(mesh.positions(k), &expected(k), &format!("frame {k}"));
    }
    // Between time codes, the rotations are interpolated spherically: at
    // 200 frames/s frame 1 is time code 1.5, an eighth of the way.
    let faster = UsdOptions {
        fps: Some(200.0),
        ..options()
    };
    let (mesh, _) = read(&p, &faster).unwrap();
    let a = rx(22.5 * 0.5) * DVec3::new(0.5, 1.0, 0.0) + DVec3::Z;
    assert!(
        (mesh.positions(1)[0] - a).length() < 1e-6,
        "{}",
        mesh.positions(1)[0]
    );
}

#[test]
fn a_joint_subset_and_a_rigid_binding_pose_the_same() {
    let dir = tempfile::tempdir().unwrap();
    // The mesh's joints in the other order, its indices swapped to match.
    let subset = RIG
        .replace(
            "[0, 0, 1, 1, 0, 1, 0, 0] (",
            "[1, 1, 0, 0, 1, 0, 1, 1] (",
        )
        .replace(
            "rel skel:skeleton = </root/Skel>",
            "uniform token[] skel:joints = [\"Shoulder/Wrist\", \"Shoulder\"]\n        rel skel:skeleton = </root/Skel>",
        );
    let p = write(dir.path(), "subset.usda", &format!("{HEADER}{subset}"));
    let (mesh, _) = read(&p, &options()).unwrap();
    for k in 0..5 {
        check(
            mesh.positions(k),
            &expected(k),
            &format!("subset, frame {k}"),
        );
    }
    // The whole mesh on the wrist: every point moves as B does.
    let rigid = RIG
        .replace(
            "int[] primvars:skel:jointIndices = [0, 0, 1, 1, 0, 1, 0, 0] (\n            elementSize = 2\n            interpolation = \"vertex\"",
            "int[] primvars:skel:jointIndices = [1] (\n            elementSize = 1\n            interpolation = \"constant\"",
        )
        .replace(
            "float[] primvars:skel:jointWeights = [1, 0, 1, 0, 0.25, 0.25, 0, 0] (\n            elementSize = 2\n            interpolation = \"vertex\"",
            "float[] primvars:skel:jointWeights = [1] (\n            elementSize = 1\n            interpolation = \"constant\"",
        );
    assert_ne!(rigid, RIG);
    let p = write(dir.path(), "rigid.usda", &format!("{HEADER}{rigid}"));
    let (mesh, _) = read(&p, &options()).unwrap();
    let k = 4;
    let (shoulder, wrist) = (rx(90.0), rz(45.0));
    let bind = [
        DVec3::new(0.5, 1.0, 0.0),
        DVec3::new(1.5, 1.0, 0.0),
        DVec3::new(1.0, 1.0, 0.0),
        DVec3::new(0.5, 2.0, 0.0),
    ];
    let want: Vec<DVec3> = bind
        .iter()
        .map(|&p| shoulder * (DVec3::X + wrist * (p - DVec3::X)) + DVec3::Z)
        .collect();
    check(mesh.positions(k), &want, "rigid, last frame");
}

#[test]
fn the_time_range_comes_from_the_animation_when_the_stage_gives_none() {
    let dir = tempfile::tempdir().unwrap();
    let header = HEADER
        .replace("    startTimeCode = 1\n", "")
        .replace("    endTimeCode = 5\n", "");
    let p = write(dir.path(), "open.usda", &format!("{header}{RIG}"));
    let (mesh, info) = read(&p, &options()).unwrap();
    assert_eq!((info.start, info.end, mesh.frame_count()), (1.0, 5.0, 5));
    check(mesh.positions(4), &expected(4), "last frame");
}

#[test]
fn broken_or_unsupported_skins_are_refused_by_name() {
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "count.usda",
            RIG.replace("[0, 0, 1, 1, 0, 1, 0, 0] (", "[0, 0, 1, 1, 0, 1] ("),
            "has 6 joint indices and 8 weights; 4 points with 2 influences each need 8",
        ),
        (
            "joint.usda",
            RIG.replace("[0, 0, 1, 1, 0, 1, 0, 0] (", "[0, 0, 7, 1, 0, 1, 0, 0] ("),
            "point 1 names joint 7, but there are 2",
        ),
        (
            "weight.usda",
            RIG.replace("[1, 0, 1, 0, 0.25, 0.25, 0, 0] (", "[1, 0, -1, 0, 0.25, 0.25, 0, 0] ("),
            "point 1 has joint weight -1",
        ),
        (
            "target.usda",
            RIG.replace("rel skel:skeleton = </root/Skel>", "rel skel:skeleton = </root>"),
            "its skel:skeleton /root is not a Skeleton prim",
        ),
        (
            "api.usda",
            RIG.replace(
                "def Mesh \"Wing\" (\n        prepend apiSchemas = [\"SkelBindingAPI\"]\n    )",
                "def Mesh \"Wing\"",
            ),
            "does not apply SkelBindingAPI",
        ),
        (
            "bind.usda",
            RIG.replacen(
                "uniform matrix4d[] bindTransforms = [((1, 0, 0, 0), (0, 1, 0, 0), (0, 0, 1, 0), (0, 0, 0, 1)), ",
                "uniform matrix4d[] bindTransforms = [",
                1,
            ),
            "has 1 bindTransforms for 2 joints",
        ),
        (
            "order.usda",
            RIG.replace(
                "uniform token[] joints = [\"Shoulder\", \"Shoulder/Wrist\"]\n        uniform matrix4d[] bind",
                "uniform token[] joints = [\"Shoulder/Wrist\", \"Shoulder\"]\n        uniform matrix4d[] bind",
            ),
            "parents must come before their children",
        ),
        (
            "dq.usda",
            RIG.replace(
                "rel skel:skeleton = </root/Skel>",
                "uniform token primvars:skel:skinningMethod = \"dualQuaternion\"\n        rel skel:skeleton = </root/Skel>",
            ),
            "dual-quaternion skinning",
        ),
        (
            "shapes.usda",
            RIG.replace(
                "rel skel:skeleton = </root/Skel>",
                "uniform token[] skel:blendShapes = [\"Fold\"]\n        rel skel:skeleton = </root/Skel>",
            )
            .replace(
                "half3[] scales",
                "uniform token[] blendShapes = [\"Fold\"]\n            float[] blendShapeWeights = [0.5]\n            half3[] scales",
            ),
            "names 1 blend shapes (skel:blendShapes) but has 0 skel:blendShapeTargets",
        ),
        (
            "anim.usda",
            RIG.replace("rel skel:animationSource = </root/Skel/Anim>", "rel skel:animationSource = </root/Wing>"),
            "its skel:animationSource /root/Wing is not a SkelAnimation prim",
        ),
        (
            "rotations.usda",
            RIG.replace("1: [(1, 0, 0, 0), (1, 0, 0, 0)],", "1: [(1, 0, 0, 0)],"),
            "rotations has 1 entries at time code 1, for 2 joints",
        ),
        (
            "zero.usda",
            RIG.replace("1: [(1, 0, 0, 0), (1, 0, 0, 0)],", "1: [(0, 0, 0, 0), (1, 0, 0, 0)],"),
            "joint 0 at time code 1 has a zero or non-finite rotation",
        ),
        (
            "pose.usda",
            RIG.replace("rel skel:animationSource = </root/Skel/Anim>", "")
                .replacen("uniform matrix4d[] restTransforms", "uniform matrix4d[] unusedTransforms", 1),
            "has neither an animation (skel:animationSource) nor restTransforms",
        ),
    ];
    refused(RIG, cases);
}

#[test]
fn corrupted_skins_give_a_result_or_an_error() {
    // Every byte of the rig replaced by a digit or a quote: a mesh with
    // finite positions, or an error naming the file (never a panic).
    let dir = tempfile::tempdir().unwrap();
    let text = format!("{HEADER}{RIG}").into_bytes();
    let p = dir.path().join("c.usda");
    for i in HEADER.len()..text.len() {
        for b in [b'9', b'"'] {
            let mut t = text.clone();
            t[i] = b;
            std::fs::write(&p, &t).unwrap();
            match read(&p, &options()) {
                Ok((mesh, _)) => assert!(
                    (0..mesh.frame_count())
                        .all(|k| mesh.positions(k).iter().all(|q| q.is_finite())),
                    "byte {i} as {}",
                    b as char
                ),
                Err(e) => assert!(e.to_string().contains("c.usda"), "byte {i}: {e}"),
            }
        }
    }
}

#[test]
fn a_binary_skinned_stage_reads_as_the_text() {
    let dir = tempfile::tempdir().unwrap();
    let text = write(dir.path(), "rig.usda", &format!("{HEADER}{RIG}"));
    let stage = openusd::usd::Stage::open(text.to_str().unwrap()).unwrap();
    let p = dir.path().join("rig.usdc");
    stage.root_layer().export(p.to_str().unwrap()).unwrap();
    let (mesh, info) = read(&p, &options()).unwrap();
    assert_eq!(info.skinned.len(), 1);
    for k in 0..5 {
        check(mesh.positions(k), &expected(k), &format!("usdc frame {k}"));
    }
}

/// A blend shape (a shape key) moving point D by (0, 0, 2) at weight one,
/// named by its point index, and an animation weight rising from 0 at time
/// code 1 to 1 at time code 5.
fn with_fold(rig: &str) -> String {
    rig.replace(
        "rel skel:skeleton = </root/Skel>",
        "uniform token[] skel:blendShapes = [\"Fold\"]\n        rel skel:blendShapeTargets = </root/Wing/Fold>\n        rel skel:skeleton = </root/Skel>\n\n        def BlendShape \"Fold\"\n        {\n            uniform vector3f[] offsets = [(0, 0, 2)]\n            uniform int[] pointIndices = [3]\n        }",
    )
    .replace(
        "half3[] scales",
        "uniform token[] blendShapes = [\"Fold\"]\n            float[] blendShapeWeights.timeSamples = {\n                1: [0.0],\n                5: [1.0],\n            }\n            half3[] scales",
    )
}

#[test]
fn blend_shapes_move_points_by_their_animated_weights() {
    let dir = tempfile::tempdir().unwrap();
    let rig = with_fold(RIG);
    assert_ne!(rig, RIG);
    let p = write(dir.path(), "fold.usda", &format!("{HEADER}{rig}"));
    let (mesh, info) = read(&p, &options()).unwrap();
    assert_eq!(
        info.skinned,
        ["/root/Wing by skeleton /root/Skel (2 joints, blend shapes Fold, animation /root/Skel/Anim)"]
    );
    for k in 0..5 {
        // D is on no joint: its bind position plus the weighted offset.
        let mut want = expected(k);
        want[3].z += 2.0 * k as f64 / 4.0;
        check(mesh.positions(k), &want, &format!("frame {k}"));
    }
    // A mesh moved by blend shapes alone (no joint influences; the skeleton
    // has no joints) stays in its own space: its own move by 5 applies.
    let shapes_only = rig
        .replace(
            "uniform token[] joints = [\"Shoulder\", \"Shoulder/Wrist\"]\n        uniform matrix4d[] bindTransforms",
            "uniform token[] joints = []\n        uniform matrix4d[] unusedBind",
        )
        .replace("uniform matrix4d[] restTransforms", "uniform matrix4d[] unusedRest")
        .replace("int[] primvars:skel:jointIndices", "int[] unusedIndices")
        .replace("float[] primvars:skel:jointWeights", "float[] unusedWeights")
        .replace("matrix4d primvars:skel:geomBindTransform", "matrix4d unusedGeomBind");
    let p = write(dir.path(), "shapes.usda", &format!("{HEADER}{shapes_only}"));
    let (mesh, info) = read(&p, &options()).unwrap();
    assert_eq!(
        info.skinned,
        ["/root/Wing by skeleton /root/Skel (blend shapes Fold, animation /root/Skel/Anim)"]
    );
    let shift = DVec3::new(5.0, 5.0, 6.0);
    let bind = [
        DVec3::new(0.0, 1.0, 0.0),
        DVec3::new(1.0, 1.0, 0.0),
        DVec3::new(0.5, 1.0, 0.0),
        DVec3::new(0.0, 2.0, 0.0),
    ];
    for k in 0..5 {
        let mut want: Vec<DVec3> = bind.iter().map(|&b| b + shift).collect();
        want[3].z += 2.0 * k as f64 / 4.0;
        check(mesh.positions(k), &want, &format!("shapes only, frame {k}"));
    }
}

#[test]
fn broken_blend_shapes_are_refused_by_name() {
    let rig = with_fold(RIG);
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "point.usda",
            rig.replace("uniform int[] pointIndices = [3]", "uniform int[] pointIndices = [9]"),
            "blend shape /root/Wing/Fold moves point 9, but mesh /root/Wing has 4",
        ),
        (
            "offsets.usda",
            rig.replace("uniform int[] pointIndices = [3]", "uniform int[] pointIndices = [2, 3]"),
            "blend shape /root/Wing/Fold has 1 offsets for 2 points",
        ),
        (
            "target.usda",
            rig.replace("rel skel:blendShapeTargets = </root/Wing/Fold>", "rel skel:blendShapeTargets = </root/Skel>"),
            "its blend shape target /root/Skel is not a BlendShape prim",
        ),
        (
            "weights.usda",
            rig.replace("5: [1.0],", "5: [1.0, 0.5],"),
            "blendShapeWeights has 2 entries at time code 5, for 1 blend shapes",
        ),
        (
            "inbetween.usda",
            rig.replace(
                "uniform int[] pointIndices = [3]",
                "uniform int[] pointIndices = [3]\n            uniform vector3f[] inbetweens:half = [(0, 0, 1)] (\n                weight = 0.5\n            )",
            ),
            "has inbetween shapes",
        ),
    ];
    refused(&rig, cases);
}

#[test]
fn a_binding_that_moves_nothing_leaves_a_plain_mesh() {
    // SkelBindingAPI and a skeleton (one that could not pose anything: no
    // bind transforms), but no joint influences or blend shapes: the mesh
    // is read as it is, under its own transform.
    let dir = tempfile::tempdir().unwrap();
    let plain = RIG
        .replace("int[] primvars:skel:jointIndices", "int[] unusedIndices")
        .replace(
            "float[] primvars:skel:jointWeights",
            "float[] unusedWeights",
        )
        .replacen(
            "uniform matrix4d[] bindTransforms",
            "uniform matrix4d[] unusedBind",
            1,
        );
    let p = write(dir.path(), "plain.usda", &format!("{HEADER}{plain}"));
    let (mesh, info) = read(&p, &options()).unwrap();
    assert!(info.skinned.is_empty());
    let shift = DVec3::new(5.0, 5.0, 6.0);
    assert!((mesh.positions(4)[3] - (DVec3::new(0.0, 2.0, 0.0) + shift)).length() < 1e-9);
    // Blend shapes need a skeleton, whose animation drives them.
    let orphan = with_fold(&plain).replace("        rel skel:skeleton = </root/Skel>\n", "");
    let p = write(dir.path(), "orphan.usda", &format!("{HEADER}{orphan}"));
    let e = read(&p, &options()).unwrap_err().to_string();
    assert!(
        e.contains("mesh /root/Wing has blend shapes but no skel:skeleton"),
        "{e}"
    );
}
