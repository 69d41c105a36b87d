//! Physics tests of the core engine: analytic cases, invariants, refinement,
//! the blocked solver against a plain reference, parallel against serial,
//! and pinned regression values.

use std::f64::consts::{PI, TAU};

use wingbeat_core::geometry::polygon;
use wingbeat_core::kinematics::{BladeElement, Stencil};
use wingbeat_core::synthetic::{plate, FlappingWing};
use wingbeat_core::*;

fn close(a: f64, b: f64, rel: f64, what: &str) {
    let scale = a.abs().max(b.abs()).max(1e-300);
    assert!(
        (a - b).abs() <= rel * scale,
        "{what}: got {a:.12e}, expected {b:.12e} (relative difference {:.3e}, allowed {rel:.1e})",
        (a - b).abs() / scale
    );
}

fn close_vec(a: DVec3, b: DVec3, tol: f64, what: &str) {
    assert!(
        (a - b).length() <= tol,
        "{what}: got {a:?}, expected {b:?} (|difference| {:.3e}, allowed {tol:.1e})",
        (a - b).length()
    );
}

fn options(preset: Preset, element: ElementRule, v: DVec3) -> SolveOptions {
    SolveOptions {
        model: ForceModel {
            preset,
            element,
            ..ForceModel::default()
        },
        flight_velocity: v,
        per_face: false,
    }
}

/// A plate pitched nose-up by `alpha` about z, translating along +x at
/// `speed` in the lab frame (an open clip).
fn translating_plate(alpha: f64, speed: f64, nc: usize, ns: usize) -> AnimatedMesh {
    let (topo, rest) = plate(0.06, 0.16, 0.0, nc, ns).unwrap();
    let (s, c) = alpha.sin_cos();
    let dt = 0.002;
    let frames = (0..7)
        .map(|k| {
            rest.iter()
                .map(|p| {
                    DVec3::new(p.x * c - p.y * s, p.x * s + p.y * c, p.z)
                        + DVec3::X * (speed * dt * k as f64)
                })
                .collect()
        })
        .collect();
    AnimatedMesh::new(
        topo,
        frames,
        Timing {
            dt,
            periodic: false,
        },
    )
    .unwrap()
}

#[test]
fn translating_plate_gets_steady_lift_and_drag_exactly() {
    let air = Air::default();
    for deg in [5.0f64, 20.0, 45.0, 70.0, -15.0] {
        let alpha = deg.to_radians();
        let speed = 4.36;
        let mesh = translating_plate(alpha, speed, 3, 4);
        let r = analyze(
            &mesh,
            &options(Preset::Thesis, ElementRule::Square, DVec3::ZERO),
        )
        .unwrap();
        let area = 0.06 * 0.16;
        let q = 0.5 * air.density * speed * speed * area;
        let (cl, cd) = CoefficientModel::thesis().eval(alpha);
        for f in &r.frames {
            close(f.forces.lift.y, cl * q, 1e-9, "lift");
            close(f.forces.drag.x, -cd * q, 1e-9, "drag");
            assert!(f.forces.lift.x.abs() < 1e-12 && f.forces.drag.y.abs() < 1e-12);
            assert!(
                f.forces.added_mass.length() < 1e-12,
                "no acceleration, no added mass"
            );
            assert!(
                f.forces.rotational.length() < 1e-12,
                "no rotation, no rotational lift"
            );
            close(f.mean_alpha, alpha, 1e-12, "mean alpha");
            close(f.mean_speed, speed, 1e-12, "mean speed");
            // Power: the wing works against drag only.
            close(f.power, cd * q * speed, 1e-9, "power");
        }
        if deg > 0.0 {
            assert!(r.frames[3].forces.lift.y > 0.0, "nose-up plate lifts up");
        }
        assert!(r.frames[3].forces.drag.x < 0.0, "drag opposes the motion");
        // The same plate held still in a body frame with the flight velocity.
        let still = AnimatedMesh::new(
            mesh.topology.clone(),
            (0..5).map(|_| mesh.positions(0).to_vec()).collect(),
            Timing {
                dt: 0.002,
                periodic: true,
            },
        )
        .unwrap();
        let r2 = analyze(
            &still,
            &options(Preset::Thesis, ElementRule::Square, DVec3::X * speed),
        )
        .unwrap();
        close(r2.frames[0].forces.lift.y, cl * q, 1e-12, "body-frame lift");
        close(
            r2.total_impulse().y,
            cl * q * 5.0 * 0.002,
            1e-12,
            "periodic impulse",
        );
    }
}

#[test]
fn every_coefficient_model_drives_the_plate_with_its_own_curve() {
    let alpha = 30f64.to_radians();
    let mesh = translating_plate(alpha, 3.0, 2, 2);
    let q = 0.5 * 1.225 * 9.0 * 0.06 * 0.16;
    let rows: Vec<(f64, f64, f64)> = (0..=18)
        .map(|i| {
            let a = (i as f64 * 5.0).to_radians();
            (a, 1.2 * (2.0 * a).sin(), 1.4 - (2.0 * a).cos())
        })
        .collect();
    for model in [
        CoefficientModel::Fit(FitCoefficients::dickinson_1999()),
        CoefficientModel::StalledPlate,
        CoefficientModel::AttachedPlate,
        CoefficientModel::Table(CoefficientTable::new(&rows).unwrap()),
    ] {
        let mut o = options(Preset::Thesis, ElementRule::Square, DVec3::ZERO);
        o.model.coefficients = model.clone();
        let r = analyze(&mesh, &o).unwrap();
        let (cl, cd) = model.eval(alpha);
        close(r.frames[2].forces.lift.y, cl * q, 1e-9, model.name());
        close(r.frames[2].forces.drag.x, -cd * q, 1e-9, model.name());
    }
}

