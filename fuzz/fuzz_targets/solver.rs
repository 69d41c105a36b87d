//! The solver on whatever polygons an OBJ frame holds, moved rigidly and
//! warped over three to six frames: finite results or an error, for both
//! presets and both element rules, and never a NaN.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use wingbeat_core::{
    AnimatedMesh, DVec3, ElementRule, ForceModel, Preset, SolveOptions, Timing, Topology,
};

fuzz_target!(|input: (u8, &str)| {
    let (shape, text) = input;
    let Ok(f) = wingbeat_formats::obj::parse(text, Path::new("fuzz.obj")) else {
        return;
    };
    if f.faces.is_empty() || f.vertices.len() > 4096 {
        return;
    }
    let Ok(topology) = Topology::with_groups(f.vertices.len(), &f.faces, f.groups.clone()) else {
        return;
    };
    let frames = 3 + usize::from(shape % 4);
    let positions: Vec<Vec<DVec3>> = (0..frames)
        .map(|k| {
            let t = k as f64 / frames as f64;
            let (s, c) = (t * std::f64::consts::TAU).sin_cos();
            f.vertices
                .iter()
                .map(|v| DVec3::new(v.x, v.y * c - v.z * s * 0.3, v.z + 0.01 * s * v.x))
                .collect()
        })
        .collect();
    let timing = Timing {
        dt: 0.002,
        periodic: shape & 4 == 0,
    };
    let Ok(mesh) = AnimatedMesh::new(topology, positions, timing) else {
        return;
    };
    for (preset, element) in [
        (Preset::Thesis, ElementRule::Square),
        (Preset::ThinPlate, ElementRule::Strip),
    ] {
        let options = SolveOptions {
            flight_velocity: DVec3::new(f64::from(shape) * 0.05, 0.0, 0.0),
            model: ForceModel {
                preset,
                element,
                ..Default::default()
            },
            ..Default::default()
        };
        if let Ok(a) = wingbeat_core::analyze(&mesh, &options) {
            assert!(a.total_impulse().is_finite());
            assert!(a.frames.iter().all(|fr| fr.forces.total().is_finite()));
        }
    }
});
