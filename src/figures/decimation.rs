//! Thinning long polylines for the SVG figures ([`MAX_POINTS`](super::MAX_POINTS) per line).
//! The dashboard reduces its plots differently, per pixel column of the plot on screen
//! (`app::panels::plots::decimate`, issue 30), since its budget is the window's width.
//!
//! The points are split into buckets of consecutive indices, and each unbroken run of a
//! bucket keeps only the points that fix its look ([`Keep`]), among them where y is smallest
//! and largest. Hence the global (and every bucket's) minimum and maximum survive: spikes are
//! never cut off, however many points are dropped.
//!
//! Points with a NaN, infinite or huge (|v| ≥ 1e150) coordinate break the line; in the
//! result a break is a single [`BREAK`] entry, never leading, trailing or repeated, so a
//! drawing back end only has to lift the pen there. No GUI types: the module builds for the
//! headless CLI and the browser alike.

use std::ops::Range;

/// Values at or beyond this magnitude are treated like NaN: they break the line (and axis
/// ranges ignore them), so one absurd sample cannot squash a plot to a flat line.
pub(super) const MAX_PLOTTABLE: f64 = 1e150;

/// The break marker in a decimated point list: both coordinates NaN.
pub const BREAK: [f64; 2] = [f64::NAN, f64::NAN];

/// Whether a point can be drawn: both coordinates finite and below 1e150 in magnitude.
pub(super) fn plottable(p: &[f64; 2]) -> bool {
    p[0].is_finite() && p[1].is_finite() && p[0].abs() < MAX_PLOTTABLE && p[1].abs() < MAX_PLOTTABLE
}

/// Which points of each unbroken run in a bucket survive thinning (always in their original
/// order).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Keep {
    /// The first and last point and those where x and where y are smallest and largest: at
    /// most 6 points per bucket, or 4 when x never decreases (a time series, whose x extremes
    /// are its ends). Keeps the outline of any polyline, x–y paths included, and joins
    /// neighbouring buckets where the data does. The SVG figures use it.
    Outline,
    /// The points where y is smallest and largest: at most 2 per bucket, a min–max envelope
    /// of a time series at half the points of [`Keep::Outline`]. The dashboard uses it: it
    /// redraws its plots every frame.
    YRange,
}

/// Thins a polyline to about `max_points` points while keeping its shape ([`Keep::Outline`]).
///
/// That is at most 6 points per bucket, or 4 when x never decreases, so there are
/// ⌊`max_points` / 6⌋ or ⌊`max_points` / 4⌋ buckets. With no breaks the result has at most
/// `max(max_points, 6)` points; a series that already has at most `max_points` plottable
/// points is only normalised (breaks collapsed), not thinned.
pub fn decimate(points: &[[f64; 2]], max_points: usize) -> Vec<[f64; 2]> {
    decimate_keeping(points, max_points, Keep::Outline)
}

/// Thins a polyline to about `max_points` points, keeping in each bucket what `keep` says.
///
/// A series with at most `max_points` plottable points is only normalised (breaks
/// collapsed into single [`BREAK`] entries), not thinned. Otherwise there are
/// ⌊`max_points` / k⌋ buckets (at least one) of about equally many consecutive points, k
/// being the most points one bucket can keep (6 or 4 for [`Keep::Outline`], 2 for
/// [`Keep::YRange`]); with no breaks the result has at most `max(max_points, k)` points.
pub fn decimate_keeping(points: &[[f64; 2]], max_points: usize, keep: Keep) -> Vec<[f64; 2]> {
    decimate_by(points.len(), |i| points[i], max_points, keep)
}

/// [`decimate_keeping`] of the `n` points `point(0)`, …, `point(n − 1)`, without collecting
/// them first: the dashboard thins the samples up to its playback cursor every frame.
/// `point` is called several times per index and must give the same point each time.
pub fn decimate_by(
    n: usize,
    point: impl Fn(usize) -> [f64; 2],
    max_points: usize,
    keep: Keep,
) -> Vec<[f64; 2]> {
    let ok = |i: usize| plottable(&point(i));
    let plottable_count = (0..n).filter(|&i| ok(i)).count();
    let thin = plottable_count > max_points;
    let buckets = if thin {
        (max_points / most_kept_per_bucket(keep, n, &point)).max(1)
    } else {
        1
    };
    let mut out = Vec::with_capacity(plottable_count.min(max_points.max(6)) + 16);
    for b in 0..buckets {
        for run in plottable_runs(b * n / buckets..(b + 1) * n / buckets, ok) {
            // A gap before the run (possibly at the end of the previous bucket) is a break,
            // unless nothing has been kept yet.
            if run.start > 0 && !ok(run.start - 1) && !out.is_empty() {
                out.push(BREAK);
            }
            if thin {
                push_kept(&mut out, run, &point, keep);
            } else {
                out.extend(run.map(&point));
            }
        }
    }
    out
}