/// A flat rectangular wing (root `r0` from the axis, length `span`, chord
/// `chord`) revolving about the vertical axis at `omega` with fixed pitch
/// `alpha`, over one revolution in `frames` frames; hovering (no flight speed).
fn revolving_wing(alpha: f64, frames: usize, nc: usize, ns: usize) -> (AnimatedMesh, f64) {
    let (topo, rest) = plate(0.06, 0.14, 0.03, nc, ns).unwrap();
    let omega = TAU / 0.1; // one revolution per 0.1 s
    let dt = 0.1 / frames as f64;
    let (s, c) = alpha.sin_cos();
    // Centre the chord on the radial line (x = 0) so that every face's
    // velocity is perpendicular to the span and its angle of attack is the
    // pitch exactly (off the line the flow is skewed and alpha is smaller).
    // The plate's span lies along +z, its chord along x; revolving about +y
    // with the leading edge (+x) ahead needs the rotation z -> x: angle +omega t about y.
    let pitched: Vec<DVec3> = rest
        .iter()
        .map(|p| DVec3::new(p.x + 0.015, p.y, p.z))
        .map(|p| DVec3::new(p.x * c - p.y * s, p.x * s + p.y * c, p.z))
        .collect();
    let frames_pos = (0..frames)
        .map(|k| {
            let th = omega * dt * k as f64;
            let q = glam::DQuat::from_rotation_y(th);
            pitched.iter().map(|&p| q * p).collect()
        })
        .collect();
    (
        AnimatedMesh::new(topo, frames_pos, Timing { dt, periodic: true }).unwrap(),
        omega,
    )
}

#[test]
fn revolving_wing_lift_matches_blade_element_theory() {
    let alpha = 25f64.to_radians();
    let (cl, _) = CoefficientModel::thesis().eval(alpha);
    let mut errors = Vec::new();
    for frames in [100usize, 200] {
        let (mesh, omega) = revolving_wing(alpha, frames, 1, 10);
        let sum_ar2: f64 = mesh
            .topology
            .faces()
            .map(|f| {
                let g = polygon(mesh.positions(0), f);
                let r = (g.centroid.x.powi(2) + g.centroid.z.powi(2)).sqrt();
                g.area() * r * r
            })
            .sum();
        let theory = 0.5 * 1.225 * cl * omega * omega * sum_ar2;
        let r = analyze(
            &mesh,
            &options(Preset::ThinPlate, ElementRule::Square, DVec3::ZERO),
        )
        .unwrap();
        let mean_fy = r.mean_force().total().y;
        // Theory at a loose tolerance: the central difference of a point on a
        // circle has speed omega r sin(omega dt)/(omega dt), an error of
        // (omega dt)^2/3 on |U|^2 (1.3e-3 at 100 frames).
        close(mean_fy, theory, 2e-3, "revolving-wing mean vertical force");
        // ... and with that known discretisation factor, exactly.
        let x = omega * mesh.timing.dt;
        close(
            mean_fy,
            theory * (x.sin() / x).powi(2),
            1e-9,
            "discrete revolving-wing force",
        );
        errors.push((mean_fy - theory).abs() / theory);
        for f in &r.frames {
            assert!(
                f.forces.added_mass.length() < 1e-9 * f.forces.lift.length(),
                "thin-plate added mass vanishes"
            );
            assert!(
                f.forces.rotational.length() < 1e-9 * f.forces.lift.length(),
                "rotational lift vanishes"
            );
        }
        // The thesis's added mass does not vanish: it uses |dU/dt|, the centripetal acceleration.
        let rt = analyze(
            &mesh,
            &options(Preset::Thesis, ElementRule::Square, DVec3::ZERO),
        )
        .unwrap();
        assert!(rt.frames[0].forces.added_mass.length() > 1e-6);
    }
    // Second-order convergence: doubling the frames quarters the error.
    let ratio = errors[0] / errors[1];
    assert!(
        (3.5..4.5).contains(&ratio),
        "error ratio {ratio} (errors {errors:?})"
    );
}

fn rotated(mesh: &AnimatedMesh, q: glam::DQuat, shift: DVec3) -> AnimatedMesh {
    mesh.map_positions(|p| q * p + shift)
}

fn flapping(nc: usize, ns: usize, frames: usize) -> AnimatedMesh {
    FlappingWing::blackbird_like(nc, ns, frames)
        .unwrap()
        .to_mesh()
        .unwrap()
}

const V: DVec3 = DVec3::new(4.36, 0.0, 0.0);

#[test]
fn rotating_and_translating_the_scene_rotates_the_forces() {
    let mesh = flapping(4, 8, 40);
    let q = glam::DQuat::from_euler(glam::EulerRot::YXZ, 0.7, -0.4, 1.1);
    for preset in [Preset::Thesis, Preset::ThinPlate] {
        for element in [ElementRule::Square, ElementRule::Strip] {
            let a = analyze(&mesh, &options(preset, element, V)).unwrap();
            let b = analyze(
                &rotated(&mesh, q, DVec3::new(0.3, -1.0, 2.0)),
                &options(preset, element, q * V),
            )
            .unwrap();
            for (fa, fb) in a.frames.iter().zip(&b.frames) {
                for t in Term::ALL {
                    let scale = fa.forces.get(t).length().max(1e-6);
                    close_vec(
                        q * fa.forces.get(t),
                        fb.forces.get(t),
                        1e-8 * scale,
                        t.key(),
                    );
                }
                close(fa.power, fb.power, 1e-8, "power");
            }
        }
    }
}

#[test]
fn mirrored_wing_gives_mirrored_forces() {
    let mesh = flapping(4, 8, 40);
    let m = mesh.map_positions(|p| DVec3::new(p.x, p.y, -p.z));
    // A reflection reverses orientation: flip the winding to keep normals dorsal.
    let m = m.with_topology(mesh.topology.flipped()).unwrap();
    for preset in [Preset::Thesis, Preset::ThinPlate] {
        let a = analyze(&mesh, &options(preset, ElementRule::Strip, V)).unwrap();
        let b = analyze(&m, &options(preset, ElementRule::Strip, V)).unwrap();
        for (fa, fb) in a.frames.iter().zip(&b.frames) {
            for t in Term::ALL {
                let x = fa.forces.get(t);
                close_vec(
                    DVec3::new(x.x, x.y, -x.z),
                    fb.forces.get(t),
                    1e-12 * x.length().max(1e-9),
                    t.key(),
                );
            }
        }
    }
}

