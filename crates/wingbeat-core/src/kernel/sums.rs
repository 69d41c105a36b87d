//! Sums over the lanes in a fixed order, in registers of each instruction
//! set's width.

use super::isa::Isa;
use super::{FrameOut, Lane, LANES};

/// The lanes that [`FrameOut::sums`] sums, in its order.
fn summed(out: &FrameOut) -> [&Lane; 20] {
    let f = &out.f;
    [
        &f[0],
        &f[1],
        &f[2],
        &f[3],
        &f[4],
        &f[5],
        &f[6],
        &f[7],
        &f[8],
        &f[9],
        &f[10],
        &f[11],
        &out.area,
        &out.alpha_area,
        &out.speed_area,
        &out.moving_area,
        &out.power,
        &out.all_area,
        &out.vertical_area,
        &out.ventral_area,
    ]
}

/// [`FrameOut::sums`]: given AVX2 or AVX-512 (`_isa`) four or eight arrays
/// at a time, their horizontal sums done side by side in registers; else
/// one array at a time. Every path adds the same numbers in the same order
/// (`sum_by_element`'s), so gives the same bits.
#[inline(always)]
pub(super) fn lane_sums<I: Isa>(_isa: I, out: &mut FrameOut) {
    let arrays = summed(out);
    let mut sums = [0.0; 24];
    #[cfg(target_arch = "x86_64")]
    if I::W > 0 {
        let zero = [0.0; LANES];
        let mut padded = [&zero; 24];
        padded[..20].copy_from_slice(&arrays);
        if I::W == 2 {
            for (v, r) in padded.chunks_exact(8).zip(sums.chunks_exact_mut(8)) {
                // SAFETY: `I::W == 2` only for `isa::Avx512`, whose value
                // `_isa` exists only where AVX-512F was detected; `v` and
                // `r` hold eight each.
                unsafe { sums8(v, r) };
            }
        } else {
            for (v, r) in padded.chunks_exact(4).zip(sums.chunks_exact_mut(4)) {
                // SAFETY: `I::W == 1` only for `isa::Avx2`, whose value
                // exists only where AVX2 was detected; four each.
                unsafe { sums4(v, r) };
            }
        }
        out.sums.copy_from_slice(&sums[..20]);
        return;
    }
    for (r, v) in sums.iter_mut().zip(arrays) {
        *r = sum(v);
    }
    out.sums.copy_from_slice(&sums[..20]);
}

/// The sums of eight lane arrays `v` into `r`, with AVX-512: each array's
/// eight running sums in a register, then their pairs (`s0 + s4` and so on,
/// as `sum_by_element` adds them) added for all eight arrays at once by
/// shuffling the registers together.
///
/// # Safety
/// Only where AVX-512F is enabled; `v` and `r` hold eight each.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn sums8(v: &[&Lane], r: &mut [f64]) {
    use std::arch::x86_64::{
        _mm512_add_pd, _mm512_loadu_pd, _mm512_permutexvar_pd, _mm512_setr_epi64,
        _mm512_setzero_pd, _mm512_shuffle_f64x2, _mm512_storeu_pd, _mm512_unpackhi_pd,
        _mm512_unpacklo_pd,
    };
    assert!(v.len() == 8 && r.len() == 8);
    // SAFETY: the caller has AVX-512F; every load reads eight f64s at
    // `8c <= LANES - 8` inside an array, and the store writes the eight of
    // `r`.
    unsafe {
        // Loops, not closures: a closure is compiled without the
        // instruction set, and the intrinsics in it would be calls.
        let mut acc = [_mm512_setzero_pd(); 8];
        for (a, v) in acc.iter_mut().zip(v) {
            let p = v.as_ptr();
            for c in 0..LANES / 8 {
                *a = _mm512_add_pd(*a, _mm512_loadu_pd(p.add(8 * c)));
            }
        }
        // Lanes j and j + 4 of arrays k and k + 1: [k 04, k 15, k 26, k 37,
        // k+1 04, ...] (128-bit blocks 0 1 of each, then 2 3 of each).
        let mut s = [_mm512_setzero_pd(); 4];
        for (k, s) in s.iter_mut().enumerate() {
            let (a, b) = (acc[2 * k], acc[2 * k + 1]);
            *s = _mm512_add_pd(
                _mm512_shuffle_f64x2::<0x44>(a, b),
                _mm512_shuffle_f64x2::<0xEE>(a, b),
            );
        }
        // Then (04 + 26) and (15 + 37) of four arrays: [kA, kB, ...] for
        // arrays 0 1 2 3 and 4 5 6 7 (blocks 0 2 of each, then 1 3).
        let mut t = [_mm512_setzero_pd(); 2];
        for (k, t) in t.iter_mut().enumerate() {
            let (a, b) = (s[2 * k], s[2 * k + 1]);
            *t = _mm512_add_pd(
                _mm512_shuffle_f64x2::<0x88>(a, b),
                _mm512_shuffle_f64x2::<0xDD>(a, b),
            );
        }
        // Then A + B: [0, 4, 1, 5, 2, 6, 3, 7], put back in order.
        let u = _mm512_add_pd(
            _mm512_unpacklo_pd(t[0], t[1]),
            _mm512_unpackhi_pd(t[0], t[1]),
        );
        let order = _mm512_setr_epi64(0, 2, 4, 6, 1, 3, 5, 7);
        _mm512_storeu_pd(r.as_mut_ptr(), _mm512_permutexvar_pd(order, u));
    }
}

