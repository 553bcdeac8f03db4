//! Constructors for the messages every producer of tapes writes (importers, simulator, drivers).

use super::{
    CameraInfo, Header, Odometry, Pose, PoseStamped, TFMessage, Transform, TransformStamped, Twist,
    Vector3,
};
use calib_geom::{Pose2, Pose3};

impl Odometry {
    /// Planar wheel odometry: `pose` of `base_link` in `odom` at `stamp_s`, with forward speed
    /// `v` (m/s) and turn rate `w` (rad/s).
    pub fn planar(stamp_s: f64, pose: &Pose2, v: f64, w: f64) -> Odometry {
        let mut m = Odometry {
            header: Header::new(stamp_s, crate::topics::frame::ODOM),
            child_frame_id: crate::topics::frame::BASE_LINK.into(),
            ..Default::default()
        };
        m.pose.pose = Pose::from_iso(&pose.to_iso3());
        m.twist.twist = Twist {
            linear: Vector3 {
                x: v,
                y: 0.0,
                z: 0.0,
            },
            angular: Vector3 {
                x: 0.0,
                y: 0.0,
                z: w,
            },
        };
        m
    }

    /// The planar pose of this odometry message.
    pub fn pose2(&self) -> Pose2 {
        Pose2::from_iso3(&self.pose.pose.to_iso())
    }
}

impl CameraInfo {
    /// A pinhole camera with plumb_bob distortion `d` (k1, k2, p1, p2, k3; empty for none).
    #[allow(clippy::too_many_arguments)]
    pub fn pinhole(
        stamp_s: f64,
        frame: &str,
        width: u32,
        height: u32,
        fx: f64,
        fy: f64,
        cx: f64,
        cy: f64,
        d: &[f64],
    ) -> CameraInfo {
        CameraInfo {
            header: Header::new(stamp_s, frame),
            width,
            height,
            distortion_model: "plumb_bob".into(),
            d: if d.is_empty() {
                vec![0.0; 5]
            } else {
                d.to_vec()
            },
            k: [fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0],
            r: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
            p: [fx, 0.0, cx, 0.0, 0.0, fy, cy, 0.0, 0.0, 0.0, 1.0, 0.0],
            ..Default::default()
        }
    }

    /// fx, fy, cx, cy of the camera matrix.
    pub fn fx_fy_cx_cy(&self) -> [f64; 4] {
        [self.k[0], self.k[4], self.k[2], self.k[5]]
    }
}

impl TransformStamped {
    /// The static transform `parent → child` (`p_parent = pose · p_child`).
    pub fn fixed(parent: &str, child: &str, pose: &Pose3) -> TransformStamped {
        TransformStamped {
            header: Header::new(0.0, parent),
            child_frame_id: child.into(),
            transform: Transform::from_iso(pose),
        }
    }
}

impl TFMessage {
    /// The transform to `child` from its parent, if present.
    pub fn find(&self, child: &str) -> Option<&TransformStamped> {
        self.transforms.iter().find(|t| t.child_frame_id == child)
    }
}

impl PoseStamped {
    /// A pose of `child` in `frame` at `stamp_s`.
    pub fn at(stamp_s: f64, frame: &str, pose: &Pose3) -> PoseStamped {
        PoseStamped {
            header: Header::new(stamp_s, frame),
            pose: Pose::from_iso(pose),
        }
    }
}
