//! Batches of runs: two-parameter sensitivity sweeps, Monte Carlo studies and the family of
//! generated scenarios.
//!
//! Both are lists of independent runs (metrics only), so the caller decides how to execute
//! them: the dashboard a few per frame (with progress and cancel), the command line on all
//! cores. Each run's config is a pure function of the base config, the spec and its index, so
//! results do not depend on the order or the thread that computed them.

use serde::{Deserialize, Serialize};

use super::config::{Config, ControllerKind};
use super::control::CONTROLLER_COUNT;
use super::error::ConfigError;
use super::metrics::Metrics;
use super::sim::{Recording, RunResult, Simulation};
use super::valid::ValidConfig;

pub mod family;
mod montecarlo;
mod stats;
mod sweep;

pub use family::{Family, Study as FamilyStudy};
pub use montecarlo::{MonteCarloSpec, Neighbourhood};
pub use stats::{Interval, Spread};
pub use sweep::{Axis, SweepMetric, SweepParam, SweepSpec};

/// Most runs one batch may have.
pub const MAX_RUNS: usize = 100_000;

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

/// The metrics of one run of `cfg` (no time series), checked here, once: a batch makes each
/// run's config itself.
fn run_metrics(cfg: Config) -> Result<RunMetrics, ConfigError> {
    let cfg = ValidConfig::new(cfg)?;
    Ok(RunMetrics::of(
        &Simulation::start(&cfg, Recording::MetricsOnly).run(),
    ))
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

    /// Configs and metrics cross to the browser's batch workers as JSON text: what is read
    /// back must be the same numbers, bit for bit (serde_json's `float_roundtrip`; without it
    /// numbers of 17 significant digits may come back one ULP off).
    #[test]
    fn configs_and_metrics_survive_json_exactly() {
        use rand_core::RngCore as _;
        let base = short();
        let mut rng = rand_pcg::Pcg64::new(0xa0_1a_b5, 0x16);
        for _ in 0..2000 {
            let mut c = base.clone();
            // Any double in λ's range, down to the last bit.
            let unit = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
            c.controllers.lambda = 0.01 + 2.99 * unit;
            c.current.speed = unit * 0.3;
            let back = Config::from_json(&c.to_json()).unwrap();
            assert_eq!(
                back.controllers.lambda.to_bits(),
                c.controllers.lambda.to_bits()
            );
            assert_eq!(back, c);
        }
        let spec = MonteCarloSpec::default();
        let r = spec.run(&base, 1).unwrap();
        let back: RunMetrics = serde_json::from_str(&serde_json::to_string(&r).unwrap()).unwrap();
        assert_eq!(back, r);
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
