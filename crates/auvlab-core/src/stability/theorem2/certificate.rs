//! Theorem 2's certificate: a common Lyapunov matrix P and decay rate a with
//! EᵀPE − a²P ≺ 0 for every matrix E of the observer's error dynamics (each rule E_ii and
//! each symmetrised pair ½(E_ij + E_ji), eqs A24–A25), checked by eigenvalues here and
//! checkable by anyone from the JSON (`auvlab stability --format json`, key
//! `observer_lmi`):
//!
//! ```text
//! P, a = np.array(c["P"]), c["decay_rate"]
//! print(all(np.linalg.eigvalsh(E.T @ P @ E - a*a*P).max() < 0
//!           for E in map(np.array, c["error_matrices"])))
//! ```

use nalgebra::DMatrix;
use serde::Serialize;

use super::super::{check, short, Check};
use crate::config::Config;
use crate::observer::{lmi, AuvObserver, ObserverGains};

/// The certificate of the observer's error dynamics (serialised as `observer_lmi`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ObserverCertificate {
    /// The gains the observer runs: `"lmi"` (Theorem 2's design) or `"pole_placement"`
    /// (also when the LMI design failed and the observer fell back to it).
    pub method: &'static str,
    /// Whether a P was found and verified.
    pub feasible: bool,
    /// The decay rate a per sample the certificate is for: the design rate (LMI), or the
    /// fastest rate a common P exists for (pole placement, analysis LMI, to 0.005).
    pub decay_rate: f64,
    /// The fastest decay rate at which the LMIs are feasible for this model (to 0.005), if
    /// any below 1.
    pub fastest_feasible_rate: Option<f64>,
    /// P (n × n, row-major rows), empty if infeasible.
    #[serde(rename = "P")]
    pub p: Vec<Vec<f64>>,
    /// P's eigenvalues, ascending.
    pub p_eigenvalues: Vec<f64>,
    /// Per rule the gain (n × 3 rows): predictor G_i with `lmi`, filter L_i with
    /// `pole_placement`.
    pub gains: Vec<Vec<Vec<f64>>>,
    /// `"predictor"` (x̂⁺ = A x̂ + G(y − Cx̂), E = A − GC) or `"filter"` (E = A(I − LC)).
    pub gain_form: &'static str,
    /// Every matrix E for which EᵀPE − a²P ≺ 0 is claimed (n × n rows).
    pub error_matrices: Vec<Vec<Vec<f64>>>,
    /// The rules (1-based i ≤ j) of each error matrix: E_ii, or ½(E_ij + E_ji).
    pub error_matrix_rules: Vec<[usize; 2]>,
    /// λ_max(EᵀPE − a²P) of each error matrix (all < 0 when feasible).
    pub decrease_eigenvalues: Vec<f64>,
    /// max_i ‖G_i‖₂ of the design, the quantity it minimises (LMI only).
    pub gain_bound: Option<f64>,
    /// Why it is infeasible, or how it was obtained.
    pub message: String,
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

