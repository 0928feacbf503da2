//! Numerical checks of the paper's stability conditions for the current parameters.
//!
//! * **Theorem 1** (MFAPC convergence, Appendix A) rests on Assumption 3 (β₁ ≤ |φ_ii| ≤ αβ₁,
//!   |φ_ij| ≤ β₂, β₂ > β₁(2α+1)(m−1), α ≥ 1, invariant signs) and on λ > λ_min from eq A14.
//!   We check the assumption's inequalities on the parameters, the PJMs a run actually
//!   estimated, and a sufficient λ_min: eq A14 asks
//!   N(α²β₁² + (m−1)β₂²)/(λ + ‖Ξ̂₁‖²) < 1, which holds for every Ξ̂₁ when
//!   λ > λ_min = N(α²β₁² + (m−1)β₂²).
//! * **Theorem 2** (observer, Appendix B): with A_d = 0 (our plant delays the measurement,
//!   not the state) the error dynamics of eq 28 are e(k+1) = Σ_i Σ_j h_i h_j (Φ_i − G_i C_j) e.
//!   We check that every rule pair's matrix is stable (spectral radius < 1, necessary) and
//!   that one quadratic Lyapunov function V = eᵀPe, P solving the Stein equation of rule 1,
//!   decreases for every pair and every symmetrised pair (the structure of eqs A24–A25,
//!   sufficient for any weights). The LMIs (30)–(33) themselves need a semidefinite solver,
//!   which this tool does not have.
//!
//! Each check reports pass or fail with its numbers and says what it does not cover.

use nalgebra::SMatrix;
use serde::{Deserialize, Serialize};

use super::config::Config;
use super::observer::AuvObserver;
use super::sim::LaneResult;

/// One checked condition.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Check {
    /// What is checked, with the paper's reference.
    pub name: String,
    /// Whether it holds.
    pub passed: bool,
    /// The numbers behind the verdict.
    pub detail: String,
    /// What a pass does not prove.
    pub caveat: String,
}

fn check(name: &str, passed: bool, detail: String, caveat: &str) -> Check {
    Check {
        name: name.to_string(),
        passed,
        detail,
        caveat: caveat.to_string(),
    }
}

/// Theorem 1's conditions for the parameters of `cfg`; with `lane`, also on the PJMs that run
/// estimated (MFAPC and FMFAPC use Ξ̂₁, MFAC its own law; Assumption 3 concerns Φ̂ for all).
pub fn theorem1(cfg: &Config, lane: Option<&LaneResult>) -> Vec<Check> {
    let p = &cfg.controllers;
    let r = &p.reset;
    let m = 3.0;
    let n = p.horizon_n as f64;
    let mut out = vec![
        check(
            "α ≥ 1 (Assumption 3)",
            r.alpha >= 1.0,
            format!("α = {}", r.alpha),
            "",
        ),
        check(
            "β₂ > β₁(2α+1)(m−1) (Assumption 3, as printed)",
            r.beta2 > r.beta1 * (2.0 * r.alpha + 1.0) * (m - 1.0),
            format!(
                "β₂ = {} vs β₁(2α+1)(m−1) = {:.4}",
                r.beta2,
                r.beta1 * (2.0 * r.alpha + 1.0) * (m - 1.0)
            ),
            "As printed this asks the off-diagonal bound to exceed the diagonal one, which contradicts the diagonal dominance the assumption names; the proof's eq A13 uses it only to bound a sum.",
        ),
    ];
    let lambda_min = n * (r.alpha * r.alpha * r.beta1 * r.beta1 + (m - 1.0) * r.beta2 * r.beta2);
    out.push(check(
        "λ > λ_min (eq A14, sufficient form)",
        p.lambda > lambda_min,
        format!("λ = {} vs λ_min = N(α²β₁² + (m−1)β₂²) = {lambda_min:.3}", p.lambda),
        "Sufficient for every Ξ̂₁; with the ‖Ξ̂₁‖² of an actual run a smaller λ can satisfy eq A14. The proof also assumes a constant reference.",
    ));
    if let Some(l) = lane {
        let s = &l.series;
        if !s.phi.is_empty() {
            let mut diag_min = f64::INFINITY;
            let mut diag_max: f64 = 0.0;
            let mut off_max: f64 = 0.0;
            for phi in &s.phi {
                for i in 0..3 {
                    for j in 0..3 {
                        let v = phi[3 * i + j].abs();
                        if i == j {
                            diag_min = diag_min.min(v);
                            diag_max = diag_max.max(v);
                        } else {
                            off_max = off_max.max(v);
                        }
                    }
                }
            }
            let resets: u32 = s.resets.iter().map(|m| m.count_ones()).sum();
            out.push(check(
                &format!("{}: β₁ ≤ |φ̂_ii| ≤ αβ₁, |φ̂_ij| ≤ β₂ over the run", l.controller),
                diag_min >= r.beta1 && diag_max <= r.alpha * r.beta1 && off_max <= r.beta2,
                format!(
                    "|φ̂_ii| in [{diag_min:.4}, {diag_max:.4}] (bounds [{}, {}]), max |φ̂_ij| = {off_max:.4} (β₂ = {}); {resets} element resets",
                    r.beta1,
                    r.alpha * r.beta1,
                    r.beta2
                ),
                "The reset rules enforce these bounds on the estimate; Assumption 3 is about the true PJM, which the data model only defines implicitly.",
            ));
            if !s.phi_true.is_empty() {
                let mut worst: f64 = 0.0;
                for (est, tru) in s.phi.iter().zip(&s.phi_true) {
                    for e in 0..9 {
                        worst = worst.max((est[e] - tru[e]).abs());
                    }
                }
                let sign_kept = s.phi_true.iter().all(|t| (0..3).all(|i| t[4 * i] > 0.0));
                out.push(check(
                    &format!("{}: true Jacobian keeps the diagonal sign", l.controller),
                    sign_kept,
                    format!("largest |φ̂ − φ_true| over the run: {worst:.4}"),
                    "The true one-sample Jacobian of the plant, by finite differences.",
                ));
            }
        }
    }
    out
}

