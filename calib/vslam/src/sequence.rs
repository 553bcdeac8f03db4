//! Running the SLAM over a sequence, with frame subsampling, and reading its configuration.

use crate::frame::RgbdFrame;
use crate::slam::{Slam, SlamConfig};
use crate::{Result, VslamError};

/// Which frames of a sequence are fed to the SLAM.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct Subsample {
    /// Keep every n-th frame (default 1: all).
    pub every: usize,
    /// Stop after this many input frames (default: no limit).
    pub max_frames: Option<usize>,
}

impl Default for Subsample {
    fn default() -> Self {
        Subsample {
            every: 1,
            max_frames: None,
        }
    }
}

/// Runs a fresh SLAM over `frames` (each read lazily), keeping every `sub.every`-th.
pub fn run(
    frames: impl Iterator<Item = Result<RgbdFrame>>,
    cfg: SlamConfig,
    sub: Subsample,
) -> Result<Slam> {
    if sub.every == 0 {
        return Err(VslamError::Config(
            "subsample.every must be at least 1".into(),
        ));
    }
    let mut slam = Slam::new(cfg);
    let limit = sub.max_frames.unwrap_or(usize::MAX);
    for f in frames.take(limit).step_by(sub.every) {
        slam.track(&f?)?;
    }
    Ok(slam)
}

impl SlamConfig {
    /// Parses a TOML configuration; absent keys keep their defaults. `name` names the source in errors.
    pub fn from_toml(text: &str, name: &str) -> Result<SlamConfig> {
        toml::from_str(text).map_err(|e| VslamError::Config(format!("{name}: {e}")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn toml_overrides_only_given_keys_and_names_bad_fields() {
        let cfg = SlamConfig::from_toml(
            "[frame.orb]\nn_features = 1500\n[mapping]\nlocal_ba = false\n",
            "x.toml",
        )
        .unwrap();
        assert_eq!(cfg.frame.orb.n_features, 1500);
        assert_eq!(cfg.frame.orb.n_levels, 8);
        assert!(!cfg.mapping.local_ba);
        assert_eq!(cfg.tracking.min_inliers, 30);
        let e = SlamConfig::from_toml("[frame.orb]\nn_features = \"many\"\n", "bad.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("bad.toml") && e.contains("n_features"), "{e}");
    }

    #[test]
    fn zero_step_is_a_config_error() {
        let e = run(
            std::iter::empty(),
            SlamConfig::default(),
            Subsample {
                every: 0,
                max_frames: None,
            },
        )
        .unwrap_err();
        assert!(e.to_string().contains("every"));
    }
}
