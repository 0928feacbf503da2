//! The simulation runner: any subset of the controllers (the paper's MFAC, MFAPC, FMFAPC and
//! the PI references, [`crate::control::registry`]) in lockstep.
//!
//! Each controller gets its own copy of the true plant, started in the same state and driven
//! by the *same* disturbance realisation (current, delay jitter, sensor faults are drawn once
//! per sample and shared), the same guidance law and the same parameters. Per sample k
//! (t = k T_s), for each controller:
//!
//! 1. the true state is recorded; the controller receives the measurement from d(t) ago
//!    (with sensor faults if configured);
//! 2. MFAC and MFAPC use that measurement as if it were current; FMFAPC passes it through the
//!    fuzzy state observer, which returns its estimate of the present state;
//! 3. guidance turns the believed pose into velocity references x_d(k+1), …, x_d(k+N);
//! 4. the controller computes τ(k) (normalised, see [`crate::control`]), which reaches
//!    the plant after the input delay; the plant is integrated over [t, t + T_s].
//!
//! Nothing here allocates after construction, reads a clock or spawns a thread; the same
//! config gives bit-identical results on every run and platform.
//!
//! Where the pieces are: one controller's lane and its sample are [`Lane`] (`sim/lane.rs`);
//! what it records each sample, a [`StepRecord`], goes into its [`Series`]
//! ([`crate::series`]); when a lane stops is [`crate::divergence`]. Both are
//! re-exported here.

use super::config::{Config, ControllerKind};
use super::control::controller::BuildContext;
use super::control::MAX_N;
use super::current::CurrentProcess;
use super::delay::{DelayProcess, InputDelay, StateHistory};
use super::error::ConfigError;
use super::guidance::SwayReference;
use super::math;
use super::metrics::MetricsAccumulator;
use super::observer::AuvObserver;
use super::plant::{Plant, PlantState, VehicleConfig};
use super::rng::Rng;
use super::stability;
use super::trajectory::{Reference, TrajectorySampler};
use super::valid::ValidConfig;
use super::Vec3;
use lane::{Sample, Shared};

mod lane;

pub use super::divergence::{Divergence, MAX_SPEED, MAX_TRACKING_ERROR, MAX_YAW_RATE};
pub use super::result::{LaneResult, RunResult};
pub use super::series::{Series, StepRecord};
pub use lane::{true_pjm, Lane};

/// A running simulation. Build it from a checked config with [`Simulation::start`] (or from
/// an unchecked one with [`Simulation::new`], which checks it first), then call
/// [`Simulation::step`] (one sample, for live animation) or [`Simulation::run`] (to the end).
#[derive(Clone, Debug)]
pub struct Simulation {
    cfg: Config,
    shared: Shared,
    steps: usize,
    k: usize,
    path: TrajectorySampler,
    current: CurrentProcess,
    delay: DelayProcess,
    sensor_rng: Rng,
    /// References at t, t + T_s, …, far enough for the longest horizon after the
    /// observer's offset.
    preview: Vec<Reference>,
    lanes: Vec<Lane>,
}

/// What a run keeps besides its metrics.
#[derive(Clone, Debug, Default)]
pub enum Recording {
    /// Metrics only (batch runs).
    #[default]
    MetricsOnly,
    /// The time series of every lane, in fresh buffers.
    Series,
    /// The time series, in the buffers of an earlier result (see [`Simulation::recycling`]).
    Into(Box<RunResult>),
}

impl Simulation {
    /// Sets up every enabled controller for the checked config `cfg`, recording what
    /// `recording` says. The config is not checked again: holding a [`ValidConfig`] is the
    /// proof.
    pub fn start(cfg: &ValidConfig, recording: Recording) -> Self {
        let (record, old) = match recording {
            Recording::MetricsOnly => (false, None),
            Recording::Series => (true, None),
            Recording::Into(old) => (true, Some(*old)),
        };
        Self::build(cfg, record, old)
    }

    /// Checks `cfg` and sets up every enabled controller; records time series.
    pub fn new(cfg: &Config) -> Result<Self, ConfigError> {
        Self::with_recording(cfg, true)
    }

