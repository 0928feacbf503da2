//! Tracking metrics: the paper's STD and MAD (eq 35) and more.
//!
//! For a signal y_i (i = 1..N samples of the whole run) with reference y_d,i:
//!
//! ```text
//! STD = sqrt( Σ (y_i − ȳ)² / N )      spread of the signal itself about its mean   (eq 35)
//! MAD = Σ |y_i − y_d,i| / N            mean absolute tracking error                (eq 35)
//! ```
//!
//! Eq 35's STD is the spread of the *output* (hence the paper's STD_x ≈ 20 m on a 60 m wide
//! comb), not of the error; we compute exactly that. Yaw is in degrees; its STD uses the
//! continuous (unwrapped) heading, its error is wrapped to ±180°. Also reported: RMSE and
//! maximum absolute error per axis, the cross-track error (distance to the path polyline,
//! mean and max), and the control effort Σ_k ‖Δτ̄(k)‖₂ of the normalised input τ̄ = τ ⊘ τ_max.
//!
//! What a reviewer of the *inputs* and the *estimator* asks, beside the tracking:
//! * `saturated_fraction` [u, v, r]: the share of samples with the command at its limit;
//! * `input_reversals_per_min` [u, v, r]: how often a command swings from below −5 % to above
//!   +5 % of its limit or back (a thrust limit cycle shows as tens per minute, a braking
//!   manoeuvre as one or two per corner);
//! * with `recording.true_pjm`, after the first [`PJM_SETTLE_S`] s: `pjm_rel_error`, the
//!   median of ‖Φ̂ − Φ‖_F / ‖Φ‖_F against the plant's one-sample Jacobian Φ, and
//!   `pjm_within_factor2` [u, v, r], the share of samples whose φ̂_ii lies within a factor 2
//!   of φ_ii.

use serde::{Deserialize, Serialize};

use super::math;
use super::trajectory::TrajectorySampler;
use super::{Mat3, Vec2, Vec3};

/// Seconds at the start of a run that the PJM metrics leave out (the estimator's start-up).
pub const PJM_SETTLE_S: f64 = 30.0;
/// Hysteresis of [`Metrics::input_reversals_per_min`], as a share of each actuator limit.
pub const REVERSAL_BAND: f64 = 0.05;

/// Metrics of one signal (x, y or yaw).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct AxisMetrics {
    /// Eq 35 STD of the signal (m, or ° for yaw).
    pub std: f64,
    /// Eq 35 MAD: mean absolute error (m or °).
    pub mad: f64,
    /// Root mean square error (m or °).
    pub rmse: f64,
    /// Largest absolute error (m or °).
    pub max_abs: f64,
}

/// Metrics of one controller's run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// x position.
    pub x: AxisMetrics,
    /// y position.
    pub y: AxisMetrics,
    /// Heading in degrees.
    pub yaw: AxisMetrics,
    /// Mean distance to the path, m.
    pub cross_track_mean: f64,
    /// Largest distance to the path, m.
    pub cross_track_max: f64,
    /// Σ‖Δτ̄‖₂ of the normalised input (dimensionless).
    pub control_effort: f64,
    /// Share of samples (0–1) with [F_u, F_v, M_r] at their limits.
    #[serde(default)]
    pub saturated_fraction: [f64; 3],
    /// Sign swings of [F_u, F_v, M_r] across ±5 % of their limits, per minute of run.
    #[serde(default)]
    pub input_reversals_per_min: [f64; 3],
    /// Median over the samples after [`PJM_SETTLE_S`] of ‖Φ̂ − Φ‖_F / ‖Φ‖_F against the
    /// plant's true one-sample Jacobian; `null` unless `recording.true_pjm` is on.
    #[serde(default)]
    pub pjm_rel_error: Option<f64>,
    /// Share (0–1) of the samples after [`PJM_SETTLE_S`] with φ̂_ii within a factor 2 of the
    /// true φ_ii, for i = u, v, r; `null` unless `recording.true_pjm` is on.
    #[serde(default)]
    pub pjm_within_factor2: Option<[f64; 3]>,
    /// Number of samples N.
    pub samples: usize,
}

#[derive(Clone, Copy, Debug, Default)]
struct AxisAccumulator {
    n: usize,
    mean: f64,
    m2: f64,
    abs_sum: f64,
    sq_sum: f64,
    max_abs: f64,
}

impl AxisAccumulator {
    fn push(&mut self, value: f64, error: f64) {
        // Welford's update: numerically stable single-pass variance.
        self.n += 1;
        let delta = value - self.mean;
        self.mean += delta / self.n as f64;
        self.m2 += delta * (value - self.mean);
        let a = error.abs();
        self.abs_sum += a;
        self.sq_sum += error * error;
        if a > self.max_abs {
            self.max_abs = a;
        }
    }

