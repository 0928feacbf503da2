//! Every paper controller's nominal velocity loop closed through the delay it actually sees,
//! and the gain-margin rule that detunes a loop for that delay (issue 25).
//!
//! On one nominal decoupled axis x̄(k+1) = a x̄(k) + b ū(k) ([`super::poles`]), a law that
//! sees y(k) = x̄(k − D) and acts as Δū(k) = k_y y(k) + k_y1 y(k−1) + k_du Δū(k−1),
//! ū(k) = ū(k−1) + Δū(k), closes the loop with the characteristic polynomial
//!
//! ```text
//! p(z) = z^D (z − a)(z − 1)(z − k_du) − b z (k_y z + k_y1)        (degree D + 3)
//! ```
//!
//! (multiply x̄(z − a) = b ū, ū(1 − z⁻¹) = Δū, Δū(1 − k_du z⁻¹) = (k_y + k_y1 z⁻¹) z^{−D} x̄
//! through by z^{D+2}). D is what the loop sees: MFAC and MFAPC the measurement delay plus the
//! input delay (in samples); FMFAPC whatever part of the measurement delay its observer does
//! not predict over (the observer also predicts over the input delay).
//!
//! The loop is stable when all D + 3 roots lie in the unit disc. D reaches 1,500 samples
//! (10 s + 5 s at T_s = 0.01 s), too many for dense eigenvalues, so the roots inside a circle
//! of radius r are counted by the argument principle: the winding number of p along the
//! circle, sampled at 64 (D + 4) points and at least 4,096: the z^D factor turns D times,
//! so each step turns it by at most 1/64 of a turn, and a root is miscounted only within
//! about 1/40 of a step of the circle. The largest |z| is then the radius found by bisection
//! where the count reaches D + 3; unit tests check both against dense eigenvalues.
//!
//! # The detuning rule (`controllers.detune_for_delay`)
//!
//! A control engineer who finds the loop unstable through its delay lowers its gain until it
//! is stable with a margin. We write that rule down once, as the textbook gain margin of 2
//! (6 dB; e.g. Åström & Hägglund, *Advanced PID control*, 2006, §4.4), loop by loop: each
//! input's step factor ρ_i is ρ times the largest γ_i ∈ (0, 1] at which that axis's nominal
//! loop through its delay stays stable at twice the gain, 2γ_iρ (an engineer tunes each
//! thruster's loop on its own; one γ for all three would let the slowest axis, surge, slow
//! the others). The rule knows only the nominal model and the delay, never a run's result;
//! at γ_i = 1 (a loop that already has the margin) nothing changes.

use serde::{Deserialize, Serialize};

use super::poles::{mfac_axis_law, mfapc_axis_law, nominal_axes, AxisLaw, NominalAxis};
use super::{short, Check};
use crate::config::Config;
use crate::control::ControllerKind;
use crate::math;

/// The paper's controllers, in the order the checks report them.
const PAPER: [ControllerKind; 3] = [
    ControllerKind::Mfac,
    ControllerKind::Mfapc,
    ControllerKind::Fmfapc,
];

/// The axes' names, in [`nominal_axes`]' order.
const AXES: [&str; 3] = ["surge", "sway", "yaw"];

/// One paper controller's nominal loops through the delay it sees.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DelayedLoop {
    /// The controller.
    pub controller: ControllerKind,
    /// The delay its loop sees, in samples (see the module docs).
    pub delay_samples: usize,
    /// The step factor each axis's loop runs with, [surge, sway, yaw]: ρ, or γ_iρ when
    /// `controllers.detune_for_delay` is on and the controller is one the switch applies to.
    pub rho: [f64; 3],
    /// The largest closed-loop |z| on [surge, sway, yaw] at that ρ (< 1: stable).
    pub radius: [f64; 3],
    /// The gain-margin rule's factors γ_i ∈ (0, 1] on [surge, sway, yaw] (module docs),
    /// whether or not the switch applies them.
    pub detuning: [f64; 3],
}

impl DelayedLoop {
    /// The largest |z| over the three axes.
    pub fn max_radius(&self) -> f64 {
        self.radius.iter().copied().fold(0.0, f64::max)
    }
}

/// The delay (samples) the loop of `kind` sees in `cfg` (module docs).
pub fn loop_delay(cfg: &Config, kind: ControllerKind) -> usize {
    let measured = cfg.delay_samples();
    if kind.spec().uses_observer {
        measured.saturating_sub(cfg.observer_delay_samples())
    } else {
        measured + cfg.input_delay_samples()
    }
}

