//! One controller's lane of a [`super::Simulation`]: its own copy of the true plant, its
//! delay lines, observer and recordings, and what it does in one sample (steps 1–4 of the
//! [`super`] docs).

use crate::config::{Config, ControllerKind};
use crate::control::controller::{Controller, PjmView};
use crate::control::mfac::{Mfac, MfacTrace};
use crate::control::mfapc::{Mfapc, MfapcTrace};
use crate::control::MAX_N;
use crate::delay::{InputDelay, StateHistory};
use crate::divergence::{check_divergence, Divergence};
use crate::guidance::{Belief, GuidanceConfig};
use crate::math;
use crate::metrics::{Metrics, MetricsAccumulator};
use crate::observer::auv::AUV_RULES;
use crate::observer::AuvObserver;
use crate::plant::{CurrentSample, Plant, PlantState, VehicleConfig};
use crate::series::{Series, StepRecord};
use crate::trajectory::{Reference, TrajectorySampler};
use crate::{Mat3, Vec3};

/// One controller with its own plant copy.
#[derive(Clone, Debug)]
pub struct Lane {
    pub(super) kind: ControllerKind,
    pub(super) plant: Plant,
    pub(super) state: PlantState,
    pub(super) history: StateHistory,
    pub(super) input_delay: InputDelay,
    pub(super) controller: Box<dyn Controller>,
    pub(super) observer: Option<AuvObserver>,
    pub(super) last_measurement: PlantState,
    pub(super) drift: f64,
    /// The last commanded τ (N, N, N·m), for the guidance's sway reference.
    pub(super) last_tau: Vec3,
    /// The last surge reference u_d (m/s), the guidance's rate-limiter state.
    pub(super) surge_ref: f64,
    pub(super) refs: [Vec3; MAX_N],
    /// The controller's PJM view of this sample, when something records it (kept here
    /// rather than handed along by value: it is 184 bytes).
    pub(super) view: Option<PjmView>,
    pub(super) series: Series,
    pub(super) metrics: MetricsAccumulator,
    pub(super) diverged: Option<Divergence>,
}

/// What every lane shares and what stays fixed over a run.
#[derive(Clone, Debug)]
pub(super) struct Shared {
    /// Sample time T_s in s.
    pub ts: f64,
    /// Input scale τ_s (N, N, N·m).
    pub tau_scale: Vec3,
    /// Actuator limits τ_max (N, N, N·m).
    pub tau_max: Vec3,
    /// 1 ⊘ ν_s (per m/s, m/s, rad/s).
    pub inv_nu_scale: Vec3,
    /// 1 ⊘ τ_max (per N, N, N·m).
    pub inv_tau_max: Vec3,
    /// The nominal vehicle, whose sway damping the guidance's sway reference uses.
    pub guidance_vehicle: VehicleConfig,
    /// Longest controller horizon (≥ 1).
    pub horizon: usize,
    /// Preview samples the observer's estimate is ahead of the sample (the input delay).
    pub observer_offset: usize,
    /// Whether time series are recorded.
    pub record: bool,
    /// Whether the plant's true Jacobian is computed every sample.
    pub true_pjm: bool,
}

