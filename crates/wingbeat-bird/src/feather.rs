//! Flight feathers as surfaces (thesis sections 4.2 and 4.4).
//!
//! A feather's local frame: the rachis runs along +z from the calamus (0) to
//! the tip (`length`), the outer vane (leading edge side) is +x, the dorsal
//! side +y. The vane is tessellated on a chordwise x spanwise grid of quads
//! whose right-hand normals point dorsally.
//!
//! Bend is a curvature of the rachis toward the dorsal side (a positive
//! bend angle turns the tip up by that angle), on top of the feather's own
//! rest curvature; the chordwise lines stay straight. Twist (applied by the
//! wing) is a rotation of the whole feather about its rachis at the root.

use glam::DVec3;

/// Shape of a feather's tip.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TipShape {
    /// An elliptical tip.
    #[default]
    Rounded,
    /// A tapering, pointed tip.
    Pointed,
    /// A nearly square-cut tip.
    Square,
}

impl TipShape {
    fn exponent(self) -> f64 {
        match self {
            TipShape::Rounded => 2.0,
            TipShape::Pointed => 1.2,
            TipShape::Square => 6.0,
        }
    }
}

/// The bone a feather is attached to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Bone {
    /// Secondaries: on the ulna.
    Ulna,
    /// Primaries: on the manus.
    Manus,
}

/// A feather's outline and curvature.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeatherShape {
    /// Rachis length, calamus to tip (m).
    pub length_m: f64,
    /// Greatest width of the vane (m).
    pub width_m: f64,
    /// Fraction of the width in the outer (leading) vane, 0..1; primaries
    /// are asymmetric (about 0.25), secondaries less so.
    pub outer_vane_fraction: f64,
    /// The rachis's rest curvature as the angle (deg) its tip turns through,
    /// positive dorsally (a cambered wing curves ventrally: negative).
    pub rachis_curvature_deg: f64,
    /// Tip shape.
    #[serde(default)]
    pub tip: TipShape,
}

/// Half-widths (inner, outer) of the vane at rachis fraction `t` (m).
fn vane(shape: &FeatherShape, t: f64) -> (f64, f64) {
    // The vane narrows toward the calamus (the bases are hidden under the
    // coverts) and closes at the tip with the tip shape's exponent.
    let base = 0.35 + 0.65 * smoothstep(t / 0.25);
    let t0 = 0.55;
    let tip = if t <= t0 {
        1.0
    } else {
        let e = shape.tip.exponent();
        let u = ((t - t0) / (1.0 - t0)).min(1.0);
        (1.0 - u.powf(e)).max(0.0).powf(1.0 / e)
    };
    let w = shape.width_m * base * tip;
    (
        w * (1.0 - shape.outer_vane_fraction),
        w * shape.outer_vane_fraction,
    )
}

fn smoothstep(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// A feather tessellated on a `chordwise x spanwise` grid, in its local
/// frame, unbent. `vertices[k * (chordwise + 1) + i]`: spanwise station `k`
/// (root to tip), chordwise station `i` (inner vane edge to outer).
#[derive(Debug, Clone, PartialEq)]
pub struct FeatherGrid {
    /// Rachis station (m from the calamus) and chordwise offset (m, +x
    /// toward the outer vane) of every vertex.
    pub stations: Vec<(f64, f64)>,
    /// Quads as local vertex indices, dorsal winding.
    pub faces: Vec<[u32; 4]>,
}

impl FeatherGrid {
    /// Tessellates `shape`.
    #[must_use]
    pub fn new(shape: &FeatherShape, chordwise: usize, spanwise: usize) -> FeatherGrid {
        let mut stations = Vec::with_capacity((chordwise + 1) * (spanwise + 1));
        for k in 0..=spanwise {
            let t = k as f64 / spanwise as f64;
            let (wi, wo) = vane(shape, t);
            for i in 0..=chordwise {
                let x = -wi + (wi + wo) * i as f64 / chordwise as f64;
                stations.push((t * shape.length_m, x));
            }
        }
        let id = |i: usize, k: usize| (k * (chordwise + 1) + i) as u32;
        let mut faces = Vec::with_capacity(chordwise * spanwise);
        for k in 0..spanwise {
            for i in 0..chordwise {
                faces.push([id(i, k), id(i, k + 1), id(i + 1, k + 1), id(i + 1, k)]);
            }
        }
        FeatherGrid { stations, faces }
    }

    /// Local positions (m) with the rachis bent through `angle` (rad, tip
    /// turn, dorsal positive) over `length` (m).
    pub fn bent(&self, angle: f64, length: f64, out: &mut Vec<DVec3>) {
        out.clear();
        let kappa = angle / length;
        out.extend(
            self.stations
                .iter()
                .map(|&(s, x)| bend_station(s, x, kappa)),
        );
    }
}

/// The local position of the grid point at rachis station `s` (m) and
/// chordwise offset `x` (m) with the rachis bent to curvature `kappa` (1/m).
#[must_use]
pub fn bend_station(s: f64, x: f64, kappa: f64) -> DVec3 {
    let ks = kappa * s;
    let (y, z) = if ks.abs() < 1e-6 {
        (0.5 * kappa * s * s, s - kappa * kappa * s * s * s / 6.0)
    } else {
        ((1.0 - ks.cos()) / kappa, ks.sin() / kappa)
    };
    DVec3::new(x, y, z)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shape() -> FeatherShape {
        FeatherShape {
            length_m: 0.07,
            width_m: 0.016,
            outer_vane_fraction: 0.25,
            rachis_curvature_deg: 0.0,
            tip: TipShape::Rounded,
        }
    }

    #[test]
    fn flat_feather_normals_point_dorsally_and_area_is_plausible() {
        let g = FeatherGrid::new(&shape(), 4, 12);
        let mut p = Vec::new();
        g.bent(0.0, 0.07, &mut p);
        let mut area = 0.0;
        for f in &g.faces {
            let (a, b, c, d) = (
                p[f[0] as usize],
                p[f[1] as usize],
                p[f[2] as usize],
                p[f[3] as usize],
            );
            let av = 0.5 * (c - a).cross(d - b);
            assert!(av.y >= 0.0, "dorsal winding");
            area += av.length();
        }
        // Less than the bounding rectangle, more than half of it.
        assert!(area < 0.07 * 0.016 && area > 0.5 * 0.07 * 0.016, "{area}");
    }

    #[test]
    fn bending_curves_the_rachis_on_a_circle_and_turns_the_tip() {
        let g = FeatherGrid::new(&shape(), 2, 40);
        let mut p = Vec::new();
        let angle = 30f64.to_radians();
        g.bent(angle, 0.07, &mut p);
        // Rachis is the middle chordwise line only when symmetric; measure the arc of x = const lines instead.
        let stride = 3;
        // The tip's tangent turns by the bend angle.
        let (a, b) = (p[39 * stride + 1], p[40 * stride + 1]);
        let tangent = (b - a).normalize();
        assert!(
            (tangent.y.atan2(tangent.z) - angle).abs() < 0.02,
            "{tangent:?}"
        );
        // A point on the rachis line stays on the circle of radius L / angle.
        let r = 0.07 / angle;
        let q = p[20 * stride + 1];
        assert!(((q.y - r).powi(2) + q.z.powi(2) - r * r).abs() < 1e-12);
    }
}
