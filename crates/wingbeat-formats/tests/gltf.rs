//! glTF in and GLB out, against files the tests build with known answers:
//! a hinged two-bone skinned wing, a morph-target blend, each interpolation,
//! a round trip of our own export, and the failure cases.

use std::f64::consts::FRAC_PI_2;
use std::path::Path;

use glam::{DMat4, DQuat, DVec3};
use serde_json::{json, Value};
use wingbeat_core::synthetic::FlappingWing;
use wingbeat_core::AxisMap;
use wingbeat_formats::glb::{glb_bytes, to_glb, BinBuilder, FaceColouring};
use wingbeat_formats::gltf::{gltf_axes, parse, AnimationChoice, GltfOptions};

fn opts(fps: Option<f64>, periodic: bool) -> GltfOptions {
    GltfOptions {
        animation: None,
        mesh_name: None,
        fps,
        periodic,
        scale: 1.0,
        flip_normals: false,
        // The file's own axes, so that answers are in glTF coordinates.
        axes: AxisMap::IDENTITY,
    }
}

fn near(a: DVec3, b: DVec3, tol: f64, what: &str) {
    assert!((a - b).length() < tol, "{what}: {a} vs {b}");
}

fn file() -> &'static Path {
    Path::new("test.glb")
}

/// A strip along x from 0 to 0.2 m, 0.05 m wide in z: vertices at x = 0,
/// 0.1 and 0.2. The shoulder joint (node 1) is at the origin, the elbow
/// (node 2, its child) at x = 0.1. Vertices at x = 0 follow the shoulder,
/// at x = 0.2 the elbow, at x = 0.1 half each.
fn hinged_wing(elbow_keys: &[(f32, f64)], interpolation: &str, shoulder_step: bool) -> Vec<u8> {
    let mut b = BinBuilder::default();
    let xs = [0.0f32, 0.1, 0.2];
    let mut pos = Vec::new();
    let mut joints = Vec::new();
    let mut weights = Vec::new();
    for &x in &xs {
        for z in [0.0f32, 0.05] {
            pos.extend_from_slice(&[x, 0.0, z]);
            joints.extend_from_slice(&[0u16, 1, 0, 0]);
            let w1 = x / 0.2;
            weights.extend_from_slice(&[1.0 - w1, w1, 0.0, 0.0]);
        }
    }
    let p = b.floats(&pos, "VEC3", 3, true);
    let j = b.u16s(&joints, "VEC4", 4);
    let w = b.floats(&weights, "VEC4", 4, false);
    let idx = b.indices(&[0, 2, 3, 0, 3, 1, 2, 4, 5, 2, 5, 3]);
    // Inverse bind matrices (column-major): identity, and translate(-0.1, 0, 0).
    let mut ibm: Vec<f32> = DMat4::IDENTITY
        .to_cols_array()
        .iter()
        .map(|&v| v as f32)
        .collect();
    ibm.extend(
        DMat4::from_translation(DVec3::new(-0.1, 0.0, 0.0))
            .to_cols_array()
            .iter()
            .map(|&v| v as f32),
    );
    let ib = b.floats(&ibm, "MAT4", 16, false);
    let times: Vec<f32> = elbow_keys.iter().map(|k| k.0).collect();
    let input = b.floats(&times, "SCALAR", 1, true);
    let mut rot = Vec::new();
    for &(_, angle) in elbow_keys {
        let q = DQuat::from_rotation_z(angle);
        let v = [q.x as f32, q.y as f32, q.z as f32, q.w as f32];
        if interpolation == "CUBICSPLINE" {
            rot.extend_from_slice(&[0.0; 4]);
            rot.extend_from_slice(&v);
            rot.extend_from_slice(&[0.0; 4]);
        } else {
            rot.extend_from_slice(&v);
        }
    }
    let output = b.floats(&rot, "VEC4", 4, false);
    let mut samplers =
        vec![json!({"input": input, "output": output, "interpolation": interpolation})];
    let mut channels = vec![json!({"sampler": 0, "target": {"node": 2, "path": "rotation"}})];
    if shoulder_step {
        let t = b.floats(&[0.0, 0.5], "SCALAR", 1, true);
        let q = DQuat::from_rotation_x(30f64.to_radians());
        let o = b.floats(
            &[
                0.0, 0.0, 0.0, 1.0, q.x as f32, q.y as f32, q.z as f32, q.w as f32,
            ],
            "VEC4",
            4,
            false,
        );
        samplers.push(json!({"input": t, "output": o, "interpolation": "STEP"}));
        channels.push(json!({"sampler": 1, "target": {"node": 1, "path": "rotation"}}));
    }
    let doc = json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0, 1]}],
        "nodes": [
            {"name": "wing", "mesh": 0, "skin": 0},
            {"name": "shoulder", "children": [2]},
            {"name": "elbow", "translation": [0.1, 0.0, 0.0]},
        ],
        "skins": [{"joints": [1, 2], "inverseBindMatrices": ib}],
        "meshes": [{"name": "membrane", "primitives": [{"attributes": {"POSITION": p, "JOINTS_0": j, "WEIGHTS_0": w}, "indices": idx}]}],
        "animations": [{"name": "flap", "samplers": samplers, "channels": channels}],
        "buffers": [{"byteLength": b.bin.len()}],
        "bufferViews": b.views,
        "accessors": b.accessors,
    });
    glb_bytes(&doc, &b.bin)
}

