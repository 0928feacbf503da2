//! Issue 25: baselines a reviewer accepts. The paper's reset rule is the default, and the
//! claims hold off the presets: on a seeded family of generated scenarios
//! (crates/auvlab-core/src/batch/family.rs; `auvlab family` reports it) and on both presets against the
//! paper's Tables 3–4.

use auvlab::core::batch::family::{left_the_path, COMPARED};
use auvlab::core::batch::{Family, RunMetrics};
use auvlab::core::config::{Config, ControllerKind};
use auvlab::core::sim::Simulation;
use auvlab::core::trajectory::Preset;
use auvlab::report::{paper_row, table_values};

/// The family the README reports (`auvlab family --runs 30 --seed 1`).
const FAMILY: Family = Family { runs: 30, seed: 1 };

fn family_results() -> Vec<(Config, RunMetrics)> {
    (0..FAMILY.runs)
        .map(|i| (FAMILY.config(i), FAMILY.run(i).unwrap()))
        .collect()
}

#[test]
fn issue_25_no_paper_controller_leaves_a_generated_path_with_delay_up_to_1_6_s() {
    let results = family_results();
    let mut checked = 0;
    for (i, (cfg, r)) in results.iter().enumerate() {
        // FMFAPC's estimate follows the plant where its observer's prediction is good
        // (delay ≤ 1.2 s): within 2× of the true one-sample Jacobian on every axis in at
        // least 60 % of the samples after the first 30 s.
        if cfg.delay.seconds <= 1.2 + 1e-9 {
            let m = r.metrics[ControllerKind::Fmfapc.index()].as_ref().unwrap();
            let within = m.pjm_within_factor2.unwrap();
            assert!(
                within.iter().all(|&w| w >= 0.6),
                "scenario {i} (delay {} s, current {:.2} m/s): FMFAPC φ̂_ii within 2× {within:?}",
                cfg.delay.seconds,
                cfg.current.speed
            );
        }
        if cfg.delay.seconds > 1.6 + 1e-9 {
            continue;
        }
        checked += 1;
        for k in COMPARED {
            let m = r.metrics[k.index()].as_ref();
            assert!(
                !left_the_path(m),
                "scenario {i} (delay {} s, current {:.2} m/s from {:.0}°): {} left the path: {:?}",
                cfg.delay.seconds,
                cfg.current.speed,
                cfg.current.direction_deg,
                k.name(),
                m.map(|m| (m.x.mad, m.cross_track_max))
            );
        }
    }
    // The family draws delays over 0–2 s: most of its 30 scenarios are in the claim.
    assert!(checked >= 20, "only {checked} scenarios with delay ≤ 1.6 s");
}

/// Both presets: every paper controller stays within 10 m of the path, and its MAD_x and
/// MAD_y are within a factor 3 of the paper's Tables 3–4.
#[test]
fn issue_25_both_presets_track_within_a_factor_3_of_the_paper() {
    for preset in [Preset::Comb, Preset::Hexagon] {
        let r = Simulation::with_recording(&Config::preset(preset), false)
            .unwrap()
            .run();
        for k in COMPARED {
            let l = r.lane(k).unwrap();
            assert!(l.diverged.is_none(), "{preset:?} {}", k.name());
            let m = &l.metrics;
            assert!(
                m.cross_track_max <= 10.0,
                "{preset:?} {}: cross-track max {:.2} m",
                k.name(),
                m.cross_track_max
            );
            let ours = table_values(m);
            let paper = paper_row(preset, k).unwrap();
            // Columns 1 and 3: MAD_x and MAD_y (m).
            for col in [1, 3] {
                let ratio = ours[col] / paper[col];
                assert!(
                    (1.0 / 3.0..=3.0).contains(&ratio),
                    "{preset:?} {} column {col}: ours {:.3} against the paper's {:.3}",
                    k.name(),
                    ours[col],
                    paper[col]
                );
            }
        }
    }
}

/// The printed reset rule keeps MFAC's Φ̂ diagonal on the comb under the delay; learning the
/// couplings (the earlier default) is what let it pick up the surge → yaw coupling.
#[test]
fn issue_25_under_the_printed_rule_mfac_learns_no_coupling() {
    let mut cfg = Config::preset(Preset::Comb);
    cfg.controllers.enabled = auvlab::core::control::Enabled::only(&[ControllerKind::Mfac]);
    cfg.simulation.duration = Some(150.0);
    let off_diagonal = |cfg: &Config| {
        let r = Simulation::new(cfg).unwrap().run();
        let s = &r.lanes[0].series;
        s.phi
            .iter()
            .flat_map(|p| [p[1], p[2], p[3], p[5], p[6], p[7]])
            .fold(0.0f64, |m, v| m.max(v.abs()))
    };
    assert_eq!(off_diagonal(&cfg), 0.0);
    cfg.controllers.reset.learn_couplings = true;
    assert!(off_diagonal(&cfg) > 0.005);
}

/// Issue 25, item 6: off the presets FMFAPC's surge estimate drifts low at a long delay in a
/// strong current, and the measurement behind the README's table says why: it learns from
/// the observer's prediction, whose model is 20 % off. With an exact observer model the same
/// scenario keeps the estimate within 2× of the truth.
#[test]
fn issue_25_fmfapc_surge_estimate_drifts_with_the_observer_model_error_only() {
    let surge_within = |mismatch: f64| {
        let mut cfg = Config::preset(Preset::Comb);
        cfg.controllers.enabled = auvlab::core::control::Enabled::only(&[ControllerKind::Fmfapc]);
        cfg.delay.seconds = 2.0;
        cfg.current.speed = 0.3;
        cfg.observer.model_mismatch = mismatch;
        cfg.recording.true_pjm = true;
        let r = Simulation::with_recording(&cfg, false).unwrap().run();
        r.lanes[0].metrics.pjm_within_factor2.unwrap()[0]
    };
    let (exact, mismatched) = (surge_within(0.0), surge_within(0.2));
    assert!(exact >= 0.9, "exact observer model: {exact}");
    assert!(mismatched < 0.5, "20 % model error: {mismatched}");
}
