//! The egui dashboard: a thin layer over [`crate::core`]. It holds a config, re-runs the
//! simulation when the config changes, and draws the results; nothing here computes physics.
//!
//! Layout: a menu bar (files, scenario, theme), a playback bar, the parameter panel on the
//! left, the metrics table at the bottom and tabbed plots in the middle.
//!
//! Nothing the user made is replaced silently: an action that replaces the custom scenario
//! (editing a preset while a different custom one exists, importing, opening a link) or
//! resets everything offers an Undo in the status area, which brings back the whole state
//! from before it. Only the latest such action can be undone.
//!
//! This file is the shell (the app's state and each frame's layout); the rules of scenarios,
//! imports and Undo are in [`scenario`], and the menu bar, the playback bar and the notice
//! corner have a file each.

pub mod io;
mod lesson_state;
mod menu;
mod notices;
pub mod panels;
pub mod platform;
mod playback;
pub mod runner;
pub mod scenario;
pub mod state;
pub mod style;
mod tab;
pub mod widgets;

use egui::Ui;

use std::sync::Arc;

use crate::core::config::ControllerKind;
use crate::core::sim::RunResult;
pub use notices::{Notice, Severity, NOTICE_SECONDS};
use panels::paths::{waypoint_table_ui, PathEditor};
use platform::Inbox;
pub use platform::Platform;
use runner::Runner;
use scenario::Undo;
use state::{Persisted, Scenario};
pub use tab::Tab;

/// The dashboard application.
pub struct AuvLabApp {
    /// Persisted state: config, scenario, preferences.
    pub state: Persisted,
    /// Simulation runs and playback.
    pub runner: Runner,
    /// The trajectory editor of the x–y view.
    pub editor: PathEditor,
    /// The active tab.
    pub tab: Tab,
    /// Messages for the user (newest last).
    pub notices: Vec<Notice>,
    /// Why the current config cannot run, if it cannot.
    pub config_error: Option<String>,
    undo: Option<Undo>,
    show_predicted: bool,
    analysis: panels::analysis::AnalysisPanel,
    batch: panels::batch::BatchPanel,
    /// The guided lessons and which one is open.
    pub lessons: panels::lessons::LessonPanel,
    /// The runs of `state.pins` (None until re-simulated).
    pinned: Vec<Option<Arc<RunResult>>>,
    inbox: Inbox,
    /// Where the app runs: workers, files, links and page hooks.
    platform: Box<dyn Platform>,
    /// The link fragment last set (to set it only when it changes).
    last_hash: String,
    /// A result came during a drag and the link has not followed it yet.
    link_behind: bool,
    /// The last result generation published to the page (`window.auvlabShown`).
    published_generation: u64,
    /// Whether the parameter panel on the left is open (the menu bar's *Parameters* toggles
    /// it; the presentation mode closes it).
    pub side_panel: bool,
    /// Whether the presentation mode was on last frame (its switch closes or opens the side
    /// panel once, so the toggle works in both modes).
    was_presenting: bool,
    /// What the first lesson opened set aside, until the lessons close.
    aside: Option<lesson_state::Aside>,
    /// The lesson (id) the Undo offer is about, if it is about one: it goes when another
    /// lesson opens.
    undo_lesson: Option<u32>,
}

impl AuvLabApp {
    /// Creates the app on `platform`, restoring saved state and, where the app has a link,
    /// what the link it was opened with holds.
    pub fn new(cc: &eframe::CreationContext<'_>, platform: Box<dyn Platform>) -> Self {
        style::install_fonts(&cc.egui_ctx);
        let mut notices = Vec::new();
        let mut state = Persisted::default();
        if let Some(text) = cc.storage.and_then(|s| s.get_string(state::STORAGE_KEY)) {
            match Persisted::restore(&text) {
                Ok(p) => state = p,
                Err(e) => notices.push(Notice::error(format!("{e}; starting from the defaults."))),
            }
        }
        let parts = platform.link_fragment().map(|h| state::split_hash(&h));
        let undo = match &parts {
            Some(parts) => adopt_link_config(&mut state, &parts.main, &mut notices),
            None => None,
        };
        let mut app = Self::from_state(state, notices, platform);
        app.undo = undo;
        if let Some(parts) = parts {
            app.apply_link_parts(&cc.egui_ctx, &parts);
        }
        app
    }

