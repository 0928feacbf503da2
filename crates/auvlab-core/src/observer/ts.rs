//! The general Takagi–Sugeno fuzzy observer of the paper (§2.3 and §3.4; eqs 6–7, 25–28) and
//! the same rule base as a plant.
//!
//! # Equations in code
//!
//! * Rule i (eq 6): ẋ = A_1i x + A_di x(t − d) + B_i u, y = C_i x. Discretised with sample
//!   T: x(k+1) = Φ_i x(k) + Γ_i A_di x(k − d) + Γ_i B_i u(k), Φ_i = e^{A_1i T},
//!   Γ_i = ∫₀ᵀ e^{A_1i s} ds (input and delayed state held over the sample): [`discretize`].
//! * Memberships (§4.1): Gaussian, h_i = Π_j F_ij(z_j) / Σ_l Π_j F_lj(z_j) (eq 7):
//!   [`Gaussian`], [`normalised_weights`].
//! * Observer (eqs 25–26, with the paper's typo x̂(k+d) read as x̂(k−d)):
//!   x̂(k+1) = Σ_i h_i [Φ_i x̂ + Γ_i A_di x̂(k−d) + Γ_i B_i u + G_i (y − ŷ)], ŷ = Σ_j h_j C_j x̂,
//!   so that the error obeys eq 28: e(k+1) = Σ_i Σ_j h_i h_j [(Φ_i − G_i C_j) e + Γ_i A_di e(k−d)].

use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};

use crate::math;
use crate::ring::Ring;

/// A Gaussian membership function F(z) = exp(−(z − c)² / (2σ²)) (§4.1).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Gaussian {
    /// Centre c.
    pub center: f64,
    /// Width σ (> 0).
    pub sigma: f64,
}

impl Gaussian {
    /// ln F(z) (kept in the log domain so that far-away premises never underflow to 0/0).
    pub fn ln_membership(&self, z: f64) -> f64 {
        let d = (z - self.center) / self.sigma;
        -0.5 * d * d
    }

    /// F(z).
    pub fn membership(&self, z: f64) -> f64 {
        math::exp(self.ln_membership(z))
    }
}

/// Turns log-memberships Σ_j ln F_ij into normalised weights h_i (eq 7), in place.
pub fn normalised_weights(ln_w: &mut [f64]) {
    let max = ln_w.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !max.is_finite() {
        let n = ln_w.len() as f64;
        ln_w.iter_mut().for_each(|w| *w = 1.0 / n);
        return;
    }
    let mut sum = 0.0;
    for w in ln_w.iter_mut() {
        *w = math::exp(*w - max);
        sum += *w;
    }
    ln_w.iter_mut().for_each(|w| *w /= sum);
}

/// Zero-order-hold discretisation: (Φ, Γ) = (e^{AT}, ∫₀ᵀ e^{As} ds), by scaling and squaring
/// of a Taylor series (accurate to round-off for the sizes used here).
pub fn discretize<const N: usize>(
    a: &SMatrix<f64, N, N>,
    t: f64,
) -> (SMatrix<f64, N, N>, SMatrix<f64, N, N>) {
    let norm = a.abs().row_sum().max() * t;
    let mut squarings = 0;
    let mut h = t;
    let mut scaled = norm;
    while scaled > 0.25 && squarings < 60 {
        scaled *= 0.5;
        h *= 0.5;
        squarings += 1;
    }
    let ah = a * h;
    let id = SMatrix::<f64, N, N>::identity();
    // Φ_h = Σ (Ah)^k / k!, Γ_h = h Σ (Ah)^k / (k+1)!
    let mut term = id;
    let mut phi = id;
    let mut gamma = id * h;
    for k in 1..=12 {
        term = term * ah / k as f64;
        phi += term;
        gamma += term * (h / (k + 1) as f64);
    }
    for _ in 0..squarings {
        gamma += phi * gamma;
        phi = phi * phi;
    }
    (phi, gamma)
}

/// One rule of a general T-S observer, already discretised.
#[derive(Clone, Debug)]
pub struct TsRule<const N: usize, const M: usize, const P: usize> {
    /// Φ_i = e^{A_1i T}.
    pub phi: SMatrix<f64, N, N>,
    /// Γ_i A_di (delayed-state matrix of the discrete model).
    pub phi_d: SMatrix<f64, N, N>,
    /// Γ_i B_i.
    pub gamma_b: SMatrix<f64, N, M>,
    /// C_i.
    pub c: SMatrix<f64, P, N>,
    /// Observer gain G_i (eq 25).
    pub g: SMatrix<f64, N, P>,
    /// Membership of each premise variable z_j in this rule's fuzzy set F_ij.
    pub memberships: Vec<Gaussian>,
}

