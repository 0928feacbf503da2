//! The data-driven controllers of §3: PJM estimation and prediction, MFAC (eq 34) and MFAPC
//! (eqs 11–24). FMFAPC is MFAPC fed by the fuzzy state observer ([`crate::observer`]).
//!
//! All three are MIMO with m = 3: inputs u = τ = [F_u, F_v, M_r], outputs x = ν = [u, v, r].
//!
//! # Normalisation
//!
//! The paper's λ = 0.56, μ = 1 and ρ = 1 (Table 2) only mean something for signals of a known
//! scale, which the paper does not state. The controllers therefore work in normalised units
//! whose rule is written down here and in the README (*Defaults and where they come from*):
//!
//! * input  ū = τ ⊘ τ_s, with τ_s = the actuator limits τ_max, so |ū_i| ≤ 1 (full thrust = 1);
//! * output x̄ = ν ⊘ ν_s, with ν_s,i = T_s τ_s,i / (c M_ii): the speed change that full
//!   thrust gives the *nominal* vehicle (M = M_RB + M_A, eq 2) in T_s / c. The default
//!   c = 0.1 = 1/N makes that the prediction horizon N·T_s = 1 s: x̄ = 1 is "one horizon of
//!   full thrust". Then the nominal one-sample Jacobian ∂x̄(k+1)/∂ū(k) is c·I on every axis
//!   (c = `controllers.normalisation.nominal_pjm`; it is a number of its own and does not
//!   follow N when N is changed).
//!
//! c sets how hard every law pushes (eq 23's gain on the error grows with c²/(λ + ‖Ξ̂₁‖²)),
//! so the rule's value was checked, not picked by results: (a) on each nominal decoupled
//! axis x̄(k+1) = a x̄(k) + c ū(k), the predictive law's (eqs 13–15, 23) closed loop has real
//! poles (no ringing) at c = 0.1 and 0.2, complex ones at 0.05 (ζ ≈ 0.6–0.75) and from
//! c ≈ 0.25 on (ζ ≈ 0.12–0.16 at 0.5 and at 1, Φ = I, where the surge input rings at 1.6 s;
//! [`crate::stability::nominal_axis_poles`]); (b) with the observer's 20 % model
//! error over the 1.2 s delay, FMFAPC's loop limit-cycles at c ≥ 0.2 and is quiet at
//! c ≤ 0.1 (README, *Defaults and where they come from*, has the scan for all three
//! controllers: MFAPC's and MFAC's loops are unstable through the delay at every c, and they
//! saturate).
//! MFAC's eq 34 on such an axis has poles of modulus √a whatever c is (its damping is the
//! plant's). Φ̂(1) = c·I, the reset bounds (β₁ = c/10, αβ₁ = 3c, β₂ = c/2) and Table 2's
//! λ, μ, ζ, ρ then hold for every controller. The earlier scale (ν_s = ν_max, the
//! full-effort speeds) put the surge Jacobian at 0.0045, far below β₁, with the estimate
//! stuck at its initial 1: the plant violated Assumption 3. Both scales can be set by hand
//! (`controllers.normalisation`).
//!
//! # Law and disturbance term (defaults)
//!
//! MFAPC uses eq 23 by default, the law the paper's convergence proof is written for
//! (Appendix A, eq A6); eq 22 is available. F_N enters as eq 13 sums it (row i shifted by
//! i·f̂_d(k)); see [`DisturbancePrediction`] for the alternatives. The PJM estimator
//! subtracts the trend of sample k−1 in eq 17 ([`pjm::EstimatorDisturbance`]), while F_N is
//! built from eq 12's f̂_d(k) ([`LawDisturbance`] says why the two differ).
//!
//! # Matrix norm
//!
//! ‖·‖ in eqs 23 and 34 is the Frobenius norm (cheap, smooth, and for a diagonal Φ the sum of
//! the squared channel gains), a documented choice: the paper does not say.

pub mod ar;
pub mod controller;
pub mod mfac;
pub mod mfapc;
pub mod pi;
pub mod pjm;
pub mod registry;
mod reset;
pub mod script;
pub mod smith;

