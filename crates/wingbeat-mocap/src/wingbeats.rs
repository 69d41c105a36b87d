//! Choosing wingbeats: top of upstroke to top of upstroke, found from the
//! wingtip's height.

use crate::clean::lowpass;

/// One wingbeat: frames `start..end` (the frame at `end` is the next top).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Wingbeat {
    /// First frame (a top of the upstroke).
    pub start: usize,
    /// One past the last frame (the next top).
    pub end: usize,
}

impl Wingbeat {
    /// Frames in the wingbeat.
    #[must_use]
    pub fn frames(&self) -> usize {
        self.end - self.start
    }
}

/// Wingbeats between successive tops of the wingtip's height `y` (m),
/// sampled at `fs` (Hz). Tops are the maxima, above the track's mean and at
/// least `min_period` (s) apart, of the height low-passed at a quarter of
/// the sampling rate or 40 Hz, whichever is lower.
#[must_use]
pub fn find(y: &[f64], fs: f64, min_period: f64) -> Vec<Wingbeat> {
    if y.len() < 5 {
        return Vec::new();
    }
    let smooth = lowpass(y, (fs / 4.0).min(40.0), fs);
    let mean = smooth.iter().sum::<f64>() / smooth.len() as f64;
    let gap = (min_period * fs).ceil().max(2.0) as usize;
    let mut tops: Vec<usize> = Vec::new();
    for k in 1..smooth.len() - 1 {
        if smooth[k] > mean && smooth[k] >= smooth[k - 1] && smooth[k] > smooth[k + 1] {
            match tops.last() {
                Some(&last) if k - last < gap => {
                    if smooth[k] > smooth[last] {
                        *tops.last_mut().expect("non-empty") = k;
                    }
                }
                _ => tops.push(k),
            }
        }
    }
    tops.windows(2)
        .map(|w| Wingbeat {
            start: w[0],
            end: w[1],
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_period_of_a_noisy_flap() {
        let fs = 200.0;
        let f = 7.5;
        let y: Vec<f64> = (0..400)
            .map(|k| {
                let t = k as f64 / fs;
                0.2 * (2.0 * std::f64::consts::PI * f * t).cos()
                    + 0.003 * ((k * 7919) % 13) as f64 / 13.0
            })
            .collect();
        let beats = find(&y, fs, 0.05);
        assert!(beats.len() >= 13, "{beats:?}");
        for b in &beats {
            let period = b.frames() as f64 / fs;
            assert!((period - 1.0 / f).abs() < 0.011, "period {period}");
        }
    }
}
