//! Takagi–Sugeno fuzzy state observers (§2.3 and §3.4; eqs 6–7, 25–28).
//!
//! Two pieces:
//!
//! * [`TsObserver`]: the paper's observer in general form, for any fixed state, input and
//!   output sizes and a state delay, discretised by the Cauchy (variation-of-constants)
//!   formula. The paper's own two-rule 2×2 example (§4.1) runs on it in the tests.
//! * [`AuvObserver`]: the fuzzy state observer that feeds FMFAPC on the AUV.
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
//!
//! # The AUV observer and the delay
//!
//! The paper's model puts the delay in the state (eq 6) but its simulation delays what the
//! controller *sees* (§4: MFAC and MFAPC "cannot adopt x̂(k)" and use the delayed output).
//! Our plant has exactly that: a measurement delay, and A_d = 0 in every rule. The observer
//! then works on the delayed time axis and hands the controller a prediction of the present:
//!
//! 1. the delayed measurement y(k) ≈ ν(k − n) corrects the estimate of ν(k − n) (eq 26 in
//!    filter form: G_i = Φ_i L_i);
//! 2. that estimate is propagated over the n = round(d/T) delay samples (plus any input delay)
//!    with the fuzzy model (eq 7) and the inputs the controller has already sent, which it
//!    remembers;
//! 3. the pose is carried along with the kinematics (eq 3) from the delayed pose measurement.
//!
//! Local models come from a *nominal* vehicle that differs from the true one by the
//! configured mismatch (the observer does not know the truth), linearised (quasi-LPV form
//! A(ν) = −M⁻¹(C(ν) + D(ν)), eq 4) at the corners of a premise box over z = (u, |v|, |r|):
//! 2 × 2 × 2 = 8 rules with Gaussian memberships centred on the box's faces. The ocean
//! current, the Coriolis terms that do not fit that premise and the model error act as a
//! slowly varying acceleration b; the observer carries b as extra states (ẋ = A x + M⁻¹τ + b,
//! ḃ = 0), a standard disturbance-observer augmentation without which no model-based
//! prediction could hold against a cross-current. The paper's 2×2 local models cannot describe
//! a 3-DOF vehicle, so they are used only for the paper's own example.
//!
//! Gains: per rule L_i places all six poles of the error dynamics Φ_i(I − L_iC) at the
//! configured `pole` p (closed form: L_ν = I − p² Φ_i⁻¹, L_b = (1 − p)² Γ_i⁻¹). The premise is
//! evaluated once per sample on the delayed measurement and held over the prediction.

use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};

use super::math;
use super::plant::{PlantState, VehicleParams};
use super::{Mat3, Vec3};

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
    /// Ring of past estimates for the delayed term, newest at `head`.
    past: Vec<SVector<f64, N>>,
    head: usize,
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
            past: vec![x0; delay + 1],
            head: 0,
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

    /// x̂(k − d), the oldest stored estimate.
    fn delayed(&self) -> SVector<f64, N> {
        self.past[(self.head + 1) % self.past.len()]
    }

    /// One observer step (eq 26) with input u(k), measurement y(k) and premise z(k);
    /// afterwards [`TsObserver::estimate`] is x̂(k+1).
    pub fn step(&mut self, u: &SVector<f64, M>, y: &SVector<f64, P>, z: &[f64]) {
        rule_weights(&self.rules, z, &mut self.weights);
        let x = self.x_hat;
        let xd = if self.past.len() > 1 {
            self.delayed()
        } else {
            x
        };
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
        self.head = (self.head + 1) % self.past.len();
        self.past[self.head] = next;
    }
}

/// The same rule base as a plant (eq 7): a simulator for tests and demonstrations.
#[derive(Clone, Debug)]
pub struct TsPlant<const N: usize, const M: usize, const P: usize> {
    rules: Vec<TsRule<N, M, P>>,
    weights: Vec<f64>,
    past: Vec<SVector<f64, N>>,
    head: usize,
    x: SVector<f64, N>,
}

