//! Lift and drag coefficient curves `C_L(alpha)`, `C_D(alpha)` (thesis
//! section 5.3.3). Angles are in radians; `alpha` is in `[-pi/2, pi/2]`,
//! positive when the air strikes the ventral side (physics.md).

use std::f64::consts::{FRAC_PI_2, PI};

use crate::error::CoreError;

/// The general sinusoidal fit `C_L = a0 + a1 sin(a2 alpha + a3)`,
/// `C_D = b0 - b1 cos(b2 alpha + b3)` (alpha, a3 and b3 in radians).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FitCoefficients {
    /// Lift offset `a0` (-).
    pub a0: f64,
    /// Lift amplitude `a1` (-).
    pub a1: f64,
    /// Lift angle multiplier `a2` (-).
    pub a2: f64,
    /// Lift phase `a3` (rad).
    pub a3: f64,
    /// Drag offset `b0` (-).
    pub b0: f64,
    /// Drag amplitude `b1` (-).
    pub b1: f64,
    /// Drag angle multiplier `b2` (-).
    pub b2: f64,
    /// Drag phase `b3` (rad).
    pub b3: f64,
    /// If `true`, the fit is taken as measured for `alpha >= 0` and extended
    /// to negative angles by the symmetry of a flat plate:
    /// `C_L(-a) = -C_L(a)`, `C_D(-a) = C_D(a)`. If `false` it is evaluated as
    /// written over the whole range.
    pub symmetric: bool,
}

impl FitCoefficients {
    /// Dickinson, Lehmann & Sane (1999), robotic fruit-fly wing (thesis
    /// section 5.3.3): `C_L = 0.225 + 1.58 sin(2.13 a - 7.20 deg)`,
    /// `C_D = 1.92 - 1.55 cos(2.04 a - 9.82 deg)`, extended symmetrically.
    #[must_use]
    pub fn dickinson_1999() -> Self {
        FitCoefficients {
            a0: 0.225,
            a1: 1.58,
            a2: 2.13,
            a3: (-7.20f64).to_radians(),
            b0: 1.92,
            b1: 1.55,
            b2: 2.04,
            b3: (-9.82f64).to_radians(),
            symmetric: true,
        }
    }
}

/// A tabulated coefficient curve, linearly interpolated.
#[derive(Debug, Clone, PartialEq)]
pub struct CoefficientTable {
    alpha: Vec<f64>,
    cl: Vec<f64>,
    cd: Vec<f64>,
}

impl CoefficientTable {
    /// Builds a table from rows of (angle of attack (rad), `C_L`, `C_D`).
    ///
    /// Angles must be finite and strictly increasing. A table that starts at
    /// 0 (and so covers only `0..=pi/2`) is extended to negative angles by
    /// flat-plate symmetry. The result must cover `[-pi/2, pi/2]`.
    pub fn new(rows: &[(f64, f64, f64)]) -> Result<Self, CoreError> {
        let bad = |m: String| CoreError::param("coefficients", m);
        if rows.len() < 2 {
            return Err(bad(format!(
                "a table needs at least 2 rows, got {}",
                rows.len()
            )));
        }
        for (i, w) in rows.windows(2).enumerate() {
            if w[1].0 <= w[0].0 {
                return Err(bad(format!(
                    "angles must increase strictly: row {} ({:.4} deg) is not after row {} ({:.4} deg)",
                    i + 2,
                    w[1].0.to_degrees(),
                    i + 1,
                    w[0].0.to_degrees()
                )));
            }
        }
        for (i, r) in rows.iter().enumerate() {
            if !(r.0.is_finite() && r.1.is_finite() && r.2.is_finite()) {
                return Err(bad(format!(
                    "row {} has a value that is not a finite number",
                    i + 1
                )));
            }
        }
        let tol = 1e-9;
        let mut full: Vec<(f64, f64, f64)> = Vec::new();
        if rows[0].0.abs() <= tol {
            for r in rows.iter().skip(1).rev() {
                full.push((-r.0, -r.1, r.2));
            }
            full.push((0.0, rows[0].1, rows[0].2));
            full.extend_from_slice(&rows[1..]);
        } else {
            full.extend_from_slice(rows);
        }
        let lo = full[0].0;
        let hi = full[full.len() - 1].0;
        if lo > -FRAC_PI_2 + tol || hi < FRAC_PI_2 - tol {
            return Err(bad(format!(
                "the table covers {:.2}..{:.2} deg; it must cover 0..90 deg (extended by symmetry) or -90..90 deg",
                lo.to_degrees(),
                hi.to_degrees()
            )));
        }
        Ok(CoefficientTable {
            alpha: full.iter().map(|r| r.0).collect(),
            cl: full.iter().map(|r| r.1).collect(),
            cd: full.iter().map(|r| r.2).collect(),
        })
    }

