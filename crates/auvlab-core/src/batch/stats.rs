//! Statistics of a sample of runs: confidence intervals and spreads.

use serde::{Deserialize, Serialize};

/// Mean, standard deviation (sample, n − 1) and the half-width of a 95 % confidence interval
/// of the mean (Student's t) of a sample.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Interval {
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation.
    pub std: f64,
    /// Half-width of the 95 % confidence interval of the mean: t₀.₉₇₅,ₙ₋₁ · std / √n; ∞
    /// for a single value (no interval; `null` in JSON).
    pub ci95: f64,
    /// Number of values.
    pub n: usize,
}

impl Interval {
    /// The interval of the finite `values`; `None` without any. One value is its own mean,
    /// with std 0 and no interval (ci95 = ∞).
    pub fn of(values: &[f64]) -> Option<Self> {
        let v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
        match v.len() {
            0 => return None,
            1 => {
                return Some(Self {
                    mean: v[0],
                    std: 0.0,
                    ci95: f64::INFINITY,
                    n: 1,
                })
            }
            _ => {}
        }
        let n = v.len() as f64;
        let mean = v.iter().sum::<f64>() / n;
        let std = (v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1.0)).sqrt();
        Some(Self {
            mean,
            std,
            ci95: student_t975(v.len() - 1) * std / n.sqrt(),
            n: v.len(),
        })
    }
}

/// The 97.5 % quantile of Student's t with `dof` degrees of freedom (table to 30, then the
/// normal 1.96 with the first correction term).
fn student_t975(dof: usize) -> f64 {
    const T: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
        2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
        2.052, 2.048, 2.045, 2.042,
    ];
    match dof {
        0 => f64::INFINITY,
        1..=30 => T[dof - 1],
        _ => 1.96 + 2.4 / dof as f64,
    }
}

/// Five-number summary plus mean and standard deviation of a sample.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Spread {
    /// Smallest value.
    pub min: f64,
    /// First quartile.
    pub q1: f64,
    /// Median.
    pub median: f64,
    /// Third quartile.
    pub q3: f64,
    /// Largest value.
    pub max: f64,
    /// Mean.
    pub mean: f64,
    /// Standard deviation (population).
    pub std: f64,
    /// Number of values.
    pub n: usize,
}

impl Spread {
    /// The summary of `values` (non-finite ones ignored); `None` if there are none.
    pub fn of(values: &[f64]) -> Option<Self> {
        let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let q = |p: f64| {
            let pos = p * (v.len() - 1) as f64;
            let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
            v[lo] + (v[hi] - v[lo]) * (pos - lo as f64)
        };
        let n = v.len() as f64;
        let mean = v.iter().sum::<f64>() / n;
        let var = v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n;
        Some(Self {
            min: v[0],
            q1: q(0.25),
            median: q(0.5),
            q3: q(0.75),
            max: v[v.len() - 1],
            mean,
            std: var.sqrt(),
            n: v.len(),
        })
    }
}
