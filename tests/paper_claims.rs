//! The paper's claims, checked on our implementation with one shared plant, guidance law and
//! parameter set (Table 2 plus the documented defaults).

use auvlab::core::batch::{Interval, Neighbourhood, RunMetrics};
use auvlab::core::config::{Config, ControllerKind};
use auvlab::core::metrics::Metrics;
use auvlab::core::sim::Simulation;
use auvlab::core::trajectory::Preset;

fn metrics(cfg: &Config) -> [Metrics; 3] {
    let r = Simulation::with_recording(cfg, false).unwrap().run();
    for l in &r.lanes {
        assert!(l.diverged.is_none(), "{}: {:?}", l.controller, l.diverged);
    }
    [
        ControllerKind::Fmfapc,
        ControllerKind::Mfapc,
        ControllerKind::Mfac,
    ]
    .map(|k| r.lane(k).unwrap().metrics)
}

/// Tables 3–4's claim, FMFAPC ahead of both baselines, as a claim about a seeded
/// neighbourhood of each scenario (λ and guidance gains ±10 %, current direction ±15°, speed
/// ±25 %; `auvlab reproduce --runs N` reports the same), not about one chaotic operating
/// point: in MAD_x and MAD_y FMFAPC's 95 % confidence interval lies below MFAPC's and
/// MFAC's; in MAD_yaw it is at least not above either (on the comb MFAC's heading error is
/// as small as FMFAPC's). The paper's second claim, MFAPC ahead of MFAC, does not hold here
/// once both use §3.2's reset rule as printed (issue 25): on the comb MFAC is ahead, on the
/// hexagon they overlap; the README reports that ordering and asserts nothing about it.
/// (STD is the spread of the output itself, eq 35, and orders nothing; see the README.)
/// Picks one number out of a controller's metrics.
type Pick = fn(&Metrics) -> f64;

#[test]
fn fmfapc_leads_both_baselines_over_a_neighbourhood_of_each_scenario() {
    let nb = Neighbourhood { runs: 10, seed: 1 };
    for preset in [Preset::Comb, Preset::Hexagon] {
        let base = Config::preset(preset);
        let runs: Vec<RunMetrics> = (0..nb.runs).map(|i| nb.run(&base, i).unwrap()).collect();
        let axes: [(&str, Pick); 3] = [
            ("MAD_x", |m| m.x.mad),
            ("MAD_y", |m| m.y.mad),
            ("MAD_yaw", |m| m.yaw.mad),
        ];
        for (name, pick) in axes {
            let [f, p, m] = [0, 1, 2].map(|k| {
                let v: Vec<f64> = runs
                    .iter()
                    .map(|r| r.metrics[k].as_ref().map_or(f64::INFINITY, pick))
                    .collect();
                Interval::of(&v).unwrap()
            });
            let shown = format!(
                "{preset:?} {name}: FMFAPC {:.3} ± {:.3}, MFAPC {:.3} ± {:.3}, MFAC {:.3} ± {:.3}",
                f.mean, f.ci95, p.mean, p.ci95, m.mean, m.ci95
            );
            assert_eq!([f.n, p.n, m.n], [nb.runs; 3], "a run diverged: {shown}");
            let separated = |a: &Interval, b: &Interval| a.mean + a.ci95 < b.mean - b.ci95;
            if name == "MAD_yaw" {
                assert!(!separated(&p, &f) && !separated(&m, &f), "{shown}");
            } else {
                assert!(separated(&f, &p) && separated(&f, &m), "{shown}");
            }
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
