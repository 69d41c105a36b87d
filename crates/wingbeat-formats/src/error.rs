use std::path::{Path, PathBuf};

use thiserror::Error;

/// An error reading or writing a file: which file, where in it, and what is
/// wrong.
#[derive(Debug, Error)]
pub enum FormatError {
    /// The file could not be opened, read or written.
    #[error("{path}: {}", io_words(error))]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error (in the message in words, so it is
        /// not also a cause).
        error: std::io::Error,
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
    pub(crate) fn io(path: &Path, error: std::io::Error) -> Self {
        FormatError::Io {
            path: path.to_path_buf(),
            error,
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

/// An operating-system error in words, without its number: "File exists
/// (os error 17)" reads "already exists".
pub fn io_words(e: &std::io::Error) -> String {
    use std::io::ErrorKind as K;
    let words = match e.kind() {
        K::NotFound => "no such file or directory",
        K::PermissionDenied => "permission denied",
        K::AlreadyExists => "already exists",
        K::IsADirectory => "is a directory, not a file",
        K::NotADirectory => "a part of the path is not a directory",
        K::DirectoryNotEmpty => "the directory is not empty",
        K::StorageFull => "the disk is full",
        K::ReadOnlyFilesystem => "the file system is read-only",
        K::QuotaExceeded => "the disk quota is used up",
        K::FileTooLarge => "the file is too large for the file system",
        K::InvalidFilename => "the name is not a valid file name",
        K::UnexpectedEof => "the file ends too soon",
        K::InvalidData => "the file is not valid text (UTF-8)",
        K::CrossesDevices => "it is on another file system",
        K::Interrupted => "interrupted",
        _ => "",
    };
    if !words.is_empty() {
        return words.to_string();
    }
    // The operating system's own message, without " (os error N)".
    let s = e.to_string();
    match s.find(" (os error ") {
        Some(i) => s[..i].to_string(),
        None => s,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn io_errors_read_as_words_and_are_not_their_own_cause() {
        let e = FormatError::io(
            Path::new("out"),
            std::io::Error::from_raw_os_error(17), // EEXIST
        );
        assert_eq!(e.to_string(), "out: already exists");
        assert!(std::error::Error::source(&e).is_none());
        let odd = std::io::Error::from_raw_os_error(71); // EPROTO: no kind of its own
        let text = io_words(&odd);
        assert!(!text.contains("os error") && !text.is_empty(), "{text}");
    }
}
