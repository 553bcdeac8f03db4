//! Drive quality and observability: the conditions of the thesis's Table 4.1 (rotation range
//! and both turn directions, spread of translation, tracking quality, loops closed) measured
//! on the data, and the parameters a drive cannot determine, each with the reason.

use calib_geom::{normalize_angle, Pose2};
use nalgebra::{Matrix2, SymmetricEigen};
use serde::{Deserialize, Serialize};

use crate::ObservabilityConfig;

/// What the drive offered, measured on the synchronised robot poses and the camera stamps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DriveQuality {
    /// Overlap of the two trajectories, seconds.
    pub duration_s: f64,
    /// Sum of |Δyaw| of the robot, degrees.
    pub total_rotation_deg: f64,
    /// Turning to the left (counter-clockwise), degrees.
    pub left_turn_deg: f64,
    /// Turning to the right (clockwise), degrees.
    pub right_turn_deg: f64,
    /// Robot path length, metres.
    pub path_length_m: f64,
    /// Standard deviation of the robot positions along their main direction, metres.
    pub spread_major_m: f64,
    /// Standard deviation across the main direction, metres.
    pub spread_minor_m: f64,
    /// Longest gap between camera poses, seconds.
    pub max_camera_gap_s: f64,
    /// Fraction of the overlap without a camera gap longer than the threshold.
    pub coverage: f64,
    /// The robot came back within the loop radius of an earlier place after a long path.
    pub loop_closed: bool,
}

/// A parameter the drive cannot determine, and why.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Refusal {
    /// The parameter: "x", "y", "yaw", "roll", "pitch", "time_offset" or "scale".
    pub parameter: String,
    /// Why the drive cannot determine it.
    pub reason: String,
}

/// The verdict on a drive before any estimate is made.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Observability {
    /// The measurements.
    pub quality: DriveQuality,
    /// Set when the drive is degenerate as a whole (straight line, turning on the spot).
    pub degenerate: Option<String>,
    /// Parameters refused, with the reason.
    pub refused: Vec<Refusal>,
    /// Conditions not met that weaken the result.
    pub weak: Vec<String>,
}

/// Measures the drive: `robot` are the robot's planar poses at the camera stamps `times`.
pub fn drive_quality(robot: &[Pose2], times: &[f64], cfg: &ObservabilityConfig) -> DriveQuality {
    let (mut left, mut right, mut path) = (0.0, 0.0, 0.0);
    for w in robot.windows(2) {
        let d = normalize_angle(w[1].theta - w[0].theta);
        if d > 0.0 {
            left += d;
        } else {
            right -= d;
        }
        path += (w[1].x - w[0].x).hypot(w[1].y - w[0].y);
    }
    let n = robot.len().max(1) as f64;
    let (mx, my) = (
        robot.iter().map(|p| p.x).sum::<f64>() / n,
        robot.iter().map(|p| p.y).sum::<f64>() / n,
    );
    let cov = robot.iter().fold(Matrix2::zeros(), |c, p| {
        let v = nalgebra::Vector2::new(p.x - mx, p.y - my);
        c + v * v.transpose() / n
    });
    let eig = SymmetricEigen::new(cov).eigenvalues;
    let duration = times.last().zip(times.first()).map_or(0.0, |(b, a)| b - a);
    let gaps: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
    let lost: f64 = gaps.iter().filter(|&&g| g > cfg.max_gap_s).sum();
    DriveQuality {
        duration_s: duration,
        total_rotation_deg: (left + right).to_degrees(),
        left_turn_deg: left.to_degrees(),
        right_turn_deg: right.to_degrees(),
        path_length_m: path,
        spread_major_m: eig.max().max(0.0).sqrt(),
        spread_minor_m: eig.min().max(0.0).sqrt(),
        max_camera_gap_s: gaps.iter().copied().fold(0.0, f64::max),
        coverage: if duration > 0.0 {
            1.0 - lost / duration
        } else {
            0.0
        },
        loop_closed: loop_closed(robot, cfg.loop_radius_m),
    }
}

/// True when the robot returns within `radius` of an earlier position after travelling at
/// least 10 radii (and 5 m) since.
fn loop_closed(robot: &[Pose2], radius: f64) -> bool {
    let mut s = vec![0.0];
    for w in robot.windows(2) {
        s.push(s[s.len() - 1] + (w[1].x - w[0].x).hypot(w[1].y - w[0].y));
    }
    let step = (robot.len() / 2000).max(1);
    let idx: Vec<usize> = (0..robot.len()).step_by(step).collect();
    let need = (10.0 * radius).max(5.0);
    idx.iter().any(|&i| {
        idx.iter().any(|&j| {
            s[j] - s[i] >= need && (robot[j].x - robot[i].x).hypot(robot[j].y - robot[i].y) < radius
        })
    })
}

