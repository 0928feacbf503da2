//! A config whose every value was checked: [`ValidConfig`]. The runner, the batch studies
//! and the stability checks take one, so that a config is checked once, where it enters
//! (a file, the dashboard, a URL, a generated study), and never again.
//!
//! Its own module above [`crate::config`] (the data) and [`crate::params`] (the table of
//! ranges the check reads), which then need not know each other's callers.

use std::ops::Deref;

use crate::config::{Config, MAX_SAMPLES, SCHEMA_VERSION};
use crate::error::{ConfigError, FieldError};
use crate::params;

/// A [`Config`] that passed [`ValidConfig::check`]; read it through `Deref`. The only ways
/// to make one check the config, so holding one is the proof.
#[derive(Clone, Debug, PartialEq)]
pub struct ValidConfig(Config);

impl ValidConfig {
    /// Checks `cfg` and keeps it.
    pub fn new(cfg: Config) -> Result<Self, ConfigError> {
        Self::check(&cfg)?;
        Ok(Self(cfg))
    }

    /// Parses ([`Config::parse_json`]) and checks a JSON config.
    pub fn from_json(text: &str) -> Result<Self, ConfigError> {
        Self::new(Config::parse_json(text)?)
    }

    /// The config.
    pub fn config(&self) -> &Config {
        &self.0
    }

    /// The same config with the recording of the plant's true Jacobian (`recording.true_pjm`)
    /// on or off. A recording option changes no value the check reads, so the result needs
    /// no second check (the dashboard runs without the truth first: issue 30).
    pub fn with_true_pjm(&self, on: bool) -> Self {
        let mut cfg = self.0.clone();
        cfg.recording.true_pjm = on;
        Self(cfg)
    }

    /// The config, to edit (and check again).
    pub fn into_inner(self) -> Config {
        self.0
    }

    /// Checks every value of `cfg`; on failure lists every problem found. The one place a
    /// config is checked; [`ValidConfig::new`] keeps the proof.
    pub fn check(cfg: &Config) -> Result<(), ConfigError> {
        let mut e = Vec::new();
        if cfg.schema_version != SCHEMA_VERSION {
            return Err(ConfigError::Version {
                found: cfg.schema_version,
                supported: SCHEMA_VERSION,
            });
        }
        if cfg.name.len() > 200 {
            e.push(FieldError::new(
                "name",
                format!("{} characters", cfg.name.len()),
                "at most 200 characters",
            ));
        }
        cfg.trajectory.validate(&mut e);

        // Every number against its entry in the parameter table (range, dependencies).
        params::validate(cfg, &mut e);
        cfg.controllers.validate_scripts(&mut e);

        let v = &cfg.plant.vehicle;
        if v.x_u + v.x_uu >= 0.0 || v.y_v + v.y_vv >= 0.0 || v.n_r + v.n_rr >= 0.0 {
            e.push(FieldError::new(
                "plant.vehicle",
                "no damping on some axis",
                "linear or quadratic damping (< 0) on every axis",
            ));
        }
        let sim = &cfg.simulation;
        if sim.duration.is_none()
            && cfg.trajectory.waypoints.len() >= 2
            && cfg.trajectory.end_time() <= 0.0
        {
            e.push(FieldError::new(
                "simulation.duration",
                "null",
                "a duration > 0 (the last waypoint is at 0 s)",
            ));
        }
        if e.is_empty() {
            let samples = cfg.duration() / sim.sample_time;
            if samples > MAX_SAMPLES as f64 {
                e.push(FieldError::new(
                    "simulation.duration",
                    cfg.duration(),
                    format!(
                        "at most {MAX_SAMPLES} samples (duration / sample_time); here {samples:.0}"
                    ),
                ));
            }
        }
        if e.is_empty() {
            Ok(())
        } else {
            Err(ConfigError::Invalid(e))
        }
    }
}

impl Deref for ValidConfig {
    type Target = Config;

    fn deref(&self) -> &Config {
        &self.0
    }
}

impl TryFrom<Config> for ValidConfig {
    type Error = ConfigError;

    fn try_from(cfg: Config) -> Result<Self, ConfigError> {
        Self::new(cfg)
    }
}

impl From<ValidConfig> for Config {
    fn from(v: ValidConfig) -> Config {
        v.0
    }
}

/// The check for code that keeps a plain, editable [`Config`] (the dashboard's state, a test
/// that changes one value): the same check, without the proof.
impl Config {
    /// As [`ValidConfig::check`].
    pub fn validate(&self) -> Result<(), ConfigError> {
        ValidConfig::check(self)
    }

    /// As [`ValidConfig::from_json`], giving back the config to edit.
    pub fn from_json(text: &str) -> Result<Self, ConfigError> {
        ValidConfig::from_json(text).map(ValidConfig::into_inner)
    }
}
