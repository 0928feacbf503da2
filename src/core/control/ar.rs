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
    /// hist[0] = Φ̂(k), hist[1] = Φ̂(k−1), …, each as nalgebra's column-major slice.
    hist: [[f64; 9]; MAX_AR_ORDER + 1],
    /// theta[e][i]: coefficient θ_{i+1} of element e (column-major index).
    theta: [[f64; MAX_AR_ORDER]; 9],
}

fn flat(m: &Mat3) -> [f64; 9] {
    let mut a = [0.0; 9];
    a.copy_from_slice(m.as_slice());
    a
}

impl ArPredictor {
    /// A predictor of order `order` (1..=7) with penalty `delta` ∈ (0, 1], whose history
    /// starts filled with `phi1`.
    pub fn new(order: usize, delta: f64, phi1: &Mat3) -> Self {
        let order = order.clamp(1, MAX_AR_ORDER);
        let mut theta = [[0.0; MAX_AR_ORDER]; 9];
        for t in theta.iter_mut() {
            t[0] = 1.0;
        }
        Self {
            order,
            delta,
            hist: [flat(phi1); MAX_AR_ORDER + 1],
            theta,
        }
    }

    /// AR order n_p.
    pub fn order(&self) -> usize {
        self.order
    }

    /// Coefficient θ_i (i = 1..=n_p) of element (r, c).
    pub fn coefficient(&self, i: usize, r: usize, c: usize) -> f64 {
        self.theta[3 * c + r][i - 1]
    }

    /// Updates the coefficients with the new estimate Φ̂(k) (eq 20) and shifts the history.
    pub fn update(&mut self, phi_k: &Mat3) {
        let n = self.order;
        let target = flat(phi_k);
        for (e, theta) in self.theta.iter_mut().enumerate() {
            let mut pred = 0.0;
            let mut norm2 = 0.0;
            for (th, h) in theta.iter().zip(&self.hist).take(n) {
                pred += th * h[e];
                norm2 += h[e] * h[e];
            }
            let g = (target[e] - pred) / (self.delta + norm2);
            for (th, h) in theta.iter_mut().zip(&self.hist).take(n) {
                *th += g * h[e];
            }
        }
        // Only the newest n estimates are ever read.
        self.hist.copy_within(0..n, 1);
        self.hist[0] = target;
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
        // Values newest first: window[w0] is the latest, older ones follow.
        let mut window = [[0.0; 9]; MAX_AR_ORDER + MAX_NU];
        window[MAX_NU..MAX_NU + n].copy_from_slice(&self.hist[..n]);
        let mut w0 = MAX_NU;
        for j in 0..steps {
            let mut next = [0.0; 9];
            for (e, (v, theta)) in next.iter_mut().zip(&self.theta).enumerate() {
                for (i, th) in theta.iter().enumerate().take(n) {
                    *v += th * window[w0 + i][e];
                }
            }
            let mut m = Mat3::from_column_slice(&next);
            masks[j] = reset.apply(&mut m, phi1);
            out[j] = m;
            w0 -= 1;
            window[w0] = flat(&m);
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
        wild.theta = [[10.0; MAX_AR_ORDER]; 9];
        let masks = wild.predict(1, &ResetParams::default(), &phi1, &mut out);
        assert_eq!(out[0], phi1);
        assert_eq!(masks[0] & 0b1_0001_0001, 0b1_0001_0001);
    }
}
