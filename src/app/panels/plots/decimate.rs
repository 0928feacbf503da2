//! Curves reduced to the points a plot's pixels can show (issue 30): the dashboard draws
//! every plot every frame, and a PJM tab of nine plots with ~4,200 samples a line spent
//! most of its frame on points that fell on the same pixels.
//!
//! A time series ([`reduce_series`]) is cut into the plot's columns of physical pixels, and
//! each column keeps its first, smallest, largest and last sample, in sample order: the
//! polyline passes through the same pixels as the full one (a one-sample spike included),
//! and it joins neighbouring columns by segments between neighbouring samples. The samples
//! left and right of the shown x range make one column on each side, so the bounding box,
//! which the plot fits its automatic bounds to, is that of the full series.
//!
//! Then both a time series and an x–y path ([`reduce_path`]) lose the points that lie
//! within [`TOLERANCE_PX`] on screen of the line between the points kept around them
//! (Ramer–Douglas–Peucker in pixels), except the ends of every unbroken run and the points
//! where x and y are smallest and largest (the bounding box again).
//!
//! Every point kept is a real sample, so a read-out of one is true. A sample with a
//! non-finite or huge (≥ 1e150) coordinate breaks the line: one [`BREAK`] between the runs
//! around it, never leading, trailing or repeated. No egui types: the functions are plain
//! and tested here; the plots cache what they return (see `plot.rs`).

/// Largest distance (physical pixels) on screen between a dropped point and the line drawn
/// past it.
pub const TOLERANCE_PX: f64 = 0.5;

/// The break marker between two unbroken runs: both coordinates NaN (egui_plot lifts the
/// pen there).
pub const BREAK: [f64; 2] = [f64::NAN, f64::NAN];

/// Coordinates at or beyond this magnitude break the line like NaN, as in the SVG figures.
const MAX_PLOTTABLE: f64 = 1e150;

/// Whether a point can be drawn: both coordinates finite and below 1e150 in magnitude.
pub fn plottable(p: &[f64; 2]) -> bool {
    p.iter().all(|v| v.is_finite() && v.abs() < MAX_PLOTTABLE)
}

/// What a plot shows: its x and y ranges (data units, `[min, max]`) and its size on screen
/// (physical pixels, `[width, height]`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Window {
    /// Shown x range, data units.
    pub x: [f64; 2],
    /// Shown y range, data units.
    pub y: [f64; 2],
    /// Width and height of the plot area, physical pixels.
    pub pixels: [f64; 2],
}

impl Window {
    /// Whether the window can map data to pixels: finite, non-empty ranges and at least one
    /// pixel each way (a plot's first frame has no bounds yet).
    pub fn usable(&self) -> bool {
        let range = |r: [f64; 2]| r[0].is_finite() && r[1].is_finite() && r[1] > r[0];
        range(self.x) && range(self.y) && self.pixels.iter().all(|p| p.is_finite() && *p >= 1.0)
    }

    /// Physical pixels per data unit, along x and y.
    fn scale(&self) -> [f64; 2] {
        [
            self.pixels[0] / (self.x[1] - self.x[0]),
            self.pixels[1] / (self.y[1] - self.y[0]),
        ]
    }

    /// The number of pixel columns (at least one).
    fn columns(&self) -> i64 {
        self.pixels[0].ceil().max(1.0) as i64
    }

    /// The pixel column of `x`: −1 left of the window, [`Window::columns`] right of it.
    #[cfg(test)]
    fn column_of(&self, x: f64) -> i64 {
        self.column_finder()(x)
    }

    /// [`Window::column_of`] with its divisions done once, for a pass over many samples.
    fn column_finder(&self) -> impl Fn(f64) -> i64 {
        let (columns, [x0, x1], per_unit) = (self.columns(), self.x, self.scale()[0]);
        move |x| {
            if x < x0 {
                -1
            } else if x > x1 {
                columns
            } else {
                (((x - x0) * per_unit).floor() as i64).min(columns - 1)
            }
        }
    }
}

/// The samples `sample(0)`, …, `sample(n − 1)` of a time series (x = time, never
/// decreasing) reduced for `window`: at most four per pixel column (two more for the parts
/// outside the window), then thinned to [`TOLERANCE_PX`]. An unusable window (no bounds
/// yet) leaves every plottable sample. `sample` is called once per index.
pub fn reduce_series(
    n: usize,
    sample: impl Fn(usize) -> [f64; 2],
    window: &Window,
) -> Vec<[f64; 2]> {
    if !window.usable() {
        return plottable_runs(n, sample);
    }
    simplify(&by_columns(n, sample, window), window)
}

