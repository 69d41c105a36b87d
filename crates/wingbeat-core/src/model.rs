//! The force model: which terms, in which form (preset), how big an element
//! is (element rule), the coefficient curves and the air.
//!
//! Terms per face (physics.md; thesis Eqs. 5.28-5.31), with `q = 1/2 rho |U|^2 A`:
//! - translational lift `F_L = C_L(alpha) q y_v`;
//! - translational drag `F_D = -C_D(alpha) q x_v`;
//! - added mass: [`Preset::Thesis`] `-(pi/4) rho c^2 l (|dU/dt| cos(a) x_BE - omega_BE |U| cos(a) n)`
//!   (Eq. 5.30), or [`Preset::ThinPlate`] `-(pi/4) rho c^2 l d(U.n)/dt n`
//!   (Sane & Dickinson 2001);
//! - rotational lift `C_rot rho |U| alpha_dot c^2 l` along `y_v` (thesis,
//!   Eq. 5.31) or along `n` (thin plate), `C_rot = pi (3/4 - x0)`.

use std::f64::consts::PI;

use crate::coefficients::CoefficientModel;
use crate::error::CoreError;

/// Which form the unsteady terms take.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Preset {
    /// The thesis's Eqs. 5.28-5.31 (added mass along the chord from `|dU/dt|`;
    /// rotational lift along the relative up `y_v`).
    #[default]
    Thesis,
    /// Physically consistent thin-plate terms: added mass normal to the plate
    /// against the rate of change of the normal velocity, rotational lift
    /// normal to the plate.
    ThinPlate,
}

/// The form of the added-mass term (derived from the [`Preset`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AddedMassForm {
    /// Eq. 5.30: along the chord, from the magnitude of the acceleration.
    ThesisChordwise,
    /// Normal to the plate, from `d(U.n)/dt`.
    PlateNormal,
}

impl Preset {
    /// The name used on the command line and in files.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Preset::Thesis => "thesis",
            Preset::ThinPlate => "thin-plate",
        }
    }

    /// The added-mass form this preset uses.
    #[must_use]
    pub fn added_mass_form(self) -> AddedMassForm {
        match self {
            Preset::Thesis => AddedMassForm::ThesisChordwise,
            Preset::ThinPlate => AddedMassForm::PlateNormal,
        }
    }
}

impl std::fmt::Display for Preset {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// How chord `c` and span `l` of an element are chosen (they enter the
/// unsteady terms as `c^2 l`; lift and drag use the area only).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ElementRule {
    /// The thesis: every face a square, `c = l = sqrt(A)`, so `c^2 l = A^(3/2)`.
    /// Added mass and rotational lift then shrink as the mesh is refined.
    #[default]
    Square,
    /// A strip of the wing: `c` is the local chord of the connected surface
    /// (the face's group) through the face's centroid along the flow
    /// direction `x_BE`, and `l = A / c`, so `c^2 l = c A`, independent of
    /// how finely the wing is meshed.
    Strip,
}

impl ElementRule {
    /// The name used on the command line and in files.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            ElementRule::Square => "square",
            ElementRule::Strip => "strip",
        }
    }
}

impl std::fmt::Display for ElementRule {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Which terms are summed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Terms {
    /// Translational lift.
    pub lift: bool,
    /// Translational drag.
    pub drag: bool,
    /// Added mass.
    pub added_mass: bool,
    /// Rotational lift (circulation).
    pub rotational: bool,
}

impl Default for Terms {
    fn default() -> Self {
        Terms {
            lift: true,
            drag: true,
            added_mass: true,
            rotational: true,
        }
    }
}

/// Properties of the air.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Air {
    /// Density `rho` (kg/m^3). Default 1.225.
    pub density: f64,
    /// Dynamic viscosity `mu` (kg/(m s)). Default 1.53e-5 (thesis, section 6.1).
    pub viscosity: f64,
}

impl Default for Air {
    fn default() -> Self {
        Air {
            density: 1.225,
            viscosity: 1.53e-5,
        }
    }
}

/// The complete force model.
#[derive(Debug, Clone, PartialEq)]
pub struct ForceModel {
    /// Form of the unsteady terms.
    pub preset: Preset,
    /// Lift and drag coefficient curves.
    pub coefficients: CoefficientModel,
    /// Which terms are summed.
    pub terms: Terms,
    /// Chord and span of an element.
    pub element: ElementRule,
    /// Pitch axis `x0`, from the leading edge in chords (-), for
    /// `C_rot = pi (3/4 - x0)`. Default 0.25, which gives the thesis's `pi/2`.
    pub pitch_axis: f64,
    /// The air.
    pub air: Air,
}

/// The default pitch axis `x0` (chords from the leading edge), which gives
/// the thesis's `C_rot = pi/2`.
pub const DEFAULT_PITCH_AXIS: f64 = 0.25;

impl Default for ForceModel {
    fn default() -> Self {
        ForceModel {
            preset: Preset::Thesis,
            coefficients: CoefficientModel::thesis(),
            terms: Terms::default(),
            element: ElementRule::Square,
            pitch_axis: DEFAULT_PITCH_AXIS,
            air: Air::default(),
        }
    }
}

impl ForceModel {
    /// The rotational-lift coefficient `C_rot = pi (3/4 - x0)` (-).
    #[must_use]
    pub fn rotational_coefficient(&self) -> f64 {
        PI * (0.75 - self.pitch_axis)
    }

    /// Checks every parameter, naming the one that is wrong.
    pub fn validate(&self) -> Result<(), CoreError> {
        let air = &self.air;
        if !(air.density.is_finite() && air.density > 0.0) {
            return Err(CoreError::param(
                "rho",
                format!(
                    "air density must be positive (kg/m^3), got {:?}",
                    air.density
                ),
            ));
        }
        if !(air.viscosity.is_finite() && air.viscosity > 0.0) {
            return Err(CoreError::param(
                "mu",
                format!(
                    "air viscosity must be positive (kg/(m s)), got {:?}",
                    air.viscosity
                ),
            ));
        }
        if !(self.pitch_axis.is_finite() && (0.0..=1.0).contains(&self.pitch_axis)) {
            return Err(CoreError::param(
                "pitch-axis",
                format!(
                    "x0 is a fraction of the chord from the leading edge, 0..1, got {:?}",
                    self.pitch_axis
                ),
            ));
        }
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        match &self.coefficients {
            CoefficientModel::Thesis {
                lift_max,
                drag_half_max,
            } if !finite(&[*lift_max, *drag_half_max]) => {
                return Err(CoreError::param(
                    "coefficients",
                    "A and B must be finite numbers",
                ));
            }
            CoefficientModel::Fit(f)
                if !finite(&[f.a0, f.a1, f.a2, f.a3, f.b0, f.b1, f.b2, f.b3]) =>
            {
                return Err(CoreError::param(
                    "coefficients",
                    "fit parameters must be finite numbers",
                ));
            }
            _ => {}
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `name()` is what the files and the command line say: the serde name.
    #[test]
    fn the_names_are_the_serde_names() {
        for p in [Preset::Thesis, Preset::ThinPlate] {
            assert_eq!(serde_json::to_value(p).unwrap(), p.name());
        }
        for e in [ElementRule::Square, ElementRule::Strip] {
            assert_eq!(serde_json::to_value(e).unwrap(), e.name());
        }
    }
}
