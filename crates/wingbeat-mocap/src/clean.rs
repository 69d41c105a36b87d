//! Cleaning marker data before differentiation: gap filling and a
//! zero-phase low-pass filter (Winter, *Biomechanics and Motor Control of
//! Human Movement*, ch. 3: a second-order Butterworth run forward and
//! backward, with the cutoff corrected for the two passes).

use std::f64::consts::PI;

use glam::DVec3;

use crate::marker_set::MarkerSet;

/// One gap found in a marker's track.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Gap {
    /// Marker name.
    pub marker: String,
    /// First missing frame.
    pub start: usize,
    /// Number of missing frames.
    pub len: usize,
    /// Whether it was filled.
    pub filled: bool,
}

/// Fills every gap of at most `max_gap` frames that has tracked frames on
/// both sides with a cubic Hermite curve matching the neighbouring values
/// and slopes. Longer gaps, and gaps at the ends, stay missing. Returns
/// every gap, filled or not.
pub fn fill_gaps(set: &mut MarkerSet, markers: &[usize], max_gap: usize) -> Vec<Gap> {
    let mut gaps = Vec::new();
    for &m in markers {
        let mut t = set.track(m);
        let n = t.len();
        let mut mine = Vec::new();
        let mut k = 0;
        while k < n {
            if t[k].is_finite() {
                k += 1;
                continue;
            }
            let start = k;
            while k < n && !t[k].is_finite() {
                k += 1;
            }
            let len = k - start;
            mine.push(Gap {
                marker: set.names[m].clone(),
                start,
                len,
                filled: start > 0 && k < n && len <= max_gap,
            });
        }
        fill_track(&mut t, &mine);
        set.set_track(m, &t);
        gaps.extend(mine);
    }
    gaps
}

/// Fills the gaps marked `filled` with a cubic Hermite curve through the
/// tracked frames on either side, matching their one-sided slopes.
fn fill_track(t: &mut [DVec3], gaps: &[Gap]) {
    let n = t.len();
    for g in gaps.iter().filter(|g| g.filled) {
        let (a, b) = (g.start - 1, g.start + g.len);
        let chord = (t[b] - t[a]) / (b - a) as f64;
        let ma = if a >= 1 && t[a - 1].is_finite() {
            t[a] - t[a - 1]
        } else {
            chord
        };
        let mb = if b + 1 < n && t[b + 1].is_finite() {
            t[b + 1] - t[b]
        } else {
            chord
        };
        let h = (b - a) as f64;
        let (pa, pb) = (t[a], t[b]);
        for (i, slot) in t.iter_mut().enumerate().take(b).skip(g.start) {
            let s = (i - a) as f64 / h;
            let (s2, s3) = (s * s, s * s * s);
            *slot = pa * (2.0 * s3 - 3.0 * s2 + 1.0)
                + ma * (h * (s3 - 2.0 * s2 + s))
                + pb * (-2.0 * s3 + 3.0 * s2)
                + mb * (h * (s3 - s2));
        }
    }
}

/// A second-order Butterworth low-pass section.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Biquad {
    b: [f64; 3],
    a: [f64; 3],
}

impl Biquad {
    /// Cutoff `fc` (Hz) at sampling rate `fs` (Hz), by the bilinear
    /// transform with pre-warping.
    fn lowpass(fc: f64, fs: f64) -> Biquad {
        let k = (PI * fc / fs).tan();
        let q = std::f64::consts::FRAC_1_SQRT_2;
        let norm = 1.0 / (1.0 + k / q + k * k);
        let b0 = k * k * norm;
        Biquad {
            b: [b0, 2.0 * b0, b0],
            a: [
                1.0,
                2.0 * (k * k - 1.0) * norm,
                (1.0 - k / q + k * k) * norm,
            ],
        }
    }

    fn run(&self, x: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; x.len()];
        // Start in the steady state of the first sample.
        let (mut x1, mut x2, mut y1, mut y2) = (x[0], x[0], x[0], x[0]);
        for (i, &xi) in x.iter().enumerate() {
            let yi =
                self.b[0] * xi + self.b[1] * x1 + self.b[2] * x2 - self.a[1] * y1 - self.a[2] * y2;
            x2 = x1;
            x1 = xi;
            y2 = y1;
            y1 = yi;
            y[i] = yi;
        }
        y
    }
}

/// The correction of the cutoff for a filter run twice (Winter): the two
/// passes of a second-order filter put the -3 dB point at `fc` only if each
/// pass is designed for `fc / 0.802`.
pub const TWO_PASS_CORRECTION: f64 = 0.802;

