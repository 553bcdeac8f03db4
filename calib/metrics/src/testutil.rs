//! Synthetic trajectories for the unit tests.

use crate::transform_pose;
use calib_geom::{pose_from_xyz_rpy, StampedPose, Trajectory};
use nalgebra::Similarity3;

/// A curvy 3D trajectory of `n` poses at 10 Hz that is nowhere degenerate.
pub fn wiggle(n: usize) -> Trajectory {
    let poses = (0..n)
        .map(|i| {
            let t = i as f64 * 0.1;
            let pose = pose_from_xyz_rpy(
                [t.cos() * 2.0, (0.7 * t).sin(), 0.1 * t],
                [0.2 * t.sin(), 0.1 * t.cos(), 0.3 * t],
            );
            StampedPose { t, pose }
        })
        .collect();
    Trajectory::new(poses).expect("increasing stamps")
}

/// The trajectory with every pose mapped by the similarity `g`.
pub fn moved(traj: &Trajectory, g: &Similarity3<f64>) -> Trajectory {
    traj.map(|p| transform_pose(g, p))
}
