//! The command line: `auvlab` with no arguments opens the desktop app; subcommands run the
//! core headless (no display needed).

use std::path::Path;
use std::process::ExitCode;

use anyhow::{bail, Context as _};
use clap::Parser as _;

use crate::core::ablation;
use crate::core::batch::{
    Family, FamilyStudy, MonteCarloSpec, Neighbourhood, SweepMetric, SweepSpec, MAX_RUNS,
};
use crate::core::config::{Config, ControllerKind};
use crate::core::trajectory::Preset;
use crate::report;

mod args;
mod batch;
mod files;

pub use args::{
    AblationFormat, BatchBase, BatchFormat, BatchOutput, Cli, Command, FamilyFormat, LessonsFormat,
    ParamsFormat, PresetArg, RunFormat, StabilityFormat, TableFormat,
};
use batch::{montecarlo_report, parse_range, running, sweep_csv};
pub use batch::{parse_axis, run_parallel};
pub use files::{read_config, run_config, write_figures};
use files::{refuse_overwriting, write_out};

/// Parses the process arguments: `Ok(None)` without a subcommand (the binary then opens
/// the desktop app), `Err(code)` after printing help, the version or a usage error.
pub fn parse_args() -> Result<Option<Command>, ExitCode> {
    match Cli::try_parse() {
        Ok(c) => Ok(c.command),
        Err(e) => {
            // --help and --version are "errors" that print to stdout and succeed.
            let _ = e.print();
            Err(if e.use_stderr() {
                ExitCode::from(2)
            } else {
                ExitCode::SUCCESS
            })
        }
    }
}

