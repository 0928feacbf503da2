//! A classical reference: a PI controller on each velocity axis, tuned by a written rule from
//! the nominal model, with anti-windup. It answers "is FMFAPC better than what a control
//! engineer would have done anyway?". Not in the paper; off by default.
//!
//! # Model and tuning rule
//!
//! Each decoupled axis of eq 2 (Coriolis terms dropped, the damping linearised by its tangent
//! at the operating point ν₀ = [u₀, 0, 0], u₀ = the reference path's mean speed) is a first
//! order lag with dead time:
//!
//! ```text
//! G_i(s) = K_i e^{−θ s} / (T_i s + 1),  K_i = 1/d_i,  T_i = M_ii/d_i,
//! d_i = −(linear damping) − 2·(quadratic damping)·|ν₀,i|
//! ```
//!
//! on the nominal vehicle the observer holds (mass and damping with its model error δ), and
//! θ = (measurement delay the observer assumes + input delay)·T_s + T_s/2 (the zero-order
//! hold's half sample). The gains are Skogestad's SIMC rules for such a plant (Skogestad,
//! "Simple analytic rules for model reduction and PID controller tuning", J. Process Control
//! 13, 2003, eqs 20–21):
//!
//! ```text
//! K_c = T / (K (τ_c + θ)),   T_I = min(T, 4 (τ_c + θ)),   τ_c = f·θ
//! ```
//!
//! with Skogestad's "tight control" choice f = 1 (config `controllers.pi.tau_c_factor`). No
//! gain was tried against the other controllers. The T-SEA I (as the observer's model, masses
//! × 1.2) with the 1.2 s delay gets K_c ≈ 32 N/(m/s) in surge and 22 N·m/(rad/s) in yaw
//! (68 N/(m/s) in sway under `track`).
//!
//! The rule is applied to the loop each axis really closes, and with the shared guidance's
//! default sway reference (`guidance.sway_reference = drift`) the sway loop is not the
//! vehicle's sway axis: v_d = v̂ − v_τ(F_v(k−1)), so the sway error v_d − v̂ = −v_τ(F_v(k−1))
//! is a static function of the last command, whatever the measurement says. That process is
//! K = 1/(−Y_v) with T = 0 and θ = T_s, for which SIMC's rule is an integral controller,
//! K_I = K_c/T_I = 1/(K (τ_c + θ)), K_c = 0 (with τ_c = θ it halves the sway thrust each
//! sample). The vehicle's sway-axis gains (K_c = 68) on that loop would flip F_v from one
//! limit to the other every sample, since K_c·K > 1. With `track` the sway axis is the
//! vehicle's, as surge and yaw.
//!
//! # Law
//!
//! Position form, per axis, in SI units: τ(k) = K_c e(k) + K_I I(k), e = ν_d(k+1) − ν̂(k),
//! I(k) = I(k−1) + T_s e(k). Anti-windup by conditional integration: the integral does not
//! grow while the output is at the actuator limit and the error pushes it further.

use super::controller::{BuildContext, Controller, ControllerSpec};
use crate::plant::VehicleConfig;
use crate::Vec3;

/// PI in the controller list.
pub const SPEC: ControllerSpec = ControllerSpec {
    name: "PI",
    key: "pi",
    description: "PI per velocity axis with anti-windup, SIMC-tuned on the nominal model",
    colour: [148, 103, 189],
    uses_observer: false,
    enabled_by_default: false,
    from_paper: false,
    build: |ctx: &BuildContext| Box::new(Pi::new(&SimcTuning::plain(ctx), ctx)),
};

/// Settings of the PI references (config key `controllers.pi`).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PiConfig {
    /// f = τ_c/θ > 0: the SIMC closed-loop time constant τ_c as a multiple of the loop's dead
    /// time θ. Default (see the parameter table; Skogestad's "tight control"); larger is slower and more robust.
    pub tau_c_factor: f64,
}

impl Default for PiConfig {
    fn default() -> Self {
        Self { tau_c_factor: 1.0 }
    }
}

/// First-order-plus-dead-time model of one axis and the SIMC gains for it (SI units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisTuning {
    /// Steady-state gain K (m/s per N, or rad/s per N·m).
    pub gain: f64,
    /// Time constant T in s.
    pub time_constant: f64,
    /// Dead time θ the PI sees inside its loop, in s.
    pub dead_time: f64,
    /// Closed-loop time constant τ_c in s.
    pub tau_c: f64,
    /// Proportional gain K_c (N per m/s, or N·m per rad/s).
    pub kc: f64,
    /// Integral gain K_I = K_c/T_I (N per m, or N·m per rad).
    pub ki: f64,
}