pub use registry::{ControllerKind, Enabled, CONTROLLER_COUNT};
pub use reset::ResetRule;

use serde::{Deserialize, Serialize};

use super::Mat3;

/// Largest control horizon N_u supported (fixes the size of the eq 22 system: 3·5 = 15).
pub const MAX_NU: usize = 5;
/// Largest prediction horizon N.
pub const MAX_N: usize = 50;
/// Largest AR order n_p (Remark 3: usually 2 to 7).
pub const MAX_AR_ORDER: usize = 7;

/// Which MFAPC control law to use.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ControlLaw {
    /// Eq 22: ΔU = (Ξ̂₁ᵀΞ̂₁ + λI)⁻¹ Ξ̂₁ᵀ[X_d − E x̂ − F_N], solved by Cholesky factorisation.
    Eq22,
    /// Eq 23: ΔU = Ξ̂₁ᵀ[X_d − E x̂ − F_N] / (λ + ‖Ξ̂₁‖²), the paper's simplification and the
    /// law of its convergence proof (Appendix A). The default.
    #[default]
    Eq23,
}

/// How the disturbance estimate enters the N-step prediction (F_N of eq 15).
///
/// Eq 13 adds f_d(k+i−1) to every step's increment, so x̂(k+i) holds f_d(k) + … + f_d(k+i−1):
/// stacked into eq 15, F_N's row i is that sum, written in the same shorthand as Ξ̂₁, whose row
/// i also sums i blocks. With f_d held at f̂_d(k) (its change rate is bounded, Remark 2) row i
/// is i·f̂_d(k): [`DisturbancePrediction::Accumulated`], the default. Reading the printed
/// F_N = [f_d(k), …, f_d(k+N−1)] literally, with f_d held, shifts every row by f̂_d(k) once:
/// [`DisturbancePrediction::Held`]; that prediction says the vehicle's velocity trend stops
/// after one sample, and the loop rings (README, *Defaults and where they come from*).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DisturbancePrediction {
    /// Every predicted sample shifted by f̂_d(k) once, F_N = [f̂_d(k), …, f̂_d(k)] (eq 15 taken
    /// literally).
    Held,
    /// Eq 13 summed: row i is shifted by i·f̂_d(k) (f_d persists and accumulates). The default.
    #[default]
    Accumulated,
    /// F_N = 0, as eq 22 is printed.
    Off,
}

/// Which disturbance estimate F_N (eq 15) is built from.
///
/// The PJM estimator and the law need f_d for different purposes, and one reading does not
/// serve both (README, *Defaults and where they come from*, has the measurement). Eq 17 fits
/// Φ to Δx(k) − f_d(k−1), so it needs everything in Δx that the last input change did not
/// cause; for a velocity that integrates the force that is the trend Δx(k−1)
/// ([`pjm::EstimatorDisturbance::Trend`]). F_N predicts what persists when the inputs stop
/// changing under the data model of eqs 13–15, in which an input change steps the velocity
/// once (Ξ̂₁ holds each Φ̂ once per row): that is the trend minus the step the last change
/// already made, eq 12's f̂_d(k) = Δx(k) − Φ̂Δu(k−1).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LawDisturbance {
    /// Eq 12's f̂_d(k), as printed. The default.
    #[default]
    Eq12,
    /// The estimator's own disturbance of sample k ([`pjm::PjmEstimator::own_disturbance`]):
    /// the trend Δx(k) under the default estimator reading, so that estimator and law share
    /// one disturbance model.
    Estimator,
}

