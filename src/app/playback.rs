//! The playback bar (restart, play, step, speed, time slider, progress, divergence), its
//! keyboard shortcuts, and the pinned runs it creates.

use std::sync::Arc;

use egui::Ui;

use super::runner::Runner;
use super::state::{self, Speed};
use super::{style, AuvLabApp, Notice};
use crate::core::sim::{RunResult, Simulation};

impl AuvLabApp {
    /// Pins the run shown: it stays drawn, faded, behind the live runs and is compared with
    /// them in the metrics table (at most [`state::MAX_PINS`]).
    pub fn pin_current(&mut self) {
        let Some(v) = self.runner.view.clone() else {
            return;
        };
        if self.state.pins.len() >= state::MAX_PINS {
            self.notify(Notice::error(format!(
                "At most {} runs can be pinned: remove one first.",
                state::MAX_PINS
            )));
            return;
        }
        self.refresh_pins(usize::MAX);
        self.state.pins.push(v.result.config.clone());
        self.pinned.push(Some(Arc::new(v.result.clone())));
    }

    /// Removes pin `i` (0-based).
    pub fn remove_pin(&mut self, i: usize) {
        if i < self.state.pins.len() {
            self.state.pins.remove(i);
            if i < self.pinned.len() {
                self.pinned.remove(i);
            }
        }
    }

    /// The pinned runs that have been (re-)simulated, with their pin number (0-based).
    pub fn pinned_results(&self) -> Vec<(usize, Arc<RunResult>)> {
        self.pinned
            .iter()
            .enumerate()
            .filter_map(|(i, r)| r.clone().map(|r| (i, r)))
            .collect()
    }

    /// Re-simulates at most `budget` pinned configs that have no run yet (after a reload or
    /// a link: runs are deterministic, so the pin is what it was).
    pub(super) fn refresh_pins(&mut self, budget: usize) {
        self.pinned.resize(self.state.pins.len(), None);
        let mut left = budget;
        for (cfg, slot) in self.state.pins.iter().zip(self.pinned.iter_mut()) {
            if slot.is_none() && left > 0 {
                left -= 1;
                *slot = Simulation::new(cfg).ok().map(|s| Arc::new(s.run()));
            }
        }
    }

    /// Space plays or pauses, R restarts (unless a text field has the keyboard).
    pub(super) fn keyboard(&mut self, ctx: &egui::Context) {
        if ctx.memory(|m| m.focused().is_some()) {
            return;
        }
        let (space, r) =
            ctx.input(|i| (i.key_pressed(egui::Key::Space), i.key_pressed(egui::Key::R)));
        if space {
            if self.runner.playing {
                self.runner.playing = false;
            } else {
                self.runner.play();
            }
        }
        if r {
            self.runner.restart();
        }
    }

    /// The playback bar and, under it, the pins.
    pub(super) fn playback_ui(&mut self, ui: &mut Ui) {
        let mut pin = false;
        let pins_full = self.state.pins.len() >= state::MAX_PINS;
        ui.horizontal(|ui| {
            transport_ui(ui, &mut self.runner);
            speed_ui(ui, &mut self.state.speed);
            let r = &mut self.runner;
            time_slider_ui(ui, r);
            if let Some(p) = r.progress() {
                ui.add(
                    egui::ProgressBar::new(p)
                        .desired_width(120.0)
                        .text("simulating…"),
                );
            }
            pin = ui
                .add_enabled(r.view.is_some() && !pins_full, egui::Button::new("Pin this run"))
                .on_hover_text(format!(
                    "Keep the run shown, drawn faded behind the live runs, with Δ rows in the table (up to {}).",
                    state::MAX_PINS
                ))
                .clicked();
            divergences_ui(ui, r);
        });
        if pin {
            self.pin_current();
        }
        self.pins_ui(ui);
    }

    /// One chip per pin, labelled by what differs from the live config (nothing without pins,
    /// so that the layout does not move for those who never pin).
    fn pins_ui(&mut self, ui: &mut Ui) {
        if self.state.pins.is_empty() {
            return;
        }
        let mut remove = None;
        ui.horizontal_wrapped(|ui| {
            ui.small("Pinned:");
            let live = &self.state.config;
            for (i, cfg) in self.state.pins.iter().enumerate() {
                ui.label(
                    egui::RichText::new(format!("pin {}: {}", i + 1, state::pin_label(cfg, live)))
                        .small(),
                );
                if ui
                    .small_button("×")
                    .on_hover_text("Remove this pin")
                    .clicked()
                {
                    remove = Some(i);
                }
            }
        });
        if let Some(i) = remove {
            self.remove_pin(i);
        }
    }
}

/// Restart, Play / Pause and Step.
fn transport_ui(ui: &mut Ui, r: &mut Runner) {
    if ui
        .button("Restart")
        .on_hover_text("Back to t = 0 and play (R)")
        .clicked()
    {
        r.restart();
    }
    let play = if r.playing { "Pause" } else { "Play" };
    if ui
        .button(play)
        .on_hover_text("Play / pause (space)")
        .clicked()
    {
        if r.playing {
            r.playing = false;
        } else {
            r.play();
        }
    }
    if ui
        .button("Step")
        .on_hover_text("One sample forward")
        .clicked()
    {
        r.step_once();
    }
}

/// The playback speed.
fn speed_ui(ui: &mut Ui, speed: &mut Speed) {
    egui::ComboBox::from_id_salt("speed")
        .width(70.0)
        .selected_text(speed.label())
        .show_ui(ui, |ui| {
            for s in Speed::ALL {
                ui.selectable_value(speed, s, s.label());
            }
        })
        .response
        .on_hover_text("Playback speed");
}

/// The time slider over the run shown; moving it pauses.
fn time_slider_ui(ui: &mut Ui, r: &mut Runner) {
    let duration = r.view.as_ref().map_or(1.0, |v| v.duration);
    let mut t = r.cursor;
    let slider = egui::Slider::new(&mut t, 0.0..=duration)
        .text("time (s)")
        .fixed_decimals(1);
    if ui
        .add_sized([ui.available_width().clamp(150.0, 500.0), 18.0], slider)
        .changed()
    {
        r.cursor = t;
        r.playing = false;
    }
}

/// Which controllers of the run shown diverged, and when.
fn divergences_ui(ui: &mut Ui, r: &Runner) {
    let Some(v) = &r.view else {
        return;
    };
    for l in &v.result.lanes {
        if let Some(d) = &l.diverged {
            // A script controller by its script's name; its own error is no divergence.
            let name = v.result.config.controllers.name_of(l.controller);
            let text = d.to_string();
            let what = match crate::core::control::script::failure_location(&text) {
                Some(_) => "failed (script error)",
                None => "diverged",
            };
            ui.label(style::error_text(
                ui,
                format!("{name} {what} at {:.1} s", d.time),
            ))
            .on_hover_text(text);
        }
    }
}
