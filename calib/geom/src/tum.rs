//! TUM RGB-D trajectory files: one `timestamp tx ty tz qx qy qz qw` line per pose, `#` comments.

use crate::{GeomError, Pose3, StampedPose, Trajectory};
use nalgebra::{Quaternion, Translation3, UnitQuaternion};
use std::path::Path;

/// Parses TUM text; `name` is used in error messages. Poses are sorted by stamp, repeats dropped.
pub fn parse_tum(text: &str, name: &str) -> Result<Trajectory, GeomError> {
    let mut poses = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let err = |reason: String| GeomError::TumParse {
            file: name.to_string(),
            line: i + 1,
            reason,
        };
        let v: Vec<f64> = line
            .split(|c: char| c.is_whitespace() || c == ',')
            .filter(|s| !s.is_empty())
            .map(|s| {
                s.parse::<f64>()
                    .map_err(|e| err(format!("field {s:?}: {e}")))
            })
            .collect::<Result<_, _>>()?;
        if v.len() != 8 {
            return Err(err(format!(
                "expected 8 fields (t tx ty tz qx qy qz qw), found {}",
                v.len()
            )));
        }
        if v.iter().any(|x| !x.is_finite()) {
            return Err(err("non-finite value".into()));
        }
        let q = Quaternion::new(v[7], v[4], v[5], v[6]);
        if q.norm() < 1e-6 {
            return Err(err("zero quaternion".into()));
        }
        let pose = Pose3::from_parts(
            Translation3::new(v[1], v[2], v[3]),
            UnitQuaternion::from_quaternion(q),
        );
        poses.push(StampedPose { t: v[0], pose });
    }
    Ok(Trajectory::from_unordered(poses))
}

/// Reads a TUM trajectory file.
pub fn read_tum(path: &Path) -> Result<Trajectory, GeomError> {
    let text = std::fs::read_to_string(path).map_err(|source| GeomError::Io {
        path: path.into(),
        source,
    })?;
    parse_tum(&text, &path.display().to_string())
}

/// Formats a trajectory as TUM text (full precision, so a round trip is exact).
pub fn format_tum(traj: &Trajectory) -> String {
    let mut s = String::from("# timestamp tx ty tz qx qy qz qw\n");
    for p in traj.poses() {
        let t = p.pose.translation.vector;
        let q = p.pose.rotation.quaternion();
        s.push_str(&format!(
            "{} {} {} {} {} {} {} {}\n",
            p.t, t.x, t.y, t.z, q.i, q.j, q.k, q.w
        ));
    }
    s
}

/// Writes a trajectory as a TUM file.
pub fn write_tum(path: &Path, traj: &Trajectory) -> Result<(), GeomError> {
    std::fs::write(path, format_tum(traj)).map_err(|source| GeomError::Io {
        path: path.into(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_is_exact() {
        let text = "# c\n1.5 1 2 3 0 0 0.7071067811865476 0.7071067811865476\n0.5 0 0 0 0 0 0 1\n";
        let t = parse_tum(text, "x").unwrap();
        assert_eq!(t.len(), 2);
        assert_eq!(t.poses()[0].t, 0.5);
        let again = parse_tum(&format_tum(&t), "y").unwrap();
        assert_eq!(t, again);
    }

    #[test]
    fn errors_name_file_and_line() {
        let e = parse_tum("0 0 0 0 0 0 0 1\n1 2 3\n", "f.txt").unwrap_err();
        assert_eq!(
            e.to_string(),
            "f.txt:2: expected 8 fields (t tx ty tz qx qy qz qw), found 3"
        );
    }
}
