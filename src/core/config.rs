//! The run configuration: everything a simulation needs, as one JSON document.
//!
//! Top-level keys: `schema_version`, `name`, `trajectory`, `current`, `delay`,
//! `controllers`, `guidance`, `observer`, `plant`, `sensors`, `simulation`. Missing keys take
//! their defaults (the paper's Table 2 where it gives a value); unknown keys are rejected.
//! [`Config::validate`] checks every value and names the field, the value and the allowed
//! range of each problem.

use serde::{Deserialize, Serialize};

use super::control::ControllerParams;
use super::current::CurrentConfig;
use super::delay::DelayConfig;
use super::error::{ConfigError, FieldError};
use super::guidance::GuidanceConfig;
use super::observer::ObserverConfig;
use super::plant::VehicleParams;
use super::trajectory::{Preset, Trajectory};
use super::Vec3;

/// The schema version this build reads and writes.
pub const SCHEMA_VERSION: u32 = 1;
/// Most samples one run may have (duration / sample time), bounding the work of any config.
pub const MAX_SAMPLES: usize = 200_000;
/// Largest config text accepted, in bytes.
pub const MAX_CONFIG_BYTES: usize = 1 << 20;

pub use super::control::ControllerKind;

/// The true plant (config key `plant`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlantConfig {
    /// The vehicle's nominal parameters. Default T-SEA I ([`VehicleParams::t_sea_i`]).
    pub vehicle: VehicleParams,
    /// Plant uncertainty: the true plant's added-mass coefficients are the nominal ones × this
    /// factor, in [0.1, 5]. Default 1.
    pub added_mass_scale: f64,
    /// Plant uncertainty: the true plant's damping coefficients are the nominal ones × this
    /// factor, in [0.1, 5]. Default 1.
    pub damping_scale: f64,
}

impl Default for PlantConfig {
    fn default() -> Self {
        Self {
            vehicle: VehicleParams::t_sea_i(),
            added_mass_scale: 1.0,
            damping_scale: 1.0,
        }
    }
}

impl PlantConfig {
    /// Parameters of the true plant (nominal × uncertainty).
    pub fn true_vehicle(&self) -> VehicleParams {
        self.vehicle
            .scaled(self.added_mass_scale, self.damping_scale)
    }
}

/// Measurement faults (config key `sensors`; the paper's Remark 4). All off by default.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorConfig {
    /// Standard deviation of white measurement noise on [x, y, ψ, u, v, r] in
    /// m, m, deg, m/s, m/s, deg/s (≥ 0). Default all 0.
    pub noise_std: [f64; 6],
    /// Probability in [0, 1) that a sample is lost; the controller then sees the last
    /// received value again. Default 0.
    pub dropout_probability: f64,
    /// Quantisation step of [x, y, ψ, u, v, r] in the units of `noise_std` (≥ 0, 0 = none).
    /// Default all 0.
    pub quantisation: [f64; 6],
}

impl SensorConfig {
    /// Whether any fault is switched on.
    pub fn any(&self) -> bool {
        self.noise_std.iter().any(|v| *v > 0.0)
            || self.dropout_probability > 0.0
            || self.quantisation.iter().any(|v| *v > 0.0)
    }
}

/// Time settings (config key `simulation`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimulationConfig {
    /// Controller sample time T_s in s, in [0.01, 1]. Default 0.1 (the plant is integrated with
    /// RK4 substeps inside each sample, see [`crate::core::plant`]).
    pub sample_time: f64,
    /// Run length in s (> 0); `null` = the time of the last waypoint. Default `null`.
    pub duration: Option<f64>,
    /// Seed of every random process (current variation, delay jitter, sensor faults).
    /// Default 1.
    pub seed: u64,
    /// Also record the plant's true one-sample Jacobian ∂ν(k+1)/∂τ(k) in the controllers'
    /// normalised units, beside Φ̂ (costs three extra plant steps per sample). Default false.
    pub true_pjm: bool,
}

impl Default for SimulationConfig {
    fn default() -> Self {
        Self {
            sample_time: 0.1,
            duration: None,
            seed: 1,
            true_pjm: false,
        }
    }
}

