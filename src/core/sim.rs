//! The simulation runner: any subset of the controllers (the paper's MFAC, MFAPC, FMFAPC and
//! the PI references, [`crate::core::control::registry`]) in lockstep.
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
//! 4. the controller computes τ(k) (normalised, see [`crate::core::control`]), which reaches
//!    the plant after the input delay; the plant is integrated over [t, t + T_s].
//!
//! Nothing here allocates after construction, reads a clock or spawns a thread; the same
//! config gives bit-identical results on every run and platform.

use serde::{Deserialize, Serialize};

use super::config::{Config, ControllerKind};
use super::control::mfapc::{Mfapc, MfapcTrace};
use super::control::registry::{BuildContext, Controller, PjmView};
use super::control::{mat_to_array, MAX_N};
use super::current::CurrentProcess;
use super::delay::{DelayProcess, InputDelay, StateHistory};
use super::error::{ConfigError, Divergence};
use super::guidance::{Belief, SwayReference};
use super::math;
use super::metrics::{Metrics, MetricsAccumulator};
use super::observer::{AuvEstimate, AuvObserver, AUV_RULES};
use super::plant::{Plant, PlantState};
use super::rng::Rng;
use super::trajectory::{Reference, TrajectorySampler};
use super::{Mat3, Vec3};

/// Largest speed over ground (m/s) before a run counts as diverged: 4× the top speed.
pub const MAX_SPEED: f64 = 5.0;
/// Largest yaw rate (rad/s) before a run counts as diverged.
pub const MAX_YAW_RATE: f64 = 3.0;
/// Largest distance from the reference (m) before a run counts as diverged.
pub const MAX_TRACKING_ERROR: f64 = 1000.0;

/// Time series of one controller's run, one entry per sample (struct of arrays).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Series {
    /// Time in s.
    pub t: Vec<f64>,
    /// True pose η = [x, y, ψ] (m, m, rad; ψ continuous).
    pub eta: Vec<[f64; 3]>,
    /// True velocity ν = [u, v, r] (m/s, m/s, rad/s).
    pub nu: Vec<[f64; 3]>,
    /// Reference [x_d, y_d, ψ_d] (m, m, rad; ψ_d = path heading, continuous).
    pub reference: Vec<[f64; 3]>,
    /// Velocity reference x_d(k+1) = ν_d from guidance (m/s, m/s, rad/s).
    pub nu_ref: Vec<[f64; 3]>,
    /// Commanded input τ = [F_u, F_v, M_r] (N, N, N·m).
    pub tau: Vec<[f64; 3]>,
    /// Estimated PJM Φ̂(k), row-major, normalised units. This and `phi_pred`, `f_d` and
    /// `resets` are empty for a controller without a PJM estimate (the PI references).
    pub phi: Vec<[f64; 9]>,
    /// Predicted PJM Φ̂(k+1) (MFAPC and FMFAPC; equal to Φ̂(k) for MFAC).
    pub phi_pred: Vec<[f64; 9]>,
    /// Disturbance estimate f̂_d(k) (eq 12), normalised units.
    pub f_d: Vec<[f64; 3]>,
    /// What the controller believed: [x̂, ŷ, ψ̂, û, v̂, r̂] (the delayed measurement, or the
    /// observer's estimate for FMFAPC).
    pub believed: Vec<[f64; 6]>,
    /// The measurement the controller received: [x, y, ψ, u, v, r] from d ago.
    pub measured: Vec<[f64; 6]>,
    /// Tracking error [x_d − x, y_d − y, wrap(ψ_d − ψ)] (m, m, rad).
    pub error: Vec<[f64; 3]>,
    /// Reset mask of Φ̂(k) (bit 3i + j: element (i, j) was reset).
    pub resets: Vec<u16>,
    /// Observer rule weights h_i (FMFAPC only; empty otherwise).
    pub weights: Vec<[f64; AUV_RULES]>,
    /// The plant's true one-sample Jacobian ∂x̄(k+1)/∂ū(k), row-major, normalised units
    /// (only with `simulation.true_pjm`; empty otherwise).
    pub phi_true: Vec<[f64; 9]>,
}

