//! Odometry drift injection, to turn a corrected log into a test of the filter.

use calib_geom::Pose2;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

/// Systematic and random odometry errors applied step by step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Drift {
    /// Scale error of travelled distance (0.02 = odometry reads 2 % long).
    pub scale: f64,
    /// Heading bias in radians per metre travelled (a wheel-diameter mismatch), default 0.01.
    pub heading_per_metre: f64,
    /// Standard deviation of the per-step distance noise, as a fraction of the step (default 0.01).
    pub translation_noise: f64,
    /// Standard deviation of the per-step heading noise in radians per √metre (default 0.005).
    pub rotation_noise: f64,
    /// Seed of the noise.
    pub seed: u64,
}

impl Default for Drift {
    fn default() -> Self {
        Self {
            scale: 0.02,
            heading_per_metre: 0.01,
            translation_noise: 0.01,
            rotation_noise: 0.005,
            seed: 1,
        }
    }
}

impl Drift {
    /// Replaces the odometry of every scan of `input` by its drifted version.
    pub fn apply_to(&self, input: &mut crate::SlamInput) {
        let odom: Vec<Pose2> = input.scans.iter().map(|s| s.odom).collect();
        for (s, o) in input.scans.iter_mut().zip(self.apply(&odom)) {
            s.odom = o;
        }
    }

    /// Re-integrates the odometry steps of `poses` with the errors: each step `(dx, dy, dθ)` becomes
    /// `((1+scale)(1+n_t)·dx, (1+scale)(1+n_t)·dy, dθ + heading_per_metre·d + n_r·√d)` with `d` the step
    /// length; the first pose is kept.
    pub fn apply(&self, poses: &[Pose2]) -> Vec<Pose2> {
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        let unit = Normal::new(0.0, 1.0).expect("unit normal");
        let mut out = Vec::with_capacity(poses.len());
        let Some(&first) = poses.first() else {
            return out;
        };
        let mut cur = first;
        out.push(cur);
        for w in poses.windows(2) {
            let s = w[0].between(&w[1]);
            let d = s.x.hypot(s.y);
            let k = (1.0 + self.scale) * (1.0 + self.translation_noise * unit.sample(&mut rng));
            let dth = s.theta
                + self.heading_per_metre * d
                + self.rotation_noise * d.sqrt() * unit.sample(&mut rng);
            cur = cur.compose(&Pose2::new(k * s.x, k * s.y, dth));
            out.push(cur);
        }
        out
    }
}
