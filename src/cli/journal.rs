//! Part files of a study: JSON lines that a sharded or interrupted batch writes as its runs
//! finish, and that `--resume` and `auvlab merge` read back.
//!
//! Line 1 is the [`Header`]: the whole study (base config, spec, report format), its run
//! count, the shard and a fingerprint of the study. Every further line is one finished run,
//! `{"index": i, "result": …}`, in the order the runs finished. Each line is written with one
//! `write` call, so a killed process leaves every finished run and at most one torn last
//! line, which readers drop.

use std::fs::File;
use std::io::{BufReader, Seek as _, Write as _};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use anyhow::{anyhow, bail, Context as _};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use serde_json::Value;

/// Version of the part format, the header's `auvlab_part`.
const PART_FORMAT: u32 = 1;

/// Share `k` of `n` of a study's runs: the runs `i` with `i % n == k − 1`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// Which share, from 1.
    pub k: usize,
    /// How many shares.
    pub n: usize,
}

impl Shard {
    /// The whole study as one share (the journal of an unsharded run).
    pub const WHOLE: Shard = Shard { k: 1, n: 1 };

    /// Whether run `i` is in this share.
    pub fn holds(self, i: usize) -> bool {
        i % self.n == self.k - 1
    }

    /// The runs of this share of a study of `runs` runs.
    pub fn indices(self, runs: usize) -> impl Iterator<Item = usize> {
        (self.k - 1..runs).step_by(self.n)
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.k, self.n)
    }
}

impl std::str::FromStr for Shard {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let err = || format!("{s:?} is not K/N with 1 ≤ K ≤ N, e.g. 2/8");
        let (k, n) = s.split_once('/').ok_or_else(err)?;
        let k: usize = k.trim().parse().map_err(|_| err())?;
        let n: usize = n.trim().parse().map_err(|_| err())?;
        if k == 0 || k > n {
            return Err(err());
        }
        Ok(Shard { k, n })
    }
}

/// The first line of a part file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(super) struct Header {
    /// Version of the part format.
    pub auvlab_part: u32,
    /// Version of the auvlab that ran it.
    pub auvlab: String,
    /// [`fingerprint`] of `auvlab`, `runs` and `study`: equal for all parts of one study.
    pub fingerprint: String,
    /// Runs of the whole study.
    pub runs: usize,
    /// `K/N`.
    pub shard: String,
    /// The study's command, inputs and report format (see `study::Study`).
    pub study: Value,
}

impl Header {
    /// The header of share `shard` of `study`, which has `runs` runs.
    pub fn new(study: Value, runs: usize, shard: Shard) -> Self {
        let auvlab = env!("CARGO_PKG_VERSION").to_string();
        Header {
            auvlab_part: PART_FORMAT,
            fingerprint: fingerprint(&auvlab, runs, &study),
            auvlab,
            runs,
            shard: shard.to_string(),
            study,
        }
    }

    /// The shard this part holds.
    pub fn shard(&self) -> anyhow::Result<Shard> {
        self.shard.parse().map_err(|e: String| anyhow!("shard {e}"))
    }

    /// Why `other` is not a part of the same study as `self`, if it is not: the fields in
    /// which they differ.
    pub fn differences(&self, other: &Header) -> Option<String> {
        let mut diff = Vec::new();
        if self.auvlab != other.auvlab {
            diff.push(format!("auvlab {} vs {}", self.auvlab, other.auvlab));
        }
        if self.runs != other.runs {
            diff.push(format!("{} vs {} runs", self.runs, other.runs));
        }
        match (self.study.as_object(), other.study.as_object()) {
            (Some(a), Some(b)) => {
                let mut keys: Vec<&String> = a.keys().chain(b.keys()).collect();
                keys.sort();
                keys.dedup();
                diff.extend(
                    keys.into_iter()
                        .filter(|k| a.get(*k) != b.get(*k))
                        .map(|k| format!("study.{k}")),
                );
            }
            _ if self.study != other.study => diff.push("study".into()),
            _ => {}
        }
        if diff.is_empty() && self.fingerprint != other.fingerprint {
            diff.push("fingerprint".into());
        }
        (!diff.is_empty()).then(|| diff.join(", "))
    }
}

