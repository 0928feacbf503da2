use super::*;

fn scalar(c: f64, terms: &[(usize, f64)]) -> Lmi {
    let mut l = Lmi::new(DMatrix::from_element(1, 1, c));
    for &(v, a) in terms {
        l.add(v, &DMatrix::from_element(1, 1, a));
    }
    l
}

/// P ≻ 0 (2 × 2, 3 variables) with AᵀPA − P ≺ 0, P ⪰ I and tr P ≤ 100.
fn lyapunov(a: &DMatrix<f64>) -> Problem {
    let n = 2;
    let mut decrease = Lmi::new(DMatrix::zeros(n, n));
    let mut lower = Lmi::new(-DMatrix::identity(n, n));
    let mut trace = scalar(100.0, &[]);
    for r in 0..n {
        for c in r..n {
            let s = sym_basis(n, r, c);
            let v = sym_index(0, n, r, c);
            decrease.add(v, &(&s - a.transpose() * &s * a));
            lower.add(v, &s);
            if r == c {
                trace.add(v, &DMatrix::from_element(1, 1, -1.0));
            }
        }
    }
    Problem {
        n_vars: 3,
        cost: vec![0.0; 3],
        lmis: vec![decrease, lower, trace],
        groups: vec![],
    }
}

#[test]
fn a_lyapunov_inequality_is_solved_and_verified_by_eigenvalues() {
    let a = DMatrix::from_row_slice(2, 2, &[0.9, 0.5, -0.3, 0.6]);
    let (x, _) = find_feasible(&lyapunov(&a), &[0.0; 3], &Settings::default()).unwrap();
    let p = sym_value(&x, 0, 2);
    let decrease = a.transpose() * &p * &a - &p;
    assert!(decrease.symmetric_eigenvalues().max() < 0.0, "{decrease}");
    assert!(p.symmetric_eigenvalues().min() >= 1.0 - 1e-12);
}

#[test]
fn an_unstable_matrix_has_no_lyapunov_function() {
    let a = DMatrix::from_row_slice(2, 2, &[1.05, 0.5, 0.0, 0.6]);
    let err = find_feasible(&lyapunov(&a), &[0.0; 3], &Settings::default()).unwrap_err();
    assert!(matches!(err, LmiError::Infeasible { .. }), "{err}");
}

#[test]
fn an_infeasible_pair_of_inequalities_is_reported() {
    // x > 0 and −x > 0, inside |x| < 1.
    let p = Problem {
        n_vars: 1,
        cost: vec![0.0],
        lmis: vec![
            scalar(0.0, &[(0, 1.0)]),
            scalar(0.0, &[(0, -1.0)]),
            scalar(1.0, &[(0, 1.0)]),
            scalar(1.0, &[(0, -1.0)]),
        ],
        groups: vec![],
    };
    let err = find_feasible(&p, &[0.5], &Settings::default()).unwrap_err();
    assert!(matches!(err, LmiError::Infeasible { lower_bound } if lower_bound >= 0.0));
}

#[test]
fn closed_form_optima_are_reached() {
    // min t with [[t I, Mᵀ], [M, t I]] ⪰ 0: t* = σ_max(M).
    let m = DMatrix::from_row_slice(3, 2, &[1.0, 2.0, -0.5, 0.3, 0.7, -1.1]);
    let mut norm = Lmi::new(DMatrix::zeros(5, 5));
    norm.add(0, &DMatrix::identity(5, 5));
    let mut constant = DMatrix::zeros(5, 5);
    constant.view_mut((2, 0), (3, 2)).copy_from(&m);
    constant.view_mut((0, 2), (2, 3)).copy_from(&m.transpose());
    norm.constant = constant;
    let p = Problem {
        n_vars: 1,
        cost: vec![1.0],
        lmis: vec![norm],
        groups: vec![],
    };
    let s = minimize(&p, &[10.0], &Settings::default()).unwrap();
    let sigma = m.singular_values().max();
    assert!(
        (s.objective - sigma).abs() < 1e-5,
        "{} vs {sigma}",
        s.objective
    );
    assert!(s.objective >= sigma);
    // min x₀ + x₁ with [[x₀, 1], [1, x₁]] ≻ 0: 2 at (1, 1), found from phase I.
    let mut l = Lmi::new(DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 1.0, 0.0]));
    l.add(0, &DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 0.0]));
    l.add(1, &DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 0.0, 1.0]));
    let p = Problem {
        n_vars: 2,
        cost: vec![1.0, 1.0],
        lmis: vec![l, scalar(10.0, &[(0, -1.0)]), scalar(10.0, &[(1, -1.0)])],
        groups: vec![0..1, 1..2],
    };
    let (x0, _) = find_feasible(&p, &[0.0, 0.0], &Settings::default()).unwrap();
    let s = minimize(&p, &x0, &Settings::default()).unwrap();
    assert!((s.objective - 2.0).abs() < 1e-5, "{s:?}");
    assert!((s.x[0] - 1.0).abs() < 1e-2 && (s.x[1] - 1.0).abs() < 1e-2);
}

#[test]
fn block_elimination_equals_the_dense_solve() {
    // Two groups that meet only in variable 2.
    let mut l0 = Lmi::new(DMatrix::identity(2, 2));
    l0.add(0, &DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 1.0, 0.0]));
    l0.add(2, &DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, -1.0]));
    let mut l1 = Lmi::new(DMatrix::identity(2, 2) * 2.0);
    l1.add(1, &DMatrix::from_row_slice(2, 2, &[1.0, 0.5, 0.5, 0.0]));
    l1.add(2, &DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 1.0, 1.0]));
    let mut p = Problem {
        n_vars: 3,
        cost: vec![1.0, -1.0, 0.5],
        lmis: vec![l0, l1],
        groups: vec![0..1, 1..2],
    };
    let x = [0.1, -0.2, 0.05];
    let (g, h) = derivatives(&p, &x, 2.0).unwrap();
    let arrow = newton_step(&p, h.clone(), &g).unwrap();
    p.groups.clear();
    let dense = newton_step(&p, h, &g).unwrap();
    assert!((arrow - dense).norm() < 1e-12);
}

#[test]
fn symmetric_variables_are_indexed_once_each() {
    let n = 4;
    let mut seen = vec![false; n * (n + 1) / 2];
    for r in 0..n {
        for c in r..n {
            let i = sym_index(0, n, r, c);
            assert!(!seen[i]);
            seen[i] = true;
            assert_eq!(i, sym_index(0, n, c, r));
        }
    }
    assert!(seen.iter().all(|s| *s));
}
