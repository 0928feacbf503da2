//! The `d` attribute of a polyline in px: segments clipped to a rectangle (Liang–Barsky),
//! coordinates rounded to 0.1 px, repeated points left out, lone points drawn as dots.

use crate::text::Text as SvgText;

/// The `d` attribute of the polyline through `points` (px, in order; `None` lifts the pen)
/// clipped to `rect` ([x0, y0, x1, y1]); empty when nothing of it is inside.
pub(super) fn clipped_polyline(
    points: impl IntoIterator<Item = Option<[f64; 2]>>,
    rect: &[f64; 4],
) -> SvgText {
    let mut d = PathData::default();
    let mut prev: Option<[f64; 2]> = None;
    let mut run_len = 0usize;
    for p in points {
        let Some(cur) = p else {
            d.end_run(prev, run_len, rect);
            prev = None;
            run_len = 0;
            continue;
        };
        if let Some(a) = prev {
            d.segment(a, cur, rect);
        }
        prev = Some(cur);
        run_len += 1;
    }
    d.end_run(prev, run_len, rect);
    d.text
}

/// Builds the `d` attribute of a clipped polyline in px, rounded to 0.1 px.
#[derive(Default)]
struct PathData {
    /// The `d` attribute so far.
    text: SvgText,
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
        write!(self.text, "{cmd}{:.1} {:.1}", p[0], p[1]);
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
