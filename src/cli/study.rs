//! Batch studies as data: what `sweep`, `montecarlo`, `ablation`, `family` and `reproduce`
//! run and how they report it, so that a study can be split into shards, journaled as its
//! runs finish, resumed, and merged back into the report the unsharded command writes.
//!
//! A study's report depends only on its results in index order, never on which process,
//! thread or shard computed them; a part's header holds the whole study (see
//! [`super::journal`]), so `merge` needs nothing else.

use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context as _};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use super::batch::{montecarlo_report, run_jobs, running, sweep_csv, sweep_json};
use super::files::write_out;
use super::journal::{read_header, read_part, Header, Journal, Shard};
use super::progress::{Meter, Mode};
use super::{
    pretty_json, script_failure, AblationFormat, BatchFormat, FamilyFormat, Sharding, TableFormat,
};
use crate::core::ablation::{self, ScriptRows};
use crate::core::batch::{
    Family, FamilyStudy, MonteCarloSpec, Neighbourhood, RunMetrics, SweepMetric, SweepSpec,
};
use crate::core::config::{Config, ControllerKind};
use crate::core::error::ConfigError;
use crate::core::metrics::Metrics;
use crate::core::sim::{Recording, Simulation};
use crate::core::trajectory::Preset;
use crate::core::valid::ValidConfig;
use crate::report;

/// A script controller that failed in one run of a study: (its name, the failure as
/// `auvlab run` reports it, which run).
pub(super) type Failure = (String, String, String);

/// A study: its runs, and its report from their results.
pub(super) trait Runs: Sync {
    /// The result of one run.
    type Out: Serialize + DeserializeOwned + Send;
    /// The command's name, for progress lines.
    const NAME: &'static str;
    /// How many runs.
    fn count(&self) -> usize;
    /// Run number `i`.
    fn run(&self, i: usize) -> Result<Self::Out, ConfigError>;
    /// The report of all results, in index order: the bytes the command writes.
    fn render(&self, results: Vec<Self::Out>) -> anyhow::Result<String>;
    /// Whether this auvlab can run and report this study as read from a part.
    fn check(&self) -> anyhow::Result<()> {
        Ok(())
    }
    /// The script controllers' failures in run `i`'s result, which the command reports
    /// after writing its report.
    fn failures_of(&self, _i: usize, _out: &Self::Out) -> Vec<Failure> {
        Vec::new()
    }
}

/// The failures of every run of `results`, (index, result) pairs.
fn failures<'a, R: Runs>(
    runs: &R,
    results: impl IntoIterator<Item = (usize, &'a R::Out)>,
) -> Vec<Failure>
where
    R::Out: 'a,
{
    results
        .into_iter()
        .flat_map(|(i, r)| runs.failures_of(i, r))
        .collect()
}

/// Where run `run` of a scenario's neighbourhood is, for a failure's message.
fn place(preset: Preset, run: usize) -> String {
    match run {
        0 => format!("{}, Table 2's run", preset_key(preset)),
        r => format!("{}, run {r} of the neighbourhood", preset_key(preset)),
    }
}

fn preset_key(p: Preset) -> &'static str {
    match p {
        Preset::Comb => "comb",
        Preset::Hexagon => "hexagon",
    }
}

/// The error of a study whose script controllers failed: per controller, its first failure
/// and in how many runs it failed. `Ok` when none did.
fn failures_error(failures: &[Failure]) -> anyhow::Result<()> {
    let mut names: Vec<&str> = Vec::new();
    for (name, _, _) in failures {
        if !names.contains(&name.as_str()) {
            names.push(name);
        }
    }
    let parts: Vec<String> = names
        .into_iter()
        .filter_map(|name| {
            let mine: Vec<&Failure> = failures.iter().filter(|f| f.0 == name).collect();
            let (_, message, at) = mine.first()?;
            Some(match mine.len() {
                1 => format!("{message} ({at})"),
                n => format!("{message} ({at}; it failed in {n} runs)"),
            })
        })
        .collect();
    if parts.is_empty() {
        return Ok(());
    }
    bail!("{}", parts.join("; "))
}

