//! Dimensionless numbers of the flight (thesis section 6.1, physics.md):
//! `Re = rho U c / mu`, `St = f a / U`, `k = pi f c / U`.

use std::f64::consts::PI;

use crate::model::Air;

/// What the numbers need, as the user gives it.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct DimensionlessInputs {
    /// Reference speed `U` (m/s), usually the flight speed.
    pub speed: Option<f64>,
    /// Mean chord `c` (m).
    pub chord: Option<f64>,
    /// Wingtip vertical amplitude `a` (m), peak to peak.
    pub amplitude: Option<f64>,
    /// Wingbeat frequency `f` (Hz).
    pub frequency: Option<f64>,
}

/// The numbers that could be computed from the inputs.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct Dimensionless {
    /// Reynolds number on the mean chord (-).
    pub reynolds: Option<f64>,
    /// Strouhal number (-).
    pub strouhal: Option<f64>,
    /// Reduced frequency (-).
    pub reduced_frequency: Option<f64>,
}

impl Dimensionless {
    /// Computes whatever the inputs allow; a number whose inputs are missing
    /// or not positive is `None`.
    #[must_use]
    pub fn compute(inputs: &DimensionlessInputs, air: &Air) -> Dimensionless {
        let pos = |x: Option<f64>| x.filter(|v| v.is_finite() && *v > 0.0);
        let (u, c, a, f) = (
            pos(inputs.speed),
            pos(inputs.chord),
            pos(inputs.amplitude),
            pos(inputs.frequency),
        );
        Dimensionless {
            reynolds: u.zip(c).map(|(u, c)| air.density * u * c / air.viscosity),
            strouhal: u.zip(a).zip(f).map(|((u, a), f)| f * a / u),
            reduced_frequency: u.zip(c).zip(f).map(|((u, c), f)| PI * f * c / u),
        }
    }

    /// `Re = ..., St = ..., k = ...` for the numbers that could be computed.
    #[must_use]
    pub fn describe(&self) -> String {
        let mut parts = Vec::new();
        if let Some(re) = self.reynolds {
            parts.push(format!("Re = {re:.3e}"));
        }
        if let Some(st) = self.strouhal {
            parts.push(format!("St = {st:.3}"));
        }
        if let Some(k) = self.reduced_frequency {
            parts.push(format!("k = {k:.3}"));
        }
        parts.join(", ")
    }

    /// True if nothing could be computed.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.reynolds.is_none() && self.strouhal.is_none() && self.reduced_frequency.is_none()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// physics.md: the thesis's blackbird gives Re = 2.09e4 (the thesis
    /// prints 1.85e5, an arithmetic slip), St = 0.36, k = 0.52.
    #[test]
    fn blackbird_numbers_match_physics_md_not_the_thesis_slip() {
        let d = Dimensionless::compute(
            &DimensionlessInputs {
                speed: Some(4.36),
                chord: Some(0.06),
                amplitude: Some(0.13),
                frequency: Some(12.0),
            },
            &Air::default(),
        );
        let re = d.reynolds.unwrap();
        assert!((re - 2.09e4).abs() < 0.01e4, "{re}");
        assert!((d.strouhal.unwrap() - 0.36).abs() < 0.005);
        assert!((d.reduced_frequency.unwrap() - 0.52).abs() < 0.005);
    }
}
