//! Dashboard tests with egui_kittest: the UI driven through its accessibility tree, plus image
//! snapshots of the main views (rendered on the CPU through Mesa's lavapipe in CI).
#![cfg(all(feature = "gui", not(target_arch = "wasm32")))]

use auvlab::app::state::{Persisted, Scenario};
use auvlab::app::{AuvLabApp, Tab};
use auvlab::core::config::{Config, ControllerKind};
use auvlab::core::control::ControlLaw;
use auvlab::core::trajectory::{Preset, Trajectory};
use auvlab::desktop::Desktop;
use egui::accesskit::Role;
use egui_kittest::kittest::NodeT as _;
use egui_kittest::kittest::Queryable as _;
use egui_kittest::Harness;

/// The app at its defaults, on the desktop platform.
fn app() -> AuvLabApp {
    AuvLabApp::from_state(Persisted::default(), Vec::new(), Box::new(Desktop))
}

fn harness() -> Harness<'static, AuvLabApp> {
    harness_with(app())
}

fn harness_with(app: AuvLabApp) -> Harness<'static, AuvLabApp> {
    let mut h = Harness::builder()
        .with_size([1280.0, 800.0])
        .with_context_setup(auvlab::app::style::install_fonts)
        .build_ui_state(|ui, app: &mut AuvLabApp| app.frame_ui(ui), app);
    h.run_steps(3);
    h
}

