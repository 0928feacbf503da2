//! Theorem 2's observer LMIs (eqs 31 and 33, Appendix B), read for the AUV observer.
//!
//! # The reading we solve
//!
//! The printed (30)–(33) have typos (R_i for X_i, S_i for Y_i, P₁ for R₁, A_di where A_1i
//! belongs, −R − Q where the Lyapunov–Krasovskii difference gives −R + Q). On our plant
//! A_d = 0 (the delay is in the measurement; the observer runs on the delayed time axis), so
//! the Krasovskii sum of eq A21 and Q drop out, and the observer's state is the augmented
//! x = [ν; b] with, per rule i, A_i = Φ_a,i = [[Φ_i, Γ_i], [0, I]] and C = [I 0] (or A_i = Φ_i,
//! C = I without disturbance states). With predictor gains G_i and the rule weights of model
//! and gain alike, the error runs e(k+1) = Σ_i Σ_j h_i h_j E_ij e(k), E_ij = A_i − G_j C
//! (eq 28). We ask for a common P ≻ 0 and Y_i = P G_i with, for a decay rate a < 1,
//!
//! * every rule i (eq 31, A29): [[a²P, (PA_i − Y_iC)ᵀ], [PA_i − Y_iC, P]] ≻ 0, which is
//!   E_iiᵀ P E_ii − a²P ≺ 0 by a Schur complement;
//! * every pair i < j (eq 33, A31): the same with ½(PA_i + PA_j − Y_iC − Y_jC) = P·½(E_ij +
//!   E_ji). Because C is common to all rules, this block is the mean of rule i's and rule j's
//!   blocks, so it holds whenever they do: we impose the rule blocks and *verify* the pairs.
//!
//! Then V(e) = eᵀPe falls by a² per sample for any weights, also time-varying ones
//! ((Σ w_k M_k)ᵀP(Σ w_k M_k) ⪯ Σ w_k M_kᵀPM_k for convex weights). Among all such (P, Y) we
//! take the smallest gains: minimise t with P ⪰ I and ‖Y_i‖₂ ≤ t ([[tI, Y_iᵀ], [Y_i, tI]] ⪰ 0),
//! so that ‖G_i‖₂ ≤ ‖P⁻¹‖‖Y_i‖ ≤ t. (30) and (32) are the same conditions for the
//! state-feedback law 27 (K_i = X_i R₁⁻¹), which FMFAPC does not use (its input comes from
//! the predictive law, eq 22): we do not solve them.
//!
//! The observer must run exactly these dynamics: [`super::AuvObserver`] turns the blended
//! predictor gain Σ h_i G_i into its filter-form correction L = Φ_a(h)⁻¹ Σ h_i G_i, so that
//! Φ_a(h)(I − L C) = Σ h_i h_j E_ij. Every design is checked by eigenvalues before it is used.

use nalgebra::DMatrix;

use crate::lmi::{self, sym_basis, sym_index, sym_value, Lmi, LmiError, Problem, Settings};

/// A verified solution of the observer LMIs.
#[derive(Clone, Debug, PartialEq)]
pub struct LmiDesign {
    /// Decay rate a per sample: V(e(k+1)) < a² V(e(k)).
    pub decay_rate: f64,
    /// The common Lyapunov matrix P (n × n, P ⪰ I).
    pub p: DMatrix<f64>,
    /// Predictor gains G_i = P⁻¹Y_i (n × p), one per rule.
    pub gains: Vec<DMatrix<f64>>,
    /// The minimised bound t ≥ max_i ‖Y_i‖₂ ≥ max_i ‖G_i‖₂ (dimensionless).
    pub gain_bound: f64,
    /// Newton steps the solver took (phase I and II).
    pub newton_steps: usize,
}

/// One matrix E for which the certificate claims EᵀPE − a²P ≺ 0.
#[derive(Clone, Debug, PartialEq)]
pub struct ErrorMatrix {
    /// Rules (i, j), 0-based, i ≤ j: E_ii, or the symmetrised ½(E_ij + E_ji) of a pair.
    pub rules: (usize, usize),
    /// The matrix (n × n).
    pub matrix: DMatrix<f64>,
}

