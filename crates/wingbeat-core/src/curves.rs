//! Periodic keyframed curves: a bird's joint angles, bend and twist over
//! one wingbeat, or an angle time series of an angle-driven wing.
//!
//! Keys are `(phase, value)` with phase in `[0, 1)` (a fraction of the
//! period). Between keys the curve is a cubic Hermite spline whose tangent
//! at each key is the slope between its neighbours (Catmull-Rom for uneven
//! spacing), wrapped around the period, so the curve and its first
//! derivative are continuous everywhere, across the period too.

use crate::error::CoreError;

/// A periodic curve through keys.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    phase: Vec<f64>,
    value: Vec<f64>,
    slope: Vec<f64>,
}

impl Curve {
    /// A constant curve.
    #[must_use]
    pub fn constant(v: f64) -> Curve {
        Curve {
            phase: vec![0.0],
            value: vec![v],
            slope: vec![0.0],
        }
    }

    /// A curve through `keys` (phase in `[0, 1)`, strictly increasing; any
    /// unit for the value). `name` is used in errors.
    pub fn new(name: &str, keys: &[(f64, f64)]) -> Result<Curve, CoreError> {
        if keys.is_empty() {
            return Err(CoreError::field(
                name,
                "needs at least one key [phase, value]",
            ));
        }
        for (i, &(p, v)) in keys.iter().enumerate() {
            if !(p.is_finite() && v.is_finite()) {
                return Err(CoreError::field(
                    name,
                    format!("key {} is not a pair of finite numbers", i + 1),
                ));
            }
            if !(0.0..1.0).contains(&p) {
                return Err(CoreError::field(
                    name,
                    format!(
                        "key {} has phase {p}; phases are fractions of the period in [0, 1)",
                        i + 1
                    ),
                ));
            }
            if i > 0 && p <= keys[i - 1].0 {
                return Err(CoreError::field(
                    name,
                    format!(
                        "key {} (phase {p}) does not come after key {} (phase {})",
                        i + 1,
                        i,
                        keys[i - 1].0
                    ),
                ));
            }
        }
        let n = keys.len();
        let phase: Vec<f64> = keys.iter().map(|k| k.0).collect();
        let value: Vec<f64> = keys.iter().map(|k| k.1).collect();
        let slope = (0..n)
            .map(|i| {
                if n == 1 {
                    return 0.0;
                }
                let (pp, vp) = if i == 0 {
                    (phase[n - 1] - 1.0, value[n - 1])
                } else {
                    (phase[i - 1], value[i - 1])
                };
                let (pn, vn) = if i + 1 == n {
                    (phase[0] + 1.0, value[0])
                } else {
                    (phase[i + 1], value[i + 1])
                };
                (vn - vp) / (pn - pp)
            })
            .collect();
        Ok(Curve {
            phase,
            value,
            slope,
        })
    }

    /// The keys.
    #[must_use]
    pub fn keys(&self) -> Vec<(f64, f64)> {
        self.phase
            .iter()
            .copied()
            .zip(self.value.iter().copied())
            .collect()
    }

    /// The value at `phase` (any real; wrapped into one period).
    #[must_use]
    pub fn at(&self, phase: f64) -> f64 {
        self.eval(phase).0
    }

    /// The derivative with respect to phase at `phase`.
    #[must_use]
    pub fn slope_at(&self, phase: f64) -> f64 {
        self.eval(phase).1
    }

    fn eval(&self, phase: f64) -> (f64, f64) {
        let n = self.phase.len();
        if n == 1 {
            return (self.value[0], 0.0);
        }
        let p = phase.rem_euclid(1.0);
        // Segment from key i to key i+1 (wrapping).
        let j = self.phase.partition_point(|&k| k <= p);
        let (i, p0) = if j == 0 {
            (n - 1, self.phase[n - 1] - 1.0)
        } else {
            (j - 1, self.phase[j - 1])
        };
        let k = (i + 1) % n;
        let p1 = if k == 0 {
            self.phase[0] + 1.0
        } else {
            self.phase[k]
        };
        let h = p1 - p0;
        let t = (p - p0) / h;
        let (v0, v1, m0, m1) = (
            self.value[i],
            self.value[k],
            self.slope[i] * h,
            self.slope[k] * h,
        );
        let (t2, t3) = (t * t, t * t * t);
        let v = (2.0 * t3 - 3.0 * t2 + 1.0) * v0
            + (t3 - 2.0 * t2 + t) * m0
            + (-2.0 * t3 + 3.0 * t2) * v1
            + (t3 - t2) * m1;
        let dv = ((6.0 * t2 - 6.0 * t) * v0
            + (3.0 * t2 - 4.0 * t + 1.0) * m0
            + (-6.0 * t2 + 6.0 * t) * v1
            + (3.0 * t2 - 2.0 * t) * m1)
            / h;
        (v, dv)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn passes_through_keys_and_is_smooth_across_the_period() {
        let c = Curve::new("c", &[(0.0, 60.0), (0.3, 5.0), (0.6, -50.0), (0.8, 10.0)]).unwrap();
        for (p, v) in c.keys() {
            assert!((c.at(p) - v).abs() < 1e-12);
        }
        let e = 1e-9;
        for p in [0.0, 0.3, 0.6, 0.8, 0.45, 0.999] {
            // Continuity of value and slope at every key and across phase 1 -> 0.
            assert!(
                (c.at(p - e) - c.at(p + e)).abs() < 1e-6,
                "value jumps at {p}"
            );
            assert!(
                (c.slope_at(p - e) - c.slope_at(p + e)).abs() < 1e-4,
                "slope jumps at {p}"
            );
        }
        assert!((c.at(1.0) - c.at(0.0)).abs() < 1e-12);
        // The analytic slope agrees with a finite difference.
        let p = 0.41;
        let fd = (c.at(p + 1e-6) - c.at(p - 1e-6)) / 2e-6;
        assert!((fd - c.slope_at(p)).abs() < 1e-5);
    }

    #[test]
    fn bad_keys_name_the_curve() {
        let e = Curve::new("wingbeat.elbow_deg", &[(0.5, 1.0), (0.2, 2.0)]).unwrap_err();
        assert!(e.to_string().starts_with("wingbeat.elbow_deg:"), "{e}");
        assert!(Curve::new("x", &[(1.0, 0.0)]).is_err());
        assert!(Curve::new("x", &[]).is_err());
    }
}
