//! Reference trajectories: timed waypoints joined by straight, constant-speed legs (§4.2).
//!
//! The paper writes its references as piecewise-linear functions of time in which a
//! coordinate that does not change on a leg is written "0" (e.g. scenario 1,
//! `x_d = 0` for 160 s < t ≤ 200 s, while the vehicle goes from (60, 20) to (60, 40)). Read
//! literally that would send the vehicle back to the origin; we read it as *held*, which is
//! what the listed inflection points say. With that reading the paper's formulas are exactly
//! the waypoint lists of [`Trajectory::comb`] and [`Trajectory::hexagon`].
//!
//! Before the first waypoint's time the reference waits at the first waypoint; after the
//! last it holds the last waypoint (zero velocity, heading of the last leg).

use serde::{Deserialize, Serialize};

use super::error::FieldError;
use super::math;
use super::Vec2;

/// Most waypoints a trajectory may have (bounds the work a crafted config can cause).
pub const MAX_WAYPOINTS: usize = 1000;
/// Largest waypoint time in s.
pub const MAX_TIME_S: f64 = 7200.0;
/// Largest waypoint coordinate magnitude in m.
pub const MAX_COORD_M: f64 = 100_000.0;

/// One timed waypoint: be at (x, y) at time t.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Waypoint {
    /// Time in s from the start of the run.
    pub t: f64,
    /// Inertial x in m.
    pub x: f64,
    /// Inertial y in m.
    pub y: f64,
}

impl Waypoint {
    /// A waypoint at time `t` (s) and position (`x`, `y`) (m).
    pub const fn new(t: f64, x: f64, y: f64) -> Self {
        Self { t, x, y }
    }

    fn pos(&self) -> Vec2 {
        Vec2::new(self.x, self.y)
    }
}

/// The reference at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Reference {
    /// Position [x_d, y_d] in m (inertial).
    pub position: Vec2,
    /// Velocity [ẋ_d, ẏ_d] in m/s (inertial).
    pub velocity: Vec2,
    /// Heading of the path in rad, continuous (not wrapped) along the trajectory: the
    /// direction of the current leg, or of the last moving leg while holding.
    pub heading: f64,
}

/// A timed-waypoint trajectory (config key `trajectory`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Trajectory {
    /// Waypoints in strictly increasing time.
    pub waypoints: Vec<Waypoint>,
}

impl Default for Trajectory {
    fn default() -> Self {
        Self::comb()
    }
}

/// Which preset a trajectory came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Preset {
    /// Scenario 1 (§4.2.1): comb-shaped path, current along y.
    Comb,
    /// Scenario 2 (§4.2.2): hexagon, current along x and y.
    Hexagon,
}

impl Trajectory {
    /// Scenario 1 (§4.2.1): (0,0) → (20, 20) at 70 s → (60, 20) at 160 s → (60, 40) at 200 s →
    /// (20, 40) at 290 s → (20, 60) at 330 s → (60, 60) at 420 s.
    pub fn comb() -> Self {
        Self {
            waypoints: vec![
                Waypoint::new(0.0, 0.0, 0.0),
                Waypoint::new(70.0, 20.0, 20.0),
                Waypoint::new(160.0, 60.0, 20.0),
                Waypoint::new(200.0, 60.0, 40.0),
                Waypoint::new(290.0, 20.0, 40.0),
                Waypoint::new(330.0, 20.0, 60.0),
                Waypoint::new(420.0, 60.0, 60.0),
            ],
        }
    }

    /// Scenario 2 (§4.2.2): (0,0) → (105, 60) at 160 s → (105, 100) at 210 s → (70, 120) at
    /// 260 s → (35, 100) at 310 s → (35, 60) at 360 s → (70, 40) at 410 s.
    pub fn hexagon() -> Self {
        Self {
            waypoints: vec![
                Waypoint::new(0.0, 0.0, 0.0),
                Waypoint::new(160.0, 105.0, 60.0),
                Waypoint::new(210.0, 105.0, 100.0),
                Waypoint::new(260.0, 70.0, 120.0),
                Waypoint::new(310.0, 35.0, 100.0),
                Waypoint::new(360.0, 35.0, 60.0),
                Waypoint::new(410.0, 70.0, 40.0),
            ],
        }
    }

    /// The trajectory of a preset.
    pub fn preset(p: Preset) -> Self {
        match p {
            Preset::Comb => Self::comb(),
            Preset::Hexagon => Self::hexagon(),
        }
    }

