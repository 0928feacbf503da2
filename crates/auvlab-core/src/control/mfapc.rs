//! Model-free adaptive predictive control (§3.3, eqs 13–15, 21–24).
//!
//! Each sample k, from the normalised output x̂(k) and references X_d(k+1):
//!
//! 1. f̂_d(k) and Φ̂(k) from the PJM estimator (eqs 12, 17, reset);
//! 2. the AR model is updated and predicts Φ̂(k+1) … Φ̂(k+N_u−1) (eqs 18–20, reset);
//! 3. N-step prediction (eqs 13–15):
//!    X_N(k+1) = E x̂(k) + Ξ̂₁(k) ΔU_{N_u}(k) + F_N(k), with Ξ̂₁ the block lower-triangular
//!    (N·m × N_u·m) matrix whose row i holds Φ̂(k) … Φ̂(k+min(i, N_u)−1);
//! 4. ΔU_{N_u}(k) by eq 22 (Cholesky solve of (Ξ̂₁ᵀΞ̂₁ + λI) ΔU = Ξ̂₁ᵀ[X_d − E x̂ − F_N]) or
//!    eq 23;
//! 5. u(k) = u(k−1) + ρ gᵀ ΔU_{N_u}(k) (eq 24 with eq 34's step factor ρ, see below), clamped
//!    to the actuator limits; the applied change is what the estimator sees next, so
//!    saturation causes no wind-up.
//!
//! # Readings of the printed equations
//!
//! * **Disturbance term.** Summing eq 13, x̂(k+i) contains f_d(k) + … + f_d(k+i−1); with
//!   f_d held at its latest estimate (its change rate is bounded, Remark 2) row i is shifted
//!   by i·f̂_d(k), cumulated like Ξ̂₁: [`DisturbancePrediction::Accumulated`], the default.
//!   Eq 15's printed F_N = [f_d(k), …] taken literally shifts every row by f̂_d(k) once:
//!   [`DisturbancePrediction::Held`]. Eq 22 leaves F_N out: [`DisturbancePrediction::Off`].
//! * **Step factor.** Eq 24 has no ρ; we apply eq 34's ρ to MFAPC's first input change too,
//!   so that one ρ means the same for every controller (one parameter set). At Table 2's
//!   ρ = 1 this is eq 24 exactly.
//! * **Block sizes.** Eq 15 labels Ξ₁ "N × N_u"; with m = 3 it is 3N × 3N_u.
//! * **Structure.** Column block j of Ξ̂₁ appears in the rows i > j, so
//!   (Ξ̂₁ᵀΞ̂₁)_{jl} = (N − max(j, l)) Φ̂ᵀ(k+j) Φ̂(k+l) and (Ξ̂₁ᵀ r)_j = Φ̂ᵀ(k+j) Σ_{i>j} r_i;
//!   we build the normal equations from these sums, never forming Ξ̂₁.

use nalgebra::{SMatrix, SVector};

use super::ar::ArPredictor;
use super::controller::{BuildContext, Controller, ControllerSpec, PjmView};
use super::pjm::{PjmEstimator, PjmUpdate};
use super::{
    ControlLaw, ControllersConfig, DisturbancePrediction, LawDisturbance, ResetMask, MAX_N, MAX_NU,
};
use crate::{Mat3, Vec3};

fn build(ctx: &BuildContext) -> Box<dyn Controller> {
    Box::new(Mfapc::new(ctx.params, ctx.u_limit).with_step_factors(ctx.step_factors))
}

/// MFAPC in the controller list.
pub const SPEC: ControllerSpec = ControllerSpec {
    name: "MFAPC",
    key: "mfapc",
    description: "MFAPC (eqs 11–24) on the delayed measurement",
    colour: [31, 119, 180],
    uses_observer: false,
    enabled_by_default: true,
    from_paper: true,
    build,
};

/// FMFAPC in the controller list: the same MFAPC, fed by the fuzzy state observer.
pub const FMFAPC_SPEC: ControllerSpec = ControllerSpec {
    name: "FMFAPC",
    key: "fmfapc",
    description: "MFAPC on the fuzzy state observer's estimate over the delay (§2.3, §3.4)",
    colour: [44, 160, 44],
    uses_observer: true,
    enabled_by_default: true,
    from_paper: true,
    build,
};

const DIM: usize = 3 * MAX_NU;
type MatU = SMatrix<f64, DIM, DIM>;
type VecU = SVector<f64, DIM>;

