//! Pseudo-Jacobian matrix (PJM) estimation (§3.1–3.2, eqs 11, 12, 16, 17) with reset.
//!
//! Data model (eq 11): Δx(k+1) = Φ(k) Δu(k) + f_d(k). Each sample k:
//!
//! ```text
//! f̂_d(k) = Δx(k) − Φ̂(k−1) Δu(k−1)                                         (eq 12)
//! Φ̂(k)   = Φ̂(k−1) + ζ [Δx(k) − Φ̂(k−1)Δu(k−1) − f̂_d(k−1)] Δuᵀ(k−1)
//!                      / (μ + ‖Δu(k−1)‖²)                                     (eq 17)
//! ```
//!
//! then the reset rules of §3.2 ([`ResetConfig::apply`]). Eq 17 as printed has Φ(k) inside
//! the bracket; the minimiser of eq 16 has Φ̂(k−1) there (the printed form would make the
//! update implicit), so we use Φ̂(k−1).
//!
//! # Which disturbance eq 16 subtracts (a reading, see [`EstimatorDisturbance`])
//!
//! Eq 16 fits Δx(k) = Φ Δu(k−1) + f_d(k−1), i.e. it needs the disturbance that acted over
//! sample k−1. Eq 12 computes its f̂_d(k−1) from Δx(k−1), so it describes sample k−2: one
//! sample old. For the AUV that is not a detail. Its velocity integrates the force
//! (x(k+1) ≈ a x(k) + b u(k), a = 0.79…0.99 per 0.1 s), so f_d is mostly the velocity's own
//! trend a Δx, and the trend at k−1 already holds Φ Δu(k−2). With eq 12's value the
//! innovation at Φ̂ = Φ is ≈ Φ Δu(k−2), and the update settles where
//! E[innovation · Δu(k−1)] = 0, at Φ̂ ≈ Φ / (1 − ρ), where ρ is the lag-1 autocorrelation of Δu.
//! Smooth inputs have ρ → 1, so the estimate runs to the reset bound (measured: FMFAPC's
//! φ̂₁₁ median 2.2 against a true 1.0 on the comb). The default therefore subtracts the
//! disturbance *of sample k−1*: everything in Δx(k−1) carried forward (the trend,
//! f̂_d(k−1) + Φ̂Δu(k−2) = Δx(k−1)). Its fixed point is Φ̂ = Φ up to (1 − a), and the estimate
//! follows the plant's one-sample Jacobian (README, *Defaults and where they come from*).
//! The printed form stays available.

use serde::{Deserialize, Serialize};

use super::{ResetConfig, ResetMask, ResetRule};
use crate::{Mat3, Vec3};

/// Which disturbance estimate eq 16/17 subtracts (config key
/// `controllers.estimator_disturbance`; see the module docs for the reasoning).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EstimatorDisturbance {
    /// The disturbance of sample k−1: Δx(k−1), i.e. eq 12's f̂_d(k−1) advanced by the input
    /// change Δu(k−2) it left out. Unbiased for a plant whose velocity integrates the force.
    /// The default.
    #[default]
    Trend,
    /// Eq 12's f̂_d(k−1) as printed (one sample old); biased towards Φ / (1 − ρ).
    Eq12,
}

/// The estimator's state.
#[derive(Clone, Debug)]
pub struct PjmEstimator {
    mu: f64,
    zeta: f64,
    reset: ResetConfig,
    /// `reset` towards `phi1`, prepared once (it is applied every update).
    rule: ResetRule,
    disturbance: EstimatorDisturbance,
    phi1: Mat3,
    phi: Mat3,
    f_d: Vec3,
    dx_prev: Vec3,
}

/// What one estimator update did (for the teaching view).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PjmUpdate {
    /// Φ̂(k−1), before the update.
    pub phi_before: Mat3,
    /// Φ̂(k) from eq 17, before the reset rules.
    pub phi_raw: Mat3,
    /// Elements the reset rules put back to Φ̂(1).
    pub reset: ResetMask,
    /// f̂_d(k) of eq 12.
    pub f_d: Vec3,
}

