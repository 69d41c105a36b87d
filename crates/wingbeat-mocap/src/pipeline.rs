//! The marker pipeline from a loaded marker set to one mesh per wingbeat:
//! fill gaps, filter, choose wingbeats, leave out (or refuse) the ones still
//! missing markers. Used by the command line and the Python package alike.

use wingbeat_core::{AnimatedMesh, Timing};

use crate::clean::{fill_gaps, filter_markers, Gap};
use crate::marker_set::MarkerSet;
use crate::wingbeats::{self, Wingbeat};
use crate::{panels, MocapError};

/// What to do with wingbeats still missing a marker after gap filling.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GapPolicy {
    /// Leave them out, and say so.
    Drop,
    /// Refuse to run.
    Refuse,
}

/// How the wingbeats are chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Selection {
    /// Top of upstroke to top of upstroke, from the tip's height.
    Auto,
    /// Frames `start..end` as one periodic wingbeat.
    Range(usize, usize),
}

impl Selection {
    /// Parses `auto` or `A..B`.
    pub fn parse(s: &str) -> Result<Selection, MocapError> {
        if s == "auto" {
            return Ok(Selection::Auto);
        }
        let bad = |m: String| MocapError::Parameter {
            name: "wingbeats",
            message: m,
        };
        let (a, b) = s
            .split_once("..")
            .ok_or_else(|| bad(format!("`{s}` is neither `auto` nor a frame range A..B")))?;
        let a: usize = a
            .trim()
            .parse()
            .map_err(|_| bad(format!("`{a}` is not a frame number")))?;
        let b: usize = b
            .trim()
            .parse()
            .map_err(|_| bad(format!("`{b}` is not a frame number")))?;
        Ok(Selection::Range(a, b))
    }
}

/// Cleaning settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cleaning {
    /// Longest gap (frames) filled by interpolation.
    pub max_gap: usize,
    /// Zero-phase low-pass cutoff (Hz), if any.
    pub filter_hz: Option<f64>,
    /// What to do with wingbeats still missing markers.
    pub policy: GapPolicy,
}

/// The cleaned markers and the chosen wingbeats.
#[derive(Debug, Clone)]
pub struct Prepared {
    /// Markers after gap filling and filtering.
    pub set: MarkerSet,
    /// Every gap found, filled or not.
    pub gaps: Vec<Gap>,
    /// Wingbeats with every needed marker at every frame.
    pub kept: Vec<Wingbeat>,
    /// Wingbeats left out: the wingbeat, the missing marker, the frame.
    pub dropped: Vec<(Wingbeat, String, usize)>,
}

/// The panel marker farthest on average from the first panel marker: the
/// wingtip, when none is named.
pub fn default_tip(set: &MarkerSet, panels: &[Vec<String>]) -> Result<usize, MocapError> {
    let first = set.index(&panels[0][0])?;
    let mut best = (first, -1.0);
    for name in panels.iter().flatten() {
        let m = set.index(name)?;
        let d: Vec<f64> = (0..set.frames())
            .filter_map(|k| Some((set.get(k, m)? - set.get(k, first)?).length()))
            .collect();
        let mean = d.iter().sum::<f64>() / d.len().max(1) as f64;
        if mean > best.1 {
            best = (m, mean);
        }
    }
    Ok(best.0)
}

fn select(set: &MarkerSet, tip: usize, selection: Selection) -> Result<Vec<Wingbeat>, MocapError> {
    match selection {
        Selection::Range(s, e) => {
            if e <= s + 2 || e > set.frames() {
                return Err(MocapError::Parameter {
                    name: "wingbeats",
                    message: format!(
                        "{s}..{e} must hold at least 3 frames within the file's {} frames",
                        set.frames()
                    ),
                });
            }
            Ok(vec![Wingbeat { start: s, end: e }])
        }
        Selection::Auto => {
            // The tip's height, holding the last tracked value over untracked frames.
            let mut y = Vec::with_capacity(set.frames());
            let mut last = f64::NAN;
            for k in 0..set.frames() {
                if let Some(p) = set.get(k, tip) {
                    last = p.y;
                }
                y.push(last);
            }
            let first = y.iter().position(|v| v.is_finite()).unwrap_or(0);
            let head = y.get(first).copied().unwrap_or(0.0);
            for v in &mut y[..first] {
                *v = head;
            }
            let beats = wingbeats::find(&y, 1.0 / set.dt, 0.04);
            if beats.is_empty() {
                return Err(MocapError::Parameter {
                    name: "wingbeats",
                    message: format!("no whole wingbeat found from the tip marker `{}`'s height; give a frame range A..B", set.names[tip]),
                });
            }
            Ok(beats)
        }
    }
}

/// Fills the gaps of markers `used`, then filters them.
#[must_use]
pub fn clean(raw: &MarkerSet, used: &[usize], cleaning: Cleaning) -> (MarkerSet, Vec<Gap>) {
    let mut set = raw.clone();
    let gaps = fill_gaps(&mut set, used, cleaning.max_gap);
    if let Some(hz) = cleaning.filter_hz {
        filter_markers(&mut set, used, hz);
    }
    (set, gaps)
}

/// Cleans `raw` (markers `used`) and chooses the wingbeats, from the
/// height of marker `tip`.
pub fn prepare(
    raw: &MarkerSet,
    used: &[usize],
    tip: usize,
    cleaning: Cleaning,
    selection: Selection,
) -> Result<Prepared, MocapError> {
    let (set, gaps) = clean(raw, used, cleaning);
    let mut kept = Vec::new();
    let mut dropped = Vec::new();
    for b in select(&set, tip, selection)? {
        let missing = (b.start..b.end).find_map(|k| {
            used.iter()
                .find(|&&m| set.get(k, m).is_none())
                .map(|&m| (set.names[m].clone(), k))
        });
        match (missing, cleaning.policy) {
            (None, _) => kept.push(b),
            (Some((m, k)), GapPolicy::Drop) => dropped.push((b, m, k)),
            (Some((m, k)), GapPolicy::Refuse) => {
                return Err(MocapError::Parameter {
                    name: "gaps",
                    message: format!("marker `{m}` is still missing at frame {k} after filling gaps of up to {} frames (refuse)", cleaning.max_gap),
                })
            }
        }
    }
    if kept.is_empty() {
        return Err(MocapError::Parameter {
            name: "max-gap",
            message: format!("every wingbeat has a marker missing after gap filling (up to {} frames); try a larger --max-gap", cleaning.max_gap),
        });
    }
    Ok(Prepared {
        set,
        gaps,
        kept,
        dropped,
    })
}

/// The panel mesh of one wingbeat of `set` (periodic), and the panels turned over.
pub fn wingbeat_mesh(
    set: &MarkerSet,
    b: &Wingbeat,
    panels: &[Vec<String>],
    subdivide: usize,
    orient: bool,
) -> Result<(AnimatedMesh, Vec<usize>), MocapError> {
    let slice = set.slice(b.start, b.end);
    panels::mesh(
        &slice,
        panels,
        subdivide,
        Timing {
            dt: set.dt,
            periodic: true,
        },
        orient,
    )
}
