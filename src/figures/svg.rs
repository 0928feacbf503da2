//! The SVG line-plot writer: a [`Figure`] is a title, notes, one legend and a grid of
//! [`Panel`]s, each with axes, [`Line`]s, [`Marker`]s and vertical [`Rule`]s, all in data
//! units; [`Figure::to_svg`] lays them out and writes the document.
//!
//! The output is plain SVG 1.1 with presentation attributes only (no CSS, no scripts, no
//! external resources), so browsers, Inkscape and ImageMagick all render it. Every number
//! written is finite: points that are NaN, infinite or absurdly large (|v| ≥ 1e150) break the
//! line instead. Long lines are thinned by [`decimate`](super::decimate) to
//! [`Figure::max_points`]. Nothing here knows about runs or controllers.

use std::fmt::{self, Write as _};

use super::panel::{write_marker, Margins, PanelLayout};

/// Most points kept per line by the figure builders (see [`decimate`](super::decimate)).
pub const MAX_POINTS: usize = 1500;

/// Font list of all text.
const FONT: &str = "DejaVu Sans, Helvetica, Arial, sans-serif";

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
    pub(super) fn dasharray(self) -> Option<&'static str> {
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
    /// Most points per line (see [`decimate`](super::decimate)).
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escaping() {
        assert_eq!(
            escape_xml(r#"a<b & "c"'"#),
            "a&lt;b &amp; &quot;c&quot;&apos;"
        );
    }
}
