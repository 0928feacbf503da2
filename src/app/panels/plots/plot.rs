//! One time plot: curves decimated for drawing, the legend row, the hover readout, tick
//! labels on a 1–2–5 grid, the playback cursor.

use egui::{Color32, Ui};
use egui_plot::{AxisHints, Line, LineStyle, Plot, VLine};

use crate::app::style;
use crate::figures::{decimate_by, Keep};

/// Most points drawn per curve; longer series are reduced to the min and max of each bucket
/// (the decimator of the SVG figures, [`Keep::YRange`]), so peaks and resets stay visible.
pub const MAX_POINTS: usize = 2000;

/// Points (t, f(i)) for samples 0..=last, reduced to at most [`MAX_POINTS`]. A sample with
/// a non-finite or huge (≥ 1e150) coordinate breaks the curve ([`crate::figures::BREAK`]).
pub fn decimated(t: &[f64], last: usize, f: impl Fn(usize) -> f64) -> Vec<[f64; 2]> {
    let n = (last + 1).min(t.len());
    decimate_by(n, |i| [t[i], f(i)], MAX_POINTS, Keep::YRange)
}

/// One curve of a time plot.
pub struct Curve {
    /// Legend name.
    pub name: String,
    /// Colour.
    pub colour: Color32,
    /// (t, value) points.
    pub points: Vec<[f64; 2]>,
    /// Dashed (references).
    pub dashed: bool,
}

/// A time plot of `curves` with the playback cursor as a vertical line and its legend above
/// it (outside the data).
pub fn time_plot_ui(
    ui: &mut Ui,
    id: &str,
    y_label: &str,
    curves: Vec<Curve>,
    cursor: f64,
    height: f32,
) {
    legend_row_ui(ui, &curves);
    plot_ui(ui, id, y_label, curves, cursor, height, None);
}

/// [`time_plot_ui`] for an input whose actuator gives at most ±`limit`: the y axis always
/// spans the limits, drawn as dotted lines with a legend entry, so that an input reads
/// against what the thruster can give (a flat 0 on an axis of its own range says "unused",
/// not "too small to see").
#[allow(clippy::too_many_arguments)]
pub fn input_plot_ui(
    ui: &mut Ui,
    id: &str,
    y_label: &str,
    curves: Vec<Curve>,
    cursor: f64,
    height: f32,
    (limit, unit): (f64, &str),
) {
    let mut legend: Vec<Curve> = curves
        .iter()
        .map(|c| Curve {
            name: c.name.clone(),
            colour: c.colour,
            points: Vec::new(),
            dashed: c.dashed,
        })
        .collect();
    legend.push(Curve {
        name: format!("actuator limit ±{} {unit}", readout_short(limit)),
        colour: limit_colour(ui),
        points: Vec::new(),
        dashed: true,
    });
    legend_row_ui(ui, &legend);
    plot_ui(ui, id, y_label, curves, cursor, height, Some(limit));
}