    /// Checks: at least 2 and at most [`MAX_WAYPOINTS`] waypoints, finite coordinates within
    /// ±[`MAX_COORD_M`], finite times in [0, [`MAX_TIME_S`]] strictly increasing.
    pub fn validate(&self, errors: &mut Vec<FieldError>) {
        let n = self.waypoints.len();
        if n < 2 {
            errors.push(FieldError::new(
                "trajectory.waypoints",
                format!("{n} waypoint(s)"),
                "at least 2 waypoints",
            ));
        }
        if n > MAX_WAYPOINTS {
            errors.push(FieldError::new(
                "trajectory.waypoints",
                format!("{n} waypoints"),
                format!("at most {MAX_WAYPOINTS} waypoints"),
            ));
            return;
        }
        for (i, w) in self.waypoints.iter().enumerate() {
            if !w.t.is_finite() || !(0.0..=MAX_TIME_S).contains(&w.t) {
                errors.push(FieldError::new(
                    format!("trajectory.waypoints[{i}].t"),
                    w.t,
                    format!("a time in [0, {MAX_TIME_S}] s"),
                ));
            }
            for (name, v) in [("x", w.x), ("y", w.y)] {
                if !v.is_finite() || v.abs() > MAX_COORD_M {
                    errors.push(FieldError::new(
                        format!("trajectory.waypoints[{i}].{name}"),
                        v,
                        format!("a finite coordinate within ±{MAX_COORD_M} m"),
                    ));
                }
            }
            if i > 0 {
                let prev = self.waypoints[i - 1].t;
                if w.t.is_finite() && prev.is_finite() && w.t <= prev {
                    errors.push(FieldError::new(
                        format!("trajectory.waypoints[{i}].t"),
                        w.t,
                        format!("a time later than waypoint {} ({prev} s)", i - 1),
                    ));
                }
            }
        }
    }

    /// Time of the last waypoint in s.
    pub fn end_time(&self) -> f64 {
        self.waypoints.last().map_or(0.0, |w| w.t)
    }

    /// Mean speed along the path in m/s: its length over the time from the first to the last
    /// waypoint (0 for a trajectory that does not move).
    pub fn mean_speed(&self) -> f64 {
        let w = &self.waypoints;
        let length: f64 = w.windows(2).map(|p| (p[1].pos() - p[0].pos()).norm()).sum();
        let span = match (w.first(), w.last()) {
            (Some(a), Some(b)) if b.t > a.t => b.t - a.t,
            _ => return 0.0,
        };
        length / span
    }

    /// A sampler of this trajectory; call only on a validated trajectory.
    pub fn sampler(&self) -> TrajectorySampler {
        TrajectorySampler::new(self)
    }
}

/// Fast evaluation of a validated trajectory at increasing (or any) times.
#[derive(Clone, Debug)]
pub struct TrajectorySampler {
    points: Vec<Waypoint>,
    /// Continuous heading of each leg (leg i goes from point i to i + 1).
    headings: Vec<f64>,
    /// Per-leg constants, computed once (the sampler is queried a dozen times per sample).
    legs: Vec<Leg>,
    /// Leg found by the last lookup, to make monotone queries O(1).
    hint: core::cell::Cell<usize>,
}

/// Constants of the leg from point i to point i + 1.
#[derive(Clone, Debug)]
struct Leg {
    /// b − a (m), inertial frame.
    delta: Vec2,
    /// ‖b − a‖² (m²).
    len2: f64,
    /// Velocity along the leg (m/s): (b − a) / (t_b − t_a).
    velocity: Vec2,
}

impl TrajectorySampler {
    fn new(traj: &Trajectory) -> Self {
        let points = traj.waypoints.clone();
        let mut headings = Vec::with_capacity(points.len().saturating_sub(1));
        let mut last = 0.0;
        let mut have_heading = false;
        for w in points.windows(2) {
            let d = w[1].pos() - w[0].pos();
            if d.norm() > 1e-9 {
                let raw = math::atan2(d.y, d.x);
                // Unwrap: turn through the smaller angle from the previous leg.
                last = if have_heading {
                    last + math::wrap_pi(raw - last)
                } else {
                    raw
                };
                have_heading = true;
            }
            headings.push(last);
        }
        // Legs that do not move before the first moving leg take its heading.
        if let Some(first_moving) = points
            .windows(2)
            .position(|w| (w[1].pos() - w[0].pos()).norm() > 1e-9)
        {
            let h = headings[first_moving];
            for x in headings.iter_mut().take(first_moving) {
                *x = h;
            }
        }
        let legs = points
            .windows(2)
            .map(|w| {
                let delta = w[1].pos() - w[0].pos();
                Leg {
                    delta,
                    len2: delta.norm_squared(),
                    velocity: delta / (w[1].t - w[0].t),
                }
            })
            .collect();
        Self {
            points,
            headings,
            legs,
            hint: core::cell::Cell::new(0),
        }
    }

