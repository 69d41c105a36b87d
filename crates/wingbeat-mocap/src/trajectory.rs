//! The force a flight needed: from the body's trajectory, the impulse
//! that weight and the body's change of momentum require over an interval,
//! `I* = m ∫ (g + a) dt = m (g T ŷ + v(t1) - v(t0))` (N s, x forward, y up),
//! for comparison with the aerodynamic impulse. Against weight alone
//! (a = 0) its vertical part is the `m g T` of the lift ratio.

use glam::DVec3;

/// Velocities (m/s) of a trajectory sampled every `dt` seconds: central
/// differences inside, second-order one-sided ones at the two ends (the
/// positions should be smoothed first, as markers are before their
/// differences are taken). Fewer than three points give `None`.
#[must_use]
pub fn velocities(positions: &[DVec3], dt: f64) -> Option<Vec<DVec3>> {
    let n = positions.len();
    if n < 3 || !(dt.is_finite() && dt > 0.0) {
        return None;
    }
    let p = positions;
    Some(
        (0..n)
            .map(|k| match k {
                0 => (-3.0 * p[0] + 4.0 * p[1] - p[2]) / (2.0 * dt),
                k if k == n - 1 => (3.0 * p[k] - 4.0 * p[k - 1] + p[k - 2]) / (2.0 * dt),
                k => (p[k + 1] - p[k - 1]) / (2.0 * dt),
            })
            .collect(),
    )
}

/// The impulse (N s) a body of `mass` (kg) needed from the air over `T`
/// seconds to go from velocity `v0` to `v1` (m/s) against gravity `g`
/// (m/s^2, acting along -y).
#[must_use]
pub fn required_impulse(mass: f64, g: f64, duration: f64, v0: DVec3, v1: DVec3) -> DVec3 {
    mass * (DVec3::new(0.0, g * duration, 0.0) + (v1 - v0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_uniformly_accelerating_body_needs_its_closed_form_impulse() {
        // x = 5.5 t + 0.4 t^2, y = 0.2 - 0.3 t^2: a = (0.8, -0.6) m/s^2.
        let dt = 0.005;
        let p: Vec<DVec3> = (0..41)
            .map(|k| {
                let t = k as f64 * dt;
                DVec3::new(5.5 * t + 0.4 * t * t, 0.2 - 0.3 * t * t, 0.0)
            })
            .collect();
        let v = velocities(&p, dt).unwrap();
        // Second-order differences are exact on a quadratic, ends included.
        for (k, vk) in v.iter().enumerate() {
            let t = k as f64 * dt;
            assert!(
                (*vk - DVec3::new(5.5 + 0.8 * t, -0.6 * t, 0.0)).length() < 1e-9,
                "{k}: {vk}"
            );
        }
        let (m, g, dur) = (0.9, 9.81, 0.2);
        let i = required_impulse(m, g, dur, v[0], v[40]);
        // m (g + a) T: horizontal m a_x T, vertical m (g + a_y) T.
        assert!((i.x - m * 0.8 * dur).abs() < 1e-9, "{i}");
        assert!((i.y - m * (g - 0.6) * dur).abs() < 1e-9, "{i}");
        // Steady level flight needs the weight and nothing else.
        let steady = required_impulse(m, g, dur, DVec3::X * 5.0, DVec3::X * 5.0);
        assert_eq!(steady, DVec3::new(0.0, m * g * dur, 0.0));
        assert!(velocities(&p[..2], dt).is_none());
    }
}
