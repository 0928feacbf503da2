//! A seeded family of generated scenarios, to judge the controllers off the paper's two
//! presets (issue 25): random six-leg waypoint paths, a current of any direction and
//! 0–0.3 m/s, a delay of 0–2 s. Everything else is the comb preset's config: Table 2, the
//! shared guidance and the documented defaults, the same for every controller.
//!
//! Scenario i of seed s draws, from its own random stream (so it does not depend on how many
//! scenarios are drawn or in which order):
//! * the path: from (0, 0), six straight legs of 15–40 m, the first heading uniform over a
//!   full turn, each next one turning by ±(20°–120°) (corners as sharp as the comb's 90°s
//!   and the hexagon's 60°s, and sharper); each leg flown at 0.3–0.6 m/s (the presets fly
//!   0.40–0.45 m/s), so a scenario lasts about 6 × 27.5 m / 0.45 m/s ≈ 6 min;
//! * the current: speed uniform in [0, 0.3] m/s, direction uniform over a full turn;
//! * the measurement delay: uniform in [0, 2] s, rounded to whole samples (the observer
//!   compensates whole samples; a fractional delay would add an interpolation error that is
//!   not what the family asks about).
//!
//! The family's configs record the true one-sample Jacobian (`recording.true_pjm`), so that
//! each run's metrics say how well every estimate follows the plant.
//!
//! [`Study`] sums the runs up the way the README reports them: per controller, how often it
//! left the path (MAD_x > [`LEFT_MAD_X_M`] or cross-track max > [`LEFT_CROSS_TRACK_M`], or
//! diverged) and the spread of its MAD_x; per pair, in how many scenarios one's MAD_x is the
//! smaller, with the spread of the ratio.

use serde::{Deserialize, Serialize};

use super::{run_metrics, RunMetrics};
use crate::config::{Config, ControllerKind};
use crate::error::ConfigError;
use crate::math;
use crate::metrics::Metrics;
use crate::rng::Rng;
use crate::trajectory::{Preset, Trajectory, Waypoint};

/// Legs per generated path.
pub const LEGS: usize = 6;
/// Leg length range (m).
pub const LEG_LENGTH_M: (f64, f64) = (15.0, 40.0);
/// Turn between legs, magnitude range (degrees); the sign is drawn too.
pub const TURN_DEG: (f64, f64) = (20.0, 120.0);
/// Leg speed range (m/s).
pub const LEG_SPEED: (f64, f64) = (0.3, 0.6);
/// Current speed range (m/s).
pub const CURRENT_SPEED: (f64, f64) = (0.0, 0.3);
/// Measurement delay range (s).
pub const DELAY_S: (f64, f64) = (0.0, 2.0);

/// The family: `runs` scenarios drawn from `seed` (module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Family {
    /// Number of scenarios.
    pub runs: usize,
    /// Seed of the family.
    pub seed: u64,
}

impl Family {
    /// Scenario `i`'s config: the comb preset's with a generated path, current and delay.
    pub fn config(&self, i: usize) -> Config {
        let mut rng = Rng::stream(self.seed, i as u64);
        let mut cfg = Config::preset(Preset::Comb);
        cfg.name = format!("Generated scenario {i} (family seed {})", self.seed);
        let mut heading = rng.uniform_in(0.0, 360.0);
        let (mut x, mut y, mut t) = (0.0, 0.0, 0.0);
        let mut waypoints = vec![Waypoint::new(0.0, 0.0, 0.0)];
        for leg in 0..LEGS {
            if leg > 0 {
                let turn = rng.uniform_in(TURN_DEG.0, TURN_DEG.1);
                heading += if rng.uniform() < 0.5 { -turn } else { turn };
            }
            let length = rng.uniform_in(LEG_LENGTH_M.0, LEG_LENGTH_M.1);
            let speed = rng.uniform_in(LEG_SPEED.0, LEG_SPEED.1);
            let (s, c) = math::sin_cos(math::to_rad(heading));
            x += length * c;
            y += length * s;
            // Whole tenths of a second, so that the config reads cleanly.
            t += math::round(10.0 * length / speed) / 10.0;
            waypoints.push(Waypoint::new(t, round_mm(x), round_mm(y)));
        }
        cfg.trajectory = Trajectory { waypoints };
        cfg.current.speed = rng.uniform_in(CURRENT_SPEED.0, CURRENT_SPEED.1);
        cfg.current.direction_deg = rng.uniform_in(0.0, 360.0);
        let ts = cfg.simulation.sample_time;
        cfg.delay.seconds = math::round(rng.uniform_in(DELAY_S.0, DELAY_S.1) / ts) * ts;
        cfg.recording.true_pjm = true;
        cfg
    }

