//! `e^x` for the beam scores, inlined: `x = (64·m + j)·ln 2 / 64 + r` with `|r| ≤ ln 2 / 128`,
//! `e^x = 2^m · 2^(j/64) · e^r`, `e^r` by its Taylor series to `r⁵` (relative error < 1e-15
//! before rounding); the 64 powers `2^(j/64)` are tabulated once.

use std::sync::OnceLock;

/// `2^(j/64)` for `j` in 0..64.
fn powers() -> &'static [f64; 64] {
    static P: OnceLock<[f64; 64]> = OnceLock::new();
    P.get_or_init(|| std::array::from_fn(|j| (j as f64 / 64.0).exp2()))
}

/// Evaluates `e^x` for `x ≤ 0`, within a few ulp; 0 below −708.
#[derive(Clone, Copy)]
pub struct ExpNeg {
    powers: &'static [f64; 64],
}

impl Default for ExpNeg {
    fn default() -> Self {
        Self { powers: powers() }
    }
}

impl ExpNeg {
    /// `e^x` for `x ≤ 0`.
    #[inline(always)]
    pub fn eval(&self, x: f64) -> f64 {
        const SCALE: f64 = 64.0 * std::f64::consts::LOG2_E;
        const STEP_HI: f64 = 1.083_042_469_326_756e-2; // ln 2 / 64, high part
        const STEP_LO: f64 = 2.981_585_826_985_293_3e-12; // and the rest
        if x < -708.0 {
            return 0.0;
        }
        let k = -((0.5 - x * SCALE) as i64);
        let r = (x - k as f64 * STEP_HI) - k as f64 * STEP_LO;
        let p =
            1.0 + r * (1.0 + r * (0.5 + r * (1.0 / 6.0 + r * (1.0 / 24.0 + r * (1.0 / 120.0)))));
        let (m, j) = (k >> 6, (k & 63) as usize);
        p * self.powers[j] * f64::from_bits(((m + 1023) as u64) << 52)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn is_exp_to_a_few_ulp() {
        let e = ExpNeg::default();
        for i in 0..=200_000 {
            let x = -708.0 * (i as f64 / 200_000.0).powi(3);
            let (want, got) = (x.exp(), e.eval(x));
            assert!((want - got).abs() <= 4e-16 * want, "{x}: {want} vs {got}");
        }
        assert_eq!(e.eval(-800.0), 0.0);
    }
}