/// `auvlab sweep`.
#[derive(Serialize, Deserialize)]
pub(super) struct SweepStudy {
    pub base: Config,
    pub spec: SweepSpec,
    pub metric: SweepMetric,
    pub format: BatchFormat,
}

impl Runs for SweepStudy {
    type Out = RunMetrics;
    const NAME: &'static str = "sweep";
    fn count(&self) -> usize {
        self.spec.runs()
    }
    fn run(&self, i: usize) -> Result<RunMetrics, ConfigError> {
        self.spec.run(&self.base, i)
    }
    fn render(&self, results: Vec<RunMetrics>) -> anyhow::Result<String> {
        let kinds = running(&self.base);
        Ok(match self.format {
            BatchFormat::Csv => sweep_csv(&self.base, &self.spec, self.metric, &kinds, &results),
            BatchFormat::Json => pretty_json(
                &sweep_json(&self.spec, self.metric, &kinds, &results),
                "the sweep",
            )?,
        })
    }
}

/// `auvlab montecarlo`.
#[derive(Serialize, Deserialize)]
pub(super) struct MonteCarloStudy {
    pub base: Config,
    pub spec: MonteCarloSpec,
    pub format: BatchFormat,
}

impl Runs for MonteCarloStudy {
    type Out = RunMetrics;
    const NAME: &'static str = "montecarlo";
    fn count(&self) -> usize {
        self.spec.runs
    }
    fn run(&self, i: usize) -> Result<RunMetrics, ConfigError> {
        self.spec.run(&self.base, i)
    }
    fn render(&self, results: Vec<RunMetrics>) -> anyhow::Result<String> {
        montecarlo_report(&self.spec, &self.base, &results, self.format)
    }
}

/// `auvlab ablation`. The variants' names are part of the study: a part written by an auvlab
/// with other variants is another study; so are the `--scripts` (their sources in full).
#[derive(Serialize, Deserialize)]
pub(super) struct AblationStudy {
    pub neighbourhood: Neighbourhood,
    pub variants: Vec<String>,
    pub format: AblationFormat,
    /// `--scripts`: script controllers as rows after the variants (absent without).
    #[serde(default, skip_serializing_if = "ScriptRows::is_empty")]
    pub scripts: ScriptRows,
}

impl AblationStudy {
    /// The study of this auvlab's variants and `scripts`.
    pub fn new(neighbourhood: Neighbourhood, format: AblationFormat, scripts: ScriptRows) -> Self {
        let variants = ablation::VARIANTS.iter().map(|v| v.name.into()).collect();
        AblationStudy {
            neighbourhood,
            variants,
            format,
            scripts,
        }
    }
}

/// One run of `auvlab ablation`, as a part's line holds it: its metrics (`null` when it
/// diverged, as before scripts existed) or a script controller's failure.
#[derive(Serialize, Deserialize)]
#[serde(untagged)]
pub(super) enum AblationRun {
    /// A script controller stopped by its own error: the lane's divergence text.
    ScriptFailed {
        /// The text, with the sample and line.
        script_failed: String,
    },
    /// The row's metrics, or `None` if it diverged.
    Finished(Option<Metrics>),
}

