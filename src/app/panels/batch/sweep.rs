//! The sweep view: two axes, a metric, and one heat map per controller with a colour bar.

use egui::{Color32, Ui};
use egui_plot::{Plot, Polygon};

use super::montecarlo::metric_choice_ui;
use super::{controller_label, BatchPanel, Finished, Kind, MAX_GUI_RUNS};
use crate::app::platform::Platform;
use crate::app::style;
use crate::core::batch::{Axis, SweepMetric, SweepParam, SweepSpec};
use crate::core::config::{Config, ControllerKind};
use crate::core::control::CONTROLLER_COUNT;

impl BatchPanel {
    /// The sweep view: its axes, the run button, and the last sweep's heat maps.
    pub fn sweep_ui(&mut self, ui: &mut Ui, base: &Config, platform: &dyn Platform) {
        ui.small("Runs the current configuration over a grid of two parameters, three controllers per run, metrics only.");
        axis_ui(ui, "x axis", &mut self.sweep.x);
        axis_ui(ui, "y axis", &mut self.sweep.y);
        ui.horizontal(|ui| {
            metric_choice_ui(ui, "sweep_metric", &mut self.metric);
            self.run_sweep_ui(ui, base, platform);
        });
        self.progress_ui(ui);
        let Some(Finished {
            spec,
            enabled,
            names,
            runs,
        }) = &self.sweep_result
        else {
            return;
        };
        let metric = self.metric;
        let values: Vec<[Option<f64>; CONTROLLER_COUNT]> = runs
            .iter()
            .map(|r| match r {
                Some(r) => r.metrics.map(|m| m.map(|m| metric.of(&m))),
                None => [None; CONTROLLER_COUNT],
            })
            .collect();
        let Some(shared) = finite_range(&values, None) else {
            ui.label("No finished runs.");
            return;
        };
        ui.horizontal_wrapped(|ui| {
            ui.label("Colour scale:");
            ui.radio_value(&mut self.shared_scale, false, "per panel")
                .on_hover_text("Each heat map spans its own smallest to largest value, so that a controller whose values differ little still shows its pattern.");
            ui.radio_value(&mut self.shared_scale, true, "shared")
                .on_hover_text("One scale for all heat maps, so that equal colours are equal values across controllers.");
        });
        ui.small(format!(
            "{} ({}); grey: diverged or failed. Hover a cell for its parameters and value.",
            metric.key(),
            metric.unit()
        ));
        let ranges = ControllerKind::ALL.map(|k| {
            if self.shared_scale {
                Some(shared)
            } else {
                finite_range(&values, Some(k))
            }
        });
        let heat = Heat {
            spec,
            metric,
            values: &values,
            ranges,
            names,
        };
        heat_maps_ui(ui, &heat, enabled);
    }

    /// The button that starts the sweep (a refusal goes to the progress line), and why a
    /// sweep too large is not offered.
    fn run_sweep_ui(&mut self, ui: &mut Ui, base: &Config, platform: &dyn Platform) {
        let runs = self.sweep.runs();
        let can = self.job.is_none() && runs <= MAX_GUI_RUNS;
        if ui
            .add_enabled(can, egui::Button::new(format!("Run sweep ({runs} runs)")))
            .clicked()
        {
            match self.sweep.validate(base) {
                Ok(()) => self.start(platform, Kind::Sweep(self.sweep.clone()), base, runs),
                Err(e) => self.message = Some(format!("Cannot run this sweep: {e}")),
            }
        }
        if runs > MAX_GUI_RUNS {
            ui.label(style::warn_text(
                ui,
                format!("at most {MAX_GUI_RUNS} runs here; use `auvlab sweep` for more"),
            ));
        }
    }
}

/// The smallest and largest finite value of controller `only` (of all with None), if there
/// is one.
fn finite_range(
    values: &[[Option<f64>; CONTROLLER_COUNT]],
    only: Option<ControllerKind>,
) -> Option<(f64, f64)> {
    let finite = values
        .iter()
        .flat_map(|v| match only {
            Some(k) => vec![v[k.index()]],
            None => v.to_vec(),
        })
        .flatten()
        .filter(|v| v.is_finite());
    let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    lo.is_finite().then_some((lo, hi))
}

