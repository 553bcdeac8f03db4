//! Step 4, the initial yaw (thesis Fig. 4.10): the direction between the two camera positions
//! farthest apart against the direction between the robot positions at the same times.

use calib_geom::{normalize_angle, Pose2};

use crate::AlignError;

/// Indices of the two points farthest apart (exhaustive search; O(n²) on at most a few
/// thousand points).
pub fn farthest_pair(points: &[Pose2]) -> Option<(usize, usize)> {
    let mut best = None;
    let mut best_d = -1.0;
    for i in 0..points.len() {
        for j in i + 1..points.len() {
            let d = (points[i].x - points[j].x).powi(2) + (points[i].y - points[j].y).powi(2);
            if d > best_d {
                best_d = d;
                best = Some((i, j));
            }
        }
    }
    best
}

/// Yaw of the camera's level frame in the robot frame, from synchronised planar motions
/// (both relative to their first pose). Exact for a mount without x/y offset; the offset
/// makes it approximate, which is why the swarm searches around it.
pub fn initial_yaw(robot: &[Pose2], camera: &[Pose2]) -> Result<f64, AlignError> {
    let n = robot.len().min(camera.len());
    let (i, j) = farthest_pair(&camera[..n]).ok_or(AlignError::TooFewPoses {
        what: "initial yaw",
        got: n,
        need: 2,
    })?;
    let (cx, cy) = (camera[j].x - camera[i].x, camera[j].y - camera[i].y);
    let (rx, ry) = (robot[j].x - robot[i].x, robot[j].y - robot[i].y);
    if cx.hypot(cy) < 1e-6 || rx.hypot(ry) < 1e-6 {
        return Err(AlignError::Degenerate {
            what: "initial yaw",
            reason: "the camera or the robot did not move".into(),
        });
    }
    Ok(normalize_angle(ry.atan2(rx) - cy.atan2(cx)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_for_a_mount_without_offset_and_close_with_one() {
        let robot: Vec<Pose2> = (0..300)
            .map(|k| crate::synth::path_pose(crate::synth::DrivePath::FigureEight, k as f64 * 0.3))
            .collect();
        let rel: Vec<Pose2> = robot.iter().map(|r| robot[0].between(r)).collect();
        for (yaw, x, tol) in [(0.7, 0.0, 1e-9), (-2.5, 0.0, 1e-9), (1.2, 0.3, 0.1)] {
            let mount = Pose2::new(x, -x, yaw);
            let cam: Vec<Pose2> = rel
                .iter()
                .map(|a| mount.inverse().compose(a).compose(&mount))
                .collect();
            let est = initial_yaw(&rel, &cam).unwrap();
            assert!(normalize_angle(est - yaw).abs() < tol, "yaw {yaw}: {est}");
        }
    }

    #[test]
    fn farthest_pair_is_the_diameter() {
        let pts = [
            Pose2::new(0.0, 0.0, 0.0),
            Pose2::new(3.0, 4.0, 0.0),
            Pose2::new(1.0, 1.0, 0.0),
            Pose2::new(-1.0, 0.0, 0.0),
        ];
        assert_eq!(farthest_pair(&pts), Some((1, 3)));
        assert!(initial_yaw(&[pts[0]; 5], &[pts[0]; 5]).is_err());
    }
}
