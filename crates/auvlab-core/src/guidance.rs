//! Guidance: from position/heading error to the velocity reference x_d = ν_d.
//!
//! The paper's controllers regulate the velocity state x = ν (§2.1, eq 4) while tracking is
//! judged on x, y and ψ (§4.2); the paper does not say how the one becomes the other. This
//! module is our reading, shared unchanged by every controller (same law, same gains):
//!
//! ```text
//! e_p  = p_d(t) − p̂                              position error (inertial, m)
//! w    = ṗ_d(t + iT_s) + K_p e_p,  |w| ≤ U_max    commanded velocity over ground (m/s)
//! χ_d  = atan2(w_y, w_x)                          commanded course
//! β̂    ← low-pass of atan2(v̂, û), time constant T_β   drift angle (sideslip over ground)
//! ψ_d  = χ_d − β̂                                  heading that makes good the course
//! u_w  = (Rᵀ(ψ̂) w)_x ≥ 0,   u_d(k+i) = clamp(u_w, u_d(k) − i·Δu⁻, u_d(k) + i·Δu⁺)
//! v_d  = v̂ − v_τ(F_v(k−1))                                             (sway: `drift`)
//! v_d  = v̂ + sat(v_w − v̂, Δv_max),  v_w = (Rᵀ(ψ̂) w)_y                  (sway: `track`)
//! r_d  = sat(K_ψ · wrap(ψ_d − ψ̂), r_max)
//! ```
//!
//! `p̂, ψ̂, û, v̂` is whatever state the controller believes: the delayed measurement for MFAC
//! and MFAPC (they have no delay compensation, §4.1), the observer's estimate for FMFAPC. The
//! feed-forward velocity may be taken `i` samples ahead, which gives MFAPC its reference
//! preview X_d(k+1) = [x_d(k+1), …, x_d(k+N)] (eq 22) and MFAC its x_d(k+1) (eq 34) from the
//! same law.
//!
//! Why the drift term: the vehicle's sway thrust (20 N) can hold only about 0.08 m/s of sway
//! through the water, far less than the paper's 0.2 m/s cross-current. A real AUV makes good
//! its course by crabbing into the current; subtracting the measured drift angle from the
//! course (the classic course-autopilot relation ψ = χ − β) does that without knowing the
//! current, so the velocity references stay within what the thrusters can deliver. For the
//! same reason the path is held by heading, not by sway thrust (the default, `drift`): the
//! sway reference is the sway the vehicle would settle at with its sway thrusters off, the
//! present sway v̂ less v_τ, the steady sway through the water that the last sway command
//! F_v(k−1) holds on the nominal vehicle (−Y_v v − Y_|v|v |v|v = F_v). So the sway channel
//! unwinds any sway thrust and lets the current carry the vehicle, as a vehicle without
//! tunnel thrusters must. The earlier law (`track`) asked for up to Δv_max more sway towards
//! the path than the vehicle had; against the 0.2 m/s cross-current that demand can never be
//! met, and F_v sat at its ±20 N limit for 100-s stretches in every controller. The surge
//! reference never goes negative: the vehicle turns rather than backs up.
//!
//! Why the surge limit: the surge thrust (3.9 N on 67 kg) is weak, and a time-parameterised
//! reference that runs on while the vehicle turns at a corner leaves it metres behind, so an
//! unlimited u_w asks for full thrust for tens of seconds, then full reverse to brake. The
//! surge reference is therefore rate limited (it has memory: u_d(k) is the last sample's
//! reference, 0 at the start): it changes by at most Δu± = κ·(F_u,max ∓ F_u(k−1))·T_s /
//! (m − X_u̇) per sample, a share κ (`surge_authority`, default ½) of the acceleration the
//! thrust headroom of the last command can give. At a steady speed F_u(k−1) is the drag,
//! current and turn included, which no still-water model knows; while accelerating the
//! headroom shrinks, so the demand settles at a rate the thruster delivers with a margin for
//! the loop itself, and a saturated thruster stops the reference instead of winding it up.
//! (A limit relative to the believed speed û instead would ratchet: every overshoot of the
//! loop moves it on.)