/// Reset rule bounds of §3.2, applied to the estimated and the predicted PJM. Defaults from
/// the nominal PJM c·I of the normalisation (c = 0.1): β₁ = c/10, αβ₁ = 3c, β₂ = c/2, so that
/// the true one-sample Jacobian (≈ c on the diagonal, |φ_ij| ≲ 0.01 off it) lies inside
/// Assumption 3's bounds with a margin for plant uncertainty.
///
/// * diagonal φ_ii is reset to φ_ii(1) when |φ_ii| ≤ β₁, |φ_ii| ≥ αβ₁ or its sign differs
///   from that of φ_ii(1);
/// * off-diagonal φ_ij is reset to φ_ij(1) when |φ_ij| ≥ β₂ or its sign differs from that of
///   φ_ij(1).
///
/// "Sign" is read as printed: sign(0) = 0. An element that starts at 0 is therefore reset
/// whenever it leaves 0, so a diagonal Φ̂(1) keeps Φ̂ diagonal and each input drives its own
/// axis only: Assumption 3's invariant signs, applied to the zero pattern too. Learning the
/// couplings (`learn_couplings`, off by default) exempts an element that starts at 0 from the
/// sign test and keeps only the magnitude bound β₂. That was this tool's default before
/// issue 25; under the delay MFAC then learned a surge → yaw coupling φ̂₁₃ ≈ −0.018 (the
/// true |φ_ij| ≤ 0.01) and left the comb (README, *Ablations*).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ResetConfig {
    /// Lower bound β₁ on |φ_ii| (> 0). Default (see the parameter table; c/10).
    pub beta1: f64,
    /// Upper bound β₂ on |φ_ij|, i ≠ j (> 0). Default (see the parameter table; c/2).
    pub beta2: f64,
    /// α ≥ 1: |φ_ii| must stay below αβ₁. Default (see the parameter table; upper bound 0.3 = 3c).
    pub alpha: f64,
    /// Whether the rules apply at all (an ablation: `false` keeps every estimate and
    /// prediction as computed, except a non-finite one, which is still put back). Default on.
    pub enabled: bool,
    /// Let an element whose initial value is 0 learn freely within ±β₂ (no sign test for it),
    /// so that Φ̂ picks up couplings between the axes. Default off: §3.2 as printed, where
    /// sign(0) = 0 and such an element stays at 0.
    pub learn_couplings: bool,
}

impl Default for ResetConfig {
    fn default() -> Self {
        Self {
            beta1: 0.1 * NOMINAL_PJM,
            beta2: 0.5 * NOMINAL_PJM,
            alpha: 30.0,
            enabled: true,
            learn_couplings: false,
        }
    }
}

/// Bit `3·i + j` is set when element (i, j) of a PJM was reset.
pub type ResetMask = u16;

impl ResetConfig {
    /// Applies the reset rules to `phi` in place, resetting towards `phi1` = Φ̂(1).
    #[inline]
    pub fn apply(&self, phi: &mut Mat3, phi1: &Mat3) -> ResetMask {
        let mut mask = 0;
        // nalgebra stores column-major: slice index 3c + r holds element (r, c).
        let target = phi1.as_slice();
        for (idx, x) in phi.as_mut_slice().iter_mut().enumerate() {
            let (value, reset) = self.apply_element(*x, target[idx], idx % 4 == 0);
            *x = value;
            mask |= (reset as ResetMask) << element_bit(idx);
        }
        mask
    }

    /// The rules for one element: `x` its value, `x1` its initial value φ(1), `diagonal`
    /// whether it is a φ_ii. Returns the value after the rules and whether it was reset.
    #[inline(always)]
    fn apply_element(&self, x: f64, x1: f64, diagonal: bool) -> (f64, bool) {
        let a = x.abs();
        // sign(x) ≠ sign(x1) with sign(0) = 0 (§3.2 as printed); with `learn_couplings` an
        // element starting at 0 is exempt. `&` and `|`, not `&&` and `||`: the tests are
        // cheap, and this way the rule needs no branches.
        let sign_differs = ((x > 0.0) != (x1 > 0.0)) | ((x < 0.0) != (x1 < 0.0));
        let sign_flipped = sign_differs & !(self.learn_couplings & (x1 == 0.0));
        let out_of_bounds = if diagonal {
            (a <= self.beta1) | (a >= self.alpha * self.beta1)
        } else {
            a >= self.beta2
        };
        // NaN fails every comparison, so test finiteness explicitly.
        let reset = !a.is_finite() | (self.enabled & (out_of_bounds | sign_flipped));
        (if reset { x1 } else { x }, reset)
    }
}

