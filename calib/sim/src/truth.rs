//! The ground truth a simulated tape carries apart from what a real tape holds: every sensor's
//! true mount, clock and intrinsics (metadata `calibd.ground_truth`, JSON under key `json`), and
//! the nominal mounts written to `/tf_static` (the truth perturbed like a rough hand measurement).

use crate::noise::{gauss_clipped, rng_for};
use crate::scenario::ClockConfig;
use calib_geom::camera::Intrinsics;
use calib_geom::{pose_from_xyz_rpy, rpy_of, Pose3};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Key of the JSON text in the `calibd.ground_truth` metadata record.
pub const GROUND_TRUTH_KEY: &str = "json";

/// A frame's pose in its parent: metres and radians (ROS roll, pitch, yaw).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FramePose {
    /// x, metres.
    pub x: f64,
    /// y, metres.
    pub y: f64,
    /// z, metres.
    pub z: f64,
    /// Roll, radians.
    pub roll: f64,
    /// Pitch, radians.
    pub pitch: f64,
    /// Yaw, radians.
    pub yaw: f64,
}

impl FramePose {
    /// From a rigid transform.
    pub fn from_pose(p: &Pose3) -> Self {
        let t = p.translation.vector;
        let [roll, pitch, yaw] = rpy_of(p);
        Self {
            x: t.x,
            y: t.y,
            z: t.z,
            roll,
            pitch,
            yaw,
        }
    }

    /// As a rigid transform.
    pub fn pose(&self) -> Pose3 {
        pose_from_xyz_rpy([self.x, self.y, self.z], [self.roll, self.pitch, self.yaw])
    }
}

/// The true wheel geometry behind the odometry.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WheelTruth {
    /// True left wheel radius, metres.
    pub left_radius: f64,
    /// True right wheel radius, metres.
    pub right_radius: f64,
    /// True wheelbase, metres.
    pub wheelbase: f64,
    /// The radius the odometry assumes.
    pub nominal_radius: f64,
    /// The wheelbase the odometry assumes.
    pub nominal_wheelbase: f64,
    /// Slip std (relative) and correlation time (s).
    pub slip_std: f64,
    /// Slip correlation time, seconds.
    pub slip_time: f64,
}

/// Everything true about a simulated drive.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GroundTruth {
    /// Scenario name.
    pub scenario: String,
    /// Seed of the drive.
    pub seed: u64,
    /// Unix time of the drive's start, nanoseconds (true time 0).
    pub epoch_ns: u64,
    /// Drive length, seconds.
    pub duration: f64,
    /// True pose of every sensor frame relative to `base_link` (laser, `<cam>_link`, optical frames).
    pub mounts: BTreeMap<String, FramePose>,
    /// The nominal poses written to `/tf_static`, relative to `base_link`.
    pub nominal: BTreeMap<String, FramePose>,
    /// Every sensor clock (`odom`, `laser`, camera names): offset, latency, jitter, drops.
    pub clocks: BTreeMap<String, ClockConfig>,
    /// True intrinsics of every imager, keyed `<cam>/color` and `<cam>/depth`.
    pub intrinsics: BTreeMap<String, Intrinsics>,
    /// True wheel geometry.
    pub wheels: WheelTruth,
}

impl GroundTruth {
    /// The metadata record's key-value form.
    pub fn to_metadata(&self) -> BTreeMap<String, String> {
        BTreeMap::from([(
            GROUND_TRUTH_KEY.to_string(),
            serde_json::to_string_pretty(self).expect("ground truth serializes"),
        )])
    }

    /// Parses the metadata record's key-value form.
    pub fn from_metadata(m: &BTreeMap<String, String>) -> Result<Self, String> {
        let text = m
            .get(GROUND_TRUTH_KEY)
            .ok_or_else(|| format!("no key {GROUND_TRUTH_KEY:?}"))?;
        serde_json::from_str(text).map_err(|e| format!("{GROUND_TRUTH_KEY}: {e}"))
    }

    /// The true pose of `frame` relative to base_link.
    pub fn mount(&self, frame: &str) -> Option<Pose3> {
        self.mounts.get(frame).map(FramePose::pose)
    }
}

/// The nominal version of a true mount: each axis perturbed by a clipped seeded normal draw
/// (std `translation_std` metres, `rotation_std_deg` degrees); exactly the truth when both are 0.
pub fn nominal_mount(
    truth: &Pose3,
    translation_std: f64,
    rotation_std_deg: f64,
    seed: u64,
    frame: &str,
) -> Pose3 {
    if translation_std == 0.0 && rotation_std_deg == 0.0 {
        return *truth;
    }
    let mut rng = rng_for(seed, &format!("nominal.{frame}"), 0);
    let mut d = [0.0; 6];
    for (k, v) in d.iter_mut().enumerate() {
        let std = if k < 3 {
            translation_std
        } else {
            rotation_std_deg.to_radians()
        };
        *v = gauss_clipped(&mut rng, std, 2.5);
    }
    // Translation error along the parent's axes, rotation error about the child's.
    pose_from_xyz_rpy([d[0], d[1], d[2]], [0.0; 3])
        * truth
        * pose_from_xyz_rpy([0.0; 3], [d[3], d[4], d[5]])
}