/// What every lane shares at one sample k.
pub(super) struct Sample<'a> {
    /// Sample index k.
    pub k: usize,
    /// t = k T_s in s.
    pub t: f64,
    /// Measurement delay d(t) in s.
    pub delay: f64,
    /// Sensor noise on [x, y, ψ, u, v, r] (SI units) and packet loss, if configured.
    pub faults: Option<([f64; 6], bool)>,
    /// The ocean current over this sample.
    pub current: CurrentSample,
    /// References at t, t + T_s, … (at least 2 entries).
    pub preview: &'a [Reference],
    /// The reference path (for the metrics).
    pub path: &'a TrajectorySampler,
    /// Whether this is the last sample (the plant is not stepped past it).
    pub last_step: bool,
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

    /// The controller (downcast with [`as_any`](crate::control::controller::ControllerBase::as_any) to see its internals).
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

    /// The last MFAC step's numbers (eqs 12, 17 and 34; MFAC only).
    pub fn mfac_trace(&self) -> Option<&MfacTrace> {
        self.controller
            .as_any()
            .downcast_ref::<Mfac>()
            .map(|c| c.trace())
    }

    /// Processes sample `s` (steps 1–4 of the [`super`] docs) with the run's `cfg`.
    pub(super) fn step(&mut self, cfg: &Config, sh: &Shared, s: &Sample) {
        let meas = self.measure(cfg, s);
        let (believed, offset, weights) = self.believe(&meas, sh);
        let horizon = self.controller.horizon().clamp(1, sh.horizon.max(1));
        let nu_ref = self.plan_references(&cfg.guidance, sh, s, &believed, offset, horizon);
        let x = believed.nu.component_mul(&sh.inv_nu_scale);
        let (tau_cmd, phi) = self.command(sh, &x, horizon);
        if let Some(reason) = self.controller.failure() {
            self.diverged = Some(crate::divergence::script_error(s.t, reason));
            return;
        }
        let tau_applied = self.input_delay.push(tau_cmd);

        let reference = s.preview[0];
        let eta = self.state.eta;
        let error = [
            reference.position.x - eta.x,
            reference.position.y - eta.y,
            math::wrap_pi(reference.heading - eta.z),
        ];
        self.metrics.push(
            &eta,
            &reference.position,
            reference.heading,
            &tau_cmd.component_mul(&sh.inv_tau_max),
            s.path,
        );
        let (next, phi_true) = self.next_state(sh, s, &tau_applied);
        if sh.record {
            self.series.push(&StepRecord {
                t: s.t,
                state: self.state,
                reference,
                nu_ref,
                tau: tau_cmd,
                pjm: self.view,
                believed,
                measured: meas,
                error,
                weights,
                phi_true,
            });
        }
        if let Some(next) = next.filter(|_| !s.last_step) {
            self.state = next;
            // preview[1] is the reference at t + T_s (the preview has at least 2 entries).
            self.diverged =
                check_divergence(&self.state, &tau_cmd, &phi, s.t + sh.ts, &s.preview[1]);
        }
    }

    /// Step 1: the measurement from d(t) ago, with the sensor faults of this sample.
    fn measure(&mut self, cfg: &Config, s: &Sample) -> PlantState {
        self.history.push(s.k, self.state);
        let mut meas = self.history.delayed(s.delay);
        match &s.faults {
            Some((_, true)) => meas = self.last_measurement,
            Some((noise, false)) => apply_noise(&mut meas, noise, &cfg.sensors.quantisation),
            None => {}
        }
        self.last_measurement = meas;
        meas
    }

    /// Step 2: what the controller believes (the observer's estimate for FMFAPC, the
    /// measurement otherwise), the preview sample that belief is of, and the rule weights.
    fn believe(
        &mut self,
        meas: &PlantState,
        sh: &Shared,
    ) -> (PlantState, usize, Option<[f64; AUV_RULES]>) {
        match self.observer.as_mut() {
            Some(obs) => {
                let est = obs.step(meas);
                let believed = PlantState {
                    eta: est.eta,
                    nu: est.nu,
                };
                (believed, sh.observer_offset, Some(est.weights))
            }
            None => (*meas, 0, None),
        }
    }

    /// Step 3: the guidance's velocity references x̄_d(k+1), …, x̄_d(k+horizon) into
    /// `self.refs` (normalised); returns the first, ν_d(k+1) in m/s, m/s, rad/s.
    fn plan_references(
        &mut self,
        guidance: &GuidanceConfig,
        sh: &Shared,
        s: &Sample,
        believed: &PlantState,
        offset: usize,
        horizon: usize,
    ) -> Vec3 {
        let now = s.preview[offset];
        guidance.update_drift(&mut self.drift, &believed.nu, sh.ts);
        let belief = Belief {
            pose: believed.eta,
            nu: believed.nu,
            drift: self.drift,
            surge_ref: self.surge_ref,
            authority: guidance.authority(&sh.guidance_vehicle, &self.last_tau, sh.ts),
        };
        let first = guidance.velocity_reference(&belief, 1, &now, &s.preview[offset + 1]);
        self.refs[0] = first.nu_d.component_mul(&sh.inv_nu_scale);
        let mut wanted = first.surge_wanted;
        // Sliced to their lengths up front, so that the loop (N − 1 times per lane and
        // sample) needs no bounds checks.
        let preview = &s.preview[offset..=offset + horizon];
        let refs = &mut self.refs[..horizon];
        let mut last = refs[0];
        for i in 2..preview.len() {
            let (prev, ahead) = (&preview[i - 1], &preview[i]);
            // The preview's feed-forward velocity is piecewise constant (one value per leg),
            // so consecutive horizon steps mostly ask for the same: reuse that and only
            // widen the surge limit, which grows with the steps ahead.
            last = if ahead.velocity == prev.velocity && ahead.heading == prev.heading {
                last.x =
                    belief.authority.limit_surge(wanted, belief.surge_ref, i) * sh.inv_nu_scale.x;
                last
            } else {
                let out = guidance.velocity_reference(&belief, i, &now, ahead);
                wanted = out.surge_wanted;
                out.nu_d.component_mul(&sh.inv_nu_scale)
            };
            refs[i - 1] = last;
        }
        self.surge_ref = first.nu_d.x;
        first.nu_d
    }

    /// Step 4, the controller: τ(k) in N, N, N·m (clamped to the actuator limits) and Φ̂(k)
    /// (zeros without one) for the divergence check; the PJM view, when something records
    /// it, goes to `self.view`.
    fn command(&mut self, sh: &Shared, x: &Vec3, horizon: usize) -> (Vec3, Mat3) {
        let u_n = self.controller.step(x, &self.refs[..horizon]);
        // The full view only when something records it; the divergence check needs Φ̂ alone.
        let full_view = sh.record || sh.true_pjm;
        self.view = if full_view {
            self.controller.pjm()
        } else {
            None
        };
        let phi = if full_view {
            self.view.as_ref().map(|v| v.phi)
        } else {
            self.controller.pjm_phi()
        }
        .unwrap_or_else(Mat3::zeros);
        let tau_cmd = u_n
            .component_mul(&sh.tau_scale)
            .zip_map(&sh.tau_max, |v, lim| v.clamp(-lim, lim));
        self.controller
            .commanded(&tau_cmd.component_div(&sh.tau_scale));
        self.last_tau = tau_cmd;
        if let Some(obs) = self.observer.as_mut() {
            obs.record_command(&tau_cmd);
        }
        (tau_cmd, phi)
    }

    /// The plant over [t, t + T_s] under `tau_applied` (not past the last sample unless the
    /// true Jacobian needs it), and the true Jacobian about that step when it is recorded
    /// (pushed into the PJM metrics beside the estimate in `self.view`). Reusing the step as the base
    /// point of the Jacobian's differences saves one of four plant steps a sample.
    fn next_state(
        &mut self,
        sh: &Shared,
        s: &Sample,
        tau_applied: &Vec3,
    ) -> (Option<PlantState>, Option<Mat3>) {
        let next = (!s.last_step || sh.true_pjm)
            .then(|| self.plant.step(&self.state, tau_applied, &s.current, sh.ts));
        let phi_true = next.filter(|_| sh.true_pjm).map(|next| {
            let j = true_pjm_about(
                &self.plant,
                &self.state,
                tau_applied,
                &s.current,
                sh.ts,
                &next.nu,
                &sh.tau_scale,
                &sh.inv_nu_scale,
            );
            if let Some(v) = &self.view {
                self.metrics.push_pjm(s.t, &v.phi, &j);
            }
            j
        });
        (next, phi_true)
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
    current: &CurrentSample,
    ts: f64,
    tau_scale: &Vec3,
    inv_nu_scale: &Vec3,
) -> Mat3 {
    let base = plant.step(s, tau, current, ts).nu;
    true_pjm_about(plant, s, tau, current, ts, &base, tau_scale, inv_nu_scale)
}