#[test]
fn reversed_winding_leaves_every_term_unchanged_for_flat_plate_curves() {
    let mesh = flapping(4, 8, 40);
    let flipped = mesh.clone().with_topology(mesh.topology.flipped()).unwrap();
    for preset in [Preset::Thesis, Preset::ThinPlate] {
        let a = analyze(&mesh, &options(preset, ElementRule::Square, V)).unwrap();
        let b = analyze(&flipped, &options(preset, ElementRule::Square, V)).unwrap();
        for (fa, fb) in a.frames.iter().zip(&b.frames) {
            for t in Term::ALL {
                let x = fa.forces.get(t);
                close_vec(x, fb.forces.get(t), 1e-12 * x.length().max(1e-9), t.key());
            }
        }
        // The ventral winding is noticed at mid-downstroke.
        assert!(a.warnings.ventral_mid_downstroke.is_none());
        assert!(b.warnings.ventral_mid_downstroke.is_some());
    }
    // A cambered (asymmetric) curve does depend on the winding.
    let mut o = options(Preset::Thesis, ElementRule::Square, V);
    let mut fit = FitCoefficients::dickinson_1999();
    fit.symmetric = false;
    o.model.coefficients = CoefficientModel::Fit(fit);
    let a = analyze(&mesh, &o).unwrap();
    let b = analyze(&flipped, &o).unwrap();
    assert!((a.impulse.lift - b.impulse.lift).length() > 1e-3 * a.impulse.lift.length());
}

#[test]
fn refinement_keeps_lift_and_drag_and_strip_unsteady_terms_but_halves_square_ones() {
    let coarse = flapping(3, 6, 40);
    let fine = flapping(6, 12, 40);
    for preset in [Preset::Thesis, Preset::ThinPlate] {
        let sq_c = analyze(&coarse, &options(preset, ElementRule::Square, V)).unwrap();
        let sq_f = analyze(&fine, &options(preset, ElementRule::Square, V)).unwrap();
        close(
            sq_c.impulse.lift.y,
            sq_f.impulse.lift.y,
            0.01,
            "lift under refinement",
        );
        close(
            sq_c.impulse.drag.x,
            sq_f.impulse.drag.x,
            0.01,
            "drag under refinement",
        );
        // c^2 l = A^(3/2): four faces of a quarter area each carry half the term.
        for t in [Term::AddedMass, Term::Rotational] {
            let (c, f) = (sq_c.impulse.get(t), sq_f.impulse.get(t));
            let ratio = f.length() / c.length();
            assert!(
                (ratio - 0.5).abs() < 0.03,
                "{preset:?} {}: square refinement ratio {ratio}",
                t.key()
            );
        }
        let st_c = analyze(&coarse, &options(preset, ElementRule::Strip, V)).unwrap();
        let st_f = analyze(&fine, &options(preset, ElementRule::Strip, V)).unwrap();
        for t in [Term::AddedMass, Term::Rotational] {
            let (c, f) = (st_c.impulse.get(t), st_f.impulse.get(t));
            let ratio = f.length() / c.length();
            assert!(
                (ratio - 1.0).abs() < 0.03,
                "{preset:?} {}: strip refinement ratio {ratio}",
                t.key()
            );
        }
        assert_eq!(st_f.warnings.strip_fallback_face_frames, 0);
    }
}

#[test]
fn periodic_impulse_does_not_depend_on_the_start_frame() {
    let mesh = flapping(3, 5, 41);
    let base = analyze(&mesh, &options(Preset::Thesis, ElementRule::Square, V)).unwrap();
    for start in [1, 17, 40] {
        let r = analyze(
            &mesh.rotated_start(start),
            &options(Preset::Thesis, ElementRule::Square, V),
        )
        .unwrap();
        close_vec(r.total_impulse(), base.total_impulse(), 1e-14, "impulse");
        for t in Term::ALL {
            close_vec(r.impulse.get(t), base.impulse.get(t), 1e-14, t.key());
        }
    }
}

/// The plain way: every face's whole time series, then the thesis preset
/// term by term. The blocked solver must agree with it.
fn reference_thesis(mesh: &AnimatedMesh, v: DVec3) -> Vec<TermVectors> {
    let n = mesh.frame_count();
    let dt = mesh.timing.dt;
    let periodic = mesh.timing.periodic;
    let wrap = |k: isize| k.rem_euclid(n as isize) as usize;
    let mut out = vec![TermVectors::default(); n];
    let d = |series: &dyn Fn(usize) -> f64, k: usize| -> f64 {
        let st = Stencil::at(k, n, periodic);
        let mut s = 0.0;
        for j in 0..3 {
            if st.weights[j] != 0.0 {
                s += st.weights[j] * series(wrap(k as isize + st.offsets[j]));
            }
        }
        s / dt
    };
    for face in mesh.topology.faces() {
        let geo: Vec<_> = (0..n).map(|k| polygon(mesh.positions(k), face)).collect();
        let u: Vec<DVec3> = (0..n)
            .map(|k| {
                DVec3::new(
                    d(&|j| geo[j].centroid.x, k),
                    d(&|j| geo[j].centroid.y, k),
                    d(&|j| geo[j].centroid.z, k),
                ) + v
            })
            .collect();
        let be: Vec<_> = (0..n)
            .map(|k| BladeElement::new(geo[k].normal(), u[k]).unwrap())
            .collect();
        for k in 0..n {
            let a = geo[k].area();
            let b = be[k];
            let n_k = geo[k].normal();
            let q = 0.5 * 1.225 * b.speed * b.speed * a;
            let acc = DVec3::new(d(&|j| u[j].x, k), d(&|j| u[j].y, k), d(&|j| u[j].z, k));
            let adot = d(&|j| be[j].alpha, k);
            let st = Stencil::at(k, n, periodic);
            let (ka, kb, span) = match st.offsets {
                [-1, 1, _] => (wrap(k as isize - 1), wrap(k as isize + 1), 2.0),
                [0, 1, 2] => (k, k + 1, 1.0),
                _ => (k - 1, k, 1.0),
            };
            let omega = geo[ka].normal().cross(geo[kb].normal()).dot(b.z_be) / (span * dt);
            let a32 = a.powf(1.5);
            out[k].lift += b.y_v * (1.64 * (2.0 * b.alpha).sin() * q);
            out[k].drag += b.x_v * (-1.5 * (1.0 - (2.0 * b.alpha).cos()) * q);
            out[k].added_mass += (b.x_be * (acc.length() * b.cos_alpha)
                - n_k * (omega * b.speed * b.cos_alpha))
                * (-PI / 4.0 * 1.225 * a32);
            out[k].rotational += b.y_v * (PI / 2.0 * 1.225 * b.speed * adot * a32);
        }
    }
    out
}

