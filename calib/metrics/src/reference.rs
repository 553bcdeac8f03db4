//! Reference points: floor marks the robot reached at known times during a drive (the thesis's
//! ReferencePointsToPosesModule). At each such time the robot's position on the floor is known,
//! which gives a sparse reference trajectory to compare any trajectory with.

use crate::{align_estimate, Alignment, MetricsError, PosePair, Stats};
use calib_geom::{Pose3, StampedPose, Trajectory};
use nalgebra::{Similarity3, Translation3};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A floor mark reached at a known time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReferencePoint {
    /// Name of the mark.
    pub name: String,
    /// Position of the mark on the floor, metres (map frame).
    pub x: f64,
    /// Position of the mark on the floor, metres (map frame).
    pub y: f64,
    /// Time the robot was over the mark, seconds.
    pub t: f64,
}

/// Reference-point comparison settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ReferenceConfig {
    /// The point of the robot (in the compared trajectory's body frame, metres) that is placed
    /// over the mark; default the origin.
    pub marker_offset: [f64; 3],
    /// Alignment of the trajectory onto the marks; default `none` (marks are in the map frame).
    pub align: Alignment,
}

impl Default for ReferenceConfig {
    fn default() -> Self {
        Self {
            marker_offset: [0.0; 3],
            align: Alignment::None,
        }
    }
}

/// The error at one reference point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointError {
    /// Name of the mark.
    pub name: String,
    /// Time the mark was reached, seconds.
    pub t: f64,
    /// The mark's position, metres.
    pub mark: [f64; 2],
    /// The trajectory's (aligned) marker position at `t`, metres.
    pub estimate: [f64; 2],
    /// Distance on the floor between the two, metres.
    pub error: f64,
}

/// A trajectory compared with the reference points.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReferenceReport {
    /// The alignment used.
    pub align: Alignment,
    /// The transform applied to the trajectory (marks ← trajectory).
    pub alignment: Similarity3<f64>,
    /// Each point's error, in time order.
    pub points: Vec<PointError>,
    /// Statistics of the floor distances, metres.
    pub error: Stats,
}

/// The reference trajectory: the mark's position (z = 0, no rotation) at each time.
pub fn reference_trajectory(points: &[ReferencePoint]) -> Trajectory {
    Trajectory::from_unordered(
        points
            .iter()
            .map(|p| StampedPose {
                t: p.t,
                pose: mark_pose(p),
            })
            .collect(),
    )
}

/// Compares `trajectory`, interpolated at the reference times, with the marks.
pub fn compare_reference_points(
    points: &[ReferencePoint],
    trajectory: &Trajectory,
    cfg: &ReferenceConfig,
) -> Result<ReferenceReport, MetricsError> {
    let mut points = points.to_vec();
    points.sort_by(|a, b| a.t.total_cmp(&b.t));
    let marker = Pose3::translation(
        cfg.marker_offset[0],
        cfg.marker_offset[1],
        cfg.marker_offset[2],
    );
    let mut pairs = points
        .iter()
        .map(|p| {
            let pose = trajectory
                .pose_at(p.t)
                .ok_or_else(|| outside(p, trajectory))?;
            Ok(PosePair {
                t: p.t,
                reference: mark_pose(p),
                estimate: pose * marker,
            })
        })
        .collect::<Result<Vec<_>, MetricsError>>()?;
    let alignment = align_estimate(&mut pairs, cfg.align)?;
    let errors: Vec<PointError> = points
        .iter()
        .zip(&pairs)
        .map(|(p, pair)| {
            let e = pair.estimate.translation.vector;
            PointError {
                name: p.name.clone(),
                t: p.t,
                mark: [p.x, p.y],
                estimate: [e.x, e.y],
                error: (e.x - p.x).hypot(e.y - p.y),
            }
        })
        .collect();
    let error = Stats::of(&errors.iter().map(|e| e.error).collect::<Vec<_>>());
    Ok(ReferenceReport {
        align: cfg.align,
        alignment,
        points: errors,
        error,
    })
}

