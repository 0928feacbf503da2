//! The metrics table: eq 35's MAD and STD of x, y and yaw per controller (three decimals, as
//! Tables 3–4), RMSE, maxima, cross-track error, control effort, actuator limits, input
//! reversals and the PJM estimate's error; for an unchanged paper scenario the paper's values
//! are shown beside ours.
//!
//! The controller column (name and a one-line description) stays fixed while the other
//! columns scroll sideways under a visible scroll bar; a column picker hides columns (the
//! choice is kept in the persisted state); the best value of each column that has a "best"
//! is underlined in bold, and its head's hover text says what best means there. The
//! presentation mode's metrics strip ([`metrics_strip_ui`]) shows only a lesson's columns.

use egui::{RichText, Ui};

use crate::app::runner::RunView;
use crate::app::style;
use crate::core::config::{Config, ControllerKind};
use crate::core::sim::{LaneResult, RunResult};
use crate::core::trajectory::Preset;
use crate::report::paper_row;

/// Pinned runs with their pin number (0-based).
type Pins = [(usize, std::sync::Arc<RunResult>)];

/// Height of a controller's row (points; its name and the line under it) and of the other
/// rows: the fixed controller column and the scrolled columns are two grids, and a strut of
/// this height in each row's first cell keeps their rows aligned.
const LANE_ROW_HEIGHT: f32 = 36.0;
/// Height of a Δ or paper row (points).
const ROW_HEIGHT: f32 = 20.0;

/// An invisible strut of height `h` (points) that sets its grid row's height.
fn strut(ui: &mut Ui, h: f32) {
    ui.allocate_exact_size(egui::vec2(0.0, h), egui::Sense::hover());
}

/// Which value of a column is the best.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Best {
    /// An error: the lowest is best.
    LowestError,
    /// Thruster work: the lowest is marked, as the least busy actuators; it is only good
    /// where the tracking error is low too.
    LowestEffort,
    /// No best: a spread of the output itself, or a status.
    Unmarked,
}

/// One column: its key (as a lesson's `metrics` names it, [`crate::lessons::METRIC_COLUMNS`]),
/// head, hover text, what is best, and its values for a controller (several for an x / y
/// cell; `None` where the run has none).
struct Column {
    key: &'static str,
    head: &'static str,
    hover: &'static str,
    best: Best,
    decimals: usize,
    values: fn(&crate::core::metrics::Metrics) -> Vec<Option<f64>>,
}