/// A complete run configuration. Defaults are scenario 1 of the paper.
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
    pub controllers: ControllerParams,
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
            controllers: ControllerParams::default(),
            guidance: GuidanceConfig::default(),
            observer: ObserverConfig::default(),
            plant: PlantConfig::default(),
            sensors: SensorConfig::default(),
            simulation: SimulationConfig::default(),
        }
    }

    /// Parses and validates a JSON config (at most [`MAX_CONFIG_BYTES`]).
    pub fn from_json(text: &str) -> Result<Self, ConfigError> {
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
        // The path of a misplaced value is part of the message ("controllers.lambda: invalid
        // type: string …"), which serde_json alone reports only as a line and column.
        let mut de = serde_json::Deserializer::from_str(text);
        let cfg: Config = serde_path_to_error::deserialize(&mut de).map_err(|e| {
            let path = e.path().to_string();
            let inner = e.into_inner();
            // "?" and "." are serde_path_to_error's names for "no field" (the document).
            ConfigError::Parse(if matches!(path.as_str(), "." | "?" | "") {
                inner.to_string()
            } else {
                format!("{path}: {inner}")
            })
        })?;
        de.end().map_err(|e| ConfigError::Parse(e.to_string()))?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// Pretty JSON of this config.
    pub fn to_json(&self) -> String {
        // Serialising plain data with finite numbers cannot fail; NaN would become `null`.
        serde_json::to_string_pretty(self).unwrap_or_default()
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

    /// Checks every value; on failure lists every problem found.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let mut e = Vec::new();
        if self.schema_version != SCHEMA_VERSION {
            return Err(ConfigError::Version {
                found: self.schema_version,
                supported: SCHEMA_VERSION,
            });
        }
        if self.name.len() > 200 {
            e.push(FieldError::new(
                "name",
                format!("{} characters", self.name.len()),
                "at most 200 characters",
            ));
        }
        self.trajectory.validate(&mut e);

        // Every number against its entry in the parameter table (range, dependencies).
        super::params::validate(self, &mut e);

        let v = &self.plant.vehicle;
        if v.x_u + v.x_uu >= 0.0 || v.y_v + v.y_vv >= 0.0 || v.n_r + v.n_rr >= 0.0 {
            e.push(FieldError::new(
                "plant.vehicle",
                "no damping on some axis",
                "linear or quadratic damping (< 0) on every axis",
            ));
        }
        let sim = &self.simulation;
        if sim.duration.is_none()
            && self.trajectory.waypoints.len() >= 2
            && self.trajectory.end_time() <= 0.0
        {
            e.push(FieldError::new(
                "simulation.duration",
                "null",
                "a duration > 0 (the last waypoint is at 0 s)",
            ));
        }
        if e.is_empty() {
            let samples = self.duration() / sim.sample_time;
            if samples > MAX_SAMPLES as f64 {
                e.push(FieldError::new(
                    "simulation.duration",
                    self.duration(),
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_delay_between_samples_is_warned_about_and_a_whole_one_is_not() {
        let mut cfg = Config::default();
        assert!(cfg.warnings().is_empty(), "{:?}", cfg.warnings());
        cfg.delay.seconds = 1.25;
        let w = cfg.warnings();
        assert!(w.len() == 1 && w[0].contains("assumes 13 samples"), "{w:?}");
    }

    #[test]
    fn presets_validate_and_round_trip_through_json() {
        for p in [Preset::Comb, Preset::Hexagon] {
            let c = Config::preset(p);
            c.validate().unwrap();
            let back = Config::from_json(&c.to_json()).unwrap();
            assert_eq!(back, c);
        }
    }

    #[test]
    fn defaults_are_table_2() {
        let c = Config::default();
        let p = &c.controllers;
        assert_eq!((p.mu, p.zeta, p.rho, p.lambda), (1.0, 0.8, 1.0, 0.56));
        assert_eq!(c.delay.seconds, 1.2);
        assert_eq!(c.current.speed, 0.2);
    }

    #[test]
    fn a_partial_file_takes_defaults_and_unknown_fields_are_rejected() {
        let c = Config::from_json(r#"{"delay": {"seconds": 0.5}}"#).unwrap();
        assert_eq!(c.delay.seconds, 0.5);
        assert_eq!(c.trajectory, Trajectory::comb());
        let err = Config::from_json(r#"{"delay": {"secnds": 0.5}}"#)
            .unwrap_err()
            .to_string();
        assert!(err.contains("secnds"), "{err}");
        let err = Config::from_json(r#"{"colour": 1}"#)
            .unwrap_err()
            .to_string();
        assert!(err.contains("colour"), "{err}");
    }

    #[test]
    fn wrong_version_and_broken_text_are_reported() {
        let err = Config::from_json(r#"{"schema_version": 7}"#)
            .unwrap_err()
            .to_string();
        assert!(err.contains("schema_version 7"), "{err}");
        assert!(Config::from_json("{")
            .unwrap_err()
            .to_string()
            .contains("not valid"));
        let huge = " ".repeat(MAX_CONFIG_BYTES + 1);
        assert!(Config::from_json(&huge)
            .unwrap_err()
            .to_string()
            .contains("bytes"));
    }

    /// Each invalid field is rejected with a message naming it, its value and the range.
    #[test]
    fn every_out_of_range_field_is_named() {
        type Edit = fn(&mut Config);
        let cases: Vec<(&str, Edit)> = vec![
            ("controllers.zeta", |c| c.controllers.zeta = 2.5),
            ("controllers.zeta", |c| c.controllers.zeta = 0.0),
            ("controllers.mu", |c| c.controllers.mu = -1.0),
            ("controllers.lambda", |c| c.controllers.lambda = f64::NAN),
            ("controllers.rho", |c| c.controllers.rho = 1.5),
            ("controllers.delta", |c| c.controllers.delta = 0.0),
            ("controllers.horizon_nu", |c| c.controllers.horizon_nu = 0),
            ("controllers.horizon_n", |c| {
                c.controllers.horizon_nu = 4;
                c.controllers.horizon_n = 3
            }),
            ("controllers.ar_order", |c| c.controllers.ar_order = 9),
            ("controllers.reset.alpha", |c| {
                c.controllers.reset.alpha = 0.5
            }),
            ("controllers.phi_init[1][1]", |c| {
                c.controllers.phi_init[1][1] = 0.01
            }),
            ("controllers.phi_init[0][2]", |c| {
                c.controllers.phi_init[0][2] = 0.9
            }),
            ("current.speed", |c| c.current.speed = -0.1),
            ("delay.seconds", |c| c.delay.seconds = f64::INFINITY),
            ("delay.jitter_period_s", |c| c.delay.jitter_period_s = 0.0),
            ("guidance.position_gain", |c| c.guidance.position_gain = 0.0),
            ("guidance.max_sway_change", |c| {
                c.guidance.max_sway_change = -0.01
            }),
            ("guidance.surge_authority", |c| {
                c.guidance.surge_authority = 0.0
            }),
            ("controllers.normalisation.nominal_pjm", |c| {
                c.controllers.normalisation.nominal_pjm = -1.0
            }),
            ("guidance.drift_time_constant_s", |c| {
                c.guidance.drift_time_constant_s = -1.0
            }),
            ("observer.pole", |c| c.observer.pole = 1.0),
            ("observer.assumed_delay_s", |c| {
                c.observer.assumed_delay_s = Some(-0.5)
            }),
            ("observer.model_mismatch", |c| {
                c.observer.model_mismatch = -1.0
            }),
            ("plant.damping_scale", |c| c.plant.damping_scale = 0.0),
            ("plant.vehicle.mass", |c| c.plant.vehicle.mass = 0.0),
            ("plant.vehicle.y_vv", |c| c.plant.vehicle.y_vv = 5.0),
            ("plant.vehicle.tau_max[2]", |c| {
                c.plant.vehicle.tau_max[2] = 0.0
            }),
            ("sensors.dropout_probability", |c| {
                c.sensors.dropout_probability = 1.0
            }),
            ("sensors.noise_std[3]", |c| c.sensors.noise_std[3] = -1.0),
            ("simulation.sample_time", |c| c.simulation.sample_time = 0.0),
            ("simulation.duration", |c| {
                c.simulation.duration = Some(-3.0)
            }),
            ("simulation.duration", |c| {
                c.simulation.sample_time = 0.01;
                c.simulation.duration = Some(7000.0)
            }),
            ("trajectory.waypoints", |c| {
                c.trajectory.waypoints.truncate(1)
            }),
        ];
        for (field, edit) in cases {
            let mut c = Config::default();
            edit(&mut c);
            let msg = match c.validate() {
                Err(e) => e.to_string(),
                Ok(()) => panic!("{field}: accepted"),
            };
            assert!(msg.contains(field), "{field}: {msg}");
            assert!(msg.contains("must be"), "{field}: {msg}");
        }
    }
}
