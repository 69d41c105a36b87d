//! `asin` by its Taylor series, evaluated across the lanes.

use std::f64::consts::FRAC_PI_2;

use super::{madd, Lane, LANES};

/// Taylor coefficients of `asin(t)/t` in `z = t^2`: `(2n)! / (4^n (n!)^2 (2n+1))`.
const ASIN_TAYLOR: [f64; 27] = [
    1.0,
    0.16666666666666666,
    0.075,
    0.044642857142857144,
    0.030381944444444444,
    0.022372159090909092,
    0.017352764423076924,
    0.01396484375,
    0.011551800896139705,
    0.009761609529194078,
    0.008390335809616815,
    0.0073125258735988454,
    0.006447210311889649,
    0.005740037670841924,
    0.005153309682319905,
    0.004660143486915096,
    0.004240907093679363,
    0.003880964558837669,
    0.0035692053938259347,
    0.003297059503473485,
    0.0030578216492580306,
    0.002846178401108942,
    0.00265787063820729,
    0.0024894486782468836,
    0.002338091892111975,
    0.0022014739737101384,
    0.0020776610325181676,
];

/// `asin(s)` for `s` in `[-1, 1]`, one value at a time: the Taylor series
/// on `|s| <= 1/2`, and `pi/2 - 2 asin(sqrt((1-|s|)/2))` above, both with
/// `z <= 1/4`, where 27 terms leave an error below 1e-18. The solver uses
/// [`asin_lanes`], which the tests check equals this bit for bit.
#[cfg(test)]
pub(crate) fn asin<const FMA: bool>(s: f64) -> f64 {
    let a = s.abs();
    let big = a > 0.5;
    let z_big = 0.5 * (1.0 - a);
    let z = if big { z_big } else { a * a };
    let root = z_big.sqrt();
    let t = if big { root } else { a };
    let mut p = ASIN_TAYLOR[26];
    for &c in ASIN_TAYLOR[..26].iter().rev() {
        p = madd::<FMA>(p, z, c);
    }
    let r = t * p;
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
    let mut p = [ASIN_TAYLOR[26]; LANES];
    for &c in ASIN_TAYLOR[..26].iter().rev() {
        for i in 0..LANES {
            p[i] = madd::<FMA>(p[i], z[i], c);
        }
    }
    for i in 0..LANES {
        let r = t[i] * p[i];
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