/// A limit for a legend: as few digits as it needs (3.9, 20, 14).
fn readout_short(v: f64) -> String {
    let text = format!("{v:.3}");
    text.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// The colour of the actuator-limit lines: the theme's faint text colour.
fn limit_colour(ui: &Ui) -> Color32 {
    ui.visuals().weak_text_color()
}

/// One swatch per distinct curve name, in the order the curves come (the table order for
/// controllers); a dashed swatch for a dashed curve; one entry for all pinned curves.
pub fn legend_row_ui(ui: &mut Ui, curves: &[Curve]) {
    ui.horizontal_wrapped(|ui| {
        ui.spacing_mut().item_spacing.x = 4.0;
        let mut seen: Vec<&str> = Vec::new();
        let mut pinned = false;
        for c in curves {
            if c.name.starts_with(PIN_PREFIX) {
                pinned = true;
                continue;
            }
            if seen.contains(&c.name.as_str()) {
                continue;
            }
            seen.push(&c.name);
            // The row wraps between entries, never inside one (nor between swatch and name).
            let font = egui::TextStyle::Small.resolve(ui.style());
            let text_width = ui
                .painter()
                .layout_no_wrap(c.name.clone(), font, Color32::WHITE)
                .size()
                .x;
            if ui.available_size_before_wrap().x < 18.0 + 2.0 * 4.0 + text_width {
                ui.end_row();
            }
            swatch_ui(ui, c.colour, c.dashed);
            ui.add(egui::Label::new(egui::RichText::new(&c.name).small()).extend());
            ui.add_space(6.0);
        }
        if pinned {
            ui.small("faded, dashed: pinned runs");
        }
    });
}

/// A legend swatch: a short line in `colour`, dashed or solid.
fn swatch_ui(ui: &mut Ui, colour: Color32, dashed: bool) {
    let (rect, _) = ui.allocate_exact_size(egui::vec2(18.0, 10.0), egui::Sense::hover());
    let y = rect.center().y;
    let stroke = egui::Stroke::new(2.0, colour);
    if dashed {
        for k in 0..3 {
            let x0 = rect.left() + 7.0 * k as f32;
            ui.painter()
                .line_segment([egui::pos2(x0, y), egui::pos2(x0 + 4.0, y)], stroke);
        }
    } else {
        ui.painter().line_segment(
            [egui::pos2(rect.left(), y), egui::pos2(rect.right(), y)],
            stroke,
        );
    }
}

/// The value of a curve at time `t`: its point nearest in t, if `t` lies within the span of
/// one of its unbroken runs (a decimated curve is sorted in t between its breaks).
fn value_at(points: &[[f64; 2]], t: f64) -> Option<f64> {
    points
        .split(|p| p[0].is_nan())
        .find_map(|run| value_in_run(run, t))
}

/// [`value_at`] for one unbroken run, sorted in t.
fn value_in_run(points: &[[f64; 2]], t: f64) -> Option<f64> {
    let (first, last) = (points.first()?, points.last()?);
    if t < first[0] || t > last[0] {
        return None;
    }
    let i = points.partition_point(|p| p[0] < t);
    let nearest = match (points.get(i.wrapping_sub(1)), points.get(i)) {
        (Some(a), Some(b)) if (t - a[0]).abs() <= (b[0] - t).abs() => a,
        (_, Some(b)) => b,
        (Some(a), None) => a,
        (None, None) => return None,
    };
    nearest[1].is_finite().then_some(nearest[1])
}

/// A number for a readout: four significant digits or so, never "NaN".
pub fn readout(v: f64) -> String {
    let a = v.abs();
    if a >= 1000.0 {
        format!("{v:.0}")
    } else if a >= 10.0 {
        format!("{v:.2}")
    } else {
        format!("{v:.4}")
    }
}

/// A tick label with as many decimals as its grid step needs (0.02 → "0.02", not "0.0").
pub fn tick_label(mark: egui_plot::GridMark, _range: &std::ops::RangeInclusive<f64>) -> String {
    let decimals = (-mark.step_size.abs().log10().floor()).clamp(0.0, 12.0) as usize;
    let text = format!("{:.*}", decimals, mark.value);
    // "-0.00" is 0.
    if text
        .trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        text.trim_start_matches('-').to_string()
    } else {
        text
    }
}

/// Least distance (points) between two labelled ticks on an x axis: room for "100.0".
pub const X_LABEL_SPACING: f32 = 34.0;
/// Least distance (points) between two labelled ticks on a y axis: a line of text and a
/// small gap (a 75-point F_u plot of ±4.2 N reads −2, 0, 2).
pub const Y_LABEL_SPACING: f32 = 16.0;
/// Least distance (points) between grid lines; egui_plot's `base_step_size` is this many
/// points in data units, which is how the spacer learns the plot's scale.
const GRID_SPACING: f32 = 8.0;

/// The smallest step of the 1–2–5 ladder (…, 0.01, 0.02, 0.05, 0.1, …) that is at least
/// `min_step` (> 0).
pub fn ladder_step(min_step: f64) -> f64 {
    let min_step = min_step.abs().max(1e-300);
    let mut decade = 10f64.powi(min_step.log10().floor() as i32);
    loop {
        for m in [1.0, 2.0, 5.0] {
            if m * decade >= min_step * (1.0 - 1e-9) {
                return m * decade;
            }
        }
        decade *= 10.0;
    }
}

/// Most labels an axis gets, however long.
const MAX_LABELS: f64 = 12.0;

