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

/// A bound as people write it: β₁ = c/10 reads 0.01, not 0.010000000000000002.
fn short(v: f64) -> String {
    format!("{}", (v * 1e6).round() / 1e6)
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
                    short(r.beta1),
                    short(r.alpha * r.beta1),
                    short(r.beta2)
                ),
                "The reset rules enforce these bounds on the estimate; Assumption 3 is about the true PJM, which the data model only defines implicitly.",
            ));
            if !s.phi_true.is_empty() {
                out.push(assumption3_on_truth(cfg, l));
            }
        }
    }
    out
}

/// Assumption 3 checked on the plant's true one-sample Jacobian of a run (recorded with
/// `simulation.true_pjm`): every sample must have β₁ ≤ |φ_ii| ≤ αβ₁, |φ_ij| ≤ β₂ and the
/// signs of the first sample. Also says how closely the run's estimate followed the truth.
fn assumption3_on_truth(cfg: &Config, l: &LaneResult) -> Check {
    let r = &cfg.controllers.reset;
    let s = &l.series;
    let mut diag_range = [(f64::INFINITY, 0.0f64); 3];
    let mut off_max: f64 = 0.0;
    let mut inside = 0usize;
    let first = s.phi_true[0];
    let mut signs_kept = true;
    for t in &s.phi_true {
        let mut ok = true;
        for i in 0..3 {
            for j in 0..3 {
                let v = t[3 * i + j];
                if i == j {
                    let a = v.abs();
                    diag_range[i].0 = diag_range[i].0.min(a);
                    diag_range[i].1 = diag_range[i].1.max(a);
                    ok &= a >= r.beta1 && a <= r.alpha * r.beta1;
                } else {
                    off_max = off_max.max(v.abs());
                    ok &= v.abs() <= r.beta2;
                }
                // Off-diagonal couplings pass through zero in turns; only the diagonal's
                // sign is structural.
                if i == j && v * first[3 * i + j] <= 0.0 {
                    signs_kept = false;
                }
            }
        }
        inside += ok as usize;
    }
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

/// The dominant closed-loop pole of one law on one nominal axis.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct AxisPole {
    /// |z| of the slowest pole (< 1: stable).
    pub modulus: f64,
    /// Its angle in rad per sample (0: real, no ringing).
    pub angle: f64,
    /// Its damping ratio ζ = −ln|z| / |ln z| (1 for a real pole, small = rings).
    pub damping: f64,
}

fn dominant(ev: &[nalgebra::Complex<f64>]) -> AxisPole {
    let z = ev
        .iter()
        .copied()
        .max_by(|a, b| a.norm().total_cmp(&b.norm()))
        .unwrap_or_default();
    let modulus = z.norm();
    let angle = z.im.atan2(z.re).abs();
    let ln_r = modulus.max(1e-300).ln();
    let damping = if angle == 0.0 {
        1.0
    } else {
        -ln_r / (ln_r * ln_r + angle * angle).sqrt()
    };
    AxisPole {
        modulus,
        angle,
        damping,
    }
}

