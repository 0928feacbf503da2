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

/// Tables 3–4's ordering FMFAPC < MFAPC < MFAC of MAD_x, MAD_y and MAD_yaw, as a claim about
/// a seeded neighbourhood of each scenario (λ and guidance gains ±10 %, current direction
/// ±15°, speed ±25 %; `auvlab reproduce --runs N` reports the same), not about one chaotic
/// operating point: the 95 % confidence intervals of the means must not overlap. Two
/// exceptions in MAD_yaw are measured, not wished away, and there only the means are
/// ordered: on the comb FMFAPC's and MFAPC's intervals overlap (29.4 ± 1.7° against
/// 33.6 ± 2.8° over these 10 runs), on the hexagon MFAPC's and MFAC's (27.1 ± 2.3° against
/// 36.9 ± 14.2°: MFAC's yaw limit cycle makes its spread large). FMFAPC against MFAC is
/// separated everywhere. (STD is the spread of the output itself, eq 35, and orders nothing;
/// see the README.)
/// Picks one number out of a controller's metrics.
type Pick = fn(&Metrics) -> f64;

#[test]
fn mad_ordering_holds_over_a_neighbourhood_of_each_scenario() {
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
            let yaw = name == "MAD_yaw";
            if yaw && preset == Preset::Comb {
                assert!(f.mean < p.mean, "{shown}");
            } else {
                assert!(separated(&f, &p), "{shown}");
            }
            if yaw && preset == Preset::Hexagon {
                assert!(p.mean < m.mean, "{shown}");
            } else {
                assert!(separated(&p, &m), "{shown}");
            }
            assert!(separated(&f, &m), "{shown}");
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
