//! Where the period of a looping animation ends, for the readers of
//! animations sampled from keys (glTF, USD).
//!
//! Two conventions are in use. A glTF or USD loop made for playback ends on
//! a key whose pose is the first one again: the period is the keys' span.
//! Blender exports its scene's frame range (frames 1 to N for an N-frame
//! cycle, frame N+1 being frame 1 again), so the last key is the pose just
//! before the first: the period is the span plus one key interval. Taking
//! one for the other loses a frame and stretches the step across the seam
//! to two intervals, which differentiates to spurious velocities there.
//! The poses at the ends tell which it is.

use glam::DVec3;

/// How a periodic animation's last key relates to its first.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PeriodEnd {
    /// The last key's pose is the first's again: the period is the keys'
    /// span, and the last key is not a frame of its own.
    LastIsFirst,
    /// The last key is the pose one key interval before the first comes
    /// round again: the period is the keys' span plus that interval.
    LastBeforeFirst,
}

/// Root-mean-square distance (m) between two poses of the same points.
fn rms(a: &[DVec3], b: &[DVec3]) -> f64 {
    if a.is_empty() {
        return 0.0;
    }
    let s: f64 = a.iter().zip(b).map(|(p, q)| p.distance_squared(*q)).sum();
    (s / a.len() as f64).sqrt()
}

/// Which convention the poses at the ends follow: `first` and `second` at
/// the first key and one key interval after it, `before_last` and `last`
/// one interval before the last key and at it. The last pose is the first
/// again when it is within a quarter of the smaller of the steps beside
/// the seam (a whole step away, it is the frame before the first). A last
/// pose that has not moved from the one before it while the first step
/// moves is a value held past the last sample (USD holds a stage's last
/// sample to its end time code), not a frame of its own: the range is then
/// taken as the period, as before this check.
#[must_use]
pub fn period_end(
    first: &[DVec3],
    second: &[DVec3],
    before_last: &[DVec3],
    last: &[DVec3],
) -> PeriodEnd {
    let seam = rms(last, first);
    let (start_step, end_step) = (rms(second, first), rms(last, before_last));
    let held = end_step <= 1e-9 * start_step;
    if seam <= 0.25 * start_step.min(end_step) || seam == 0.0 || held {
        PeriodEnd::LastIsFirst
    } else {
        PeriodEnd::LastBeforeFirst
    }
}

/// The pose a fraction `s` (0 to 1) of the way from `a` to `b`, point by
/// point: the frames between a [`PeriodEnd::LastBeforeFirst`] animation's
/// last key and its first one period on, where no key says more.
#[must_use]
pub fn between(a: &[DVec3], b: &[DVec3], s: f64) -> Vec<DVec3> {
    a.iter().zip(b).map(|(p, q)| p.lerp(*q, s)).collect()
}

/// A looping animation's ends, keyed from `start` to `end` (in the reader's
/// time unit) a `step` apart: which [`PeriodEnd`] they follow, and the poses
/// that frames past the last key are blended from.
pub struct Ends {
    /// How the last key relates to the first.
    pub kind: PeriodEnd,
    start: f64,
    end: f64,
    step: f64,
    first: Vec<DVec3>,
    last: Vec<DVec3>,
}

impl Ends {
    /// The ends of an animation whose whole pose at time `t` is `pose(t)`,
    /// looked at a `step` in from each end (at most the whole range).
    pub fn find<E>(
        start: f64,
        end: f64,
        step: f64,
        mut pose: impl FnMut(f64) -> Result<Vec<DVec3>, E>,
    ) -> Result<Ends, E> {
        let h = step.min(end - start);
        let (first, last) = (pose(start)?, pose(end)?);
        let kind = period_end(&first, &pose(start + h)?, &pose(end - h)?, &last);
        Ok(Ends {
            kind,
            start,
            end,
            step,
            first,
            last,
        })
    }

    /// The period: the keys' span, and one step more when the last key is
    /// the pose before the first.
    #[must_use]
    pub fn period(&self) -> f64 {
        let span = self.end - self.start;
        match self.kind {
            PeriodEnd::LastIsFirst => span,
            PeriodEnd::LastBeforeFirst => span + self.step,
        }
    }

    /// The pose at `t` when it lies past the last key of a
    /// [`PeriodEnd::LastBeforeFirst`] animation (blended back to the first
    /// pose over the step), else `None`: the keys give it.
    #[must_use]
    pub fn past_last(&self, t: f64) -> Option<Vec<DVec3>> {
        (self.kind == PeriodEnd::LastBeforeFirst && t > self.end)
            .then(|| between(&self.last, &self.first, (t - self.end) / self.step))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pose(angle: f64) -> Vec<DVec3> {
        (1..=5)
            .map(|i| 0.03 * i as f64 * DVec3::new(angle.cos(), angle.sin(), 0.0))
            .collect()
    }

    #[test]
    fn a_loop_that_closes_and_one_that_stops_a_step_short() {
        let n = 40;
        let at = |k: usize| pose(std::f64::consts::TAU * k as f64 / n as f64);
        // Keys 0..=n: the last is the first again.
        assert_eq!(
            period_end(&at(0), &at(1), &at(n - 1), &at(n)),
            PeriodEnd::LastIsFirst
        );
        // Keys 0..n-1 (Blender's frame range): the last is one step short.
        assert_eq!(
            period_end(&at(0), &at(1), &at(n - 2), &at(n - 1)),
            PeriodEnd::LastBeforeFirst
        );
        // Float rounding at the seam still closes.
        let mut nearly = at(n);
        nearly[2] += DVec3::splat(1e-7);
        assert_eq!(
            period_end(&at(0), &at(1), &at(n - 1), &nearly),
            PeriodEnd::LastIsFirst
        );
        // The end held still from the frame before while the start moves.
        assert_eq!(
            period_end(&at(0), &at(1), &at(n - 2), &at(n - 2)),
            PeriodEnd::LastIsFirst
        );
        // Nothing moves: the last pose is the first.
        assert_eq!(
            period_end(&at(0), &at(0), &at(0), &at(0)),
            PeriodEnd::LastIsFirst
        );
    }

    #[test]
    fn between_goes_from_one_pose_to_the_other() {
        let (a, b) = (pose(0.0), pose(1.0));
        assert_eq!(between(&a, &b, 0.0), a);
        assert_eq!(between(&a, &b, 1.0), b);
        let mid = between(&a, &b, 0.5);
        assert!((mid[0] - 0.5 * (a[0] + b[0])).length() < 1e-15);
    }
}