/// A finished sweep's values of one metric, with the colour scale's ends.
struct Heat<'a> {
    spec: &'a SweepSpec,
    metric: SweepMetric,
    /// Each run's value per controller.
    values: &'a [[Option<f64>; CONTROLLER_COUNT]],
    /// Each controller's colour scale (low, high end); None where it has no finite value.
    ranges: [Option<(f64, f64)>; CONTROLLER_COUNT],
    /// Each controller's name (a script's own).
    names: &'a [String; CONTROLLER_COUNT],
}

/// One heat map per controller, side by side.
fn heat_maps_ui(ui: &mut Ui, heat: &Heat<'_>, enabled: &[bool; CONTROLLER_COUNT]) {
    // Below the controller's name and its colour bar (about 60 points); at least 150.
    let h = (ui.available_height() - 70.0).max(150.0);
    // The paper's three always have a column (saying when they were off); the classical
    // references only when they ran.
    let shown: Vec<ControllerKind> = ControllerKind::ALL
        .into_iter()
        .filter(|k| enabled[k.index()] || k.spec().from_paper)
        .collect();
    ui.columns(shown.len(), |cols| {
        for (col, &kind) in cols.iter_mut().zip(&shown) {
            col.horizontal(|ui| controller_label(ui, kind, &heat.names[kind.index()]));
            if !enabled[kind.index()] {
                col.label("switched off: not run");
            } else if let Some((lo, hi)) = heat.ranges[kind.index()] {
                colour_bar_ui(col, lo, hi);
                heat_map_ui(col, heat, kind, (lo, hi), h);
            } else {
                col.label("every run diverged or failed");
            }
        }
    });
}

/// A heat cell: its readout, colour and corners.
type Cell = (String, Color32, Vec<[f64; 2]>);

/// The cells of `kind`'s heat map.
fn heat_cells(heat: &Heat<'_>, kind: ControllerKind, (lo, hi): (f64, f64)) -> Vec<Cell> {
    let (spec, metric) = (heat.spec, heat.metric);
    heat.values
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let (ix, iy) = spec.cell(i);
            let (x, y) = (spec.x.value(ix), spec.y.value(iy));
            let ((x0, x1), (y0, y1)) = (cell_extent(&spec.x, ix), cell_extent(&spec.y, iy));
            let rect = vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]];
            match v[kind.index()] {
                Some(val) => (
                    format!(
                        "{} = {x:.3}, {} = {y:.3}: {} = {val:.3} {}",
                        spec.x.param.label(),
                        spec.y.param.label(),
                        metric.key(),
                        metric.unit()
                    ),
                    colour_map(if hi > lo { (val - lo) / (hi - lo) } else { 0.5 }),
                    rect,
                ),
                None => (
                    "diverged or failed".to_string(),
                    Color32::from_gray(90),
                    rect,
                ),
            }
        })
        .collect()
}

/// `kind`'s heat map on the colour scale `range`, `h` high, with the hovered cell's readout
/// at the pointer.
fn heat_map_ui(ui: &mut Ui, heat: &Heat<'_>, kind: ControllerKind, range: (f64, f64), h: f32) {
    use crate::app::panels::plots::{with_ticks, x_axis, y_axis};
    let cells = heat_cells(heat, kind, range);
    let (spec, name) = (heat.spec, heat.names[kind.index()].clone());
    let resp = with_ticks(Plot::new(format!("heat{}", kind.index())))
        .height(h)
        .custom_x_axes(vec![x_axis(&spec.x.param.label())])
        .custom_y_axes(vec![y_axis(&spec.y.param.label())])
        // The cell readout below replaces egui_plot's coordinates.
        .label_formatter(|_| None)
        .show(ui, move |p| {
            let at = p
                .response()
                .hovered()
                .then(|| p.pointer_coordinate())
                .flatten();
            let mut hovered = None;
            for (readout, c, rect) in cells {
                if let Some(at) = at {
                    let (x0, y0, x1, y1) = (rect[0][0], rect[0][1], rect[2][0], rect[2][1]);
                    if (x0..=x1).contains(&at.x) && (y0..=y1).contains(&at.y) {
                        hovered = Some(format!("{name} {readout}"));
                    }
                }
                p.polygon(
                    Polygon::new(readout, rect)
                        .fill_color(c)
                        .stroke(egui::Stroke::new(0.5, c)),
                );
            }
            hovered
        });
    if let Some(text) = resp.inner {
        resp.response.on_hover_text_at_pointer(text);
    }
}