    /// What a link adds to its config: `#lesson=N` opens lesson N, `&pins=…` replaces the
    /// pinned runs, `&present` switches the presentation mode on. (The `#cfg=…` part is read
    /// when the app starts.)
    pub fn apply_link_parts(&mut self, ctx: &egui::Context, parts: &state::LinkParts) {
        if parts.present {
            style::set_presenting(ctx, true);
        }
        if let Some(n) = parts.main.strip_prefix("#lesson=") {
            match n.parse::<usize>() {
                Ok(n) if n >= 1 => self.open_lesson(n - 1),
                _ => self.notify(Notice::error(format!(
                    "The link asks for lesson {n:?}: not a lesson number."
                ))),
            }
        }
        if let Some(p) = &parts.pins {
            match state::pins_from_hash(p) {
                Ok(pins) => {
                    self.state.pins = pins;
                    self.pinned.clear();
                }
                Err(e) => self.notify(Notice::error(e.to_string())),
            }
        }
    }
    /// An app on `platform` showing `state`, with `notices` to display; starts the first run.
    pub fn from_state(state: Persisted, notices: Vec<Notice>, platform: Box<dyn Platform>) -> Self {
        let mut app = Self {
            state,
            runner: Runner::default(),
            editor: PathEditor::default(),
            tab: Tab::default(),
            notices,
            config_error: None,
            undo: None,
            show_predicted: false,
            analysis: Default::default(),
            batch: Default::default(),
            lessons: Default::default(),
            pinned: Vec::new(),
            inbox: Inbox::default(),
            platform,
            last_hash: String::new(),
            link_behind: false,
            published_generation: 0,
            side_panel: true,
            was_presenting: false,
            aside: None,
            undo_lesson: None,
        };
        app.rerun();
        app
    }

    /// Offers `undo` (replacing any older offer, which has been on screen).
    fn offer_undo(&mut self, undo: Option<Undo>) {
        if undo.is_some() {
            self.undo = undo;
            self.undo_lesson = None;
        }
    }

    /// What the pending Undo would undo, if one is offered.
    pub fn undo_offered(&self) -> Option<&str> {
        self.undo.as_ref().map(|u| u.what.as_str())
    }

    /// Goes back to the state before the action of [`AuvLabApp::undo_offered`].
    pub fn undo(&mut self) {
        if let Some(u) = self.undo.take() {
            self.state = u.before;
            self.editor.trajectory_replaced();
            self.rerun();
            self.notify(Notice::info("Undone."));
        }
    }

    /// Validates the config and starts a new run (or records why it cannot).
    fn rerun(&mut self) {
        match self.runner.request(&self.state.config) {
            Ok(()) => self.config_error = None,
            Err(e) => self.config_error = Some(e.to_string()),
        }
    }

    /// The config was replaced as a whole: the editor lets go of its selection, and it runs.
    fn config_replaced(&mut self) {
        self.editor.trajectory_replaced();
        self.rerun();
    }

    /// The user changed the config (see [`scenario::config_edited`]); it re-runs.
    fn config_edited(&mut self) {
        let undo = scenario::config_edited(&mut self.state);
        self.offer_undo(undo);
        self.rerun();
    }

    /// Switches scenario; the custom scenario is kept while a preset is shown.
    pub fn select_scenario(&mut self, s: Scenario) {
        scenario::select(&mut self.state, s);
        self.config_replaced();
    }

    /// Replaces the config with an imported one (validated), as the custom scenario; a
    /// different custom scenario it replaces can be had back with Undo. A lesson file
    /// ([`crate::lessons`]) opens as a lesson instead.
    pub fn import_config(&mut self, name: &str, text: &str) {
        match scenario::read_import(name, text) {
            Ok(scenario::Import::Lesson(lesson)) => {
                let (id, title) = (lesson.id, lesson.title.clone());
                self.lessons.lessons.push(*lesson);
                self.open_lesson(self.lessons.lessons.len() - 1);
                let text = format!("Opened lesson {id} ({title}) from {name}.");
                self.notify(Notice::info(text).about_lesson(id));
            }
            Ok(scenario::Import::Config(cfg)) => {
                let undo = scenario::import_config(&mut self.state, name, *cfg);
                self.config_replaced();
                self.notify(Notice::info(format!("Imported {name}.")));
                self.offer_undo(undo);
            }
            Err(e) => self.notify(Notice::error(e.to_string())),
        }
    }