/// Where linear blend skinning puts the strip's vertices with the elbow at
/// `theta` about z and the shoulder at `sh` about x (glTF coordinates).
fn hinged_answer(theta: f64, sh: f64) -> Vec<DVec3> {
    let shoulder = DMat4::from_rotation_x(sh);
    let elbow = shoulder
        * DMat4::from_translation(DVec3::new(0.1, 0.0, 0.0))
        * DMat4::from_rotation_z(theta);
    let m1 = elbow * DMat4::from_translation(DVec3::new(-0.1, 0.0, 0.0));
    let mut out = Vec::new();
    for x in [0.0, 0.1, 0.2] {
        for z in [0.0, 0.05] {
            let w1 = x / 0.2;
            let v = DVec3::new(x, 0.0, z);
            out.push(shoulder.transform_point3(v) * (1.0 - w1) + m1.transform_point3(v) * w1);
        }
    }
    out
}

#[test]
fn a_hinged_two_bone_wing_skins_as_computed_by_hand() {
    // Elbow from 0 to 90 degrees over 1 s, LINEAR (slerp: constant rate).
    let bytes = hinged_wing(&[(0.0, 0.0), (1.0, FRAC_PI_2)], "LINEAR", true);
    let (mesh, info) = parse(&bytes, file(), &opts(Some(8.0), false)).unwrap();
    assert_eq!(info.animation, "flap");
    assert_eq!(mesh.frame_count(), 9);
    assert_eq!(info.groups, vec!["membrane/wing".to_string()]);
    assert_eq!(mesh.topology.face_count(), 4);
    for k in 0..9 {
        let t = k as f64 / 8.0;
        let sh = if t >= 0.5 { 30f64.to_radians() } else { 0.0 };
        let want = hinged_answer(FRAC_PI_2 * t, sh);
        for (v, w) in want.iter().enumerate() {
            near(
                mesh.positions(k)[v],
                *w,
                1e-6,
                &format!("frame {k} vertex {v}"),
            );
        }
    }
    // The tip at 90 degrees, by hand: elbow (0.1, 0, 0) plus 0.1 along +y,
    // then the shoulder's 30 degrees about x.
    let tip = mesh.positions(8)[4];
    let c = 30f64.to_radians().cos();
    let s = 30f64.to_radians().sin();
    near(tip, DVec3::new(0.1, 0.1 * c, 0.1 * s), 1e-6, "tip by hand");
}