    /// `(C_L, C_D)` at `alpha` (rad), linearly interpolated, clamped at the ends.
    #[must_use]
    pub fn eval(&self, alpha: f64) -> (f64, f64) {
        let n = self.alpha.len();
        if alpha <= self.alpha[0] {
            return (self.cl[0], self.cd[0]);
        }
        if alpha >= self.alpha[n - 1] {
            return (self.cl[n - 1], self.cd[n - 1]);
        }
        let j = self.alpha.partition_point(|&a| a <= alpha).clamp(1, n - 1);
        let (a0, a1) = (self.alpha[j - 1], self.alpha[j]);
        let t = (alpha - a0) / (a1 - a0);
        (
            self.cl[j - 1] + t * (self.cl[j] - self.cl[j - 1]),
            self.cd[j - 1] + t * (self.cd[j] - self.cd[j - 1]),
        )
    }

    /// Whether the table is odd in lift and even in drag (as a flat plate).
    #[must_use]
    pub fn is_symmetric(&self) -> bool {
        let probes = [0.1, 0.3, 0.6, 0.9, 1.2, 1.5];
        probes.iter().all(|&a| {
            let (l1, d1) = self.eval(a);
            let (l2, d2) = self.eval(-a);
            (l1 + l2).abs() < 1e-12 && (d1 - d2).abs() < 1e-12
        })
    }
}

/// A lift and drag coefficient model.
#[derive(Debug, Clone, PartialEq)]
pub enum CoefficientModel {
    /// The thesis's curves (Eqs. 5.8-5.9): `C_L = A sin 2a`,
    /// `C_D = B (1 - cos 2a)`; the thesis uses `A = 1.64`, `B = 1.5`.
    Thesis {
        /// `A`, the maximum lift coefficient (-).
        lift_max: f64,
        /// `B`, half the maximum drag coefficient (-).
        drag_half_max: f64,
    },
    /// The general sinusoidal fit.
    Fit(FitCoefficients),
    /// Kirchhoff-Rayleigh stalled flat plate (section 5.3.3): normal force
    /// coefficient `C_N = 2 pi sin|a| / (4 + pi sin|a|)`, `C_L = C_N cos a sign a`,
    /// `C_D = C_N |sin a|`. The thesis prints `C_D` with `pi` for `2 pi`, which
    /// would tilt the stalled plate's force off its normal; we keep the force
    /// normal to the plate, as the theory has it (`C_D(90 deg) = 0.88`).
    StalledPlate,
    /// Attached thin-plate theory: `C_L = 2 pi sin a`, `C_D = 0`.
    AttachedPlate,
    /// A tabulated curve.
    Table(CoefficientTable),
}

impl Default for CoefficientModel {
    fn default() -> Self {
        CoefficientModel::thesis()
    }
}

/// `A` of the thesis's lift curve `C_L = A sin 2a` (-): its maximum.
pub const THESIS_A: f64 = 1.64;

/// `B` of the thesis's drag curve `C_D = B (1 - cos 2a)` (-): half its maximum.
pub const THESIS_B: f64 = 1.5;

impl CoefficientModel {
    /// The thesis's curves with `A` = [`THESIS_A`] (1.64), `B` = [`THESIS_B`] (1.5).
    #[must_use]
    pub fn thesis() -> Self {
        CoefficientModel::Thesis {
            lift_max: THESIS_A,
            drag_half_max: THESIS_B,
        }
    }

    /// `(C_L, C_D)` at angle of attack `alpha` (rad).
    #[must_use]
    pub fn eval(&self, alpha: f64) -> (f64, f64) {
        let (s, c) = alpha.sin_cos();
        self.eval_sc(alpha, s, c)
    }

    /// `(C_L, C_D)` given `alpha` (rad) and its sine and cosine (the solver
    /// has them already; the thesis curves then need no trigonometry).
    #[must_use]
    #[inline]
    pub fn eval_sc(&self, alpha: f64, s: f64, c: f64) -> (f64, f64) {
        match self {
            CoefficientModel::Thesis {
                lift_max,
                drag_half_max,
            } => (lift_max * 2.0 * s * c, drag_half_max * 2.0 * s * s),
            CoefficientModel::Fit(f) => {
                let (a, sign) = if f.symmetric && alpha < 0.0 {
                    (-alpha, -1.0)
                } else {
                    (alpha, 1.0)
                };
                (
                    sign * (f.a0 + f.a1 * (f.a2 * a + f.a3).sin()),
                    f.b0 - f.b1 * (f.b2 * a + f.b3).cos(),
                )
            }
            CoefficientModel::StalledPlate => {
                let sa = s.abs();
                let cn = 2.0 * PI * sa / (4.0 + PI * sa);
                (cn * c * s.signum(), cn * sa)
            }
            CoefficientModel::AttachedPlate => (2.0 * PI * s, 0.0),
            CoefficientModel::Table(t) => t.eval(alpha),
        }
    }

