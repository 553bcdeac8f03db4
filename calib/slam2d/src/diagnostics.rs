//! Per-update diagnostics, written as `diagnostics.json`.

use crate::InputReport;
use serde::Serialize;

/// One filter update.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UpdateDiag {
    /// Update number (0 is the first scan).
    pub update: usize,
    /// Index of the scan among the kept scans.
    pub scan: usize,
    /// Scan stamp, seconds.
    pub stamp: f64,
    /// Effective number of particles before resampling.
    pub neff: f64,
    /// Whether the particles were resampled.
    pub resampled: bool,
    /// Mean match score over the particles.
    pub mean_score: f64,
    /// Best match score.
    pub best_score: f64,
    /// Beams used for matching.
    pub beams: usize,
    /// Mean number of beams that found a wall at the particles' new poses.
    pub mean_matched: f64,
    /// Best particle's pose after the update `[x, y, θ]`.
    pub best_pose: [f64; 3],
}

/// The whole run.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Diagnostics {
    /// What input sanitation found.
    pub input: InputReport,
    /// Bytes held by all particles' maps at the end (distinct tiles).
    pub map_bytes: usize,
    /// Every update.
    pub updates: Vec<UpdateDiag>,
}

impl Diagnostics {
    /// Number of resampling events.
    pub fn resamplings(&self) -> usize {
        self.updates.iter().filter(|u| u.resampled).count()
    }
}