/// The points `point(0)`, …, `point(n − 1)` of an x–y path thinned to [`TOLERANCE_PX`] in
/// `window` (all plottable ones if it is unusable).
pub fn reduce_path(n: usize, point: impl Fn(usize) -> [f64; 2], window: &Window) -> Vec<[f64; 2]> {
    let runs = plottable_runs(n, point);
    if !window.usable() {
        return runs;
    }
    simplify(&runs, window)
}

/// The plottable points among the first `n`, with a [`BREAK`] for each gap between two.
fn plottable_runs(n: usize, point: impl Fn(usize) -> [f64; 2]) -> Vec<[f64; 2]> {
    let mut out = Vec::with_capacity(n);
    let mut gap = false;
    for p in (0..n).map(point) {
        if !plottable(&p) {
            gap = !out.is_empty();
        } else {
            if std::mem::take(&mut gap) {
                out.push(BREAK);
            }
            out.push(p);
        }
    }
    out
}

/// The samples of one pixel column (one unbroken stretch of it) that fix its look: index
/// and point of the first, the smallest and largest y (first occurrences) and the last.
struct Column {
    index: i64,
    first: (usize, [f64; 2]),
    min: (usize, [f64; 2]),
    max: (usize, [f64; 2]),
    last: (usize, [f64; 2]),
}

impl Column {
    fn new(index: i64, i: usize, p: [f64; 2]) -> Self {
        Column {
            index,
            first: (i, p),
            min: (i, p),
            max: (i, p),
            last: (i, p),
        }
    }

    fn add(&mut self, i: usize, p: [f64; 2]) {
        if p[1] < self.min.1[1] {
            self.min = (i, p);
        }
        if p[1] > self.max.1[1] {
            self.max = (i, p);
        }
        self.last = (i, p);
    }

    /// Appends the kept samples to `out` in sample order, each once.
    fn push_to(self, out: &mut Vec<[f64; 2]>) {
        let mut kept = [self.first, self.min, self.max, self.last];
        kept.sort_unstable_by_key(|k| k.0);
        let mut previous = usize::MAX;
        for (i, p) in kept {
            if i != previous {
                out.push(p);
                previous = i;
            }
        }
    }
}

/// First pass of [`reduce_series`]: per pixel column (and per unbroken stretch of one) its
/// first, smallest, largest and last sample; a [`BREAK`] for each gap.
fn by_columns(n: usize, sample: impl Fn(usize) -> [f64; 2], window: &Window) -> Vec<[f64; 2]> {
    let mut out = Vec::with_capacity((4 * window.columns() as usize + 8).min(n));
    let column_of = window.column_finder();
    let mut column: Option<Column> = None;
    let mut gap = false;
    for i in 0..n {
        let p = sample(i);
        if !plottable(&p) {
            if let Some(c) = column.take() {
                c.push_to(&mut out);
            }
            gap = !out.is_empty();
            continue;
        }
        let k = column_of(p[0]);
        match column.as_mut() {
            Some(c) if c.index == k => c.add(i, p),
            _ => {
                if let Some(c) = column.take() {
                    c.push_to(&mut out);
                }
                if std::mem::take(&mut gap) {
                    out.push(BREAK);
                }
                column = Some(Column::new(k, i, p));
            }
        }
    }
    if let Some(c) = column {
        c.push_to(&mut out);
    }
    out
}

/// `points` (unbroken runs between [`BREAK`]s) without those within [`TOLERANCE_PX`] of
/// the line between the points kept around them; the ends of each run and the first
/// points where x and y are smallest and largest always stay.
fn simplify(points: &[[f64; 2]], window: &Window) -> Vec<[f64; 2]> {
    let mut keep = vec![false; points.len()];
    for i in extremes(points).into_iter().flatten() {
        keep[i] = true;
    }
    let mut start = 0;
    while start < points.len() {
        let end = (start..points.len())
            .find(|&i| !plottable(&points[i]))
            .unwrap_or(points.len());
        if end > start {
            keep[start] = true;
            keep[end - 1] = true;
            thin_run(points, start..end, &mut keep, window.scale());
        }
        if let Some(k) = keep.get_mut(end) {
            *k = true; // the BREAK itself
        }
        start = end + 1;
    }
    points
        .iter()
        .zip(&keep)
        .filter_map(|(p, k)| k.then_some(*p))
        .collect()
}

/// Indices of the first plottable points with the smallest and largest x and y.
fn extremes(points: &[[f64; 2]]) -> [Option<usize>; 4] {
    let mut best: [Option<usize>; 4] = [None; 4];
    for (i, p) in points.iter().enumerate().filter(|(_, p)| plottable(p)) {
        for (slot, (coord, want_max)) in [(0, false), (0, true), (1, false), (1, true)]
            .into_iter()
            .enumerate()
        {
            let better = |b: usize| {
                let (v, w) = (p[coord], points[b][coord]);
                if want_max {
                    v > w
                } else {
                    v < w
                }
            };
            if best[slot].is_none_or(better) {
                best[slot] = Some(i);
            }
        }
    }
    best
}

