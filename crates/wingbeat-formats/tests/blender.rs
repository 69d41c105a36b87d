//! Files Blender itself wrote, read as the README's "From Blender" section
//! says, against Blender's own evaluation of the deformed wing.
//!
//! `examples/blender_bird/` was made by `scripts/blender/export_fixtures.py`
//! with Blender 3.4 (Debian's package): a right wing skinned to a two-bone
//! armature, flapping over 40 frames at 480 frames/s (frames 1 to 40, one
//! period), beside a body, exported as OBJ frames, glTF, MDD (with and
//! without its Rest Frame option) and PC2. `truth.json` holds the wing's
//! vertices at every frame as Blender evaluated them, in Blender's axes.

mod common;

use std::path::{Path, PathBuf};

use wingbeat_core::{AnimatedMesh, AxisMap, DVec3, Timing};
use wingbeat_formats::gltf::{self, gltf_axes, GltfOptions};
use wingbeat_formats::period::PeriodEnd;
use wingbeat_formats::sequence::{read_obj_sequence, LoadOptions};
use wingbeat_formats::{mdd, pc2};

const FPS: f64 = 480.0;
const FRAMES: usize = 40;

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/blender_bird")
}

/// Blender's evaluation of the wing: its quads (vertex numbers) and every
/// frame's vertices, mapped from Blender's axes (z up, the bird facing -y,
/// its right wing at -x) to wingbeat's by hand: x = -y, y = z, z = -x.
struct Truth {
    faces: Vec<Vec<usize>>,
    frames: Vec<Vec<DVec3>>,
}

fn truth() -> Truth {
    truth_of("truth.json")
}

fn truth_of(file: &str) -> Truth {
    let text = std::fs::read_to_string(dir().join(file)).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["fps"].as_f64(), Some(FPS));
    let num = |x: &serde_json::Value| x.as_f64().unwrap();
    let faces = v["faces"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| {
            f.as_array()
                .unwrap()
                .iter()
                .map(|i| num(i) as usize)
                .collect()
        })
        .collect();
    let frames = common::z_up_frames(&v);
    Truth { faces, frames }
}

fn load(axes: AxisMap) -> LoadOptions {
    LoadOptions {
        scale: 1.0,
        flip_normals: false,
        axes,
        allow_gaps: false,
        timing: Timing {
            dt: 1.0 / FPS,
            periodic: true,
        },
    }
}

fn up_y_forward_z() -> AxisMap {
    AxisMap::from_up_forward("y", "z").unwrap()
}

/// Each truth vertex's number in `mesh`, found by position at the first
/// frame (within `tol` m, and nearer than any other).
fn matching(mesh: &AnimatedMesh, truth: &Truth, tol: f64) -> Vec<usize> {
    truth.frames[0]
        .iter()
        .enumerate()
        .map(|(i, want)| {
            let mut d: Vec<(f64, usize)> = mesh
                .positions(0)
                .iter()
                .enumerate()
                .map(|(j, p)| ((*p - *want).length(), j))
                .collect();
            d.sort_by(|a, b| a.0.total_cmp(&b.0));
            assert!(
                d[0].0 < tol,
                "truth vertex {i}: nearest is {} m away",
                d[0].0
            );
            assert!(
                d.len() < 2 || d[1].0 > 10.0 * tol,
                "truth vertex {i}: two near"
            );
            d[0].1
        })
        .collect()
}

/// Every frame of `mesh`, through `map`, is the truth to `tol` m.
fn same_motion(mesh: &AnimatedMesh, map: &[usize], truth: &Truth, tol: f64, what: &str) {
    assert_eq!(mesh.frame_count(), FRAMES, "{what}: frames");
    for (k, frame) in truth.frames.iter().enumerate() {
        for (i, want) in frame.iter().enumerate() {
            let got = mesh.positions(k)[map[i]];
            assert!(
                (got - *want).length() < tol,
                "{what}: frame {k}, vertex {i}: {got} vs {want}"
            );
        }
    }
}