impl Series {
    /// Empties the series for a run of `n` samples, keeping (and where needed growing) the
    /// buffers it has: a re-run then writes into memory that is already mapped.
    fn prepare(&mut self, n: usize, with_weights: bool, with_pjm: bool, with_true_pjm: bool) {
        fn reuse<T>(v: &mut Vec<T>, n: usize) {
            v.clear();
            v.reserve_exact(n);
        }
        reuse(&mut self.t, n);
        reuse(&mut self.eta, n);
        reuse(&mut self.nu, n);
        reuse(&mut self.reference, n);
        reuse(&mut self.nu_ref, n);
        reuse(&mut self.tau, n);
        reuse(&mut self.phi, if with_pjm { n } else { 0 });
        reuse(&mut self.phi_pred, if with_pjm { n } else { 0 });
        reuse(&mut self.f_d, if with_pjm { n } else { 0 });
        reuse(&mut self.believed, n);
        reuse(&mut self.measured, n);
        reuse(&mut self.error, n);
        reuse(&mut self.resets, if with_pjm { n } else { 0 });
        reuse(&mut self.weights, if with_weights { n } else { 0 });
        reuse(&mut self.phi_true, if with_true_pjm { n } else { 0 });
    }

    /// Number of samples recorded.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
}

/// One controller with its own plant copy.
#[derive(Clone, Debug)]
pub struct Lane {
    kind: ControllerKind,
    plant: Plant,
    state: PlantState,
    history: StateHistory,
    input_delay: InputDelay,
    controller: Box<dyn Controller>,
    observer: Option<AuvObserver>,
    last_measurement: PlantState,
    drift: f64,
    /// The last commanded τ (N, N, N·m), for the guidance's sway reference.
    last_tau: Vec3,
    /// The last surge reference u_d (m/s), the guidance's rate-limiter state.
    surge_ref: f64,
    refs: [Vec3; MAX_N],
    series: Series,
    metrics: MetricsAccumulator,
    diverged: Option<Divergence>,
}

impl Lane {
    /// Which controller this is.
    pub fn kind(&self) -> ControllerKind {
        self.kind
    }

    /// The recorded time series (empty if recording is off).
    pub fn series(&self) -> &Series {
        &self.series
    }

    /// Metrics over the samples so far (up to divergence, if it diverged).
    pub fn metrics(&self) -> Metrics {
        self.metrics.finish()
    }

    /// Why the run stopped early, if it did.
    pub fn diverged(&self) -> Option<&Divergence> {
        self.diverged.as_ref()
    }

    /// True state now.
    pub fn state(&self) -> &PlantState {
        &self.state
    }

    /// The controller (downcast with [`Controller::as_any`] to see its internals).
    pub fn controller(&self) -> &dyn Controller {
        self.controller.as_ref()
    }

    /// The observer (FMFAPC only).
    pub fn observer(&self) -> Option<&AuvObserver> {
        self.observer.as_ref()
    }

    /// The last MFAPC step's numbers (MFAPC and FMFAPC).
    pub fn mfapc_trace(&self) -> Option<&MfapcTrace> {
        self.controller
            .as_any()
            .downcast_ref::<Mfapc>()
            .map(|c| c.trace())
    }
}

/// Results of one controller.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LaneResult {
    /// Which controller.
    pub controller: ControllerKind,
    /// Metrics over the run (up to divergence).
    pub metrics: Metrics,
    /// Why it stopped early, or `null`.
    pub diverged: Option<Divergence>,
    /// Time series (empty when recording was off).
    pub series: Series,
}

/// Results of a whole run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunResult {
    /// The configuration that produced it.
    pub config: Config,
    /// One entry per enabled controller, in table order ([`ControllerKind::ALL`]).
    pub lanes: Vec<LaneResult>,
}

impl RunResult {
    /// The result of one controller, if it ran.
    pub fn lane(&self, kind: ControllerKind) -> Option<&LaneResult> {
        self.lanes.iter().find(|l| l.controller == kind)
    }
}