impl AxisTuning {
    /// SIMC's PI for K e^{−θs}/(T s + 1) and closed-loop time constant `tau_c`; for T = 0 an
    /// integral controller.
    pub fn simc(gain: f64, time_constant: f64, dead_time: f64, tau_c: f64) -> Self {
        let lag = tau_c + dead_time;
        let ti = time_constant.min(4.0 * lag);
        let kc = time_constant / (gain * lag);
        Self {
            gain,
            time_constant,
            dead_time,
            tau_c,
            kc,
            // K_c/T_I, written so that T → 0 (where both vanish) has its limit 1/(K (τ_c + θ)).
            ki: if time_constant <= 4.0 * lag {
                1.0 / (gain * lag)
            } else {
                kc / ti
            },
        }
    }

    /// Integral time T_I = K_c/K_I in s (0 for an integral controller).
    pub fn ti(&self) -> f64 {
        self.kc / self.ki
    }
}

/// SIMC tuning of the three velocity axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimcTuning {
    /// Surge, sway, yaw.
    pub axes: [AxisTuning; 3],
}

impl SimcTuning {
    /// Tuning of a PI that sees the whole loop delay θ (no predictor).
    pub fn plain(ctx: &BuildContext) -> Self {
        let theta = loop_delay(ctx);
        Self::new(ctx, theta, theta)
    }

    /// Tuning of a PI behind a Smith predictor: the same closed-loop time constant
    /// τ_c = f·θ as [`SimcTuning::plain`], but only the zero-order hold's half sample is
    /// left inside the loop (the predictor takes the modelled delay out).
    pub fn behind_predictor(ctx: &BuildContext) -> Self {
        Self::new(ctx, 0.5 * ctx.sample_time, loop_delay(ctx))
    }

    fn new(ctx: &BuildContext, in_loop_delay: f64, design_delay: f64) -> Self {
        let f = ctx.params.pi.tau_c_factor;
        let (m, d) = linearised_axes(ctx.nominal, ctx.operating_speed);
        let axes = [0, 1, 2].map(|i| {
            if i == 1 && ctx.sway_error_from_command {
                let theta = ctx.sample_time;
                return AxisTuning::simc(1.0 / d[i], 0.0, theta, f * theta);
            }
            AxisTuning::simc(1.0 / d[i], m[i] / d[i], in_loop_delay, f * design_delay)
        });
        Self { axes }
    }
}

/// θ in s: the delay the observer assumes on the measurement, the input delay and half a
/// sample for the hold.
fn loop_delay(ctx: &BuildContext) -> f64 {
    (ctx.assumed_measurement_delay + ctx.input_delay) as f64 * ctx.sample_time
        + 0.5 * ctx.sample_time
}

/// Diagonal of M and the tangent damping at ν₀ = [u₀, 0, 0].
fn linearised_axes(v: &VehicleConfig, u0: f64) -> (Vec3, Vec3) {
    let d = Vec3::new(-v.x_u - 2.0 * v.x_uu * u0.abs(), -v.y_v, -v.n_r);
    // A vehicle without linear damping has no tangent at 0: keep the lag finite.
    (v.mass_diag(), d.map(|x| x.max(1e-3)))
}

/// The PI controller, in normalised units at its interface and SI units inside.
#[derive(Clone, Debug)]
pub struct Pi {
    kc: Vec3,
    ki: Vec3,
    nu_scale: Vec3,
    inv_tau_scale: Vec3,
    u_limit: Vec3,
    ts: f64,
    integral: Vec3,
    tuning: SimcTuning,
}

impl Pi {
    /// A PI with the gains of `tuning`, for a lane described by `ctx`.
    pub fn new(tuning: &SimcTuning, ctx: &BuildContext) -> Self {
        Self {
            kc: Vec3::from(tuning.axes.map(|a| a.kc)),
            ki: Vec3::from(tuning.axes.map(|a| a.ki)),
            nu_scale: ctx.nu_scale,
            inv_tau_scale: ctx.tau_scale.map(|v| 1.0 / v),
            u_limit: ctx.u_limit,
            ts: ctx.sample_time,
            integral: Vec3::zeros(),
            tuning: *tuning,
        }
    }

    /// The model and gains it was built with.
    pub fn tuning(&self) -> &SimcTuning {
        &self.tuning
    }

    /// The integral of the error, ∫e dt (m, m, rad).
    pub fn integral(&self) -> &Vec3 {
        &self.integral
    }

