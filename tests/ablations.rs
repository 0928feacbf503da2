//! The ablation switches (issue 12, item 1): each one reaches the part of the method it names,
//! and the defaults are the full method. FMFAPC's numbers on the comb, measured: MAD_x / MAD_y
//! 1.25 / 1.42 m with everything on; without the observer's disturbance states 1.83 / 2.31 m;
//! compensating no delay 1.99 / 1.84 m with the inputs at their limits 61 % of the time.

use auvlab::core::config::{Config, ControllerKind};
use auvlab::core::metrics::Metrics;
use auvlab::core::observer::ObserverModel;
use auvlab::core::sim::Simulation;
use auvlab::core::trajectory::Preset;

fn run(cfg: &Config, kind: ControllerKind) -> Metrics {
    let r = Simulation::with_recording(cfg, false).unwrap().run();
    let l = r.lane(kind).unwrap();
    assert!(l.diverged.is_none(), "{kind}: {:?}", l.diverged);
    l.metrics
}

#[test]
fn the_defaults_are_the_full_method() {
    let c = Config::default();
    assert!(c.observer.disturbance_states && c.observer.assumed_delay_s.is_none());
    assert_eq!(c.observer.model, ObserverModel::Fuzzy);
    assert!(c.controllers.ar_prediction && c.controllers.reset.enabled);
    assert_eq!(c.observer_delay_samples(), c.delay_samples());
}

#[test]
fn observer_ablations_cost_fmfapc_what_they_take_away() {
    let base = Config::preset(Preset::Comb);
    let full = run(&base, ControllerKind::Fmfapc);
    let score = |m: &Metrics| m.x.mad + m.y.mad;

    let mut no_b = base.clone();
    no_b.observer.disturbance_states = false;
    let m = run(&no_b, ControllerKind::Fmfapc);
    assert!(
        score(&m) > 1.2 * score(&full),
        "{} vs {}",
        score(&m),
        score(&full)
    );

    let mut blind = base.clone();
    blind.observer.assumed_delay_s = Some(0.0);
    let m = run(&blind, ControllerKind::Fmfapc);
    assert!(
        score(&m) > 1.2 * score(&full),
        "{} vs {}",
        score(&m),
        score(&full)
    );
    assert!(m.saturated_fraction[0] > 0.3, "{:?}", m.saturated_fraction);

    let mut single = base.clone();
    single.observer.model = ObserverModel::Single;
    let m = run(&single, ControllerKind::Fmfapc);
    assert_ne!(m, full, "one linear model changed nothing");
}

#[test]
fn predictor_and_reset_ablations_reach_mfapc() {
    let base = Config::preset(Preset::Comb);
    let full = run(&base, ControllerKind::Mfapc);
    for (name, change) in [
        (
            "AR prediction off",
            (|c: &mut Config| c.controllers.ar_prediction = false) as fn(&mut Config),
        ),
        ("reset rules off", |c| c.controllers.reset.enabled = false),
    ] {
        let mut cfg = base.clone();
        change(&mut cfg);
        assert_ne!(
            run(&cfg, ControllerKind::Mfapc),
            full,
            "{name} changed nothing"
        );
    }
}
