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
//! [u_d, v_w]ᵀ = Rᵀ(ψ̂) w  (u_d ≥ 0),   v_d = v̂ + sat(v_w − v̂, Δv_max)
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
//! same reason the sway reference asks at most Δv_max more (or less) sway than the vehicle
//! has now: a sway demand the thrusters cannot meet would only pull the MIMO laws' other
//! channels off their targets. The surge reference never goes negative: the vehicle turns
//! rather than backs up.

use serde::{Deserialize, Serialize};

use super::math;
use super::trajectory::Reference;
use super::{Vec2, Vec3};

/// Guidance gains (config key `guidance`), shared by all controllers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GuidanceConfig {
    /// Position gain K_p in 1/s (> 0). Default 0.1: a position error of 1 m asks for 0.1 m/s.
    pub position_gain: f64,
    /// Heading gain K_ψ in 1/s (> 0). Default 0.5.
    pub heading_gain: f64,
    /// Largest commanded speed over ground U_max in m/s (> 0). Default 1.2 (below the 1.29 m/s
    /// the thruster can reach).
    pub max_speed: f64,
    /// Largest commanded yaw rate r_max in deg/s (> 0). Default 5 (full yaw moment holds about
    /// 6.8 °/s on the T-SEA I, so the reference stays reachable).
    pub max_yaw_rate_deg_s: f64,
    /// Largest sway-speed change Δv_max the reference asks for, in m/s, in (0, 5]. Default 0.05
    /// (the sway thrust holds about 0.08 m/s through the water).
    pub max_sway_change: f64,
    /// Time constant T_β in s of the low-pass filter on the measured drift angle, in [0, 10⁴];
    /// 0 switches drift compensation off. Default 10 (slow enough not to chase the sway of a turn).
    pub drift_time_constant_s: f64,
}

impl Default for GuidanceConfig {
    fn default() -> Self {
        Self {
            position_gain: 0.1,
            heading_gain: 0.5,
            max_speed: 1.2,
            max_yaw_rate_deg_s: 5.0,
            max_sway_change: 0.05,
            drift_time_constant_s: 10.0,
        }
    }
}

/// The guidance's output for one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GuidanceOutput {
    /// Velocity reference ν_d = [u_d, v_d, r_d] (body frame; m/s, m/s, rad/s).
    pub nu_d: Vec3,
    /// Heading reference ψ_d in rad, within π of the believed heading.
    pub psi_d: f64,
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

    /// Velocity reference for a vehicle believed at `pose` = [x, y, ψ] moving at `nu` =
    /// [u, v, r], with filtered drift angle `drift` (rad, from
    /// [`GuidanceConfig::update_drift`]), `now` the reference at the current time and `ahead`
    /// the reference whose velocity is fed forward.
    pub fn velocity_reference(
        &self,
        pose: &Vec3,
        nu: &Vec3,
        drift: f64,
        now: &Reference,
        ahead: &Reference,
    ) -> GuidanceOutput {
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
        let psi_d = psi + math::wrap_pi(course - drift - psi);
        let (s, c) = math::sin_cos(psi);
        let r_max = math::to_rad(self.max_yaw_rate_deg_s);
        let r_d = (self.heading_gain * (psi_d - psi)).clamp(-r_max, r_max);
        let v_w = -s * w.x + c * w.y;
        let v_d = nu.y + (v_w - nu.y).clamp(-self.max_sway_change, self.max_sway_change);
        GuidanceOutput {
            nu_d: Vec3::new((c * w.x + s * w.y).max(0.0), v_d, r_d),
            psi_d,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn on_the_path_the_reference_is_the_feed_forward_velocity() {
        let g = GuidanceConfig::default();
        let r = Reference {
            position: Vec2::new(1.0, 1.0),
            velocity: Vec2::new(0.3, 0.3),
            heading: core::f64::consts::FRAC_PI_4,
        };
        let out = g.velocity_reference(
            &Vec3::new(1.0, 1.0, core::f64::consts::FRAC_PI_4),
            &Vec3::zeros(),
            0.0,
            &r,
            &r,
        );
        assert!((out.nu_d - Vec3::new(0.3 * 2f64.sqrt(), 0.0, 0.0)).norm() < 1e-12);
        assert!((out.psi_d - core::f64::consts::FRAC_PI_4).abs() < 1e-12);
    }

    #[test]
    fn a_cross_track_error_turns_the_course_towards_the_path_and_is_bounded() {
        let g = GuidanceConfig::default();
        let r = Reference {
            position: Vec2::new(0.0, 0.0),
            velocity: Vec2::new(0.5, 0.0),
            heading: 0.0,
        };
        // Vehicle 2 m to the left (+y) of the path heading along x.
        let out = g.velocity_reference(&Vec3::new(0.0, 2.0, 0.0), &Vec3::zeros(), 0.0, &r, &r);
        assert!(out.psi_d < 0.0 && out.nu_d.y < 0.0 && out.nu_d.z < 0.0);
        let far = g.velocity_reference(&Vec3::new(0.0, 500.0, 0.0), &Vec3::zeros(), 0.0, &r, &r);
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
        let out = g.velocity_reference(&Vec3::zeros(), &Vec3::zeros(), drift, &r, &r);
        assert!(
            (out.psi_d + (0.2f64).atan2(0.5)).abs() < 1e-9,
            "{}",
            out.psi_d
        );
        // Pointing backwards: no negative surge reference.
        let back = g.velocity_reference(&Vec3::new(0.0, 0.0, 3.0), &Vec3::zeros(), 0.0, &r, &r);
        assert!(back.nu_d.x >= 0.0);
    }
}