/// The one tick rule of every plot: labels every L, where L is the smallest 1–2–5 step at
/// least `label_points` apart on screen (and giving at most `MAX_LABELS`, 12), and finer,
/// unlabelled grid lines at the largest 1–2–5 step that divides L and is too close for a
/// label. The steps divide one another, so the labelled ticks are evenly spaced
/// (egui_plot's default mixes the labels of two steps, 0.10, 0.08, 0.06, 0.05, 0.04), and
/// every label has the decimals of L. Use it with [`x_axis`]/[`y_axis`] and
/// [`with_ticks`], which set the label spacing and grid spacing it assumes.
pub fn nice_grid_spacer<'a>(
    label_points: f32,
) -> Box<dyn Fn(egui_plot::GridInput) -> Vec<egui_plot::GridMark> + 'a> {
    egui_plot::uniform_grid_spacer(move |input| {
        let per_point = input.base_step_size.abs() / GRID_SPACING as f64;
        // At most about MAX_LABELS labels on a long axis (a 1080-point paths plot at
        // 16 points had 33).
        let span = (input.bounds.1 - input.bounds.0).abs();
        let label = ladder_step((per_point * label_points as f64).max(span / MAX_LABELS));
        // The largest 1–2–5 step that divides L and is too close for a label (else it would
        // be labelled too, in its own decimals).
        let fine = [label / 2.0, label / 5.0, label / 10.0]
            .into_iter()
            .filter(|&f| (ladder_step(f) - f).abs() <= 1e-9 * f)
            .find(|&f| f / per_point < label_points as f64)
            .unwrap_or(label);
        [fine, label, label]
    })
}

/// An x axis titled `label` whose ticks follow [`nice_grid_spacer`] (labels from
/// [`tick_label`]).
pub fn x_axis(label: &str) -> AxisHints<'static> {
    AxisHints::new_x()
        .label(label.to_string())
        .label_spacing(X_LABEL_SPACING - 0.01..=X_LABEL_SPACING)
        .formatter(tick_label)
}

/// A y axis titled `label` whose ticks follow [`nice_grid_spacer`].
pub fn y_axis(label: &str) -> AxisHints<'static> {
    AxisHints::new_y()
        .label(label.to_string())
        .label_spacing(Y_LABEL_SPACING - 0.01..=Y_LABEL_SPACING)
        .formatter(tick_label)
}