use serde::{Deserialize, Serialize};

use super::math;
use super::plant::VehicleConfig;
use super::trajectory::Reference;
use super::{Vec2, Vec3};

/// How the sway reference v_d is formed (config key `guidance.sway_reference`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SwayReference {
    /// The sway the vehicle settles at with its sway thrust off: the path is held by heading
    /// (crab angle), the sway thrusters are not used for path keeping. The default.
    #[default]
    Drift,
    /// Up to Δv_max (`max_sway_change`) more sway towards the path than the vehicle has now.
    Track,
}

/// Guidance gains (config key `guidance`), shared by all controllers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GuidanceConfig {
    /// Position gain K_p in 1/s (> 0). The default (parameter table): a position error of 1 m asks for 0.1 m/s.
    pub position_gain: f64,
    /// Heading gain K_ψ in 1/s (> 0).
    pub heading_gain: f64,
    /// Largest commanded speed over ground U_max in m/s (> 0). Default (see the parameter table; below the 1.29 m/s
    /// the thruster can reach).
    pub max_speed: f64,
    /// Largest commanded yaw rate r_max in deg/s (> 0). Default (see the parameter table; full yaw moment holds about
    /// 6.8 °/s on the T-SEA I, so the reference stays reachable).
    pub max_yaw_rate_deg_s: f64,
    /// How the sway reference is formed. Default `drift` (path held by heading).
    pub sway_reference: SwayReference,
    /// Share κ in (0, 1] of the thrust left over from drag that the surge reference may ask
    /// for to speed up or brake (see the module docs).
    pub surge_authority: f64,
    /// With `sway_reference` = `track`: largest sway-speed change Δv_max the reference asks
    /// for, in m/s, in (0, 5]. Default (see the parameter table; the sway thrust holds about 0.08 m/s through the
    /// water).
    pub max_sway_change: f64,
    /// Time constant T_β in s of the low-pass filter on the measured drift angle, in [0, 10⁴];
    /// 0 switches drift compensation off. Default (see the parameter table; slow enough not to chase the sway of a turn).
    pub drift_time_constant_s: f64,
}

impl Default for GuidanceConfig {
    fn default() -> Self {
        Self {
            position_gain: 0.1,
            heading_gain: 0.5,
            max_speed: 1.2,
            max_yaw_rate_deg_s: 5.0,
            sway_reference: SwayReference::Drift,
            surge_authority: 0.5,
            max_sway_change: 0.05,
            drift_time_constant_s: 10.0,
        }
    }
}

/// What the vehicle's actuators can give, as the guidance needs it (from the nominal vehicle
/// and the last command; [`GuidanceConfig::authority`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Authority {
    /// Largest surge-speed increase per sample the reference asks for (Δu⁺ ≥ 0), m/s.
    pub surge_up: f64,
    /// Largest surge-speed decrease per sample the reference asks for (Δu⁻ ≥ 0), m/s.
    pub surge_down: f64,
    /// v_τ: the sway through the water (m/s) that the last sway command holds.
    pub thrust_sway: f64,
}

impl Authority {
    /// u_d: the surge demand `u_w` (m/s) limited to what the authority allows `steps_ahead`
    /// samples after the last surge reference `u_ref` (m/s), and never negative.
    #[inline]
    pub fn limit_surge(&self, u_w: f64, u_ref: f64, steps_ahead: usize) -> f64 {
        let i = steps_ahead.max(1) as f64;
        let lo = u_ref - i * self.surge_down;
        let hi = (u_ref + i * self.surge_up).max(lo);
        u_w.clamp(lo, hi).max(0.0)
    }

    /// No limits and no sway thrust (for tests and for references without a vehicle).
    pub const UNLIMITED: Authority = Authority {
        surge_up: f64::INFINITY,
        surge_down: f64::INFINITY,
        thrust_sway: 0.0,
    };
}

