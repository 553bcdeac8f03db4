//! Pass 1 for one camera: the visual SLAM over its color and depth on the tape.

use std::path::Path;

use calib_geom::Trajectory;
use calib_vslam::{run_tape, write_run, CameraRun, TrackState};
use serde_json::json;

use crate::{PipelineError, Progress, Result, VslamPass};

/// One camera's trajectories of the color optical frame (relative to its first keyframe,
/// stamped by the camera's clock).
#[derive(Debug, Clone)]
pub struct CameraTrack {
    /// Keyframe poses.
    pub keyframes: Trajectory,
    /// Every tracked frame's pose.
    pub frames: Trajectory,
    /// The camera pass's own summary (frames read and fed, lost, keyframes, loops).
    pub summary: serde_json::Value,
    /// The visual SLAM's full run, when the trajectories came from it.
    pub run: Option<CameraRun>,
}

/// Runs the visual SLAM over camera `name` of the tape, reporting progress as `vslam <name>`.
pub fn run_camera(
    tape: &Path,
    name: &str,
    cfg: &VslamPass,
    progress: &dyn Progress,
) -> Result<CameraTrack> {
    let task = format!("vslam {name}");
    let mut opts = cfg.tape.clone();
    opts.camera = name.to_string();
    let mut started = false;
    let mut report = |done: usize, total: usize| {
        if !started {
            progress.start(&task, total as u64);
            started = true;
        }
        if done.is_multiple_of(10) {
            progress.update(&task, done as u64);
        }
    };
    let run = run_tape(tape, &opts, cfg.slam.clone(), &mut report).map_err(|source| {
        progress.finish(&task, "failed");
        PipelineError::Vslam {
            camera: name.to_string(),
            source: Box::new(source),
        }
    })?;
    let lost = run
        .tracking
        .frames
        .iter()
        .filter(|f| f.state == TrackState::Lost)
        .count();
    let summary = json!({
        "frames_read": run.frames_read,
        "frames_fed": run.frames_fed,
        "unpaired": run.unpaired,
        "frames_tracked": run.frames.len(),
        "frames_lost": lost,
        "keyframes": run.tracking.keyframes,
        "map_points": run.tracking.map_points,
        "loop_closures": run.tracking.loop_closures.len(),
        "image": [run.width, run.height],
    });
    progress.finish(
        &task,
        &format!(
            "{} of {} frames tracked, {} keyframes",
            run.frames.len(),
            run.frames_fed,
            run.tracking.keyframes
        ),
    );
    Ok(CameraTrack {
        keyframes: run.keyframes.clone(),
        frames: run.frames.clone(),
        summary,
        run: Some(run),
    })
}

impl CameraTrack {
    /// Writes the pass's files into `dir`: the SLAM's keyframes.tum, frames.tum and
    /// tracking.json, or the two trajectories when they came from elsewhere.
    pub fn write(&self, dir: &Path) -> Result<()> {
        if let Some(run) = &self.run {
            return write_run(dir, run).map_err(|source| PipelineError::Vslam {
                camera: run.camera.clone(),
                source: Box::new(source),
            });
        }
        std::fs::create_dir_all(dir).map_err(|e| PipelineError::io(dir, e))?;
        for (file, traj) in [
            ("keyframes.tum", &self.keyframes),
            ("frames.tum", &self.frames),
        ] {
            let p = dir.join(file);
            calib_geom::write_tum(&p, traj).map_err(|e| PipelineError::tape(&p, e))?;
        }
        Ok(())
    }
}