/// The most points one bucket can keep: 6 for [`Keep::Outline`] (4 when x never decreases,
/// whose x extremes are then the ends), 2 for [`Keep::YRange`].
fn most_kept_per_bucket(keep: Keep, n: usize, point: impl Fn(usize) -> [f64; 2]) -> usize {
    match keep {
        Keep::Outline if x_never_decreases(n, point) => 4,
        Keep::Outline => 6,
        Keep::YRange => 2,
    }
}

/// The maximal runs of consecutive plottable indices in `range` (`ok` says which are).
fn plottable_runs(
    range: Range<usize>,
    ok: impl Fn(usize) -> bool,
) -> impl Iterator<Item = Range<usize>> {
    let mut i = range.start;
    std::iter::from_fn(move || {
        while i < range.end && !ok(i) {
            i += 1;
        }
        let start = i;
        while i < range.end && ok(i) {
            i += 1;
        }
        (start < i).then_some(start..i)
    })
}

/// Appends to `out` the points of the unbroken `run` that `keep` keeps, in index order,
/// each once.
fn push_kept(
    out: &mut Vec<[f64; 2]>,
    run: Range<usize>,
    point: impl Fn(usize) -> [f64; 2],
    keep: Keep,
) {
    let arg = |coord, want_max| first_extreme(run.clone(), &point, coord, want_max);
    let mut kept = [0; 6];
    let count = match keep {
        Keep::Outline => {
            kept = [
                run.start,
                run.end - 1,
                arg(0, false),
                arg(0, true),
                arg(1, false),
                arg(1, true),
            ];
            6
        }
        Keep::YRange => {
            kept[..2].copy_from_slice(&[arg(1, false), arg(1, true)]);
            2
        }
    };
    let kept = &mut kept[..count];
    kept.sort_unstable();
    let mut last = usize::MAX;
    for &k in kept.iter() {
        if k != last {
            out.push(point(k));
            last = k;
        }
    }
}

/// Index of the first smallest (or, if `want_max`, largest) coordinate `coord` in the
/// non-empty `run`.
fn first_extreme(
    run: Range<usize>,
    point: impl Fn(usize) -> [f64; 2],
    coord: usize,
    want_max: bool,
) -> usize {
    let mut best = run.start;
    let mut best_v = point(best)[coord];
    for j in run {
        let v = point(j)[coord];
        let better = if want_max { v > best_v } else { v < best_v };
        if better {
            (best, best_v) = (j, v);
        }
    }
    best
}

/// Whether x never decreases over the plottable points among the first `n`.
fn x_never_decreases(n: usize, point: impl Fn(usize) -> [f64; 2]) -> bool {
    let mut last = f64::NEG_INFINITY;
    (0..n).map(point).filter(plottable).all(|p| {
        let ok = p[0] >= last;
        last = p[0];
        ok
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A time series with a spike up and one down inside buckets, as both users see it.
    fn spiky(n: usize) -> Vec<[f64; 2]> {
        (0..n)
            .map(|i| {
                let y = match i {
                    7 => -4.0,
                    54_321 => 9.0,
                    _ => (i as f64 * 1e-3).sin(),
                };
                [i as f64, y]
            })
            .collect()
    }

    #[test]
    fn the_y_range_keeps_two_points_per_bucket_and_the_extremes() {
        let pts = spiky(100_000);
        let d = decimate_keeping(&pts, 2000, Keep::YRange);
        assert!(d.len() <= 2000 && d.len() > 1000, "{}", d.len());
        assert!(d.contains(&[7.0, -4.0]) && d.contains(&[54_321.0, 9.0]));
        assert!(d.windows(2).all(|w| w[0][0] < w[1][0]));
        // The outline of the same series keeps fewer buckets but their ends too.
        let o = decimate(&pts, 2000);
        assert!(o.len() <= 2000 && o.contains(&[54_321.0, 9.0]));
        assert_eq!((o.first(), o.last()), (pts.first(), pts.last()));
    }

    #[test]
    fn short_series_are_kept_whatever_the_mode() {
        let pts = spiky(500);
        for keep in [Keep::Outline, Keep::YRange] {
            assert_eq!(decimate_keeping(&pts, 500, keep), pts);
        }
    }

    #[test]
    fn breaks_are_the_same_in_both_modes() {
        let mut pts = spiky(10_000);
        pts[0][1] = f64::NAN;
        pts[5000][1] = f64::INFINITY;
        pts[5001][0] = 1e200;
        pts[9999][1] = f64::NAN;
        for keep in [Keep::Outline, Keep::YRange] {
            let d = decimate_keeping(&pts, 100, keep);
            let breaks = d.iter().filter(|p| p[0].is_nan()).count();
            assert_eq!(breaks, 1, "{keep:?}");
            assert!(plottable(&d[0]) && plottable(&d[d.len() - 1]), "{keep:?}");
        }
    }
}
