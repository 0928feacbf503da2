//! SVG figures like the paper's Figures 1–4, drawn from run results.
//!
//! Two layers:
//!
//! * a small, dependency-free SVG line-plot writer: [`Figure`] (a title, notes, a legend and
//!   a grid of [`Panel`]s), each panel with axes, "nice" ticks ([`nice_ticks`]), axis titles,
//!   [`Line`]s, [`Marker`]s and vertical [`Rule`]s; long lines are thinned by [`decimate`],
//!   which keeps every local minimum and maximum so peaks survive;
//! * the paper's figures built on it from a [`RunResult`]: [`paths_svg`] (Figure 1a/3a),
//!   [`outputs_svg`] (1b–d/3b–d), [`inputs_svg`] (1e–g/3e–g), [`pjm_svg`] (2a/4a) and
//!   [`errors_svg`] (2b–d/4b–d); [`figure_set`] returns all five with file names.
//!
//! Colours are fixed per controller ([`controller_colour`], from its
//! [`crate::core::control::registry::ControllerSpec`]): FMFAPC green, MFAPC blue, MFAC red,
//! PI purple, Smith-PI orange; the reference is black and dashed. A controller that diverged simply has a shorter
//! series: what there is is drawn, its legend entry says when it diverged, the time plots mark
//! that instant with a dotted vertical rule, and the notes under the title give the reason.
//!
//! Coordinates: x–y plots use the inertial frame of the simulation (x to the right, y up,
//! both in m, equal scale on both axes); the heading ψ is measured from the x axis towards
//! the y axis. Time is in s from the start of the run.
//!
//! The output is plain SVG 1.1 with presentation attributes only (no CSS, no scripts, no
//! external resources), so browsers, Inkscape and ImageMagick all render it. Every number
//! written is finite: points that are NaN, infinite or absurdly large (|v| ≥ 1e150) break the
//! line instead. This module uses neither the file system nor a clock, so it runs unchanged in
//! the browser build.

use std::fmt::{self, Write as _};

use crate::core::config::{Config, ControllerKind};
use crate::core::sim::{LaneResult, RunResult};

/// Line colour of the reference (black; drawn dashed).
pub const REFERENCE_COLOUR: &str = "#000000";

/// Most points kept per line by the figure builders (see [`decimate`]).
pub const MAX_POINTS: usize = 1500;

/// Values at or beyond this magnitude are treated like NaN: they break the line.
const MAX_PLOTTABLE: f64 = 1e150;

/// Font list of all text.
const FONT: &str = "DejaVu Sans, Helvetica, Arial, sans-serif";

/// The fixed colour of a controller's lines.
pub fn controller_colour(kind: ControllerKind) -> String {
    let [r, g, b] = kind.spec().colour;
    format!("#{r:02x}{g:02x}{b:02x}")
}

/// Escapes `&`, `<`, `>`, `"` and `'` for use in XML text and attribute values.
pub fn escape_xml(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            // Control characters other than tab and newline are not allowed in XML 1.0.
            c if (c as u32) < 0x20 && c != '\t' && c != '\n' => out.push(' '),
            c => out.push(c),
        }
    }
    out
}

fn plottable(p: &[f64; 2]) -> bool {
    p[0].is_finite() && p[1].is_finite() && p[0].abs() < MAX_PLOTTABLE && p[1].abs() < MAX_PLOTTABLE
}

/// The break marker in a decimated point list: both coordinates NaN.
const BREAK: [f64; 2] = [f64::NAN, f64::NAN];

/// Thins a polyline to about `max_points` points while keeping its shape.
///
/// The points are split into buckets of consecutive indices; in each bucket every unbroken
/// run keeps its first and last point and the points where x and where y are smallest and
/// largest (in their original order). Hence the global (and every bucket's) minimum and
/// maximum of both coordinates survive: spikes are never cut off. That is at most 6 points
/// per bucket, or 4 when x never decreases (a time series), so there are ⌊`max_points` / 6⌋
/// or ⌊`max_points` / 4⌋ buckets.
///
/// Points with a NaN, infinite or huge (≥ 1e150) coordinate break the line; in the result
/// a break is a single `[NaN, NaN]` entry (never leading, trailing or repeated). With no
/// breaks the result has at most `max(max_points, 6)` points; a series that already has at
/// most `max_points` plottable points is only normalised (breaks collapsed), not thinned.
pub fn decimate(points: &[[f64; 2]], max_points: usize) -> Vec<[f64; 2]> {
    let n = points.len();
    let plottable_count = points.iter().filter(|p| plottable(p)).count();
    let thin = plottable_count > max_points;
    let per_bucket = if x_never_decreases(points) { 4 } else { 6 };
    let buckets = if thin {
        (max_points / per_bucket).max(1)
    } else {
        1
    };
    let mut out = Vec::with_capacity(plottable_count.min(max_points.max(6)) + 16);
    let mut need_break = false;
    for b in 0..buckets {
        let (start, end) = (b * n / buckets, (b + 1) * n / buckets);
        let mut i = start;
        while i < end {
            if !plottable(&points[i]) {
                need_break = !out.is_empty();
                i += 1;
                continue;
            }
            let run_start = i;
            while i < end && plottable(&points[i]) {
                i += 1;
            }
            if need_break {
                out.push(BREAK);
                need_break = false;
            }
            let run = &points[run_start..i];
            if !thin {
                out.extend_from_slice(run);
                continue;
            }
            let arg = |coord: usize, want_max: bool| {
                let mut best = 0;
                for (j, p) in run.iter().enumerate() {
                    let better = if want_max {
                        p[coord] > run[best][coord]
                    } else {
                        p[coord] < run[best][coord]
                    };
                    if better {
                        best = j;
                    }
                }
                best
            };
            let mut keep = [
                0,
                run.len() - 1,
                arg(0, false),
                arg(0, true),
                arg(1, false),
                arg(1, true),
            ];
            keep.sort_unstable();
            let mut last = usize::MAX;
            for k in keep {
                if k != last {
                    out.push(run[k]);
                    last = k;
                }
            }
        }
    }
    out
}

