//! Fetching the corners of a group's faces at one frame into the kernel's
//! scratch, `[corner][axis][lane]`, by the fastest means the instruction set
//! has.

use glam::DVec3;

use super::isa::Isa;
#[cfg(any(test, target_arch = "x86_64"))]
use super::Lane;
use super::{Lanes, LANES};

/// The corners of the group's faces at one frame into the scratch
/// `corners`, `[corner][axis][lane]`: every lane below `m` (the faces) is
/// written and the rest are zeroed, so the scratch needs no clearing
/// between calls. Given AVX2 or AVX-512 (`_isa`) by the processor's gather
/// instructions, or with AVX-512 where eight lanes' corners are eight
/// consecutive vertices by three plain loads; else one coordinate at a
/// time. The same values every way.
#[inline(always)]
pub(super) fn gather_corners<I: Isa>(_isa: I, s: &mut Lanes, pos: &[DVec3]) {
    let m = s.m;
    assert!(s.max_id < pos.len(), "a face's vertex is not in the frame");
    let vector = cfg!(target_arch = "x86_64") && I::W > 0 && s.offsets_fit;
    for (j, corner) in s.corners.iter_mut().enumerate() {
        if vector {
            #[cfg(target_arch = "x86_64")]
            {
                let off = &s.corner_offsets[j];
                if I::W == 2 {
                    for c in 0..LANES / 8 {
                        // SAFETY: `I::W == 2` only for `isa::Avx512`, whose
                        // value `_isa` exists only where AVX-512F was
                        // detected; every offset is `3 v` of a vertex of
                        // `pos` (`offsets_fit`, `max_id` checked above).
                        unsafe { corner_block_avx512(corner, off, c, s.runs[j][c], pos) };
                    }
                } else {
                    for c in 0..LANES / 4 {
                        // SAFETY: `I::W == 1` only for `isa::Avx2`, whose
                        // value exists only where AVX2 was detected; the
                        // offsets are as for AVX-512.
                        unsafe { corner_block_avx2(corner, off, c, s.runs4[j][c], pos) };
                    }
                }
            }
        } else {
            for (i, &id) in s.corner_ids[j][..m].iter().enumerate() {
                // SAFETY: `id <= max_id < pos.len()`, checked just above.
                let v = unsafe { *pos.get_unchecked(id as usize) };
                corner[0][i] = v.x;
                corner[1][i] = v.y;
                corner[2][i] = v.z;
            }
        }
        for axis in corner.iter_mut() {
            axis[m..].fill(0.0);
        }
    }
}

// `DVec3` is three `f64`s with nothing between (glam's layout for the
// type), so coordinate `a` of vertex `v` is `f64` number `3 v + a` of the
// positions.
const _: () = assert!(std::mem::size_of::<DVec3>() == 24);

/// Lanes `8c..8c + 8` of one corner, `[axis][lane]`, from the offsets `off`
/// (`3 v`, see `Lanes::corner_offsets`): where `run` (the eight vertices
/// are consecutive), three loads of the 24 coordinates and six permutations
/// that sort them into x, y and z; else three gathers.
///
/// # Safety
/// Only where AVX-512F is enabled; every offset is `3 v` for a vertex `v`
/// of `pos`, and `c < LANES / 8`.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn corner_block_avx512(
    corner: &mut [Lane; 3],
    off: &[i32; LANES],
    c: usize,
    run: bool,
    pos: &[DVec3],
) {
    use std::arch::x86_64::{
        __m256i, _mm256_loadu_si256, _mm512_i32gather_pd, _mm512_loadu_pd, _mm512_permutex2var_pd,
        _mm512_setr_epi64, _mm512_storeu_pd,
    };
    let base = pos.as_ptr().cast::<f64>();
    let lane = 8 * c;
    // SAFETY: the caller has AVX-512F. A run's vertices are `v..v + 8`, all
    // in `pos`, so the 24 `f64`s from `3 v` are inside it; a gather reads
    // `3 v + a`, `a < 3`, of vertices of `pos`. The stores write lanes
    // `8c..8c + 8 <= LANES` of each axis.
    unsafe {
        let mut out = |a: usize| corner[a].as_mut_ptr().add(lane);
        if run {
            let p = base.add(off[lane] as usize);
            // x0 y0 z0 x1 y1 z1 x2 y2 | z2 x3 y3 z3 x4 y4 z4 x5 | y5 z5 x6 ...
            let (a, b, e) = (
                _mm512_loadu_pd(p),
                _mm512_loadu_pd(p.add(8)),
                _mm512_loadu_pd(p.add(16)),
            );
            // Each axis: its first five or six from the first two loads
            // (indices 8 and up pick from the second), the rest from the
            // third.
            let first = [
                _mm512_setr_epi64(0, 3, 6, 9, 12, 15, 0, 0),
                _mm512_setr_epi64(1, 4, 7, 10, 13, 0, 0, 0),
                _mm512_setr_epi64(2, 5, 8, 11, 14, 0, 0, 0),
            ];
            let rest = [
                _mm512_setr_epi64(0, 1, 2, 3, 4, 5, 10, 13),
                _mm512_setr_epi64(0, 1, 2, 3, 4, 8, 11, 14),
                _mm512_setr_epi64(0, 1, 2, 3, 4, 9, 12, 15),
            ];
            for axis in 0..3 {
                let ab = _mm512_permutex2var_pd(a, first[axis], b);
                _mm512_storeu_pd(out(axis), _mm512_permutex2var_pd(ab, rest[axis], e));
            }
        } else {
            let o = _mm256_loadu_si256(off.as_ptr().add(lane).cast::<__m256i>());
            for axis in 0..3 {
                let v = _mm512_i32gather_pd::<8>(o, base.add(axis));
                _mm512_storeu_pd(out(axis), v);
            }
        }
    }
}

