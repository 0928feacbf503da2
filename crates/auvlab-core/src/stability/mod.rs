//! Numerical checks of the paper's stability conditions for the current parameters.
//!
//! * **Theorem 1** (MFAPC convergence, Appendix A) rests on Assumption 3 (β₁ ≤ |φ_ii| ≤ αβ₁,
//!   |φ_ij| ≤ β₂, β₂ > β₁(2α+1)(m−1), α ≥ 1, invariant signs) and on λ > λ_min from eq A14.
//!   We check the assumption's inequalities on the parameters, the PJMs a run actually
//!   estimated, and a sufficient λ_min: eq A14 asks
//!   N(α²β₁² + (m−1)β₂²)/(λ + ‖Ξ̂₁‖²) < 1, which holds for every Ξ̂₁ when
//!   λ > λ_min = N(α²β₁² + (m−1)β₂²).
//! * **Theorem 2** (observer, Appendix B): with A_d = 0 (our plant delays the measurement,
//!   not the state) the error dynamics of eq 28 are e(k+1) = Σ_i Σ_j h_i h_j E_ij e on the
//!   augmented [ν; b] model. The certificate ([`ObserverCertificate`]): a common P ≻ 0 with
//!   EᵀPE − a²P ≺ 0 for every rule's E_ii and every pair's ½(E_ij + E_ji) (eqs 31, 33, A24–A25,
//!   sufficient for any weights), from the LMI design ([`crate::observer::lmi`], solved by
//!   [`crate::lmi`]) or, for pole-placement gains, from the analysis LMI in P; every number
//!   is verified by eigenvalues. We also check that every rule pair's matrix is stable
//!   (spectral radius < 1, necessary), a quick Stein-equation candidate P and the blends at
//!   frozen premises. (30) and (32) are for the state-feedback law 27, which FMFAPC does not
//!   use; they are not solved.
//!
//! Each check reports pass or fail with its numbers and says what it does not cover.

use serde::{Deserialize, Serialize};

mod delayed;
mod poles;
mod theorem1;
mod theorem2;

pub use delayed::{
    delayed_loop_checks, delayed_loops, detuning_applies, detuning_factor, effective_rho,
    loop_delay, DelayedLoop,
};
pub use poles::{loop_damping, nominal_axis_poles, AxisPole};
pub use theorem1::theorem1;
pub use theorem2::{
    build_observer, certificate, certificate_checks, theorem2, ObserverCertificate,
};

/// One checked condition.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Check {
    /// What is checked, with the paper's reference.
    pub name: String,
    /// The controller the check is about (its display name, e.g. `"MFAC"`), or `None` for a
    /// check of the parameters or the observer that no one controller owns.
    #[serde(default)]
    pub controller: Option<String>,
    /// Whether it holds.
    pub passed: bool,
    /// The number behind the verdict where there is one (e.g. the largest closed-loop |z|),
    /// in the unit the name says.
    #[serde(default)]
    pub value: Option<f64>,
    /// The numbers behind the verdict.
    pub detail: String,
    /// What a pass does not prove.
    pub caveat: String,
}

/// A bound as people write it: β₁ = c/10 reads 0.01, not 0.010000000000000002.
pub(super) fn short(v: f64) -> String {
    format!("{}", (v * 1e6).round() / 1e6)
}