/// Whether x never decreases over the plottable points.
fn x_never_decreases(points: &[[f64; 2]]) -> bool {
    let mut last = f64::NEG_INFINITY;
    points.iter().filter(|p| plottable(p)).all(|p| {
        let ok = p[0] >= last;
        last = p[0];
        ok
    })
}

/// Evenly spaced "nice" tick values (steps of 1, 2 or 5 × 10ⁿ) within `[lo, hi]`.
///
/// About `target` ticks (at least 2 when the range is not empty); returns the step and the
/// values. A degenerate or non-finite range gives no ticks and step 0.
pub fn nice_ticks(lo: f64, hi: f64, target: usize) -> (f64, Vec<f64>) {
    let span = hi - lo;
    if !(span.is_finite() && span > 0.0) {
        return (0.0, Vec::new());
    }
    let step = nice_step(span, target.max(2));
    (step, ticks_with_step(lo, hi, step))
}

fn nice_step(span: f64, target: usize) -> f64 {
    let raw = span / target as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let norm = raw / mag;
    let nice = if norm < 1.5 {
        1.0
    } else if norm < 3.0 {
        2.0
    } else if norm < 7.0 {
        5.0
    } else {
        10.0
    };
    nice * mag
}

fn ticks_with_step(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    if !(step.is_finite() && step > 0.0) {
        return Vec::new();
    }
    let eps = step * 1e-9;
    let first = ((lo - eps) / step).ceil();
    let mut out = Vec::new();
    for k in 0..200 {
        let v = (first + k as f64) * step;
        if v > hi + eps {
            break;
        }
        // Clean up −0 and round-off near zero.
        out.push(if v.abs() < eps { 0.0 } else { v });
    }
    out
}

/// A tick label: as many decimals as the step needs, scientific notation for very large or
/// small magnitudes, and a typographic minus sign.
fn format_tick(v: f64, step: f64, max_abs: f64) -> String {
    let v = if v.abs() < step * 1e-6 { 0.0 } else { v };
    let s = if v == 0.0 {
        "0".to_string()
    } else if !(1e-3..1e6).contains(&max_abs) {
        let digits = (v.abs().log10().floor() - step.log10().floor()).clamp(0.0, 6.0) as usize;
        format!("{v:.digits$e}")
    } else {
        let decimals = (-(step.log10() + 1e-9).floor()).clamp(0.0, 10.0) as usize;
        format!("{v:.decimals$}")
    };
    s.replace('-', "−")
}

/// Approximate width in px of `text` at `size` px (no font metrics available).
fn text_width(text: &str, size: f64) -> f64 {
    text.chars().count() as f64 * size * 0.58
}

/// How a line is stroked.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LineStyle {
    /// Continuous.
    Solid,
    /// Long dashes (the reference).
    Dashed,
    /// Short dots.
    Dotted,
}

impl LineStyle {
    fn dasharray(self) -> Option<&'static str> {
        match self {
            LineStyle::Solid => None,
            LineStyle::Dashed => Some("7 4"),
            LineStyle::Dotted => Some("1.5 3"),
        }
    }
}

/// One line of a panel: points in data units, drawn in order.
#[derive(Clone, Debug, PartialEq)]
pub struct Line {
    /// Legend text; empty to leave it out of the legend.
    pub label: String,
    /// Stroke colour, e.g. `#2ca02c`.
    pub colour: String,
    /// Stroke style.
    pub style: LineStyle,
    /// Stroke width in px.
    pub width: f64,
    /// `[x, y]` in the panel's data units; a non-finite point breaks the line.
    pub points: Vec<[f64; 2]>,
    /// Drawing layer: higher layers are drawn on top, equal layers in order. The legend
    /// lists lines in the order they were added, whatever their layer.
    pub layer: i32,
}

impl Line {
    /// A solid 1.4 px line.
    pub fn new(label: impl Into<String>, colour: impl Into<String>, points: Vec<[f64; 2]>) -> Self {
        Self {
            label: label.into(),
            colour: colour.into(),
            style: LineStyle::Solid,
            width: 1.4,
            points,
            layer: 0,
        }
    }

    /// The same line on another drawing layer.
    pub fn on_layer(mut self, layer: i32) -> Self {
        self.layer = layer;
        self
    }

    /// The same line with another style.
    pub fn styled(mut self, style: LineStyle) -> Self {
        self.style = style;
        self
    }
}

/// Shape of a [`Marker`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MarkerShape {
    /// A circle.
    Circle,
    /// A square.
    Square,
    /// A diagonal cross.
    Cross,
    /// A triangle pointing along `heading` (rad, from the x axis towards the y axis, in data
    /// coordinates): a vehicle pose.
    Heading(f64),
}

/// A marker at one data point (not drawn when it falls outside the panel's ranges).
#[derive(Clone, Debug, PartialEq)]
pub struct Marker {
    /// `[x, y]` in data units (not drawn unless finite).
    pub at: [f64; 2],
    /// Shape.
    pub shape: MarkerShape,
    /// Stroke (and fill) colour.
    pub colour: String,
    /// Filled, or outline only (white inside).
    pub filled: bool,
    /// Legend text (markers with the same text share one legend entry); `None` for none.
    pub legend: Option<String>,
}

/// A vertical line across a panel at one x value, e.g. the time a controller diverged.
#[derive(Clone, Debug, PartialEq)]
pub struct Rule {
    /// Position in data units.
    pub x: f64,
    /// Colour.
    pub colour: String,
    /// Short text drawn beside its top end.
    pub label: String,
}

/// One plot: axes, lines, markers, rules.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Panel {
    /// Title above the plot, e.g. `(b) x position`.
    pub title: String,
    /// Horizontal axis title with unit, e.g. `t (s)`.
    pub x_label: String,
    /// Vertical axis title with unit, e.g. `x (m)`.
    pub y_label: String,
    /// Lines, drawn in order (later on top).
    pub lines: Vec<Line>,
    /// Markers, drawn above the lines.
    pub markers: Vec<Marker>,
    /// Vertical rules, drawn below the lines.
    pub rules: Vec<Rule>,
    /// Fixed x range; `None` fits the data with nice rounded ends.
    pub x_range: Option<[f64; 2]>,
    /// Fixed y range; `None` fits the data with nice rounded ends.
    pub y_range: Option<[f64; 2]>,
    /// One data unit is as long on both axes (for x–y paths).
    pub equal_aspect: bool,
}

