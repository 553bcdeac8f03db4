//! The run's files: `extrinsics.json`, `extrinsics.yaml`, `extrinsics.urdf.xacro`,
//! `report.json`, and pass 1's outputs in `slam2d/` and `vslam/<cam>/`.

use std::path::Path;

use crate::{Calibration, PipelineError, Result};

impl Calibration {
    /// Writes every file of the run into `dir` (created if needed).
    pub fn write(&self, dir: &Path) -> Result<()> {
        std::fs::create_dir_all(dir).map_err(|e| PipelineError::io(dir, e))?;
        let write = |name: &str, text: String| {
            let p = dir.join(name);
            std::fs::write(&p, text).map_err(|e| PipelineError::io(&p, e))
        };
        write("extrinsics.json", self.extrinsics.to_json())?;
        write("extrinsics.yaml", self.extrinsics.to_yaml())?;
        write("extrinsics.urdf.xacro", self.extrinsics.to_urdf())?;
        write(
            "report.json",
            serde_json::to_string_pretty(&self.report).expect("report serialises"),
        )?;
        calib_slam2d::output::write_dir(&dir.join("slam2d"), &self.robot.result)?;
        for (name, track) in &self.cameras {
            track.write(&dir.join("vslam").join(name))?;
        }
        Ok(())
    }
}