/// λ_max(EᵀPE − a²P): negative when V = eᵀPe decreases by a² under E.
pub fn decrease_eigenvalue(p: &DMatrix<f64>, e: &DMatrix<f64>, rate: f64) -> f64 {
    let m = e.transpose() * p * e - p * (rate * rate);
    ((&m + m.transpose()) * 0.5).symmetric_eigenvalues().max()
}

/// Whether P ≻ 0 and every E decreases V by a² with a margin (relative to λ_max(P)) that
/// round-off cannot fake; otherwise the largest eigenvalue found, as an error.
pub fn verify(p: &DMatrix<f64>, errors: &[ErrorMatrix], rate: f64) -> Result<(), LmiError> {
    let eig = p.symmetric_eigenvalues();
    let scale = eig.max().abs().max(1.0);
    let worst = errors
        .iter()
        .map(|e| decrease_eigenvalue(p, &e.matrix, rate))
        .fold(-eig.min(), f64::max);
    if worst < -1e-10 * scale {
        Ok(())
    } else {
        Err(LmiError::Unverified { worst })
    }
}

/// The matrices the certificate covers for predictor gains: E_ii = A_i − G_iC per rule and
/// ½(E_ij + E_ji) per pair i < j.
pub fn predictor_error_matrices(
    models: &[DMatrix<f64>],
    c: &DMatrix<f64>,
    gains: &[DMatrix<f64>],
) -> Vec<ErrorMatrix> {
    let e = |i: usize, j: usize| &models[i] - &gains[j] * c;
    pair_structure(models.len(), e)
}

/// E_ii and ½(E_ij + E_ji) for i < j, from any pair matrix E_ij.
pub fn pair_structure(
    n_rules: usize,
    e: impl Fn(usize, usize) -> DMatrix<f64>,
) -> Vec<ErrorMatrix> {
    let mut out = Vec::with_capacity(n_rules * (n_rules + 1) / 2);
    for i in 0..n_rules {
        out.push(ErrorMatrix {
            rules: (i, i),
            matrix: e(i, i),
        });
        for j in i + 1..n_rules {
            out.push(ErrorMatrix {
                rules: (i, j),
                matrix: (e(i, j) + e(j, i)) * 0.5,
            });
        }
    }
    out
}

/// Variable layout of the design problem: Y of each distinct model, then P, then t.
struct Layout {
    n: usize,
    outputs: usize,
    distinct: usize,
}

impl Layout {
    fn y(&self, k: usize, row: usize, col: usize) -> usize {
        k * self.n * self.outputs + row * self.outputs + col
    }
    fn p_offset(&self) -> usize {
        self.distinct * self.n * self.outputs
    }
    fn t(&self) -> usize {
        self.p_offset() + self.n * (self.n + 1) / 2
    }
}

/// The rule block [[a²P, (PA − Y_kC)ᵀ], [PA − Y_kC, P]] of distinct model k.
fn decrease_block(lay: &Layout, k: usize, a: &DMatrix<f64>, c: &DMatrix<f64>, rate: f64) -> Lmi {
    let n = lay.n;
    let mut block = Lmi::new(DMatrix::zeros(2 * n, 2 * n));
    let mut coeff = DMatrix::zeros(2 * n, 2 * n);
    for r in 0..n {
        for col in r..n {
            let s = sym_basis(n, r, col);
            coeff
                .view_mut((0, 0), (n, n))
                .copy_from(&(&s * (rate * rate)));
            let sa = &s * a;
            coeff.view_mut((n, 0), (n, n)).copy_from(&sa);
            coeff.view_mut((0, n), (n, n)).copy_from(&sa.transpose());
            coeff.view_mut((n, n), (n, n)).copy_from(&s);
            block.add(sym_index(lay.p_offset(), n, r, col), &coeff);
        }
    }
    for r in 0..n {
        for col in 0..lay.outputs {
            // −E_rc C in the lower-left block.
            let mut ec = DMatrix::zeros(n, n);
            ec.row_mut(r).copy_from(&(-c.row(col)));
            coeff.fill(0.0);
            coeff.view_mut((n, 0), (n, n)).copy_from(&ec);
            coeff.view_mut((0, n), (n, n)).copy_from(&ec.transpose());
            block.add(lay.y(k, r, col), &coeff);
        }
    }
    block
}

