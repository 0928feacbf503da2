//! Guidance: from position/heading error to the velocity reference x_d = ν_d.
//!
//! The paper's controllers regulate the velocity state x = ν (§2.1, eq 4) while tracking is
//! judged on x, y and ψ (§4.2); the paper does not say how the one becomes the other. This
//! module is our reading, shared unchanged by every controller (same law, same gains):
//!
//! ```text
//! e_p   = p_d(t) − p̂                         position error (inertial, m)
//! w     = ṗ_d(t + iT_s) + K_p e_p,  |w| ≤ U_max  commanded velocity over ground (m/s)
//! ψ_d   = atan2(w_y, w_x)                     heading along the commanded course
//! [u_d, v_d]ᵀ = Rᵀ(ψ̂) w,   r_d = sat(K_ψ · wrap(ψ_d − ψ̂), r_max)
//! ```
//!
//! `p̂, ψ̂` is whatever pose the controller believes: the delayed measurement for MFAC and
//! MFAPC (they have no delay compensation, §4.1), the observer's estimate for FMFAPC. The
//! feed-forward velocity may be taken `i` samples ahead, which gives MFAPC its reference
//! preview X_d(k+1) = [x_d(k+1), …, x_d(k+N)] (eq 22) and MFAC its x_d(k+1) (eq 34) from the
//! same law. Pointing the vehicle along the commanded course lets it crab into a
//! cross-current, as a real torpedo-shaped AUV must.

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
    /// Largest commanded yaw rate r_max in deg/s (> 0). Default 15.
    pub max_yaw_rate_deg_s: f64,
}

impl Default for GuidanceConfig {
    fn default() -> Self {
        Self {
            position_gain: 0.1,
            heading_gain: 0.5,
            max_speed: 1.2,
            max_yaw_rate_deg_s: 15.0,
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

impl GuidanceConfig {
    /// Velocity reference for a vehicle believed at `pose` = [x, y, ψ], with `now` the
    /// reference at the current time and `ahead` the reference whose velocity is fed forward.
    pub fn velocity_reference(&self, pose: &Vec3, now: &Reference, ahead: &Reference) -> GuidanceOutput {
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
        let psi_d = psi + math::wrap_pi(course - psi);
        let (s, c) = math::sin_cos(psi);
        let r_max = math::to_rad(self.max_yaw_rate_deg_s);
        let r_d = (self.heading_gain * (psi_d - psi)).clamp(-r_max, r_max);
        GuidanceOutput {
            nu_d: Vec3::new(c * w.x + s * w.y, -s * w.x + c * w.y, r_d),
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
        let out = g.velocity_reference(&Vec3::new(1.0, 1.0, core::f64::consts::FRAC_PI_4), &r, &r);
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
        let out = g.velocity_reference(&Vec3::new(0.0, 2.0, 0.0), &r, &r);
        assert!(out.psi_d < 0.0 && out.nu_d.y < 0.0 && out.nu_d.z < 0.0);
        let far = g.velocity_reference(&Vec3::new(0.0, 500.0, 0.0), &r, &r);
        assert!((far.nu_d.xy().norm() - g.max_speed).abs() < 1e-9);
        assert!(far.nu_d.z.abs() <= math::to_rad(g.max_yaw_rate_deg_s) + 1e-12);
    }
}
