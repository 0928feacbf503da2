//! Theorem 2 (observer): stability of every rule pair's error matrix and one common
//! quadratic Lyapunov function.

use nalgebra::SMatrix;

use super::{check, Check};
use crate::config::Config;
use crate::observer::AuvObserver;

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
    let obs = AuvObserver::new(
        &cfg.plant.vehicle.mismatched(cfg.observer.model_mismatch),
        &cfg.observer,
        cfg.simulation.sample_time,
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
    vec![
        every_pair_check(cfg, &pairs),
        common_lyapunov_check(&pairs, models.len()),
        frozen_premise_check(cfg, &obs),
        check(
            "no delayed-state term (A_d = 0)",
            true,
            format!(
                "the plant delays the measurement by {} samples; the observer predicts over them instead of carrying x(k−d)",
                cfg.delay_samples()
            ),
            "The paper's 2-rule example has A_d ≠ 0; it is checked separately in the observer's tests.",
        ),
    ]
}

/// Error matrices of rule i's model with rule j's gains, as (i, j, matrix), row-major in i.
type Pairs = [(usize, usize, M6)];

/// Every rule pair's error matrix stable (eq 28).
fn every_pair_check(cfg: &Config, pairs: &Pairs) -> Check {
    let (worst_pair, worst_rho) = pairs
        .iter()
        .map(|(i, j, a)| ((*i, *j), spectral_radius(a)))
        .fold(((0, 0), 0.0), |acc, x| if x.1 > acc.1 { x } else { acc });
    check(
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
    )
}

/// One quadratic Lyapunov function for all pairs (eqs A24–A25). Candidate matrices: the
/// Stein solution of each rule's own error matrix and of the mean over all pairs; the one
/// with the best worst case is reported.
fn common_lyapunov_check(pairs: &Pairs, n_rules: usize) -> Check {
    let name = "one quadratic Lyapunov function decreases for all pairs (eqs A24–A25)";
    let mean = pairs.iter().fold(M6::zeros(), |acc, (_, _, a)| acc + a) / pairs.len() as f64;
    let candidates: Vec<(String, M6)> = (0..n_rules)
        .filter_map(|i| stein(&pairs[i * n_rules + i].2).map(|p| (format!("rule {}", i + 1), p)))
        .chain(stein(&mean).map(|p| ("the mean of all pairs".to_string(), p)))
        .collect();
    let worst_for = |p: &M6| {
        let mut worst = f64::NEG_INFINITY;
        for (i, j, a) in pairs {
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
        Some((candidate, worst)) => check(
            name,
            worst < 0.0,
            format!("best P tried (Stein equation of {candidate}): largest eigenvalue of AᵀPA − P over all pairs and symmetrised pairs = {worst:.4e}"),
            "Sufficient for any rule weights. The paper's LMIs (30)–(33) search over all P with a semidefinite solver; a failure here does not mean they have no solution.",
        ),
        None => check(
            name,
            false,
            "no rule's error matrix is stable, so no candidate P exists".into(),
            "",
        ),
    }
}

/// The blend the observer actually runs (model and gains weighted alike), stable at every
/// frozen premise of a grid up to 1.25× the premise box.
fn frozen_premise_check(cfg: &Config, obs: &AuvObserver) -> Check {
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
    check(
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
    )
}