/// Where the gains come from: the closed loop of eq 34 (MFAC) and of eq 23 (MFAPC, FMFAPC
/// without delay) on each nominal decoupled axis x̄(k+1) = a x̄(k) + b ū(k) of the vehicle,
/// with the estimate at Φ̂(1), in the controllers' units. a = e^{−T_s d/M} with the nominal
/// damping d linearised at 0.5 m/s surge (sway and yaw at rest), b its zero-order-hold gain.
/// Returns [surge, sway, yaw] poles for (MFAC, eq 23).
pub fn nominal_axis_poles(cfg: &Config) -> [(AxisPole, AxisPole); 3] {
    let p = &cfg.controllers;
    let v = &cfg.plant.vehicle;
    let ts = cfg.simulation.sample_time;
    let m = v.mass_diag();
    let d = [-v.x_u - 2.0 * v.x_uu * 0.5, -v.y_v, -v.n_r];
    let tau_s = cfg.tau_scale();
    let nu_s = cfg.nu_scale();
    let phi1 = p.phi_init_matrix();
    let frob2 = phi1.norm_squared();
    let n = p.horizon_n.max(1);
    let nu = p.horizon_nu.clamp(1, n);
    let blocks: f64 = (1..=n).map(|i| i.min(nu) as f64).sum();
    let shift_sum = match p.disturbance_prediction {
        super::control::DisturbancePrediction::Accumulated => (n * (n + 1) / 2) as f64,
        super::control::DisturbancePrediction::Held => n as f64,
        super::control::DisturbancePrediction::Off => 0.0,
    };
    core::array::from_fn(|i| {
        let a = (-ts * d[i] / m[i]).exp();
        let b = (1.0 - a) / d[i] * tau_s[i] / nu_s[i];
        let phi = phi1[(i, i)];
        // MFAC: u(k) = u(k−1) − g x(k); state [x, u(k−1)].
        let g = p.rho * phi / (p.lambda + frob2);
        let mfac = SMatrix::<f64, 2, 2>::new(a - b * g, b, -g, 1.0);
        // Eq 23's first block: Δu = G (−N x − S f_d), f_d = Δx − φ̂ Δu(k−1);
        // state [x(k), x(k−1), u(k−1), Δu(k−1)].
        let gp = p.rho * phi / (p.lambda + blocks * frob2);
        let du = [
            -gp * (n as f64 + shift_sum),
            gp * shift_sum,
            0.0,
            gp * shift_sum * phi,
        ];
        let u = [du[0], du[1], 1.0 + du[2], du[3]];
        let mfapc = SMatrix::<f64, 4, 4>::from_row_slice(&[
            a + b * u[0],
            b * u[1],
            b * u[2],
            b * u[3],
            1.0,
            0.0,
            0.0,
            0.0,
            u[0],
            u[1],
            u[2],
            u[3],
            du[0],
            du[1],
            du[2],
            du[3],
        ]);
        (
            dominant(mfac.complex_eigenvalues().as_slice()),
            dominant(mfapc.complex_eigenvalues().as_slice()),
        )
    })
}

/// [`nominal_axis_poles`] as checks: a law passes when every axis is stable with ζ ≥ 0.4.
pub fn loop_damping(cfg: &Config) -> Vec<Check> {
    let poles = nominal_axis_poles(cfg);
    let describe = |pick: fn(&(AxisPole, AxisPole)) -> AxisPole| {
        let parts: Vec<String> = ["surge", "sway", "yaw"]
            .iter()
            .zip(&poles)
            .map(|(axis, pp)| {
                let z = pick(pp);
                if z.angle == 0.0 {
                    format!("{axis} |z| = {:.3} (real)", z.modulus)
                } else {
                    format!(
                        "{axis} |z| = {:.3}, ζ = {:.2}, period {:.1} s",
                        z.modulus,
                        z.damping,
                        std::f64::consts::TAU / z.angle * cfg.simulation.sample_time
                    )
                }
            })
            .collect();
        let ok = poles
            .iter()
            .all(|pp| pick(pp).modulus < 1.0 && pick(pp).damping >= 0.4);
        (ok, parts.join("; "))
    };
    let (ok_mfac, d_mfac) = describe(|p| p.0);
    let (ok_pc, d_pc) = describe(|p| p.1);
    let caveat = "One decoupled axis of the nominal vehicle at Φ̂ = Φ̂(1), no delay, no saturation: where the loop gains of λ, ρ, N, N_u and the normalisation put the poles. The real loop is coupled, nonlinear and adapts Φ̂.";
    vec![
        check(
            "Nominal loop of eq 34 (MFAC) rings little (ζ ≥ 0.4 on every axis)",
            ok_mfac,
            d_mfac,
            caveat,
        ),
        check(
            "Nominal loop of eq 23 (MFAPC, FMFAPC) rings little (ζ ≥ 0.4 on every axis)",
            ok_pc,
            d_pc,
            caveat,
        ),
    ]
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
        cfg.observer_delay_samples(),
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
        cfg.simulation.true_pjm = true;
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