impl Runs for AblationStudy {
    type Out = AblationRun;
    const NAME: &'static str = "ablation";
    fn count(&self) -> usize {
        self.scripts.job_count(self.neighbourhood.runs)
    }
    fn run(&self, i: usize) -> Result<AblationRun, ConfigError> {
        let (metrics, stopped) = self.scripts.run_job(i, &self.neighbourhood)?;
        Ok(match stopped {
            Some(text) if script_failure("", &text).is_some() => AblationRun::ScriptFailed {
                script_failed: text,
            },
            _ => AblationRun::Finished(metrics),
        })
    }
    fn failures_of(&self, i: usize, out: &AblationRun) -> Vec<Failure> {
        let AblationRun::ScriptFailed { script_failed } = out else {
            return Vec::new();
        };
        let (v, s, run) = ablation::job(i, self.neighbourhood.runs);
        let name = self.scripts.rows().get(v).map(|r| r.name.clone());
        let name = name.unwrap_or_default();
        script_failure(&name, script_failed)
            .map(|message| (name, message, place(ablation::SCENARIOS[s], run)))
            .into_iter()
            .collect()
    }
    fn render(&self, results: Vec<AblationRun>) -> anyhow::Result<String> {
        // A failed script's run is left out of the means, as a diverged run is.
        let results: Vec<Option<Metrics>> = results
            .into_iter()
            .map(|r| match r {
                AblationRun::Finished(m) => m,
                AblationRun::ScriptFailed { .. } => None,
            })
            .collect();
        let study = ablation::collect_rows(&results, self.neighbourhood.runs, self.scripts.rows());
        Ok(match self.format {
            AblationFormat::Md => ablation::to_markdown(&study),
            AblationFormat::Json => pretty_json(&ablation::to_json(&study), "the ablation study")?,
        })
    }
    fn check(&self) -> anyhow::Result<()> {
        let ours = Self::new(self.neighbourhood, self.format, ScriptRows::default()).variants;
        if ours != self.variants {
            bail!(
                "the parts were run with other ablation variants ({}) than this auvlab's ({})",
                self.variants.join(", "),
                ours.join(", ")
            );
        }
        Ok(())
    }
}

/// `auvlab family`.
#[derive(Serialize, Deserialize)]
pub(super) struct FamilyRuns {
    pub family: Family,
    pub format: FamilyFormat,
}

impl Runs for FamilyRuns {
    type Out = RunMetrics;
    const NAME: &'static str = "family";
    fn count(&self) -> usize {
        self.family.runs
    }
    fn run(&self, i: usize) -> Result<RunMetrics, ConfigError> {
        self.family.run(i)
    }
    fn render(&self, results: Vec<RunMetrics>) -> anyhow::Result<String> {
        let studies: Vec<FamilyStudy> = [f64::INFINITY, 1.6, 1.2]
            .map(|cap| FamilyStudy::of(self.family, &results, cap))
            .into();
        Ok(match self.format {
            FamilyFormat::Md => studies
                .iter()
                .map(FamilyStudy::to_markdown)
                .collect::<Vec<_>>()
                .join("\n"),
            FamilyFormat::Json => pretty_json(&studies, "the study")? + "\n",
        })
    }
}

/// `auvlab reproduce`: the neighbourhood of each paper scenario, comb's runs first.
#[derive(Serialize, Deserialize)]
pub(super) struct ReproduceStudy {
    pub neighbourhood: Neighbourhood,
    pub format: TableFormat,
    /// `--scripts`: script controllers beside the paper's three (absent without).
    #[serde(default, skip_serializing_if = "ScriptRows::is_empty")]
    pub scripts: ScriptRows,
}

const REPRODUCED: [Preset; 2] = [Preset::Comb, Preset::Hexagon];

/// One run of `auvlab reproduce`, as a part's line holds it: every controller's metrics and,
/// only when there are any, the script controllers' failures.
#[derive(Serialize, Deserialize)]
pub(super) struct ReproduceRun {
    #[serde(flatten)]
    metrics: RunMetrics,
    /// (controller name, its lane's divergence text) per script controller that failed.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    script_failures: Vec<(String, String)>,
}

