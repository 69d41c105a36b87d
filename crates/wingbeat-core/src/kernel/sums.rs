//! Sums over the lanes in a fixed order, in registers of each instruction
//! set's width.

#[cfg(test)]
use super::Simd;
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

/// [`FrameOut::sums`], one lane array at a time.
#[inline(always)]
pub(super) fn lane_sums<const W: u8>(out: &mut FrameOut) {
    // One array at a time, written out: as a loop over the arrays the
    // compiler vectorises across them, with a gather per element.
    let [a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, a11, a12, a13, a14, a15, a16, a17, a18, a19] =
        summed(out);
    out.sums = [
        sum_wide::<W>(a0),
        sum_wide::<W>(a1),
        sum_wide::<W>(a2),
        sum_wide::<W>(a3),
        sum_wide::<W>(a4),
        sum_wide::<W>(a5),
        sum_wide::<W>(a6),
        sum_wide::<W>(a7),
        sum_wide::<W>(a8),
        sum_wide::<W>(a9),
        sum_wide::<W>(a10),
        sum_wide::<W>(a11),
        sum_wide::<W>(a12),
        sum_wide::<W>(a13),
        sum_wide::<W>(a14),
        sum_wide::<W>(a15),
        sum_wide::<W>(a16),
        sum_wide::<W>(a17),
        sum_wide::<W>(a18),
        sum_wide::<W>(a19),
    ];
}

/// [`sum`] in registers of `W`: 0 for 128 bits (SSE2), 1 for 256 (AVX),
/// 2 for 512 (AVX-512). The same running sums in the same order, so the
/// same bits. `W` above 0 only in the copies of the loops compiled for
/// those instruction sets.
#[inline(always)]
fn sum_wide<const W: u8>(v: &Lane) -> f64 {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{
            _mm256_add_pd, _mm256_loadu_pd, _mm256_setzero_pd, _mm256_storeu_pd, _mm512_add_pd,
            _mm512_loadu_pd, _mm512_setzero_pd, _mm512_storeu_pd,
        };
        let p = v.as_ptr();
        let mut a = [0.0; 8];
        if W == 2 {
            // SAFETY: W = 2 only where AVX-512F is enabled (see `Simd`); each
            // load reads eight f64s at `8c <= LANES - 8`, inside `v`.
            unsafe {
                let mut acc = _mm512_setzero_pd();
                for c in 0..LANES / 8 {
                    acc = _mm512_add_pd(acc, _mm512_loadu_pd(p.add(8 * c)));
                }
                _mm512_storeu_pd(a.as_mut_ptr(), acc);
            }
            return pairs(&a);
        }
        if W == 1 {
            // SAFETY: W = 1 only where AVX2 is enabled; each load reads four
            // f64s at `8c + 4 <= LANES - 4`, inside `v`.
            unsafe {
                let (mut lo, mut hi) = (_mm256_setzero_pd(), _mm256_setzero_pd());
                for c in 0..LANES / 8 {
                    lo = _mm256_add_pd(lo, _mm256_loadu_pd(p.add(8 * c)));
                    hi = _mm256_add_pd(hi, _mm256_loadu_pd(p.add(8 * c + 4)));
                }
                _mm256_storeu_pd(a.as_mut_ptr(), lo);
                _mm256_storeu_pd(a.as_mut_ptr().add(4), hi);
            }
            return pairs(&a);
        }
    }
    sum(v)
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
#[inline(always)]
fn pairs(a: &[f64; 8]) -> f64 {
    ((a[0] + a[4]) + (a[2] + a[6])) + ((a[1] + a[5]) + (a[3] + a[7]))
}

#[cfg(all(test, target_arch = "x86_64"))]
#[target_feature(enable = "avx2")]
unsafe fn sum_avx2(v: &Lane) -> f64 {
    sum_wide::<1>(v)
}

#[cfg(all(test, target_arch = "x86_64"))]
#[target_feature(enable = "avx2,avx512f")]
unsafe fn sum_avx512(v: &Lane) -> f64 {
    sum_wide::<2>(v)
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
    fn lane_sum_is_the_same_bits_as_one_element_at_a_time() {
        let mut x = 0.3f64;
        for _ in 0..100 {
            let v: Lane = std::array::from_fn(|_| {
                x = (x * 3.9 * (1.0 - x)).clamp(1e-9, 1.0 - 1e-9);
                (x - 0.5) * 10f64.powi((x * 20.0) as i32 - 10)
            });
            assert_eq!(sum(&v).to_bits(), sum_by_element(&v).to_bits());
            #[cfg(target_arch = "x86_64")]
            {
                let levels = Simd::available();
                if levels.contains(&Simd::Avx2) {
                    // SAFETY: AVX2 is present (checked just above).
                    let wide = unsafe { sum_avx2(&v) };
                    assert_eq!(wide.to_bits(), sum_by_element(&v).to_bits());
                }
                if levels.contains(&Simd::Avx512) {
                    // SAFETY: AVX-512F is present (checked just above).
                    let wide = unsafe { sum_avx512(&v) };
                    assert_eq!(wide.to_bits(), sum_by_element(&v).to_bits());
                }
            }
        }
        let ones = [1.0; LANES];
        assert_eq!(sum(&ones), LANES as f64);
    }
}
