//! # wingbeat-formats
//!
//! Readers and writers around the pure core: OBJ sequences (one file per
//! frame), coefficient tables (CSV), and the result files of an analysis
//! (`summary.json`, `forces.csv`, per-face output); glTF animations in
//! (skins, morph targets, node channels) and GLB out; USD stages in
//! (skinned meshes too); PC2 and MDD point caches;
//! marker files; scenario files of either kind.
//!
//! Every error names the file, and where it can the line and the field.
#![forbid(unsafe_code)]
#![warn(missing_docs)]
// `!(x > limit)` is deliberate: it is true for NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod cache;
pub mod coefficients;
pub mod columns;
mod error;
pub mod flights;
pub mod glb;
#[cfg(feature = "gltf")]
pub mod gltf;
#[cfg(any(feature = "gltf", feature = "usd", feature = "c3d"))]
mod guard;
pub mod input_file;
pub mod marker_files;
pub mod mdd;
pub mod memory;
pub mod npz;
pub mod obj;
pub mod output;
pub mod pc2;
pub mod period;
pub mod results;
pub mod scenario;
pub mod sequence;
pub mod study;
pub mod table;
#[cfg(feature = "usd")]
pub mod usd;
pub mod wire;

pub use error::{io_words, FormatError};