    /// As [`Simulation::new`]; with `record` false only metrics are kept (for batch runs).
    pub fn with_recording(cfg: &Config, record: bool) -> Result<Self, ConfigError> {
        let recording = if record {
            Recording::Series
        } else {
            Recording::MetricsOnly
        };
        Ok(Self::start(&ValidConfig::new(cfg.clone())?, recording))
    }

    /// As [`Simulation::new`], recording into the time-series buffers of an earlier result
    /// (whatever they held is dropped). For runs one after another, as the dashboard makes
    /// while a slider moves: the memory is already the process's, so the operating system
    /// need not map and zero fresh pages (natively about 2.5 ms of a 12 ms comb run on this
    /// machine). The results are the same as [`Simulation::new`]'s.
    pub fn recycling(cfg: &Config, old: RunResult) -> Result<Self, ConfigError> {
        Ok(Self::start(
            &ValidConfig::new(cfg.clone())?,
            Recording::Into(Box::new(old)),
        ))
    }

    fn build(cfg: &ValidConfig, record: bool, old: Option<RunResult>) -> Self {
        let cfg = cfg.config();
        // Without an earlier result there is nothing to recycle: an empty list.
        let mut spare: Vec<(ControllerKind, Series)> = old
            .map(|r| {
                r.lanes
                    .into_iter()
                    .map(|l| (l.controller, l.series))
                    .collect()
            })
            .unwrap_or_default();
        let ts = cfg.simulation.sample_time;
        let steps = cfg.steps();
        let n_in = cfg.input_delay_samples();
        let p = &cfg.controllers;
        let tau_scale = cfg.tau_scale();
        let tau_max = cfg.plant.vehicle.tau_max_vec();
        let u_limit = tau_max.component_div(&tau_scale);
        let nominal = cfg.plant.vehicle.mismatched(cfg.observer.model_mismatch);
        let max_delay = cfg.delay.seconds + cfg.delay.jitter_seconds + ts;
        let nu_scale = cfg.nu_scale();
        let context = BuildContext {
            params: p,
            u_limit,
            sample_time: ts,
            nu_scale,
            tau_scale,
            step_factors: Vec3::repeat(p.rho),
            nominal: &nominal,
            assumed_measurement_delay: cfg.observer_delay_samples(),
            input_delay: n_in,
            operating_speed: cfg.trajectory.mean_speed(),
            sway_error_from_command: cfg.guidance.sway_reference == SwayReference::Drift,
        };
        let lanes = p
            .enabled
            .kinds()
            .map(|kind| {
                let series = record.then(|| take_series(&mut spare, kind));
                new_lane(cfg, kind, &context, &nominal, series, steps, max_delay)
            })
            .collect();
        let horizon = p.horizon_n.max(1);
        let seed = cfg.simulation.seed;
        Self {
            cfg: cfg.clone(),
            shared: Shared {
                ts,
                tau_scale,
                tau_max,
                inv_nu_scale: nu_scale.map(|v| 1.0 / v),
                inv_tau_max: tau_max.map(|v| 1.0 / v),
                guidance_vehicle: cfg.plant.vehicle,
                horizon,
                observer_offset: n_in,
                record,
                true_pjm: cfg.recording.true_pjm,
            },
            steps,
            k: 0,
            path: cfg.trajectory.sampler(),
            current: CurrentProcess::new(&cfg.current, seed),
            delay: DelayProcess::new(&cfg.delay, seed),
            sensor_rng: Rng::stream(seed, 3),
            preview: vec![Reference::default(); horizon + n_in + 1],
            lanes,
        }
    }

    /// The configuration.
    pub fn config(&self) -> &Config {
        &self.cfg
    }

    /// The controllers' lanes.
    pub fn lanes(&self) -> &[Lane] {
        &self.lanes
    }

    /// The lane of one controller, if enabled.
    pub fn lane(&self, kind: ControllerKind) -> Option<&Lane> {
        self.lanes.iter().find(|l| l.kind == kind)
    }

    /// The reference trajectory.
    pub fn path(&self) -> &TrajectorySampler {
        &self.path
    }

    /// Samples processed so far.
    pub fn samples_done(&self) -> usize {
        self.k
    }

    /// Samples a full run processes (steps + 1, including t = 0).
    pub fn samples_total(&self) -> usize {
        self.steps + 1
    }

