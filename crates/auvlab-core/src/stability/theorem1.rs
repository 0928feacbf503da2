//! Theorem 1 (MFAPC convergence): Assumption 3 and λ_min of eq A14, on the parameters
//! and on the PJMs of a run.

use crate::config::Config;
use crate::control::ResetMask;
use crate::params;
use crate::result::LaneResult;

/// The symbol of the parameter at `path`, as the parameter table writes it (the conditions'
/// names keep the paper's notation, which the table follows).
fn sym(path: &str) -> &'static str {
    params::spec(path).symbol
}
use super::{check, short, Check};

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
            format!("{} = {}", sym("controllers.reset.alpha"), r.alpha),
            "",
        ),
        check(
            "β₂ > β₁(2α+1)(m−1) (Assumption 3, as printed)",
            r.beta2 > r.beta1 * (2.0 * r.alpha + 1.0) * (m - 1.0),
            format!(
                "{} = {} vs β₁(2α+1)(m−1) = {:.4}",
                sym("controllers.reset.beta2"),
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
        format!(
            "{} = {} vs λ_min = N(α²β₁² + (m−1)β₂²) = {lambda_min:.3}",
            sym("controllers.lambda"),
            p.lambda
        ),
        "Sufficient for every Ξ̂₁; with the ‖Ξ̂₁‖² of an actual run a smaller λ can satisfy eq A14. The proof also assumes a constant reference.",
    ));
    if let Some(l) = lane.filter(|l| !l.series.phi.is_empty()) {
        out.push(estimate_bounds_check(cfg, l));
        if !l.series.phi_true.is_empty() {
            out.push(assumption3_on_truth(cfg, l));
        }
    }
    out
}

/// The reset rules' bounds on the estimate Φ̂ over a run (a lane with a recorded Φ̂).
fn estimate_bounds_check(cfg: &Config, l: &LaneResult) -> Check {
    let r = &cfg.controllers.reset;
    let s = &l.series;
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
    // Under §3.2's printed sign test an element that starts at 0 is put back to 0
    // whenever the update moves it: counted apart, so that the real resets show.
    let phi1 = cfg.controllers.phi_init;
    let zero_pattern: ResetMask = (0..9)
        .filter(|&b| phi1[b / 3][b % 3] == 0.0)
        .fold(0, |m, b| m | (1 << b));
    let held: u32 = s
        .resets
        .iter()
        .map(|m| (m & zero_pattern).count_ones())
        .sum();
    check(
        &format!("{}: β₁ ≤ |φ̂_ii| ≤ αβ₁, |φ̂_ij| ≤ β₂ over the run", l.controller),
        diag_min >= r.beta1 && diag_max <= r.alpha * r.beta1 && off_max <= r.beta2,
        format!(
            "|φ̂_ii| in [{diag_min:.4}, {diag_max:.4}] (bounds [{}, {}]), max |φ̂_ij| = {off_max:.4} (β₂ = {}); {} element resets, and {held} returns of an element that starts at 0 to 0",
            short(r.beta1),
            short(r.alpha * r.beta1),
            short(r.beta2),
            resets - held
        ),
        "The reset rules enforce these bounds on the estimate; Assumption 3 is about the true PJM, which the data model only defines implicitly.",
    )
}

/// How a run's true Jacobians sit against Assumption 3's bounds.
struct TruthStats {
    /// Smallest and largest |φ_ii| per axis.
    diag_range: [(f64, f64); 3],
    /// Largest |φ_ij|, i ≠ j.
    off_max: f64,
    /// Samples inside every bound.
    inside: usize,
    /// Whether every diagonal element kept the sign of the first sample.
    signs_kept: bool,
}

impl TruthStats {
    fn of(phi_true: &[[f64; 9]], r: &crate::control::ResetConfig) -> Self {
        let mut st = TruthStats {
            diag_range: [(f64::INFINITY, 0.0f64); 3],
            off_max: 0.0,
            inside: 0,
            signs_kept: true,
        };
        let first = phi_true[0];
        for t in phi_true {
            let mut ok = true;
            for i in 0..3 {
                for j in 0..3 {
                    let v = t[3 * i + j];
                    if i == j {
                        let a = v.abs();
                        st.diag_range[i].0 = st.diag_range[i].0.min(a);
                        st.diag_range[i].1 = st.diag_range[i].1.max(a);
                        ok &= a >= r.beta1 && a <= r.alpha * r.beta1;
                    } else {
                        st.off_max = st.off_max.max(v.abs());
                        ok &= v.abs() <= r.beta2;
                    }
                    // Off-diagonal couplings pass through zero in turns; only the diagonal's
                    // sign is structural.
                    if i == j && v * first[3 * i + j] <= 0.0 {
                        st.signs_kept = false;
                    }
                }
            }
            st.inside += ok as usize;
        }
        st
    }
}

/// Assumption 3 checked on the plant's true one-sample Jacobian of a run (recorded with
/// `recording.true_pjm`): every sample must have β₁ ≤ |φ_ii| ≤ αβ₁, |φ_ij| ≤ β₂ and the
/// signs of the first sample. Also says how closely the run's estimate followed the truth.
fn assumption3_on_truth(cfg: &Config, l: &LaneResult) -> Check {
    let r = &cfg.controllers.reset;
    let s = &l.series;
    let TruthStats {
        diag_range,
        off_max,
        inside,
        signs_kept,
    } = TruthStats::of(&s.phi_true, r);
    let n = s.phi_true.len();
    let share = 100.0 * inside as f64 / n as f64;
    let axes = ["u", "v", "r"];
    let ranges: Vec<String> = (0..3)
        .map(|i| {
            format!(
                "|φ_{}{}| in [{:.4}, {:.4}]",
                axes[i], axes[i], diag_range[i].0, diag_range[i].1
            )
        })
        .collect();
    let follow = match (l.metrics.pjm_rel_error, l.metrics.pjm_within_factor2) {
        (Some(e), Some(w)) => format!(
            "; after 30 s the estimate is off by a median {:.0} % (‖Φ̂ − Φ‖_F / ‖Φ‖_F), its diagonal within 2× of the truth in {:.0} / {:.0} / {:.0} % of the samples",
            100.0 * e,
            100.0 * w[0],
            100.0 * w[1],
            100.0 * w[2]
        ),
        _ => String::new(),
    };
    let verdict = if inside == n && signs_kept {
        "the plant is inside Assumption 3's bounds".to_string()
    } else {
        format!(
            "the plant is OUTSIDE Assumption 3's bounds in {:.1} % of the samples{}",
            100.0 - share,
            if signs_kept {
                ""
            } else {
                " and a diagonal sign changes"
            }
        )
    };
    check(
        &format!(
            "{}: true Jacobian within Assumption 3 (β₁ ≤ |φ_ii| ≤ αβ₁, |φ_ij| ≤ β₂, signs)",
            l.controller
        ),
        inside == n && signs_kept,
        format!(
            "{verdict}: {}, max |φ_ij| = {off_max:.4} (bounds [{}, {}], β₂ = {}){follow}",
            ranges.join(", "),
            short(r.beta1),
            short(r.alpha * r.beta1),
            short(r.beta2)
        ),
        "The true one-sample Jacobian ∂x̄(k+1)/∂ū(k) of the plant by finite differences, in the controllers' units; the theorem needs the bounds for the data model's PJM, which this approximates.",
    )
}