/// Bit of [`ResetMask`] for column-major slice index `idx` = 3c + r: 3r + c.
#[inline(always)]
const fn element_bit(idx: usize) -> usize {
    3 * (idx % 3) + idx / 3
}

/// The default nominal PJM diagonal c of the normalisation (see the module docs).
pub const NOMINAL_PJM: f64 = 0.1;

/// Input/output scales of the normalisation (see the module docs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Normalisation {
    /// Input scale τ_s = [F_u, F_v, M_r] in N, N, N·m (> 0); `null` = the actuator limits.
    pub tau_scale: Option<[f64; 3]>,
    /// Output scale ν_s = [u, v, r] in m/s, m/s, rad/s (> 0); `null` = T_s τ_s,i / (c M_ii)
    /// of the nominal vehicle, with c = `nominal_pjm` (0.0582 m/s, 0.141 m/s, 0.302 rad/s at
    /// the defaults).
    pub nu_scale: Option<[f64; 3]>,
    /// c in (0, 10]: the nominal one-sample Jacobian in normalised units when `nu_scale` is
    /// `null` (the diagonal of Φ̂(1) should match it). Default (see the parameter table; = 1/N, see the module docs).
    pub nominal_pjm: f64,
}

impl Default for Normalisation {
    fn default() -> Self {
        Self {
            tau_scale: None,
            nu_scale: None,
            nominal_pjm: NOMINAL_PJM,
        }
    }
}

/// Parameters shared by all controllers (config key `controllers`). Defaults are Table 2
/// where the paper gives a value, documented choices otherwise.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControllersConfig {
    /// Which controllers to run.
    pub enabled: Enabled,
    /// λ > 0, weight on input changes (eqs 21–23, 34). Default (see the parameter table; Table 2).
    pub lambda: f64,
    /// μ > 0, penalty of the PJM estimator (eqs 16–17). Default (see the parameter table; Table 2).
    pub mu: f64,
    /// ζ ∈ (0, 2], step of the PJM estimator (eq 17). Default (see the parameter table; Table 2).
    pub zeta: f64,
    /// ρ ∈ (0, 1], step factor of the control laws: eq 34 for MFAC; eq 24 has none, so for
    /// MFAPC it scales gᵀΔU, and ρ = 1 is eq 24 as printed. Default (see the parameter table; Table 2).
    pub rho: f64,
    /// Prediction horizon N ≥ N_u (eqs 13–15). The default (parameter table): 1 s at T_s = 0.1 s, about the
    /// paper's delay (the paper gives no value).
    pub horizon_n: usize,
    /// Control horizon N_u in 1..=5 (eqs 15, 22). Default (see the parameter table; the paper gives no value; with
    /// N_u = 1 the PJM prediction of eqs 18–20 would not be used at all).
    pub horizon_nu: usize,
    /// AR order n_p in 1..=7 (eq 18, Remark 3 suggests 2–7).
    pub ar_order: usize,
    /// δ ∈ (0, 1], penalty of the AR coefficient update (eqs 19–20).
    pub delta: f64,
    /// Predict Φ̂(k+1) … Φ̂(k+N_u−1) with the AR model (eqs 18–20); `false` holds Φ̂(k) over
    /// the control horizon (an ablation). Default on.
    pub ar_prediction: bool,
    /// Reset rule bounds (§3.2).
    pub reset: ResetConfig,
    /// Initial PJM Φ̂(1), row-major, in normalised units. Default c·I = 0.1·I, the nominal
    /// one-sample Jacobian (see the module docs).
    pub phi_init: [[f64; 3]; 3],
    /// MFAPC control law. Default eq 23.
    pub law: ControlLaw,
    /// How f̂_d enters the MFAPC prediction (eqs 13, 15). Default `accumulated` (eq 13 summed).
    pub disturbance_prediction: DisturbancePrediction,
    /// Which disturbance estimate the PJM estimator subtracts (eqs 16–17). Default `trend`
    /// (see [`pjm::EstimatorDisturbance`]).
    pub estimator_disturbance: pjm::EstimatorDisturbance,
    /// Which disturbance estimate F_N is built from (eq 15). Default `eq12` (see
    /// [`LawDisturbance`]).
    pub law_disturbance: LawDisturbance,
    /// Detune MFAC's and MFAPC's step factor ρ for the delay their loops see, by one written
    /// rule: the largest γ ≤ 1 at which the nominal loop through that delay keeps a gain
    /// margin of 2 ([`crate::stability::detuning_factor`]). Default off: one parameter set
    /// for all three controllers, as in the paper's Table 2.
    pub detune_for_delay: bool,
    /// Signal scales.
    pub normalisation: Normalisation,
    /// Tuning rule of the PI references (PI and Smith-PI; not used by the paper's three).
    pub pi: pi::PiConfig,
    /// The script controllers' laws, entry i for `script{i+1}` (at most 3; see
    /// [`script`]). Empty by default, and then not written.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub scripts: Vec<script::ScriptSpec>,
}

