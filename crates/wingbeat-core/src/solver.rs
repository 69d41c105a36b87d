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
use crate::kernel::{self, FrameOut, KernelParams, LaneInputs, Lanes, Simd, LANES};
use crate::kinematics::{Stencil, REST_SPEED};
use crate::mesh::{AnimatedMesh, FrameSource, Timing, Topology};
use crate::model::{ElementRule, ForceModel};
use crate::strip::{self, Adjacency};

/// Frames per block.
const BLOCK: usize = 64;
/// Halo frames on each side of a block: velocities need +-1, accelerations
/// and angle-of-attack rates +-2, one-sided ends up to 3.
const HALO: usize = 3;
/// Faces per parallel work item (fixed, so the summation order is fixed).
const CHUNK: usize = 512;

/// Which faces count at which frame (e.g. not occluded by another feather).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FaceMask {
    frames: usize,
    faces: usize,
    bits: Vec<u64>,
}

impl FaceMask {
    /// A mask of `frames x faces` with every entry set to `counted`.
    #[must_use]
    pub fn new(frames: usize, faces: usize, counted: bool) -> Self {
        let words = (frames * faces).div_ceil(64);
        FaceMask {
            frames,
            faces,
            bits: vec![if counted { u64::MAX } else { 0 }; words],
        }
    }
    /// Whether face `f` counts at frame `k`.
    #[must_use]
    #[inline]
    pub fn get(&self, k: usize, f: usize) -> bool {
        let i = k * self.faces + f;
        self.bits[i / 64] >> (i % 64) & 1 == 1
    }
    /// Sets whether face `f` counts at frame `k`.
    pub fn set(&mut self, k: usize, f: usize, counted: bool) {
        let i = k * self.faces + f;
        if counted {
            self.bits[i / 64] |= 1 << (i % 64);
        } else {
            self.bits[i / 64] &= !(1 << (i % 64));
        }
    }
    /// Number of frames.
    #[must_use]
    pub fn frames(&self) -> usize {
        self.frames
    }
    /// Number of faces.
    #[must_use]
    pub fn faces(&self) -> usize {
        self.faces
    }
}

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
    solve(topology, source, timing, options, mask, Simd::detect())
}

