//! Step 5, the thesis's optimiser: particle swarm optimisation of the planar mount
//! (x, y, yaw) under the translation part of the hand-eye constraint.

use calib_geom::Pose2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::PsoConfig;

/// The swarm's answer and how it got there.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PsoResult {
    /// Best (x m, y m, yaw rad) found.
    pub best: [f64; 3],
    /// Its cost.
    pub cost: f64,
    /// The swarm's best cost after each iteration (non-increasing).
    pub history: Vec<f64>,
}

/// The thesis cost of a planar mount: the sum over time steps of the distance between the
/// robot's translation (relative to its first pose) and the translation of
/// `ΔT · T_cam(k) · ΔT⁻¹`; rotations are ignored, as in the thesis.
pub fn thesis_cost(robot: &[Pose2], camera: &[Pose2], mount: &Pose2) -> f64 {
    ThesisCost::new(robot, camera).eval(mount)
}

/// [`thesis_cost`] with the per-pose sines and cosines computed once, for the swarm.
pub struct ThesisCost {
    /// Per time step: robot x, y; camera x, y; cos and sin of the camera's heading.
    terms: Vec<[f64; 6]>,
}

impl ThesisCost {
    /// Prepares the cost of synchronised planar motions (both relative to their first pose).
    pub fn new(robot: &[Pose2], camera: &[Pose2]) -> Self {
        Self {
            terms: robot
                .iter()
                .zip(camera)
                .map(|(a, b)| [a.x, a.y, b.x, b.y, b.theta.cos(), b.theta.sin()])
                .collect(),
        }
    }

    /// The cost of a mount. `ΔT·B·ΔT⁻¹` has translation `R·t_B + (I − R_B)·t` in the plane.
    pub fn eval(&self, mount: &Pose2) -> f64 {
        let (s, c) = mount.theta.sin_cos();
        let (tx, ty) = (mount.x, mount.y);
        self.terms
            .iter()
            .map(|&[ax, ay, bx, by, cb, sb]| {
                let px = c * bx - s * by + (1.0 - cb) * tx + sb * ty;
                let py = s * bx + c * by - sb * tx + (1.0 - cb) * ty;
                ((ax - px).powi(2) + (ay - py).powi(2)).sqrt()
            })
            .sum()
    }
}

/// Minimises `cost` over three parameters with a seeded global-best swarm. Particles start
/// uniformly in `center ± half_width`; velocities are clamped to `half_width` per iteration.
pub fn minimize(
    cost: impl Fn(&[f64; 3]) -> f64,
    center: [f64; 3],
    half_width: [f64; 3],
    cfg: &PsoConfig,
) -> PsoResult {
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    let mut unit = move || rng.gen_range(-1.0..1.0);
    let mut pos: Vec<[f64; 3]> = (0..cfg.swarm_size)
        .map(|_| std::array::from_fn(|d| center[d] + half_width[d] * unit()))
        .collect();
    let mut vel: Vec<[f64; 3]> = (0..cfg.swarm_size)
        .map(|_| std::array::from_fn(|d| 0.1 * half_width[d] * unit()))
        .collect();
    let mut own_best = pos.clone();
    let mut own_cost: Vec<f64> = pos.iter().map(&cost).collect();
    let first = (0..pos.len())
        .min_by(|&a, &b| own_cost[a].total_cmp(&own_cost[b]))
        .unwrap_or(0);
    let (mut best, mut best_cost) = (own_best[first], own_cost[first]);
    let mut history = Vec::with_capacity(cfg.iterations);
    for _ in 0..cfg.iterations {
        for p in 0..pos.len() {
            for d in 0..3 {
                let (r1, r2) = (0.5 * (unit() + 1.0), 0.5 * (unit() + 1.0));
                let v = cfg.inertia * vel[p][d]
                    + cfg.cognitive * r1 * (own_best[p][d] - pos[p][d])
                    + cfg.social * r2 * (best[d] - pos[p][d]);
                vel[p][d] = v.clamp(-half_width[d], half_width[d]);
                pos[p][d] += vel[p][d];
            }
            let c = cost(&pos[p]);
            if c < own_cost[p] {
                own_cost[p] = c;
                own_best[p] = pos[p];
                if c < best_cost {
                    best_cost = c;
                    best = pos[p];
                }
            }
        }
        history.push(best_cost);
    }
    PsoResult {
        best,
        cost: best_cost,
        history,
    }
}

