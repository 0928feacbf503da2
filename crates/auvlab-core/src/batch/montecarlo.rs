//! Monte Carlo studies and seeded neighbourhoods of a config.

use serde::{Deserialize, Serialize};

use crate::config::Config;
use crate::error::{ConfigError, FieldError};
use crate::rng::Rng;

use super::{run_metrics, RunMetrics, MAX_RUNS};

/// A Monte Carlo study: runs with a random current (uniform speed and direction in the given
/// ranges) and a random delay jitter, each seeded from `seed` and its index.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MonteCarloSpec {
    /// Number of runs.
    pub runs: usize,
    /// Current speed range in m/s.
    pub current_speed: (f64, f64),
    /// Current direction range in degrees.
    pub current_direction_deg: (f64, f64),
    /// Delay jitter band ± in s applied in every run (0 = none).
    pub delay_jitter: f64,
    /// Base seed.
    pub seed: u64,
}

impl Default for MonteCarloSpec {
    fn default() -> Self {
        Self {
            runs: 100,
            current_speed: (0.0, 0.3),
            current_direction_deg: (0.0, 360.0),
            delay_jitter: 0.2,
            seed: 1,
        }
    }
}

impl MonteCarloSpec {
    /// Largest current speed a study may draw, m/s (the upper end of `current_speed`). The
    /// delay jitter's range is that of `delay.jitter_seconds` in the parameter table.
    pub const MAX_CURRENT_SPEED_MPS: f64 = 3.0;

    /// The config of run `i`.
    pub fn config(&self, base: &Config, i: usize) -> Config {
        let mut rng = Rng::stream(self.seed, 1000 + i as u64);
        let mut c = base.clone();
        c.current.speed = rng.uniform_in(self.current_speed.0, self.current_speed.1);
        c.current.direction_deg =
            rng.uniform_in(self.current_direction_deg.0, self.current_direction_deg.1);
        c.delay.jitter_seconds = self.delay_jitter;
        c.simulation.seed = self.seed.wrapping_mul(1_000_003).wrapping_add(i as u64);
        c
    }

    /// Checks the ranges and a sample config.
    pub fn validate(&self, base: &Config) -> Result<(), ConfigError> {
        let mut e = Vec::new();
        if self.runs == 0 || self.runs > MAX_RUNS {
            e.push(FieldError::new(
                "montecarlo.runs",
                self.runs,
                format!("between 1 and {MAX_RUNS}"),
            ));
        }
        let (a, b) = self.current_speed;
        let max = Self::MAX_CURRENT_SPEED_MPS;
        if !(a.is_finite() && b.is_finite() && 0.0 <= a && a <= b && b <= max) {
            e.push(FieldError::new(
                "montecarlo.current_speed",
                format!("{a}..{b}"),
                format!("0 ≤ from ≤ to ≤ {max} m/s"),
            ));
        }
        if !e.is_empty() {
            return Err(ConfigError::Invalid(e));
        }
        self.config(base, 0).validate()
    }

    /// Runs number `i`.
    pub fn run(&self, base: &Config, i: usize) -> Result<RunMetrics, ConfigError> {
        run_metrics(self.config(base, i))
    }
}

/// A seeded neighbourhood of a config, for claims that survive small changes: run `i` has
/// λ, the guidance's position and heading gains each × U(1 − r, 1 + r) (r = 10 %), the current
/// direction ± U(15°) and its speed × U(0.75, 1.25), and its own seed (for whatever the config
/// draws at random). Run 0 is the base config itself.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Neighbourhood {
    /// Number of runs, base included.
    pub runs: usize,
    /// Base seed.
    pub seed: u64,
}

impl Neighbourhood {
    /// Relative half-width of the λ and guidance-gain ranges.
    pub const GAIN_BAND: f64 = 0.1;
    /// Half-width of the current-direction range, degrees.
    pub const DIRECTION_BAND_DEG: f64 = 15.0;
    /// Relative half-width of the current-speed range.
    pub const SPEED_BAND: f64 = 0.25;

    /// The config of run `i`.
    pub fn config(&self, base: &Config, i: usize) -> Config {
        let mut c = base.clone();
        if i == 0 {
            return c;
        }
        let mut rng = Rng::stream(self.seed, 2000 + i as u64);
        let g = Self::GAIN_BAND;
        c.controllers.lambda *= rng.uniform_in(1.0 - g, 1.0 + g);
        c.guidance.position_gain *= rng.uniform_in(1.0 - g, 1.0 + g);
        c.guidance.heading_gain *= rng.uniform_in(1.0 - g, 1.0 + g);
        let d = Self::DIRECTION_BAND_DEG;
        c.current.direction_deg += rng.uniform_in(-d, d);
        let s = Self::SPEED_BAND;
        c.current.speed *= rng.uniform_in(1.0 - s, 1.0 + s);
        c.simulation.seed = self.seed.wrapping_mul(1_000_003).wrapping_add(i as u64);
        c
    }

    /// Runs number `i`.
    pub fn run(&self, base: &Config, i: usize) -> Result<RunMetrics, ConfigError> {
        run_metrics(self.config(base, i))
    }
}
