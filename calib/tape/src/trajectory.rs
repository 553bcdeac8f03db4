//! Poses on a tape as a trajectory: `PoseStamped` (ground truth) or `Odometry` topics, and the
//! drive's reference-point events.

use crate::msg::{DriveEvent, Odometry, PoseStamped};
use crate::{Tape, TapeError};
use calib_geom::{StampedPose, Trajectory};

/// The poses on `topic` (PoseStamped or Odometry), stamped with their header stamps.
pub fn read_trajectory(tape: &Tape, topic: &str) -> Result<Trajectory, TapeError> {
    let ty = tape.topic_type(topic).unwrap_or_default();
    let poses: Vec<StampedPose> = if ty.ends_with("Odometry") {
        tape.read::<Odometry>(topic)?
            .into_iter()
            .map(|(_, m)| StampedPose {
                t: m.header.stamp.to_secs_f64(),
                pose: m.pose.pose.to_iso(),
            })
            .collect()
    } else {
        tape.read::<PoseStamped>(topic)?
            .into_iter()
            .map(|(_, m)| StampedPose {
                t: m.header.stamp.to_secs_f64(),
                pose: m.pose.to_iso(),
            })
            .collect()
    };
    Ok(Trajectory::from_unordered(poses))
}

/// The "reference point reached" events of a drive: (stamp s, name, x, y).
pub fn reference_points(tape: &Tape) -> Result<Vec<(f64, String, f64, f64)>, TapeError> {
    Ok(tape
        .read::<DriveEvent>(crate::topics::EVENTS)?
        .into_iter()
        .filter(|(_, e)| e.kind == DriveEvent::REFERENCE_POINT)
        .map(|(_, e)| (e.header.stamp.to_secs_f64(), e.name, e.x, e.y))
        .collect())
}
