//! Theorem 2 (observer): the LMI certificate (a common Lyapunov matrix P, verified by
//! eigenvalues for every rule and rule pair), the stability of every rule pair's error
//! matrix, a quick Stein-equation Lyapunov candidate and the frozen-premise blends.

use nalgebra::SMatrix;

use nalgebra::DMatrix;

use super::{check, Check};
use crate::config::Config;
use crate::observer::{lmi, AuvObserver, LmiDesign, ObserverGains, AUV_RULES};

mod certificate;
pub use certificate::{certificate, certificate_checks, ObserverCertificate};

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

/// The observer that `cfg` builds (with its LMI design, if `observer.gains = lmi`).
pub fn build_observer(cfg: &Config) -> AuvObserver {
    AuvObserver::new(
        &cfg.plant.vehicle.mismatched(cfg.observer.model_mismatch),
        &cfg.observer,
        cfg.simulation.sample_time,
        cfg.observer_delay_samples(),
        cfg.input_delay_samples(),
    )
}

/// Theorem 2's conditions for the observer that `cfg` builds.
pub fn theorem2(cfg: &Config) -> Vec<Check> {
    let obs = build_observer(cfg);
    let n_rules = AUV_RULES;
    let mut pairs = Vec::new();
    for i in 0..n_rules {
        for j in 0..n_rules {
            pairs.push((i, j, obs.pair_error_matrix(i, j)));
        }
    }
    let cert = certificate(cfg, &obs);
    let mut checks = certificate_checks(&cert);
    checks.extend([
        every_pair_check(cfg, &obs, &pairs),
        common_lyapunov_check(&pairs, n_rules, obs.lmi_design().and_then(|d| d.as_ref().ok())),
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
    ]);
    checks
}

/// Error matrices of rule i's model with rule j's gains, as (i, j, matrix), row-major in i.
type Pairs = [(usize, usize, DMatrix<f64>)];

fn spectral_radius_d(m: &DMatrix<f64>) -> f64 {
    m.complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max)
}

/// Every rule pair's error matrix stable (eq 28).
fn every_pair_check(cfg: &Config, obs: &AuvObserver, pairs: &Pairs) -> Check {
    let (worst_pair, worst_rho) = pairs
        .iter()
        .map(|(i, j, a)| ((*i, *j), spectral_radius_d(a)))
        .fold(((0, 0), 0.0), |acc, x| if x.1 > acc.1 { x } else { acc });
    let design = match obs.gains_in_use() {
        ObserverGains::Lmi => format!(
            "the LMI design guarantees a decay rate {} for every rule",
            cfg.observer.decay_rate
        ),
        ObserverGains::PolePlacement => format!(
            "the design places every rule's poles at {}",
            cfg.observer.pole
        ),
    };
    check(
        "every rule pair's error matrix is stable (eq 28)",
        worst_rho < 1.0,
        format!(
            "largest spectral radius {worst_rho:.4} (rules {} and {}) over {} pairs; {design}",
            worst_pair.0 + 1,
            worst_pair.1 + 1,
            pairs.len(),
        ),
        "Necessary, not sufficient: blended dynamics can be unstable although every pair is stable.",
    )
}

/// P = Σ (Aᵀ)ᵏ Aᵏ (the Stein equation AᵀPA − P = −I), by doubling; `None` if A is not
/// stable.
fn stein_d(a: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    if spectral_radius_d(a) >= 1.0 {
        return None;
    }
    let n = a.nrows();
    let mut p = DMatrix::identity(n, n);
    let mut ak = a.clone();
    for _ in 0..40 {
        p += ak.transpose() * &p * &ak;
        ak = &ak * &ak;
        if ak.abs().max() < 1e-18 {
            break;
        }
    }
    Some(p)
}

/// One quadratic Lyapunov function for all pairs (eqs A24–A25), also each unsymmetrised
/// pair E_ij. Candidate matrices: the LMI design's P, the Stein solution of each rule's own
/// error matrix and of the mean over all pairs; the one with the best worst case is reported.
fn common_lyapunov_check(pairs: &Pairs, n_rules: usize, design: Option<&LmiDesign>) -> Check {
    let name = "one quadratic Lyapunov function decreases for all pairs (eqs A24–A25)";
    let n = pairs[0].2.nrows();
    let mean = pairs
        .iter()
        .fold(DMatrix::zeros(n, n), |acc, (_, _, a)| acc + a)
        / pairs.len() as f64;
    let candidates: Vec<(String, DMatrix<f64>)> = (0..n_rules)
        .filter_map(|i| {
            stein_d(&pairs[i * n_rules + i].2)
                .map(|p| (format!("the Stein equation of rule {}", i + 1), p))
        })
        .chain(
            stein_d(&mean).map(|p| ("the Stein equation of the mean of all pairs".to_string(), p)),
        )
        .chain(design.map(|d| ("the LMI design's P".to_string(), d.p.clone())))
        .collect();
    let worst_for = |p: &DMatrix<f64>| {
        let mut worst = f64::NEG_INFINITY;
        for (i, j, a) in pairs {
            let sym = (i < j).then(|| (a + &pairs[*j * n_rules + *i].2) * 0.5);
            for m in std::iter::once(a.clone()).chain(sym) {
                worst = worst.max(lmi::decrease_eigenvalue(p, &m, 1.0));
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
            format!("best P tried ({candidate}): largest eigenvalue of AᵀPA − P over all pairs and symmetrised pairs = {worst:.4e}"),
            "Sufficient for any rule weights. A quick candidate; the LMI certificate above searches over all P.",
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
