//! Exact synthetic drives with a known mount, for the tests and the benchmark.
//!
//! The robot's true motion is the geodesic interpolation of its own samples (constant twist
//! between them), so interpolating the robot trajectory is exact and every error the aligner
//! makes is its own. The camera trajectory is the robot's motion seen through the mount ΔT:
//! `T_cam(k) = ΔT⁻¹ · T_robot(τ0)⁻¹ · T_robot(τk) · ΔT`, converted to the optical frame, with
//! optional per-pose noise, a scale error and a clock offset.

use calib_geom::{pose_from_xyz_rpy, se3_exp, Pose2, Pose3, StampedPose, Trajectory};
use nalgebra::{Point3, Vector3, Vector6};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use crate::optical::{body_from_optical, optical_from_body_pose};

/// Shape of a synthetic drive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DrivePath {
    /// A figure eight (lemniscate of Gerono, 3 m lobes, 45 s a lap): turns both ways.
    FigureEight,
    /// A circle of 2 m radius, turning left only.
    Circle,
    /// A straight line at 0.4 m/s.
    Straight,
    /// Turning on the spot at 0.5 rad/s.
    Spin,
}

/// How to synthesise a drive. Defaults: 180 s figure eight, robot 10 Hz, camera 30 Hz,
/// the [`default_mount`], no noise or drift, scale 1, no clock offset.
#[derive(Debug, Clone, PartialEq)]
pub struct SynthConfig {
    /// The drive's shape.
    pub path: DrivePath,
    /// Length of the drive, seconds.
    pub duration_s: f64,
    /// Robot pose rate, Hz.
    pub robot_rate_hz: f64,
    /// Camera pose rate, Hz.
    pub camera_rate_hz: f64,
    /// The true mount: camera body frame in base_link.
    pub mount: Pose3,
    /// Per-pose camera noise, metres (standard deviation per axis).
    pub noise_translation_m: f64,
    /// Per-pose camera noise, degrees (standard deviation per axis).
    pub noise_rotation_deg: f64,
    /// Random-walk drift of the camera trajectory per pose, metres (standard deviation per axis).
    pub drift_translation_m: f64,
    /// Random-walk drift of the camera trajectory per pose, degrees (standard deviation per axis).
    pub drift_rotation_deg: f64,
    /// Camera translations are this factor times the true ones.
    pub camera_scale: f64,
    /// Robot clock minus camera clock: the camera stamps its poses this much early, seconds.
    pub time_offset_s: f64,
    /// Noise seed.
    pub seed: u64,
}

impl Default for SynthConfig {
    fn default() -> Self {
        Self {
            path: DrivePath::FigureEight,
            duration_s: 180.0,
            robot_rate_hz: 10.0,
            camera_rate_hz: 30.0,
            mount: default_mount(),
            noise_translation_m: 0.0,
            noise_rotation_deg: 0.0,
            drift_translation_m: 0.0,
            drift_rotation_deg: 0.0,
            camera_scale: 1.0,
            time_offset_s: 0.0,
            seed: 0,
        }
    }
}

/// A drive: the robot trajectory, the camera trajectory (optical frame), the true mount.
#[derive(Debug, Clone)]
pub struct SynthDrive {
    /// base_link in map.
    pub robot: Trajectory,
    /// The color optical frame relative to its first pose.
    pub camera_optical: Trajectory,
    /// The true mount (camera body in base_link).
    pub mount: Pose3,
}

/// A mount like a tilted head camera: x 0.25, y −0.12, z 0.9 m; roll 1.5°, pitch 12°, yaw −20°.
pub fn default_mount() -> Pose3 {
    pose_from_xyz_rpy(
        [0.25, -0.12, 0.9],
        [
            1.5f64.to_radians(),
            12f64.to_radians(),
            (-20f64).to_radians(),
        ],
    )
}

/// Start time of every synthetic robot trajectory (not zero, to catch stamp mix-ups).
pub const T0: f64 = 1000.0;

/// The planar robot pose of a path at time `t` seconds after the start.
pub fn path_pose(path: DrivePath, t: f64) -> Pose2 {
    match path {
        DrivePath::FigureEight => {
            let (a, w) = (3.0, std::f64::consts::TAU / 45.0);
            let (x, y) = (a * (w * t).sin(), 0.5 * a * (2.0 * w * t).sin());
            let (dx, dy) = (a * w * (w * t).cos(), a * w * (2.0 * w * t).cos());
            Pose2::new(x, y, dy.atan2(dx))
        }
        DrivePath::Circle => {
            let (r, w) = (2.0, 0.2);
            Pose2::new(r * (w * t).sin(), r * (1.0 - (w * t).cos()), w * t)
        }
        DrivePath::Straight => Pose2::new(0.4 * t, 0.0, 0.0),
        DrivePath::Spin => Pose2::new(0.0, 0.0, 0.5 * t),
    }
}