impl<const N: usize, const M: usize, const P: usize> TsPlant<N, M, P> {
    /// A plant with state delay `delay` samples starting (and resting before 0) at `x0`.
    pub fn new(rules: Vec<TsRule<N, M, P>>, delay: usize, x0: SVector<f64, N>) -> Self {
        let n = rules.len();
        Self {
            rules,
            weights: vec![0.0; n],
            past: vec![x0; delay + 1],
            head: 0,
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
        let xd = self.past[(self.head + 1) % self.past.len()];
        let x = self.x;
        let mut next = SVector::<f64, N>::zeros();
        for (r, h) in self.rules.iter().zip(&self.weights) {
            next += (r.phi * x + r.phi_d * xd + r.gamma_b * u) * *h;
        }
        self.x = next;
        self.head = (self.head + 1) % self.past.len();
        self.past[self.head] = next;
    }
}

// ---------------------------------------------------------------------------------------------
// The AUV observer

/// Observer settings (config key `observer`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ObserverConfig {
    /// Relative error δ of the observer's model ([`VehicleParams::mismatched`]): its mass,
    /// I_z, added-mass and damping coefficients are the vehicle's × (1 + δ). In (−0.9, 5].
    /// Default 0.2.
    pub model_mismatch: f64,
    /// Pole p of the estimation-error dynamics per sample, in [0, 1). Default 0.7.
    pub pole: f64,
    /// Premise box: largest surge speed (m/s), |sway speed| (m/s) and |yaw rate| (rad/s)
    /// at which the local models are built (> 0). Default [1.2, 0.3, 0.3].
    pub premise_max: [f64; 3],
    /// Carry the lumped disturbance b as three extra states (see the module docs). `false`
    /// is the paper's eq 25 form (an ablation): velocity states only, their poles at `pole`.
    /// Default on.
    pub disturbance_states: bool,
    /// The model the observer blends. Default `fuzzy` (8 rules, eq 7).
    pub model: ObserverModel,
    /// The measurement delay the observer compensates, in s in [0, 10]; `null` = the true
    /// `delay.seconds` (an ablation: what a wrong delay estimate costs). Rounded to samples.
    pub assumed_delay_s: Option<f64>,
}

/// Which model the AUV observer predicts with (config key `observer.model`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObserverModel {
    /// The Takagi–Sugeno blend of 8 local models at the premise box's corners (eq 7).
    #[default]
    Fuzzy,
    /// One linear model, linearised at the centre of the premise box (an ablation: what the
    /// fuzzy blend adds).
    Single,
}

impl Default for ObserverConfig {
    fn default() -> Self {
        Self {
            model_mismatch: 0.2,
            pole: 0.7,
            premise_max: [1.2, 0.3, 0.3],
            disturbance_states: true,
            model: ObserverModel::Fuzzy,
            assumed_delay_s: None,
        }
    }
}

/// Number of rules of the AUV observer (2 fuzzy sets on each of 3 premise variables).
pub const AUV_RULES: usize = 8;

#[derive(Clone, Copy, Debug)]
struct AuvRule {
    /// Φ_i, Γ_i, L_ν,i, L_b,i column-major in one array, so that blending is one
    /// vectorisable loop.
    packed: [f64; 36],
    /// Fuzzy set (0 = low, 1 = high) of each premise variable.
    sets: [usize; 3],
}

/// The observer's model at one premise value (see [`AuvObserver::blend`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BlendedModel {
    /// Rule weights h_i (eq 7), summing to 1.
    pub weights: [f64; AUV_RULES],
    /// Σ h_i Φ_i.
    pub phi: Mat3,
    /// Σ h_i Γ_i.
    pub gamma: Mat3,
    /// Σ h_i L_ν,i.
    pub l_nu: Mat3,
    /// Σ h_i L_b,i.
    pub l_b: Mat3,
}

/// What the observer believes at one sample.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AuvEstimate {
    /// Estimated pose η̂ at the time the next command acts (m, m, rad).
    pub eta: Vec3,
    /// Estimated velocity ν̂ at that time (m/s, m/s, rad/s).
    pub nu: Vec3,
    /// Estimated lumped disturbance acceleration b̂ (m/s², m/s², rad/s²).
    pub disturbance: Vec3,
    /// Corrected estimate of the delayed velocity ν̂(k − n).
    pub nu_delayed: Vec3,
    /// Rule weights h_i(z) (eq 7) of this sample.
    pub weights: [f64; AUV_RULES],
}

/// The four 3×3 blocks of an [`AuvRule::packed`]-style array.
fn unpack(a: &[f64; 36]) -> [Mat3; 4] {
    [0, 1, 2, 3].map(|i| Mat3::from_column_slice(&a[9 * i..9 * i + 9]))
}