/// The truth's own facts in wingbeat's axes: the right wing at +z, its
/// dorsal normals (the quads' right-hand normals) up at mid-downstroke.
#[test]
fn the_truth_is_a_right_wing_with_its_normals_up() {
    let t = truth();
    assert_eq!((t.frames.len(), t.faces.len()), (FRAMES, 32));
    for frame in &t.frames {
        assert!(frame.iter().all(|p| p.z > 0.0), "right wing at +z");
    }
    // Mid-downstroke is a quarter period in (the flap angle 60 cos w).
    let p = &t.frames[FRAMES / 4];
    for f in &t.faces {
        let n = (p[f[2]] - p[f[0]]).cross(p[f[3]] - p[f[1]]);
        assert!(n.y > 0.0, "face {f:?}: normal {n}");
    }
}

#[test]
fn obj_frames_with_up_y_forward_z_are_blenders_motion() {
    let t = truth();
    let mesh = read_obj_sequence(&dir().join("obj"), &load(up_y_forward_z())).unwrap();
    let names: Vec<&str> = mesh
        .topology
        .groups()
        .iter()
        .map(|g| g.name.as_str())
        .collect();
    assert!(
        names.contains(&"RightWing") && names.contains(&"Body"),
        "{names:?}"
    );
    // The exporter writes six decimals.
    let map = matching(&mesh, &t, 2e-6);
    same_motion(&mesh, &map, &t, 2e-6, "OBJ frames");
    // The wing's faces are Blender's quads, wound the same way.
    let wing = mesh
        .topology
        .groups()
        .iter()
        .find(|g| g.name == "RightWing")
        .unwrap();
    assert_eq!(wing.faces.len(), t.faces.len());
    let back: std::collections::HashMap<usize, usize> =
        map.iter().enumerate().map(|(i, &j)| (j, i)).collect();
    for &f in &wing.faces {
        let ours: Vec<usize> = mesh
            .topology
            .face(f as usize)
            .iter()
            .map(|&v| back[&(v as usize)])
            .collect();
        let same = t.faces.iter().any(|q| {
            q.len() == ours.len()
                && (0..q.len()).any(|r| (0..q.len()).all(|i| q[(i + r) % q.len()] == ours[i]))
        });
        assert!(
            same,
            "face {f}: {ours:?} is not a truth quad in its winding"
        );
    }
}

#[test]
fn a_pc2_cache_with_up_y_forward_z_is_blenders_motion() {
    let t = truth();
    let mesh = pc2::read(
        &dir().join("wing.pc2"),
        &dir().join("wing.obj"),
        &load(up_y_forward_z()),
    )
    .unwrap();
    let same_order: Vec<usize> = (0..t.frames[0].len()).collect();
    same_motion(&mesh, &same_order, &t, 1e-6, "PC2");
}

#[test]
fn an_mdd_cache_is_blenders_motion_in_the_default_axes() {
    let t = truth();
    let options = mdd::MddOptions {
        scale: 1.0,
        flip_normals: false,
        axes: mdd::mdd_axes(),
        dt: None,
        periodic: true,
    };
    let base = dir().join("wing.obj");
    let same_order: Vec<usize> = (0..t.frames[0].len()).collect();
    for (file, rest) in [("wing.mdd", false), ("wing_rest.mdd", true)] {
        let (mesh, info) = mdd::read(&dir().join(file), &base, &options).unwrap();
        assert_eq!(info.dropped_rest_frame, rest, "{file}");
        same_motion(&mesh, &same_order, &t, 1e-6, file);
        // Blender's exporter writes its frame times at its own rate, which
        // stops at 120 frames/s: the scene's 480 must be given.
        assert!(
            (mesh.timing.dt - 1.0 / 120.0).abs() < 1e-9,
            "{file}: {}",
            mesh.timing.dt
        );
        assert_eq!(info.file_dt.map(|d| (1.0 / d).round()), Some(120.0));
    }
}

