//! Drawing one panel of an SVG figure: its layout (axes fitted to the data, equal aspect
//! for x–y paths), grid, ticks, axis titles, rules, lines clipped to the plot area, markers
//! and frame. Pixel coordinates: origin at the top left of the document, y down, rounded to
//! 0.1 px.

use super::axis::{format_tick, ticks_with_step, Axis};
use super::decimation::{decimate, plottable};
use super::elements::{Line, Panel};
use super::marker::write_marker;
use super::path::clipped_polyline;
use super::xml::escape_xml;
use crate::text::Text as SvgText;

/// Space around each plot area inside its grid cell, px.
pub(super) struct Margins {
    /// Left of the plot area: tick labels and the y axis title.
    pub(super) left: f64,
    /// Right of the plot area.
    pub(super) right: f64,
    /// Above the plot area: the panel title.
    pub(super) top: f64,
    /// Below the plot area: tick labels and the x axis title.
    pub(super) bottom: f64,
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

/// A panel's computed axes and plot size.
pub(super) struct PanelLayout {
    /// Horizontal axis.
    x: Axis,
    /// Vertical axis.
    y: Axis,
    /// Width of the plot area in px.
    w: f64,
    /// Height of the plot area in px.
    pub(super) h: f64,
}

impl PanelLayout {
    /// Axes fitted to everything `p` draws, for a plot area `w` px wide and `default_h` px
    /// high; an equal-aspect panel picks its own height (0.4 to 1.1 times `w`) and widens
    /// one axis to keep the scales equal.
    pub(super) fn new(p: &Panel, w: f64, default_h: f64) -> Self {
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

    /// Writes panel `p` with its plot area's top-left corner at `o` (px), each line thinned
    /// to `max_points`.
    pub(super) fn write(&self, out: &mut SvgText, p: &Panel, o: [f64; 2], max_points: usize) {
        writeln!(out, r#"<g class="panel">"#);
        writeln!(
            out,
            r#"<text x="{:.1}" y="{:.1}" font-size="13" font-weight="bold">{}</text>"#,
            o[0],
            o[1] - 9.0,
            escape_xml(&p.title)
        );
        self.write_grid(out, o);
        self.write_ticks(out, o);
        self.write_axis_titles(out, p, o);
        // Data, clipped to the plot area here rather than by an SVG clipPath, which some
        // renderers (ImageMagick's own) get wrong.
        writeln!(out, r#"<g class="data">"#);
        self.write_rules(out, p, o);
        let mut order: Vec<&Line> = p.lines.iter().collect();
        order.sort_by_key(|l| l.layer);
        for line in order {
            self.write_line(out, line, o, max_points);
        }
        writeln!(out, "</g>");
        self.write_markers(out, p, o);
        writeln!(
            out,
            r##"<rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="none" stroke="#444444" stroke-width="1"/>"##,
            o[0], o[1], self.w, self.h
        );
        writeln!(out, "</g>");
    }

    /// Each drawable x tick as (value, px along the plot's bottom edge).
    fn x_ticks_px(&self, o: [f64; 2]) -> Vec<(f64, f64)> {
        let px = |&t: &f64| self.to_px(o, [t, self.y.lo]).map(|[px, _]| (t, px));
        self.x.ticks.iter().filter_map(px).collect()
    }

    /// Each drawable y tick as (value, px along the plot's left edge).
    fn y_ticks_px(&self, o: [f64; 2]) -> Vec<(f64, f64)> {
        let py = |&t: &f64| self.to_px(o, [self.x.lo, t]).map(|[_, py]| (t, py));
        self.y.ticks.iter().filter_map(py).collect()
    }

    /// Light grid lines across the plot area at every tick.
    fn write_grid(&self, out: &mut SvgText, o: [f64; 2]) {
        let (right, bottom) = (o[0] + self.w, o[1] + self.h);
        writeln!(
            out,
            r##"<g stroke="#e4e4e4" stroke-width="1" shape-rendering="crispEdges">"##
        );
        for (_, px) in self.x_ticks_px(o) {
            writeln!(
                out,
                r#"<line x1="{px:.1}" y1="{:.1}" x2="{px:.1}" y2="{bottom:.1}"/>"#,
                o[1]
            );
        }
        for (_, py) in self.y_ticks_px(o) {
            writeln!(
                out,
                r#"<line x1="{:.1}" y1="{py:.1}" x2="{right:.1}" y2="{py:.1}"/>"#,
                o[0]
            );
        }
        writeln!(out, "</g>");
    }

    /// Tick marks outside the frame and their labels.
    fn write_ticks(&self, out: &mut SvgText, o: [f64; 2]) {
        let bottom = o[1] + self.h;
        writeln!(out, r##"<g font-size="11" fill="#222222" stroke="none">"##);
        for (t, px) in self.x_ticks_px(o) {
            writeln!(
                out,
                r##"<line x1="{px:.1}" y1="{bottom:.1}" x2="{px:.1}" y2="{:.1}" stroke="#444444"/>"##,
                bottom + 4.0
            );
            writeln!(
                out,
                r#"<text class="xtick" x="{px:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
                bottom + 16.0,
                format_tick(t, self.x.step, self.x.max_abs())
            );
        }
        for (t, py) in self.y_ticks_px(o) {
            writeln!(
                out,
                r##"<line x1="{:.1}" y1="{py:.1}" x2="{:.1}" y2="{py:.1}" stroke="#444444"/>"##,
                o[0] - 4.0,
                o[0]
            );
            writeln!(
                out,
                r#"<text class="ytick" x="{:.1}" y="{:.1}" text-anchor="end">{}</text>"#,
                o[0] - 7.0,
                py + 4.0,
                format_tick(t, self.y.step, self.y.max_abs())
            );
        }
        writeln!(out, "</g>");
    }

    /// The x axis title under the tick labels and the y axis title, turned, left of them.
    fn write_axis_titles(&self, out: &mut SvgText, p: &Panel, o: [f64; 2]) {
        writeln!(
            out,
            r#"<text x="{:.1}" y="{:.1}" font-size="12" text-anchor="middle">{}</text>"#,
            o[0] + self.w / 2.0,
            o[1] + self.h + 36.0,
            escape_xml(&p.x_label)
        );
        let (yx, yy) = (o[0] - 54.0, o[1] + self.h / 2.0);
        writeln!(
            out,
            r#"<text x="0" y="0" font-size="12" text-anchor="middle" transform="translate({yx:.1} {yy:.1}) rotate(-90)">{}</text>"#,
            escape_xml(&p.y_label)
        );
    }

    /// The vertical rules inside the x range, each with its label inside the plot on the
    /// roomier side (stacked if there are several).
    fn write_rules(&self, out: &mut SvgText, p: &Panel, o: [f64; 2]) {
        let (right, bottom) = (o[0] + self.w, o[1] + self.h);
        for (i, r) in p.rules.iter().enumerate() {
            let Some([px, _]) = self.to_px(o, [r.x, self.y.lo]) else {
                continue;
            };
            if !(o[0]..=right).contains(&px) {
                continue;
            }
            let colour = escape_xml(&r.colour);
            let (lx, anchor) = if px < o[0] + self.w / 2.0 {
                (px + 3.0, "start")
            } else {
                (px - 3.0, "end")
            };
            writeln!(
                out,
                r#"<line class="rule" x1="{px:.1}" y1="{:.1}" x2="{px:.1}" y2="{bottom:.1}" stroke="{colour}" stroke-width="1.2" stroke-dasharray="2 3"/>"#,
                o[1]
            );
            writeln!(
                out,
                r#"<text x="{lx:.1}" y="{:.1}" font-size="10" fill="{colour}" text-anchor="{anchor}">{}</text>"#,
                o[1] + 12.0 + 11.0 * (i % 8) as f64,
                escape_xml(&r.label)
            );
        }
    }

    /// The markers whose centre is inside the plot area (give or take half a pixel).
    fn write_markers(&self, out: &mut SvgText, p: &Panel, o: [f64; 2]) {
        let (right, bottom) = (o[0] + self.w, o[1] + self.h);
        let scale = [self.w / self.x.span(), self.h / self.y.span()];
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
                );
            }
        }
    }

    /// One line, thinned to `max` points and clipped to the plot area; nothing when no part
    /// of it is inside.
    fn write_line(&self, out: &mut SvgText, line: &Line, o: [f64; 2], max: usize) {
        // The plot area plus a pixel, so lines along the frame stay visible.
        let rect = [
            o[0] - 1.0,
            o[1] - 1.0,
            o[0] + self.w + 1.0,
            o[1] + self.h + 1.0,
        ];
        let points = decimate(&line.points, max)
            .into_iter()
            .map(|p| self.to_px(o, p));
        let d = clipped_polyline(points, &rect);
        if d.is_empty() {
            return;
        }
        write!(
            out,
            r#"<path class="series" data-label="{}" d="{}" fill="none" stroke="{}" stroke-width="{:.1}" stroke-linejoin="round" stroke-linecap="round""#,
            escape_xml(&line.label),
            d.as_str(),
            escape_xml(&line.colour),
            if line.width.is_finite() {
                line.width.clamp(0.2, 10.0)
            } else {
                1.4
            }
        );
        if let Some(dash) = line.style.dasharray() {
            write!(out, r#" stroke-dasharray="{dash}""#);
        }
        writeln!(out, "/>");
    }
}
