//! Kinematics of a face: finite differences in time and the blade-element
//! frame (thesis section 5.3.2, with the angle-of-attack sign of physics.md).

use glam::DVec3;

/// Speed below which a face is taken to be at rest relative to the air
/// (m/s). Such a face has no flow direction and makes no translational or
/// rotational force.
pub const REST_SPEED: f64 = 1e-9;

/// A three-point finite-difference stencil: `df/dt(k) = sum w_j f(k + o_j) / dt`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stencil {
    /// Offsets from the frame being differentiated.
    pub offsets: [isize; 3],
    /// Weights (multiply by `1/dt`).
    pub weights: [f64; 3],
}

impl Stencil {
    /// Central difference `(f(k+1) - f(k-1)) / 2 dt`.
    pub const CENTRAL: Stencil = Stencil {
        offsets: [-1, 1, 0],
        weights: [-0.5, 0.5, 0.0],
    };
    /// Second-order forward difference at the start of an open clip.
    pub const FORWARD: Stencil = Stencil {
        offsets: [0, 1, 2],
        weights: [-1.5, 2.0, -0.5],
    };
    /// Second-order backward difference at the end of an open clip.
    pub const BACKWARD: Stencil = Stencil {
        offsets: [-2, -1, 0],
        weights: [0.5, -2.0, 1.5],
    };

    /// The stencil for frame `k` of `n`: central everywhere in a periodic
    /// clip (indices wrap), one-sided at the two ends of an open clip.
    #[must_use]
    #[inline]
    pub fn at(k: usize, n: usize, periodic: bool) -> Stencil {
        if periodic || (k > 0 && k + 1 < n) {
            Stencil::CENTRAL
        } else if k == 0 {
            Stencil::FORWARD
        } else {
            Stencil::BACKWARD
        }
    }

    /// Applies the stencil to a series around local index `l`, giving
    /// `sum w_j f(l + o_j)` (still to be divided by `dt`).
    #[inline]
    pub fn apply<T>(&self, series: &[T], l: usize) -> T
    where
        T: Copy + std::ops::Mul<f64, Output = T> + std::ops::Add<Output = T>,
    {
        let at = |j: usize| series[(l as isize + self.offsets[j]) as usize];
        if self.weights[2] == 0.0 {
            at(0) * self.weights[0] + at(1) * self.weights[1]
        } else {
            at(0) * self.weights[0] + at(1) * self.weights[1] + at(2) * self.weights[2]
        }
    }

    /// Whether every point of the stencil at local `l` lies in `0..len`.
    #[must_use]
    #[inline]
    pub fn fits(&self, l: usize, len: usize) -> bool {
        self.offsets.iter().all(|&o| {
            let j = l as isize + o;
            j >= 0 && (j as usize) < len
        })
    }

    /// The rotation rate (rad/s) of a unit normal about `axis` from the
    /// normals in `series` around `l`: `((n(a) x n(b)) . axis) / (span dt)`,
    /// where `a`, `b` are the stencil's outermost points.
    #[must_use]
    #[inline]
    pub fn rotation_rate(&self, series: &[DVec3], l: usize, axis: DVec3, dt: f64) -> f64 {
        let (a, b, span) = match self.offsets {
            [-1, 1, _] => (-1isize, 1isize, 2.0),
            [0, 1, 2] => (0, 1, 1.0),
            _ => (-1, 0, 1.0),
        };
        let na = series[(l as isize + a) as usize];
        let nb = series[(l as isize + b) as usize];
        na.cross(nb).dot(axis) / (span * dt)
    }
}

/// The blade-element frame of a face at one instant (thesis Table 5.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BladeElement {
    /// Speed relative to the air `|U|` (m/s).
    pub speed: f64,
    /// Direction of motion `x_v = U/|U|` (unit); the air meets the face from
    /// `+x_v`, drag acts along `-x_v`.
    pub x_v: DVec3,
    /// Relative up `y_v`: the dorsal normal's part perpendicular to the
    /// motion, normalized (Eq. 5.6). Lift acts along it. Zero when the face
    /// moves along its normal (alpha = +-90 deg).
    pub y_v: DVec3,
    /// Chord direction `x_BE`: the motion's part in the face plane (Eq. 5.5;
    /// a unit vector, no unit). Zero when the face moves along its normal.
    pub x_be: DVec3,
    /// Binormal `z_BE = x_v x n`, normalized (Eq. 5.4; a unit vector, no unit).
    pub z_be: DVec3,
    /// `sin(alpha) = -n . x_v`.
    pub sin_alpha: f64,
    /// `cos(alpha) >= 0` (dimensionless).
    pub cos_alpha: f64,
    /// Angle of attack `alpha = asin(-n . x_v)` (rad), in `[-pi/2, pi/2]`,
    /// positive when the air strikes the ventral side.
    pub alpha: f64,
}

impl BladeElement {
    /// The frame of a face with unit dorsal normal `n` moving at `u` (m/s)
    /// relative to the air, or `None` if it is at rest ([`REST_SPEED`]).
    #[must_use]
    #[inline]
    pub fn new(n: DVec3, u: DVec3) -> Option<BladeElement> {
        let speed = u.length();
        if !(speed > REST_SPEED) {
            return None;
        }
        let x_v = u / speed;
        let d = n.dot(x_v);
        let sin_alpha = (-d).clamp(-1.0, 1.0);
        let cos_alpha = (1.0 - sin_alpha * sin_alpha).max(0.0).sqrt();
        let y_v = (n - d * x_v).normalize_or_zero();
        let x_be = (x_v - d * n).normalize_or_zero();
        let z_be = x_v.cross(n).normalize_or_zero();
        Some(BladeElement {
            speed,
            x_v,
            y_v,
            x_be,
            z_be,
            sin_alpha,
            cos_alpha,
            alpha: sin_alpha.asin(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nose_up_plate_moving_forward_has_positive_alpha() {
        // Plate tilted nose-up by 10 deg, moving along +x; dorsal normal up.
        let a = 10f64.to_radians();
        let n = DVec3::new(-a.sin(), a.cos(), 0.0);
        let be = BladeElement::new(n, DVec3::new(5.0, 0.0, 0.0)).unwrap();
        assert!((be.alpha - a).abs() < 1e-14);
        assert!(be.y_v.y > 0.99, "lift points up: {:?}", be.y_v);
        // Eq. 5.7 as printed would have given -10 deg: the slip physics.md names.
        let be_flip = BladeElement::new(-n, DVec3::new(5.0, 0.0, 0.0)).unwrap();
        assert!((be_flip.alpha + a).abs() < 1e-14);
        assert!(be_flip.y_v.y < -0.99);
    }

    #[test]
    fn stencils_differentiate_quadratics_exactly() {
        let f: Vec<f64> = (0..6)
            .map(|k| 3.0 + 2.0 * k as f64 + 0.5 * (k * k) as f64)
            .collect();
        let df = |k: f64| 2.0 + k;
        for (l, st) in [
            (0usize, Stencil::FORWARD),
            (2, Stencil::CENTRAL),
            (5, Stencil::BACKWARD),
        ] {
            assert!((st.apply(&f, l) - df(l as f64)).abs() < 1e-12);
        }
        assert_eq!(Stencil::at(0, 6, false), Stencil::FORWARD);
        assert_eq!(Stencil::at(5, 6, false), Stencil::BACKWARD);
        assert_eq!(Stencil::at(0, 6, true), Stencil::CENTRAL);
    }

    #[test]
    fn at_rest_has_no_frame() {
        assert!(BladeElement::new(DVec3::Y, DVec3::ZERO).is_none());
    }
}
