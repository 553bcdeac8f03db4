//! Output files: keyframes.tum and frames.tum (color optical frame relative to the first
//! keyframe) and tracking.json (per-frame state, counts, loop closures).

use crate::slam::{FrameRecord, Slam};
use crate::{Result, VslamError};
use calib_geom::{write_tum, StampedPose, Trajectory};
use std::path::Path;

/// A loop closure as reported in tracking.json.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct LoopRecord {
    /// The keyframe that closed the loop.
    pub keyframe: usize,
    /// The earlier keyframe it was matched to.
    pub matched: usize,
    /// Inlier correspondences of the verification.
    pub inliers: usize,
}

#[derive(serde::Serialize)]
struct TrackingJson<'a> {
    frames: &'a [FrameRecord],
    keyframes: usize,
    map_points: usize,
    loop_closures: &'a [LoopRecord],
}

fn trajectory(poses: Vec<(usize, f64, calib_geom::Pose3)>) -> Trajectory {
    Trajectory::from_unordered(
        poses
            .into_iter()
            .map(|(_, t, pose)| StampedPose { t, pose })
            .collect(),
    )
}

/// Keyframe trajectory (after loop closure): the camera trajectory the aligner uses.
pub fn keyframe_trajectory(slam: &Slam) -> Trajectory {
    trajectory(slam.keyframe_poses())
}

/// Trajectory of every tracked frame.
pub fn frame_trajectory(slam: &Slam) -> Trajectory {
    trajectory(slam.frame_poses())
}

/// Writes keyframes.tum, frames.tum and tracking.json into `dir` (created if missing).
pub fn write_outputs(slam: &Slam, dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|source| VslamError::Io {
        path: dir.into(),
        source,
    })?;
    write_tum(&dir.join("keyframes.tum"), &keyframe_trajectory(slam))?;
    write_tum(&dir.join("frames.tum"), &frame_trajectory(slam))?;
    let json = TrackingJson {
        frames: slam.records(),
        keyframes: slam.map().good_keyframes().count(),
        map_points: slam.map().n_good_points(),
        loop_closures: slam.loop_closures(),
    };
    let path = dir.join("tracking.json");
    let text = serde_json::to_string_pretty(&json).map_err(|source| VslamError::Json {
        path: path.clone(),
        source,
    })?;
    std::fs::write(&path, text).map_err(|source| VslamError::Io { path, source })
}