impl Runs for ReproduceStudy {
    type Out = ReproduceRun;
    const NAME: &'static str = "reproduce";
    fn count(&self) -> usize {
        REPRODUCED.len() * self.neighbourhood.runs
    }
    fn run(&self, i: usize) -> Result<ReproduceRun, ConfigError> {
        let runs = self.neighbourhood.runs;
        let base = report::reproduced_config(REPRODUCED[i / runs], &self.scripts);
        // What `Neighbourhood::run` does, keeping the result for its failures.
        let cfg = ValidConfig::new(self.neighbourhood.config(&base, i % runs))?;
        let result = Simulation::start(&cfg, Recording::MetricsOnly).run();
        let script_failures = result
            .lanes
            .iter()
            .filter_map(|lane| {
                let text = lane.diverged.as_ref()?.to_string();
                let name = result.name_of(lane.controller);
                script_failure(name, &text).map(|_| (name.to_string(), text))
            })
            .collect();
        Ok(ReproduceRun {
            metrics: RunMetrics::of(&result),
            script_failures,
        })
    }
    fn failures_of(&self, i: usize, out: &ReproduceRun) -> Vec<Failure> {
        let runs = self.neighbourhood.runs;
        out.script_failures
            .iter()
            .filter_map(|(name, text)| {
                let message = script_failure(name, text)?;
                Some((name.clone(), message, place(REPRODUCED[i / runs], i % runs)))
            })
            .collect()
    }
    fn render(&self, results: Vec<ReproduceRun>) -> anyhow::Result<String> {
        let tables = report::reproduce(&self.scripts);
        let mut results = results.into_iter().map(|r| r.metrics);
        let all: Vec<(Preset, Vec<RunMetrics>)> = REPRODUCED
            .map(|p| (p, results.by_ref().take(self.neighbourhood.runs).collect()))
            .into();
        // The paper's three controllers, and the scripts, by their names.
        let base = report::reproduced_config(Preset::Comb, &self.scripts);
        let kinds: Vec<(ControllerKind, String)> = base
            .controllers
            .enabled
            .kinds()
            .map(|k| (k, base.controllers.name_of(k).to_string()))
            .collect();
        let stats = report::statistics(&all, &kinds);
        Ok(match self.format {
            TableFormat::Text => {
                let mut t = report::tables_text(&tables);
                t.push('\n');
                t.push_str(&report::statistics_text(&stats));
                t
            }
            TableFormat::Json => {
                let mut v = report::tables_value(&tables);
                if let Some(obj) = v.as_object_mut() {
                    obj.insert("statistics".into(), report::statistics_value(&stats));
                }
                pretty_json(&v, "the tables")?
            }
        })
    }
}

/// Any study, as a part's header holds it: `{"command": "sweep", …its fields}`.
#[derive(Serialize, Deserialize)]
#[serde(tag = "command", rename_all = "lowercase")]
pub(super) enum Study {
    /// `auvlab sweep`.
    Sweep(SweepStudy),
    /// `auvlab montecarlo`.
    Montecarlo(MonteCarloStudy),
    /// `auvlab ablation`.
    Ablation(AblationStudy),
    /// `auvlab family`.
    Family(FamilyRuns),
    /// `auvlab reproduce`.
    Reproduce(ReproduceStudy),
}

/// `$body` with `$s` bound to the study inside `$study`, whatever its command.
macro_rules! each_study {
    ($study:expr, $s:ident => $body:expr) => {
        match $study {
            Study::Sweep($s) => $body,
            Study::Montecarlo($s) => $body,
            Study::Ablation($s) => $body,
            Study::Family($s) => $body,
            Study::Reproduce($s) => $body,
        }
    };
}

/// Where a study's report goes and how it is run.
pub(super) struct Plan<'a> {
    /// `--out`: the report, or with `--shard` the part.
    pub out: Option<&'a Path>,
    /// `--threads`.
    pub threads: Option<usize>,
    /// `--shard`, `--resume`, `--quiet`.
    pub sharding: &'a Sharding,
}

impl Study {
    /// Runs the study as `plan` says: all of it to standard output; all of it to `--out`,
    /// journaled in `OUT.partial` until the report is written; or one shard into its part.
    pub fn execute(&self, plan: &Plan) -> anyhow::Result<()> {
        each_study!(self, s => self.execute_runs(s, plan))
    }

    fn execute_runs<R: Runs>(&self, runs: &R, plan: &Plan) -> anyhow::Result<()> {
        let Sharding {
            shard,
            resume,
            quiet,
        } = *plan.sharding;
        let mode = Mode::for_stderr(quiet, true);
        match (plan.out, shard) {
            (Some(out), _) => self.journaled(runs, out, shard, resume, plan.threads, mode),
            (None, Some(_)) => bail!("--shard needs --out PART, the file its runs are written to"),
            (None, None) if resume => bail!("--resume needs --out, the file whose runs to keep"),
            (None, None) => {
                let meter = Meter::new(R::NAME, runs.count(), 0, mode);
                let all: Vec<usize> = (0..runs.count()).collect();
                let results = run_jobs(&all, plan.threads, &meter, |i| Ok(runs.run(i)?))?;
                let failures = failures(runs, results.iter().enumerate());
                write_out(None, &runs.render(results)?)?;
                failures_error(&failures)
            }
        }
    }

