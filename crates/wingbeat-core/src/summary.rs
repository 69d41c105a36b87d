//! The record of an analysis, as `summary.json` holds it: what the run was
//! given ([`RunInfo`]), the model ([`ModelRecord`]), and the totals,
//! impulses, lift ratio, power, per-term shares and dimensionless numbers
//! ([`Summary`]); and how shares print ([`percent`]). Units are in every
//! field's name (`_n_s`, `_m_s2`, ...); vectors are x forward, y up, z side.

use serde::Serialize;

use crate::{
    both_wings, Analysis, CoefficientModel, Dimensionless, DimensionlessInputs, ElementRule,
    ForceModel, Preset, Term, Weight,
};

/// What the run was given, for the record in `summary.json`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RunInfo {
    /// Where the wing came from (a path, or a description of a built-in wing).
    pub source: String,
    /// The bird's weight, if a mass was given.
    pub weight: Option<Weight>,
    /// Inputs for the dimensionless numbers.
    pub dimensionless: DimensionlessInputs,
    /// Inputs that were assumed rather than given (each a sentence).
    pub assumptions: Vec<String>,
    /// The planform's area and moments, for a wing driven by angles.
    pub planform: Option<PlanformRecord>,
}

/// A planform's size and the radii of its first, second and third moments
/// of area as fractions of the tip's distance from the hinge (Ellington's
/// non-dimensional `r1`, `r2`, `r3`, which quasi-steady analyses of
/// hovering use: mean lift scales with `r2^2`, mean power with `r3^3`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PlanformRecord {
    /// Area of one wing (m^2).
    pub area_m2: f64,
    /// Wing length, root to tip (m).
    pub length_m: f64,
    /// The tip's distance from the hinge `R` (m).
    pub tip_radius_m: f64,
    /// `r1 / R`: radius of the first moment of area (-).
    pub r1: f64,
    /// `r2 / R`: radius of the second moment of area (-).
    pub r2: f64,
    /// `r3 / R`: radius of the third moment of area (-).
    pub r3: f64,
    /// Aspect ratio of one wing, length squared over area (-).
    pub aspect_ratio: f64,
}

impl PlanformRecord {
    /// The record of a planform.
    #[must_use]
    pub fn new(p: &crate::planform::Planform) -> Self {
        let m = p.moments();
        let [r1, r2, r3] = m.radii();
        PlanformRecord {
            area_m2: m.area,
            length_m: p.length,
            tip_radius_m: m.tip_radius,
            r1,
            r2,
            r3,
            aspect_ratio: m.aspect_ratio,
        }
    }
}

/// The model as recorded in the summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModelRecord {
    /// `thesis` or `thin-plate`.
    pub preset: Preset,
    /// Name of the coefficient model.
    pub coefficients: String,
    /// `square` or `strip`.
    pub element: ElementRule,
    /// Pitch axis x0 (chords from the leading edge).
    pub pitch_axis: f64,
    /// Rotational coefficient `C_rot = pi (3/4 - x0)`.
    pub rotational_coefficient: f64,
    /// Air density (kg/m^3).
    pub rho_kg_m3: f64,
    /// Air viscosity (kg/(m s)).
    pub mu_kg_m_s: f64,
    /// Terms summed.
    pub terms: crate::Terms,
    /// Thesis coefficient maxima, when that model is used: `[A, B]`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub thesis_a_b: Option<[f64; 2]>,
}

impl ModelRecord {
    /// `thesis preset, thesis coefficients (A = 1.64, B = 1.5), square
    /// elements, rho = 1.225 kg/m^3`.
    #[must_use]
    pub fn describe(&self) -> String {
        format!(
            "{} preset, {} coefficients{}, {} elements, rho = {} kg/m^3",
            self.preset.name(),
            self.coefficients,
            self.thesis_a_b
                .map_or(String::new(), |[a, b]| format!(" (A = {a}, B = {b})")),
            self.element.name(),
            self.rho_kg_m3
        )
    }

    /// The record of a model.
    #[must_use]
    pub fn new(m: &ForceModel) -> Self {
        ModelRecord {
            preset: m.preset,
            coefficients: m.coefficients.name().to_string(),
            element: m.element,
            pitch_axis: m.pitch_axis,
            rotational_coefficient: m.rotational_coefficient(),
            rho_kg_m3: m.air.density,
            mu_kg_m_s: m.air.viscosity,
            terms: m.terms,
            thesis_a_b: match m.coefficients {
                CoefficientModel::Thesis {
                    lift_max,
                    drag_half_max,
                } => Some([lift_max, drag_half_max]),
                _ => None,
            },
        }
    }
}

/// One term's totals.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TermRecord {
    /// Impulse of the term over the clip (N s, one wing).
    pub impulse_one_wing_n_s: [f64; 3],
    /// The term's share of the total vertical impulse (-), `null` if that is zero.
    pub vertical_share: Option<f64>,
}

