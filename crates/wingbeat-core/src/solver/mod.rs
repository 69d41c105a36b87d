//! Evaluation of the force model on every face at every frame.
//!
//! Frames are processed in blocks (so a mesh posed on demand never needs all
//! its frames in memory at once), each block with a halo of frames on either
//! side for the finite differences. Within a block the faces are split into
//! fixed chunks evaluated in parallel; each chunk sums its faces in order and
//! the chunks' sums are added in chunk order, so the result does not depend
//! on the number of threads: parallel equals serial, bit for bit.

use std::borrow::Cow;

use glam::DVec3;
use rayon::prelude::*;

use crate::analysis::{Analysis, FrameTotals, PerFaceFields, TermVectors, Warnings};
use crate::error::CoreError;
use crate::kernel::{sum, Simd};
use crate::kinematics::Stencil;
use crate::mesh::{AnimatedMesh, FrameSource, Timing, Topology};
use crate::model::{ElementRule, ForceModel};
use crate::seam::Seam;
use crate::sides::Sides;
use crate::strip::Adjacency;

// The instruction-set dispatch calls the kernel's target-feature copies.
#[allow(unsafe_code)]
mod chunk;
mod mask;
#[cfg(test)]
mod tests;

use chunk::Context;
pub use mask::FaceMask;

/// Frames per block for per-face output (a block's records are held for
/// every face), and the fewest where a source poses its frames.
const BLOCK: usize = 64;
/// The fewest frames per block where a source holds its frames: copies
/// cost nothing, and longer blocks recompute fewer halo frames (measured:
/// 8 % faster on the 200,000-face x 100-frame benchmark wing than 64).
const HELD_BLOCK: usize = 128;
/// Frames per block, at most: a group of faces walks a whole block while
/// the next group's vertices are fetched ahead for it, and longer walks let
/// those fall out of the cache.
const MAX_BLOCK: usize = 512;
/// Bytes of vertex positions a block's frames may take.
const BLOCK_BYTES: usize = 64 << 20;
/// Halo frames on each side of a block: velocities need +-1, accelerations
/// and angle-of-attack rates +-2, one-sided ends up to 3.
const HALO: usize = 3;
/// Faces per parallel work item (fixed, so the summation order is fixed).
const CHUNK: usize = 512;

/// What to compute.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SolveOptions {
    /// The force model.
    pub model: ForceModel,
    /// Flight velocity `V` (m/s, analysis frame), added to every face's
    /// velocity: `U = dC/dt + V`. Zero for a lab-frame mesh (the forward
    /// motion is in the positions) or for hovering.
    pub flight_velocity: DVec3,
    /// Keep per-face, per-frame fields in the result (memory: about 120
    /// bytes per face-frame).
    pub per_face: bool,
}

/// Analyses an in-memory animated mesh.
pub fn analyze(mesh: &AnimatedMesh, options: &SolveOptions) -> Result<Analysis, CoreError> {
    analyze_with(&mesh.topology, mesh, mesh.timing, options, None)
}

/// Analyses any frame source, optionally counting only the faces `mask` marks.
/// A non-finite position that a face uses is refused (`CoreError::NonFinite`,
/// naming the first such frame and vertex); vertices no face uses do not
/// matter and are not checked.
pub fn analyze_with(
    topology: &Topology,
    source: &dyn FrameSource,
    timing: Timing,
    options: &SolveOptions,
    mask: Option<&FaceMask>,
) -> Result<Analysis, CoreError> {
    let block = block_len(
        topology.vertex_count(),
        options.per_face,
        source.holds_frames(),
    );
    solve(
        topology,
        source,
        timing,
        options,
        mask,
        Simd::detect(),
        block,
    )
}