    /// Simulated time of the next sample, s.
    pub fn time(&self) -> f64 {
        self.k as f64 * self.shared.ts
    }

    /// Whether every sample has been processed.
    pub fn finished(&self) -> bool {
        self.k > self.steps
    }

    /// Processes one sample; returns false once the run is complete.
    pub fn step(&mut self) -> bool {
        if self.finished() {
            return false;
        }
        let k = self.k;
        let ts = self.shared.ts;
        let t = k as f64 * ts;
        let current = self.current.advance(ts);
        let delay = self.delay.at(t);
        let faults = self.draw_sensor_faults(k);
        for (i, r) in self.preview.iter_mut().enumerate() {
            *r = self.path.at(t + i as f64 * ts);
        }
        let sample = Sample {
            k,
            t,
            delay,
            faults,
            current,
            preview: &self.preview,
            path: &self.path,
            last_step: k == self.steps,
        };
        for lane in self.lanes.iter_mut().filter(|l| l.diverged.is_none()) {
            lane.step(&self.cfg, &self.shared, &sample);
        }
        self.k += 1;
        !self.finished()
    }

    /// Runs to the end and returns the results.
    pub fn run(mut self) -> RunResult {
        while self.step() {}
        self.into_result()
    }

    /// Results so far.
    pub fn result(&self) -> RunResult {
        RunResult {
            config: self.cfg.clone(),
            lanes: self
                .lanes
                .iter()
                .map(|l| LaneResult {
                    controller: l.kind,
                    metrics: l.metrics(),
                    diverged: l.diverged.clone(),
                    series: l.series.clone(),
                })
                .collect(),
        }
    }

    /// Results, consuming the simulation (no copy of the series).
    pub fn into_result(self) -> RunResult {
        let Simulation { cfg, lanes, .. } = self;
        RunResult {
            config: cfg,
            lanes: lanes
                .into_iter()
                .map(|l| LaneResult {
                    controller: l.kind,
                    metrics: l.metrics.finish(),
                    diverged: l.diverged,
                    series: l.series,
                })
                .collect(),
        }
    }

    /// Sensor faults of sample `k`, shared by every lane: (noise on [x, y, ψ, u, v, r] in
    /// SI units, packet lost?), or `None` when no fault is configured.
    fn draw_sensor_faults(&mut self, k: usize) -> Option<([f64; 6], bool)> {
        let s = &self.cfg.sensors;
        if !s.any() {
            return None;
        }
        let mut noise = [0.0; 6];
        for (i, n) in noise.iter_mut().enumerate() {
            let std = s.noise_std[i];
            // Yaw and yaw rate are configured in degrees.
            let std = if i == 2 || i == 5 {
                math::to_rad(std)
            } else {
                std
            };
            *n = std * self.sensor_rng.normal();
        }
        let lost = k > 0 && self.sensor_rng.uniform() < s.dropout_probability;
        Some((noise, lost))
    }
}

/// The recording buffers of controller `kind` from an earlier result, or fresh ones.
fn take_series(spare: &mut [(ControllerKind, Series)], kind: ControllerKind) -> Series {
    spare
        .iter_mut()
        .find(|(k, _)| *k == kind)
        .map(|(_, s)| core::mem::take(s))
        .unwrap_or_default()
}