/// The fuzzy state observer that feeds FMFAPC (see the module docs).
#[derive(Clone, Debug)]
pub struct AuvObserver {
    ts: f64,
    rules: [AuvRule; AUV_RULES],
    premise: [[Gaussian; 2]; 3],
    /// Measurement delay the observer assumes, in samples.
    n_meas: usize,
    /// Actuation delay, in samples.
    n_in: usize,
    /// Commanded inputs τ_cmd(s) at index s mod len.
    commands: Vec<Vec3>,
    minv: Mat3,
    nu_prior: Vec3,
    /// Σ h_i Γ_i M⁻¹ of the last sample. With no delay at all the time update needs the
    /// command computed from this very estimate, so [`AuvObserver::record_command`] adds it.
    input_gain: Mat3,
    b_prior: Vec3,
    last: AuvEstimate,
    /// Scratch of the prediction, one entry per predicted sample: mean surge and sway
    /// (m/s) and mid-sample heading (rad). Allocated once.
    mid_samples: Vec<[f64; 3]>,
}

impl AuvObserver {
    /// An observer of `nominal` (already including the model mismatch) for sample time `ts`,
    /// a measurement delay of `n_meas` samples and an input delay of `n_in` samples.
    pub fn new(
        nominal: &VehicleParams,
        cfg: &ObserverConfig,
        ts: f64,
        n_meas: usize,
        n_in: usize,
    ) -> Self {
        let m = nominal.mass_diag();
        let minv = Mat3::from_diagonal(&Vec3::new(1.0 / m.x, 1.0 / m.y, 1.0 / m.z));
        let p = cfg.pole;
        let mut rules = [AuvRule {
            packed: [0.0; 36],
            sets: [0; 3],
        }; AUV_RULES];
        for (i, rule) in rules.iter_mut().enumerate() {
            let sets = [i & 1, (i >> 1) & 1, (i >> 2) & 1];
            // A single model: every rule is the one at the box centre, so any blend is it.
            let corner = |j: usize| match cfg.model {
                ObserverModel::Fuzzy => sets[j] as f64 * cfg.premise_max[j],
                ObserverModel::Single => 0.5 * cfg.premise_max[j],
            };
            let z = Vec3::new(corner(0), corner(1), corner(2));
            let a = Self::local_matrix(nominal, &m, &z);
            let (phi, gamma) = discretize(&a, ts);
            // Both are invertible for a damped vehicle and a positive sample time.
            let phi_inv = phi.try_inverse().unwrap_or_else(Mat3::identity);
            let gamma_inv = gamma.try_inverse().unwrap_or_else(|| Mat3::identity() / ts);
            let (l_nu, l_b) = if cfg.disturbance_states {
                (
                    Mat3::identity() - phi_inv * (p * p),
                    gamma_inv * ((1.0 - p) * (1.0 - p)),
                )
            } else {
                // Velocity states only: Φ_i(I − L_ν) = p·I, and b stays 0.
                (Mat3::identity() - phi_inv * p, Mat3::zeros())
            };
            let mut packed = [0.0; 36];
            for (chunk, m) in packed.chunks_exact_mut(9).zip([&phi, &gamma, &l_nu, &l_b]) {
                chunk.copy_from_slice(m.as_slice());
            }
            *rule = AuvRule { packed, sets };
        }
        let premise = [0, 1, 2].map(|j| {
            let top = cfg.premise_max[j];
            [
                Gaussian {
                    center: 0.0,
                    sigma: 0.5 * top,
                },
                Gaussian {
                    center: top,
                    sigma: 0.5 * top,
                },
            ]
        });
        Self {
            ts,
            rules,
            premise,
            n_meas,
            n_in,
            commands: vec![Vec3::zeros(); n_meas + n_in + 2],
            minv,
            nu_prior: Vec3::zeros(),
            input_gain: Mat3::zeros(),
            b_prior: Vec3::zeros(),
            last: AuvEstimate::default(),
            mid_samples: vec![[0.0; 3]; n_meas + n_in],
        }
    }

    /// Local matrix A(z) = −M⁻¹(C + D) of the quasi-LPV model at premise z = (u, |v|, |r|):
    /// the damping at those speeds, and the Coriolis terms that are linear in u
    /// (sway: (m − X_u̇) u r, yaw: (X_u̇ − Y_v̇) u v); −(m − Y_v̇) v r in surge is left to b.
    pub fn local_matrix(p: &VehicleParams, m: &Vec3, z: &Vec3) -> Mat3 {
        let d = p.damping_diag(z);
        let (m11, m22) = (m.x, m.y);
        let u = z.x;
        Mat3::new(
            -d.x / m.x,
            0.0,
            0.0,
            0.0,
            -d.y / m.y,
            -m11 * u / m.y,
            0.0,
            -(m22 - m11) * u / m.z,
            -d.z / m.z,
        )
    }

    /// Delay samples (measurement, input) the observer compensates.
    pub fn delays(&self) -> (usize, usize) {
        (self.n_meas, self.n_in)
    }

    /// The last estimate.
    pub fn last(&self) -> &AuvEstimate {
        &self.last
    }