/// [`sums8`] for four arrays with AVX2: each array's running sums in two
/// registers (lanes 0-3 and 4-7), added to one, then the pairs of two and
/// then of four arrays at once.
///
/// # Safety
/// Only where AVX2 is enabled; `v` and `r` hold four each.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn sums4(v: &[&Lane], r: &mut [f64]) {
    use std::arch::x86_64::{
        _mm256_add_pd, _mm256_loadu_pd, _mm256_permute2f128_pd, _mm256_permute4x64_pd,
        _mm256_setzero_pd, _mm256_storeu_pd, _mm256_unpackhi_pd, _mm256_unpacklo_pd,
    };
    assert!(v.len() == 4 && r.len() == 4);
    // SAFETY: the caller has AVX2; every load reads four f64s at
    // `8c + 4 <= LANES - 4` inside an array, and the store writes the four
    // of `r`.
    unsafe {
        // [k 04, k 15, k 26, k 37]. Loops, not closures (see `sums8`).
        let mut s = [_mm256_setzero_pd(); 4];
        for (s, v) in s.iter_mut().zip(v) {
            let p = v.as_ptr();
            let (mut lo, mut hi) = (_mm256_setzero_pd(), _mm256_setzero_pd());
            for c in 0..LANES / 8 {
                lo = _mm256_add_pd(lo, _mm256_loadu_pd(p.add(8 * c)));
                hi = _mm256_add_pd(hi, _mm256_loadu_pd(p.add(8 * c + 4)));
            }
            *s = _mm256_add_pd(lo, hi);
        }
        // [kA, kB, k+1 A, k+1 B].
        let mut t = [_mm256_setzero_pd(); 2];
        for (k, t) in t.iter_mut().enumerate() {
            let (a, b) = (s[2 * k], s[2 * k + 1]);
            *t = _mm256_add_pd(
                _mm256_permute2f128_pd::<0x20>(a, b),
                _mm256_permute2f128_pd::<0x31>(a, b),
            );
        }
        // A + B: [0, 2, 1, 3], put back in order.
        let u = _mm256_add_pd(
            _mm256_unpacklo_pd(t[0], t[1]),
            _mm256_unpackhi_pd(t[0], t[1]),
        );
        _mm256_storeu_pd(r.as_mut_ptr(), _mm256_permute4x64_pd::<0xD8>(u));
    }
}

