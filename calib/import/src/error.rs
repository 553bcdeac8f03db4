use std::path::PathBuf;

/// Errors of the importers; each names the file and, for text logs, the line and field.
#[derive(Debug, thiserror::Error)]
pub enum ImportError {
    /// A file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// A line of a text log is malformed.
    #[error("{path}:{line}: {reason}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong, naming the field.
        reason: String,
    },
    /// An image could not be decoded or has the wrong format.
    #[error("{path}: {reason}")]
    Image {
        /// The image file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// The source holds nothing to import, or lacks a required part.
    #[error("{path}: {reason}")]
    Source {
        /// The source file or folder.
        path: PathBuf,
        /// What is missing.
        reason: String,
    },
    /// Writing the tape failed.
    #[error(transparent)]
    Tape(#[from] calib_tape::TapeError),
}