/// Runs one subcommand; an error is printed once, as `error: …`, and exits non-zero.
pub fn run(cmd: Command) -> ExitCode {
    match run_command(cmd) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // `{:#}` prints the context chain: "cannot read x.json: No such file …".
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

/// `--runs` of `reproduce` and `ablation`: 1 to [`MAX_RUNS`].
fn check_runs(runs: usize) -> anyhow::Result<()> {
    if runs == 0 || runs > MAX_RUNS {
        bail!("--runs must be between 1 and {MAX_RUNS}, not {runs}");
    }
    Ok(())
}

fn run_command(cmd: Command) -> anyhow::Result<()> {
    match cmd {
        Command::Reproduce {
            format,
            runs,
            seed,
            threads,
        } => {
            check_runs(runs)?;
            let tables = report::reproduce();
            let stats = {
                let nb = Neighbourhood { runs, seed };
                let mut all = Vec::new();
                for preset in [Preset::Comb, Preset::Hexagon] {
                    let base = Config::preset(preset);
                    all.push((preset, run_parallel(runs, threads, |i| nb.run(&base, i))?));
                }
                // The presets run the paper's three controllers.
                let kinds: Vec<ControllerKind> = Config::preset(Preset::Comb)
                    .controllers
                    .enabled
                    .kinds()
                    .collect();
                Some(report::statistics(&all, &kinds))
            };
            let text = match format {
                TableFormat::Text => {
                    let mut t = report::tables_text(&tables);
                    if let Some(st) = &stats {
                        t.push('\n');
                        t.push_str(&report::statistics_text(st));
                    }
                    t
                }
                TableFormat::Json => {
                    let mut v: serde_json::Value =
                        serde_json::from_str(&report::tables_json(&tables)).unwrap_or_default();
                    if let (Some(st), Some(obj)) = (&stats, v.as_object_mut()) {
                        obj.insert("statistics".into(), report::statistics_value(st));
                    }
                    serde_json::to_string_pretty(&v).unwrap_or_default()
                }
            };
            write_out(None, &text)
        }
        Command::Ablation {
            runs,
            seed,
            format,
            out,
            threads,
        } => {
            check_runs(runs)?;
            let nb = Neighbourhood { runs, seed };
            let results = run_parallel(ablation::job_count(runs), threads, |i| {
                let (v, s, r) = ablation::job(i, runs);
                ablation::run_one(&ablation::VARIANTS[v], ablation::SCENARIOS[s], &nb, r)
            })?;
            let study = ablation::collect(&results, runs);
            let text = match format {
                AblationFormat::Md => ablation::to_markdown(&study),
                AblationFormat::Json => {
                    serde_json::to_string_pretty(&ablation::to_json(&study)).unwrap_or_default()
                }
            };
            write_out(out.as_deref(), &text)
        }
        Command::Family {
            runs,
            seed,
            format,
            out,
            threads,
        } => {
            check_runs(runs)?;
            let family = Family { runs, seed };
            let results = run_parallel(runs, threads, |i| family.run(i))?;
            let studies: Vec<FamilyStudy> = [f64::INFINITY, 1.6, 1.2]
                .map(|cap| FamilyStudy::of(family, &results, cap))
                .into();
            let text = match format {
                FamilyFormat::Md => studies
                    .iter()
                    .map(FamilyStudy::to_markdown)
                    .collect::<Vec<_>>()
                    .join("\n"),
                FamilyFormat::Json => {
                    serde_json::to_string_pretty(&studies).context("cannot serialise the study")?
                        + "\n"
                }
            };
            write_out(out.as_deref(), &text)
        }
        Command::Lessons { format } => {
            let lessons = crate::lessons::built_in().map_err(anyhow::Error::msg)?;
            let text = match format {
                LessonsFormat::Json => serde_json::to_string_pretty(
                    &crate::lessons::list_json(&lessons).map_err(anyhow::Error::msg)?,
                )
                .unwrap_or_default(),
                LessonsFormat::Text => lessons
                    .iter()
                    .map(|l| format!("{:>2}. {}: {}\n", l.id, l.title, l.question))
                    .collect(),
            };
            write_out(None, &text)
        }
        Command::Params { format } => {
            use crate::core::params;
            let text = match format {
                ParamsFormat::Json => {
                    serde_json::to_string_pretty(&params::rows()).unwrap_or_default() + "\n"
                }
                ParamsFormat::Md => params::markdown(),
                ParamsFormat::Text => params::all()
                    .iter()
                    .map(|p| {
                        let cfg = Config::default();
                        format!(
                            "{:<42} {:<8} {:<8} {} (default {})\n",
                            p.path,
                            p.symbol,
                            p.unit,
                            p.allowed_in(&cfg),
                            p.default_value().map_or("none".into(), params::short)
                        )
                    })
                    .collect(),
            };
            write_out(None, &text)
        }
        Command::Run {
            config,
            format,
            out,
        } => {
            refuse_overwriting(out.as_deref(), Some(&config))?;
            let cfg = read_config(&config)?;
            for w in cfg.warnings() {
                eprintln!("warning: {w}");
            }
            let result = run_config(&cfg)?;
            let text = match format {
                RunFormat::Json => report::metrics_json(&result),
                RunFormat::Csv => report::series_csv(&result),
            };
            write_out(out.as_deref(), &text)
        }
        Command::Stability {
            config,
            preset,
            format,
            out,
        } => {
            refuse_overwriting(out.as_deref(), config.as_deref())?;
            let cfg = match config {
                Some(path) => read_config(&path)?,
                None => Config::preset(preset.into()),
            };
            cfg.validate()?;
            let checks = stability_checks(&cfg);
            let text = match format {
                StabilityFormat::Json => {
                    serde_json::to_string_pretty(&serde_json::json!({ "checks": checks }))
                        .context("cannot serialise the checks")?
                        + "\n"
                }
                StabilityFormat::Text => checks
                    .iter()
                    .map(|c| {
                        let verdict = if c.passed { "PASS" } else { "FAIL" };
                        format!("{verdict} {}: {}\n", c.name, c.detail)
                    })
                    .collect(),
            };
            write_out(out.as_deref(), &text)
        }
        Command::Config { preset } => write_out(None, &Config::preset(preset.into()).to_json()),
        Command::Figures { out } => write_figures(&out),
        Command::Sweep {
            base,
            x,
            y,
            metric,
            output:
                BatchOutput {
                    format,
                    out,
                    threads,
                },
        } => {
            let base = base_config(&base, out.as_deref())?;
            let spec = SweepSpec {
                x: parse_axis(&x)?,
                y: parse_axis(&y)?,
            };
            let metric = SweepMetric::from_key(&metric).ok_or_else(|| {
                let keys: Vec<&str> = SweepMetric::ALL.iter().map(|m| m.key()).collect();
                anyhow::anyhow!("unknown metric {metric:?}; use one of {}", keys.join(", "))
            })?;
            spec.validate(&base)?;
            let results = run_parallel(spec.runs(), threads, |i| spec.run(&base, i))?;
            let kinds = running(&base);
            let text = match format {
                BatchFormat::Csv => sweep_csv(&spec, metric, &kinds, &results),
                BatchFormat::Json => serde_json::to_string_pretty(&serde_json::json!({
                    "x": spec.x, "y": spec.y, "metric": metric.key(),
                    "cells": results.iter().enumerate().map(|(i, r)| {
                        let (ix, iy) = spec.cell(i);
                        let mut cell = serde_json::Map::new();
                        cell.insert("x".into(), spec.x.value(ix).into());
                        cell.insert("y".into(), spec.y.value(iy).into());
                        // null: the controller diverged in this cell.
                        for &(k, kind) in &kinds {
                            cell.insert(kind.name().into(), r.metrics[k].map(|m| metric.of(&m)).into());
                        }
                        cell
                    }).collect::<Vec<_>>(),
                }))
                .unwrap_or_default(),
            };
            write_out(out.as_deref(), &text)
        }
        Command::Montecarlo {
            base,
            runs,
            current_speed,
            delay_jitter,
            seed,
            output:
                BatchOutput {
                    format,
                    out,
                    threads,
                },
        } => {
            let base = base_config(&base, out.as_deref())?;
            let (a, b) = parse_range(&current_speed)?;
            let spec = MonteCarloSpec {
                runs,
                current_speed: (a, b),
                current_direction_deg: (0.0, 360.0),
                delay_jitter,
                seed,
            };
            spec.validate(&base)?;
            let results = run_parallel(spec.runs, threads, |i| spec.run(&base, i))?;
            let text = montecarlo_report(&spec, &base, &results, format);
            write_out(out.as_deref(), &text)
        }
    }
}

/// The config of `path`, or the preset without one.
/// The config a batch starts from, refusing an `out` that would overwrite its file.
fn base_config(base: &BatchBase, out: Option<&Path>) -> anyhow::Result<Config> {
    refuse_overwriting(out, base.config.as_deref())?;
    match &base.config {
        Some(p) => read_config(p),
        None => Ok(Config::preset(base.preset.into())),
    }
}

/// The controllers in table order, for reports.
pub fn table_order() -> [ControllerKind; crate::core::control::CONTROLLER_COUNT] {
    ControllerKind::ALL
}

/// Every parameter check of `cfg`, in the Stability tab's order: Theorem 1's conditions, the
/// nominal loops without and through the delay, Theorem 2.
fn stability_checks(cfg: &Config) -> Vec<crate::core::stability::Check> {
    use crate::core::stability;
    let mut checks = stability::theorem1(cfg, None);
    checks.extend(stability::loop_damping(cfg));
    checks.extend(stability::delayed_loop_checks(cfg));
    checks.extend(stability::theorem2(cfg));
    checks
}