/// What a controller believes about its vehicle, as the guidance reads it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Belief {
    /// Believed pose [x, y, ψ] (m, m, rad; inertial).
    pub pose: Vec3,
    /// Believed velocity [u, v, r] (m/s, m/s, rad/s; body frame).
    pub nu: Vec3,
    /// Filtered drift angle in rad ([`GuidanceConfig::update_drift`]).
    pub drift: f64,
    /// The last surge reference u_d in m/s (the surge rate limiter's state; 0 at the start).
    pub surge_ref: f64,
    /// What the actuators can give ([`GuidanceConfig::authority`]).
    pub authority: Authority,
}

/// The guidance's output for one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GuidanceOutput {
    /// Velocity reference ν_d = [u_d, v_d, r_d] (body frame; m/s, m/s, rad/s).
    pub nu_d: Vec3,
    /// Heading reference ψ_d in rad, within π of the believed heading.
    pub psi_d: f64,
    /// u_w: the surge speed (m/s) the path asks for before the authority limit.
    pub surge_wanted: f64,
}

/// Speeds below which the commanded course is undefined and the path heading is used, m/s.
const MIN_COURSE_SPEED: f64 = 0.02;
/// Surge speed below which the drift angle is not defined (and taken as 0), m/s.
const MIN_DRIFT_SPEED: f64 = 0.1;
/// Largest drift angle compensated, rad (45°).
const MAX_DRIFT: f64 = core::f64::consts::FRAC_PI_4;

impl GuidanceConfig {
    /// Updates the filtered drift angle `drift` (rad) with the believed velocity `nu` over one
    /// sample of `ts` seconds.
    pub fn update_drift(&self, drift: &mut f64, nu: &Vec3, ts: f64) {
        let tc = self.drift_time_constant_s;
        if tc <= 0.0 {
            *drift = 0.0;
            return;
        }
        let measured = if nu.x > MIN_DRIFT_SPEED {
            math::atan2(nu.y, nu.x).clamp(-MAX_DRIFT, MAX_DRIFT)
        } else {
            0.0
        };
        *drift += (measured - *drift) * (ts / (tc + ts));
    }

    /// The actuator authority of `vehicle` (nominal mass and limits) after the command
    /// `last_tau` (N, N, N·m), for samples of `ts` seconds.
    pub fn authority(&self, vehicle: &VehicleConfig, last_tau: &Vec3, ts: f64) -> Authority {
        // Headroom of the last command, not a drag model: it holds whatever the current and
        // the turn cost, which a still-water model does not know.
        let f_max = vehicle.tau_max[0];
        let f_last = last_tau.x.clamp(-f_max, f_max);
        let per_sample = self.surge_authority * ts / (vehicle.mass - vehicle.x_udot);
        Authority {
            surge_up: (f_max - f_last) * per_sample,
            surge_down: (f_max + f_last) * per_sample,
            thrust_sway: vehicle.steady_sway_speed(last_tau.y),
        }
    }