/// What a sweep axis is: its config path and the parameter table's help.
fn axis_help_ui(ui: &mut Ui, p: SweepParam) {
    let spec = p.spec();
    ui.label(format!("{}: {}", spec.path, spec.help));
}

/// One sweep axis, named `name` ("x axis"): its parameter, range and steps, each widget
/// labelled for screen readers by the text before it.
fn axis_ui(ui: &mut Ui, name: &str, a: &mut Axis) {
    ui.horizontal(|ui| {
        let before = a.param;
        let title = ui.label(format!("{name}:"));
        egui::ComboBox::from_id_salt(name)
            .selected_text(a.param.label())
            .show_ui(ui, |ui| {
                for p in SweepParam::ALL {
                    // The symbol names the axis as in the paper; the table's help says what it is.
                    ui.selectable_value(&mut a.param, p, p.label())
                        .on_hover_ui(|ui| axis_help_ui(ui, p));
                }
            })
            .response
            .labelled_by(title.id)
            .on_hover_ui(|ui| axis_help_ui(ui, a.param));
        if a.param != before {
            (a.from, a.to) = a.param.default_range();
        }
        let from = ui.label("from");
        ui.add(egui::DragValue::new(&mut a.from).speed(0.01))
            .labelled_by(from.id);
        let to = ui.label("to");
        ui.add(egui::DragValue::new(&mut a.to).speed(0.01))
            .labelled_by(to.id);
        let steps = ui.label("steps");
        ui.add(egui::DragValue::new(&mut a.steps).range(1..=60))
            .labelled_by(steps.id);
    });
}

/// The extent (low, high) of cell `i` of axis `a` on the heat map: halfway to the values
/// beside it. From the values themselves, so that the rounded values of an integer axis give
/// cells that neither overlap nor leave gaps.
fn cell_extent(a: &Axis, i: usize) -> (f64, f64) {
    let v = a.value(i);
    let prev = (i > 0).then(|| a.value(i - 1));
    let next = (i + 1 < a.steps).then(|| a.value(i + 1));
    // The outer edge of an end cell mirrors its inner edge (half a unit if that is empty).
    let mirror = |inner: f64, away: f64| {
        if inner != v {
            2.0 * v - inner
        } else {
            v + away * 0.5
        }
    };
    let (lo, hi) = match (prev, next) {
        (Some(p), Some(n)) => ((p + v) / 2.0, (v + n) / 2.0),
        (Some(p), None) => {
            let lo = (p + v) / 2.0;
            (lo, mirror(lo, if p <= v { 1.0 } else { -1.0 }))
        }
        (None, Some(n)) => {
            let hi = (v + n) / 2.0;
            (mirror(hi, if n >= v { -1.0 } else { 1.0 }), hi)
        }
        (None, None) => (v - 0.5, v + 0.5),
    };
    (lo.min(hi), lo.max(hi))
}