#[test]
fn a_loop_whose_last_key_is_not_its_first_pose_gets_one_more_key_interval() {
    use wingbeat_formats::period::PeriodEnd;
    let deg = |d: f64| d.to_radians();
    // Four keys a quarter second apart, as Blender exports frames 1 to 4 of
    // a 4-frame cycle: the last is the pose before the first comes round.
    let open = [
        (0.0, 0.0),
        (0.25, deg(40.0)),
        (0.5, deg(80.0)),
        (0.75, deg(40.0)),
    ];
    let bytes = hinged_wing(&open, "LINEAR", false);
    let (mesh, info) = parse(&bytes, file(), &opts(None, true)).unwrap();
    assert_eq!(info.period_end, Some(PeriodEnd::LastBeforeFirst));
    assert_eq!(mesh.frame_count(), 4, "every key is a frame");
    assert!((mesh.timing.dt - 0.25).abs() < 1e-12, "{}", mesh.timing.dt);
    for (k, &(_, angle)) in open.iter().enumerate() {
        for (v, w) in hinged_answer(angle, 0.0).iter().enumerate() {
            near(
                mesh.positions(k)[v],
                *w,
                1e-6,
                &format!("frame {k} vertex {v}"),
            );
        }
    }
    // At twice the rate, the frame after the last key is halfway from its
    // pose back to the first.
    let (mesh, _) = parse(&bytes, file(), &opts(Some(8.0), true)).unwrap();
    assert_eq!(mesh.frame_count(), 8);
    let (last, first) = (hinged_answer(deg(40.0), 0.0), hinged_answer(0.0, 0.0));
    for v in 0..last.len() {
        near(
            mesh.positions(7)[v],
            0.5 * (last[v] + first[v]),
            1e-6,
            "halfway back",
        );
    }
    // The same cycle with a fifth key that closes it: the period is the
    // keys' span, and the closing key is not a frame.
    let closed = [
        (0.0, 0.0),
        (0.25, deg(40.0)),
        (0.5, deg(80.0)),
        (0.75, deg(40.0)),
        (1.0, 0.0),
    ];
    let (mesh, info) = parse(
        &hinged_wing(&closed, "LINEAR", false),
        file(),
        &opts(None, true),
    )
    .unwrap();
    assert_eq!(info.period_end, Some(PeriodEnd::LastIsFirst));
    assert_eq!(mesh.frame_count(), 4);
    assert!((mesh.timing.dt - 0.25).abs() < 1e-12);
    // An open clip ends on its last key, whichever it is.
    let (mesh, info) = parse(&bytes, file(), &opts(None, false)).unwrap();
    assert_eq!(info.period_end, None);
    assert_eq!(mesh.frame_count(), 4);
}

#[test]
fn cubic_spline_rotation_keys_follow_the_hermite_curve() {
    // Zero tangents: the quaternion components follow 3s^2 - 2s^3 between
    // keys, then are normalised.
    let bytes = hinged_wing(&[(0.0, 0.0), (1.0, FRAC_PI_2)], "CUBICSPLINE", false);
    let (mesh, _) = parse(&bytes, file(), &opts(Some(4.0), false)).unwrap();
    let s = 0.25f64;
    let h = 3.0 * s * s - 2.0 * s * s * s;
    let (q0, q1) = (DQuat::IDENTITY, DQuat::from_rotation_z(FRAC_PI_2));
    let q = DQuat::from_xyzw(
        q0.x + h * (q1.x - q0.x),
        q0.y + h * (q1.y - q0.y),
        q0.z + h * (q1.z - q0.z),
        q0.w + h * (q1.w - q0.w),
    )
    .normalize();
    let theta = 2.0 * q.z.atan2(q.w);
    let want = hinged_answer(theta, 0.0);
    near(mesh.positions(1)[4], want[4], 1e-6, "cubic tip at t = 0.25");
}

/// One triangle with two morph targets and a weights channel.
fn morph_triangle(interpolation: &str) -> Vec<u8> {
    let mut b = BinBuilder::default();
    let p = b.floats(
        &[0.0, 0.0, 0.0, 0.1, 0.0, 0.0, 0.0, 0.0, 0.1],
        "VEC3",
        3,
        true,
    );
    let d1 = b.floats(
        &[0.0, 0.02, 0.0, 0.0, 0.04, 0.0, 0.0, 0.0, 0.0],
        "VEC3",
        3,
        true,
    );
    let d2 = b.floats(
        &[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.01, 0.0, 0.0],
        "VEC3",
        3,
        true,
    );
    let t = b.floats(&[0.0, 1.0, 2.0], "SCALAR", 1, true);
    let w: Vec<f32> = if interpolation == "CUBICSPLINE" {
        // (in, value, out) per key, tangents zero.
        vec![
            0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
            0.0,
        ]
    } else {
        vec![0.0, 0.0, 1.0, 0.5, 0.0, 0.0]
    };
    let out = b.floats(&w, "SCALAR", 1, false);
    let doc = json!({
        "asset": {"version": "2.0"},
        "scenes": [{"nodes": [0]}],
        "nodes": [{"name": "panel", "mesh": 0, "translation": [0.0, 1.0, 0.0]}],
        "meshes": [{"name": "sheet", "weights": [0.0, 0.0], "primitives": [{"attributes": {"POSITION": p}, "targets": [{"POSITION": d1}, {"POSITION": d2}]}]}],
        "animations": [{"name": "blend", "samplers": [{"input": t, "output": out, "interpolation": interpolation}], "channels": [{"sampler": 0, "target": {"node": 0, "path": "weights"}}]}],
        "buffers": [{"byteLength": b.bin.len()}],
        "bufferViews": b.views,
        "accessors": b.accessors,
    });
    glb_bytes(&doc, &b.bin)
}

