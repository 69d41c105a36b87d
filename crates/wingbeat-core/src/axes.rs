//! Axis mappings: which axis of an input file becomes the analysis frame's
//! x (forward), y (up) and z (the right wing's side). glTF is y-up with +z
//! forward; many motion-capture systems are z-up.

use glam::DVec3;

use crate::error::CoreError;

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
    pub fn parse(s: &str) -> Result<AxisMap, CoreError> {
        let parts: Vec<&str> = s.split(',').map(str::trim).collect();
        let bad = || {
            CoreError::param(
                "axes",
                format!("`{s}`: give three data axes for analysis x (forward), y (up), z (right), e.g. `y,z,x` or `-x,z,y`, each of x, y, z once"),
            )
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

impl AxisMap {
    /// The map for a file whose `up` and `forward` directions are the given
    /// signed axes (`"y"`, `"-z"`, ...): analysis x = forward, y = up, and
    /// z = forward x up (so the result is a rotation, never a reflection).
    pub fn from_up_forward(up: &str, forward: &str) -> Result<AxisMap, CoreError> {
        let axis = |name: &'static str, s: &str| -> Result<(usize, i8), CoreError> {
            let (sign, n) = match s.trim().strip_prefix('-') {
                Some(n) => (-1, n),
                None => (1, s.trim().strip_prefix('+').unwrap_or(s.trim())),
            };
            let i = match n {
                "x" | "X" => 0,
                "y" | "Y" => 1,
                "z" | "Z" => 2,
                _ => {
                    return Err(CoreError::param(
                        name,
                        format!("`{s}` is not an axis: use x, y, z, -x, -y or -z"),
                    ))
                }
            };
            Ok((i, sign))
        };
        let (u, f) = (axis("up", up)?, axis("forward", forward)?);
        if u.0 == f.0 {
            return Err(CoreError::param(
                "forward",
                format!("`{forward}` is along the up axis `{up}`"),
            ));
        }
        let unit = |(i, s): (usize, i8)| {
            let mut v = [0.0; 3];
            v[i] = f64::from(s);
            DVec3::from_array(v)
        };
        let side = unit(f).cross(unit(u));
        let k = side.abs().max_position();
        Ok(AxisMap {
            from: [f, u, (k, if side[k] > 0.0 { 1 } else { -1 })],
        })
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

    #[test]
    fn gltf_and_z_up_conventions_map_to_forward_up_side() {
        // glTF: y up, +z forward -> analysis (x, y, z) = (z, y, -x).
        let g = AxisMap::from_up_forward("y", "z").unwrap();
        assert_eq!(
            g.apply(DVec3::new(1.0, 2.0, 3.0)),
            DVec3::new(3.0, 2.0, -1.0)
        );
        assert!(g.is_proper());
        // z up, +x forward -> (x, z, -y).
        let z = AxisMap::from_up_forward("z", "x").unwrap();
        assert_eq!(
            z.apply(DVec3::new(1.0, 2.0, 3.0)),
            DVec3::new(1.0, 3.0, -2.0)
        );
        assert!(AxisMap::from_up_forward("y", "-y").is_err());
        assert!(AxisMap::from_up_forward("w", "x").is_err());
    }
}
