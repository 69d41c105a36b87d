//! Marker trajectories: named 3-D points sampled at a uniform rate, with
//! gaps where a marker was not tracked.

use glam::DVec3;

use crate::MocapError;

/// Which data axis (and sign) becomes each analysis axis.
///
/// Written `X,Y,Z` where each entry names the data axis that becomes the
/// analysis x (forward), y (up) and z (right wing): `y,z,x` for data with x to
/// the right, y forward and z up; a leading `-` flips it (`-x,z,y`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AxisMap {
    /// `(data axis index, sign)` for analysis x, y, z.
    pub from: [(usize, i8); 3],
}

impl AxisMap {
    /// Data axes as they are.
    pub const IDENTITY: AxisMap = AxisMap {
        from: [(0, 1), (1, 1), (2, 1)],
    };

    /// Parses `X,Y,Z` (e.g. `y,z,x` or `-x,z,y`).
    pub fn parse(s: &str) -> Result<AxisMap, MocapError> {
        let parts: Vec<&str> = s.split(',').map(str::trim).collect();
        let bad = || {
            MocapError::Parameter {
            name: "axes",
            message: format!("`{s}`: give three data axes for analysis x (forward), y (up), z (right), e.g. `y,z,x` or `-x,z,y`, each of x, y, z once"),
        }
        };
        if parts.len() != 3 {
            return Err(bad());
        }
        let mut from = [(0usize, 1i8); 3];
        let mut used = [false; 3];
        for (slot, p) in from.iter_mut().zip(&parts) {
            let (sign, name) = match p.strip_prefix('-') {
                Some(n) => (-1, n),
                None => (1, p.strip_prefix('+').unwrap_or(p)),
            };
            let i = match name {
                "x" | "X" => 0,
                "y" | "Y" => 1,
                "z" | "Z" => 2,
                _ => return Err(bad()),
            };
            if used[i] {
                return Err(bad());
            }
            used[i] = true;
            *slot = (i, sign);
        }
        Ok(AxisMap { from })
    }

    /// Maps a data point to the analysis frame.
    #[must_use]
    pub fn apply(&self, p: DVec3) -> DVec3 {
        let a = p.to_array();
        DVec3::new(
            a[self.from[0].0] * f64::from(self.from[0].1),
            a[self.from[1].0] * f64::from(self.from[1].1),
            a[self.from[2].0] * f64::from(self.from[2].1),
        )
    }

    /// Whether the map keeps handedness (a reflection would flip every normal).
    #[must_use]
    pub fn is_proper(&self) -> bool {
        let m = glam::DMat3::from_cols(
            self.apply(DVec3::X),
            self.apply(DVec3::Y),
            self.apply(DVec3::Z),
        );
        m.determinant() > 0.0
    }
}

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
                message: format!("the frame interval must be positive, got {dt} s"),
            });
        }
        if names.is_empty() || data.len() % names.len() != 0 {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axis_maps_parse_apply_and_know_their_handedness() {
        let m = AxisMap::parse("y,z,x").unwrap();
        assert_eq!(
            m.apply(DVec3::new(1.0, 2.0, 3.0)),
            DVec3::new(2.0, 3.0, 1.0)
        );
        assert!(m.is_proper());
        let r = AxisMap::parse("-x,z,y").unwrap();
        assert_eq!(
            r.apply(DVec3::new(1.0, 2.0, 3.0)),
            DVec3::new(-1.0, 3.0, 2.0)
        );
        assert!(r.is_proper());
        assert!(!AxisMap::parse("x,z,y").unwrap().is_proper());
        assert!(AxisMap::parse("x,x,y").is_err());
        assert!(AxisMap::parse("x,y").is_err());
    }
}
