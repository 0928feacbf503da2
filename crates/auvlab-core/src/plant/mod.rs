//! The 3-DOF horizontal-plane AUV model of the paper's §2.1 (eqs 2–3), with ocean current.
//!
//! Kinetics (eq 2, written with the current as in Fossen 2011, §10.3):
//!
//! ```text
//! M_RB ν̇ + C_RB(ν) ν + M_A ν̇_r + C_A(ν_r) ν_r + D(ν_r) ν_r = τ,   ν_r = ν − ν_c
//! η̇ = J(ψ) ν                                                       (eq 3)
//! ```
//!
//! ν is the velocity over ground in the body frame and ν_c = Jᵀ(ψ)[V_cx, V_cy, 0]ᵀ the
//! current in the body frame. M = M_RB + M_A = diag(m − X_u̇, m − Y_v̇, I_z − N_ṙ),
//! C = C_RB + C_A and D = diag(−X_u − X_|u|u|u|, −Y_v − Y_|v|v|v|, −N_r − N_|r|r|r|) have exactly
//! the paper's structure (eq 2); with no current they reduce to the paper's
//! `M ν̇ + C(ν)ν + D(ν)ν = τ`. Hydrodynamic forces act on the velocity relative to the water,
//! rigid-body terms on the velocity over ground; with a constant current this is the
//! relative-velocity formulation, and a slowly varying current adds the `M_A ν̇_c` term.
//!
//! The vehicle's coefficients and actuator limits are [`VehicleConfig`] (`plant/vehicle.rs`);
//! this file integrates them.

use serde::{Deserialize, Serialize};

use super::math;
use super::{Vec2, Vec3};

mod vehicle;

pub use vehicle::VehicleConfig;

/// Position/heading η = [x, y, ψ] (m, m, rad; inertial) and velocity ν = [u, v, r]
/// (m/s, m/s, rad/s; body frame, over ground) of the vehicle.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PlantState {
    /// η = [x, y, ψ]: inertial position in m and heading in rad (not wrapped: it is continuous).
    pub eta: Vec3,
    /// ν = [u, v, r]: body-frame velocity over ground in m/s, m/s, rad/s.
    pub nu: Vec3,
}

/// The current over one sample: inertial velocity at its start and its rate of change.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CurrentSample {
    /// Current velocity [V_cx, V_cy] in the inertial frame at the start of the sample, m/s.
    pub velocity: Vec2,
    /// Its time derivative over the sample (piecewise linear), m/s².
    pub rate: Vec2,
}

/// The true plant: a vehicle integrated with fixed-step RK4.
#[derive(Clone, Debug)]
pub struct Plant {
    params: VehicleConfig,
    mass: Vec3,
    inv_mass: Vec3,
}

/// Largest RK4 substep measured in units of the fastest local time constant. RK4 on
/// y' = −y/T is stable up to h/T ≈ 2.8 and accurate to ~1e-4 per step at h/T = 0.5.
const MAX_STEP_OVER_TIME_CONSTANT: f64 = 0.5;
/// Upper bound on substeps per sample (bounds work for extreme user inputs).
const MAX_SUBSTEPS: usize = 64;

impl Plant {
    /// A plant with these (true) parameters.
    pub fn new(params: VehicleConfig) -> Self {
        let mass = params.mass_diag();
        Self {
            params,
            mass,
            inv_mass: Vec3::new(1.0 / mass.x, 1.0 / mass.y, 1.0 / mass.z),
        }
    }

    /// The parameters this plant integrates.
    pub fn params(&self) -> &VehicleConfig {
        &self.params
    }

    /// Time derivatives (η̇, ν̇) at state `s`, input `tau` (N, N, N·m) and current velocity
    /// `vc` with rate `vc_rate` (inertial, m/s and m/s²).
    pub fn derivative(
        &self,
        s: &PlantState,
        tau: &Vec3,
        vc: &Vec2,
        vc_rate: &Vec2,
    ) -> (Vec3, Vec3) {
        let (sn, cs) = math::sin_cos(s.eta.z);
        self.derivative_at(s, sn, cs, tau, vc, vc_rate)
    }

