//! Shared helpers for the integration tests and the benchmark: an analytic scene (a tilted
//! plane behind a rotated box) rendered exactly in either camera, and a Kinect v2-like model.
#![allow(dead_code)]

use calib_geom::{pose_from_xyz_rpy, Pose3};
use calib_register::{DepthColorModel, DepthImage, Distortion, Intrinsics};
use nalgebra::Vector3;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

/// A plane `n·p = d` and a box (half extents, pose of the box in the depth frame).
pub struct Scene {
    pub normal: Vector3<f64>,
    pub offset: f64,
    pub box_half: Vector3<f64>,
    pub box_pose: Pose3,
}

impl Scene {
    /// A wall 2.5 m away tilted 20° about x and 15° about y, a 40×50×30 cm box at 1.4 m,
    /// yawed 30°, left of centre.
    pub fn standard() -> Self {
        let normal =
            nalgebra::Rotation3::from_euler_angles(0.35, 0.26, 0.0) * Vector3::new(0.0, 0.0, -1.0);
        let offset = normal.dot(&Vector3::new(0.0, 0.0, 2.5));
        Scene {
            normal,
            offset,
            box_half: Vector3::new(0.2, 0.25, 0.15),
            box_pose: pose_from_xyz_rpy([-0.15, 0.05, 1.4], [0.1, 0.52, 0.2]),
        }
    }

    /// The nearest positive ray parameter `t` of `o + t·d` hitting the scene.
    pub fn cast(&self, o: &Vector3<f64>, d: &Vector3<f64>) -> Option<f64> {
        let plane = {
            let den = self.normal.dot(d);
            let t = (self.offset - self.normal.dot(o)) / den;
            (den.abs() > 1e-12 && t > 0.0).then_some(t)
        };
        let inv = self.box_pose.inverse();
        let (bo, bd) = (inv * nalgebra::Point3::from(*o), inv.rotation * d);
        let (mut t0, mut t1) = (0.0f64, f64::INFINITY);
        for k in 0..3 {
            let (a, b) = (
                (-self.box_half[k] - bo[k]) / bd[k],
                (self.box_half[k] - bo[k]) / bd[k],
            );
            t0 = t0.max(a.min(b));
            t1 = t1.min(a.max(b));
        }
        let boxed = (t0 <= t1 && t0 > 0.0).then_some(t0);
        match (plane, boxed) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }
}

/// The serial numbers of the six real Kinect v2 calibrations in `../shared/data/kinect2`.
pub const SERIALS: [&str; 6] = [
    "001530565347",
    "002061565347",
    "004429261047",
    "017436750747",
    "155954635247",
    "196605135147",
];

/// The six real calibration folders with their serials, or `None` (a loud skip) when the
/// shared data is absent.
pub fn kinect2_dirs(test: &str) -> Option<Vec<(&'static str, std::path::PathBuf)>> {
    SERIALS
        .iter()
        .map(|&serial| {
            Some((
                serial,
                calib_testdata::shared(&format!("kinect2/{serial}"), test)?,
            ))
        })
        .collect()
}

/// A Kinect v2-like pair: 512×424 IR with strong distortion, 1920×1080 color, 5.2 cm baseline.
pub fn kinect_like() -> DepthColorModel {
    let depth = Intrinsics {
        dist: Distortion {
            k1: 0.09,
            k2: -0.27,
            p1: 0.0005,
            p2: -0.0004,
            k3: 0.095,
        },
        ..Intrinsics::pinhole(512, 424, 365.5, 365.2, 256.3, 207.8)
    };
    let color = Intrinsics {
        dist: Distortion {
            k1: 0.05,
            k2: -0.09,
            p1: 0.001,
            p2: -0.0005,
            k3: 0.03,
        },
        ..Intrinsics::pinhole(1920, 1080, 1060.0, 1059.0, 955.0, 535.0)
    };
    let t = pose_from_xyz_rpy([-0.052, 0.0008, -0.004], [0.004, -0.003, 0.007]);
    DepthColorModel::new(depth, color, t).unwrap()
}

/// The scene's depth as the model's depth camera measures it (mm, minus the model's depth
/// shift), with Gaussian noise of `sigma_mm` (seeded).
pub fn render_depth(
    model: &DepthColorModel,
    scene: &Scene,
    sigma_mm: f64,
    seed: u64,
) -> DepthImage {
    let cam = &model.depth;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let noise = Normal::new(0.0, sigma_mm.max(1e-12)).unwrap();
    let mut img = DepthImage::zeros(cam.width, cam.height);
    for v in 0..cam.height {
        for u in 0..cam.width {
            let Some(ray) = cam.pixel_ray(u as f64, v as f64) else {
                continue;
            };
            let Some(t) = scene.cast(&Vector3::zeros(), &ray) else {
                continue;
            };
            let n = if sigma_mm > 0.0 {
                noise.sample(&mut rng)
            } else {
                0.0
            };
            let mm = t * 1000.0 - model.depth_shift_mm + n;
            img.data[(v * cam.width + u) as usize] = mm.round().clamp(0.0, 65535.0) as u16;
        }
    }
    img
}

/// The true depth (m) along the color camera's axis at every color pixel centre (NaN = nothing),
/// and whether the depth camera sees that surface point too (inside its image, not occluded).
pub fn render_color_truth(model: &DepthColorModel, scene: &Scene) -> (Vec<f64>, Vec<bool>) {
    let cam = &model.color;
    let color_to_depth = model.depth_to_color.inverse();
    let origin = color_to_depth.translation.vector;
    let n = (cam.width * cam.height) as usize;
    let (mut out, mut seen) = (vec![f64::NAN; n], vec![false; n]);
    for v in 0..cam.height {
        for u in 0..cam.width {
            let Some(ray) = cam.pixel_ray(u as f64, v as f64) else {
                continue;
            };
            let dir = color_to_depth.rotation * ray;
            let Some(t) = scene.cast(&origin, &dir) else {
                continue;
            };
            let i = (v * cam.width + u) as usize;
            out[i] = t;
            let p = origin + dir * t;
            let inside = model
                .depth
                .project(&p)
                .is_some_and(|(du, dv)| model.depth.contains(du, dv));
            seen[i] = inside
                && scene
                    .cast(&Vector3::zeros(), &(p / p.z))
                    .is_some_and(|td| (td - p.z).abs() < 1e-6);
        }
    }
    (out, seen)
}
pub mod ocv;
