//! The Monte Carlo view: the study's settings, a table of each controller's spread (with the
//! 95 % CI of the mean) and box plots.

use egui::Ui;
use egui_plot::{BoxElem, BoxPlot, BoxSpread, Legend, Plot};

use super::{controller_label, BatchPanel, Finished, Kind, MAX_GUI_RUNS};
use crate::app::platform::Platform;
use crate::app::style;
use crate::core::batch::{Interval, MonteCarloSpec, RunMetrics, Spread, SweepMetric};
use crate::core::config::{Config, ControllerKind};
use crate::core::control::CONTROLLER_COUNT;
use crate::core::params;

impl BatchPanel {
    /// The Monte Carlo view: its settings, the run button, and the last study's table and
    /// box plots.
    pub fn monte_carlo_ui(&mut self, ui: &mut Ui, base: &Config, platform: &dyn Platform) {
        ui.small("Seeded runs of the current configuration with a random current (uniform speed and direction) and delay jitter.");
        study_settings_ui(ui, &mut self.monte_carlo);
        ui.horizontal(|ui| {
            metric_choice_ui(ui, "mc_metric", &mut self.metric);
            self.run_study_ui(ui, base, platform);
        });
        self.progress_ui(ui);
        let Some(Finished {
            enabled,
            names,
            runs,
            ..
        }) = &self.mc_result
        else {
            return;
        };
        let metric = self.metric;
        let boxes = egui::Grid::new("mc_table")
            .striped(true)
            .show(ui, |ui| spread_table_ui(ui, metric, enabled, names, runs))
            .inner;
        box_plot_ui(ui, metric, boxes, names.clone());
    }

    /// The button that starts the study (a refusal goes to the progress line).
    fn run_study_ui(&mut self, ui: &mut Ui, base: &Config, platform: &dyn Platform) {
        let label = format!("Run {} runs", self.monte_carlo.runs);
        if !ui
            .add_enabled(self.job.is_none(), egui::Button::new(label))
            .clicked()
        {
            return;
        }
        match self.monte_carlo.validate(base) {
            Ok(()) => {
                let (n, kind) = (
                    self.monte_carlo.runs,
                    Kind::MonteCarlo(self.monte_carlo.clone()),
                );
                self.start(platform, kind, base, n);
            }
            Err(e) => self.message = Some(format!("Cannot run this study: {e}")),
        }
    }
}

/// The study's size, its ranges of current speed and delay jitter (limits from the core),
/// and its seed.
fn study_settings_ui(ui: &mut Ui, mc: &mut MonteCarloSpec) {
    let max_speed = MonteCarloSpec::MAX_CURRENT_SPEED_MPS;
    let (jitter_lo, jitter_hi) = params::spec("delay.jitter_seconds").valid.entry_range();
    // Each entry labelled for screen readers by the text before it.
    let labelled = |ui: &mut Ui, label: &str, entry: egui::DragValue<'_>| {
        let title = ui.label(label);
        ui.add(entry).labelled_by(title.id);
    };
    ui.horizontal(|ui| {
        let runs = egui::DragValue::new(&mut mc.runs).range(1..=MAX_GUI_RUNS);
        labelled(ui, "runs", runs);
        let from = amount(&mut mc.current_speed.0, 0.0, max_speed, " m/s");
        labelled(ui, "current speed from", from);
        let to = amount(&mut mc.current_speed.1, 0.0, max_speed, " m/s");
        labelled(ui, "to", to);
        let jitter = amount(&mut mc.delay_jitter, jitter_lo, jitter_hi, " s");
        labelled(ui, "delay jitter ±", jitter);
        labelled(ui, "seed", egui::DragValue::new(&mut mc.seed));
    });
}

/// An entry for `v` in [lo, hi], in hundredths per pixel.
fn amount<'a>(v: &'a mut f64, lo: f64, hi: f64, unit: &str) -> egui::DragValue<'a> {
    egui::DragValue::new(v)
        .range(lo..=hi)
        .speed(0.01)
        .suffix(unit)
}

/// The choice of the metric shown.
pub(super) fn metric_choice_ui(ui: &mut Ui, id: &str, metric: &mut SweepMetric) {
    let title = ui.label("metric");
    egui::ComboBox::from_id_salt(id)
        .selected_text(metric.key())
        .show_ui(ui, |ui| {
            for m in SweepMetric::ALL {
                ui.selectable_value(metric, m, m.key());
            }
        })
        .response
        .labelled_by(title.id);
}