#[test]
fn morph_targets_blend_by_their_weights() {
    // Keys 1 s apart suggest 1 frame/s: two frames over 2 s, too few.
    let e = parse(&morph_triangle("LINEAR"), file(), &opts(None, true))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("the rate of its keys") && e.contains("give --fps"),
        "{e}"
    );
    let (mesh, _) = parse(&morph_triangle("LINEAR"), file(), &opts(Some(4.0), false)).unwrap();
    assert_eq!(mesh.frame_count(), 9);
    // t = 0.5: weights (0.5, 0.25); node translated up by 1.
    let p = mesh.positions(2);
    near(
        p[1],
        DVec3::new(0.1, 1.0 + 0.5 * 0.04, 0.0),
        1e-7,
        "vertex 1 at t = 0.5",
    );
    near(
        p[2],
        DVec3::new(0.25 * 0.01, 1.0, 0.1),
        1e-7,
        "vertex 2 at t = 0.5",
    );
    // t = 1.5: back down the linear ramp to (0.5, 0.25) again.
    near(mesh.positions(6)[1], p[1], 1e-7, "t = 1.5 mirrors t = 0.5");
    // STEP holds the previous key.
    let (mesh, _) = parse(&morph_triangle("STEP"), file(), &opts(Some(4.0), false)).unwrap();
    near(
        mesh.positions(2)[1],
        DVec3::new(0.1, 1.0, 0.0),
        1e-7,
        "STEP at t = 0.5",
    );
    near(
        mesh.positions(5)[1],
        DVec3::new(0.1, 1.04, 0.0),
        1e-7,
        "STEP at t = 1.25",
    );
    // CUBICSPLINE with zero tangents: 3s^2 - 2s^3 = 0.5 at s = 0.5 too, and 0.15625 at 0.25.
    let (mesh, _) = parse(
        &morph_triangle("CUBICSPLINE"),
        file(),
        &opts(Some(4.0), false),
    )
    .unwrap();
    near(
        mesh.positions(1)[1],
        DVec3::new(0.1, 1.0 + 0.15625 * 0.04, 0.0),
        1e-7,
        "cubic at t = 0.25",
    );
}

#[test]
fn our_glb_reads_back_to_the_same_positions() {
    let wing = FlappingWing::blackbird_like(3, 5, 24)
        .unwrap()
        .to_mesh()
        .unwrap();
    let mut read_back = GltfOptions {
        axes: gltf_axes(),
        ..opts(None, true)
    };
    for colour in [false, true] {
        let c = FaceColouring {
            quantity: "face index".into(),
            unit: "-".into(),
            values: (0..wing.topology.face_count()).map(|f| f as f64).collect(),
        };
        let bytes = to_glb(&wing, colour.then_some(&c)).unwrap();
        let (back, info) = parse(&bytes, file(), &read_back).unwrap();
        assert!(info.fps_from_keys);
        assert_eq!(back.frame_count(), 24, "frames from the keys' rate");
        assert!((back.timing.dt - wing.timing.dt).abs() < 1e-9);
        // Welding gives back the original vertices (in first-use order when coloured).
        assert_eq!(back.topology.vertex_count(), wing.topology.vertex_count());
        assert_eq!(back.topology.face_count(), 2 * wing.topology.face_count());
        for k in 0..24 {
            for p in back.positions(k) {
                let d = wing
                    .positions(k)
                    .iter()
                    .map(|q| (*q - *p).length())
                    .fold(f64::MAX, f64::min);
                assert!(
                    d < 1e-6,
                    "frame {k}: read back {p} is {d} m from every original vertex"
                );
            }
        }
        if !colour {
            for k in 0..24 {
                for (a, b) in back.positions(k).iter().zip(wing.positions(k)) {
                    near(*a, *b, 1e-6, "same vertex order");
                }
            }
        }
        // The JSON says what the colours are.
        let text = String::from_utf8_lossy(&bytes);
        assert_eq!(text.contains("\"face_values\""), colour);
    }
    // An open clip writes no wrap-around key.
    let mut clip = wing.clone();
    clip.timing.periodic = false;
    read_back.periodic = false;
    let (back, _) = parse(&to_glb(&clip, None).unwrap(), file(), &read_back).unwrap();
    assert_eq!(back.frame_count(), 24);
}

