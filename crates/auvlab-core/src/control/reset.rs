//! The reset rules of §3.2 ([`ResetConfig`]) prepared for one run: [`ResetRule`].
//!
//! The rules are checked on every estimate and every predicted PJM, several times a sample
//! per controller, while their bounds and their target Φ̂(1) stay fixed over the run. So
//! everything that depends on those alone (which bound an element has, the sign of its
//! initial value, whether its sign is tested) is worked out once, and a check is a few
//! comparisons per element with no branch. The verdicts are [`ResetConfig::apply`]'s, bit
//! for bit (tested below).

use super::{element_bit, ResetConfig, ResetMask};
use crate::Mat3;

/// [`ResetConfig`]'s rules towards one Φ̂(1), with the per-element constants precomputed
/// (see the module docs). Arrays are indexed like nalgebra's column-major slice,
/// element e = 3c + r.
///
/// Every rule becomes an interval test, so that all nine elements are checked by the same
/// comparisons (which vectorise): an element is kept when lower < |φ| < upper and
/// sign_low ≤ φ ≤ sign_high, and reset otherwise (NaN fails every comparison, ±∞ the upper
/// bound). "Same sign as φ(1)" is the closed interval [ε, +∞] for a positive φ(1),
/// [−∞, −ε] for a negative one, with ε the smallest positive double (x > 0 exactly when
/// x ≥ ε), and [0, 0] for φ(1) = 0 (sign 0; −0 is 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ResetRule {
    /// Φ̂(1), the value a reset element gets back.
    target: [f64; 9],
    /// Reset when |φ| ≤ this: β₁ on the diagonal, −∞ (never) elsewhere or with the rules off.
    lower: [f64; 9],
    /// Reset when |φ| ≥ this: αβ₁ on the diagonal, β₂ elsewhere, +∞ with the rules off
    /// (which still resets ±∞).
    upper: [f64; 9],
    /// Smallest value with the sign the element must keep (−∞ when its sign is not tested).
    sign_low: [f64; 9],
    /// Largest value with the sign the element must keep (+∞ when its sign is not tested).
    sign_high: [f64; 9],
}

/// [`ResetMask`] bit of each column-major element.
const BITS: [u32; 9] = {
    let mut bits = [0; 9];
    let mut e = 0;
    while e < 9 {
        bits[e] = element_bit(e) as u32;
        e += 1;
    }
    bits
};

/// The smallest positive double: x > 0 exactly when x ≥ this.
const SMALLEST_POSITIVE: f64 = f64::from_bits(1);

impl ResetRule {
    /// The rules of `config` resetting towards `phi1` = Φ̂(1).
    pub fn new(config: &ResetConfig, phi1: &Mat3) -> Self {
        let mut rule = Self {
            target: [0.0; 9],
            lower: [f64::NEG_INFINITY; 9],
            upper: [f64::INFINITY; 9],
            sign_low: [f64::NEG_INFINITY; 9],
            sign_high: [f64::INFINITY; 9],
        };
        for (e, &x1) in phi1.as_slice().iter().enumerate() {
            rule.target[e] = x1;
            if !config.enabled {
                continue;
            }
            if e % 4 == 0 {
                rule.lower[e] = config.beta1;
                rule.upper[e] = config.alpha * config.beta1;
            } else {
                rule.upper[e] = config.beta2;
            }
            // `learn_couplings` exempts an element starting at 0 from the sign test.
            if config.learn_couplings & (x1 == 0.0) {
                continue;
            }
            (rule.sign_low[e], rule.sign_high[e]) = if x1 > 0.0 {
                (SMALLEST_POSITIVE, f64::INFINITY)
            } else if x1 < 0.0 {
                (f64::NEG_INFINITY, -SMALLEST_POSITIVE)
            } else {
                // sign 0 (and a NaN start, whose sign is neither).
                (0.0, 0.0)
            };
        }
        rule
    }

    /// Φ̂(1), the reset target.
    pub fn target(&self) -> Mat3 {
        Mat3::from_column_slice(&self.target)
    }

    /// Applies the rules to `phi` in place; returns which elements were reset (the same
    /// values and mask as [`ResetConfig::apply`]). Always inlined: it runs several times a
    /// sample, and a call would cost a fifth of it.
    #[inline(always)]
    pub fn apply(&self, phi: &mut Mat3) -> ResetMask {
        let mut mask: u32 = 0;
        let x = phi.as_mut_slice();
        for e in 0..9 {
            let v = x[e];
            let a = v.abs();
            // `&`, not `&&`: four comparisons without branches.
            let keep = (a > self.lower[e])
                & (a < self.upper[e])
                & (v >= self.sign_low[e])
                & (v <= self.sign_high[e]);
            x[e] = if keep { v } else { self.target[e] };
            mask |= (!keep as u32) << BITS[e];
        }
        mask as ResetMask
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    /// Values that exercise every rule: zeros of both signs, the bounds themselves, both
    /// signs, the smallest numbers either side of 0, and the non-finite ones.
    fn probe(rng: &mut Rng, c: &ResetConfig) -> f64 {
        let special = [
            0.0,
            -0.0,
            c.beta1,
            -c.beta1,
            c.beta2,
            -c.beta2,
            c.alpha * c.beta1,
            -c.alpha * c.beta1,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MIN_POSITIVE,
            SMALLEST_POSITIVE,
            -SMALLEST_POSITIVE,
        ];
        let pick = (rng.uniform() * (special.len() as f64 + 4.0)) as usize;
        match special.get(pick) {
            Some(&v) => v,
            None => rng.normal() * 0.3,
        }
    }

    #[test]
    fn a_prepared_rule_gives_the_configs_values_and_masks_bit_for_bit() {
        let mut rng = Rng::new(11);
        for case in 0..400 {
            let c = ResetConfig {
                beta1: 0.01 + 0.05 * rng.uniform(),
                beta2: 0.02 + 0.1 * rng.uniform(),
                alpha: 1.0 + 30.0 * rng.uniform(),
                enabled: case % 5 != 0,
                learn_couplings: case % 3 == 0,
            };
            let phi1 = Mat3::from_fn(|r, col| {
                if r == col {
                    0.1
                } else {
                    [0.0, 0.02, -0.02][(3 * r + col + case) % 3]
                }
            });
            let rule = ResetRule::new(&c, &phi1);
            assert_eq!(rule.target(), phi1);
            for _ in 0..20 {
                let phi = Mat3::from_fn(|_, _| probe(&mut rng, &c));
                let (mut by_config, mut by_rule) = (phi, phi);
                let expected = c.apply(&mut by_config, &phi1);
                assert_eq!(rule.apply(&mut by_rule), expected, "{c:?} {phi}");
                for (a, b) in by_config.iter().zip(by_rule.iter()) {
                    assert_eq!(a.to_bits(), b.to_bits(), "{c:?} {phi}");
                }
            }
        }
    }
}
