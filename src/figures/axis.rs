//! Axes of the SVG panels: a data range with a little air, and "nice" ticks (steps of 1, 2
//! or 5 × 10ⁿ) with labels that carry as many decimals as the step needs.

use super::decimation::MAX_PLOTTABLE;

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

pub(super) fn nice_step(span: f64, target: usize) -> f64 {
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

pub(super) fn ticks_with_step(lo: f64, hi: f64, step: f64) -> Vec<f64> {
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
pub(super) fn format_tick(v: f64, step: f64, max_abs: f64) -> String {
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

/// One axis: data range and ticks.
#[derive(Clone, Debug)]
pub(super) struct Axis {
    /// Lower end in data units.
    pub(super) lo: f64,
    /// Upper end in data units.
    pub(super) hi: f64,
    /// Tick step in data units (0 when there are no ticks).
    pub(super) step: f64,
    /// Tick values in data units, ascending.
    pub(super) ticks: Vec<f64>,
}

impl Axis {
    /// Fits `values` with 4 % of air on both ends (or takes `fixed`), aiming for about
    /// `target` ticks inside.
    pub(super) fn fit(values: &[f64], fixed: Option<[f64; 2]>, target: usize) -> Self {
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
    pub(super) fn widen_to(&mut self, span: f64) {
        let extra = (span - (self.hi - self.lo)) / 2.0;
        if extra > 0.0 && extra.is_finite() {
            self.lo -= extra;
            self.hi += extra;
            self.ticks = ticks_with_step(self.lo, self.hi, self.step);
        }
    }

    pub(super) fn span(&self) -> f64 {
        self.hi - self.lo
    }

    pub(super) fn max_abs(&self) -> f64 {
        self.lo.abs().max(self.hi.abs())
    }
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
}
