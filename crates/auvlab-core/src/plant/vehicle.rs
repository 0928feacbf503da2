//! The vehicle of the plant ([`super`]): mass, inertia, hydrodynamic coefficients and
//! actuator limits, and what follows from them alone (mass and damping diagonals of eq 2,
//! steady speeds).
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

use crate::math;
use crate::Vec3;

/// Mass, inertia, hydrodynamic coefficients (SNAME notation, Fossen's signs: added mass and
/// damping derivatives are negative) and actuator limits of a vehicle.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleConfig {
    /// Mass m in kg. Default (see the parameter table; T-SEA I, Table 1).
    pub mass: f64,
    /// Yaw moment of inertia I_z about the centre of gravity in kg·m².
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

impl Default for VehicleConfig {
    fn default() -> Self {
        Self::t_sea_i()
    }
}

impl VehicleConfig {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn full_thrust_gives_the_papers_top_speed() {
        let p = VehicleConfig::t_sea_i();
        let knots = p.steady_surge_speed(p.tau_max[0]) / 0.514_444;
        assert!((knots - 2.5).abs() < 0.05, "top speed {knots} kn");
    }

    #[test]
    fn full_effort_speeds_balance_the_actuator_limits() {
        let p = VehicleConfig::t_sea_i();
        let v = p.full_effort_speeds();
        let d = p.damping_diag(&v).component_mul(&v);
        assert!((d - p.tau_max_vec()).norm() < 1e-9);
        assert!((v.y - 0.0803).abs() < 1e-3 && (v.z - 0.1196).abs() < 1e-3);
    }

    #[test]
    fn damping_and_scaling() {
        let p = VehicleConfig::t_sea_i();
        let s = p.scaled(1.3, 0.7);
        assert!((s.y_vdot - p.y_vdot * 1.3).abs() < 1e-12);
        assert!((s.n_rr - p.n_rr * 0.7).abs() < 1e-12);
        assert_eq!(s.mass, p.mass);
        let d = p.damping_diag(&Vec3::new(-1.0, 0.0, 0.0));
        assert!((d.x - (0.217 + 2.17)).abs() < 1e-12);
    }
}
