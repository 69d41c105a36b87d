//! What one point of a sweep runs: the base scenario with the point's
//! values set, analysed as `wingbeat run` analyses it.

use serde::{Deserialize, Serialize};
use wingbeat_bird::study::{self, Loaded};
use wingbeat_bird::{Case, Scenario};
use wingbeat_core::{Analysis, ForceModel, SolveOptions, Term, Weight};
use wingbeat_wing::{WingLoaded, WingScenario};

/// What a bird's point runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BirdCase {
    /// One of the thesis's study cases.
    Study(Case),
    /// The scenario's own bend and twist on the feathered wing, as
    /// `wingbeat run` does when the study is off.
    Scenario,
}

impl BirdCase {
    /// The names a sweep file may give.
    pub const NAMES: [&'static str; 5] = [
        "coarse_markers",
        "fine_rigid",
        "fine_bend",
        "fine_twist",
        "scenario",
    ];

    /// From the sweep file's `case`.
    pub fn from_key(key: &str) -> Option<BirdCase> {
        if key == "scenario" {
            return Some(BirdCase::Scenario);
        }
        Case::ALL
            .into_iter()
            .find(|c| c.key() == key)
            .map(BirdCase::Study)
    }

    /// The sweep file's name for it.
    #[must_use]
    pub fn key(self) -> &'static str {
        match self {
            BirdCase::Study(c) => c.key(),
            BirdCase::Scenario => "scenario",
        }
    }
}

/// The base scenario of a sweep, with the files it names already read.
#[derive(Debug, Clone)]
pub enum Base {
    /// The digital bird, and the case each point runs.
    Bird {
        /// The scenario.
        scenario: Box<Scenario>,
        /// Its scans and coefficient table.
        loaded: Loaded,
        /// The case.
        case: BirdCase,
    },
    /// An angle-driven wing.
    Wing {
        /// The scenario.
        scenario: Box<WingScenario>,
        /// Its outline, angle series and coefficient table.
        loaded: WingLoaded,
    },
}

/// A scenario of the base's kind with a point's values set.
#[derive(Debug, Clone)]
pub enum Built {
    /// A bird.
    Bird(Box<Scenario>),
    /// A wing.
    Wing(Box<WingScenario>),
}

impl Base {
    /// The base scenario as a value tree, the form the axes' fields are set in.
    #[must_use]
    pub fn tree(&self) -> toml::Value {
        match self {
            Base::Bird { scenario, .. } => toml::Value::try_from(scenario.as_ref()),
            Base::Wing { scenario, .. } => toml::Value::try_from(scenario.as_ref()),
        }
        .expect("a scenario always serializes")
    }

    /// The base scenario as TOML text.
    #[must_use]
    pub fn toml(&self) -> String {
        match self {
            Base::Bird { scenario, .. } => scenario.to_toml(),
            Base::Wing { scenario, .. } => scenario.to_toml(),
        }
    }

    /// Its name (`name` in the scenario).
    #[must_use]
    pub fn name(&self) -> &str {
        match self {
            Base::Bird { scenario, .. } => &scenario.name,
            Base::Wing { scenario, .. } => &scenario.name,
        }
    }

    /// A scenario from a tree of the base's shape, checked as a scenario
    /// file is: the error names the field.
    pub fn build(&self, tree: toml::Value) -> Result<Built, String> {
        match self {
            Base::Bird { .. } => {
                let s: Scenario = tree
                    .try_into()
                    .map_err(|e: toml::de::Error| e.to_string())?;
                s.validate().map_err(|e| e.to_string())?;
                Ok(Built::Bird(Box::new(s)))
            }
            Base::Wing { loaded, .. } => {
                let s: WingScenario = tree
                    .try_into()
                    .map_err(|e: toml::de::Error| e.to_string())?;
                s.validate().map_err(|e| e.to_string())?;
                // The angle series' own checks need the loaded files.
                s.kinematics(loaded).map_err(|e| e.to_string())?;
                Ok(Built::Wing(Box::new(s)))
            }
        }
    }

    /// Runs a built scenario as `wingbeat run` runs it.
    pub fn run(&self, built: &Built) -> Result<Ran, String> {
        match (self, built) {
            (Base::Bird { loaded, case, .. }, Built::Bird(s)) => {
                let r = match case {
                    BirdCase::Study(c) => study::run_case(s, *c, loaded, false),
                    BirdCase::Scenario => study::run_scenario(s, loaded, false),
                }
                .map_err(|e| e.to_string())?;
                Ok(Ran {
                    analysis: r.analysis,
                    model: s
                        .force_model(loaded.table.clone())
                        .map_err(|e| e.to_string())?,
                    weight: Some(study::weight(s)),
                })
            }
            (Base::Wing { loaded, .. }, Built::Wing(s)) => {
                let wing = s.wing(loaded).map_err(|e| e.to_string())?;
                let options = SolveOptions {
                    model: s
                        .force_model(loaded.table.clone())
                        .map_err(|e| e.to_string())?,
                    flight_velocity: s.flight_velocity(),
                    per_face: false,
                };
                let mesh = wing.to_mesh().map_err(|e| e.to_string())?;
                let analysis =
                    wingbeat_core::analyze(&mesh, &options).map_err(|e| e.to_string())?;
                Ok(Ran {
                    analysis,
                    model: options.model,
                    weight: s.weight(),
                })
            }
            _ => unreachable!("a base builds scenarios of its own kind"),
        }
    }
}

impl Built {
    /// The case's scenario as a scenario file.
    #[must_use]
    pub fn to_toml(&self) -> String {
        match self {
            Built::Bird(s) => s.to_toml(),
            Built::Wing(s) => s.to_toml(),
        }
    }
}

/// A case that ran: its analysis, the model it used and the weight the
/// lift ratio is of.
#[derive(Debug, Clone)]
pub struct Ran {
    /// The analysis (one wing).
    pub analysis: Analysis,
    /// The force model.
    pub model: ForceModel,
    /// The weight, when the scenario gives a mass.
    pub weight: Option<Weight>,
}

/// The outputs of one case, in the units of `summary.json`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// Lift ratio `2 I_y / (m g T)` (dimensionless); `None` without a mass.
    pub lift_ratio: Option<f64>,
    /// Vertical impulse of one wing over the wingbeat (N s).
    pub impulse_one_wing_y_n_s: f64,
    /// Mean vertical force of one wing (N).
    pub mean_force_one_wing_y_n: f64,
    /// Mean aerodynamic power of one wing (W), as `summary.json`'s `mean_power_w`.
    pub mean_power_w: f64,
    /// Shares of the vertical impulse by term (lift, drag, added mass,
    /// rotational; dimensionless); `None` when the vertical impulse is zero.
    pub vertical_shares: Option<[f64; 4]>,
}

impl Metrics {
    /// From an analysis and the weight, if any.
    #[must_use]
    pub fn of(a: &Analysis, weight: Option<Weight>) -> Metrics {
        Metrics {
            lift_ratio: weight.map(|w| a.lift_ratio(w)),
            impulse_one_wing_y_n_s: a.total_impulse().y,
            mean_force_one_wing_y_n: a.mean_force().total().y,
            mean_power_w: a.mean_power,
            vertical_shares: a.vertical_shares(),
        }
    }

    /// The share columns' names, in the order of [`Term::ALL`].
    #[must_use]
    pub fn share_columns() -> [String; 4] {
        Term::ALL.map(|t| format!("share_{}", t.key()))
    }
}