/// The thesis step: x, y around 0 and yaw around the initial yaw, under [`thesis_cost`].
pub fn thesis_pso(
    robot: &[Pose2],
    camera: &[Pose2],
    initial_yaw: f64,
    cfg: &PsoConfig,
) -> PsoResult {
    let step = robot.len().div_ceil(cfg.max_poses.max(1)).max(1);
    let r: Vec<Pose2> = robot.iter().step_by(step).copied().collect();
    let c: Vec<Pose2> = camera.iter().step_by(step).copied().collect();
    let hw = [cfg.init_xy_m, cfg.init_xy_m, cfg.init_yaw_deg.to_radians()];
    let cost = ThesisCost::new(&r, &c);
    minimize(
        |m| {
            cost.eval(&Pose2 {
                x: m[0],
                y: m[1],
                theta: m[2],
            })
        },
        [0.0, 0.0, initial_yaw],
        hw,
        cfg,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use calib_geom::normalize_angle;

    #[test]
    fn finds_the_minimum_of_a_bowl_and_keeps_a_monotone_history() {
        let cfg = PsoConfig::default();
        let r = minimize(
            |p| (p[0] - 0.3).powi(2) + (p[1] + 0.2).powi(2) + 3.0 * (p[2] - 1.0).powi(2),
            [0.0; 3],
            [1.0; 3],
            &cfg,
        );
        assert!(
            (r.best[0] - 0.3).abs() < 1e-6
                && (r.best[1] + 0.2).abs() < 1e-6
                && (r.best[2] - 1.0).abs() < 1e-6
        );
        assert_eq!(r.history.len(), cfg.iterations);
        assert!(r.history.windows(2).all(|w| w[1] <= w[0]));
        let again = minimize(
            |p| (p[0] - 0.3).powi(2) + (p[1] + 0.2).powi(2) + 3.0 * (p[2] - 1.0).powi(2),
            [0.0; 3],
            [1.0; 3],
            &cfg,
        );
        assert_eq!(r, again, "seeded: the same numbers every run");
    }

    #[test]
    fn thesis_pso_recovers_an_exact_planar_mount() {
        let robot: Vec<Pose2> = (0..600)
            .map(|k| crate::synth::path_pose(crate::synth::DrivePath::FigureEight, k as f64 * 0.3))
            .collect();
        let rel: Vec<Pose2> = robot.iter().map(|r| robot[0].between(r)).collect();
        let mount = Pose2::new(0.25, -0.12, -0.35);
        let cam: Vec<Pose2> = rel
            .iter()
            .map(|a| mount.inverse().compose(a).compose(&mount))
            .collect();
        assert!(thesis_cost(&rel, &cam, &mount) < 1e-9);
        // The fast form equals the pose-composition form of the constraint.
        let other = Pose2::new(0.4, 0.3, 1.0);
        let slow: f64 = rel
            .iter()
            .zip(&cam)
            .map(|(a, b)| {
                let p = other.compose(b).compose(&other.inverse());
                (a.x - p.x).hypot(a.y - p.y)
            })
            .sum();
        assert!((thesis_cost(&rel, &cam, &other) - slow).abs() < 1e-9 * slow);
        let r = thesis_pso(&rel, &cam, -0.3, &PsoConfig::default());
        assert!(
            (r.best[0] - 0.25).abs() < 1e-4 && (r.best[1] + 0.12).abs() < 1e-4,
            "{:?}",
            r.best
        );
        assert!(normalize_angle(r.best[2] + 0.35).abs() < 1e-5);
    }
}