impl Default for ControllersConfig {
    fn default() -> Self {
        Self {
            enabled: Enabled::default(),
            lambda: 0.56,
            mu: 1.0,
            zeta: 0.8,
            rho: 1.0,
            horizon_n: 10,
            horizon_nu: 3,
            ar_order: 3,
            delta: 1.0,
            ar_prediction: true,
            reset: ResetConfig::default(),
            phi_init: [
                [NOMINAL_PJM, 0.0, 0.0],
                [0.0, NOMINAL_PJM, 0.0],
                [0.0, 0.0, NOMINAL_PJM],
            ],
            law: ControlLaw::Eq23,
            disturbance_prediction: DisturbancePrediction::Accumulated,
            estimator_disturbance: pjm::EstimatorDisturbance::Trend,
            law_disturbance: LawDisturbance::Eq12,
            detune_for_delay: false,
            normalisation: Normalisation::default(),
            pi: pi::PiConfig::default(),
            scripts: Vec::new(),
        }
    }
}

impl ControllersConfig {
    /// The name controller `kind` goes by in tables, legends and JSON: a script's own name
    /// (`controllers.scripts[i].name`) when it has one, the built-in name otherwise.
    pub fn name_of(&self, kind: ControllerKind) -> &str {
        match kind.script_slot() {
            Some(i) => script::name_in(self, i),
            None => kind.spec().name,
        }
    }

    /// Whether the lane of `kind` feeds it the fuzzy observer's estimate: the spec's
    /// `uses_observer`, or a script's own.
    pub fn uses_observer(&self, kind: ControllerKind) -> bool {
        match kind.script_slot() {
            Some(i) => self.scripts.get(i).is_some_and(|s| s.uses_observer),
            None => kind.spec().uses_observer,
        }
    }

    /// The script of controller `kind`, if it is a script controller with one.
    pub fn script(&self, kind: ControllerKind) -> Option<&script::ScriptSpec> {
        kind.script_slot().and_then(|i| self.scripts.get(i))
    }

    /// Checks `scripts` ([`script::validate_entry`]) and that no script controller is switched on
    /// without its entry (the config check calls this).
    pub fn validate_scripts(&self, e: &mut Vec<crate::error::FieldError>) {
        use crate::error::FieldError;
        if self.scripts.len() > script::MAX_SCRIPTS {
            e.push(FieldError::new(
                "controllers.scripts",
                format!("{} scripts", self.scripts.len()),
                format!("at most {} scripts", script::MAX_SCRIPTS),
            ));
        }
        for (i, s) in self.scripts.iter().enumerate().take(script::MAX_SCRIPTS) {
            let others: Vec<&str> = ControllerKind::ALL
                .into_iter()
                .filter(|k| k.script_slot() != Some(i))
                .map(|k| self.name_of(k))
                .collect();
            script::validate_entry(i, s, &others, e);
        }
        for kind in ControllerKind::ALL {
            let Some(i) = kind.script_slot() else {
                continue;
            };
            if self.enabled.includes(kind) && i >= self.scripts.len() {
                e.push(FieldError::new(
                    format!("controllers.enabled.{}", kind.spec().key),
                    "true",
                    format!("false, or a script in controllers.scripts[{i}]"),
                ));
            }
        }
    }