/// A custom scenario of the user's: comb with λ = 2.
fn my_custom() -> Config {
    let mut c = Config::preset(Preset::Comb);
    c.name = "Custom".into();
    c.controllers.lambda = 2.0;
    c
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

/// Issue 16: a parameter edit is simulated within the frame that handles it, so that same
/// frame's metrics table already shows the new result (before, it came a frame later).
#[test]
fn issue16_a_lambda_change_shows_its_result_in_the_same_frame() {
    let mut h = harness();
    let generation = h.state().runner.generation;
    h.get_by_role_and_label(Role::Slider, "λ")
        .set_value_accesskit(3.0);
    h.step();
    let app = h.state();
    assert_eq!(
        app.runner.generation,
        generation + 1,
        "no new result after one frame"
    );
    let view = app.runner.view.as_ref().unwrap();
    assert_eq!(view.result.config.controllers.lambda, 3.0);
    let m = &view.result.lane(ControllerKind::Mfac).unwrap().metrics;
    // MAD_y's cell (issue 28: one label per value; RMSE is hidden until picked).
    let shown = format!("{:.3}", m.y.mad);
    assert!(
        h.query_all_by_label(&shown).next().is_some(),
        "the frame's metrics table does not show the new MAD_y {shown}"
    );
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
    assert!(!app
        .state
        .config
        .controllers
        .enabled
        .includes(ControllerKind::Mfac));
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
    h.state_mut().tab = Tab::Inputs;
    h.run_steps(2);
    h.snapshot("inputs_comb");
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

/// Opens the Sweep tab, sets a 2 × 2 grid of 20 s runs and runs it until its heat maps show
/// (or 600 frames pass).
fn run_small_sweep(h: &mut Harness<'_, AuvLabApp>) {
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
        if h.query_by_label_contains("Hover a cell").is_some() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}

#[test]
fn a_small_sweep_runs_to_heat_maps() {
    let mut h = harness();
    run_small_sweep(&mut h);
    assert!(
        h.query_by_label_contains("Hover a cell").is_some(),
        "no heat map"
    );
    // The colour bar says the metric's unit; hovering a cell reads off its parameters.
    assert!(h.query_by_label_contains("mad_x (m)").is_some());
    let mut found = false;
    for y in (300..700).step_by(40) {
        h.input_mut()
            .events
            .push(egui::Event::PointerMoved(egui::pos2(560.0, y as f32)));
        h.run_steps(2);
        if let Some(tip) = h.query_by_label_contains("mad_x = ") {
            let text = tip.accesskit_node().label().unwrap_or_default();
            assert!(text.contains("FMFAPC") && text.contains(" m"), "{text}");
            found = true;
            break;
        }
    }
    assert!(found, "no cell readout under the pointer");
}

#[test]
fn an_invalid_saved_scenario_is_restored_with_its_error() {
    // Quit with two waypoints at the same t.
    let mut custom = my_custom();
    custom.trajectory.waypoints[2].t = custom.trajectory.waypoints[1].t;
    let saved = Persisted {
        scenario: Scenario::Custom,
        config: custom.clone(),
        custom: Some(custom.clone()),
        ..Persisted::default()
    };
    let restored = Persisted::restore(&saved.to_storage().unwrap()).expect("the state was refused");
    let h = harness_with(AuvLabApp::from_state(
        restored,
        Vec::new(),
        Box::new(Desktop),
    ));
    let app = h.state();
    assert_eq!(app.state.config, custom, "the user's scenario was dropped");
    assert_eq!(app.state.custom.as_ref(), Some(&custom));
    let err = app.config_error.as_deref().unwrap_or("");
    assert!(err.contains("trajectory.waypoints[2].t"), "{err}");
    assert!(h.query_by_label_contains("Not run").is_some());
}

#[test]
fn editing_a_preset_offers_to_bring_back_the_replaced_custom_scenario() {
    let mut h = harness();
    h.state_mut().state.custom = Some(my_custom());
    h.get_by_role_and_label(Role::Slider, "λ")
        .set_value_accesskit(3.0);
    h.run_steps(3);
    let app = h.state();
    assert_eq!(app.state.scenario, Scenario::Custom);
    assert_eq!(app.state.custom.as_ref().unwrap().controllers.lambda, 3.0);
    assert!(app
        .undo_offered()
        .is_some_and(|w| w.contains("replaced your previous custom scenario")));
    h.get_by_label("Undo").click();
    h.run_steps(3);
    let app = h.state();
    assert_eq!(app.state.scenario, Scenario::Comb);
    // The preset as the dashboard shows it: with the true Jacobian recorded (a view option).
    let mut shown = Config::preset(Preset::Comb);
    shown.recording.true_pjm = true;
    assert_eq!(app.state.config, shown);
    assert_eq!(app.state.custom, Some(my_custom()));
    assert!(app.undo_offered().is_none());
}

#[test]
fn editing_the_custom_scenario_itself_offers_no_undo() {
    let mut h = harness();
    h.state_mut().select_scenario(Scenario::Custom);
    h.run_steps(2);
    h.get_by_role_and_label(Role::Slider, "λ")
        .set_value_accesskit(3.0);
    h.run_steps(3);
    assert!(h.state().undo_offered().is_none());
}

/// The true Jacobian is shown from the start (issue 11); switching it off and on again is a
/// view option that keeps the preset and its paper values.
#[test]
fn the_true_jacobian_option_keeps_the_preset_and_its_paper_values() {
    let mut h = harness();
    h.state_mut().tab = Tab::Pjm;
    h.run_steps(2);
    let app = h.state();
    assert!(app.state.config.recording.true_pjm, "on by default");
    let first = &app.runner.view.as_ref().unwrap().result;
    assert!(first
        .lanes
        .iter()
        .all(|l| l.metrics.pjm_rel_error.is_some()));
    for on in [false, true] {
        h.get_by_label_contains("true Jacobian ∂x̄(k+1)").click();
        h.run_steps(3);
        let app = h.state();
        assert_eq!(app.state.scenario, Scenario::Comb);
        assert_eq!(app.state.config.recording.true_pjm, on);
        assert!(
            app.state.custom.is_none(),
            "a view option made a custom scenario"
        );
        let shown = &app.runner.view.as_ref().unwrap().result.config;
        assert_eq!(shown.recording.true_pjm, on, "not re-run with the option");
        assert!(h.query_all_by_label_contains("paper (Table 3)").count() >= 1);
    }
}

#[test]
fn reset_to_defaults_can_be_undone() {
    let mut h = harness();
    h.state_mut()
        .import_config("mine.json", &my_custom().to_json());
    h.run_steps(2);
    let before = h.state().state.clone();
    h.get_by_label("File").click();
    h.run_steps(2);
    h.get_by_label("Reset to defaults").click();
    h.run_steps(3);
    assert_eq!(h.state().state, Persisted::default());
    h.get_by_label("Undo").click();
    h.run_steps(3);
    assert_eq!(h.state().state, before);
    assert_eq!(h.state().state.custom, Some(my_custom()));
}

#[test]
fn importing_over_a_different_custom_scenario_offers_an_undo() {
    let mut h = harness();
    h.state_mut()
        .import_config("mine.json", &my_custom().to_json());
    assert!(h.state().undo_offered().is_none(), "nothing was replaced");
    let mut other = my_custom();
    other.controllers.lambda = 4.0;
    h.state_mut().import_config("other.json", &other.to_json());
    h.run_steps(2);
    assert!(h
        .query_by_label_contains("Importing other.json replaced")
        .is_some());
    h.state_mut().undo();
    assert_eq!(h.state().state.custom, Some(my_custom()));
}

#[test]
fn analysis_views_describe_the_result_shown_not_the_editor() {
    let mut h = harness();
    h.state_mut().tab = Tab::Step;
    h.state_mut().runner.cursor = 10.0;
    h.run_steps(2);
    assert!(h.query_by_label_contains("by eq 23").is_some());
    // An edit not yet run (as while a run is in progress, or after an invalid edit).
    h.state_mut().state.config.controllers.law = ControlLaw::Eq22;
    h.state_mut().runner.cursor = 10.1;
    h.run_steps(2);
    assert!(h.query_by_label_contains("by eq 23").is_some());
    assert!(h.query_by_label_contains("by eq 22").is_none());
}

#[test]
fn the_trajectory_section_stays_open_when_a_waypoint_is_added() {
    let mut h = harness();
    h.get_by_label("Trajectory (7 waypoints)").click();
    h.run_steps(2);
    h.get_by_label("+ add waypoint").click();
    h.run_steps(3);
    assert_eq!(h.state().state.config.trajectory.waypoints.len(), 8);
    assert!(h.query_by_label("Trajectory (8 waypoints)").is_some());
    assert!(
        h.query_by_label("+ add waypoint").is_some(),
        "the section collapsed"
    );
}

#[test]
fn a_study_runs_on_while_another_tab_is_open_and_skips_switched_off_controllers() {
    let mut h = harness();
    h.state_mut().state.config.simulation.duration = Some(20.0);
    h.state_mut()
        .state
        .config
        .controllers
        .enabled
        .set(ControllerKind::Mfac, false);
    h.state_mut().tab = Tab::MonteCarlo;
    h.run_steps(2);
    h.get_by_value("60").set_value_accesskit(3.0);
    h.run_steps(2);
    h.get_by_label("Run 3 runs").click();
    h.run_steps(1);
    h.state_mut().tab = Tab::Paths;
    for _ in 0..600 {
        h.run_steps(1);
        if !h.state().batch_running() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    assert!(
        !h.state().batch_running(),
        "the study stalled on another tab"
    );
    h.state_mut().tab = Tab::MonteCarlo;
    h.run_steps(2);
    assert!(h.query_by_label("not run (switched off)").is_some());
}

#[test]
fn the_vehicles_checkbox_toggles_the_poses() {
    let mut h = harness();
    assert!(h.state().state.show_vehicles);
    h.get_by_role_and_label(Role::CheckBox, "vehicles").click();
    h.run_steps(2);
    assert!(!h.state().state.show_vehicles);
}

#[test]
fn switching_scenario_forgets_the_selected_waypoint() {
    let mut h = harness();
    h.state_mut().editor.selected = Some(6);
    h.state_mut().select_scenario(Scenario::Hexagon);
    h.run_steps(2);
    assert_eq!(h.state().editor.selected, None);
}

/// Issue 12: the classical references switch on like the paper's controllers, get a table
/// row in their colour, and every tab draws with them (the PJM views skip them: they have no
/// estimate); the step view shows their SIMC gains.
#[test]
fn the_classical_references_switch_on_and_every_tab_draws_them() {
    let mut h = harness();
    assert!(h
        .state()
        .runner
        .view
        .as_ref()
        .unwrap()
        .result
        .lane(ControllerKind::Pi)
        .is_none());
    for name in ["PI", "Smith-PI"] {
        h.query_all_by_role_and_label(Role::CheckBox, name)
            .next()
            .unwrap_or_else(|| panic!("no {name} switch"))
            .click();
        h.run_steps(2);
    }
    h.run_steps(3);
    let v = h.state().runner.view.as_ref().unwrap();
    assert_eq!(v.result.lanes.len(), 5);
    let pi = v.result.lane(ControllerKind::SmithPi).unwrap();
    assert!(pi.diverged.is_none() && pi.metrics.x.mad.is_finite());
    for tab in Tab::ALL {
        h.state_mut().tab = tab;
        h.run_steps(2);
    }
    h.state_mut().tab = Tab::Step;
    h.state_mut().runner.cursor = 10.0;
    h.run_steps(2);
    // The step view's controller selector (a checkbox and a table row have the same name).
    h.get_by_role_and_label(Role::Button, "Smith-PI").click();
    h.run_steps(10);
    assert!(
        h.query_by_label_contains("Smith predictor").is_some(),
        "the step view explains the Smith-PI"
    );
    assert!(h.query_by_label_contains("SIMC tuning").is_some());
    h.snapshot("step_smith_pi");
    h.state_mut().tab = Tab::Inputs;
    h.run_steps(2);
    h.snapshot("inputs_with_references");
}

/// Issue 14: notices sit in a corner over the view; the tabs do not move when they come.
#[test]
fn a_notice_does_not_move_the_tabs() {
    let mut h = harness();
    let before = h.get_by_label("Inputs τ").rect();
    h.state_mut()
        .notices
        .push(auvlab::app::Notice::info("Saved auvlab-results.csv."));
    h.state_mut().notices.push(auvlab::app::Notice::error(
        "Could not read x.json: not JSON",
    ));
    h.run_steps(3);
    assert!(h
        .query_by_label_contains("Saved auvlab-results.csv")
        .is_some());
    assert!(h.query_by_label_contains("Could not read x.json").is_some());
    assert_eq!(h.get_by_label("Inputs τ").rect(), before);
    // An error stays until dismissed.
    h.get_all_by_label("×").next().unwrap().click();
    h.run_steps(2);
    assert!(h.query_by_label_contains("Could not read x.json").is_none());
}

/// Issue 14: hovering a time plot reads off t and every curve's value there.
#[test]
fn hovering_a_time_plot_shows_the_time_and_each_value() {
    let mut h = harness();
    h.state_mut().tab = Tab::Inputs;
    h.run_steps(3);
    // Inside the first (F_u) plot, at 1280 × 800.
    h.input_mut()
        .events
        .push(egui::Event::PointerMoved(egui::pos2(800.0, 190.0)));
    h.run_steps(3);
    let tip = h
        .query_by_label_contains("t = ")
        .expect("a readout under the pointer");
    let text = tip.accesskit_node().label().unwrap_or_default();
    for name in ["FMFAPC: ", "MFAPC: ", "MFAC: "] {
        assert!(text.contains(name), "{text}");
    }
    assert!(!text.contains("NaN") && text.contains(" s"), "{text}");
}

/// Issue 16: seeded random use over every tab and panel: 10,000 clicks, drags, scrolls, key
/// presses and text entries (the menu bar, whose items open native file dialogs, is left out).
/// Nothing panics, no shown number is NaN or infinite, and what is shown re-simulates to the
/// same metrics.
#[test]
fn random_use_breaks_nothing() {
    use auvlab::core::sim::Simulation;
    use egui::{Event, Key, Modifiers, PointerButton, Pos2};
    let mut app = app();
    app.state.config.simulation.duration = Some(30.0);
    let mut h = harness_with(app);
    let start = h.state().state.config.clone();
    let mut changes = 0;
    let mut seed = 0x5eed_u64;
    let mut rand = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    let pos = |r: u64| Pos2::new((r % 1280) as f32, 30.0 + ((r >> 20) % 770) as f32);
    let keys = [
        Key::Space,
        Key::R,
        Key::Enter,
        Key::Escape,
        Key::Tab,
        Key::ArrowUp,
        Key::ArrowDown,
        Key::Backspace,
        Key::Num1,
    ];
    let texts = ["0", "-1", "1e9", "0.5", "abc", "", "NaN", "3"];
    let button = |p: Pos2, pressed: bool| Event::PointerButton {
        pos: p,
        button: PointerButton::Primary,
        pressed,
        modifiers: Modifiers::default(),
    };
    for i in 0..10_000u32 {
        let r = rand();
        let events = &mut h.input_mut().events;
        match r % 10 {
            0..=2 => {
                let p = pos(rand());
                events.extend([Event::PointerMoved(p), button(p, true), button(p, false)]);
            }
            3 | 4 => {
                let (a, b) = (pos(rand()), pos(rand()));
                events.extend([Event::PointerMoved(a), button(a, true)]);
                events.extend((1..=4).map(|k| Event::PointerMoved(a + (b - a) * (k as f32 / 4.0))));
                events.push(button(b, false));
            }
            5 => events.push(Event::PointerMoved(pos(rand()))),
            6 => events.push(Event::MouseWheel {
                unit: egui::MouseWheelUnit::Line,
                delta: egui::vec2(0.0, if r & 1 == 0 { 3.0 } else { -3.0 }),
                modifiers: Modifiers::default(),
                phase: egui::TouchPhase::Move,
                source: egui::MouseWheelSource::Wheel,
            }),
            7 | 8 => {
                let key = keys[(rand() % keys.len() as u64) as usize];
                events.push(Event::Key {
                    key,
                    physical_key: None,
                    pressed: true,
                    repeat: false,
                    modifiers: Modifiers::default(),
                });
                events.push(Event::Key {
                    key,
                    physical_key: None,
                    pressed: false,
                    repeat: false,
                    modifiers: Modifiers::default(),
                });
            }
            _ => events.push(Event::Text(
                texts[(rand() % texts.len() as u64) as usize].to_string(),
            )),
        }
        if i % 4 == 3 {
            h.step();
            if h.state().state.config != start {
                changes += 1;
            }
        }
        if i % 250 == 0 {
            // Every tab gets its share, and runs stay short.
            h.state_mut().tab = Tab::ALL[(rand() % Tab::ALL.len() as u64) as usize];
            h.state_mut().state.config.simulation.duration = Some(30.0);
            h.step();
            let nodes: Vec<_> = h.root().children_recursive().collect();
            assert!(nodes.len() > 50, "event {i}: only {} widgets", nodes.len());
            for n in nodes {
                let ak = n.accesskit_node();
                for text in [ak.label(), ak.value()].into_iter().flatten() {
                    let bad = text
                        .split(|c: char| !c.is_alphanumeric() && c != '.')
                        .any(|w| w == "NaN" || w == "inf");
                    // Text the monkey typed itself is no shown result.
                    assert!(
                        !bad || ak.role() == Role::TextInput,
                        "event {i}: {text:?} on screen"
                    );
                }
            }
        }
    }
    // The events reached the widgets: the configuration was edited along the way.
    assert!(changes > 100, "the config changed in only {changes} frames");
    // Let the last run finish, then check that it is what its config gives.
    for _ in 0..2000 {
        if !h.state().runner.busy() {
            break;
        }
        h.step();
    }
    let app = h.state();
    if let Some(v) = app.runner.view.as_ref() {
        let again = Simulation::with_recording(&v.result.config, false)
            .unwrap()
            .run();
        for (shown, fresh) in v.result.lanes.iter().zip(&again.lanes) {
            assert_eq!(shown.controller, fresh.controller);
            assert_eq!(shown.metrics, fresh.metrics, "{}", shown.controller);
        }
    }
}

/// Issue 13: a walk through every lesson from the Lessons menu: each loads its scenario and
/// tab, runs, and shows an answer written from its own run's numbers.
#[test]
fn a_walk_through_all_lessons() {
    let mut h = harness();
    h.get_by_label("Lessons").click();
    h.run_steps(2);
    h.get_by_label_contains("1. The vehicle").click();
    h.run_steps(2);
    let n = h.state().lessons.lessons.len();
    assert!(n >= 8);
    for i in 0..n {
        let lesson = h.state().lessons.lessons[i].clone();
        assert_eq!(h.state().lessons.open, Some(i));
        assert_eq!(
            Some(h.state().tab),
            Tab::from_key(&lesson.tab),
            "lesson {}",
            lesson.id
        );
        assert!(h.query_by_label(&lesson.question).is_some());
        // Let its run finish.
        for _ in 0..400 {
            if !h.state().runner.busy() {
                break;
            }
            h.step();
        }
        h.run_steps(2);
        h.get_by_label("Show the answer (from this run's numbers)")
            .click();
        h.run_steps(2);
        let view = h.state().runner.view.clone().unwrap();
        let expected = lesson.answer(&view.result).unwrap();
        assert!(
            h.query_by_label(&expected).is_some(),
            "lesson {}: the answer {expected:?} is not shown",
            lesson.id
        );
        if i == 0 {
            h.snapshot("lesson_1");
        }
        if i + 1 < n {
            h.get_by_label("Next").click();
            h.run_steps(2);
        }
    }
    h.get_by_label("Close").click();
    h.run_steps(2);
    assert!(h.state().lessons.open.is_none());
}

/// Issue 13: the View menu's presentation mode zooms the whole dashboard (text and lines),
/// and switches back.
#[test]
fn presentation_mode_enlarges_the_dashboard() {
    let mut h = harness();
    assert!(!auvlab::app::style::presenting(&h.ctx));
    for on in [true, false] {
        h.get_by_label("View").click();
        h.run_steps(2);
        h.get_by_label("Presentation mode").click();
        h.run_steps(3);
        assert_eq!(auvlab::app::style::presenting(&h.ctx), on);
        assert_eq!(
            h.ctx.zoom_factor(),
            if on {
                auvlab::app::style::PRESENT_ZOOM
            } else {
                1.0
            }
        );
        h.key_press(egui::Key::Escape);
        h.run_steps(2);
    }
}

/// Issue 13: pin the run, change λ, and read the change against the pin in the table; the
/// pin is labelled by what differs and survives a reload.
#[test]
fn pinning_a_run_and_changing_lambda_shows_the_change() {
    let mut h = harness();
    let before = mad_x(h.state(), ControllerKind::Fmfapc).unwrap();
    h.get_by_label("Pin this run").click();
    h.run_steps(2);
    assert_eq!(h.state().state.pins.len(), 1);
    h.get_by_role_and_label(Role::Slider, "λ")
        .set_value_accesskit(1.0);
    h.run_steps(3);
    for _ in 0..400 {
        if !h.state().runner.busy() {
            break;
        }
        h.step();
    }
    h.run_steps(2);
    assert!(h.query_by_label_contains("pin 1: λ 0.56 → 1").is_some());
    let after = mad_x(h.state(), ControllerKind::Fmfapc).unwrap();
    assert_ne!(before, after);
    assert!(
        h.query_all_by_label("  Δ vs pin 1").count() >= 3,
        "a Δ row per controller"
    );
    let d = format!("{:+.3}", after - before);
    assert!(
        h.query_all_by_label_contains(&d).next().is_some(),
        "the Δ of FMFAPC's MAD_x ({d}) is in the table"
    );
    // Every tab draws with a pin (the PJM and velocity plots draw it too).
    for tab in Tab::ALL {
        h.state_mut().tab = tab;
        h.run_steps(2);
    }
    h.state_mut().tab = Tab::Inputs;
    h.run_steps(2);
    h.snapshot("pinned_inputs");
    // The pin is part of the stored state: a reload re-simulates it.
    let stored = h.state().state.clone();
    let mut again = harness_with(AuvLabApp::from_state(stored, Vec::new(), Box::new(Desktop)));
    again.run_steps(3);
    assert_eq!(again.state().pinned_results().len(), 1);
}

/// Issue 13: a link with a lesson and two pins opens to that lesson with those pins.
#[test]
fn a_link_with_a_lesson_and_two_pins_opens_to_the_same_state() {
    use auvlab::app::state::{pins_to_hash, split_hash};
    let mut a = Config::preset(Preset::Comb);
    a.delay.seconds = 0.6;
    let mut b = Config::preset(Preset::Comb);
    b.controllers.lambda = 1.0;
    let link = format!("#lesson=4{}", pins_to_hash(&[a.clone(), b.clone()]));
    let mut h = harness();
    let ctx = h.ctx.clone();
    h.state_mut().apply_link_parts(&ctx, &split_hash(&link));
    h.run_steps(3);
    let app = h.state();
    assert_eq!(app.lessons.open, Some(3));
    assert_eq!(app.state.pins, vec![a, b]);
    assert_eq!(
        app.state.config,
        app.lessons.lessons[3].config().unwrap(),
        "the lesson's scenario is shown"
    );
    for _ in 0..10 {
        h.step();
    }
    assert_eq!(h.state().pinned_results().len(), 2);
}

/// Issue 13: a parameter's hover text gives its range and scenario 1's value, read off the
/// widget and the preset.
#[test]
fn a_parameters_hover_text_gives_its_range_and_default() {
    let mut h = harness();
    h.get_by_role_and_label(Role::Slider, "λ").hover();
    // Past egui's tooltip delay.
    for _ in 0..10 {
        h.step();
        std::thread::sleep(std::time::Duration::from_millis(60));
    }
    assert!(
        h.query_by_label_contains("Scenario 1's value: 0.56")
            .is_some(),
        "λ's hover text gives scenario 1's value"
    );
    assert!(h
        .query_by_label_contains("Accepts a number in (0, 1000000]; the slider spans 0.01 to 10.")
        .is_some());
}

/// Issue 13: a teacher's own lesson file, imported (or dropped), opens as a lesson.
#[test]
fn an_imported_lesson_file_opens_as_a_lesson() {
    let mut h = harness();
    let mut lesson = serde_json::to_value(&h.state().lessons.lessons[1]).unwrap();
    lesson["id"] = serde_json::json!(9);
    lesson["title"] = serde_json::json!("My own lesson");
    lesson["changes"]["delay.seconds"] = serde_json::json!(0.5);
    h.state_mut()
        .import_config("mine.json", &lesson.to_string());
    h.run_steps(3);
    let app = h.state();
    assert_eq!(app.lessons.open, Some(app.lessons.lessons.len() - 1));
    assert_eq!(app.state.config.delay.seconds, 0.5);
    assert!(h.query_by_label("My own lesson").is_some());
    // A broken one is refused with the reason, and nothing else changes.
    lesson["tab"] = serde_json::json!("nowhere");
    h.state_mut()
        .import_config("broken.json", &lesson.to_string());
    h.run_steps(2);
    assert!(h
        .query_by_label_contains("broken.json was not opened")
        .is_some());
}

// ---- Issue 29: the script editor (Script editor tab, src/app/panels/editor.rs) ----

/// The app on scenario 1 with one script controller (slot 1, switched on) beside the paper's.
fn app_with_one_script(name: &str, source: &str) -> Harness<'static, AuvLabApp> {
    let mut cfg = Config::preset(Preset::Comb);
    cfg.controllers.scripts = vec![auvlab::core::control::script::ScriptSpec {
        name: name.into(),
        source: source.into(),
        uses_observer: false,
    }];
    cfg.controllers.enabled.set(ControllerKind::Script1, true);
    let state = Persisted {
        scenario: Scenario::Custom,
        config: cfg.clone(),
        custom: Some(cfg),
        ..Persisted::default()
    };
    harness_with(AuvLabApp::from_state(state, Vec::new(), Box::new(Desktop)))
}

/// Steps until the run in progress has finished.
fn issue29_finish_run(h: &mut Harness<'static, AuvLabApp>) {
    for _ in 0..600 {
        if !h.state().runner.busy() {
            break;
        }
        h.step();
    }
    h.run_steps(3);
}

/// The MFAC template loaded and run from the editor flies beside the built-in MFAC with the
/// same metrics; the editor shows both rows.
#[test]
fn issue29_the_editor_runs_the_mfac_template_beside_the_built_in() {
    let mut h = harness();
    h.get_by_label("Script").click();
    h.run_steps(2);
    assert_eq!(h.state().tab, Tab::Script);
    assert!(h
        .query_by_label_contains("What a law can see and do")
        .is_some());
    // The picker starts at mfac.rhai.
    h.get_by_label("Load").click();
    h.run_steps(2);
    assert!(
        h.query_by_label_contains("Edited: press").is_some(),
        "a loaded template is a draft until Run"
    );
    assert!(h.state().state.config.controllers.scripts.is_empty());
    h.get_by_label("▶ Run").click();
    h.run_steps(2);
    issue29_finish_run(&mut h);
    let c = &h.state().state.config.controllers;
    assert_eq!(c.scripts.len(), 1);
    assert_eq!(c.scripts[0].name, "MFAC script");
    assert_eq!(
        c.scripts[0].source,
        auvlab::core::control::script::MFAC_TEMPLATE
    );
    assert!(c.enabled.includes(ControllerKind::Script1));
    let (mine, builtin) = (
        mad_x(h.state(), ControllerKind::Script1).unwrap(),
        mad_x(h.state(), ControllerKind::Mfac).unwrap(),
    );
    assert!((mine - builtin).abs() <= 1e-9, "{mine} against {builtin}");
    // The slot's tab, the verdict's rows and the controller list name it.
    assert!(h.query_all_by_label("MFAC script").count() >= 2);
    h.snapshot("script_editor_mfac");

    // A name another controller has is refused with the reason; the config stays.
    let name_box = h
        .query_all_by_role(Role::TextInput)
        .find(|n| n.value().as_deref() == Some("MFAC script"))
        .expect("the name field");
    name_box.focus();
    h.run_steps(1);
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    h.run_steps(1);
    h.query_all_by_role(Role::TextInput)
        .find(|n| n.is_focused())
        .expect("the focused name field")
        .type_text("mfac");
    h.run_steps(2);
    h.get_by_label("▶ Run").click();
    h.run_steps(2);
    h.get_by_label_contains("Not run – ");
    assert!(h
        .query_by_label_contains("controllers.scripts[0].name")
        .is_some());
    assert_eq!(
        h.state().state.config.controllers.scripts[0].name,
        "MFAC script"
    );
}

/// A draft that does not parse is not run (the results stay) and its error names its line;
/// a law that fails at run time names the sample and the line.
#[test]
fn issue29_a_broken_script_shows_its_error_at_its_line() {
    let mut h = harness();
    h.get_by_label("Script").click();
    h.run_steps(2);
    h.get_by_role(Role::MultilineTextInput).focus();
    h.run_steps(1);
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    h.run_steps(1);
    h.get_by_role(Role::MultilineTextInput)
        .type_text("let a = 1.0;\nlet oops = ;\n[a, 0.0, 0.0]\n");
    h.run_steps(2);
    h.get_by_label("▶ Run").click();
    h.run_steps(2);
    assert!(h.state().state.config.controllers.scripts.is_empty());
    assert!(
        h.query_by_label_contains("Does not parse – line 2, column")
            .is_some(),
        "the parse error names line 2"
    );
    assert!(h.state().runner.view.is_some(), "the results stay");

    // A runtime error: index out of range at sample 5, line 2.
    let source = "let a = [1.0];\nif k == 5 { a[7] }\n[0.0, 0.0, 0.0]\n";
    let mut h = app_with_one_script("Broken", source);
    issue29_finish_run(&mut h);
    h.get_by_label("Script").click();
    h.run_steps(3);
    h.get_by_label_contains(
        "Failed at sample 5, line 2 – stopped at t = 0.5 s: script controller 'Broken'",
    );
    // The playback bar names it by its script, as failed rather than diverged.
    h.get_by_label("Broken failed (script error) at 0.5 s");
    // The built-in MFAC flew on.
    assert!(h
        .state()
        .runner
        .view
        .as_ref()
        .unwrap()
        .result
        .lane(ControllerKind::Mfac)
        .unwrap()
        .diverged
        .is_none());
    h.snapshot("script_editor_runtime_error");
}

// ---- Issue 28, part 1: lecture layout, the table, pins set aside, links, notices ----

/// The app at `size` (points), with a finished first run.
fn issue28_harness(app: AuvLabApp, size: [f32; 2]) -> Harness<'static, AuvLabApp> {
    let mut h = Harness::builder()
        .with_size(size)
        .with_context_setup(auvlab::app::style::install_fonts)
        .build_ui_state(|ui, app: &mut AuvLabApp| app.frame_ui(ui), app);
    h.run_steps(3);
    h
}

/// Steps until the run in progress (and the pins' re-simulation) has finished.
fn issue28_finish(h: &mut Harness<'static, AuvLabApp>) {
    for _ in 0..600 {
        if !h.state().runner.busy() {
            break;
        }
        h.step();
    }
    h.run_steps(6);
}

/// Opening a lesson sets the user's pins aside (no foreign pinned curves, no Δ rows, no
/// pin labels against the lesson's config); closing it brings them back, and the lesson
/// panel's "Bring back" restores scenario and pins at once.
#[test]
fn issue28_opening_a_lesson_sets_the_pins_aside() {
    let mut h = harness();
    h.get_by_label("Pin this run").click();
    h.run_steps(2);
    h.get_by_role_and_label(Role::Slider, "λ")
        .set_value_accesskit(1.5);
    issue28_finish(&mut h);
    assert!(h.query_by_label_contains("pin 1: λ 0.56 → 1.5").is_some());
    let mine = h.state().state.pins.clone();
    h.state_mut().open_lesson(2);
    issue28_finish(&mut h);
    let app = h.state();
    assert!(app.state.pins.is_empty(), "the pins are set aside");
    assert!(app.pinned_results().is_empty(), "no pinned run is drawn");
    assert!(h.query_by_label_contains("pin 1:").is_none());
    assert!(h.query_by_label_contains("Δ vs pin").is_none());
    assert!(h
        .query_by_label_contains(
            "Lesson 3 (Add the 1.2 s delay): your custom scenario and your pin are set aside"
        )
        .is_some());
    // A reload with the lesson open (its link reopens it) keeps the pins aside.
    let stored = h.state().state.clone();
    assert_eq!(stored.pins_aside, mine);
    let mut again = harness_with(AuvLabApp::from_state(stored, Vec::new(), Box::new(Desktop)));
    again.state_mut().open_lesson(2);
    issue28_finish(&mut again);
    assert!(again.state().state.pins.is_empty());
    again.get_by_label("Close").click();
    issue28_finish(&mut again);
    assert_eq!(again.state().state.pins, mine, "back after the reload too");
    // Every tab draws without a pin.
    for tab in Tab::ALL {
        h.state_mut().tab = tab;
        h.run_steps(1);
        assert!(h.state().pinned_results().is_empty());
    }
    // Moving on keeps them aside; closing brings them back (with their runs).
    h.get_by_label("Next").click();
    issue28_finish(&mut h);
    assert!(h.state().state.pins.is_empty());
    h.get_by_label("Close").click();
    issue28_finish(&mut h);
    assert_eq!(h.state().state.pins, mine);
    assert_eq!(h.state().pinned_results().len(), 1);
    assert!(h
        .state()
        .undo_offered()
        .is_some_and(|u| u.contains("Lesson 3 replaced your custom scenario")));
    // Bring back from the lesson panel: the scenario from before the lessons too.
    let before = h.state().state.clone();
    h.state_mut().undo();
    issue28_finish(&mut h);
    let custom = h.state().state.config.clone();
    assert_eq!(custom.controllers.lambda, 1.5);
    h.state_mut().open_lesson(0);
    issue28_finish(&mut h);
    h.get_by_label("Bring back").click();
    issue28_finish(&mut h);
    let app = h.state();
    assert!(app.lessons.open.is_none());
    assert_eq!(app.state.config, custom);
    assert_eq!(app.state.pins, mine);
    assert_ne!(app.state, before, "the lesson's scenario is gone again");
}

/// Lesson 6 offers to pin lesson 4's run, which is then drawn and compared.
#[test]
fn issue28_lesson_6_pins_lesson_4s_run() {
    let mut h = harness();
    h.state_mut().open_lesson(5);
    issue28_finish(&mut h);
    h.get_by_label("Pin lesson 4's run to compare").click();
    issue28_finish(&mut h);
    let app = h.state();
    assert_eq!(app.state.pins.len(), 1);
    assert_eq!(app.state.pins[0].delay.seconds, 1.2);
    assert_eq!(app.pinned_results().len(), 1);
    assert!(h.query_by_label_contains("d 1.2 → 2 s").is_some());
    // Lesson 4 ran MFAPC and MFAC: a Δ row for each.
    assert_eq!(h.query_all_by_label("  Δ vs pin 1").count(), 2);
    assert!(h.query_by_label("Pin lesson 4's run to compare").is_none());
}

/// The link holds the config (or lesson), the pins and the presentation mode, and opening
/// it gives back the same state.
#[test]
fn issue28_the_shared_link_carries_config_pins_lesson_and_presentation() {
    use auvlab::app::state::split_hash;
    let mut h = harness();
    h.get_by_label("Pin this run").click();
    h.get_by_role_and_label(Role::Slider, "λ")
        .set_value_accesskit(2.0);
    issue28_finish(&mut h);
    let app = h.state();
    let link = app.share_fragment(&app.state.config, true);
    assert!(link.starts_with("#cfg=") && link.contains("&pins=") && link.ends_with("&present"));
    let mut other = harness();
    let ctx = other.ctx.clone();
    let parts = split_hash(&link);
    let mut state = Persisted::default();
    let cfg = auvlab::app::state::config_from_hash(&parts.main)
        .unwrap()
        .unwrap();
    state.adopt_link(cfg);
    *other.state_mut() = AuvLabApp::from_state(state, Vec::new(), Box::new(Desktop));
    other.state_mut().apply_link_parts(&ctx, &parts);
    issue28_finish(&mut other);
    assert_eq!(other.state().state.config, h.state().state.config);
    assert_eq!(other.state().state.pins, h.state().state.pins);
    assert!(auvlab::app::style::presenting(&other.ctx));
    // With a lesson open, its number stands for its config.
    h.state_mut().open_lesson(2);
    issue28_finish(&mut h);
    let app = h.state();
    assert_eq!(app.share_fragment(&app.state.config, false), "#lesson=3");
}

/// Warnings fade like information; a lesson's notice names it and goes when another lesson
/// opens.
#[test]
fn issue28_warnings_fade_and_lesson_notices_follow_the_lesson() {
    let mut h = harness();
    h.state_mut().state.custom = Some(my_custom());
    h.get_by_label("Pin this run").click();
    h.run_steps(2);
    h.state_mut().open_lesson(0);
    issue28_finish(&mut h);
    let about_1 = "Lesson 1 (The vehicle";
    assert!(h.query_by_label_contains(about_1).is_some());
    h.state_mut().open_lesson(1);
    h.run_steps(2);
    assert!(
        h.query_by_label_contains(about_1).is_none(),
        "lesson 1's notice went"
    );
    h.state_mut()
        .notices
        .push(auvlab::app::Notice::warning("A warning."));
    h.run_steps(2);
    assert!(h.query_by_label("A warning.").is_some());
    let start = h.ctx.input(|i| i.time);
    while h.ctx.input(|i| i.time) - start < auvlab::app::NOTICE_SECONDS + 1.0 {
        h.step();
    }
    h.run_steps(2);
    assert!(
        h.query_by_label("A warning.").is_none(),
        "the warning faded"
    );
}

/// The presentation mode hides the side panel (the menu bar's Parameters toggles it back),
/// and the metrics strip shows the lesson's columns; a snapshot of the lecture layout with
/// lesson 3 at `size`, named `name`.
fn issue28_lecture_layout_with_lesson_3(size: [f32; 2], name: &str) {
    let mut h = issue28_harness(app(), size);
    auvlab::app::style::set_presenting(&h.ctx, true);
    h.state_mut().open_lesson(2);
    issue28_finish(&mut h);
    assert!(!h.state().side_panel, "the side panel is closed");
    assert!(h.query_all_by_label("λ").next().is_none());
    for head in ["at limit F_u / F_v / M_r %", "reversals /min", "MAD_x m"] {
        assert!(h.query_by_label(head).is_some(), "the strip shows {head}");
    }
    assert!(
        h.query_by_label("STD_x m").is_none(),
        "not in lesson 3's strip"
    );
    // One large plot, picked from the tab's three.
    assert!(h.query_by_label("plot").is_some(), "no one-plot picker");
    h.snapshot(name);
    h.get_by_label("Parameters").click();
    h.run_steps(3);
    assert!(h.state().side_panel);
    assert!(
        h.query_all_by_label("λ").next().is_some(),
        "the toggle opens it in presentation mode"
    );
}

#[test]
fn issue28_lecture_layout_with_lesson_3_at_1366x768() {
    issue28_lecture_layout_with_lesson_3([1366.0, 768.0], "lecture_lesson3_1366x768");
}

#[test]
fn issue28_lecture_layout_with_lesson_3_at_1920x1080() {
    issue28_lecture_layout_with_lesson_3([1920.0, 1080.0], "lecture_lesson3_1920x1080");
}

/// The table: MAD before STD, the best MAD marked, a column picker whose choice is kept in
/// the persisted state; snapshot at 1366×768 scrolled to its right end, with the
/// controller column still in view.
#[test]
fn issue28_the_table_keeps_its_controller_column_and_picks_columns() {
    let mut h = issue28_harness(app(), [1366.0, 768.0]);
    issue28_finish(&mut h);
    let mad = h.get_by_label("MAD_x m").rect();
    let std = h.get_by_label("STD_x m").rect();
    assert!(mad.left() < std.left(), "MAD before STD");
    assert!(h
        .query_by_label("predicts, on the observer's estimate")
        .is_some());
    // The lowest MAD_x is marked (its hover says what best means).
    let v = h.state().runner.view.clone().unwrap();
    let best = v
        .result
        .lanes
        .iter()
        .map(|l| l.metrics.x.mad)
        .fold(f64::INFINITY, f64::min);
    assert!(h.query_by_label(&format!("{best:.3}")).is_some());
    // Scroll the values to their right end: the controller names stay.
    let pos = std.center();
    h.hover_at(pos);
    for _ in 0..20 {
        h.event(egui::Event::MouseWheel {
            unit: egui::MouseWheelUnit::Point,
            delta: egui::vec2(-200.0, 0.0),
            phase: egui::TouchPhase::Move,
            source: egui::MouseWheelSource::Unknown,
            modifiers: egui::Modifiers::NONE,
        });
        h.step();
    }
    h.run_steps(3);
    assert!(
        h.get_by_label("STD_x m").rect().left() < std.left(),
        "the values scrolled"
    );
    h.snapshot("table_fixed_column_1366x768");
    // The table's FMFAPC (not the switch on the left, nor the plot's legend).
    let names: Vec<_> = h.query_all_by_label("FMFAPC").map(|n| n.rect()).collect();
    let name = names.iter().find(|r| r.top() > mad.top()).unwrap();
    assert!(
        name.left() >= 0.0 && name.right() < mad.left(),
        "the controller column stayed: {names:?}, MAD_x at {mad:?}"
    );
    // The picker hides a column, and the choice is persisted.
    h.get_by_label("Columns").click();
    h.run_steps(2);
    h.get_by_role_and_label(Role::CheckBox, "STD_x m").click();
    h.run_steps(2);
    h.key_press(egui::Key::Escape);
    h.run_steps(2);
    assert!(h.state().state.hidden_columns.iter().any(|c| c == "std_x"));
    assert!(h.query_by_label("STD_x m").is_none());
    let stored = h.state().state.to_storage().unwrap();
    let restored = Persisted::restore(&stored).unwrap();
    assert!(restored.hidden_columns.iter().any(|c| c == "std_x"));
}

// ---- Issue 28, plots (helper A2): pins in plots, truth and limit lines, rule weights,
// heat maps at 1024×768.

/// The app at `size` (points), its first run finished.
fn plots28_harness(size: [f32; 2]) -> Harness<'static, AuvLabApp> {
    let mut h = Harness::builder()
        .with_size(size)
        .with_context_setup(auvlab::app::style::install_fonts)
        .build_ui_state(|ui, app: &mut AuvLabApp| app.frame_ui(ui), app());
    plots28_finish(&mut h);
    h
}