/// Numbers of the last step, for the teaching view (equation numbers in the field docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MfapcTrace {
    /// Δx̂(k) = x̂(k) − x̂(k−1) (eq 12).
    pub dx: Vec3,
    /// Δu(k−1) (eq 17).
    pub du_prev: Vec3,
    /// Estimator update (eqs 12, 17, reset).
    pub update: PjmUpdate,
    /// Φ̂(k), Φ̂(k+1), …, Φ̂(k+N_u−1) after resets (eqs 17–20); entries ≥ N_u unused.
    pub phis: [Mat3; MAX_NU],
    /// Reset masks of the predicted PJMs (index 0 unused: that is `update.reset`).
    pub predicted_resets: [ResetMask; MAX_NU],
    /// The solution ΔU_{N_u}(k) (eq 22 or 23), 3·N_u entries used.
    pub delta_u: [f64; DIM],
    /// Applied input u(k) after eq 24 and saturation (normalised).
    pub u: Vec3,
    /// Horizons (N, N_u) of this step.
    pub horizons: (usize, usize),
}

impl Default for MfapcTrace {
    fn default() -> Self {
        Self {
            dx: Vec3::zeros(),
            du_prev: Vec3::zeros(),
            update: PjmUpdate::default(),
            phis: [Mat3::zeros(); MAX_NU],
            predicted_resets: [0; MAX_NU],
            delta_u: [0.0; DIM],
            u: Vec3::zeros(),
            horizons: (0, 0),
        }
    }
}

/// MFAPC state.
#[derive(Clone, Debug)]
pub struct Mfapc {
    lambda: f64,
    rho: Vec3,
    n: usize,
    n_u: usize,
    law: ControlLaw,
    disturbance: DisturbancePrediction,
    law_disturbance: LawDisturbance,
    ar_prediction: bool,
    u_limit: Vec3,
    estimator: PjmEstimator,
    ar: ArPredictor,
    u: Vec3,
    du_prev: Vec3,
    x_prev: Option<Vec3>,
    trace: MfapcTrace,
}

impl Mfapc {
    /// A controller with the shared parameters `p`; normalised inputs stay within ±`u_limit`.
    pub fn new(p: &ControllersConfig, u_limit: Vec3) -> Self {
        let phi1 = p.phi_init_matrix();
        let n_u = p.horizon_nu.clamp(1, MAX_NU);
        Self {
            lambda: p.lambda,
            rho: Vec3::repeat(p.rho),
            n: p.horizon_n.clamp(n_u, MAX_N),
            n_u,
            law: p.law,
            disturbance: p.disturbance_prediction,
            law_disturbance: p.law_disturbance,
            ar_prediction: p.ar_prediction,
            u_limit,
            estimator: PjmEstimator::new(p.mu, p.zeta, p.reset, p.estimator_disturbance, phi1),
            ar: ArPredictor::new(p.ar_order, p.delta, &phi1),
            u: Vec3::zeros(),
            du_prev: Vec3::zeros(),
            x_prev: None,
            trace: MfapcTrace::default(),
        }
    }

    /// The same controller with its own step factor on each input (`rho` = [ρ_u, ρ_v, ρ_r]
    /// scaling gᵀΔU of eq 24), as the delay-detuned baseline uses
    /// (`controllers.detune_for_delay`).
    pub fn with_step_factors(mut self, rho: Vec3) -> Self {
        self.rho = rho;
        self
    }

    /// Prediction horizon N: how many future references [`Mfapc::step`] reads.
    pub fn horizon(&self) -> usize {
        self.n
    }

    /// The PJM estimator.
    pub fn estimator(&self) -> &PjmEstimator {
        &self.estimator
    }

    /// The AR predictor.
    pub fn predictor(&self) -> &ArPredictor {
        &self.ar
    }

    /// Numbers of the last step.
    pub fn trace(&self) -> &MfapcTrace {
        &self.trace
    }

