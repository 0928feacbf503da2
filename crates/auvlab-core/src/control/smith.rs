//! The textbook delay compensator (O. J. M. Smith, 1957) around the PI of [`super::pi`]: the
//! PI is fed the delayed measurement corrected by what a model says happened during the
//! delay,
//!
//! ```text
//! ν̂(k) = ν_meas(k) + ν_m(k) − ν_m(k − D),
//! ```
//!
//! where ν_m is the velocity of a delay-free model driven by the commanded τ, and
//! D = (measurement delay the observer assumes + input delay) in samples. The model is the
//! observer's nominal vehicle (the same δ model error, [`VehicleConfig::mismatched`]), the full
//! nonlinear eq 2 in still water: the current, like every other disturbance, reaches the PI
//! only through the measurement. The PI's gains are SIMC's for the delay-free loop with the
//! same closed-loop time constant as the plain PI ([`SimcTuning::behind_predictor`]), so
//! the two differ only in where the delay is. On the sway axis under the drift sway
//! reference the error does not involve the measurement at all ([`super::pi`]), so there is
//! no delay to compensate and the correction is left out. Not in the paper; off by default.

use super::controller::{BuildContext, Controller, ControllerSpec};
use super::pi::{Pi, SimcTuning};
use crate::plant::{CurrentSample, Plant, PlantState, VehicleConfig};
use crate::Vec3;

/// Smith-PI in the controller list.
pub const SPEC: ControllerSpec = ControllerSpec {
    name: "Smith-PI",
    key: "smith_pi",
    description: "the PI with a Smith predictor on the observer's nominal model",
    colour: [255, 127, 14],
    uses_observer: false,
    enabled_by_default: false,
    from_paper: false,
    build: |ctx: &BuildContext| Box::new(SmithPi::new(ctx)),
};

/// A PI behind a Smith predictor.
#[derive(Clone, Debug)]
pub struct SmithPi {
    pi: Pi,
    model: Plant,
    model_state: PlantState,
    /// ν_m(k − D), …, ν_m(k) in a ring; `head` holds ν_m(k).
    model_nu: Vec<Vec3>,
    head: usize,
    tau_scale: Vec3,
    /// 1/ν_s on the axes the predictor corrects, 0 on the others.
    correct: Vec3,
    ts: f64,
}

impl SmithPi {
    /// The predictor and its PI for a lane described by `ctx`.
    pub fn new(ctx: &BuildContext) -> Self {
        let d = ctx.assumed_measurement_delay + ctx.input_delay;
        Self {
            pi: Pi::new(&SimcTuning::behind_predictor(ctx), ctx),
            model: Plant::new(*ctx.nominal),
            model_state: PlantState::default(),
            model_nu: vec![Vec3::zeros(); d + 1],
            head: 0,
            tau_scale: ctx.tau_scale,
            correct: Vec3::new(
                1.0 / ctx.nu_scale.x,
                if ctx.sway_error_from_command {
                    0.0
                } else {
                    1.0 / ctx.nu_scale.y
                },
                1.0 / ctx.nu_scale.z,
            ),
            ts: ctx.sample_time,
        }
    }

    /// The PI inside.
    pub fn pi(&self) -> &Pi {
        &self.pi
    }

    /// The predictor's correction ν_m(k) − ν_m(k − D), normalised (0 on an axis it does not
    /// correct).
    pub fn correction(&self) -> Vec3 {
        let oldest = (self.head + 1) % self.model_nu.len();
        (self.model_nu[self.head] - self.model_nu[oldest]).component_mul(&self.correct)
    }

    /// The delay-free model's vehicle.
    pub fn model(&self) -> &VehicleConfig {
        self.model.params()
    }
}

impl Controller for SmithPi {
    fn horizon(&self) -> usize {
        1
    }

    fn step(&mut self, x: &Vec3, refs: &[Vec3]) -> Vec3 {
        let predicted = x + self.correction();
        self.pi.control(&predicted, &refs[0])
    }

    fn commanded(&mut self, u: &Vec3) {
        let tau = u.component_mul(&self.tau_scale);
        self.model_state =
            self.model
                .step(&self.model_state, &tau, &CurrentSample::default(), self.ts);
        self.head = (self.head + 1) % self.model_nu.len();
        self.model_nu[self.head] = self.model_state.nu;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::ControllersConfig;

    #[test]
    fn on_its_own_model_the_prediction_is_the_undelayed_velocity() {
        let (p, v) = (ControllersConfig::default(), VehicleConfig::t_sea_i());
        let ctx = BuildContext {
            params: &p,
            u_limit: Vec3::repeat(1.0),
            sample_time: 0.1,
            nu_scale: Vec3::repeat(1.0),
            tau_scale: v.tau_max_vec(),
            step_factors: Vec3::repeat(p.rho),
            nominal: &v,
            assumed_measurement_delay: 5,
            input_delay: 0,
            operating_speed: 0.5,
            sway_error_from_command: false,
        };
        let mut c = SmithPi::new(&ctx);
        let plant = Plant::new(v);
        let mut s = PlantState::default();
        let mut past = [s.nu; 6];
        for k in 0..300 {
            let measured = past[k % 6];
            let u = c.step(&measured, &[Vec3::new(0.4, 0.0, 0.02)]);
            // The prediction equals the plant's velocity now (no model error, no current).
            assert!((measured + c.correction() - s.nu).norm() < 1e-9, "k = {k}");
            c.commanded(&u);
            s = plant.step(
                &s,
                &u.component_mul(&v.tau_max_vec()),
                &CurrentSample::default(),
                0.1,
            );
            past[k % 6] = s.nu;
        }
    }
}
