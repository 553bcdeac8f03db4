//! Step 4, the initial yaw (thesis Fig. 4.10): the direction between the two camera positions
//! farthest apart against the direction between the robot positions at the same times.

use calib_geom::{normalize_angle, Pose2};

use crate::AlignError;

/// Indices of the two points farthest apart. They lie on the convex hull, so the hull is built
/// first (monotone chain, O(n log n)) and only its vertices are compared.
pub fn farthest_pair(points: &[Pose2]) -> Option<(usize, usize)> {
    let hull = convex_hull(points);
    let d2 = |a: usize, b: usize| {
        (points[a].x - points[b].x).powi(2) + (points[a].y - points[b].y).powi(2)
    };
    let mut best: Option<((usize, usize), f64)> = None;
    for (k, &a) in hull.iter().enumerate() {
        for &b in &hull[k + 1..] {
            let d = d2(a, b);
            if best.is_none_or(|(_, bd)| d > bd) {
                best = Some(((a.min(b), a.max(b)), d));
            }
        }
    }
    best.map(|(pair, _)| pair)
}

/// Indices of the convex hull's vertices (Andrew's monotone chain); all points when fewer than 3.
fn convex_hull(points: &[Pose2]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..points.len()).collect();
    idx.sort_by(|&a, &b| {
        points[a]
            .x
            .total_cmp(&points[b].x)
            .then(points[a].y.total_cmp(&points[b].y))
    });
    if idx.len() < 3 {
        return idx;
    }
    let cross = |o: usize, a: usize, b: usize| {
        (points[a].x - points[o].x) * (points[b].y - points[o].y)
            - (points[a].y - points[o].y) * (points[b].x - points[o].x)
    };
    let mut hull: Vec<usize> = Vec::with_capacity(2 * idx.len());
    for pass in [idx.clone(), idx.iter().rev().copied().collect()] {
        let start = hull.len();
        for &p in &pass {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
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
    fn hull_search_matches_the_exhaustive_search() {
        let pts: Vec<Pose2> = (0..500)
            .map(|k| crate::synth::path_pose(crate::synth::DrivePath::FigureEight, k as f64 * 0.37))
            .collect();
        let d2 = |a: usize, b: usize| (pts[a].x - pts[b].x).powi(2) + (pts[a].y - pts[b].y).powi(2);
        let brute = (0..pts.len())
            .flat_map(|i| (i + 1..pts.len()).map(move |j| (i, j)))
            .map(|(i, j)| d2(i, j))
            .fold(0.0, f64::max);
        let (a, b) = farthest_pair(&pts).unwrap();
        assert_eq!(d2(a, b), brute);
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