/// A running simulation. Build it with [`Simulation::new`], then call [`Simulation::step`]
/// (one sample, for live animation) or [`Simulation::run`] (to the end).
#[derive(Clone, Debug)]
pub struct Simulation {
    cfg: Config,
    ts: f64,
    steps: usize,
    k: usize,
    path: TrajectorySampler,
    current: CurrentProcess,
    delay: DelayProcess,
    sensor_rng: Rng,
    preview: Vec<Reference>,
    tau_scale: Vec3,
    tau_max: Vec3,
    inv_nu_scale: Vec3,
    inv_tau_max: Vec3,
    /// The nominal vehicle, whose sway damping the guidance's sway reference uses.
    guidance_vehicle: super::plant::VehicleParams,
    horizon: usize,
    observer_offset: usize,
    record: bool,
    lanes: Vec<Lane>,
}

impl Simulation {
    /// Validates `cfg` and sets up every enabled controller; records time series.
    pub fn new(cfg: &Config) -> Result<Self, ConfigError> {
        Self::with_recording(cfg, true)
    }

    /// As [`Simulation::new`]; with `record` false only metrics are kept (for batch runs).
    pub fn with_recording(cfg: &Config, record: bool) -> Result<Self, ConfigError> {
        Self::build(cfg, record, None)
    }

    /// As [`Simulation::new`], recording into the time-series buffers of an earlier result
    /// (whatever they held is dropped). For runs one after another, as the dashboard makes
    /// while a slider moves: the memory is already the process's, so the operating system
    /// need not map and zero fresh pages (natively about 2.5 ms of a 12 ms comb run on this
    /// machine). The results are the same as [`Simulation::new`]'s.
    pub fn recycling(cfg: &Config, old: RunResult) -> Result<Self, ConfigError> {
        Self::build(cfg, true, Some(old))
    }