impl Panel {
    /// An empty panel with a title and axis titles.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            ..Self::default()
        }
    }
}

/// A whole SVG document: a title, note lines, one legend and a grid of panels.
#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    /// Title at the top.
    pub title: String,
    /// Smaller lines under the title (run parameters, divergence reasons).
    pub notes: Vec<String>,
    /// Panels, filled into the grid row by row.
    pub panels: Vec<Panel>,
    /// Panels per row (≥ 1).
    pub columns: usize,
    /// Document width in px.
    pub width: f64,
    /// Height of each plot area in px (equal-aspect panels compute their own).
    pub plot_height: f64,
    /// Most points per line (see [`decimate`]).
    pub max_points: usize,
}

impl Figure {
    /// An empty single-column figure, 900 px wide, 200 px plots.
    pub fn new(title: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            notes: Vec::new(),
            panels: Vec::new(),
            columns: 1,
            width: 900.0,
            plot_height: 200.0,
            max_points: MAX_POINTS,
        }
    }

    /// The SVG document.
    pub fn to_svg(&self) -> String {
        let mut out = String::new();
        // Writing into a String cannot fail.
        let _ = self.write_svg(&mut out);
        out
    }

    fn legend_entries(&self) -> Vec<LegendEntry> {
        let mut entries: Vec<LegendEntry> = Vec::new();
        let mut add = |e: LegendEntry| {
            if !e.label.is_empty() && !entries.iter().any(|x| x.label == e.label) {
                entries.push(e);
            }
        };
        for p in &self.panels {
            for l in &p.lines {
                add(LegendEntry {
                    label: l.label.clone(),
                    colour: l.colour.clone(),
                    swatch: Swatch::Line(l.style, l.width),
                });
            }
        }
        for p in &self.panels {
            for m in &p.markers {
                if let Some(label) = &m.legend {
                    // One entry per text; grey when markers of several colours share it.
                    let mixed = self
                        .panels
                        .iter()
                        .flat_map(|p| &p.markers)
                        .any(|o| o.legend.as_ref() == Some(label) && o.colour != m.colour);
                    add(LegendEntry {
                        label: label.clone(),
                        colour: if mixed {
                            "#666666".into()
                        } else {
                            m.colour.clone()
                        },
                        swatch: Swatch::Marker(m.shape, m.filled),
                    });
                }
            }
        }
        entries
    }

    fn write_svg(&self, out: &mut String) -> fmt::Result {
        let width = if self.width.is_finite() && self.width >= 200.0 {
            self.width.min(10_000.0)
        } else {
            900.0
        };
        let plot_h = if self.plot_height.is_finite() && self.plot_height >= 40.0 {
            self.plot_height.min(5_000.0)
        } else {
            200.0
        };
        let columns = self.columns.clamp(1, 12);

        // Header: title, notes, legend (flowing, wrapped to the width).
        let mut y = 26.0;
        let mut header = String::new();
        writeln!(
            header,
            r#"<text x="{:.1}" y="{y:.1}" font-size="16" font-weight="bold" text-anchor="middle">{}</text>"#,
            width / 2.0,
            escape_xml(&self.title)
        )?;
        for note in &self.notes {
            y += 16.0;
            writeln!(
                header,
                r##"<text x="{:.1}" y="{y:.1}" font-size="11.5" fill="#333333" text-anchor="middle">{}</text>"##,
                width / 2.0,
                escape_xml(note)
            )?;
        }
        let entries = self.legend_entries();
        if !entries.is_empty() {
            // Lay out rows, then centre each row.
            let mut rows: Vec<Vec<(&LegendEntry, f64)>> = vec![Vec::new()];
            let mut row_w = 0.0;
            for e in &entries {
                let w = 30.0 + text_width(&e.label, 12.0) + 22.0;
                if row_w + w > width - 40.0 && !rows.last().is_some_and(|r| r.is_empty()) {
                    rows.push(Vec::new());
                    row_w = 0.0;
                }
                if let Some(r) = rows.last_mut() {
                    r.push((e, w));
                }
                row_w += w;
            }
            y += 8.0;
            writeln!(header, r#"<g class="legend" font-size="12">"#)?;
            for row in rows {
                y += 18.0;
                let total: f64 = row.iter().map(|(_, w)| w).sum();
                let mut x = (width - total) / 2.0;
                for (e, w) in row {
                    e.write(&mut header, x, y - 4.0)?;
                    writeln!(
                        header,
                        r#"<text x="{:.1}" y="{y:.1}">{}</text>"#,
                        x + 30.0,
                        escape_xml(&e.label)
                    )?;
                    x += w;
                }
            }
            writeln!(header, "</g>")?;
        }
        let header_h = y + 10.0;

        // Panels.
        let cell_w = width / columns as f64;
        let margin = Margins::default();
        let plot_w = (cell_w - margin.left - margin.right).max(40.0);
        let layouts: Vec<PanelLayout> = self
            .panels
            .iter()
            .map(|p| PanelLayout::new(p, plot_w, plot_h))
            .collect();
        let mut body = String::new();
        let mut top = header_h;
        for (row_i, row) in layouts.chunks(columns).enumerate() {
            let row_h = row
                .iter()
                .map(|l| margin.top + l.h + margin.bottom)
                .fold(0.0, f64::max);
            for (col, layout) in row.iter().enumerate() {
                let index = row_i * columns + col;
                let origin = [col as f64 * cell_w + margin.left, top + margin.top];
                layout.write(
                    &mut body,
                    &self.panels[index],
                    origin,
                    self.max_points.max(6),
                )?;
            }
            top += row_h;
        }
        let height = (top + 6.0).ceil();

        writeln!(out, r#"<?xml version="1.0" encoding="UTF-8"?>"#)?;
        writeln!(
            out,
            r#"<svg xmlns="http://www.w3.org/2000/svg" version="1.1" width="{w}" height="{height}" viewBox="0 0 {w} {height}" font-family="{FONT}">"#,
            w = width.ceil()
        )?;
        writeln!(out, "<title>{}</title>", escape_xml(&self.title))?;
        writeln!(
            out,
            r#"<rect x="0" y="0" width="{}" height="{height}" fill="white" stroke="none"/>"#,
            width.ceil()
        )?;
        out.push_str(&header);
        out.push_str(&body);
        writeln!(out, "</svg>")
    }
}

#[derive(Clone, Debug)]
enum Swatch {
    Line(LineStyle, f64),
    Marker(MarkerShape, bool),
}

#[derive(Clone, Debug)]
struct LegendEntry {
    label: String,
    colour: String,
    swatch: Swatch,
}

impl LegendEntry {
    /// Draws the 24 px swatch starting at (x, y centre).
    fn write(&self, out: &mut String, x: f64, y: f64) -> fmt::Result {
        let colour = escape_xml(&self.colour);
        match self.swatch {
            Swatch::Line(style, w) => {
                write!(
                    out,
                    r#"<line x1="{x:.1}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="{colour}" stroke-width="{:.1}""#,
                    x + 24.0,
                    w.clamp(0.5, 4.0) + 0.6
                )?;
                if let Some(d) = style.dasharray() {
                    write!(out, r#" stroke-dasharray="{d}""#)?;
                }
                writeln!(out, "/>")
            }
            Swatch::Marker(shape, filled) => {
                let shape = match shape {
                    MarkerShape::Heading(_) => MarkerShape::Heading(0.0),
                    s => s,
                };
                write_marker(
                    out,
                    "swatch",
                    [x + 12.0, y],
                    [1.0, -1.0],
                    shape,
                    &colour,
                    filled,
                )
            }
        }
    }
}

/// Space around each plot area inside its grid cell, px.
struct Margins {
    left: f64,
    right: f64,
    top: f64,
    bottom: f64,
}

impl Default for Margins {
    fn default() -> Self {
        Self {
            left: 70.0,
            right: 18.0,
            top: 26.0,
            bottom: 46.0,
        }
    }
}

/// One axis: data range and ticks.
#[derive(Clone, Debug)]
struct Axis {
    lo: f64,
    hi: f64,
    step: f64,
    ticks: Vec<f64>,
}

impl Axis {
    /// Fits `values` with 4 % of air on both ends (or takes `fixed`), aiming for about
    /// `target` ticks inside.
    fn fit(values: &[f64], fixed: Option<[f64; 2]>, target: usize) -> Self {
        if let Some([lo, hi]) = fixed {
            if lo.is_finite() && hi.is_finite() && hi > lo && (hi - lo).is_finite() {
                let (step, ticks) = nice_ticks(lo, hi, target);
                return Self {
                    lo,
                    hi,
                    step,
                    ticks,
                };
            }
        }
        let (mut lo, mut hi) = values
            .iter()
            .filter(|v| v.is_finite() && v.abs() < MAX_PLOTTABLE)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        if lo > hi {
            (lo, hi) = (0.0, 1.0);
        }
        let span = hi - lo;
        if span <= 1e-12 * (lo.abs() + hi.abs()) || span == 0.0 {
            let d = if lo == 0.0 { 1.0 } else { lo.abs() * 0.1 };
            (lo, hi) = (lo - d, hi + d);
        } else {
            // A little air so lines do not run along the frame.
            (lo, hi) = (lo - span * 0.04, hi + span * 0.04);
        }
        let step = nice_step(hi - lo, target.max(2));
        Self {
            lo,
            hi,
            step,
            ticks: ticks_with_step(lo, hi, step),
        }
    }

    /// Widens the range symmetrically to `span`, keeping the tick step.
    fn widen_to(&mut self, span: f64) {
        let extra = (span - (self.hi - self.lo)) / 2.0;
        if extra > 0.0 && extra.is_finite() {
            self.lo -= extra;
            self.hi += extra;
            self.ticks = ticks_with_step(self.lo, self.hi, self.step);
        }
    }

    fn span(&self) -> f64 {
        self.hi - self.lo
    }

    fn max_abs(&self) -> f64 {
        self.lo.abs().max(self.hi.abs())
    }
}

/// A panel's computed axes and plot size.
struct PanelLayout {
    x: Axis,
    y: Axis,
    w: f64,
    h: f64,
}

impl PanelLayout {
    fn new(p: &Panel, w: f64, default_h: f64) -> Self {
        let mut xs = Vec::new();
        let mut ys = Vec::new();
        for l in &p.lines {
            for pt in l.points.iter().filter(|pt| plottable(pt)) {
                xs.push(pt[0]);
                ys.push(pt[1]);
            }
        }
        for m in p.markers.iter().filter(|m| plottable(&m.at)) {
            xs.push(m.at[0]);
            ys.push(m.at[1]);
        }
        for r in &p.rules {
            xs.push(r.x);
        }
        let x_target = ((w / 90.0).round() as usize).clamp(3, 12);
        let mut x = Axis::fit(&xs, p.x_range, x_target);
        if !p.equal_aspect {
            let y_target = ((default_h / 40.0).round() as usize).clamp(3, 10);
            let y = Axis::fit(&ys, p.y_range, y_target);
            return Self {
                x,
                y,
                w,
                h: default_h,
            };
        }
        let mut y = Axis::fit(&ys, p.y_range, x_target);
        // Same step on both axes reads best on a map.
        let step = x.step.max(y.step);
        for a in [&mut x, &mut y] {
            a.step = step;
            a.ticks = ticks_with_step(a.lo, a.hi, step);
        }
        let (h_min, h_max) = (0.4 * w, 1.1 * w);
        let h = w * y.span() / x.span();
        let h = if h > h_max {
            x.widen_to(y.span() * w / h_max);
            h_max
        } else if h < h_min {
            y.widen_to(x.span() * h_min / w);
            h_min
        } else {
            h
        };
        Self { x, y, w, h }
    }

    /// Data → px, for a plot area whose top-left corner is `o`.
    fn to_px(&self, o: [f64; 2], p: [f64; 2]) -> Option<[f64; 2]> {
        if !plottable(&p) {
            return None;
        }
        let px = o[0] + (p[0] - self.x.lo) / self.x.span() * self.w;
        let py = o[1] + self.h - (p[1] - self.y.lo) / self.y.span() * self.h;
        (px.is_finite() && py.is_finite()).then_some([px, py])
    }

    fn write(&self, out: &mut String, p: &Panel, o: [f64; 2], max_points: usize) -> fmt::Result {
        let (w, h) = (self.w, self.h);
        let (right, bottom) = (o[0] + w, o[1] + h);
        writeln!(out, r#"<g class="panel">"#)?;
        writeln!(
            out,
            r#"<text x="{:.1}" y="{:.1}" font-size="13" font-weight="bold">{}</text>"#,
            o[0],
            o[1] - 9.0,
            escape_xml(&p.title)
        )?;
        // Grid and ticks.
        writeln!(
            out,
            r##"<g stroke="#e4e4e4" stroke-width="1" shape-rendering="crispEdges">"##
        )?;
        for &t in &self.x.ticks {
            if let Some([px, _]) = self.to_px(o, [t, self.y.lo]) {
                writeln!(
                    out,
                    r#"<line x1="{px:.1}" y1="{:.1}" x2="{px:.1}" y2="{bottom:.1}"/>"#,
                    o[1]
                )?;
            }
        }
        for &t in &self.y.ticks {
            if let Some([_, py]) = self.to_px(o, [self.x.lo, t]) {
                writeln!(
                    out,
                    r#"<line x1="{:.1}" y1="{py:.1}" x2="{right:.1}" y2="{py:.1}"/>"#,
                    o[0]
                )?;
            }
        }
        writeln!(out, "</g>")?;
        writeln!(out, r##"<g font-size="11" fill="#222222" stroke="none">"##)?;
        for &t in &self.x.ticks {
            if let Some([px, _]) = self.to_px(o, [t, self.y.lo]) {
                writeln!(
                    out,
                    r##"<line x1="{px:.1}" y1="{bottom:.1}" x2="{px:.1}" y2="{:.1}" stroke="#444444"/>"##,
                    bottom + 4.0
                )?;
                writeln!(
                    out,
                    r#"<text class="xtick" x="{px:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
                    bottom + 16.0,
                    format_tick(t, self.x.step, self.x.max_abs())
                )?;
            }
        }
        for &t in &self.y.ticks {
            if let Some([_, py]) = self.to_px(o, [self.x.lo, t]) {
                writeln!(
                    out,
                    r##"<line x1="{:.1}" y1="{py:.1}" x2="{:.1}" y2="{py:.1}" stroke="#444444"/>"##,
                    o[0] - 4.0,
                    o[0]
                )?;
                writeln!(
                    out,
                    r#"<text class="ytick" x="{:.1}" y="{:.1}" text-anchor="end">{}</text>"#,
                    o[0] - 7.0,
                    py + 4.0,
                    format_tick(t, self.y.step, self.y.max_abs())
                )?;
            }
        }
        writeln!(out, "</g>")?;
        // Axis titles.
        writeln!(
            out,
            r#"<text x="{:.1}" y="{:.1}" font-size="12" text-anchor="middle">{}</text>"#,
            o[0] + w / 2.0,
            bottom + 36.0,
            escape_xml(&p.x_label)
        )?;
        let (yx, yy) = (o[0] - 54.0, o[1] + h / 2.0);
        writeln!(
            out,
            r#"<text x="0" y="0" font-size="12" text-anchor="middle" transform="translate({yx:.1} {yy:.1}) rotate(-90)">{}</text>"#,
            escape_xml(&p.y_label)
        )?;
        // Data, clipped to the plot area here rather than by an SVG clipPath, which some
        // renderers (ImageMagick's own) get wrong.
        writeln!(out, r#"<g class="data">"#)?;
        for (i, r) in p.rules.iter().enumerate() {
            let Some([px, _]) = self.to_px(o, [r.x, self.y.lo]) else {
                continue;
            };
            if (o[0]..=right).contains(&px) {
                let colour = escape_xml(&r.colour);
                // Label inside the plot, on the roomier side; stacked if there are several.
                let (lx, anchor) = if px < o[0] + w / 2.0 {
                    (px + 3.0, "start")
                } else {
                    (px - 3.0, "end")
                };
                writeln!(
                    out,
                    r#"<line class="rule" x1="{px:.1}" y1="{:.1}" x2="{px:.1}" y2="{bottom:.1}" stroke="{colour}" stroke-width="1.2" stroke-dasharray="2 3"/>"#,
                    o[1]
                )?;
                writeln!(
                    out,
                    r#"<text x="{lx:.1}" y="{:.1}" font-size="10" fill="{colour}" text-anchor="{anchor}">{}</text>"#,
                    o[1] + 12.0 + 11.0 * (i % 8) as f64,
                    escape_xml(&r.label)
                )?;
            }
        }
        let mut order: Vec<&Line> = p.lines.iter().collect();
        order.sort_by_key(|l| l.layer);
        for line in order {
            self.write_line(out, line, o, max_points)?;
        }
        writeln!(out, "</g>")?;
        let scale = [w / self.x.span(), h / self.y.span()];
        let inside = |q: [f64; 2]| {
            (o[0] - 0.5..=right + 0.5).contains(&q[0])
                && (o[1] - 0.5..=bottom + 0.5).contains(&q[1])
        };
        for m in &p.markers {
            if let Some(at) = self.to_px(o, m.at).filter(|&q| inside(q)) {
                write_marker(
                    out,
                    "marker",
                    at,
                    [scale[0], -scale[1]],
                    m.shape,
                    &escape_xml(&m.colour),
                    m.filled,
                )?;
            }
        }
        writeln!(
            out,
            r##"<rect x="{:.1}" y="{:.1}" width="{w:.1}" height="{h:.1}" fill="none" stroke="#444444" stroke-width="1"/>"##,
            o[0], o[1]
        )?;
        writeln!(out, "</g>")
    }

    fn write_line(&self, out: &mut String, line: &Line, o: [f64; 2], max: usize) -> fmt::Result {
        // The plot area plus a pixel, so lines along the frame stay visible.
        let rect = [
            o[0] - 1.0,
            o[1] - 1.0,
            o[0] + self.w + 1.0,
            o[1] + self.h + 1.0,
        ];
        let mut d = PathData::default();
        let mut prev: Option<[f64; 2]> = None;
        let mut run_len = 0usize;
        for p in decimate(&line.points, max) {
            let Some(cur) = self.to_px(o, p) else {
                d.end_run(prev, run_len, &rect);
                prev = None;
                run_len = 0;
                continue;
            };
            if let Some(a) = prev {
                d.segment(a, cur, &rect);
            }
            prev = Some(cur);
            run_len += 1;
        }
        d.end_run(prev, run_len, &rect);
        if d.text.is_empty() {
            return Ok(());
        }
        write!(
            out,
            r#"<path class="series" data-label="{}" d="{}" fill="none" stroke="{}" stroke-width="{:.1}" stroke-linejoin="round" stroke-linecap="round""#,
            escape_xml(&line.label),
            d.text,
            escape_xml(&line.colour),
            if line.width.is_finite() {
                line.width.clamp(0.2, 10.0)
            } else {
                1.4
            }
        )?;
        if let Some(dash) = line.style.dasharray() {
            write!(out, r#" stroke-dasharray="{dash}""#)?;
        }
        writeln!(out, "/>")
    }
}

/// Builds the `d` attribute of a clipped polyline in px, rounded to 0.1 px.
#[derive(Default)]
struct PathData {
    text: String,
    /// The last point written, if the pen is down there.
    pen: Option<[f64; 2]>,
}

impl PathData {
    fn snap(p: [f64; 2]) -> [f64; 2] {
        [(p[0] * 10.0).round() / 10.0, (p[1] * 10.0).round() / 10.0]
    }

    fn put(&mut self, cmd: char, p: [f64; 2]) {
        let p = Self::snap(p);
        if cmd == 'L' && self.pen == Some(p) {
            return; // No visible change; keeps files small.
        }
        // Writing into a String cannot fail.
        let _ = write!(self.text, "{cmd}{:.1} {:.1}", p[0], p[1]);
        self.pen = Some(p);
    }

    /// Adds the part of segment a→b inside `rect` ([x0, y0, x1, y1]), Liang–Barsky.
    fn segment(&mut self, a: [f64; 2], b: [f64; 2], rect: &[f64; 4]) {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        for (pk, qk) in [
            (-dx, a[0] - rect[0]),
            (dx, rect[2] - a[0]),
            (-dy, a[1] - rect[1]),
            (dy, rect[3] - a[1]),
        ] {
            if pk == 0.0 {
                if qk < 0.0 {
                    self.pen = None;
                    return;
                }
            } else {
                let r = qk / pk;
                if pk < 0.0 {
                    t0 = t0.max(r);
                } else {
                    t1 = t1.min(r);
                }
            }
        }
        if t0 > t1 {
            self.pen = None;
            return;
        }
        let at = |t: f64| [a[0] + t * dx, a[1] + t * dy];
        let start = Self::snap(at(t0));
        if self.pen != Some(start) {
            self.put('M', start);
        }
        self.put('L', at(t1));
        if t1 < 1.0 {
            self.pen = None;
        }
    }

    /// Ends an unbroken run; a run of one point inside `rect` becomes a dot (a zero-length
    /// segment, drawn by the round line cap).
    fn end_run(&mut self, last: Option<[f64; 2]>, run_len: usize, rect: &[f64; 4]) {
        if let (Some(p), 1) = (last, run_len) {
            if (rect[0]..=rect[2]).contains(&p[0]) && (rect[1]..=rect[3]).contains(&p[1]) {
                self.put('M', p);
                self.text.push_str("h0");
            }
        }
        self.pen = None;
    }
}

/// Draws a marker of SVG class `class` centred at `at` (px). `scale` is px per data unit on each axis (y negative,
/// since px grow downwards), used to point [`MarkerShape::Heading`] correctly.
fn write_marker(
    out: &mut String,
    class: &str,
    at: [f64; 2],
    scale: [f64; 2],
    shape: MarkerShape,
    colour: &str,
    filled: bool,
) -> fmt::Result {
    let fill = if filled { colour } else { "white" };
    let [x, y] = at;
    match shape {
        MarkerShape::Circle => writeln!(
            out,
            r#"<circle class="{class}" cx="{x:.1}" cy="{y:.1}" r="4" fill="{fill}" stroke="{colour}" stroke-width="1.3"/>"#
        ),
        MarkerShape::Square => writeln!(
            out,
            r#"<rect class="{class}" x="{:.1}" y="{:.1}" width="7" height="7" fill="{fill}" stroke="{colour}" stroke-width="1.3"/>"#,
            x - 3.5,
            y - 3.5
        ),
        MarkerShape::Cross => writeln!(
            out,
            r#"<path class="{class}" d="M{:.1} {:.1}L{:.1} {:.1}M{:.1} {:.1}L{:.1} {:.1}" stroke="{colour}" stroke-width="2" fill="none"/>"#,
            x - 4.5,
            y - 4.5,
            x + 4.5,
            y + 4.5,
            x - 4.5,
            y + 4.5,
            x + 4.5,
            y - 4.5
        ),
        MarkerShape::Heading(psi) => {
            let psi = if psi.is_finite() { psi } else { 0.0 };
            let (dx, dy) = (psi.cos() * scale[0], psi.sin() * scale[1]);
            let n = (dx * dx + dy * dy).sqrt();
            let (ux, uy) = if n > 0.0 && n.is_finite() {
                (dx / n, dy / n)
            } else {
                (1.0, 0.0)
            };
            let (vx, vy) = (-uy, ux);
            let tip = [x + 10.0 * ux, y + 10.0 * uy];
            let a = [x - 5.0 * ux + 5.0 * vx, y - 5.0 * uy + 5.0 * vy];
            let b = [x - 5.0 * ux - 5.0 * vx, y - 5.0 * uy - 5.0 * vy];
            writeln!(
                out,
                r#"<path class="{class}" d="M{:.1} {:.1}L{:.1} {:.1}L{:.1} {:.1}Z" fill="{fill}" stroke="{colour}" stroke-width="1.2" stroke-linejoin="round"/>"#,
                tip[0], tip[1], a[0], a[1], b[0], b[1]
            )
        }
    }
}

// ---------------------------------------------------------------------------------------
// The paper's figures.
// ---------------------------------------------------------------------------------------

/// Legend text of a lane: the controller's name, and when it diverged.
fn lane_label(l: &LaneResult) -> String {
    match &l.diverged {
        Some(d) => format!("{} (diverged at t = {:.1} s)", l.controller.name(), d.time),
        None => l.controller.name().to_string(),
    }
}

/// One line of `lane` against time, from `f` of each sample (lengths may differ in a
/// hand-made result: the shorter wins).
fn time_line<T>(l: &LaneResult, values: &[T], f: impl Fn(&T) -> f64) -> Line {
    let points = l
        .series
        .t
        .iter()
        .zip(values)
        .map(|(&t, v)| [t, f(v)])
        .collect();
    lane_line(l, points)
}

/// Drawing layer of the reference: on top of everything (it is dashed, so lines under it
/// stay visible).
const REFERENCE_LAYER: i32 = 3;

/// A lane's line: its colour and legend text, on its layer (earlier in the table order is
/// drawn on top: FMFAPC above MFAPC above MFAC above the references).
fn lane_line(l: &LaneResult, points: Vec<[f64; 2]>) -> Line {
    let layer = 2 - l.controller.index() as i32;
    Line::new(lane_label(l), controller_colour(l.controller), points).on_layer(layer)
}

/// The reference of the longest recorded lane, as one line per component.
fn reference_line(r: &RunResult, f: impl Fn(&[f64; 3]) -> f64) -> Option<Line> {
    let lane = r
        .lanes
        .iter()
        .max_by_key(|l| l.series.t.len().min(l.series.reference.len()))?;
    let s = &lane.series;
    if s.t.is_empty() || s.reference.is_empty() {
        return None;
    }
    let points =
        s.t.iter()
            .zip(&s.reference)
            .map(|(&t, v)| [t, f(v)])
            .collect();
    Some(
        Line::new("reference", REFERENCE_COLOUR, points)
            .styled(LineStyle::Dashed)
            .on_layer(REFERENCE_LAYER),
    )
}

/// Run parameters and divergence reasons, for the notes under a title.
fn run_notes(r: &RunResult) -> Vec<String> {
    let c: &Config = &r.config;
    let mut notes = vec![format!(
        "T_s = {} s · measurement delay d = {} s · current {:.2} m/s towards {}° · seed {}",
        c.simulation.sample_time,
        c.delay.seconds,
        c.current.speed,
        c.current.direction_deg,
        c.simulation.seed
    )];
    for l in &r.lanes {
        if let Some(d) = &l.diverged {
            let value = if d.value.abs() < 1e6 {
                format!("{:.3}", d.value)
            } else {
                format!("{:.3e}", d.value)
            };
            notes.push(format!(
                "{} diverged at t = {:.1} s: {} = {value} ({})",
                l.controller.name(),
                d.time,
                d.quantity,
                d.bound
            ));
        }
    }
    notes
}

fn figure(r: &RunResult, what: &str) -> Figure {
    let name = if r.config.name.trim().is_empty() {
        "auvlab run".to_string()
    } else {
        r.config.name.clone()
    };
    let mut f = Figure::new(format!("{name}: {what}"));
    f.notes = run_notes(r);
    f
}

/// Time axis of the run: [0, duration], widened to any recorded sample outside it.
fn time_range(r: &RunResult) -> Option<[f64; 2]> {
    let mut lo: f64 = 0.0;
    let mut hi = r.config.duration();
    for l in &r.lanes {
        for &t in l.series.t.iter().filter(|t| t.is_finite()) {
            lo = lo.min(t);
            hi = hi.max(t);
        }
    }
    (hi.is_finite() && hi > lo).then_some([lo, hi])
}

/// Rules at the divergence time of each diverged lane.
fn divergence_rules(r: &RunResult) -> Vec<Rule> {
    r.lanes
        .iter()
        .filter_map(|l| {
            l.diverged.as_ref().map(|d| Rule {
                x: d.time,
                colour: controller_colour(l.controller),
                label: format!("{} diverged", l.controller.name()),
            })
        })
        .collect()
}

/// Panels of three time series: for each `(title, y label, component)` one panel with the
/// reference (if `with_reference`) and every lane; `scale` converts the stored unit.
fn time_panels(
    r: &RunResult,
    specs: &[(&str, &str, usize, f64)],
    values: impl Fn(&LaneResult) -> &[[f64; 3]],
    with_reference: bool,
) -> Vec<Panel> {
    let x_range = time_range(r);
    specs
        .iter()
        .map(|&(title, y_label, i, scale)| {
            let mut p = Panel::new(title, "t (s)", y_label);
            p.x_range = x_range;
            p.rules = divergence_rules(r);
            if with_reference {
                p.lines.extend(reference_line(r, |v| v[i] * scale));
            }
            for l in &r.lanes {
                p.lines.push(time_line(l, values(l), |v| v[i] * scale));
            }
            p
        })
        .collect()
}

/// Figure 1a / 3a: the x–y paths of every controller over the reference.
///
/// Inertial frame, x to the right and y up, both in m, equal scale. The reference is the
/// waypoint polyline (black, dashed) with the waypoints as hollow squares; each controller's
/// true path η = (x, y) is drawn in its colour, with a triangle at its final pose pointing along
/// its final heading ψ.
pub fn paths_svg(r: &RunResult) -> String {
    let mut f = figure(r, "x–y tracking paths");
    f.width = 760.0;
    let mut p = Panel::new("(a) Tracking paths", "x (m)", "y (m)");
    p.equal_aspect = true;
    let wps = &r.config.trajectory.waypoints;
    p.lines.push(
        Line::new(
            "reference",
            REFERENCE_COLOUR,
            wps.iter().map(|w| [w.x, w.y]).collect(),
        )
        .styled(LineStyle::Dashed)
        .on_layer(REFERENCE_LAYER),
    );
    for l in &r.lanes {
        let points = l.series.eta.iter().map(|e| [e[0], e[1]]).collect();
        p.lines.push(lane_line(l, points));
    }
    for w in wps {
        p.markers.push(Marker {
            at: [w.x, w.y],
            shape: MarkerShape::Square,
            colour: REFERENCE_COLOUR.into(),
            filled: false,
            legend: Some("waypoint".into()),
        });
    }
    for l in &r.lanes {
        // The last pose that can be drawn (a diverged series may end in NaN).
        if let Some(e) = l.series.eta.iter().rev().find(|e| plottable(&[e[0], e[1]])) {
            p.markers.push(Marker {
                at: [e[0], e[1]],
                shape: MarkerShape::Heading(e[2]),
                colour: controller_colour(l.controller),
                filled: true,
                legend: Some("final pose (points along ψ)".into()),
            });
        }
    }
    f.panels.push(p);
    f.to_svg()
}

/// Figure 1b–d / 3b–d: the control outputs x (m), y (m) and yaw ψ (°, continuous) of every
/// controller against time (s), with the reference x_d, y_d and path heading ψ_d dashed.
pub fn outputs_svg(r: &RunResult) -> String {
    let mut f = figure(r, "control outputs");
    let deg = 180.0 / std::f64::consts::PI;
    f.panels = time_panels(
        r,
        &[
            ("(b) x position", "x (m)", 0, 1.0),
            ("(c) y position", "y (m)", 1, 1.0),
            ("(d) Yaw", "ψ (°)", 2, deg),
        ],
        |l| &l.series.eta,
        true,
    );
    f.to_svg()
}

/// Figure 1e–g / 3e–g: the commanded control inputs F_u (N), F_v (N) and M_r (N·m) of every
/// controller against time (s), as sent to the actuators (after saturation, before any
/// actuation delay).
pub fn inputs_svg(r: &RunResult) -> String {
    let mut f = figure(r, "control inputs");
    f.panels = time_panels(
        r,
        &[
            ("(e) Surge force", "F_u (N)", 0, 1.0),
            ("(f) Sway force", "F_v (N)", 1, 1.0),
            ("(g) Yaw moment", "M_r (N·m)", 2, 1.0),
        ],
        |l| &l.series.tau,
        false,
    );
    f.to_svg()
}

/// Figure 2a / 4a: the nine elements φ_ij of the estimated pseudo-Jacobian matrix Φ̂(k) of
/// every controller against time (s), one small panel each in a 3 × 3 grid laid out like
/// the matrix. Row i is the output (u, v, r), column j the input (F_u, F_v, M_r); the values
/// are in the controllers' normalised units (ν ⊘ ν_s per τ ⊘ τ_s, dimensionless).
pub fn pjm_svg(r: &RunResult) -> String {
    let mut f = figure(r, "estimated PJM Φ(k)");
    f.width = 1050.0;
    f.columns = 3;
    f.plot_height = 150.0;
    let outputs = ["u", "v", "r"];
    let inputs = ["F_u", "F_v", "M_r"];
    let x_range = time_range(r);
    for i in 0..3 {
        for j in 0..3 {
            // Plain-text subscripts: not every SVG renderer has fonts with ₁₂₃.
            let title = format!("φ_{}{}: {} per {}", i + 1, j + 1, outputs[i], inputs[j]);
            let mut p = Panel::new(title, "t (s)", "normalised (–)");
            p.x_range = x_range;
            p.rules = divergence_rules(r);
            for l in r.lanes.iter().filter(|l| !l.series.phi.is_empty()) {
                p.lines.push(time_line(l, &l.series.phi, |v| v[3 * i + j]));
            }
            f.panels.push(p);
        }
    }
    f.to_svg()
}

/// Figure 2b–d / 4b–d: the tracking errors x_d − x (m), y_d − y (m) and the wrapped yaw
/// error ψ_d − ψ (°, in ±180°) of every controller against time (s).
pub fn errors_svg(r: &RunResult) -> String {
    let mut f = figure(r, "tracking errors");
    let deg = 180.0 / std::f64::consts::PI;
    for l in &r.lanes {
        let m = &l.metrics;
        f.notes.push(format!(
            "{}: MAD x {:.3} m, y {:.3} m, yaw {:.3}° over {} samples",
            l.controller.name(),
            m.x.mad,
            m.y.mad,
            m.yaw.mad,
            m.samples
        ));
    }
    f.panels = time_panels(
        r,
        &[
            ("(b) x error", "x_d − x (m)", 0, 1.0),
            ("(c) y error", "y_d − y (m)", 1, 1.0),
            ("(d) Yaw error", "ψ_d − ψ (°)", 2, deg),
        ],
        |l| &l.series.error,
        false,
    );
    f.to_svg()
}

/// All five figures of a run as `(file name, SVG)`: `paths.svg`, `outputs.svg`,
/// `inputs.svg`, `pjm.svg`, `errors.svg`.
pub fn figure_set(r: &RunResult) -> Vec<(String, String)> {
    vec![
        ("paths.svg".to_string(), paths_svg(r)),
        ("outputs.svg".to_string(), outputs_svg(r)),
        ("inputs.svg".to_string(), inputs_svg(r)),
        ("pjm.svg".to_string(), pjm_svg(r)),
        ("errors.svg".to_string(), errors_svg(r)),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_nice() {
        let (step, t) = nice_ticks(0.0, 60.0, 6);
        assert_eq!(step, 10.0);
        assert_eq!(t, vec![0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0]);
        let (step, t) = nice_ticks(-0.013, 0.021, 3);
        assert!((step - 0.01).abs() < 1e-15, "{step}");
        assert_eq!(t, vec![-0.01, 0.0, 0.01, 0.02]);
        let (step, t) = nice_ticks(-0.013, 0.021, 5);
        assert!((step - 0.005).abs() < 1e-15, "{step}");
        assert_eq!(t.len(), 7);
        assert!(nice_ticks(1.0, 1.0, 5).1.is_empty());
        assert!(nice_ticks(f64::NAN, 1.0, 5).1.is_empty());
    }

    #[test]
    fn tick_labels() {
        assert_eq!(format_tick(-20.0, 10.0, 60.0), "−20");
        assert_eq!(format_tick(0.25, 0.05, 1.0), "0.25");
        assert_eq!(format_tick(1e-17, 0.1, 1.0), "0");
        assert_eq!(format_tick(2_000_000.0, 1e6, 3e6), "2e6");
    }

    #[test]
    fn escaping() {
        assert_eq!(
            escape_xml(r#"a<b & "c"'"#),
            "a&lt;b &amp; &quot;c&quot;&apos;"
        );
    }
}