/// A [`Check`] from borrowed text.
pub(super) fn check(name: &str, passed: bool, detail: String, caveat: &str) -> Check {
    Check {
        name: name.to_string(),
        controller: None,
        passed,
        value: None,
        detail,
        caveat: caveat.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;
    use crate::sim::Simulation;

    #[test]
    fn default_observer_passes_and_lambda_min_is_reported() {
        let cfg = Config::default();
        let t2 = theorem2(&cfg);
        assert!(t2[0].passed, "{t2:#?}");
        let frozen = t2
            .iter()
            .find(|c| c.name.contains("frozen premise"))
            .unwrap();
        assert!(frozen.passed, "{frozen:?}");
        // An observer with poles outside the unit circle is caught.
        let mut bad = cfg.clone();
        bad.observer.gains = crate::observer::ObserverGains::PolePlacement;
        bad.observer.pole = 0.0;
        bad.observer.premise_max = [3.0, 3.0, 3.0];
        let t2 = theorem2(&bad);
        assert!(
            !t2[0].passed
                || !t2
                    .iter()
                    .find(|c| c.name.contains("frozen premise"))
                    .unwrap()
                    .passed,
            "{t2:#?}"
        );
        // Theorem 1's sufficient λ bound is far above Table 2's λ: reported, not hidden.
        let t1 = theorem1(&cfg, None);
        let lam = t1.iter().find(|c| c.name.starts_with("λ > λ_min")).unwrap();
        assert!(!lam.passed && lam.detail.contains("λ_min"));
        let mut looser = cfg.clone();
        looser.controllers.lambda = 1000.0;
        assert!(
            theorem1(&looser, None)
                .iter()
                .find(|c| c.name.starts_with("λ > λ_min"))
                .unwrap()
                .passed
        );
    }

    #[test]
    fn run_checks_report_the_observed_pjm_range() {
        let mut cfg = Config::default();
        cfg.simulation.duration = Some(30.0);
        cfg.recording.true_pjm = true;
        let r = Simulation::new(&cfg).unwrap().run();
        let t1 = theorem1(&cfg, r.lanes.first());
        assert!(t1
            .iter()
            .any(|c| c.name.contains("over the run") && c.detail.contains("resets")));
        let truth = t1
            .iter()
            .find(|c| c.name.contains("true Jacobian"))
            .unwrap();
        assert!(truth.passed, "{truth:?}");
    }

    #[test]
    fn nominal_loops_of_the_defaults_have_the_documented_poles() {
        let cfg = Config::default();
        let poles = nominal_axis_poles(&cfg);
        for (mfac, mfapc) in poles {
            // Eq 23 with F_N accumulated at c = 0.1: real, stable poles on every axis.
            assert!(mfapc.modulus < 0.95 && mfapc.damping > 0.9, "{mfapc:?}");
            // Eq 34: |z|² = a (the damping is the plant's own).
            assert!(mfac.modulus < 1.0, "{mfac:?}");
        }
        // Surge: MFAC's pole is the lightly damped √a the module docs of `control` describe.
        assert!(poles[0].0.damping < 0.1, "{:?}", poles[0].0);
        let checks = loop_damping(&cfg);
        assert!(!checks[0].passed && checks[1].passed, "{checks:#?}");
        // At c = 1 (Φ = I) the predictive loop rings on the surge axis.
        let mut c1 = cfg.clone();
        c1.controllers.normalisation.nominal_pjm = 1.0;
        c1.controllers.phi_init = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let p1 = nominal_axis_poles(&c1);
        assert!(
            p1[0].1.damping < 0.3 && p1[0].1.angle > 0.0,
            "{:?}",
            p1[0].1
        );
    }

    /// Regression (issue 11): under the old scaling (ν_s = the full-effort speeds) the surge
    /// Jacobian was 0.0045, below β₁, and the check only looked at signs.
    #[test]
    fn issue_11_a_plant_outside_assumption_3_is_reported_plainly() {
        let mut cfg = Config::default();
        cfg.simulation.duration = Some(10.0);
        cfg.recording.true_pjm = true;
        cfg.controllers.normalisation.nu_scale =
            Some(cfg.plant.vehicle.full_effort_speeds().into());
        let r = Simulation::new(&cfg).unwrap().run();
        let t1 = theorem1(&cfg, r.lanes.first());
        let truth = t1
            .iter()
            .find(|c| c.name.contains("true Jacobian"))
            .unwrap();
        assert!(
            !truth.passed && truth.detail.contains("OUTSIDE"),
            "{truth:?}"
        );
    }
}
