//! A compact solver for small linear matrix inequalities (LMIs), in pure Rust on nalgebra so
//! that it runs the same natively and in wasm32 (Clarabel's SDP cones need BLAS/LAPACK, whose
//! `lapack-sys` does not even compile for wasm32-unknown-unknown).
//!
//! # Problem
//!
//! minimise cᵀx subject to F_k(x) = F_k0 + Σ_l x_l F_kl ≻ 0 for every block k, with
//! symmetric F_kl given by their nonzero upper-triangle entries ([`Lmi`]). Theorem 2's
//! observer LMIs have a few hundred nonzeros in blocks of at most 12 × 12.
//!
//! # Algorithm (Boyd & Vandenberghe, *Convex Optimization*, §11.3 and §11.4)
//!
//! * **Barrier method**: for τ = τ₀, μτ₀, μ²τ₀, … minimise τ cᵀx − Σ_k log det F_k(x) by
//!   Newton's method with a backtracking line search that keeps every F_k ≻ 0 (checked by
//!   Cholesky). The Hessian is H_lm = Σ_k tr(F_k⁻¹F_kl F_k⁻¹F_km) = Σ_k vec(Z_kl)·vec(Z_kmᵀ)
//!   with Z_kl = F_kl F_k⁻¹ from the sparse F_kl, one dense product per block; when the caller names groups of variables that meet only in a common remainder
//!   (one observer gain per rule, all sharing P), the Newton system is solved by block
//!   elimination instead of one dense Cholesky.
//! * **Stopping rule**: centring stops when the Newton decrement λ²/2 ≤ 10⁻⁷; the outer loop
//!   stops when m/τ ≤ `gap_tol` (m = Σ_k size(F_k)), a bound on cᵀx − p* on the central path.
//! * **Phase I** ([`find_feasible`]): minimise s subject to F_k(x) + sI ≻ 0 from any x with a
//!   large enough s; it stops as soon as s < 0 (a strictly feasible x), and reports the
//!   problem infeasible once the centred s − m/τ > 0 (then min s > 0), or once m/τ < 10⁻⁹
//!   with s ≥ 0 (no margin: not strictly feasible). The caller bounds the feasible set (e.g.
//!   a trace bound), so every centring problem has a solution.
//!
//! Callers verify every returned point by eigenvalues before they use it.

use std::ops::Range;

use nalgebra::DVector;

/// The matrix type of this API (nalgebra's dense matrix), re-exported for callers.
pub use nalgebra::DMatrix;

#[cfg(test)]
mod tests;

/// Nonzero upper-triangle entries (row ≤ col, value) of a symmetric coefficient matrix.
type Entries = Vec<(usize, usize, f64)>;

/// One LMI block F(x) = F₀ + Σ x_l F_l ≻ 0.
#[derive(Clone, Debug, PartialEq)]
pub struct Lmi {
    constant: DMatrix<f64>,
    /// (variable, nonzero upper-triangle entries (row ≤ col, value) of F_l).
    terms: Vec<(usize, Entries)>,
}

impl Lmi {
    /// A block with constant part `constant` (square, symmetrised) and no terms yet.
    pub fn new(constant: DMatrix<f64>) -> Self {
        let constant = (&constant + constant.transpose()) * 0.5;
        Self {
            constant,
            terms: Vec::new(),
        }
    }

    /// Adds x_var · F to the block, F's symmetric part taken (entries below 1e-300 dropped).
    pub fn add(&mut self, var: usize, coefficient: &DMatrix<f64>) {
        let n = self.constant.nrows();
        let mut entries = Vec::new();
        for c in 0..n {
            for r in 0..=c {
                let v = 0.5 * (coefficient[(r, c)] + coefficient[(c, r)]);
                if v.abs() > 1e-300 {
                    entries.push((r, c, v));
                }
            }
        }
        if !entries.is_empty() {
            self.terms.push((var, entries));
        }
    }

    /// Size of the block.
    pub fn size(&self) -> usize {
        self.constant.nrows()
    }

    /// F(x).
    pub fn value(&self, x: &[f64]) -> DMatrix<f64> {
        let mut f = self.constant.clone();
        for (var, entries) in &self.terms {
            let xv = x[*var];
            for &(r, c, v) in entries {
                f[(r, c)] += xv * v;
                if r != c {
                    f[(c, r)] += xv * v;
                }
            }
        }
        f
    }
}