/// Parses reference points, one `name x y t` line each (whitespace separated, `#` comments);
/// `file` names the source in errors.
pub fn parse_reference_points(text: &str, file: &str) -> Result<Vec<ReferencePoint>, MetricsError> {
    let mut points = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let err = |reason: String| MetricsError::PointParse {
            file: file.to_string(),
            line: i + 1,
            reason,
        };
        let f: Vec<&str> = line.split_whitespace().collect();
        if f.len() != 4 {
            return Err(err(format!(
                "expected 4 fields (name x y t), found {}",
                f.len()
            )));
        }
        let num = |k: usize, what: &str| match f[k].parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(err(format!(
                "field {what} {:?} is not a finite number",
                f[k]
            ))),
        };
        points.push(ReferencePoint {
            name: f[0].to_string(),
            x: num(1, "x")?,
            y: num(2, "y")?,
            t: num(3, "t")?,
        });
    }
    Ok(points)
}

/// Reads a reference-point file (see [`parse_reference_points`]).
pub fn read_reference_points(path: &Path) -> Result<Vec<ReferencePoint>, MetricsError> {
    let text = std::fs::read_to_string(path).map_err(|source| calib_geom::GeomError::Io {
        path: path.into(),
        source,
    })?;
    parse_reference_points(&text, &path.display().to_string())
}

fn mark_pose(p: &ReferencePoint) -> Pose3 {
    Pose3::from_parts(Translation3::new(p.x, p.y, 0.0), Default::default())
}

fn outside(p: &ReferencePoint, trajectory: &Trajectory) -> MetricsError {
    let (start, end) = trajectory.span().unwrap_or((f64::NAN, f64::NAN));
    MetricsError::PointOutsideSpan {
        name: p.name.clone(),
        t: p.t,
        start,
        end,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use calib_geom::pose_from_xyz_rpy;

    /// The robot drives along x at 0.5 m/s, facing +x, from t = 0 to 20 s.
    fn drive() -> Trajectory {
        Trajectory::new(
            (0..=200)
                .map(|i| i as f64 * 0.1)
                .map(|t| StampedPose {
                    t,
                    pose: pose_from_xyz_rpy([0.5 * t, 0.0, 0.0], [0.0; 3]),
                })
                .collect(),
        )
        .unwrap()
    }

    const MARKS: &str = "# name x y t\nB 5.3 0.0 10.0\nA 1.0 0.1 2.0\n\nC 8.0 -0.2 16.0\n";

    #[test]
    fn per_point_errors_against_the_marks() {
        let points = parse_reference_points(MARKS, "marks.txt").unwrap();
        // The marker sits 0.3 m ahead of the robot's origin.
        let cfg = ReferenceConfig {
            marker_offset: [0.3, 0.0, 0.0],
            ..Default::default()
        };
        let r = compare_reference_points(&points, &drive(), &cfg).unwrap();
        let names: Vec<_> = r.points.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names, ["A", "B", "C"]);
        let expect = [(1.3f64 - 1.0).hypot(0.1), 0.0, (8.3f64 - 8.0).hypot(0.2)];
        for (p, e) in r.points.iter().zip(expect) {
            assert!((p.error - e).abs() < 1e-12, "{p:?}");
        }
        assert!((r.error.mean - expect.iter().sum::<f64>() / 3.0).abs() < 1e-12);
        assert_eq!(
            reference_trajectory(&points).poses()[1].pose.translation.x,
            5.3
        );
    }

    #[test]
    fn bad_files_and_times_are_errors() {
        let e = parse_reference_points("A 1 2 3\nB 1 x 3\n", "m.txt").unwrap_err();
        assert_eq!(
            e.to_string(),
            "m.txt:2: field y \"x\" is not a finite number"
        );
        let e = parse_reference_points("A 1 2\n", "m.txt").unwrap_err();
        assert_eq!(
            e.to_string(),
            "m.txt:1: expected 4 fields (name x y t), found 3"
        );
        let late = parse_reference_points("Z 1 2 30\n", "m.txt").unwrap();
        let e = compare_reference_points(&late, &drive(), &ReferenceConfig::default()).unwrap_err();
        assert_eq!(
            e.to_string(),
            "reference point \"Z\" at t = 30 s is outside the trajectory's span 0..20 s"
        );
    }
}
