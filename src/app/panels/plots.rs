//! Time plots: outputs, inputs, errors, PJM traces and the disturbance estimate, drawn from
//! the latest run up to the playback cursor.

use egui::{Color32, Ui};
use egui_plot::{AxisHints, Line, LineStyle, Plot, VLine};

use crate::app::runner::RunView;
use crate::app::style;
use crate::core::config::ControllerKind;
use crate::core::sim::{LaneResult, RunResult};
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
    pub color: Color32,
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
            let stroke = egui::Stroke::new(2.0, c.color);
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

fn plot_ui(ui: &mut Ui, id: &str, y_label: &str, curves: Vec<Curve>, cursor: f64, height: f32) {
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
                let mut line = Line::new(c.name, c.points).color(c.color).width(w);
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

/// Pinned runs (pin number, run), drawn faded and dashed behind the live ones.
pub type Pins = [(usize, std::sync::Arc<RunResult>)];

/// One faded, dashed curve per controller of each pinned run: `value(series, i)` for the
/// samples up to time `cursor` (s); with `pjm`, only for controllers that estimate a PJM.
fn pinned_curves(
    pins: &Pins,
    cursor: f64,
    pjm: bool,
    value: impl Fn(&crate::core::sim::Series, usize) -> f64,
) -> Vec<Curve> {
    let mut out = Vec::new();
    for (i, r) in pins {
        for l in r.lanes.iter().filter(|l| !pjm || !l.series.phi.is_empty()) {
            let s = &l.series;
            let ts = r.config.simulation.sample_time;
            let last = ((cursor / ts).floor().max(0.0) as usize).min(s.len().saturating_sub(1));
            out.push(Curve {
                name: format!("{PIN_PREFIX}{} {}", i + 1, l.controller.name()),
                color: style::controller_color(l.controller).gamma_multiply(0.4),
                points: decimated(&s.t, last, |k| value(s, k)),
                dashed: true,
            });
        }
    }
    out
}

/// Names of pinned curves start with this; the legend row shows them as one entry.
const PIN_PREFIX: &str = "pin ";

fn lanes(view: &RunView) -> impl Iterator<Item = &LaneResult> {
    view.result.lanes.iter()
}

fn diverged_note(ui: &mut Ui, view: &RunView) {
    for l in lanes(view) {
        if let Some(d) = &l.diverged {
            ui.label(style::error_text(
                ui,
                format!("{}: {d} – its curves stop there.", l.controller),
            ));
        }
    }
}

/// Control outputs x, y, ψ against their references (paper Figures 1b–d, 3b–d).
pub fn outputs_ui(ui: &mut Ui, view: &RunView, cursor: f64, pins: &Pins) {
    diverged_note(ui, view);
    let last = view.index_at(cursor);
    // Each plot has its legend row (about 22 px) above it.
    let h = (ui.available_height() / 3.0 - 30.0).max(100.0);
    let refc = style::reference_color(ui);
    let labels = ["x (m)", "y (m)", "ψ (°)"];
    for (axis, label) in labels.iter().enumerate() {
        let mut curves = pinned_curves(pins, cursor, false, |s, i| scale(axis, s.eta[i][axis]));
        if let Some(first) = view.result.lanes.first() {
            let s = &first.series;
            curves.push(Curve {
                name: "reference".into(),
                color: refc,
                points: decimated(&s.t, last, |i| scale(axis, s.reference[i][axis])),
                dashed: true,
            });
        }
        for l in lanes(view) {
            let s = &l.series;
            curves.push(Curve {
                name: l.controller.name().into(),
                color: style::controller_color(l.controller),
                points: decimated(&s.t, last, |i| scale(axis, s.eta[i][axis])),
                dashed: false,
            });
        }
        time_plot_ui(ui, &format!("out{axis}"), label, curves, cursor, h);
    }
}

fn scale(axis: usize, v: f64) -> f64 {
    if axis == 2 {
        v.to_degrees()
    } else {
        v
    }
}

/// Control inputs F_u, F_v, M_r (paper Figures 1e–g, 3e–g).
pub fn inputs_ui(ui: &mut Ui, view: &RunView, cursor: f64, pins: &Pins) {
    diverged_note(ui, view);
    let last = view.index_at(cursor);
    // Each plot has its legend row (about 22 px) above it.
    let h = (ui.available_height() / 3.0 - 30.0).max(100.0);
    for (axis, label) in ["F_u (N)", "F_v (N)", "M_r (N·m)"].iter().enumerate() {
        let mut curves = pinned_curves(pins, cursor, false, |s, i| s.tau[i][axis]);
        curves.extend(lanes(view).map(|l| Curve {
            name: l.controller.name().into(),
            color: style::controller_color(l.controller),
            points: decimated(&l.series.t, last, |i| l.series.tau[i][axis]),
            dashed: false,
        }));
        time_plot_ui(ui, &format!("in{axis}"), label, curves, cursor, h);
    }
}

/// Tracking errors x_d − x, y_d − y, ψ_d − ψ (paper Figures 2b–d, 4b–d).
pub fn errors_ui(ui: &mut Ui, view: &RunView, cursor: f64, pins: &Pins) {
    diverged_note(ui, view);
    let last = view.index_at(cursor);
    // Each plot has its legend row (about 22 px) above it.
    let h = (ui.available_height() / 3.0 - 30.0).max(100.0);
    for (axis, label) in ["x_d − x (m)", "y_d − y (m)", "ψ_d − ψ (°)"]
        .iter()
        .enumerate()
    {
        let mut curves = pinned_curves(pins, cursor, false, |s, i| scale(axis, s.error[i][axis]));
        curves.extend(lanes(view).map(|l| Curve {
            name: l.controller.name().into(),
            color: style::controller_color(l.controller),
            points: decimated(&l.series.t, last, |i| scale(axis, l.series.error[i][axis])),
            dashed: false,
        }));
        time_plot_ui(ui, &format!("err{axis}"), label, curves, cursor, h);
    }
}

/// Velocities u, v, r against the guidance references x_d(k+1) the controllers track.
pub fn velocities_ui(ui: &mut Ui, view: &RunView, cursor: f64, pins: &Pins) {
    let last = view.index_at(cursor);
    // Each plot has its legend row (about 22 px) above it.
    let h = (ui.available_height() / 3.0 - 30.0).max(100.0);
    for (axis, label) in ["u (m/s)", "v (m/s)", "r (°/s)"].iter().enumerate() {
        let mut curves = pinned_curves(pins, cursor, false, |s, i| scale(axis, s.nu[i][axis]));
        for l in lanes(view) {
            let s = &l.series;
            let c = style::controller_color(l.controller);
            curves.push(Curve {
                name: l.controller.name().into(),
                color: c,
                points: decimated(&s.t, last, |i| scale(axis, s.nu[i][axis])),
                dashed: false,
            });
            curves.push(Curve {
                name: format!("{} reference", l.controller.name()),
                color: c.gamma_multiply(0.6),
                points: decimated(&s.t, last, |i| scale(axis, s.nu_ref[i][axis])),
                dashed: true,
            });
        }
        time_plot_ui(ui, &format!("vel{axis}"), label, curves, cursor, h);
    }
}

/// The 9 elements of Φ̂(k) per controller (paper Figures 2a, 4a), and f̂_d. Returns true
/// when the user switched the true-Jacobian comparison (which needs a new run).
pub fn pjm_ui(
    ui: &mut Ui,
    view: &RunView,
    cursor: f64,
    show_predicted: &mut bool,
    true_pjm: &mut bool,
    pins: &Pins,
) -> bool {
    let last = view.index_at(cursor);
    let mut rerun = false;
    // Sized to the view, scrolled when the window is too short for all ten plots.
    let avail = ui.available_height();
    egui::ScrollArea::vertical()
        .id_salt("pjm_scroll")
        .auto_shrink([false; 2])
        .show(ui, |ui| {
    ui.horizontal(|ui| {
        ui.checkbox(show_predicted, "AR prediction Φ̂(k+1) (eqs 18–20), dashed, paler");
        rerun = ui
            .checkbox(true_pjm, "true Jacobian ∂x̄(k+1)/∂ū(k) of the plant, dashed")
            .on_hover_text("Finite differences of the true plant over one sample, in the same normalised units: what the estimator (eq 17) tries to learn. MFAC and MFAPC see the state 1.2 s late, so for them the data hide this relation.")
            .changed();
    });
    ui.small("Normalised units (see the reset panel): the nominal one-sample Jacobian is Φ̂(1). Jumps back to Φ̂(1) are resets (§3.2).");
    for l in lanes(view) {
        if let (Some(e), Some(w)) = (l.metrics.pjm_rel_error, l.metrics.pjm_within_factor2) {
            ui.small(format!(
                "{}: after 30 s Φ̂ is off the true Jacobian by a median {:.0} % (‖Φ̂ − Φ‖_F / ‖Φ‖_F); φ̂_uu, φ̂_vv, φ̂_rr within 2× of the truth in {:.0} %, {:.0} %, {:.0} % of the samples.",
                l.controller,
                100.0 * e,
                100.0 * w[0],
                100.0 * w[1],
                100.0 * w[2]
            ));
        }
    }
    ui.horizontal(|ui| {
        for l in lanes(view).filter(|l| !l.series.phi.is_empty()) {
            style::controller_label(ui, l.controller);
        }
    });
    let h = ((avail - 220.0) / 3.0 - 10.0).max(90.0);
    ui.columns(3, |cols| {
        for (c, col) in cols.iter_mut().enumerate() {
            for r in 0..3 {
                let e = 3 * r + c;
                let mut curves = pinned_curves(pins, cursor, true, |s, i| s.phi[i][e]);
                // Controllers without a PJM estimate (the PI references) have nothing here.
                for l in lanes(view).filter(|l| !l.series.phi.is_empty()) {
                    let color = style::controller_color(l.controller);
                    curves.push(Curve {
                        name: l.controller.name().into(),
                        color,
                        points: decimated(&l.series.t, last, |i| l.series.phi[i][e]),
                        dashed: false,
                    });
                    if !l.series.phi_true.is_empty() {
                        // Full colour, dashed: the truth must stand out against the solid
                        // estimate, so that an estimate far from it is seen at a glance.
                        curves.push(Curve {
                            name: format!("{} true", l.controller.name()),
                            color,
                            points: decimated(
                                &l.series.t,
                                last.min(l.series.phi_true.len().saturating_sub(1)),
                                |i| l.series.phi_true[i][e],
                            ),
                            dashed: true,
                        });
                    }
                    if *show_predicted && l.controller != ControllerKind::Mfac {
                        curves.push(Curve {
                            name: format!("{} predicted", l.controller.name()),
                            color: color.gamma_multiply(0.6),
                            points: decimated(&l.series.t, last, |i| l.series.phi_pred[i][e]),
                            dashed: true,
                        });
                    }
                }
                plot_ui(
                    col,
                    &format!("phi{e}"),
                    &format!("φ{}{}", r + 1, c + 1),
                    curves,
                    cursor,
                    h,
                );
            }
        }
    });
    let curves: Vec<Curve> = lanes(view)
        .filter(|l| !l.series.f_d.is_empty())
        .flat_map(|l| {
            (0..3).map(move |a| Curve {
                // One legend entry per controller; the axis is the line style.
                name: l.controller.name().to_string(),
                color: style::controller_color(l.controller).gamma_multiply([1.0, 0.7, 0.45][a]),
                points: decimated(&l.series.t, last, |i| l.series.f_d[i][a]),
                dashed: a > 0,
            })
        })
        .collect();
    ui.small("f̂_d (eq 12), normalised: u solid, v and r dashed and paler.");
    time_plot_ui(ui, "fd", "f̂_d (–)", curves, cursor, 140.0);
        });
    rerun
}

/// What FMFAPC's fuzzy state observer believes, against the delayed measurement MFAC and
/// MFAPC use and the truth; estimation errors; rule weights h_i(z) (eq 7).
pub fn observer_ui(ui: &mut Ui, view: &RunView, cursor: f64) {
    let Some(l) = view
        .result
        .lanes
        .iter()
        .find(|l| l.controller == ControllerKind::Fmfapc)
    else {
        ui.label("Switch FMFAPC on to see its observer.");
        return;
    };
    let s = &l.series;
    let last = view.index_at(cursor).min(s.len().saturating_sub(1));
    ui.small("The observer corrects its estimate of the delayed state with the measurement, then predicts the present over the delay with the inputs it sent (module docs of core::observer). Its estimate targets the state when the next command acts.");
    let green = style::controller_color(ControllerKind::Fmfapc);
    let gray = Color32::from_gray(150);
    let refc = style::reference_color(ui);
    let h = ((ui.available_height() - 30.0) / 4.0 - 30.0).max(90.0);
    ui.columns(2, |cols| {
        for (col, (axis, label)) in cols.iter_mut().zip([(3usize, "u (m/s)"), (5, "r (°/s)")]) {
            let sc = |v: f64| if axis == 5 { v.to_degrees() } else { v };
            let curves = vec![
                Curve {
                    name: "true".into(),
                    color: refc,
                    points: decimated(&s.t, last, |i| sc(s.nu[i][axis - 3])),
                    dashed: false,
                },
                Curve {
                    name: "delayed measurement".into(),
                    color: gray,
                    points: decimated(&s.t, last, |i| sc(s.measured[i][axis])),
                    dashed: true,
                },
                Curve {
                    name: "observer estimate".into(),
                    color: green,
                    points: decimated(&s.t, last, |i| sc(s.believed[i][axis])),
                    dashed: false,
                },
            ];
            time_plot_ui(col, &format!("obs{axis}"), label, curves, cursor, h);
            let err = vec![
                Curve {
                    name: "estimate − true".into(),
                    color: green,
                    points: decimated(&s.t, last, |i| sc(s.believed[i][axis] - s.nu[i][axis - 3])),
                    dashed: false,
                },
                Curve {
                    name: "measurement − true".into(),
                    color: gray,
                    points: decimated(&s.t, last, |i| sc(s.measured[i][axis] - s.nu[i][axis - 3])),
                    dashed: true,
                },
            ];
            time_plot_ui(
                col,
                &format!("obserr{axis}"),
                &format!("error {label}"),
                err,
                cursor,
                h,
            );
        }
    });
    // Horizontal distance (m) of a recorded [x, y, …] from the true position.
    let position_error = |v: &[f64; 6], i: usize| (v[0] - s.eta[i][0]).hypot(v[1] - s.eta[i][1]);
    let pos = vec![
        Curve {
            name: "estimate − true".into(),
            color: green,
            points: decimated(&s.t, last, |i| position_error(&s.believed[i], i)),
            dashed: false,
        },
        Curve {
            name: "measurement − true".into(),
            color: gray,
            points: decimated(&s.t, last, |i| position_error(&s.measured[i], i)),
            dashed: true,
        },
    ];
    time_plot_ui(ui, "obspos", "position error (m)", pos, cursor, h);
    if !s.weights.is_empty() {
        let names = ["u low", "u high"];
        let curves = (0..s.weights[0].len())
            .map(|r| Curve {
                name: format!(
                    "rule {}: {}, |v| {}, |r| {}",
                    r + 1,
                    names[r & 1],
                    ["low", "high"][(r >> 1) & 1],
                    ["low", "high"][(r >> 2) & 1]
                ),
                color: egui_plot::color_from_strength(ui, r as f32 / 7.0),
                points: decimated(&s.t, last.min(s.weights.len() - 1), |i| s.weights[i][r]),
                dashed: false,
            })
            .collect();
        time_plot_ui(ui, "weights", "h_i(z) (eq 7)", curves, cursor, h);
    }
}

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
