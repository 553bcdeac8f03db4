//! Past the thesis: robust nonlinear least squares over the mount's x, y, yaw, roll, pitch,
//! the time offset between the trajectories and the camera trajectory's scale, with the
//! rotation residuals included (Levenberg–Marquardt from the `levenberg-marquardt` crate,
//! Huber weights by iteratively reweighted least squares). z is fixed: planar motion cannot
//! determine it.
//!
//! For each motion pair (i, j) of camera stamps, A is the robot's motion between
//! `t_i + dt` and `t_j + dt` (interpolated) and B the camera's motion with its translation
//! times the scale; the residuals are `(t(A·ΔT) − t(ΔT·B)) / scale` over σ_t and
//! `log(ΔT⁻¹·A·ΔT·B⁻¹)` over σ_r.

use calib_geom::{pose_from_xyz_rpy, Pose3, Trajectory};
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{DMatrix, DVector, Dyn, Owned, Vector3};

use crate::handeye_planar::motion_pairs;
use crate::{AlignError, RefineConfig};

/// Names of the refined parameters, in the order of the parameter vector.
pub const PARAM_NAMES: [&str; 7] = ["x", "y", "yaw", "roll", "pitch", "time_offset", "scale"];
/// Index of the time offset in the parameter vector.
pub const DT: usize = 5;
/// Index of the scale in the parameter vector.
pub const SCALE: usize = 6;
/// Finite-difference steps of the parameters (m, m, rad, rad, rad, s, 1).
const STEPS: [f64; 7] = [1e-6, 1e-6, 1e-7, 1e-7, 1e-7, 1e-5, 1e-7];

/// The refinement's data: thinned camera poses (body frame), their stamps, the motion pairs.
#[derive(Debug, Clone)]
pub struct RefineData<'a> {
    robot: &'a Trajectory,
    times: Vec<f64>,
    camera: Vec<Pose3>,
    /// Motion pairs (i, j) into `times`.
    pub pairs: Vec<(usize, usize)>,
    z: f64,
    free: Vec<usize>,
    sigma_t: f64,
    sigma_r: f64,
}

/// A refinement's answer.
#[derive(Debug, Clone, PartialEq)]
pub struct RefineResult {
    /// x, y, yaw, roll, pitch, time offset, scale (see [`PARAM_NAMES`]).
    pub params: [f64; 7],
    /// Which parameters were estimated (the others kept their start values).
    pub free: [bool; 7],
    /// Covariance from `σ²·(JᵀWJ)⁻¹`, zero rows for fixed parameters.
    pub covariance: [[f64; 7]; 7],
    /// Huber weights per pair (translation, rotation) at the end.
    pub weights: Vec<[f64; 2]>,
    /// RMS translation residual, metres.
    pub rms_translation_m: f64,
    /// RMS rotation residual, degrees.
    pub rms_rotation_deg: f64,
    /// Fraction of residual blocks with full weight.
    pub inlier_fraction: f64,
}

impl<'a> RefineData<'a> {
    /// Prepares the refinement: camera poses are thinned to `cfg.max_rate_hz` and the pairs
    /// kept whose instants stay inside the robot's span for any offset within bounds.
    pub fn new(
        robot: &'a Trajectory,
        times: &[f64],
        camera: &[Pose3],
        z: f64,
        cfg: &RefineConfig,
    ) -> Result<Self, AlignError> {
        let span = robot.span().ok_or(AlignError::TooFewPoses {
            what: "refinement (robot poses)",
            got: 0,
            need: 2,
        })?;
        let rate = if times.len() > 1 {
            (times.len() - 1) as f64 / (times[times.len() - 1] - times[0])
        } else {
            1.0
        };
        let step = (rate / cfg.max_rate_hz - 1e-6).ceil().max(1.0) as usize;
        let times: Vec<f64> = times.iter().step_by(step).copied().collect();
        let camera: Vec<Pose3> = camera.iter().step_by(step).copied().collect();
        let margin = if cfg.estimate_time_offset {
            cfg.max_time_offset_s
        } else {
            0.0
        };
        let inside = |t: f64| t - margin >= span.0 && t + margin <= span.1;
        let pairs: Vec<(usize, usize)> = motion_pairs(&times, &cfg.pair_gaps_s)
            .into_iter()
            .filter(|&(i, j)| inside(times[i]) && inside(times[j]))
            .collect();
        if pairs.len() < 10 {
            return Err(AlignError::TooFewPoses {
                what: "refinement (motion pairs)",
                got: pairs.len(),
                need: 10,
            });
        }
        let mut free = vec![0, 1, 2, 3, 4];
        if cfg.estimate_time_offset {
            free.push(DT);
        }
        if cfg.estimate_scale {
            free.push(SCALE);
        }
        Ok(Self {
            robot,
            times,
            camera,
            pairs,
            z,
            free,
            sigma_t: cfg.sigma_translation_m,
            sigma_r: cfg.sigma_rotation_deg.to_radians(),
        })
    }