#[test]
fn animations_and_meshes_are_chosen_by_name_or_index() {
    let bytes = hinged_wing(&[(0.0, 0.0), (1.0, FRAC_PI_2)], "LINEAR", false);
    let mut o = opts(Some(8.0), false);
    o.animation = Some(AnimationChoice::parse("flap"));
    assert!(parse(&bytes, file(), &o).is_ok());
    o.animation = Some(AnimationChoice::parse("0"));
    assert!(parse(&bytes, file(), &o).is_ok());
    o.animation = Some(AnimationChoice::parse("glide"));
    let e = parse(&bytes, file(), &o).unwrap_err().to_string();
    assert!(
        e.contains("no animation named `glide`") && e.contains("0 (flap)"),
        "{e}"
    );
    o.animation = Some(AnimationChoice::Index(3));
    assert!(parse(&bytes, file(), &o)
        .unwrap_err()
        .to_string()
        .contains("no animation 3"));
    o.animation = Some(AnimationChoice::parse("all"));
    assert_eq!(o.animation, Some(AnimationChoice::All));
    assert!(parse(&bytes, file(), &o).is_ok());
    o.animation = None;
    o.mesh_name = Some("membrane".into());
    assert!(parse(&bytes, file(), &o).is_ok());
    o.mesh_name = Some("wing".into());
    assert!(parse(&bytes, file(), &o).is_ok(), "node names match too");
    o.mesh_name = Some("tail".into());
    let e = parse(&bytes, file(), &o).unwrap_err().to_string();
    assert!(e.contains("no mesh or node named `tail`"), "{e}");
}

fn edit(bytes: &[u8], f: impl Fn(&mut Value)) -> Vec<u8> {
    let jlen = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let mut doc: Value = serde_json::from_slice(&bytes[20..20 + jlen]).unwrap();
    let bin = &bytes[20 + jlen + 8..];
    f(&mut doc);
    glb_bytes(&doc, bin)
}

#[test]
fn only_what_moves_the_mesh_sets_the_time_range() {
    // A camera node beside the wing, animated over 5 s by an animation of
    // its own (its keys in a second buffer): left out by default, it does
    // not stretch the wing's 1 s when played along, and alone it moves
    // nothing read.
    use base64::Engine as _;
    let bytes = hinged_wing(&[(0.0, 0.0), (1.0, FRAC_PI_2)], "LINEAR", false);
    let mut b = BinBuilder::default();
    let t = b.floats(&[0.0, 5.0], "SCALAR", 1, true);
    let v = b.floats(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0], "VEC3", 3, false);
    let camera = edit(&bytes, |d| {
        let b64 = base64::engine::general_purpose::STANDARD.encode(&b.bin);
        let buffers = d["buffers"].as_array_mut().unwrap();
        let bi = buffers.len();
        buffers.push(json!({"byteLength": b.bin.len(), "uri": format!("data:application/octet-stream;base64,{b64}")}));
        let (v0, a0) = (
            d["bufferViews"].as_array().unwrap().len(),
            d["accessors"].as_array().unwrap().len(),
        );
        for view in &b.views {
            let mut view = view.clone();
            view["buffer"] = json!(bi);
            d["bufferViews"].as_array_mut().unwrap().push(view);
        }
        for acc in &b.accessors {
            let mut acc = acc.clone();
            acc["bufferView"] = json!(v0 + acc["bufferView"].as_u64().unwrap() as usize);
            d["accessors"].as_array_mut().unwrap().push(acc);
        }
        d["nodes"]
            .as_array_mut()
            .unwrap()
            .push(json!({"name": "camera"}));
        d["scenes"][0]["nodes"]
            .as_array_mut()
            .unwrap()
            .push(json!(3));
        d["animations"].as_array_mut().unwrap().push(json!({
            "name": "pan",
            "samplers": [{"input": a0 + t, "output": a0 + v, "interpolation": "LINEAR"}],
            "channels": [{"sampler": 0, "target": {"node": 3, "path": "translation"}}],
        }));
    });
    // By default only the animations that move what is read play.
    let (mesh, info) = parse(&camera, file(), &opts(Some(8.0), false)).unwrap();
    assert_eq!(info.animation, "flap");
    assert_eq!(info.left_out, ["pan"]);
    assert!((info.duration - 1.0).abs() < 1e-12, "{}", info.duration);
    assert_eq!(mesh.frame_count(), 9);
    // All of them: the camera plays along, and does not stretch the range.
    let mut o = opts(Some(8.0), false);
    o.animation = Some(AnimationChoice::All);
    let (mesh, info) = parse(&camera, file(), &o).unwrap();
    assert_eq!(info.animation, "flap + pan");
    assert!((info.duration - 1.0).abs() < 1e-12, "{}", info.duration);
    assert_eq!(mesh.frame_count(), 9);
    o.animation = Some(AnimationChoice::parse("pan"));
    let e = parse(&camera, file(), &o).unwrap_err().to_string();
    assert!(e.contains("moves none of the meshes read"), "{e}");
}