    /// The waypoints.
    pub fn waypoints(&self) -> &[Waypoint] {
        &self.points
    }

    /// The reference at time `t` (s). Inlined: the runner asks for a dozen a sample.
    #[inline]
    pub fn at(&self, t: f64) -> Reference {
        let p = &self.points;
        let n = p.len();
        if n == 0 {
            return Reference::default();
        }
        if n == 1 || t <= p[0].t {
            return Reference {
                position: p[0].pos(),
                velocity: Vec2::zeros(),
                heading: self.headings.first().copied().unwrap_or(0.0),
            };
        }
        if t >= p[n - 1].t {
            return Reference {
                position: p[n - 1].pos(),
                velocity: Vec2::zeros(),
                heading: self.headings[n - 2],
            };
        }
        let i = self.leg_at(t);
        let a = &p[i];
        let vel = self.legs[i].velocity;
        Reference {
            position: a.pos() + vel * (t - a.t),
            velocity: vel,
            heading: self.headings[i],
        }
    }

    /// Index of the leg containing `t` (p[i].t ≤ t < p[i+1].t), for t inside the trajectory.
    #[inline]
    fn leg_at(&self, t: f64) -> usize {
        let p = &self.points;
        let mut i = self.hint.get().min(p.len() - 2);
        if !(p[i].t <= t && t < p[i + 1].t) {
            // Most queries move forward by at most one leg; otherwise binary search.
            if i + 2 < p.len() && p[i + 1].t <= t && t < p[i + 2].t {
                i += 1;
            } else {
                i = p
                    .partition_point(|w| w.t <= t)
                    .saturating_sub(1)
                    .min(p.len() - 2);
            }
            self.hint.set(i);
        }
        i
    }

