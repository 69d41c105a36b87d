//! Whether a periodic clip's frames are one period.
//!
//! A periodic clip of `N` frames is one period: frame `N` would be frame 0
//! again, and the differences wrap from the last frame to the first. Two
//! mistakes are common. An exported loop often ends on a repeat of its
//! first frame: then the period is taken one frame too long, and the
//! velocities beside the seam are halved. A clip that is not a whole
//! period jumps from its last frame back to its first, and the velocities
//! there are spurious. Both show in the mesh's step across the seam (last
//! frame to first) against the steps beside it (the two frames before it
//! and the two after).

use glam::DVec3;
use serde::Serialize;

/// The step across the seam, when it is out of keeping with its neighbours.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SeamCheck {
    /// The last frame is the first again (the step across the seam is
    /// below a millionth of the steps beside it).
    Repeated,
    /// The step across the seam is this many times the larger of the two
    /// beside it (more than [`JUMP`]).
    Jump(f64),
}

/// A step across the seam more than this many times the larger step
/// beside it is taken for a jump. Smooth motion sampled finely enough to
/// differentiate changes its step from frame to frame by far less.
pub const JUMP: f64 = 3.0;

/// The check, fed the frames the solver loads.
pub(crate) struct Seam {
    frames: usize,
    /// Root-mean-square displacement (m) over the vertices from frame N-2
    /// to N-1, from N-1 to 0, and from 0 to 1.
    steps: [Option<f64>; 3],
}

impl Seam {
    /// A check of a clip of `frames` frames; `None` for an open clip or one
    /// too short to have steps beside its seam.
    pub(crate) fn new(frames: usize, periodic: bool) -> Option<Seam> {
        (periodic && frames >= 4).then_some(Seam {
            frames,
            steps: [None; 3],
        })
    }

    /// Looks at consecutive frames `a`, `b` (frame numbers) with these
    /// positions, keeping the steps it needs.
    pub(crate) fn look(&mut self, a: usize, b: usize, pa: &[DVec3], pb: &[DVec3]) {
        let n = self.frames;
        let which = match (a, b) {
            (x, y) if x == n - 2 && y == n - 1 => 0,
            (x, 0) if x == n - 1 => 1,
            (0, 1) => 2,
            _ => return,
        };
        if self.steps[which].is_none() && !pa.is_empty() {
            let ss: f64 = pa
                .iter()
                .zip(pb)
                .map(|(p, q)| (*q - *p).length_squared())
                .sum();
            self.steps[which] = Some((ss / pa.len() as f64).sqrt());
        }
    }

    /// The verdict, once every step was seen.
    pub(crate) fn verdict(&self) -> Option<SeamCheck> {
        let [Some(before), Some(across), Some(after)] = self.steps else {
            return None;
        };
        let beside = before.max(after);
        if !(beside > 0.0 && across.is_finite()) {
            return None;
        }
        if across <= 1e-6 * beside {
            Some(SeamCheck::Repeated)
        } else if across > JUMP * beside {
            Some(SeamCheck::Jump(across / beside))
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The check over a clip whose one vertex is at `x(k)` at frame `k`.
    fn check(n: usize, x: impl Fn(usize) -> f64) -> Option<SeamCheck> {
        let mut s = Seam::new(n, true).unwrap();
        let p = |k: usize| vec![DVec3::new(x(k), 0.0, 0.0)];
        for k in 0..n {
            let j = (k + 1) % n;
            s.look(k, j, &p(k), &p(j));
        }
        s.verdict()
    }

    #[test]
    fn one_whole_period_passes() {
        let n = 40;
        let wave = |k: usize| (std::f64::consts::TAU * k as f64 / n as f64).cos();
        assert_eq!(check(n, wave), None);
        // Started anywhere in the period.
        assert_eq!(check(n, |k| wave(k + 7)), None);
    }

    #[test]
    fn a_repeated_first_frame_is_seen() {
        // 41 frames of which the last is the first again.
        let n = 41;
        let wave = |k: usize| (std::f64::consts::TAU * k as f64 / 40.0).cos();
        assert_eq!(check(n, |k| wave(k + 5)), Some(SeamCheck::Repeated));
    }

    #[test]
    fn a_part_of_a_period_jumps() {
        // Three quarters of a period: the seam jumps back a quarter.
        let n = 30;
        let wave = |k: usize| (std::f64::consts::TAU * k as f64 / 40.0).sin();
        match check(n, wave) {
            Some(SeamCheck::Jump(r)) => assert!(r > 5.0, "{r}"),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn still_or_open_clips_say_nothing() {
        assert_eq!(check(10, |_| 1.0), None);
        assert!(Seam::new(10, false).is_none());
        assert!(Seam::new(3, true).is_none());
    }
}