    /// Back to the defaults (scenario 1, Table 2), with an Undo.
    pub fn reset_to_defaults(&mut self) {
        let undo = scenario::reset(&mut self.state);
        self.config_replaced();
        if undo.is_none() {
            self.notify(Notice::info("Already at the defaults."));
        }
        self.offer_undo(undo);
    }

    fn left_panel_ui(&mut self, ui: &mut Ui) {
        egui::ScrollArea::vertical()
            .id_salt("params")
            .show(ui, |ui| {
                if let Some(err) = &self.config_error {
                    ui.label(style::error_text(ui, format!("Not run – {err}")));
                    ui.separator();
                }
                ui.heading("Controllers");
                ui.small(
                    "One plant, one guidance law, one parameter set; only the method differs.",
                );
                let mut changed = panels::controls::controllers_ui(ui, &mut self.state.config);
                // A fixed id: the count in the title would change it, and so collapse the
                // section, whenever a waypoint is added or deleted.
                egui::CollapsingHeader::new(format!(
                    "Trajectory ({} waypoints)",
                    self.state.config.trajectory.waypoints.len()
                ))
                .id_salt("trajectory")
                .default_open(false)
                .show(ui, |ui| {
                    changed |= waypoint_table_ui(
                        ui,
                        &mut self.state.config.trajectory,
                        &mut self.editor.selected,
                    );
                });
                changed |= panels::controls::parameters_ui(ui, &mut self.state.config);
                if changed {
                    self.config_edited();
                }
            });
    }

    fn central_ui(&mut self, ui: &mut Ui) {
        ui.horizontal_wrapped(|ui| {
            for t in Tab::ALL {
                ui.selectable_value(&mut self.tab, t, t.label())
                    .on_hover_text(t.what_you_see());
            }
        });
        ui.label(egui::RichText::new(self.tab.what_you_see()).weak());
        ui.separator();
        let view = self.runner.view.clone();
        let cursor = self.runner.cursor;
        match self.tab {
            Tab::Sweep => return self.batch.sweep_ui(ui, &self.state.config, &*self.platform),
            Tab::Script => return self.script_editor_ui(ui),
            Tab::MonteCarlo => {
                return self
                    .batch
                    .monte_carlo_ui(ui, &self.state.config, &*self.platform)
            }
            _ => {}
        }
        let pins = self.pinned_results();
        if self.tab == Tab::Paths {
            if self.editor.ui(
                ui,
                &mut self.state.config.trajectory,
                view.as_deref(),
                cursor,
                &mut self.state.show_vehicles,
                &pins,
            ) {
                self.config_edited();
            }
            return;
        }
        let Some(view) = view else {
            ui.label("No results yet.");
            return;
        };
        if style::presenting(ui.ctx()) {
            // Enlarged, the plots of a tab may not all fit a 1366×768 screen: the rest is a
            // scroll away instead of cut off.
            // A solid bar: that there is more below is seen.
            ui.spacing_mut().scroll = egui::style::ScrollStyle::solid();
            egui::ScrollArea::vertical()
                .id_salt("central_present")
                .show(ui, |ui| self.result_view_ui(ui, &view, cursor, &pins));
        } else {
            self.result_view_ui(ui, &view, cursor, &pins);
        }
    }

    /// The tabs that show the run `view` (all but the paths, the batches and the script
    /// editor).
    fn result_view_ui(
        &mut self,
        ui: &mut Ui,
        view: &runner::RunView,
        cursor: f64,
        pins: &[(usize, Arc<RunResult>)],
    ) {
        match self.tab {
            Tab::Paths => {}
            Tab::Outputs => panels::plots::outputs_ui(ui, view, cursor, pins),
            Tab::Velocities => panels::plots::velocities_ui(ui, view, cursor, pins),
            Tab::Inputs => panels::plots::inputs_ui(ui, view, cursor, pins),
            Tab::Errors => panels::plots::errors_ui(ui, view, cursor, pins),
            Tab::Pjm => {
                let mut t = self.state.config.recording.true_pjm;
                if panels::plots::pjm_ui(ui, view, cursor, &mut self.show_predicted, &mut t, pins) {
                    scenario::set_true_pjm(&mut self.state, t);
                    self.rerun();
                }
            }
            Tab::Observer => panels::plots::observer_ui(ui, view, cursor),
            // The analyses explain the result on screen, so they use its config (the
            // editor's may be invalid or still running).
            Tab::Stability => self.analysis.stability_ui(ui, view, self.runner.generation),
            Tab::Step => self
                .analysis
                .teaching_ui(ui, view, cursor, self.runner.generation),
            Tab::Sweep | Tab::MonteCarlo | Tab::Script => {}
        }
    }