#[test]
fn blocked_solver_agrees_with_the_plain_reference() {
    // 150 frames: three blocks, so block edges and halos are exercised; both
    // a periodic wingbeat and an open clip of it.
    let periodic = flapping(3, 4, 150);
    let open = AnimatedMesh::from_flat(
        periodic.topology.clone(),
        periodic.flat_positions()[..periodic.topology.vertex_count() * 131].to_vec(),
        131,
        Timing {
            dt: periodic.timing.dt,
            periodic: false,
        },
    )
    .unwrap();
    for mesh in [periodic, open] {
        let want = reference_thesis(&mesh, V);
        let got = analyze(&mesh, &options(Preset::Thesis, ElementRule::Square, V)).unwrap();
        for (k, (w, g)) in want.iter().zip(&got.frames).enumerate() {
            for t in Term::ALL {
                let x = w.get(t);
                close_vec(
                    g.forces.get(t),
                    x,
                    1e-10 * x.length().max(1e-6),
                    &format!("frame {k} {}", t.key()),
                );
            }
        }
    }
}

#[test]
fn parallel_equals_serial_bit_for_bit() {
    // More faces than one parallel chunk, more frames than one block.
    let mesh = flapping(20, 60, 70);
    for element in [ElementRule::Square, ElementRule::Strip] {
        let mut o = options(Preset::ThinPlate, element, V);
        o.per_face = true;
        let par = analyze(&mesh, &o).unwrap();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let ser = pool.install(|| analyze(&mesh, &o)).unwrap();
        assert_eq!(par, ser);
    }
}

#[test]
fn posed_on_demand_equals_in_memory() {
    let wing = FlappingWing::blackbird_like(4, 6, 90).unwrap();
    let mesh = wing.to_mesh().unwrap();
    let o = options(Preset::Thesis, ElementRule::Square, V);
    let a = analyze(&mesh, &o).unwrap();
    let b = analyze_with(&wing.topology, &wing, wing.timing(), &o, None).unwrap();
    assert_eq!(a, b);
}

#[test]
fn masked_faces_are_not_counted() {
    let mesh = flapping(2, 4, 30);
    let o = options(Preset::Thesis, ElementRule::Square, V);
    let all = analyze(&mesh, &o).unwrap();
    let mut mask = FaceMask::new(30, 8, true);
    for k in 0..30 {
        for f in 0..4 {
            mask.set(k, f, false);
        }
    }
    let half = analyze_with(&mesh.topology, &mesh, mesh.timing, &o, Some(&mask)).unwrap();
    assert_eq!(half.warnings.occluded_face_frames, 4 * 30);
    assert!(half.frames.iter().all(|f| f.counted_faces == 4));
    // Masking does not change the kinematics of the counted faces: the sum of
    // the two halves is the whole.
    let mut other = FaceMask::new(30, 8, false);
    for k in 0..30 {
        for f in 0..4 {
            other.set(k, f, true);
        }
    }
    let rest = analyze_with(&mesh.topology, &mesh, mesh.timing, &o, Some(&other)).unwrap();
    close_vec(
        half.total_impulse() + rest.total_impulse(),
        all.total_impulse(),
        1e-14,
        "halves",
    );
    let bad = FaceMask::new(29, 8, true);
    assert!(matches!(
        analyze_with(&mesh.topology, &mesh, mesh.timing, &o, Some(&bad)),
        Err(CoreError::MaskShape { .. })
    ));
}

#[test]
fn degenerate_faces_and_rest_make_no_force_and_no_nan() {
    // A wing with a zero-area face, hovering in place (no motion at all).
    let pos = vec![
        DVec3::ZERO,
        DVec3::new(0.0, 0.0, 0.1),
        DVec3::new(0.05, 0.0, 0.1),
        DVec3::new(0.05, 0.0, 0.0),
        DVec3::new(0.1, 0.0, 0.0),
    ];
    let topo = Topology::new(5, &[vec![0, 1, 2, 3], vec![0, 3, 4]]).unwrap();
    let mesh = AnimatedMesh::new(
        topo,
        vec![pos.clone(); 4],
        Timing {
            dt: 0.01,
            periodic: true,
        },
    )
    .unwrap();
    let r = analyze(&mesh, &SolveOptions::default()).unwrap();
    assert_eq!(r.warnings.zero_area_face_frames, 4);
    assert_eq!(r.warnings.rest_face_frames, 4);
    assert!(r
        .frames
        .iter()
        .all(|f| f.forces.total() == DVec3::ZERO && f.mean_alpha == 0.0));
    assert!(!r.warnings.messages().is_empty());
}

#[test]
fn hovering_wing_that_reverses_stays_finite() {
    // Stroke reversal in hover: the wing stops and turns; no NaN anywhere.
    let mut wing = FlappingWing::blackbird_like(3, 6, 60).unwrap();
    wing.pitch_mean = 0.0;
    wing.pitch_amplitude = 45f64.to_radians();
    let mesh = wing.to_mesh().unwrap();
    for preset in [Preset::Thesis, Preset::ThinPlate] {
        let mut o = options(preset, ElementRule::Strip, DVec3::ZERO);
        o.per_face = true;
        let r = analyze(&mesh, &o).unwrap();
        assert!(r
            .frames
            .iter()
            .all(|f| f.forces.total().is_finite() && f.power.is_finite()));
        let pf = r.per_face.unwrap();
        assert!(pf.alpha.iter().chain(&pf.speed).all(|x| x.is_finite()));
    }
}

