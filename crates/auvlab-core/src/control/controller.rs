//! The extension point for controllers: the [`Controller`] trait, what a controller is built
//! from ([`BuildContext`]) and what the lab knows about it ([`ControllerSpec`]). The list of
//! controllers is [`super::registry`].
//!
//! A controller works in the normalised units of [`super`]: it receives x̄(k) (what the lane
//! believes the velocity is, ν ⊘ ν_s) and the velocity references x̄_d(k+1), …, x̄_d(k+H) of
//! the shared guidance, and returns ū(k) = τ ⊘ τ_s within ±`u_limit`.

use super::{ControllersConfig, ResetMask};
use crate::plant::VehicleConfig;
use crate::{Mat3, Vec3};

/// A data-driven controller's view of its pseudo-Jacobian estimate at one sample (normalised
/// units), recorded and plotted beside the plant's true Jacobian.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PjmView {
    /// Φ̂(k).
    pub phi: Mat3,
    /// Φ̂(k+1) as predicted (Φ̂(k) where nothing is predicted).
    pub phi_pred: Mat3,
    /// Disturbance estimate f̂_d(k) (eq 12).
    pub f_d: Vec3,
    /// Which elements of Φ̂(k) the reset rules put back (bit 3i + j).
    pub resets: ResetMask,
}

/// What every [`Controller`] gets for free from `Clone + 'static`: a boxed copy (a
/// simulation can be cloned, e.g. by the step-by-step view) and its concrete type (for views
/// that show a controller's internals).
pub trait ControllerBase {
    /// A boxed copy.
    fn clone_box(&self) -> Box<dyn Controller>;
    /// The concrete type.
    fn as_any(&self) -> &dyn std::any::Any;
}

impl<T: Controller + Clone + 'static> ControllerBase for T {
    fn clone_box(&self) -> Box<dyn Controller> {
        Box::new(self.clone())
    }

    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}

/// One controller of the lab (a `Clone` type; see [`ControllerBase`]). Implementations must
/// be deterministic, allocate nothing in [`Controller::step`] and never read a clock.
pub trait Controller: ControllerBase + std::fmt::Debug + Send + Sync {
    /// How many velocity references [`Controller::step`] reads: 1 for x̄_d(k+1) alone, N for
    /// a predictive law. At most [`super::MAX_N`].
    fn horizon(&self) -> usize;

    /// One sample: normalised velocity `x` = x̄(k) and references `refs[i−1]` = x̄_d(k+i),
    /// i = 1..=[`Controller::horizon`], give the normalised input ū(k), within ±`u_limit`.
    fn step(&mut self, x: &Vec3, refs: &[Vec3]) -> Vec3;

    /// The PJM estimate after the last step, for controllers that have one.
    fn pjm(&self) -> Option<PjmView> {
        None
    }

    /// Φ̂(k) alone (the `phi` of [`Controller::pjm`]): all a lane needs each sample when it
    /// records neither series nor PJM metrics, without assembling the whole view.
    fn pjm_phi(&self) -> Option<Mat3> {
        self.pjm().map(|v| v.phi)
    }

    /// Told, after [`Controller::step`], the input ū(k) the lane commands (normalised, after
    /// the actuator clamp): for controllers that keep a model of the plant.
    fn commanded(&mut self, _u: &Vec3) {}

    /// Why it cannot go on, once it cannot (a script controller's runtime error, say "script
    /// controller 'X': runtime error at sample k: …"): the lane then stops with that reason
    /// ([`crate::divergence::script_error`]). Built-ins never fail.
    fn failure(&self) -> Option<&str> {
        None
    }
}

impl Clone for Box<dyn Controller> {
    fn clone(&self) -> Self {
        self.clone_box()
    }
}

/// What a controller is built from: the shared parameters and what the lane knows about the
/// plant and the loop.
#[derive(Clone, Copy, Debug)]
pub struct BuildContext<'a> {
    /// The shared controller parameters (config key `controllers`).
    pub params: &'a ControllersConfig,
    /// Normalised input limit τ_max ⊘ τ_s (1 on every axis by default).
    pub u_limit: Vec3,
    /// Sample time T_s in s.
    pub sample_time: f64,
    /// Output scale ν_s (m/s, m/s, rad/s): x̄ = ν ⊘ ν_s.
    pub nu_scale: Vec3,
    /// Input scale τ_s (N, N, N·m): ū = τ ⊘ τ_s.
    pub tau_scale: Vec3,
    /// The step factor each input's law runs with, [ρ_u, ρ_v, ρ_r]: ρ on every axis, or the
    /// delay-detuned ρ (`controllers.detune_for_delay`) for MFAC and MFAPC.
    pub step_factors: Vec3,
    /// The nominal vehicle the observer holds (the true design model with the observer's
    /// model mismatch δ): what a model-based design may know of the plant.
    pub nominal: &'a VehicleConfig,
    /// The measurement delay the observer assumes, in samples.
    pub assumed_measurement_delay: usize,
    /// The input (actuation) delay, in samples.
    pub input_delay: usize,
    /// The surge speed the design linearises about (m/s): the reference path's mean speed.
    pub operating_speed: f64,
    /// Whether the guidance's sway reference makes the sway error a function of the last
    /// command alone (`guidance.sway_reference = drift`: v_d − v̂ = −v_τ(F_v(k−1))), so that
    /// a model-based design sees no vehicle dynamics and no delay on that axis.
    pub sway_error_from_command: bool,
}

/// Everything the lab needs to know about one controller.
#[derive(Clone, Copy, Debug)]
pub struct ControllerSpec {
    /// The short name in tables, legends and JSON (e.g. "FMFAPC").
    pub name: &'static str,
    /// Key in `controllers.enabled` (lower case, e.g. "fmfapc").
    pub key: &'static str,
    /// One line: what it is, with equation numbers.
    pub description: &'static str,
    /// Line colour in the dashboard and the figures (sRGB).
    pub colour: [u8; 3],
    /// Whether the lane feeds it the fuzzy state observer's estimate (FMFAPC) instead of the
    /// delayed measurement.
    pub uses_observer: bool,
    /// Whether it runs when a config does not say (the paper's three do; the references are
    /// switched on by hand).
    pub enabled_by_default: bool,
    /// Whether it is one of the paper's controllers (with a row in its Tables 3 and 4).
    pub from_paper: bool,
    /// Builds it for one lane.
    pub build: fn(&BuildContext) -> Box<dyn Controller>,
}
