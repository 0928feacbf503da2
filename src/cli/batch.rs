//! Batches on the command line: sweep axes, the executor with its progress, and the sweep
//! and Monte Carlo reports.

use anyhow::{anyhow, bail, Context as _};

use super::progress::{Meter, Mode};
use super::BatchFormat;
use crate::core::batch::{
    Axis, MonteCarloSpec, RunMetrics, Spread, SweepMetric, SweepParam, SweepSpec,
};
use crate::core::config::{Config, ControllerKind};
use crate::core::error::ConfigError;
use crate::report::csv_cell;

/// Parses `PARAM=FROM:TO:STEPS`.
pub fn parse_axis(text: &str) -> anyhow::Result<Axis> {
    let err = || anyhow!("axis {text:?} is not PARAM=FROM:TO:STEPS, e.g. lambda=0.1:2:10");
    let (name, range) = text.split_once('=').ok_or_else(err)?;
    let param = SweepParam::from_key(name.trim()).ok_or_else(|| {
        let keys: Vec<&str> = SweepParam::ALL.iter().map(|p| p.key()).collect();
        anyhow!(
            "unknown sweep parameter {name:?}; use one of {}",
            keys.join(", ")
        )
    })?;
    let parts: Vec<&str> = range.split(':').collect();
    let [from, to, steps] = parts.as_slice() else {
        bail!(err());
    };
    let num = |s: &str| s.trim().parse::<f64>().map_err(|_| err());
    let steps = steps.trim().parse::<usize>().map_err(|_| err())?;
    Ok(Axis {
        param,
        from: num(from)?,
        to: num(to)?,
        steps,
    })
}

/// Parses `FROM:TO`.
pub(super) fn parse_range(text: &str) -> anyhow::Result<(f64, f64)> {
    let err = || anyhow!("range {text:?} is not FROM:TO");
    let (a, b) = text.split_once(':').ok_or_else(err)?;
    Ok((
        a.trim().parse().map_err(|_| err())?,
        b.trim().parse().map_err(|_| err())?,
    ))
}

/// Runs `n` independent jobs on `threads` workers (default: all cores) through
/// [`crate::parallel`], with progress on standard error when it is a terminal; results are in
/// job order whatever thread ran them, and the first error in job order is the one reported.
pub fn run_parallel<T: Send>(
    n: usize,
    threads: Option<usize>,
    job: impl Fn(usize) -> Result<T, ConfigError> + Sync,
) -> anyhow::Result<Vec<T>> {
    let meter = Meter::new("runs", n, 0, Mode::for_stderr(false, false));
    let all: Vec<usize> = (0..n).collect();
    run_jobs(&all, threads, &meter, |i| Ok(job(i)?))
}

/// Runs `job(i)` for every `i` of `indices` on `threads` workers, ticking `meter`; the
/// results in the order of `indices`. A run's own error (an invalid config) lets the others
/// finish and the first in order is reported; any other error (a part that cannot be
/// written) stops the runs not yet started.
pub(super) fn run_jobs<T: Send>(
    indices: &[usize],
    threads: Option<usize>,
    meter: &Meter,
    job: impl Fn(usize) -> anyhow::Result<T> + Sync,
) -> anyhow::Result<Vec<T>> {
    let progress = crate::parallel::Progress::default();
    let results = crate::parallel::run_indexed(
        indices.len(),
        threads,
        &progress,
        |d| meter.tick(d),
        |j| {
            let r = job(indices[j]);
            if matches!(&r, Err(e) if e.downcast_ref::<ConfigError>().is_none()) {
                progress.cancel();
            }
            r
        },
    );
    meter.finish(progress.done());
    let mut out = Vec::with_capacity(results.len());
    let mut skipped = false;
    for r in results {
        match r {
            Some(r) => out.push(r?),
            // Skipped after the error that a later slot holds.
            None => skipped = true,
        }
    }
    if skipped {
        bail!("a run was skipped");
    }
    Ok(out)
}

/// The controllers a batch runs (switched-off ones are left out of its reports rather than
/// counted as diverged), with their index in [`RunMetrics::metrics`] and their name (a
/// script controller's is its script's).
pub(super) fn running(base: &Config) -> Vec<(usize, String)> {
    ControllerKind::ALL
        .into_iter()
        .enumerate()
        .filter(|&(_, kind)| base.controllers.enabled.includes(kind))
        .map(|(i, kind)| (i, base.controllers.name_of(kind).to_string()))
        .collect()
}