/// minimise cᵀx subject to every [`Lmi`] ≻ 0.
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    /// Number of variables.
    pub n_vars: usize,
    /// Cost vector c (length `n_vars`).
    pub cost: Vec<f64>,
    /// The blocks.
    pub lmis: Vec<Lmi>,
    /// Groups of variables that share no block with each other (each may share blocks with
    /// the variables outside every group); the Newton system is then solved by block
    /// elimination. Empty: one dense solve. Checked on the assembled Hessian.
    pub groups: Vec<Range<usize>>,
}

/// Tolerances and budgets of [`minimize`] and [`find_feasible`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// Stop when the central-path gap bound m/τ is at most this (in the cost's unit).
    pub gap_tol: f64,
    /// Factor μ by which τ grows between centrings.
    pub mu: f64,
    /// Largest total number of Newton steps.
    pub max_newton: usize,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            gap_tol: 1e-6,
            mu: 30.0,
            max_newton: 400,
        }
    }
}

/// Why no solution is returned.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LmiError {
    /// No strictly feasible point exists (phase I's optimum is ≥ the bound given, > 0 or 0).
    #[error("the LMIs are infeasible (phase I: the smallest relaxation s is at least {lower_bound:.3e})")]
    Infeasible {
        /// A lower bound on min s with F_k(x) + sI ≻ 0.
        lower_bound: f64,
    },
    /// The Newton budget ran out.
    #[error("the LMI solver did not converge in {0} Newton steps")]
    NotConverged(usize),
    /// The start of [`minimize`] is not strictly feasible.
    #[error("the starting point is not strictly feasible")]
    InfeasibleStart,
    /// The solver's point fails the eigenvalue check of the conditions it was to satisfy.
    #[error("the LMI solution fails its eigenvalue check (largest eigenvalue {worst:.3e} of a condition that must be negative)")]
    Unverified {
        /// The largest eigenvalue found.
        worst: f64,
    },
    /// A singular Newton system or a line search that found no descent.
    #[error("numerical failure in the LMI solver: {0}")]
    Numerical(&'static str),
}

/// A solution of [`minimize`].
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    /// The variables.
    pub x: Vec<f64>,
    /// cᵀx.
    pub objective: f64,
    /// Bound m/τ on cᵀx − p* at the last centring.
    pub gap: f64,
    /// Newton steps taken.
    pub newton_steps: usize,
}

/// Total size m = Σ_k size(F_k): the barrier's degree.
fn degree(p: &Problem) -> f64 {
    p.lmis.iter().map(Lmi::size).sum::<usize>() as f64
}

/// Cholesky factors of every F_k(x), or `None` if one is not positive definite.
fn factors(p: &Problem, x: &[f64]) -> Option<Vec<nalgebra::Cholesky<f64, nalgebra::Dyn>>> {
    p.lmis.iter().map(|l| l.value(x).cholesky()).collect()
}

/// τ cᵀx − Σ log det F_k(x), or `None` outside the domain.
fn barrier_value(p: &Problem, x: &[f64], tau: f64) -> Option<f64> {
    let fs = factors(p, x)?;
    let logdet: f64 = fs
        .iter()
        .map(|c| 2.0 * c.l_dirty().diagonal().iter().map(|d| d.ln()).sum::<f64>())
        .sum();
    let cx: f64 = p.cost.iter().zip(x).map(|(c, x)| c * x).sum();
    Some(tau * cx - logdet)
}

/// Gradient and Hessian of the barrier objective at x.
///
/// With W = F⁻¹ and Z_l = F_l W (sparse F_l times dense W: a few rows of W per entry),
/// g_l = τc_l − tr(W F_l) and H_lm = tr(W F_l W F_m) = tr(Z_l Z_m) = vec(Z_l) · vec(Z_mᵀ):
/// one dense product of the terms' stacked vec(Z_l) with their stacked vec(Z_lᵀ) per block.
fn derivatives(p: &Problem, x: &[f64], tau: f64) -> Option<(DVector<f64>, DMatrix<f64>)> {
    let n = p.n_vars;
    let mut g = DVector::from_iterator(n, p.cost.iter().map(|c| tau * c));
    let mut h = DMatrix::zeros(n, n);
    for lmi in &p.lmis {
        let w = lmi.value(x).cholesky()?.inverse();
        let size = w.nrows();
        let terms = lmi.terms.len();
        // Row l: vec(Z_l) (column-major) in `z`, vec(Z_lᵀ) in `zt`.
        let mut z: DMatrix<f64> = DMatrix::zeros(terms, size * size);
        let mut zt: DMatrix<f64> = DMatrix::zeros(terms, size * size);
        for (l, (var, entries)) in lmi.terms.iter().enumerate() {
            let mut trace = 0.0;
            for &(r, c, v) in entries {
                // F_l W gets v·W[c, :] in row r and v·W[r, :] in row c (once on the diagonal).
                for j in 0..size {
                    z[(l, j * size + r)] += v * w[(c, j)];
                    zt[(l, r * size + j)] += v * w[(c, j)];
                    if r != c {
                        z[(l, j * size + c)] += v * w[(r, j)];
                        zt[(l, c * size + j)] += v * w[(r, j)];
                    }
                }
                trace += if r == c {
                    v * w[(r, r)]
                } else {
                    2.0 * v * w[(r, c)]
                };
            }
            g[*var] -= trace;
        }
        let block = &z * zt.transpose();
        for (a, (va, _)) in lmi.terms.iter().enumerate() {
            for (b, (vb, _)) in lmi.terms.iter().enumerate() {
                h[(*va, *vb)] += block[(a, b)];
            }
        }
    }
    Some((g, h))
}