/// Viridis-like colour for t in [0, 1].
fn colour_map(t: f64) -> Color32 {
    let stops = [
        (68, 1, 84),
        (59, 82, 139),
        (33, 145, 140),
        (94, 201, 98),
        (253, 231, 37),
    ];
    let t = t.clamp(0.0, 1.0) * (stops.len() - 1) as f64;
    let i = (t.floor() as usize).min(stops.len() - 2);
    let f = t - i as f64;
    let mix = |a: u8, b: u8| (a as f64 + (b as f64 - a as f64) * f).round() as u8;
    let (a, b) = (stops[i], stops[i + 1]);
    Color32::from_rgb(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Ticks of a colour bar from `lo` to `hi`: the multiples of the 1–2–5 step that gives
/// at most `max_ticks` (≥ 2) of them, and that step.
fn bar_ticks(lo: f64, hi: f64, max_ticks: usize) -> (Vec<f64>, f64) {
    if hi <= lo {
        return (vec![lo], 1.0);
    }
    let mut step = crate::app::panels::plots::ladder_step((hi - lo) / max_ticks as f64);
    loop {
        let first = (lo / step).ceil() as i64;
        let last = (hi / step).floor() as i64;
        if ((last - first + 1) as usize) <= max_ticks {
            return ((first..=last).map(|k| k as f64 * step).collect(), step);
        }
        step = crate::app::panels::plots::ladder_step(step * 1.01);
    }
}

/// A heat map's colour bar, as wide as the column: the colours from `lo` to `hi` with
/// ticks on the 1–2–5 rule under them.
fn colour_bar_ui(ui: &mut Ui, lo: f64, hi: f64) {
    let width = (ui.available_width() - 20.0).max(60.0);
    let (rect, _) = ui.allocate_exact_size(egui::vec2(width + 20.0, 30.0), egui::Sense::hover());
    let bar = egui::Rect::from_min_size(rect.min + egui::vec2(10.0, 0.0), egui::vec2(width, 12.0));
    let steps = 48;
    for i in 0..steps {
        let w = bar.width() / steps as f32;
        let r = egui::Rect::from_min_size(
            bar.min + egui::vec2(w * i as f32, 0.0),
            egui::vec2(w + 0.5, bar.height()),
        );
        ui.painter()
            .rect_filled(r, 0.0, colour_map((i as f64 + 0.5) / steps as f64));
    }
    let text = ui.visuals().text_color();
    // A tick label is about 40 points wide.
    let (ticks, step) = bar_ticks(lo, hi, ((width / 40.0) as usize).clamp(2, 6));
    let decimals = (-step.log10().floor()).clamp(0.0, 12.0) as usize;
    for v in ticks {
        let f = if hi > lo { (v - lo) / (hi - lo) } else { 0.5 };
        let x = bar.left() + bar.width() * f as f32;
        ui.painter().line_segment(
            [
                egui::pos2(x, bar.bottom()),
                egui::pos2(x, bar.bottom() + 3.0),
            ],
            egui::Stroke::new(1.0, text),
        );
        ui.painter().text(
            egui::pos2(x, bar.bottom() + 4.0),
            egui::Align2::CENTER_TOP,
            format!("{v:.decimals$}"),
            egui::FontId::proportional(11.0),
            text,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integer_axis_cells_tile_without_overlap() {
        let a = Axis {
            param: SweepParam::HorizonNu,
            from: 1.0,
            to: 5.0,
            steps: 7,
        };
        let cells: Vec<(f64, f64)> = (0..a.steps).map(|i| cell_extent(&a, i)).collect();
        for (i, (lo, hi)) in cells.iter().enumerate() {
            let v = a.value(i);
            assert!(
                *lo <= v && v <= *hi && lo < hi,
                "cell {i}: {lo}..{hi} for {v}"
            );
        }
        for w in cells.windows(2) {
            assert_eq!(w[0].1, w[1].0, "{cells:?}");
        }
        // An evenly spaced real axis keeps its cells of one step.
        let b = Axis {
            param: SweepParam::Lambda,
            from: 0.5,
            to: 2.5,
            steps: 5,
        };
        assert_eq!(cell_extent(&b, 0), (0.25, 0.75));
        assert_eq!(cell_extent(&b, 4), (2.25, 2.75));
        let one = Axis { steps: 1, ..b };
        assert_eq!(cell_extent(&one, 0), (0.0, 1.0));
    }

    #[test]
    fn colour_bar_ticks_are_round_steps_within_the_scale() {
        let (ticks, step) = bar_ticks(0.137, 0.912, 5);
        assert_eq!(step, 0.2);
        assert_eq!(ticks.len(), 4, "{ticks:?}");
        assert!(ticks.iter().all(|t| (0.137..=0.912).contains(t)));
        let (ticks, _) = bar_ticks(3.0, 3.0, 5);
        assert_eq!(ticks, vec![3.0]);
    }

    #[test]
    fn per_panel_ranges_are_each_controllers_own() {
        let row = |a: f64, b: f64| {
            let mut r = [None; CONTROLLER_COUNT];
            (r[0], r[1]) = (Some(a), Some(b));
            r
        };
        let values = vec![row(1.0, 10.0), row(2.0, 30.0)];
        let k = ControllerKind::ALL;
        assert_eq!(finite_range(&values, Some(k[0])), Some((1.0, 2.0)));
        assert_eq!(finite_range(&values, Some(k[1])), Some((10.0, 30.0)));
        assert_eq!(finite_range(&values, None), Some((1.0, 30.0)));
    }
}
