//! The run configuration: everything a simulation needs, as one JSON document.
//!
//! Top-level keys: `schema_version`, `name`, `trajectory`, `current`, `delay`,
//! `controllers`, `guidance`, `observer`, `plant`, `sensors`, `simulation`, `recording`. Missing keys take
//! their defaults (the paper's Table 2 where it gives a value); unknown keys are rejected.
//! [`crate::valid::ValidConfig`] is a config whose every value was checked; the check names
//! the field, the value and the allowed range of each problem.

use serde::{Deserialize, Serialize};

use super::control::ControllersConfig;
use super::current::CurrentConfig;
use super::delay::DelayConfig;
use super::error::ConfigError;
use super::guidance::GuidanceConfig;
use super::observer::ObserverConfig;
use super::trajectory::{Preset, Trajectory};
use super::Vec3;

/// The schema version this build reads and writes.
pub const SCHEMA_VERSION: u32 = 1;
/// Most samples one run may have (duration / sample time), bounding the work of any config.
pub const MAX_SAMPLES: usize = 200_000;
/// Largest config text accepted, in bytes.
pub const MAX_CONFIG_BYTES: usize = 1 << 20;

pub use super::control::ControllerKind;
pub use sections::{PlantConfig, RecordingConfig, SensorConfig, SimulationConfig};

mod sections;

/// Why a document did not deserialise: the path of the field (serde_path_to_error's) and the
/// message.
struct ParseFailure {
    path: String,
    message: String,
}

/// Deserialises a config document, with the path of a misplaced value ("controllers.lambda:
/// invalid type: string …"), which serde_json alone reports only as a line and column.
fn parse_document(text: &str) -> Result<Config, ParseFailure> {
    let mut de = serde_json::Deserializer::from_str(text);
    let cfg: Config = serde_path_to_error::deserialize(&mut de).map_err(|e| ParseFailure {
        path: e.path().to_string(),
        message: e.into_inner().to_string(),
    })?;
    de.end().map_err(|e| ParseFailure {
        path: String::new(),
        message: e.to_string(),
    })?;
    Ok(cfg)
}

/// The text of a config that still has `simulation.true_pjm` (before the `recording`
/// section existed) with the value moved to `recording.true_pjm`; `None` if there is nothing
/// to move.
fn migrate_true_pjm(text: &str) -> Option<String> {
    let mut v: serde_json::Value = serde_json::from_str(text).ok()?;
    let old = v
        .get_mut("simulation")?
        .as_object_mut()?
        .remove("true_pjm")?;
    let root = v.as_object_mut()?;
    let recording = root
        .entry("recording")
        .or_insert_with(|| serde_json::json!({}))
        .as_object_mut()?;
    // A file with both keys keeps the new one.
    recording.entry("true_pjm").or_insert(old);
    Some(v.to_string())
}

/// A complete run configuration. Defaults are scenario 1 of the paper. The unit, valid range,
/// default and source of every number in it are in one place, the parameter table
/// ([`crate::params`], `auvlab params`); the field docs say what each value means.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    /// Must be [`SCHEMA_VERSION`].
    pub schema_version: u32,
    /// A label for the run.
    pub name: String,
    /// Reference trajectory.
    pub trajectory: Trajectory,
    /// Ocean current.
    pub current: CurrentConfig,
    /// Measurement and actuation delay.
    pub delay: DelayConfig,
    /// Controller parameters, shared by MFAC, MFAPC and FMFAPC.
    pub controllers: ControllersConfig,
    /// Guidance law, shared by all controllers.
    pub guidance: GuidanceConfig,
    /// The fuzzy state observer of FMFAPC.
    pub observer: ObserverConfig,
    /// The true plant.
    pub plant: PlantConfig,
    /// Measurement faults.
    pub sensors: SensorConfig,
    /// Sample time, duration and seed.
    pub simulation: SimulationConfig,
    /// What is recorded beside the simulation (view options, not physics).
    pub recording: RecordingConfig,
}

impl Default for Config {
    fn default() -> Self {
        Self::preset(Preset::Comb)
    }
}

impl Config {
    /// The configuration of one of the paper's scenarios (§4.2, Table 2): comb with a 0.2 m/s
    /// current along y, or hexagon with 0.2 m/s along both x and y; d = 1.2 s.
    pub fn preset(p: Preset) -> Self {
        let (name, current) = match p {
            Preset::Comb => (
                "Scenario 1 – comb",
                CurrentConfig {
                    speed: 0.2,
                    direction_deg: 90.0,
                    variation: None,
                },
            ),
            Preset::Hexagon => (
                "Scenario 2 – hexagon",
                CurrentConfig {
                    speed: 0.2 * std::f64::consts::SQRT_2,
                    direction_deg: 45.0,
                    variation: None,
                },
            ),
        };
        Self {
            schema_version: SCHEMA_VERSION,
            name: name.to_string(),
            trajectory: Trajectory::preset(p),
            current,
            delay: DelayConfig::default(),
            controllers: ControllersConfig::default(),
            guidance: GuidanceConfig::default(),
            observer: ObserverConfig::default(),
            plant: PlantConfig::default(),
            sensors: SensorConfig::default(),
            simulation: SimulationConfig::default(),
            recording: RecordingConfig::default(),
        }
    }

    /// Whether `self` and `other` simulate the same thing: equal but for the label and the
    /// recording options.
    pub fn same_physics(&self, other: &Config) -> bool {
        let mut other = other.clone();
        other.name.clone_from(&self.name);
        other.recording.clone_from(&self.recording);
        *self == other
    }