/// Whether `controllers.detune_for_delay` changes the step factor of `kind`: the paper's
/// baselines, which see the delay (MFAC, MFAPC).
pub fn detuning_applies(kind: ControllerKind) -> bool {
    matches!(kind, ControllerKind::Mfac | ControllerKind::Mfapc)
}

fn axis_law(cfg: &Config, kind: ControllerKind, axis: usize, rho: f64) -> AxisLaw {
    match kind {
        ControllerKind::Mfac => mfac_axis_law(cfg, axis, rho),
        _ => mfapc_axis_law(cfg, axis, rho),
    }
}

type Complex = nalgebra::Complex<f64>;

/// r e^{iθ} with the core's platform-independent sine and cosine (the detuned ρ enters the
/// simulation, whose results are the same natively and in wasm).
fn polar(r: f64, theta: f64) -> Complex {
    let (s, c) = math::sin_cos(theta);
    Complex::new(r * c, r * s)
}

/// r^d for r > 0.
fn pow(r: f64, d: f64) -> f64 {
    math::exp(d * math::ln(r))
}

/// The module docs' p(z) of one axis's loop, evaluated in closed form (its z^D by polar
/// powers, so a long delay costs nothing extra).
#[derive(Clone, Copy, Debug)]
struct LoopPoly {
    axis: NominalAxis,
    law: AxisLaw,
    delay: usize,
}

impl LoopPoly {
    fn new(axis: NominalAxis, law: AxisLaw, delay: usize) -> Self {
        Self { axis, law, delay }
    }

    fn degree(&self) -> usize {
        self.delay + 3
    }

    /// p(z) for |z| ≤ 1 from z and z^D; for |z| > 1, p(z) / z^{D+3} (a function of 1/z whose
    /// powers cannot overflow; its winding number is p's minus (D + 3)) from 1/z and
    /// z^{−(D+1)}.
    fn value(&self, outside: bool, z_or_inverse: Complex, power: Complex) -> Complex {
        let (a, k, b) = (self.axis.a, self.law.k_du, self.axis.b);
        let (k_y, k_y1) = (self.law.k_y, self.law.k_y1);
        if outside {
            // c(z)/z³ − b (k_y z^{−D−1} + k_y1 z^{−D−2}), with w = 1/z:
            // (1 − a w)(1 − w)(1 − k w) − b z^{−D−1} (k_y + k_y1 w)
            let w = z_or_inverse;
            (-w * a + 1.0) * (-w + 1.0) * (-w * k + 1.0) - power * (w * k_y1 + k_y) * b
        } else {
            // z^D c(z) − b z (k_y z + k_y1)
            let z = z_or_inverse;
            power * (z - a) * (z - 1.0) * (z - k) - z * (z * k_y + k_y1) * b
        }
    }

    /// Number of roots strictly inside |z| < `r`, by the winding number along the circle
    /// (module docs). A root on the sampled circle counts as outside. The samples walk the
    /// circle by fixed rotations (two complex products a sample instead of a sine, a cosine
    /// and a power; the rounding that accumulates over 10⁵ steps is ~10⁻¹¹, far below what
    /// the count resolves).
    fn roots_inside(&self, r: f64, min_samples: usize) -> usize {
        let degree = self.degree();
        let samples = (64 * (degree + 1)).max(min_samples);
        let step = std::f64::consts::TAU / samples as f64;
        let d = self.delay as f64;
        let outside = r > 1.0;
        // z (or 1/z) and z^D (or z^{−(D+1)}) at θ = 0, and their rotations per sample.
        let (mut z, mut power, turn_z, turn_power) = if outside {
            (
                Complex::new(1.0 / r, 0.0),
                Complex::new(pow(r, -(d + 1.0)), 0.0),
                polar(1.0, -step),
                polar(1.0, -(d + 1.0) * step),
            )
        } else {
            (
                Complex::new(r, 0.0),
                Complex::new(pow(r, d), 0.0),
                polar(1.0, step),
                polar(1.0, d * step),
            )
        };
        let usable = |w: Complex| w.norm_sqr() != 0.0 && w.re.is_finite() && w.im.is_finite();
        let mut total = 0.0;
        let mut prev = self.value(outside, z, power);
        if !usable(prev) {
            return 0;
        }
        for _ in 0..samples {
            z *= turn_z;
            power *= turn_power;
            let w = self.value(outside, z, power);
            if !usable(w) {
                return 0;
            }
            // arg(w / prev) in (−π, π].
            let ratio = w * prev.conj();
            total += math::atan2(ratio.im, ratio.re);
            prev = w;
        }
        if !total.is_finite() {
            return 0;
        }
        let winding = math::round(total / std::f64::consts::TAU) as i64;
        let count = if outside {
            winding + degree as i64
        } else {
            winding
        };
        count.clamp(0, degree as i64) as usize
    }