/// [`true_pjm`] with the unperturbed step's velocity `base` (m/s, m/s, rad/s; body frame)
/// already known: `plant.step(s, tau, current, ts).nu`.
#[allow(clippy::too_many_arguments)]
fn true_pjm_about(
    plant: &Plant,
    s: &PlantState,
    tau: &Vec3,
    current: &CurrentSample,
    ts: f64,
    base: &Vec3,
    tau_scale: &Vec3,
    inv_nu_scale: &Vec3,
) -> Mat3 {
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

/// Adds sensor noise to `meas` and rounds to the quantisation steps (yaw and yaw rate steps
/// are configured in degrees).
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
            *v = q * math::round(*v / q);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    /// On a slowly varying plant (no delay, no current, small persistently exciting input
    /// changes around a steady cruise) the estimator of eq 17 learns the plant's true
    /// one-sample Jacobian: compare Φ̂ with finite differences of the plant itself.
    #[test]
    fn estimated_pjm_agrees_with_the_true_jacobian_on_a_slowly_varying_plant() {
        use crate::control::pjm::PjmEstimator;
        use crate::control::ResetConfig;
        let v = VehicleConfig::t_sea_i();
        let plant = Plant::new(v);
        let ts = 0.1;
        let tau_s = v.tau_max_vec();
        // Per-sample normalisation: the true Φ is of order one on every axis.
        let nu_s = tau_s.component_div(&v.mass_diag()) * ts;
        let inv_nu = nu_s.map(|x| 1.0 / x);
        let reset = ResetConfig {
            beta1: 1e-3,
            beta2: 10.0,
            alpha: 1e4,
            enabled: true,
            learn_couplings: true,
        };
        let mut est = PjmEstimator::new(
            1.0,
            0.8,
            reset,
            crate::control::pjm::EstimatorDisturbance::Trend,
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
}
