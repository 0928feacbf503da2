//! The SVG line-plot writer: a [`Figure`] is a title, notes, one legend and a grid of
//! [`Panel`]s, each with axes, [`Line`](super::Line)s, [`Marker`](super::Marker)s and
//! vertical [`Rule`](super::Rule)s, all in data units; [`Figure::to_svg`] lays them out and
//! writes the document.
//!
//! The output is plain SVG 1.1 with presentation attributes only (no CSS, no scripts, no
//! external resources), so browsers, Inkscape and ImageMagick all render it. Every number
//! written is finite: points that are NaN, infinite or absurdly large (|v| ≥ 1e150) break the
//! line instead. Long lines are thinned by [`decimate`](super::decimate) to
//! [`Figure::max_points`]. Nothing here knows about runs or controllers.

use super::elements::Panel;
use super::legend::{legend_entries, write_legend};
use super::panel::{Margins, PanelLayout};
use super::xml::escape_xml;
use crate::text::Text as SvgText;

/// Most points kept per line by the figure builders (see [`decimate`](super::decimate)).
pub const MAX_POINTS: usize = 1500;

/// Font list of all text.
const FONT: &str = "DejaVu Sans, Helvetica, Arial, sans-serif";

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
        // Out-of-range sizes fall back to the defaults.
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
        // The document's height is known only once the header and panels are laid out.
        let mut header = SvgText::default();
        let header_h = self.write_header(&mut header, width);
        let mut body = SvgText::default();
        let bottom = self.write_panels(&mut body, width, plot_h, header_h);
        let mut out = SvgText::default();
        self.write_document(&mut out, width, (bottom + 6.0).ceil(), [header, body]);
        out.into_string()
    }

    /// Writes the title, the notes and the legend (flowing, wrapped to `width` px); returns
    /// the header's height in px.
    fn write_header(&self, out: &mut SvgText, width: f64) -> f64 {
        let mut y = 26.0;
        writeln!(
            out,
            r#"<text x="{:.1}" y="{y:.1}" font-size="16" font-weight="bold" text-anchor="middle">{}</text>"#,
            width / 2.0,
            escape_xml(&self.title)
        );
        for note in &self.notes {
            y += 16.0;
            writeln!(
                out,
                r##"<text x="{:.1}" y="{y:.1}" font-size="11.5" fill="#333333" text-anchor="middle">{}</text>"##,
                width / 2.0,
                escape_xml(note)
            );
        }
        let entries = legend_entries(&self.panels);
        if !entries.is_empty() {
            y = write_legend(out, &entries, width, y);
        }
        y + 10.0
    }

    /// Writes the panels in a grid of `width` px, plot areas `plot_h` px high (unless equal
    /// aspect), starting `top` px down; returns the bottom of the last row in px.
    fn write_panels(&self, out: &mut SvgText, width: f64, plot_h: f64, top: f64) -> f64 {
        let columns = self.columns.clamp(1, 12);
        let cell_w = width / columns as f64;
        let margin = Margins::default();
        let plot_w = (cell_w - margin.left - margin.right).max(40.0);
        let layouts: Vec<PanelLayout> = self
            .panels
            .iter()
            .map(|p| PanelLayout::new(p, plot_w, plot_h))
            .collect();
        let mut top = top;
        for (layouts, panels) in layouts.chunks(columns).zip(self.panels.chunks(columns)) {
            let row_h = layouts
                .iter()
                .map(|l| margin.top + l.h + margin.bottom)
                .fold(0.0, f64::max);
            for (col, (layout, panel)) in layouts.iter().zip(panels).enumerate() {
                let origin = [col as f64 * cell_w + margin.left, top + margin.top];
                layout.write(out, panel, origin, self.max_points.max(6));
            }
            top += row_h;
        }
        top
    }

    /// Writes the document of size `width` × `height` px around its `parts`.
    fn write_document(&self, out: &mut SvgText, width: f64, height: f64, parts: [SvgText; 2]) {
        writeln!(out, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
        writeln!(
            out,
            r#"<svg xmlns="http://www.w3.org/2000/svg" version="1.1" width="{w}" height="{height}" viewBox="0 0 {w} {height}" font-family="{FONT}">"#,
            w = width.ceil()
        );
        writeln!(out, "<title>{}</title>", escape_xml(&self.title));
        writeln!(
            out,
            r#"<rect x="0" y="0" width="{}" height="{height}" fill="white" stroke="none"/>"#,
            width.ceil()
        );
        for part in parts {
            out.push_str(part.as_str());
        }
        writeln!(out, "</svg>");
    }
}
