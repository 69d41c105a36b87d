//! Stages written by Pixar's USD library (`usd-core`, the library
//! Houdini, Maya and Omniverse write USD with), read against that
//! library's own UsdSkel skinning of them.
//!
//! `examples/usd_wing/` was made by `scripts/usd/make_fixtures.py`: a
//! skinned flapping wing as binary and text stages, the same stage with the
//! skinning baked into its points by `UsdSkel.BakeSkinning`, and
//! `truth.json`, the points UsdSkel's skinning query computes at every
//! time code (in the stage's axes: z up, the bird facing -y).

mod common;

use std::path::{Path, PathBuf};

use wingbeat_core::{AnimatedMesh, DVec3};
use wingbeat_formats::period::PeriodEnd;
use wingbeat_formats::usd::{read, UsdInfo, UsdOptions};

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/usd_wing")
}

/// UsdSkel's points at every time code, mapped by hand from the stage's
/// axes to wingbeat's: x = -y, y = z, z = -x.
fn truth() -> Vec<Vec<DVec3>> {
    truth_of("truth.json")
}

fn truth_of(file: &str) -> Vec<Vec<DVec3>> {
    let text = std::fs::read_to_string(dir().join(file)).unwrap();
    common::z_up_frames(&serde_json::from_str(&text).unwrap())
}

fn read_stage(file: &str) -> (AnimatedMesh, UsdInfo) {
    let options = UsdOptions {
        mesh_name: None,
        fps: None,
        periodic: true,
        scale: None,
        flip_normals: false,
        axes: None,
    };
    read(&dir().join(file), &options).unwrap()
}

fn same_points(mesh: &AnimatedMesh, truth: &[Vec<DVec3>], what: &str) {
    assert_eq!(mesh.frame_count(), truth.len(), "{what}: frames");
    for (k, frame) in truth.iter().enumerate() {
        for (i, want) in frame.iter().enumerate() {
            let got = mesh.positions(k)[i];
            // UsdSkel skins in 32 bits; wingbeat in 64.
            assert!(
                (got - *want).length() < 1e-6,
                "{what}: frame {k}, point {i}: {got} vs {want}"
            );
        }
    }
}

#[test]
fn a_skinned_stage_is_posed_as_usdskel_poses_it() {
    let t = truth();
    for file in ["skinned.usdc", "skinned.usda", "skinned.usdz"] {
        let (mesh, info) = read_stage(file);
        assert_eq!(info.skinned.len(), 1, "{file}: {:?}", info.skinned);
        assert!(info.skinned[0].starts_with("/Bird/RightWing by skeleton /Bird/Skeleton"));
        // Time codes 1 to 40, the last pose the one before the first.
        assert_eq!(info.period_end, Some(PeriodEnd::LastBeforeFirst));
        assert!((mesh.timing.dt - 1.0 / 480.0).abs() < 1e-12);
        same_points(&mesh, &t, file);
    }
}

#[test]
fn between_time_codes_the_animation_is_interpolated_as_usdskel_does() {
    // At 960 frames/s, an open clip from time code 1 to 40: every half
    // code, where the library interpolates translations linearly and
    // rotations spherically.
    let options = UsdOptions {
        mesh_name: None,
        fps: Some(960.0),
        periodic: false,
        scale: None,
        flip_normals: false,
        axes: None,
    };
    let (mesh, _) = read(&dir().join("skinned.usdc"), &options).unwrap();
    same_points(&mesh, &truth_of("truth_halves.json"), "half time codes");
}

#[test]
fn a_stage_baked_by_usdskel_reads_as_its_points() {
    // BakeSkinning leaves the binding on the mesh but turns the SkelRoot
    // into an Xform: USD no longer skins it, and neither does wingbeat
    // (skinning the baked points again would move them twice).
    let (mesh, info) = read_stage("baked.usdc");
    assert!(info.skinned.is_empty(), "{:?}", info.skinned);
    assert_eq!(info.unskinned_outside_root, ["/Bird/RightWing"]);
    same_points(&mesh, &truth(), "baked");
}

#[test]
fn a_blend_shape_under_the_joints_is_posed_as_usdskel_bakes_it() {
    // A sparse blend shape with an animated weight, then the joints:
    // against the points the library's BakeSkinning writes.
    let (mesh, info) = read_stage("shapes.usdc");
    assert!(
        info.skinned[0].contains("blend shapes Bend"),
        "{:?}",
        info.skinned
    );
    let baked = truth_of("shapes_truth.json");
    same_points(&mesh, &baked, "blend shape and joints");
    // The shape moves the tip: without it the points are the joints' alone.
    let off = baked
        .iter()
        .zip(truth())
        .flat_map(|(a, b)| {
            a.iter()
                .zip(b)
                .map(|(p, q)| (*p - q).length())
                .collect::<Vec<_>>()
        })
        .fold(0.0, f64::max);
    assert!(
        (off - 0.005).abs() < 1e-4,
        "the shape moves the tip {off} m"
    );
}

#[test]
fn nested_transform_ops_place_points_as_usdgeom_does() {
    // Translate, a pivot and its inverse, an animated rotateXYZ, scale,
    // orient, an animated matrix op, rotateZYX and a suffixed rotateY,
    // in three nested Xforms, against UsdGeom.XformCache.
    let text = std::fs::read_to_string(dir().join("xforms_truth.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let options = UsdOptions {
        mesh_name: None,
        fps: None,
        periodic: false,
        // The stage's own units and axes, to compare with its points.
        scale: Some(1.0),
        flip_normals: false,
        axes: Some(wingbeat_core::AxisMap::IDENTITY),
    };
    let (mesh, _) = read(&dir().join("xforms.usdc"), &options).unwrap();
    let frames = v["frames"].as_array().unwrap();
    assert_eq!(mesh.frame_count(), frames.len());
    for (k, f) in frames.iter().enumerate() {
        for (i, p) in f.as_array().unwrap().iter().enumerate() {
            let want = DVec3::new(
                p[0].as_f64().unwrap(),
                p[1].as_f64().unwrap(),
                p[2].as_f64().unwrap(),
            );
            let got = mesh.positions(k)[i];
            // The ops hold 32-bit values, which USD and wingbeat may turn
            // into matrices at different precisions.
            assert!(
                (got - want).length() < 1e-6 * want.length().max(1.0),
                "time code {k}, point {i}: {got} vs {want}"
            );
        }
    }
}
