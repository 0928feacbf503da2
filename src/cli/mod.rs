//! The command line: `auvlab` with no arguments opens the desktop app; subcommands run the
//! core headless (no display needed).

use std::path::Path;
use std::process::ExitCode;

use anyhow::{bail, Context as _};
use clap::Parser as _;

use crate::core::ablation::{ScriptRows, VARIANTS};
use crate::core::batch::{Family, MonteCarloSpec, Neighbourhood, SweepMetric, SweepSpec, MAX_RUNS};
use crate::core::config::{Config, ControllerKind};
use crate::core::valid::ValidConfig;
use crate::report;

mod args;
mod batch;
mod files;
mod journal;
mod merge_report;
mod progress;
mod study;

pub use args::{
    AblationFormat, BatchBase, BatchFormat, BatchOutput, Cli, Command, FamilyFormat, LessonsFormat,
    ParamsFormat, PresetArg, RunFormat, Shard, Sharding, StabilityFormat, TableFormat,
};
use batch::parse_range;
pub use batch::{parse_axis, run_parallel};
pub use files::{read_config, run_config, write_figures};
use files::{refuse_overwriting, write_out};
use study::{AblationStudy, FamilyRuns, MonteCarloStudy, Plan, ReproduceStudy, Study, SweepStudy};

/// Parses the process arguments: `Ok(None)` without a subcommand (the binary then opens
/// the desktop app), `Err(code)` after printing help, the version or a usage error.
pub fn parse_args() -> Result<Option<Command>, ExitCode> {
    match Cli::try_parse() {
        Ok(c) => Ok(c.command),
        Err(e) => {
            // --help and --version are "errors" that print to stdout and succeed. If even
            // printing the message fails (a closed stream) there is nowhere left to report it.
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
            if e.downcast_ref::<BadScripts>().is_some() {
                ExitCode::from(2)
            } else {
                ExitCode::FAILURE
            }
        }
    }
}

/// The context of an unusable `--scripts` file: the command's input is wrong, so it exits
/// with 2, as for a usage error, before running anything.
#[derive(Debug)]
struct BadScripts;

impl std::fmt::Display for BadScripts {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("--scripts")
    }
}

/// The script controllers of `--scripts PATH` (none without it): the config must be valid
/// (its scripts parse) and switch at least one script controller on.
fn script_rows(path: Option<&Path>) -> anyhow::Result<ScriptRows> {
    let Some(path) = path else {
        return Ok(ScriptRows::default());
    };
    let cfg = read_config(path).context(BadScripts)?;
    ScriptRows::of(&cfg)
        .ok_or_else(|| {
            anyhow::anyhow!(
                "{} switches on no script controller: set controllers.enabled.script1 (or \
                 script2, script3) to true, with its script in controllers.scripts",
                path.display()
            )
        })
        .context(BadScripts)
}

/// `text` (a lane's divergence) as `auvlab run` reports a script controller's own failure,
/// `script controller 'NAME' failed at sample k, line L: …`; `None` when it is not one (a
/// vehicle that left the path is a result, not a failure).
pub(super) fn script_failure(name: &str, text: &str) -> Option<String> {
    let (k, line, _) = crate::core::control::script::failure_location(text)?;
    let at = line.map_or(String::new(), |l| format!(", line {l}"));
    Some(format!(
        "script controller '{name}' failed at sample {k}{at}: {text}"
    ))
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
            scripts,
            out,
            threads,
            sharding,
        } => {
            check_runs(runs)?;
            refuse_overwriting(out.as_deref(), scripts.as_deref())?;
            let neighbourhood = Neighbourhood { runs, seed };
            let study = Study::Reproduce(ReproduceStudy {
                neighbourhood,
                format,
                scripts: script_rows(scripts.as_deref())?,
            });
            study.execute(&plan(out.as_deref(), threads, &sharding))
        }
        Command::Ablation {
            runs,
            seed,
            format,
            scripts,
            out,
            threads,
            sharding,
        } => {
            check_runs(runs)?;
            refuse_overwriting(out.as_deref(), scripts.as_deref())?;
            let nb = Neighbourhood { runs, seed };
            let study =
                Study::Ablation(AblationStudy::new(nb, format, ablation_scripts(&scripts)?));
            study.execute(&plan(out.as_deref(), threads, &sharding))
        }
        Command::Family {
            runs,
            seed,
            format,
            out,
            threads,
            sharding,
        } => {
            check_runs(runs)?;
            let family = Family { runs, seed };
            let study = Study::Family(FamilyRuns { family, format });
            study.execute(&plan(out.as_deref(), threads, &sharding))
        }
        Command::Merge { parts, out } => study::merge(&parts, out.as_deref()),
        other => run_single(other),
    }
}