#[test]
fn bad_inputs_are_refused_with_their_names() {
    let mesh = flapping(2, 2, 10);
    let mut o = SolveOptions::default();
    o.model.air.density = -1.0;
    assert!(analyze(&mesh, &o).unwrap_err().to_string().contains("rho"));
    let o = SolveOptions {
        flight_velocity: DVec3::new(f64::NAN, 0.0, 0.0),
        ..SolveOptions::default()
    };
    assert!(analyze(&mesh, &o)
        .unwrap_err()
        .to_string()
        .contains("flight-velocity"));
    let t = Topology::new(3, &[vec![0, 1, 2]]).unwrap();
    let e = AnimatedMesh::new(
        t.clone(),
        vec![vec![DVec3::ZERO; 3]; 2],
        Timing {
            dt: 0.01,
            periodic: true,
        },
    );
    assert_eq!(e.unwrap_err(), CoreError::TooFewFrames(2));
    let e = AnimatedMesh::new(
        t.clone(),
        vec![vec![DVec3::ZERO; 3]; 3],
        Timing {
            dt: 0.0,
            periodic: true,
        },
    );
    assert_eq!(e.unwrap_err(), CoreError::BadInterval(0.0));
    let mut f = vec![vec![DVec3::ZERO; 3]; 3];
    f[1][2].y = f64::INFINITY;
    let e = AnimatedMesh::new(
        t,
        f,
        Timing {
            dt: 0.01,
            periodic: true,
        },
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            CoreError::NonFinite {
                frame: 1,
                vertex: 2,
                ..
            }
        ),
        "{e}"
    );
    assert!(matches!(
        Topology::new(3, &[vec![0, 1, 5]]),
        Err(CoreError::VertexOutOfRange { .. })
    ));
    assert!(matches!(
        Topology::new(3, &[vec![0, 1]]),
        Err(CoreError::FaceTooSmall { .. })
    ));
}

#[test]
fn lift_ratio_and_both_wings_follow_the_thesis_definitions() {
    let mesh = flapping(3, 6, 40);
    let r = analyze(&mesh, &options(Preset::Thesis, ElementRule::Square, V)).unwrap();
    let w = Weight {
        mass: 0.043,
        g: 9.81,
    };
    close(r.period(), 0.083, 1e-12, "period");
    close(r.required_impulse(w), 0.043 * 9.81 * 0.083, 1e-12, "I*");
    close(
        r.lift_ratio(w),
        2.0 * r.total_impulse().y / (0.043 * 9.81 * 0.083),
        1e-12,
        "lift ratio",
    );
    let both = r.impulse_both_wings();
    assert_eq!(both.z, 0.0);
    close(both.y, 2.0 * r.total_impulse().y, 1e-15, "both wings");
    let shares = r.vertical_shares().unwrap();
    close(shares.iter().sum::<f64>(), 1.0, 1e-12, "shares sum to one");
    // The downstroke is the first half of this wingbeat.
    let down: Vec<bool> = r.frames.iter().map(|f| f.downstroke).collect();
    assert!(
        down[1..19].iter().all(|&d| d) && down[21..39].iter().all(|&d| !d),
        "{down:?}"
    );
}

/// Today's values for the blackbird-like flapping plate, pinned so that any
/// change to the numerics shows. (Not a validation: see the theory tests.)
#[test]
fn pinned_regression_flapping_plate() {
    let mesh = flapping(4, 8, 42);
    let r = analyze(&mesh, &options(Preset::Thesis, ElementRule::Square, V)).unwrap();
    let i = r.impulse;
    let got = [
        i.lift.y,
        i.drag.y,
        i.added_mass.y,
        i.rotational.y,
        r.mean_power,
    ];
    let pinned = PINNED;
    eprintln!("pinned regression values now: {got:?}");
    for (g, p) in got.iter().zip(pinned) {
        close(*g, p, 1e-9, "pinned");
    }
}

const PINNED: [f64; 5] = [
    0.0017531039280061006,
    0.006451217328413376,
    -0.0006014366892783807,
    -3.717054923546398e-5,
    3.031986642218575,
];

/// The mesh's polygons in the named groups of faces.
fn grouped(mesh: &AnimatedMesh, groups: &[(&str, std::ops::Range<u32>)]) -> Topology {
    let faces: Vec<Vec<u32>> = mesh.topology.faces().map(|f| f.to_vec()).collect();
    let groups = groups
        .iter()
        .map(|(name, r)| (name.to_string(), r.clone().collect()))
        .collect();
    Topology::with_groups(mesh.topology.vertex_count(), &faces, groups).unwrap()
}

#[test]
fn group_series_add_up_to_the_frame_totals() {
    let mesh = flapping(4, 6, 70);
    // Two groups: the root half and the tip half of the span.
    let topo = grouped(&mesh, &[("root", 0..12), ("tip", 12..24)]);
    let mesh = mesh.with_topology(topo).unwrap();
    let r = analyze(&mesh, &options(Preset::Thesis, ElementRule::Square, V)).unwrap();
    assert_eq!(r.groups.groups, 2);
    for (k, f) in r.frames.iter().enumerate() {
        let (a, b) = (r.groups.at(k, 0), r.groups.at(k, 1));
        close(a.area + b.area, f.area, 1e-12, "group areas");
        // The tip moves faster than the root, so their alphas differ.
        assert!(a.mean_alpha != b.mean_alpha || f.mean_alpha == 0.0);
        close(
            (a.mean_alpha * a.area + b.mean_alpha * b.area) / f.area,
            f.mean_alpha,
            1e-9,
            "group alphas",
        );
    }
}

#[test]
fn the_solver_refuses_a_source_that_poses_a_non_finite_vertex() {
    let mesh = flapping(3, 4, 12);
    // map_positions is not checked; the solver checks every frame it reads.
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let target = mesh.positions(7)[5];
        let broken = mesh.map_positions(|p| {
            if p == target {
                DVec3::new(p.x, bad, p.z)
            } else {
                p
            }
        });
        let e = analyze(&broken, &options(Preset::Thesis, ElementRule::Square, V)).unwrap_err();
        assert!(
            matches!(
                e,
                CoreError::NonFinite {
                    frame: 7,
                    vertex: 5,
                    ..
                }
            ),
            "{bad}: {e}"
        );
    }
}