/// Solves H d = −g, by block elimination over `p.groups` when H has that structure.
fn newton_step(p: &Problem, h: DMatrix<f64>, g: &DVector<f64>) -> Option<DVector<f64>> {
    if p.groups.is_empty() || !arrow_shaped(&h, &p.groups) {
        return h.cholesky().map(|c| -c.solve(g));
    }
    let n = p.n_vars;
    let in_group = |i: usize| p.groups.iter().any(|r| r.contains(&i));
    let rest: Vec<usize> = (0..n).filter(|&i| !in_group(i)).collect();
    let pick = |rows: &[usize], cols: &[usize]| {
        DMatrix::from_fn(rows.len(), cols.len(), |a, b| h[(rows[a], cols[b])])
    };
    let h_rr = pick(&rest, &rest);
    let mut schur = h_rr;
    let mut rhs = DVector::from_iterator(rest.len(), rest.iter().map(|&i| -g[i]));
    let mut solved = Vec::with_capacity(p.groups.len());
    for r in &p.groups {
        let idx: Vec<usize> = r.clone().collect();
        let chol = pick(&idx, &idx).cholesky()?;
        let h_gr = pick(&idx, &rest);
        let g_g = DVector::from_iterator(idx.len(), idx.iter().map(|&i| -g[i]));
        let inv_hgr = chol.solve(&h_gr);
        let inv_g = chol.solve(&g_g);
        schur -= h_gr.transpose() * &inv_hgr;
        rhs -= h_gr.transpose() * &inv_g;
        solved.push((idx, inv_hgr, inv_g));
    }
    let d_rest = schur.cholesky()?.solve(&rhs);
    let mut d = DVector::zeros(n);
    for (k, &i) in rest.iter().enumerate() {
        d[i] = d_rest[k];
    }
    for (idx, inv_hgr, inv_g) in solved {
        let d_g = inv_g - inv_hgr * &d_rest;
        for (k, &i) in idx.iter().enumerate() {
            d[i] = d_g[k];
        }
    }
    Some(d)
}

/// Whether H couples no two different groups.
fn arrow_shaped(h: &DMatrix<f64>, groups: &[Range<usize>]) -> bool {
    groups.iter().enumerate().all(|(a, ga)| {
        groups[a + 1..]
            .iter()
            .all(|gb| ga.clone().all(|i| gb.clone().all(|j| h[(i, j)] == 0.0)))
    })
}

/// What one centring ended with.
enum Centred {
    /// Centred (Newton decrement small).
    Done,
    /// `stop` returned true at an iterate.
    Stopped,
}

/// Newton's method on τ cᵀx − Σ log det F_k from a strictly feasible x (updated in place);
/// counts steps into `steps`. `stop` is asked after every step.
fn centre(
    p: &Problem,
    x: &mut [f64],
    tau: f64,
    settings: &Settings,
    steps: &mut usize,
    stop: &dyn Fn(&[f64]) -> bool,
) -> Result<Centred, LmiError> {
    loop {
        if *steps >= settings.max_newton {
            return Err(LmiError::NotConverged(*steps));
        }
        let (g, h) = derivatives(p, x, tau).ok_or(LmiError::InfeasibleStart)?;
        let d = newton_step(p, h, &g).ok_or(LmiError::Numerical("singular Newton system"))?;
        let decrement = -g.dot(&d);
        if decrement / 2.0 <= 1e-7 {
            return Ok(Centred::Done);
        }
        *steps += 1;
        let f0 = barrier_value(p, x, tau).ok_or(LmiError::InfeasibleStart)?;
        let mut t = 1.0;
        let trial =
            |t: f64| -> Vec<f64> { x.iter().zip(d.iter()).map(|(a, b)| a + t * b).collect() };
        loop {
            let y = trial(t);
            match barrier_value(p, &y, tau) {
                Some(f) if f <= f0 - 0.01 * t * decrement => {
                    x.copy_from_slice(&y);
                    break;
                }
                _ => t *= 0.5,
            }
            if t < 1e-12 {
                // Round-off floor: as centred as the arithmetic allows.
                return Ok(Centred::Done);
            }
        }
        if stop(x) {
            return Ok(Centred::Stopped);
        }
    }
}

