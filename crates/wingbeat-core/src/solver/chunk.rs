//! One chunk of faces over one block of frames: the frame-by-frame walk
//! through the kernel's ring, compiled once per instruction set.

use std::borrow::Cow;

use glam::DVec3;

use super::FaceMask;
use super::{Accum, ChunkResult, FaceRecord, SolveOptions, Window};
use crate::analysis::TermVectors;
use crate::kernel::{self, isa, sum, FrameOut, KernelParams, LaneInputs, Lanes, Simd, LANES};
use crate::kinematics::{Stencil, REST_SPEED};
use crate::mesh::{Timing, Topology};
use crate::model::ElementRule;
use crate::strip::{self, Adjacency};

/// Frames in a block below which the next group's vertices are not
/// prefetched (see the group loop).
const PREFETCH_MIN_FRAMES: usize = 16;

/// What every chunk of a solve shares.
pub(super) struct Context<'a> {
    pub(super) topology: &'a Topology,
    pub(super) timing: Timing,
    pub(super) options: &'a SolveOptions,
    pub(super) mask: Option<&'a FaceMask>,
    pub(super) adjacency: Option<&'a Adjacency>,
    pub(super) simd: Simd,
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
    pub(super) fn chunk(
        &self,
        faces: std::ops::Range<usize>,
        w: &Window,
        frames: &[Cow<'_, [DVec3]>],
        stencils: &[Option<Stencil>],
    ) -> ChunkResult {
        match self.simd {
            Simd::Baseline => self.chunk_impl::<{ cfg!(target_arch = "aarch64") }, _>(
                isa::Baseline,
                faces,
                w,
                frames,
                stencils,
            ),
            // SAFETY: the token `t` exists only where detection found the
            // instructions the function is compiled for.
            #[cfg(target_arch = "x86_64")]
            Simd::Avx2(t) => unsafe { self.chunk_avx2(t, faces, w, frames, stencils) },
            #[cfg(target_arch = "x86_64")]
            Simd::Avx512(t) => unsafe { self.chunk_avx512(t, faces, w, frames, stencils) },
        }
    }

    /// [`Self::chunk_impl`] compiled for AVX2 and FMA.
    ///
    /// # Safety
    /// The processor must have AVX2 and FMA, which the token `isa` proves.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn chunk_avx2(
        &self,
        isa: isa::Avx2,
        faces: std::ops::Range<usize>,
        w: &Window,
        frames: &[Cow<'_, [DVec3]>],
        stencils: &[Option<Stencil>],
    ) -> ChunkResult {
        self.chunk_impl::<true, _>(isa, faces, w, frames, stencils)
    }

    /// [`Self::chunk_impl`] compiled for AVX-512F, AVX2 and FMA.
    ///
    /// # Safety
    /// The processor must have AVX-512F, AVX2 and FMA, which the token
    /// `isa` proves.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma,avx512f")]
    unsafe fn chunk_avx512(
        &self,
        isa: isa::Avx512,
        faces: std::ops::Range<usize>,
        w: &Window,
        frames: &[Cow<'_, [DVec3]>],
        stencils: &[Option<Stencil>],
    ) -> ChunkResult {
        self.chunk_impl::<true, _>(isa, faces, w, frames, stencils)
    }

    /// The chunk's loops, with fused multiply-add when `FMA`, and lane sums
    /// and corner fetches with the intrinsics of `isa` (see
    /// `kernel::sums::lane_sums`).
    // About 175 lines, kept whole on purpose: the loop over faces and frames
    // that the solver spends its time in, inlined into each instruction-set
    // variant; its gathers, kernel calls and stores share the chunk's
    // buffers and per-lane state, which splitting would pass through calls
    // in the hot loop. Its stages are marked by comments.
    #[inline(always)]
    fn chunk_impl<const FMA: bool, I: isa::Isa>(
        &self,
        isa: I,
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
        let mut next_lines: Vec<u32> = Vec::with_capacity(8 * LANES);
        // Strip elements: where the chords are walked from, and the chords.
        let (mut starts, mut chords) = (Vec::new(), Vec::new());
        // Nothing masked and square elements: the counted flags in one loop.
        let plain = self.mask.is_none() && params.element == ElementRule::Square;
        for g0 in faces.clone().step_by(LANES) {
            let g1 = (g0 + LANES).min(faces.end);
            ids.clear();
            ids.extend((g0..g1).map(|f| self.topology.face(f)));
            let m = ids.len();
            // The next group's vertices, to fetch ahead while this one is
            // computed (frames are read in the same order for every group).
            // Finding their cache lines costs a sort per group, which a
            // block of a few frames does not repay.
            next_ids.clear();
            next_lines.clear();
            if w.len >= PREFETCH_MIN_FRAMES {
                let ahead = g1..(g1 + LANES).min(faces.end);
                next_ids.extend(ahead.flat_map(|f| self.topology.face(f).iter().copied()));
                kernel::cache_lines(&next_ids, &mut next_lines);
            }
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
                    kernel::prefetch(&frames[t], &next_lines);
                    kernel::geometry::<FMA, I>(isa, &mut lanes, &ids, t, &frames[t]);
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
                let st = stencils[l].expect("output frames have a full stencil");
                kernel::coefficients::<FMA>(&lanes, l, &params, &mut inp);
                kernel::square_c2l(&lanes, l, &mut inp.c2l);
                if plain {
                    let (zero, rest) = kernel::count_plain(&lanes, l, &mut inp.counted);
                    a.zero_area += zero;
                    a.counted += m as u32 - zero;
                    a.at_rest += rest;
                } else {
                    inp.counted = [0.0; LANES];
                    starts.clear();
                    // The frame number, for the mask (a division: not in the
                    // plain path).
                    let k = w.frame(l);
                    for i in 0..m {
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
                        a.counted += 1;
                        if !(speed > REST_SPEED) {
                            a.at_rest += 1;
                        }
                        if params.element == ElementRule::Strip {
                            let dir = kernel::chord_direction(&lanes, l, i);
                            if dir == DVec3::ZERO {
                                a.strip_fallback += 1;
                            } else {
                                starts.push(strip::ChordStart {
                                    face: f,
                                    point: kernel::centroid(&lanes, l, i),
                                    dir,
                                });
                            }
                        }
                    }
                    if !starts.is_empty() {
                        let adj = self.adjacency.expect("adjacency for strip elements");
                        strip::local_chords(&frames[l], self.topology, adj, &starts, &mut chords);
                        for (s, chord) in starts.iter().zip(&chords) {
                            let i = s.face - g0;
                            match chord {
                                Some(c) => inp.c2l[i] = c * kernel::state(&lanes, l, i).0,
                                None => a.strip_fallback += 1,
                            }
                        }
                    }
                }
                kernel::forces::<FMA, I>(isa, &lanes, l, st, &inp, &params, &mut out);
                a.add_sums(&out.sums);
                let row = (l - w.lo) * ng;
                if one_group {
                    let g = &mut gacc[row + lane_group[0]];
                    g[0] += out.sums[sum::AREA];
                    g[1] += out.sums[sum::ALPHA_AREA];
                    g[2] += out.sums[sum::MOVING_AREA];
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
