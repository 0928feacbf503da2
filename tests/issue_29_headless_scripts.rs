//! Issue 29, headless: `reproduce` and `ablation` run the script controllers of a
//! `--scripts` config as rows of their own (named by their scripts, on the same scenarios,
//! neighbourhood and parameters as the built-ins), refuse an unusable file with exit code 2,
//! report a script's failure with its sample and line, keep shards of different scripts
//! apart; and every batch CSV quotes a controller name that needs it (RFC 4180).
#![cfg(not(target_arch = "wasm32"))]

use std::path::{Path, PathBuf};
use std::process::Command;

use auvlab::core::config::{Config, ControllerKind};
use auvlab::core::control::script::{ScriptSpec, MFAC_TEMPLATE};
use auvlab::core::trajectory::Preset;
use serde_json::Value;

mod common;
use common::auvlab;

/// A fresh scratch directory for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("auvlab-i29h-{name}-{}", std::process::id()));
    std::fs::remove_dir_all(&dir).ok();
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Writes a comb config with one script controller (`script1`, on when `on`) and returns
/// its path.
fn scripts_file(dir: &Path, file: &str, name: &str, source: &str, on: bool) -> String {
    let mut cfg = Config::preset(Preset::Comb);
    cfg.controllers.scripts = vec![ScriptSpec {
        name: name.into(),
        source: source.into(),
        uses_observer: false,
    }];
    cfg.controllers.enabled.set(ControllerKind::Script1, on);
    let path = dir.join(file);
    std::fs::write(&path, cfg.to_json()).unwrap();
    path.to_str().unwrap().to_string()
}

fn close(a: &Value, b: &Value, what: &str) {
    let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
    assert!((a - b).abs() <= 1e-9, "{what}: {a} against {b}");
}

