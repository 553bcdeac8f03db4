//! Step 1, time sync: the robot trajectory interpolated to the camera's pose stamps.

use calib_geom::{Pose3, Trajectory};

use crate::AlignError;

/// Camera poses paired with the robot pose at the same instant.
#[derive(Debug, Clone, PartialEq)]
pub struct Synced {
    /// Camera stamps (camera clock), seconds.
    pub t: Vec<f64>,
    /// Robot pose (base_link in map) at `t + offset`, interpolated.
    pub robot: Vec<Pose3>,
    /// Camera pose at `t`, as given.
    pub camera: Vec<Pose3>,
}

impl Synced {
    /// Number of synchronised pairs.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True when no pose overlaps.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
}

/// Pairs each camera pose with the robot pose at `t_camera + offset_s` (geodesic
/// interpolation); camera poses outside the robot's span are dropped.
pub fn sync(robot: &Trajectory, camera: &Trajectory, offset_s: f64) -> Synced {
    let mut out = Synced {
        t: Vec::new(),
        robot: Vec::new(),
        camera: Vec::new(),
    };
    for c in camera.poses() {
        if let Some(r) = robot.pose_at(c.t + offset_s) {
            out.t.push(c.t);
            out.robot.push(r);
            out.camera.push(c.pose);
        }
    }
    out
}

/// Like [`sync`], failing when fewer than `min` pairs overlap.
pub fn sync_checked(
    robot: &Trajectory,
    camera: &Trajectory,
    offset_s: f64,
    min: usize,
) -> Result<Synced, AlignError> {
    let s = sync(robot, camera, offset_s);
    if s.len() < min {
        return Err(AlignError::TooFewPoses {
            what: "time sync (camera poses within the robot span)",
            got: s.len(),
            need: min,
        });
    }
    Ok(s)
}

/// Rejects trajectories holding NaN or infinite stamps or poses, naming the first bad index.
pub fn check_finite(what: &'static str, traj: &Trajectory) -> Result<(), AlignError> {
    for (index, p) in traj.poses().iter().enumerate() {
        let v = p.pose.translation.vector;
        let q = p.pose.rotation.coords;
        if !(p.t.is_finite() && v.iter().chain(q.iter()).all(|x| x.is_finite())) {
            return Err(AlignError::NonFinite { what, index });
        }
    }
    Ok(())
}

