//! One time plot: curves reduced to what its pixels show (cached between frames), the
//! legend row, the hover readout, tick labels on a 1–2–5 grid, the playback cursor.

use std::sync::{Arc, Weak};

use egui::{Color32, Ui};
use egui_plot::{AxisHints, Line, LineStyle, Plot, PlotTransform, VLine};

use super::decimate::{plottable, reduce_series, Window};
use crate::app::runner::RunView;
use crate::app::style;
use crate::core::sim::RunResult;

/// The samples of a curve, (t\[i\], value(i)) for i < n, read only when the plot reduces
/// them for its pixels or reads one out under the pointer.
pub struct Samples<'a> {
    /// Sample times, s (never decreasing).
    t: &'a [f64],
    /// How many samples the curve has (at most `t.len()`).
    n: usize,
    /// The value of sample i.
    value: Box<dyn Fn(usize) -> f64 + 'a>,
}

impl<'a> Samples<'a> {
    /// `value(i)` at the times `t` (s) for samples 0..=`last` (as far as `t` goes). A
    /// non-finite or huge (≥ 1e150) value breaks the curve.
    pub fn upto(t: &'a [f64], last: usize, value: impl Fn(usize) -> f64 + 'a) -> Self {
        Samples {
            t,
            n: (last + 1).min(t.len()),
            value: Box::new(value),
        }
    }

    /// No samples: a legend entry.
    pub fn none() -> Self {
        Samples {
            t: &[],
            n: 0,
            value: Box::new(|_| f64::NAN),
        }
    }

    /// Sample `i` (< n) as (t, value).
    fn point(&self, i: usize) -> [f64; 2] {
        [self.t[i], (self.value)(i)]
    }

    /// The value of the sample nearest in time to `t` (s), if `t` lies within the samples'
    /// span and that value can be drawn: the full series, not the points drawn.
    fn value_at(&self, t: f64) -> Option<f64> {
        let times = &self.t[..self.n];
        let (first, last) = (*times.first()?, *times.last()?);
        if !(first..=last).contains(&t) {
            return None;
        }
        let i = times.partition_point(|&s| s < t);
        let nearest = match i {
            0 => 0,
            i if i == times.len() => i - 1,
            i if t - times[i - 1] <= times[i] - t => i - 1,
            i => i,
        };
        let p = self.point(nearest);
        plottable(&p).then_some(p[1])
    }
}

/// Where a plot's curves come from: the live run (its generation, if any) and the pinned
/// runs. A plot redraws its cached points while this, its curves' names and lengths and
/// what it shows stay the same.
#[derive(Clone, Debug, Default)]
pub struct Provenance {
    generation: Option<u64>,
    /// Weak, so that a pin's allocation outlives the cache entry and no later pin can
    /// take its address.
    pins: Vec<Weak<RunResult>>,
}

impl Provenance {
    /// The provenance of curves drawn from `view` and the `pins` (pin number, run).
    pub fn new(view: Option<&RunView>, pins: &[(usize, Arc<RunResult>)]) -> Self {
        Provenance {
            generation: view.map(|v| v.generation),
            pins: pins.iter().map(|(_, r)| Arc::downgrade(r)).collect(),
        }
    }
}

impl PartialEq for Provenance {
    fn eq(&self, other: &Self) -> bool {
        self.generation == other.generation
            && self.pins.len() == other.pins.len()
            && self.pins.iter().zip(&other.pins).all(|(a, b)| a.ptr_eq(b))
    }
}

/// Reduced points of a plot's curves, with the key they were reduced for.
#[derive(Clone)]
struct Reduced<K> {
    key: K,
    points: Arc<Vec<Vec<[f64; 2]>>>,
}

/// The points of each curve of the plot `id` for `key`: those cached if the cache holds
/// them for the same key, else what `reduce` gives (then cached). Zooming, panning,
/// resizing and a new result change the key.
pub fn cached_points<K>(
    ctx: &egui::Context,
    id: egui::Id,
    key: K,
    reduce: impl FnOnce() -> Vec<Vec<[f64; 2]>>,
) -> Arc<Vec<Vec<[f64; 2]>>>
where
    K: Clone + PartialEq + Send + Sync + 'static,
{
    let id = id.with("reduced points");
    if let Some(hit) = ctx.data(|d| d.get_temp::<Reduced<K>>(id)) {
        if hit.key == key {
            return hit.points;
        }
    }
    let points = Arc::new(reduce());
    let entry = Reduced {
        key,
        points: points.clone(),
    };
    ctx.data_mut(|d| d.insert_temp(id, entry));
    points
}

/// What the plot of `transform` shows, in physical pixels (`pixels_per_point` of them per
/// point).
pub fn window_of(transform: &PlotTransform, pixels_per_point: f32) -> Window {
    let (bounds, frame) = (transform.bounds(), transform.frame());
    let ppp = pixels_per_point as f64;
    Window {
        x: [bounds.min()[0], bounds.max()[0]],
        y: [bounds.min()[1], bounds.max()[1]],
        pixels: [frame.width() as f64 * ppp, frame.height() as f64 * ppp],
    }
}

