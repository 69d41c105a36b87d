//! # wingbeat-scenario
//!
//! What the two kinds of scenario file share: the format's version and the
//! `[flight]`, `[air]` and `[model]` sections, with their checks and the
//! force model they give, and the error that names a scenario's field. The
//! digital bird (`wingbeat-bird`) and the angle-driven wing
//! (`wingbeat-wing`) each add their own sections.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

use serde::{Deserialize, Serialize};
use thiserror::Error;
use wingbeat_core::{
    Air, CoefficientModel, CoefficientTable, ElementRule, FitCoefficients, ForceModel, Preset,
    Terms,
};

/// The scenario format's version.
pub const VERSION: u32 = 1;

/// Errors of a scenario: a field that is wrong, text that is not a
/// scenario, or the core's refusal.
#[derive(Debug, Error)]
pub enum ScenarioError {
    /// A field of the scenario (dotted path, e.g. `wingbeat.frames`) is wrong.
    #[error("{field}: {message}")]
    Field {
        /// Dotted path of the field.
        field: String,
        /// What is wrong and how to mend it.
        message: String,
    },
    /// The scenario text is not valid TOML for a scenario.
    #[error("{0}")]
    Toml(String),
    /// The core refused the mesh or model.
    #[error(transparent)]
    Core(#[from] wingbeat_core::CoreError),
}

impl ScenarioError {
    /// The error for `field` (dotted path), saying `message`.
    pub fn field(field: &str, message: impl Into<String>) -> Self {
        ScenarioError::Field {
            field: field.to_string(),
            message: message.into(),
        }
    }
}

/// `[flight]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FlightSection {
    /// Flight velocity (m/s, x forward, y up, z side).
    pub velocity_m_s: [f64; 3],
    /// Gravitational acceleration (m/s^2).
    pub g_m_s2: f64,
}

/// `[air]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AirSection {
    /// Density (kg/m^3).
    pub rho_kg_m3: f64,
    /// Dynamic viscosity (kg/(m s)).
    pub mu_kg_m_s: f64,
}

/// `[model]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSection {
    /// `thesis` or `thin-plate`.
    pub preset: Preset,
    /// `thesis`, `dickinson-1999`, `stalled-plate`, `attached-plate`, or a CSV table's path.
    pub coefficients: String,
    /// A of the thesis curve.
    pub thesis_a: f64,
    /// B of the thesis curve.
    pub thesis_b: f64,
    /// `square` or `strip`.
    pub element: ElementRule,
    /// Pitch axis (chords from the leading edge).
    pub pitch_axis: f64,
    /// Terms summed.
    pub terms: Terms,
}

impl ModelSection {
    /// The force model; `table` is the loaded coefficient table when
    /// `model.coefficients` names a file.
    pub fn force_model(
        &self,
        air: &AirSection,
        table: Option<CoefficientTable>,
    ) -> Result<ForceModel, ScenarioError> {
        let m = self;
        let coefficients = match (m.coefficients.as_str(), table) {
            ("thesis", _) => CoefficientModel::Thesis {
                lift_max: m.thesis_a,
                drag_half_max: m.thesis_b,
            },
            ("dickinson-1999", _) => CoefficientModel::Fit(FitCoefficients::dickinson_1999()),
            ("stalled-plate", _) => CoefficientModel::StalledPlate,
            ("attached-plate", _) => CoefficientModel::AttachedPlate,
            (_, Some(t)) => CoefficientModel::Table(t),
            (other, None) => {
                return Err(ScenarioError::field(
                    "model.coefficients",
                    format!("`{other}` is not a model name, and no table was loaded for it"),
                ))
            }
        };
        let fm = ForceModel {
            preset: m.preset,
            coefficients,
            terms: m.terms,
            element: m.element,
            pitch_axis: m.pitch_axis,
            air: Air {
                density: air.rho_kg_m3,
                viscosity: air.mu_kg_m_s,
            },
        };
        fm.validate().map_err(|e| match e {
            wingbeat_core::CoreError::BadParameter { name, message } => {
                ScenarioError::field(&format!("model.{name}"), message)
            }
            other => ScenarioError::Core(other),
        })?;
        Ok(fm)
    }
}

/// The file's version must be this program's.
pub fn check_version(version: u32) -> Result<(), ScenarioError> {
    if version == VERSION {
        Ok(())
    } else {
        Err(ScenarioError::field(
            "version",
            format!("this wingbeat reads version {VERSION}, the file says {version}"),
        ))
    }
}

/// `[flight]` and `[air]`: a finite velocity, positive g, density and viscosity.
pub fn check_flight_and_air(f: &FlightSection, a: &AirSection) -> Result<(), ScenarioError> {
    for (i, v) in f.velocity_m_s.iter().enumerate() {
        if !v.is_finite() {
            return Err(ScenarioError::field(
                "flight.velocity_m_s",
                format!("component {i} is not a finite number"),
            ));
        }
    }
    for (name, v) in [
        ("flight.g_m_s2", f.g_m_s2),
        ("air.rho_kg_m3", a.rho_kg_m3),
        ("air.mu_kg_m_s", a.mu_kg_m_s),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(ScenarioError::field(
                name,
                format!("must be a positive number, got {v:?}"),
            ));
        }
    }
    Ok(())
}