    fn finish(&self) -> AxisMetrics {
        if self.n == 0 {
            return AxisMetrics::default();
        }
        let n = self.n as f64;
        AxisMetrics {
            std: math::sqrt((self.m2 / n).max(0.0)),
            mad: self.abs_sum / n,
            rmse: math::sqrt(self.sq_sum / n),
            max_abs: self.max_abs,
        }
    }
}

/// Streaming computation of [`Metrics`], one sample at a time (no storage).
#[derive(Clone, Debug, Default)]
pub struct MetricsAccumulator {
    x: AxisAccumulator,
    y: AxisAccumulator,
    yaw: AxisAccumulator,
    cross_sum: f64,
    cross_max: f64,
    effort: f64,
    last_tau: Option<Vec3>,
    saturated: [usize; 3],
    /// Side of the reversal band each input was last on (−1, 0 = not yet left it, +1).
    side: [i8; 3],
    reversals: [usize; 3],
    sample_time: f64,
    pjm_errors: Vec<f64>,
    pjm_within: [usize; 3],
}

impl MetricsAccumulator {
    /// An accumulator for samples `sample_time` seconds apart; with `true_pjm`, room for the
    /// PJM errors of `samples` samples is reserved now (no allocation while running).
    pub fn new(sample_time: f64, true_pjm: bool, samples: usize) -> Self {
        Self {
            sample_time,
            pjm_errors: Vec::with_capacity(if true_pjm { samples } else { 0 }),
            ..Self::default()
        }
    }

    /// Adds the estimator's Φ̂ and the plant's true Φ (normalised units) at time `t` (s).
    pub fn push_pjm(&mut self, t: f64, phi_hat: &Mat3, phi_true: &Mat3) {
        if t < PJM_SETTLE_S {
            return;
        }
        let norm = phi_true.norm();
        let err = if norm > 0.0 {
            (phi_hat - phi_true).norm() / norm
        } else {
            f64::INFINITY
        };
        self.pjm_errors.push(err);
        for i in 0..3 {
            let q = phi_hat[(i, i)] / phi_true[(i, i)];
            if (0.5..=2.0).contains(&q) {
                self.pjm_within[i] += 1;
            }
        }
    }

    /// Adds one sample: true pose `eta` (m, m, rad), reference position `p_d` (m) and
    /// heading `psi_d` (rad), normalised input `tau_n`, and the path for the cross-track error.
    pub fn push(
        &mut self,
        eta: &Vec3,
        p_d: &Vec2,
        psi_d: f64,
        tau_n: &Vec3,
        path: &TrajectorySampler,
    ) {
        self.x.push(eta.x, eta.x - p_d.x);
        self.y.push(eta.y, eta.y - p_d.y);
        let yaw_err = math::to_deg(math::wrap_pi(eta.z - psi_d));
        self.yaw.push(math::to_deg(eta.z), yaw_err);
        let cross = path.distance_to_path(&Vec2::new(eta.x, eta.y));
        self.cross_sum += cross;
        if cross > self.cross_max {
            self.cross_max = cross;
        }
        if let Some(prev) = self.last_tau {
            self.effort += (tau_n - prev).norm();
        }
        self.last_tau = Some(*tau_n);
        for i in 0..3 {
            let v = tau_n[i];
            if v.abs() >= 1.0 - 1e-9 {
                self.saturated[i] += 1;
            }
            let side = if v > REVERSAL_BAND {
                1
            } else if v < -REVERSAL_BAND {
                -1
            } else {
                0
            };
            if side != 0 {
                if self.side[i] == -side {
                    self.reversals[i] += 1;
                }
                self.side[i] = side;
            }
        }
    }

