//! Prediction of future PJMs with an auto-regressive model (§3.2, eqs 18–20).
//!
//! Each of the 9 elements φ_ij has its own AR model of order n_p over its estimated history
//! (a reading: eqs 18–20 write one coefficient vector for the whole matrix stack; elements of
//! very different size, a diagonal gain near 1 beside a coupling near 0, would then share one
//! normalised step, and the small ones would hardly adapt):
//!
//! ```text
//! φ̂(k+j) = Σ_{i=1..n_p} θ_i(k) φ̂(k+j−i),  j = 1 … N_u − 1                   (eq 18)
//! θ(k) = θ(k−1) + φ_t(k−1) [φ̂(k) − φ_tᵀ(k−1) θ(k−1)] / (δ + ‖φ_t(k−1)‖²)     (eq 20)
//! ```
//!
//! with φ_t(k−1) = [φ̂(k−1), …, φ̂(k−n_p)]ᵀ. Readings of the printed equations: eq 18's outer
//! sum over j is the recursion over the prediction steps (predicted values feed later
//! steps); φ_t has n_p entries (the printed one lists n_p + 1); and eq 20's trailing
//! "− f̂_d(k+1)" is dropped, since f̂_d is a vector of the state space and φ a PJM element.
//! θ starts at [1, 0, …, 0] (tomorrow's PJM is today's), and the history before the first
//! estimate is Φ̂(1). The reset rules are applied to every predicted matrix.

use super::{ResetMask, ResetRule, MAX_AR_ORDER};
use crate::Mat3;

/// Calls `$self.$method::<N>($args)` with the order `N` = `$order` (1..=7) as a constant,
/// so that the loops over the order unroll.
macro_rules! by_order {
    ($order:expr, $method:ident, $self:ident $(, $arg:expr)*) => {
        match $order {
            1 => $self.$method::<1>($($arg),*),
            2 => $self.$method::<2>($($arg),*),
            3 => $self.$method::<3>($($arg),*),
            4 => $self.$method::<4>($($arg),*),
            5 => $self.$method::<5>($($arg),*),
            6 => $self.$method::<6>($($arg),*),
            _ => $self.$method::<MAX_AR_ORDER>($($arg),*),
        }
    };
}

/// AR predictor of the PJM.
///
/// The nine element models are independent; stored lag-major (all nine elements of one lag
/// side by side), so that the per-element arithmetic runs on all nine at once (SIMD).
#[derive(Clone, Debug)]
pub struct ArPredictor {
    order: usize,
    delta: f64,
    /// hist[i] = Φ̂(k−i) as nalgebra's column-major slice (element e = 3c + r).
    hist: [[f64; 9]; MAX_AR_ORDER],
    /// theta[i][e]: coefficient θ_{i+1} of element e.
    theta: [[f64; 9]; MAX_AR_ORDER],
}

fn flat(m: &Mat3) -> [f64; 9] {
    let mut a = [0.0; 9];
    a.copy_from_slice(m.as_slice());
    a
}

/// Moves every matrix of `lags` one lag older (dropping the oldest) and puts `newest` first.
/// Element by element rather than `copy_within`: for the few lags here a call to memmove
/// costs more than the moves.
#[inline(always)]
fn shift_in(lags: &mut [[f64; 9]], newest: [f64; 9]) {
    for i in (1..lags.len()).rev() {
        lags[i] = lags[i - 1];
    }
    lags[0] = newest;
}

impl ArPredictor {
    /// A predictor of order `order` (1..=7) with penalty `delta` ∈ (0, 1], whose history
    /// starts filled with `phi1`.
    pub fn new(order: usize, delta: f64, phi1: &Mat3) -> Self {
        let order = order.clamp(1, MAX_AR_ORDER);
        let mut theta = [[0.0; 9]; MAX_AR_ORDER];
        theta[0] = [1.0; 9];
        Self {
            order,
            delta,
            hist: [flat(phi1); MAX_AR_ORDER],
            theta,
        }
    }

    /// AR order n_p.
    pub fn order(&self) -> usize {
        self.order
    }

    /// Coefficient θ_i (i = 1..=n_p) of element (r, c).
    pub fn coefficient(&self, i: usize, r: usize, c: usize) -> f64 {
        self.theta[i - 1][3 * c + r]
    }

    /// Updates the coefficients with the new estimate Φ̂(k) (eq 20) and shifts the history.
    pub fn update(&mut self, phi_k: &Mat3) {
        by_order!(self.order, update_n, self, phi_k)
    }

    /// Fills `out` with Φ̂(k+1) … Φ̂(k+out.len()), each reset by `reset` (towards its
    /// Φ̂(1)), and `masks` (same length) with their reset masks.
    pub fn predict(&self, reset: &ResetRule, out: &mut [Mat3], masks: &mut [ResetMask]) {
        by_order!(self.order, predict_n, self, reset, out, masks)
    }

