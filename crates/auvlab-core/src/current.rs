//! Ocean current: constant, or varying as a first-order Gauss–Markov process.
//!
//! The paper sets a 0.2 m/s current "parallel to the y axis" in scenario 1 and "parallel to
//! the x axis and y axis as 0.2 m/s" in scenario 2. We read the latter as 0.2 m/s along
//! each axis, i.e. 0.2·√2 ≈ 0.283 m/s towards 45°.

use serde::{Deserialize, Serialize};

use super::math;
use super::plant::CurrentSample;
use super::rng::Rng;
use super::Vec2;

/// Current settings (config key `current`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CurrentConfig {
    /// Mean speed in m/s (≥ 0). Default (see the parameter table; paper §4.2).
    pub speed: f64,
    /// Direction the current flows towards, in degrees, measured like the heading ψ: from the
    /// inertial x axis towards the y axis. Default (see the parameter table; along +y, scenario 1).
    pub direction_deg: f64,
    /// Optional slow random variation of speed and direction; `null` for a constant current.
    pub variation: Option<CurrentVariation>,
}

impl Default for CurrentConfig {
    fn default() -> Self {
        Self {
            speed: 0.2,
            direction_deg: 90.0,
            variation: None,
        }
    }
}

/// First-order Gauss–Markov variation of the current around its mean.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CurrentVariation {
    /// Stationary standard deviation of the speed in m/s (≥ 0).
    pub speed_std: f64,
    /// Stationary standard deviation of the direction in degrees (≥ 0).
    pub direction_std_deg: f64,
    /// Correlation time of both processes in s (> 0).
    pub time_constant_s: f64,
}

impl Default for CurrentVariation {
    fn default() -> Self {
        Self {
            speed_std: 0.05,
            direction_std_deg: 15.0,
            time_constant_s: 60.0,
        }
    }
}

/// The current's evolution over a run, sample by sample.
#[derive(Clone, Debug)]
pub struct CurrentProcess {
    mean_speed: f64,
    mean_direction: f64,
    speed: f64,
    direction: f64,
    variation: Option<(f64, f64, f64)>,
    rng: Rng,
    velocity: Vec2,
}

impl CurrentProcess {
    /// The process for `cfg`, with its own random stream from `seed`; starts at the mean.
    pub fn new(cfg: &CurrentConfig, seed: u64) -> Self {
        let dir = math::to_rad(cfg.direction_deg);
        let variation = cfg.variation.as_ref().map(|v| {
            (
                v.speed_std,
                math::to_rad(v.direction_std_deg),
                v.time_constant_s,
            )
        });
        Self {
            mean_speed: cfg.speed,
            mean_direction: dir,
            speed: cfg.speed,
            direction: dir,
            variation,
            rng: Rng::stream(seed, 1),
            velocity: polar(cfg.speed, dir),
        }
    }

    /// Current velocity (inertial, m/s) now.
    pub fn velocity(&self) -> Vec2 {
        self.velocity
    }

    /// Advances the process by `dt` seconds and returns the sample for the interval just
    /// covered: velocity at its start and a constant rate that reaches the new value at its end.
    pub fn advance(&mut self, dt: f64) -> CurrentSample {
        let start = self.velocity;
        if let Some((s_std, d_std, tc)) = self.variation {
            // Exact discretisation of dx = −(x − x̄)/T dt + σ√(2/T) dW.
            let a = math::exp(-dt / tc);
            let b = math::sqrt((1.0 - a * a).max(0.0));
            self.speed = self.mean_speed
                + a * (self.speed - self.mean_speed)
                + s_std * b * self.rng.normal();
            self.direction = self.mean_direction
                + a * (self.direction - self.mean_direction)
                + d_std * b * self.rng.normal();
            // A negative speed would flip the direction; clamp instead.
            self.speed = self.speed.max(0.0);
            self.velocity = polar(self.speed, self.direction);
        }
        CurrentSample {
            velocity: start,
            rate: (self.velocity - start) / dt,
        }
    }
}

fn polar(speed: f64, dir: f64) -> Vec2 {
    let (s, c) = math::sin_cos(dir);
    Vec2::new(speed * c, speed * s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_current_points_where_configured() {
        let mut p = CurrentProcess::new(&CurrentConfig::default(), 1);
        let s = p.advance(0.1);
        assert!((s.velocity - Vec2::new(0.0, 0.2)).norm() < 1e-12);
        assert_eq!(s.rate, Vec2::zeros());
    }

    #[test]
    fn gauss_markov_is_seeded_and_has_the_configured_spread() {
        let cfg = CurrentConfig {
            speed: 0.3,
            direction_deg: 0.0,
            variation: Some(CurrentVariation {
                speed_std: 0.05,
                direction_std_deg: 10.0,
                time_constant_s: 5.0,
            }),
        };
        let mut a = CurrentProcess::new(&cfg, 3);
        let mut b = CurrentProcess::new(&cfg, 3);
        let n = 200_000;
        let (mut s1, mut s2) = (0.0, 0.0);
        for _ in 0..n {
            let sa = a.advance(0.1);
            assert_eq!(sa.velocity, b.advance(0.1).velocity);
            s1 += a.speed;
            s2 += a.speed * a.speed;
        }
        let mean = s1 / n as f64;
        let std = (s2 / n as f64 - mean * mean).sqrt();
        assert!((mean - 0.3).abs() < 0.01, "mean {mean}");
        assert!((std - 0.05).abs() < 0.01, "std {std}");
    }
}