    /// [`Plant::derivative`] with sin ψ and cos ψ supplied by the caller.
    fn derivative_at(
        &self,
        s: &PlantState,
        sn: f64,
        cs: f64,
        tau: &Vec3,
        vc: &Vec2,
        vc_rate: &Vec2,
    ) -> (Vec3, Vec3) {
        let p = &self.params;
        let (u, v, r) = (s.nu.x, s.nu.y, s.nu.z);
        // Current in the body frame, ν_c = Rᵀ(ψ) V_c, and its body-frame rate.
        let uc = cs * vc.x + sn * vc.y;
        let vcb = -sn * vc.x + cs * vc.y;
        let uc_dot = r * vcb + cs * vc_rate.x + sn * vc_rate.y;
        let vc_dot = -r * uc - sn * vc_rate.x + cs * vc_rate.y;
        let (ur, vr) = (u - uc, v - vcb);
        let nu_r = Vec3::new(ur, vr, r);
        let m = p.mass;
        let (ma_u, ma_v) = (-p.x_udot, -p.y_vdot);
        // C_RB(ν)ν + C_A(ν_r)ν_r; their sum at ν_r = ν is the paper's C(ν)ν.
        let coriolis = Vec3::new(
            -m * v * r - ma_v * vr * r,
            m * u * r + ma_u * ur * r,
            (m * v * u - m * u * v) + (ma_v * vr * ur - ma_u * ur * vr),
        );
        let damping = p.damping_diag(&nu_r).component_mul(&nu_r);
        let added_mass_current = Vec3::new(ma_u * uc_dot, ma_v * vc_dot, 0.0);
        let nu_dot = (tau - coriolis - damping + added_mass_current).component_mul(&self.inv_mass);
        let eta_dot = Vec3::new(cs * u - sn * v, sn * u + cs * v, r);
        (eta_dot, nu_dot)
    }

    /// Number of RK4 substeps for a sample of `h` seconds from state `s`: enough that each
    /// substep is at most half the fastest local time constant of the damping,
    /// M_ii / (∂(D_ii(ν_r) ν_r,i)/∂ν_r,i).
    pub fn substeps(&self, s: &PlantState, vc: &Vec2, h: f64) -> usize {
        let (sn, cs) = math::sin_cos(s.eta.z);
        self.substeps_at(s, sn, cs, vc, h)
    }

    fn substeps_at(&self, s: &PlantState, sn: f64, cs: f64, vc: &Vec2, h: f64) -> usize {
        let nu_r = Vec3::new(
            s.nu.x - (cs * vc.x + sn * vc.y),
            s.nu.y - (-sn * vc.x + cs * vc.y),
            s.nu.z,
        );
        // Local rate of the quadratic term is 2·|X_|u|u||u|, hence the factor 2.
        let p = &self.params;
        let rates = Vec3::new(
            (-p.x_u - 2.0 * p.x_uu * nu_r.x.abs()) * self.inv_mass.x,
            (-p.y_v - 2.0 * p.y_vv * nu_r.y.abs()) * self.inv_mass.y,
            (-p.n_r - 2.0 * p.n_rr * nu_r.z.abs()) * self.inv_mass.z,
        );
        let fastest = rates.max();
        let n = math::ceil(h * fastest / MAX_STEP_OVER_TIME_CONSTANT);
        if n.is_finite() && n >= 1.0 {
            (n as usize).min(MAX_SUBSTEPS)
        } else {
            1
        }
    }

    /// Advances `s` by `h` seconds under constant input `tau`, the current varying linearly
    /// over the interval as `current` says. Classic RK4 with the substep count of
    /// [`Plant::substeps`], chosen from the state at the start of the sample.
    pub fn step(&self, s: &PlantState, tau: &Vec3, current: &CurrentSample, h: f64) -> PlantState {
        let (sn, cs) = math::sin_cos(s.eta.z);
        let n = self.substeps_at(s, sn, cs, &current.velocity, h);
        let dt = h / n as f64;
        let mut x = self.rk4_at(s, sn, cs, tau, current, 0.0, dt);
        for i in 1..n {
            x = self.rk4(&x, tau, current, i as f64 * dt, dt);
        }
        x
    }