/// Steps until the run in progress (and the pins' re-simulation) has finished.
fn plots28_finish(h: &mut Harness<'static, AuvLabApp>) {
    for _ in 0..600 {
        if !h.state().runner.busy() {
            break;
        }
        h.step();
    }
    h.run_steps(4);
}

/// The hover readout of the time plot under `pos`.
fn plots28_readout(h: &mut Harness<'static, AuvLabApp>, pos: egui::Pos2) -> String {
    h.input_mut().events.push(egui::Event::PointerMoved(pos));
    h.run_steps(3);
    h.query_by_label_contains("t = ")
        .map(|n| n.accesskit_node().label().unwrap_or_default())
        .unwrap_or_default()
}

/// A pinned run draws only the controllers that are on now: switch FMFAPC off after
/// pinning, and the inputs plot reads off the pin's MFAPC and MFAC, not its FMFAPC; the
/// legend says that pinned runs are drawn.
#[test]
fn issue28_pinned_curves_only_for_controllers_that_are_on() {
    let mut h = plots28_harness([1280.0, 800.0]);
    h.get_by_label("Pin this run").click();
    plots28_finish(&mut h);
    h.state_mut().tab = Tab::Inputs;
    h.run_steps(2);
    let before = plots28_readout(&mut h, egui::pos2(800.0, 190.0));
    assert!(before.contains("pin 1 FMFAPC: "), "{before}");
    h.query_all_by_role_and_label(Role::CheckBox, "FMFAPC")
        .next()
        .unwrap()
        .click();
    plots28_finish(&mut h);
    let after = plots28_readout(&mut h, egui::pos2(800.0, 190.0));
    assert!(
        after.contains("pin 1 MFAPC: ") && after.contains("pin 1 MFAC: "),
        "{after}"
    );
    assert!(!after.contains("FMFAPC"), "{after}");
    assert!(
        h.query_all_by_label_contains("faded, dashed: pinned runs")
            .count()
            >= 3,
        "each input plot's legend names the pinned runs"
    );
    h.state_mut().tab = Tab::Paths;
    h.run_steps(3);
    assert!(
        h.query_by_label("pinned runs (faded)").is_some(),
        "the Paths legend names the pinned runs"
    );
}

