//! Step 3, the trajectory plane: a plane through the camera positions by RANSAC plus least
//! squares, roll and pitch from its normal, and the camera trajectory levelled and projected
//! onto the ground plane.

use calib_geom::{Pose2, Pose3};
use nalgebra::{Matrix3, SymmetricEigen, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::{AlignError, RansacConfig};

/// A plane `normal · p + d = 0` with a unit normal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    /// Unit normal.
    pub normal: Vector3<f64>,
    /// Offset: the signed distance of the origin is `d`.
    pub d: f64,
}

impl Plane {
    /// Signed distance of `p` from the plane.
    pub fn distance(&self, p: &Vector3<f64>) -> f64 {
        self.normal.dot(p) + self.d
    }

    /// The same plane with the normal flipped.
    pub fn flipped(&self) -> Plane {
        Plane {
            normal: -self.normal,
            d: -self.d,
        }
    }
}

/// A fitted plane with its inliers and the spread of those inliers.
#[derive(Debug, Clone, PartialEq)]
pub struct PlaneFit {
    /// The least-squares plane through the RANSAC inliers.
    pub plane: Plane,
    /// Indices of the inliers.
    pub inliers: Vec<usize>,
    /// RMS distance of the inliers from the plane, metres.
    pub rms_m: f64,
    /// Standard deviation of the inliers along the plane's two in-plane axes (larger first), m.
    pub in_plane_spread_m: [f64; 2],
}

/// The least-squares plane through the given points (smallest eigenvector of their scatter),
/// with the standard deviations along the three principal axes, ascending.
pub fn fit_plane_ls<'a>(
    points: impl Iterator<Item = &'a Vector3<f64>> + Clone,
) -> Option<(Plane, [f64; 3])> {
    let n = points.clone().count();
    if n < 3 {
        return None;
    }
    let c = points.clone().fold(Vector3::zeros(), |a, p| a + p) / n as f64;
    let scatter =
        points.fold(Matrix3::zeros(), |a, p| a + (p - c) * (p - c).transpose()) / n as f64;
    let eig = SymmetricEigen::new(scatter);
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
    let normal = eig.eigenvectors.column(order[0]).into_owned().normalize();
    let sd = order.map(|i| eig.eigenvalues[i].max(0.0).sqrt());
    Some((
        Plane {
            normal,
            d: -normal.dot(&c),
        },
        sd,
    ))
}

/// RANSAC over 3-point hypotheses, then least squares on the best consensus set.
/// Fails when the points are (nearly) collinear: their plane is then undetermined.
pub fn fit_plane_ransac(
    points: &[Vector3<f64>],
    cfg: &RansacConfig,
    what: &'static str,
) -> Result<PlaneFit, AlignError> {
    if points.len() < 3 {
        return Err(AlignError::TooFewPoses {
            what,
            got: points.len(),
            need: 3,
        });
    }
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    let mut best: Option<(usize, Plane)> = None;
    for _ in 0..cfg.iterations {
        let [a, b, c] = [0; 3].map(|_| points[rng.gen_range(0..points.len())]);
        let cross = (b - a).cross(&(c - a));
        if cross.norm() < 1e-9 {
            continue;
        }
        let normal = cross.normalize();
        let plane = Plane {
            normal,
            d: -normal.dot(&a),
        };
        let count = points
            .iter()
            .filter(|p| plane.distance(p).abs() < cfg.threshold_m)
            .count();
        if best.is_none_or(|(n, _)| count > n) {
            best = Some((count, plane));
        }
    }
    let degenerate = || AlignError::Degenerate {
        what,
        reason: "the points are collinear, so no plane is defined (straight-line drive?)".into(),
    };
    let (_, hypothesis) = best.ok_or_else(degenerate)?;
    let inliers: Vec<usize> = (0..points.len())
        .filter(|&i| hypothesis.distance(&points[i]).abs() < cfg.threshold_m)
        .collect();
    let (plane, sd) = fit_plane_ls(inliers.iter().map(|&i| &points[i])).ok_or_else(degenerate)?;
    if sd[1] < cfg.threshold_m.max(0.02 * sd[2]) {
        return Err(degenerate());
    }
    let rms_m = (inliers
        .iter()
        .map(|&i| plane.distance(&points[i]).powi(2))
        .sum::<f64>()
        / inliers.len() as f64)
        .sqrt();
    Ok(PlaneFit {
        plane,
        inliers,
        rms_m,
        in_plane_spread_m: [sd[2], sd[1]],
    })
}

/// ROS roll and pitch (radians) of a mount whose up axis, seen in the camera frame, is `n`:
/// `n = Rᵀ·e_z = (−sin p, sin r cos p, cos r cos p)`.
pub fn roll_pitch_from_normal(n: &Vector3<f64>) -> (f64, f64) {
    let n = n.normalize();
    (n.y.atan2(n.z), (-n.x).atan2((n.y * n.y + n.z * n.z).sqrt()))
}

/// The levelling rotation of thesis Fig. 4.8: first the pitch about y that zeroes the
/// normal's x component, then the roll about x that zeroes its y component; the result maps
/// `n` onto e_z.
pub fn level_rotation(n: &Vector3<f64>) -> UnitQuaternion<f64> {
    let n = n.normalize();
    let pitch = (-n.x).atan2(n.z);
    let pitched = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), pitch) * n;
    let roll = pitched.y.atan2(pitched.z);
    UnitQuaternion::from_axis_angle(&Vector3::x_axis(), roll)
        * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), pitch)
}