    /// One RK4 step of length `dt` starting `t0` seconds into the sample.
    fn rk4(
        &self,
        s: &PlantState,
        tau: &Vec3,
        current: &CurrentSample,
        t0: f64,
        dt: f64,
    ) -> PlantState {
        let (s0, c0) = math::sin_cos(s.eta.z);
        self.rk4_at(s, s0, c0, tau, current, t0, dt)
    }

    /// [`Plant::rk4`] with sin ψ and cos ψ of the start state supplied.
    #[allow(clippy::too_many_arguments)]
    fn rk4_at(
        &self,
        s: &PlantState,
        s0: f64,
        c0: f64,
        tau: &Vec3,
        current: &CurrentSample,
        t0: f64,
        dt: f64,
    ) -> PlantState {
        let vc_at = |t: f64| current.velocity + current.rate * t;
        // The stage headings differ from ψ by small angles: rotate sin/cos instead of
        // evaluating them four times (exact to round-off, see `math::sin_cos_small`).
        let f = |x: &PlantState, t: f64| {
            let (sn, cs) = math::rotate_sin_cos(s0, c0, x.eta.z - s.eta.z);
            self.derivative_at(x, sn, cs, tau, &vc_at(t), &current.rate)
        };
        let add = |x: &PlantState, k: &(Vec3, Vec3), a: f64| PlantState {
            eta: x.eta + k.0 * a,
            nu: x.nu + k.1 * a,
        };
        let k1 = self.derivative_at(s, s0, c0, tau, &vc_at(t0), &current.rate);
        let k2 = f(&add(s, &k1, dt / 2.0), t0 + dt / 2.0);
        let k3 = f(&add(s, &k2, dt / 2.0), t0 + dt / 2.0);
        let k4 = f(&add(s, &k3, dt), t0 + dt);
        PlantState {
            eta: s.eta + (k1.0 + (k2.0 + k3.0) * 2.0 + k4.0) * (dt / 6.0),
            nu: s.nu + (k1.1 + (k2.1 + k3.1) * 2.0 + k4.1) * (dt / 6.0),
        }
    }

