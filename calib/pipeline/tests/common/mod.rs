//! Simulated drives for the pipeline's tests and the reference camera pass that measures
//! pass 2 alone.

use std::path::{Path, PathBuf};

use calib_geom::{StampedPose, Trajectory};
use calib_pipeline::{CameraTrack, PipelineError, Progress, Result, VslamPass};
use calib_sim::{simulate, GroundTruth, Scenario, SimOptions};
use calib_tape::{topics, Tape, GROUND_TRUTH_METADATA};

/// Simulates `scenario` (TOML text) with `seed` into the test's scratch folder, once.
pub fn drive(test: &str, scenario: &str, seed: u64, color_scale: f64) -> PathBuf {
    let path = calib_testdata::scratch(test).join("drive.mcap");
    let sc = Scenario::from_toml(scenario, test).expect("scenario");
    let opts = SimOptions {
        seed,
        color_scale: Some(color_scale),
        ..SimOptions::default()
    };
    simulate(&sc, &opts, &path, &mut |_| {}).expect("simulate");
    path
}

/// A camera pass that gives the true camera trajectory (`/ground_truth/<cam>/pose`, re-stamped
/// by the camera's clock): what pass 2 does with a perfect visual SLAM.
#[allow(dead_code)]
pub fn reference_camera(
    tape: &Path,
    name: &str,
    _: &VslamPass,
    _: &dyn Progress,
) -> Result<CameraTrack> {
    let t = Tape::open(tape).map_err(|e| PipelineError::tape(tape, e))?;
    let truth = GroundTruth::from_metadata(t.metadata(GROUND_TRUTH_METADATA).expect("truth"))
        .expect("truth record");
    let offset = truth.clocks[name].offset;
    let poses = calib_tape::trajectory::read_trajectory(&t, &topics::gt_camera_pose(name))
        .map_err(|e| PipelineError::tape(tape, e))?;
    let first = poses.poses()[0].pose.inverse();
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
