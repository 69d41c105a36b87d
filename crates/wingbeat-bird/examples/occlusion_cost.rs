//! Time of posing, occlusion and the force solve for the blackbird.
use std::time::Instant;
use wingbeat_bird::{occlusion, Scenario};
use wingbeat_core::{analyze_with, SolveOptions};
fn main() {
    for (nc, ns) in [(4, 12), (8, 30)] {
        let mut s = Scenario::blackbird();
        s.bird.chordwise = nc;
        s.bird.spanwise = ns;
        let wing = s.wing(&[]).unwrap();
        let t = Instant::now();
        let mesh = wing.to_mesh().unwrap();
        let pose = t.elapsed();
        let t = Instant::now();
        let mask = occlusion::mask(&mesh.topology, &mesh, s.occlusion.distance_m);
        let occ = t.elapsed();
        let o = SolveOptions {
            model: s.force_model(None).unwrap(),
            flight_velocity: s.flight_velocity(),
            per_face: false,
        };
        let t = Instant::now();
        analyze_with(&mesh.topology, &mesh, mesh.timing, &o, Some(&mask)).unwrap();
        let solve = t.elapsed();
        println!(
            "{nc}x{ns} ({} faces): pose {:?}, occlusion {:?}, solve {:?}",
            mesh.topology.face_count(),
            pose,
            occ,
            solve
        );
    }
}