    /// One step: normalised output `x` = x̂(k) and references `x_d[i−1]` = x_d(k+i),
    /// i = 1..=N (at least N entries), give the normalised input u(k).
    pub fn step(&mut self, x: &Vec3, x_d: &[Vec3]) -> Vec3 {
        let (n, n_u) = (self.n, self.n_u);
        let dx = self.x_prev.map_or(Vec3::zeros(), |p| x - p);
        self.x_prev = Some(*x);
        // The step's numbers are written straight into the trace (no copy of it per step).
        let tr = &mut self.trace;
        tr.dx = dx;
        tr.du_prev = self.du_prev;
        tr.horizons = (n, n_u);
        tr.update = self.estimator.update(&dx, &self.du_prev);
        let phi_k = *self.estimator.phi();
        let f_d = match self.law_disturbance {
            LawDisturbance::Eq12 => *self.estimator.f_d(),
            LawDisturbance::Estimator => *self.estimator.own_disturbance(),
        };
        self.ar.update(&phi_k);

        // Φ̂(k), Φ̂(k+1), …, Φ̂(k+N_u−1).
        tr.phis[0] = phi_k;
        if self.ar_prediction {
            self.ar.predict(
                self.estimator.reset_rule(),
                &mut tr.phis[1..n_u],
                &mut tr.predicted_resets[1..n_u],
            );
        } else {
            tr.phis[1..n_u].fill(phi_k);
            tr.predicted_resets[1..n_u].fill(0);
        }
        let phis = &tr.phis;

        let rhs = law_rhs(n, n_u, self.disturbance, &f_d, x, x_d, phis);
        let delta = law_increment(self.law, self.lambda, n, n_u, phis, &rhs);

        let du = Vec3::new(delta[0], delta[1], delta[2]).component_mul(&self.rho);
        let mut u_new = (self.u + du).zip_map(&self.u_limit, |v, lim| v.clamp(-lim, lim));
        if !u_new.iter().all(|v| v.is_finite()) {
            u_new = self.u;
        }
        self.du_prev = u_new - self.u;
        self.u = u_new;
        tr.delta_u.copy_from_slice(delta.as_slice());
        tr.u = u_new;
        u_new
    }
}

/// The right-hand side Ξ̂ᵀ(X_d − x̂(k) − F_N) of eqs 22–23, one 3-block per input step: the
/// residuals r_i = x_d(k+i) − x̂(k) − F_N,i (see [`DisturbancePrediction`]), i = 1..=N, and for
/// each column block j (0-based) the sum over the rows that contain it, S_j = Σ_{i ≥ j+1} r_i,
/// times Φ̂(k+j)ᵀ.
fn law_rhs(
    n: usize,
    n_u: usize,
    disturbance: DisturbancePrediction,
    f_d: &Vec3,
    x: &Vec3,
    x_d: &[Vec3],
    phis: &[Mat3],
) -> VecU {
    // One loop per reading of the disturbance, so that the choice is made once, not N times.
    let suffix = match disturbance {
        DisturbancePrediction::Held => suffix_sums(n, n_u, x, x_d, |_| *f_d),
        DisturbancePrediction::Accumulated => suffix_sums(n, n_u, x, x_d, |i| f_d * i as f64),
        DisturbancePrediction::Off => suffix_sums(n, n_u, x, x_d, |_| Vec3::zeros()),
    };
    let mut rhs = VecU::zeros();
    for j in 0..n_u {
        let g = phis[j].transpose() * suffix[j];
        rhs.fixed_rows_mut::<3>(3 * j).copy_from(&g);
    }
    rhs
}

/// The suffix sums Σ_{i=j..N} (x_d(k+i) − x(k) − shift(i)) for j = 1..=N_u (entry j − 1),
/// accumulated from i = N down, with `shift(i)` the disturbance predicted i steps ahead.
#[inline(always)]
fn suffix_sums(
    n: usize,
    n_u: usize,
    x: &Vec3,
    x_d: &[Vec3],
    shift: impl Fn(usize) -> Vec3,
) -> [Vec3; MAX_NU] {
    let mut suffix = [Vec3::zeros(); MAX_NU];
    let mut acc = Vec3::zeros();
    for i in (1..=n).rev() {
        let r = x_d[i - 1] - x - shift(i);
        acc += r;
        if i <= n_u {
            suffix[i - 1] = acc;
        }
    }
    suffix
}

