use thiserror::Error;

/// Errors of the bird: a scenario field that is wrong, or the core's refusal.
#[derive(Debug, Error)]
pub enum BirdError {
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

impl BirdError {
    pub(crate) fn field(field: &str, message: impl Into<String>) -> Self {
        BirdError::Field {
            field: field.to_string(),
            message: message.into(),
        }
    }
}
