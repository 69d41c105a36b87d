//! Prints the built-in blackbird's extended-wing dimensions and the study's
//! lift ratios (a quick look; the tests check the ranges).
use wingbeat_bird::{study, Case, Loaded, Scenario};
use wingbeat_core::geometry::polygon;

fn main() {
    let s = Scenario::blackbird();
    let wing = s.wing(&[]).unwrap();
    let rest = wing.extended();
    let total: f64 = wing
        .topology
        .faces()
        .map(|f| polygon(&rest, f).area())
        .sum();
    let (reach, counted) = wing.extended_size(s.occlusion.distance_m);
    println!(
        "faces {} reach {:.1} mm, area all {:.1} cm2, counted {:.1} cm2, mean chord {:.1} mm",
        wing.topology.face_count(),
        reach * 1e3,
        total * 1e4,
        counted * 1e4,
        counted / reach * 1e3
    );
    let w = study::weight(&s);
    for case in Case::ALL {
        let r = study::run_case(&s, case, &Loaded::default(), false).unwrap();
        let a = &r.analysis;
        let sh = a.vertical_shares().unwrap();
        println!("{:<28} I_y {:.3e}  F_y {:.3}  r {:.3}  shares L {:.2} D {:.2} A {:.2} R {:.2}  warnings {:?}", case.title(), a.total_impulse().y, a.mean_force().total().y, a.lift_ratio(w), sh[0], sh[1], sh[2], sh[3], a.warnings.messages());
    }
}