/// The commands that are not batch studies, and the sweep and Monte Carlo studies.
fn run_single(cmd: Command) -> anyhow::Result<()> {
    match cmd {
        Command::Lessons { format } => list_lessons(format),
        Command::Params { format } => write_out(None, &params_text(format)?),
        Command::Run {
            config,
            format,
            out,
        } => run_file(&config, format, out.as_deref()),
        Command::Stability {
            config,
            preset,
            format,
            out,
        } => stability(config.as_deref(), preset, format, out.as_deref()),
        Command::Config { preset } => write_out(None, &Config::preset(preset.into()).to_json()),
        Command::Figures { out } => write_figures(&out),
        Command::Sweep {
            base,
            x,
            y,
            metric,
            output,
            sharding,
        } => sweep(&base, &x, &y, &metric, output, &sharding),
        Command::Montecarlo {
            base,
            runs,
            current_speed,
            delay_jitter,
            seed,
            output,
            sharding,
        } => {
            let (a, b) = parse_range(&current_speed)?;
            let spec = MonteCarloSpec {
                runs,
                current_speed: (a, b),
                current_direction_deg: (0.0, 360.0),
                delay_jitter,
                seed,
            };
            montecarlo(&base, spec, output, &sharding)
        }
        Command::Reproduce { .. }
        | Command::Ablation { .. }
        | Command::Family { .. }
        // Handled there; each function forwards only what the other matches.
        | Command::Merge { .. } => run_command(cmd),
    }
}

/// The `--scripts` of `ablation`: [`script_rows`], and no script named like a variant,
/// whose row it would be mistaken for.
fn ablation_scripts(path: &Option<std::path::PathBuf>) -> anyhow::Result<ScriptRows> {
    let rows = script_rows(path.as_deref())?;
    for &k in &rows.kinds {
        let name = rows.name(k);
        if VARIANTS.iter().any(|v| v.name.eq_ignore_ascii_case(&name)) {
            return Err(anyhow::anyhow!(
                "script controller '{name}' is named like an ablation variant; rename it in \
                 controllers.scripts"
            )
            .context(BadScripts));
        }
    }
    Ok(rows)
}

/// How a study runs: `out`, `threads` and the sharding flags.
fn plan<'a>(out: Option<&'a Path>, threads: Option<usize>, sharding: &'a Sharding) -> Plan<'a> {
    Plan {
        out,
        threads,
        sharding,
    }
}

/// Pretty JSON of `value`. A failure is reported, never written as an empty document.
fn pretty_json(value: &impl serde::Serialize, what: &str) -> anyhow::Result<String> {
    serde_json::to_string_pretty(value).with_context(|| format!("cannot serialise {what}"))
}

/// `auvlab lessons`.
fn list_lessons(format: LessonsFormat) -> anyhow::Result<()> {
    let lessons = crate::lessons::built_in()?;
    let text = match format {
        LessonsFormat::Json => pretty_json(&crate::lessons::list_json(&lessons)?, "the lessons")?,
        LessonsFormat::Text => lessons
            .iter()
            .map(|l| format!("{:>2}. {}: {}\n", l.id, l.title, l.question))
            .collect(),
    };
    write_out(None, &text)
}

/// `auvlab params`: the parameter table.
fn params_text(format: ParamsFormat) -> anyhow::Result<String> {
    use crate::core::params;
    Ok(match format {
        ParamsFormat::Json => pretty_json(&params::rows(), "the parameter table")? + "\n",
        ParamsFormat::Md => params::markdown(),
        ParamsFormat::Text => {
            let cfg = Config::default();
            params::all()
                .iter()
                .map(|p| {
                    format!(
                        "{:<42} {:<8} {:<8} {} (default {})\n",
                        p.path,
                        p.symbol,
                        p.unit,
                        p.allowed_in(&cfg),
                        p.default_value().map_or("none".into(), params::short)
                    )
                })
                .collect()
        }
    })
}