/// The MFAC template as a script reproduces the built-in MFAC's row of Tables 3 and 4 (and of
/// the statistics), and the built-in rows are those of a run without `--scripts`.
#[test]
fn reproduce_with_the_mfac_template_gives_the_built_in_mfac_row() {
    let dir = scratch("reproduce");
    let name = "MFAC, scripted";
    let file = scripts_file(&dir, "mfac.json", name, MFAC_TEMPLATE, true);
    let (code, out, err) = auvlab(&["reproduce", "--format", "json", "--scripts", &file]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let (code, plain, err) = auvlab(&["reproduce", "--format", "json"]);
    assert_eq!(code, 0, "{err}");
    let plain: Value = serde_json::from_str(&plain).unwrap();
    for scenario in ["comb", "hexagon"] {
        for key in auvlab::report::METRIC_KEYS {
            let what = format!("{scenario} {key}");
            close(&v[scenario][name][key], &v[scenario]["MFAC"][key], &what);
        }
        let stats = &v["statistics"][scenario];
        close(
            &stats[name]["mad_x"]["mean"],
            &stats["MFAC"]["mad_x"]["mean"],
            scenario,
        );
        for built_in in ["FMFAPC", "MFAPC", "MFAC"] {
            assert_eq!(
                v[scenario][built_in], plain[scenario][built_in],
                "{built_in}"
            );
        }
    }
    // The text tables name it too, the paper's columns empty.
    let (code, text, _) = auvlab(&["reproduce", "--scripts", &file]);
    assert_eq!(code, 0);
    assert!(
        text.lines()
            .any(|l| l.starts_with(name) && l.contains("/      –")),
        "{text}"
    );
    assert!(!text.contains("Script 1"), "{text}");
    std::fs::remove_dir_all(&dir).ok();
}

/// `ablation --runs 2 --scripts`: the MFAC template's row after the variants, equal to the
/// MFAC variant's.
#[test]
fn ablation_with_the_mfac_template_gives_the_mfac_variant_row() {
    let dir = scratch("ablation");
    let name = "my MFAC";
    let file = scripts_file(&dir, "mfac.json", name, MFAC_TEMPLATE, true);
    let (code, out, err) = auvlab(&[
        "ablation",
        "--runs",
        "2",
        "--format",
        "json",
        "--scripts",
        &file,
    ]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let rows = v["variants"].as_array().unwrap();
    assert_eq!(rows.len(), auvlab::core::ablation::VARIANTS.len() + 1);
    let last = rows.last().unwrap();
    assert_eq!(last["name"], name);
    assert!(
        last["description"]
            .as_str()
            .unwrap()
            .contains("controllers.scripts[0]"),
        "{last}"
    );
    let mfac = rows.iter().find(|r| r["name"] == "MFAC").unwrap();
    for scenario in ["comb", "hexagon"] {
        for key in auvlab::core::ablation::KEYS {
            for stat in ["mean", "std"] {
                let what = format!("{scenario} {key} {stat}");
                close(
                    &last[scenario][key][stat],
                    &mfac[scenario][key][stat],
                    &what,
                );
            }
        }
        assert_eq!(last[scenario]["diverged"], 0);
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// A `--scripts` file that cannot be read, switches no script on or holds a script that does
/// not parse is refused before anything runs, with exit code 2 and what is wrong.
#[test]
fn an_unusable_scripts_file_exits_2_with_a_clear_message() {
    let dir = scratch("bad");
    let missing = dir.join("missing.json");
    let off = scripts_file(&dir, "off.json", "Off", "[0.0, 0.0, 0.0]", false);
    let broken = scripts_file(&dir, "broken.json", "Broken", "let x = ;", true);
    let cases = [
        (missing.to_str().unwrap(), "cannot read"),
        (off.as_str(), "switches on no script controller"),
        (broken.as_str(), "controllers.scripts[0].source"),
    ];
    for command in ["reproduce", "ablation"] {
        for (file, says) in cases {
            let (code, out, err) = auvlab(&[command, "--runs", "1", "--scripts", file]);
            assert_eq!(code, 2, "{command} {file}: {err}");
            assert!(out.is_empty(), "{command} {file} wrote {out}");
            assert!(
                err.starts_with("error: --scripts: ") && err.contains(says),
                "{command} {file}: {err}"
            );
        }
    }
    let (_, _, err) = auvlab(&["reproduce", "--scripts", &broken]);
    assert!(err.contains("line 1, column 9"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// A script that fails while running: the report is written (its runs count as stopped),
/// then the command fails with the failure's sample and line, as `auvlab run` does.
#[test]
fn a_script_failing_at_run_time_is_reported_with_its_sample_and_line() {
    let dir = scratch("fails");
    let source = "let a = [1.0];\nif k == 5 { a[7] }\n[0.0, 0.0, 0.0]\n";
    let file = scripts_file(&dir, "fails.json", "Broken", source, true);
    let out = dir.join("tables.txt");
    let (code, _, err) = auvlab(&[
        "reproduce",
        "--scripts",
        &file,
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("script controller 'Broken' failed at sample 5, line 2")
            && err.contains("(comb, Table 2's run; it failed in 2 runs)"),
        "{err}"
    );
    let tables = std::fs::read_to_string(&out).unwrap();
    assert!(
        tables.contains("Broken") && tables.contains("(1 diverged)"),
        "{tables}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// The scripts are part of a shard's study: parts made with other scripts refuse to merge,
/// parts made with the same ones merge to the unsharded bytes.
#[test]
fn shards_with_other_scripts_refuse_to_merge() {
    let dir = scratch("shards");
    let a = scripts_file(&dir, "a.json", "Zero", "[0.0, 0.0, 0.0]", true);
    let b = scripts_file(&dir, "b.json", "Zero", "[0.0, 0.0, 0.1]", true);
    // Shard `k` of 2 of reproduce with the scripts of `scripts`, into `file`.
    let part = |k: &str, scripts: &str, file: &str| {
        let p = dir.join(file).to_str().unwrap().to_string();
        let args = ["reproduce", "--format", "json", "--scripts", scripts];
        let (code, _, err) = auvlab(&[&args[..], &["--shard", k, "--out", &p]].concat());
        assert_eq!(code, 0, "{err}");
        p
    };
    let (a1, a2) = (part("1/2", &a, "a1.jsonl"), part("2/2", &a, "a2.jsonl"));
    let b2 = part("2/2", &b, "b2.jsonl");
    let (code, _, err) = auvlab(&["merge", &a1, &b2]);
    assert_eq!(code, 1);
    assert!(err.contains("study.scripts"), "{err}");
    let (code, merged, err) = auvlab(&["merge", &a1, &a2]);
    assert_eq!(code, 0, "{err}");
    let (_, whole, _) = auvlab(&["reproduce", "--format", "json", "--scripts", &a]);
    assert_eq!(merged, whole);
    assert!(whole.contains("\"Zero\""));
    std::fs::remove_dir_all(&dir).ok();
}

/// The table under a CSV's `#` lines, as cells.
fn table(csv: &str) -> Vec<Vec<String>> {
    csv.lines()
        .filter(|l| !l.starts_with('#'))
        .map(auvlab::report::csv_cells)
        .collect()
}

/// Python's csv module (where python3 is installed) reads `path`'s table with every row as
/// long as the header, and finds `name` in column `column` (of the header with `in_header`).
fn python_reads(path: &Path, name: &str, column: usize, in_header: bool) {
    let script = r##"
import csv, sys
path, name, column, in_header = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4] == "1"
with open(path, newline="") as f:
    rows = list(csv.reader(line for line in f if not line.startswith("#")))
assert all(len(row) == len(rows[0]) for row in rows), "ragged rows"
cells = [rows[0][column]] if in_header else [row[column] for row in rows[1:]]
assert any(c.startswith(name) for c in cells), cells
print("ok")
"##;
    let flag = if in_header { "1" } else { "0" };
    match Command::new("python3")
        .args(["-c", script, path.to_str().unwrap(), name])
        .args([column.to_string().as_str(), flag])
        .output()
    {
        Ok(out) => assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        ),
        Err(e) => eprintln!("python3 not run ({e}): the Rust reader is the check"),
    }
}

/// A script named with a comma and quotes keeps its name, quoted, in the Monte Carlo CSV's
/// controller column and in the sweep CSV's column heads.
#[test]
fn a_name_with_a_comma_is_quoted_in_the_batch_csvs() {
    let dir = scratch("csv");
    let name = "Zero, \"idle\" law";
    let mut cfg = Config::preset(Preset::Comb);
    cfg.simulation.duration = Some(5.0);
    cfg.controllers.scripts = vec![ScriptSpec {
        name: name.into(),
        source: "[0.0, 0.0, 0.0]".into(),
        uses_observer: false,
    }];
    cfg.controllers.enabled =
        auvlab::core::control::Enabled::only(&[ControllerKind::Mfac, ControllerKind::Script1]);
    let config = dir.join("config.json");
    std::fs::write(&config, cfg.to_json()).unwrap();
    let config = config.to_str().unwrap();

    let mc = dir.join("mc.csv");
    let args = ["montecarlo", "--config", config, "--runs", "1"];
    let (code, _, err) = auvlab(&[&args[..], &["--out", mc.to_str().unwrap()]].concat());
    assert_eq!(code, 0, "{err}");
    let rows = table(&std::fs::read_to_string(&mc).unwrap());
    let at = rows[0].iter().position(|h| h == "controller").unwrap();
    assert_eq!(rows.len(), 3, "{rows:?}");
    assert!(rows.iter().all(|r| r.len() == rows[0].len()), "{rows:?}");
    assert_eq!(rows[2][at], name);
    python_reads(&mc, name, at, false);

    let sweep = dir.join("sweep.csv");
    let args = ["sweep", "--config", config, "--x", "lambda=0.5:0.6:1"];
    let tail = ["--y", "mu=1:1:1", "--out", sweep.to_str().unwrap()];
    let (code, _, err) = auvlab(&[&args[..], &tail[..]].concat());
    assert_eq!(code, 0, "{err}");
    let rows = table(&std::fs::read_to_string(&sweep).unwrap());
    assert_eq!(rows[0].last().unwrap(), &format!("{name}_mad_x"));
    assert!(rows.iter().all(|r| r.len() == rows[0].len()), "{rows:?}");
    python_reads(&sweep, name, rows[0].len() - 1, true);
    std::fs::remove_dir_all(&dir).ok();
}
