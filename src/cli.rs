//! The command line: `auvlab` with no arguments opens the desktop app; subcommands run the
//! core headless (no display needed).

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};

use crate::core::config::{Config, ControllerKind};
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
    /// Run both paper scenarios and write the analogues of Figures 1–4 as SVG files:
    /// `OUT/comb/*.svg` and `OUT/hexagon/*.svg` (paths, outputs, inputs, pjm, errors).
    Figures {
        /// Directory to write into (created if missing; existing files are replaced).
        #[arg(long)]
        out: PathBuf,
    },
}

/// Parses the arguments and runs; returns the process exit code.
pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            // --help and --version are "errors" that print to stdout and succeed.
            let _ = e.print();
            return if e.use_stderr() {
                ExitCode::from(2)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    let result = match cli.command {
        None => open_app(),
        Some(cmd) => run_command(cmd),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(msg) => {
            eprintln!("error: {msg}");
            ExitCode::FAILURE
        }
    }
}

#[cfg(feature = "gui")]
fn open_app() -> Result<(), String> {
    crate::app::run_native().map_err(|e| format!("could not open the desktop app: {e}"))
}

#[cfg(not(feature = "gui"))]
fn open_app() -> Result<(), String> {
    Err("this build has no GUI (built without the `gui` feature); try `auvlab --help`".into())
}

fn run_command(cmd: Command) -> Result<(), String> {
    match cmd {
        Command::Reproduce { format } => {
            let tables = report::reproduce();
            let text = match format {
                TableFormat::Text => report::tables_text(&tables),
                TableFormat::Json => report::tables_json(&tables),
            };
            write_out(None, &text)
        }
        Command::Run {
            config,
            format,
            out,
        } => {
            let cfg = read_config(&config)?;
            let result = run_config(&cfg)?;
            let text = match format {
                RunFormat::Json => report::metrics_json(&result),
                RunFormat::Csv => report::series_csv(&result),
            };
            write_out(out.as_deref(), &text)
        }
        Command::Config { preset } => write_out(None, &Config::preset(preset.into()).to_json()),
        Command::Figures { out } => write_figures(&out),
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

fn write_out(path: Option<&Path>, text: &str) -> Result<(), String> {
    match path {
        Some(p) => {
            std::fs::write(p, text).map_err(|e| format!("cannot write {}: {e}", p.display()))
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
pub fn table_order() -> [ControllerKind; 3] {
    ControllerKind::ALL
}
