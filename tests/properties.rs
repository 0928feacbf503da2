//! Property tests over random valid configurations: the simulation never panics, and every
//! metric is finite unless the run reports a divergence.

use auvlab::core::config::Config;
use auvlab::core::current::CurrentVariation;
use auvlab::core::params::{self, Scale};
use auvlab::core::sim::Simulation;
use auvlab::core::trajectory::{Trajectory, Waypoint};
use proptest::prelude::*;

fn waypoints() -> impl Strategy<Value = Vec<Waypoint>> {
    prop::collection::vec((1.0f64..60.0, -80.0f64..80.0, -80.0f64..80.0), 1..6).prop_map(|legs| {
        let mut t = 0.0;
        let mut out = vec![Waypoint::new(0.0, 0.0, 0.0)];
        for (dt, x, y) in legs {
            t += dt;
            out.push(Waypoint::new(t, x, y));
        }
        out
    })
}

/// Values a user can set with the mouse: uniform over the parameter's dashboard slider from
/// the parameter table (log-uniform on a log slider).
fn slider_values(path: &'static str) -> BoxedStrategy<f64> {
    let s = params::spec(path)
        .slider
        .expect("a parameter with a slider");
    match s.scale {
        Scale::Linear => (s.min..=s.max).boxed(),
        Scale::Log => (s.min.ln()..=s.max.ln())
            .prop_map(move |l| l.exp().clamp(s.min, s.max))
            .boxed(),
    }
}

/// The table's parameters the generator varies, each within its slider.
const VARIED: [&str; 11] = [
    "controllers.lambda",
    "controllers.mu",
    "controllers.zeta",
    "controllers.rho",
    "delay.seconds",
    "delay.jitter_seconds",
    "current.speed",
    "current.direction_deg",
    "plant.damping_scale",
    "observer.model_mismatch",
    "sensors.dropout_probability",
];

prop_compose! {
    fn config()(
        wps in waypoints(),
        values in VARIED.map(slider_values).to_vec(),
        nu in 1usize..=5,
        extra_n in 0usize..10,
        ar in 1usize..=7,
        vary in any::<bool>(),
        eq22 in any::<bool>(),
        noise in 0.0f64..0.5,
        seed in any::<u64>(),
    ) -> Config {
        let mut c = Config {
            trajectory: Trajectory { waypoints: wps },
            ..Default::default()
        };
        for (path, v) in VARIED.iter().zip(values) {
            params::spec(path).set(&mut c, v);
        }
        let p = &mut c.controllers;
        p.horizon_nu = nu;
        p.horizon_n = nu + extra_n;
        p.ar_order = ar;
        if eq22 {
            p.law = auvlab::core::control::ControlLaw::Eq22;
        }
        c.current.variation = vary.then(CurrentVariation::default);
        c.sensors.noise_std = [noise, noise, noise, noise * 0.1, noise * 0.1, noise];
        c.simulation.seed = seed;
        c
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn random_valid_configs_run_without_panic_or_silent_nan(cfg in config()) {
        prop_assert!(cfg.validate().is_ok(), "generator made an invalid config: {:?}", cfg.validate());
        let r = Simulation::with_recording(&cfg, false).unwrap().run();
        prop_assert_eq!(r.lanes.len(), 3);
        for lane in &r.lanes {
            let m = lane.metrics;
            let all = [m.x.std, m.x.mad, m.y.std, m.y.mad, m.yaw.std, m.yaw.mad, m.control_effort, m.cross_track_mean];
            if lane.diverged.is_none() {
                prop_assert!(all.iter().all(|v| v.is_finite()), "{}: non-finite metric {:?}", lane.controller, all);
                prop_assert_eq!(m.samples, cfg.steps() + 1);
            }
        }
    }

    #[test]
    fn any_json_text_gives_a_config_or_a_message(text in "\\PC{0,200}") {
        // Never panics; an error always says something.
        if let Err(e) = Config::from_json(&text) {
            prop_assert!(!e.to_string().is_empty());
        }
    }
}

/// Every number in a config JSON file, as a JSON pointer.
fn numeric_leaves(v: &serde_json::Value, path: String, out: &mut Vec<(String, bool)>) {
    match v {
        serde_json::Value::Number(n) => out.push((path, n.is_u64() || n.is_i64())),
        serde_json::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                numeric_leaves(x, format!("{path}/{i}"), out);
            }
        }
        serde_json::Value::Object(m) => {
            for (k, x) in m {
                numeric_leaves(x, format!("{path}/{k}"), out);
            }
        }
        _ => {}
    }
}

/// Regression (a negative `guidance.max_sway_change` passed validation and panicked in the
/// first step): each number of a config file, set alone to an extreme or edge value, is
/// either refused by validation or simulated without a panic.
#[test]
fn every_config_number_at_an_edge_is_refused_or_simulated() {
    let mut base = Config::default();
    // Fill the optional parts so that their fields are swept too.
    base.current.variation = Some(CurrentVariation::default());
    base.controllers.normalisation.tau_scale = Some(base.tau_scale().into());
    base.controllers.normalisation.nu_scale = Some(base.nu_scale().into());
    base.simulation.duration = Some(8.0);
    base.validate().unwrap();
    let json: serde_json::Value = serde_json::from_str(&base.to_json()).unwrap();
    let mut leaves = Vec::new();
    numeric_leaves(&json, String::new(), &mut leaves);
    assert!(leaves.len() > 60, "only {} numbers found", leaves.len());

    let floats = [
        -1e12, -10.0, -1.0, -1e-6, 0.0, 1e-6, 0.5, 1.0, 2.0, 10.0, 1e4, 1e12,
    ];
    let mut failures = Vec::new();
    let mut simulated = 0;
    for (pointer, integer) in &leaves {
        let mut values: Vec<serde_json::Value> = floats.iter().map(|&f| f.into()).collect();
        if *integer {
            values.extend([0u64, 1, 2, 1000, 1 << 40].map(serde_json::Value::from));
        }
        for value in values {
            let mut edited = json.clone();
            *edited.pointer_mut(pointer).unwrap() = value.clone();
            let Ok(cfg) = Config::from_json(&edited.to_string()) else {
                continue;
            };
            // Keep each run short whatever the edit did to the duration.
            if cfg.steps() > 2000 {
                continue;
            }
            simulated += 1;
            let outcome = std::panic::catch_unwind(|| {
                Simulation::with_recording(&cfg, true).map(|s| s.run().lanes.len())
            });
            match outcome {
                Ok(Ok(3)) => {}
                Ok(other) => failures.push(format!("{pointer} = {value}: {other:?}")),
                Err(_) => failures.push(format!("{pointer} = {value}: panicked")),
            }
        }
    }
    assert!(simulated > 200, "only {simulated} edits were accepted");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
