use std::path::PathBuf;

/// Errors of the geometry crate.
#[derive(Debug, thiserror::Error)]
pub enum GeomError {
    /// A TUM trajectory line could not be parsed.
    #[error("{file}:{line}: {reason}")]
    TumParse {
        /// File (or `<string>`) the line came from.
        file: String,
        /// 1-based line number.
        line: usize,
        /// What is wrong with the line.
        reason: String,
    },
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// Stamps of a trajectory are not strictly increasing.
    #[error("trajectory stamps not increasing at index {index}: {prev} then {next}")]
    Unordered {
        /// Index of the offending pose.
        index: usize,
        /// Previous stamp.
        prev: f64,
        /// Offending stamp.
        next: f64,
    },
    /// A camera model parameter is zero, negative, NaN or infinite.
    #[error("{param} = {value} is invalid ({why})")]
    BadIntrinsics {
        /// The parameter name (`fx`, `k1`, `width`...).
        param: &'static str,
        /// Its value.
        value: f64,
        /// Why it is rejected.
        why: &'static str,
    },
}