impl<const N: usize, const M: usize, const P: usize> TsRule<N, M, P> {
    /// A rule from continuous-time matrices (eq 6), discretised with sample `t`.
    #[allow(clippy::too_many_arguments)]
    pub fn from_continuous(
        a1: SMatrix<f64, N, N>,
        ad: SMatrix<f64, N, N>,
        b: SMatrix<f64, N, M>,
        c: SMatrix<f64, P, N>,
        g: SMatrix<f64, N, P>,
        memberships: Vec<Gaussian>,
        t: f64,
    ) -> Self {
        let (phi, gamma) = discretize(&a1, t);
        Self {
            phi,
            phi_d: gamma * ad,
            gamma_b: gamma * b,
            c,
            g,
            memberships,
        }
    }
}

/// Normalised rule weights h_i(z) (eq 7) of a rule base, written into `out`.
pub fn rule_weights<const N: usize, const M: usize, const P: usize>(
    rules: &[TsRule<N, M, P>],
    z: &[f64],
    out: &mut [f64],
) {
    for (w, r) in out.iter_mut().zip(rules) {
        *w = r
            .memberships
            .iter()
            .zip(z)
            .map(|(f, &zj)| f.ln_membership(zj))
            .sum();
    }
    normalised_weights(&mut out[..rules.len()]);
}

/// The T-S fuzzy observer of eqs 25–26 with a state delay of `delay` samples.
#[derive(Clone, Debug)]
pub struct TsObserver<const N: usize, const M: usize, const P: usize> {
    rules: Vec<TsRule<N, M, P>>,
    weights: Vec<f64>,
    /// x̂(k − d), …, x̂(k): the past estimates for the delayed term.
    past: Ring<SVector<f64, N>>,
    x_hat: SVector<f64, N>,
}

impl<const N: usize, const M: usize, const P: usize> TsObserver<N, M, P> {
    /// An observer over `rules` with a state delay of `delay` samples, starting at `x0`
    /// (also taken as the estimate before time 0).
    pub fn new(rules: Vec<TsRule<N, M, P>>, delay: usize, x0: SVector<f64, N>) -> Self {
        let n = rules.len();
        Self {
            rules,
            weights: vec![0.0; n],
            past: Ring::new(delay + 1, x0),
            x_hat: x0,
        }
    }

    /// The estimate x̂(k).
    pub fn estimate(&self) -> &SVector<f64, N> {
        &self.x_hat
    }

    /// The weights h_i used by the last step.
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// The rules.
    pub fn rules(&self) -> &[TsRule<N, M, P>] {
        &self.rules
    }

    /// One observer step (eq 26) with input u(k), measurement y(k) and premise z(k);
    /// afterwards [`TsObserver::estimate`] is x̂(k+1).
    pub fn step(&mut self, u: &SVector<f64, M>, y: &SVector<f64, P>, z: &[f64]) {
        rule_weights(&self.rules, z, &mut self.weights);
        let x = self.x_hat;
        // x̂(k − d); with no delay the ring holds x̂(k) alone.
        let xd = self.past.oldest();
        let mut y_hat = SVector::<f64, P>::zeros();
        for (r, h) in self.rules.iter().zip(&self.weights) {
            y_hat += r.c * x * *h;
        }
        let innovation = y - y_hat;
        let mut next = SVector::<f64, N>::zeros();
        for (r, h) in self.rules.iter().zip(&self.weights) {
            next += (r.phi * x + r.phi_d * xd + r.gamma_b * u + r.g * innovation) * *h;
        }
        self.x_hat = next;
        self.past.push(next);
    }
}

/// The same rule base as a plant (eq 7): a simulator for tests and demonstrations.
#[derive(Clone, Debug)]
pub struct TsPlant<const N: usize, const M: usize, const P: usize> {
    rules: Vec<TsRule<N, M, P>>,
    weights: Vec<f64>,
    /// x(k − d), …, x(k).
    past: Ring<SVector<f64, N>>,
    x: SVector<f64, N>,
}

impl<const N: usize, const M: usize, const P: usize> TsPlant<N, M, P> {
    /// A plant with state delay `delay` samples starting (and resting before 0) at `x0`.
    pub fn new(rules: Vec<TsRule<N, M, P>>, delay: usize, x0: SVector<f64, N>) -> Self {
        let n = rules.len();
        Self {
            rules,
            weights: vec![0.0; n],
            past: Ring::new(delay + 1, x0),
            x: x0,
        }
    }

    /// State x(k).
    pub fn state(&self) -> &SVector<f64, N> {
        &self.x
    }

    /// Output y(k) = Σ h_i C_i x (with the weights of the last step).
    pub fn output(&self) -> SVector<f64, P> {
        let mut y = SVector::<f64, P>::zeros();
        let w0 = 1.0 / self.rules.len() as f64;
        for (i, r) in self.rules.iter().enumerate() {
            let h = if self.weights.iter().all(|w| *w == 0.0) {
                w0
            } else {
                self.weights[i]
            };
            y += r.c * self.x * h;
        }
        y
    }

