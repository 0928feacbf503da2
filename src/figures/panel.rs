//! Drawing one panel of an SVG figure: its layout (axes fitted to the data, equal aspect
//! for x–y paths), grid, ticks, axis titles, rules, lines clipped to the plot area, markers
//! and frame. Pixel coordinates: origin at the top left of the document, y down, rounded to
//! 0.1 px.

use std::fmt::{self, Write as _};

use super::axis::{format_tick, ticks_with_step, Axis};
use super::decimation::{decimate, plottable};
use super::svg::{escape_xml, Line, MarkerShape, Panel};

/// Space around each plot area inside its grid cell, px.
pub(super) struct Margins {
    pub(super) left: f64,
    pub(super) right: f64,
    pub(super) top: f64,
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
    x: Axis,
    y: Axis,
    w: f64,
    /// Height of the plot area in px.
    pub(super) h: f64,
}

impl PanelLayout {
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

    pub(super) fn write(
        &self,
        out: &mut String,
        p: &Panel,
        o: [f64; 2],
        max_points: usize,
    ) -> fmt::Result {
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
pub(super) fn write_marker(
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
