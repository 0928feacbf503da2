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
//! ((Σ w_k M_k)ᵀP(Σ w_k M_k) ⪯ Σ w_k M_kᵀPM_k for convex weights). (30) and (32) are the same
//! conditions for the state-feedback law 27 (K_i = X_i R₁⁻¹), which FMFAPC does not use (its
//! input comes from the predictive law, eq 22): we do not solve them.
//!
//! # Objective: the smallest gains for the set rate
//!
//! The rule: design for the set rate a with the smallest gains, measured as
//! max_i ‖G_i‖₂ (what amplifies the sensor noise). That problem is not convex in (P, G)
//! jointly; the gains G_i = P⁻¹Y_i obey ‖G_i‖₂ ≤ ‖P⁻¹‖‖Y_i‖ = ‖Y_i‖/λ_min(P), a bound that is
//! loose by λ_max(P)/λ_min(P) when P is ill-conditioned (and it is: the velocity and
//! disturbance states differ in scale by the sample time). So the design runs three convex
//! phases, every block at a(1 − 10⁻³) so that the eigenvalue check at a has room:
//!
//! 1. phase I: any (P, Y) with the rule blocks, P ⪰ I, tr P ≤ 10⁴n;
//! 2. min t with [[tI, Y_iᵀ], [Y_i, P]] ⪰ 0, i.e. G_iᵀPG_i = Y_iᵀP⁻¹Y_i ⪯ tI, and P ⪰ I, so
//!    that ‖G_i‖₂² ≤ λ_max(G_iᵀPG_i) ≤ t: a bound on the gains themselves, not on Y;
//! 3. P fixed from phase 2, min s over the gains with ‖G_i‖₂ ≤ s ([[sI, G_iᵀ], [G_i, sI]] ⪰ 0)
//!    and the rule blocks, now linear in G_i: the smallest gains that P certifies.
//!
//! Measured max_i ‖G_i‖₂ at a = 0.7 on both presets' observer models (same box; the joint
//! 6-state problem, before the parts below, which give the same 2.24): phase 2 as
//! min ‖Y_i‖ ≤ t alone 4.51 (P's eigenvalues 1…134), min t + κ with I ⪯ P ⪯ κI 4.32, each
//! followed by phase 3 2.52 and 2.63, and the chosen weighted phase 2 + phase 3 2.24 — the
//! smallest, so chosen by the rule, not by the closed loop's numbers.
//!
//! # Decoupled parts
//!
//! When the models and C are block-diagonal under a permutation of the states (the AUV's
//! surge pair (u, b_u) never meets the sway–yaw quadruple), each part is designed alone and
//! P and the gains are assembled block-diagonally. This loses nothing: the problems are
//! invariant under flipping the sign of one part's states, and averaging a solution with its
//! flipped copy (convexity) gives a block-diagonal one no worse in either objective, whose
//! max over the parts is what each part's own optimum attains. It makes the solve about 3×
//! faster (two problems with 2 and 4 states instead of one with 6).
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
    /// max_i ‖G_i‖₂ of the design (phase 3's minimised objective, module docs).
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
    gain_terms(&mut block, lay, k, &DMatrix::identity(n, n), c);
    block
}

/// Adds the gain variables of distinct model k to a decrease block: −M E_rc C in its
/// lower-left block for every entry (r, c) of the gain (M = I for Y = PG, M = P for G).
fn gain_terms(block: &mut Lmi, lay: &Layout, k: usize, m: &DMatrix<f64>, c: &DMatrix<f64>) {
    let n = lay.n;
    let mut coeff = DMatrix::zeros(2 * n, 2 * n);
    for r in 0..n {
        for col in 0..lay.outputs {
            let ec = -m.column(r) * c.row(col);
            coeff.fill(0.0);
            coeff.view_mut((n, 0), (n, n)).copy_from(&ec);
            coeff.view_mut((0, n), (n, n)).copy_from(&ec.transpose());
            block.add(lay.y(k, r, col), &coeff);
        }
    }
}