/// Every column but the status, MAD first (the tracking error), then STD (the spread of the
/// output itself, which is about the same for every controller that follows the path).
const COLUMNS: [Column; 13] = [
    Column {
        key: "mad_x",
        head: "MAD_x m",
        hover: "Eq 35: mean absolute tracking error in x over the whole run. Best: the lowest.",
        best: Best::LowestError,
        decimals: 3,
        values: |m| vec![Some(m.x.mad)],
    },
    Column {
        key: "mad_y",
        head: "MAD_y m",
        hover: "Eq 35: mean absolute tracking error in y. Best: the lowest.",
        best: Best::LowestError,
        decimals: 3,
        values: |m| vec![Some(m.y.mad)],
    },
    Column {
        key: "mad_yaw_deg",
        head: "MAD_ψ °",
        hover: "Eq 35: mean absolute heading error. Best: the lowest.",
        best: Best::LowestError,
        decimals: 3,
        values: |m| vec![Some(m.yaw.mad)],
    },
    Column {
        key: "std_x",
        head: "STD_x m",
        hover: "Eq 35: standard deviation of the output x itself (the paper's STD), about the same for every controller that follows the path: not a score, so no best is marked.",
        best: Best::Unmarked,
        decimals: 3,
        values: |m| vec![Some(m.x.std)],
    },
    Column {
        key: "std_y",
        head: "STD_y m",
        hover: "Eq 35: standard deviation of the output y itself: not a score, no best marked.",
        best: Best::Unmarked,
        decimals: 3,
        values: |m| vec![Some(m.y.std)],
    },
    Column {
        key: "std_yaw_deg",
        head: "STD_ψ °",
        hover: "Eq 35: spread of the heading itself: not a score, no best marked.",
        best: Best::Unmarked,
        decimals: 3,
        values: |m| vec![Some(m.yaw.std)],
    },
    Column {
        key: "rmse",
        head: "RMSE x / y m",
        hover: "Root mean square tracking error in x and y (weighs the worst samples more than MAD). Best: the lowest, per axis.",
        best: Best::LowestError,
        decimals: 3,
        values: |m| vec![Some(m.x.rmse), Some(m.y.rmse)],
    },
    Column {
        key: "max_abs",
        head: "max |e| x / y m",
        hover: "The largest tracking error in x and y. Best: the lowest, per axis.",
        best: Best::LowestError,
        decimals: 3,
        values: |m| vec![Some(m.x.max_abs), Some(m.y.max_abs)],
    },
    Column {
        key: "cross_track",
        head: "cross-track mean / max m",
        hover: "Distance to the reference path, mean and maximum. Best: the lowest.",
        best: Best::LowestError,
        decimals: 3,
        values: |m| vec![Some(m.cross_track_mean), Some(m.cross_track_max)],
    },
    Column {
        key: "control_effort",
        head: "effort Σ‖Δτ̄‖",
        hover: "Σ‖Δτ̄‖ of the normalised input (no unit): how busy the thrusters are. Marked: the lowest, the least busy thrusters; that is only good where the MAD columns are low too.",
        best: Best::LowestEffort,
        decimals: 1,
        values: |m| vec![Some(m.control_effort)],
    },
    Column {
        key: "saturated_fraction",
        head: "at limit F_u / F_v / M_r %",
        hover: "Share of the samples with each command at its actuator limit. Marked: the lowest per input (headroom left); read it beside the MAD columns.",
        best: Best::LowestEffort,
        decimals: 0,
        values: |m| m.saturated_fraction.iter().map(|v| Some(100.0 * v)).collect(),
    },
    Column {
        key: "input_reversals_per_min",
        head: "reversals /min",
        hover: "How often each command (F_u / F_v / M_r) swings across ±5 % of its limit, per minute: tens mean a limit cycle, a few are braking and turning. Marked: the lowest per input.",
        best: Best::LowestEffort,
        decimals: 0,
        values: |m| m.input_reversals_per_min.iter().map(|v| Some(*v)).collect(),
    },
    Column {
        key: "pjm_rel_error",
        head: "Φ̂ error %",
        hover: "Median ‖Φ̂ − Φ‖_F / ‖Φ‖_F against the plant's true one-sample Jacobian after 30 s (needs the true Jacobian, PJM tab). Best: the lowest.",
        best: Best::LowestError,
        decimals: 0,
        values: |m| vec![m.pjm_rel_error.map(|e| 100.0 * e)],
    },
];

/// The status column's key (the divergence, or "ok").
const STATUS: &str = "status";

/// What a controller is, in plain words (the line under its name).
pub fn controller_subtitle(kind: ControllerKind) -> &'static str {
    match kind {
        ControllerKind::Fmfapc => "predicts, on the observer's estimate",
        ControllerKind::Mfapc => "predicts, on the delayed state",
        ControllerKind::Mfac => "one step, on the delayed state",
        ControllerKind::Pi => "classical PI, no delay model",
        ControllerKind::SmithPi => "PI with a Smith delay predictor",
        _ => "your own script",
    }
}

/// The name a lane is shown by: the controller's, or a script's own name.
fn lane_name(cfg: &Config, kind: ControllerKind) -> String {
    cfg.controllers.name_of(kind).to_string()
}