/// P − I ⪰ 0 and the trace bound tr P ≤ 10⁴ n that keeps phase I bounded.
fn p_bounds(lay: &Layout) -> [Lmi; 2] {
    let n = lay.n;
    let mut lower = Lmi::new(-DMatrix::identity(n, n));
    let mut trace = Lmi::new(DMatrix::from_element(1, 1, 1e4 * n as f64));
    for r in 0..n {
        for col in r..n {
            let v = sym_index(lay.p_offset(), n, r, col);
            lower.add(v, &sym_basis(n, r, col));
            if r == col {
                trace.add(v, &DMatrix::from_element(1, 1, -1.0));
            }
        }
    }
    [lower, trace]
}

/// [[tI_p, Y_kᵀ], [Y_k, tI_n]] ⪰ 0: ‖Y_k‖₂ ≤ t.
fn norm_block(lay: &Layout, k: usize) -> Lmi {
    let (n, q) = (lay.n, lay.outputs);
    let mut block = Lmi::new(DMatrix::zeros(n + q, n + q));
    block.add(lay.t(), &DMatrix::identity(n + q, n + q));
    for r in 0..n {
        for col in 0..q {
            let mut coeff = DMatrix::zeros(n + q, n + q);
            coeff[(q + r, col)] = 1.0;
            coeff[(col, q + r)] = 1.0;
            block.add(lay.y(k, r, col), &coeff);
        }
    }
    block
}

/// Distinct models (exactly equal rules share one gain) and each rule's index among them.
fn distinct_models(models: &[DMatrix<f64>]) -> (Vec<&DMatrix<f64>>, Vec<usize>) {
    let mut distinct: Vec<&DMatrix<f64>> = Vec::new();
    let index = models
        .iter()
        .map(|m| match distinct.iter().position(|d| *d == m) {
            Some(k) => k,
            None => {
                distinct.push(m);
                distinct.len() - 1
            }
        })
        .collect();
    (distinct, index)
}

/// The feasibility part of the design (rule blocks, P ⪰ I, trace bound) at `rate`.
fn feasibility_problem(
    lay: &Layout,
    distinct: &[&DMatrix<f64>],
    c: &DMatrix<f64>,
    rate: f64,
) -> Problem {
    let mut lmis: Vec<Lmi> = distinct
        .iter()
        .enumerate()
        .map(|(k, a)| decrease_block(lay, k, a, c, rate))
        .collect();
    lmis.extend(p_bounds(lay));
    let per = lay.n * lay.outputs;
    Problem {
        n_vars: lay.p_offset() + lay.n * (lay.n + 1) / 2,
        cost: vec![0.0; lay.p_offset() + lay.n * (lay.n + 1) / 2],
        lmis,
        groups: (0..lay.distinct).map(|k| k * per..(k + 1) * per).collect(),
    }
}

fn phase_one_guess(lay: &Layout, n_vars: usize) -> Vec<f64> {
    let mut x = vec![0.0; n_vars];
    for r in 0..lay.n {
        x[sym_index(lay.p_offset(), lay.n, r, r)] = 2.0;
    }
    x
}

fn check_inputs(models: &[DMatrix<f64>], c: &DMatrix<f64>, rate: f64) -> Result<(), LmiError> {
    let n = c.ncols();
    let ok = !models.is_empty()
        && models.iter().all(|a| a.nrows() == n && a.ncols() == n)
        && rate > 0.0
        && rate < 1.0
        && models.iter().all(|a| a.iter().all(|v| v.is_finite()));
    if ok {
        Ok(())
    } else {
        Err(LmiError::Numerical("bad observer design inputs"))
    }
}

/// Whether the rule LMIs have a solution at `rate` (phase I only).
pub fn feasible_at(models: &[DMatrix<f64>], c: &DMatrix<f64>, rate: f64) -> bool {
    if check_inputs(models, c, rate).is_err() {
        return false;
    }
    let (distinct, _) = distinct_models(models);
    let lay = Layout {
        n: c.ncols(),
        outputs: c.nrows(),
        distinct: distinct.len(),
    };
    let p = feasibility_problem(&lay, &distinct, c, rate);
    lmi::find_feasible(&p, &phase_one_guess(&lay, p.n_vars), &Settings::default()).is_ok()
}

