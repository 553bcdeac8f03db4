//! calib-pipeline: the pass pipeline. [`calibrate`] runs the method on a drive tape — pass 1,
//! the laser SLAM (calib-slam2d) and one visual SLAM per camera (calib-vslam), in parallel;
//! pass 2, the aligner (calib-align) per camera with the robot trajectory densified at the
//! camera stamps and the floor from the depth images — and gives each camera link's mount on
//! base_link, with its spread and verdict, compared with the truth on simulated tapes.

mod calibrate;
pub mod camera;
mod config;
mod error;
pub mod extrinsics;
pub mod floor;
pub mod output;
pub mod pass2;
mod progress;
pub mod rig;
pub mod robot;
pub mod truth;

pub use calibrate::{
    calibrate, calibrate_with, Calibration, CameraPass, CameraReport, Report, ThesisLink, Timings,
};
pub use camera::CameraTrack;
pub use config::{CalibrateConfig, CameraConfig, CameraTrajectory, FloorPass, VslamPass};
pub use error::{PipelineError, Result};
pub use extrinsics::{CameraExtrinsics, Extrinsics, Spread};
pub use progress::{Progress, Silent};