/// The rule block [[a²P, (P(A − G_kC))ᵀ], [P(A − G_kC), P]] for a fixed P, linear in the
/// gain G_k of distinct model k (the variables at Y_k's places).
fn fixed_p_block(
    lay: &Layout,
    k: usize,
    a: &DMatrix<f64>,
    c: &DMatrix<f64>,
    p: &DMatrix<f64>,
    rate: f64,
) -> Lmi {
    let n = lay.n;
    let mut constant = DMatrix::zeros(2 * n, 2 * n);
    let pa = p * a;
    constant
        .view_mut((0, 0), (n, n))
        .copy_from(&(p * (rate * rate)));
    constant.view_mut((n, 0), (n, n)).copy_from(&pa);
    constant.view_mut((0, n), (n, n)).copy_from(&pa.transpose());
    constant.view_mut((n, n), (n, n)).copy_from(p);
    let mut block = Lmi::new(constant);
    gain_terms(&mut block, lay, k, p, c);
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

/// Y_k into the off-diagonal blocks of an (q + n)-square LMI [[·, Y_kᵀ], [Y_k, ·]].
fn add_y_off_diagonal(block: &mut Lmi, lay: &Layout, k: usize) {
    let (n, q) = (lay.n, lay.outputs);
    for r in 0..n {
        for col in 0..q {
            let mut coeff = DMatrix::zeros(n + q, n + q);
            coeff[(q + r, col)] = 1.0;
            coeff[(col, q + r)] = 1.0;
            block.add(lay.y(k, r, col), &coeff);
        }
    }
}

/// [[tI_p, Y_kᵀ], [Y_k, tI_n]] ⪰ 0: ‖Y_k‖₂ ≤ t (variable `t`; Y_k at its layout places).
fn norm_block(lay: &Layout, k: usize, t: usize) -> Lmi {
    let (n, q) = (lay.n, lay.outputs);
    let mut block = Lmi::new(DMatrix::zeros(n + q, n + q));
    block.add(t, &DMatrix::identity(n + q, n + q));
    add_y_off_diagonal(&mut block, lay, k);
    block
}

/// [[tI_p, Y_kᵀ], [Y_k, P]] ⪰ 0: Y_kᵀP⁻¹Y_k = G_kᵀPG_k ⪯ tI.
fn weighted_block(lay: &Layout, k: usize) -> Lmi {
    let (n, q) = (lay.n, lay.outputs);
    let mut block = Lmi::new(DMatrix::zeros(n + q, n + q));
    let mut ti = DMatrix::zeros(n + q, n + q);
    ti.view_mut((0, 0), (q, q)).fill_with_identity();
    block.add(lay.t(), &ti);
    for r in 0..n {
        for col in r..n {
            let mut coeff = DMatrix::zeros(n + q, n + q);
            coeff
                .view_mut((q, q), (n, n))
                .copy_from(&sym_basis(n, r, col));
            block.add(sym_index(lay.p_offset(), n, r, col), &coeff);
        }
    }
    add_y_off_diagonal(&mut block, lay, k);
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

/// Whether the rule LMIs have a solution at `rate` (phase I only, per decoupled part).
pub fn feasible_at(models: &[DMatrix<f64>], c: &DMatrix<f64>, rate: f64) -> bool {
    if check_inputs(models, c, rate).is_err() {
        return false;
    }
    parts(models, c).iter().all(|(states, outputs)| {
        let (sub, c) = restrict(models, c, states, outputs);
        let (distinct, _) = distinct_models(&sub);
        let lay = Layout {
            n: c.ncols(),
            outputs: c.nrows(),
            distinct: distinct.len(),
        };
        let p = feasibility_problem(&lay, &distinct, &c, rate);
        lmi::find_feasible(&p, &phase_one_guess(&lay, p.n_vars), &Settings::default()).is_ok()
    })
}

/// The models and C restricted to one part's states and outputs.
fn restrict(
    models: &[DMatrix<f64>],
    c: &DMatrix<f64>,
    states: &[usize],
    outputs: &[usize],
) -> (Vec<DMatrix<f64>>, DMatrix<f64>) {
    let pick = |m: &DMatrix<f64>, rows: &[usize], cols: &[usize]| {
        DMatrix::from_fn(rows.len(), cols.len(), |r, col| m[(rows[r], cols[col])])
    };
    let sub = models.iter().map(|a| pick(a, states, states)).collect();
    (sub, pick(c, outputs, states))
}

fn largest_norm(ms: &[DMatrix<f64>]) -> f64 {
    ms.iter()
        .map(|m| m.singular_values().max())
        .fold(0.0, f64::max)
}

fn y_matrices(lay: &Layout, x: &[f64]) -> Vec<DMatrix<f64>> {
    (0..lay.distinct)
        .map(|k| DMatrix::from_fn(lay.n, lay.outputs, |r, col| x[lay.y(k, r, col)]))
        .collect()
}

/// Phase II on (Y, P) from the feasible x0: min t with Y_kᵀP⁻¹Y_k ⪯ tI for every k.
fn minimise_weighted(
    lay: &Layout,
    feas: Problem,
    x0: Vec<f64>,
    settings: &Settings,
) -> Result<lmi::Solution, LmiError> {
    let mut full = feas;
    full.n_vars += 1;
    full.cost = vec![0.0; full.n_vars];
    full.cost[lay.t()] = 1.0;
    full.lmis
        .extend((0..lay.distinct).map(|k| weighted_block(lay, k)));
    let p_inv = sym_value(&x0, lay.p_offset(), lay.n)
        .cholesky()
        .ok_or(LmiError::Numerical("phase I's P not positive definite"))?
        .inverse();
    let t0 = y_matrices(lay, &x0)
        .iter()
        .map(|y| (y.transpose() * &p_inv * y).symmetric_eigenvalues().max())
        .fold(0.0, f64::max)
        * 1.1
        + 1.0;
    let mut start = x0;
    start.push(t0);
    lmi::minimize(
        &full,
        &start,
        &Settings {
            gap_tol: GAP * t0,
            ..*settings
        },
    )
}

/// Relative margin on the rate: the design solves every block at a(1 − 10⁻³), whose optima
/// lie on their boundary, so that the eigenvalue check at a has room.
const MARGIN: f64 = 1e-3;

/// Relative optimality gap of phases II and III (of the starting objective).
const GAP: f64 = 1e-3;

/// Phase III: P fixed, the smallest gains min s, ‖G_k‖₂ ≤ s, with every rule block, from the
/// strictly feasible gains `g0`.
fn minimise_gains(
    lay: &Layout,
    distinct: &[&DMatrix<f64>],
    c: &DMatrix<f64>,
    p: &DMatrix<f64>,
    rate: f64,
    g0: &[DMatrix<f64>],
    settings: &Settings,
) -> Result<lmi::Solution, LmiError> {
    let s = lay.p_offset();
    let mut lmis: Vec<Lmi> = distinct
        .iter()
        .enumerate()
        .map(|(k, a)| fixed_p_block(lay, k, a, c, p, rate))
        .collect();
    lmis.extend((0..lay.distinct).map(|k| norm_block(lay, k, s)));
    let mut cost = vec![0.0; s + 1];
    cost[s] = 1.0;
    let per = lay.n * lay.outputs;
    let problem = Problem {
        n_vars: s + 1,
        cost,
        lmis,
        groups: (0..lay.distinct).map(|k| k * per..(k + 1) * per).collect(),
    };
    let mut start = vec![0.0; s + 1];
    for (k, g) in g0.iter().enumerate() {
        for r in 0..lay.n {
            for col in 0..lay.outputs {
                start[lay.y(k, r, col)] = g[(r, col)];
            }
        }
    }
    let s0 = largest_norm(g0) * 1.1 + 0.1;
    start[s] = s0;
    lmi::minimize(
        &problem,
        &start,
        &Settings {
            gap_tol: GAP * s0,
            ..*settings
        },
    )
}

/// The decoupled parts of the observer model: the connected components of the graph on the
/// states with an edge i–j where some A_k couples them and between the states every output
/// row reads, as (states, outputs), ascending. One part when nothing decouples (or an
/// output reads no state).
fn parts(models: &[DMatrix<f64>], c: &DMatrix<f64>) -> Vec<(Vec<usize>, Vec<usize>)> {
    let n = c.ncols();
    let mut root: Vec<usize> = (0..n).collect();
    fn find(root: &mut [usize], i: usize) -> usize {
        let mut i = i;
        while root[i] != i {
            root[i] = root[root[i]];
            i = root[i];
        }
        i
    }
    let mut join = |i: usize, j: usize| {
        let (a, b) = (find(&mut root, i), find(&mut root, j));
        root[a.max(b)] = a.min(b);
    };
    for a in models {
        for i in 0..n {
            for j in 0..n {
                if a[(i, j)] != 0.0 {
                    join(i, j);
                }
            }
        }
    }
    let mut reads = Vec::with_capacity(c.nrows());
    for q in 0..c.nrows() {
        let states: Vec<usize> = (0..n).filter(|&j| c[(q, j)] != 0.0).collect();
        let Some(&first) = states.first() else {
            return vec![((0..n).collect(), (0..c.nrows()).collect())];
        };
        for &j in &states {
            join(first, j);
        }
        reads.push(first);
    }
    let mut out: Vec<(Vec<usize>, Vec<usize>)> = Vec::new();
    for i in 0..n {
        let r = find(&mut root, i);
        if r == i {
            let states = (0..n).filter(|&j| find(&mut root, j) == r).collect();
            let outputs = (0..c.nrows())
                .filter(|&q| find(&mut root, reads[q]) == r)
                .collect();
            out.push((states, outputs));
        }
    }
    out
}

/// The smallest-gain observer with decay rate `rate` for rule models A_i (n × n) and the
/// common output matrix C (p × n): the module docs' LMIs, solved in three convex phases
/// (module docs, *Objective*) for each decoupled part of the model and verified by
/// eigenvalues on the whole.
pub fn design(models: &[DMatrix<f64>], c: &DMatrix<f64>, rate: f64) -> Result<LmiDesign, LmiError> {
    check_inputs(models, c, rate)?;
    let (n, q) = (c.ncols(), c.nrows());
    let mut p = DMatrix::zeros(n, n);
    let mut gains = vec![DMatrix::zeros(n, q); models.len()];
    let mut steps = 0;
    for (states, outputs) in parts(models, c) {
        let (sub, c_part) = restrict(models, c, &states, &outputs);
        let d = design_part(&sub, &c_part, rate)?;
        steps += d.newton_steps;
        for (r, &i) in states.iter().enumerate() {
            for (col, &j) in states.iter().enumerate() {
                p[(i, j)] = d.p[(r, col)];
            }
            for (g, dg) in gains.iter_mut().zip(&d.gains) {
                for (col, &j) in outputs.iter().enumerate() {
                    g[(i, j)] = dg[(r, col)];
                }
            }
        }
    }
    verify(&p, &predictor_error_matrices(models, c, &gains), rate)?;
    Ok(LmiDesign {
        decay_rate: rate,
        p,
        gain_bound: largest_norm(&gains),
        gains,
        newton_steps: steps,
    })
}

/// [`design`] on one part of the model (no further decoupling).
fn design_part(
    models: &[DMatrix<f64>],
    c: &DMatrix<f64>,
    rate: f64,
) -> Result<LmiDesign, LmiError> {
    let (distinct, index) = distinct_models(models);
    let lay = Layout {
        n: c.ncols(),
        outputs: c.nrows(),
        distinct: distinct.len(),
    };
    let inner = rate * (1.0 - MARGIN);
    let feas = feasibility_problem(&lay, &distinct, c, inner);
    let settings = Settings::default();
    let (x0, steps1) = lmi::find_feasible(&feas, &phase_one_guess(&lay, feas.n_vars), &settings)?;
    let sol = minimise_weighted(&lay, feas, x0, &settings)?;
    let p = sym_value(&sol.x, lay.p_offset(), lay.n);
    let p_inv = p
        .clone()
        .cholesky()
        .ok_or(LmiError::Numerical("P not positive definite"))?
        .inverse();
    let g0: Vec<DMatrix<f64>> = y_matrices(&lay, &sol.x)
        .iter()
        .map(|y| &p_inv * y)
        .collect();
    let g = minimise_gains(&lay, &distinct, c, &p, inner, &g0, &settings)?;
    let distinct_gains = y_matrices(&lay, &g.x);
    let gains: Vec<DMatrix<f64>> = index.iter().map(|&k| distinct_gains[k].clone()).collect();
    Ok(LmiDesign {
        decay_rate: rate,
        p,
        gain_bound: g.objective,
        gains,
        newton_steps: steps1 + sol.newton_steps + g.newton_steps,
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

#[cfg(test)]
mod tests {
    use super::*;

    fn scalar(v: f64) -> DMatrix<f64> {
        DMatrix::from_element(1, 1, v)
    }

    #[test]
    fn the_smallest_gain_of_a_scalar_observer_is_found() {
        // e⁺ = (α − g)e decays by a iff |α − g| < a: the smallest |g| is |α| − a. With two
        // rules the largest gain is set by the faster-growing one (1.5 − 0.7 = 0.8).
        let a = 0.7;
        let d = design(&[scalar(1.5), scalar(1.2)], &scalar(1.0), a).unwrap();
        let g_star = 1.5 - a * (1.0 - MARGIN);
        assert!(
            d.gain_bound >= g_star - 1e-9 && d.gain_bound < g_star + 1e-3,
            "{d:?}"
        );
        assert!((d.gains[1][(0, 0)] - 1.2).abs() < a);
    }

    #[test]
    fn decoupled_states_are_designed_part_by_part_and_verified_whole() {
        // Two decoupled 2-state blocks, interleaved: states {0, 2} and {1, 3}, outputs 0 and 1.
        let a = DMatrix::from_row_slice(
            4,
            4,
            &[
                1.0, 0.0, 0.1, 0.0, //
                0.0, 0.9, 0.0, 0.1, //
                0.0, 0.0, 1.0, 0.0, //
                0.0, 0.0, 0.0, 1.0,
            ],
        );
        let mut b = a.clone();
        b[(0, 0)] = 0.95;
        let c = DMatrix::from_row_slice(2, 4, &[1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0]);
        let models = [a, b];
        assert_eq!(
            parts(&models, &c),
            vec![(vec![0, 2], vec![0]), (vec![1, 3], vec![1])]
        );
        let d = design(&models, &c, 0.7).unwrap();
        assert_eq!(d.p[(0, 1)], 0.0);
        assert_eq!(d.gains[0][(0, 1)], 0.0);
        let errors = predictor_error_matrices(&models, &c, &d.gains);
        assert!(verify(&d.p, &errors, 0.7).is_ok());
        // One output reading both parts couples them.
        let mut joined = c.clone();
        joined[(0, 1)] = 1.0;
        assert_eq!(parts(&models, &joined).len(), 1);
    }
}
