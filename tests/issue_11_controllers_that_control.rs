//! Issue 11, "Controllers that really control": on both paper scenarios, with the shipped
//! defaults, the inputs are control a reviewer accepts and the PJM estimate follows the
//! plant's true one-sample Jacobian. The thresholds are the issue's own.

use auvlab::core::config::{Config, ControllerKind};
use auvlab::core::metrics::Metrics;
use auvlab::core::sim::Simulation;
use auvlab::core::trajectory::Preset;

/// Every lane's metrics, with the true Jacobian recorded (for the PJM metrics).
fn metrics(mut cfg: Config) -> Vec<(ControllerKind, Metrics)> {
    cfg.recording.true_pjm = true;
    let r = Simulation::with_recording(&cfg, false).unwrap().run();
    r.lanes
        .iter()
        .map(|l| {
            assert!(l.diverged.is_none(), "{}: {:?}", l.controller, l.diverged);
            (l.controller, l.metrics)
        })
        .collect()
}

/// A thrust limit cycle like the one the issue found (surge period ≈ 1.6 s) swings ~75 times
/// a minute; braking and turning at the scenarios' corners swing a few times.
const MAX_REVERSALS_PER_MIN: f64 = 6.0;

#[test]
fn fmfapc_inputs_stay_off_their_limits_and_do_not_limit_cycle() {
    for preset in [Preset::Comb, Preset::Hexagon] {
        for (kind, m) in metrics(Config::preset(preset)) {
            if kind != ControllerKind::Fmfapc {
                continue;
            }
            for axis in 0..3 {
                assert!(
                    m.saturated_fraction[axis] <= 0.10,
                    "{preset:?} FMFAPC axis {axis} at its limit in {:.1} % of the samples",
                    100.0 * m.saturated_fraction[axis]
                );
                assert!(
                    m.input_reversals_per_min[axis] <= MAX_REVERSALS_PER_MIN,
                    "{preset:?} FMFAPC axis {axis}: {:.1} reversals per minute",
                    m.input_reversals_per_min[axis]
                );
            }
        }
    }
}

fn assert_follows(preset: Preset, kind: ControllerKind, m: &Metrics) {
    let w = m.pjm_within_factor2.expect("true_pjm was on");
    for (axis, share) in w.iter().enumerate() {
        assert!(
            *share >= 0.8,
            "{preset:?} {kind}: φ̂ of axis {axis} within 2× of the truth in only {:.1} % of the samples after 30 s",
            100.0 * share
        );
    }
    assert!(m.pjm_rel_error.unwrap() < 0.5, "{preset:?} {kind}: {m:?}");
}

#[test]
fn fmfapc_estimate_follows_the_true_jacobian_with_the_delay() {
    for preset in [Preset::Comb, Preset::Hexagon] {
        for (kind, m) in metrics(Config::preset(preset)) {
            if kind == ControllerKind::Fmfapc {
                assert_follows(preset, kind, &m);
            }
        }
    }
}

#[test]
fn without_delay_every_estimate_follows_the_true_jacobian() {
    for preset in [Preset::Comb, Preset::Hexagon] {
        let mut cfg = Config::preset(preset);
        cfg.delay.seconds = 0.0;
        for (kind, m) in metrics(cfg) {
            assert_follows(preset, kind, &m);
        }
    }
}

/// The estimator learns rather than sitting at a lucky Φ̂(1): started at twice the nominal
/// Jacobian (a relative error of 1), FMFAPC's estimate comes down towards the truth. It
/// does not get all the way (median error 0.57 measured), because every reset puts it back
/// at Φ̂(1): the reset rule's target is the prior.
#[test]
fn an_estimate_started_off_the_truth_comes_towards_it() {
    let mut cfg = Config::preset(Preset::Comb);
    let c = 2.0 * cfg.controllers.normalisation.nominal_pjm;
    cfg.controllers.phi_init = [[c, 0.0, 0.0], [0.0, c, 0.0], [0.0, 0.0, c]];
    for (kind, m) in metrics(cfg) {
        if kind == ControllerKind::Fmfapc {
            let e = m.pjm_rel_error.unwrap();
            assert!(e < 0.8, "median relative error {e}, started at 1");
            let w = m.pjm_within_factor2.unwrap();
            assert!(w.iter().all(|s| *s >= 0.8), "{w:?}");
        }
    }
}
