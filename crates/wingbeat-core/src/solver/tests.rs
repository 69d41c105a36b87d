//! The solver's own tests: instruction sets agree, and bad frames are
//! reported in frame order.

use super::*;
use crate::analysis::TermVectors;
use crate::coefficients::{CoefficientModel, FitCoefficients};
use crate::model::Preset;
use crate::synthetic::FlappingWing;

/// The flapping wing's vertices with mixed polygons (triangles, quads,
/// hexagons made of two quads) in two face groups, so that every path
/// of the inner loop is taken.
fn mixed_wing(periodic: bool) -> AnimatedMesh {
    let wing = FlappingWing::blackbird_like(9, 13, 24).unwrap();
    let mesh = wing.to_mesh().unwrap();
    let t = &mesh.topology;
    let nc = 9;
    let mut polygons = Vec::new();
    let mut f = 0;
    while f < t.face_count() {
        let q = t.face(f);
        if f % 11 == 5 && (f + 1) % nc != 0 {
            // This quad and the next in its row, as one hexagon.
            let r = t.face(f + 1);
            polygons.push(vec![q[0], q[1], r[1], r[2], q[2], q[3]]);
            f += 2;
            continue;
        }
        if f % 3 == 0 {
            polygons.push(vec![q[0], q[1], q[2]]);
            polygons.push(vec![q[0], q[2], q[3]]);
        } else {
            polygons.push(q.to_vec());
        }
        f += 1;
    }
    let half = polygons.len() as u32 / 2;
    let groups = vec![
        ("inner".to_string(), (0..half).collect()),
        ("outer".to_string(), (half..polygons.len() as u32).collect()),
    ];
    let topology = Topology::with_groups(t.vertex_count(), &polygons, groups).unwrap();
    let frames = (0..mesh.frame_count())
        .map(|k| mesh.frame(k).into_owned())
        .collect();
    let timing = Timing {
        periodic,
        ..mesh.timing
    };
    AnimatedMesh::new(topology, frames, timing).unwrap()
}

/// A mask that hides, at frame `k`, every `step`-th face from face
/// `k % period`, so that every frame hides different faces.
fn striped_mask(mesh: &AnimatedMesh, period: usize, step: usize) -> FaceMask {
    let (n, nf) = (mesh.frame_count(), mesh.topology.face_count());
    let mut mask = FaceMask::new(n, nf, true);
    for k in 0..n {
        for f in (k % period..nf).step_by(step) {
            mask.set(k, f, false);
        }
    }
    mask
}

#[test]
fn instruction_sets_agree() {
    let levels = Simd::available();
    let fit = CoefficientModel::Fit(FitCoefficients::dickinson_1999());
    let mut cases = Vec::new();
    for periodic in [true, false] {
        let mesh = mixed_wing(periodic);
        let mask = striped_mask(&mesh, 5, 5);
        let mut thin = SolveOptions {
            flight_velocity: DVec3::new(4.0, -0.3, 0.1),
            per_face: true,
            ..SolveOptions::default()
        };
        thin.model.preset = Preset::ThinPlate;
        thin.model.element = ElementRule::Strip;
        thin.model.coefficients = fit.clone();
        let thesis = SolveOptions {
            flight_velocity: DVec3::new(4.0, 0.0, 0.0),
            per_face: true,
            ..SolveOptions::default()
        };
        cases.push((mesh.clone(), thesis.clone(), None));
        cases.push((mesh.clone(), thesis, Some(mask.clone())));
        cases.push((mesh, thin, Some(mask)));
    }
    // A plain grid of long rows: most blocks of eight faces have consecutive
    // corners, which the AVX-512 copy loads without gathering.
    let grid = FlappingWing::blackbird_like(40, 3, 24)
        .unwrap()
        .to_mesh()
        .unwrap();
    let thesis = SolveOptions {
        flight_velocity: DVec3::new(4.0, 0.0, 0.0),
        per_face: true,
        ..SolveOptions::default()
    };
    cases.push((grid, thesis, None));
    for (mesh, options, mask) in &cases {
        let run = |simd| {
            solve(
                &mesh.topology,
                mesh,
                mesh.timing,
                options,
                mask.as_ref(),
                simd,
                BLOCK,
            )
            .unwrap()
        };
        let base = run(Simd::Baseline);
        assert!(base.frames.iter().all(|f| f.counted_faces > 0));
        let vector: Vec<Analysis> = levels[1..].iter().map(|&l| run(l)).collect();
        // The vector choices: the same bits. Debug prints each f64
        // exactly (shortest round trip), so equal text is equal bits.
        for (v, l) in vector.iter().zip(&levels[1..]).skip(1) {
            assert!(
                format!("{v:?}") == format!("{:?}", vector[0]),
                "{l:?} differs from {:?}",
                levels[1]
            );
        }
        // The baseline rounds products separately where the vector
        // copies fuse them: the same to rounding.
        for v in &vector {
            agree_to_rounding(&base, v);
        }
    }
}