/// Frames per block for meshes of `vertices` vertices: [`BLOCK`] for
/// per-face output; else as many as fit in [`BLOCK_BYTES`], at least
/// [`HELD_BLOCK`] for a source that `holds` its frames and [`BLOCK`] for one
/// that poses them, and at most [`MAX_BLOCK`]. The results do not depend
/// on it (each frame's values come from its own stencil, and the sums run
/// in frame order).
fn block_len(vertices: usize, per_face: bool, holds: bool) -> usize {
    if per_face {
        return BLOCK;
    }
    let fewest = if holds { HELD_BLOCK } else { BLOCK };
    let frame_bytes = vertices.max(1) * std::mem::size_of::<DVec3>();
    (BLOCK_BYTES / frame_bytes).clamp(fewest, MAX_BLOCK)
}

/// Checks what a solve is given: the timing, the model, at least three
/// frames, a finite flight velocity, a mask of the mesh's shape. Returns
/// the frame count `n`.
fn check_inputs(
    topology: &Topology,
    n: usize,
    timing: Timing,
    options: &SolveOptions,
    mask: Option<&FaceMask>,
) -> Result<usize, CoreError> {
    timing.validate()?;
    options.model.validate()?;
    if n < 3 {
        return Err(CoreError::TooFewFrames(n));
    }
    let v = options.flight_velocity;
    if !v.is_finite() {
        return Err(CoreError::param(
            "flight-velocity",
            format!("must be three finite numbers (m/s), got {v:?}"),
        ));
    }
    let nf = topology.face_count();
    if let Some(m) = mask {
        if m.frames() != n || m.faces() != nf {
            return Err(CoreError::MaskShape {
                got_frames: m.frames(),
                got_faces: m.faces(),
                frames: n,
                faces: nf,
            });
        }
    }
    Ok(n)
}

/// [`analyze_with`] on the instruction set `simd`, `block` frames at a time.
fn solve(
    topology: &Topology,
    source: &dyn FrameSource,
    timing: Timing,
    options: &SolveOptions,
    mask: Option<&FaceMask>,
    simd: Simd,
    block: usize,
) -> Result<Analysis, CoreError> {
    let n = check_inputs(topology, source.frame_count(), timing, options, mask)?;
    let v = options.flight_velocity;
    let nf = topology.face_count();
    let adjacency = (options.model.element == ElementRule::Strip).then(|| Adjacency::new(topology));
    let ctx = Context {
        topology,
        timing,
        options,
        mask,
        adjacency: adjacency.as_ref(),
        simd,
    };
    let mut totals = vec![Accum::default(); n];
    let ng = topology.groups().len();
    let mut group_sums = vec![[0.0f64; 3]; n * ng];
    let mut per_face = options.per_face.then(|| PerFaceFields::zeroed(n, nf));
    let chunks = nf.div_ceil(CHUNK);
    // Buffers a posing source writes its frames into, reused block to block.
    let mut pool: Vec<Vec<DVec3>> = Vec::new();
    // Whether the mesh seems to hold both wings, from frames the blocks load.
    let mut sides = Sides::new(n);
    // Whether a periodic clip is one period, from the steps about its seam.
    let mut seam = Seam::new(n, timing.periodic);
    for b0 in (0..n).step_by(block) {
        let b1 = (b0 + block).min(n);
        let window = Window::new(b0, b1, n, timing.periodic);
        let frames = load_frames(source, &window, topology.vertex_count(), &mut pool)?;
        let stencils: Vec<Option<Stencil>> = (0..window.len)
            .map(|l| Some(window.stencil(l)).filter(|st| st.fits(l, window.len)))
            .collect();
        let results: Vec<ChunkResult> = (0..chunks)
            .into_par_iter()
            .map(|c| {
                ctx.chunk(
                    c * CHUNK..((c + 1) * CHUNK).min(nf),
                    &window,
                    &frames,
                    &stencils,
                )
            })
            .collect();
        // Every position a face uses went through the kernel, which reports
        // whether all were finite; only then is the window searched.
        if results.iter().any(|r| !r.finite) {
            return Err(first_non_finite(&frames, &window));
        }
        for (l, f) in frames.iter().enumerate().take(window.hi).skip(window.lo) {
            if sides.wants(window.frame(l)) {
                sides.look(topology, f);
            }
        }
        if let Some(seam) = seam.as_mut() {
            for l in 1..window.len {
                seam.look(
                    window.frame(l - 1),
                    window.frame(l),
                    &frames[l - 1],
                    &frames[l],
                );
            }
        }
        for (c, r) in results.into_iter().enumerate() {
            for (i, a) in r.frames.iter().enumerate() {
                totals[b0 + i].add(a);
            }
            for (j, g) in r.groups.iter().enumerate() {
                let t = &mut group_sums[b0 * ng + j];
                t[0] += g[0];
                t[1] += g[1];
                t[2] += g[2];
            }
            if let Some(pf) = per_face.as_mut() {
                let f0 = c * CHUNK;
                for (j, rec) in r.faces.iter().enumerate() {
                    let (fl, kl) = (j / (b1 - b0), j % (b1 - b0));
                    pf.store(b0 + kl, f0 + fl, rec);
                }
            }
        }
    }
    let groups = group_sums
        .iter()
        .map(|g| crate::analysis::GroupFrame {
            area: g[0],
            mean_alpha: if g[2] > 0.0 { g[1] / g[2] } else { 0.0 },
        })
        .collect();
    let mut a = build_analysis(totals, timing, topology, v, per_face, sides.both())?;
    a.warnings.periodic_seam = seam.and_then(|s| s.verdict());
    a.warnings.across_plane = sides.across();
    a.groups = crate::analysis::GroupSeries {
        groups: ng,
        frames: groups,
    };
    Ok(a)
}

