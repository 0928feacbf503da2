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
//! # Coefficients (T-SEA I, paper Table 1)
//!
//! The paper publishes only m = 65 kg, L = 2.14 m, D = 0.22 m and 2.5 kn top speed. The
//! hydrodynamic coefficients are scaled from Prestero's REMUS 100 set (MIT thesis 2001;
//! m = 30.5 kg, L = 1.33 m, D = 0.19 m) with slender-body laws:
//!
//! | symbol | REMUS | law | T-SEA I (here) | unit |
//! |---|---|---|---|---|
//! | m | 30.5 | paper | 65 | kg |
//! | I_z | 3.45 | ∝ m L² | 19.0 | kg·m² |
//! | X_u̇ | −0.930 | ∝ L D² (×2.157) | −2.01 | kg |
//! | Y_v̇ | −35.5 | ∝ L D² (×2.157) | −76.6 | kg |
//! | N_ṙ | −4.88 | ∝ L³ D² (×5.585) | −27.3 | kg·m² |
//! | X_\|u\|u | −1.62 | ∝ D² (×1.341, frontal area) | −2.17 | kg/m |
//! | Y_\|v\|v | −1310 | ∝ L D (×1.863, cross-flow area) | −2440 | kg/m |
//! | N_\|r\|r | −94 | ∝ L⁴ D (×7.761, cross-flow moment) | −730 | kg·m² |
//! | Y_v | Y_uv = −28.6 kg/m | ∝ L D, × U₀ = 1 m/s | −53.3 | kg/s |
//! | N_r | N_ur = −6.15 kg·m | ∝ L³ D, × U₀ = 1 m/s | −29.7 | kg·m²/s |
//! | X_u | — | X_\|u\|u × 0.1 m/s | −0.217 | kg/s |
//!
//! Prestero's model has no linear damping; the paper's D(ν) has linear terms, so the sway
//! and yaw ones are his body-lift terms Y_uv, N_ur linearised at the cruise speed U₀ = 1 m/s,
//! and the surge one a small laminar term (the quadratic drag at 0.1 m/s).
//!
//! # Actuator limits
//!
//! * F_u,max = 3.9 N: the surge drag at 2.5 kn (1.286 m/s) is 3.87 N, so full thrust gives the
//!   paper's top speed (1.29 m/s = 2.51 kn).
//! * F_v,max = 20 N and M_r,max = 14 N·m: a pair of 10 N tunnel thrusters 0.7 m fore and aft of
//!   the centre of gravity, as a docking vehicle carries. The paper's τ has a sway force, so the
//!   model is fully actuated; the limits keep it physical (a 0.2 m/s cross-current cannot be
//!   pushed back with sway force alone: the vehicle has to crab, as a real one does).

use serde::{Deserialize, Serialize};

use super::math;
use super::{Vec2, Vec3};

/// Mass, inertia, hydrodynamic coefficients (SNAME notation, Fossen's signs: added mass and
/// damping derivatives are negative) and actuator limits of a vehicle.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleParams {
    /// Mass m in kg. Default 65 (T-SEA I, Table 1).
    pub mass: f64,
    /// Yaw moment of inertia I_z about the centre of gravity in kg·m². Default 19.0.
    pub inertia_z: f64,
    /// Surge added mass X_u̇ in kg (≤ 0). Default −2.01.
    pub x_udot: f64,
    /// Sway added mass Y_v̇ in kg (≤ 0). Default −76.6.
    pub y_vdot: f64,
    /// Yaw added inertia N_ṙ in kg·m² (≤ 0). Default −27.3.
    pub n_rdot: f64,
    /// Linear surge damping X_u in kg/s (≤ 0). Default −0.217.
    pub x_u: f64,
    /// Linear sway damping Y_v in kg/s (≤ 0). Default −53.3.
    pub y_v: f64,
    /// Linear yaw damping N_r in kg·m²/s (≤ 0). Default −29.7.
    pub n_r: f64,
    /// Quadratic surge damping X_|u|u in kg/m (≤ 0). Default −2.17.
    pub x_uu: f64,
    /// Quadratic sway damping Y_|v|v in kg/m (≤ 0). Default −2440.
    pub y_vv: f64,
    /// Quadratic yaw damping N_|r|r in kg·m² (≤ 0). Default −730.
    pub n_rr: f64,
    /// Actuator limits [F_u, F_v, M_r] in N, N, N·m (> 0). Default [3.9, 20, 14].
    pub tau_max: [f64; 3],
}

impl Default for VehicleParams {
    fn default() -> Self {
        Self::t_sea_i()
    }
}

impl VehicleParams {
    /// The T-SEA I coefficients derived in the module docs.
    pub fn t_sea_i() -> Self {
        Self {
            mass: 65.0,
            inertia_z: 19.0,
            x_udot: -2.01,
            y_vdot: -76.6,
            n_rdot: -27.3,
            x_u: -0.217,
            y_v: -53.3,
            n_r: -29.7,
            x_uu: -2.17,
            y_vv: -2440.0,
            n_rr: -730.0,
            tau_max: [3.9, 20.0, 14.0],
        }
    }

    /// This vehicle with every added-mass coefficient multiplied by `added_mass` and every
    /// damping coefficient by `damping` (plant uncertainty, or an observer's model mismatch).
    pub fn scaled(&self, added_mass: f64, damping: f64) -> Self {
        Self {
            x_udot: self.x_udot * added_mass,
            y_vdot: self.y_vdot * added_mass,
            n_rdot: self.n_rdot * added_mass,
            x_u: self.x_u * damping,
            y_v: self.y_v * damping,
            n_r: self.n_r * damping,
            x_uu: self.x_uu * damping,
            y_vv: self.y_vv * damping,
            n_rr: self.n_rr * damping,
            ..*self
        }
    }