/// Whether points reduced for `used` need redoing for `shown` (what the plot ended up
/// showing this frame: new data, a zoom, a resize): then one more frame is wanted.
pub fn needs_another_frame(used: &Window, shown: &Window) -> bool {
    shown.usable() && window_bits(used) != window_bits(shown)
}

/// A window's numbers bit for bit: a cache key that a NaN cannot make unequal to itself.
pub fn window_bits(w: &Window) -> [u64; 6] {
    let v = [w.x[0], w.x[1], w.y[0], w.y[1], w.pixels[0], w.pixels[1]];
    v.map(f64::to_bits)
}

/// One curve of a time plot.
pub struct Curve<'a> {
    /// Legend name.
    pub name: String,
    /// Colour.
    pub colour: Color32,
    /// Its samples (none for a legend entry).
    pub samples: Samples<'a>,
    /// Dashed (references).
    pub dashed: bool,
}

/// A time plot of `curves` with the playback cursor as a vertical line and its legend above
/// it (outside the data); `from` says which runs the curves come from.
pub fn time_plot_ui(
    ui: &mut Ui,
    (id, from): (&str, &Provenance),
    y_label: &str,
    curves: Vec<Curve>,
    cursor: f64,
    height: f32,
) {
    legend_row_ui(ui, &curves);
    plot_ui(ui, (id, from), y_label, curves, cursor, height, None);
}

/// [`time_plot_ui`] for an input whose actuator gives at most ±`limit`: the y axis always
/// spans the limits, drawn as dotted lines with a legend entry, so that an input reads
/// against what the thruster can give (a flat 0 on an axis of its own range says "unused",
/// not "too small to see").
#[allow(clippy::too_many_arguments)]
pub fn input_plot_ui(
    ui: &mut Ui,
    (id, from): (&str, &Provenance),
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
            samples: Samples::none(),
            dashed: c.dashed,
        })
        .collect();
    legend.push(Curve {
        name: format!("actuator limit ±{} {unit}", readout_short(limit)),
        colour: limit_colour(ui),
        samples: Samples::none(),
        dashed: true,
    });
    legend_row_ui(ui, &legend);
    plot_ui(ui, (id, from), y_label, curves, cursor, height, Some(limit));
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

/// One time plot of `curves` (from the runs `from`) with the playback cursor at `cursor`
/// (s) and a hover readout.
pub(super) fn plot_ui(
    ui: &mut Ui,
    (id, from): (&str, &Provenance),
    y_label: &str,
    curves: Vec<Curve>,
    cursor: f64,
    height: f32,
    limit: Option<f64>,
) {
    let limit_colour = limit_colour(ui);
    let widths = [
        style::line_width(ui.ctx(), 1.2),
        style::line_width(ui.ctx(), 1.0),
    ];
    let mut plot = with_ticks(Plot::new(id)).height(height);
    if let Some(m) = limit {
        // 8 % beyond the limits, so that an input at its limit is not drawn on the frame.
        plot = plot.include_y(1.08 * m).include_y(-1.08 * m);
    }
    let key = TimeKey {
        from: from.clone(),
        curves: curves
            .iter()
            .map(|c| (c.name.clone(), c.samples.n))
            .collect(),
        window: [0; 6],
    };
    let cache_id = ui.make_persistent_id(("reduced", id));
    let ppp = ui.ctx().pixels_per_point();
    let response = plot
        .custom_x_axes(vec![x_axis("t (s)")])
        .custom_y_axes(vec![y_axis(y_label)])
        .link_axis(egui::Id::unique("time_axis"), [true, false])
        .link_cursor(egui::Id::unique("time_cursor"), [true, false])
        // Our readout below replaces the coordinates egui_plot would print.
        .label_formatter(|_| None)
        .show(ui, move |plot_ui| {
            // Reduced for what the plot showed last frame; checked against this frame's below.
            let window = window_of(plot_ui.transform(), ppp);
            let key = TimeKey {
                window: window_bits(&window),
                ..key
            };
            let points = cached_points(plot_ui.ctx(), cache_id, key, || {
                curves
                    .iter()
                    .map(|c| reduce_series(c.samples.n, |i| c.samples.point(i), &window))
                    .collect()
            });
            let text = draw_curves(plot_ui, curves, &points, widths);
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
            (text, window)
        });
    let (text, used) = response.inner;
    if needs_another_frame(&used, &window_of(&response.transform, ppp)) {
        ui.ctx().request_repaint();
    }
    if let Some(text) = text {
        response.response.on_hover_text_at_pointer(text);
    }
}

/// What a time plot's reduced points were computed for.
#[derive(Clone, PartialEq)]
struct TimeKey {
    from: Provenance,
    /// Each curve's name and number of samples.
    curves: Vec<(String, usize)>,
    /// The window, bit for bit (see [`window_bits`]).
    window: [u64; 6],
}

