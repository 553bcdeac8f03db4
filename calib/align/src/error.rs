//! The aligner's one error type.

/// Why an alignment could not be computed.
#[derive(Debug, thiserror::Error)]
pub enum AlignError {
    /// Too few poses of the two trajectories overlap in time.
    #[error("{what}: only {got} poses overlap in time, need at least {need}")]
    TooFewPoses {
        /// Which step or trajectory.
        what: &'static str,
        /// Poses available.
        got: usize,
        /// Poses needed.
        need: usize,
    },
    /// A pose or point holds NaN or infinity.
    #[error("{what}: non-finite value at index {index}")]
    NonFinite {
        /// Which input.
        what: &'static str,
        /// Index of the offending pose or point.
        index: usize,
    },
    /// The data cannot determine what was asked (collinear points, no motion...).
    #[error("{what}: {reason}")]
    Degenerate {
        /// Which step.
        what: &'static str,
        /// Why the data cannot determine it.
        reason: String,
    },
    /// A configuration value is out of its valid range.
    #[error("config field `{field}`: {reason}")]
    BadConfig {
        /// The TOML field name.
        field: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// A line of a points file could not be parsed.
    #[error("{file}:{line}: {reason}")]
    Parse {
        /// File (or `<string>`) the line came from.
        file: String,
        /// 1-based line number.
        line: usize,
        /// What is wrong with the line.
        reason: String,
    },
    /// The least-squares solver failed.
    #[error("refinement solver: {0}")]
    Solver(String),
}
