//! The truth a simulated tape carries (`calibd.ground_truth`), as the answer the pipeline should
//! give: each camera link's mount in the base_link that the laser SLAM defines, and the clock
//! offset between the robot and camera trajectories.

use std::path::Path;

use calib_geom::{normalize_angle, rpy_of, Pose3, StampedPose, Trajectory};
use calib_sim::{FramePose, GroundTruth};
use calib_tape::topics::frame;
use calib_tape::{Tape, GROUND_TRUTH_METADATA};
use serde::{Deserialize, Serialize};

use crate::rig::planar;
use crate::{CameraTrack, PipelineError, Progress, Result, VslamPass};

/// Estimate minus truth; `None` where the estimate is refused.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TruthError {
    /// x, y, z, metres.
    pub xyz_m: [Option<f64>; 3],
    /// roll, pitch, yaw, degrees.
    pub rpy_deg: [Option<f64>; 3],
    /// Time offset, seconds.
    pub time_offset_s: Option<f64>,
}

/// The expected answers of a simulated drive.
pub struct Truth(GroundTruth);

impl Truth {
    /// The tape's truth, when it carries one.
    pub fn read(tape: &Tape) -> Option<Truth> {
        GroundTruth::from_metadata(tape.metadata(GROUND_TRUTH_METADATA)?)
            .ok()
            .map(Truth)
    }

    /// The true mount of `<cam>_link` in the base_link of the robot trajectory. The laser SLAM
    /// moves the laser and maps it to base_link by the nominal (`/tf_static`) laser mount, so
    /// its base_link is `true laser · nominal⁻¹` (in the plane); exact when the nominal laser
    /// mount is the true one.
    pub fn mount(&self, cam: &str) -> Option<Pose3> {
        let link = self.0.mount(&frame::camera_link(cam))?;
        let laser = |m: &std::collections::BTreeMap<String, FramePose>| {
            m.get(frame::LASER).map(|p| planar(&p.pose()))
        };
        Some(match (laser(&self.0.nominal), laser(&self.0.mounts)) {
            (Some(nominal), Some(truth)) => nominal * truth.inverse() * link,
            _ => link,
        })
    }

    /// Robot clock minus camera clock: the robot trajectory is stamped by the laser's clock.
    pub fn time_offset(&self, cam: &str) -> Option<f64> {
        let c = &self.0.clocks;
        Some(c.get("laser").map_or(0.0, |l| l.offset) - c.get(cam)?.offset)
    }

    /// The error of an estimate of camera `cam`.
    pub fn error(
        &self,
        cam: &str,
        xyz_m: [Option<f64>; 3],
        rpy_deg: [Option<f64>; 3],
        time_offset_s: Option<f64>,
    ) -> Option<TruthError> {
        let m = self.mount(cam)?;
        let t = m.translation.vector;
        let r = rpy_of(&m);
        Some(TruthError {
            xyz_m: std::array::from_fn(|i| xyz_m[i].map(|v| v - t[i])),
            rpy_deg: std::array::from_fn(|i| {
                rpy_deg[i].map(|v| normalize_angle(v.to_radians() - r[i]).to_degrees())
            }),
            time_offset_s: time_offset_s.zip(self.time_offset(cam)).map(|(e, t)| e - t),
        })
    }
}

/// A camera pass for measuring pass 2 alone, never for calibrating: the true trajectory of the
/// color optical frame (`/ground_truth/<cam>/pose`) relative to its first pose, re-stamped by
/// the camera's clock — what a perfect visual SLAM would give. Use with `calibrate_with`.
pub fn reference_camera(
    tape: &Path,
    name: &str,
    _: &VslamPass,
    _: &dyn Progress,
) -> Result<CameraTrack> {
    let t = Tape::open(tape).map_err(|e| PipelineError::tape(tape, e))?;
    let offset = Truth::read(&t)
        .and_then(|truth| truth.0.clocks.get(name).map(|c| c.offset))
        .ok_or_else(|| PipelineError::tape(tape, format!("no ground truth for {name}")))?;
    let poses =
        calib_tape::trajectory::read_trajectory(&t, &calib_tape::topics::gt_camera_pose(name))
            .map_err(|e| PipelineError::tape(tape, e))?;
    let first = poses
        .poses()
        .first()
        .ok_or_else(|| PipelineError::tape(tape, format!("no reference poses of {name}")))?
        .pose
        .inverse();
    let frames = Trajectory::from_unordered(
        poses
            .poses()
            .iter()
            .map(|p| StampedPose {
                t: p.t + offset,
                pose: first * p.pose,
            })
            .collect(),
    );
    Ok(CameraTrack {
        keyframes: frames.clone(),
        frames,
        summary: serde_json::Value::Null,
        run: None,
    })
}
