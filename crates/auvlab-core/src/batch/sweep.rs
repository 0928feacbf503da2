//! Two-parameter sensitivity sweeps: the axes, the metrics a cell can show, the grid.

use serde::{Deserialize, Serialize};

use crate::config::Config;
use crate::error::{ConfigError, FieldError};
use crate::metrics::Metrics;
use crate::params::{self, ParamSpec};

use super::{run_metrics, RunMetrics, MAX_RUNS};

/// A parameter a sweep can vary.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SweepParam {
    /// λ (eqs 21–23, 34).
    Lambda,
    /// μ (eq 17).
    Mu,
    /// ζ (eq 17).
    Zeta,
    /// Measurement delay d in s.
    Delay,
    /// Current speed in m/s.
    CurrentSpeed,
    /// Current direction in degrees.
    CurrentDirection,
    /// Prediction horizon N.
    HorizonN,
    /// Control horizon N_u.
    HorizonNu,
    /// Observer model mismatch.
    ObserverMismatch,
    /// Plant damping scale (uncertainty).
    DampingScale,
    /// Guidance position gain K_p in 1/s.
    PositionGain,
}

/// Each sweepable parameter once: its command-line key, its config path (the key of its
/// entry in the parameter table, which has its symbol, unit, range and setter) and the range
/// a new sweep starts from.
const SWEEP_TABLE: [(SweepParam, &str, &str, (f64, f64)); 11] = [
    (
        SweepParam::Lambda,
        "lambda",
        "controllers.lambda",
        (0.1, 3.0),
    ),
    (SweepParam::Mu, "mu", "controllers.mu", (0.1, 5.0)),
    (SweepParam::Zeta, "zeta", "controllers.zeta", (0.2, 2.0)),
    (SweepParam::Delay, "delay", "delay.seconds", (0.0, 2.0)),
    (
        SweepParam::CurrentSpeed,
        "current_speed",
        "current.speed",
        (0.0, 0.4),
    ),
    (
        SweepParam::CurrentDirection,
        "current_direction",
        "current.direction_deg",
        (0.0, 360.0),
    ),
    (
        SweepParam::HorizonN,
        "horizon_n",
        "controllers.horizon_n",
        (3.0, 20.0),
    ),
    (
        SweepParam::HorizonNu,
        "horizon_nu",
        "controllers.horizon_nu",
        (1.0, 5.0),
    ),
    (
        SweepParam::ObserverMismatch,
        "observer_mismatch",
        "observer.model_mismatch",
        (-0.4, 0.8),
    ),
    (
        SweepParam::DampingScale,
        "damping_scale",
        "plant.damping_scale",
        (0.6, 1.6),
    ),
    (
        SweepParam::PositionGain,
        "position_gain",
        "guidance.position_gain",
        (0.03, 0.3),
    ),
];

impl SweepParam {
    /// Every sweepable parameter, in the order of its table.
    pub const ALL: [SweepParam; SWEEP_TABLE.len()] = {
        let mut all = [SweepParam::Lambda; SWEEP_TABLE.len()];
        let mut i = 0;
        while i < all.len() {
            all[i] = SWEEP_TABLE[i].0;
            i += 1;
        }
        all
    };

    fn row(self) -> &'static (SweepParam, &'static str, &'static str, (f64, f64)) {
        // Every variant has its row (the table test checks it); the enum and the table are
        // written side by side.
        SWEEP_TABLE
            .iter()
            .find(|r| r.0 == self)
            .expect("every SweepParam has a row in SWEEP_TABLE")
    }

    /// Name for labels and the command line.
    pub fn key(self) -> &'static str {
        self.row().1
    }

    /// The parameter with this [`SweepParam::key`] or config path (`lambda` or
    /// `controllers.lambda`).
    pub fn from_key(key: &str) -> Option<Self> {
        SWEEP_TABLE
            .iter()
            .find(|r| r.1 == key || r.2 == key)
            .map(|r| r.0)
    }

    /// Its config path, the key of its entry in the parameter table.
    pub fn path(self) -> &'static str {
        self.row().2
    }

    /// Its entry in the parameter table (symbol, unit, valid range, setter).
    pub fn spec(self) -> &'static ParamSpec {
        params::spec(self.path())
    }

    /// Label with unit, from the parameter table: "λ", "d (s)".
    pub fn label(self) -> String {
        self.spec().symbol_with_unit()
    }

    /// A sensible default range (from, to).
    pub fn default_range(self) -> (f64, f64) {
        self.row().3
    }

    /// Whether the parameter takes whole numbers.
    pub fn integer(self) -> bool {
        self.spec().integer
    }

    /// Sets the parameter in `cfg` (through the table's setter, which keeps N_u ≤ N).
    pub fn apply(self, cfg: &mut Config, v: f64) {
        self.spec().set(cfg, v);
    }
}

/// One axis of a sweep: `steps` evenly spaced values from `from` to `to`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    /// Which parameter.
    pub param: SweepParam,
    /// First value.
    pub from: f64,
    /// Last value.
    pub to: f64,
    /// Number of values (≥ 1).
    pub steps: usize,
}

impl Axis {
    /// Value number `i` (rounded for integer parameters).
    pub fn value(&self, i: usize) -> f64 {
        let v = if self.steps <= 1 {
            self.from
        } else {
            self.from + (self.to - self.from) * i as f64 / (self.steps - 1) as f64
        };
        if self.param.integer() {
            v.round()
        } else {
            v
        }
    }
}

