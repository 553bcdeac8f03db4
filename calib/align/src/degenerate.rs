//! What a degenerate drive still determines: turning on the spot still gives roll and pitch
//! (the rotation axis) and the time offset (rotation speeds); a straight line still gives the
//! camera trajectory's scale (path lengths).

use calib_geom::Pose3;
use nalgebra::Vector3;

/// The turning axis seen in the camera frame: the mean axis of the camera's relative
/// rotations larger than `min_angle` rad, oriented to positive body z. `None` without such
/// rotations.
pub fn rotation_axis(camera: &[Pose3], min_angle: f64) -> Option<Vector3<f64>> {
    let sum = camera.iter().fold(Vector3::zeros(), |acc, p| {
        let Some((axis, angle)) = p.rotation.axis_angle() else {
            return acc;
        };
        if angle < min_angle {
            return acc;
        }
        let a = if axis.z < 0.0 {
            -axis.into_inner()
        } else {
            axis.into_inner()
        };
        acc + a
    });
    (sum.norm() > 0.0).then(|| sum.normalize())
}

/// Robot path length over camera path length: the scale turning camera translations into metres.
pub fn path_length_scale(robot: &[Pose3], camera: &[Pose3]) -> Option<f64> {
    let len = |p: &[Pose3]| {
        p.windows(2)
            .map(|w| (w[1].translation.vector - w[0].translation.vector).norm())
            .sum::<f64>()
    };
    let (r, c) = (len(robot), len(camera));
    (c > 0.0).then(|| r / c)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plane::roll_pitch_from_normal;
    use crate::synth::{path_pose, DrivePath};
    use calib_geom::pose_from_xyz_rpy;

    #[test]
    fn spin_gives_roll_and_pitch_and_a_line_gives_scale() {
        let mount = pose_from_xyz_rpy([0.2, 0.1, 0.5], [0.04, 0.15, 1.0]);
        let robot: Vec<Pose3> = (0..100)
            .map(|k| path_pose(DrivePath::Spin, k as f64 * 0.1).to_iso3())
            .collect();
        let cam: Vec<Pose3> = robot.iter().map(|r| mount.inverse() * r * mount).collect();
        let (roll, pitch) = roll_pitch_from_normal(&rotation_axis(&cam, 0.05).unwrap());
        assert!((roll - 0.04).abs() < 1e-9 && (pitch - 0.15).abs() < 1e-9);
        let line: Vec<Pose3> = (0..100)
            .map(|k| path_pose(DrivePath::Straight, k as f64 * 0.1).to_iso3())
            .collect();
        let scaled: Vec<Pose3> = line
            .iter()
            .map(|p| Pose3::translation(p.translation.x * 1.05, 0.0, 0.0))
            .collect();
        assert!((path_length_scale(&line, &scaled).unwrap() - 1.0 / 1.05).abs() < 1e-12);
        assert!(rotation_axis(&line, 0.05).is_none());
    }
}
