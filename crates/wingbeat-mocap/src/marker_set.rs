//! Marker trajectories: named 3-D points sampled at a uniform rate, with
//! gaps where a marker was not tracked.

use glam::DVec3;

use crate::MocapError;
pub use wingbeat_core::AxisMap;

/// Marker trajectories. Positions are in metres in the analysis frame once
/// [`MarkerSet::to_analysis`] has been applied; a missing sample is NaN
/// inside (never in any output).
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerSet {
    /// Marker names.
    pub names: Vec<String>,
    /// Frame interval (s).
    pub dt: f64,
    /// `data[k * markers + m]`, NaN where not tracked.
    pub data: Vec<DVec3>,
}

impl MarkerSet {
    /// A marker set; `data` must hold `frames * names.len()` points.
    pub fn new(names: Vec<String>, dt: f64, data: Vec<DVec3>) -> Result<MarkerSet, MocapError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(MocapError::Parameter {
                name: "fps",
                message: format!("the frame interval must be positive, got {dt:?} s"),
            });
        }
        if names.is_empty() || !data.len().is_multiple_of(names.len()) {
            return Err(MocapError::Parameter {
                name: "markers",
                message: "no markers, or a ragged table".into(),
            });
        }
        Ok(MarkerSet { names, dt, data })
    }

    /// Number of frames.
    #[must_use]
    pub fn frames(&self) -> usize {
        self.data.len() / self.names.len()
    }

    /// Index of a marker by name.
    pub fn index(&self, name: &str) -> Result<usize, MocapError> {
        self.names
            .iter()
            .position(|n| n == name)
            .ok_or_else(|| MocapError::MissingMarker {
                name: name.to_string(),
                available: self.names.join(", "),
            })
    }

    /// Marker `m` at frame `k`, if tracked.
    #[must_use]
    pub fn get(&self, k: usize, m: usize) -> Option<DVec3> {
        let p = self.data[k * self.names.len() + m];
        p.is_finite().then_some(p)
    }

    /// Sets marker `m` at frame `k`.
    pub fn set(&mut self, k: usize, m: usize, p: DVec3) {
        let n = self.names.len();
        self.data[k * n + m] = p;
    }

    /// Scales to metres and maps the axes.
    #[must_use]
    pub fn to_analysis(mut self, metres_per_unit: f64, axes: AxisMap) -> MarkerSet {
        for p in &mut self.data {
            if p.is_finite() {
                *p = axes.apply(*p * metres_per_unit);
            }
        }
        self
    }

    /// Mirrors every marker in the sagittal (x-y) plane (`z -> -z`), turning
    /// a left wing into a right wing.
    #[must_use]
    pub fn mirrored(mut self) -> MarkerSet {
        for p in &mut self.data {
            p.z = -p.z;
        }
        self
    }

    /// Frames `start..end`.
    #[must_use]
    pub fn slice(&self, start: usize, end: usize) -> MarkerSet {
        let n = self.names.len();
        MarkerSet {
            names: self.names.clone(),
            dt: self.dt,
            data: self.data[start * n..end * n].to_vec(),
        }
    }

    /// The trajectory of marker `m` (NaN where missing).
    #[must_use]
    pub fn track(&self, m: usize) -> Vec<DVec3> {
        (0..self.frames())
            .map(|k| self.data[k * self.names.len() + m])
            .collect()
    }

    /// Replaces the trajectory of marker `m`.
    pub fn set_track(&mut self, m: usize, t: &[DVec3]) {
        for (k, p) in t.iter().enumerate() {
            self.set(k, m, *p);
        }
    }
}