/// Coarse time offset (robot clock minus camera clock) by matching rotation speeds.
///
/// The angle of a relative rotation is the same seen from the robot and from any rigidly
/// mounted camera, so it needs no mount: for each candidate offset the squared difference of
/// the rotation angles over `gap_s` is summed (camera thinned to 10 Hz). A grid over ±`max_s`
/// in steps of `step_s`, then a grid a tenth as fine around the best, then a parabola through
/// the best fine value and its neighbours.
pub fn estimate_time_offset(
    robot: &Trajectory,
    camera: &Trajectory,
    max_s: f64,
    step_s: f64,
    gap_s: f64,
) -> f64 {
    let cams = camera.poses();
    let mut pairs: Vec<(usize, usize)> = Vec::new();
    let mut next_t = f64::NEG_INFINITY;
    for (i, c) in cams.iter().enumerate() {
        if c.t >= next_t {
            next_t = c.t + 0.1;
            if let Some(j) = camera.nearest(c.t + gap_s, gap_s * 0.25) {
                pairs.push((i, j));
            }
        }
    }
    let angles: Vec<f64> = pairs
        .iter()
        .map(|&(i, j)| (cams[i].pose.rotation.inverse() * cams[j].pose.rotation).angle())
        .collect();
    let cost = |dt: f64| -> f64 {
        let mut sum = 0.0;
        let mut n = 0usize;
        for (&(i, j), wc) in pairs.iter().zip(&angles) {
            let (Some(a), Some(b)) = (robot.pose_at(cams[i].t + dt), robot.pose_at(cams[j].t + dt))
            else {
                continue;
            };
            sum += ((a.rotation.inverse() * b.rotation).angle() - wc).powi(2);
            n += 1;
        }
        if n == 0 {
            f64::INFINITY
        } else {
            sum / n as f64
        }
    };
    let search = |center: f64, half: f64, step: f64| -> (f64, f64, [f64; 3]) {
        let steps = (half / step).ceil() as i64;
        let grid: Vec<(f64, f64)> = (-steps..=steps)
            .map(|k| center + k as f64 * step)
            .map(|dt| (dt, cost(dt)))
            .collect();
        let best = (0..grid.len())
            .min_by(|&a, &b| grid[a].1.total_cmp(&grid[b].1))
            .unwrap_or(0);
        let around =
            [best.saturating_sub(1), best, (best + 1).min(grid.len() - 1)].map(|k| grid[k].1);
        (grid[best].0, step, around)
    };
    let (coarse, _, _) = search(0.0, max_s, step_s);
    let (best, step, [c0, c1, c2]) = search(coarse, step_s, step_s * 0.1);
    let denom = c0 - 2.0 * c1 + c2;
    if !(denom > 0.0 && c1.is_finite()) {
        return best;
    }
    best + (0.5 * (c0 - c2) / denom).clamp(-1.0, 1.0) * step
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::{synthesize, DrivePath, SynthConfig};

    #[test]
    fn interpolated_robot_pose_matches_the_exact_one() {
        let d = synthesize(&SynthConfig {
            duration_s: 30.0,
            ..SynthConfig::default()
        });
        // Camera stamps fall between the 10 Hz robot samples; the truth is the geodesic
        // interpolation itself, so compare with an exactly computed sample.
        let s = sync(&d.robot, &d.camera_optical, 0.0);
        assert!(s.len() > 800, "{}", s.len());
        for k in (0..s.len()).step_by(37) {
            let truth = d.robot.pose_at(s.t[k]).unwrap();
            assert!((truth.translation.vector - s.robot[k].translation.vector).norm() < 1e-12);
        }
        // A stamp halfway between two robot samples lies on the arc between them.
        let p = d.robot.poses();
        let mid = sync(
            &d.robot,
            &Trajectory::new(vec![calib_geom::StampedPose {
                t: 0.5 * (p[3].t + p[4].t),
                pose: Pose3::identity(),
            }])
            .unwrap(),
            0.0,
        );
        let half = calib_geom::interpolate(&p[3].pose, &p[4].pose, 0.5);
        assert!((mid.robot[0].translation.vector - half.translation.vector).norm() < 1e-12);
    }

    #[test]
    fn drops_poses_outside_the_robot_span() {
        let d = synthesize(&SynthConfig {
            duration_s: 20.0,
            ..SynthConfig::default()
        });
        let all = sync(&d.robot, &d.camera_optical, 0.0).len();
        let shifted = sync(&d.robot, &d.camera_optical, 5.0).len();
        assert!(shifted < all && shifted > 0);
        assert!(sync_checked(&d.robot, &d.camera_optical, 100.0, 10).is_err());
    }

    #[test]
    fn coarse_offset_recovers_an_injected_clock_offset() {
        for offset in [-0.12, 0.02, 0.3] {
            let d = synthesize(&SynthConfig {
                duration_s: 60.0,
                time_offset_s: offset,
                path: DrivePath::FigureEight,
                ..SynthConfig::default()
            });
            let cam = crate::optical::optical_to_body(&d.camera_optical);
            let est = estimate_time_offset(&d.robot, &cam, 0.5, 0.02, 0.5);
            assert!(
                (est - offset).abs() < 0.004,
                "offset {offset}: estimated {est}"
            );
        }
    }

    #[test]
    fn rejects_non_finite_poses() {
        let mut p = synthesize(&SynthConfig {
            duration_s: 5.0,
            ..SynthConfig::default()
        })
        .robot
        .poses()
        .to_vec();
        p[7].pose.translation.x = f64::NAN;
        let t = Trajectory::new(p).unwrap();
        assert!(matches!(
            check_finite("robot", &t),
            Err(AlignError::NonFinite {
                what: "robot",
                index: 7
            })
        ));
    }
}
