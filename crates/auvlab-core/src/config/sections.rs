//! The sections of a config that have no module of their own: the true plant, sensor
//! faults, time settings and recording options.

use serde::{Deserialize, Serialize};

use crate::plant::VehicleConfig;

/// The true plant (config key `plant`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlantConfig {
    /// The vehicle's nominal parameters. Default T-SEA I ([`VehicleConfig::t_sea_i`]).
    pub vehicle: VehicleConfig,
    /// Plant uncertainty: the true plant's added-mass coefficients are the nominal ones × this
    /// factor, in [0.1, 5].
    pub added_mass_scale: f64,
    /// Plant uncertainty: the true plant's damping coefficients are the nominal ones × this
    /// factor, in [0.1, 5].
    pub damping_scale: f64,
}

impl Default for PlantConfig {
    fn default() -> Self {
        Self {
            vehicle: VehicleConfig::t_sea_i(),
            added_mass_scale: 1.0,
            damping_scale: 1.0,
        }
    }
}

impl PlantConfig {
    /// Parameters of the true plant (nominal × uncertainty).
    pub fn true_vehicle(&self) -> VehicleConfig {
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
    /// received value again.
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
    /// Controller sample time T_s in s, in [0.01, 1]. Default (see the parameter table; the plant is integrated with
    /// RK4 substeps inside each sample, see [`crate::plant`]).
    pub sample_time: f64,
    /// Run length in s (> 0); `null` = the time of the last waypoint. Default `null`.
    pub duration: Option<f64>,
    /// Seed of every random process (current variation, delay jitter, sensor faults).
    pub seed: u64,
}

/// What a run records beside what it simulates (config key `recording`). These options
/// never change the vehicle's motion or the controllers' inputs, only what is kept of them,
/// so comparing two configs ([`super::Config::same_physics`]) ignores them.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RecordingConfig {
    /// Also record the plant's true one-sample Jacobian ∂ν(k+1)/∂τ(k) in the controllers'
    /// normalised units, beside Φ̂, and the metrics that compare the two (costs three extra
    /// plant steps per sample). Default false. Files written before this section existed
    /// had it as `simulation.true_pjm`, which [`super::Config::from_json`] still reads.
    pub true_pjm: bool,
}

impl Default for SimulationConfig {
    fn default() -> Self {
        Self {
            sample_time: 0.1,
            duration: None,
            seed: 1,
        }
    }
}
