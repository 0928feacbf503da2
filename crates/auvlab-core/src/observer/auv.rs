//! The fuzzy state observer that feeds FMFAPC on the AUV (§3.4), built on the general
//! Takagi–Sugeno pieces of [`super::ts`].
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
//! Gains (`observer.gains`):
//! * `lmi`: Theorem 2's design ([`super::lmi`]): predictor gains G_i with one
//!   common Lyapunov matrix P for decay rate a = `decay_rate`, smallest ‖G_i‖₂. The observer
//!   runs the filter-form correction L = Φ_a(h)⁻¹ Σ h_i G_i, i.e. L_ν = Φ⁻¹(G_ν − Γ G_b),
//!   L_b = G_b, so that its error matrix Φ_a(h)(I − L C) = Σ h_i h_j (Φ_a,i − G_j C) is the
//!   one the certificate covers. If the LMIs cannot be solved (or the solution fails its
//!   eigenvalue check) the observer falls back to pole placement and
//!   [`AuvObserver::lmi_design`] says why.
//! * `pole_placement` (default, see [`ObserverGains`] for why): per rule L_i places all six poles of Φ_i(I − L_iC) at the configured
//!   `pole` p (closed form: L_ν = I − p² Φ_i⁻¹, L_b = (1 − p)² Γ_i⁻¹), blended linearly.
//!
//! The premise is evaluated once per sample on the delayed measurement and held over the
//! prediction.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use super::lmi::{self, ErrorMatrix, LmiDesign};
use super::ts::{discretize, Gaussian};
use crate::lmi::LmiError;
use crate::math;
use crate::plant::{PlantState, VehicleConfig};
use crate::ring::Ring;
use crate::{Mat3, Vec3};

/// Observer settings (config key `observer`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ObserverConfig {
    /// Relative error δ of the observer's model ([`VehicleConfig::mismatched`]): its mass,
    /// I_z, added-mass and damping coefficients are the vehicle's × (1 + δ). In (−0.9, 5].
    pub model_mismatch: f64,
    /// Pole p of the estimation-error dynamics per sample with `gains = pole_placement`, in
    /// [0, 1).
    pub pole: f64,
    /// How the gains are designed: `lmi` (Theorem 2) or `pole_placement` (default, see
    /// [`ObserverGains`] for why).
    pub gains: ObserverGains,
    /// Decay rate a per sample of the `lmi` design, in (0, 1): V(e(k+1)) < a² V(e(k)) with
    /// V = eᵀPe, for any rule weights.
    pub decay_rate: f64,
    /// Premise box: largest surge speed (m/s), |sway speed| (m/s) and |yaw rate| (rad/s)
    /// at which the local models are built (> 0).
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

/// How the AUV observer's gains are designed (config key `observer.gains`).
///
/// The rule (issue 27): the default is the paper's LMI design unless it cannot be solved for
/// the presets, provided it works — FMFAPC tracks, its effort is not pathological and what
/// the README and the tests establish still holds. Measured with the smallest-gain design
/// (max ‖G_i‖₂ = 2.24 at a = 0.7, both presets; `auvlab run`, one run each): it is solved
/// and certified, and FMFAPC tracks as well (MAD_x 1.238 against 1.251 m on the comb, 2.837
/// against 2.856 m on the hexagon), but it still passes more sensor noise on: FMFAPC's effort
/// is 2.8× pole placement's on the comb (118.4 against 42.1) and 1.4× on the hexagon (62.3
/// against 45.2), and its surge Jacobian estimate, which learns from the observer's
/// prediction, no longer follows the plant at the presets' 1.2 s delay in a current (comb:
/// 49 % of the samples within 2× of the truth against 100 %; the family scenario 17 of
/// `tests/issue_25_baselines.rs`, 1.2 s and 0.25 m/s: 35 %, where that test asks for 60 %).
/// So the default stays `pole_placement`, and the ablation table has "FMFAPC, LMI gains".
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObserverGains {
    /// Theorem 2's LMIs (eqs 31, 33): one common Lyapunov matrix, smallest gains.
    Lmi,
    /// Every rule's poles at `observer.pole`, in closed form (default, see above).
    #[default]
    PolePlacement,
}

