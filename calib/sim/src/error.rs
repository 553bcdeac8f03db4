use std::path::PathBuf;

/// Everything that can go wrong while loading a scenario or simulating a drive.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// A scenario file could not be read.
    #[error("cannot read scenario {path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A scenario is not valid TOML or has a wrong or unknown field.
    #[error("scenario {origin}: {source}")]
    Toml {
        /// The file or built-in name.
        origin: String,
        /// The parser's message (names the field and line).
        source: toml::de::Error,
    },
    /// No built-in scenario has this name.
    #[error("no built-in scenario {0:?} (built-ins: {names})", names = crate::scenario::BUILTIN_NAMES.join(", "))]
    UnknownScenario(String),
    /// A scenario field has a value the simulator cannot use.
    #[error("scenario field {field}: {reason}")]
    Invalid {
        /// The field, as a TOML path.
        field: String,
        /// Why the value is refused.
        reason: String,
    },
    /// A texture image could not be read or decoded.
    #[error("texture {path}: {reason}")]
    Texture {
        /// The image file.
        path: PathBuf,
        /// Why it failed.
        reason: String,
    },
    /// A JPEG frame could not be encoded.
    #[error("JPEG encoding of {topic}: {reason}")]
    Jpeg {
        /// The image topic.
        topic: String,
        /// The encoder's message.
        reason: String,
    },
    /// The tape could not be written.
    #[error("tape: {0}")]
    Tape(#[from] calib_tape::TapeError),
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, SimError>;

/// An [`SimError::Invalid`] for `field`.
pub(crate) fn invalid(field: impl Into<String>, reason: impl Into<String>) -> SimError {
    SimError::Invalid {
        field: field.into(),
        reason: reason.into(),
    }
}