#[test]
fn animations_of_different_things_play_together_and_alternatives_do_not() {
    // The hinged wing with its elbow animated, plus a second animation of
    // the shoulder: different nodes, so both play by default.
    let bytes = hinged_wing(&[(0.0, 0.0), (1.0, FRAC_PI_2)], "LINEAR", true);
    let split = edit(&bytes, |d| {
        let a = d["animations"][0].clone();
        let mut elbow = a.clone();
        elbow["name"] = json!("elbow");
        elbow["channels"] = json!([a["channels"][0]]);
        let mut shoulder = a.clone();
        shoulder["name"] = json!("shoulder");
        let mut ch = a["channels"][1].clone();
        ch["sampler"] = json!(1);
        shoulder["channels"] = json!([ch]);
        d["animations"] = json!([elbow, shoulder]);
    });
    let (together, info) = parse(&split, file(), &opts(Some(8.0), false)).unwrap();
    assert_eq!(info.animation, "elbow + shoulder");
    assert!(info.left_out.is_empty());
    let (one, _) = parse(&bytes, file(), &opts(Some(8.0), false)).unwrap();
    for k in 0..9 {
        assert_eq!(together.positions(k), one.positions(k), "frame {k}");
    }
    // Two animations of the same rotation are alternatives: the first is
    // played, the other named as left out; `all` refuses them by name.
    let rivals = edit(&bytes, |d| {
        let mut b = d["animations"][0].clone();
        b["name"] = json!("glide");
        d["animations"].as_array_mut().unwrap().push(b);
    });
    let (first, info) = parse(&rivals, file(), &opts(Some(8.0), false)).unwrap();
    assert_eq!(
        (info.animation.as_str(), info.left_out.clone()),
        ("flap", vec!["glide".to_string()])
    );
    assert_eq!(first.positions(8), one.positions(8));
    let mut o = opts(Some(8.0), false);
    o.animation = Some(AnimationChoice::All);
    let e = parse(&rivals, file(), &o).unwrap_err().to_string();
    assert!(
        e.contains("animations `flap` and `glide` both animate node 2's rotation"),
        "{e}"
    );
    // One animation that targets the same thing twice is malformed.
    let twice = edit(&bytes, |d| {
        let c = d["animations"][0]["channels"][0].clone();
        d["animations"][0]["channels"]
            .as_array_mut()
            .unwrap()
            .push(c);
    });
    let e = parse(&twice, file(), &opts(Some(8.0), false))
        .unwrap_err()
        .to_string();
    assert!(e.contains("node 2's rotation is animated twice"), "{e}");
}

#[test]
fn bad_files_are_clear_errors_that_name_the_file() {
    let good = hinged_wing(&[(0.0, 0.0), (1.0, FRAC_PI_2)], "LINEAR", false);
    let o = opts(Some(8.0), false);
    let err = |b: &[u8]| parse(b, file(), &o).unwrap_err().to_string();
    let e = err(b"not a gltf at all");
    assert!(
        e.starts_with("test.glb:") && e.contains("not a valid glTF"),
        "{e}"
    );
    let e = err(&good[..good.len() - 40]);
    assert!(e.starts_with("test.glb:"), "{e}");
    let e = err(&edit(&good, |d| {
        d.as_object_mut().unwrap().remove("animations");
    }));
    assert!(e.contains("has no animations"), "{e}");
    let e = err(&edit(&good, |d| d["accessors"][0]["count"] = json!(1000)));
    assert!(e.contains("accessor 0 runs past"), "{e}");
    let e = err(&edit(&good, |d| {
        d["meshes"][0]["primitives"][0]["mode"] = json!(1)
    }));
    assert!(e.contains("membrane/wing") && e.contains("mode"), "{e}");
    let e = err(&edit(&good, |d| {
        d["accessors"][0]["componentType"] = json!(5122);
        d["accessors"][0]["normalized"] = json!(true);
    }));
    assert!(
        e.contains("membrane/wing") && e.contains("not quantized"),
        "{e}"
    );
    let e = err(&edit(&good, |d| d["accessors"][4]["type"] = json!("MAT3")));
    assert!(e.contains("inverse bind matrices"), "{e}");
    let e = err(&edit(&good, |d| {
        d["buffers"][0]["byteLength"] = json!(1_000_000)
    }));
    assert!(e.contains("buffer 0 has"), "{e}");
    let e = parse(&good, file(), &opts(Some(1.0), true))
        .unwrap_err()
        .to_string();
    assert!(e.contains("give --fps"), "{e}");
    let e = parse(&good, file(), &opts(Some(-3.0), true))
        .unwrap_err()
        .to_string();
    assert!(e.contains("--fps must be positive"), "{e}");
}