    /// The mount a parameter vector describes.
    pub fn mount(&self, p: &[f64; 7]) -> Pose3 {
        pose_from_xyz_rpy([p[0], p[1], self.z], [p[3], p[4], p[2]])
    }

    /// The robot's motions over the pairs `sel` for a time offset `dt` (each robot pose
    /// interpolated once, then the pairs composed).
    fn robot_motions(&self, dt: f64, sel: &[usize]) -> Vec<Pose3> {
        let (t0, t1) = self.robot.span().unwrap_or((0.0, 0.0));
        let poses: Vec<Pose3> = self
            .times
            .iter()
            .map(|t| {
                self.robot
                    .pose_at((t + dt).clamp(t0, t1))
                    .unwrap_or_else(Pose3::identity)
            })
            .collect();
        sel.iter()
            .map(|&k| {
                let (i, j) = self.pairs[k];
                poses[i].inverse() * poses[j]
            })
            .collect()
    }

    /// The two normalised residual 3-vectors of pair `k` for robot motion `a`.
    ///
    /// The translation residual is divided by the scale, i.e. measured in camera units: the
    /// camera's noise then enters it unscaled, and shrinking the scale cannot shrink the noise
    /// term (which biases a scale fitted in metres low by about σ²/|t_B|², errors in variables).
    fn pair_residual(&self, mount: &Pose3, scale: f64, k: usize, a: &Pose3) -> [Vector3<f64>; 2] {
        let (i, j) = self.pairs[k];
        let mut b = self.camera[i].inverse() * self.camera[j];
        b.translation.vector *= scale;
        let rt = ((a * mount).translation.vector - (mount * b).translation.vector) / scale;
        let rr = (mount.rotation.inverse() * a.rotation * mount.rotation * b.rotation.inverse())
            .scaled_axis();
        [rt / self.sigma_t, rr / self.sigma_r]
    }

    /// All weighted residuals over the pairs `sel`, given the robot motions of those pairs.
    fn residuals(
        &self,
        p: &[f64; 7],
        sel: &[usize],
        motions: &[Pose3],
        w: &[[f64; 2]],
    ) -> DVector<f64> {
        let mount = self.mount(p);
        let mut out = DVector::zeros(6 * sel.len());
        for (n, (&k, a)) in sel.iter().zip(motions).enumerate() {
            let [rt, rr] = self.pair_residual(&mount, p[SCALE], k, a);
            let (wt, wr) = (w[n][0].sqrt(), w[n][1].sqrt());
            out.fixed_rows_mut::<3>(6 * n).copy_from(&(rt * wt));
            out.fixed_rows_mut::<3>(6 * n + 3).copy_from(&(rr * wr));
        }
        out
    }

    /// Huber weights of the residual blocks at `p` for all pairs, and the fraction at full weight.
    fn huber_weights(&self, p: &[f64; 7], k: f64) -> (Vec<[f64; 2]>, f64) {
        let all: Vec<usize> = (0..self.pairs.len()).collect();
        let motions = self.robot_motions(p[DT], &all);
        let mount = self.mount(p);
        let w: Vec<[f64; 2]> = all
            .iter()
            .zip(&motions)
            .map(|(&i, a)| {
                self.pair_residual(&mount, p[SCALE], i, a).map(|r| {
                    if r.norm() <= k {
                        1.0
                    } else {
                        k / r.norm()
                    }
                })
            })
            .collect();
        let full = w.iter().flatten().filter(|&&x| x == 1.0).count() as f64 / (2 * w.len()) as f64;
        (w, full)
    }

    /// Solves the weighted problem over the pairs `sel` (with their weights) from `start`.
    pub fn solve(
        &self,
        start: [f64; 7],
        sel: &[usize],
        weights: &[[f64; 2]],
        patience: usize,
    ) -> Result<[f64; 7], AlignError> {
        let problem = Problem::new(self, start, sel.to_vec(), weights.to_vec());
        let (done, report) = LevenbergMarquardt::new()
            .with_patience(patience)
            .minimize(problem);
        if report.termination.was_usage_issue()
            || matches!(
                report.termination,
                levenberg_marquardt::TerminationReason::Numerical(_)
            )
        {
            return Err(AlignError::Solver(format!("{:?}", report.termination)));
        }
        Ok(done.full)
    }

