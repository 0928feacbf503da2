//! Issue 13: every built-in lesson's config runs, and every answer is written from that run's
//! numbers (no placeholder left, no canned text: another run gives another answer).

use auvlab::core::config::ControllerKind;
use auvlab::core::sim::Simulation;
use auvlab::lessons;

#[test]
fn every_lesson_runs_and_answers_from_its_own_numbers() {
    let all = lessons::built_in().unwrap();
    assert!(all.len() >= 8);
    for (i, l) in all.iter().enumerate() {
        assert_eq!(l.id as usize, i + 1, "lessons are numbered in order");
        let cfg = l.config().unwrap();
        let r = Simulation::new(&cfg).unwrap().run();
        let answer = l.answer(&r).unwrap();
        assert!(!answer.contains('{') && !answer.contains('}'), "{answer}");
        assert!(
            answer.chars().any(|c| c.is_ascii_digit()),
            "lesson {}: {answer}",
            l.id
        );
        assert!(
            !answer.contains("NaN") && !answer.contains("inf"),
            "{answer}"
        );
        // The same template on a different run says something else.
        let mut other = cfg.clone();
        other.controllers.lambda *= 2.0;
        other.current.speed *= 0.5;
        let r2 = Simulation::new(&other).unwrap().run();
        assert_ne!(
            l.answer(&r2).unwrap(),
            answer,
            "lesson {}: canned answer",
            l.id
        );
    }
}

// ---- Issue 28 (helper A2): the numbers the lesson texts quote are the lesson configs' own.

/// Every number written into a lesson's text (not its templated answer) agrees with the
/// config it opens: thrust limits, current, delay and samples, horizon, noise, dropout, the
/// nominal Jacobian, and the stability verdict of lesson 8.
#[test]
fn issue28_the_numbers_in_the_lesson_texts_are_the_configs() {
    let all = lessons::built_in().unwrap();
    let by_id = |id: u32| all.iter().find(|l| l.id == id).unwrap();
    let config = |id: u32| by_id(id).config().unwrap();
    let prose = |id: u32| {
        let l = by_id(id);
        format!("{} {} {}", l.text, l.look_at, l.answer)
    };
    let says = |id: u32, quote: &str| {
        assert!(
            prose(id).contains(quote),
            "lesson {id} no longer says {quote:?}"
        );
    };

    let c1 = config(1);
    let tau = c1.plant.vehicle.tau_max;
    says(
        1,
        &format!(
            "{} N of surge thrust and {} N of sway thrust",
            tau[0], tau[1]
        ),
    );
    says(1, &format!("The {} m/s current", c1.current.speed));
    // The sway speed 20 N holds through the water: −Y_v v − Y_|v|v v² = F_v,max.
    let (yv, yvv) = (-c1.plant.vehicle.y_v, -c1.plant.vehicle.y_vv);
    let v = (-yv + (yv * yv + 4.0 * yvv * tau[1]).sqrt()) / (2.0 * yvv);
    assert!((v - 0.08).abs() < 0.005, "{v}");
    says(1, "about 0.08 m/s through the water");

    let c2 = config(2);
    let phi = c2.controllers.phi_init;
    assert!(phi.iter().enumerate().all(|(i, row)| row
        .iter()
        .enumerate()
        .all(|(j, &x)| x == if i == j { 0.1 } else { 0.0 })));
    says(2, "nominal Jacobian is 0.1·I");

    let c3 = config(3);
    let samples = c3.delay.seconds / c3.simulation.sample_time;
    says(
        3,
        &format!("{} s ({} samples)", c3.delay.seconds, samples.round()),
    );
    says(3, &format!("±{} N", c3.plant.vehicle.tau_max[1]));

    let c4 = config(4);
    let n = c4.controllers.horizon_n;
    says(
        4,
        &format!(
            "N = {n} looks {} s ahead",
            n as f64 * c4.simulation.sample_time
        ),
    );
    assert!(!c4.controllers.enabled.includes(ControllerKind::Fmfapc));
    says(6, "it ran no FMFAPC");

    let c6 = config(6);
    says(
        6,
        &format!(
            "the delay is {} s instead of {} s",
            c6.delay.seconds, c4.delay.seconds
        ),
    );
    assert_eq!(
        by_id(6).compare_with,
        Some(4),
        "lesson 6 offers lesson 4's run"
    );

    let c7 = config(7);
    let s = c7.sensors.noise_std;
    assert_eq!(s, [0.2, 0.2, 2.0, 0.02, 0.02, 1.0]);
    says(7, "(0.2 m, 2°, 0.02 m/s, 1°/s standard deviation)");
    assert_eq!(c7.sensors.dropout_probability, 0.1);
    says(7, "one sample in ten is lost");

    // Lesson 8: MFAC's and MFAPC's nominal loops are unstable through the 1.2 s delay,
    // FMFAPC's is not.
    let c8 = config(8);
    says(8, "MFAC's and MFAPC's are unstable through the 1.2 s delay");
    let checks = auvlab::core::stability::delayed_loop_checks(&c8);
    for (kind, stable) in [("MFAC", false), ("MFAPC", false), ("FMFAPC", true)] {
        let check = checks
            .iter()
            .find(|c| c.controller.as_deref() == Some(kind))
            .unwrap_or_else(|| panic!("no delayed-loop check for {kind}"));
        assert_eq!(check.passed, stable, "{kind}: {}", check.detail);
    }
}
