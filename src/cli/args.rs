//! The command line's arguments (clap's derive): subcommands, their options and formats.

use std::path::PathBuf;

use clap::{Parser, Subcommand, ValueEnum};
use serde::{Deserialize, Serialize};

use crate::core::batch::SweepParam;
use crate::core::trajectory::Preset;

pub use super::journal::Shard;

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
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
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

/// Output format of `family`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FamilyFormat {
    /// The README's Markdown tables, for all scenarios and for delay ≤ 1.6 s and ≤ 1.2 s.
    Md,
    /// `[{"family", "subset", "scenarios", "controllers": [{"controller", "left_path",
    /// "diverged", "mad_x", "pjm_within_factor2"}, …], "pairs": [{"a", "b", "a_smaller", "of",
    /// "ratio"}, …]}, …]`, one object per subset.
    Json,
}

/// Output format of `stability`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum StabilityFormat {
    /// One line per check: PASS or FAIL, its name and its numbers.
    Text,
    /// `{"checks": [{"name", "controller", "passed", "value", "detail", "caveat"}, …]}`.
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
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AblationFormat {
    /// A Markdown table (as in the README).
    Md,
    /// `{"runs": n, "variants": [{"name", "description", "comb": {"mad_x": {...}, ...}, "hexagon": {...}}, ...]}`.
    Json,
}

/// Output format of `sweep` and `montecarlo`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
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

/// The help of `--scripts` (`reproduce`, `ablation`).
const SCRIPTS_HELP: &str = "Also run the script controllers of this config file (the JSON \
`auvlab run` takes; only its controllers.scripts and controllers.enabled.script1-script3 are \
used), each a row of its own named by its script, on the same plant, scenarios, neighbourhood \
and parameters as every other row. A file that cannot be read, switches on no script or holds \
a script that does not parse exits with 2; a script that fails while running is reported with \
its sample and line after the report is written (exit 1)";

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
        /// Script controllers beside the paper's three.
        #[arg(long, value_name = "CONFIG.json", help = SCRIPTS_HELP)]
        scripts: Option<PathBuf>,
        /// Write here instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Shards, resume and progress.
        #[command(flatten)]
        sharding: Sharding,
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
        /// Script controllers as rows after the built-in variants.
        #[arg(long, value_name = "CONFIG.json", help = SCRIPTS_HELP)]
        scripts: Option<PathBuf>,
        /// Write here instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Shards, resume and progress.
        #[command(flatten)]
        sharding: Sharding,
    },
    /// The paper's three controllers over a seeded family of generated scenarios (random
    /// six-leg waypoint paths, a current of 0–0.3 m/s from any direction, a delay of 0–2 s;
    /// crates/auvlab-core/src/batch/family.rs): how often each left the path, the spread of its MAD_x and
    /// of its estimate's fit, and in how many scenarios each pairwise ordering of MAD_x holds,
    /// over all scenarios and over those with a delay ≤ 1.6 s and ≤ 1.2 s.
    Family {
        /// Number of scenarios.
        #[arg(long, default_value_t = 30)]
        runs: usize,
        /// Seed of the family.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Output format.
        #[arg(long, value_enum, default_value_t = FamilyFormat::Md)]
        format: FamilyFormat,
        /// Write here instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Shards, resume and progress.
        #[command(flatten)]
        sharding: Sharding,
    },
    /// The guided lessons (assets/lessons/): `--format json` gives
    /// `[{"id", "title", "question", "config"}, …]` with each lesson's full config.
    Lessons {
        /// Output format.
        #[arg(long, value_enum, default_value_t = LessonsFormat::Text)]
        format: LessonsFormat,
    },
    /// Every number of a config with its symbol, unit, valid range, default, equation and
    /// help (the parameter table, crates/auvlab-core/src/params): `--format json` gives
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
    /// The stability checks of a config, as the dashboard's Stability tab shows them:
    /// Theorem 1's conditions, the nominal loops' damping, every paper controller's nominal
    /// loop through the delay it sees (with the gain-margin detuning rule's κ), and Theorem 2.
    /// `--format json` gives `{"checks": [{"name", "controller", "passed", "value", "detail",
    /// "caveat"}, …]}`.
    Stability {
        /// Path of the config JSON; without it, `--preset`'s config.
        #[arg(long)]
        config: Option<PathBuf>,
        /// The paper scenario to check when no `--config` is given.
        #[arg(long, value_enum, default_value_t = PresetArg::Comb, conflicts_with = "config")]
        preset: PresetArg,
        /// Output format.
        #[arg(long, value_enum, default_value_t = StabilityFormat::Text)]
        format: StabilityFormat,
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
        /// Where the batch starts from.
        #[command(flatten)]
        base: BatchBase,
        /// x axis (help from the parameter table).
        #[arg(long, help = axis_help("x axis"))]
        x: String,
        /// y axis (help from the parameter table).
        #[arg(long, help = axis_help("y axis"))]
        y: String,
        /// Metric: mad_x, mad_y, mad_yaw_deg, rmse_position, cross_track_mean, control_effort.
        #[arg(long, default_value = "mad_x")]
        metric: String,
        /// Where its report goes.
        #[command(flatten)]
        output: BatchOutput,
        /// Shards, resume and progress.
        #[command(flatten)]
        sharding: Sharding,
    },
    /// Monte Carlo study on all cores: seeded runs with a random current and delay jitter;
    /// prints mean and spread of each metric per controller.
    Montecarlo {
        /// Where the batch starts from.
        #[command(flatten)]
        base: BatchBase,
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
        /// Where its report goes.
        #[command(flatten)]
        output: BatchOutput,
        /// Shards, resume and progress.
        #[command(flatten)]
        sharding: Sharding,
    },
    /// Combine the parts of a sharded study (`--shard K/N --out PART`) into the report the
    /// unsharded command writes, byte for byte, in the format the parts were run with. Every
    /// run must be in exactly one part, and all parts must be of the same study.
    Merge {
        /// The part files (JSON lines), in any order.
        #[arg(required = true)]
        parts: Vec<PathBuf>,
        /// Write here instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Run both paper scenarios and write the analogues of Figures 1–4 as SVG files:
    /// `OUT/comb/*.svg` and `OUT/hexagon/*.svg` (paths, outputs, inputs, pjm, errors).
    Figures {
        /// Directory to write into (created if missing; existing files are replaced).
        #[arg(long)]
        out: PathBuf,
    },
}

/// Where a batch (sweep or Monte Carlo study) starts from.
#[derive(clap::Args, Debug)]
pub struct BatchBase {
    /// Base config (default: scenario 1).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Scenario when no config is given.
    #[arg(long, value_enum, default_value_t = PresetArg::Comb)]
    pub preset: PresetArg,
}

/// Where a batch's report goes and how many threads compute it.
#[derive(clap::Args, Debug)]
pub struct BatchOutput {
    /// Output format.
    #[arg(long, value_enum, default_value_t = BatchFormat::Csv)]
    pub format: BatchFormat,
    /// Write here instead of standard output.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
}

/// How a batch study is split and continued, and whether it reports progress.
#[derive(clap::Args, Debug, Clone, Copy, Default)]
pub struct Sharding {
    /// Run only share K of N of the study (runs i with i mod N = K − 1, K from 1) and write
    /// each finished run to `--out PART` as a JSON line; `auvlab merge` combines the parts.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<Shard>,
    /// Keep the runs already in `--out` (a part with `--shard`, else the journal
    /// `OUT.partial` of an interrupted run) and run only the missing ones.
    #[arg(long)]
    pub resume: bool,
    /// No progress on standard error.
    #[arg(long)]
    pub quiet: bool,
}