    /// Runs what `--out` does not hold yet of `shard` (the whole study without one),
    /// recording each run as it finishes; unsharded, then writes the report and removes the
    /// journal.
    fn journaled<R: Runs>(
        &self,
        runs: &R,
        out: &Path,
        shard: Option<Shard>,
        resume: bool,
        threads: Option<usize>,
        mode: Mode,
    ) -> anyhow::Result<()> {
        let path = match shard {
            Some(_) => out.to_owned(),
            None => partial_path(out),
        };
        let value = serde_json::to_value(self).context("cannot serialise the study")?;
        let header = Header::new(value, runs.count(), shard.unwrap_or(Shard::WHOLE));
        let (mut kept, journal) = open_journal::<R::Out>(&path, &header, resume)?;
        let whole = shard.unwrap_or(Shard::WHOLE);
        let todo: Vec<usize> = whole
            .indices(runs.count())
            .filter(|&i| kept[i].is_none())
            .collect();
        let label = match shard {
            Some(s) => format!("{} shard {s}", R::NAME),
            None => R::NAME.to_string(),
        };
        let total = whole.indices(runs.count()).count();
        let meter = Meter::new(label, total, total - todo.len(), mode);
        let new = run_jobs(&todo, threads, &meter, |i| {
            let r = runs.run(i)?;
            journal.record(i, &r)?;
            Ok(r)
        })?;
        if shard.is_some() {
            // The merge reports them with its report, failing; a failing shard would keep a
            // scheduler from starting the merge.
            let failures = failures(runs, todo.iter().copied().zip(&new));
            if let Err(e) = failures_error(&failures) {
                eprintln!("warning: {e:#}");
            }
            return Ok(());
        }
        for (i, r) in todo.into_iter().zip(new) {
            kept[i] = Some(r);
        }
        let results: Option<Vec<R::Out>> = kept.into_iter().collect();
        let results = results.ok_or_else(|| anyhow!("a run of {} is missing", path.display()))?;
        let failures = failures(runs, results.iter().enumerate());
        write_out(Some(out), &runs.render(results)?)?;
        drop(journal);
        if let Err(e) = std::fs::remove_file(&path) {
            // The report is written; a journal left behind only makes the next run ask for
            // --resume or its removal.
            eprintln!("warning: cannot remove {}: {e}", path.display());
        }
        failures_error(&failures)
    }
}

/// The journal of an unsharded `--out FILE`: `FILE.partial`.
fn partial_path(out: &Path) -> PathBuf {
    let mut p = out.as_os_str().to_owned();
    p.push(".partial");
    PathBuf::from(p)
}

/// The runs `path` already holds (slot per index of the study) and the journal to record
/// the others in. Without `resume` it is started afresh, unless it holds finished runs,
/// which are never dropped silently; with `resume` its header must be `header`.
fn open_journal<T: DeserializeOwned>(
    path: &Path,
    header: &Header,
    resume: bool,
) -> anyhow::Result<(Vec<Option<T>>, Journal)> {
    let mut kept: Vec<Option<T>> = std::iter::repeat_with(|| None).take(header.runs).collect();
    let existing = match path.try_exists() {
        Ok(true) => Some(read_part::<T>(path)),
        _ => None,
    };
    let part = match (existing, resume) {
        (None | Some(Ok(None)), _) => return Ok((kept, Journal::create(path, header)?)),
        (Some(Err(e)), true) => return Err(e),
        // Not a part, so no finished runs to lose: replaced, as --out replaces a file.
        (Some(Err(_)), false) => return Ok((kept, Journal::create(path, header)?)),
        (Some(Ok(Some(part))), _) => part,
    };
    if !resume {
        if part.runs.is_empty() {
            return Ok((kept, Journal::create(path, header)?));
        }
        bail!(
            "{} already holds {} finished runs; add --resume to keep them, or delete it to \
             start over",
            path.display(),
            part.runs.len()
        );
    }
    if let Some(diff) = part.header.differences(header) {
        bail!(
            "{} is of another study (fingerprint {}) than this command's ({}): they differ in \
             {diff}; delete it or choose another --out",
            path.display(),
            part.header.fingerprint,
            header.fingerprint
        );
    }
    if part.header.shard != header.shard {
        bail!(
            "{} holds shard {}, not {}",
            path.display(),
            part.header.shard,
            header.shard
        );
    }
    for (i, r) in part.runs {
        if kept[i].replace(r).is_some() {
            bail!("{}: run {i} is in it twice", path.display());
        }
    }
    Ok((kept, Journal::append(path, part.whole_len)?))
}

