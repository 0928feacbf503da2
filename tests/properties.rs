//! Property tests over random valid configurations: the simulation never panics, and every
//! metric is finite unless the run reports a divergence.

use auvlab::core::config::Config;
use auvlab::core::current::CurrentVariation;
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

prop_compose! {
    fn config()(
        wps in waypoints(),
        lambda in 0.01f64..10.0,
        mu in 0.01f64..10.0,
        zeta in 0.05f64..2.0,
        rho in 0.05f64..1.0,
        nu in 1usize..=5,
        extra_n in 0usize..10,
        ar in 1usize..=7,
        delay in 0.0f64..3.0,
        jitter in 0.0f64..0.5,
        speed in 0.0f64..0.6,
        dir in -180.0f64..180.0,
        vary in any::<bool>(),
        damping in 0.3f64..3.0,
        mismatch in -0.5f64..1.0,
        eq22 in any::<bool>(),
        noise in 0.0f64..0.5,
        dropout in 0.0f64..0.5,
        seed in any::<u64>(),
    ) -> Config {
        let mut c = Config {
            trajectory: Trajectory { waypoints: wps },
            ..Default::default()
        };
        let p = &mut c.controllers;
        p.lambda = lambda;
        p.mu = mu;
        p.zeta = zeta;
        p.rho = rho;
        p.horizon_nu = nu;
        p.horizon_n = nu + extra_n;
        p.ar_order = ar;
        if eq22 {
            p.law = auvlab::core::control::ControlLaw::Eq22;
        }
        c.delay.seconds = delay;
        c.delay.jitter_seconds = jitter;
        c.current.speed = speed;
        c.current.direction_deg = dir;
        c.current.variation = vary.then(CurrentVariation::default);
        c.plant.damping_scale = damping;
        c.observer.model_mismatch = mismatch;
        c.sensors.noise_std = [noise, noise, noise, noise * 0.1, noise * 0.1, noise];
        c.sensors.dropout_probability = dropout;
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