    /// The metrics of scenario `i` (no time series).
    pub fn run(&self, i: usize) -> Result<RunMetrics, ConfigError> {
        run_metrics(self.config(i))
    }
}

/// MAD_x above this (m) counts as having left the path.
pub const LEFT_MAD_X_M: f64 = 10.0;
/// A cross-track error above this (m) at any sample counts as having left the path.
pub const LEFT_CROSS_TRACK_M: f64 = 15.0;

/// The paper's controllers, the ones the family compares.
pub const COMPARED: [ControllerKind; 3] = [
    ControllerKind::Fmfapc,
    ControllerKind::Mfapc,
    ControllerKind::Mfac,
];

/// Whether a run's metrics (`None`: diverged) count as having left the path.
pub fn left_the_path(m: Option<&Metrics>) -> bool {
    m.is_none_or(|m| !(m.x.mad <= LEFT_MAD_X_M && m.cross_track_max <= LEFT_CROSS_TRACK_M))
}

/// Quantile `q` ∈ [0, 1] of the finite values of `v` (linear between order statistics); NaN
/// for none.
fn quantile(v: &[f64], q: f64) -> f64 {
    let q = q.clamp(0.0, 1.0);
    let mut s: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if s.is_empty() {
        return f64::NAN;
    }
    s.sort_by(f64::total_cmp);
    let pos = q * (s.len() - 1) as f64;
    let (i, frac) = (pos as usize, pos - math::floor(pos));
    let next = s[(i + 1).min(s.len() - 1)];
    s[i] + frac * (next - s[i])
}

/// One controller over the family.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ControllerSummary {
    /// Display name.
    pub controller: String,
    /// Scenarios in which it left the path (or diverged).
    pub left_path: usize,
    /// Scenarios in which it diverged (not in `mad_x`).
    pub diverged: usize,
    /// MAD_x (m) over the runs that did not diverge: 10th percentile, median, 90th
    /// percentile, largest (NaN, `null` in JSON, when every run diverged).
    pub mad_x: [f64; 4],
    /// Median over the scenarios of the smallest per-axis share of samples (after 30 s) whose
    /// φ̂_ii lies within 2× of the true one-sample Jacobian; `None` without an estimate.
    pub pjm_within_factor2: Option<f64>,
}

/// One pairwise ordering over the family.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PairSummary {
    /// The first controller.
    pub a: String,
    /// The second.
    pub b: String,
    /// Scenarios in which a's MAD_x is smaller than b's (a diverged run counts as larger).
    pub a_smaller: usize,
    /// Scenarios compared.
    pub of: usize,
    /// MAD_x ratio a / b: 10th percentile, median, 90th percentile.
    pub ratio: [f64; 3],
}

/// The family summed up, over every scenario and over those with delay ≤ `delay_cap_s`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Study {
    /// The family.
    pub family: Family,
    /// Which scenarios: "all" or "delay ≤ … s".
    pub subset: String,
    /// Scenarios in the subset.
    pub scenarios: usize,
    /// Per controller.
    pub controllers: Vec<ControllerSummary>,
    /// Per pair.
    pub pairs: Vec<PairSummary>,
}

