//! A dashboard run sent from where it was computed (the browser's run worker) to the page, in
//! two parts: each lane's metrics and stop as JSON text (a few kB, exact through serde_json's
//! `float_roundtrip`), and every time series as one flat array of `f64` (megabytes: in the
//! browser a transferable `Float64Array`, so it is moved, not copied, and then copied once
//! into the page's recycled buffers). Plain Rust, so that native tests check that a result
//! comes back equal.
//!
//! The array holds, per lane in order: its divergence value (JSON has no NaN, and a
//! diverged value often is one), the entry count of each series vector, then the vectors
//! flattened one after the other.

use serde::{Deserialize, Serialize};

use crate::core::config::{Config, ControllerKind};
use crate::core::metrics::Metrics;
use crate::core::sim::{Divergence, LaneResult, RunResult, Series};

/// Where a packed array can be read from: a `Vec` natively, a `Float64Array` in the browser.
pub trait Source {
    /// Its length in numbers.
    fn len(&self) -> usize;
    /// Whether it is empty.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Copies `dst.len()` numbers starting at `at` into `dst` (the caller checks the range).
    fn copy_to(&self, at: usize, dst: &mut [f64]);
}

impl Source for Vec<f64> {
    fn len(&self) -> usize {
        Vec::len(self)
    }

    fn copy_to(&self, at: usize, dst: &mut [f64]) {
        dst.copy_from_slice(&self[at..at + dst.len()]);
    }
}

/// A run, packed.
#[derive(Clone, Debug, PartialEq)]
pub struct Packed {
    /// The lanes' controllers, metrics and stops (JSON text).
    pub meta: String,
    /// The series (see the module docs).
    pub data: Vec<f64>,
}

/// Why a packed run could not be read back.
#[derive(Debug, thiserror::Error)]
pub enum TransferError {
    /// The JSON part is not what [`pack`] writes.
    #[error("the run's metrics could not be read: {0}")]
    Meta(#[from] serde_json::Error),
    /// The array is shorter or longer than its counts say, or a count is not one.
    #[error("the run's series do not have the length their counts give")]
    Length,
    /// A reset mask is not a 16-bit integer.
    #[error("a reset mask of the run is not a 16-bit integer")]
    Reset,
}

/// The JSON part of one lane (its divergence value travels in the array).
#[derive(Serialize, Deserialize, PartialEq)]
struct LaneMeta {
    controller: ControllerKind,
    metrics: Metrics,
    diverged: Option<Divergence>,
}

/// One vector of a [`Series`], as the array holds it.
trait Column {
    /// Its entries.
    fn entries(&self) -> usize;
    /// Appends its numbers to `out`.
    fn write(&self, out: &mut Vec<f64>);
    /// Replaces it by `entries` entries read from `src` at `at` (in range); the numbers read.
    fn read(&mut self, entries: usize, src: &dyn Source, at: usize)
        -> Result<usize, TransferError>;
}

impl<const N: usize> Column for Vec<[f64; N]> {
    fn entries(&self) -> usize {
        self.len()
    }

    fn write(&self, out: &mut Vec<f64>) {
        out.extend_from_slice(self.as_flattened());
    }

    fn read(
        &mut self,
        entries: usize,
        src: &dyn Source,
        at: usize,
    ) -> Result<usize, TransferError> {
        let n = entries.checked_mul(N).ok_or(TransferError::Length)?;
        in_range(src, at, n)?;
        self.clear();
        self.resize(entries, [0.0; N]);
        src.copy_to(at, self.as_flattened_mut());
        Ok(n)
    }
}

impl Column for Vec<f64> {
    fn entries(&self) -> usize {
        self.len()
    }

    fn write(&self, out: &mut Vec<f64>) {
        out.extend_from_slice(self);
    }

    fn read(
        &mut self,
        entries: usize,
        src: &dyn Source,
        at: usize,
    ) -> Result<usize, TransferError> {
        in_range(src, at, entries)?;
        self.clear();
        self.resize(entries, 0.0);
        src.copy_to(at, self);
        Ok(entries)
    }
}

impl Column for Vec<u16> {
    fn entries(&self) -> usize {
        self.len()
    }