/// The frames a block reads, in unwrapped frame numbers `start..start+len`.
struct Window {
    start: isize,
    len: usize,
    /// Local index of the first output frame.
    lo: usize,
    /// Local index past the last output frame.
    hi: usize,
    frames: usize,
    periodic: bool,
}

impl Window {
    fn new(b0: usize, b1: usize, n: usize, periodic: bool) -> Window {
        let (start, end) = if periodic {
            (b0 as isize - HALO as isize, (b1 + HALO) as isize)
        } else {
            (
                b0.saturating_sub(HALO) as isize,
                (b1 + HALO).min(n) as isize,
            )
        };
        Window {
            start,
            len: (end - start) as usize,
            lo: (b0 as isize - start) as usize,
            hi: (b1 as isize - start) as usize,
            frames: n,
            periodic,
        }
    }
    /// The frame number (0..n) of local index `l`.
    fn frame(&self, l: usize) -> usize {
        (self.start + l as isize).rem_euclid(self.frames as isize) as usize
    }
    /// The difference stencil at local index `l`.
    fn stencil(&self, l: usize) -> Stencil {
        Stencil::at(self.frame(l), self.frames, self.periodic)
    }
}

/// The window's frames, each checked for its vertex count; the kernel
/// checks the positions it uses for finiteness. A source that poses its
/// frames on demand poses them in parallel, into `pool`'s buffers (grown to
/// the window's length and kept for the next window); of several bad frames
/// in one window, the one with the lowest number is reported.
fn load_frames<'a>(
    source: &'a dyn FrameSource,
    window: &Window,
    vertices: usize,
    pool: &'a mut Vec<Vec<DVec3>>,
) -> Result<Vec<Cow<'a, [DVec3]>>, CoreError> {
    if pool.len() < window.len {
        pool.resize_with(window.len, Vec::new);
    }
    let posed: Vec<bool> = pool[..window.len]
        .par_iter_mut()
        .enumerate()
        .map(|(l, buf)| source.frame_into(window.frame(l), buf))
        .collect();
    let pool: &'a [Vec<DVec3>] = pool;
    let frames: Vec<Result<Cow<'a, [DVec3]>, CoreError>> = (0..window.len)
        .into_par_iter()
        .map(|l| {
            let k = window.frame(l);
            let f = if posed[l] {
                Cow::Borrowed(pool[l].as_slice())
            } else {
                source.frame(k)
            };
            if f.len() != vertices {
                return Err(CoreError::FrameVertexCount {
                    frame: k,
                    got: f.len(),
                    expected: vertices,
                });
            }
            Ok(f)
        })
        .collect();
    let first_bad = frames
        .iter()
        .filter_map(|f| f.as_ref().err())
        .min_by_key(|e| match e {
            CoreError::FrameVertexCount { frame, .. } => *frame,
            _ => usize::MAX,
        });
    if let Some(e) = first_bad {
        return Err(e.clone());
    }
    frames.into_iter().collect()
}