    /// The presentation mode was switched (menu, link or test): it closes the side panel
    /// when it comes on and opens it when it goes; the toggle works in between.
    fn follow_presentation(&mut self, ctx: &egui::Context) {
        let presenting = style::presenting(ctx);
        if presenting != self.was_presenting {
            self.was_presenting = presenting;
            self.side_panel = !presenting;
        }
    }

    /// The lesson panel on the right, while a lesson is open, and what it asks for.
    fn lesson_panel_ui(&mut self, ui: &mut Ui) {
        if self.lessons.open.is_none() {
            return;
        }
        let view = self.runner.view.clone();
        let aside = self.set_aside_summary();
        let pinnable = self.comparison_to_offer();
        // Presenting, the panel has its own width, a share of the (enlarged) screen, so the
        // plots keep most of a 1024 px projector; at most 40 % of it (a page opened with
        // `#present` lays out its first frame before it knows the screen's size).
        let screen = ui.ctx().content_rect().width();
        let (id, width, widest) = if style::presenting(ui.ctx()) {
            let share = (0.3 * screen).clamp(200.0, 340.0);
            ("lesson_present", share, (0.4 * screen).max(240.0))
        } else {
            ("lesson", 340.0, f32::INFINITY)
        };
        let action = egui::Panel::right(id)
            .resizable(true)
            .default_size(width)
            .min_size(200.0)
            .max_size(widest)
            .show(ui, |ui| {
                let context = panels::lessons::PanelContext {
                    view: view.as_deref(),
                    generation: self.runner.generation,
                    busy: self.runner.busy(),
                    set_aside: aside.as_deref(),
                    pinnable,
                };
                self.lessons.ui(ui, &context)
            })
            .inner;
        use panels::lessons::LessonAction;
        match action {
            Some(LessonAction::Open(i)) => self.open_lesson(i),
            Some(LessonAction::Close) => self.close_lessons(),
            Some(LessonAction::RestoreBefore) => self.restore_before_lessons(),
            Some(LessonAction::PinLesson(id)) => self.pin_lesson_run(id),
            None => {}
        }
    }

    /// The metrics table (with its column picker) under the view.
    fn metrics_panel_ui(&mut self, ui: &mut Ui) {
        let Some(v) = self.runner.view.clone() else {
            ui.label("No results yet.");
            return;
        };
        // Judged on the result shown, which may lag behind the editor.
        let pins = self.pinned_results();
        let hidden = &mut self.state.hidden_columns;
        panels::metrics_table::metrics_ui(ui, &v, v.paper, self.runner.cursor, &pins, hidden);
    }

    /// The presentation mode's metrics strip: the open lesson's columns, or the MAD columns.
    fn metrics_strip_ui(&mut self, ui: &mut Ui) {
        let Some(v) = self.runner.view.clone() else {
            ui.label("No results yet.");
            return;
        };
        let keys = match self.lessons.current() {
            Some(l) => l.metric_columns(),
            None => crate::lessons::DEFAULT_METRICS.to_vec(),
        };
        panels::metrics_table::metrics_strip_ui(ui, &v.result, &keys);
    }

    /// Whether a sweep or Monte Carlo study is running.
    pub fn batch_running(&self) -> bool {
        self.batch.busy()
    }

    /// The enabled controllers.
    pub fn enabled(&self) -> Vec<ControllerKind> {
        self.state.config.controllers.enabled.kinds().collect()
    }

    /// Advances the run in progress by a frame's budget; true when it completed now (the
    /// link then follows it, where the app has one).
    fn advance_run(&mut self, ctx: &egui::Context) -> bool {
        // No pointer button held: no drag going on, so a run owed its true Jacobian may start.
        let settled = !ctx.input(|i| i.pointer.any_down());
        let completed = self.runner.advance(settled);
        // The link follows once the pointer is released, not each result of a drag: the
        // browser's history.replaceState took about 7 ms a result in Chromium (a profile of
        // a λ drag), half the frame that shows it.
        self.link_behind |= completed;
        if self.link_behind && settled {
            self.link_behind = false;
            self.update_link(ctx);
        }
        completed
    }