    /// Whether `C_L` is odd and `C_D` even in alpha, so that lift and drag do
    /// not depend on which way a face's normal points (physics.md).
    #[must_use]
    pub fn is_flat_plate_symmetric(&self) -> bool {
        match self {
            CoefficientModel::Fit(f) => f.symmetric,
            CoefficientModel::Table(t) => t.is_symmetric(),
            _ => true,
        }
    }

    /// A short name for reports (`thesis`, `dickinson-1999`, `fit`,
    /// `stalled-plate`, `attached-plate`, `table`).
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            CoefficientModel::Thesis { .. } => "thesis",
            CoefficientModel::Fit(f) if *f == FitCoefficients::dickinson_1999() => "dickinson-1999",
            CoefficientModel::Fit(_) => "fit",
            CoefficientModel::StalledPlate => "stalled-plate",
            CoefficientModel::AttachedPlate => "attached-plate",
            CoefficientModel::Table(_) => "table",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thesis_curve_peaks_where_the_thesis_says() {
        let m = CoefficientModel::thesis();
        let (cl, cd) = m.eval(45f64.to_radians());
        assert!((cl - 1.64).abs() < 1e-12);
        assert!((cd - 1.5).abs() < 1e-12);
        let (cl, cd) = m.eval(90f64.to_radians());
        assert!(cl.abs() < 1e-12);
        assert!((cd - 3.0).abs() < 1e-12);
    }

    #[test]
    fn dickinson_fit_matches_published_values_at_45_degrees() {
        let m = CoefficientModel::Fit(FitCoefficients::dickinson_1999());
        let (cl, cd) = m.eval(45f64.to_radians());
        // 0.225 + 1.58 sin(2.13*45 - 7.2 deg); 1.92 - 1.55 cos(2.04*45 - 9.82 deg)
        let want_cl = 0.225 + 1.58 * (2.13f64 * 45.0 - 7.2).to_radians().sin();
        let want_cd = 1.92 - 1.55 * (2.04f64 * 45.0 - 9.82).to_radians().cos();
        assert!(
            (cl - want_cl).abs() < 1e-12 && (cl - 1.8046).abs() < 1e-3,
            "{cl}"
        );
        assert!(
            (cd - want_cd).abs() < 1e-12 && (cd - 1.7037).abs() < 1e-3,
            "{cd}"
        );
        let (cln, cdn) = m.eval(-45f64.to_radians());
        assert_eq!((cln, cdn), (-cl, cd));
    }

    #[test]
    fn stalled_plate_force_is_normal_to_the_plate() {
        let m = CoefficientModel::StalledPlate;
        for deg in [10.0f64, 30.0, 60.0, 85.0, -40.0] {
            let a = deg.to_radians();
            let (cl, cd) = m.eval(a);
            // Force normal to plate: C_D / C_L = tan a for the resultant.
            assert!((cd / cl - a.tan()).abs() < 1e-12, "{deg}");
        }
        let (_, cd90) = m.eval(FRAC_PI_2);
        assert!((cd90 - 2.0 * PI / (4.0 + PI)).abs() < 1e-12);
    }

    #[test]
    fn half_table_is_mirrored_and_interpolated() {
        let rows: Vec<(f64, f64, f64)> = (0..=9)
            .map(|i| {
                let a = (i as f64 * 10.0).to_radians();
                (a, (2.0 * a).sin(), 1.0 - (2.0 * a).cos())
            })
            .collect();
        let t = CoefficientTable::new(&rows).unwrap();
        assert!(t.is_symmetric());
        let (cl, cd) = t.eval(-15f64.to_radians());
        let want_cl = -0.5 * ((20f64).to_radians().sin() + (40f64).to_radians().sin());
        assert!((cl - want_cl).abs() < 1e-12);
        assert!(cd > 0.0);
    }

    #[test]
    fn short_or_unsorted_tables_are_refused_with_reasons() {
        let e = CoefficientTable::new(&[(0.0, 0.0, 0.0), (0.5, 1.0, 0.5)]).unwrap_err();
        assert!(e.to_string().contains("must cover 0..90"), "{e}");
        let e = CoefficientTable::new(&[(0.0, 0.0, 0.0), (0.0, 1.0, 0.5)]).unwrap_err();
        assert!(e.to_string().contains("increase strictly"), "{e}");
    }
}
