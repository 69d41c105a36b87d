//! The angle-driven wing against closed forms: a revolving wing at constant
//! stroke rate and fixed pitch, and a symmetric hovering wingbeat.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, TAU};

use wingbeat_core::geometry::polygon;
use wingbeat_core::planform::{Planform, PlanformShape};
use wingbeat_core::stroke::{AngleDrivenWing, AngleSeries, StrokeKinematics};
use wingbeat_core::*;

fn options(preset: Preset) -> SolveOptions {
    SolveOptions {
        model: ForceModel {
            preset,
            ..ForceModel::default()
        },
        flight_velocity: DVec3::ZERO,
        per_face: false,
    }
}

fn kinematics(stroke: AngleSeries, pitch: AngleSeries, frames: usize) -> StrokeKinematics {
    StrokeKinematics {
        frequency: 10.0,
        frames,
        stroke_plane: 0.0,
        hinge: DVec3::ZERO,
        stroke,
        deviation: AngleSeries::constant(0.0),
        pitch,
    }
}

/// A rectangle whose chord is centred on the pitch axis, so that every face
/// of a revolving wing meets the flow at the pitch angle exactly.
fn rectangle(ns: usize) -> (Planform, usize) {
    let p = Planform::new(PlanformShape::Rectangle, 0.05, 0.015, 0.005, 0.5).unwrap();
    (p, ns)
}

#[test]
fn a_revolving_wing_gives_the_revolving_wing_lift() {
    let alpha = 30f64.to_radians();
    let (cl, _) = CoefficientModel::thesis().eval(alpha);
    let (planform, ns) = rectangle(40);
    let frames = 120;
    let wing = AngleDrivenWing::new(
        planform.clone(),
        1,
        ns,
        kinematics(
            AngleSeries::Harmonic {
                mean: 0.0,
                revolutions: 1,
                cos: vec![],
                sin: vec![],
            },
            AngleSeries::constant(alpha),
            frames,
        ),
    )
    .unwrap();
    let omega = TAU * 10.0;
    let r = wing.analyze(&options(Preset::ThinPlate)).unwrap();
    let fy = r.mean_force().total().y;
    // The mesh's own sum of A r^2, with the central difference's known
    // factor (sin x / x)^2, x = omega dt: exact.
    let pos = wing.frame(0);
    let sum_ar2: f64 = wing
        .topology
        .faces()
        .map(|f| {
            let g = polygon(&pos, f);
            g.area() * (g.centroid.x.powi(2) + g.centroid.z.powi(2))
        })
        .sum();
    let x = omega * wing.kinematics.timing().dt;
    let discrete = 0.5 * 1.225 * cl * omega * omega * sum_ar2 * (x.sin() / x).powi(2);
    assert!(
        (fy - discrete).abs() < 1e-9 * discrete,
        "{fy} vs {discrete}"
    );
    // Against the planform's closed form S r2^2 (root 5 mm from the hinge):
    // with the frames' known factor, the strips' centroid rule is the only
    // difference (Delta r^2 / (12 r2^2) = 1.2e-4 here).
    let m = planform.moments();
    let theory = 0.5 * 1.225 * cl * omega * omega * m.area * m.r2 * m.r2 * (x.sin() / x).powi(2);
    assert!((fy - theory).abs() < 2e-4 * theory, "{fy} vs {theory}");
    // Steady revolution: every frame carries the same force magnitude, and
    // the thin-plate unsteady terms vanish.
    for f in &r.frames {
        assert!((f.forces.total().y - fy).abs() < 1e-9 * fy);
        assert!(f.forces.added_mass.length() < 1e-9 * fy);
        assert!(f.forces.rotational.length() < 1e-9 * fy);
    }
}

/// A symmetric hovering wingbeat in a horizontal stroke plane:
/// `phi = 60 cos(2 pi p)` deg and `eta = 90 + 45 sin(2 pi p)` deg, so the
/// leading edge leads each half-stroke at 45 degrees, and the back stroke is
/// the mirror image of the forward stroke.
fn hover(frames: usize, shape: PlanformShape) -> AngleDrivenWing {
    let planform = Planform::new(shape, 0.05, 0.015, 0.0, 0.25).unwrap();
    AngleDrivenWing::new(
        planform,
        4,
        20,
        kinematics(
            AngleSeries::Harmonic {
                mean: 0.0,
                revolutions: 0,
                cos: vec![60f64.to_radians()],
                sin: vec![],
            },
            AngleSeries::Harmonic {
                mean: FRAC_PI_2,
                revolutions: 0,
                cos: vec![],
                sin: vec![FRAC_PI_4],
            },
            frames,
        ),
    )
    .unwrap()
}

#[test]
fn a_hovering_wing_reverses_and_its_half_strokes_mirror() {
    for preset in [Preset::Thesis, Preset::ThinPlate] {
        for shape in [PlanformShape::Rectangle, PlanformShape::SemiEllipse] {
            let wing = hover(100, shape.clone());
            let r = wing.analyze(&options(preset)).unwrap();
            let f = r.mean_force().total();
            assert!(f.y > 0.0, "{preset:?} {shape:?}: hovering wing lifts ({f})");
            // The back stroke mirrors the forward one in x: no mean thrust.
            assert!(
                f.x.abs() < 1e-9 * f.y,
                "{preset:?} {shape:?}: mean F_x {} against F_y {}",
                f.x,
                f.y
            );
            // Frame k and frame k + 50 are mirror images in x.
            for k in [3usize, 20, 41] {
                let (a, b) = (&r.frames[k].forces, &r.frames[k + 50].forces);
                let (ta, tb) = (a.total(), b.total());
                assert!(
                    (ta.x + tb.x).abs() < 1e-9 * ta.length().max(1e-12)
                        && (ta.y - tb.y).abs() < 1e-9 * ta.length().max(1e-12),
                    "frames {k} and {}: {ta} vs {tb}",
                    k + 50
                );
            }
            for fr in &r.frames {
                assert!(fr.forces.total().is_finite());
            }
        }
    }
}

#[test]
fn hover_lift_converges_with_frames() {
    let f = |n: usize| {
        hover(n, PlanformShape::SemiEllipse)
            .analyze(&options(Preset::ThinPlate))
            .unwrap()
            .mean_force()
            .total()
            .y
    };
    let (a, b, c) = (f(50), f(100), f(200));
    let ratio = (a - b) / (b - c);
    assert!(
        (3.0..5.0).contains(&ratio),
        "second-order convergence: {a} {b} {c} (ratio {ratio})"
    );
}