    /// The fuzzy sets (low, high) of each premise variable u, |v|, |r|.
    pub fn premise_sets(&self) -> &[[Gaussian; 2]; 3] {
        &self.premise
    }

    /// Discrete local models (Φ_i, Γ_i) and gains (L_ν,i, L_b,i) of every rule, for
    /// stability checks.
    pub fn local_models(&self) -> [(Mat3, Mat3, Mat3, Mat3); AUV_RULES] {
        self.rules.map(|r| {
            let m = unpack(&r.packed);
            (m[0], m[1], m[2], m[3])
        })
    }

    /// The rule weights h_i(z) (eq 7) at premise z = (u, |v|, |r|) and the blended local
    /// model and gains Σ h_i (Φ_i, Γ_i, L_ν,i, L_b,i).
    pub fn blend(&self, z: &[f64; 3]) -> BlendedModel {
        // The rules form the full grid of the premise sets, so Σ_i Π_j F_j = Π_j (F_j,low +
        // F_j,high) and eq 7's h_i factorises into per-variable normalised weights: 3
        // exponentials instead of 8, same values to round-off.
        let per_variable = [0, 1, 2].map(|j| {
            let [low, high] = self.premise[j];
            let gap = high.ln_membership(z[j]) - low.ln_membership(z[j]);
            // exp of a non-positive number: no overflow however far z is from both sets.
            let e = math::exp(-gap.abs());
            let (near, far) = (1.0 / (1.0 + e), e / (1.0 + e));
            if gap >= 0.0 {
                [far, near]
            } else if gap < 0.0 {
                [near, far]
            } else {
                [0.5, 0.5] // NaN premise
            }
        });
        let mut weights = [0.0; AUV_RULES];
        for (w, r) in weights.iter_mut().zip(&self.rules) {
            *w = (0..3).map(|j| per_variable[j][r.sets[j]]).product();
        }
        let mut sum = [0.0; 36];
        for (r, h) in self.rules.iter().zip(&weights) {
            for (acc, v) in sum.iter_mut().zip(&r.packed) {
                *acc += h * v;
            }
        }
        let [phi, gamma, l_nu, l_b] = unpack(&sum);
        BlendedModel {
            weights,
            phi,
            gamma,
            l_nu,
            l_b,
        }
    }

    /// Remembers the command sent at sample `k`; call it after [`AuvObserver::step`] for the
    /// same `k`.
    pub fn record_command(&mut self, k: usize, tau: &Vec3) {
        let len = self.commands.len();
        self.commands[k % len] = *tau;
        if self.n_meas + self.n_in == 0 {
            // ν(k+1) = Φ ν(k) + Γ b + Γ M⁻¹ τ(k): the last term waited for τ(k).
            self.nu_prior += self.input_gain * tau;
        }
    }

