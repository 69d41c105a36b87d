//! # wingbeat-mocap
//!
//! From marker trajectories to forces (thesis sections 3.2.4, 4.3, 6.2,
//! 6.3): [`marker_set`] (names, axes, units, mirroring), [`clean`] (gap
//! filling and zero-phase low-pass filtering before differentiation),
//! [`wingbeats`] (top of upstroke to top of upstroke), [`panels`] (a coarse
//! mesh of marker panels), [`ik`] (the bird's joint angles fitted to the
//! markers, to drive the feathered wing), [`noise`] (how marker noise
//! moves the result), [`timeline`] (frames at uneven times placed on a
//! uniform step, split at long holes) and [`trajectory`] (the impulse a
//! body's motion needed). Readers live in `wingbeat-formats`; this crate does no
//! file I/O.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod clean;
pub mod ik;
pub mod marker_set;
pub mod noise;
pub mod panels;
pub mod pipeline;
pub mod rigid;
pub mod timeline;
pub mod trajectory;
pub mod wingbeats;

pub use marker_set::{AxisMap, MarkerSet};

/// Errors of the marker pipeline.
#[derive(Debug, thiserror::Error)]
pub enum MocapError {
    /// A parameter is wrong.
    #[error("--{name}: {message}")]
    Parameter {
        /// The option's name.
        name: &'static str,
        /// What is wrong.
        message: String,
    },
    /// A marker named in the panels (or the fit) is not in the file.
    #[error("marker `{name}` is not in the file; it has: {available}")]
    MissingMarker {
        /// The name asked for.
        name: String,
        /// The names the file has.
        available: String,
    },
    /// A marker needed at a frame is missing there.
    #[error("marker `{marker}` is missing at frame {frame} (fill the gap with a larger --max-gap, or choose other frames)")]
    Gap {
        /// Marker.
        marker: String,
        /// Frame.
        frame: usize,
    },
    /// The core refused the mesh.
    #[error(transparent)]
    Core(#[from] wingbeat_core::CoreError),
    /// The bird refused.
    #[error(transparent)]
    Bird(#[from] wingbeat_bird::BirdError),
}