/// The inputs' axes span the actuator limits (a legend entry says which), the PJM truth
/// has its own legend entry, every rule weight is in the observer's legend; snapshots.
#[test]
fn issue28_truth_limit_and_rule_weight_legends() {
    let mut h = plots28_harness([1280.0, 800.0]);
    // Lesson 3's run (MFAC alone, 1.2 s delay): F_v flat at 0 on its ±20 N axis.
    let lesson3 = auvlab::lessons::built_in().unwrap()[2].config().unwrap();
    h.state_mut()
        .import_config("lesson3.json", &lesson3.to_json());
    h.state_mut().tab = Tab::Inputs;
    plots28_finish(&mut h);
    for limit in ["±3.9 N", "±20 N", "±14 N·m"] {
        let label = format!("actuator limit {limit}");
        assert!(h.query_by_label(&label).is_some(), "{label}");
    }
    assert_eq!(h.state().enabled(), vec![ControllerKind::Mfac]);
    h.snapshot("inputs_lesson3_limits");
    h.state_mut().select_scenario(Scenario::Comb);
    plots28_finish(&mut h);
    h.state_mut().tab = Tab::Pjm;
    h.run_steps(3);
    assert!(h.query_by_label("true Jacobian (each run's)").is_some());
    h.snapshot("pjm_truth_grey");
    h.state_mut().tab = Tab::Observer;
    h.run_steps(3);
    for r in 1..=8 {
        assert!(
            h.query_by_label_contains(&format!("rule {r}: ")).is_some(),
            "rule {r} in the legend"
        );
    }
    h.snapshot("observer_rule_weights");
}