/// The first non-finite coordinate of the window's frames, in frame order:
/// the error a block reports when its kernel met a non-finite centroid. If
/// every coordinate is finite, the centroid overflowed.
fn first_non_finite(frames: &[Cow<'_, [DVec3]>], window: &Window) -> CoreError {
    for (l, f) in frames.iter().enumerate() {
        if let Some((vertex, p)) = f.iter().enumerate().find(|(_, p)| !p.is_finite()) {
            let value = p
                .to_array()
                .into_iter()
                .find(|x| !x.is_finite())
                .unwrap_or(f64::NAN);
            return CoreError::NonFinite {
                frame: window.frame(l),
                vertex,
                value,
            };
        }
    }
    CoreError::Overflow {
        frame: window.frame(window.lo),
        what: "a face's centroid",
    }
}

/// Per-frame sums over faces: the lane sums in the kernel's order
/// (`kernel::sum`), and counts of faces.
#[derive(Debug, Clone, Copy, Default)]
struct Accum {
    sums: [f64; sum::COUNT],
    counted: u32,
    zero_area: u32,
    at_rest: u32,
    occluded: u32,
    strip_fallback: u32,
}

impl Accum {
    fn add(&mut self, o: &Accum) {
        self.add_sums(&o.sums);
        self.counted += o.counted;
        self.zero_area += o.zero_area;
        self.at_rest += o.at_rest;
        self.occluded += o.occluded;
        self.strip_fallback += o.strip_fallback;
    }

    /// Adds one frame's lane sums.
    #[inline(always)]
    fn add_sums(&mut self, sums: &[f64; sum::COUNT]) {
        for (a, b) in self.sums.iter_mut().zip(sums) {
            *a += b;
        }
    }

    fn get(&self, k: usize) -> f64 {
        self.sums[k]
    }

    /// The four terms (N).
    fn forces(&self) -> TermVectors {
        let v = |k: usize| DVec3::from_slice(&self.sums[k..k + 3]);
        TermVectors {
            lift: v(sum::LIFT),
            drag: v(sum::DRAG),
            added_mass: v(sum::ADDED_MASS),
            rotational: v(sum::ROTATIONAL),
        }
    }
}

/// One face at one frame, as kept for per-face output.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct FaceRecord {
    pub area: f64,
    pub alpha: f64,
    pub speed: f64,
    pub counted: bool,
    pub forces: TermVectors,
}

struct ChunkResult {
    frames: Vec<Accum>,
    /// `[frame_in_block * groups + group]`: counted area, area-weighted
    /// angle of attack, moving area.
    groups: Vec<[f64; 3]>,
    /// `[face_in_chunk * block_frames + frame_in_block]`, when per-face output is on.
    faces: Vec<FaceRecord>,
    /// Every position the chunk's faces use in the window is finite.
    finite: bool,
}

