//! Dashboard tests with egui_kittest: the UI driven through its accessibility tree, plus image
//! snapshots of the main views (rendered on the CPU through Mesa's lavapipe in CI).
#![cfg(all(feature = "gui", not(target_arch = "wasm32")))]

use auvlab::app::state::Scenario;
use auvlab::app::{AuvLabApp, Tab};
use auvlab::core::config::ControllerKind;
use auvlab::core::trajectory::Trajectory;
use egui::accesskit::Role;
use egui_kittest::kittest::Queryable as _;
use egui_kittest::Harness;

fn harness() -> Harness<'static, AuvLabApp> {
    let mut h = Harness::builder()
        .with_size([1280.0, 800.0])
        .with_context_setup(auvlab::app::style::install_fonts)
        .build_ui_state(
            |ui, app: &mut AuvLabApp| app.frame_ui(ui),
            AuvLabApp::default(),
        );
    h.run_steps(3);
    h
}

fn mad_x(app: &AuvLabApp, kind: ControllerKind) -> Option<f64> {
    let v = app.runner.view.as_ref()?;
    v.result.lane(kind).map(|l| l.metrics.x.mad)
}

#[test]
fn moving_the_lambda_slider_changes_the_metrics() {
    let mut h = harness();
    let before = mad_x(h.state(), ControllerKind::Mfac).expect("a first run");
    h.get_by_role_and_label(Role::Slider, "λ")
        .set_value_accesskit(3.0);
    h.run_steps(3);
    let app = h.state();
    assert_eq!(app.state.config.controllers.lambda, 3.0);
    assert_eq!(
        app.state.scenario,
        Scenario::Custom,
        "editing a preset makes it Custom"
    );
    let after = mad_x(app, ControllerKind::Mfac).unwrap();
    assert_ne!(before, after, "metrics did not change");
}

#[test]
fn choosing_the_hexagon_preset_changes_the_reference_path() {
    let mut h = harness();
    h.get_by_value("Scenario 1 – comb").click();
    h.run_steps(2);
    h.get_by_label("Scenario 2 – hexagon").click();
    h.run_steps(3);
    let app = h.state();
    assert_eq!(app.state.scenario, Scenario::Hexagon);
    assert_eq!(app.state.config.trajectory, Trajectory::hexagon());
    let v = app.runner.view.as_ref().unwrap();
    let reference_end = v.result.lanes[0].series.reference.last().unwrap();
    assert_eq!((reference_end[0], reference_end[1]), (70.0, 40.0));
}

#[test]
fn switching_a_controller_off_removes_it_from_plots_and_table() {
    let mut h = harness();
    assert!(
        h.query_all_by_label("MFAC").count() >= 2,
        "checkbox and table row"
    );
    // The first "MFAC" checkbox is the controller toggle; the plot legend has one too.
    h.query_all_by_role_and_label(Role::CheckBox, "MFAC")
        .next()
        .unwrap()
        .click();
    h.run_steps(3);
    let app = h.state();
    assert!(!app.state.config.controllers.enabled.mfac);
    assert!(app
        .runner
        .view
        .as_ref()
        .unwrap()
        .result
        .lane(ControllerKind::Mfac)
        .is_none());
    // Only the checkbox still carries the name: no table row, no legend entry.
    assert_eq!(h.query_all_by_label("MFAC").count(), 1);
}

#[test]
fn an_invalid_waypoint_edit_shows_an_error_and_keeps_the_last_results() {
    let mut h = harness();
    h.get_by_label("Trajectory (7 waypoints)").click();
    h.run_steps(2);
    // Waypoint 1 is at t = 70 s; move it after waypoint 2 (160 s).
    h.get_by_value("70.0").set_value_accesskit(500.0);
    h.run_steps(3);
    // Shown inline under the table and in the "Not run" notice at the top.
    assert_eq!(
        h.query_all_by_label_contains("later than waypoint 1")
            .count(),
        2
    );
    let app = h.state();
    assert!(app
        .config_error
        .as_deref()
        .unwrap_or("")
        .contains("trajectory.waypoints[2].t"));
    assert!(
        app.runner.view.is_some(),
        "the last good results stay on screen"
    );
}

#[test]
fn space_toggles_playback() {
    let mut h = harness();
    assert!(!h.state().runner.playing);
    h.key_press(egui::Key::Space);
    h.run_steps(1);
    assert!(h.state().runner.playing);
    assert!(
        h.state().runner.cursor < 100.0,
        "play from the end restarts at 0"
    );
    h.key_press(egui::Key::Space);
    h.run_steps(1);
    assert!(!h.state().runner.playing);
}

#[test]
fn snapshots_of_the_main_views() {
    let mut h = harness();
    h.snapshot("paths_comb");
    h.state_mut().tab = Tab::Pjm;
    h.run_steps(2);
    h.snapshot("pjm_comb");
    h.state_mut().select_scenario(Scenario::Hexagon);
    h.state_mut().tab = Tab::Outputs;
    h.run_steps(3);
    h.snapshot("outputs_hexagon");
}

#[test]
fn stability_and_step_views_show_their_numbers() {
    let mut h = harness();
    h.state_mut().tab = Tab::Stability;
    h.run_steps(2);
    assert!(h.query_all_by_label("PASS").count() >= 3);
    assert!(
        h.query_all_by_label("FAIL").count() >= 1,
        "the sufficient λ bound is not met and must say so"
    );
    h.state_mut().tab = Tab::Step;
    h.state_mut().runner.cursor = 10.0;
    h.run_steps(2);
    assert!(h
        .query_by_label_contains("PJM estimation (eqs 12, 16–17)")
        .is_some());
    assert!(h.query_by_label_contains("sample k = 100").is_some());
}

#[test]
fn a_small_sweep_runs_to_heat_maps() {
    let mut h = harness();
    h.state_mut().tab = Tab::Sweep;
    h.state_mut().state.config.simulation.duration = Some(20.0);
    h.run_steps(2);
    // 2 × 2 grid.
    for steps in h
        .query_all_by_value("9")
        .chain(h.query_all_by_value("8"))
        .collect::<Vec<_>>()
    {
        steps.set_value_accesskit(2.0);
    }
    h.run_steps(2);
    h.get_by_label("Run sweep (4 runs)").click();
    for _ in 0..600 {
        h.run_steps(1);
        if h.query_by_label_contains("colour from").is_some() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    assert!(
        h.query_by_label_contains("colour from").is_some(),
        "no heat map"
    );
}