/// Judges the drive: which parameters it cannot determine and which conditions it misses.
pub fn assess(q: &DriveQuality, cfg: &ObservabilityConfig) -> Observability {
    let mut refused = Vec::new();
    let mut refuse = |params: &[&str], reason: &str| {
        for p in params {
            refused.push(Refusal {
                parameter: p.to_string(),
                reason: reason.to_string(),
            });
        }
    };
    let turned = q.total_rotation_deg >= cfg.min_total_rotation_deg;
    let moved = q.path_length_m >= cfg.min_path_m;
    let mut degenerate = None;
    if !moved && turned {
        degenerate = Some(format!(
            "turning on the spot ({:.2} m of path): only the camera's distance from the turning axis is determined",
            q.path_length_m
        ));
        refuse(
            &["x", "y", "yaw"],
            "turning on the spot: the mount's yaw and the direction of its x/y offset trade off",
        );
        refuse(&["scale"], "turning on the spot: without travel the camera trajectory's scale cannot be told from the offset's length");
    } else if !turned && q.spread_minor_m < cfg.min_cross_spread_m {
        degenerate = Some(format!(
            "straight-line drive ({:.0}° of turning, {:.2} m across the line): the mount cannot be determined",
            q.total_rotation_deg, q.spread_minor_m
        ));
        refuse(
            &["x", "y"],
            "no rotation: the mount's x/y offset does not change the camera's path",
        );
        refuse(&["yaw"], "straight line: yaw would rest only on the assumption that the robot moves along its x axis");
        refuse(
            &["roll", "pitch"],
            "straight line: the trajectory plane is undefined and there is no rotation axis",
        );
        refuse(&["time_offset"], "no rotation to match in time");
    } else if !moved && !turned {
        degenerate = Some("the robot hardly moved".into());
        refuse(
            &["x", "y", "yaw", "roll", "pitch", "time_offset", "scale"],
            "the robot hardly moved",
        );
    } else if !turned {
        let reason = format!(
            "only {:.0}° of turning: the mount's x/y offset is not determined, and its yaw trades off with it",
            q.total_rotation_deg
        );
        refuse(&["x", "y", "yaw"], &reason);
    }
    let mut weak = Vec::new();
    if q.left_turn_deg < cfg.min_turn_each_way_deg || q.right_turn_deg < cfg.min_turn_each_way_deg {
        weak.push(format!(
            "turns in one direction only ({:.0}° left, {:.0}° right)",
            q.left_turn_deg, q.right_turn_deg
        ));
    }
    if q.coverage < cfg.min_coverage {
        weak.push(format!(
            "camera tracking lost for {:.0}% of the drive (longest gap {:.1} s)",
            100.0 * (1.0 - q.coverage),
            q.max_camera_gap_s
        ));
    }
    if !q.loop_closed {
        weak.push("no loop closed: the SLAM trajectories may have drifted".into());
    }
    Observability {
        quality: q.clone(),
        degenerate,
        refused,
        weak,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::{path_pose, DrivePath};

    fn judge(path: DrivePath, seconds: f64) -> Observability {
        let times: Vec<f64> = (0..(seconds * 10.0) as usize)
            .map(|k| k as f64 * 0.1)
            .collect();
        let robot: Vec<Pose2> = times.iter().map(|&t| path_pose(path, t)).collect();
        let cfg = ObservabilityConfig::default();
        assess(&drive_quality(&robot, &times, &cfg), &cfg)
    }

    #[test]
    fn a_figure_eight_passes_every_condition() {
        let o = judge(DrivePath::FigureEight, 180.0);
        assert!(
            o.degenerate.is_none() && o.refused.is_empty() && o.weak.is_empty(),
            "{o:?}"
        );
        assert!(o.quality.left_turn_deg > 360.0 && o.quality.right_turn_deg > 360.0);
        assert!(o.quality.loop_closed && o.quality.coverage == 1.0);
    }

    #[test]
    fn degenerate_drives_are_refused_with_the_reason() {
        let line = judge(DrivePath::Straight, 60.0);
        assert!(line
            .degenerate
            .as_deref()
            .unwrap()
            .starts_with("straight-line drive"));
        let names: Vec<&str> = line.refused.iter().map(|r| r.parameter.as_str()).collect();
        assert!(
            ["x", "y", "roll", "pitch"]
                .iter()
                .all(|p| names.contains(p)),
            "{names:?}"
        );
        let spin = judge(DrivePath::Spin, 60.0);
        assert!(spin
            .degenerate
            .as_deref()
            .unwrap()
            .starts_with("turning on the spot"));
        let names: Vec<&str> = spin.refused.iter().map(|r| r.parameter.as_str()).collect();
        assert!(names.contains(&"scale") && names.contains(&"yaw") && !names.contains(&"roll"));
        let circle = judge(DrivePath::Circle, 60.0);
        assert!(
            circle.degenerate.is_none()
                && circle
                    .weak
                    .iter()
                    .any(|w| w.starts_with("turns in one direction"))
        );
    }

    #[test]
    fn gaps_in_tracking_are_measured() {
        let mut times: Vec<f64> = (0..1800).map(|k| k as f64 * 0.1).collect();
        times.retain(|&t| !(50.0..80.0).contains(&t));
        let robot: Vec<Pose2> = times
            .iter()
            .map(|&t| path_pose(DrivePath::FigureEight, t))
            .collect();
        let cfg = ObservabilityConfig::default();
        let o = assess(&drive_quality(&robot, &times, &cfg), &cfg);
        assert!(
            (o.quality.max_camera_gap_s - 30.1).abs() < 1e-6
                && (o.quality.coverage - (1.0 - 30.1 / 179.9)).abs() < 1e-6
        );
        assert!(o.weak.iter().any(|w| w.starts_with("camera tracking lost")));
    }
}