/// Draws the table for `view`; `paper` is the preset whose Table 3/4 values to show;
/// `cursor` is the playback time (s) the plots show up to; `hidden` the keys of the columns
/// switched off (the picker edits it; returns true when it did).
///
/// With pinned runs (`pins`), each controller gets one row per pin with the change of the
/// live value against the pinned one, Δ and %.
pub fn metrics_ui(
    ui: &mut Ui,
    view: &RunView,
    paper: Option<Preset>,
    cursor: f64,
    pins: &Pins,
    hidden: &mut Vec<String>,
) -> bool {
    let mut changed = false;
    ui.horizontal(|ui| {
        changed = column_picker_ui(ui, hidden);
        span_ui(ui, view, cursor);
    });
    let columns: Vec<&Column> = COLUMNS
        .iter()
        .filter(|c| !hidden.iter().any(|h| h == c.key))
        .collect();
    let status = !hidden.iter().any(|h| h == STATUS);
    let rows = table_rows(&view.result, paper, pins);
    // The two parts scroll together: the values' area scrolls both ways, with its bars
    // always drawn, and the controller column follows its vertical offset (a frame late).
    let offset_id = egui::Id::unique("metrics_offset_y");
    let offset: f32 = ui.ctx().data(|d| d.get_temp(offset_id)).unwrap_or(0.0);
    ui.horizontal_top(|ui| {
        ui.spacing_mut().scroll = egui::style::ScrollStyle::solid();
        let bar = ui.spacing().scroll.allocated_width();
        let height = ui.available_height();
        egui::ScrollArea::vertical()
            .id_salt("metrics_fixed_scroll")
            .max_height((height - bar).max(0.0))
            .vertical_scroll_offset(offset)
            .scroll_source(egui::scroll_area::ScrollSource::NONE)
            .scroll_bar_visibility(egui::scroll_area::ScrollBarVisibility::AlwaysHidden)
            .show(ui, |ui| fixed_column_ui(ui, &view.result.config, &rows));
        let out = egui::ScrollArea::both()
            .id_salt("metrics_scroll")
            .max_height(height)
            .auto_shrink([false, true])
            .scroll_bar_visibility(egui::scroll_area::ScrollBarVisibility::AlwaysVisible)
            .show(ui, |ui| {
                values_ui(ui, &view.result, &rows, &columns, status)
            });
        ui.ctx()
            .data_mut(|d| d.insert_temp(offset_id, out.state.clamped_offset().y));
    });
    changed
}

/// The compact strip of the presentation mode: one line per controller with the columns
/// `keys` (a lesson's `metrics`), best values marked as in the table.
pub fn metrics_strip_ui(ui: &mut Ui, result: &RunResult, keys: &[&str]) {
    let columns: Vec<&Column> = keys
        .iter()
        .filter_map(|k| COLUMNS.iter().find(|c| c.key == *k))
        .collect();
    let status = keys.contains(&STATUS);
    // A solid bar, drawn when the strip is wider than the view.
    ui.spacing_mut().scroll = egui::style::ScrollStyle::solid();
    egui::ScrollArea::horizontal()
        .id_salt("metrics_strip")
        .show(ui, |ui| {
            egui::Grid::new("metrics_strip_grid")
                .striped(true)
                .spacing([18.0, 2.0])
                .show(ui, |ui| {
                    ui.strong("controller");
                    for c in &columns {
                        ui.strong(c.head).on_hover_text(c.hover);
                    }
                    if status {
                        ui.strong("status");
                    }
                    ui.end_row();
                    for lane in &result.lanes {
                        ui.horizontal(|ui| {
                            swatch(ui, lane.controller);
                            ui.label(lane_name(&result.config, lane.controller));
                        });
                        for c in &columns {
                            value_cell_ui(ui, c, lane, &best_of(c, result));
                        }
                        if status {
                            status_ui(ui, lane);
                        }
                        ui.end_row();
                    }
                });
        });
}

/// A row of the table: a controller, its change against a pin, or the paper's values.
enum Row<'a> {
    /// The live run of a controller.
    Lane(&'a LaneResult),
    /// The live lane against pin number `.0` (0-based), whose lane is `.2`.
    Pin(usize, &'a LaneResult, &'a LaneResult),
    /// The paper's Table 3 or 4 row (in the order of [`crate::report::METRIC_KEYS`]).
    Paper(u8, [f64; 6]),
}

/// The rows, controller by controller: its run, its Δ rows, the paper's values.
fn table_rows<'a>(result: &'a RunResult, paper: Option<Preset>, pins: &'a Pins) -> Vec<Row<'a>> {
    let mut rows = Vec::new();
    for lane in &result.lanes {
        rows.push(Row::Lane(lane));
        for (i, pinned) in pins {
            if let Some(old) = pinned.lane(lane.controller) {
                rows.push(Row::Pin(*i, lane, old));
            }
        }
        if let Some(p) = paper {
            if let Some(values) = paper_row(p, lane.controller) {
                rows.push(Row::Paper(if p == Preset::Comb { 3 } else { 4 }, values));
            }
        }
    }
    rows
}