/// At 1024×768 a small sweep shows three heat maps, each with its colour bar on its own
/// scale (the shared one offered), and the hover hint, all inside the window.
#[test]
fn issue28_heat_maps_fit_1024x768_each_with_its_scale() {
    let mut h = plots28_harness([1024.0, 768.0]);
    run_small_sweep(&mut h);
    h.run_steps(3);
    let hint = h.get_by_label_contains("Hover a cell").rect();
    assert!(hint.right() <= 1024.0, "the hint is cut off: {hint:?}");
    assert!(
        h.get_by_role_and_label(Role::RadioButton, "per panel")
            .rect()
            .right()
            <= 1024.0
    );
    for kind in ["FMFAPC", "MFAPC", "MFAC"] {
        let name = h
            .query_all_by_label(kind)
            .map(|n| n.rect())
            .find(|r| r.top() > hint.bottom() && r.left() >= hint.left())
            .unwrap_or_else(|| panic!("no heat map column for {kind}"));
        assert!(
            name.right() <= 1024.0,
            "{kind}'s heat map is cut off: {name:?}"
        );
    }
    h.snapshot("sweep_1024x768");
}

/// Issue 29: the sweep's heat maps and the Monte Carlo table and box plots name a script
/// controller by its script's name, never "Script 1".
#[test]
fn issue29_batch_views_name_a_script_controller_by_its_script() {
    let name = "Zero law, \"idle\"";
    let mut h = app_with_one_script(name, "[0.0, 0.0, 0.0]");
    run_small_sweep(&mut h);
    let hint = h.get_by_label_contains("Hover a cell").rect();
    assert!(
        h.query_all_by_label(name)
            .any(|n| n.rect().top() > hint.bottom() && n.rect().left() >= hint.left()),
        "no heat map named {name}"
    );
    assert!(h.query_by_label("Script 1").is_none());
    h.state_mut().tab = Tab::MonteCarlo;
    h.run_steps(2);
    h.get_by_value("60").set_value_accesskit(2.0);
    h.run_steps(2);
    h.get_by_label("Run 2 runs").click();
    for _ in 0..600 {
        h.run_steps(1);
        if !h.state().batch_running() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    h.run_steps(3);
    // Its row in the spread table and its place on the box plot's axis.
    assert!(h.query_all_by_label(name).count() >= 1, "no row for {name}");
    assert!(h.query_by_label("Script 1").is_none());
}
