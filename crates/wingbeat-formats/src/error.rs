use std::path::{Path, PathBuf};

use thiserror::Error;

/// An error reading or writing a file: which file, where in it, and what is
/// wrong.
#[derive(Debug, Error)]
pub enum FormatError {
    /// The file could not be opened, read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The file's content is wrong at a line.
    #[error("{path}:{line}: {message}")]
    Syntax {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// The file is wrong as a whole (e.g. its topology differs from the first frame's).
    #[error("{path}: {message}")]
    Content {
        /// The file (or directory, or pattern).
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The core refused the data.
    #[error("{path}: {source}")]
    Core {
        /// The file or sequence.
        path: PathBuf,
        /// The core's error.
        source: wingbeat_core::CoreError,
    },
}

impl FormatError {
    pub(crate) fn io(path: &Path, source: std::io::Error) -> Self {
        FormatError::Io {
            path: path.to_path_buf(),
            source,
        }
    }
    pub(crate) fn syntax(path: &Path, line: usize, message: impl Into<String>) -> Self {
        FormatError::Syntax {
            path: path.to_path_buf(),
            line,
            message: message.into(),
        }
    }
    pub(crate) fn content(path: &Path, message: impl Into<String>) -> Self {
        FormatError::Content {
            path: path.to_path_buf(),
            message: message.into(),
        }
    }
    pub(crate) fn core(path: &Path, source: wingbeat_core::CoreError) -> Self {
        FormatError::Core {
            path: path.to_path_buf(),
            source,
        }
    }
}