/// Marks in `keep` the points of the unbroken `run` that the line needs: between each two
/// points already kept, the one farthest (in pixels, `scale` per data unit) from the
/// segment joining them, if farther than [`TOLERANCE_PX`], and so on in each half.
fn thin_run(points: &[[f64; 2]], run: std::ops::Range<usize>, keep: &mut [bool], scale: [f64; 2]) {
    let anchors: Vec<usize> = run.clone().filter(|&i| keep[i]).collect();
    let mut todo: Vec<(usize, usize)> = anchors.windows(2).map(|w| (w[0], w[1])).collect();
    while let Some((a, b)) = todo.pop() {
        if b <= a + 1 {
            continue;
        }
        let (far, distance) = farthest(points, a, b, scale);
        if distance > TOLERANCE_PX {
            keep[far] = true;
            todo.push((a, far));
            todo.push((far, b));
        }
    }
}

/// The point between `a` and `b` (exclusive) farthest on screen (pixels, `scale` per data
/// unit) from the segment joining them, and its distance (−1 if there is none). The segment
/// is set up once, not for each point (the numbers are the same: the snapshots do not
/// move); the Paths tab's reduction was most of the frame that shows a new result.
fn farthest(points: &[[f64; 2]], a: usize, b: usize, scale: [f64; 2]) -> (usize, f64) {
    let origin = points[a];
    let to_px = |q: [f64; 2]| [(q[0] - origin[0]) * scale[0], (q[1] - origin[1]) * scale[1]];
    let end = to_px(points[b]);
    let length2 = end[0] * end[0] + end[1] * end[1];
    let mut best = (a, -1.0);
    for (j, &q) in points.iter().enumerate().take(b).skip(a + 1) {
        let p = to_px(q);
        let along = if length2 > 0.0 {
            ((p[0] * end[0] + p[1] * end[1]) / length2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let d = (p[0] - along * end[0]).hypot(p[1] - along * end[1]);
        if d > best.1 {
            best = (j, d);
        }
    }
    best
}

/// Distance on screen (pixels, `scale` per data unit) from `p` to the segment `ab` (the
/// tests' independent check of [`farthest`]).
#[cfg(test)]
fn pixel_distance(p: [f64; 2], [a, b]: [[f64; 2]; 2], scale: [f64; 2]) -> f64 {
    let to_px = |q: [f64; 2]| [(q[0] - a[0]) * scale[0], (q[1] - a[1]) * scale[1]];
    let (p, b) = (to_px(p), to_px(b));
    let length2 = b[0] * b[0] + b[1] * b[1];
    let along = if length2 > 0.0 {
        ((p[0] * b[0] + p[1] * b[1]) / length2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p[0] - along * b[0]).hypot(p[1] - along * b[1])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 0..100 s shown on 200 × 100 pixels, y from −1 to 1.
    fn window() -> Window {
        Window {
            x: [0.0, 100.0],
            y: [-1.0, 1.0],
            pixels: [200.0, 100.0],
        }
    }

    /// A wavy series of `n` samples over 0..100 s.
    fn wavy(n: usize) -> Vec<[f64; 2]> {
        (0..n)
            .map(|i| {
                let t = 100.0 * i as f64 / (n - 1) as f64;
                [t, (t * 0.7).sin() * 0.8]
            })
            .collect()
    }

    fn series(pts: &[[f64; 2]], w: &Window) -> Vec<[f64; 2]> {
        reduce_series(pts.len(), |i| pts[i], w)
    }

    #[test]
    fn a_one_sample_spike_survives() {
        let mut pts = wavy(20_000);
        pts[12_345][1] = 0.95;
        pts[777][1] = -0.97;
        let d = series(&pts, &window());
        assert!(d.contains(&pts[12_345]) && d.contains(&pts[777]));
        // Far fewer points than samples, even on a wavy line.
        assert!(d.len() < 2_000, "{} points", d.len());
    }

    #[test]
    fn the_ends_survive_and_every_point_is_a_sample() {
        let pts = wavy(5_000);
        let d = series(&pts, &window());
        assert_eq!((d.first(), d.last()), (pts.first(), pts.last()));
        assert!(d.iter().all(|p| pts.contains(p)));
        let path = reduce_path(pts.len(), |i| pts[i], &window());
        assert_eq!((path.first(), path.last()), (pts.first(), pts.last()));
    }

    #[test]
    fn time_stays_increasing() {
        let d = series(&wavy(10_000), &window());
        assert!(d.windows(2).all(|w| w[0][0] < w[1][0]));
    }

    #[test]
    fn at_most_four_points_per_pixel_column() {
        // Noise: every column has its first, min, max and last apart; no thinning can help.
        let pts: Vec<[f64; 2]> = (0..50_000)
            .map(|i| {
                [
                    i as f64 * 100.0 / 49_999.0,
                    if i % 3 == 0 { 0.9 } else { -0.9 } * ((i % 7) as f64 / 7.0),
                ]
            })
            .collect();
        let w = window();
        let d = series(&pts, &w);
        let mut per_column = std::collections::HashMap::<i64, usize>::new();
        for p in &d {
            *per_column.entry(w.column_of(p[0])).or_default() += 1;
        }
        assert!(per_column.values().all(|&c| c <= 4), "{per_column:?}");
        assert!(d.len() <= 4 * 200, "{}", d.len());
    }

    #[test]
    fn samples_outside_the_view_keep_the_bounds() {
        // Zoomed in on 40..60 s: the rest collapses, but its extremes and ends stay, so a
        // plot fitting its bounds to the points sees the whole series.
        let mut pts = wavy(10_000);
        pts[100][1] = 5.0;
        pts[9_900][1] = -5.0;
        let w = Window {
            x: [40.0, 60.0],
            ..window()
        };
        let d = series(&pts, &w);
        assert!(d.contains(&pts[100]) && d.contains(&pts[9_900]));
        assert_eq!((d.first(), d.last()), (pts.first(), pts.last()));
        let outside = d.iter().filter(|p| p[0] < 40.0 || p[0] > 60.0).count();
        assert!(outside <= 8, "{outside} points outside the view");
    }

    #[test]
    fn a_flat_line_is_two_points_and_a_ramp_too() {
        let flat: Vec<[f64; 2]> = (0..4_000).map(|i| [i as f64 * 0.025, 0.3]).collect();
        assert_eq!(series(&flat, &window()), vec![flat[0], flat[3_999]]);
        let ramp: Vec<[f64; 2]> = (0..4_000)
            .map(|i| [i as f64 * 0.025, i as f64 * 2e-4])
            .collect();
        assert_eq!(series(&ramp, &window()), vec![ramp[0], ramp[3_999]]);
    }

    #[test]
    fn nan_gaps_break_the_line_once() {
        let mut pts = wavy(10_000);
        for p in &mut pts[0..10] {
            p[1] = f64::NAN;
        }
        for p in &mut pts[4_000..4_100] {
            p[1] = f64::INFINITY;
        }
        pts[7_000][1] = 1e200;
        pts[9_999][1] = f64::NAN;
        for d in [
            series(&pts, &window()),
            reduce_path(pts.len(), |i| pts[i], &window()),
        ] {
            let breaks: Vec<usize> = (0..d.len()).filter(|&i| d[i][0].is_nan()).collect();
            assert_eq!(breaks.len(), 2, "{breaks:?}");
            assert!(plottable(&d[0]) && plottable(&d[d.len() - 1]));
            // Each run ends on the samples next to its gap.
            assert!(d.contains(&pts[3_999]) && d.contains(&pts[4_100]));
            assert!(d.contains(&pts[6_999]) && d.contains(&pts[7_001]));
        }
    }

    #[test]
    fn the_path_stays_within_the_tolerance() {
        // A circle of radius 0.8 drawn on 100 × 100 pixels of ±1: every dropped point lies
        // within half a pixel of the segment drawn past it.
        let w = Window {
            x: [-1.0, 1.0],
            ..window()
        };
        let w = Window {
            pixels: [100.0, 100.0],
            ..w
        };
        let pts: Vec<[f64; 2]> = (0..=4_000)
            .map(|i| {
                let a = i as f64 * std::f64::consts::TAU / 4_000.0;
                [0.8 * a.cos(), 0.8 * a.sin()]
            })
            .collect();
        let d = reduce_path(pts.len(), |i| pts[i], &w);
        assert!(d.len() > 10 && d.len() < 200, "{} points", d.len());
        let kept: Vec<usize> = d
            .iter()
            .map(|p| pts.iter().position(|q| q == p).unwrap())
            .collect();
        for pair in kept.windows(2) {
            for p in &pts[pair[0]..pair[1]] {
                let dist = pixel_distance(*p, [pts[pair[0]], pts[pair[1]]], w.scale());
                assert!(dist <= TOLERANCE_PX + 1e-9, "{dist}");
            }
        }
    }

    #[test]
    fn without_bounds_nothing_is_dropped() {
        let pts = wavy(300);
        let none = Window {
            x: [f64::INFINITY, f64::NEG_INFINITY],
            ..window()
        };
        assert_eq!(series(&pts, &none), pts);
        assert!(series(&[], &window()).is_empty());
    }
}
