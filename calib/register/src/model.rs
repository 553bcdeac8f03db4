//! The depth-to-color camera model: both cameras' intrinsics and the rigid transform between them.

use calib_geom::Pose3;
use serde::{Deserialize, Serialize};

use crate::error::{RegisterError, Result};
use crate::intrinsics::{validate, Intrinsics};

/// Which depth a stream (or tape topic) holds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DepthKind {
    /// Depth in the depth (IR) camera's own geometry: `/<cam>/depth/image_raw`.
    #[default]
    Raw,
    /// Depth already warped into the color camera (e.g. by the Xtion's hardware registration):
    /// `/<cam>/depth_registered/image_raw`.
    Registered,
}

impl DepthKind {
    /// The tape topic of camera `cam`'s depth stream of this kind.
    pub fn topic(self, cam: &str) -> String {
        match self {
            DepthKind::Raw => format!("/{cam}/depth/image_raw"),
            DepthKind::Registered => format!("/{cam}/depth_registered/image_raw"),
        }
    }

    /// The kind of depth a topic named by [`DepthKind::topic`] holds; `None` for other topics.
    pub fn from_topic(topic: &str) -> Option<DepthKind> {
        if topic.ends_with("/depth_registered/image_raw") {
            Some(DepthKind::Registered)
        } else if topic.ends_with("/depth/image_raw") {
            Some(DepthKind::Raw)
        } else {
            None
        }
    }
}

/// Two cameras of one RGB-D device and how depth maps into color.
#[derive(Clone, Debug, PartialEq)]
pub struct DepthColorModel {
    /// The depth (IR) camera, in the geometry of the depth images it produces.
    pub depth: Intrinsics,
    /// The color camera (output geometry of the registration).
    pub color: Intrinsics,
    /// `p_color = depth_to_color · p_depth`, metres.
    pub depth_to_color: Pose3,
    /// Millimetres added to every measured depth before use (Kinect v2 `depthShift`).
    pub depth_shift_mm: f64,
}

impl DepthColorModel {
    /// A validated model with no depth shift.
    pub fn new(depth: Intrinsics, color: Intrinsics, depth_to_color: Pose3) -> Result<Self> {
        validate(&depth, "depth")?;
        validate(&color, "color")?;
        let t = depth_to_color.translation.vector;
        let q = depth_to_color.rotation.coords;
        if !t.iter().chain(q.iter()).all(|v| v.is_finite()) {
            return Err(RegisterError::field(
                "model",
                "depth_to_color",
                "transform is not finite",
            ));
        }
        Ok(DepthColorModel {
            depth,
            color,
            depth_to_color,
            depth_shift_mm: 0.0,
        })
    }

    /// The model of depth already registered into `color` (hardware registration): the depth
    /// camera is the color camera.
    pub fn registered(color: Intrinsics) -> Result<Self> {
        Self::new(color, color, Pose3::identity())
    }

    /// The same model with a depth shift in millimetres.
    pub fn with_depth_shift(mut self, mm: f64) -> Result<Self> {
        if !mm.is_finite() {
            return Err(RegisterError::field(
                "model",
                "depth_shift_mm",
                format!("{mm} is not finite"),
            ));
        }
        self.depth_shift_mm = mm;
        Ok(self)
    }

    /// The same model with the color camera resampled to `width × height` (registering into a
    /// reduced color resolution).
    pub fn with_color_size(mut self, width: u32, height: u32) -> Result<Self> {
        if width == 0 || height == 0 {
            return Err(RegisterError::field(
                "model",
                "color size",
                format!("{width}x{height} is empty"),
            ));
        }
        self.color = self.color.scaled(width, height);
        Ok(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn topics_round_trip() {
        for kind in [DepthKind::Raw, DepthKind::Registered] {
            assert_eq!(
                DepthKind::from_topic(&kind.topic("xtion_front")),
                Some(kind)
            );
        }
        assert_eq!(
            DepthKind::Registered.topic("k2"),
            "/k2/depth_registered/image_raw"
        );
        assert_eq!(DepthKind::from_topic("/k2/rgb/image_raw"), None);
    }

    #[test]
    fn bad_parameters_are_rejected() {
        let cam = Intrinsics::pinhole(640, 480, 570.0, 570.0, 319.5, 239.5);
        let mut t = Pose3::identity();
        t.translation.vector.x = f64::NAN;
        assert!(DepthColorModel::new(cam, cam, t)
            .unwrap_err()
            .to_string()
            .contains("depth_to_color"));
        let m = DepthColorModel::registered(cam).unwrap();
        assert!(m.clone().with_depth_shift(f64::INFINITY).is_err());
        assert!(m.with_color_size(0, 10).is_err());
    }
}