type M6 = SMatrix<f64, 6, 6>;

fn error_matrix(
    phi: &nalgebra::Matrix3<f64>,
    gamma: &nalgebra::Matrix3<f64>,
    l_nu: &nalgebra::Matrix3<f64>,
    l_b: &nalgebra::Matrix3<f64>,
) -> M6 {
    // Augmented [ν; b] model Φ_a = [[Φ, Γ], [0, I]], C = [I 0], gain L = [L_ν; L_b]:
    // predictor-form error matrix Φ_a (I − L C).
    let mut pa = M6::identity();
    pa.fixed_view_mut::<3, 3>(0, 0).copy_from(phi);
    pa.fixed_view_mut::<3, 3>(0, 3).copy_from(gamma);
    let mut ilc = M6::identity();
    ilc.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(nalgebra::Matrix3::identity() - l_nu));
    ilc.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-l_b));
    pa * ilc
}

fn spectral_radius(m: &M6) -> f64 {
    m.complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max)
}

/// P = Σ (Aᵀ)ᵏ Q Aᵏ with Q = I (the Stein equation AᵀPA − P = −I), by doubling; `None` if A
/// is not stable.
fn stein(a: &M6) -> Option<M6> {
    if spectral_radius(a) >= 1.0 {
        return None;
    }
    let mut p = M6::identity();
    let mut ak = *a;
    for _ in 0..40 {
        p += ak.transpose() * p * ak;
        ak = ak * ak;
        if ak.abs().max() < 1e-18 {
            break;
        }
    }
    Some(p)
}

fn max_sym_eig(m: &M6) -> f64 {
    let s = (m + m.transpose()) * 0.5;
    s.symmetric_eigenvalues().max()
}