    /// Distance in m from `pos` to the nearest point of the path (the polyline through the
    /// waypoints), whatever the time: the cross-track error.
    pub fn distance_to_path(&self, pos: &Vec2) -> f64 {
        let mut best = f64::INFINITY;
        for (w, leg) in self.points.iter().zip(&self.legs) {
            let (a, ab, len2) = (w.pos(), leg.delta, leg.len2);
            // Projections beyond an end clamp to it: no division needed there.
            let along = (pos - a).dot(&ab);
            let s = if len2 > 0.0 && along > 0.0 {
                if along >= len2 {
                    1.0
                } else {
                    (along / len2).clamp(0.0, 1.0)
                }
            } else {
                0.0
            };
            let d = (a + ab * s - pos).norm_squared();
            if d < best {
                best = d;
            }
        }
        if self.points.len() == 1 {
            best = (self.points[0].pos() - pos).norm_squared();
        }
        math::sqrt(best)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_hit_every_paper_waypoint_at_its_time() {
        let comb = Trajectory::comb().sampler();
        for (t, x, y) in [
            (70.0, 20.0, 20.0),
            (160.0, 60.0, 20.0),
            (200.0, 60.0, 40.0),
            (290.0, 20.0, 40.0),
            (330.0, 20.0, 60.0),
            (420.0, 60.0, 60.0),
        ] {
            let r = comb.at(t);
            assert!(
                (r.position - Vec2::new(x, y)).norm() < 1e-12,
                "comb at {t}: {r:?}"
            );
        }
        let hex = Trajectory::hexagon().sampler();
        for (t, x, y) in [
            (160.0, 105.0, 60.0),
            (210.0, 105.0, 100.0),
            (260.0, 70.0, 120.0),
            (310.0, 35.0, 100.0),
            (360.0, 35.0, 60.0),
            (410.0, 70.0, 40.0),
        ] {
            let r = hex.at(t);
            assert!(
                (r.position - Vec2::new(x, y)).norm() < 1e-12,
                "hexagon at {t}: {r:?}"
            );
        }
    }

    #[test]
    fn presets_match_the_papers_piecewise_formulas() {
        // Scenario 1, §4.2.1, with "0" read as "held".
        let comb = Trajectory::comb().sampler();
        let xd = |t: f64| match t {
            t if t <= 70.0 => 2.0 / 7.0 * t,
            t if t <= 160.0 => 4.0 / 9.0 * (t - 70.0) + 20.0,
            t if t <= 200.0 => 60.0,
            t if t <= 290.0 => 60.0 - 4.0 / 9.0 * (t - 200.0),
            t if t <= 330.0 => 20.0,
            t => 4.0 / 9.0 * (t - 330.0) + 20.0,
        };
        let yd = |t: f64| match t {
            t if t <= 70.0 => 2.0 / 7.0 * t,
            t if t <= 160.0 => 20.0,
            t if t <= 200.0 => 0.5 * (t - 160.0) + 20.0,
            t if t <= 290.0 => 40.0,
            t if t <= 330.0 => 0.5 * (t - 290.0) + 40.0,
            _ => 60.0,
        };
        // Scenario 2, §4.2.2.
        let hex = Trajectory::hexagon().sampler();
        let hx = |t: f64| match t {
            t if t <= 160.0 => 21.0 / 32.0 * t,
            t if t <= 210.0 => 105.0,
            t if t <= 310.0 => 105.0 - 0.7 * (t - 210.0),
            t if t <= 360.0 => 35.0,
            t => 35.0 + 0.7 * (t - 360.0),
        };
        let hy = |t: f64| match t {
            t if t <= 160.0 => 3.0 / 8.0 * t,
            t if t <= 210.0 => 0.8 * (t - 160.0) + 60.0,
            t if t <= 260.0 => 0.4 * (t - 210.0) + 100.0,
            t if t <= 310.0 => 120.0 - 0.4 * (t - 260.0),
            t if t <= 360.0 => 100.0 - 0.8 * (t - 310.0),
            t => 60.0 - 0.4 * (t - 360.0),
        };
        // Each to its end: the comb's last waypoint is at 420 s, the hexagon's at 410 s.
        for k in 0..=4200 {
            let t = k as f64 * 0.1;
            let r = comb.at(t);
            assert!(
                (r.position.x - xd(t)).abs() < 1e-9 && (r.position.y - yd(t)).abs() < 1e-9,
                "comb t={t}"
            );
            if t <= 410.0 {
                let r = hex.at(t);
                assert!(
                    (r.position.x - hx(t)).abs() < 1e-9 && (r.position.y - hy(t)).abs() < 1e-9,
                    "hex t={t}"
                );
            }
        }
    }

    #[test]
    fn heading_is_continuous_and_velocity_is_the_leg_slope() {
        let hex = Trajectory::hexagon().sampler();
        let r = hex.at(100.0);
        assert!((r.velocity - Vec2::new(105.0 / 160.0, 60.0 / 160.0)).norm() < 1e-12);
        // The hexagon turns left all the way round: the heading only increases.
        let mut prev = hex.at(0.0).heading;
        for k in 1..4100 {
            let h = hex.at(k as f64 * 0.1).heading;
            assert!(h >= prev - 1e-12);
            prev = h;
        }
        assert!(prev > core::f64::consts::PI);
        let end = hex.at(1e4);
        assert_eq!(end.velocity, Vec2::zeros());
        assert_eq!(end.position, Vec2::new(70.0, 40.0));
    }

    #[test]
    fn validation_rejects_bad_waypoints() {
        let mut e = Vec::new();
        Trajectory {
            waypoints: vec![Waypoint::new(0.0, 0.0, 0.0)],
        }
        .validate(&mut e);
        assert!(e[0].to_string().contains("at least 2"), "{}", e[0]);
        let mut e = Vec::new();
        Trajectory {
            waypoints: vec![
                Waypoint::new(0.0, 0.0, 0.0),
                Waypoint::new(10.0, f64::NAN, 0.0),
                Waypoint::new(5.0, 1.0, 0.0),
            ],
        }
        .validate(&mut e);
        let all: Vec<String> = e.iter().map(|x| x.to_string()).collect();
        assert!(all.iter().any(|s| s.contains("waypoints[1].x")), "{all:?}");
        assert!(
            all.iter()
                .any(|s| s.contains("waypoints[2].t") && s.contains("later")),
            "{all:?}"
        );
        let mut e = Vec::new();
        Trajectory::comb().validate(&mut e);
        assert!(e.is_empty());
    }

    #[test]
    fn cross_track_distance() {
        let s = Trajectory::comb().sampler();
        assert!((s.distance_to_path(&Vec2::new(40.0, 23.0)) - 3.0).abs() < 1e-12);
        assert!(s.distance_to_path(&Vec2::new(10.0, 10.0)) < 1e-12);
    }
}
