//! Measurement and actuation time-delay (paper §2.3; Table 2: d = 1.2 s).
//!
//! * **Measurement delay**: at time t the controllers see η and ν as they were at t − d(t).
//!   When t − d falls between samples the two neighbouring samples are interpolated linearly
//!   (the heading along the shorter arc), so any d ≥ 0 is exact up to interpolation; before
//!   t = 0 the vehicle was at rest in its initial state.
//! * **Uncertain delay**: d(t) = d₀ + jitter, with the jitter drawn uniformly in
//!   [−band, +band] (seeded) and held for `jitter_period_s`; d never goes below 0.
//! * **Input delay**: a commanded τ reaches the thrusters `input_seconds` later, rounded to
//!   the nearest whole sample (thrusters act on the sample grid).

use serde::{Deserialize, Serialize};

use super::plant::PlantState;
use super::ring::Ring;
use super::rng::Rng;
use super::Vec3;

/// Delay settings (config key `delay`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DelayConfig {
    /// Nominal measurement delay d in s (≥ 0). Default (see the parameter table; Table 2).
    pub seconds: f64,
    /// Half-width of the uncertainty band around `seconds`, in s (≥ 0).
    pub jitter_seconds: f64,
    /// How long each drawn delay is held, in s (> 0).
    pub jitter_period_s: f64,
    /// Actuation delay in s (≥ 0), rounded to whole samples.
    pub input_seconds: f64,
}

impl Default for DelayConfig {
    fn default() -> Self {
        Self {
            seconds: 1.2,
            jitter_seconds: 0.0,
            jitter_period_s: 1.0,
            input_seconds: 0.0,
        }
    }
}

/// A history of plant states on the sample grid, read back at any past time.
#[derive(Clone, Debug)]
pub struct StateHistory {
    ts: f64,
    /// The newest states, sample `newest` last.
    buf: Ring<PlantState>,
    newest: usize,
    initial: PlantState,
}

impl StateHistory {
    /// A history for sample time `ts` that can look back `max_delay` seconds; the state before
    /// the first sample is `initial`.
    pub fn new(ts: f64, max_delay: f64, initial: PlantState) -> Self {
        let cap = (max_delay / ts).ceil() as usize + 3;
        Self {
            ts,
            buf: Ring::new(cap, initial),
            newest: 0,
            initial,
        }
    }

    /// Records the state of sample `k` (call with k = 0, 1, 2, … in order).
    pub fn push(&mut self, k: usize, s: PlantState) {
        if k == 0 {
            // A new run: forget the old one.
            self.buf.fill(self.initial);
        }
        self.buf.push(s);
        self.newest = k;
    }

    fn at_sample(&self, k: isize) -> PlantState {
        if k <= 0 {
            return if k == 0 { self.get(0) } else { self.initial };
        }
        self.get(k as usize)
    }

    fn get(&self, k: usize) -> PlantState {
        let back = self.newest.saturating_sub(k).min(self.buf.capacity() - 1);
        self.buf.back(back)
    }

    /// The state `delay` seconds before sample `k` (the newest pushed), interpolated.
    pub fn delayed(&self, delay: f64) -> PlantState {
        let pos = self.newest as f64 - delay / self.ts;
        let k0 = super::math::floor(pos);
        let frac = pos - k0;
        let a = self.at_sample(k0 as isize);
        if frac < 1e-12 {
            return a;
        }
        let b = self.at_sample(k0 as isize + 1);
        interpolate(&a, &b, frac)
    }
}

/// Linear interpolation between two states; the heading goes along the shorter arc.
pub fn interpolate(a: &PlantState, b: &PlantState, frac: f64) -> PlantState {
    let dpsi = super::math::wrap_pi(b.eta.z - a.eta.z);
    PlantState {
        eta: Vec3::new(
            a.eta.x + frac * (b.eta.x - a.eta.x),
            a.eta.y + frac * (b.eta.y - a.eta.y),
            a.eta.z + frac * dpsi,
        ),
        nu: a.nu + (b.nu - a.nu) * frac,
    }
}

/// The (possibly uncertain) measurement delay over a run.
#[derive(Clone, Debug)]
pub struct DelayProcess {
    nominal: f64,
    band: f64,
    period: f64,
    current: f64,
    next_draw: f64,
    rng: Rng,
}