/// `auvlab merge`: the parts' report, written to `out` (standard output without it).
pub(super) fn merge(parts: &[PathBuf], out: Option<&Path>) -> anyhow::Result<()> {
    if let Some(out) = out {
        if parts.iter().any(|p| same_file(p, out)) {
            bail!(
                "--out {} is one of the parts; choose another file",
                out.display()
            );
        }
    }
    let mut headers = Vec::with_capacity(parts.len());
    for p in parts {
        let h = read_header(p)?.ok_or_else(|| {
            anyhow!(
                "{}: not a part: no whole header line (empty, or its run was killed at once)",
                p.display()
            )
        })?;
        headers.push(h);
    }
    let first = &headers[0];
    for (p, h) in parts.iter().zip(&headers).skip(1) {
        if let Some(diff) = first.differences(h) {
            bail!(
                "{} (fingerprint {}) is not a part of the same study as {} ({}): they differ \
                 in {diff}",
                p.display(),
                h.fingerprint,
                parts[0].display(),
                first.fingerprint
            );
        }
    }
    let study: Study = serde_json::from_value(first.study.clone())
        .with_context(|| format!("{}: a study this auvlab cannot run", parts[0].display()))?;
    each_study!(&study, s => merge_runs(s, parts, &headers, out))
}

fn same_file(a: &Path, b: &Path) -> bool {
    match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(a), Ok(b)) => a == b,
        _ => a == b,
    }
}

/// Reads every part's runs into their slots, checks that each run is there exactly once,
/// and writes the report.
fn merge_runs<R: Runs>(
    runs: &R,
    parts: &[PathBuf],
    headers: &[Header],
    out: Option<&Path>,
) -> anyhow::Result<()> {
    runs.check()
        .with_context(|| format!("cannot merge {}", parts[0].display()))?;
    let n = runs.count();
    if n != headers[0].runs {
        bail!(
            "{}: {} runs, but this auvlab makes {n} of its study",
            parts[0].display(),
            headers[0].runs
        );
    }
    // Each slot: the result and the part it came from.
    let mut slots: Vec<Option<(R::Out, usize)>> = std::iter::repeat_with(|| None).take(n).collect();
    let mut twice: Vec<(usize, usize, usize)> = Vec::new();
    let mut torn = Vec::new();
    for (f, p) in parts.iter().enumerate() {
        let part = read_part::<R::Out>(p)?
            .ok_or_else(|| anyhow!("{}: no whole first line", p.display()))?;
        if part.torn {
            torn.push(f);
        }
        for (i, r) in part.runs {
            match &slots[i] {
                Some((_, g)) => twice.push((i, *g, f)),
                None => slots[i] = Some((r, f)),
            }
        }
    }
    if !twice.is_empty() {
        twice.sort_unstable();
        bail!(super::merge_report::duplicated(&twice, parts));
    }
    let missing: Vec<usize> = (0..n).filter(|&i| slots[i].is_none()).collect();
    if !missing.is_empty() {
        bail!(super::merge_report::missing(
            &missing, n, parts, headers, &torn
        ));
    }
    let results: Vec<R::Out> = slots.into_iter().flatten().map(|(r, _)| r).collect();
    let failures = failures(runs, results.iter().enumerate());
    write_out(out, &runs.render(results)?)?;
    failures_error(&failures)
}