#[test]
fn a_glb_export_is_blenders_motion_with_its_frame_range_as_the_period() {
    let t = truth();
    let options = GltfOptions {
        animation: None,
        mesh_name: Some("RightWing".into()),
        fps: None,
        periodic: true,
        scale: 1.0,
        flip_normals: false,
        axes: gltf_axes(),
    };
    let (mesh, info) = gltf::read(&dir().join("bird.glb"), &options).unwrap();
    // Keys at frames 1 to 40: 39 intervals, and the period is one more.
    assert_eq!(info.period_end, Some(PeriodEnd::LastBeforeFirst));
    assert!(
        (info.duration - 39.0 / FPS).abs() < 1e-6,
        "{}",
        info.duration
    );
    assert!(
        (mesh.timing.dt - 1.0 / FPS).abs() < 1e-9,
        "{}",
        mesh.timing.dt
    );
    // glTF holds f32 positions and joint matrices.
    let map = matching(&mesh, &t, 1e-5);
    same_motion(&mesh, &map, &t, 1e-5, "glTF");
    assert_eq!(mesh.topology.vertex_count(), t.frames[0].len(), "welded");
    // Triangles, each in a truth quad and wound as it is.
    assert_eq!(mesh.topology.face_count(), 2 * t.faces.len());
    let back: std::collections::HashMap<usize, usize> =
        map.iter().enumerate().map(|(i, &j)| (j, i)).collect();
    let p = &t.frames[0];
    for f in 0..mesh.topology.face_count() {
        let tri: Vec<usize> = mesh
            .topology
            .face(f)
            .iter()
            .map(|&v| back[&(v as usize)])
            .collect();
        let quad = t
            .faces
            .iter()
            .find(|q| tri.iter().all(|v| q.contains(v)))
            .unwrap_or_else(|| panic!("triangle {tri:?} in no quad"));
        let nt = (p[tri[1]] - p[tri[0]]).cross(p[tri[2]] - p[tri[0]]);
        let nq = (p[quad[2]] - p[quad[0]]).cross(p[quad[3]] - p[quad[1]]);
        assert!(
            nt.dot(nq) > 0.0,
            "triangle {tri:?} wound against its quad {quad:?}"
        );
    }
    // As an open clip it ends on its last key: the same 40 frames.
    let (clip, info) = gltf::read(
        &dir().join("bird.glb"),
        &GltfOptions {
            periodic: false,
            ..options
        },
    )
    .unwrap();
    assert_eq!(info.period_end, None);
    same_motion(&clip, &map, &t, 1e-5, "glTF clip");
}

#[test]
fn a_glb_of_an_object_action_and_a_shape_key_action_plays_both() {
    // Blender writes the object's rotation and its shape keys' weights as
    // two animations; by default both are played.
    let t = truth_of("shape_keys_truth.json");
    let mut options = GltfOptions {
        animation: None,
        mesh_name: None,
        fps: None,
        periodic: true,
        scale: 1.0,
        flip_normals: false,
        axes: gltf_axes(),
    };
    let file = dir().join("shape_keys.glb");
    let (mesh, info) = gltf::read(&file, &options).unwrap();
    assert_eq!(info.animation, "KeyAction + RightWingAction");
    assert!(info.left_out.is_empty());
    let map = matching(&mesh, &t, 1e-5);
    same_motion(&mesh, &map, &t, 1e-5, "object and shape keys");
    // Either alone is not the motion: the shape keys alone do not flap,
    // the rotation alone does not bend the tip.
    for (choice, moved) in [("KeyAction", 0.01), ("RightWingAction", 1e-4)] {
        options.animation = Some(gltf::AnimationChoice::parse(choice));
        let (alone, info) = gltf::read(&file, &options).unwrap();
        assert_eq!(info.left_out.len(), 1, "{choice}");
        let off = (0..FRAMES)
            .flat_map(|k| {
                let (alone, t) = (&alone, &t);
                map.iter()
                    .enumerate()
                    .map(move |(i, &j)| (alone.positions(k)[j] - t.frames[k][i]).length())
            })
            .fold(0.0, f64::max);
        assert!(off > moved, "{choice} alone is off by at most {off} m");
    }
}
