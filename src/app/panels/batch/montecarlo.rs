//! The Monte Carlo view: the study's settings, a table of each controller's spread (with the
//! 95 % CI of the mean) and box plots.

use egui::Ui;
use egui_plot::{BoxElem, BoxPlot, BoxSpread, Legend, Plot};

use super::{BatchPanel, Finished, Kind, MAX_GUI_RUNS};
use crate::app::platform::Platform;
use crate::app::style;
use crate::core::batch::{Interval, Spread, SweepMetric};
use crate::core::config::{Config, ControllerKind};

impl BatchPanel {
    /// The Monte Carlo view.
    pub fn monte_carlo_ui(&mut self, ui: &mut Ui, base: &Config, platform: &dyn Platform) {
        ui.small("Seeded runs of the current configuration with a random current (uniform speed and direction) and delay jitter.");
        let mc = &mut self.monte_carlo;
        ui.horizontal(|ui| {
            ui.label("runs");
            ui.add(egui::DragValue::new(&mut mc.runs).range(1..=MAX_GUI_RUNS));
            ui.label("current speed from");
            ui.add(
                egui::DragValue::new(&mut mc.current_speed.0)
                    .range(0.0..=3.0)
                    .speed(0.01)
                    .suffix(" m/s"),
            );
            ui.label("to");
            ui.add(
                egui::DragValue::new(&mut mc.current_speed.1)
                    .range(0.0..=3.0)
                    .speed(0.01)
                    .suffix(" m/s"),
            );
            ui.label("delay jitter ±");
            ui.add(
                egui::DragValue::new(&mut mc.delay_jitter)
                    .range(0.0..=5.0)
                    .speed(0.01)
                    .suffix(" s"),
            );
            ui.label("seed");
            ui.add(egui::DragValue::new(&mut mc.seed));
        });
        ui.horizontal(|ui| {
            ui.label("metric");
            egui::ComboBox::from_id_salt("mc_metric")
                .selected_text(self.metric.key())
                .show_ui(ui, |ui| {
                    for m in SweepMetric::ALL {
                        ui.selectable_value(&mut self.metric, m, m.key());
                    }
                });
            if ui
                .add_enabled(
                    self.job.is_none(),
                    egui::Button::new(format!("Run {} runs", self.monte_carlo.runs)),
                )
                .clicked()
            {
                match self.monte_carlo.validate(base) {
                    Ok(()) => {
                        let n = self.monte_carlo.runs;
                        self.start(
                            platform,
                            Kind::MonteCarlo(self.monte_carlo.clone()),
                            base,
                            n,
                        );
                    }
                    Err(e) => self.message = Some(format!("Cannot run this study: {e}")),
                }
            }
        });
        self.progress_ui(ui);
        let Some(Finished {
            enabled,
            runs: results,
            ..
        }) = &self.mc_result
        else {
            return;
        };
        let metric = self.metric;
        let mut boxes = Vec::new();
        egui::Grid::new("mc_table").striped(true).show(ui, |ui| {
            for h in [
                "controller",
                "runs",
                "diverged",
                "mean",
                "95 % CI of the mean",
                "std",
                "median",
                "q1 – q3",
                "min – max",
            ] {
                ui.strong(h);
            }
            ui.end_row();
            for (k, kind) in ControllerKind::ALL.into_iter().enumerate() {
                if !enabled[k] {
                    // The classical references are off unless asked for: no row for them.
                    if kind.spec().from_paper {
                        ui.horizontal(|ui| style::controller_label(ui, kind));
                        ui.label("–");
                        ui.label("not run (switched off)");
                        for _ in 0..6 {
                            ui.label("–");
                        }
                        ui.end_row();
                    }
                    continue;
                }
                let vals: Vec<f64> = results
                    .iter()
                    .flatten()
                    .filter_map(|r| r.metrics[k].map(|m| metric.of(&m)))
                    .collect();
                let diverged = results
                    .iter()
                    .flatten()
                    .filter(|r| r.metrics[k].is_none())
                    .count();
                ui.horizontal(|ui| style::controller_label(ui, kind));
                ui.label(vals.len().to_string());
                ui.label(diverged.to_string());
                match Spread::of(&vals) {
                    Some(s) => {
                        ui.monospace(format!("{:.3}", s.mean));
                        match Interval::of(&vals).filter(|i| i.ci95.is_finite()) {
                            Some(i) => ui.monospace(format!(
                                "{:.3} – {:.3}",
                                i.mean - i.ci95,
                                i.mean + i.ci95
                            )),
                            None => ui.label("– (one run)"),
                        }
                        .on_hover_text("Student's t interval of the mean over the finished runs, as `auvlab reproduce --runs N` reports it.");
                        ui.monospace(format!("{:.3}", s.std));
                        ui.monospace(format!("{:.3}", s.median));
                        ui.monospace(format!("{:.3} – {:.3}", s.q1, s.q3));
                        ui.monospace(format!("{:.3} – {:.3}", s.min, s.max));
                        let c = style::controller_colour(kind);
                        boxes.push(
                            BoxPlot::new(
                                kind.name(),
                                vec![BoxElem::new(
                                    k as f64,
                                    BoxSpread::new(s.min, s.q1, s.median, s.q3, s.max),
                                )
                                .fill(c.gamma_multiply(0.4))
                                .stroke(egui::Stroke::new(1.5, c))
                                .box_width(0.5)],
                            )
                            .color(c),
                        );
                    }
                    None => {
                        for _ in 0..6 {
                            ui.label("–");
                        }
                    }
                }
                ui.end_row();
            }
        });
        Plot::new("mc_box")
            .legend(Legend::default().follow_insertion_order(true))
            .y_axis_label(metric.key())
            .x_axis_formatter(|m, _| {
                ControllerKind::ALL
                    .get(m.value.round() as usize)
                    .map_or(String::new(), |k| k.name().to_string())
            })
            .show(ui, move |p| {
                for b in boxes {
                    p.box_plot(b);
                }
            });
    }
}