/// The input increments ΔU(k) of the law: eq 22 (solve (Ξ̂ᵀΞ̂ + λI) ΔU = rhs) or eq 23 (rhs
/// divided by λ + ‖Ξ̂‖²).
fn law_increment(
    law: ControlLaw,
    lambda: f64,
    n: usize,
    n_u: usize,
    phis: &[Mat3],
    rhs: &VecU,
) -> VecU {
    let mut delta = VecU::zeros();
    match law {
        ControlLaw::Eq22 => {
            let mut h = MatU::identity();
            for j in 0..n_u {
                for l in 0..n_u {
                    let count = (n - j.max(l)) as f64;
                    let mut block = phis[j].transpose() * phis[l] * count;
                    if j == l {
                        block += Mat3::identity() * lambda;
                    }
                    h.fixed_view_mut::<3, 3>(3 * j, 3 * l).copy_from(&block);
                }
            }
            // λ > 0 makes H symmetric positive definite; a failed factorisation can only
            // come from non-finite PJMs, which the reset rules exclude. Hold the input then.
            if let Some(ch) = h.cholesky() {
                delta = ch.solve(rhs);
            }
        }
        ControlLaw::Eq23 => {
            let mut norm2 = 0.0;
            for (j, phi) in phis.iter().enumerate().take(n_u) {
                norm2 += (n - j) as f64 * phi.norm_squared();
            }
            // Only the 3·N_u entries in use (the rest of rhs is 0).
            let denominator = lambda + norm2;
            for (d, r) in delta.iter_mut().zip(rhs.iter()).take(3 * n_u) {
                *d = r / denominator;
            }
        }
    }
    delta
}

impl Controller for Mfapc {
    fn horizon(&self) -> usize {
        self.n
    }

    fn step(&mut self, x: &Vec3, refs: &[Vec3]) -> Vec3 {
        Mfapc::step(self, x, refs)
    }

    fn pjm(&self) -> Option<PjmView> {
        let tr = &self.trace;
        let pred = if tr.horizons.1 > 1 {
            tr.phis[1]
        } else {
            tr.phis[0]
        };
        Some(PjmView {
            phi: tr.phis[0],
            phi_pred: pred,
            f_d: *self.estimator.f_d(),
            resets: tr.update.reset,
        })
    }