impl Study {
    /// Sums up `results[i]` = scenario i's metrics, over the scenarios whose delay is at
    /// most `delay_cap_s` (∞ for all).
    pub fn of(family: Family, results: &[RunMetrics], delay_cap_s: f64) -> Self {
        let chosen: Vec<&RunMetrics> = results
            .iter()
            .enumerate()
            .filter(|(i, _)| family.config(*i).delay.seconds <= delay_cap_s + 1e-9)
            .map(|(_, r)| r)
            .collect();
        fn of(r: &RunMetrics, k: ControllerKind) -> Option<&Metrics> {
            r.metrics[k.index()].as_ref()
        }
        let controllers = COMPARED
            .iter()
            .map(|&k| {
                let mad: Vec<f64> = chosen
                    .iter()
                    .filter_map(|r| Some(of(r, k)?.x.mad))
                    .collect();
                let pjm: Vec<f64> = chosen
                    .iter()
                    .filter_map(|r| of(r, k)?.pjm_within_factor2)
                    .map(|w| w.iter().copied().fold(f64::INFINITY, f64::min))
                    .collect();
                ControllerSummary {
                    controller: k.name().to_string(),
                    left_path: chosen.iter().filter(|r| left_the_path(of(r, k))).count(),
                    diverged: chosen.iter().filter(|r| of(r, k).is_none()).count(),
                    mad_x: [0.1, 0.5, 0.9, 1.0].map(|q| quantile(&mad, q)),
                    pjm_within_factor2: (!pjm.is_empty()).then(|| quantile(&pjm, 0.5)),
                }
            })
            .collect();
        let mut pairs = Vec::new();
        for (i, &a) in COMPARED.iter().enumerate() {
            for &b in &COMPARED[i + 1..] {
                let mad = |r: &RunMetrics, k| of(r, k).map_or(f64::INFINITY, |m: &Metrics| m.x.mad);
                let ratios: Vec<f64> = chosen.iter().map(|r| mad(r, a) / mad(r, b)).collect();
                pairs.push(PairSummary {
                    a: a.name().to_string(),
                    b: b.name().to_string(),
                    a_smaller: chosen.iter().filter(|r| mad(r, a) < mad(r, b)).count(),
                    of: chosen.len(),
                    ratio: [0.1, 0.5, 0.9].map(|q| quantile(&ratios, q)),
                });
            }
        }
        Self {
            family,
            subset: if delay_cap_s.is_finite() {
                format!("delay ≤ {delay_cap_s} s")
            } else {
                "all".to_string()
            },
            scenarios: chosen.len(),
            controllers,
            pairs,
        }
    }

    /// The study as the README's Markdown tables.
    pub fn to_markdown(&self) -> String {
        let mut out = format!(
            "{} generated scenarios ({}; family seed {}). Left the path: MAD_x > {LEFT_MAD_X_M} m, cross-track max > {LEFT_CROSS_TRACK_M} m, or diverged.\n\n",
            self.scenarios, self.subset, self.family.seed
        );
        out += "| controller | left the path | diverged | MAD_x (m) p10 / median / p90 / max | φ̂_ii within 2×, worst axis, median |\n|---|---|---|---|---|\n";
        for c in &self.controllers {
            let [p10, med, p90, max] = c.mad_x;
            out += &format!(
                "| {} | {} of {} | {} | {p10:.2} / {med:.2} / {p90:.2} / {max:.2} | {} |\n",
                c.controller,
                c.left_path,
                self.scenarios,
                c.diverged,
                c.pjm_within_factor2
                    .map_or("–".to_string(), |w| format!("{:.0} %", 100.0 * w))
            );
        }
        out += "\n| ordering | holds in | MAD_x ratio p10 / median / p90 |\n|---|---|---|\n";
        for p in &self.pairs {
            let [lo, med, hi] = p.ratio;
            out += &format!(
                "| {} < {} | {} of {} | {lo:.2} / {med:.2} / {hi:.2} |\n",
                p.a, p.b, p.a_smaller, p.of
            );
        }
        out
    }
}

fn round_mm(v: f64) -> f64 {
    math::round(v * 1000.0) / 1000.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scenarios_are_valid_deterministic_and_within_their_ranges() {
        let f = Family { runs: 40, seed: 7 };
        let mut delays = Vec::new();
        for i in 0..f.runs {
            let c = f.config(i);
            assert!(c.validate().is_ok(), "{i}: {:?}", c.validate());
            assert_eq!(c, f.config(i), "deterministic");
            let w = &c.trajectory.waypoints;
            assert_eq!(w.len(), LEGS + 1);
            for pair in w.windows(2) {
                let len =
                    ((pair[1].x - pair[0].x).powi(2) + (pair[1].y - pair[0].y).powi(2)).sqrt();
                let speed = len / (pair[1].t - pair[0].t);
                assert!(
                    (LEG_LENGTH_M.0 - 0.01..=LEG_LENGTH_M.1 + 0.01).contains(&len),
                    "{len}"
                );
                assert!(
                    (LEG_SPEED.0 - 0.01..=LEG_SPEED.1 + 0.01).contains(&speed),
                    "{speed}"
                );
            }
            assert!((0.0..=0.3).contains(&c.current.speed));
            assert!((0.0..=2.0 + 1e-9).contains(&c.delay.seconds));
            delays.push(c.delay.seconds);
        }
        // The draws spread over the range (not all the same).
        let lo = delays.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = delays.iter().copied().fold(0.0, f64::max);
        assert!(lo < 0.3 && hi > 1.7, "{lo}..{hi}");
        assert_ne!(f.config(0), f.config(1));
    }
}
