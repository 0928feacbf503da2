//! Batches of runs: two-parameter sensitivity sweeps and Monte Carlo studies.
//!
//! Both are lists of independent runs (metrics only), so the caller decides how to execute
//! them: the dashboard a few per frame (with progress and cancel), the command line on all
//! cores. Each run's config is a pure function of the base config, the spec and its index, so
//! results do not depend on the order or the thread that computed them.

use serde::{Deserialize, Serialize};

use super::config::{Config, ControllerKind};
use super::control::CONTROLLER_COUNT;
use super::error::{ConfigError, FieldError};
use super::metrics::Metrics;
use super::params::{self, ParamSpec};
use super::rng::Rng;
use super::sim::{RunResult, Simulation};

/// Most runs one batch may have.
pub const MAX_RUNS: usize = 100_000;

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

impl SweepParam {
    /// Every sweepable parameter.
    pub const ALL: [SweepParam; 11] = [
        SweepParam::Lambda,
        SweepParam::Mu,
        SweepParam::Zeta,
        SweepParam::Delay,
        SweepParam::CurrentSpeed,
        SweepParam::CurrentDirection,
        SweepParam::HorizonN,
        SweepParam::HorizonNu,
        SweepParam::ObserverMismatch,
        SweepParam::DampingScale,
        SweepParam::PositionGain,
    ];

    /// Name for labels and the command line.
    pub fn key(self) -> &'static str {
        match self {
            SweepParam::Lambda => "lambda",
            SweepParam::Mu => "mu",
            SweepParam::Zeta => "zeta",
            SweepParam::Delay => "delay",
            SweepParam::CurrentSpeed => "current_speed",
            SweepParam::CurrentDirection => "current_direction",
            SweepParam::HorizonN => "horizon_n",
            SweepParam::HorizonNu => "horizon_nu",
            SweepParam::ObserverMismatch => "observer_mismatch",
            SweepParam::DampingScale => "damping_scale",
            SweepParam::PositionGain => "position_gain",
        }
    }

    /// The parameter with this [`SweepParam::key`] or config path (`lambda` or
    /// `controllers.lambda`).
    pub fn from_key(key: &str) -> Option<Self> {
        Self::ALL
            .into_iter()
            .find(|p| p.key() == key || p.path() == key)
    }

    /// Its config path, the key of its entry in the parameter table.
    pub fn path(self) -> &'static str {
        match self {
            SweepParam::Lambda => "controllers.lambda",
            SweepParam::Mu => "controllers.mu",
            SweepParam::Zeta => "controllers.zeta",
            SweepParam::Delay => "delay.seconds",
            SweepParam::CurrentSpeed => "current.speed",
            SweepParam::CurrentDirection => "current.direction_deg",
            SweepParam::HorizonN => "controllers.horizon_n",
            SweepParam::HorizonNu => "controllers.horizon_nu",
            SweepParam::ObserverMismatch => "observer.model_mismatch",
            SweepParam::DampingScale => "plant.damping_scale",
            SweepParam::PositionGain => "guidance.position_gain",
        }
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
        match self {
            SweepParam::Lambda => (0.1, 3.0),
            SweepParam::Mu => (0.1, 5.0),
            SweepParam::Zeta => (0.2, 2.0),
            SweepParam::Delay => (0.0, 2.0),
            SweepParam::CurrentSpeed => (0.0, 0.4),
            SweepParam::CurrentDirection => (0.0, 360.0),
            SweepParam::HorizonN => (3.0, 20.0),
            SweepParam::HorizonNu => (1.0, 5.0),
            SweepParam::ObserverMismatch => (-0.4, 0.8),
            SweepParam::DampingScale => (0.6, 1.6),
            SweepParam::PositionGain => (0.03, 0.3),
        }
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

/// The outcome of one run of a batch: metrics per controller (`None` if it diverged or was
/// off; the config's `controllers.enabled` tells which).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunMetrics {
    /// In table order ([`ControllerKind::ALL`]).
    pub metrics: [Option<Metrics>; CONTROLLER_COUNT],
}

impl RunMetrics {
    /// The metrics of a finished run.
    pub fn of(r: &RunResult) -> Self {
        Self {
            metrics: ControllerKind::ALL.map(|k| {
                r.lane(k)
                    .filter(|l| l.diverged.is_none())
                    .map(|l| l.metrics)
            }),
        }
    }
}

