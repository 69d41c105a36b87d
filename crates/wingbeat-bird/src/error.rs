//! The bird's errors are the scenario's: a field that is wrong, text that
//! is not a scenario, or the core's refusal.

/// Errors of the bird (see [`wingbeat_scenario::ScenarioError`]).
pub use wingbeat_scenario::ScenarioError as BirdError;