/// `plot` with the one tick rule ([`nice_grid_spacer`]) on both axes.
pub fn with_ticks(plot: Plot<'_>) -> Plot<'_> {
    plot.grid_spacing(GRID_SPACING..=300.0)
        .x_grid_spacer(nice_grid_spacer(X_LABEL_SPACING))
        .y_grid_spacer(nice_grid_spacer(Y_LABEL_SPACING))
}

/// The colour of every truth line (the plant's true Jacobian, the observer's true state): a
/// neutral grey of the theme, never a controller's colour.
pub fn truth_colour(ui: &Ui) -> Color32 {
    if ui.visuals().dark_mode {
        Color32::from_gray(200)
    } else {
        Color32::from_gray(100)
    }
}

/// One time plot of `curves` with the playback cursor at `cursor` (s) and a hover readout.
pub(super) fn plot_ui(
    ui: &mut Ui,
    id: &str,
    y_label: &str,
    curves: Vec<Curve>,
    cursor: f64,
    height: f32,
    limit: Option<f64>,
) {
    let limit_colour = limit_colour(ui);
    // Labels 34 and 20 points apart (egui_plot's default wants 60–80, which leaves the
    // narrow PJM plots with a lone "0"): a 90-point plot reads off at least three values.
    let (w, w_dashed) = (
        style::line_width(ui.ctx(), 1.2),
        style::line_width(ui.ctx(), 1.0),
    );
    let mut plot = with_ticks(Plot::new(id)).height(height);
    if let Some(m) = limit {
        // 8 % beyond the limits, so that an input at its limit is not drawn on the frame.
        plot = plot.include_y(1.08 * m).include_y(-1.08 * m);
    }
    let response = plot
        .custom_x_axes(vec![x_axis("t (s)")])
        .custom_y_axes(vec![y_axis(y_label)])
        .link_axis(egui::Id::unique("time_axis"), [true, false])
        .link_cursor(egui::Id::unique("time_cursor"), [true, false])
        // Our readout below replaces the coordinates egui_plot would print.
        .label_formatter(|_| None)
        .show(ui, move |plot_ui| {
            let t = plot_ui
                .response()
                .hovered()
                .then(|| plot_ui.pointer_coordinate().map(|p| p.x))
                .flatten();
            let mut text = t.map(|t| format!("t = {t:.2} s"));
            for c in curves {
                if let (Some(t), Some(text)) = (t, text.as_mut()) {
                    if let Some(v) = value_at(&c.points, t) {
                        text.push_str(&format!("\n{}: {}", c.name, readout(v)));
                    }
                }
                let mut line = Line::new(c.name, c.points).color(c.colour).width(w);
                if c.dashed {
                    line = line.style(LineStyle::dashed_dense()).width(w_dashed);
                }
                plot_ui.line(line);
            }
            for m in limit.into_iter().flat_map(|m| [m, -m]) {
                plot_ui.hline(
                    egui_plot::HLine::new("actuator limit", m)
                        .color(limit_colour)
                        .style(LineStyle::dotted_dense())
                        .width(1.0),
                );
            }
            plot_ui.vline(
                VLine::new("", cursor)
                    .color(Color32::from_gray(140))
                    .width(0.8),
            );
            text
        });
    if let Some(text) = response.inner {
        response.response.on_hover_text_at_pointer(text);
    }
}

/// Names of pinned curves start with this; the legend row shows them as one entry.
pub(super) const PIN_PREFIX: &str = "pin ";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimation_keeps_peaks_and_bounds_the_size() {
        let t: Vec<f64> = (0..100_000).map(|i| i as f64).collect();
        let pts = decimated(&t, t.len() - 1, |i| {
            if i == 54_321 {
                9.0
            } else if i == 7 {
                -4.0
            } else {
                0.0
            }
        });
        assert!(pts.len() <= MAX_POINTS);
        assert!(pts.iter().any(|p| p[1] == 9.0) && pts.iter().any(|p| p[1] == -4.0));
        assert!(pts.windows(2).all(|w| w[0][0] <= w[1][0]));
        let short = decimated(&t, 9, |i| i as f64);
        assert_eq!(short.len(), 10);
    }

    #[test]
    fn the_ladder_is_one_two_five() {
        assert_eq!(ladder_step(0.013), 0.02);
        assert_eq!(ladder_step(0.02), 0.02);
        assert_eq!(ladder_step(0.021), 0.05);
        assert_eq!(ladder_step(0.06), 0.1);
        assert_eq!(ladder_step(3.0), 5.0);
        assert_eq!(ladder_step(700.0), 1000.0);
    }

    /// The labelled ticks (those at least the label spacing apart) of a y axis over
    /// `bounds`, `points` high.
    fn labelled(bounds: (f64, f64), points: f64) -> Vec<f64> {
        let per_point = (bounds.1 - bounds.0) / points;
        let marks = nice_grid_spacer(Y_LABEL_SPACING)(egui_plot::GridInput {
            bounds,
            base_step_size: per_point * GRID_SPACING as f64,
        });
        marks
            .iter()
            .filter(|m| m.step_size / per_point > (Y_LABEL_SPACING - 0.01) as f64)
            .map(|m| m.value)
            .collect()
    }

    #[test]
    fn labelled_ticks_are_evenly_spaced_on_a_one_two_five_step() {
        // The PJM axis: 0.035..0.105 on 90 points gave 0.04, 0.05, 0.06, 0.08, 0.10.
        for (bounds, points) in [
            ((0.035, 0.105), 90.0),
            ((-3.0, 41.0), 300.0),
            ((0.0, 1.0), 57.0),
        ] {
            let ticks = labelled(bounds, points);
            assert!(ticks.len() >= 2, "{bounds:?}: {ticks:?}");
            let step = ticks[1] - ticks[0];
            assert!(
                ticks
                    .windows(2)
                    .all(|w| ((w[1] - w[0]) - step).abs() < 1e-9 * step),
                "{bounds:?}: {ticks:?}"
            );
            assert!((ladder_step(step) - step).abs() < 1e-12, "{step}");
            let apart = step * points / (bounds.1 - bounds.0);
            assert!(apart >= Y_LABEL_SPACING as f64, "{apart} points apart");
        }
        // A long axis gets at most about 12 labels: 0–70 m on 1000 points reads every 10 m.
        assert_eq!(
            labelled((-3.0, 68.0), 1000.0),
            vec![0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0]
        );
        // The axis now reads 0.04, 0.06, 0.08, 0.10.
        assert_eq!(labelled((0.035, 0.105), 90.0).len(), 4);
    }
}
