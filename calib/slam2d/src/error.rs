//! The crate's one error type.

/// Everything that can go wrong reading input or writing output.
#[derive(Debug, thiserror::Error)]
pub enum SlamError {
    /// A configuration value is wrong (`name` is the file or field).
    #[error("config {name}: {msg}")]
    Config {
        /// File or field.
        name: String,
        /// What is wrong.
        msg: String,
    },
    /// The input can't be used (no scans, a bad scan field, ...).
    #[error("input: {0}")]
    Input(String),
    /// The laser is not mounted level (roll/pitch in radians), so its scans are not planar.
    #[error("laser mount {frame} is tilted (roll {roll:.4} rad, pitch {pitch:.4} rad; limit {limit} rad): a 2D SLAM needs a level laser")]
    TiltedLaser {
        /// The laser frame.
        frame: String,
        /// Roll of the mount.
        roll: f64,
        /// Pitch of the mount.
        pitch: f64,
        /// The configured limit.
        limit: f64,
    },
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// A tape could not be read.
    #[error("tape {path}: {msg}")]
    Tape {
        /// The tape file.
        path: String,
        /// What failed.
        msg: String,
    },
}

impl SlamError {
    /// An I/O error on `path`.
    pub fn io(path: &std::path::Path, source: std::io::Error) -> Self {
        SlamError::Io {
            path: path.display().to_string(),
            source,
        }
    }
}