/// Draws `curves` as lines through their reduced `points`, solid `widths[0]` or dashed
/// `widths[1]` wide; returns the hover readout (time and each curve's value there, read
/// from its samples) while the pointer is over the plot.
fn draw_curves(
    plot_ui: &mut egui_plot::PlotUi<'_>,
    curves: Vec<Curve>,
    points: &[Vec<[f64; 2]>],
    [w, w_dashed]: [f32; 2],
) -> Option<String> {
    let t = plot_ui
        .response()
        .hovered()
        .then(|| plot_ui.pointer_coordinate().map(|p| p.x))
        .flatten();
    let mut text = t.map(|t| format!("t = {t:.2} s"));
    for (c, pts) in curves.into_iter().zip(points) {
        if let (Some(t), Some(text)) = (t, text.as_mut()) {
            if let Some(v) = c.samples.value_at(t) {
                text.push_str(&format!("\n{}: {}", c.name, readout(v)));
            }
        }
        // No band: egui_plot's band joins the y ranges of neighbouring points, which with
        // points thinned apart would fill a wedge up to a reset.
        let mut line = Line::new(c.name, pts.clone())
            .color(c.colour)
            .width(w)
            .allow_band(false);
        if c.dashed {
            line = line.style(LineStyle::dashed_dense()).width(w_dashed);
        }
        plot_ui.line(line);
    }
    text
}

/// Names of pinned curves start with this; the legend row shows them as one entry.
pub(super) const PIN_PREFIX: &str = "pin ";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_readout_is_the_nearest_sample_of_the_full_series() {
        let t: Vec<f64> = (0..1000).map(|i| i as f64 * 0.1).collect();
        let s = Samples::upto(&t, 499, |i| if i == 300 { f64::NAN } else { i as f64 });
        assert_eq!(s.value_at(12.34), Some(123.0));
        assert_eq!(s.value_at(12.36), Some(124.0));
        assert_eq!(s.value_at(0.0), Some(0.0));
        // Past the last sample shown (the cursor), before the first, and on a gap: none.
        assert_eq!(s.value_at(49.95), None);
        assert_eq!(s.value_at(-0.01), None);
        assert_eq!(s.value_at(30.0), None);
        assert_eq!(Samples::none().value_at(1.0), None);
    }

    #[test]
    fn another_frame_only_when_the_window_changed() {
        let w = Window {
            x: [0.0, 10.0],
            y: [-1.0, 1.0],
            pixels: [300.0, 90.0],
        };
        assert!(!needs_another_frame(&w, &w));
        let wider = Window {
            pixels: [301.0, 90.0],
            ..w
        };
        assert!(needs_another_frame(&w, &wider));
        let nan = Window {
            y: [f64::NAN, 1.0],
            ..w
        };
        assert!(!needs_another_frame(&nan, &nan) && !needs_another_frame(&w, &nan));
    }

    /// Draws one time plot of a 4,200-sample curve, `width` points wide, for the run
    /// `generation` in `ctx`; `reads` counts the samples read.
    fn plot_frame(
        ctx: &egui::Context,
        reads: &std::cell::Cell<usize>,
        generation: u64,
        width: f32,
    ) {
        let t: Vec<f64> = (0..4200).map(|i| i as f64 * 0.1).collect();
        let from = Provenance {
            generation: Some(generation),
            pins: Vec::new(),
        };
        let input = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(
                egui::Pos2::ZERO,
                egui::vec2(width, 400.0),
            )),
            ..Default::default()
        };
        let output = ctx.run_ui(input, |ui| {
            let value = |i: usize| {
                reads.set(reads.get() + 1);
                (i as f64 * 0.01).sin()
            };
            let curves = vec![Curve {
                name: "x".into(),
                colour: Color32::RED,
                samples: Samples::upto(&t, 4199, value),
                dashed: false,
            }];
            plot_ui(ui, ("test", &from), "x", curves, 0.0, 200.0, None);
        });
        output.drop_without_applying_deltas();
    }

    #[test]
    fn an_idle_frame_reads_no_sample_and_a_change_does() {
        let ctx = egui::Context::default();
        let reads = std::cell::Cell::new(0);
        // The first frame has no bounds yet and the second reduces for the real ones.
        for _ in 0..3 {
            plot_frame(&ctx, &reads, 1, 600.0);
        }
        let settled = reads.get();
        assert!(settled >= 4200, "{settled}");
        plot_frame(&ctx, &reads, 1, 600.0);
        assert_eq!(reads.get(), settled, "an idle frame read samples");
        plot_frame(&ctx, &reads, 2, 600.0);
        assert!(
            reads.get() >= settled + 4200,
            "a new result was not reduced"
        );
        let before = reads.get();
        plot_frame(&ctx, &reads, 2, 600.0);
        plot_frame(&ctx, &reads, 2, 900.0);
        plot_frame(&ctx, &reads, 2, 900.0);
        assert!(reads.get() > before, "a wider plot was not reduced again");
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