    /// One frame of the whole UI (also used by the GUI tests).
    pub fn frame_ui(&mut self, ui: &mut Ui) {
        let ctx = ui.ctx().clone();
        self.handle_io(&ctx);
        self.keyboard(&ctx);
        // Before the widgets: a slider drag's runs leave the true Jacobian for the release.
        self.runner
            .set_dragging(ctx.input(|i| i.pointer.any_down()));
        self.runner.show_truth(self.tab == Tab::Pjm);
        self.advance_run(&ctx);
        // Batch jobs progress whichever tab is open; pinned runs are re-simulated one a frame.
        self.batch.poll(&*self.platform);
        self.refresh_pins(1);
        let dt = ctx.input(|i| i.stable_dt) as f64;
        self.runner.tick(dt.min(0.1), self.state.speed.factor());
        // A run on the runner's service (the browser's worker) wakes the UI when it is back:
        // frames meanwhile would only redraw the last result.
        if self.runner.needs_frames() || self.runner.playing {
            ctx.request_repaint();
        } else if let Some(after) = self.batch.repaint_after(ctx.input(|i| i.time)) {
            ctx.request_repaint_after(after);
        }

        self.follow_presentation(&ctx);
        egui::Panel::top("menu").show(ui, |ui| self.menu_ui(ui));
        egui::Panel::top("playback").show(ui, |ui| self.playback_ui(ui));
        self.lesson_panel_ui(ui);
        if self.side_panel {
            egui::Panel::left("parameters")
                .resizable(true)
                .default_size(330.0)
                .min_size(240.0)
                .show(ui, |ui| self.left_panel_ui(ui));
        }
        // A run this frame's menu, lesson or parameter edits asked for is computed now, so
        // the panels below show its result in this frame, not the next; one more frame
        // brings the panels above up to date.
        if self.runner.unstarted() && self.advance_run(&ctx) {
            ctx.request_repaint();
        }
        if style::presenting(&ctx) {
            egui::Panel::bottom("metrics_strip").show(ui, |ui| self.metrics_strip_ui(ui));
        } else {
            // Tall enough for three controllers with the paper's rows on a 1080 p screen.
            let height = (0.3 * ctx.content_rect().height()).clamp(180.0, 260.0);
            egui::Panel::bottom("metrics")
                .resizable(true)
                .default_size(height)
                .show(ui, |ui| self.metrics_panel_ui(ui));
        }
        egui::CentralPanel::default().show(ui, |ui| self.central_ui(ui));
        self.notices_ui(&ctx);
        if self.runner.generation != self.published_generation {
            self.published_generation = self.runner.generation;
            self.platform.publish_shown(self.published_generation);
        }
    }
}

impl eframe::App for AuvLabApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.frame_ui(ui);
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        // On failure the state saved before stays (rather than an empty one), and the user
        // hears of it (the app saves every half minute while it runs).
        match self.state.to_storage() {
            Ok(text) => storage.set_string(state::STORAGE_KEY, text),
            Err(e) => self.notify(Notice::error(format!(
                "Could not save the dashboard's state: {e}"
            ))),
        }
    }
}

/// Shows the config of a link's `main` part (`#cfg=…`) in `state`, with a notice of what
/// happened; the Undo, if it replaced a different custom scenario.
fn adopt_link_config(state: &mut Persisted, main: &str, notices: &mut Vec<Notice>) -> Option<Undo> {
    let cfg = match state::config_from_hash(main) {
        Ok(Some(cfg)) => cfg,
        Ok(None) => return None,
        Err(e) => {
            notices.push(Notice::error(e.to_string()));
            return None;
        }
    };
    let before = state.clone();
    match state.adopt_link(cfg) {
        state::LinkOutcome::Unchanged => None,
        state::LinkOutcome::Preset(s) => {
            notices.push(Notice::info(format!("Opened {} from the link.", s.label())));
            None
        }
        state::LinkOutcome::Custom { replaced } => {
            notices.push(Notice::info("Loaded the configuration from the link."));
            replaced.then(|| Undo {
                what: "The link's configuration replaced your previous custom scenario.".into(),
                before,
            })
        }
    }
}
