//! Seeded randomness: every sample of every sensor draws from its own ChaCha stream keyed by
//! (seed, sensor, index), so frames can be made in any order, in parallel, with the same bytes.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

/// The random stream of sample `index` of `stream` (a sensor or process name) under `seed`.
pub fn rng_for(seed: u64, stream: &str, index: u64) -> ChaCha8Rng {
    let mut h = splitmix(seed ^ 0x5bd1_e995);
    for b in stream.bytes() {
        h = splitmix(h ^ b as u64);
    }
    ChaCha8Rng::seed_from_u64(splitmix(h ^ splitmix(index)))
}

/// A standard normal draw times `std`.
pub fn gauss(rng: &mut impl Rng, std: f64) -> f64 {
    if std == 0.0 {
        return 0.0;
    }
    let z: f64 = rng.sample(StandardNormal);
    z * std
}

/// A normal draw of `std`, clipped at ±`clip`·std.
pub fn gauss_clipped(rng: &mut impl Rng, std: f64, clip: f64) -> f64 {
    gauss(rng, std).clamp(-clip * std, clip * std)
}

/// Three cheap zero-mean pixel-noise values of std `std` from one 64-bit draw (each the sum of
/// two 10-bit uniforms, a triangular distribution; used for image sensor noise).
pub fn pixel_noise3(rng: &mut impl Rng, std: f32) -> [f32; 3] {
    let r: u64 = rng.gen();
    // Sum of two U(-a, a) has variance 2a²/3.
    let a = std * 1.224_745;
    let u = |k: u32| ((r >> (10 * k)) & 1023) as f32 * (2.0 / 1023.0) - 1.0;
    [(u(0) + u(1)) * a, (u(2) + u(3)) * a, (u(4) + u(5)) * a]
}

fn splitmix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_are_reproducible_and_distinct() {
        let a: u64 = rng_for(7, "laser", 3).gen();
        assert_eq!(a, rng_for(7, "laser", 3).gen::<u64>());
        assert_ne!(a, rng_for(7, "laser", 4).gen::<u64>());
        assert_ne!(a, rng_for(7, "odom", 3).gen::<u64>());
        assert_ne!(a, rng_for(8, "laser", 3).gen::<u64>());
    }

    #[test]
    fn pixel_noise_has_the_configured_std() {
        let mut rng = rng_for(1, "px", 0);
        let n = 30000;
        let (mut s, mut s2) = (0.0f64, 0.0f64);
        for _ in 0..n {
            for v in pixel_noise3(&mut rng, 2.0) {
                s += v as f64;
                s2 += (v * v) as f64;
            }
        }
        let m = s / (3 * n) as f64;
        let sd = (s2 / (3 * n) as f64 - m * m).sqrt();
        assert!(
            m.abs() < 0.03 && (sd - 2.0).abs() < 0.05,
            "mean {m} std {sd}"
        );
    }
}