/// `auvlab run`: one config file.
fn run_file(config: &Path, format: RunFormat, out: Option<&Path>) -> anyhow::Result<()> {
    refuse_overwriting(out, Some(config))?;
    let cfg = read_config(config)?;
    for w in cfg.warnings() {
        eprintln!("warning: {w}");
    }
    let result = run_config(&cfg);
    let text = match format {
        RunFormat::Json => report::metrics_json(&result),
        RunFormat::Csv => report::series_csv(&result),
    };
    write_out(out, &text)?;
    script_failures(&result)
}

/// A script controller that failed (a runtime error, an operation or size limit, a bad
/// output) makes `auvlab run` fail after writing its output, with the error's sample and
/// line; a vehicle that merely left the path does not (that is a result).
fn script_failures(result: &crate::core::sim::RunResult) -> anyhow::Result<()> {
    let failed: Vec<String> = result
        .lanes
        .iter()
        .filter_map(|lane| {
            let text = lane.diverged.as_ref()?.to_string();
            script_failure(result.name_of(lane.controller), &text)
        })
        .collect();
    if failed.is_empty() {
        return Ok(());
    }
    bail!("{}", failed.join("; "))
}

/// `auvlab stability`: the checks of a config file or a preset.
fn stability(
    config: Option<&Path>,
    preset: PresetArg,
    format: StabilityFormat,
    out: Option<&Path>,
) -> anyhow::Result<()> {
    refuse_overwriting(out, config)?;
    let cfg = match config {
        Some(path) => read_config(path)?,
        None => ValidConfig::new(Config::preset(preset.into()))?,
    };
    use crate::core::stability;
    let checks = stability_checks(&cfg);
    let text = match format {
        StabilityFormat::Json => {
            // Theorem 2's certificate, checkable with numpy (README, Stability checks).
            let observer_lmi = stability::certificate(&cfg, &stability::build_observer(&cfg));
            let doc = serde_json::json!({ "checks": checks, "observer_lmi": observer_lmi });
            pretty_json(&doc, "the checks")? + "\n"
        }
        StabilityFormat::Text => checks
            .iter()
            .map(|c| {
                let verdict = if c.passed { "PASS" } else { "FAIL" };
                format!("{verdict} {}: {}\n", c.name, c.detail)
            })
            .collect(),
    };
    write_out(out, &text)
}

/// `auvlab sweep`: a grid of runs, one metric per controller and cell.
fn sweep(
    base: &BatchBase,
    x: &str,
    y: &str,
    metric: &str,
    output: BatchOutput,
    sharding: &Sharding,
) -> anyhow::Result<()> {
    let BatchOutput {
        format,
        out,
        threads,
    } = output;
    let base = base_config(base, out.as_deref())?;
    let spec = SweepSpec {
        x: parse_axis(x)?,
        y: parse_axis(y)?,
    };
    let metric = SweepMetric::from_key(metric).ok_or_else(|| {
        let keys: Vec<&str> = SweepMetric::ALL.iter().map(|m| m.key()).collect();
        anyhow::anyhow!("unknown metric {metric:?}; use one of {}", keys.join(", "))
    })?;
    spec.validate(&base)?;
    let study = Study::Sweep(SweepStudy {
        base,
        spec,
        metric,
        format,
    });
    study.execute(&plan(out.as_deref(), threads, sharding))
}

/// `auvlab montecarlo`: seeded runs with a random current and delay jitter.
fn montecarlo(
    base: &BatchBase,
    spec: MonteCarloSpec,
    output: BatchOutput,
    sharding: &Sharding,
) -> anyhow::Result<()> {
    let BatchOutput {
        format,
        out,
        threads,
    } = output;
    let base = base_config(base, out.as_deref())?;
    spec.validate(&base)?;
    let study = Study::Montecarlo(MonteCarloStudy { base, spec, format });
    study.execute(&plan(out.as_deref(), threads, sharding))
}

/// The config a batch starts from, refusing an `out` that would overwrite its file.
fn base_config(base: &BatchBase, out: Option<&Path>) -> anyhow::Result<Config> {
    refuse_overwriting(out, base.config.as_deref())?;
    match &base.config {
        // Each run of a batch checks the config it makes from this one.
        Some(p) => Ok(read_config(p)?.into_inner()),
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
