//! Past the thesis: the closed-form planar hand-eye solution over all motion pairs, in the
//! spirit of Guo et al. 2012 and Censi et al. 2013.
//!
//! For a robot motion A (rotation R_A, translation t_A) and the camera's levelled motion B
//! between the same two instants, `A·ΔT = ΔT·B` gives `(R_A − I)·t − s·R(ψ)·t_B = −t_A`,
//! which is linear in (t_x, t_y, s·cos ψ, s·sin ψ): one least-squares solve gives the mount's
//! x, y, yaw and the camera trajectory's scale s.

use calib_geom::Pose2;
use nalgebra::{Matrix4, SymmetricEigen, Vector4};
use serde::{Deserialize, Serialize};

use crate::AlignError;

/// The closed-form answer.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PlanarHandEye {
    /// Mount x, metres.
    pub x: f64,
    /// Mount y, metres.
    pub y: f64,
    /// Mount yaw of the level camera frame, radians.
    pub yaw: f64,
    /// Factor turning camera translations into metres.
    pub scale: f64,
    /// RMS of the translation equations at the solution, metres.
    pub rms_m: f64,
    /// Motion pairs used.
    pub pairs: usize,
}

/// Index pairs (i, j) with `times[j] ≈ times[i] + gap` (within a quarter of the gap) for each gap.
pub fn motion_pairs(times: &[f64], gaps_s: &[f64]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    for &g in gaps_s {
        for (i, &t) in times.iter().enumerate() {
            let k = times.partition_point(|&s| s < t + g);
            let cand = [k.wrapping_sub(1), k]
                .into_iter()
                .filter(|&j| j > i && j < times.len());
            if let Some(j) = cand.min_by(|&a, &b| {
                (times[a] - t - g)
                    .abs()
                    .total_cmp(&(times[b] - t - g).abs())
            }) {
                if (times[j] - t - g).abs() <= 0.25 * g {
                    out.push((i, j));
                }
            }
        }
    }
    out
}

/// The two rows of the linear system for one motion pair: `(rows, rhs)`.
fn rows(a: &Pose2, b: &Pose2) -> ([[f64; 4]; 2], [f64; 2]) {
    let (s, c) = a.theta.sin_cos();
    (
        [[c - 1.0, -s, -b.x, b.y], [s, c - 1.0, -b.y, -b.x]],
        [-a.x, -a.y],
    )
}

/// Solves the planar hand-eye problem from synchronised robot and levelled camera poses
/// over the given motion pairs.
pub fn solve(
    robot: &[Pose2],
    camera: &[Pose2],
    pairs: &[(usize, usize)],
) -> Result<PlanarHandEye, AlignError> {
    if pairs.len() < 4 {
        return Err(AlignError::TooFewPoses {
            what: "closed-form hand-eye (motion pairs)",
            got: pairs.len(),
            need: 4,
        });
    }
    let mut ata = Matrix4::<f64>::zeros();
    let mut atb = Vector4::<f64>::zeros();
    let motions: Vec<(Pose2, Pose2)> = pairs
        .iter()
        .map(|&(i, j)| (robot[i].between(&robot[j]), camera[i].between(&camera[j])))
        .collect();
    for (a, b) in &motions {
        let (r, rhs) = rows(a, b);
        for k in 0..2 {
            let row = Vector4::from(r[k]);
            ata += row * row.transpose();
            atb += row * rhs[k];
        }
    }
    let eig = SymmetricEigen::new(ata);
    let (lo, hi) = (eig.eigenvalues.min(), eig.eigenvalues.max());
    if lo.is_nan() || lo <= 1e-10 * hi {
        return Err(AlignError::Degenerate {
            what: "closed-form hand-eye",
            reason:
                "the motion pairs do not determine x, y and yaw (no rotation or no translation)"
                    .into(),
        });
    }
    let u = ata
        .cholesky()
        .ok_or_else(|| AlignError::Solver("normal equations not positive definite".into()))?
        .solve(&atb);
    let sq: f64 = motions
        .iter()
        .map(|(a, b)| {
            let (r, rhs) = rows(a, b);
            (0..2)
                .map(|k| (Vector4::from(r[k]).dot(&u) - rhs[k]).powi(2))
                .sum::<f64>()
        })
        .sum();
    Ok(PlanarHandEye {
        x: u[0],
        y: u[1],
        yaw: u[3].atan2(u[2]),
        scale: u[2].hypot(u[3]),
        rms_m: (sq / (2 * motions.len()) as f64).sqrt(),
        pairs: motions.len(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use calib_geom::normalize_angle;

    fn drive(mount: &Pose2, cam_scale: f64) -> (Vec<f64>, Vec<Pose2>, Vec<Pose2>) {
        let t: Vec<f64> = (0..900).map(|k| k as f64 * 0.1).collect();
        let robot: Vec<Pose2> = t
            .iter()
            .map(|&s| crate::synth::path_pose(crate::synth::DrivePath::FigureEight, s))
            .collect();
        let cam = robot
            .iter()
            .map(|r| {
                let c = mount.inverse().compose(&robot[0].between(r)).compose(mount);
                Pose2::new(c.x * cam_scale, c.y * cam_scale, c.theta)
            })
            .collect();
        (t, robot, cam)
    }

    #[test]
    fn exact_mount_and_scale_from_noiseless_pairs() {
        let mount = Pose2::new(0.25, -0.12, 2.8);
        let (t, robot, cam) = drive(&mount, 1.02);
        let pairs = motion_pairs(&t, &[1.0, 2.0, 4.0]);
        assert!(pairs.len() > 2500, "{}", pairs.len());
        let h = solve(&robot, &cam, &pairs).unwrap();
        assert!(
            (h.x - 0.25).abs() < 1e-9 && (h.y + 0.12).abs() < 1e-9,
            "{h:?}"
        );
        assert!(normalize_angle(h.yaw - 2.8).abs() < 1e-9 && (h.scale - 1.0 / 1.02).abs() < 1e-9);
        assert!(h.rms_m < 1e-9);
    }

    #[test]
    fn pairs_have_the_asked_gaps_and_straight_drives_are_refused() {
        let t: Vec<f64> = (0..100).map(|k| k as f64 * 0.1).collect();
        let pairs = motion_pairs(&t, &[1.0]);
        assert_eq!(pairs.iter().filter(|&&(i, j)| j == i + 10).count(), 90);
        assert!(
            pairs
                .iter()
                .all(|&(i, j)| (t[j] - t[i] - 1.0).abs() <= 0.25 + 1e-9),
            "{pairs:?}"
        );
        let line: Vec<Pose2> = t.iter().map(|&s| Pose2::new(0.4 * s, 0.0, 0.0)).collect();
        assert!(matches!(
            solve(&line, &line, &pairs),
            Err(AlignError::Degenerate { .. })
        ));
    }
}
