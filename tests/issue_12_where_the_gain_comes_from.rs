//! Issue 12: the classical references through the controller list, the ablation switches
//! reaching what they name and nothing else, and the statistics of one run being that run.

use auvlab::core::ablation::{self, VARIANTS};
use auvlab::core::batch::Neighbourhood;
use auvlab::core::config::{Config, ControllerKind};
use auvlab::core::control::mfapc::Mfapc;
use auvlab::core::control::Enabled;
use auvlab::core::sim::Simulation;
use auvlab::core::trajectory::{Preset, Trajectory, Waypoint};

/// A straight 150 m leg at 0.5 m/s, no delay and still water.
fn straight_leg() -> Config {
    let mut c = Config::preset(Preset::Comb);
    c.trajectory = Trajectory {
        waypoints: vec![
            Waypoint::new(0.0, 0.0, 0.0),
            Waypoint::new(300.0, 120.0, 90.0),
        ],
    };
    c.delay.seconds = 0.0;
    c.current.speed = 0.0;
    c.simulation.duration = Some(300.0);
    c
}

#[test]
fn the_reference_controllers_track_a_straight_leg_without_delay() {
    let mut cfg = straight_leg();
    cfg.controllers.enabled = Enabled::only(&[ControllerKind::Pi, ControllerKind::SmithPi]);
    let r = Simulation::with_recording(&cfg, false).unwrap().run();
    assert_eq!(r.lanes.len(), 2);
    for l in &r.lanes {
        assert!(l.diverged.is_none(), "{}: {:?}", l.controller, l.diverged);
        let m = &l.metrics;
        // The start from rest costs a few metres at first; the leg itself is held.
        assert!(
            m.cross_track_mean < 0.05,
            "{}: mean cross-track {} m",
            l.controller,
            m.cross_track_mean
        );
        assert!(m.x.mad < 1.0 && m.y.mad < 1.0, "{}: {m:?}", l.controller);
        assert!(
            m.saturated_fraction.iter().all(|&f| f < 0.1),
            "{}: at limit {:?}",
            l.controller,
            m.saturated_fraction
        );
    }
    // With no delay there is nothing to predict (D = 0) and both are tuned for the same
    // half-sample dead time: the Smith predictor is the PI.
    assert_eq!(r.lanes[0].metrics, r.lanes[1].metrics);
}

#[test]
fn a_controller_without_a_pjm_records_none() {
    let mut cfg = straight_leg();
    cfg.controllers.enabled = Enabled::only(&[ControllerKind::SmithPi]);
    let r = Simulation::new(&cfg).unwrap().run();
    let s = &r.lanes[0].series;
    assert!(
        s.phi.is_empty() && s.f_d.is_empty(),
        "a PI has no PJM to record"
    );
    assert_eq!(s.tau.len(), s.t.len());
}

#[test]
fn reference_controllers_are_off_by_default_and_switch_on_by_key() {
    let c = Config::default();
    let on: Vec<_> = c.controllers.enabled.kinds().collect();
    assert_eq!(
        on,
        [
            ControllerKind::Fmfapc,
            ControllerKind::Mfapc,
            ControllerKind::Mfac
        ]
    );
    let mut json: serde_json::Value = serde_json::from_str(&c.to_json()).unwrap();
    json["controllers"]["enabled"] = serde_json::json!({"pi": true, "smith_pi": true});
    let c = Config::from_json(&json.to_string()).unwrap();
    assert_eq!(c.controllers.enabled.kinds().count(), 5);
    json["controllers"]["enabled"] = serde_json::json!({"pid2": true});
    let err = Config::from_json(&json.to_string())
        .unwrap_err()
        .to_string();
    assert!(err.contains("unknown controller `pid2`"), "{err}");
    assert!(err.contains("smith_pi"), "{err}");
}

#[test]
fn every_controller_has_a_distinct_name_key_and_colour() {
    let specs: Vec<_> = ControllerKind::ALL.iter().map(|k| k.spec()).collect();
    for (i, a) in specs.iter().enumerate() {
        for b in &specs[i + 1..] {
            assert_ne!(a.name, b.name);
            assert_ne!(a.key, b.key);
            assert_ne!(a.colour, b.colour);
        }
    }
    for k in ControllerKind::ALL {
        assert_eq!(ControllerKind::from_key(k.spec().key), Some(k));
        assert_eq!(ControllerKind::ALL[k.index()], k);
    }
}

