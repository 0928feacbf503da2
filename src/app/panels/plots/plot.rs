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
    plot_ui(ui, id, y_label, curves, cursor, height);
}

/// One swatch per distinct curve name, in the order the curves come (the table order for
/// controllers); a dashed swatch for a dashed curve.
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
            let (rect, _) = ui.allocate_exact_size(egui::vec2(18.0, 10.0), egui::Sense::hover());
            let y = rect.center().y;
            let stroke = egui::Stroke::new(2.0, c.colour);
            if c.dashed {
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
            ui.small(&c.name);
            ui.add_space(6.0);
        }
        if pinned {
            ui.small("faded, dashed: pinned runs");
        }
    });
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

/// Grid steps on the 1–2–5 ladder (…, 0.01, 0.02, 0.05, 0.1, …), so that a small range gets
/// intermediate labels; egui_plot's default ladder is powers of ten only, which leaves a
/// 90 px plot of 0–0.1 with two labels.
pub fn nice_grid_spacer<'a>() -> Box<dyn Fn(egui_plot::GridInput) -> Vec<egui_plot::GridMark> + 'a>
{
    egui_plot::uniform_grid_spacer(|input| {
        let base = input.base_step_size.abs().max(1e-300);
        let mut exp = base.log10().floor() as i32;
        let ladder = [1.0, 2.0, 5.0];
        let mut steps = Vec::with_capacity(3);
        let mut k = 0;
        while steps.len() < 3 {
            let step = ladder[k] * 10f64.powi(exp);
            if step >= base {
                steps.push(step);
            }
            k += 1;
            if k == ladder.len() {
                k = 0;
                exp += 1;
            }
        }
        [steps[0], steps[1], steps[2]]
    })
}

/// One time plot of `curves` with the playback cursor at `cursor` (s) and a hover readout.
pub(super) fn plot_ui(
    ui: &mut Ui,
    id: &str,
    y_label: &str,
    curves: Vec<Curve>,
    cursor: f64,
    height: f32,
) {
    // Labels 30–40 px apart at full strength (egui_plot's default wants 60–80 px, which
    // leaves the narrow PJM plots with a lone "0"), and a y axis that reads off at least
    // three values on a 90 px plot.
    let (w, w_dashed) = (
        style::line_width(ui.ctx(), 1.2),
        style::line_width(ui.ctx(), 1.0),
    );
    let response = Plot::new(id)
        .height(height)
        .custom_x_axes(vec![AxisHints::new_x()
            .label("t (s)")
            .label_spacing(30.0..=40.0)])
        .custom_y_axes(vec![AxisHints::new_y()
            .label(y_label)
            .label_spacing(16.0..=26.0)
            .formatter(tick_label)])
        .y_grid_spacer(nice_grid_spacer())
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
}
