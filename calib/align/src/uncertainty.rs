//! Past the thesis: the uncertainty of the refined parameters, from the refinement's
//! covariance and from a bootstrap over drive segments (which also sees the correlation
//! between neighbouring poses that the covariance ignores).

use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::refine::{RefineData, RefineResult};
use crate::{AlignError, UncertaintyConfig};

/// Standard deviations of the seven refined parameters (see `refine::PARAM_NAMES`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Uncertainty {
    /// From the covariance `σ²·(JᵀWJ)⁻¹`.
    pub covariance: [f64; 7],
    /// From the bootstrap over segments, when it ran.
    pub bootstrap: Option<[f64; 7]>,
    /// The larger of the two per parameter: what is reported.
    pub std: [f64; 7],
}

/// Square roots of the covariance's diagonal.
pub fn covariance_std(r: &RefineResult) -> [f64; 7] {
    std::array::from_fn(|i| r.covariance[i][i].max(0.0).sqrt())
}

/// Cuts the drive into `cfg.segments` time segments and resamples them with replacement.
/// Each resample is solved by one Gauss–Newton step from the solution (a linearised
/// bootstrap: the residuals and Jacobian are computed once, per-segment normal equations
/// summed per resample), and each parameter's spread over the resamples is returned.
pub fn bootstrap_segments(
    data: &RefineData,
    solution: &RefineResult,
    cfg: &UncertaintyConfig,
) -> Result<[f64; 7], AlignError> {
    let k = cfg.segments.max(2);
    let pair_t: Vec<f64> = data.pairs.iter().map(|&(i, _)| data.time_of(i)).collect();
    let times = pair_t
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &t| {
            (a.min(t), b.max(t))
        });
    let span = (times.1 - times.0).max(1e-9);
    let (r, j) = data.linearize(solution.params, &solution.weights)?;
    let n = j.ncols();
    let mut normal: Vec<(DMatrix<f64>, DVector<f64>)> =
        vec![(DMatrix::zeros(n, n), DVector::zeros(n)); k];
    for (p, &t) in pair_t.iter().enumerate() {
        let s = (((t - times.0) / span * k as f64) as usize).min(k - 1);
        let jp = j.rows(6 * p, 6);
        normal[s].0 += jp.transpose() * jp;
        normal[s].1 += jp.transpose() * r.rows(6 * p, 6);
    }
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    let mut runs: Vec<DVector<f64>> = Vec::with_capacity(cfg.bootstrap);
    for _ in 0..cfg.bootstrap {
        let (mut h, mut g) = (DMatrix::zeros(n, n), DVector::zeros(n));
        for _ in 0..k {
            let s = rng.gen_range(0..k);
            h += &normal[s].0;
            g += &normal[s].1;
        }
        if let Some(step) = h.cholesky().map(|c| -c.solve(&g)) {
            runs.push(step);
        }
    }
    if runs.len() < 2 {
        return Err(AlignError::Degenerate {
            what: "bootstrap",
            reason: "too few resamples determine the parameters".into(),
        });
    }
    let m = runs.len() as f64;
    let mut out = [0.0; 7];
    for (col, &i) in data.free_indices().iter().enumerate() {
        let mean = runs.iter().map(|d| d[col]).sum::<f64>() / m;
        out[i] = (runs.iter().map(|d| (d[col] - mean).powi(2)).sum::<f64>() / (m - 1.0)).sqrt();
    }
    Ok(out)
}

/// Both estimates combined: the larger spread of each parameter is reported.
pub fn combine(covariance: [f64; 7], bootstrap: Option<[f64; 7]>) -> Uncertainty {
    let std = std::array::from_fn(|i| bootstrap.map_or(covariance[i], |b| b[i].max(covariance[i])));
    Uncertainty {
        covariance,
        bootstrap,
        std,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optical::optical_to_body;
    use crate::refine::refine;
    use crate::synth::{synthesize, SynthConfig};
    use crate::RefineConfig;
    use calib_geom::rpy_of;

    #[test]
    fn spread_matches_the_scatter_of_independent_noisy_runs() {
        let cfg = RefineConfig::default();
        let mut errors: Vec<f64> = Vec::new();
        let mut reported: Vec<f64> = Vec::new();
        for seed in 0..4 {
            let d = synthesize(&SynthConfig {
                duration_s: 90.0,
                noise_translation_m: 0.01,
                noise_rotation_deg: 0.2,
                seed,
                ..SynthConfig::default()
            });
            let cam = optical_to_body(&d.camera_optical);
            let t: Vec<f64> = cam.poses().iter().map(|p| p.t).collect();
            let poses: Vec<_> = cam.poses().iter().map(|p| p.pose).collect();
            let data = RefineData::new(&d.robot, &t, &poses, d.mount.translation.z, &cfg).unwrap();
            let rpy = rpy_of(&d.mount);
            let m = d.mount.translation.vector;
            let r = refine(&data, [m.x, m.y, rpy[2], rpy[0], rpy[1], 0.0, 1.0], &cfg).unwrap();
            let b = bootstrap_segments(&data, &r, &UncertaintyConfig::default()).unwrap();
            let u = combine(covariance_std(&r), Some(b));
            errors.push(r.params[0] - m.x);
            reported.push(u.std[0]);
            assert!(u.std.iter().zip(r.free).all(|(s, f)| !f || *s > 0.0));
        }
        // The reported spread is the right order: errors within 4 sigma, sigma not absurdly large.
        for (e, s) in errors.iter().zip(&reported) {
            assert!(e.abs() < 4.0 * s && *s < 0.01, "error {e} vs std {s}");
        }
    }
}
