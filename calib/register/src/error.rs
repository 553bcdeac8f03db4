//! The crate's one error type.

use std::path::PathBuf;

/// Everything that can go wrong while loading a calibration or registering a frame.
#[derive(Debug, thiserror::Error)]
pub enum RegisterError {
    /// A file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// A calibration file is malformed or lacks a field.
    #[error("{file}: field `{field}`: {msg}")]
    Field {
        /// The file (or a description of the source when not a file).
        file: String,
        /// The field (or `line N` for syntax errors).
        field: String,
        /// What is wrong.
        msg: String,
    },
    /// A camera model parameter is zero, negative, NaN or infinite.
    #[error("{camera} camera: {param} = {value} is invalid ({why})")]
    BadIntrinsics {
        /// Which camera (`depth` or `color`).
        camera: &'static str,
        /// The parameter name (`fx`, `k1`, `width`...).
        param: &'static str,
        /// Its value.
        value: f64,
        /// Why it is rejected.
        why: &'static str,
    },
    /// An image does not have the size the model expects.
    #[error("{what}: size {got_w}x{got_h} does not match the expected {want_w}x{want_h}")]
    SizeMismatch {
        /// Which image.
        what: String,
        /// Its width.
        got_w: u32,
        /// Its height.
        got_h: u32,
        /// The expected width.
        want_w: u32,
        /// The expected height.
        want_h: u32,
    },
    /// A depth image has an encoding other than 16UC1 / 32FC1 (or a buffer of the wrong length).
    #[error(
        "{what}: unsupported depth encoding {encoding} (expected 16UC1 in mm or 32FC1 in metres)"
    )]
    BadEncoding {
        /// Which image.
        what: String,
        /// The encoding found.
        encoding: String,
    },
    /// An image could not be decoded or encoded.
    #[error("{path}: {source}")]
    Image {
        /// The file.
        path: PathBuf,
        /// The decoder's error.
        source: image::ImageError,
    },
}

/// Shorthand for this crate's results.
pub type Result<T> = std::result::Result<T, RegisterError>;

impl RegisterError {
    /// A [`RegisterError::Field`] from displayable parts.
    pub(crate) fn field(
        file: impl Into<String>,
        field: impl Into<String>,
        msg: impl Into<String>,
    ) -> Self {
        RegisterError::Field {
            file: file.into(),
            field: field.into(),
            msg: msg.into(),
        }
    }
}
