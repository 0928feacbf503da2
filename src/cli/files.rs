//! Files of the command line: reading configs, writing results without ever leaving a
//! truncated file, and the figures.

use std::io::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context as _};

use crate::core::config::Config;
use crate::core::sim::{Recording, RunResult, Simulation};
use crate::core::trajectory::Preset;
use crate::core::valid::ValidConfig;
use crate::figures;

/// Runs both paper scenarios and writes their figures under `out/comb` and `out/hexagon`,
/// printing each file written.
pub fn write_figures(out: &Path) -> anyhow::Result<()> {
    let mut stdout = std::io::stdout().lock();
    for (name, preset) in [("comb", Preset::Comb), ("hexagon", Preset::Hexagon)] {
        let dir = out.join(name);
        std::fs::create_dir_all(&dir)
            .with_context(|| format!("cannot create directory {}", dir.display()))?;
        let result = run_config(&ValidConfig::new(Config::preset(preset))?);
        for (file, svg) in figures::figure_set(&result) {
            let path = dir.join(file);
            std::fs::write(&path, svg)
                .with_context(|| format!("cannot write {}", path.display()))?;
            writeln!(stdout, "{}", path.display()).context("cannot write to standard output")?;
        }
    }
    Ok(())
}

/// Reads and checks a config file, with the file name in every error.
pub fn read_config(path: &Path) -> anyhow::Result<ValidConfig> {
    let meta =
        std::fs::metadata(path).with_context(|| format!("cannot read {}", path.display()))?;
    if meta.len() > crate::core::config::MAX_CONFIG_BYTES as u64 {
        bail!(
            "{}: {} bytes is too large for a config",
            path.display(),
            meta.len()
        );
    }
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    ValidConfig::from_json(&text).with_context(|| path.display().to_string())
}

/// Runs a checked config to the end, recording its time series.
pub fn run_config(cfg: &ValidConfig) -> RunResult {
    Simulation::start(cfg, Recording::Series).run()
}

/// Refuses an output path that is the input config, which writing would destroy.
pub(super) fn refuse_overwriting(out: Option<&Path>, config: Option<&Path>) -> anyhow::Result<()> {
    if let (Some(out), Some(config)) = (out, config) {
        let same = match (std::fs::canonicalize(out), std::fs::canonicalize(config)) {
            (Ok(a), Ok(b)) => a == b,
            _ => out == config,
        };
        if same {
            bail!(
                "--out {} is the input config; choose another output file",
                out.display()
            );
        }
    }
    Ok(())
}

/// Writes `text` to `path`, or to standard output without one.
pub(super) fn write_out(path: Option<&Path>, text: &str) -> anyhow::Result<()> {
    match path {
        Some(p) => {
            // Written beside the target and renamed, so that a failed write never leaves a
            // truncated file in place of an earlier result.
            let mut part = p.as_os_str().to_owned();
            part.push(".part");
            let part = PathBuf::from(part);
            std::fs::write(&part, text)
                .and_then(|_| std::fs::rename(&part, p))
                .or_else(|e| {
                    // Best effort: the write's own error is the one to report, and a
                    // leftover .part file harms nothing.
                    let _ = std::fs::remove_file(&part);
                    Err(e).with_context(|| format!("cannot write {}", p.display()))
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
                .context("cannot write to standard output")
        }
    }
}
