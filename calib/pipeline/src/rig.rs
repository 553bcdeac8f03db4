//! What the tape says about the rig: the static transforms of `/tf_static` (nominal mounts and
//! each device's link → optical frames) and the cameras it recorded.

use calib_geom::{Pose2, Pose3};
use calib_tape::msg::{TFMessage, TransformStamped};
use calib_tape::topics::{self, frame};
use calib_tape::Tape;

use crate::{PipelineError, Result};

/// The static transforms of a tape.
#[derive(Debug, Clone, Default)]
pub struct StaticFrames {
    transforms: Vec<TransformStamped>,
}

impl StaticFrames {
    /// Every transform on `/tf_static` (a later one for the same child wins).
    pub fn read(tape: &Tape) -> Result<Self> {
        let msgs: Vec<(u64, TFMessage)> = tape
            .read(topics::TF_STATIC)
            .map_err(|e| PipelineError::tape(tape.path(), e))?;
        let mut transforms: Vec<TransformStamped> = Vec::new();
        for t in msgs.into_iter().flat_map(|(_, m)| m.transforms) {
            transforms.retain(|o| o.child_frame_id != t.child_frame_id);
            transforms.push(t);
        }
        Ok(Self { transforms })
    }

    /// `frame` in the root of its tree, with the root's name.
    fn chain(&self, frame: &str) -> (String, Pose3) {
        let mut pose = Pose3::identity();
        let mut child = frame.to_string();
        for _ in 0..32 {
            let Some(t) = self.transforms.iter().find(|t| t.child_frame_id == child) else {
                break;
            };
            pose = t.transform.to_iso() * pose;
            child = t.header.frame_id.clone();
        }
        (child, pose)
    }

    /// The pose of `child` in `parent` (`p_parent = T · p_child`), when both are in one tree.
    pub fn pose(&self, parent: &str, child: &str) -> Option<Pose3> {
        let ((root_p, p), (root_c, c)) = (self.chain(parent), self.chain(child));
        (root_p == root_c).then(|| p.inverse() * c)
    }

    /// The pose of `child` in `parent`, or an error naming the missing transform.
    pub fn require(&self, tape: &Tape, parent: &str, child: &str) -> Result<Pose3> {
        self.pose(parent, child).ok_or_else(|| {
            PipelineError::tape(
                tape.path(),
                format!("{} has no transform {parent} → {child}", topics::TF_STATIC),
            )
        })
    }
}

/// What pass 2 needs to know of one camera from the tape.
#[derive(Debug, Clone)]
pub struct CameraFrames {
    /// The camera's name.
    pub name: String,
    /// Nominal base_link → `<cam>_link` (`/tf_static`).
    pub nominal_link: Pose3,
    /// `<cam>_link` → color optical frame (the device's).
    pub link_to_color: Pose3,
    /// Depth optical frame in the color optical frame (`p_color = T · p_depth`).
    pub color_from_depth: Pose3,
}

impl CameraFrames {
    /// Reads camera `name`'s frames.
    pub fn read(tape: &Tape, tf: &StaticFrames, name: &str) -> Result<Self> {
        let (link, color, depth) = (
            frame::camera_link(name),
            frame::color_optical(name),
            frame::depth_optical(name),
        );
        Ok(Self {
            name: name.to_string(),
            nominal_link: tf.require(tape, frame::BASE_LINK, &link)?,
            link_to_color: tf.require(tape, &link, &color)?,
            color_from_depth: tf.require(tape, &color, &depth)?,
        })
    }

    /// The camera body frame the aligner uses (the color optical frame turned to REP-103 body
    /// axes, same origin) in `<cam>_link`.
    pub fn link_to_body(&self) -> Pose3 {
        let r = Pose3::from_parts(
            Default::default(),
            calib_align::optical::body_from_optical().inverse(),
        );
        self.link_to_color * r
    }

    /// A mount of the aligner's camera body frame in base_link as the mount of `<cam>_link`.
    pub fn link_mount(&self, body_mount: &Pose3) -> Pose3 {
        body_mount * self.link_to_body().inverse()
    }

    /// The camera body frame's height above base_link for a `<cam>_link` height `link_z`,
    /// with the nominal rotation.
    pub fn body_height(&self, link_z: f64) -> f64 {
        link_z + (self.nominal_link.rotation * self.link_to_body().translation.vector).z
    }

    /// The nominal up direction (base_link's z) in the color optical frame.
    pub fn nominal_up_optical(&self) -> nalgebra::Vector3<f64> {
        (self.nominal_link * self.link_to_color).rotation.inverse() * nalgebra::Vector3::z()
    }
}

/// The cameras on a tape: names with a depth or color stream, in name order.
pub fn cameras_on_tape(tape: &Tape) -> Vec<String> {
    tape.cameras()
}

/// The planar part (x, y, yaw) of a pose.
pub fn planar(p: &Pose3) -> Pose3 {
    Pose2::from_iso3(p).to_iso3()
}

#[cfg(test)]
mod tests {
    use super::*;
    use calib_geom::pose_from_xyz_rpy;
    use std::f64::consts::FRAC_PI_2;

    fn tf(parent: &str, child: &str, p: &Pose3) -> TransformStamped {
        TransformStamped::fixed(parent, child, p)
    }

    #[test]
    fn chains_through_the_tree_and_converts_the_body_frame_to_the_link() {
        let link = pose_from_xyz_rpy([0.1, -0.2, 1.2], [0.0, 0.3, 0.1]);
        let optical = pose_from_xyz_rpy([0.0, -0.05, 0.0], [-FRAC_PI_2, 0.0, -FRAC_PI_2]);
        let depth = pose_from_xyz_rpy([0.0, 0.0, 0.0], [-FRAC_PI_2, 0.0, -FRAC_PI_2]);
        let frames = StaticFrames {
            transforms: vec![
                tf("base_link", "cam_link", &link),
                tf("cam_link", "cam_color_optical_frame", &optical),
                tf("cam_link", "cam_depth_optical_frame", &depth),
            ],
        };
        let c = frames.pose("base_link", "cam_color_optical_frame").unwrap();
        assert!((c.translation.vector - (link * optical).translation.vector).norm() < 1e-12);
        let d = frames
            .pose("cam_color_optical_frame", "cam_depth_optical_frame")
            .unwrap();
        assert!((d.translation.vector - nalgebra::Vector3::new(-0.05, 0.0, 0.0)).norm() < 1e-6);
        assert!(frames.pose("base_link", "elsewhere").is_none());
        let cam = CameraFrames {
            name: "cam".into(),
            nominal_link: link,
            link_to_color: optical,
            color_from_depth: d,
        };
        // The body frame of the color imager, mapped back, is the link.
        let body = link * cam.link_to_body();
        let back = cam.link_mount(&body);
        assert!((back.translation.vector - link.translation.vector).norm() < 1e-12);
        assert!(back.rotation.angle_to(&link.rotation) < 1e-12);
        // Up in the optical frame: the link is pitched 0.3 rad down, optical y is down.
        let up = cam.nominal_up_optical();
        assert!((up.norm() - 1.0).abs() < 1e-12 && up.y < -0.9, "{up}");
    }
}