/// Sum of a lane in a fixed order: eight running sums (sum `j` takes
/// elements `j`, `j + 8`, ...), then pairs.
#[inline(always)]
fn sum(v: &Lane) -> f64 {
    // Written with SSE2 (every x86-64 has it) because, left to itself, the
    // compiler vectorises the twenty sums of a frame across one another,
    // with a shuffle for every element. Same order, so same bits.
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_add_pd, _mm_loadu_pd, _mm_setzero_pd, _mm_storeu_pd};
        let p = v.as_ptr();
        // SAFETY: SSE2 is part of x86-64; each load reads two f64s at
        // `8c + 2j <= LANES - 2`, inside `v`.
        unsafe {
            let mut a = [_mm_setzero_pd(); 4];
            for c in 0..LANES / 8 {
                for (j, a) in a.iter_mut().enumerate() {
                    *a = _mm_add_pd(*a, _mm_loadu_pd(p.add(8 * c + 2 * j)));
                }
            }
            // Lanes of `t`: s0 + s4, s1 + s5; of `u`: s2 + s6, s3 + s7.
            let t = _mm_add_pd(a[0], a[2]);
            let u = _mm_add_pd(a[1], a[3]);
            let mut r = [0.0; 2];
            _mm_storeu_pd(r.as_mut_ptr(), _mm_add_pd(t, u));
            r[0] + r[1]
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    sum_by_element(v)
}

/// The eight running sums added in pairs: `(s0 + s4) + (s2 + s6)`, then
/// `(s1 + s5) + (s3 + s7)`, then those two.
#[cfg(any(test, not(target_arch = "x86_64")))]
#[inline(always)]
fn pairs(a: &[f64; 8]) -> f64 {
    ((a[0] + a[4]) + (a[2] + a[6])) + ((a[1] + a[5]) + (a[3] + a[7]))
}

/// [`sum`] one element at a time: where there are no x86 intrinsics, and
/// for the tests.
#[cfg(any(test, not(target_arch = "x86_64")))]
fn sum_by_element(v: &Lane) -> f64 {
    let mut a = [0.0; 8];
    for c in v.chunks_exact(8) {
        for j in 0..8 {
            a[j] += c[j];
        }
    }
    pairs(&a)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lane_sums_are_the_same_bits_as_one_element_at_a_time() {
        let mut x = 0.3f64;
        let mut out = FrameOut::default();
        for round in 0..100 {
            let mut lanes = [[0.0; LANES]; 20];
            for v in lanes.iter_mut() {
                *v = std::array::from_fn(|_| {
                    x = (x * 3.9 * (1.0 - x)).clamp(1e-9, 1.0 - 1e-9);
                    (x - 0.5) * 10f64.powi((x * 20.0) as i32 - 10)
                });
            }
            // A negative zero everywhere in one array: a sum that started
            // from it rather than from +0 would keep its sign.
            lanes[round % 20] = [-0.0; LANES];
            out.f.copy_from_slice(&lanes[..12]);
            [
                out.area,
                out.alpha_area,
                out.speed_area,
                out.moving_area,
                out.power,
                out.all_area,
                out.vertical_area,
                out.ventral_area,
            ] = lanes[12..].try_into().unwrap();
            let want: Vec<u64> = summed(&out)
                .iter()
                .map(|v| sum_by_element(v).to_bits())
                .collect();
            for (k, v) in summed(&out).iter().enumerate() {
                assert_eq!(sum(v).to_bits(), want[k], "array {k}");
            }
            let bits = |o: &FrameOut| o.sums.map(f64::to_bits).to_vec();
            lane_sums(crate::kernel::isa::Baseline, &mut out);
            assert_eq!(bits(&out), want, "baseline");
            #[cfg(target_arch = "x86_64")]
            {
                if let Some(avx2) = crate::kernel::isa::Avx2::detect() {
                    out.sums = [f64::NAN; 20];
                    lane_sums(avx2, &mut out);
                    assert_eq!(bits(&out), want, "AVX2");
                }
                if let Some(avx512) = crate::kernel::isa::Avx512::detect() {
                    out.sums = [f64::NAN; 20];
                    lane_sums(avx512, &mut out);
                    assert_eq!(bits(&out), want, "AVX-512");
                }
            }
        }
        let ones = [1.0; LANES];
        assert_eq!(sum(&ones), LANES as f64);
    }
}