/// The CSV of a sweep: one row per cell, one column per controller that ran, under the `#`
/// lines of the base config it varied ([`crate::report::config_comment_lines`]).
pub(super) fn sweep_csv(
    base: &Config,
    spec: &SweepSpec,
    metric: SweepMetric,
    kinds: &[(usize, String)],
    results: &[RunMetrics],
) -> String {
    let what = format!(
        "sweep of {} over {} and {}: one row per grid cell under the base config",
        metric.key(),
        spec.x.param.key(),
        spec.y.param.key()
    );
    let mut s = crate::report::config_comment_lines(&what, base);
    s.push_str(&format!("{},{}", spec.x.param.key(), spec.y.param.key()));
    for (_, name) in kinds {
        s.push(',');
        s.push_str(&csv_cell(&format!("{name}_{}", metric.key())));
    }
    s.push('\n');
    for (i, r) in results.iter().enumerate() {
        let (ix, iy) = spec.cell(i);
        s.push_str(&format!("{},{}", spec.x.value(ix), spec.y.value(iy)));
        for &(k, _) in kinds {
            let v =
                r.metrics[k].map_or_else(|| "diverged".to_string(), |m| metric.of(&m).to_string());
            s.push(',');
            s.push_str(&v);
        }
        s.push('\n');
    }
    s
}

/// The report of a Monte Carlo study: every run (CSV) or each controller's spread (JSON).
pub(super) fn montecarlo_report(
    spec: &MonteCarloSpec,
    base: &Config,
    results: &[RunMetrics],
    format: BatchFormat,
) -> anyhow::Result<String> {
    let kinds = running(base);
    Ok(match format {
        BatchFormat::Csv => {
            let what = format!(
                "Monte Carlo study of {} runs: one row per run and controller under the base config",
                spec.runs
            );
            let mut s = crate::report::config_comment_lines(&what, base);
            s.push_str("run,current_speed,current_direction_deg,controller,diverged");
            for m in SweepMetric::ALL {
                s.push(',');
                s.push_str(m.key());
            }
            s.push('\n');
            for (i, r) in results.iter().enumerate() {
                let c = spec.config(base, i);
                for (k, name) in &kinds {
                    let k = *k;
                    s.push_str(&format!(
                        "{i},{},{},{},{}",
                        c.current.speed,
                        c.current.direction_deg,
                        csv_cell(name),
                        r.metrics[k].is_none()
                    ));
                    for m in SweepMetric::ALL {
                        s.push(',');
                        if let Some(x) = r.metrics[k] {
                            s.push_str(&m.of(&x).to_string());
                        }
                    }
                    s.push('\n');
                }
            }
            s
        }
        BatchFormat::Json => {
            let mut top = serde_json::Map::new();
            for (k, name) in &kinds {
                let k = *k;
                let mut per = serde_json::Map::new();
                for m in SweepMetric::ALL {
                    let vals: Vec<f64> = results
                        .iter()
                        .filter_map(|r| r.metrics[k].map(|x| m.of(&x)))
                        .collect();
                    per.insert(
                        m.key().into(),
                        serde_json::to_value(Spread::of(&vals))
                            .context("cannot serialise the spread")?,
                    );
                }
                let diverged = results.iter().filter(|r| r.metrics[k].is_none()).count();
                per.insert("diverged_runs".into(), diverged.into());
                top.insert(name.clone(), per.into());
            }
            serde_json::to_string_pretty(&top).context("cannot serialise the study")?
        }
    })
}

/// `auvlab sweep --format json`: the axes, the metric and per cell its coordinates and each
/// controller's value (`null` where it diverged).
pub(super) fn sweep_json(
    spec: &SweepSpec,
    metric: SweepMetric,
    kinds: &[(usize, String)],
    results: &[RunMetrics],
) -> serde_json::Value {
    let cells: Vec<serde_json::Map<String, serde_json::Value>> = results
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let (ix, iy) = spec.cell(i);
            let mut cell = serde_json::Map::new();
            cell.insert("x".into(), spec.x.value(ix).into());
            cell.insert("y".into(), spec.y.value(iy).into());
            for (k, name) in kinds {
                let k = *k;
                cell.insert(name.clone(), r.metrics[k].map(|m| metric.of(&m)).into());
            }
            cell
        })
        .collect();
    serde_json::json!({ "x": spec.x, "y": spec.y, "metric": metric.key(), "cells": cells })
}