    /// The weighted residuals and their Jacobian (free parameters as columns) over all pairs
    /// at `p`; rows `6k..6k+6` belong to pair `k`.
    pub fn linearize(
        &self,
        p: [f64; 7],
        weights: &[[f64; 2]],
    ) -> Result<(DVector<f64>, DMatrix<f64>), AlignError> {
        let sel: Vec<usize> = (0..self.pairs.len()).collect();
        let problem = Problem::new(self, p, sel, weights.to_vec());
        let r = problem
            .residuals()
            .ok_or_else(|| AlignError::Solver("non-finite residuals".into()))?;
        let j = problem
            .jacobian()
            .ok_or_else(|| AlignError::Solver("non-finite Jacobian".into()))?;
        Ok((r, j))
    }

    /// Covariance `σ²·(JᵀWJ)⁻¹` of the free parameters at `p`, σ² the weighted residual variance;
    /// infinite variances when the information matrix is singular.
    fn covariance(&self, p: [f64; 7], weights: &[[f64; 2]]) -> Result<[[f64; 7]; 7], AlignError> {
        let (r, j) = self.linearize(p, weights)?;
        let dof = (r.len() as f64 - self.free.len() as f64).max(1.0);
        let var = r.norm_squared() / dof;
        let info = j.transpose() * &j;
        let mut cov = [[0.0; 7]; 7];
        // A singular information matrix: the drive does not determine every parameter.
        let Some(inv) = info.try_inverse() else {
            for &i in &self.free {
                cov[i][i] = f64::INFINITY;
            }
            return Ok(cov);
        };
        for (a, &pa) in self.free.iter().enumerate() {
            for (b, &pb) in self.free.iter().enumerate() {
                cov[pa][pb] = inv[(a, b)] * var;
            }
        }
        Ok(cov)
    }

    /// Indices of the free parameters, in the Jacobian's column order.
    pub fn free_indices(&self) -> &[usize] {
        &self.free
    }

    /// Camera stamp of thinned pose `i`.
    pub fn time_of(&self, i: usize) -> f64 {
        self.times[i]
    }

    /// Which parameters are estimated.
    pub fn free(&self) -> [bool; 7] {
        std::array::from_fn(|i| self.free.contains(&i))
    }
}

/// Runs the IRLS loop from `start` and returns the estimate with its covariance.
pub fn refine(
    data: &RefineData,
    start: [f64; 7],
    cfg: &RefineConfig,
) -> Result<RefineResult, AlignError> {
    let all: Vec<usize> = (0..data.pairs.len()).collect();
    let mut weights = vec![[1.0, 1.0]; all.len()];
    let mut p = start;
    let mut inlier_fraction = 1.0;
    for _ in 0..cfg.irls_rounds.max(1) {
        p = data.solve(p, &all, &weights, 100)?;
        (weights, inlier_fraction) = data.huber_weights(&p, cfg.huber_k);
    }
    let covariance = data.covariance(p, &weights)?;
    let motions = data.robot_motions(p[DT], &all);
    let mount = data.mount(&p);
    let (mut st, mut sr) = (0.0, 0.0);
    for (&k, a) in all.iter().zip(&motions) {
        let [rt, rr] = data.pair_residual(&mount, p[SCALE], k, a);
        st += (rt * data.sigma_t).norm_squared();
        sr += (rr * data.sigma_r).norm_squared();
    }
    let n = all.len() as f64;
    Ok(RefineResult {
        params: p,
        free: data.free(),
        covariance,
        weights,
        rms_translation_m: (st / n).sqrt(),
        rms_rotation_deg: (sr / n).sqrt().to_degrees(),
        inlier_fraction,
    })
}

/// The least-squares problem handed to the solver: the free parameters of `full`.
struct Problem<'a, 'b> {
    data: &'b RefineData<'a>,
    full: [f64; 7],
    sel: Vec<usize>,
    weights: Vec<[f64; 2]>,
    motions: Vec<Pose3>,
}

