//! The paper's claims, checked on our implementation with one shared plant, guidance law and
//! parameter set (Table 2 plus the documented defaults).

use auvlab::core::config::{Config, ControllerKind};
use auvlab::core::metrics::Metrics;
use auvlab::core::sim::Simulation;
use auvlab::core::trajectory::Preset;

fn metrics(cfg: &Config) -> [Metrics; 3] {
    let r = Simulation::with_recording(cfg, false).unwrap().run();
    for l in &r.lanes {
        assert!(l.diverged.is_none(), "{}: {:?}", l.controller, l.diverged);
    }
    ControllerKind::ALL.map(|k| r.lane(k).unwrap().metrics)
}

/// Tables 3–4: MAD_x and MAD_y order FMFAPC < MFAPC < MFAC in both scenarios, with d = 1.2 s
/// and the paper's 0.2 m/s current.
#[test]
fn mad_ordering_fmfapc_mfapc_mfac_in_both_paper_scenarios() {
    for preset in [Preset::Comb, Preset::Hexagon] {
        let [f, p, m] = metrics(&Config::preset(preset));
        for (axis, vals) in [
            ("x", [f.x.mad, p.x.mad, m.x.mad]),
            ("y", [f.y.mad, p.y.mad, m.y.mad]),
        ] {
            assert!(
                vals[0] < vals[1] && vals[1] < vals[2],
                "{preset:?} MAD_{axis}: FMFAPC {:.3}, MFAPC {:.3}, MFAC {:.3}",
                vals[0],
                vals[1],
                vals[2]
            );
        }
    }
}

/// The delayed loops of MFAC and MFAPC oscillate, so their single-run MADs move a lot with
/// small parameter changes; the ordering also holds on average over a neighbourhood of
/// Table 2 (λ ± 10 %, guidance gain ± 10 %), which is the robust form of the claim.
#[test]
fn mad_ordering_holds_on_average_around_table_2() {
    for preset in [Preset::Comb, Preset::Hexagon] {
        let mut sums = [[0.0; 2]; 3];
        let mut n = 0.0;
        for lambda in [0.5, 0.56, 0.62] {
            for gain in [0.09, 0.1, 0.11] {
                let mut cfg = Config::preset(preset);
                cfg.controllers.lambda = lambda;
                cfg.guidance.position_gain = gain;
                for (s, m) in sums.iter_mut().zip(metrics(&cfg)) {
                    s[0] += m.x.mad;
                    s[1] += m.y.mad;
                }
                n += 1.0;
            }
        }
        for (axis, name) in ["x", "y"].iter().enumerate() {
            let [f, p, m] = sums.map(|s| s[axis] / n);
            assert!(
                f < p && p < m,
                "{preset:?} mean MAD_{name}: {f:.3} {p:.3} {m:.3}"
            );
        }
    }
}

/// Without delay the observer has nothing to compensate: FMFAPC is no worse than MFAPC.
#[test]
fn without_delay_fmfapc_is_no_worse_than_mfapc() {
    for preset in [Preset::Comb, Preset::Hexagon] {
        let mut cfg = Config::preset(preset);
        cfg.delay.seconds = 0.0;
        let [f, p, _] = metrics(&cfg);
        for (axis, a, b) in [("x", f.x.mad, p.x.mad), ("y", f.y.mad, p.y.mad)] {
            assert!(
                a <= b * 1.05 + 0.02,
                "{preset:?} MAD_{axis}: FMFAPC {a:.3} vs MFAPC {b:.3}"
            );
        }
    }
}

/// The delay is what separates the methods: with it, MFAPC on the delayed measurement does
/// markedly worse than without it, while FMFAPC stays close to its delay-free result.
#[test]
fn the_observer_removes_most_of_the_delays_harm() {
    for preset in [Preset::Comb, Preset::Hexagon] {
        let delayed = metrics(&Config::preset(preset));
        let mut cfg = Config::preset(preset);
        cfg.delay.seconds = 0.0;
        let free = metrics(&cfg);
        let harm =
            |i: usize| (delayed[i].x.mad + delayed[i].y.mad) - (free[i].x.mad + free[i].y.mad);
        assert!(
            harm(0) < 0.5 * harm(1),
            "{preset:?}: FMFAPC harm {:.3}, MFAPC harm {:.3}",
            harm(0),
            harm(1)
        );
    }
}

/// Remark 4: the method is only as good as its measurements. Noise on the measured state
/// degrades FMFAPC, whose observer and estimator both work on it. (MFAC and MFAPC are already
/// in delay-driven limit cycles; noise can even dither those down, so no claim is made there.)
#[test]
fn measurement_noise_degrades_fmfapc() {
    for preset in [Preset::Comb, Preset::Hexagon] {
        let clean = metrics(&Config::preset(preset));
        let mut cfg = Config::preset(preset);
        cfg.sensors.noise_std = [0.5, 0.5, 2.0, 0.05, 0.02, 1.0];
        let noisy = metrics(&cfg);
        let (a, b) = (
            clean[0].x.mad + clean[0].y.mad,
            noisy[0].x.mad + noisy[0].y.mad,
        );
        assert!(
            b > a * 1.05,
            "{preset:?} FMFAPC MAD_x + MAD_y: clean {a:.3}, noisy {b:.3}"
        );
    }
}