/// Controller `kind`'s lane, at rest at the origin; `series` (prepared for `steps + 1`
/// samples) when it records, `max_delay` the longest measurement delay in s.
fn new_lane(
    cfg: &Config,
    kind: ControllerKind,
    context: &BuildContext,
    nominal: &VehicleConfig,
    series: Option<Series>,
    steps: usize,
    max_delay: f64,
) -> Lane {
    let spec = kind.spec();
    let ts = cfg.simulation.sample_time;
    let n_in = cfg.input_delay_samples();
    let initial = PlantState::default();
    // The delay-detuned baselines (`controllers.detune_for_delay`) differ in ρ only.
    let controller = (spec.build)(&BuildContext {
        step_factors: Vec3::from(stability::effective_rho(cfg, kind)),
        ..*context
    });
    let with_pjm = controller.pjm().is_some();
    let uses_observer = cfg.controllers.uses_observer(kind);
    let observer = uses_observer.then(|| {
        AuvObserver::new(
            nominal,
            &cfg.observer,
            ts,
            cfg.observer_delay_samples(),
            n_in,
        )
    });
    Lane {
        kind,
        plant: Plant::new(cfg.plant.true_vehicle()),
        state: initial,
        history: StateHistory::new(ts, max_delay, initial),
        input_delay: InputDelay::new(n_in),
        controller,
        observer,
        last_measurement: initial,
        drift: 0.0,
        last_tau: Vec3::zeros(),
        surge_ref: 0.0,
        refs: [Vec3::zeros(); MAX_N],
        view: None,
        series: match series {
            Some(mut s) => {
                s.prepare(steps + 1, uses_observer, with_pjm, cfg.recording.true_pjm);
                s
            }
            None => Series::default(),
        },
        metrics: MetricsAccumulator::new(ts, cfg.recording.true_pjm, steps + 1),
        diverged: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trajectory::Preset;

    #[test]
    fn same_config_gives_bit_identical_results() {
        let mut cfg = Config::preset(Preset::Comb);
        cfg.simulation.duration = Some(60.0);
        cfg.current.variation = Some(Default::default());
        cfg.delay.jitter_seconds = 0.3;
        cfg.sensors.noise_std = [0.1, 0.1, 1.0, 0.01, 0.01, 0.5];
        let a = Simulation::new(&cfg).unwrap().run();
        let b = Simulation::new(&cfg).unwrap().run();
        assert_eq!(a, b);
        assert_eq!(a.lanes.len(), 3);
        assert_eq!(a.lanes[0].series.len(), 601);
    }

    #[test]
    fn a_run_recording_into_recycled_buffers_equals_a_fresh_one() {
        let comb = Config::preset(Preset::Comb);
        let mut hexagon = Config::preset(Preset::Hexagon);
        hexagon
            .controllers
            .enabled
            .set(ControllerKind::Mfapc, false);
        hexagon.recording.true_pjm = true;
        hexagon.simulation.duration = Some(60.0);
        let first = Simulation::new(&comb).unwrap().run();
        // A shorter run of another scenario with one controller fewer, into comb's buffers,
        // and comb again into those.
        let recycled = Simulation::recycling(&hexagon, first.clone())
            .unwrap()
            .run();
        assert_eq!(recycled, Simulation::new(&hexagon).unwrap().run());
        let again = Simulation::recycling(&comb, recycled).unwrap().run();
        assert_eq!(again, first);
    }

    #[test]
    fn disabled_controllers_do_not_run() {
        let mut cfg = Config::preset(Preset::Comb);
        cfg.simulation.duration = Some(5.0);
        cfg.controllers.enabled.set(ControllerKind::Mfac, false);
        let r = Simulation::new(&cfg).unwrap().run();
        assert!(r.lane(ControllerKind::Mfac).is_none());
        assert!(r.lane(ControllerKind::Fmfapc).is_some());
    }

    #[test]
    fn a_diverging_run_is_stopped_and_reported_while_the_others_continue() {
        // A plant with almost no damping and a huge learning step: not a sensible setup, but
        // it must end in a report, not in NaN or a panic.
        let mut cfg = Config::preset(Preset::Comb);
        cfg.simulation.duration = Some(400.0);
        cfg.plant.damping_scale = 0.1;
        cfg.plant.vehicle.tau_max = [5000.0, 5000.0, 5000.0];
        cfg.controllers.lambda = 1e-6;
        cfg.controllers.normalisation.nu_scale = Some([1e-4, 1e-4, 1e-4]);
        let r = Simulation::new(&cfg).unwrap().run();
        let diverged: Vec<_> = r.lanes.iter().filter_map(|l| l.diverged.as_ref()).collect();
        assert!(!diverged.is_empty(), "nothing diverged");
        for l in &r.lanes {
            let m = l.metrics;
            assert!(m.x.mad.is_finite() && m.y.mad.is_finite() && m.yaw.mad.is_finite());
            if let Some(d) = &l.diverged {
                assert!(d.to_string().contains("diverged at t ="), "{d}");
                assert!(l.series.t.last().copied().unwrap_or(0.0) < 400.0);
            }
        }
    }
}