/// FNV-1a (64 bit) of the study's canonical JSON, in hex: a short name for a study, stable
/// across machines and runs (unlike std's randomly seeded hasher).
fn fingerprint(auvlab: &str, runs: usize, study: &Value) -> String {
    let text = serde_json::json!({ "auvlab": auvlab, "runs": runs, "study": study }).to_string();
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// One finished run, as a line of a part.
#[derive(Serialize, Deserialize)]
struct RunLine<T> {
    index: usize,
    result: T,
}

/// What a part file holds.
pub(super) struct Part<T> {
    /// Its first line.
    pub header: Header,
    /// Its finished runs, in file order.
    pub runs: Vec<(usize, T)>,
    /// Bytes up to the end of the last whole line (a torn line after it is dropped).
    pub whole_len: u64,
    /// Whether it ended in a torn line.
    pub torn: bool,
}

/// Reads the next whole line (with its `\n`) into `buf`; `false` at the end of the file or
/// before a torn last line, which is left in `buf`.
fn whole_line(reader: &mut impl std::io::BufRead, buf: &mut Vec<u8>) -> std::io::Result<bool> {
    buf.clear();
    reader.read_until(b'\n', buf)?;
    Ok(buf.last() == Some(&b'\n'))
}

/// Reads the header of `path`: `None` if it has no whole first line (empty, or written by a
/// process killed before its first line ended).
pub(super) fn read_header(path: &Path) -> anyhow::Result<Option<Header>> {
    let file = File::open(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut buf = Vec::new();
    let whole = whole_line(&mut BufReader::new(file), &mut buf)
        .with_context(|| format!("cannot read {}", path.display()))?;
    if !whole {
        return Ok(None);
    }
    parse_header(path, &buf).map(Some)
}

fn parse_header(path: &Path, line: &[u8]) -> anyhow::Result<Header> {
    let h: Header = serde_json::from_slice(line).with_context(|| {
        format!(
            "{}:1: not the header of an auvlab part (written with --shard, or OUT.partial)",
            path.display()
        )
    })?;
    if h.auvlab_part != PART_FORMAT {
        bail!(
            "{}: part format {} is not {PART_FORMAT}, which this auvlab reads",
            path.display(),
            h.auvlab_part
        );
    }
    if fingerprint(&h.auvlab, h.runs, &h.study) != h.fingerprint {
        bail!(
            "{}: the header's fingerprint does not match its study (was the file edited?)",
            path.display()
        );
    }
    h.shard().with_context(|| path.display().to_string())?;
    Ok(h)
}

/// Reads a whole part: `None` if it has no whole header line. A run line that is not valid
/// (other than a torn last line) or whose index is out of range or not in the part's shard
/// is an error naming the file and line.
pub(super) fn read_part<T: DeserializeOwned>(path: &Path) -> anyhow::Result<Option<Part<T>>> {
    let cannot = || format!("cannot read {}", path.display());
    let mut reader = BufReader::new(File::open(path).with_context(cannot)?);
    let mut buf = Vec::new();
    if !whole_line(&mut reader, &mut buf).with_context(cannot)? {
        return Ok(None);
    }
    let header = parse_header(path, &buf)?;
    let shard = header.shard()?;
    let mut whole_len = buf.len() as u64;
    let mut runs = Vec::new();
    let mut line_no = 1;
    while whole_line(&mut reader, &mut buf).with_context(cannot)? {
        line_no += 1;
        let run: RunLine<T> = serde_json::from_slice(&buf)
            .with_context(|| format!("{}:{line_no}: not a run line", path.display()))?;
        if run.index >= header.runs || !shard.holds(run.index) {
            bail!(
                "{}:{line_no}: run {} is not in shard {shard} of {} runs",
                path.display(),
                run.index,
                header.runs
            );
        }
        runs.push((run.index, run.result));
        whole_len += buf.len() as u64;
    }
    Ok(Some(Part {
        header,
        runs,
        whole_len,
        torn: !buf.is_empty(),
    }))
}

/// A part being written, shared by the worker threads.
pub(super) struct Journal {
    file: Mutex<File>,
    path: PathBuf,
}

impl Journal {
    /// Starts `path` afresh with `header`.
    pub fn create(path: &Path, header: &Header) -> anyhow::Result<Self> {
        let cannot = || format!("cannot write {}", path.display());
        let mut file = File::create(path).with_context(cannot)?;
        let mut line = serde_json::to_string(header).context("cannot serialise a header")?;
        line.push('\n');
        file.write_all(line.as_bytes()).with_context(cannot)?;
        Ok(Journal {
            file: Mutex::new(file),
            path: path.to_owned(),
        })
    }

    /// Continues `path` after its first `whole_len` bytes (dropping a torn last line).
    pub fn append(path: &Path, whole_len: u64) -> anyhow::Result<Self> {
        let cannot = || format!("cannot write {}", path.display());
        let mut file = std::fs::OpenOptions::new()
            .write(true)
            .open(path)
            .with_context(cannot)?;
        file.set_len(whole_len).with_context(cannot)?;
        file.seek(std::io::SeekFrom::End(0)).with_context(cannot)?;
        Ok(Journal {
            file: Mutex::new(file),
            path: path.to_owned(),
        })
    }

    /// Appends run `index` with its result, in one write (a kill leaves the line whole or
    /// torn, never another run's bytes inside it). A result JSON cannot carry exactly (a NaN
    /// or infinite number) is refused rather than written as something else.
    pub fn record<T: Serialize + DeserializeOwned>(
        &self,
        index: usize,
        result: &T,
    ) -> anyhow::Result<()> {
        let mut line = serde_json::to_string(&RunLine { index, result })
            .with_context(|| format!("cannot serialise run {index}"))?;
        let back: Option<RunLine<T>> = serde_json::from_str(&line).ok();
        if back.and_then(|b| serde_json::to_string(&b).ok()).as_ref() != Some(&line) {
            bail!(
                "run {index}: its result holds a number JSON cannot carry exactly \
                 (NaN or infinite), so it cannot be written to {}",
                self.path.display()
            );
        }
        line.push('\n');
        // A poisoned lock means another thread panicked while writing; its line is torn at
        // worst, which readers drop.
        let mut file = self.file.lock().unwrap_or_else(|e| e.into_inner());
        file.write_all(line.as_bytes())
            .with_context(|| format!("cannot write {}", self.path.display()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_split_the_runs_without_overlap() {
        let s: Vec<Shard> = ["1/3", "2/3", "3/3"].map(|s| s.parse().unwrap()).into();
        let mut all: Vec<usize> = s.iter().flat_map(|s| s.indices(10)).collect();
        all.sort_unstable();
        assert_eq!(all, (0..10).collect::<Vec<_>>());
        assert!(s[1].indices(10).all(|i| s[1].holds(i) && !s[0].holds(i)));
        for bad in ["0/3", "4/3", "3", "a/b", "1/0"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
    }

    #[test]
    fn a_different_study_is_told_apart_by_its_fields() {
        let a = Header::new(
            serde_json::json!({"command": "sweep", "metric": "mad_x"}),
            4,
            Shard::WHOLE,
        );
        let b = Header::new(
            serde_json::json!({"command": "sweep", "metric": "mad_y"}),
            4,
            Shard::WHOLE,
        );
        assert_eq!(a.differences(&a.clone()), None);
        assert_eq!(a.differences(&b).as_deref(), Some("study.metric"));
        assert_ne!(a.fingerprint, b.fingerprint);
    }
}