    /// The metrics so far.
    pub fn finish(&self) -> Metrics {
        let n = self.x.n;
        let share = |c: usize, of: usize| if of > 0 { c as f64 / of as f64 } else { 0.0 };
        let minutes = n as f64 * self.sample_time / 60.0;
        let per_min = |c: usize| {
            if minutes > 0.0 {
                c as f64 / minutes
            } else {
                0.0
            }
        };
        let (pjm_rel_error, pjm_within_factor2) = if !self.pjm_errors.is_empty() {
            let mut e = self.pjm_errors.clone();
            e.sort_by(f64::total_cmp);
            let k = e.len();
            let median = if k % 2 == 1 {
                e[k / 2]
            } else {
                0.5 * (e[k / 2 - 1] + e[k / 2])
            };
            (Some(median), Some(self.pjm_within.map(|c| share(c, k))))
        } else {
            (None, None)
        };
        Metrics {
            x: self.x.finish(),
            y: self.y.finish(),
            yaw: self.yaw.finish(),
            cross_track_mean: if n > 0 {
                self.cross_sum / n as f64
            } else {
                0.0
            },
            cross_track_max: self.cross_max,
            control_effort: self.effort,
            saturated_fraction: self.saturated.map(|c| share(c, n)),
            input_reversals_per_min: self.reversals.map(per_min),
            pjm_rel_error,
            pjm_within_factor2,
            samples: n,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trajectory::{Trajectory, Waypoint};

    #[test]
    fn matches_a_hand_computed_case() {
        let path = Trajectory {
            waypoints: vec![Waypoint::new(0.0, 0.0, 0.0), Waypoint::new(10.0, 10.0, 0.0)],
        }
        .sampler();
        let mut acc = MetricsAccumulator::default();
        // x = 1, 2, 3, 6 against references 1, 1, 1, 1; y = 1 (0 on the path), yaw 10° vs 0°.
        let tau = [
            Vec3::zeros(),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::zeros(),
        ];
        for (i, x) in [1.0, 2.0, 3.0, 6.0].into_iter().enumerate() {
            acc.push(
                &Vec3::new(x, 1.0, math::to_rad(10.0)),
                &Vec2::new(1.0, 0.0),
                0.0,
                &tau[i],
                &path,
            );
        }
        let m = acc.finish();
        // mean x = 3; deviations −2, −1, 0, 3 → variance 14/4 → STD = √3.5.
        assert!((m.x.std - 3.5f64.sqrt()).abs() < 1e-12);
        // errors 0, 1, 2, 5 → MAD 2, RMSE √(30/4), max 5.
        assert!((m.x.mad - 2.0).abs() < 1e-12);
        assert!((m.x.rmse - 7.5f64.sqrt()).abs() < 1e-12);
        assert_eq!(m.x.max_abs, 5.0);
        assert!(m.y.std.abs() < 1e-12 && (m.y.mad - 1.0).abs() < 1e-12);
        assert!((m.yaw.mad - 10.0).abs() < 1e-9 && m.yaw.std.abs() < 1e-9);
        assert!((m.cross_track_mean - 1.0).abs() < 1e-12);
        // ‖Δτ‖: 1, 1, √2.
        assert!((m.control_effort - (2.0 + 2f64.sqrt())).abs() < 1e-12);
        // F_u at its limit in 2 of 4 samples, F_v in 1; no PJM without the truth.
        assert_eq!(m.saturated_fraction, [0.5, 0.25, 0.0]);
        assert_eq!(m.pjm_rel_error, None);
        assert_eq!(m.samples, 4);
    }

    #[test]
    fn reversals_count_swings_across_the_band_and_pjm_errors_their_median() {
        let path = Trajectory::comb().sampler();
        let mut acc = MetricsAccumulator::new(0.5, true, 8);
        // F_u: +, inside the band, −, +, + → 2 reversals over 6 samples = 3 s.
        for v in [0.5, 0.01, -0.5, 0.3, 0.3, 0.02] {
            acc.push(
                &Vec3::zeros(),
                &Vec2::zeros(),
                0.0,
                &Vec3::new(v, 0.0, 0.0),
                &path,
            );
        }
        let truth = Mat3::identity() * 0.1;
        acc.push_pjm(1.0, &(truth * 9.0), &truth); // before the settling time: ignored
        acc.push_pjm(40.0, &(truth * 1.5), &truth); // rel. error 0.5, within 2×
        acc.push_pjm(41.0, &(truth * 3.0), &truth); // 2.0, outside
        acc.push_pjm(42.0, &truth, &truth); // 0
        let m = acc.finish();
        assert!((m.input_reversals_per_min[0] - 2.0 / 0.05).abs() < 1e-9);
        assert_eq!(m.input_reversals_per_min[1], 0.0);
        assert!((m.pjm_rel_error.unwrap() - 0.5).abs() < 1e-12);
        let w = m.pjm_within_factor2.unwrap();
        assert!((w[0] - 2.0 / 3.0).abs() < 1e-12 && w == [w[0]; 3]);
    }

    #[test]
    fn yaw_error_is_wrapped() {
        let path = Trajectory::comb().sampler();
        let mut acc = MetricsAccumulator::default();
        acc.push(
            &Vec3::new(0.0, 0.0, math::to_rad(350.0)),
            &Vec2::zeros(),
            math::to_rad(-5.0),
            &Vec3::zeros(),
            &path,
        );
        assert!((acc.finish().yaw.mad - 5.0).abs() < 1e-9);
    }
}