#[test]
fn gltf_axes_map_y_up_z_forward_to_ours() {
    let a = gltf_axes();
    // glTF +z (forward) is our +x; glTF +y is up; glTF -x (right) is our +z.
    near(a.apply(DVec3::Z), DVec3::X, 1e-15, "forward");
    near(a.apply(DVec3::Y), DVec3::Y, 1e-15, "up");
    near(a.apply(-DVec3::X), DVec3::Z, 1e-15, "right");
}

#[test]
fn corrupted_files_never_panic() {
    for good in [
        hinged_wing(&[(0.0, 0.0), (1.0, FRAC_PI_2)], "CUBICSPLINE", true),
        sparse_morph_triangle([0, 1]),
    ] {
        corrupt(&good);
    }
}

fn corrupt(good: &[u8]) {
    let good = good.to_vec();
    let o = opts(Some(8.0), false);
    // Every third byte, each set to a few values; truncation at every
    // seventh length.
    let mut seed = 12345u64;
    for i in (0..good.len()).step_by(3) {
        for v in [0u8, 0xff, 0x7f] {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1);
            let mut b = good.clone();
            b[i] = v ^ (seed >> 59) as u8;
            if let Ok((mesh, _)) = parse(&b, file(), &o) {
                for k in 0..mesh.frame_count() {
                    assert!(mesh.positions(k).iter().all(|p| p.is_finite()));
                }
            }
        }
    }
    for n in (0..good.len()).step_by(7) {
        let _ = parse(&good[..n], file(), &o);
    }
}

#[test]
fn a_gltf_reads_its_buffer_from_a_file_or_a_data_uri() {
    use base64::Engine as _;
    let glb = morph_triangle("LINEAR");
    let jlen = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
    let mut doc: Value = serde_json::from_slice(&glb[20..20 + jlen]).unwrap();
    let bin = glb[20 + jlen + 8..].to_vec();
    let (want, _) = parse(&glb, file(), &opts(Some(4.0), false)).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    // A .gltf beside its .bin.
    doc["buffers"][0]["uri"] = json!("sheet.bin");
    std::fs::write(tmp.path().join("sheet.bin"), &bin).unwrap();
    let path = tmp.path().join("sheet.gltf");
    std::fs::write(&path, serde_json::to_vec(&doc).unwrap()).unwrap();
    let (got, _) = wingbeat_formats::gltf::read(&path, &opts(Some(4.0), false)).unwrap();
    assert_eq!(got.flat_positions(), want.flat_positions());
    // The same buffer inline.
    let b64 = base64::engine::general_purpose::STANDARD.encode(&bin);
    doc["buffers"][0]["uri"] = json!(format!("data:application/octet-stream;base64,{b64}"));
    let (got, _) = parse(
        &serde_json::to_vec(&doc).unwrap(),
        &path,
        &opts(Some(4.0), false),
    )
    .unwrap();
    assert_eq!(got.flat_positions(), want.flat_positions());
    // A missing .bin names it.
    doc["buffers"][0]["uri"] = json!("gone.bin");
    let e = parse(
        &serde_json::to_vec(&doc).unwrap(),
        &path,
        &opts(Some(4.0), false),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("gone.bin"), "{e}");
}