impl PjmEstimator {
    /// An estimator starting from Φ̂(1) = `phi1`, with penalty `mu` > 0 and step `zeta` ∈ (0, 2],
    /// subtracting the `disturbance` estimate of its choice in eq 17.
    pub fn new(
        mu: f64,
        zeta: f64,
        reset: ResetConfig,
        disturbance: EstimatorDisturbance,
        phi1: Mat3,
    ) -> Self {
        Self {
            mu,
            zeta,
            reset,
            rule: ResetRule::new(&reset, &phi1),
            disturbance,
            phi1,
            phi: phi1,
            f_d: Vec3::zeros(),
            dx_prev: Vec3::zeros(),
        }
    }

    /// Current estimate Φ̂(k).
    pub fn phi(&self) -> &Mat3 {
        &self.phi
    }

    /// Initial estimate Φ̂(1), the reset target.
    pub fn phi_init(&self) -> &Mat3 {
        &self.phi1
    }

    /// Latest disturbance estimate f̂_d(k) of eq 12.
    pub fn f_d(&self) -> &Vec3 {
        &self.f_d
    }

    /// The disturbance of sample k that the next update subtracts in eq 17, in this
    /// estimator's reading: the trend Δx(k), or eq 12's f̂_d(k).
    pub fn own_disturbance(&self) -> &Vec3 {
        match self.disturbance {
            EstimatorDisturbance::Trend => &self.dx_prev,
            EstimatorDisturbance::Eq12 => &self.f_d,
        }
    }

    /// The reset bounds.
    pub fn reset_params(&self) -> &ResetConfig {
        &self.reset
    }

    /// The reset bounds towards Φ̂(1), prepared for repeated use (as the AR predictor's
    /// predictions need them).
    pub fn reset_rule(&self) -> &ResetRule {
        &self.rule
    }