/// Theorem 2's conditions for the observer that `cfg` builds.
pub fn theorem2(cfg: &Config) -> Vec<Check> {
    let ts = cfg.simulation.sample_time;
    let obs = AuvObserver::new(
        &cfg.plant.vehicle.mismatched(cfg.observer.model_mismatch),
        &cfg.observer,
        ts,
        cfg.delay_samples(),
        cfg.input_delay_samples(),
    );
    let models = obs.local_models();
    let mut pairs = Vec::new();
    for (i, (phi, gamma, _, _)) in models.iter().enumerate() {
        for (j, (_, _, l_nu, l_b)) in models.iter().enumerate() {
            pairs.push((i, j, error_matrix(phi, gamma, l_nu, l_b)));
        }
    }
    let (worst_pair, worst_rho) = pairs
        .iter()
        .map(|(i, j, a)| ((*i, *j), spectral_radius(a)))
        .fold(((0, 0), 0.0), |acc, x| if x.1 > acc.1 { x } else { acc });
    let mut out = vec![check(
        "every rule pair's error matrix is stable (eq 28)",
        worst_rho < 1.0,
        format!(
            "largest spectral radius {worst_rho:.4} (rules {} and {}) over {} pairs; the design places every rule's poles at {}",
            worst_pair.0 + 1,
            worst_pair.1 + 1,
            pairs.len(),
            cfg.observer.pole
        ),
        "Necessary, not sufficient: blended dynamics can be unstable although every pair is stable.",
    )];
    // Candidate Lyapunov matrices: the Stein solution of each rule's own error matrix and of
    // the mean over all pairs; keep the one with the best worst case.
    let n_rules = models.len();
    let mean = pairs.iter().fold(M6::zeros(), |acc, (_, _, a)| acc + a) / pairs.len() as f64;
    let candidates: Vec<(String, M6)> = (0..n_rules)
        .filter_map(|i| stein(&pairs[i * n_rules + i].2).map(|p| (format!("rule {}", i + 1), p)))
        .chain(stein(&mean).map(|p| ("the mean of all pairs".to_string(), p)))
        .collect();
    let worst_for = |p: &M6| {
        let mut worst = f64::NEG_INFINITY;
        for (i, j, a) in &pairs {
            let sym = (i < j).then(|| (a + pairs[*j * n_rules + *i].2) * 0.5);
            for m in std::iter::once(*a).chain(sym) {
                worst = worst.max(max_sym_eig(&(m.transpose() * p * m - p)));
            }
        }
        worst
    };
    let best = candidates
        .iter()
        .map(|(name, p)| (name.clone(), worst_for(p)))
        .min_by(|a, b| a.1.total_cmp(&b.1));
    match best {
        Some((name, worst)) => {
            out.push(check(
                "one quadratic Lyapunov function decreases for all pairs (eqs A24–A25)",
                worst < 0.0,
                format!("best P tried (Stein equation of {name}): largest eigenvalue of AᵀPA − P over all pairs and symmetrised pairs = {worst:.4e}"),
                "Sufficient for any rule weights. The paper's LMIs (30)–(33) search over all P with a semidefinite solver; a failure here does not mean they have no solution.",
            ));
        }
        None => out.push(check(
            "one quadratic Lyapunov function decreases for all pairs (eqs A24–A25)",
            false,
            "no rule's error matrix is stable, so no candidate P exists".into(),
            "",
        )),
    }
    // The blend the observer actually runs: model and gains weighted alike, premise frozen.
    let top = cfg.observer.premise_max;
    let mut frozen_worst = (0.0, [0.0; 3]);
    let grid = 8;
    for a in 0..=grid {
        for b in 0..=grid {
            for c in 0..=grid {
                let z = [
                    top[0] * 1.25 * a as f64 / grid as f64,
                    top[1] * 1.25 * b as f64 / grid as f64,
                    top[2] * 1.25 * c as f64 / grid as f64,
                ];
                let m = obs.blend(&z);
                let rho = spectral_radius(&error_matrix(&m.phi, &m.gamma, &m.l_nu, &m.l_b));
                if rho > frozen_worst.0 {
                    frozen_worst = (rho, z);
                }
            }
        }
    }
    out.push(check(
        "blended error dynamics stable at every frozen premise",
        frozen_worst.0 < 1.0,
        format!(
            "largest spectral radius {:.4} at u = {:.2} m/s, |v| = {:.2} m/s, |r| = {:.2} rad/s ({} premise points up to 1.25× the premise box)",
            frozen_worst.0,
            frozen_worst.1[0],
            frozen_worst.1[1],
            frozen_worst.1[2],
            (grid + 1) * (grid + 1) * (grid + 1)
        ),
        "Stability for each frozen weighting; fast changes of the premise are not covered (the Lyapunov check above is the one that would cover them).",
    ));
    out.push(check(
        "no delayed-state term (A_d = 0)",
        true,
        format!(
            "the plant delays the measurement by {} samples; the observer predicts over them instead of carrying x(k−d)",
            cfg.delay_samples()
        ),
        "The paper's 2-rule example has A_d ≠ 0; it is checked separately in the observer's tests.",
    ));
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::sim::Simulation;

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
        cfg.simulation.true_pjm = true;
        let r = Simulation::new(&cfg).unwrap().run();
        let t1 = theorem1(&cfg, r.lanes.first());
        assert!(t1
            .iter()
            .any(|c| c.name.contains("over the run") && c.detail.contains("resets")));
        assert!(t1.iter().any(|c| c.name.contains("true Jacobian")));
    }
}