    /// Advances one sample under input `u` with premise `z`.
    pub fn step(&mut self, u: &SVector<f64, M>, z: &[f64]) {
        rule_weights(&self.rules, z, &mut self.weights);
        let xd = self.past.oldest();
        let x = self.x;
        let mut next = SVector::<f64, N>::zeros();
        for (r, h) in self.rules.iter().zip(&self.weights) {
            next += (r.phi * x + r.phi_d * xd + r.gamma_b * u) * *h;
        }
        self.x = next;
        self.past.push(next);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix2, Vector2};

    #[test]
    fn discretisation_matches_the_scalar_formula() {
        let a = SMatrix::<f64, 1, 1>::new(-2.0);
        let (phi, gamma) = discretize(&a, 0.3);
        assert!((phi[0] - (-0.6f64).exp()).abs() < 1e-14);
        assert!((gamma[0] - (1.0 - (-0.6f64).exp()) / 2.0).abs() < 1e-14);
        let big = Matrix2::new(-8.0, 0.3, 3.0, 1.0);
        let (p1, g1) = discretize(&big, 0.2);
        let (p2, g2) = discretize(&big, 0.1);
        assert!((p1 - p2 * p2).norm() < 1e-12);
        assert!((g1 - (g2 + p2 * g2)).norm() < 1e-12);
    }

    #[test]
    fn weights_are_normalised_even_far_outside_the_premise_range() {
        let mut w = [-1e6, -2e6, -1e6 - 1.0];
        normalised_weights(&mut w);
        assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-15);
        assert!(w[0] > w[2] && w[1] < 1e-100);
    }

    /// The paper's two-rule example (§4.1): A₁, A₂, A_d1, A_d2, B₁, B₂, C = I, with state delay
    /// d = 1.2 s. The plant is stabilised with the observer-based PDC law of eq 27; the
    /// observation error of eq 28 must vanish although the observer starts far off.
    #[test]
    fn papers_two_rule_example_error_goes_to_zero_under_delay() {
        let t = 0.01;
        let delay = (1.2 / t) as usize;
        let a = [
            Matrix2::new(-8.0, 0.3, 3.0, 1.0),
            Matrix2::new(-6.0, 0.3, 2.0, 1.0),
        ];
        let ad = [
            Matrix2::new(0.2, -0.4, 0.3, 0.4),
            Matrix2::new(0.3, -0.3, 0.3, 0.5),
        ];
        let b = [
            Matrix2::new(0.1, 0.3, 0.3, 0.1),
            Matrix2::new(0.1, 0.2, 0.3, 0.1),
        ];
        let c = Matrix2::identity();
        // Rule 1 "z₁ is F₁(max)", rule 2 "z₁ is F₂(min)", Gaussian memberships on z₁ = y₁.
        let sets = [
            Gaussian {
                center: 1.0,
                sigma: 1.0,
            },
            Gaussian {
                center: -1.0,
                sigma: 1.0,
            },
        ];
        let pole = 0.95;
        let rules: Vec<TsRule<2, 2, 2>> = (0..2)
            .map(|i| {
                let (phi, _) = discretize(&a[i], t);
                // G_i puts Φ_i − G_i C at pole·I.
                let g = phi - Matrix2::identity() * pole;
                TsRule::from_continuous(a[i], ad[i], b[i], c, g, vec![sets[i]], t)
            })
            .collect();
        // PDC gains K_i = B_i⁻¹(A_1i + 3I): each local closed loop A_1i − B_i K_i = −3I.
        let k: Vec<Matrix2<f64>> = (0..2)
            .map(|i| b[i].try_inverse().unwrap() * (a[i] + Matrix2::identity() * 3.0))
            .collect();
        let x0 = Vector2::new(1.5, -1.0);
        let mut plant = TsPlant::new(rules.clone(), delay, x0);
        let mut obs = TsObserver::new(rules, delay, Vector2::zeros());
        let mut first_err = 0.0;
        for step in 0..3000 {
            let y = *plant.state();
            let z = [y.x];
            let mut h = [0.0; 2];
            rule_weights(obs.rules(), &z, &mut h);
            let x_hat = *obs.estimate();
            let u = -(k[0] * x_hat * h[0] + k[1] * x_hat * h[1]); // eq 27
            let err = (plant.state() - x_hat).norm();
            if step == 0 {
                first_err = err;
            }
            obs.step(&u, &y, &z);
            plant.step(&u, &z);
        }
        let err = (plant.state() - obs.estimate()).norm();
        assert!(first_err > 1.0);
        assert!(err < 1e-6, "estimation error {err}");
        assert!(
            plant.state().norm() < 1e-3,
            "closed loop state {}",
            plant.state()
        );
    }
}