    /// One update with Δx(k) = x(k) − x(k−1) and Δu(k−1) = u(k−1) − u(k−2). Inlined into
    /// the controllers' steps, which keep its result in their traces.
    #[inline]
    pub fn update(&mut self, dx: &Vec3, du_prev: &Vec3) -> PjmUpdate {
        let phi_before = self.phi;
        let predicted = self.phi * du_prev;
        let f_d_new = dx - predicted; // eq 12
        let disturbance = match self.disturbance {
            EstimatorDisturbance::Trend => self.dx_prev,
            EstimatorDisturbance::Eq12 => self.f_d,
        };
        let innovation = dx - predicted - disturbance;
        self.dx_prev = *dx;
        let gain = self.zeta / (self.mu + du_prev.norm_squared());
        self.phi += innovation * du_prev.transpose() * gain; // eq 17
        let phi_raw = self.phi;
        let reset = self.rule.apply(&mut self.phi);
        self.f_d = f_d_new;
        PjmUpdate {
            phi_before,
            phi_raw,
            reset,
            f_d: f_d_new,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    /// On y(k+1) = y(k) + Φ Δu(k) with persistently exciting random Δu, Φ̂ → Φ.
    #[test]
    fn converges_to_the_true_pjm_of_a_linear_mimo_plant() {
        let phi_true = Mat3::new(0.9, 0.2, -0.1, 0.1, 1.2, 0.05, -0.05, 0.1, 0.7);
        let reset = ResetConfig {
            beta1: 0.05,
            beta2: 0.5,
            alpha: 60.0,
            enabled: true,
            learn_couplings: true,
        };
        let phi1 = Mat3::new(0.5, 0.01, -0.01, 0.01, 0.5, 0.01, -0.01, 0.01, 0.5);
        let mut est = PjmEstimator::new(1.0, 0.8, reset, EstimatorDisturbance::Eq12, phi1);
        let mut rng = Rng::new(42);
        let mut y = Vec3::zeros();
        let mut du_prev = Vec3::zeros();
        let mut y_prev = y;
        for _ in 0..4000 {
            let dx = y - y_prev;
            est.update(&dx, &du_prev);
            let du = Vec3::new(rng.normal(), rng.normal(), rng.normal()) * 0.5;
            y_prev = y;
            y += phi_true * du;
            du_prev = du;
        }
        let err = (est.phi() - phi_true).norm();
        assert!(err < 1e-6, "‖Φ̂ − Φ‖ = {err}\n{}", est.phi());
    }

    /// Issue 11's finding, as a regression: on a plant whose output integrates its input
    /// (x(k+1) = a x(k) + b u(k), the AUV's velocity) driven by smooth input changes
    /// (lag-1 autocorrelation ρ = 0.8), the trend reading finds b, while eq 12's
    /// one-sample-old disturbance drives the estimate to about b / (1 − ρ) = 5 b.
    #[test]
    fn issue_11_trend_reading_finds_the_one_sample_jacobian_of_an_integrating_plant() {
        let (a, b, rho) = (0.98, 0.1, 0.8);
        let wide = ResetConfig {
            beta1: 1e-3,
            beta2: 10.0,
            alpha: 1e4,
            enabled: true,
            learn_couplings: true,
        };
        let run = |reading| {
            let mut est = PjmEstimator::new(1.0, 0.8, wide, reading, Mat3::identity() * 0.2);
            let mut rng = Rng::new(3);
            let (mut x, mut x_prev, mut u) = (Vec3::zeros(), Vec3::zeros(), Vec3::zeros());
            let (mut drive, mut du_prev) = (Vec3::zeros(), Vec3::zeros());
            let mut sum = 0.0;
            for k in 0..20_000 {
                est.update(&(x - x_prev), &du_prev);
                if k >= 10_000 {
                    sum += est.phi()[(0, 0)];
                }
                drive = drive * rho + Vec3::new(rng.normal(), rng.normal(), rng.normal()) * 0.05;
                // A leak keeps u bounded without changing the one-sample Jacobian.
                let u_new = u * 0.99 + drive;
                du_prev = u_new - u;
                u = u_new;
                x_prev = x;
                x = x * a + u * b;
            }
            sum / 10_000.0
        };
        let trend = run(EstimatorDisturbance::Trend);
        let printed = run(EstimatorDisturbance::Eq12);
        assert!(
            (trend / b - 1.0).abs() < 0.2,
            "trend reading: φ̂ = {trend} vs b = {b}"
        );
        assert!(
            printed / b > 2.5,
            "eq 12 reading: φ̂ = {printed}, expected ≫ b = {b}"
        );
    }

    /// Issue 25, item 4: the estimator subtracts the trend (the disturbance of sample k−1),
    /// while the law's F_N gets eq 12's f̂_d by default; `own_disturbance` is the trend, for
    /// `controllers.law_disturbance = estimator`. README, *Defaults*, has why they differ.
    #[test]
    fn issue_25_the_estimator_subtracts_the_trend_and_reports_eq_12_for_the_law() {
        let defaults = crate::control::ControllersConfig::default();
        assert_eq!(defaults.estimator_disturbance, EstimatorDisturbance::Trend);
        assert_eq!(
            defaults.law_disturbance,
            crate::control::LawDisturbance::Eq12
        );
        let phi = Mat3::identity() * 0.1;
        let mut est = PjmEstimator::new(
            1.0,
            0.8,
            ResetConfig::default(),
            EstimatorDisturbance::Trend,
            phi,
        );
        let (dx1, du1) = (Vec3::new(0.02, 0.0, -0.01), Vec3::new(0.5, 0.0, 0.0));
        est.update(&dx1, &Vec3::zeros());
        assert_eq!(*est.own_disturbance(), dx1);
        let before = *est.phi();
        let dx2 = Vec3::new(0.07, 0.01, -0.01);
        let u = est.update(&dx2, &du1);
        // Eq 17's innovation subtracted Δx(k−1), the trend …
        let innovation = dx2 - before * du1 - dx1;
        let expected = before + innovation * du1.transpose() * (0.8 / (1.0 + du1.norm_squared()));
        assert!((u.phi_raw - expected).norm() < 1e-15);
        // … and the law's f̂_d is eq 12's, the trend less the step the last change made.
        assert_eq!(*est.f_d(), dx2 - before * du1);
        assert_eq!(*est.own_disturbance(), dx2);
    }

    #[test]
    fn no_input_change_means_no_update() {
        let mut est = PjmEstimator::new(
            1.0,
            0.8,
            ResetConfig::default(),
            EstimatorDisturbance::Trend,
            Mat3::identity(),
        );
        let u = est.update(&Vec3::new(0.3, -0.2, 0.1), &Vec3::zeros());
        assert_eq!(*est.phi(), Mat3::identity());
        assert_eq!(u.f_d, Vec3::new(0.3, -0.2, 0.1));
    }
}