    /// Φ̂(1) as a matrix.
    pub fn phi_init_matrix(&self) -> Mat3 {
        let p = &self.phi_init;
        Mat3::new(
            p[0][0], p[0][1], p[0][2], p[1][0], p[1][1], p[1][2], p[2][0], p[2][1], p[2][2],
        )
    }
}

/// Row-major copy of a 3×3 matrix (for time series and JSON).
pub fn mat_to_array(m: &Mat3) -> [f64; 9] {
    [
        m[(0, 0)],
        m[(0, 1)],
        m[(0, 2)],
        m[(1, 0)],
        m[(1, 1)],
        m[(1, 2)],
        m[(2, 0)],
        m[(2, 1)],
        m[(2, 2)],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_reset_rule_fires_exactly_when_its_condition_holds() {
        let r = ResetConfig {
            beta1: 0.1,
            beta2: 0.5,
            alpha: 20.0,
            enabled: true,
            learn_couplings: true,
        };
        let phi1 = Mat3::new(1.0, 0.0, 0.2, 0.0, 1.0, 0.0, -0.1, 0.0, 1.0);
        // Nothing out of bounds: no reset.
        let mut phi = Mat3::new(1.5, 0.3, 0.1, -0.4, 0.5, 0.0, -0.3, 0.49, 1.99);
        assert_eq!(r.apply(&mut phi, &phi1), 0);
        // Diagonal too small, too large, sign flipped.
        for (val, why) in [(0.1, "|φ| ≤ β1"), (2.0, "|φ| ≥ αβ1"), (-1.0, "sign")] {
            let mut phi = phi1;
            phi[(1, 1)] = val;
            assert_eq!(r.apply(&mut phi, &phi1), 1 << 4, "{why}");
            assert_eq!(phi[(1, 1)], 1.0);
        }
        // Off-diagonal too large, or sign flipped where the initial value has a sign.
        let mut phi = phi1;
        phi[(0, 1)] = -0.5;
        phi[(0, 2)] = -0.05;
        phi[(2, 0)] = -0.3;
        assert_eq!(r.apply(&mut phi, &phi1), (1 << 1) | (1 << 2));
        assert_eq!((phi[(0, 1)], phi[(0, 2)], phi[(2, 0)]), (0.0, 0.2, -0.3));
        // A non-finite element is always reset.
        let mut phi = phi1;
        phi[(2, 2)] = f64::NAN;
        assert_eq!(r.apply(&mut phi, &phi1), 1 << 8);
    }

    /// Regression (issue 25): §3.2 as printed, sign(0) = 0, so an element that starts at 0
    /// is put back to 0 as soon as it leaves it; only `learn_couplings` lets it move.
    #[test]
    fn issue_25_printed_sign_test_keeps_a_diagonal_start_diagonal() {
        let printed = ResetConfig::default();
        assert!(!printed.learn_couplings);
        let phi1 = Mat3::identity() * 0.1;
        let mut phi = Mat3::new(0.09, 0.001, -0.018, 0.0, 0.11, 0.0, -0.002, 0.0, 0.05);
        let mask = printed.apply(&mut phi, &phi1);
        assert_eq!(mask, (1 << 1) | (1 << 2) | (1 << 6));
        assert_eq!(
            phi,
            Mat3::new(0.09, 0.0, 0.0, 0.0, 0.11, 0.0, 0.0, 0.0, 0.05)
        );
        // Learning couplings: the same off-diagonals stay (all below β₂ = 0.05).
        let learn = ResetConfig {
            learn_couplings: true,
            ..printed
        };
        let mut phi = Mat3::new(0.09, 0.001, -0.018, 0.0, 0.11, 0.0, -0.002, 0.0, 0.05);
        assert_eq!(learn.apply(&mut phi, &phi1), 0);
        assert_eq!(phi[(0, 2)], -0.018);
    }
}
