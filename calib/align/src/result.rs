//! The aligner's output: one serde struct per camera.

use calib_geom::{rpy_of, Pose3};
use serde::{Deserialize, Serialize};

use crate::handeye_planar::PlanarHandEye;
use crate::observability::{DriveQuality, Refusal};
use crate::pso::PsoResult;

/// Where the mount's z came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum HeightSource {
    /// The floor plane seen in depth.
    Floor,
    /// The configured, hand-measured value.
    Config,
}

/// How far the result can be trusted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    /// Every check passed and the spread is within the accuracy bar.
    Ok,
    /// A number was computed but a check failed; `reason` says which.
    Weak,
    /// The drive cannot determine the mount; `reason` says why.
    Refused,
}

/// Standard deviations of the reported parameters; `None` where not determined.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct StdDev {
    /// x, y, z, metres.
    pub xyz_m: [Option<f64>; 3],
    /// roll, pitch, yaw, degrees.
    pub rpy_deg: [Option<f64>; 3],
    /// Time offset, seconds.
    pub time_offset_s: Option<f64>,
    /// Scale factor.
    pub scale: Option<f64>,
}

/// The thesis's own answer (plane, initial yaw, swarm, configured height), for comparison.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ThesisResult {
    /// Mount translation, metres.
    pub xyz_m: [f64; 3],
    /// Mount roll, pitch, yaw (ROS), degrees.
    pub rpy_deg: [f64; 3],
    /// Mount rotation as a quaternion (x, y, z, w).
    pub quaternion_xyzw: [f64; 4],
    /// Step 4's yaw of the level frame, degrees.
    pub initial_yaw_deg: f64,
    /// RMS distance of the camera positions from their plane, metres.
    pub plane_rms_m: f64,
    /// The swarm's result and convergence history (cost per iteration, metres summed).
    pub pso: PsoResult,
}

/// Post-fit residuals of the refinement.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Residuals {
    /// RMS translation residual per motion pair, metres.
    pub translation_m: f64,
    /// RMS rotation residual per motion pair, degrees.
    pub rotation_deg: f64,
    /// Fraction of residual blocks at full Huber weight.
    pub inlier_fraction: f64,
}

/// Where one camera sits on the robot: the camera body frame (x forward, y left, z up) in
/// base_link. A parameter the drive cannot determine is `None`, listed in `refused`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CameraMount {
    /// x, y, z, metres.
    pub xyz_m: [Option<f64>; 3],
    /// roll, pitch, yaw (ROS fixed-axis XYZ), degrees.
    pub rpy_deg: [Option<f64>; 3],
    /// The rotation as a quaternion (x, y, z, w), when all three angles are determined.
    pub quaternion_xyzw: Option<[f64; 4]>,
    /// Standard deviations.
    pub stddev: StdDev,
    /// Robot clock minus camera clock, seconds.
    pub time_offset_s: Option<f64>,
    /// Factor turning the camera trajectory's translations into metres.
    pub scale: Option<f64>,
    /// The scale is further from 1 than the configured tolerance.
    pub scale_flagged: bool,
    /// Where z came from.
    pub height_source: HeightSource,
    /// Ok, weak or refused.
    pub verdict: Verdict,
    /// Why weak or refused; empty when ok.
    pub reason: String,
    /// Parameters the drive cannot determine, with the reason.
    pub refused: Vec<Refusal>,
    /// The thesis path's answer, when the drive allowed it.
    pub thesis: Option<ThesisResult>,
    /// The closed-form planar hand-eye answer, when enabled.
    pub closed_form: Option<PlanarHandEye>,
    /// Post-fit residuals of the refinement, when it ran.
    pub residuals: Option<Residuals>,
    /// The drive's measured quality.
    pub drive: DriveQuality,
}

/// Translation, ROS roll/pitch/yaw in degrees, and quaternion (x, y, z, w) of a pose.
pub fn pose_numbers(p: &Pose3) -> ([f64; 3], [f64; 3], [f64; 4]) {
    let t = p.translation.vector;
    let q = p.rotation.coords;
    let q = if q[3] < 0.0 { -q } else { q };
    (
        t.into(),
        rpy_of(p).map(f64::to_degrees),
        [q[0], q[1], q[2], q[3]],
    )
}

impl CameraMount {
    /// The parameter names refused, for tests and messages.
    pub fn refused_names(&self) -> Vec<&str> {
        self.refused.iter().map(|r| r.parameter.as_str()).collect()
    }

    /// The mount as a pose, when every parameter is determined.
    pub fn pose(&self) -> Option<Pose3> {
        let [x, y, z] = self.xyz_m;
        let [r, p, w] = self.rpy_deg;
        Some(calib_geom::pose_from_xyz_rpy(
            [x?, y?, z?],
            [r?.to_radians(), p?.to_radians(), w?.to_radians()],
        ))
    }
}