/// The smallest-gain observer with decay rate `rate` for rule models A_i (n × n) and the
/// common output matrix C (p × n): the module docs' LMIs, solved and verified.
pub fn design(models: &[DMatrix<f64>], c: &DMatrix<f64>, rate: f64) -> Result<LmiDesign, LmiError> {
    check_inputs(models, c, rate)?;
    let (distinct, index) = distinct_models(models);
    let lay = Layout {
        n: c.ncols(),
        outputs: c.nrows(),
        distinct: distinct.len(),
    };
    let feas = feasibility_problem(&lay, &distinct, c, rate);
    let settings = Settings::default();
    let (x0, steps1) = lmi::find_feasible(&feas, &phase_one_guess(&lay, feas.n_vars), &settings)?;
    // Phase II: add t and the norm blocks, minimise t.
    let mut full = feas;
    full.n_vars += 1;
    full.cost = vec![0.0; full.n_vars];
    full.cost[lay.t()] = 1.0;
    full.lmis
        .extend((0..lay.distinct).map(|k| norm_block(&lay, k)));
    let y_norm = |x: &[f64], k: usize| {
        DMatrix::from_fn(lay.n, lay.outputs, |r, col| x[lay.y(k, r, col)])
            .singular_values()
            .max()
    };
    let t0 = (0..lay.distinct)
        .map(|k| y_norm(&x0, k))
        .fold(0.0, f64::max)
        * 1.1
        + 1.0;
    let mut start = x0;
    start.push(t0);
    let sol = lmi::minimize(
        &full,
        &start,
        &Settings {
            gap_tol: 1e-5 * t0,
            ..settings
        },
    )?;
    let p = sym_value(&sol.x, lay.p_offset(), lay.n);
    let p_inv = p
        .clone()
        .cholesky()
        .ok_or(LmiError::Numerical("P not positive definite"))?
        .inverse();
    let gains: Vec<DMatrix<f64>> = index
        .iter()
        .map(|&k| &p_inv * DMatrix::from_fn(lay.n, lay.outputs, |r, col| sol.x[lay.y(k, r, col)]))
        .collect();
    verify(&p, &predictor_error_matrices(models, c, &gains), rate)?;
    Ok(LmiDesign {
        decay_rate: rate,
        p,
        gains,
        gain_bound: sol.objective,
        newton_steps: steps1 + sol.newton_steps,
    })
}

/// A common P ⪰ I (tr P ≤ 10⁴ n) with EᵀPE − a²P ≺ 0 for fixed error matrices (the
/// analysis LMI, for gains that were not designed by [`design`]), verified.
pub fn analyse(errors: &[ErrorMatrix], rate: f64) -> Result<DMatrix<f64>, LmiError> {
    let n = errors.first().map_or(0, |e| e.matrix.nrows());
    let lay = Layout {
        n,
        outputs: 0,
        distinct: 0,
    };
    let mut lmis: Vec<Lmi> = errors
        .iter()
        .map(|e| {
            let mut block = Lmi::new(DMatrix::zeros(n, n));
            for r in 0..n {
                for col in r..n {
                    let s = sym_basis(n, r, col);
                    let coeff = &s * (rate * rate) - e.matrix.transpose() * &s * &e.matrix;
                    block.add(sym_index(0, n, r, col), &coeff);
                }
            }
            block
        })
        .collect();
    lmis.extend(p_bounds(&lay));
    let nv = n * (n + 1) / 2;
    let problem = Problem {
        n_vars: nv,
        cost: vec![0.0; nv],
        lmis,
        groups: vec![],
    };
    let (x, _) = lmi::find_feasible(&problem, &phase_one_guess(&lay, nv), &Settings::default())?;
    let p = sym_value(&x, 0, n);
    verify(&p, errors, rate)?;
    Ok(p)
}

/// The smallest rate in [lo, hi] at which `feasible` holds, by bisection to `tol`
/// (`None` if it fails at `hi`). Feasibility is monotone in the rate.
pub fn fastest_rate(feasible: impl Fn(f64) -> bool, lo: f64, hi: f64, tol: f64) -> Option<f64> {
    if !feasible(hi) {
        return None;
    }
    let (mut lo, mut hi) = (lo, hi);
    while hi - lo > tol {
        let mid = 0.5 * (lo + hi);
        if feasible(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(hi)
}