/// The robot trajectory of a path sampled at `rate_hz` for `duration_s`, starting at [`T0`].
pub fn robot_trajectory(path: DrivePath, duration_s: f64, rate_hz: f64) -> Trajectory {
    let n = (duration_s * rate_hz).round() as usize + 1;
    let poses = (0..n)
        .map(|k| {
            let t = k as f64 / rate_hz;
            StampedPose {
                t: T0 + t,
                pose: path_pose(path, t).to_iso3(),
            }
        })
        .collect();
    Trajectory::new(poses).expect("increasing stamps")
}

/// The camera trajectory (optical frame) that `robot` produces through `cfg.mount`, at
/// `cfg.camera_rate_hz` from 0.5 s after the robot's start to 0.5 s before its end.
pub fn camera_from_robot(robot: &Trajectory, cfg: &SynthConfig) -> Trajectory {
    let (t0, t1) = robot.span().expect("non-empty robot trajectory");
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    let mut twist = |sigma_t: f64, sigma_r_deg: f64| {
        let nt = Normal::new(0.0, sigma_t.max(0.0)).expect("finite sigma");
        let nr = Normal::new(0.0, sigma_r_deg.max(0.0).to_radians()).expect("finite sigma");
        let xi = Vector6::from_fn(|i, _| {
            if i < 3 {
                nt.sample(&mut rng)
            } else {
                nr.sample(&mut rng)
            }
        });
        se3_exp(&xi)
    };
    let mut drift = Pose3::identity();
    let first = robot.pose_at(t0 + 0.5).expect("inside span");
    let dt_inv = cfg.mount.inverse();
    let n = ((t1 - t0 - 1.0) * cfg.camera_rate_hz).floor() as usize;
    let poses = (0..=n)
        .map(|k| {
            let tau = t0 + 0.5 + k as f64 / cfg.camera_rate_hz;
            let motion = first.inverse() * robot.pose_at(tau).expect("inside span");
            let mut cam = dt_inv * motion * cfg.mount;
            cam.translation.vector *= cfg.camera_scale;
            if k > 0 {
                drift *= twist(cfg.drift_translation_m, cfg.drift_rotation_deg);
                cam = drift * cam * twist(cfg.noise_translation_m, cfg.noise_rotation_deg);
            }
            StampedPose {
                t: tau - cfg.time_offset_s,
                pose: optical_from_body_pose(&cam),
            }
        })
        .collect();
    Trajectory::new(poses).expect("increasing stamps")
}

/// A whole synthetic drive from its configuration.
pub fn synthesize(cfg: &SynthConfig) -> SynthDrive {
    let robot = robot_trajectory(cfg.path, cfg.duration_s, cfg.robot_rate_hz);
    let camera_optical = camera_from_robot(&robot, cfg);
    SynthDrive {
        robot,
        camera_optical,
        mount: cfg.mount,
    }
}

/// Back-projected depth of a floor (z = 0 in base_link) seen through `mount`, in the optical
/// frame: `n` points 0.8–4 m ahead and ±1.5 m aside, with Gaussian depth noise along z, plus
/// `clutter` points on a wall 3 m ahead (not floor).
pub fn floor_points(
    mount: &Pose3,
    n: usize,
    noise_m: f64,
    clutter: usize,
    seed: u64,
) -> Vec<Vector3<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let nz = Normal::new(0.0, noise_m.max(0.0)).expect("finite sigma");
    let to_optical = body_from_optical().inverse();
    let inv = mount.inverse();
    let see = |p: Point3<f64>| to_optical * (inv * p).coords;
    let mut pts: Vec<Vector3<f64>> = Vec::with_capacity(n + clutter);
    for _ in 0..n {
        let p = Point3::new(
            rng.gen_range(0.8..4.0),
            rng.gen_range(-1.5..1.5),
            nz.sample(&mut rng),
        );
        pts.push(see(p));
    }
    for _ in 0..clutter {
        let p = Point3::new(3.0, rng.gen_range(-1.0..1.0), rng.gen_range(0.1..2.0));
        pts.push(see(p));
    }
    pts
}