impl DelayProcess {
    /// The process for `cfg` with its own random stream from `seed`.
    pub fn new(cfg: &DelayConfig, seed: u64) -> Self {
        Self {
            nominal: cfg.seconds,
            band: cfg.jitter_seconds,
            period: cfg.jitter_period_s,
            current: cfg.seconds,
            next_draw: 0.0,
            rng: Rng::stream(seed, 2),
        }
    }

    /// The measurement delay in s that applies at time `t` (call with non-decreasing t).
    pub fn at(&mut self, t: f64) -> f64 {
        if self.band > 0.0 && t >= self.next_draw - 1e-9 {
            let jitter = self.rng.uniform_in(-self.band, self.band);
            self.current = (self.nominal + jitter).max(0.0);
            self.next_draw += self.period;
        }
        self.current
    }
}

/// A fixed delay of whole samples for the commanded input.
#[derive(Clone, Debug)]
pub struct InputDelay {
    /// The last `samples + 1` commands, zero before the first.
    buf: Ring<Vec3>,
}

impl InputDelay {
    /// A delay of `samples` samples, holding zero input before the first command.
    pub fn new(samples: usize) -> Self {
        Self {
            buf: Ring::new(samples + 1, Vec3::zeros()),
        }
    }

    /// Number of samples of delay.
    pub fn samples(&self) -> usize {
        self.buf.capacity() - 1
    }

    /// Pushes the command of this sample and returns the one that acts now.
    pub fn push(&mut self, tau: Vec3) -> Vec3 {
        self.buf.push(tau);
        self.buf.oldest()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(x: f64) -> PlantState {
        PlantState {
            eta: Vec3::new(x, 2.0 * x, 0.0),
            nu: Vec3::new(x, 0.0, 0.0),
        }
    }

    #[test]
    fn history_returns_the_sample_from_d_ago() {
        let mut h = StateHistory::new(0.1, 2.0, state(-1.0));
        for k in 0..100 {
            h.push(k, state(k as f64));
        }
        // Newest is sample 99; 1.2 s ago is sample 87.
        assert_eq!(h.delayed(1.2).eta.x, 87.0);
        assert!((h.delayed(1.25).eta.x - 86.5).abs() < 1e-9);
        assert_eq!(h.delayed(0.0).eta.x, 99.0);
    }

    #[test]
    fn history_before_start_is_the_initial_state() {
        let mut h = StateHistory::new(0.1, 2.0, state(-1.0));
        h.push(0, state(0.0));
        h.push(1, state(1.0));
        assert_eq!(h.delayed(1.2).eta.x, -1.0);
        assert_eq!(h.delayed(0.1).eta.x, 0.0);
    }

    #[test]
    fn heading_interpolates_along_the_short_arc() {
        let a = PlantState {
            eta: Vec3::new(0.0, 0.0, 3.1),
            ..Default::default()
        };
        let b = PlantState {
            eta: Vec3::new(0.0, 0.0, -3.1),
            ..Default::default()
        };
        let m = interpolate(&a, &b, 0.5);
        assert!((crate::math::wrap_pi(m.eta.z).abs() - core::f64::consts::PI).abs() < 1e-9);
    }

    #[test]
    fn input_delay_shifts_by_whole_samples() {
        let mut d = InputDelay::new(2);
        let out: Vec<f64> = (1..=5)
            .map(|i| d.push(Vec3::new(i as f64, 0.0, 0.0)).x)
            .collect();
        assert_eq!(out, vec![0.0, 0.0, 1.0, 2.0, 3.0]);
        let mut none = InputDelay::new(0);
        assert_eq!(none.push(Vec3::new(4.0, 0.0, 0.0)).x, 4.0);
    }

    #[test]
    fn jitter_stays_in_band_and_is_held() {
        let cfg = DelayConfig {
            seconds: 1.0,
            jitter_seconds: 0.3,
            jitter_period_s: 1.0,
            input_seconds: 0.0,
        };
        let mut p = DelayProcess::new(&cfg, 9);
        let mut prev = p.at(0.0);
        let mut changes = 0;
        for k in 1..1000 {
            let d = p.at(k as f64 * 0.1);
            assert!((0.7..=1.3).contains(&d));
            if d != prev {
                changes += 1;
                assert_eq!(k % 10, 0, "changed off the period at sample {k}");
            }
            prev = d;
        }
        assert!(changes > 50);
    }
}