#[test]
fn with_the_ar_prediction_off_the_predicted_pjms_are_the_estimate() {
    let mut cfg = Config::preset(Preset::Comb);
    cfg.simulation.duration = Some(60.0);
    cfg.controllers.enabled = Enabled::only(&[ControllerKind::Mfapc]);
    for ar in [false, true] {
        cfg.controllers.ar_prediction = ar;
        let mut sim = Simulation::new(&cfg).unwrap();
        let mut differs = false;
        while sim.step() {
            let lane = &sim.lanes()[0];
            let c = lane.controller().as_any().downcast_ref::<Mfapc>().unwrap();
            let tr = c.trace();
            for j in 1..tr.horizons.1 {
                if tr.phis[j] != tr.phis[0] {
                    differs = true;
                }
            }
        }
        assert_eq!(differs, ar, "ar_prediction = {ar}");
    }
}

#[test]
fn with_the_disturbance_states_off_the_observer_has_no_bias_estimate() {
    let mut cfg = Config::preset(Preset::Comb);
    cfg.simulation.duration = Some(60.0);
    cfg.controllers.enabled = Enabled::only(&[ControllerKind::Fmfapc]);
    for on in [false, true] {
        cfg.observer.disturbance_states = on;
        let mut sim = Simulation::new(&cfg).unwrap();
        let mut largest = 0.0f64;
        while sim.step() {
            let obs = sim.lanes()[0].observer().unwrap();
            largest = largest.max(obs.last().disturbance.abs().max());
        }
        assert_eq!(
            largest > 0.0,
            on,
            "disturbance_states = {on}: |b̂| up to {largest}"
        );
    }
}

#[test]
fn an_ablation_changes_only_its_own_key() {
    let base = Config::preset(Preset::Hexagon);
    let full = VARIANTS[0].config(&base);
    for v in &VARIANTS[1..] {
        let c = v.config(&base);
        let (a, b) = (
            serde_json::to_value(&full).unwrap(),
            serde_json::to_value(&c).unwrap(),
        );
        let changed = changed_paths(&a, &b, "");
        if v.kind == ControllerKind::Fmfapc {
            assert_eq!(changed.len(), 1, "{}: {changed:?}", v.name);
            let key = changed[0].trim_start_matches('.');
            assert!(
                v.description.contains(key.rsplit('.').next().unwrap()),
                "{}: changes {key}",
                v.name
            );
        } else {
            // Another controller: which one runs differs, and at most the one key its
            // description names (the detuned and coupling-learning baselines, issue 25).
            let own: Vec<&String> = changed
                .iter()
                .filter(|p| !p.starts_with(".controllers.enabled"))
                .collect();
            assert!(
                own.len() <= 1
                    && own
                        .iter()
                        .all(|k| v.description.contains(k.rsplit('.').next().unwrap())),
                "{}: {changed:?}",
                v.name
            );
        }
    }
}

fn changed_paths(a: &serde_json::Value, b: &serde_json::Value, at: &str) -> Vec<String> {
    match (a, b) {
        (serde_json::Value::Object(x), serde_json::Value::Object(y)) => x
            .iter()
            .flat_map(|(k, v)| changed_paths(v, &y[k], &format!("{at}.{k}")))
            .collect(),
        _ if a == b => vec![],
        _ => vec![at.to_string()],
    }
}

#[test]
fn the_statistics_of_one_run_are_that_run() {
    let nb = Neighbourhood { runs: 1, seed: 7 };
    let v = &VARIANTS[0];
    let one = ablation::run_one(v, Preset::Comb, &nb, 0).unwrap().unwrap();
    let single = Simulation::with_recording(&v.config(&Config::preset(Preset::Comb)), false)
        .unwrap()
        .run();
    assert_eq!(one, single.lane(v.kind).unwrap().metrics);
    let results: Vec<_> = (0..ablation::job_count(1))
        .map(|i| {
            let (vi, s, r) = ablation::job(i, 1);
            ablation::run_one(&VARIANTS[vi], ablation::SCENARIOS[s], &nb, r).unwrap()
        })
        .collect();
    let study = ablation::collect(&results, 1);
    let mad_x = study.cells[0][0].intervals[0].unwrap();
    assert_eq!((mad_x.mean, mad_x.n, mad_x.std), (one.x.mad, 1, 0.0));
    assert!(mad_x.ci95.is_infinite());
    let json = ablation::to_json(&study);
    assert!(json["variants"][0]["comb"]["mad_x"]["ci95"].is_null());
    assert_eq!(json["variants"][0]["comb"]["mad_x"]["mean"], one.x.mad);
}