impl<'a, 'b> Problem<'a, 'b> {
    fn new(
        data: &'b RefineData<'a>,
        full: [f64; 7],
        sel: Vec<usize>,
        weights: Vec<[f64; 2]>,
    ) -> Self {
        let motions = data.robot_motions(full[DT], &sel);
        Self {
            data,
            full,
            sel,
            weights,
            motions,
        }
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Problem<'_, '_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, x: &DVector<f64>) {
        let old_dt = self.full[DT];
        for (k, &i) in self.data.free.iter().enumerate() {
            self.full[i] = x[k];
        }
        if self.full[DT] != old_dt {
            self.motions = self.data.robot_motions(self.full[DT], &self.sel);
        }
    }

    fn params(&self) -> DVector<f64> {
        DVector::from_iterator(
            self.data.free.len(),
            self.data.free.iter().map(|&i| self.full[i]),
        )
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        let r = self
            .data
            .residuals(&self.full, &self.sel, &self.motions, &self.weights);
        r.iter().all(|v| v.is_finite()).then_some(r)
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let base = self.residuals()?;
        let mut j = DMatrix::zeros(base.len(), self.data.free.len());
        for (col, &i) in self.data.free.iter().enumerate() {
            let mut p = self.full;
            p[i] += STEPS[i];
            let shifted;
            let motions = if i == DT {
                shifted = self.data.robot_motions(p[DT], &self.sel);
                &shifted
            } else {
                &self.motions
            };
            let r = self.data.residuals(&p, &self.sel, motions, &self.weights);
            j.set_column(col, &((r - &base) / STEPS[i]));
        }
        Some(j)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optical::optical_to_body;
    use crate::synth::{synthesize, SynthConfig};
    use calib_geom::rpy_of;

    fn data_of(d: &crate::synth::SynthDrive) -> (Vec<f64>, Vec<Pose3>) {
        let cam = optical_to_body(&d.camera_optical);
        (
            cam.poses().iter().map(|p| p.t).collect(),
            cam.poses().iter().map(|p| p.pose).collect(),
        )
    }

    #[test]
    fn converges_to_the_exact_mount_offset_and_scale_from_a_perturbed_start() {
        let d = synthesize(&SynthConfig {
            duration_s: 90.0,
            time_offset_s: 0.02,
            camera_scale: 1.01,
            ..SynthConfig::default()
        });
        let (t, cam) = data_of(&d);
        let cfg = RefineConfig::default();
        let data = RefineData::new(&d.robot, &t, &cam, d.mount.translation.z, &cfg).unwrap();
        let rpy = rpy_of(&d.mount);
        let m = d.mount.translation.vector;
        let start = [
            m.x + 0.05,
            m.y - 0.05,
            rpy[2] + 0.05,
            rpy[0] - 0.03,
            rpy[1] + 0.03,
            0.0,
            1.0,
        ];
        let r = refine(&data, start, &cfg).unwrap();
        let p = r.params;
        assert!(
            (p[0] - m.x).abs() < 1e-6 && (p[1] - m.y).abs() < 1e-6,
            "{p:?}"
        );
        for (a, b) in [(p[2], rpy[2]), (p[3], rpy[0]), (p[4], rpy[1])] {
            assert!((a - b).abs() < 1e-7, "{a} vs {b}");
        }
        assert!(
            (p[DT] - 0.02).abs() < 1e-5 && (p[SCALE] - 1.0 / 1.01).abs() < 1e-7,
            "{p:?}"
        );
        assert!(r.rms_translation_m < 1e-6 && r.inlier_fraction == 1.0);
    }

    #[test]
    fn huber_weights_tame_outlier_poses() {
        let d = synthesize(&SynthConfig {
            duration_s: 90.0,
            noise_translation_m: 0.01,
            noise_rotation_deg: 0.2,
            seed: 5,
            ..SynthConfig::default()
        });
        let (t, mut cam) = data_of(&d);
        // Tracking glitches: every 97th pose jumps 30 cm.
        for k in (50..cam.len()).step_by(97) {
            cam[k].translation.vector += Vector3::new(0.3, -0.2, 0.1);
        }
        let cfg = RefineConfig::default();
        let data = RefineData::new(&d.robot, &t, &cam, d.mount.translation.z, &cfg).unwrap();
        let rpy = rpy_of(&d.mount);
        let m = d.mount.translation.vector;
        let r = refine(&data, [m.x, m.y, rpy[2], rpy[0], rpy[1], 0.0, 1.0], &cfg).unwrap();
        assert!(
            (r.params[0] - m.x).hypot(r.params[1] - m.y) < 0.01,
            "{:?}",
            r.params
        );
        assert!(r.inlier_fraction < 0.99, "glitches are down-weighted");
        // The covariance is positive on the free diagonal.
        assert!((0..7).all(|i| r.covariance[i][i] > 0.0));
    }
}
