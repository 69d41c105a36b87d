//! `asin` by a fitted polynomial, evaluated across the lanes.

use std::f64::consts::FRAC_PI_2;

use super::{madd, Lane, LANES};

/// Coefficients, lowest first, of `Q(z)` in `asin(t)/t = 1 + z Q(z)`,
/// `z = t^2 <= 1/4`: the Chebyshev fit of degree 12 to the exact `Q`, in
/// 50-digit arithmetic (`scripts/fit-asin.py` regenerates it); its error in
/// `asin(t)/t`, with the coefficients rounded to f64, is below 6e-18. It
/// takes 13 terms where the Taylor series takes 27.
const ASIN_Q: [f64; 13] = [
    0.16666666666666669,
    0.07499999999998433,
    0.04464285714635543,
    0.030381944138531247,
    0.02237217294214989,
    0.017352392720869973,
    0.013971212973552933,
    0.011479177415184906,
    0.01032281435018578,
    0.005457506718640358,
    0.01740087944269402,
    -0.014851887071247204,
    0.028757851367421566,
];

/// `asin(s)` for `s` in `[-1, 1]`, one value at a time: the polynomial
/// [`ASIN_Q`] on `|s| <= 1/2`, and `pi/2 - 2 asin(sqrt((1-|s|)/2))` above,
/// both with `z <= 1/4`. The solver uses
/// [`asin_lanes`], which the tests check equals this bit for bit.
#[cfg(test)]
pub(crate) fn asin<const FMA: bool>(s: f64) -> f64 {
    let a = s.abs();
    let big = a > 0.5;
    let z_big = 0.5 * (1.0 - a);
    let z = if big { z_big } else { a * a };
    let root = z_big.sqrt();
    let t = if big { root } else { a };
    let mut q = ASIN_Q[12];
    for &c in ASIN_Q[..12].iter().rev() {
        q = madd::<FMA>(q, z, c);
    }
    let r = t * madd::<FMA>(q, z, 1.0);
    let r = if big { FRAC_PI_2 - 2.0 * r } else { r };
    r.copysign(s)
}

/// `asin` of every lane, with the polynomial evaluated coefficient by
/// coefficient across the lanes: independent chains side by side instead
/// of one long chain per vector. Each lane's operations, and so its bits,
/// are those of the scalar `asin` above (kept for the tests).
#[inline(always)]
pub(super) fn asin_lanes<const FMA: bool>(s: &Lane, out: &mut Lane) {
    let mut z = [0.0; LANES];
    let mut t = [0.0; LANES];
    let mut big = [false; LANES];
    for i in 0..LANES {
        let a = s[i].abs();
        big[i] = a > 0.5;
        let z_big = 0.5 * (1.0 - a);
        z[i] = if big[i] { z_big } else { a * a };
        let root = z_big.sqrt();
        t[i] = if big[i] { root } else { a };
    }
    let mut q = [ASIN_Q[12]; LANES];
    for &c in ASIN_Q[..12].iter().rev() {
        for i in 0..LANES {
            q[i] = madd::<FMA>(q[i], z[i], c);
        }
    }
    for i in 0..LANES {
        let r = t[i] * madd::<FMA>(q[i], z[i], 1.0);
        let r = if big[i] { FRAC_PI_2 - 2.0 * r } else { r };
        out[i] = r.copysign(s[i]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polynomial_asin_matches_the_library_to_a_few_ulp() {
        fn check<const FMA: bool>() {
            let mut worst: f64 = 0.0;
            let n = 200_001;
            for k in 0..n {
                let s = -1.0 + 2.0 * k as f64 / (n - 1) as f64;
                let (a, b) = (asin::<FMA>(s), s.asin());
                worst = worst.max((a - b).abs() / b.abs().max(1e-300));
            }
            assert!(worst < 1e-15, "FMA {FMA}: worst relative error {worst:e}");
            let lanes: Lane = std::array::from_fn(|i| -1.0 + 2.0 * i as f64 / (LANES - 1) as f64);
            let mut v = [0.0; LANES];
            asin_lanes::<FMA>(&lanes, &mut v);
            for i in 0..LANES {
                let want = asin::<FMA>(lanes[i]);
                assert_eq!(v[i].to_bits(), want.to_bits(), "FMA {FMA}: lane {i}");
            }
            assert_eq!(asin::<FMA>(0.0), 0.0);
            assert_eq!(asin::<FMA>(1.0), FRAC_PI_2);
            assert_eq!(asin::<FMA>(-1.0), -FRAC_PI_2);
            assert!(asin::<FMA>(1e-300) > 0.0);
        }
        check::<false>();
        check::<true>();
    }
}
