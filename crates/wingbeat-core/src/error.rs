use thiserror::Error;

/// Errors of the core: invalid meshes, timings and model parameters.
///
/// Each message says what is wrong and, where it can, how to mend it.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum CoreError {
    /// A polygon has fewer than three vertices.
    #[error("face {face} has {count} vertices; a polygon needs at least 3")]
    FaceTooSmall {
        /// Index of the face.
        face: usize,
        /// Number of vertices it has.
        count: usize,
    },
    /// A polygon refers to a vertex that does not exist.
    #[error(
        "face {face} refers to vertex {vertex}, but the mesh has only {vertex_count} vertices"
    )]
    VertexOutOfRange {
        /// Index of the face.
        face: usize,
        /// The offending vertex index (0-based).
        vertex: usize,
        /// Number of vertices in the mesh.
        vertex_count: usize,
    },
    /// A frame's position array has the wrong length.
    #[error("frame {frame} has {got} vertices but the topology has {expected}")]
    FrameVertexCount {
        /// Frame index.
        frame: usize,
        /// Vertices in this frame.
        got: usize,
        /// Vertices the topology expects.
        expected: usize,
    },
    /// A coordinate is NaN or infinite.
    #[error("frame {frame}, vertex {vertex}: coordinate is not finite ({value})")]
    NonFinite {
        /// Frame index.
        frame: usize,
        /// Vertex index.
        vertex: usize,
        /// The offending value.
        value: f64,
    },
    /// Every coordinate is finite but a result computed from them is not:
    /// the mesh's sizes or speeds are beyond double precision.
    #[error("frame {frame}: {what} is not finite although every coordinate is; the mesh's sizes or speeds are too large to compute with (check its units, e.g. --units, and the frame interval)")]
    Overflow {
        /// The frame where it happened (for a centroid, the first of the
        /// block of frames computed together).
        frame: usize,
        /// What overflowed, e.g. `the force`.
        what: &'static str,
    },
    /// Too few frames to take derivatives.
    #[error(
        "the animation has {0} frames; at least 3 are needed for velocities and accelerations"
    )]
    TooFewFrames(usize),
    /// The frame interval is not a positive finite number.
    #[error("frame interval must be a positive number of seconds, got {0:?}")]
    BadInterval(f64),
    /// The mesh has no faces.
    #[error("the mesh has no faces")]
    NoFaces,
    /// A model or analysis parameter is out of range.
    #[error("parameter `{name}`: {message}")]
    BadParameter {
        /// The parameter's name as the user knows it.
        name: &'static str,
        /// What is wrong with it.
        message: String,
    },
    /// A named input (a scenario field, a curve, a planform) is wrong.
    #[error("{field}: {message}")]
    Field {
        /// Dotted path or name of the input, e.g. `motion.pitch.c`.
        field: String,
        /// What is wrong and how to mend it.
        message: String,
    },
    /// A face mask does not match the mesh.
    #[error("face mask has {got_frames} frames x {got_faces} faces, the mesh {frames} x {faces}")]
    MaskShape {
        /// Frames in the mask.
        got_frames: usize,
        /// Faces in the mask.
        got_faces: usize,
        /// Frames in the mesh.
        frames: usize,
        /// Faces in the mesh.
        faces: usize,
    },
}

impl CoreError {
    /// Shorthand for [`CoreError::Field`].
    pub fn field(field: &str, message: impl Into<String>) -> Self {
        CoreError::Field {
            field: field.to_string(),
            message: message.into(),
        }
    }

    /// Shorthand for [`CoreError::BadParameter`].
    pub fn param(name: &'static str, message: impl Into<String>) -> Self {
        CoreError::BadParameter {
            name,
            message: message.into(),
        }
    }
}
