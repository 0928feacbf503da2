//! The metrics table: eq 35's STD and MAD of x, y and yaw per controller (three decimals, as
//! Tables 3–4), RMSE, maxima, cross-track error and control effort; for an unchanged paper
//! scenario the paper's values are shown beside ours.

use egui::{RichText, Ui};

use crate::app::runner::RunView;
use crate::app::style;
use crate::core::sim::LaneResult;
use crate::core::trajectory::Preset;
use crate::report::{paper_row, table_values};

/// Draws the table for `view`; `paper` is the preset whose Table 3/4 values to show; `cursor`
/// is the playback time (s) the plots show up to.
///
/// With pinned runs (`pins`: pin number and run), each controller gets one row per pin with
/// the change of the live value against the pinned one, Δ and %.
pub fn metrics_ui(
    ui: &mut Ui,
    view: &RunView,
    paper: Option<Preset>,
    cursor: f64,
    pins: &[(usize, std::sync::Arc<crate::core::sim::RunResult>)],
) {
    span_ui(ui, view, cursor);
    egui::ScrollArea::horizontal()
        .id_salt("metrics_scroll")
        .show(ui, |ui| {
            egui::Grid::new("metrics")
                .striped(true)
                .num_columns(15)
                .spacing([14.0, 3.0])
                .show(ui, |ui| {
                    heads_ui(ui);
                    for lane in &view.result.lanes {
                        lane_row_ui(ui, lane);
                        pin_rows_ui(ui, lane, pins);
                        if let Some((p, row)) =
                            paper.and_then(|p| Some((p, paper_row(p, lane.controller)?)))
                        {
                            ui.label(
                                RichText::new(format!(
                                    "  paper (Table {})",
                                    if p == Preset::Comb { 3 } else { 4 }
                                ))
                                .weak(),
                            );
                            for v in row {
                                ui.label(RichText::new(format!("{v:.3}")).weak().monospace());
                            }
                            ui.end_row();
                        }
                    }
                });
        });
    if paper.is_some() {
        ui.label(RichText::new("The paper's STD_ψ uses its own heading convention; ours is the spread of the continuous heading. See the README for where and why our numbers differ.").weak());
    }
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

/// The table's heads, with what each means.
fn heads_ui(ui: &mut Ui) {
    let heads = [
        "STD_x m",
        "MAD_x m",
        "STD_y m",
        "MAD_y m",
        "STD_ψ °",
        "MAD_ψ °",
    ];
    ui.strong("controller");
    for h in heads {
        ui.strong(h).on_hover_text("Eq 35 over the whole run: STD is the spread of the output itself, MAD the mean absolute tracking error.");
    }
    ui.strong("RMSE x / y m");
    ui.strong("max |e| x / y m");
    ui.strong("cross-track mean / max m");
    ui.strong("effort Σ‖Δτ̄‖ (–)")
        .on_hover_text("Σ‖Δτ̄‖ of the normalised input: how busy the thrusters are.");
    ui.strong("at limit F_u / F_v / M_r %")
        .on_hover_text("Share of the samples with each command at its actuator limit.");
    ui.strong("reversals /min").on_hover_text("How often each command swings across ±5 % of its limit, per minute: tens mean a limit cycle, a few are braking and turning.");
    ui.strong("Φ̂ error").on_hover_text("Median ‖Φ̂ − Φ‖_F / ‖Φ‖_F against the plant's true one-sample Jacobian after 30 s (needs the true Jacobian, PJM tab).");
    ui.strong("status");
    ui.end_row();
}

/// One controller's row.
fn lane_row_ui(ui: &mut Ui, lane: &LaneResult) {
    let m = &lane.metrics;
    ui.horizontal(|ui| style::controller_label(ui, lane.controller));
    for v in table_values(m) {
        ui.monospace(format!("{v:.3}"));
    }
    ui.monospace(format!("{:.3} / {:.3}", m.x.rmse, m.y.rmse));
    ui.monospace(format!("{:.3} / {:.3}", m.x.max_abs, m.y.max_abs));
    ui.monospace(format!(
        "{:.3} / {:.3}",
        m.cross_track_mean, m.cross_track_max
    ));
    ui.monospace(format!("{:.1}", m.control_effort));
    let sat = m.saturated_fraction.map(|v| 100.0 * v);
    let sat_text = ui.monospace(format!("{:.0} / {:.0} / {:.0}", sat[0], sat[1], sat[2]));
    if sat.iter().any(|v| *v > 10.0) {
        sat_text.on_hover_text("More than 10 % of the samples at a limit: look at the Inputs tab.");
    }
    let rev = m.input_reversals_per_min;
    ui.monospace(format!("{:.0} / {:.0} / {:.0}", rev[0], rev[1], rev[2]));
    ui.monospace(
        m.pjm_rel_error
            .map_or("–".to_string(), |e| format!("{:.0} %", 100.0 * e)),
    );
    match &lane.diverged {
        Some(d) => ui.label(style::error_text(ui, d.to_string())),
        None => ui.label("ok"),
    };
    ui.end_row();
}

/// A row per pin with the controller's change against it, Δ and %.
fn pin_rows_ui(
    ui: &mut Ui,
    lane: &LaneResult,
    pins: &[(usize, std::sync::Arc<crate::core::sim::RunResult>)],
) {
    for (i, pinned) in pins {
        let Some(old) = pinned.lane(lane.controller) else {
            continue;
        };
        ui.label(RichText::new(format!("  Δ vs pin {}", i + 1)).weak())
            .on_hover_text("Live value minus the pinned run's, and the change in per cent of the pinned value.");
        for (now, then) in table_values(&lane.metrics)
            .iter()
            .zip(table_values(&old.metrics))
        {
            let d = now - then;
            let pct = if then.abs() > 1e-12 {
                format!(" ({:+.0} %)", 100.0 * d / then)
            } else {
                String::new()
            };
            ui.label(RichText::new(format!("{d:+.3}{pct}")).monospace().weak());
        }
        ui.end_row();
    }
}