/// Lanes `4c..4c + 4` of one corner (see [`corner_block_avx512`]): where
/// `run` (the four vertices are consecutive), three loads of the 12
/// coordinates sorted into x, y and z by two lane swaps, two blends and
/// three shuffles; else three AVX2 gathers.
///
/// # Safety
/// Only where AVX2 is enabled; every offset is `3 v` for a vertex `v` of
/// `pos`, and `c < LANES / 4`.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn corner_block_avx2(
    corner: &mut [Lane; 3],
    off: &[i32; LANES],
    c: usize,
    run: bool,
    pos: &[DVec3],
) {
    use std::arch::x86_64::{
        __m128i, _mm256_blend_pd, _mm256_i32gather_pd, _mm256_loadu_pd, _mm256_permute2f128_pd,
        _mm256_shuffle_pd, _mm256_storeu_pd, _mm_loadu_si128,
    };
    let base = pos.as_ptr().cast::<f64>();
    let lane = 4 * c;
    // SAFETY: the caller has AVX2. A run's vertices are `v..v + 4`, all in
    // `pos`, so the 12 `f64`s from `3 v` are inside it; a gather reads
    // `3 v + a`, `a < 3`, of vertices of `pos`; the stores write lanes
    // `4c..4c + 4 <= LANES` of each axis.
    unsafe {
        let mut out = |a: usize| corner[a].as_mut_ptr().add(lane);
        if run {
            let p = base.add(off[lane] as usize);
            // a = x0 y0 | z0 x1, b = y1 z1 | x2 y2, e = z2 x3 | y3 z3
            // (128-bit halves).
            let (a, b, e) = (
                _mm256_loadu_pd(p),
                _mm256_loadu_pd(p.add(4)),
                _mm256_loadu_pd(p.add(8)),
            );
            let u = _mm256_permute2f128_pd::<0x30>(a, e); // x0 y0 | y3 z3
            let v = _mm256_permute2f128_pd::<0x21>(a, e); // z0 x1 | z2 x3
            let s = _mm256_blend_pd::<0b1100>(u, b); // x0 y0 | x2 y2
            let r = _mm256_blend_pd::<0b1100>(b, u); // y1 z1 | y3 z3
            _mm256_storeu_pd(out(0), _mm256_shuffle_pd::<0b1010>(s, v)); // x0 x1 x2 x3
            _mm256_storeu_pd(out(1), _mm256_shuffle_pd::<0b0101>(s, r)); // y0 y1 y2 y3
            _mm256_storeu_pd(out(2), _mm256_shuffle_pd::<0b1010>(v, r)); // z0 z1 z2 z3
        } else {
            let o = _mm_loadu_si128(off.as_ptr().add(lane).cast::<__m128i>());
            for a in 0..3 {
                let g = _mm256_i32gather_pd::<8>(base.add(a), o);
                _mm256_storeu_pd(out(a), g);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::isa;

    #[test]
    fn every_way_of_fetching_corners_gives_the_same_values() {
        let pos: Vec<DVec3> = (0..400)
            .map(|v| DVec3::new(v as f64, 1000.0 + v as f64 * 0.5, -(v as f64) * 0.25))
            .collect();
        // Quads whose corners are runs of consecutive vertices in the first
        // and third blocks of eight and the first half of the second,
        // scattered in its second half, and a last block cut short (29
        // faces).
        let faces: Vec<[u32; 4]> = (0..29u32)
            .map(|i| {
                let v = if (12..16).contains(&i) {
                    7 * i + 3
                } else {
                    i + 10
                };
                [v, v + 1, v + 101, v + 100]
            })
            .collect();
        let refs: Vec<&[u32]> = faces.iter().map(|f| &f[..]).collect();
        let mut s = Lanes::new();
        s.begin(&refs);
        assert!(s.offsets_fit);
        for j in 0..4 {
            assert_eq!(s.runs[j], [true, false, true, false], "corner {j}");
            // Blocks of four: lanes 8..12 are a run where 8..16 is not,
            // and 28..32 is cut short.
            assert_eq!(
                s.runs4[j],
                [true, true, true, false, true, true, true, false],
                "corner {j}"
            );
        }
        // Stale values in the scratch must not survive a fetch.
        *s.corners = [[[f64::NAN; LANES]; 3]; 4];
        gather_corners(isa::Baseline, &mut s, &pos);
        let want = s.corners.clone();
        for (i, f) in faces.iter().enumerate() {
            for j in 0..4 {
                let p = pos[f[j] as usize];
                assert_eq!([want[j][0][i], want[j][1][i], want[j][2][i]], p.to_array());
            }
        }
        for j in 0..4 {
            for a in 0..3 {
                assert!(want[j][a][29..].iter().all(|&x| x == 0.0));
            }
        }
        #[cfg(target_arch = "x86_64")]
        {
            let bits = |c: &[[Lane; 3]; 4]| {
                c.iter()
                    .flatten()
                    .flatten()
                    .map(|x| x.to_bits())
                    .collect::<Vec<_>>()
            };
            if let Some(avx2) = isa::Avx2::detect() {
                *s.corners = [[[f64::NAN; LANES]; 3]; 4];
                gather_corners(avx2, &mut s, &pos);
                assert_eq!(bits(&s.corners), bits(&want), "AVX2");
            }
            if let Some(avx512) = isa::Avx512::detect() {
                *s.corners = [[[f64::NAN; LANES]; 3]; 4];
                gather_corners(avx512, &mut s, &pos);
                assert_eq!(bits(&s.corners), bits(&want), "AVX-512");
            }
        }
    }
}
