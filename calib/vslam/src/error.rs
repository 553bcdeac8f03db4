//! The crate's one error type.

use std::path::PathBuf;

/// Everything that can go wrong in calib-vslam.
#[derive(Debug, thiserror::Error)]
pub enum VslamError {
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// An image file could not be decoded or has the wrong layout.
    #[error("{path}: {msg}")]
    Image {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        msg: String,
    },
    /// A text file (poses, intrinsics) has a malformed field.
    #[error("{path}: line {line}: {msg}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        msg: String,
    },
    /// A frame handed to the SLAM is inconsistent (sizes, intrinsics, encoding).
    #[error("frame {index}: {msg}")]
    BadFrame {
        /// Index of the frame in the input sequence.
        index: usize,
        /// What is wrong.
        msg: String,
    },
    /// A configuration value is out of range.
    #[error("config: {0}")]
    Config(String),
    /// OpenCV reported an error.
    #[error("opencv: {0}")]
    OpenCv(#[from] opencv::Error),
    /// Writing JSON output failed.
    #[error("{path}: {source}")]
    Json {
        /// The file.
        path: PathBuf,
        /// The serialization error.
        #[source]
        source: serde_json::Error,
    },
    /// Writing a TUM file failed.
    #[error(transparent)]
    Geom(#[from] calib_geom::GeomError),
    /// A tape could not be read.
    #[error(transparent)]
    Tape(#[from] calib_tape::TapeError),
    /// A depth-to-color model or registration was refused.
    #[error(transparent)]
    Register(#[from] calib_register::RegisterError),
    /// A tape topic is missing or one of its messages has a bad field.
    #[error("{topic}: {msg}")]
    Topic {
        /// The topic (or `/tf_static` frame chain) concerned.
        topic: String,
        /// What is missing or wrong, naming the field.
        msg: String,
    },
}

/// Result alias of the crate.
pub type Result<T> = std::result::Result<T, VslamError>;
