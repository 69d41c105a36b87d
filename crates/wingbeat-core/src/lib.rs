//! # wingbeat-core
//!
//! The quasi-steady blade-element model of D. M. Kaplan, *The Aerodynamics of
//! Bird Flight* (Cornell), Chapter 5, applied to every polygon of an animated
//! wing mesh, with the corrections of the guide's physics page (`docs/src/physics.md`).
//!
//! The data flows through these modules, in order:
//! - [`mesh`]: an animated mesh (fixed polygon topology, one position array per
//!   frame, uniform frame interval) and the [`FrameSource`] trait for meshes
//!   that are posed on demand.
//! - [`geometry`]: per-polygon area vector, area, dorsal normal and centroid.
//! - [`kinematics`]: finite differences in time (central, periodic wrap, or
//!   one-sided at clip ends) and the blade-element frame of a face.
//! - [`coefficients`]: lift and drag coefficient curves.
//! - [`model`]: the force model (terms, presets, element-size rule).
//! - [`solver`]: the blocked, parallel evaluation of every face at every frame.
//! - [`planform`] and [`stroke`]: a rigid wing of a given outline driven by
//!   stroke, deviation and pitch angles, posed on demand (a [`FrameSource`]).
//! - [`analysis`]: the typed result: per-frame totals, impulse, both wings,
//!   lift ratio, power, per-term shares, dimensionless numbers.
//!
//! Conventions (physics.md): SI units and radians everywhere; axes x forward,
//! y up, z to the side, the analysed (right) wing on +z; the right-hand
//! normal of a polygon points to the dorsal side.
//!
//! This crate does no file I/O: readers and writers live in `wingbeat-formats`.
#![warn(missing_docs)]
// Unsafe code only in the SIMD kernel (`kernel`) and the dispatch that
// calls it (`solver::chunk`), each behind tokens that only run-time
// detection can make (`kernel::isa`).
#![deny(unsafe_code)]
// `!(x > limit)` is deliberate throughout: it is true for NaN, which must
// count as "not above the limit".
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod analysis;
pub mod axes;
pub mod coefficients;
pub mod curves;
pub mod dimensionless;
mod error;
pub mod geometry;
mod kernel;
pub mod kinematics;
pub mod mesh;
pub mod model;
pub mod planform;
pub mod seam;
mod sides;
pub mod solver;
mod strip;
pub mod stroke;
pub mod summary;
pub mod synthetic;

pub use analysis::{
    both_wings, Analysis, FrameTotals, PerFaceFields, Term, TermVectors, Warnings, Weight,
    STANDARD_GRAVITY,
};
pub use axes::AxisMap;
pub use coefficients::{CoefficientModel, CoefficientTable, FitCoefficients, THESIS_A, THESIS_B};
pub use dimensionless::{Dimensionless, DimensionlessInputs};
pub use error::CoreError;
pub use glam::DVec3;
pub use kernel::{
    instruction_set, limit_instruction_set, limit_instruction_set_from_env, InstructionSet,
    INSTRUCTION_SET_VARIABLE,
};
pub use mesh::{AnimatedMesh, FaceGroup, FrameSource, MeshFrames, Timing, Topology};
pub use model::{AddedMassForm, Air, ElementRule, ForceModel, Preset, Terms, DEFAULT_PITCH_AXIS};
pub use solver::{analyze, analyze_with, FaceMask, SolveOptions};