/// [`analyze_with`] on the instruction set `simd`.
fn solve(
    topology: &Topology,
    source: &dyn FrameSource,
    timing: Timing,
    options: &SolveOptions,
    mask: Option<&FaceMask>,
    simd: Simd,
) -> Result<Analysis, CoreError> {
    timing.validate()?;
    options.model.validate()?;
    let n = source.frame_count();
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
        if m.frames != n || m.faces != nf {
            return Err(CoreError::MaskShape {
                got_frames: m.frames,
                got_faces: m.faces,
                frames: n,
                faces: nf,
            });
        }
    }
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
    for b0 in (0..n).step_by(BLOCK) {
        let b1 = (b0 + BLOCK).min(n);
        let window = Window::new(b0, b1, n, timing.periodic);
        let frames = load_frames(source, &window, topology.vertex_count())?;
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
    let mut a = build_analysis(totals, timing, nf, v, per_face);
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
/// frames on demand poses them in parallel; of several bad frames in one
/// window, the one with the lowest number is reported.
fn load_frames<'a>(
    source: &'a dyn FrameSource,
    window: &Window,
    vertices: usize,
) -> Result<Vec<Cow<'a, [DVec3]>>, CoreError> {
    let frames: Vec<Result<Cow<'a, [DVec3]>, CoreError>> = (0..window.len)
        .into_par_iter()
        .map(|l| {
            let k = window.frame(l);
            let f = source.frame(k);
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
/// the error a block reports when its kernel met a non-finite position.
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
    unreachable!("the kernel saw a non-finite position, so a frame has one")
}

/// Per-frame sums over faces.
#[derive(Debug, Clone, Copy, Default)]
struct Accum {
    forces: TermVectors,
    area: f64,
    alpha_area: f64,
    speed_area: f64,
    moving_area: f64,
    power: f64,
    all_area: f64,
    vertical_area: f64,
    ventral_area: f64,
    counted: u32,
    zero_area: u32,
    at_rest: u32,
    occluded: u32,
    strip_fallback: u32,
}

impl Accum {
    fn add(&mut self, o: &Accum) {
        self.forces.lift += o.forces.lift;
        self.forces.drag += o.forces.drag;
        self.forces.added_mass += o.forces.added_mass;
        self.forces.rotational += o.forces.rotational;
        self.area += o.area;
        self.alpha_area += o.alpha_area;
        self.speed_area += o.speed_area;
        self.moving_area += o.moving_area;
        self.power += o.power;
        self.all_area += o.all_area;
        self.vertical_area += o.vertical_area;
        self.ventral_area += o.ventral_area;
        self.counted += o.counted;
        self.zero_area += o.zero_area;
        self.at_rest += o.at_rest;
        self.occluded += o.occluded;
        self.strip_fallback += o.strip_fallback;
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

struct Context<'a> {
    topology: &'a Topology,
    timing: Timing,
    options: &'a SolveOptions,
    mask: Option<&'a FaceMask>,
    adjacency: Option<&'a Adjacency>,
    simd: Simd,
}

impl Context<'_> {
    fn params(&self) -> KernelParams<'_> {
        let m = &self.options.model;
        KernelParams {
            rho: m.air.density,
            c_rot: m.rotational_coefficient(),
            preset: m.preset,
            element: m.element,
            coefficients: &m.coefficients,
            terms: m.terms,
            flight_velocity: self.options.flight_velocity,
            dt: self.timing.dt,
        }
    }

    /// The faces `faces` over the block `w`, with the loops compiled for
    /// the chosen instruction set.
    fn chunk(
        &self,
        faces: std::ops::Range<usize>,
        w: &Window,
        frames: &[Cow<'_, [DVec3]>],
        stencils: &[Option<Stencil>],
    ) -> ChunkResult {
        match self.simd {
            Simd::Baseline => {
                self.chunk_impl::<{ cfg!(target_arch = "aarch64") }, 0>(faces, w, frames, stencils)
            }
            // SAFETY: `Simd::available` chose these only where the
            // processor has the instructions.
            #[cfg(target_arch = "x86_64")]
            Simd::Avx2 => unsafe { self.chunk_avx2(faces, w, frames, stencils) },
            #[cfg(target_arch = "x86_64")]
            Simd::Avx512 => unsafe { self.chunk_avx512(faces, w, frames, stencils) },
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn chunk_avx2(
        &self,
        faces: std::ops::Range<usize>,
        w: &Window,
        frames: &[Cow<'_, [DVec3]>],
        stencils: &[Option<Stencil>],
    ) -> ChunkResult {
        self.chunk_impl::<true, 1>(faces, w, frames, stencils)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma,avx512f")]
    unsafe fn chunk_avx512(
        &self,
        faces: std::ops::Range<usize>,
        w: &Window,
        frames: &[Cow<'_, [DVec3]>],
        stencils: &[Option<Stencil>],
    ) -> ChunkResult {
        self.chunk_impl::<true, 2>(faces, w, frames, stencils)
    }

    /// The chunk's loops, with fused multiply-add when `FMA`, and lane sums
    /// in registers of width `W` (see `kernel::sum_wide`).
    #[inline(always)]
    fn chunk_impl<const FMA: bool, const W: u8>(
        &self,
        faces: std::ops::Range<usize>,
        w: &Window,
        frames: &[Cow<'_, [DVec3]>],
        stencils: &[Option<Stencil>],
    ) -> ChunkResult {
        let out_len = w.hi - w.lo;
        let mut acc = vec![Accum::default(); out_len];
        let ng = self.topology.groups().len();
        let mut gacc = vec![[0.0; 3]; out_len * ng];
        let mut records = Vec::new();
        if self.options.per_face {
            records.reserve(faces.len() * out_len);
        }
        let params = self.params();
        let mut lanes = Lanes::new();
        let mut inp = LaneInputs::new();
        let mut out = FrameOut::default();
        let mut ids: Vec<&[u32]> = Vec::with_capacity(LANES);
        let mut group_records: Vec<FaceRecord> = Vec::new();
        let mut finite = true;
        let mut next_ids: Vec<u32> = Vec::with_capacity(4 * LANES);
        for g0 in faces.clone().step_by(LANES) {
            let g1 = (g0 + LANES).min(faces.end);
            ids.clear();
            ids.extend((g0..g1).map(|f| self.topology.face(f)));
            let m = ids.len();
            // The next group's vertices, to fetch ahead while this one is
            // computed (frames are read in the same order for every group).
            next_ids.clear();
            let ahead = g1..(g1 + LANES).min(faces.end);
            next_ids.extend(ahead.flat_map(|f| self.topology.face(f).iter().copied()));
            let span = kernel::id_span(&next_ids);
            lanes.begin(&ids);
            // The lanes' face groups, once for all frames; a single group
            // (the usual case) is summed lane-wide.
            let mut lane_group = [0usize; LANES];
            for (i, g) in lane_group.iter_mut().enumerate().take(m) {
                *g = self.topology.group_of(g0 + i);
            }
            let one_group = lane_group[..m].iter().all(|&g| g == lane_group[0]);
            if self.options.per_face {
                group_records.clear();
                group_records.resize(m * out_len, FaceRecord::default());
            }
            // Frame by frame through the ring: the geometry of `t`, the
            // kinematics of `t - 2`, the forces of `t - 4`.
            for t in 0..w.len + 4 {
                if t < w.len {
                    kernel::prefetch(&frames[t], &next_ids, span);
                    kernel::geometry::<FMA>(&mut lanes, &ids, t, &frames[t]);
                }
                if let Some(st) = t
                    .checked_sub(2)
                    .and_then(|j| stencils.get(j).copied().flatten())
                {
                    kernel::kinematics::<FMA>(&mut lanes, t - 2, st, &params);
                }
                let Some(l) = t.checked_sub(4).filter(|l| (w.lo..w.hi).contains(l)) else {
                    continue;
                };
                let a = &mut acc[l - w.lo];
                let k = w.frame(l);
                let st = stencils[l].expect("output frames have a full stencil");
                kernel::coefficients(&lanes, l, &params, &mut inp);
                kernel::square_c2l(&lanes, l, &mut inp.c2l);
                inp.counted = [0.0; LANES];
                let plain = self.mask.is_none() && params.element == ElementRule::Square;
                if plain {
                    let (zero, rest) = kernel::count_plain(&lanes, l, m, &mut inp.counted);
                    a.zero_area += zero;
                    a.at_rest += rest;
                }
                for i in (0..m).filter(|_| !plain) {
                    let f = g0 + i;
                    let (area, speed, _, _) = kernel::state(&lanes, l, i);
                    if area == 0.0 {
                        a.zero_area += 1;
                        continue;
                    }
                    if !self.mask.is_none_or(|mk| mk.get(k, f)) {
                        a.occluded += 1;
                        continue;
                    }
                    inp.counted[i] = 1.0;
                    if !(speed > REST_SPEED) {
                        a.at_rest += 1;
                    }
                    if params.element == ElementRule::Strip {
                        let dir = kernel::chord_direction(&lanes, l, i);
                        let chord = (dir != DVec3::ZERO)
                            .then(|| {
                                let adj = self.adjacency.expect("adjacency for strip elements");
                                strip::local_chord(
                                    &frames[l],
                                    self.topology,
                                    adj,
                                    f,
                                    kernel::centroid(&lanes, l, i),
                                    dir,
                                )
                            })
                            .flatten();
                        match chord {
                            Some(c) => inp.c2l[i] = c * area,
                            None => a.strip_fallback += 1,
                        }
                    }
                }
                kernel::forces::<FMA, W>(&lanes, l, st, &inp, &params, &mut out);
                let fv = |j: usize| out.sums[j];
                a.forces.lift += DVec3::new(fv(0), fv(1), fv(2));
                a.forces.drag += DVec3::new(fv(3), fv(4), fv(5));
                a.forces.added_mass += DVec3::new(fv(6), fv(7), fv(8));
                a.forces.rotational += DVec3::new(fv(9), fv(10), fv(11));
                a.area += out.sums[12];
                a.alpha_area += out.sums[13];
                a.speed_area += out.sums[14];
                a.moving_area += out.sums[15];
                a.power += out.sums[16];
                a.all_area += out.sums[17];
                a.vertical_area += out.sums[18];
                a.ventral_area += out.sums[19];
                a.counted += inp.counted.iter().filter(|&&c| c > 0.0).count() as u32;
                let row = (l - w.lo) * ng;
                if one_group {
                    let g = &mut gacc[row + lane_group[0]];
                    g[0] += out.sums[12];
                    g[1] += out.sums[13];
                    g[2] += out.sums[15];
                } else {
                    for i in 0..m {
                        let g = &mut gacc[row + lane_group[i]];
                        g[0] += out.area[i];
                        g[1] += out.alpha_area[i];
                        g[2] += out.moving_area[i];
                    }
                }
                if self.options.per_face {
                    for i in 0..m {
                        let (area, speed, alpha, _) = kernel::state(&lanes, l, i);
                        let counted = inp.counted[i] > 0.0;
                        let v =
                            |j: usize| DVec3::new(out.f[j][i], out.f[j + 1][i], out.f[j + 2][i]);
                        group_records[i * out_len + (l - w.lo)] = FaceRecord {
                            area,
                            alpha: if counted && speed > REST_SPEED {
                                alpha
                            } else {
                                0.0
                            },
                            speed: if counted { speed } else { 0.0 },
                            counted,
                            forces: TermVectors {
                                lift: v(0),
                                drag: v(3),
                                added_mass: v(6),
                                rotational: v(9),
                            },
                        };
                    }
                }
            }
            finite &= lanes.finite();
            records.extend_from_slice(&group_records);
        }
        ChunkResult {
            frames: acc,
            groups: gacc,
            faces: records,
            finite,
        }
    }
}

fn build_analysis(
    totals: Vec<Accum>,
    timing: Timing,
    faces: usize,
    flight_velocity: DVec3,
    per_face: Option<PerFaceFields>,
) -> Analysis {
    let mut warnings = Warnings::default();
    let frames: Vec<FrameTotals> = totals
        .iter()
        .enumerate()
        .map(|(k, a)| {
            warnings.zero_area_face_frames += u64::from(a.zero_area);
            warnings.rest_face_frames += u64::from(a.at_rest);
            warnings.occluded_face_frames += u64::from(a.occluded);
            warnings.strip_fallback_face_frames += u64::from(a.strip_fallback);
            let vertical_velocity = if a.all_area > 0.0 {
                a.vertical_area / a.all_area
            } else {
                0.0
            };
            FrameTotals {
                frame: k,
                time: k as f64 * timing.dt,
                area: a.area,
                mean_alpha: if a.moving_area > 0.0 {
                    a.alpha_area / a.moving_area
                } else {
                    0.0
                },
                mean_speed: if a.area > 0.0 {
                    a.speed_area / a.area
                } else {
                    0.0
                },
                forces: a.forces,
                power: a.power,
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
        if a.area > 0.0 && a.ventral_area > 0.5 * a.area {
            warnings.ventral_mid_downstroke = Some((k, a.ventral_area / a.area));
        }
    }
    let mut a = Analysis::new(timing, faces, flight_velocity, frames, warnings, per_face);
    // A wing that does not beat up and down (a horizontal stroke plane) has
    // no downstroke to check, and turns its dorsal side down on purpose.
    if !a.beats_up_and_down() {
        a.warnings.ventral_mid_downstroke = None;
    }
    a
}

#[cfg(test)]
mod tests {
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

    #[test]
    fn instruction_sets_agree() {
        let levels = Simd::available();
        let fit = CoefficientModel::Fit(FitCoefficients::dickinson_1999());
        let mut cases = Vec::new();
        for periodic in [true, false] {
            let mesh = mixed_wing(periodic);
            let nf = mesh.topology.face_count();
            let n = mesh.frame_count();
            let mut mask = FaceMask::new(n, nf, true);
            for k in 0..n {
                for f in (k % 5..nf).step_by(5) {
                    mask.set(k, f, false);
                }
            }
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
        for (mesh, options, mask) in &cases {
            let run = |simd| {
                solve(
                    &mesh.topology,
                    mesh,
                    mesh.timing,
                    options,
                    mask.as_ref(),
                    simd,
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
            let e = analyze_with(&topology, &source, timing, &SolveOptions::default(), None)
                .unwrap_err();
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
}
