//! The legend of a figure: one entry per distinct line label and marker legend text, each
//! with a 24 px swatch, laid out in centred rows that wrap at the document width.

use super::elements::{LineStyle, MarkerShape, Panel};
use super::marker::write_marker;
use super::xml::escape_xml;
use crate::text::Text as SvgText;

/// What an entry's swatch shows.
#[derive(Clone, Debug)]
enum Swatch {
    /// A short line of this style and width (px).
    Line(LineStyle, f64),
    /// A marker of this shape, filled or not.
    Marker(MarkerShape, bool),
}

/// One legend entry.
#[derive(Clone, Debug)]
pub(super) struct LegendEntry {
    /// Text beside the swatch (unescaped).
    label: String,
    /// Swatch colour (unescaped).
    colour: String,
    /// Swatch.
    swatch: Swatch,
}

/// The entries of `panels`, in order: every line label first, then every marker legend
/// text, each once (empty labels left out).
pub(super) fn legend_entries(panels: &[Panel]) -> Vec<LegendEntry> {
    let mut entries: Vec<LegendEntry> = Vec::new();
    let mut add = |e: LegendEntry| {
        if !e.label.is_empty() && !entries.iter().any(|x| x.label == e.label) {
            entries.push(e);
        }
    };
    for l in panels.iter().flat_map(|p| &p.lines) {
        add(LegendEntry {
            label: l.label.clone(),
            colour: l.colour.clone(),
            swatch: Swatch::Line(l.style, l.width),
        });
    }
    for m in panels.iter().flat_map(|p| &p.markers) {
        if let Some(label) = &m.legend {
            // One entry per text; grey when markers of several colours share it.
            let mixed = panels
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
    entries
}

/// Approximate width in px of `text` at `size` px (no font metrics available).
fn text_width(text: &str, size: f64) -> f64 {
    text.chars().count() as f64 * size * 0.58
}

/// The entries in rows, each entry with its width in px, so that no row but one of a
/// single entry is wider than `width` less 40 px.
fn legend_rows(entries: &[LegendEntry], width: f64) -> Vec<Vec<(&LegendEntry, f64)>> {
    let mut rows: Vec<Vec<(&LegendEntry, f64)>> = vec![Vec::new()];
    let mut row_w = 0.0;
    for e in entries {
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
    rows
}

/// Writes the legend of `entries` (not empty) in centred rows of a document `width` px
/// wide, below `y` (px); returns the baseline of the last row.
pub(super) fn write_legend(out: &mut SvgText, entries: &[LegendEntry], width: f64, y: f64) -> f64 {
    let mut y = y + 8.0;
    writeln!(out, r#"<g class="legend" font-size="12">"#);
    for row in legend_rows(entries, width) {
        y += 18.0;
        let total: f64 = row.iter().map(|(_, w)| w).sum();
        let mut x = (width - total) / 2.0;
        for (e, w) in row {
            e.write_swatch(out, x, y - 4.0);
            writeln!(
                out,
                r#"<text x="{:.1}" y="{y:.1}">{}</text>"#,
                x + 30.0,
                escape_xml(&e.label)
            );
            x += w;
        }
    }
    writeln!(out, "</g>");
    y
}

impl LegendEntry {
    /// Draws the 24 px swatch starting at (x, y centre).
    fn write_swatch(&self, out: &mut SvgText, x: f64, y: f64) {
        let colour = escape_xml(&self.colour);
        match self.swatch {
            Swatch::Line(style, w) => {
                write!(
                    out,
                    r#"<line x1="{x:.1}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="{colour}" stroke-width="{:.1}""#,
                    x + 24.0,
                    w.clamp(0.5, 4.0) + 0.6
                );
                if let Some(d) = style.dasharray() {
                    write!(out, r#" stroke-dasharray="{d}""#);
                }
                writeln!(out, "/>");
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
                );
            }
        }
    }
}