/// The trajectory plane of the camera positions, its normal pointing to the camera's up side
/// (positive body z), and the levelling rotation.
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryPlane {
    /// The plane fit, normal oriented up.
    pub fit: PlaneFit,
    /// Rotation taking the camera frame to a level frame (normal onto e_z).
    pub level: UnitQuaternion<f64>,
    /// ROS roll of the mount implied by the normal, radians.
    pub roll: f64,
    /// ROS pitch of the mount implied by the normal, radians.
    pub pitch: f64,
}

/// Fits the plane of the camera positions (camera body poses relative to the first).
pub fn trajectory_plane(
    camera: &[Pose3],
    cfg: &RansacConfig,
) -> Result<TrajectoryPlane, AlignError> {
    let pts: Vec<Vector3<f64>> = camera.iter().map(|p| p.translation.vector).collect();
    let mut fit = fit_plane_ransac(&pts, cfg, "trajectory plane")?;
    if fit.plane.normal.z < 0.0 {
        fit.plane = fit.plane.flipped();
    }
    let (roll, pitch) = roll_pitch_from_normal(&fit.plane.normal);
    Ok(TrajectoryPlane {
        level: level_rotation(&fit.plane.normal),
        roll,
        pitch,
        fit,
    })
}

/// The camera's motion in the level frame projected onto the ground plane: each pose
/// `L · T · L⁻¹` reduced to its x, y and yaw.
pub fn level_and_project(camera: &[Pose3], level: &UnitQuaternion<f64>) -> Vec<Pose2> {
    let l = Pose3::from_parts(Default::default(), *level);
    camera
        .iter()
        .map(|p| Pose2::from_iso3(&(l * p * l.inverse())))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use calib_geom::{pose_from_xyz_rpy, rpy_of};

    fn camera_motion(mount: &Pose3) -> Vec<Pose3> {
        let robot: Vec<Pose3> = (0..200)
            .map(|k| {
                let t = k as f64 * 0.2;
                crate::synth::path_pose(crate::synth::DrivePath::FigureEight, t).to_iso3()
            })
            .collect();
        robot
            .iter()
            .map(|r| mount.inverse() * robot[0].inverse() * r * mount)
            .collect()
    }

    #[test]
    fn recovers_roll_and_pitch_of_a_tilted_camera() {
        let mount = pose_from_xyz_rpy([0.3, 0.1, 0.8], [0.05, 0.2, -0.7]);
        let tp = trajectory_plane(&camera_motion(&mount), &RansacConfig::default()).unwrap();
        assert!(
            (tp.roll - 0.05).abs() < 1e-9 && (tp.pitch - 0.2).abs() < 1e-9,
            "{} {}",
            tp.roll,
            tp.pitch
        );
        assert!(tp.fit.rms_m < 1e-9 && tp.fit.inliers.len() == 200);
        // Levelling then rotating by some yaw gives back the mount's rotation.
        assert!((tp.level * tp.fit.plane.normal - Vector3::z()).norm() < 1e-12);
        let residual = mount.rotation * tp.level.inverse();
        let [r, p, _] = rpy_of(&Pose3::from_parts(Default::default(), residual));
        assert!(r.abs() < 1e-9 && p.abs() < 1e-9, "only a yaw remains");
    }

    #[test]
    fn levelled_motion_is_planar() {
        let mount = pose_from_xyz_rpy([0.3, 0.1, 0.8], [-0.1, 0.3, 0.4]);
        let cam = camera_motion(&mount);
        let tp = trajectory_plane(&cam, &RansacConfig::default()).unwrap();
        let l = Pose3::from_parts(Default::default(), tp.level);
        for p in &cam {
            let q = l * p * l.inverse();
            assert!(q.translation.z.abs() < 1e-9);
            let [r, pi, _] = rpy_of(&q);
            assert!(r.abs() < 1e-9 && pi.abs() < 1e-9);
        }
        assert_eq!(level_and_project(&cam, &tp.level).len(), cam.len());
    }

    #[test]
    fn ransac_ignores_outliers_and_refuses_a_line() {
        let mut pts: Vec<Vector3<f64>> = (0..400)
            .map(|i| Vector3::new((i % 20) as f64 * 0.1, (i / 20) as f64 * 0.1, 0.5))
            .collect();
        pts.extend((0..40).map(|i| Vector3::new(i as f64 * 0.05, 0.3, 2.0 + i as f64 * 0.01)));
        let fit = fit_plane_ransac(&pts, &RansacConfig::default(), "test").unwrap();
        assert_eq!(fit.inliers.len(), 400);
        assert!(
            (fit.plane.normal.z.abs() - 1.0).abs() < 1e-12
                && (fit.plane.d.abs() - 0.5).abs() < 1e-12
        );
        let line: Vec<Vector3<f64>> = (0..100)
            .map(|i| Vector3::new(i as f64 * 0.1, 0.0, 0.0))
            .collect();
        assert!(matches!(
            fit_plane_ransac(&line, &RansacConfig::default(), "line"),
            Err(AlignError::Degenerate { .. })
        ));
    }
}