/// Zero-phase low-pass of a series sampled at `fs` (Hz) with the -3 dB
/// point at `cutoff` (Hz): second-order Butterworth forward and backward
/// (fourth order overall), with odd reflection of the ends to damp the
/// start-up transient.
#[must_use]
pub fn lowpass(x: &[f64], cutoff: f64, fs: f64) -> Vec<f64> {
    let n = x.len();
    if n < 4 {
        return x.to_vec();
    }
    let fc = (cutoff / TWO_PASS_CORRECTION).min(0.49 * fs);
    let f = Biquad::lowpass(fc, fs);
    let pad = (3 * 3).min(n - 1);
    let mut ext = Vec::with_capacity(n + 2 * pad);
    for i in (1..=pad).rev() {
        ext.push(2.0 * x[0] - x[i]);
    }
    ext.extend_from_slice(x);
    for i in 1..=pad {
        ext.push(2.0 * x[n - 1] - x[n - 1 - i]);
    }
    let fwd = f.run(&ext);
    let mut rev: Vec<f64> = fwd.into_iter().rev().collect();
    rev = f.run(&rev);
    rev.reverse();
    rev[pad..pad + n].to_vec()
}

/// Low-pass filters markers `markers` (their tracked runs, each on its own).
pub fn filter_markers(set: &mut MarkerSet, markers: &[usize], cutoff: f64) {
    let fs = 1.0 / set.dt;
    for &m in markers {
        let mut t = set.track(m);
        let n = t.len();
        let mut k = 0;
        while k < n {
            if !t[k].is_finite() {
                k += 1;
                continue;
            }
            let start = k;
            while k < n && t[k].is_finite() {
                k += 1;
            }
            for axis in 0..3 {
                let x: Vec<f64> = t[start..k].iter().map(|p| p[axis]).collect();
                for (slot, v) in t[start..k].iter_mut().zip(lowpass(&x, cutoff, fs)) {
                    slot[axis] = v;
                }
            }
        }
        set.set_track(m, &t);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sine(f: f64, fs: f64, n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| (2.0 * PI * f * i as f64 / fs).sin())
            .collect()
    }

    #[test]
    fn filter_passes_low_removes_high_and_shifts_no_phase() {
        let fs = 200.0;
        let n = 2000;
        let low = sine(2.0, fs, n);
        let out = lowpass(&low, 20.0, fs);
        // Away from the ends: amplitude kept, no shift.
        let mid = 500..1500;
        let err = mid
            .clone()
            .map(|i| (out[i] - low[i]).abs())
            .fold(0.0, f64::max);
        assert!(err < 0.005, "passband error {err}");
        let high = sine(80.0, fs, n);
        let out = lowpass(&high, 20.0, fs);
        let amp = mid.clone().map(|i| out[i].abs()).fold(0.0, f64::max);
        assert!(amp < 0.01, "stopband amplitude {amp}");
        // At the cutoff the amplitude is 1/sqrt(2) (-3 dB), thanks to the correction.
        let at = lowpass(&sine(20.0, fs, n), 20.0, fs);
        let amp = mid.map(|i| at[i].abs()).fold(0.0, f64::max);
        assert!(
            (amp - std::f64::consts::FRAC_1_SQRT_2).abs() < 0.03,
            "gain at the cutoff {amp}"
        );
    }

    #[test]
    fn gaps_in_a_smooth_track_are_filled_closely_and_long_ones_reported() {
        let n = 200;
        let dt = 0.005;
        let truth: Vec<DVec3> = (0..n)
            .map(|k| {
                let t = k as f64 * dt;
                DVec3::new(
                    (2.0 * PI * 7.0 * t).sin() * 0.1,
                    (2.0 * PI * 7.0 * t).cos() * 0.05,
                    t,
                )
            })
            .collect();
        let mut holed = truth.clone();
        for k in (40..45).chain(100..102).chain(150..170).chain(0..3) {
            holed[k] = DVec3::NAN;
        }
        let mut set = MarkerSet::new(vec!["tip".into()], dt, holed).unwrap();
        let gaps = fill_gaps(&mut set, &[0], 8);
        assert_eq!(gaps.len(), 4);
        let by_start = |s: usize| gaps.iter().find(|g| g.start == s).unwrap();
        assert!(by_start(40).filled && by_start(100).filled);
        assert!(
            !by_start(150).filled,
            "20 frames is longer than the maximum"
        );
        assert!(!by_start(0).filled, "a gap at the start has no left side");
        for k in (40..45).chain(100..102) {
            let e = (set.get(k, 0).unwrap() - truth[k]).length();
            assert!(e < 2e-3, "frame {k}: error {e} m");
        }
        assert!(set.get(160, 0).is_none() && set.get(1, 0).is_none());
    }
}