    /// Parses a JSON config (at most [`MAX_CONFIG_BYTES`]): syntax, types, unknown fields and
    /// the schema version, not the values' ranges ([`crate::valid::ValidConfig::from_json`]
    /// parses and checks).
    pub fn parse_json(text: &str) -> Result<Self, ConfigError> {
        if text.len() > MAX_CONFIG_BYTES {
            return Err(ConfigError::Parse(format!(
                "{} bytes is more than the {MAX_CONFIG_BYTES} a config may have",
                text.len()
            )));
        }
        // Read the version first so that an old file gets a version message, not a field error.
        #[derive(Deserialize)]
        struct VersionOnly {
            schema_version: Option<u32>,
        }
        if let Ok(VersionOnly {
            schema_version: Some(v),
        }) = serde_json::from_str::<VersionOnly>(text)
        {
            if v != SCHEMA_VERSION {
                return Err(ConfigError::Version {
                    found: v,
                    supported: SCHEMA_VERSION,
                });
            }
        }
        let cfg = match parse_document(text) {
            // Only an old file pays for the migration's second parse.
            Err(f) if f.path == "simulation.true_pjm" && f.message.starts_with("unknown field") => {
                match migrate_true_pjm(text) {
                    Some(migrated) => parse_document(&migrated),
                    None => Err(f),
                }
            }
            parsed => parsed,
        }
        .map_err(|ParseFailure { path, message }| {
            // "?" and "." are serde_path_to_error's names for "no field" (the document).
            ConfigError::Parse(if matches!(path.as_str(), "." | "?" | "") {
                message
            } else {
                format!("{path}: {message}")
            })
        })?;
        Ok(cfg)
    }

    /// Pretty JSON of this config.
    pub fn to_json(&self) -> String {
        // Plain data with string keys: serde_json cannot fail on it (NaN would become `null`,
        // which a checked config never holds), so a failure is a bug.
        serde_json::to_string_pretty(self).expect("a config serialises to JSON")
    }

    /// Run length in s.
    pub fn duration(&self) -> f64 {
        self.simulation
            .duration
            .unwrap_or_else(|| self.trajectory.end_time())
    }

    /// Number of control samples after the initial one: round(duration / T_s).
    pub fn steps(&self) -> usize {
        let n = (self.duration() / self.simulation.sample_time).round();
        if n.is_finite() && n > 0.0 {
            n as usize
        } else {
            0
        }
    }

    /// Measurement delay in whole samples, as the observer assumes it: round(d / T_s).
    pub fn delay_samples(&self) -> usize {
        (self.delay.seconds / self.simulation.sample_time)
            .round()
            .max(0.0) as usize
    }

    /// What a valid config does that its user may not expect, one sentence each (the
    /// command line prints them; the dashboard shows them beside the setting).
    pub fn warnings(&self) -> Vec<String> {
        let mut w = Vec::new();
        let ts = self.simulation.sample_time;
        let n = self.delay_samples();
        let assumed = n as f64 * ts;
        if (assumed - self.delay.seconds).abs() > 1e-9 {
            w.push(format!(
                "delay.seconds = {} s is not a whole number of {ts} s samples: the plant interpolates the measurement, the observer assumes {n} samples ({assumed:.3} s)",
                self.delay.seconds
            ));
        }
        if let Some(d) = self.observer.assumed_delay_s {
            if self.observer_delay_samples() != n {
                w.push(format!(
                    "observer.assumed_delay_s = {d} s: the observer compensates {} samples, the measurement is {} s late",
                    self.observer_delay_samples(),
                    self.delay.seconds
                ));
            }
        }
        let n_in = self.input_delay_samples() as f64 * ts;
        if (n_in - self.delay.input_seconds).abs() > 1e-9 {
            w.push(format!(
                "delay.input_seconds = {} s is rounded to {n_in:.3} s (whole samples)",
                self.delay.input_seconds
            ));
        }
        w
    }

    /// The measurement delay the observer compensates, in whole samples: round(d̂ / T_s),
    /// d̂ = `observer.assumed_delay_s` or, by default, the true delay.
    pub fn observer_delay_samples(&self) -> usize {
        match self.observer.assumed_delay_s {
            Some(d) => (d / self.simulation.sample_time).round().max(0.0) as usize,
            None => self.delay_samples(),
        }
    }

    /// Input delay in whole samples: round(d_in / T_s).
    pub fn input_delay_samples(&self) -> usize {
        (self.delay.input_seconds / self.simulation.sample_time)
            .round()
            .max(0.0) as usize
    }

    /// Input scale τ_s (N, N, N·m).
    pub fn tau_scale(&self) -> Vec3 {
        Vec3::from(
            self.controllers
                .normalisation
                .tau_scale
                .unwrap_or(self.plant.vehicle.tau_max),
        )
    }

    /// Output scale ν_s (m/s, m/s, rad/s).
    pub fn nu_scale(&self) -> Vec3 {
        let n = &self.controllers.normalisation;
        match n.nu_scale {
            Some(s) => Vec3::from(s),
            None => {
                let per_sample = self.simulation.sample_time / n.nominal_pjm;
                self.tau_scale()
                    .component_div(&self.plant.vehicle.mass_diag())
                    * per_sample
            }
        }
    }
}

#[cfg(test)]
mod tests;
