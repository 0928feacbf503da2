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

use serde::{Deserialize, Serialize};

use super::math;
use super::trajectory::TrajectorySampler;
use super::{Vec2, Vec3};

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
}

impl MetricsAccumulator {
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
    }

    /// The metrics so far.
    pub fn finish(&self) -> Metrics {
        let n = self.x.n;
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
            samples: n,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::trajectory::{Trajectory, Waypoint};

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
        assert_eq!(m.samples, 4);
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