    /// Velocity reference `steps_ahead` ≥ 1 samples ahead for a vehicle believed as `b`;
    /// `now` is the reference at the current time and `ahead` the reference whose velocity is
    /// fed forward.
    pub fn velocity_reference(
        &self,
        b: &Belief,
        steps_ahead: usize,
        now: &Reference,
        ahead: &Reference,
    ) -> GuidanceOutput {
        let (pose, nu) = (&b.pose, &b.nu);
        let p = Vec2::new(pose.x, pose.y);
        let psi = pose.z;
        let mut w = ahead.velocity + (now.position - p) * self.position_gain;
        let speed = w.norm();
        if speed > self.max_speed {
            w *= self.max_speed / speed;
        }
        let course = if speed > MIN_COURSE_SPEED {
            math::atan2(w.y, w.x)
        } else {
            ahead.heading
        };
        let psi_d = psi + math::wrap_pi(course - b.drift - psi);
        let (s, c) = math::sin_cos(psi);
        let r_max = math::to_rad(self.max_yaw_rate_deg_s);
        let r_d = (self.heading_gain * (psi_d - psi)).clamp(-r_max, r_max);
        let u_w = (c * w.x + s * w.y).max(0.0);
        let u_d = b.authority.limit_surge(u_w, b.surge_ref, steps_ahead);
        let v_d = match self.sway_reference {
            SwayReference::Drift => nu.y - b.authority.thrust_sway,
            SwayReference::Track => {
                let v_w = -s * w.x + c * w.y;
                nu.y + (v_w - nu.y).clamp(-self.max_sway_change, self.max_sway_change)
            }
        };
        GuidanceOutput {
            nu_d: Vec3::new(u_d, v_d, r_d),
            psi_d,
            surge_wanted: u_w,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A vehicle at rest believed at `pose` with drift angle `drift`, no actuator limits.
    fn belief(pose: Vec3, drift: f64) -> Belief {
        Belief {
            pose,
            drift,
            authority: Authority::UNLIMITED,
            ..Belief::default()
        }
    }

    #[test]
    fn on_the_path_the_reference_is_the_feed_forward_velocity() {
        let g = GuidanceConfig::default();
        let r = Reference {
            position: Vec2::new(1.0, 1.0),
            velocity: Vec2::new(0.3, 0.3),
            heading: core::f64::consts::FRAC_PI_4,
        };
        let out = g.velocity_reference(
            &belief(Vec3::new(1.0, 1.0, core::f64::consts::FRAC_PI_4), 0.0),
            1,
            &r,
            &r,
        );
        assert!((out.nu_d - Vec3::new(0.3 * 2f64.sqrt(), 0.0, 0.0)).norm() < 1e-12);
        assert!((out.psi_d - core::f64::consts::FRAC_PI_4).abs() < 1e-12);
    }

    #[test]
    fn a_cross_track_error_turns_the_course_towards_the_path_and_is_bounded() {
        let g = GuidanceConfig {
            sway_reference: SwayReference::Track,
            ..GuidanceConfig::default()
        };
        let r = Reference {
            position: Vec2::new(0.0, 0.0),
            velocity: Vec2::new(0.5, 0.0),
            heading: 0.0,
        };
        // Vehicle 2 m to the left (+y) of the path heading along x.
        let out = g.velocity_reference(&belief(Vec3::new(0.0, 2.0, 0.0), 0.0), 1, &r, &r);
        assert!(out.psi_d < 0.0 && out.nu_d.y < 0.0 && out.nu_d.z < 0.0);
        let far = g.velocity_reference(&belief(Vec3::new(0.0, 500.0, 0.0), 0.0), 1, &r, &r);
        assert!(far.nu_d.x <= g.max_speed && far.nu_d.x > 0.0);
        assert!((far.nu_d.y.abs() - g.max_sway_change).abs() < 1e-12);
        assert!(far.nu_d.z.abs() <= math::to_rad(g.max_yaw_rate_deg_s) + 1e-12);
    }

    #[test]
    fn a_measured_drift_turns_the_heading_into_the_current_and_surge_never_reverses() {
        let g = GuidanceConfig::default();
        let r = Reference {
            position: Vec2::zeros(),
            velocity: Vec2::new(0.5, 0.0),
            heading: 0.0,
        };
        // Drifting to +y (sway +0.2 m/s over ground): the filtered drift converges to the
        // drift angle and the heading turns towards −y by as much.
        let mut drift = 0.0;
        for _ in 0..2000 {
            g.update_drift(&mut drift, &Vec3::new(0.5, 0.2, 0.0), 0.1);
        }
        assert!((drift - (0.2f64).atan2(0.5)).abs() < 1e-9);
        let out = g.velocity_reference(&belief(Vec3::zeros(), drift), 1, &r, &r);
        assert!(
            (out.psi_d + (0.2f64).atan2(0.5)).abs() < 1e-9,
            "{}",
            out.psi_d
        );
        // Pointing backwards: no negative surge reference.
        let back = g.velocity_reference(&belief(Vec3::new(0.0, 0.0, 3.0), 0.0), 1, &r, &r);
        assert!(back.nu_d.x >= 0.0);
    }
}