/// The controller column, which does not scroll.
fn fixed_column_ui(ui: &mut Ui, cfg: &Config, rows: &[Row<'_>]) {
    egui::Grid::new("metrics_fixed")
        .striped(true)
        .spacing([14.0, 3.0])
        .show(ui, |ui| {
            ui.horizontal(|ui| {
                strut(ui, ROW_HEIGHT);
                ui.strong("controller");
            });
            ui.end_row();
            for row in rows {
                ui.horizontal(|ui| {
                    match row {
                        Row::Lane(lane) => {
                            strut(ui, LANE_ROW_HEIGHT);
                            ui.vertical(|ui| {
                                ui.spacing_mut().item_spacing.y = 0.0;
                                ui.horizontal(|ui| {
                                    swatch(ui, lane.controller);
                                    ui.add(egui::Label::new(RichText::new(lane_name(cfg, lane.controller)).strong()).extend());
                                });
                                ui.add(egui::Label::new(RichText::new(controller_subtitle(lane.controller)).small().weak()).extend());
                            });
                        }
                        Row::Pin(i, ..) => {
                            strut(ui, ROW_HEIGHT);
                            ui.label(RichText::new(format!("  Δ vs pin {}", i + 1)).weak())
                                .on_hover_text("Live value minus the pinned run's, and the change in per cent of the pinned value.");
                        }
                        Row::Paper(table, _) => {
                            strut(ui, ROW_HEIGHT);
                            ui.label(RichText::new(format!("  paper (Table {table})")).weak())
                                .on_hover_text("The paper's values for this scenario (Table 3 or 4). Its STD_ψ uses its own heading convention; ours is the spread of the continuous heading. See the README for where and why our numbers differ.");
                        }
                    }
                });
                ui.end_row();
            }
        });
}

/// The scrolled columns' heads and values.
fn values_ui(ui: &mut Ui, result: &RunResult, rows: &[Row<'_>], columns: &[&Column], status: bool) {
    let best: Vec<Vec<Option<f64>>> = columns.iter().map(|c| best_of(c, result)).collect();
    egui::Grid::new("metrics")
        .striped(true)
        .spacing([14.0, 3.0])
        .show(ui, |ui| {
            ui.horizontal(|ui| strut(ui, ROW_HEIGHT));
            for c in columns {
                ui.strong(c.head).on_hover_text(c.hover);
            }
            if status {
                ui.strong("status")
                    .on_hover_text("ok, or when and why the controller diverged.");
            }
            ui.end_row();
            for row in rows {
                let height = match row {
                    Row::Lane(_) => LANE_ROW_HEIGHT,
                    _ => ROW_HEIGHT,
                };
                // A strut cell of no width sets the row's height.
                ui.horizontal(|ui| strut(ui, height));
                match row {
                    Row::Lane(lane) => {
                        for (c, b) in columns.iter().zip(&best) {
                            value_cell_ui(ui, c, lane, b);
                        }
                        if status {
                            status_ui(ui, lane);
                        }
                    }
                    Row::Pin(_, now, then) => {
                        for c in columns {
                            ui.label(RichText::new(delta_text(c, now, then)).monospace().weak());
                        }
                    }
                    Row::Paper(_, values) => {
                        for c in columns {
                            let v = crate::report::METRIC_KEYS
                                .iter()
                                .position(|k| *k == c.key)
                                .map(|i| values[i]);
                            ui.label(
                                RichText::new(v.map_or(String::new(), |v| format!("{v:.3}")))
                                    .weak()
                                    .monospace(),
                            );
                        }
                    }
                }
                ui.end_row();
            }
        });
}

/// The best value of each part of column `c` among the controllers that did not diverge
/// (`None` for a column without a best, or a part no controller has).
fn best_of(c: &Column, result: &RunResult) -> Vec<Option<f64>> {
    let lanes: Vec<Vec<Option<f64>>> = result
        .lanes
        .iter()
        .filter(|l| l.diverged.is_none())
        .map(|l| (c.values)(&l.metrics))
        .collect();
    let parts = lanes.first().map_or(0, Vec::len);
    (0..parts)
        .map(|i| {
            if c.best == Best::Unmarked || lanes.len() < 2 {
                return None;
            }
            lanes
                .iter()
                .filter_map(|v| v.get(i).copied().flatten())
                .filter(|v| v.is_finite())
                .reduce(f64::min)
        })
        .collect()
}

/// One value cell: its parts separated by " / ", the best ones bold and underlined.
fn value_cell_ui(ui: &mut Ui, c: &Column, lane: &LaneResult, best: &[Option<f64>]) {
    let values = (c.values)(&lane.metrics);
    let rounded = |v: f64| format!("{v:.*}", c.decimals);
    ui.horizontal(|ui| {
        ui.spacing_mut().item_spacing.x = 0.0;
        for (i, v) in values.iter().enumerate() {
            if i > 0 {
                ui.monospace(" / ");
            }
            let Some(v) = v else {
                ui.monospace("–");
                continue;
            };
            let text = rounded(*v);
            // Best by the value shown: a tie at the shown decimals is marked on both.
            let is_best = lane.diverged.is_none()
                && best.get(i).copied().flatten().is_some_and(|b| rounded(b) == text);
            if is_best {
                let what = match c.best {
                    Best::LowestEffort => "The lowest of the controllers that did not diverge (the least busy thrusters; only good where the tracking error is low too).",
                    _ => "The lowest of the controllers that did not diverge: the best.",
                };
                ui.label(RichText::new(text).monospace().strong().underline())
                    .on_hover_text(what);
            } else {
                ui.monospace(text);
            }
        }
    });
}

/// The status cell: "ok", or the divergence in the error colour.
fn status_ui(ui: &mut Ui, lane: &LaneResult) {
    match &lane.diverged {
        Some(d) => ui.label(style::error_text(ui, d.to_string())),
        None => ui.label("ok"),
    };
}

/// The change of column `c` from the pinned lane `then` to the live `now`: Δ and, for a
/// single value, its per cent of the pinned value.
fn delta_text(c: &Column, now: &LaneResult, then: &LaneResult) -> String {
    let (a, b) = ((c.values)(&now.metrics), (c.values)(&then.metrics));
    let parts: Vec<String> = a
        .iter()
        .zip(&b)
        .map(|(now, then)| match (now, then) {
            (Some(now), Some(then)) => {
                let d = now - then;
                let decimals = c.decimals.max(1);
                if a.len() == 1 && then.abs() > 1e-12 {
                    format!("{d:+.decimals$} ({:+.0} %)", 100.0 * d / then)
                } else {
                    format!("{d:+.decimals$}")
                }
            }
            _ => "–".into(),
        })
        .collect();
    parts.join(" / ")
}

/// The column picker: a menu of checkboxes; true when a column was switched.
fn column_picker_ui(ui: &mut Ui, hidden: &mut Vec<String>) -> bool {
    let mut changed = false;
    ui.menu_button("Columns", |ui| {
        let heads = COLUMNS
            .iter()
            .map(|c| (c.key, c.head))
            .chain([(STATUS, "status")]);
        for (key, head) in heads {
            let mut on = !hidden.iter().any(|h| h == key);
            if ui.checkbox(&mut on, head).changed() {
                changed = true;
                if on {
                    hidden.retain(|h| h != key);
                } else {
                    hidden.push(key.to_string());
                }
            }
        }
    })
    .response
    .on_hover_text("Choose the table's columns (kept across reloads).");
    changed
}

/// A controller's colour swatch.
fn swatch(ui: &mut Ui, kind: ControllerKind) {
    let (rect, _) = ui.allocate_exact_size(egui::vec2(12.0, 12.0), egui::Sense::hover());
    ui.painter()
        .rect_filled(rect, 2.0, style::controller_colour(kind));
}

/// The span the metrics cover, and how it relates to the playback time `cursor`.
fn span_ui(ui: &mut Ui, view: &RunView, cursor: f64) {
    let end = view
        .result
        .lanes
        .iter()
        .map(|l| l.series.t.last().copied().unwrap_or(0.0))
        .fold(0.0, f64::max);
    let span = if cursor + 1e-9 < end {
        format!(
            "Metrics over the whole run, 0–{end:.0} s (the plots show up to t = {cursor:.1} s)."
        )
    } else {
        format!("Metrics over the whole run, 0–{end:.0} s.")
    };
    ui.label(RichText::new(span).weak());
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_column_is_one_a_lesson_can_name_and_mad_comes_before_std() {
        let keys: Vec<&str> = COLUMNS.iter().map(|c| c.key).chain([STATUS]).collect();
        assert_eq!(keys, crate::lessons::METRIC_COLUMNS.to_vec());
        let first_std = keys.iter().position(|k| k.starts_with("std")).unwrap();
        assert!(
            keys[..first_std]
                .iter()
                .filter(|k| k.starts_with("mad"))
                .count()
                == 3
        );
    }
}