/// The certificate for the observer `obs` that `cfg` builds.
pub fn certificate(cfg: &Config, obs: &AuvObserver) -> ObserverCertificate {
    let errors = obs.error_matrices();
    let (models, c) = obs.certificate_models();
    let lmi_ran = obs.gains_in_use() == ObserverGains::Lmi;
    let fastest = if cfg.observer.gains == ObserverGains::Lmi {
        lmi::fastest_rate(|a| lmi::feasible_at(&models, &c, a), 0.0, 0.999, 0.005)
    } else {
        // Analysis LMI for the fixed pole-placement gains.
        lmi::fastest_rate(|a| lmi::analyse(&errors, a).is_ok(), 0.0, 0.999, 0.005)
    };
    let (rate, p, message, bound) = match obs.lmi_design() {
        Some(Ok(d)) => (
            d.decay_rate,
            Ok(d.p.clone()),
            format!("Theorem 2's LMIs solved for a = {} ({} Newton steps) and verified by eigenvalues", d.decay_rate, d.newton_steps),
            Some(d.gain_bound),
        ),
        Some(Err(e)) => (
            cfg.observer.decay_rate,
            Err(format!("{e}; the observer runs pole-placement gains (poles at {})", cfg.observer.pole)),
            String::new(),
            None,
        ),
        None => match fastest {
            Some(a) => (
                a,
                lmi::analyse(&errors, a).map_err(|e| e.to_string()),
                format!("analysis LMI: the fastest rate a common P exists for with the pole-placement gains (poles at {})", cfg.observer.pole),
                None,
            ),
            None => (0.999, Err("no common P for the pole-placement gains at any rate below 1".into()), String::new(), None),
        },
    };
    let (feasible, p, message) = match p {
        Ok(p) => (true, p, message),
        Err(m) => (false, DMatrix::zeros(0, 0), m),
    };
    let decrease = if feasible {
        errors
            .iter()
            .map(|e| lmi::decrease_eigenvalue(&p, &e.matrix, rate))
            .collect()
    } else {
        Vec::new()
    };
    ObserverCertificate {
        method: if lmi_ran { "lmi" } else { "pole_placement" },
        feasible,
        decay_rate: rate,
        fastest_feasible_rate: fastest,
        p_eigenvalues: if feasible {
            sorted(p.symmetric_eigenvalues().as_slice())
        } else {
            Vec::new()
        },
        p: rows(&p),
        gains: obs.rule_gains().iter().map(rows).collect(),
        gain_form: if lmi_ran { "predictor" } else { "filter" },
        error_matrices: errors.iter().map(|e| rows(&e.matrix)).collect(),
        error_matrix_rules: errors
            .iter()
            .map(|e| [e.rules.0 + 1, e.rules.1 + 1])
            .collect(),
        decrease_eigenvalues: decrease,
        gain_bound: bound,
        message,
    }
}

fn sorted(v: &[f64]) -> Vec<f64> {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    v
}

fn list(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:.3e}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The certificate as [`Check`]s: the LMIs' verdict with P's eigenvalues, and the largest
/// eigenvalue of the decrease condition per rule and per rule pair.
pub fn certificate_checks(c: &ObserverCertificate) -> Vec<Check> {
    let caveat = "Covers the observer's model (its rule base, eq 28) for any rule weights, also time-varying ones; not the model mismatch, the noise or the lumped disturbance b changing.";
    let fastest = c
        .fastest_feasible_rate
        .map_or("none below 1".to_string(), short);
    let verdict = if c.feasible {
        "LMI feasible"
    } else {
        "LMI infeasible"
    };
    let head = check(
        "Theorem 2: observer LMIs (eqs 31, 33), one common P",
        c.feasible,
        if c.feasible {
            format!(
                "{verdict} ({}): decay rate a = {} per sample (fastest feasible {fastest}); P's eigenvalues {}; {}",
                c.method,
                short(c.decay_rate),
                list(&c.p_eigenvalues),
                c.message
            )
        } else {
            format!(
                "{verdict} ({}): {}; fastest feasible rate {fastest}",
                c.method, c.message
            )
        },
        caveat,
    );
    let mut head = head;
    head.value = Some(c.decay_rate);
    let mut checks = vec![head];
    if c.feasible {
        for pairs in [false, true] {
            let (name, picked): (&str, Vec<(String, f64)>) = (
                if pairs {
                    "Theorem 2: EᵀPE − a²P ≺ 0 for every rule pair i < j, E = ½(E_ij + E_ji) (eq 33, A25)"
                } else {
                    "Theorem 2: EᵀPE − a²P ≺ 0 for every rule, E = E_ii (eq 31, A24)"
                },
                c.error_matrix_rules
                    .iter()
                    .zip(&c.decrease_eigenvalues)
                    .filter(|(r, _)| (r[0] != r[1]) == pairs)
                    .map(|(r, v)| {
                        (
                            if pairs {
                                format!("{}–{}", r[0], r[1])
                            } else {
                                r[0].to_string()
                            },
                            *v,
                        )
                    })
                    .collect(),
            );
            let worst = picked.iter().map(|x| x.1).fold(f64::NEG_INFINITY, f64::max);
            let detail = picked
                .iter()
                .map(|(r, v)| format!("{r}: {v:.3e}"))
                .collect::<Vec<_>>()
                .join("; ");
            let mut ch = check(
                name,
                worst < 0.0,
                format!(
                    "largest eigenvalue per {}: {detail}",
                    if pairs { "pair" } else { "rule" }
                ),
                caveat,
            );
            ch.value = Some(worst);
            checks.push(ch);
        }
    }
    checks
}