impl Default for ObserverConfig {
    fn default() -> Self {
        Self {
            model_mismatch: 0.2,
            pole: 0.7,
            gains: ObserverGains::PolePlacement,
            decay_rate: 0.7,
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
    /// The correction gain L_ν of this blend: Σ h_i L_ν,i (pole placement) or the filter
    /// form of Σ h_i G_i (LMI design, see the module docs).
    pub l_nu: Mat3,
    /// The correction gain L_b of this blend, likewise.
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
#[inline]
fn unpack(a: &[f64; 36]) -> [Mat3; 4] {
    // Written out rather than `[0, 1, 2, 3].map(…)`, which the compiler left as a call with
    // a copy of the result, once per sample.
    let block = |i: usize| Mat3::from_column_slice(&a[9 * i..9 * i + 9]);
    [block(0), block(1), block(2), block(3)]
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
    /// The last n_meas + n_in commanded inputs τ_cmd (and one more, so that the ring is
    /// never empty), zero before the first.
    commands: Ring<Vec3>,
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
    /// The rules hold predictor gains G_ν, G_b (LMI design) instead of L_ν, L_b.
    predictor: bool,
    disturbance_states: bool,
    design: Option<Result<LmiDesign, LmiError>>,
}

/// Pole-placement filter gains (L_ν, L_b) of one rule (module docs).
fn pole_placement(phi: &Mat3, gamma: &Mat3, cfg: &ObserverConfig, ts: f64) -> (Mat3, Mat3) {
    let p = cfg.pole;
    // Both are invertible for a damped vehicle and a positive sample time.
    let phi_inv = phi.try_inverse().unwrap_or_else(Mat3::identity);
    if cfg.disturbance_states {
        let gamma_inv = gamma.try_inverse().unwrap_or_else(|| Mat3::identity() / ts);
        (
            Mat3::identity() - phi_inv * (p * p),
            gamma_inv * ((1.0 - p) * (1.0 - p)),
        )
    } else {
        // Velocity states only: Φ_i(I − L_ν) = p·I, and b stays 0.
        (Mat3::identity() - phi_inv * p, Mat3::zeros())
    }
}

/// The filter-form correction (L_ν, L_b) = Φ_a⁻¹ [G_ν; G_b] = (Φ⁻¹(G_ν − Γ G_b), G_b) of a
/// predictor gain, so that Φ_a(I − L C) = Φ_a − G C exactly as the LMIs assume.
fn filter_form(phi: &Mat3, gamma: &Mat3, g_nu: &Mat3, g_b: &Mat3) -> (Mat3, Mat3) {
    // Φ = e^{A T} is invertible; the identity only guards a non-finite model.
    let phi_inv = phi.try_inverse().unwrap_or_else(Mat3::identity);
    (phi_inv * (g_nu - gamma * g_b), *g_b)
}

/// The top and bottom 3 × 3 blocks of an n × 3 gain (the bottom zero when n = 3).
fn split_gain(g: &DMatrix<f64>) -> (Mat3, Mat3) {
    let top = Mat3::from_fn(|r, c| g[(r, c)]);
    let bottom = Mat3::from_fn(|r, c| if g.nrows() > 3 { g[(r + 3, c)] } else { 0.0 });
    (top, bottom)
}

/// Per rule A_i = [[Φ_i, Γ_i], [0, I]] and C = [I 0] (or A_i = Φ_i, C = I without
/// disturbance states): the observer's model on the delayed time axis (A_d = 0).
fn augmented(
    models: &[(Mat3, Mat3)],
    disturbance_states: bool,
) -> (Vec<DMatrix<f64>>, DMatrix<f64>) {
    let n = if disturbance_states { 6 } else { 3 };
    let a = models
        .iter()
        .map(|(phi, gamma)| {
            let mut a = DMatrix::identity(n, n);
            a.view_mut((0, 0), (3, 3)).copy_from(phi);
            if disturbance_states {
                a.view_mut((0, 3), (3, 3)).copy_from(gamma);
            }
            a
        })
        .collect();
    (a, DMatrix::identity(3, n))
}

impl AuvObserver {
    /// An observer of `nominal` (already including the model mismatch) for sample time `ts`,
    /// a measurement delay of `n_meas` samples and an input delay of `n_in` samples. With
    /// `gains = lmi` this solves Theorem 2's LMIs (module docs).
    pub fn new(
        nominal: &VehicleConfig,
        cfg: &ObserverConfig,
        ts: f64,
        n_meas: usize,
        n_in: usize,
    ) -> Self {
        let m = nominal.mass_diag();
        let minv = Mat3::from_diagonal(&Vec3::new(1.0 / m.x, 1.0 / m.y, 1.0 / m.z));
        let sets: [[usize; 3]; AUV_RULES] =
            std::array::from_fn(|i| [i & 1, (i >> 1) & 1, (i >> 2) & 1]);
        let models = sets.map(|s| Self::rule_model(nominal, &m, cfg, &s, ts));
        let design = (cfg.gains == ObserverGains::Lmi).then(|| {
            let (a, c) = augmented(&models, cfg.disturbance_states);
            lmi::design(&a, &c, cfg.decay_rate)
        });
        let mut rules = [AuvRule {
            packed: [0.0; 36],
            sets: [0; 3],
        }; AUV_RULES];
        for (i, rule) in rules.iter_mut().enumerate() {
            let (phi, gamma) = models[i];
            // Predictor gains G = [G_ν; G_b] of the LMI design, or the pole-placement L.
            let (g1, g2) = match &design {
                Some(Ok(d)) => split_gain(&d.gains[i]),
                _ => pole_placement(&phi, &gamma, cfg, ts),
            };
            let mut packed = [0.0; 36];
            for (chunk, m) in packed.chunks_exact_mut(9).zip([&phi, &gamma, &g1, &g2]) {
                chunk.copy_from_slice(m.as_slice());
            }
            *rule = AuvRule {
                packed,
                sets: sets[i],
            };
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
            commands: Ring::new(n_meas + n_in + 1, Vec3::zeros()),
            minv,
            nu_prior: Vec3::zeros(),
            input_gain: Mat3::zeros(),
            b_prior: Vec3::zeros(),
            last: AuvEstimate::default(),
            mid_samples: vec![[0.0; 3]; n_meas + n_in],
            predictor: matches!(design, Some(Ok(_))),
            disturbance_states: cfg.disturbance_states,
            design,
        }
    }

    /// Discrete local model (Φ_i, Γ_i) of the rule with fuzzy sets `sets`.
    fn rule_model(
        nominal: &VehicleConfig,
        m: &Vec3,
        cfg: &ObserverConfig,
        sets: &[usize; 3],
        ts: f64,
    ) -> (Mat3, Mat3) {
        // A single model: every rule is the one at the box centre, so any blend is it.
        let corner = |j: usize| match cfg.model {
            ObserverModel::Fuzzy => sets[j] as f64 * cfg.premise_max[j],
            ObserverModel::Single => 0.5 * cfg.premise_max[j],
        };
        let z = Vec3::new(corner(0), corner(1), corner(2));
        discretize(&Self::local_matrix(nominal, m, &z), ts)
    }

    /// The LMI design and its outcome (`None` with `gains = pole_placement`). An `Err`
    /// means the observer runs pole-placement gains instead.
    pub fn lmi_design(&self) -> Option<&Result<LmiDesign, LmiError>> {
        self.design.as_ref()
    }

    /// The gain design the observer actually runs: `Lmi` only if the LMIs were solved.
    pub fn gains_in_use(&self) -> ObserverGains {
        if self.predictor {
            ObserverGains::Lmi
        } else {
            ObserverGains::PolePlacement
        }
    }

    /// Per rule the model A_i of the certificate's dimension n (6 = [ν; b], or 3 without
    /// disturbance states) and the common output matrix C (3 × n).
    pub fn certificate_models(&self) -> (Vec<DMatrix<f64>>, DMatrix<f64>) {
        let models: Vec<(Mat3, Mat3)> = self
            .rules
            .iter()
            .map(|r| {
                let m = unpack(&r.packed);
                (m[0], m[1])
            })
            .collect();
        augmented(&models, self.disturbance_states)
    }

    /// Per rule the gain as the observer stores it (n × 3): the predictor gain G_i when the
    /// LMI design runs, else the filter gain L_i.
    pub fn rule_gains(&self) -> Vec<DMatrix<f64>> {
        let n = if self.disturbance_states { 6 } else { 3 };
        self.rules
            .iter()
            .map(|r| {
                let m = unpack(&r.packed);
                DMatrix::from_fn(n, 3, |row, col| {
                    if row < 3 {
                        m[2][(row, col)]
                    } else {
                        m[3][(row - 3, col)]
                    }
                })
            })
            .collect()
    }

    /// Error matrix E_ij of rule i's model with rule j's gain, as the observer runs the blend
    /// Σ h_i h_j E_ij (eq 28): Φ_a,i − G_jC (LMI design) or Φ_a,i(I − L_jC) (pole placement).
    pub fn pair_error_matrix(&self, i: usize, j: usize) -> DMatrix<f64> {
        let (a, c) = self.certificate_models();
        let g = &self.rule_gains()[j];
        if self.predictor {
            &a[i] - g * &c
        } else {
            let n = c.ncols();
            &a[i] * (DMatrix::identity(n, n) - g * &c)
        }
    }

    /// Every matrix the Lyapunov certificate covers: E_ii per rule and ½(E_ij + E_ji) per pair
    /// i < j (eqs A24–A25).
    pub fn error_matrices(&self) -> Vec<ErrorMatrix> {
        lmi::pair_structure(AUV_RULES, |i, j| self.pair_error_matrix(i, j))
    }

    /// Local matrix A(z) = −M⁻¹(C + D) of the quasi-LPV model at premise z = (u, |v|, |r|):
    /// the damping at those speeds, and the Coriolis terms that are linear in u
    /// (sway: (m − X_u̇) u r, yaw: (X_u̇ − Y_v̇) u v); −(m − Y_v̇) v r in surge is left to b.
    pub fn local_matrix(p: &VehicleConfig, m: &Vec3, z: &Vec3) -> Mat3 {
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

    /// Discrete local models (Φ_i, Γ_i) and filter-form gains (L_ν,i, L_b,i) of every rule
    /// (what the observer runs when rule i alone fires), for stability checks.
    pub fn local_models(&self) -> [(Mat3, Mat3, Mat3, Mat3); AUV_RULES] {
        self.rules.map(|r| {
            let [phi, gamma, l_nu, l_b] = unpack(&r.packed);
            let (l_nu, l_b) = if self.predictor {
                filter_form(&phi, &gamma, &l_nu, &l_b)
            } else {
                (l_nu, l_b)
            };
            (phi, gamma, l_nu, l_b)
        })
    }

    /// The rule weights h_i(z) (eq 7) at premise z = (u, |v|, |r|) and the blended local
    /// model and gains Σ h_i (Φ_i, Γ_i, L_ν,i, L_b,i). Inlined into [`AuvObserver::step`].
    #[inline]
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
        let (l_nu, l_b) = if self.predictor {
            filter_form(&phi, &gamma, &l_nu, &l_b)
        } else {
            (l_nu, l_b)
        };
        BlendedModel {
            weights,
            phi,
            gamma,
            l_nu,
            l_b,
        }
    }

    /// Remembers the command sent at this sample; call it once per sample, after
    /// [`AuvObserver::step`].
    pub fn record_command(&mut self, tau: &Vec3) {
        self.commands.push(*tau);
        if self.n_meas + self.n_in == 0 {
            // ν(k+1) = Φ ν(k) + Γ b + Γ M⁻¹ τ(k): the last term waited for τ(k).
            self.nu_prior += self.input_gain * tau;
        }
    }

    /// Processes the measurement of sample k (the state seen d seconds late; call once per
    /// sample, k = 0, 1, 2, …) and returns the estimate of the state at sample k + n_in, when
    /// the command computed now will act. Inlined into its one caller per sample, the lane,
    /// which then takes the parts it needs without a copy of the whole estimate.
    #[inline]
    pub fn step(&mut self, measured: &PlantState) -> AuvEstimate {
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
        let steps = self.n_meas + self.n_in;
        let mut nu = nu_corr;
        let mut eta = measured.eta;
        let drift = gamma * b;
        // The delayed estimate is of sample k − n_meas; the command acting in sample
        // k − n_meas + s was sent at k − steps + s: the `steps` newest, oldest first (zero
        // where that is before the first command).
        let applied = self.commands.recent(steps);
        // Two passes with the operations of one: the velocity recursion and the heading
        // first (the loop-carried chain), then the positions. The positions never feed back,
        // and apart they let the CPU overlap the sin/cos rotations of successive samples.
        for ((s, sample), applied) in self.mid_samples.iter_mut().enumerate().zip(applied) {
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
    use nalgebra::SMatrix;

    /// Largest error of the observer's present-velocity estimate over a run of the true
    /// vehicle driven by a command that changes every two samples (no current, exact model).
    fn present_velocity_error(n_meas: usize) -> f64 {
        use crate::plant::{CurrentSample, Plant};
        let v = VehicleConfig::t_sea_i();
        let plant = Plant::new(v);
        let mut obs = AuvObserver::new(&v, &ObserverConfig::default(), 0.1, n_meas, 0);
        let mut history = vec![PlantState::default()];
        let mut worst: f64 = 0.0;
        for k in 0..300usize {
            let measured = history[k.saturating_sub(n_meas)];
            let est = obs.step(&measured);
            if k >= 100 {
                worst = worst.max((est.nu - history[k].nu).norm());
            }
            let sign = if (k / 2) % 2 == 0 { 1.0 } else { -1.0 };
            let tau = Vec3::new(20.0 + 10.0 * sign, 8.0 * sign, 3.0 * sign);
            obs.record_command(&tau);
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
        let v = VehicleConfig::t_sea_i();
        let cfg = ObserverConfig {
            gains: ObserverGains::PolePlacement,
            ..ObserverConfig::default()
        };
        let obs = AuvObserver::new(&v, &cfg, 0.1, 12, 0);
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

#[cfg(test)]
mod lmi_tests {
    use super::*;

    #[test]
    fn the_default_observer_runs_a_verified_lmi_design() {
        let v = VehicleConfig::t_sea_i().mismatched(0.2);
        let cfg = ObserverConfig {
            gains: ObserverGains::Lmi,
            ..ObserverConfig::default()
        };
        let obs = AuvObserver::new(&v, &cfg, 0.1, 12, 0);
        // Its time is measured by the `lmi_design` benchmark (benches/simulation.rs), not here.
        let design = obs.lmi_design().unwrap().as_ref().unwrap();
        assert_eq!(obs.gains_in_use(), ObserverGains::Lmi);
        let a = design.decay_rate;
        for e in obs.error_matrices() {
            let m = lmi::decrease_eigenvalue(&design.p, &e.matrix, a);
            assert!(m < 0.0, "{:?}: {m}", e.rules);
        }
        // The blend the observer runs is Σ h_i h_j E_ij: at a vertex it is E_ii.
        let (models, c) = obs.certificate_models();
        let m = obs.blend(&[0.0, 0.0, 0.0]);
        let run = nalgebra::DMatrix::from_fn(6, 6, |r, col| {
            let mut pa = nalgebra::SMatrix::<f64, 6, 6>::identity();
            pa.fixed_view_mut::<3, 3>(0, 0).copy_from(&m.phi);
            pa.fixed_view_mut::<3, 3>(0, 3).copy_from(&m.gamma);
            let mut ilc = nalgebra::SMatrix::<f64, 6, 6>::identity();
            ilc.fixed_view_mut::<3, 3>(0, 0)
                .copy_from(&(Mat3::identity() - m.l_nu));
            ilc.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-m.l_b));
            (pa * ilc)[(r, col)]
        });
        let h = m.weights;
        let mut expected = nalgebra::DMatrix::zeros(6, 6);
        for i in 0..AUV_RULES {
            expected += (&models[i] - &design.gains[i] * &c) * h[i];
        }
        assert!((run - expected).norm() < 1e-12);
    }
}
