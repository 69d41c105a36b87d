//! Inverse kinematics against the rig's own forward kinematics, panels,
//! and the seeded noise study.

use glam::DVec3;
use wingbeat_bird::virtual_markers::{MarkerModel, MARKER_NAMES};
use wingbeat_bird::Scenario;
use wingbeat_core::Timing;
use wingbeat_mocap::{ik, noise, panels, MarkerSet};

/// Virtual markers of the built-in wingbeat, as a marker file would hold them.
fn rig_markers() -> (
    wingbeat_bird::BirdWing,
    MarkerSet,
    Vec<wingbeat_bird::rig::JointAngles>,
) {
    let wing = Scenario::blackbird().wing(&[]).unwrap();
    let model = MarkerModel::new(&wing).unwrap();
    let n = wing.wingbeat.frames;
    let mut data = Vec::new();
    let mut truth = Vec::new();
    for k in 0..n {
        let a = wing.wingbeat.angles(k as f64 / n as f64);
        data.extend(model.at(&wing, &a, 0.0, 0.0));
        truth.push(a);
    }
    let names = MARKER_NAMES.iter().map(|s| format!("M_{s}")).collect();
    (wing, MarkerSet::new(names, wing_dt(), data).unwrap(), truth)
}

fn wing_dt() -> f64 {
    0.083 / 42.0
}

fn full_map(set: &MarkerSet) -> ik::MarkerMap {
    let spec: Vec<String> = MARKER_NAMES.iter().map(|s| format!("{s}=M_{s}")).collect();
    ik::parse_map(&spec.join(","), set).unwrap()
}

#[test]
fn ik_recovers_the_rigs_own_joint_angles() {
    let (wing, set, truth) = rig_markers();
    let fit = ik::fit(&wing, &set, &full_map(&set)).unwrap();
    for (k, (got, want)) in fit.angles.iter().zip(&truth).enumerate() {
        let (g, w) = (ik::degrees(got), ik::degrees(want));
        for i in 0..7 {
            assert!(
                (g[i] - w[i]).abs() < 0.01,
                "frame {k}, angle {i}: {} vs {}",
                g[i],
                w[i]
            );
        }
    }
    assert!(
        fit.frame_rms_m.iter().all(|&r| r < 1e-6),
        "{:?}",
        fit.frame_rms_m
    );
}

#[test]
fn ik_with_marker_noise_stays_close_and_reports_the_residual() {
    let (wing, set, truth) = rig_markers();
    let noisy = noise::perturbed(&set, 0.0005, 7);
    let fit = ik::fit(&wing, &noisy, &full_map(&noisy)).unwrap();
    let mut worst: f64 = 0.0;
    for (got, want) in fit.angles.iter().zip(&truth) {
        let (g, w) = (ik::degrees(got), ik::degrees(want));
        // The big angles that set the wing's pose: shoulder elevation, elbow, wrist extension.
        for i in [0, 3, 4] {
            worst = worst.max((g[i] - w[i]).abs());
        }
    }
    assert!(
        worst < 5.0,
        "worst angle error {worst} deg with 0.5 mm noise"
    );
    for (name, r) in &fit.residual_rms_m {
        if name == "shoulder" {
            // Every position is taken relative to the shoulder.
            assert_eq!(*r, 0.0);
        } else {
            assert!(*r > 0.0 && *r < 0.002, "{name}: residual {r} m");
        }
    }
}

#[test]
fn ik_names_missing_markers() {
    let (_, set, _) = rig_markers();
    assert!(
        ik::parse_map("shoulder=M_shoulder,wrist=Nope,wingtip=M_wingtip", &set)
            .unwrap_err()
            .to_string()
            .contains("`Nope` is not in the file")
    );
    assert!(
        ik::parse_map("shoulder=M_shoulder,knee=M_wrist,wingtip=M_wingtip", &set)
            .unwrap_err()
            .to_string()
            .contains("not a rig marker")
    );
}

#[test]
fn noise_is_reproducible_with_a_seed() {
    let (_, set, _) = rig_markers();
    assert_eq!(
        noise::perturbed(&set, 0.001, 3),
        noise::perturbed(&set, 0.001, 3)
    );
    assert_ne!(
        noise::perturbed(&set, 0.001, 3),
        noise::perturbed(&set, 0.001, 4)
    );
    let d = noise::perturbed(&set, 0.001, 3);
    let diffs: Vec<f64> = d
        .data
        .iter()
        .zip(&set.data)
        .map(|(a, b)| a.x - b.x)
        .collect();
    let (m, sd) = noise::mean_sd(&diffs);
    assert!(m.abs() < 3e-4 && (sd - 0.001).abs() < 2e-4, "{m} {sd}");
}

#[test]
fn panels_become_a_subdivided_mesh_with_bilinear_positions() {
    let names = vec!["A".into(), "B".into(), "C".into(), "D".into(), "E".into()];
    let quad = [
        DVec3::ZERO,
        DVec3::new(0.0, 0.0, 0.1),
        DVec3::new(-0.05, 0.0, 0.1),
        DVec3::new(-0.05, 0.0, 0.0),
        DVec3::new(-0.02, 0.0, 0.2),
    ];
    let data: Vec<DVec3> = (0..4)
        .flat_map(|k| quad.iter().map(move |p| *p + DVec3::X * (0.01 * k as f64)))
        .collect();
    let set = MarkerSet::new(names, 0.005, data).unwrap();
    let p = panels::parse("A,B,C,D;B,E,C").unwrap();
    let (mesh, turned) = panels::mesh(
        &set,
        &p,
        3,
        Timing {
            dt: 0.005,
            periodic: false,
        },
        true,
    )
    .unwrap();
    // A (0,0,0) -> B (+z) -> C: the quad's normal points down as given, so it is turned.
    assert_eq!(turned, vec![0, 1]);
    for f in mesh.topology.faces() {
        assert!(
            wingbeat_core::geometry::polygon(mesh.positions(0), f)
                .normal()
                .y
                > 0.0
        );
    }
    assert_eq!(mesh.topology.face_count(), 9 + 9);
    let area: f64 = mesh
        .topology
        .faces()
        .map(|f| wingbeat_core::geometry::polygon(mesh.positions(0), f).area())
        .sum();
    assert!(
        (area - (0.1 * 0.05 + 0.5 * 0.1 * 0.05)).abs() < 1e-12,
        "{area}"
    );
    assert!(panels::parse("A,B").is_err());
    let e = panels::mesh(
        &set,
        &panels::parse("A,B,Z").unwrap(),
        1,
        Timing {
            dt: 0.005,
            periodic: false,
        },
        true,
    )
    .unwrap_err();
    assert!(
        e.to_string().contains("marker `Z` is not in the file"),
        "{e}"
    );
    // No split, and one too fine to hold, are refused by name.
    for n in [0, panels::MAX_SUBDIVIDE + 1, usize::MAX] {
        let t = Timing {
            dt: 0.005,
            periodic: false,
        };
        let e = panels::mesh(&set, &p, n, t, true).unwrap_err().to_string();
        assert!(e.starts_with("--subdivide: must be 1 to 200"), "{e}");
    }
}
