//! Unit tests of config parsing, validation and migration.

use super::*;

#[test]
fn a_delay_between_samples_is_warned_about_and_a_whole_one_is_not() {
    let mut cfg = Config::default();
    assert!(cfg.warnings().is_empty(), "{:?}", cfg.warnings());
    cfg.delay.seconds = 1.25;
    let w = cfg.warnings();
    assert!(w.len() == 1 && w[0].contains("assumes 13 samples"), "{w:?}");
}

#[test]
fn presets_validate_and_round_trip_through_json() {
    for p in [Preset::Comb, Preset::Hexagon] {
        let c = Config::preset(p);
        c.validate().unwrap();
        let back = Config::from_json(&c.to_json()).unwrap();
        assert_eq!(back, c);
    }
}

#[test]
fn issue_15_true_pjm_is_a_recording_option_and_old_files_still_turn_it_on() {
    let old = Config::from_json(r#"{"simulation": {"true_pjm": true, "seed": 7}}"#).unwrap();
    assert!(old.recording.true_pjm);
    assert_eq!(old.simulation.seed, 7);
    let both = r#"{"simulation": {"true_pjm": true}, "recording": {"true_pjm": false}}"#;
    assert!(
        !Config::from_json(both).unwrap().recording.true_pjm,
        "the new key wins"
    );
    let new = Config::from_json(r#"{"recording": {"true_pjm": true}}"#).unwrap();
    assert_eq!(new, old.clone().tap_seed(1));
    // Recording options are not physics.
    assert!(new.same_physics(&Config::default()));
    let mut other = Config::default();
    other.simulation.seed = 2;
    assert!(!new.same_physics(&other));
}

impl Config {
    fn tap_seed(mut self, seed: u64) -> Self {
        self.simulation.seed = seed;
        self
    }
}

#[test]
fn defaults_are_table_2() {
    let c = Config::default();
    let p = &c.controllers;
    assert_eq!((p.mu, p.zeta, p.rho, p.lambda), (1.0, 0.8, 1.0, 0.56));
    assert_eq!(c.delay.seconds, 1.2);
    assert_eq!(c.current.speed, 0.2);
}

#[test]
fn a_partial_file_takes_defaults_and_unknown_fields_are_rejected() {
    let c = Config::from_json(r#"{"delay": {"seconds": 0.5}}"#).unwrap();
    assert_eq!(c.delay.seconds, 0.5);
    assert_eq!(c.trajectory, Trajectory::comb());
    let err = Config::from_json(r#"{"delay": {"secnds": 0.5}}"#)
        .unwrap_err()
        .to_string();
    assert!(err.contains("secnds"), "{err}");
    let err = Config::from_json(r#"{"colour": 1}"#)
        .unwrap_err()
        .to_string();
    assert!(err.contains("colour"), "{err}");
}

#[test]
fn wrong_version_and_broken_text_are_reported() {
    let err = Config::from_json(r#"{"schema_version": 7}"#)
        .unwrap_err()
        .to_string();
    assert!(err.contains("schema_version 7"), "{err}");
    assert!(Config::from_json("{")
        .unwrap_err()
        .to_string()
        .contains("not valid"));
    let huge = " ".repeat(MAX_CONFIG_BYTES + 1);
    assert!(Config::from_json(&huge)
        .unwrap_err()
        .to_string()
        .contains("bytes"));
}

/// Each invalid field is rejected with a message naming it, its value and the range.
#[test]
fn every_out_of_range_field_is_named() {
    type Edit = fn(&mut Config);
    let cases: Vec<(&str, Edit)> = vec![
        ("controllers.zeta", |c| c.controllers.zeta = 2.5),
        ("controllers.zeta", |c| c.controllers.zeta = 0.0),
        ("controllers.mu", |c| c.controllers.mu = -1.0),
        ("controllers.lambda", |c| c.controllers.lambda = f64::NAN),
        ("controllers.rho", |c| c.controllers.rho = 1.5),
        ("controllers.delta", |c| c.controllers.delta = 0.0),
        ("controllers.horizon_nu", |c| c.controllers.horizon_nu = 0),
        ("controllers.horizon_n", |c| {
            c.controllers.horizon_nu = 4;
            c.controllers.horizon_n = 3
        }),
        ("controllers.ar_order", |c| c.controllers.ar_order = 9),
        ("controllers.reset.alpha", |c| {
            c.controllers.reset.alpha = 0.5
        }),
        ("controllers.phi_init[1][1]", |c| {
            c.controllers.phi_init[1][1] = 0.01
        }),
        ("controllers.phi_init[0][2]", |c| {
            c.controllers.phi_init[0][2] = 0.9
        }),
        ("current.speed", |c| c.current.speed = -0.1),
        ("delay.seconds", |c| c.delay.seconds = f64::INFINITY),
        ("delay.jitter_period_s", |c| c.delay.jitter_period_s = 0.0),
        ("guidance.position_gain", |c| c.guidance.position_gain = 0.0),
        ("guidance.max_sway_change", |c| {
            c.guidance.max_sway_change = -0.01
        }),
        ("guidance.surge_authority", |c| {
            c.guidance.surge_authority = 0.0
        }),
        ("controllers.normalisation.nominal_pjm", |c| {
            c.controllers.normalisation.nominal_pjm = -1.0
        }),
        ("guidance.drift_time_constant_s", |c| {
            c.guidance.drift_time_constant_s = -1.0
        }),
        ("observer.pole", |c| c.observer.pole = 1.0),
        ("observer.assumed_delay_s", |c| {
            c.observer.assumed_delay_s = Some(-0.5)
        }),
        ("observer.model_mismatch", |c| {
            c.observer.model_mismatch = -1.0
        }),
        ("plant.damping_scale", |c| c.plant.damping_scale = 0.0),
        ("plant.vehicle.mass", |c| c.plant.vehicle.mass = 0.0),
        ("plant.vehicle.y_vv", |c| c.plant.vehicle.y_vv = 5.0),
        ("plant.vehicle.tau_max[2]", |c| {
            c.plant.vehicle.tau_max[2] = 0.0
        }),
        ("sensors.dropout_probability", |c| {
            c.sensors.dropout_probability = 1.0
        }),
        ("sensors.noise_std[3]", |c| c.sensors.noise_std[3] = -1.0),
        ("simulation.sample_time", |c| c.simulation.sample_time = 0.0),
        ("simulation.duration", |c| {
            c.simulation.duration = Some(-3.0)
        }),
        ("simulation.duration", |c| {
            c.simulation.sample_time = 0.01;
            c.simulation.duration = Some(7000.0)
        }),
        ("trajectory.waypoints", |c| {
            c.trajectory.waypoints.truncate(1)
        }),
    ];
    for (field, edit) in cases {
        let mut c = Config::default();
        edit(&mut c);
        let msg = match c.validate() {
            Err(e) => e.to_string(),
            Ok(()) => panic!("{field}: accepted"),
        };
        assert!(msg.contains(field), "{field}: {msg}");
        assert!(msg.contains("must be"), "{field}: {msg}");
    }
}
