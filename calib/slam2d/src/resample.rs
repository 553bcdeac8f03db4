//! Importance weights, the effective sample size and low-variance resampling.

use rand::Rng;

/// Normalised weights from log-weights, smoothed as GMapping does: `w ∝ exp(gain·(l − max l))`.
pub fn normalized_weights(log_w: &[f64], gain: f64) -> Vec<f64> {
    let max = log_w.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let w: Vec<f64> = log_w.iter().map(|l| (gain * (l - max)).exp()).collect();
    let sum: f64 = w.iter().sum();
    w.into_iter().map(|x| x / sum).collect()
}

/// Effective number of particles `1 / Σ wᵢ²` of normalised weights.
pub fn neff(w: &[f64]) -> f64 {
    1.0 / w.iter().map(|x| x * x).sum::<f64>()
}

/// Low-variance (systematic) resampling: one uniform offset, `w.len()` equally spaced pointers.
/// Returns the parent index of each new particle, in increasing order.
pub fn low_variance(w: &[f64], rng: &mut impl Rng) -> Vec<usize> {
    let n = w.len();
    let step = 1.0 / n as f64;
    let mut target = step * rng.gen::<f64>();
    let mut cum = 0.0;
    let mut out = Vec::with_capacity(n);
    for (i, &wi) in w.iter().enumerate() {
        cum += wi;
        while cum > target && out.len() < n {
            out.push(i);
            target += step;
        }
    }
    while out.len() < n {
        out.push(n - 1); // rounding left the last pointer beyond the sum
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn resampling_keeps_proportions() {
        let w = normalized_weights(&[0.0, (3.0f64).ln(), f64::NEG_INFINITY, 0.0], 1.0);
        assert!((w[1] - 0.6).abs() < 1e-12 && w[2] == 0.0);
        assert!((neff(&w) - 1.0 / (0.04 + 0.36 + 0.04)).abs() < 1e-9);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let w10: Vec<f64> = (0..10).map(|i| if i < 5 { 0.02 } else { 0.18 }).collect();
        let idx = low_variance(&w10, &mut rng);
        assert_eq!(idx.len(), 10);
        // systematic resampling: each parent gets floor or ceil of n·w copies
        for (i, wi) in w10.iter().enumerate() {
            let c = idx.iter().filter(|&&j| j == i).count() as f64;
            assert!((c - 10.0 * wi).abs() < 1.0, "parent {i}: {c}");
        }
    }
}
