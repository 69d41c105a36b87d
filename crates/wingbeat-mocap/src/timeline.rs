//! Frames as recordings give them: at times on a uniform step but with
//! frames missing (a motion-capture system that lost the bird, or binned
//! samples). [`on_grid`] places each row on the uniform step; [`pieces`]
//! splits where a hole is longer than the gap filling will bridge, so that
//! each piece can be analysed on its own (its short holes filled by
//! [`crate::clean::fill_gaps`]).

use crate::MocapError;

/// The uniform frame (from the first row's) of each row: `round((t - t0) /
/// step)`. Times must increase, and each must lie within a quarter step of
/// its frame; the error names the row (from 0) and its time.
pub fn on_grid(times: &[f64], step: f64) -> Result<Vec<usize>, MocapError> {
    let bad = |message: String| MocapError::Parameter {
        name: "time",
        message,
    };
    if !(step.is_finite() && step > 0.0) {
        return Err(bad(format!(
            "the frame step must be a positive number of seconds, got {step:?}"
        )));
    }
    let Some(&t0) = times.first() else {
        return Ok(Vec::new());
    };
    let mut frames = Vec::with_capacity(times.len());
    let mut last: Option<(usize, f64)> = None;
    for (row, &t) in times.iter().enumerate() {
        if !t.is_finite() {
            return Err(bad(format!("row {row}: the time {t:?} is not a number")));
        }
        let k = ((t - t0) / step).round();
        if (t - t0 - k * step).abs() > 0.25 * step {
            return Err(bad(format!(
                "row {row}: the time {t} s is not on the {step} s step from {t0} s"
            )));
        }
        if let Some((prev, tp)) = last {
            if k as usize <= prev || t <= tp {
                return Err(bad(format!(
                    "row {row}: the time {t} s does not come after the previous row's {tp} s"
                )));
            }
        }
        let k = k as usize;
        frames.push(k);
        last = Some((k, t));
    }
    Ok(frames)
}

/// Row ranges of `frames` (increasing uniform frames, as [`on_grid`]
/// gives) without a hole of more than `max_hole` missing frames: a longer
/// hole ends one piece and starts the next.
#[must_use]
pub fn pieces(frames: &[usize], max_hole: usize) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut start = 0;
    for i in 1..frames.len() {
        if frames[i] - frames[i - 1] - 1 > max_hole {
            out.push(start..i);
            start = i;
        }
    }
    if !frames.is_empty() {
        out.push(start..frames.len());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_land_on_their_frames_and_long_holes_split() {
        // 5 ms frames; frames 2, 5-6 and 9-20 missing (times as a binning
        // system prints them, a little off the grid).
        let t = [
            -0.02,
            -0.015,
            -0.0050000001,
            0.0,
            0.015,
            0.02,
            0.0800000002,
            0.085,
        ];
        let f = on_grid(&t, 0.005).unwrap();
        assert_eq!(f, [0, 1, 3, 4, 7, 8, 20, 21]);
        assert_eq!(pieces(&f, 10), [0..6, 6..8]);
        assert_eq!(pieces(&f, 11), vec![std::ops::Range { start: 0, end: 8 }]);
        assert_eq!(pieces(&f, 1), [0..4, 4..6, 6..8]);
        assert_eq!(pieces(&f, 0), [0..2, 2..4, 4..6, 6..8]);
        assert_eq!(pieces(&[], 3), Vec::<std::ops::Range<usize>>::new());
    }

    #[test]
    fn times_off_the_step_or_out_of_order_are_refused_by_row() {
        let e = on_grid(&[0.0, 0.005, 0.0121], 0.005)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("row 2: the time 0.0121 s is not on the 0.005 s step"),
            "{e}"
        );
        let e = on_grid(&[0.0, 0.01, 0.005], 0.005).unwrap_err().to_string();
        assert!(
            e.contains("row 2") && e.contains("does not come after"),
            "{e}"
        );
        let e = on_grid(&[0.0, 0.01, 0.01], 0.005).unwrap_err().to_string();
        assert!(e.contains("row 2"), "{e}");
        let e = on_grid(&[0.0, f64::NAN], 0.005).unwrap_err().to_string();
        assert!(e.contains("row 1: the time NaN"), "{e}");
        assert!(on_grid(&[0.0], 0.0).is_err());
    }
}