fn build_analysis(
    totals: Vec<Accum>,
    timing: Timing,
    topology: &Topology,
    flight_velocity: DVec3,
    per_face: Option<PerFaceFields>,
    both_sides: Option<(f64, f64)>,
) -> Result<Analysis, CoreError> {
    let mut warnings = Warnings {
        closed_surface: topology.is_closed(),
        closed_pieces: topology.closed_pieces(),
        both_sides,
        ..Warnings::default()
    };
    let frames: Vec<FrameTotals> = totals
        .iter()
        .enumerate()
        .map(|(k, a)| {
            warnings.zero_area_face_frames += u64::from(a.zero_area);
            warnings.rest_face_frames += u64::from(a.at_rest);
            warnings.occluded_face_frames += u64::from(a.occluded);
            warnings.strip_fallback_face_frames += u64::from(a.strip_fallback);
            let vertical_velocity = if a.get(sum::ALL_AREA) > 0.0 {
                a.get(sum::VERTICAL_AREA) / a.get(sum::ALL_AREA)
            } else {
                0.0
            };
            FrameTotals {
                frame: k,
                time: k as f64 * timing.dt,
                area: a.get(sum::AREA),
                mean_alpha: if a.get(sum::MOVING_AREA) > 0.0 {
                    a.get(sum::ALPHA_AREA) / a.get(sum::MOVING_AREA)
                } else {
                    0.0
                },
                mean_speed: if a.get(sum::AREA) > 0.0 {
                    a.get(sum::SPEED_AREA) / a.get(sum::AREA)
                } else {
                    0.0
                },
                forces: a.forces(),
                power: a.get(sum::POWER),
                vertical_velocity,
                downstroke: vertical_velocity < 0.0,
                counted_faces: a.counted as usize,
            }
        })
        .collect();
    // Orientation check at mid-downstroke: the frame where the wing moves
    // down fastest.
    if let Some((k, _)) = frames
        .iter()
        .enumerate()
        .filter(|(_, f)| f.vertical_velocity < 0.0)
        .min_by(|a, b| a.1.vertical_velocity.total_cmp(&b.1.vertical_velocity))
    {
        let a = &totals[k];
        if a.get(sum::AREA) > 0.0 && a.get(sum::VENTRAL_AREA) > 0.5 * a.get(sum::AREA) {
            warnings.ventral_mid_downstroke =
                Some((k, a.get(sum::VENTRAL_AREA) / a.get(sum::AREA)));
        }
    }
    let faces = topology.face_count();
    let mut a = Analysis::new(timing, faces, flight_velocity, frames, warnings, per_face);
    // A wing that does not beat up and down (a horizontal stroke plane) has
    // no downstroke to check, and turns its dorsal side down on purpose.
    if !a.beats_up_and_down() {
        a.warnings.ventral_mid_downstroke = None;
    }
    finite_results(&a)?;
    Ok(a)
}

/// An error naming the first frame whose totals (or the clip's sums of
/// them) are not finite. Finite coordinates can still overflow: a face's
/// force goes as the fourth power of its size over the frame interval
/// squared.
fn finite_results(a: &Analysis) -> Result<(), CoreError> {
    let vectors = |t: &crate::analysis::TermVectors| {
        [t.lift, t.drag, t.added_mass, t.rotational]
            .iter()
            .all(|v| v.is_finite())
    };
    for f in &a.frames {
        let what = if !vectors(&f.forces) {
            "the force"
        } else if !f.power.is_finite() {
            "the aerodynamic power"
        } else if !(f.area.is_finite() && f.mean_speed.is_finite()) {
            "the area or the mean speed"
        } else if !(f.mean_alpha.is_finite() && f.vertical_velocity.is_finite()) {
            "the mean angle of attack or the vertical velocity"
        } else {
            continue;
        };
        return Err(CoreError::Overflow {
            frame: f.frame,
            what,
        });
    }
    if !(vectors(&a.impulse) && a.mean_power.is_finite()) {
        return Err(CoreError::Overflow {
            frame: a.frames.len().saturating_sub(1),
            what: "the impulse over the clip",
        });
    }
    Ok(())
}