    fn write(&self, out: &mut Vec<f64>) {
        out.extend(self.iter().map(|&m| f64::from(m)));
    }

    fn read(
        &mut self,
        entries: usize,
        src: &dyn Source,
        at: usize,
    ) -> Result<usize, TransferError> {
        in_range(src, at, entries)?;
        let mut numbers = vec![0.0; entries];
        src.copy_to(at, &mut numbers);
        self.clear();
        for m in numbers {
            if !(0.0..=f64::from(u16::MAX)).contains(&m) || m.fract() != 0.0 {
                return Err(TransferError::Reset);
            }
            self.push(m as u16);
        }
        Ok(entries)
    }
}

/// Whether `n` numbers from `at` are within `src`.
fn in_range(src: &dyn Source, at: usize, n: usize) -> Result<(), TransferError> {
    match at.checked_add(n) {
        Some(end) if end <= src.len() => Ok(()),
        _ => Err(TransferError::Length),
    }
}

/// The vectors of a series `$s` (a `&Series` or a `&mut Series`: the bindings borrow alike),
/// in the array's order. Destructured without `..`, so that a new vector of [`Series`] does
/// not compile until it is sent too.
macro_rules! series_columns {
    ($s:expr) => {{
        let Series {
            t,
            eta,
            nu,
            reference,
            nu_ref,
            tau,
            phi,
            phi_pred,
            f_d,
            believed,
            measured,
            error,
            resets,
            weights,
            phi_true,
        } = $s;
        [
            t, eta, nu, reference, nu_ref, tau, phi, phi_pred, f_d, believed, measured, error,
            resets, weights, phi_true,
        ]
    }};
}

/// Every vector of a series, in the array's order.
fn columns(s: &Series) -> [&dyn Column; 15] {
    series_columns!(s)
}

/// As [`columns`], to fill.
fn columns_mut(s: &mut Series) -> [&mut dyn Column; 15] {
    series_columns!(s)
}

/// Packs `result` (but its config, which the page has: it asked for the run); `None` when
/// its metrics or stops would not come back exactly from JSON (a NaN or an infinite
/// metric), and the page must compute the run itself.
pub fn pack(result: &RunResult) -> Option<Packed> {
    let meta: Vec<LaneMeta> = result
        .lanes
        .iter()
        .map(|l| LaneMeta {
            controller: l.controller,
            metrics: l.metrics,
            diverged: l.diverged.clone().map(|d| Divergence { value: 0.0, ..d }),
        })
        .collect();
    let text = serde_json::to_string(&meta).ok()?;
    // NaN becomes null, and an infinite Option<f64> None: only an exact copy may go.
    let back: Vec<LaneMeta> = serde_json::from_str(&text).ok()?;
    if back != meta {
        return None;
    }
    let numbers: usize = result.lanes.iter().map(|l| 16 + 40 * l.series.len()).sum();
    let mut data = Vec::with_capacity(numbers);
    for lane in &result.lanes {
        data.push(lane.diverged.as_ref().map_or(0.0, |d| d.value));
        let cols = columns(&lane.series);
        data.extend(cols.iter().map(|c| c.entries() as f64));
        for c in cols {
            c.write(&mut data);
        }
    }
    Some(Packed { meta: text, data })
}

/// Reads a packed run of `config` back, into the buffers of `spare` where it has them.
pub fn unpack(
    meta: &str,
    data: &dyn Source,
    config: Config,
    spare: Option<RunResult>,
) -> Result<RunResult, TransferError> {
    let meta: Vec<LaneMeta> = serde_json::from_str(meta)?;
    let mut buffers: Vec<Series> = spare
        .map(|r| r.lanes.into_iter().map(|l| l.series).collect())
        .unwrap_or_default();
    let mut at = 0;
    let mut lanes = Vec::with_capacity(meta.len());
    for m in meta {
        let mut head = [0.0; 16];
        in_range(data, at, head.len())?;
        data.copy_to(at, &mut head);
        at += head.len();
        let mut series = buffers.pop().unwrap_or_default();
        for (col, &count) in columns_mut(&mut series).into_iter().zip(&head[1..]) {
            if !(0.0..=1e12).contains(&count) || count.fract() != 0.0 {
                return Err(TransferError::Length);
            }
            at += col.read(count as usize, data, at)?;
        }
        lanes.push(LaneResult {
            controller: m.controller,
            metrics: m.metrics,
            diverged: m.diverged.map(|d| Divergence {
                value: head[0],
                ..d
            }),
            series,
        });
    }
    if at != data.len() {
        return Err(TransferError::Length);
    }
    Ok(RunResult { config, lanes })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::control::registry::Enabled;
    use crate::core::sim::Simulation;

    /// A comb run with every optional series (the true Jacobian, FMFAPC's rule weights, the
    /// PI reference without a PJM) and one lane that diverged with a NaN value.
    fn full_run() -> RunResult {
        let mut cfg = Config::default();
        cfg.simulation.duration = Some(20.0);
        cfg.recording.true_pjm = true;
        cfg.controllers.enabled = Enabled::only(&[
            ControllerKind::Fmfapc,
            ControllerKind::Mfapc,
            ControllerKind::Mfac,
            ControllerKind::Pi,
        ]);
        let mut result = Simulation::new(&cfg).unwrap().run();
        result.lanes[1].diverged = Some(Divergence {
            time: 3.0,
            quantity: "surge speed u".into(),
            value: f64::NAN,
            bound: "|u| ≤ 5".into(),
        });
        result
    }

    #[test]
    fn a_run_comes_back_equal_into_recycled_buffers() {
        let result = full_run();
        assert!(result.lanes.iter().any(|l| l.series.phi.is_empty()));
        assert!(result.lanes.iter().any(|l| !l.series.weights.is_empty()));
        assert!(result.lanes.iter().all(|l| !l.series.phi_true.is_empty()));
        let packed = pack(&result).expect("packable");
        let spare = Simulation::new(&Config::default()).unwrap().run();
        let back = unpack(
            &packed.meta,
            &packed.data,
            result.config.clone(),
            Some(spare),
        )
        .unwrap();
        // NaN ≠ NaN: the divergence value is compared by its bits, the rest as a whole.
        let value = |r: &RunResult| r.lanes[1].diverged.as_ref().unwrap().value.to_bits();
        assert_eq!(value(&back), value(&result));
        let mut a = back;
        let mut b = result;
        a.lanes[1].diverged.as_mut().unwrap().value = 0.0;
        b.lanes[1].diverged.as_mut().unwrap().value = 0.0;
        assert_eq!(a, b);
    }

    #[test]
    fn an_inexact_metric_is_not_packed_and_bad_arrays_are_refused() {
        let mut result = full_run();
        let packed = pack(&result).unwrap();
        let cfg = result.config.clone();
        let short = packed.data[..packed.data.len() - 1].to_vec();
        assert!(matches!(
            unpack(&packed.meta, &short, cfg.clone(), None),
            Err(TransferError::Length)
        ));
        let mut long = packed.data.clone();
        long.push(0.0);
        assert!(unpack(&packed.meta, &long, cfg.clone(), None).is_err());
        let mut bad_count = packed.data.clone();
        bad_count[1] = 0.5;
        assert!(unpack(&packed.meta, &bad_count, cfg.clone(), None).is_err());
        assert!(unpack("[{", &packed.data, cfg, None).is_err());
        result.lanes[0].metrics.pjm_rel_error = Some(f64::INFINITY);
        assert!(
            pack(&result).is_none(),
            "an infinite error would come back as None"
        );
        result.lanes[0].metrics.pjm_rel_error = None;
        result.lanes[0].metrics.x.std = f64::NAN;
        assert!(pack(&result).is_none());
    }
}