fn run_metrics(cfg: &Config) -> Result<RunMetrics, ConfigError> {
    Ok(RunMetrics::of(
        &Simulation::with_recording(cfg, false)?.run(),
    ))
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
        run_metrics(&self.config(base, i))
    }
}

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
        if !(a.is_finite() && b.is_finite() && 0.0 <= a && a <= b && b <= 3.0) {
            e.push(FieldError::new(
                "montecarlo.current_speed",
                format!("{a}..{b}"),
                "0 ≤ from ≤ to ≤ 3 m/s",
            ));
        }
        if !e.is_empty() {
            return Err(ConfigError::Invalid(e));
        }
        self.config(base, 0).validate()
    }

    /// Runs number `i`.
    pub fn run(&self, base: &Config, i: usize) -> Result<RunMetrics, ConfigError> {
        run_metrics(&self.config(base, i))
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
        run_metrics(&self.config(base, i))
    }
}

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn intervals_match_a_hand_computed_case_and_neighbourhoods_stay_in_their_bands() {
        // 1, 2, 3, 4: mean 2.5, s = √(5/3), t(3) = 3.182.
        let i = Interval::of(&[1.0, 2.0, 3.0, 4.0, f64::NAN]).unwrap();
        assert!((i.mean - 2.5).abs() < 1e-12 && (i.std - (5.0f64 / 3.0).sqrt()).abs() < 1e-12);
        assert!((i.ci95 - 3.182 * i.std / 2.0).abs() < 1e-12 && i.n == 4);
        let one = Interval::of(&[1.5, f64::NAN]).unwrap();
        assert_eq!((one.mean, one.std, one.n), (1.5, 0.0, 1));
        assert!(one.ci95.is_infinite());
        assert!(Interval::of(&[f64::NAN]).is_none());
        let base = Config::default();
        let nb = Neighbourhood { runs: 20, seed: 5 };
        assert_eq!(nb.config(&base, 0), base);
        for k in 1..20 {
            let c = nb.config(&base, k);
            let rel = |a: f64, b: f64| (a / b - 1.0).abs();
            assert!(rel(c.controllers.lambda, base.controllers.lambda) <= 0.1);
            assert!(rel(c.guidance.heading_gain, base.guidance.heading_gain) <= 0.1);
            assert!((c.current.direction_deg - base.current.direction_deg).abs() <= 15.0);
            assert!(rel(c.current.speed, base.current.speed) <= 0.25);
            assert!(c.validate().is_ok());
            assert_eq!(c, nb.config(&base, k), "deterministic");
        }
    }

    fn short() -> Config {
        let mut c = Config::default();
        c.simulation.duration = Some(20.0);
        c
    }

    #[test]
    fn sweep_cells_cover_the_grid_and_apply_both_parameters() {
        let spec = SweepSpec {
            x: Axis {
                param: SweepParam::Lambda,
                from: 0.2,
                to: 1.0,
                steps: 3,
            },
            y: Axis {
                param: SweepParam::HorizonN,
                from: 3.0,
                to: 12.0,
                steps: 2,
            },
        };
        let base = short();
        spec.validate(&base).unwrap();
        assert_eq!(spec.runs(), 6);
        let c = spec.config(&base, 5);
        assert_eq!((c.controllers.lambda, c.controllers.horizon_n), (1.0, 12));
        assert_eq!(spec.cell(4), (1, 1));
        let r = spec.run(&base, 0).unwrap();
        for k in ControllerKind::ALL {
            let on = base.controllers.enabled.includes(k);
            assert_eq!(r.metrics[k.index()].is_some(), on, "{k}");
        }
        let mut same = spec.clone();
        same.y.param = SweepParam::Lambda;
        assert!(same.validate(&base).is_err());
    }

    /// Regression: 2³² × 2³² steps overflowed the run count to 0, which passed the limit.
    #[test]
    fn a_grid_too_large_to_count_is_refused() {
        let axis = |param| Axis {
            param,
            from: 0.1,
            to: 2.0,
            steps: 1 << 32,
        };
        let spec = SweepSpec {
            x: axis(SweepParam::Lambda),
            y: axis(SweepParam::Mu),
        };
        let err = spec.validate(&short()).unwrap_err().to_string();
        assert!(err.contains("at most"), "{err}");
    }

    #[test]
    fn monte_carlo_runs_are_reproducible_and_different() {
        let spec = MonteCarloSpec::default();
        let base = short();
        spec.validate(&base).unwrap();
        let (a, b) = (spec.config(&base, 3), spec.config(&base, 3));
        assert_eq!(a, b);
        assert_ne!(spec.config(&base, 4).current.speed, a.current.speed);
        assert_eq!(spec.run(&base, 3).unwrap(), spec.run(&base, 3).unwrap());
    }

    #[test]
    fn spread_of_a_known_sample() {
        let s = Spread::of(&[4.0, 1.0, 3.0, 2.0, f64::NAN, 5.0]).unwrap();
        assert_eq!(
            (s.min, s.q1, s.median, s.q3, s.max, s.n),
            (1.0, 2.0, 3.0, 4.0, 5.0, 5)
        );
        assert!((s.mean - 3.0).abs() < 1e-12 && (s.std - 2f64.sqrt()).abs() < 1e-12);
        assert!(Spread::of(&[f64::NAN]).is_none());
    }
}