    /// Whether every root is inside the unit circle (a root within a few 10⁻⁵ of it may be
    /// misjudged; on the nearly marginal surge axis that moves the detuning factor by a few
    /// per cent: checked against dense eigenvalues, 0.0088 against 0.00881).
    fn stable(&self) -> bool {
        self.roots_inside(1.0, 4096) == self.degree()
    }

    /// The largest root modulus, by bisection on [`LoopPoly::roots_inside`].
    fn spectral_radius(&self) -> f64 {
        let (a, k, b) = (self.axis.a, self.law.k_du, self.axis.b);
        // Cauchy's bound (monic): every root has |z| < 1 + Σ|c_i|; the terms are summed
        // separately, which bounds the combined coefficients too (they share powers for D ≤ 2).
        let terms = [
            a + 1.0 + k,
            a + k + a * k,
            a * k,
            b * self.law.k_y,
            b * self.law.k_y1,
        ];
        let mut hi = 1.0 + terms.iter().map(|c| c.abs()).sum::<f64>();
        let mut lo = 0.0;
        // 32 halvings of a bound below 10 leave the radius to ~10⁻⁹, beyond what the count resolves.
        for _ in 0..32 {
            let mid = 0.5 * (lo + hi);
            if self.roots_inside(mid, 4096) == self.degree() {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        hi
    }
}

/// The smallest detuning factor the rule tries (2⁻²⁰); a loop that has no gain margin of 2
/// even there is reported as such.
pub const DETUNING_FLOOR: f64 = 1.0 / 1_048_576.0;

/// The gain-margin rule's factors γ_i ∈ (0, 1] on [surge, sway, yaw] for the loops of
/// `kind` in `cfg` (module docs).
pub fn detuning_factor(cfg: &Config, kind: ControllerKind) -> [f64; 3] {
    let axes = nominal_axes(cfg);
    let delay = loop_delay(cfg, kind);
    let rho = cfg.controllers.rho;
    core::array::from_fn(|i| {
        let margin_holds = |kappa: f64| {
            LoopPoly::new(axes[i], axis_law(cfg, kind, i, 2.0 * kappa * rho), delay).stable()
        };
        if margin_holds(1.0) {
            return 1.0;
        }
        // Down in quarter octaves to the first γ with the margin, then bisect the last step.
        let (mut good, mut bad) = (None, 1.0);
        for j in 1..=80 {
            let kappa = math::exp(-(j as f64) / 4.0 * std::f64::consts::LN_2);
            if margin_holds(kappa) {
                good = Some(kappa);
                break;
            }
            bad = kappa;
        }
        let Some(mut good) = good else {
            return DETUNING_FLOOR;
        };
        for _ in 0..10 {
            let mid = math::sqrt(good * bad);
            if margin_holds(mid) {
                good = mid;
            } else {
                bad = mid;
            }
        }
        good
    })
}

/// The step factors [ρ_u, ρ_v, ρ_r] `kind` runs with in `cfg`: ρ on every axis, times the
/// detuning factors when `controllers.detune_for_delay` is on and applies to `kind`.
pub fn effective_rho(cfg: &Config, kind: ControllerKind) -> [f64; 3] {
    let rho = cfg.controllers.rho;
    if cfg.controllers.detune_for_delay && detuning_applies(kind) {
        detuning_factor(cfg, kind).map(|k| k * rho)
    } else {
        [rho; 3]
    }
}

/// The three paper controllers' loops through their delays (module docs).
pub fn delayed_loops(cfg: &Config) -> Vec<DelayedLoop> {
    let axes = nominal_axes(cfg);
    PAPER
        .iter()
        .map(|&kind| {
            let delay = loop_delay(cfg, kind);
            let detuning = detuning_factor(cfg, kind);
            let rho = if cfg.controllers.detune_for_delay && detuning_applies(kind) {
                detuning.map(|k| k * cfg.controllers.rho)
            } else {
                [cfg.controllers.rho; 3]
            };
            let radius = core::array::from_fn(|i| {
                LoopPoly::new(axes[i], axis_law(cfg, kind, i, rho[i]), delay).spectral_radius()
            });
            DelayedLoop {
                controller: kind,
                delay_samples: delay,
                rho,
                radius,
                detuning,
            }
        })
        .collect()
}

/// [`delayed_loops`] as checks, one per paper controller: passed when every axis is stable
/// through the delay; `value` is the largest |z|.
pub fn delayed_loop_checks(cfg: &Config) -> Vec<Check> {
    let ts = cfg.simulation.sample_time;
    delayed_loops(cfg)
        .into_iter()
        .map(|l| {
            let kind = l.controller;
            let law = if kind == ControllerKind::Mfac {
                "eq 34"
            } else {
                "eq 23"
            };
            let worst = l.max_radius();
            let passed = worst < 1.0;
            let detuned = cfg.controllers.detune_for_delay && detuning_applies(kind);
            let axes: Vec<String> = (0..3)
                .map(|i| {
                    let rho = if detuned {
                        format!(" at ρ = {}", short(l.rho[i]))
                    } else {
                        String::new()
                    };
                    format!("{} |z| = {:.3}{rho}", AXES[i], l.radius[i])
                })
                .collect();
            let kappas = l.detuning.map(short).join(", ");
            let floor = if l.detuning.contains(&DETUNING_FLOOR) {
                " (no γ down to 2⁻²⁰ gives the margin on every axis)"
            } else {
                ""
            };
            let seen = if kind.spec().uses_observer {
                format!(
                    "the {} of {} samples its observer does not predict over",
                    l.delay_samples,
                    cfg.delay_samples()
                )
            } else {
                format!(
                    "{} samples ({} s measurement + input delay)",
                    l.delay_samples,
                    short(l.delay_samples as f64 * ts)
                )
            };
            let rule = if l.detuning.iter().all(|&k| k == 1.0) {
                "the gain-margin-2 rule leaves ρ as it is".to_string()
            } else if detuned {
                format!("detuned for the delay by the gain-margin-2 rule, γ = [{kappas}]{floor}")
            } else {
                format!("the gain-margin-2 rule would scale ρ by γ = [{kappas}]{floor} (controllers.detune_for_delay)")
            };
            let verdict = if passed { "stable" } else { "UNSTABLE" };
            Check {
                name: format!(
                    "Nominal loop of {law} ({}) through the delay it sees is stable",
                    kind.name()
                ),
                controller: Some(kind.name().to_string()),
                passed,
                value: Some(worst),
                detail: format!(
                    "{verdict} through {seen}, ρ = {}: {}; {rule}",
                    short(cfg.controllers.rho),
                    axes.join(", ")
                ),
                caveat: "One decoupled axis of the nominal vehicle at Φ̂ = Φ̂(1) (the nominal one-sample Jacobian), a constant delay, no saturation, no current; MFAPC and FMFAPC as eq 23's first block whichever law is chosen. A loop stable here may still limit-cycle at the actuator limits; an unstable one cannot settle.".to_string(),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    /// The loop's state matrix over [x(k), …, x(k−D−1), u(k−1), Δu(k−1)], built directly
    /// from the difference equations (an independent route to the same poles).
    fn state_matrix(axis: NominalAxis, law: AxisLaw, delay: usize) -> DMatrix<f64> {
        let n = delay + 4;
        let (iu, idu) = (delay + 2, delay + 3);
        let mut m = DMatrix::zeros(n, n);
        // Δu(k) = k_y x(k−D) + k_y1 x(k−D−1) + k_du Δu(k−1); u(k) = u(k−1) + Δu(k).
        let du = |m: &mut DMatrix<f64>, row: usize, scale: f64| {
            m[(row, delay)] += scale * law.k_y;
            m[(row, delay + 1)] += scale * law.k_y1;
            m[(row, idu)] += scale * law.k_du;
        };
        m[(0, 0)] += axis.a;
        m[(0, iu)] += axis.b;
        du(&mut m, 0, axis.b);
        for i in 1..=delay + 1 {
            m[(i, i - 1)] = 1.0;
        }
        m[(iu, iu)] = 1.0;
        du(&mut m, iu, 1.0);
        du(&mut m, idu, 1.0);
        m
    }

    #[test]
    fn winding_count_agrees_with_dense_eigenvalues() {
        let cfg = Config::default();
        let axes = nominal_axes(&cfg);
        for kind in [ControllerKind::Mfac, ControllerKind::Mfapc] {
            for delay in [0, 1, 5, 12, 30] {
                for rho in [0.05, 1.0, 4.0] {
                    for (i, &axis) in axes.iter().enumerate() {
                        let law = axis_law(&cfg, kind, i, rho);
                        let dense = state_matrix(axis, law, delay)
                            .complex_eigenvalues()
                            .iter()
                            .map(|z| z.norm())
                            .fold(0.0, f64::max);
                        let ours = LoopPoly::new(axis, law, delay).spectral_radius();
                        assert!(
                            (ours - dense).abs() < 1e-4,
                            "{kind:?} D={delay} ρ={rho} axis {i}: {ours} vs {dense}"
                        );
                    }
                }
            }
        }
    }

    /// Regression (issue 25): at Table 2's gains the baselines' loops are unstable through
    /// the 1.2 s delay, and the check says so; FMFAPC's observer leaves it no delay.
    #[test]
    fn issue_25_the_delayed_check_fails_for_a_loop_unstable_through_its_delay() {
        let cfg = Config::default();
        let checks = delayed_loop_checks(&cfg);
        let by = |name: &str| {
            checks
                .iter()
                .find(|c| c.controller.as_deref() == Some(name))
                .unwrap()
        };
        for name in ["MFAC", "MFAPC"] {
            let c = by(name);
            assert!(!c.passed && c.value.unwrap() > 1.0, "{c:?}");
            assert!(
                c.name.contains("delay") && c.detail.contains("UNSTABLE"),
                "{c:?}"
            );
        }
        let f = by("FMFAPC");
        assert!(f.passed && f.value.unwrap() < 1.0, "{f:?}");
        // Without the delay every loop is stable.
        let mut free = cfg.clone();
        free.delay.seconds = 0.0;
        assert!(delayed_loop_checks(&free).iter().all(|c| c.passed));
    }

    #[test]
    fn the_detuning_rule_gives_a_gain_margin_of_two_and_nothing_when_it_holds() {
        let mut cfg = Config::default();
        cfg.controllers.detune_for_delay = true;
        let axes = nominal_axes(&cfg);
        for kind in [ControllerKind::Mfac, ControllerKind::Mfapc] {
            let kappa = detuning_factor(&cfg, kind);
            let delay = loop_delay(&cfg, kind);
            let rho = effective_rho(&cfg, kind);
            for i in 0..3 {
                assert!(kappa[i] < 1.0, "{kind:?} axis {i}: {kappa:?}");
                assert_eq!(rho[i], kappa[i] * cfg.controllers.rho);
                let ok =
                    |r: f64| LoopPoly::new(axes[i], axis_law(&cfg, kind, i, r), delay).stable();
                // Stable at twice the detuned gain, and the margin is tight (within the bisection).
                assert!(ok(rho[i]) && ok(2.0 * rho[i]), "{kind:?} axis {i}");
                assert!(
                    !ok(2.0 * rho[i] * 1.01),
                    "{kind:?} axis {i}: γ = {kappa:?} is not the largest"
                );
                // The same margin by dense eigenvalues: stable at 2γρ, unstable 5 % above.
                let dense = |r: f64| {
                    state_matrix(axes[i], axis_law(&cfg, kind, i, r), delay)
                        .complex_eigenvalues()
                        .iter()
                        .map(|z| z.norm())
                        .fold(0.0, f64::max)
                };
                let (at, above) = (dense(2.0 * rho[i]), dense(2.1 * rho[i]));
                assert!(at < 1.0 && above > 1.0, "{kind:?} axis {i}: {at}, {above}");
            }
            // The loops run with those factors, and the check reports them stable.
            let check = delayed_loop_checks(&cfg)
                .into_iter()
                .find(|c| c.controller.as_deref() == Some(kind.name()))
                .unwrap();
            assert!(check.passed, "{check:?}");
        }
        // The switch does not touch FMFAPC, and a loop that already has the margin keeps ρ.
        assert_eq!(
            effective_rho(&cfg, ControllerKind::Fmfapc),
            [cfg.controllers.rho; 3]
        );
        cfg.delay.seconds = 0.0;
        assert_eq!(detuning_factor(&cfg, ControllerKind::Mfapc), [1.0; 3]);
    }
}