    /// The model an observer with relative model error `delta` holds of this vehicle: mass
    /// m, inertia I_z, every added-mass and every damping coefficient × (1 + δ); thrust as
    /// commanded. For the prediction ν̇ = M⁻¹(τ − C(ν)ν − D(ν)ν) this is an input gain
    /// 1/(1 + δ) off on every axis (−17 % at δ = 0.2; the same as a thrust that is δ
    /// stronger than believed), with the axes' time constants M/D exact. (Scaling the
    /// thrust by 1 + δ as well would cancel the error altogether.)
    pub fn mismatched(&self, delta: f64) -> Self {
        let f = 1.0 + delta;
        Self {
            mass: self.mass * f,
            inertia_z: self.inertia_z * f,
            ..self.scaled(f, f)
        }
    }

    /// Diagonal of M = M_RB + M_A (eq 2): [m − X_u̇, m − Y_v̇, I_z − N_ṙ] in kg, kg, kg·m².
    pub fn mass_diag(&self) -> Vec3 {
        Vec3::new(
            self.mass - self.x_udot,
            self.mass - self.y_vdot,
            self.inertia_z - self.n_rdot,
        )
    }

    /// Diagonal of D(ν_r) (eq 2), positive: [−X_u − X_|u|u|u|, …] at the relative velocity ν_r.
    pub fn damping_diag(&self, nu_r: &Vec3) -> Vec3 {
        Vec3::new(
            -self.x_u - self.x_uu * nu_r.x.abs(),
            -self.y_v - self.y_vv * nu_r.y.abs(),
            -self.n_r - self.n_rr * nu_r.z.abs(),
        )
    }

    /// Actuator limits as a vector.
    pub fn tau_max_vec(&self) -> Vec3 {
        Vec3::from(self.tau_max)
    }

    /// Steady surge speed (m/s) under a constant surge force `f` (N) in still water: the
    /// positive root of −X_u u − X_|u|u u² = f.
    pub fn steady_surge_speed(&self, f: f64) -> f64 {
        steady_speed(-self.x_u, -self.x_uu, f)
    }

    /// Steady sway speed through the water (m/s, with the sign of `f`) that a constant sway
    /// force `f` (N) holds: the root of −Y_v v − Y_|v|v |v| v = f.
    pub fn steady_sway_speed(&self, f: f64) -> f64 {
        steady_speed(-self.y_v, -self.y_vv, f.abs()).copysign(f)
    }

    /// ν_max: the speed each decoupled axis holds at full actuator effort in still water
    /// (m/s, m/s, rad/s): 1.29, 0.080, 0.120 for the T-SEA I.
    pub fn full_effort_speeds(&self) -> Vec3 {
        Vec3::new(
            steady_speed(-self.x_u, -self.x_uu, self.tau_max[0]),
            steady_speed(-self.y_v, -self.y_vv, self.tau_max[1]),
            steady_speed(-self.n_r, -self.n_rr, self.tau_max[2]),
        )
    }
}

/// Positive root of b·x + a·x² = f (linear and quadratic damping against a force).
fn steady_speed(b: f64, a: f64, f: f64) -> f64 {
    if a <= 0.0 {
        return if b > 0.0 { f / b } else { f64::INFINITY };
    }
    (-b + math::sqrt(b * b + 4.0 * a * f)) / (2.0 * a)
}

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
    params: VehicleParams,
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
    pub fn new(params: VehicleParams) -> Self {
        let mass = params.mass_diag();
        Self {
            params,
            mass,
            inv_mass: Vec3::new(1.0 / mass.x, 1.0 / mass.y, 1.0 / mass.z),
        }
    }

    /// The parameters this plant integrates.
    pub fn params(&self) -> &VehicleParams {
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
        let n = libm::ceil(h * fastest / MAX_STEP_OVER_TIME_CONSTANT);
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
        let plant = Plant::new(VehicleParams::t_sea_i());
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
    fn full_thrust_gives_the_papers_top_speed() {
        let p = VehicleParams::t_sea_i();
        let knots = p.steady_surge_speed(p.tau_max[0]) / 0.514_444;
        assert!((knots - 2.5).abs() < 0.05, "top speed {knots} kn");
    }

    #[test]
    fn full_effort_speeds_balance_the_actuator_limits() {
        let p = VehicleParams::t_sea_i();
        let v = p.full_effort_speeds();
        let d = p.damping_diag(&v).component_mul(&v);
        assert!((d - p.tau_max_vec()).norm() < 1e-9);
        assert!((v.y - 0.0803).abs() < 1e-3 && (v.z - 0.1196).abs() < 1e-3);
    }

    #[test]
    fn with_no_thrust_the_vehicle_drifts_with_the_current() {
        let plant = Plant::new(VehicleParams::t_sea_i());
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
        let plant = Plant::new(VehicleParams::t_sea_i());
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
        let plant = Plant::new(VehicleParams::t_sea_i());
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

    #[test]
    fn damping_and_scaling() {
        let p = VehicleParams::t_sea_i();
        let s = p.scaled(1.3, 0.7);
        assert!((s.y_vdot - p.y_vdot * 1.3).abs() < 1e-12);
        assert!((s.n_rr - p.n_rr * 0.7).abs() < 1e-12);
        assert_eq!(s.mass, p.mass);
        let d = p.damping_diag(&Vec3::new(-1.0, 0.0, 0.0));
        assert!((d.x - (0.217 + 2.17)).abs() < 1e-12);
    }
}