/// The terms, by name.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TermsRecord {
    /// Translational lift.
    pub lift: TermRecord,
    /// Translational drag.
    pub drag: TermRecord,
    /// Added mass.
    pub added_mass: TermRecord,
    /// Rotational lift.
    pub rotational: TermRecord,
}

/// The content of `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// wingbeat's version.
    pub wingbeat_version: &'static str,
    /// Where the wing came from.
    pub source: String,
    /// Number of frames.
    pub frames: usize,
    /// Number of faces.
    pub faces: usize,
    /// Frame interval (s).
    pub dt_s: f64,
    /// Whether the clip is one period.
    pub periodic: bool,
    /// Duration `T` (s).
    pub period_s: f64,
    /// Flight velocity (m/s).
    pub flight_velocity_m_s: [f64; 3],
    /// The force model.
    pub model: ModelRecord,
    /// Total impulse of one wing (N s).
    pub impulse_one_wing_n_s: [f64; 3],
    /// Total impulse of both wings (N s).
    pub impulse_both_wings_n_s: [f64; 3],
    /// Mean force of one wing (N).
    pub mean_force_one_wing_n: [f64; 3],
    /// Mean force of both wings (N).
    pub mean_force_both_wings_n: [f64; 3],
    /// Body mass (kg), if given.
    pub mass_kg: Option<f64>,
    /// Gravitational acceleration (m/s^2), if a mass was given.
    pub g_m_s2: Option<f64>,
    /// `I* = m g T` (N s).
    pub required_impulse_n_s: Option<f64>,
    /// `2 I_y / I*` (-).
    pub lift_ratio: Option<f64>,
    /// Mean aerodynamic power of one wing (W).
    pub mean_power_w: f64,
    /// Mean aerodynamic power of both wings (W).
    pub mean_power_both_wings_w: f64,
    /// Per-term impulse and vertical share.
    pub terms: TermsRecord,
    /// The planform's size and moments, for a wing driven by angles.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub planform: Option<PlanformRecord>,
    /// Reynolds, Strouhal and reduced frequency, where their inputs were given.
    pub dimensionless: Option<Dimensionless>,
    /// What was assumed rather than given.
    pub assumptions: Vec<String>,
    /// Warnings about the input or the result.
    pub warnings: Vec<String>,
}

impl Summary {
    /// The summary of an analysis.
    #[must_use]
    pub fn new(a: &Analysis, model: &ForceModel, info: &RunInfo) -> Self {
        let shares = a.vertical_shares();
        let term = |t: Term, i: usize| TermRecord {
            impulse_one_wing_n_s: a.impulse.get(t).to_array(),
            vertical_share: shares.map(|s| s[i]),
        };
        let mean = a.mean_force().total();
        let dims = Dimensionless::compute(&info.dimensionless, &model.air);
        Summary {
            wingbeat_version: env!("CARGO_PKG_VERSION"),
            source: info.source.clone(),
            frames: a.frames.len(),
            faces: a.faces,
            dt_s: a.timing.dt,
            periodic: a.timing.periodic,
            period_s: a.period(),
            flight_velocity_m_s: a.flight_velocity.to_array(),
            model: ModelRecord::new(model),
            impulse_one_wing_n_s: a.total_impulse().to_array(),
            impulse_both_wings_n_s: a.impulse_both_wings().to_array(),
            mean_force_one_wing_n: mean.to_array(),
            mean_force_both_wings_n: both_wings(mean).to_array(),
            mass_kg: info.weight.map(|w| w.mass),
            g_m_s2: info.weight.map(|w| w.g),
            required_impulse_n_s: info.weight.map(|w| a.required_impulse(w)),
            lift_ratio: info.weight.map(|w| a.lift_ratio(w)),
            mean_power_w: a.mean_power,
            mean_power_both_wings_w: a.mean_power_both_wings(),
            terms: TermsRecord {
                lift: term(Term::Lift, 0),
                drag: term(Term::Drag, 1),
                added_mass: term(Term::AddedMass, 2),
                rotational: term(Term::Rotational, 3),
            },
            planform: info.planform,
            dimensionless: (!dims.is_empty()).then_some(dims),
            assumptions: info.assumptions.clone(),
            warnings: a.warnings.messages(),
        }
    }

    /// Pretty JSON text.
    #[must_use]
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a summary always serializes")
    }
}

/// A share (a fraction: 0.25 is a quarter) as a percentage to one decimal,
/// as the tables print it. A share that rounds to zero reads `0.0 %`, not
/// `-0.0 %`.
#[must_use]
pub fn percent(share: f64) -> String {
    format!(
        "{} %",
        without_negative_zero(format!("{:.1}", share * 100.0))
    )
}

/// A number as printed, without the sign of a value that rounded to zero
/// from below: `-0.0` reads `0.0` and `-0` reads `0`; others are as given.
#[must_use]
pub fn without_negative_zero(s: String) -> String {
    match s.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => s,
    }
}