/// A metric to map.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SweepMetric {
    /// MAD of x (m).
    MadX,
    /// MAD of y (m).
    MadY,
    /// MAD of yaw (°).
    MadYaw,
    /// RMSE of the position, √(RMSE_x² + RMSE_y²) (m).
    RmsePosition,
    /// Mean cross-track error (m).
    CrossTrack,
    /// Control effort Σ‖Δτ̄‖.
    Effort,
}

impl SweepMetric {
    /// Every metric.
    pub const ALL: [SweepMetric; 6] = [
        SweepMetric::MadX,
        SweepMetric::MadY,
        SweepMetric::MadYaw,
        SweepMetric::RmsePosition,
        SweepMetric::CrossTrack,
        SweepMetric::Effort,
    ];

    /// Its unit: m, ° or – (the normalised effort).
    pub fn unit(self) -> &'static str {
        match self {
            SweepMetric::MadYaw => "°",
            SweepMetric::Effort => "– (normalised)",
            _ => "m",
        }
    }

    /// Name for labels and the command line.
    pub fn key(self) -> &'static str {
        match self {
            SweepMetric::MadX => "mad_x",
            SweepMetric::MadY => "mad_y",
            SweepMetric::MadYaw => "mad_yaw_deg",
            SweepMetric::RmsePosition => "rmse_position",
            SweepMetric::CrossTrack => "cross_track_mean",
            SweepMetric::Effort => "control_effort",
        }
    }

    /// The metric with this [`SweepMetric::key`].
    pub fn from_key(key: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.key() == key)
    }

    /// Its value in `m`.
    pub fn of(self, m: &Metrics) -> f64 {
        match self {
            SweepMetric::MadX => m.x.mad,
            SweepMetric::MadY => m.y.mad,
            SweepMetric::MadYaw => m.yaw.mad,
            SweepMetric::RmsePosition => (m.x.rmse * m.x.rmse + m.y.rmse * m.y.rmse).sqrt(),
            SweepMetric::CrossTrack => m.cross_track_mean,
            SweepMetric::Effort => m.control_effort,
        }
    }
}

/// A two-parameter sweep.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepSpec {
    /// Varied along x.
    pub x: Axis,
    /// Varied along y.
    pub y: Axis,
}

impl SweepSpec {
    /// Number of runs (x steps × y steps; saturates instead of overflowing, so that an
    /// absurd grid is refused by [`SweepSpec::validate`]).
    pub fn runs(&self) -> usize {
        self.x.steps.saturating_mul(self.y.steps)
    }

    /// Checks the axes and that the corner configs are valid.
    pub fn validate(&self, base: &Config) -> Result<(), ConfigError> {
        let mut e = Vec::new();
        for (name, a) in [("x", &self.x), ("y", &self.y)] {
            if a.steps == 0 || !a.from.is_finite() || !a.to.is_finite() {
                e.push(FieldError::new(
                    format!("sweep.{name}"),
                    format!("{} steps from {} to {}", a.steps, a.from, a.to),
                    "at least 1 step between finite values",
                ));
            }
        }
        if self.x.param == self.y.param {
            e.push(FieldError::new(
                "sweep.y",
                self.y.param.key(),
                "a different parameter from x",
            ));
        }
        if self.runs() > MAX_RUNS {
            e.push(FieldError::new(
                "sweep",
                self.runs(),
                format!("at most {MAX_RUNS} runs"),
            ));
        }
        if !e.is_empty() {
            return Err(ConfigError::Invalid(e));
        }
        for i in [0, self.runs() - 1] {
            self.config(base, i).validate()?;
        }
        Ok(())
    }

    /// (x index, y index) of run `i`.
    pub fn cell(&self, i: usize) -> (usize, usize) {
        (i % self.x.steps, i / self.x.steps)
    }

    /// The config of run `i`.
    pub fn config(&self, base: &Config, i: usize) -> Config {
        let (ix, iy) = self.cell(i);
        let mut c = base.clone();
        self.x.param.apply(&mut c, self.x.value(ix));
        self.y.param.apply(&mut c, self.y.value(iy));
        c
    }

    /// Runs number `i`.
    pub fn run(&self, base: &Config, i: usize) -> Result<RunMetrics, ConfigError> {
        run_metrics(self.config(base, i))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A new variant must be added to this match, and so reminded of its table row, which
    /// `row()` needs.
    #[test]
    fn every_variant_has_one_table_row() {
        for p in SweepParam::ALL {
            match p {
                SweepParam::Lambda
                | SweepParam::Mu
                | SweepParam::Zeta
                | SweepParam::Delay
                | SweepParam::CurrentSpeed
                | SweepParam::CurrentDirection
                | SweepParam::HorizonN
                | SweepParam::HorizonNu
                | SweepParam::ObserverMismatch
                | SweepParam::DampingScale
                | SweepParam::PositionGain => {}
            }
            assert_eq!(SWEEP_TABLE.iter().filter(|r| r.0 == p).count(), 1, "{p:?}");
            assert_eq!(SweepParam::from_key(p.key()), Some(p));
        }
        assert_eq!(SweepParam::ALL.len(), 11);
    }
}