    /// Processes the measurement of sample `k` (the state seen d seconds late) and returns the
    /// estimate of the state at sample k + n_in, when the command computed now will act.
    pub fn step(&mut self, k: usize, measured: &PlantState) -> AuvEstimate {
        let y = measured.nu;
        // Weights from the delayed measurement (premise z = (u, |v|, |r|)).
        let z = [y.x, y.y.abs(), y.z.abs()];
        let BlendedModel {
            weights,
            phi,
            gamma,
            l_nu,
            l_b,
        } = self.blend(&z);
        // B = M⁻¹ is common to all rules, so Σ h_i Γ_i M⁻¹ = (Σ h_i Γ_i) M⁻¹. (Eq 4 prints
        // B = −M⁻¹, which contradicts eq 2's M ν̇ + … = τ: read as a sign typo.)
        let gamma_minv = gamma * self.minv;
        // Measurement correction of the delayed estimate (eq 26, filter form).
        let innovation = y - self.nu_prior;
        let nu_corr = self.nu_prior + l_nu * innovation;
        let b = self.b_prior + l_b * innovation;
        // Prediction over the delay with the stored inputs (eq 7), pose by eq 3.
        let j = k as isize - self.n_meas as isize;
        let steps = self.n_meas + self.n_in;
        let mut nu = nu_corr;
        let mut eta = measured.eta;
        let drift = gamma * b;
        // Ring-buffer index of the command acting in sample j + s, advanced without a
        // division per step (see `applied`).
        let len = self.commands.len();
        let first_command = j - self.n_in as isize;
        let mut slot = first_command.rem_euclid(len as isize) as usize;
        // Two passes with the operations of one: the velocity recursion and the heading
        // first (the loop-carried chain), then the positions. The positions never feed back,
        // and apart they let the CPU overlap the sin/cos rotations of successive samples.
        for (s, sample) in self.mid_samples.iter_mut().enumerate() {
            let applied = if first_command + (s as isize) < 0 {
                Vec3::zeros()
            } else {
                self.commands[slot]
            };
            slot = if slot + 1 == len { 0 } else { slot + 1 };
            let next = phi * nu + drift + gamma_minv * applied;
            if s == 0 {
                self.nu_prior = next;
            }
            let psi_next = eta.z + 0.5 * self.ts * (nu.z + next.z);
            let mid = 0.5 * (eta.z + psi_next);
            *sample = [0.5 * (nu.x + next.x), 0.5 * (nu.y + next.y), mid];
            eta.z = psi_next;
            nu = next;
        }
        // sin/cos of the mid-step heading, carried along by small rotations.
        let (mut mid, mut sn, mut cs) = (0.0, 0.0, 0.0);
        for (s, &[um, vm, new_mid]) in self.mid_samples.iter().enumerate() {
            (sn, cs) = if s == 0 {
                math::sin_cos(new_mid)
            } else {
                math::rotate_sin_cos(sn, cs, new_mid - mid)
            };
            mid = new_mid;
            eta.x += self.ts * (cs * um - sn * vm);
            eta.y += self.ts * (sn * um + cs * vm);
        }
        if steps == 0 {
            // Completed by `record_command` once τ(k) is known.
            self.nu_prior = phi * nu_corr + drift;
            self.input_gain = gamma_minv;
        }
        self.b_prior = b;
        self.last = AuvEstimate {
            eta,
            nu,
            disturbance: b,
            nu_delayed: nu_corr,
            weights,
        };
        self.last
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

    /// Largest error of the observer's present-velocity estimate over a run of the true
    /// vehicle driven by a command that changes every two samples (no current, exact model).
    fn present_velocity_error(n_meas: usize) -> f64 {
        use crate::core::plant::{CurrentSample, Plant};
        let v = VehicleParams::t_sea_i();
        let plant = Plant::new(v);
        let mut obs = AuvObserver::new(&v, &ObserverConfig::default(), 0.1, n_meas, 0);
        let mut history = vec![PlantState::default()];
        let mut worst: f64 = 0.0;
        for k in 0..300usize {
            let measured = history[k.saturating_sub(n_meas)];
            let est = obs.step(k, &measured);
            if k >= 100 {
                worst = worst.max((est.nu - history[k].nu).norm());
            }
            let sign = if (k / 2) % 2 == 0 { 1.0 } else { -1.0 };
            let tau = Vec3::new(20.0 + 10.0 * sign, 8.0 * sign, 3.0 * sign);
            obs.record_command(k, &tau);
            let next = plant.step(&history[k], &tau, &CurrentSample::default(), 0.1);
            history.push(next);
        }
        worst
    }

    /// Regression: with no delay the time update used the command of two samples before
    /// (the current one was recorded only after the step), which made the delay-free FMFAPC
    /// baseline worse than it is.
    #[test]
    fn without_delay_the_time_update_uses_the_command_just_sent() {
        let no_delay = present_velocity_error(0);
        let one_sample = present_velocity_error(1);
        assert!(
            no_delay <= one_sample,
            "error without delay {no_delay} > with one sample of delay {one_sample}"
        );
        assert!(no_delay < 3e-3, "error without delay {no_delay}");
    }

    #[test]
    fn auv_observer_error_poles_are_where_configured() {
        let v = VehicleParams::t_sea_i();
        let obs = AuvObserver::new(&v, &ObserverConfig::default(), 0.1, 12, 0);
        for (phi, gamma, l_nu, l_b) in obs.local_models() {
            // Augmented error matrix Φ_a (I − L C) with Φ_a = [[Φ, Γ], [0, I]], C = [I 0].
            let mut pa = SMatrix::<f64, 6, 6>::identity();
            pa.fixed_view_mut::<3, 3>(0, 0).copy_from(&phi);
            pa.fixed_view_mut::<3, 3>(0, 3).copy_from(&gamma);
            let mut ilc = SMatrix::<f64, 6, 6>::identity();
            ilc.fixed_view_mut::<3, 3>(0, 0)
                .copy_from(&(Mat3::identity() - l_nu));
            ilc.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-l_b));
            let e = pa * ilc;
            // Characteristic polynomial (z − p)^6: check (E − pI)² = 0 blockwise.
            let shifted = e - SMatrix::<f64, 6, 6>::identity() * 0.7;
            assert!((shifted * shifted).norm() < 1e-9, "{}", shifted * shifted);
        }
    }
}