    /// [`ArPredictor::update`] for order `N` = n_p.
    fn update_n<const N: usize>(&mut self, phi_k: &Mat3) {
        let target = flat(phi_k);
        let mut pred = [0.0; 9];
        let mut norm2 = [0.0; 9];
        for (theta, hist) in self.theta[..N].iter().zip(&self.hist[..N]) {
            for e in 0..9 {
                pred[e] += theta[e] * hist[e];
                norm2[e] += hist[e] * hist[e];
            }
        }
        let mut g = [0.0; 9];
        for e in 0..9 {
            g[e] = (target[e] - pred[e]) / (self.delta + norm2[e]);
        }
        for (theta, hist) in self.theta[..N].iter_mut().zip(&self.hist[..N]) {
            for e in 0..9 {
                theta[e] += g[e] * hist[e];
            }
        }
        // Only the newest N are ever read.
        shift_in(&mut self.hist[..N], target);
    }

    /// [`ArPredictor::predict`] for order `N` = n_p.
    fn predict_n<const N: usize>(
        &self,
        reset: &ResetRule,
        out: &mut [Mat3],
        masks: &mut [ResetMask],
    ) {
        // The newest N matrices (estimated, then predicted), newest first.
        let mut window: [[f64; 9]; N] = core::array::from_fn(|i| self.hist[i]);
        for (m, mask) in out.iter_mut().zip(masks.iter_mut()) {
            let mut v = [0.0; 9];
            for (theta, w) in self.theta[..N].iter().zip(&window) {
                for e in 0..9 {
                    v[e] += theta[e] * w[e];
                }
            }
            *m = Mat3::from_column_slice(&v);
            *mask = reset.apply(m);
            shift_in(&mut window, flat(m));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::{ResetConfig, MAX_NU};

    fn no_reset() -> ResetConfig {
        ResetConfig {
            beta1: 1e-9,
            beta2: 1e9,
            alpha: 1e18,
            enabled: true,
            learn_couplings: true,
        }
    }

    /// A linearly drifting PJM (every element with its own slope, signs kept) is
    /// extrapolated to a small fraction of one step's drift: far better than persistence,
    /// whose error is the drift itself.
    #[test]
    fn extrapolates_a_linearly_drifting_pjm_for_order_two_and_more() {
        let slope = Mat3::new(1e-3, 2e-4, 0.0, -1e-4, 2e-3, 5e-4, 3e-4, 0.0, -1e-4);
        let base = Mat3::new(1.0, 0.2, 0.0, -0.3, 0.8, 0.1, 0.2, 0.05, 1.5);
        let phi_at = |k: f64| base + slope * k;
        for order in 2..=4 {
            let phi1 = phi_at(0.0);
            let mut ar = ArPredictor::new(order, 1.0, &phi1);
            let steps = 3000;
            for k in 1..=steps {
                ar.update(&phi_at(k as f64));
            }
            let mut out = [Mat3::zeros(); MAX_NU];
            let rule = ResetRule::new(&no_reset(), &phi1);
            ar.predict(&rule, &mut out[..4], &mut [0; 4]);
            for (j, m) in out.iter().take(4).enumerate() {
                let ahead = (j + 1) as f64;
                let expect = phi_at(steps as f64 + ahead);
                let err = (m - expect).abs().max();
                let drift = slope.abs().max() * ahead;
                assert!(
                    err < 1e-2 * drift,
                    "order {order}, step {}: error {err} vs drift {drift}",
                    j + 1
                );
            }
        }
    }

    #[test]
    fn a_constant_pjm_is_predicted_constant_and_resets_apply() {
        let phi1 = Mat3::identity() * 0.8;
        let bounds = ResetConfig {
            beta1: 0.1,
            beta2: 0.5,
            alpha: 30.0,
            enabled: true,
            learn_couplings: true,
        };
        let bounds = ResetRule::new(&bounds, &phi1);
        let ar = ArPredictor::new(3, 1.0, &phi1);
        let mut out = [Mat3::zeros(); MAX_NU];
        let mut masks = [1; 3];
        ar.predict(&bounds, &mut out[..3], &mut masks);
        assert_eq!(out[2], phi1);
        assert_eq!(masks, [0; 3]);
        // A wild coefficient makes the prediction leave the bounds: it is reset.
        let mut wild = ArPredictor::new(1, 1.0, &phi1);
        wild.theta = [[10.0; 9]; MAX_AR_ORDER];
        let mut masks = [0; 1];
        wild.predict(&bounds, &mut out[..1], &mut masks);
        assert_eq!(out[0], phi1);
        assert_eq!(masks[0] & 0b1_0001_0001, 0b1_0001_0001);
    }
}