    /// One sample of the law (normalised `x` and reference `x_d_next`, normalised output).
    pub fn control(&mut self, x: &Vec3, x_d_next: &Vec3) -> Vec3 {
        let e = (x_d_next - x).component_mul(&self.nu_scale);
        let mut u = Vec3::zeros();
        for i in 0..3 {
            let grown = self.integral[i] + self.ts * e[i];
            let raw = (self.kc[i] * e[i] + self.ki[i] * grown) * self.inv_tau_scale[i];
            let lim = self.u_limit[i];
            let winding_up = raw.abs() > lim && raw.signum() == e[i].signum();
            if !winding_up {
                self.integral[i] = grown;
            }
            let held = (self.kc[i] * e[i] + self.ki[i] * self.integral[i]) * self.inv_tau_scale[i];
            u[i] = held.clamp(-lim, lim);
        }
        u
    }
}

impl Controller for Pi {
    fn horizon(&self) -> usize {
        1
    }

    fn step(&mut self, x: &Vec3, refs: &[Vec3]) -> Vec3 {
        self.control(x, &refs[0])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::ControllersConfig;

    fn context<'a>(p: &'a ControllersConfig, v: &'a VehicleConfig) -> BuildContext<'a> {
        BuildContext {
            params: p,
            u_limit: Vec3::repeat(1.0),
            sample_time: 0.1,
            nu_scale: Vec3::repeat(1.0),
            tau_scale: Vec3::repeat(1.0),
            step_factors: Vec3::repeat(p.rho),
            nominal: v,
            assumed_measurement_delay: 12,
            input_delay: 0,
            operating_speed: 0.5,
            sway_error_from_command: false,
        }
    }

    #[test]
    fn simc_gains_follow_the_written_rule() {
        let (p, v) = (ControllersConfig::default(), VehicleConfig::t_sea_i());
        let t = SimcTuning::plain(&context(&p, &v));
        let sway = t.axes[1];
        // θ = 1.2 + 0.05 s, τ_c = θ; T = (65 + 76.6)/53.3, K = 1/53.3.
        assert!((sway.dead_time - 1.25).abs() < 1e-12);
        let tt = 141.6 / 53.3;
        assert!((sway.kc - tt * 53.3 / 2.5).abs() < 1e-9, "{}", sway.kc);
        assert!((sway.ti() - tt).abs() < 1e-9);
        // Surge is slow (T ≈ 28 s), so T_I = 4(τ_c + θ) = 10 s.
        assert!((t.axes[0].ti() - 10.0).abs() < 1e-9);
        // Behind a predictor only the hold is in the loop: about twice the gain.
        let s = SimcTuning::behind_predictor(&context(&p, &v));
        assert!((s.axes[1].kc - tt * 53.3 / 1.3).abs() < 1e-9);
        // Under the drift sway reference the sway loop is e = −F_v(k−1)/d: integral only,
        // halving F_v each sample.
        let mut drift = context(&p, &v);
        drift.sway_error_from_command = true;
        let sway = SimcTuning::plain(&drift).axes[1];
        assert_eq!(sway.kc, 0.0);
        assert!((sway.ki * 0.1 / 53.3 - 0.5).abs() < 1e-12, "{}", sway.ki);
    }

    #[test]
    fn integral_stops_at_the_limit_and_unwinds_at_once() {
        let (p, v) = (ControllersConfig::default(), VehicleConfig::t_sea_i());
        let ctx = context(&p, &v);
        let mut c = Pi::new(&SimcTuning::plain(&ctx), &ctx);
        for _ in 0..200 {
            let u = c.control(&Vec3::zeros(), &Vec3::new(10.0, 0.0, 0.0));
            assert_eq!(u.x, 1.0);
        }
        let wound = c.integral().x;
        assert!(wound < 1.0, "integral wound up to {wound}");
        // A small negative error takes the output off the limit in one sample.
        let u = c.control(&Vec3::new(0.01, 0.0, 0.0), &Vec3::zeros());
        assert!(u.x < 1.0, "{u}");
    }

    #[test]
    fn removes_a_constant_offset_on_a_first_order_axis() {
        let (p, v) = (ControllersConfig::default(), VehicleConfig::t_sea_i());
        let mut ctx = context(&p, &v);
        ctx.assumed_measurement_delay = 0;
        ctx.u_limit = Vec3::repeat(100.0);
        let mut c = Pi::new(&SimcTuning::plain(&ctx), &ctx);
        // Sway axis of the model the gains were made for, with a constant 2 N disturbance.
        let (m, d) = linearised_axes(&v, 0.5);
        let mut y = 0.0;
        for _ in 0..600 {
            let u = c.control(&Vec3::new(0.0, y, 0.0), &Vec3::new(0.0, 0.02, 0.0));
            y += 0.1 * (u.y - d.y * y + 2.0) / m.y;
        }
        assert!((y - 0.02).abs() < 1e-4, "{y}");
    }
}