#[test]
fn finite_coordinates_too_large_to_compute_with_are_an_error_not_nan() {
    // Whether `e` is an overflow at frame 0 in `want`.
    let overflow = |e: &CoreError, want: &str| matches!(e, CoreError::Overflow { frame: 0, what } if *what == want);
    let mesh = flapping(3, 4, 12);
    // Sizes of 1e80 m overflow the area (the square of a size squared),
    // though every coordinate is finite.
    let big = mesh.map_positions(|p| p * 1e80);
    let e = analyze(&big, &options(Preset::Thesis, ElementRule::Square, V)).unwrap_err();
    assert!(overflow(&e, "the force"), "{e}");
    // Coordinates near the largest finite number overflow the sums of a
    // face's corners, and so its centroid.
    let largest = (0..mesh.frame_count())
        .flat_map(|k| mesh.positions(k))
        .fold(0.0f64, |m, p| m.max(p.abs().max_element()));
    let huge = mesh.map_positions(|p| p / largest * (0.9 * f64::MAX));
    let e = analyze(&huge, &options(Preset::Thesis, ElementRule::Square, V)).unwrap_err();
    assert!(overflow(&e, "a face's centroid"), "{e}");
    // Speeds alone: a small wing moving 1e200 m/s through the air.
    let fast = options(
        Preset::Thesis,
        ElementRule::Square,
        DVec3::new(1e200, 0.0, 0.0),
    );
    let e = analyze(&mesh, &fast).unwrap_err();
    assert!(overflow(&e, "the force"), "{e}");
    assert!(e.to_string().contains("too large to compute with"), "{e}");
}

#[test]
fn faces_without_area_or_speed_are_counted_the_same_on_every_path() {
    // A flapping plate with its first face collapsed to a point, hovering
    // (no flight speed).
    let mesh = flapping(3, 4, 20);
    let first = mesh.topology.face(0).to_vec();
    let mut frames: Vec<Vec<DVec3>> = (0..mesh.frame_count())
        .map(|k| mesh.positions(k).to_vec())
        .collect();
    // ... and its last face held still, so that it is at rest.
    let last = mesh.topology.face(mesh.topology.face_count() - 1).to_vec();
    let still: Vec<DVec3> = last
        .iter()
        .map(|&v| mesh.positions(0)[v as usize])
        .collect();
    for f in frames.iter_mut() {
        let p0 = f[first[0] as usize];
        for &v in &first[1..] {
            f[v as usize] = p0;
        }
        for (&v, &p) in last.iter().zip(&still) {
            f[v as usize] = p;
        }
    }
    let degenerate = AnimatedMesh::new(mesh.topology.clone(), frames, mesh.timing).unwrap();
    let run = |element| {
        analyze(
            &degenerate,
            &options(Preset::ThinPlate, element, DVec3::ZERO),
        )
        .unwrap()
        .warnings
    };
    let (square, strip) = (run(ElementRule::Square), run(ElementRule::Strip));
    // Collapsing face 0 also shrinks its neighbours, so only its 20 frames
    // are exactly without area.
    assert_eq!(square.zero_area_face_frames, 20);
    assert_eq!(square.zero_area_face_frames, strip.zero_area_face_frames);
    assert_eq!(square.rest_face_frames, 20, "the still face at every frame");
    assert_eq!(square.rest_face_frames, strip.rest_face_frames);
    // A mask that hides nothing takes the general path; the counts agree.
    let all = FaceMask::new(20, mesh.topology.face_count(), true);
    let masked = analyze_with(
        &degenerate.topology,
        &degenerate,
        degenerate.timing,
        &options(Preset::ThinPlate, ElementRule::Square, DVec3::ZERO),
        Some(&all),
    )
    .unwrap();
    assert_eq!(
        masked.warnings.zero_area_face_frames,
        square.zero_area_face_frames
    );
    assert_eq!(masked.warnings.rest_face_frames, square.rest_face_frames);
    // Every face but the collapsed one counts, on every path.
    let nf = mesh.topology.face_count();
    let plain = analyze(
        &degenerate,
        &options(Preset::ThinPlate, ElementRule::Square, DVec3::ZERO),
    )
    .unwrap();
    let strip_run = analyze(
        &degenerate,
        &options(Preset::ThinPlate, ElementRule::Strip, DVec3::ZERO),
    )
    .unwrap();
    for r in [&plain, &masked, &strip_run] {
        assert!(r.frames.iter().all(|f| f.counted_faces == nf - 1));
    }
    assert_eq!(
        masked.total_impulse(),
        analyze(
            &degenerate,
            &options(Preset::ThinPlate, ElementRule::Square, DVec3::ZERO)
        )
        .unwrap()
        .total_impulse()
    );
}

