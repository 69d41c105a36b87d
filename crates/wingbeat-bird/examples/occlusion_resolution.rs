//! How the counted area of the extended wing depends on the feather mesh's resolution.
use wingbeat_bird::{occlusion, Scenario};
use wingbeat_core::geometry::polygon;
fn main() {
    for (nc, ns) in [(4, 12), (8, 24), (16, 48)] {
        let mut s = Scenario::blackbird();
        s.bird.chordwise = nc;
        s.bird.spanwise = ns;
        let wing = s.wing(&[]).unwrap();
        let rest = wing.extended();
        let unc = occlusion::uncovered(&wing.topology, &rest, s.occlusion.distance_m);
        let counted: f64 = wing
            .topology
            .faces()
            .zip(&unc)
            .filter(|(_, &u)| u)
            .map(|(f, _)| polygon(&rest, f).area_vector.y.abs())
            .sum();
        println!("{nc}x{ns}: counted projected area {:.2} cm2", counted * 1e4);
    }
}