/// The heads of the spread table.
const HEADS: [&str; 9] = [
    "controller",
    "runs",
    "diverged",
    "mean",
    "95 % CI of the mean",
    "std",
    "median",
    "q1 – q3",
    "min – max",
];

/// The spread table, a row per controller (in a grid, under its name in `names`); returns
/// the box of each controller that has values.
fn spread_table_ui(
    ui: &mut Ui,
    metric: SweepMetric,
    enabled: &[bool; CONTROLLER_COUNT],
    names: &[String; CONTROLLER_COUNT],
    runs: &[Option<RunMetrics>],
) -> Vec<BoxPlot> {
    for h in HEADS {
        ui.strong(h);
    }
    ui.end_row();
    let mut boxes = Vec::new();
    for (k, kind) in ControllerKind::ALL.into_iter().enumerate() {
        if !enabled[k] {
            // The classical references are off unless asked for: no row for them.
            if kind.spec().from_paper {
                ui.horizontal(|ui| controller_label(ui, kind, &names[k]));
                ui.label("–");
                ui.label("not run (switched off)");
                dashes(ui, 6);
                ui.end_row();
            }
            continue;
        }
        let vals: Vec<f64> = runs
            .iter()
            .flatten()
            .filter_map(|r| r.metrics[k].map(|m| metric.of(&m)))
            .collect();
        let diverged = runs
            .iter()
            .flatten()
            .filter(|r| r.metrics[k].is_none())
            .count();
        ui.horizontal(|ui| controller_label(ui, kind, &names[k]));
        ui.label(vals.len().to_string());
        ui.label(diverged.to_string());
        match Spread::of(&vals) {
            Some(s) => {
                spread_cells_ui(ui, &s, &vals);
                boxes.push(controller_box(k, kind, &names[k], &s));
            }
            None => dashes(ui, 6),
        }
        ui.end_row();
    }
    boxes
}

/// `n` cells of "–".
fn dashes(ui: &mut Ui, n: usize) {
    for _ in 0..n {
        ui.label("–");
    }
}

/// The cells of one controller's spread `s` of `vals`: mean, its CI, std, quartiles, range.
fn spread_cells_ui(ui: &mut Ui, s: &Spread, vals: &[f64]) {
    ui.monospace(format!("{:.3}", s.mean));
    match Interval::of(vals).filter(|i| i.ci95.is_finite()) {
        Some(i) => ui.monospace(format!("{:.3} – {:.3}", i.mean - i.ci95, i.mean + i.ci95)),
        None => ui.label("– (one run)"),
    }
    .on_hover_text("Student's t interval of the mean over the finished runs, as `auvlab reproduce --runs N` reports it.");
    ui.monospace(format!("{:.3}", s.std));
    ui.monospace(format!("{:.3}", s.median));
    ui.monospace(format!("{:.3} – {:.3}", s.q1, s.q3));
    ui.monospace(format!("{:.3} – {:.3}", s.min, s.max));
}

/// Controller `kind`'s (number `k`, called `name`) box of spread `s`, in its colour.
fn controller_box(k: usize, kind: ControllerKind, name: &str, s: &Spread) -> BoxPlot {
    let c = style::controller_colour(kind);
    BoxPlot::new(
        name,
        vec![
            BoxElem::new(k as f64, BoxSpread::new(s.min, s.q1, s.median, s.q3, s.max))
                .fill(c.gamma_multiply(0.4))
                .stroke(egui::Stroke::new(1.5, c))
                .box_width(0.5),
        ],
    )
    .color(c)
}

/// The box plots, one per controller, each placed under its name in `names`.
fn box_plot_ui(
    ui: &mut Ui,
    metric: SweepMetric,
    boxes: Vec<BoxPlot>,
    names: [String; CONTROLLER_COUNT],
) {
    use crate::app::panels::plots::{nice_grid_spacer, y_axis, Y_LABEL_SPACING};
    Plot::new("mc_box")
        .legend(Legend::default().follow_insertion_order(true))
        // The tick rule of every plot on the value axis; the other is one place per
        // controller.
        .custom_y_axes(vec![y_axis(&format!(
            "{} ({})",
            metric.key(),
            metric.unit()
        ))])
        .y_grid_spacer(nice_grid_spacer(Y_LABEL_SPACING))
        .x_axis_formatter(move |m, _| {
            let place = m.value.round();
            // Between or beyond the places: no label.
            let at = (place >= 0.0).then(|| names.get(place as usize)).flatten();
            at.cloned().unwrap_or_default()
        })
        .show(ui, move |p| {
            for b in boxes {
                p.box_plot(b);
            }
        });
}