#[test]
fn a_closed_piece_beside_an_open_wing_is_named_in_a_warning() {
    // A two-quad sheet (the wing) and, apart from it, a closed box (a
    // body), as groups of one mesh; then the wing alone.
    let mut quads = vec![vec![0, 1, 4, 3], vec![1, 2, 5, 4]];
    let b = 6;
    quads.extend([
        vec![b, b + 1, b + 5, b + 4],
        vec![b + 2, b + 6, b + 7, b + 3],
        vec![b, b + 4, b + 6, b + 2],
        vec![b + 1, b + 3, b + 7, b + 5],
        vec![b, b + 2, b + 3, b + 1],
        vec![b + 4, b + 5, b + 7, b + 6],
    ]);
    let groups = vec![
        ("wing".to_string(), vec![0, 1]),
        ("body".to_string(), (2..8).collect()),
    ];
    let topo = Topology::with_groups(14, &quads, groups).unwrap();
    assert!(!topo.is_closed());
    assert_eq!(topo.closed_pieces(), Some((6, vec!["body".to_string()])));
    let mut positions: Vec<DVec3> = (0..6)
        .map(|i| DVec3::new(0.03 * (i / 3) as f64, 0.0, 0.05 * (i % 3) as f64 + 0.02))
        .collect();
    positions.extend((0..8).map(|i| {
        0.01 * DVec3::new((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64)
            - 0.005 * DVec3::ONE
    }));
    let frames: Vec<Vec<DVec3>> = vec![positions; 5];
    let timing = Timing {
        dt: 0.001,
        periodic: true,
    };
    let mesh = AnimatedMesh::new(topo.clone(), frames, timing).unwrap();
    let o = options(
        Preset::Thesis,
        ElementRule::Square,
        DVec3::new(4.0, 0.0, 0.0),
    );
    let a = analyze(&mesh, &o).unwrap();
    let messages = a.warnings.messages();
    assert!(
        messages
            .iter()
            .any(|m| m.contains("6 of the faces (the face groups body) form closed pieces")),
        "{messages:?}"
    );
    // The wing alone has no closed piece; nor has a wholly closed mesh
    // (the closed-surface warning speaks for that).
    let wing = topo.only_groups(&["wing".to_string()]).unwrap();
    assert_eq!(wing.closed_pieces(), None);
    let body = topo.only_groups(&["body".to_string()]).unwrap();
    assert!(body.is_closed());
    assert_eq!(body.closed_pieces(), None);
}

#[test]
fn a_closed_mesh_is_warned_of_because_both_its_surfaces_count() {
    // A flat box 6 cm x 0.5 cm x 16 cm (a "thick wing" of six quads),
    // outward normals, translating at 5 m/s with 10 degrees of incidence.
    let (c, t, s) = (0.06, 0.005, 0.16);
    let corner = |i: usize| {
        DVec3::new(
            if i & 1 == 0 { 0.0 } else { c },
            if i & 2 == 0 { 0.0 } else { t },
            if i & 4 == 0 { 0.0 } else { s },
        )
    };
    let quads = vec![
        vec![0, 1, 5, 4], // bottom (y = 0), normal -y
        vec![2, 6, 7, 3], // top, +y
        vec![0, 4, 6, 2], // x = 0, -x
        vec![1, 3, 7, 5], // x = c, +x
        vec![0, 2, 3, 1], // z = 0, -z
        vec![4, 5, 7, 6], // z = s, +z
    ];
    let topo = Topology::new(8, &quads).unwrap();
    assert!(topo.is_closed());
    assert!(topo.boundary_edges().is_empty());
    let pitch = glam::DQuat::from_rotation_z(10f64.to_radians());
    let frames: Vec<Vec<DVec3>> = (0..10)
        .map(|k| {
            (0..8)
                .map(|i| pitch * corner(i) + DVec3::X * (5.0 * 0.001 * k as f64))
                .collect()
        })
        .collect();
    let timing = Timing {
        dt: 0.001,
        periodic: false,
    };
    let mesh = AnimatedMesh::new(topo.clone(), frames.clone(), timing).unwrap();
    let mut o = options(Preset::Thesis, ElementRule::Square, DVec3::ZERO);
    o.per_face = true;
    let a = analyze(&mesh, &o).unwrap();
    assert!(a.warnings.closed_surface);
    assert!(
        a.warnings
            .messages()
            .iter()
            .any(|m| m.contains("closed surface") && m.contains("about twice")),
        "{:?}",
        a.warnings.messages()
    );
    // Why: the bottom, whose normal points down, makes the same lift as the
    // top, so the box counts its planform twice.
    let pf = a.per_face.as_ref().unwrap();
    let lift = |f: usize| pf.forces[5 * pf.faces + f].lift;
    assert!(lift(1).y > 0.0, "{}", lift(1));
    assert!(
        (lift(0) - lift(1)).length() < 1e-12 * lift(1).length(),
        "{} vs {}",
        lift(0),
        lift(1)
    );
    // Its top alone (an open sheet) is not warned of.
    let top = Topology::new(8, &quads[1..2]).unwrap();
    assert!(!top.is_closed());
    assert_eq!(top.boundary_edges(), [(2, 3), (2, 6), (3, 7), (6, 7)]);
    let sheet = AnimatedMesh::new(top, frames, timing).unwrap();
    let b = analyze(&sheet, &o).unwrap();
    assert!(!b.warnings.closed_surface);
    assert!(b
        .warnings
        .messages()
        .iter()
        .all(|m| !m.contains("closed surface")));
    // A degenerate edge (a triangle written as a quad) is not an edge.
    let tri = Topology::new(3, &[vec![0, 1, 2, 2]]).unwrap();
    assert!(!tri.is_closed());
    assert_eq!(tri.boundary_edges(), [(0, 1), (0, 2), (1, 2)]);
}

#[test]
fn a_mesh_cut_to_some_of_its_groups_gives_those_groups_forces() {
    let mesh = flapping(4, 6, 70);
    // Three groups, the middle one listed first: root, tip, and a middle band.
    let topo = grouped(&mesh, &[("middle", 8..16), ("root", 0..8), ("tip", 16..24)]);
    let o = options(Preset::Thesis, ElementRule::Square, V);
    let whole = analyze(&mesh.clone().with_topology(topo.clone()).unwrap(), &o).unwrap();
    let names = |n: &[&str]| n.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let tip = topo.only_groups(&names(&["tip"])).unwrap();
    assert_eq!(tip.face_count(), 8);
    assert_eq!(tip.face(0), topo.face(16));
    let rest = topo.only_groups(&names(&["root", "middle"])).unwrap();
    // In the mesh's order of faces; the groups keep their order too.
    assert_eq!(rest.face(0), topo.face(0));
    assert_eq!(rest.face(8), topo.face(8));
    let gnames: Vec<&str> = rest.groups().iter().map(|g| g.name.as_str()).collect();
    assert_eq!(gnames, ["middle", "root"]);
    assert_eq!(rest.groups()[0].faces, (8..16).collect::<Vec<u32>>());
    let a = analyze(&mesh.clone().with_topology(tip).unwrap(), &o).unwrap();
    let b = analyze(&mesh.with_topology(rest).unwrap(), &o).unwrap();
    // The parts' forces add up to the whole's, frame by frame.
    for k in 0..whole.frames.len() {
        let (w, x, y) = (&whole.frames[k], &a.frames[k], &b.frames[k]);
        close(x.area + y.area, w.area, 1e-12, "area");
        for (p, q, r) in [
            (x.forces.lift, y.forces.lift, w.forces.lift),
            (
                x.forces.added_mass,
                y.forces.added_mass,
                w.forces.added_mass,
            ),
        ] {
            assert!(
                (p + q - r).length() <= 1e-12 * r.length().max(1e-12),
                "frame {k}"
            );
        }
    }
    let e = topo.only_groups(&names(&["tip", "feather"])).unwrap_err();
    let m = e.to_string();
    assert!(
        m.contains("no face group `feather`") && m.contains("middle, root, tip"),
        "{m}"
    );
}

#[test]
fn a_periodic_clip_that_is_not_one_period_is_warned_of() {
    use wingbeat_core::seam::SeamCheck;
    let mesh = flapping(4, 8, 40);
    let n = mesh.frame_count();
    let frames = |ks: &[usize]| -> AnimatedMesh {
        let mut flat = Vec::new();
        for &k in ks {
            flat.extend_from_slice(mesh.positions(k));
        }
        AnimatedMesh::from_flat(mesh.topology.clone(), flat, ks.len(), mesh.timing).unwrap()
    };
    let o = options(Preset::Thesis, ElementRule::Square, V);
    let seam = |m: &AnimatedMesh| analyze(m, &o).unwrap().warnings.periodic_seam;
    // One whole period, from any start, has nothing to say.
    assert_eq!(seam(&mesh), None);
    let shifted: Vec<usize> = (0..n).map(|k| (k + 13) % n).collect();
    assert_eq!(seam(&frames(&shifted)), None);
    // The first frame repeated at the end.
    let repeated: Vec<usize> = (0..=n).map(|k| k % n).collect();
    let a = analyze(&frames(&repeated), &o).unwrap();
    assert_eq!(a.warnings.periodic_seam, Some(SeamCheck::Repeated));
    assert!(a
        .warnings
        .messages()
        .iter()
        .any(|m| m.contains("repeats the first")));
    // Three quarters of the period.
    let part: Vec<usize> = (0..3 * n / 4).collect();
    match seam(&frames(&part)) {
        Some(SeamCheck::Jump(r)) => assert!(r > 3.0, "{r}"),
        other => panic!("{other:?}"),
    }
    // An open clip has no seam.
    let mut clip = frames(&part);
    clip.timing.periodic = false;
    assert_eq!(seam(&clip), None);
}

/// The flapping wing warped so that no face is planar (every vertex
/// lifted by its own amount, changing over the wingbeat), as quads or, with
/// a lifted vertex put into one edge of every quad, as pentagons.
fn warped(pentagons: bool) -> AnimatedMesh {
    let mesh = flapping(4, 8, 40);
    let t = &mesh.topology;
    let n = t.vertex_count();
    let lift = |v: usize, k: usize| {
        0.004 * ((v as f64 * 1.7).sin() + 0.5 * (k as f64 * 0.3 + v as f64).cos())
    };
    let mut polys: Vec<Vec<u32>> = t.faces().map(<[u32]>::to_vec).collect();
    if pentagons {
        for (i, p) in polys.iter_mut().enumerate() {
            p.insert(1, (n + i) as u32);
        }
    }
    let extra = if pentagons { polys.len() } else { 0 };
    let faces: Vec<Vec<u32>> = t.faces().map(<[u32]>::to_vec).collect();
    let frames: Vec<Vec<DVec3>> = (0..mesh.frame_count())
        .map(|k| {
            let pos = mesh.positions(k);
            let mut f: Vec<DVec3> = (0..n)
                .map(|v| pos[v] + DVec3::new(0.0, lift(v, k), 0.0))
                .collect();
            for face in faces.iter().take(extra) {
                let (a, b) = (f[face[0] as usize], f[face[1] as usize]);
                let i = f.len();
                f.push(0.5 * (a + b) + DVec3::new(0.0, lift(i, k), 0.002));
            }
            f
        })
        .collect();
    AnimatedMesh::new(
        Topology::new(n + extra, &polys).unwrap(),
        frames,
        mesh.timing,
    )
    .unwrap()
}

/// `mesh` with every face's corners rotated by `r` and, if `reverse`,
/// listed the other way round.
fn reordered(mesh: &AnimatedMesh, r: usize, reverse: bool) -> AnimatedMesh {
    let polys: Vec<Vec<u32>> = mesh
        .topology
        .faces()
        .map(|f| {
            let n = f.len();
            let mut p: Vec<u32> = (0..n).map(|j| f[(j + r) % n]).collect();
            if reverse {
                p.reverse();
            }
            p
        })
        .collect();
    let t = Topology::new(mesh.topology.vertex_count(), &polys).unwrap();
    mesh.clone().with_topology(t).unwrap()
}

#[test]
fn non_planar_faces_give_the_same_lift_and_drag_whichever_vertex_comes_first_and_either_way_round()
{
    for pentagons in [false, true] {
        let mesh = warped(pentagons);
        // The warp makes the faces non-planar: the fans from different
        // first vertices would not agree.
        let p = mesh.positions(7);
        let f: Vec<u32> = mesh.topology.faces().next().unwrap().to_vec();
        let g = polygon(p, &f);
        let off_plane = f
            .iter()
            .map(|&v| (p[v as usize] - g.centroid).dot(g.normal()).abs())
            .fold(0.0, f64::max);
        assert!(off_plane > 1e-4, "face 0 is planar to {off_plane:e} m");
        let o = options(Preset::Thesis, ElementRule::Square, V);
        let base = analyze(&mesh, &o).unwrap();
        for r in 0..4 {
            for reverse in [false, true] {
                let a = analyze(&reordered(&mesh, r, reverse), &o).unwrap();
                for (fa, fb) in base.frames.iter().zip(&a.frames) {
                    for t in [Term::Lift, Term::Drag] {
                        let x = fa.forces.get(t);
                        let what = format!(
                            "pentagons {pentagons}, r {r}, reverse {reverse}: {}",
                            t.key()
                        );
                        close_vec(x, fb.forces.get(t), 1e-12 * x.length().max(1e-9), &what);
                    }
                }
                // Without reversal the loop is the same, so every term is.
                if !reverse {
                    for (fa, fb) in base.frames.iter().zip(&a.frames) {
                        let x = fa.forces.total();
                        close_vec(x, fb.forces.total(), 1e-12 * x.length().max(1e-9), "total");
                    }
                }
            }
        }
    }
}