    /// Kinetic energy ½ νᵀ M ν in J (with no current, ν is also the velocity through water).
    pub fn kinetic_energy(&self, nu: &Vec3) -> f64 {
        0.5 * (self.mass.component_mul(nu)).dot(nu)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn still() -> CurrentSample {
        CurrentSample::default()
    }

    fn run(
        plant: &Plant,
        mut s: PlantState,
        tau: Vec3,
        current: CurrentSample,
        h: f64,
        n: usize,
    ) -> PlantState {
        for _ in 0..n {
            s = plant.step(&s, &tau, &current, h);
        }
        s
    }

    #[test]
    fn steady_surge_speed_is_the_drag_balance() {
        let plant = Plant::new(VehicleConfig::t_sea_i());
        let f = 2.0;
        let s = run(
            &plant,
            PlantState::default(),
            Vec3::new(f, 0.0, 0.0),
            still(),
            0.1,
            6000,
        );
        let expect = plant.params().steady_surge_speed(f);
        assert!((s.nu.x - expect).abs() < 1e-6, "{} vs {expect}", s.nu.x);
        let p = plant.params();
        let drag = -p.x_u * s.nu.x - p.x_uu * s.nu.x * s.nu.x;
        assert!((drag - f).abs() < 1e-5);
    }

    #[test]
    fn with_no_thrust_the_vehicle_drifts_with_the_current() {
        let plant = Plant::new(VehicleConfig::t_sea_i());
        let current = CurrentSample {
            velocity: Vec2::new(0.14, 0.2),
            rate: Vec2::zeros(),
        };
        let s0 = PlantState {
            eta: Vec3::new(0.0, 0.0, 0.3),
            ..Default::default()
        };
        let s = run(&plant, s0, Vec3::zeros(), current, 0.1, 20_000);
        let (sn, cs) = math::sin_cos(s.eta.z);
        let ground = Vec2::new(cs * s.nu.x - sn * s.nu.y, sn * s.nu.x + cs * s.nu.y);
        assert!(
            (ground - current.velocity).norm() < 1e-3,
            "ground velocity {ground:?}"
        );
    }

    #[test]
    fn kinetic_energy_decays_without_thrust_or_current() {
        let plant = Plant::new(VehicleConfig::t_sea_i());
        let mut s = PlantState {
            nu: Vec3::new(1.0, 0.2, 0.3),
            ..Default::default()
        };
        let mut e = plant.kinetic_energy(&s.nu);
        for _ in 0..500 {
            s = plant.step(&s, &Vec3::zeros(), &still(), 0.1);
            let e2 = plant.kinetic_energy(&s.nu);
            assert!(e2 < e, "energy rose from {e} to {e2}");
            e = e2;
        }
    }

    #[test]
    fn rk4_error_falls_about_sixteenfold_when_the_step_halves() {
        // A single RK4 step (no substeps) on a smooth manoeuvre, compared with a fine solution.
        let plant = Plant::new(VehicleConfig::t_sea_i());
        let s0 = PlantState {
            eta: Vec3::new(0.0, 0.0, 0.1),
            nu: Vec3::new(0.8, 0.02, 0.05),
        };
        let tau = Vec3::new(3.0, 1.0, 0.5);
        let c = CurrentSample {
            velocity: Vec2::new(0.1, 0.2),
            rate: Vec2::zeros(),
        };
        let horizon = 0.4;
        let integrate = |h: f64| {
            let n = (horizon / h).round() as usize;
            let mut s = s0;
            for i in 0..n {
                s = plant.rk4(&s, &tau, &c, i as f64 * h, h);
            }
            s
        };
        let reference = integrate(horizon / 4096.0);
        let err = |h: f64| {
            let s = integrate(h);
            (s.eta - reference.eta).norm() + (s.nu - reference.nu).norm()
        };
        let (e1, e2) = (err(0.1), err(0.05));
        let ratio = e1 / e2;
        assert!((12.0..20.0).contains(&ratio), "ratio {ratio} ({e1} / {e2})");
    }

    /// Issue 16 set "within 1e-6 m and 1e-6 rad of a fine-step RK4 reference over a whole comb
    /// run" as the bar for a new integrator. This measures today's against it: the comb run's
    /// own inputs and current, replayed open loop. Replayed with [`Plant::step`] they give the
    /// run's path bit for bit; replayed with 16 RK4 substeps a sample (h⁴: 16⁴ times closer to
    /// the exact solution) they give the reference.
    /// The distance is millimetres, not 1e-6 m (README, Benchmarks): one RK4 step per sample
    /// is what the substep rule chooses almost everywhere, and RK4's error falls with h⁴, so
    /// 1e-6 m would take about 8 substeps a sample.
    #[test]
    fn issue16_comb_replay_stays_within_3_mm_and_2e4_rad_of_a_fine_step_reference() {
        use crate::config::Config;
        use crate::current::CurrentProcess;
        use crate::sim::Simulation;
        use crate::trajectory::Preset;
        let cfg = Config::preset(Preset::Comb);
        assert_eq!(
            cfg.delay.input_seconds, 0.0,
            "the inputs recorded are the ones applied"
        );
        let plant = Plant::new(cfg.plant.true_vehicle());
        let ts = cfg.simulation.sample_time;
        let run = Simulation::new(&cfg).unwrap().run();
        let (mut worst_m, mut worst_rad) = (0.0f64, 0.0f64);
        for lane in &run.lanes {
            let series = &lane.series;
            let mut current = CurrentProcess::new(&cfg.current, cfg.simulation.seed);
            let start = PlantState {
                eta: Vec3::from(series.eta[0]),
                nu: Vec3::from(series.nu[0]),
            };
            let (mut own, mut fine) = (start, start);
            for k in 0..series.len() - 1 {
                let c = current.advance(ts);
                let tau = Vec3::from(series.tau[k]);
                own = plant.step(&own, &tau, &c, ts);
                for i in 0..16 {
                    fine = plant.rk4(&fine, &tau, &c, i as f64 * ts / 16.0, ts / 16.0);
                }
                assert_eq!(
                    own.eta,
                    Vec3::from(series.eta[k + 1]),
                    "{:?} replay",
                    lane.controller
                );
                worst_m = worst_m.max((own.eta.xy() - fine.eta.xy()).norm());
                worst_rad = worst_rad.max((own.eta.z - fine.eta.z).abs());
            }
        }
        assert!(
            worst_m < 3e-3 && worst_rad < 2e-4,
            "{worst_m} m, {worst_rad} rad"
        );
    }
}
