//! Prediction of future PJMs with an auto-regressive model (§3.2, eqs 18–20).
//!
//! Each of the 9 elements φ_ij has its own AR model of order n_p over its estimated history:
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

use super::{ResetMask, ResetParams, MAX_AR_ORDER, MAX_NU};
use crate::core::Mat3;

/// AR predictor of the PJM.
#[derive(Clone, Debug)]
pub struct ArPredictor {
    order: usize,
    delta: f64,
    /// hist[0] = Φ̂(k), hist[1] = Φ̂(k−1), …
    hist: [Mat3; MAX_AR_ORDER + 1],
    /// theta[i][e]: coefficient i of element e (row-major index).
    theta: [[f64; 9]; MAX_AR_ORDER],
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
            hist: [*phi1; MAX_AR_ORDER + 1],
            theta,
        }
    }

    /// AR order n_p.
    pub fn order(&self) -> usize {
        self.order
    }

    /// Coefficient θ_i (i = 1..=n_p) of element (r, c).
    pub fn coefficient(&self, i: usize, r: usize, c: usize) -> f64 {
        self.theta[i - 1][3 * r + c]
    }

    /// Updates the coefficients with the new estimate Φ̂(k) (eq 20) and shifts the history.
    pub fn update(&mut self, phi_k: &Mat3) {
        let n = self.order;
        for e in 0..9 {
            let (r, c) = (e / 3, e % 3);
            let target = phi_k[(r, c)];
            let mut pred = 0.0;
            let mut norm2 = 0.0;
            for i in 0..n {
                let x = self.hist[i][(r, c)];
                pred += self.theta[i][e] * x;
                norm2 += x * x;
            }
            let g = (target - pred) / (self.delta + norm2);
            for i in 0..n {
                self.theta[i][e] += g * self.hist[i][(r, c)];
            }
        }
        self.hist.copy_within(0..MAX_AR_ORDER, 1);
        self.hist[0] = *phi_k;
    }

    /// Fills `out[0..steps]` with Φ̂(k+1) … Φ̂(k+steps) (steps ≤ 5), each reset by `reset`
    /// towards `phi1`; returns the reset masks.
    pub fn predict(
        &self,
        steps: usize,
        reset: &ResetParams,
        phi1: &Mat3,
        out: &mut [Mat3; MAX_NU],
    ) -> [ResetMask; MAX_NU] {
        let n = self.order;
        let steps = steps.min(MAX_NU);
        let mut masks = [0; MAX_NU];
        // Window of the n most recent values, newest first: estimates, then predictions.
        let mut window = [Mat3::zeros(); MAX_AR_ORDER + MAX_NU];
        window[..n].copy_from_slice(&self.hist[..n]);
        for j in 0..steps {
            let mut next = Mat3::zeros();
            for e in 0..9 {
                let (r, c) = (e / 3, e % 3);
                let mut v = 0.0;
                for i in 0..n {
                    v += self.theta[i][e] * window[i][(r, c)];
                }
                next[(r, c)] = v;
            }
            masks[j] = reset.apply(&mut next, phi1);
            out[j] = next;
            window.copy_within(0..n, 1);
            window[0] = next;
        }
        masks
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn no_reset() -> ResetParams {
        ResetParams {
            beta1: 1e-9,
            beta2: 1e9,
            alpha: 1e18,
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
            ar.predict(4, &no_reset(), &phi1, &mut out);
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
        let ar = ArPredictor::new(3, 1.0, &phi1);
        let mut out = [Mat3::zeros(); MAX_NU];
        let masks = ar.predict(3, &ResetParams::default(), &phi1, &mut out);
        assert_eq!(out[2], phi1);
        assert_eq!(masks, [0; MAX_NU]);
        // A wild coefficient makes the prediction leave the bounds: it is reset.
        let mut wild = ArPredictor::new(1, 1.0, &phi1);
        wild.theta[0] = [10.0; 9];
        let masks = wild.predict(1, &ResetParams::default(), &phi1, &mut out);
        assert_eq!(out[0], phi1);
        assert_eq!(masks[0] & 0b1_0001_0001, 0b1_0001_0001);
    }
}
