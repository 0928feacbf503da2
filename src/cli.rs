//! The command line: `auvlab` with no arguments opens the desktop app; subcommands run the
//! core headless (no display needed).

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};

use crate::core::ablation;
use crate::core::batch::{
    Axis, MonteCarloSpec, Neighbourhood, RunMetrics, Spread, SweepMetric, SweepParam, SweepSpec,
    MAX_RUNS,
};
use crate::core::config::{Config, ControllerKind};
use crate::core::error::ConfigError;
use crate::core::sim::{RunResult, Simulation};
use crate::core::trajectory::Preset;
use crate::{figures, report};

/// Interactive laboratory for data-driven AUV trajectory tracking (Wu et al., JMSE 2023,
/// doi 10.3390/jmse11010207). Without a subcommand, opens the dashboard.
#[derive(Parser, Debug)]
#[command(name = "auvlab", version, about, long_about = None)]
pub struct Cli {
    /// What to do; none opens the desktop app.
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// Output format of `run`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum RunFormat {
    /// Metrics per controller as JSON.
    Json,
    /// Time series of every controller as CSV.
    Csv,
}

/// Output format of `reproduce`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum TableFormat {
    /// Tables 3 and 4 as text, ours beside the paper's.
    Text,
    /// `{"comb": {"FMFAPC": {...}, ...}, "hexagon": {...}}`.
    Json,
}

/// Output format of `lessons`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum LessonsFormat {
    /// Number, title and question, one lesson per line.
    Text,
    /// `[{"id", "title", "question", "config"}, …]`.
    Json,
}

/// Output format of `params`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ParamsFormat {
    /// Path, symbol, unit, valid range and default, one parameter per line.
    Text,
    /// `[{"path", "symbol", "unit", "min", "max", "default", "equation", "help", …}, …]`.
    Json,
    /// The Markdown table of the README's parameter list.
    Md,
}

/// The help of a sweep axis argument, with the keys of the sweepable parameters.
fn axis_help(which: &str) -> String {
    let keys: Vec<String> = SweepParam::ALL
        .iter()
        .map(|p| format!("{} ({})", p.key(), p.spec().symbol))
        .collect();
    format!(
        "{which} as PARAM=FROM:TO:STEPS; PARAM is a key or config path: {}",
        keys.join(", ")
    )
}

/// Output format of `ablation`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum AblationFormat {
    /// A Markdown table (as in the README).
    Md,
    /// `{"runs": n, "variants": [{"name", "description", "comb": {"mad_x": {...}, ...}, "hexagon": {...}}, ...]}`.
    Json,
}

/// Output format of `sweep` and `montecarlo`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum BatchFormat {
    /// One row per run (and per controller).
    Csv,
    /// Everything as JSON.
    Json,
}

/// A paper scenario.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum PresetArg {
    /// Scenario 1, comb-shaped path (§4.2.1).
    Comb,
    /// Scenario 2, hexagon (§4.2.2).
    Hexagon,
}

impl From<PresetArg> for Preset {
    fn from(p: PresetArg) -> Self {
        match p {
            PresetArg::Comb => Preset::Comb,
            PresetArg::Hexagon => Preset::Hexagon,
        }
    }
}

/// Subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Print the analogues of the paper's Tables 3 and 4 (both scenarios, Table 2 parameters).
    Reproduce {
        /// Output format.
        #[arg(long, value_enum, default_value_t = TableFormat::Text)]
        format: TableFormat,
        /// Also run a seeded neighbourhood of each scenario (λ and guidance gains ±10 %,
        /// current direction ±15°, speed ±25 %) of this many runs, Table 2 included, and
        /// report mean, standard deviation and 95 % confidence interval per metric.
        #[arg(long, default_value_t = 1)]
        runs: usize,
        /// Seed of the neighbourhood.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Where FMFAPC's gain comes from: the full method, each ablation, MFAPC, MFAC, PI and
    /// Smith-PI, each alone on both paper scenarios over a seeded neighbourhood; mean and 95 %
    /// CI of MAD_x, MAD_y, MAD_yaw and control effort.
    Ablation {
        /// Runs per variant and scenario: Table 2 plus a seeded neighbourhood (λ and guidance
        /// gains ±10 %, current direction ±15°, speed ±25 %).
        #[arg(long, default_value_t = 20)]
        runs: usize,
        /// Seed of the neighbourhood.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Output format.
        #[arg(long, value_enum, default_value_t = AblationFormat::Md)]
        format: AblationFormat,
        /// Write here instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
    },
    /// The guided lessons (assets/lessons/): `--format json` gives
    /// `[{"id", "title", "question", "config"}, …]` with each lesson's full config.
    Lessons {
        /// Output format.
        #[arg(long, value_enum, default_value_t = LessonsFormat::Text)]
        format: LessonsFormat,
    },
    /// Every number of a config with its symbol, unit, valid range, default, equation and
    /// help (the parameter table, src/core/params): `--format json` gives
    /// `[{"path", "symbol", "unit", "min", "max", "default", "equation", "help"}, …]`.
    Params {
        /// Output format.
        #[arg(long, value_enum, default_value_t = ParamsFormat::Text)]
        format: ParamsFormat,
    },
    /// Run one config file (the same JSON the app imports and exports).
    Run {
        /// Path of the config JSON.
        #[arg(long)]
        config: PathBuf,
        /// Output format.
        #[arg(long, value_enum, default_value_t = RunFormat::Json)]
        format: RunFormat,
        /// Write here instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Print a complete default config of a paper scenario, to edit and `run`.
    Config {
        /// Which scenario.
        #[arg(long, value_enum, default_value_t = PresetArg::Comb)]
        preset: PresetArg,
    },
    /// Two-parameter sensitivity sweep on all cores: a grid of runs, one metric per
    /// controller and cell. Example: `auvlab sweep --x delay=0:2:11 --y lambda=0.1:2:10`.
    Sweep {
        /// Base config (default: scenario 1).
        #[arg(long)]
        config: Option<PathBuf>,
        /// Scenario when no config is given.
        #[arg(long, value_enum, default_value_t = PresetArg::Comb)]
        preset: PresetArg,
        /// x axis (help from the parameter table).
        #[arg(long, help = axis_help("x axis"))]
        x: String,
        /// y axis (help from the parameter table).
        #[arg(long, help = axis_help("y axis"))]
        y: String,
        /// Metric: mad_x, mad_y, mad_yaw_deg, rmse_position, cross_track_mean, control_effort.
        #[arg(long, default_value = "mad_x")]
        metric: String,
        /// Output format.
        #[arg(long, value_enum, default_value_t = BatchFormat::Csv)]
        format: BatchFormat,
        /// Write here instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Monte Carlo study on all cores: seeded runs with a random current and delay jitter;
    /// prints mean and spread of each metric per controller.
    Montecarlo {
        /// Base config (default: scenario 1).
        #[arg(long)]
        config: Option<PathBuf>,
        /// Scenario when no config is given.
        #[arg(long, value_enum, default_value_t = PresetArg::Comb)]
        preset: PresetArg,
        /// Number of runs.
        #[arg(long, default_value_t = 100)]
        runs: usize,
        /// Current speed range FROM:TO in m/s.
        #[arg(long, default_value = "0:0.3")]
        current_speed: String,
        /// Delay jitter band ± in s.
        #[arg(long, default_value_t = 0.2)]
        delay_jitter: f64,
        /// Seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Output format.
        #[arg(long, value_enum, default_value_t = BatchFormat::Csv)]
        format: BatchFormat,
        /// Write here instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Run both paper scenarios and write the analogues of Figures 1–4 as SVG files:
    /// `OUT/comb/*.svg` and `OUT/hexagon/*.svg` (paths, outputs, inputs, pjm, errors).
    Figures {
        /// Directory to write into (created if missing; existing files are replaced).
        #[arg(long)]
        out: PathBuf,
    },
}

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
        Err(msg) => {
            eprintln!("error: {msg}");
            ExitCode::FAILURE
        }
    }
}

/// `--runs` of `reproduce` and `ablation`: 1 to [`MAX_RUNS`].
fn check_runs(runs: usize) -> Result<(), String> {
    if runs == 0 || runs > MAX_RUNS {
        return Err(format!(
            "--runs must be between 1 and {MAX_RUNS}, not {runs}"
        ));
    }
    Ok(())
}

fn run_command(cmd: Command) -> Result<(), String> {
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
        Command::Lessons { format } => {
            let lessons = crate::lessons::built_in()?;
            let text = match format {
                LessonsFormat::Json => {
                    serde_json::to_string_pretty(&crate::lessons::list_json(&lessons)?)
                        .unwrap_or_default()
                }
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
        Command::Config { preset } => write_out(None, &Config::preset(preset.into()).to_json()),
        Command::Figures { out } => write_figures(&out),
        Command::Sweep {
            config,
            preset,
            x,
            y,
            metric,
            format,
            out,
            threads,
        } => {
            refuse_overwriting(out.as_deref(), config.as_deref())?;
            let base = base_config(config.as_deref(), preset)?;
            let spec = SweepSpec {
                x: parse_axis(&x)?,
                y: parse_axis(&y)?,
            };
            let metric = SweepMetric::from_key(&metric).ok_or_else(|| {
                let keys: Vec<&str> = SweepMetric::ALL.iter().map(|m| m.key()).collect();
                format!("unknown metric {metric:?}; use one of {}", keys.join(", "))
            })?;
            spec.validate(&base).map_err(|e| e.to_string())?;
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
            config,
            preset,
            runs,
            current_speed,
            delay_jitter,
            seed,
            format,
            out,
            threads,
        } => {
            refuse_overwriting(out.as_deref(), config.as_deref())?;
            let base = base_config(config.as_deref(), preset)?;
            let (a, b) = parse_range(&current_speed)?;
            let spec = MonteCarloSpec {
                runs,
                current_speed: (a, b),
                current_direction_deg: (0.0, 360.0),
                delay_jitter,
                seed,
            };
            spec.validate(&base).map_err(|e| e.to_string())?;
            let results = run_parallel(spec.runs, threads, |i| spec.run(&base, i))?;
            let text = montecarlo_report(&spec, &base, &results, format);
            write_out(out.as_deref(), &text)
        }
    }
}

fn base_config(path: Option<&Path>, preset: PresetArg) -> Result<Config, String> {
    match path {
        Some(p) => read_config(p),
        None => Ok(Config::preset(preset.into())),
    }
}

/// Parses `PARAM=FROM:TO:STEPS`.
pub fn parse_axis(text: &str) -> Result<Axis, String> {
    let err = || format!("axis {text:?} is not PARAM=FROM:TO:STEPS, e.g. lambda=0.1:2:10");
    let (name, range) = text.split_once('=').ok_or_else(err)?;
    let param = SweepParam::from_key(name.trim()).ok_or_else(|| {
        let keys: Vec<&str> = SweepParam::ALL.iter().map(|p| p.key()).collect();
        format!(
            "unknown sweep parameter {name:?}; use one of {}",
            keys.join(", ")
        )
    })?;
    let parts: Vec<&str> = range.split(':').collect();
    let [from, to, steps] = parts.as_slice() else {
        return Err(err());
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

fn parse_range(text: &str) -> Result<(f64, f64), String> {
    let err = || format!("range {text:?} is not FROM:TO");
    let (a, b) = text.split_once(':').ok_or_else(err)?;
    Ok((
        a.trim().parse().map_err(|_| err())?,
        b.trim().parse().map_err(|_| err())?,
    ))
}

/// Runs `n` independent jobs on `threads` workers (default: all cores) through
/// [`crate::parallel`], with a progress line on standard error; results are in job order
/// whatever thread ran them, and the first error in job order is the one reported.
pub fn run_parallel<T: Send>(
    n: usize,
    threads: Option<usize>,
    job: impl Fn(usize) -> Result<T, ConfigError> + Sync,
) -> Result<Vec<T>, String> {
    let show = std::io::IsTerminal::is_terminal(&std::io::stderr());
    let progress = crate::parallel::Progress::default();
    let results = crate::parallel::run_indexed(
        n,
        threads,
        &progress,
        |d| {
            if show && (d.is_multiple_of(10) || d == n) {
                eprint!("\r{d}/{n} runs ({:.0} %)", 100.0 * d as f64 / n as f64);
            }
        },
        job,
    );
    if show {
        eprintln!();
    }
    results
        .into_iter()
        .map(|r| match r {
            Some(r) => r.map_err(|e| e.to_string()),
            // Nothing cancels a command-line batch.
            None => Err("a run was skipped".to_string()),
        })
        .collect()
}

/// The controllers a batch runs (switched-off ones are left out of its reports rather than
/// counted as diverged), with their index in [`RunMetrics::metrics`].
fn running(base: &Config) -> Vec<(usize, ControllerKind)> {
    ControllerKind::ALL
        .into_iter()
        .enumerate()
        .filter(|&(_, kind)| base.controllers.enabled.includes(kind))
        .collect()
}

fn sweep_csv(
    spec: &SweepSpec,
    metric: SweepMetric,
    kinds: &[(usize, ControllerKind)],
    results: &[RunMetrics],
) -> String {
    let mut s = format!("{},{}", spec.x.param.key(), spec.y.param.key());
    for (_, kind) in kinds {
        s.push_str(&format!(",{}_{}", kind.name(), metric.key()));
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

fn montecarlo_report(
    spec: &MonteCarloSpec,
    base: &Config,
    results: &[RunMetrics],
    format: BatchFormat,
) -> String {
    let kinds = running(base);
    match format {
        BatchFormat::Csv => {
            let mut s = String::from("run,current_speed,current_direction_deg,controller,diverged");
            for m in SweepMetric::ALL {
                s.push(',');
                s.push_str(m.key());
            }
            s.push('\n');
            for (i, r) in results.iter().enumerate() {
                let c = spec.config(base, i);
                for &(k, kind) in &kinds {
                    s.push_str(&format!(
                        "{i},{},{},{},{}",
                        c.current.speed,
                        c.current.direction_deg,
                        kind.name(),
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
            for &(k, kind) in &kinds {
                let mut per = serde_json::Map::new();
                for m in SweepMetric::ALL {
                    let vals: Vec<f64> = results
                        .iter()
                        .filter_map(|r| r.metrics[k].map(|x| m.of(&x)))
                        .collect();
                    per.insert(
                        m.key().into(),
                        serde_json::to_value(Spread::of(&vals)).unwrap_or_default(),
                    );
                }
                let diverged = results.iter().filter(|r| r.metrics[k].is_none()).count();
                per.insert("diverged_runs".into(), diverged.into());
                top.insert(kind.name().into(), per.into());
            }
            serde_json::to_string_pretty(&top).unwrap_or_default()
        }
    }
}

/// Runs both paper scenarios and writes their figures under `out/comb` and `out/hexagon`,
/// printing each file written.
pub fn write_figures(out: &Path) -> Result<(), String> {
    let mut stdout = std::io::stdout().lock();
    for (name, preset) in [("comb", Preset::Comb), ("hexagon", Preset::Hexagon)] {
        let dir = out.join(name);
        std::fs::create_dir_all(&dir)
            .map_err(|e| format!("cannot create directory {}: {e}", dir.display()))?;
        let result = run_config(&Config::preset(preset))?;
        for (file, svg) in figures::figure_set(&result) {
            let path = dir.join(file);
            std::fs::write(&path, svg)
                .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
            writeln!(stdout, "{}", path.display())
                .map_err(|e| format!("cannot write to standard output: {e}"))?;
        }
    }
    Ok(())
}

/// Reads and validates a config file, with the file name in every error.
pub fn read_config(path: &Path) -> Result<Config, String> {
    let meta =
        std::fs::metadata(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    if meta.len() > crate::core::config::MAX_CONFIG_BYTES as u64 {
        return Err(format!(
            "{}: {} bytes is too large for a config",
            path.display(),
            meta.len()
        ));
    }
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    Config::from_json(&text).map_err(|e| format!("{}: {e}", path.display()))
}

/// Runs a validated config to the end.
pub fn run_config(cfg: &Config) -> Result<RunResult, String> {
    Ok(Simulation::new(cfg).map_err(|e| e.to_string())?.run())
}

/// Refuses an output path that is the input config, which writing would destroy.
fn refuse_overwriting(out: Option<&Path>, config: Option<&Path>) -> Result<(), String> {
    if let (Some(out), Some(config)) = (out, config) {
        let same = match (std::fs::canonicalize(out), std::fs::canonicalize(config)) {
            (Ok(a), Ok(b)) => a == b,
            _ => out == config,
        };
        if same {
            return Err(format!(
                "--out {} is the input config; choose another output file",
                out.display()
            ));
        }
    }
    Ok(())
}

fn write_out(path: Option<&Path>, text: &str) -> Result<(), String> {
    match path {
        Some(p) => {
            // Written beside the target and renamed, so that a failed write never leaves a
            // truncated file in place of an earlier result.
            let mut part = p.as_os_str().to_owned();
            part.push(".part");
            let part = PathBuf::from(part);
            std::fs::write(&part, text)
                .and_then(|_| std::fs::rename(&part, p))
                .map_err(|e| {
                    let _ = std::fs::remove_file(&part);
                    format!("cannot write {}: {e}", p.display())
                })
        }
        None => {
            let mut out = std::io::stdout().lock();
            out.write_all(text.as_bytes())
                .and_then(|_| {
                    if text.ends_with('\n') {
                        Ok(())
                    } else {
                        out.write_all(b"\n")
                    }
                })
                .map_err(|e| format!("cannot write to standard output: {e}"))
        }
    }
}

/// The controllers in table order, for reports.
pub fn table_order() -> [ControllerKind; crate::core::control::CONTROLLER_COUNT] {
    ControllerKind::ALL
}