    fn pjm_phi(&self) -> Option<Mat3> {
        Some(self.trace.phis[0])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params(n: usize, n_u: usize, law: ControlLaw) -> ControllersConfig {
        ControllersConfig {
            horizon_n: n,
            horizon_nu: n_u,
            law,
            ..Default::default()
        }
    }

    /// Builds Ξ̂₁ explicitly (dense) from the PJMs, to check the structured normal equations.
    fn dense_solution(
        phis: &[Mat3],
        n: usize,
        n_u: usize,
        lambda: f64,
        r: &[Vec3],
    ) -> nalgebra::DVector<f64> {
        let mut xi = nalgebra::DMatrix::zeros(3 * n, 3 * n_u);
        for i in 0..n {
            for (j, phi) in phis.iter().enumerate().take(n_u.min(i + 1)) {
                xi.view_mut((3 * i, 3 * j), (3, 3)).copy_from(phi);
            }
        }
        let mut rv = nalgebra::DVector::zeros(3 * n);
        for (i, ri) in r.iter().enumerate().take(n) {
            rv.rows_mut(3 * i, 3).copy_from(ri);
        }
        let h = xi.transpose() * &xi + nalgebra::DMatrix::identity(3 * n_u, 3 * n_u) * lambda;
        h.lu().solve(&(xi.transpose() * rv)).unwrap()
    }

    #[test]
    fn structured_eq22_matches_the_dense_formula() {
        let (n, n_u) = (6, 3);
        let mut c = Mfapc::new(&params(n, n_u, ControlLaw::Eq22), Vec3::repeat(1e9));
        let x = Vec3::new(0.1, -0.2, 0.05);
        let x_d: Vec<Vec3> = (1..=n)
            .map(|i| Vec3::new(0.3 * i as f64, 0.1, -0.2))
            .collect();
        c.step(&x, &x_d);
        let t = *c.trace();
        // First step: f̂_d = 0, PJMs are Φ̂(1) (the AR model predicts it unchanged).
        let r: Vec<Vec3> = x_d.iter().map(|xd| xd - x).collect();
        let dense = dense_solution(&t.phis[..n_u], n, n_u, 0.56, &r);
        for k in 0..3 * n_u {
            assert!(
                (dense[k] - t.delta_u[k]).abs() < 1e-12,
                "entry {k}: {} vs {}",
                dense[k],
                t.delta_u[k]
            );
        }
    }

    #[test]
    fn eq22_and_eq23_coincide_for_a_siso_plant_with_unit_horizons() {
        // With N = N_u = 1 a SISO loop gets Δu = φ e / (λ + φ²) from both laws.
        // The unused channels get a negligible gain (1e-8), so that ‖Φ̂‖² in eq 23 is φ².
        let siso = |law| ControllersConfig {
            phi_init: [[1.0, 0.0, 0.0], [0.0, 1e-8, 0.0], [0.0, 0.0, 1e-8]],
            reset: crate::control::ResetConfig {
                beta1: 1e-9,
                alpha: 1e10,
                learn_couplings: true,
                ..Default::default()
            },
            ..params(1, 1, law)
        };
        let mut a = Mfapc::new(&siso(ControlLaw::Eq22), Vec3::repeat(1e9));
        let mut b = Mfapc::new(&siso(ControlLaw::Eq23), Vec3::repeat(1e9));
        let mut y = Vec3::zeros();
        let mut y2 = Vec3::zeros();
        for k in 0..40 {
            let target = [Vec3::new(if k < 20 { 0.5 } else { -0.2 }, 0.0, 0.0)];
            let ua = a.step(&y, &target);
            let ub = b.step(&y2, &target);
            assert!((ua - ub).norm() < 1e-12, "step {k}: {ua} vs {ub}");
            y = Vec3::new(0.9 * ua.x, 0.0, 0.0);
            y2 = Vec3::new(0.9 * ub.x, 0.0, 0.0);
        }
    }

    #[test]
    fn tracks_a_constant_reference_on_a_static_linear_plant() {
        // y = Φ u has no dynamics: f_d = 0, so the printed eq 12 estimator and F_N off are
        // the right readings, with bounds around a unit PJM.
        let phi = Mat3::new(1.0, 0.1, 0.0, 0.0, 0.8, 0.1, 0.05, 0.0, 1.2);
        for law in [ControlLaw::Eq22, ControlLaw::Eq23] {
            let p = ControllersConfig {
                phi_init: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
                reset: crate::control::ResetConfig {
                    beta1: 0.1,
                    beta2: 0.5,
                    alpha: 30.0,
                    enabled: true,
                    learn_couplings: true,
                },
                estimator_disturbance: crate::control::pjm::EstimatorDisturbance::Eq12,
                disturbance_prediction: DisturbancePrediction::Off,
                ..params(4, 2, law)
            };
            let mut c = Mfapc::new(&p, Vec3::repeat(10.0));
            let target = Vec3::new(0.5, -0.3, 0.2);
            let refs = [target; 4];
            let mut y = Vec3::zeros();
            for _ in 0..400 {
                let u = c.step(&y, &refs);
                y = phi * u;
            }
            assert!((y - target).norm() < 1e-4, "{law:?}: {y}");
        }
    }

    /// The defaults on what the AUV's axes are: x(k+1) = a x(k) + c u(k) with slow damping
    /// (a = 0.99) and the nominal PJM c = 0.1. The estimate starts 2× too high and must
    /// find c, and the loop settles without ringing (cf. `stability::nominal_axis_poles`).
    #[test]
    fn defaults_track_and_learn_on_an_integrating_plant() {
        let (a, c_true) = (0.99, 0.1);
        let p = ControllersConfig {
            phi_init: [[0.2, 0.0, 0.0], [0.0, 0.2, 0.0], [0.0, 0.0, 0.2]],
            ..ControllersConfig::default()
        };
        let mut c = Mfapc::new(&p, Vec3::repeat(1.0));
        let mut x = Vec3::zeros();
        let mut rng = crate::rng::Rng::new(7);
        let mut target = Vec3::new(0.5, -0.3, 0.2);
        // Largest overshoot past the last step's target, relative to the step.
        let mut e0 = Vec3::zeros();
        let mut overshoot: f64 = 0.0;
        for k in 0..3000 {
            if k % 300 == 0 && k > 0 {
                target = Vec3::new(rng.normal(), rng.normal(), rng.normal()) * 0.5;
                e0 = x - target;
            }
            let refs = [target; MAX_N];
            let u = c.step(&x, &refs[..c.horizon()]);
            x = x * a + u * c_true;
            if k >= 2700 {
                for i in 0..3 {
                    let past = -(x[i] - target[i]) * e0[i].signum() / e0[i].abs().max(1e-9);
                    overshoot = overshoot.max(past);
                }
            }
        }
        assert!((x - target).norm() < 1e-3, "{x} vs {target}");
        let phi = c.estimator().phi();
        for i in 0..3 {
            let q = phi[(i, i)] / c_true;
            assert!(
                (0.8..1.25).contains(&q),
                "φ̂_{i}{i} = {} vs {c_true}",
                phi[(i, i)]
            );
        }
        assert!(overshoot < 0.1, "overshoot {overshoot} of the step");
    }
}