/// The morph triangle with its first target as a sparse accessor without a
/// buffer view (zeros, with two vertices set), as Blender writes shape keys.
fn sparse_morph_triangle(indices: [u16; 2]) -> Vec<u8> {
    let dense = morph_triangle("LINEAR");
    let jlen = u32::from_le_bytes(dense[12..16].try_into().unwrap()) as usize;
    let mut doc: Value = serde_json::from_slice(&dense[20..20 + jlen]).unwrap();
    let mut b = BinBuilder {
        bin: dense[20 + jlen + 8..].to_vec(),
        views: doc["bufferViews"].as_array().unwrap().clone(),
        accessors: doc["accessors"].as_array().unwrap().clone(),
    };
    let iv = b.raw_view(&[indices[0].to_le_bytes(), indices[1].to_le_bytes()].concat());
    let vals: Vec<u8> = [0.0f32, 0.02, 0.0, 0.0, 0.04, 0.0]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let vv = b.raw_view(&vals);
    b.accessors.push(json!({
        "componentType": 5126, "count": 3, "type": "VEC3",
        "min": [0.0, 0.0, 0.0], "max": [0.0, 0.04, 0.0],
        "sparse": {"count": 2, "indices": {"bufferView": iv, "componentType": 5123}, "values": {"bufferView": vv}},
    }));
    doc["meshes"][0]["primitives"][0]["targets"][0]["POSITION"] = json!(b.accessors.len() - 1);
    doc["bufferViews"] = json!(b.views);
    doc["accessors"] = json!(b.accessors);
    doc["buffers"][0]["byteLength"] = json!(b.bin.len());
    glb_bytes(&doc, &b.bin)
}

#[test]
fn sparse_morph_targets_read_as_their_dense_equivalent() {
    let o = opts(Some(4.0), false);
    let (dense, _) = parse(&morph_triangle("LINEAR"), file(), &o).unwrap();
    let (sparse, _) = parse(&sparse_morph_triangle([0, 1]), file(), &o).unwrap();
    assert_eq!(sparse.flat_positions(), dense.flat_positions());
    // Indices out of order or past the end are refused, not misread.
    for bad in [[1, 0], [0, 3]] {
        let e = parse(&sparse_morph_triangle(bad), file(), &o)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("sparse index 1") && e.contains("must increase"),
            "{bad:?}: {e}"
        );
    }
}

#[test]
fn vertices_that_meet_at_rest_but_move_apart_are_not_welded() {
    // Two triangles whose vertices 1 and 3 coincide in the first frame and
    // part in the others (a slit that opens): same position, other offsets.
    let frame = |k: usize| {
        let gap = 0.01 * k as f64;
        vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(0.1, 0.0, 0.0),
            DVec3::new(0.0, 0.0, 0.1),
            DVec3::new(0.1, gap, 0.0),
            DVec3::new(0.1, 0.0, 0.1),
        ]
    };
    let topology = wingbeat_core::Topology::new(5, &[vec![0, 1, 2], vec![3, 4, 2]]).unwrap();
    let timing = wingbeat_core::Timing {
        dt: 0.01,
        periodic: true,
    };
    let mesh =
        wingbeat_core::AnimatedMesh::new(topology, (0..4).map(frame).collect(), timing).unwrap();
    let bytes = to_glb(&mesh, None).unwrap();
    let read = GltfOptions {
        axes: gltf_axes(),
        ..opts(None, true)
    };
    let (back, _) = parse(&bytes, file(), &read).unwrap();
    assert_eq!(back.topology.vertex_count(), 5);
    let p = back.positions(3);
    let (a, b) = (
        p[back.topology.face(0)[1] as usize],
        p[back.topology.face(1)[0] as usize],
    );
    assert!((a - b).length() > 0.02, "{a} {b}");
}

#[test]
fn a_written_glb_file_is_the_same_bytes_as_to_glb() {
    let wing = FlappingWing::blackbird_like(3, 5, 7)
        .unwrap()
        .to_mesh()
        .unwrap();
    let dir = tempfile::tempdir().unwrap();
    for colour in [false, true] {
        let c = FaceColouring {
            quantity: "face index".into(),
            unit: "-".into(),
            values: (0..wing.topology.face_count()).map(|f| f as f64).collect(),
        };
        let c = colour.then_some(&c);
        let path = dir.path().join("w.glb");
        wingbeat_formats::glb::write_glb(&wing, c, &path).unwrap();
        let bytes = to_glb(&wing, c).unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), bytes);
        // The container's length field and 4-byte chunks.
        assert_eq!(
            u32::from_le_bytes(bytes[8..12].try_into().unwrap()) as usize,
            bytes.len()
        );
        assert_eq!(bytes.len() % 4, 0);
    }
}