    fn build(cfg: &Config, record: bool, old: Option<RunResult>) -> Result<Self, ConfigError> {
        cfg.validate()?;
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
        let truth = cfg.plant.true_vehicle();
        let nominal = cfg.plant.vehicle.mismatched(cfg.observer.model_mismatch);
        let max_delay = cfg.delay.seconds + cfg.delay.jitter_seconds + ts;
        let initial = PlantState::default();
        let nu_scale = cfg.nu_scale();
        let context = BuildContext {
            params: p,
            u_limit,
            sample_time: ts,
            nu_scale,
            tau_scale,
            nominal: &nominal,
            assumed_measurement_delay: cfg.observer_delay_samples(),
            input_delay: n_in,
            operating_speed: cfg.trajectory.mean_speed(),
            sway_error_from_command: cfg.guidance.sway_reference == SwayReference::Drift,
        };
        let mut lanes = Vec::new();
        for kind in p.enabled.kinds() {
            let spec = kind.spec();
            let controller = (spec.build)(&context);
            let with_pjm = controller.pjm().is_some();
            let observer = spec.uses_observer.then(|| {
                AuvObserver::new(
                    &nominal,
                    &cfg.observer,
                    ts,
                    cfg.observer_delay_samples(),
                    n_in,
                )
            });
            lanes.push(Lane {
                kind,
                plant: Plant::new(truth),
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
                series: if record {
                    let mut s = spare
                        .iter_mut()
                        .find(|(k, _)| *k == kind)
                        .map(|(_, s)| core::mem::take(s))
                        .unwrap_or_default();
                    s.prepare(
                        steps + 1,
                        spec.uses_observer,
                        with_pjm,
                        cfg.simulation.true_pjm,
                    );
                    s
                } else {
                    Series::default()
                },
                metrics: MetricsAccumulator::new(ts, cfg.simulation.true_pjm, steps + 1),
                diverged: None,
            });
        }
        let horizon = p.horizon_n.max(1);
        let seed = cfg.simulation.seed;
        Ok(Self {
            cfg: cfg.clone(),
            ts,
            steps,
            k: 0,
            path: cfg.trajectory.sampler(),
            current: CurrentProcess::new(&cfg.current, seed),
            delay: DelayProcess::new(&cfg.delay, seed),
            sensor_rng: Rng::stream(seed, 3),
            preview: vec![Reference::default(); horizon + n_in + 1],
            tau_scale,
            tau_max,
            inv_nu_scale: nu_scale.map(|v| 1.0 / v),
            inv_tau_max: tau_max.map(|v| 1.0 / v),
            guidance_vehicle: cfg.plant.vehicle,
            horizon,
            observer_offset: n_in,
            record,
            lanes,
        })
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
        self.k as f64 * self.ts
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
        let ts = self.ts;
        let t = k as f64 * ts;
        let current = self.current.advance(ts);
        let delay = self.delay.at(t);
        let faults = self.draw_sensor_faults(k);
        for (i, r) in self.preview.iter_mut().enumerate() {
            *r = self.path.at(t + i as f64 * ts);
        }
        let guidance = &self.cfg.guidance;
        let sensors = &self.cfg.sensors;
        let last_step = k == self.steps;
        for lane in self.lanes.iter_mut().filter(|l| l.diverged.is_none()) {
            lane.history.push(k, lane.state);
            let mut meas = lane.history.delayed(delay);
            match &faults {
                Some((_, true)) => meas = lane.last_measurement,
                Some((noise, false)) => apply_noise(&mut meas, noise, &sensors.quantisation),
                None => {}
            }
            lane.last_measurement = meas;

            let (pose, vel, offset, estimate) = match lane.observer.as_mut() {
                Some(obs) => {
                    let est = obs.step(k, &meas);
                    (est.eta, est.nu, self.observer_offset, Some(est))
                }
                None => (meas.eta, meas.nu, 0, None),
            };
            let now = self.preview[offset];
            let horizon = lane.controller.horizon().clamp(1, self.horizon.max(1));
            guidance.update_drift(&mut lane.drift, &vel, ts);
            let belief = Belief {
                pose,
                nu: vel,
                drift: lane.drift,
                surge_ref: lane.surge_ref,
                authority: guidance.authority(&self.guidance_vehicle, &lane.last_tau, ts),
            };
            let first = guidance.velocity_reference(&belief, 1, &now, &self.preview[offset + 1]);
            lane.refs[0] = first.nu_d.component_mul(&self.inv_nu_scale);
            let mut wanted = first.surge_wanted;
            for i in 2..=horizon {
                let ahead = &self.preview[offset + i];
                let prev = &self.preview[offset + i - 1];
                // The preview's feed-forward velocity is piecewise constant (one value per leg),
                // so consecutive horizon steps mostly ask for the same: reuse that and only
                // widen the surge limit, which grows with the steps ahead.
                lane.refs[i - 1] =
                    if ahead.velocity == prev.velocity && ahead.heading == prev.heading {
                        let mut r = lane.refs[i - 2];
                        r.x = belief.authority.limit_surge(wanted, belief.surge_ref, i)
                            * self.inv_nu_scale.x;
                        r
                    } else {
                        let out = guidance.velocity_reference(&belief, i, &now, ahead);
                        wanted = out.surge_wanted;
                        out.nu_d.component_mul(&self.inv_nu_scale)
                    };
            }
            lane.surge_ref = first.nu_d.x;
            let x = vel.component_mul(&self.inv_nu_scale);
            let u_n = lane.controller.step(&x, &lane.refs[..horizon]);
            let pjm = lane.controller.pjm();
            let tau_cmd = u_n
                .component_mul(&self.tau_scale)
                .zip_map(&self.tau_max, |v, lim| v.clamp(-lim, lim));
            lane.controller
                .commanded(&tau_cmd.component_div(&self.tau_scale));
            lane.last_tau = tau_cmd;
            if let Some(obs) = lane.observer.as_mut() {
                obs.record_command(k, &tau_cmd);
            }
            let tau_applied = lane.input_delay.push(tau_cmd);

            let reference = self.preview[0];
            let eta = lane.state.eta;
            let err = [
                reference.position.x - eta.x,
                reference.position.y - eta.y,
                math::wrap_pi(reference.heading - eta.z),
            ];
            lane.metrics.push(
                &eta,
                &reference.position,
                reference.heading,
                &tau_cmd.component_mul(&self.inv_tau_max),
                &self.path,
            );
            if self.record {
                record(
                    lane,
                    t,
                    &reference,
                    &first.nu_d,
                    &tau_cmd,
                    pjm.as_ref(),
                    &pose,
                    &vel,
                    &meas,
                    err,
                    estimate,
                );
            }

            if self.cfg.simulation.true_pjm {
                let j = true_pjm(
                    &lane.plant,
                    &lane.state,
                    &tau_applied,
                    &current,
                    ts,
                    &self.tau_scale,
                    &self.inv_nu_scale,
                );
                if let Some(v) = &pjm {
                    lane.metrics.push_pjm(t, &v.phi, &j);
                }
                if self.record {
                    lane.series.phi_true.push(mat_to_array(&j));
                }
            }
            if !last_step {
                lane.state = lane.plant.step(&lane.state, &tau_applied, &current, ts);
                // preview[1] is the reference at t + T_s (the preview has at least 2 entries).
                let phi = pjm.map_or(Mat3::zeros(), |v| v.phi);
                lane.diverged =
                    check_divergence(&lane.state, &tau_cmd, &phi, t + ts, &self.preview[1]);
            }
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

/// The true plant's one-sample Jacobian ∂x̄(k+1)/∂ū(k) at state `s` and input `tau`, in the
/// controllers' normalised units (x̄ = ν ⊘ ν_s, ū = τ ⊘ τ_s): forward differences of one
/// plant step, with perturbations of 10⁻⁴ of each input scale. This is the Φ(k) of the data
/// model (eq 11) that the estimator (eq 17) tries to learn.
pub fn true_pjm(
    plant: &Plant,
    s: &PlantState,
    tau: &Vec3,
    current: &super::plant::CurrentSample,
    ts: f64,
    tau_scale: &Vec3,
    inv_nu_scale: &Vec3,
) -> Mat3 {
    let base = plant.step(s, tau, current, ts).nu;
    let mut j = Mat3::zeros();
    for c in 0..3 {
        let h = 1e-4 * tau_scale[c];
        let mut t = *tau;
        t[c] += h;
        let d = (plant.step(s, &t, current, ts).nu - base) / h;
        for r in 0..3 {
            // ∂ν_r/∂τ_c · τ_s,c / ν_s,r
            j[(r, c)] = d[r] * tau_scale[c] * inv_nu_scale[r];
        }
    }
    j
}

fn apply_noise(meas: &mut PlantState, noise: &[f64; 6], quantisation: &[f64; 6]) {
    for i in 0..6 {
        let deg = i == 2 || i == 5;
        let q = if deg {
            math::to_rad(quantisation[i])
        } else {
            quantisation[i]
        };
        let v = if i < 3 {
            &mut meas.eta[i]
        } else {
            &mut meas.nu[i - 3]
        };
        *v += noise[i];
        if q > 0.0 {
            *v = q * libm::round(*v / q);
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn record(
    lane: &mut Lane,
    t: f64,
    reference: &Reference,
    nu_ref: &Vec3,
    tau: &Vec3,
    pjm: Option<&PjmView>,
    pose: &Vec3,
    vel: &Vec3,
    meas: &PlantState,
    err: [f64; 3],
    estimate: Option<AuvEstimate>,
) {
    let s = &mut lane.series;
    let st = &lane.state;
    s.t.push(t);
    s.eta.push(st.eta.into());
    s.nu.push(st.nu.into());
    s.reference.push([
        reference.position.x,
        reference.position.y,
        reference.heading,
    ]);
    s.nu_ref.push((*nu_ref).into());
    s.tau.push((*tau).into());
    if let Some(v) = pjm {
        s.phi.push(mat_to_array(&v.phi));
        s.phi_pred.push(mat_to_array(&v.phi_pred));
        s.f_d.push(v.f_d.into());
        s.resets.push(v.resets);
    }
    s.believed
        .push([pose.x, pose.y, pose.z, vel.x, vel.y, vel.z]);
    s.measured.push([
        meas.eta.x, meas.eta.y, meas.eta.z, meas.nu.x, meas.nu.y, meas.nu.z,
    ]);
    s.error.push(err);
    if let Some(e) = estimate {
        s.weights.push(e.weights);
    }
}

fn check_divergence(
    s: &PlantState,
    tau: &Vec3,
    phi: &Mat3,
    t: f64,
    reference: &Reference,
) -> Option<Divergence> {
    let checks: [(&str, f64, f64); 6] = [
        (
            "x position",
            s.eta.x,
            MAX_TRACKING_ERROR + reference.position.x.abs(),
        ),
        (
            "y position",
            s.eta.y,
            MAX_TRACKING_ERROR + reference.position.y.abs(),
        ),
        ("surge speed u", s.nu.x, MAX_SPEED),
        ("sway speed v", s.nu.y, MAX_SPEED),
        ("yaw rate r", s.nu.z, MAX_YAW_RATE),
        ("heading ψ", s.eta.z, 1e6),
    ];
    for (name, value, bound) in checks {
        if !value.is_finite() || value.abs() > bound {
            return Some(Divergence {
                time: t,
                quantity: name.to_string(),
                value,
                bound: format!("|{name}| ≤ {bound}"),
            });
        }
    }
    let (dx, dy) = (
        s.eta.x - reference.position.x,
        s.eta.y - reference.position.y,
    );
    let dist = math::sqrt(dx * dx + dy * dy);
    if dist > MAX_TRACKING_ERROR {
        return Some(Divergence {
            time: t,
            quantity: "distance from the reference".to_string(),
            value: dist,
            bound: format!("≤ {MAX_TRACKING_ERROR} m"),
        });
    }
    let finite = tau.iter().all(|v| v.is_finite()) && phi.iter().all(|v| v.is_finite());
    if !finite {
        return Some(Divergence {
            time: t,
            quantity: "control input or PJM".to_string(),
            value: f64::NAN,
            bound: "finite".to_string(),
        });
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::trajectory::Preset;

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

    /// On a slowly varying plant (no delay, no current, small persistently exciting input
    /// changes around a steady cruise) the estimator of eq 17 learns the plant's true
    /// one-sample Jacobian: compare Φ̂ with finite differences of the plant itself.
    #[test]
    fn estimated_pjm_agrees_with_the_true_jacobian_on_a_slowly_varying_plant() {
        use crate::core::control::pjm::PjmEstimator;
        use crate::core::control::ResetParams;
        use crate::core::plant::{CurrentSample, VehicleParams};
        let v = VehicleParams::t_sea_i();
        let plant = Plant::new(v);
        let ts = 0.1;
        let tau_s = v.tau_max_vec();
        // Per-sample normalisation: the true Φ is of order one on every axis.
        let nu_s = tau_s.component_div(&v.mass_diag()) * ts;
        let inv_nu = nu_s.map(|x| 1.0 / x);
        let reset = ResetParams {
            beta1: 1e-3,
            beta2: 10.0,
            alpha: 1e4,
            enabled: true,
        };
        let mut est = PjmEstimator::new(
            1.0,
            0.8,
            reset,
            crate::core::control::pjm::EstimatorDisturbance::Trend,
            Mat3::identity() * 0.5,
        );
        let mut rng = Rng::new(5);
        let still = CurrentSample::default();
        let mut s = PlantState {
            nu: Vec3::new(0.6, 0.0, 0.0),
            ..Default::default()
        };
        let cruise = Vec3::new(-v.x_u * 0.6 - v.x_uu * 0.36, 0.0, 0.0);
        let mut u = cruise.component_div(&tau_s);
        let (mut x_prev, mut du_prev) = (s.nu.component_mul(&inv_nu), Vec3::zeros());
        let mut truth = Mat3::zeros();
        for k in 0..6000 {
            let x = s.nu.component_mul(&inv_nu);
            est.update(&(x - x_prev), &du_prev);
            // Small zero-mean random input changes, pulled back towards the cruise input.
            let du = Vec3::new(rng.normal(), rng.normal(), rng.normal()) * 0.02
                + (cruise.component_div(&tau_s) - u) * 0.05;
            u += du;
            let tau = u.component_mul(&tau_s);
            if k == 5999 {
                truth = true_pjm(&plant, &s, &tau, &still, ts, &tau_s, &inv_nu);
            }
            x_prev = x;
            du_prev = du;
            s = plant.step(&s, &tau, &still, ts);
        }
        let phi = est.phi();
        for i in 0..3 {
            let rel = (phi[(i, i)] - truth[(i, i)]).abs() / truth[(i, i)];
            assert!(
                rel < 0.15,
                "diagonal {i}: estimated {} vs true {}",
                phi[(i, i)],
                truth[(i, i)]
            );
        }
        assert!((truth - Mat3::from_diagonal(&truth.diagonal())).abs().max() < 0.2);
    }

    #[test]
    fn a_run_recording_into_recycled_buffers_equals_a_fresh_one() {
        let comb = Config::preset(Preset::Comb);
        let mut hexagon = Config::preset(Preset::Hexagon);
        hexagon
            .controllers
            .enabled
            .set(ControllerKind::Mfapc, false);
        hexagon.simulation.true_pjm = true;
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
