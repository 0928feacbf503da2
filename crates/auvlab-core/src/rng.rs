//! Seeded random numbers that are identical on every platform.
//!
//! PCG-64 (MCG variant, from `rand_pcg`) gives the uniform stream; normal deviates come from
//! the Box–Muller transform evaluated with [`crate::math`], so a seed gives the same
//! sequence natively and in the browser.

use rand_core::{RngCore, SeedableRng};
use rand_pcg::Pcg64Mcg;

/// A seeded random-number generator for disturbances and sensor faults.
#[derive(Clone, Debug)]
pub struct Rng {
    inner: Pcg64Mcg,
    spare_normal: Option<f64>,
}

impl Rng {
    /// A generator whose whole sequence is determined by `seed`.
    pub fn new(seed: u64) -> Self {
        Self {
            inner: Pcg64Mcg::seed_from_u64(seed),
            spare_normal: None,
        }
    }

    /// A generator for an independent stream `stream` derived from one user seed, so that
    /// adding a new random source does not change the others' sequences.
    pub fn stream(seed: u64, stream: u64) -> Self {
        Self::new(seed ^ stream.wrapping_mul(0x9E37_79B9_7F4A_7C15))
    }

    /// Uniform in [0, 1) with 53 random bits.
    pub fn uniform(&mut self) -> f64 {
        (self.inner.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [lo, hi).
    pub fn uniform_in(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// Standard normal deviate (mean 0, standard deviation 1).
    pub fn normal(&mut self) -> f64 {
        if let Some(z) = self.spare_normal.take() {
            return z;
        }
        // 1 − uniform() lies in (0, 1], so the logarithm is finite.
        let u1 = 1.0 - self.uniform();
        let u2 = self.uniform();
        let radius = super::math::sqrt(-2.0 * super::math::ln(u1));
        let (s, c) = super::math::sin_cos(2.0 * core::f64::consts::PI * u2);
        self.spare_normal = Some(radius * s);
        radius * c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_same_sequence_and_plausible_moments() {
        let mut a = Rng::new(7);
        let mut b = Rng::new(7);
        let n = 20_000;
        let (mut sum, mut sum2) = (0.0, 0.0);
        for _ in 0..n {
            let x = a.normal();
            assert_eq!(x.to_bits(), b.normal().to_bits());
            sum += x;
            sum2 += x * x;
        }
        let mean = sum / n as f64;
        let var = sum2 / n as f64 - mean * mean;
        assert!(mean.abs() < 0.03, "mean {mean}");
        assert!((var - 1.0).abs() < 0.05, "var {var}");
        let u = Rng::new(1).uniform();
        assert!((0.0..1.0).contains(&u));
        assert_ne!(Rng::stream(1, 1).uniform(), Rng::stream(1, 2).uniform());
    }
}