/// Minimises cᵀx over the LMIs from a strictly feasible `start` (barrier method, module
/// docs).
pub fn minimize(p: &Problem, start: &[f64], settings: &Settings) -> Result<Solution, LmiError> {
    if factors(p, start).is_none() {
        return Err(LmiError::InfeasibleStart);
    }
    let m = degree(p);
    let mut x = start.to_vec();
    let cx = |x: &[f64]| -> f64 { p.cost.iter().zip(x).map(|(c, x)| c * x).sum() };
    let mut tau = m / cx(&x).abs().max(1.0);
    let mut steps = 0;
    loop {
        centre(p, &mut x, tau, settings, &mut steps, &|_| false)?;
        if m / tau <= settings.gap_tol {
            return Ok(Solution {
                objective: cx(&x),
                x,
                gap: m / tau,
                newton_steps: steps,
            });
        }
        tau *= settings.mu;
    }
}

/// A strictly feasible point (phase I, module docs), starting from `guess` (any point).
/// Returns the point and the Newton steps taken.
pub fn find_feasible(
    p: &Problem,
    guess: &[f64],
    settings: &Settings,
) -> Result<(Vec<f64>, usize), LmiError> {
    if factors(p, guess).is_some() {
        return Ok((guess.to_vec(), 0));
    }
    // Variable s (index n) relaxes every block: F_k(x) + sI ≻ 0.
    let s = p.n_vars;
    let mut relaxed = Problem {
        n_vars: s + 1,
        cost: vec![0.0; s + 1],
        lmis: p.lmis.clone(),
        groups: p.groups.clone(),
    };
    relaxed.cost[s] = 1.0;
    let mut worst = 0.0f64;
    for lmi in &mut relaxed.lmis {
        let n = lmi.size();
        worst = worst.max(-lmi.value(guess).symmetric_eigenvalues().min());
        lmi.terms.push((s, (0..n).map(|i| (i, i, 1.0)).collect()));
    }
    let mut x = guess.to_vec();
    x.push(worst + 1.0);
    let m = degree(&relaxed);
    let mut tau = m / x[s].abs().max(1.0);
    let mut steps = 0;
    let feasible = |y: &[f64]| y[s] < 0.0 && factors(p, &y[..s]).is_some();
    loop {
        match centre(&relaxed, &mut x, tau, settings, &mut steps, &feasible)? {
            Centred::Stopped => {
                x.pop();
                return Ok((x, steps));
            }
            Centred::Done if feasible(&x) => {
                x.pop();
                return Ok((x, steps));
            }
            Centred::Done => {
                let bound = x[s] - m / tau;
                if bound > 0.0 || m / tau < 1e-9 {
                    return Err(LmiError::Infeasible {
                        lower_bound: bound.max(0.0),
                    });
                }
            }
        }
        tau *= settings.mu;
    }
}

/// Symmetric-matrix variables: the index of P's (row, col) entry among n(n+1)/2 variables
/// starting at `offset`, for any order of row and col.
pub fn sym_index(offset: usize, n: usize, row: usize, col: usize) -> usize {
    let (r, c) = if row <= col { (row, col) } else { (col, row) };
    // Upper triangle row by row: row r starts after Σ_{i<r} (n − i) entries.
    offset + r * n - r * (r + 1) / 2 + c
}

/// The coefficient of P's variable (row, col) in P: E_rc + E_cr (or E_rr on the diagonal).
pub fn sym_basis(n: usize, row: usize, col: usize) -> DMatrix<f64> {
    let mut s = DMatrix::zeros(n, n);
    s[(row, col)] = 1.0;
    s[(col, row)] = 1.0;
    s
}

/// The symmetric n × n matrix of the n(n+1)/2 variables starting at `offset` of x.
pub fn sym_value(x: &[f64], offset: usize, n: usize) -> DMatrix<f64> {
    DMatrix::from_fn(n, n, |r, c| x[sym_index(offset, n, r, c)])
}
