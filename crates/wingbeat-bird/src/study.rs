//! The thesis's study (Chapter 6): the same wingbeat analysed four ways,
//! each beside the numbers the thesis reports for its blackbird.

use wingbeat_core::{
    analyze_with, Analysis, AnimatedMesh, CoefficientTable, FaceMask, SolveOptions, Weight,
};

use crate::error::BirdError;
use crate::occlusion;
use crate::scenario::{Keys, Scenario};
use crate::virtual_markers::coarse_mesh;
use crate::wing::Scan;

/// A case of the study.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Case {
    /// The coarse mesh of the virtual markers (section 6.2).
    CoarseMarkers,
    /// The feathered wing with rigid feathers (section 6.5).
    FineRigid,
    /// The feathered wing with feather bend (section 6.6.1).
    FineBend,
    /// The feathered wing with feather twist (section 6.6.2).
    FineTwist,
}

/// What the thesis reports for a case (Tables 6.1, 6.3; Eqs. 6.1-6.4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThesisFigures {
    /// Vertical impulse of one wing (N s), where reported.
    pub impulse_y_n_s: Option<f64>,
    /// Mean vertical force of one wing (N), where reported.
    pub mean_force_y_n: Option<f64>,
    /// Lift ratio `2 I_y / (m g T)` (dimensionless).
    pub lift_ratio: f64,
}

impl Case {
    /// The four cases in the thesis's order.
    pub const ALL: [Case; 4] = [
        Case::CoarseMarkers,
        Case::FineRigid,
        Case::FineBend,
        Case::FineTwist,
    ];

    /// Folder and key name.
    #[must_use]
    pub fn key(self) -> &'static str {
        match self {
            Case::CoarseMarkers => "coarse_markers",
            Case::FineRigid => "fine_rigid",
            Case::FineBend => "fine_bend",
            Case::FineTwist => "fine_twist",
        }
    }

    /// A title for tables.
    #[must_use]
    pub fn title(self) -> &'static str {
        match self {
            Case::CoarseMarkers => "coarse marker mesh",
            Case::FineRigid => "fine feathered mesh, rigid",
            Case::FineBend => "with feather bend",
            Case::FineTwist => "with feather twist",
        }
    }

    /// The thesis's figures for its blackbird.
    #[must_use]
    pub fn thesis(self) -> ThesisFigures {
        match self {
            Case::CoarseMarkers => ThesisFigures {
                impulse_y_n_s: Some(1.36e-2),
                mean_force_y_n: Some(0.164),
                lift_ratio: 0.76,
            },
            Case::FineRigid => ThesisFigures {
                impulse_y_n_s: Some(1.47e-2),
                mean_force_y_n: Some(0.177),
                lift_ratio: 0.83,
            },
            Case::FineBend => ThesisFigures {
                impulse_y_n_s: None,
                mean_force_y_n: None,
                lift_ratio: 0.74,
            },
            Case::FineTwist => ThesisFigures {
                impulse_y_n_s: None,
                mean_force_y_n: None,
                lift_ratio: 0.88,
            },
        }
    }
}

/// One analysed case: the posed mesh, which faces counted, the result.
#[derive(Debug, Clone)]
pub struct CaseResult {
    /// Which case.
    pub case: Case,
    /// The posed animation (body frame, m).
    pub mesh: AnimatedMesh,
    /// Which faces counted at which frame, if occlusion was on.
    pub counted: Option<FaceMask>,
    /// The analysis.
    pub analysis: Analysis,
}

/// Inputs the bird crate cannot read itself (it does no I/O).
#[derive(Debug, Clone, Default)]
pub struct Loaded {
    /// Scanned feather surfaces, by feather index.
    pub scans: Vec<Option<Scan>>,
    /// The coefficient table, when `model.coefficients` is a file.
    pub table: Option<CoefficientTable>,
}

/// The bird's weight from the scenario.
#[must_use]
pub fn weight(s: &Scenario) -> Weight {
    Weight {
        mass: s.bird.mass_kg,
        g: s.flight.g_m_s2,
    }
}

fn zero() -> Keys {
    vec![[0.0, 0.0]]
}

/// The posed mesh of a case.
pub fn case_mesh(s: &Scenario, case: Case, loaded: &Loaded) -> Result<AnimatedMesh, BirdError> {
    let (bend, twist) = match case {
        Case::CoarseMarkers | Case::FineRigid => (zero(), zero()),
        Case::FineBend => (s.study.bend_deg.clone(), zero()),
        Case::FineTwist => (zero(), s.study.twist_deg.clone()),
    };
    let wing = crate::wing::BirdWing::new(
        s.wing_model(&loaded.scans),
        s.wingbeat_curves(&bend, &twist)?,
    )?;
    if case == Case::CoarseMarkers {
        return coarse_mesh(&wing);
    }
    Ok(wing.to_mesh()?)
}

/// Analyses a posed mesh with the scenario's model, flight and occlusion.
pub fn analyse(
    s: &Scenario,
    case: Case,
    mesh: AnimatedMesh,
    loaded: &Loaded,
    per_face: bool,
) -> Result<CaseResult, BirdError> {
    let options = SolveOptions {
        model: s.force_model(loaded.table.clone())?,
        flight_velocity: s.flight_velocity(),
        per_face,
    };
    let counted = (s.occlusion.enabled && case != Case::CoarseMarkers)
        .then(|| occlusion::mask(&mesh.topology, &mesh, s.occlusion.distance_m));
    let analysis = analyze_with(
        &mesh.topology,
        &mesh,
        mesh.timing,
        &options,
        counted.as_ref(),
    )?;
    Ok(CaseResult {
        case,
        mesh,
        counted,
        analysis,
    })
}

/// Runs one case.
pub fn run_case(
    s: &Scenario,
    case: Case,
    loaded: &Loaded,
    per_face: bool,
) -> Result<CaseResult, BirdError> {
    let mesh = case_mesh(s, case, loaded)?;
    analyse(s, case, mesh, loaded, per_face)
}

/// Runs the scenario as it stands (its own bend and twist) as the fine case.
pub fn run_scenario(
    s: &Scenario,
    loaded: &Loaded,
    per_face: bool,
) -> Result<CaseResult, BirdError> {
    let wing = s.wing(&loaded.scans)?;
    analyse(s, Case::FineRigid, wing.to_mesh()?, loaded, per_face)
}