#[test]
fn block_length_changes_no_bit_of_the_result() {
    for periodic in [true, false] {
        let mesh = mixed_wing(periodic);
        let mask = striped_mask(&mesh, 3, 7);
        let mut strip = SolveOptions {
            flight_velocity: DVec3::new(4.0, -0.3, 0.1),
            per_face: true,
            ..SolveOptions::default()
        };
        strip.model.element = ElementRule::Strip;
        let thesis = SolveOptions {
            flight_velocity: DVec3::new(4.0, 0.0, 0.0),
            ..SolveOptions::default()
        };
        for (options, mask) in [(&thesis, None), (&strip, Some(&mask))] {
            let run = |block| {
                let a = solve(
                    &mesh.topology,
                    &mesh,
                    mesh.timing,
                    options,
                    mask,
                    Simd::detect(),
                    block,
                )
                .unwrap();
                format!("{a:?}")
            };
            // Shorter than the halo, one that does not divide the 24 frames,
            // the usual, and longer than the clip.
            let want = run(BLOCK);
            let n = mesh.frame_count();
            for block in [2, 7, n, 3 * n] {
                assert!(run(block) == want, "periodic {periodic}, block {block}");
            }
        }
    }
    // Long blocks for small meshes, shorter for large ones (and longer
    // where the frames are held in memory); the shortest for per-face
    // output.
    assert_eq!(block_len(2_000, false, false), MAX_BLOCK);
    assert_eq!(block_len(20_000, false, false), BLOCK_BYTES / (20_000 * 24));
    assert_eq!(block_len(20_000, false, true), BLOCK_BYTES / (20_000 * 24));
    assert_eq!(block_len(200_000, false, false), BLOCK);
    assert_eq!(block_len(200_000, false, true), HELD_BLOCK);
    assert_eq!(block_len(0, false, false), MAX_BLOCK);
    assert_eq!(block_len(2_000, true, false), BLOCK);
    assert_eq!(block_len(2_000, true, true), BLOCK);
    let posed = FlappingWing::blackbird_like(2, 2, 4).unwrap();
    assert!(!posed.holds_frames());
    assert!(posed.to_mesh().unwrap().holds_frames());
}

/// A source whose frames 5 and 9 (of 12) are one vertex short.
struct ShortFrames(AnimatedMesh);

impl FrameSource for ShortFrames {
    fn frame_count(&self) -> usize {
        self.0.frame_count()
    }
    fn frame(&self, k: usize) -> Cow<'_, [DVec3]> {
        let f = self.0.frame(k);
        if k == 5 || k == 9 {
            Cow::Owned(f[1..].to_vec())
        } else {
            f
        }
    }
}

#[test]
fn a_short_frame_is_reported_first_in_frame_order() {
    let wing = FlappingWing::blackbird_like(4, 5, 12).unwrap();
    let mesh = wing.to_mesh().unwrap();
    let (topology, timing) = (mesh.topology.clone(), mesh.timing);
    let v = topology.vertex_count();
    let source = ShortFrames(mesh);
    for _ in 0..20 {
        let e =
            analyze_with(&topology, &source, timing, &SolveOptions::default(), None).unwrap_err();
        assert_eq!(
            e,
            CoreError::FrameVertexCount {
                frame: 5,
                got: v - 1,
                expected: v
            }
        );
    }
}

/// Every per-frame and per-face value of `a` and `b` within 1e-12 of
/// the largest of its kind, and the counts equal.
fn agree_to_rounding(a: &Analysis, b: &Analysis) {
    fn close(what: &str, x: &[f64], y: &[f64]) {
        assert_eq!(x.len(), y.len(), "{what}");
        let scale = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (i, (p, q)) in x.iter().zip(y).enumerate() {
            assert!(
                (p - q).abs() <= 1e-12 * scale,
                "{what}[{i}]: {p:e} vs {q:e} (scale {scale:e})"
            );
        }
    }
    fn terms(t: &[TermVectors]) -> Vec<f64> {
        t.iter()
            .flat_map(|t| [t.lift, t.drag, t.added_mass, t.rotational])
            .flat_map(|v| v.to_array())
            .collect()
    }
    let frames =
        |a: &Analysis, f: fn(&FrameTotals) -> f64| a.frames.iter().map(f).collect::<Vec<_>>();
    close("area", &frames(a, |f| f.area), &frames(b, |f| f.area));
    close(
        "alpha",
        &frames(a, |f| f.mean_alpha),
        &frames(b, |f| f.mean_alpha),
    );
    close(
        "speed",
        &frames(a, |f| f.mean_speed),
        &frames(b, |f| f.mean_speed),
    );
    close("power", &frames(a, |f| f.power), &frames(b, |f| f.power));
    let forces = |a: &Analysis| terms(&a.frames.iter().map(|f| f.forces).collect::<Vec<_>>());
    close("forces", &forces(a), &forces(b));
    close("impulse", &terms(&[a.impulse]), &terms(&[b.impulse]));
    let counts = |a: &Analysis| {
        a.frames
            .iter()
            .map(|f| (f.counted_faces, f.downstroke))
            .collect::<Vec<_>>()
    };
    assert_eq!(counts(a), counts(b));
    assert_eq!(a.warnings, b.warnings);
    let (pa, pb) = (a.per_face.as_ref().unwrap(), b.per_face.as_ref().unwrap());
    assert_eq!(pa.counted, pb.counted);
    close("per-face area", &pa.area, &pb.area);
    close("per-face alpha", &pa.alpha, &pb.alpha);
    close("per-face forces", &terms(&pa.forces), &terms(&pb.forces));
}
