//! Issue 30: studies bigger than one machine. `--shard K/N --out PART` runs a share of a study
//! into a part, `auvlab merge` writes exactly what the unsharded command writes, `--resume`
//! continues an interrupted part or journal to the same bytes, and progress goes to standard
//! error only.
#![cfg(not(target_arch = "wasm32"))]

use std::path::{Path, PathBuf};
use std::process::Command;

struct Out {
    code: i32,
    stdout: Vec<u8>,
    stderr: String,
}

fn auvlab_env(args: &[&str], env: &[(&str, &str)]) -> Out {
    let out = Command::new(env!("CARGO_BIN_EXE_auvlab"))
        .args(args)
        .envs(env.iter().copied())
        .output()
        .unwrap();
    Out {
        code: out.status.code().unwrap_or(-1),
        stdout: out.stdout,
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// Runs auvlab and requires success.
fn ok(args: &[&str]) -> Vec<u8> {
    let o = auvlab_env(args, &[]);
    assert_eq!(o.code, 0, "{args:?}: {}", o.stderr);
    o.stdout
}

/// Runs auvlab and requires failure; its standard error.
fn fails(args: &[&str]) -> String {
    let o = auvlab_env(args, &[]);
    assert_ne!(o.code, 0, "{args:?} succeeded");
    assert!(o.stderr.starts_with("error: "), "{args:?}: {}", o.stderr);
    o.stderr
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("auvlab-30-{name}-{}", std::process::id()));
    std::fs::remove_dir_all(&dir).ok();
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A comb config of `seconds` of simulated time, written into `dir`.
fn short_config(dir: &Path, seconds: f64) -> String {
    let cfg = ok(&["config", "--preset", "comb"]);
    let mut v: serde_json::Value = serde_json::from_slice(&cfg).unwrap();
    v["simulation"]["duration"] = serde_json::json!(seconds);
    let path = dir.join("short.json");
    std::fs::write(&path, v.to_string()).unwrap();
    path.to_str().unwrap().to_string()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Runs `study` whole into `dir/NAME/full`, then in `n` shards (alternating 1 and 2 threads)
/// and merges them, in reverse order, into `dir/NAME/merged`: the two files must be equal.
/// With `stdout`, also the merge to standard output against the study's own.
fn shards_merge_to_the_unsharded_bytes(
    dir: &Path,
    name: &str,
    study: &[&str],
    n: usize,
    stdout: bool,
) {
    let dir = dir.join(name);
    std::fs::create_dir_all(&dir).unwrap();
    let full = dir.join("full");
    ok(&[study, &["--out", s(&full), "--quiet"]].concat());
    let mut parts = Vec::new();
    for k in 1..=n {
        let part = dir.join(format!("part-{k}.jsonl"));
        let shard = format!("{k}/{n}");
        let threads = if k % 2 == 0 { "2" } else { "1" };
        let args = [
            "--shard",
            &shard,
            "--out",
            s(&part),
            "--threads",
            threads,
            "--quiet",
        ];
        ok(&[study, &args].concat());
        parts.push(part);
    }
    let merged = dir.join("merged");
    let mut args = vec!["merge", "--out", s(&merged)];
    args.extend(parts.iter().rev().map(|p| s(p)));
    ok(&args);
    let (a, b) = (
        std::fs::read(&full).unwrap(),
        std::fs::read(&merged).unwrap(),
    );
    assert!(!a.is_empty());
    assert!(
        a == b,
        "{study:?}: merged output differs from the unsharded one"
    );
    assert!(!dir.join("full.partial").exists(), "the journal is removed");
    if !stdout {
        return;
    }
    // To standard output too, as the unsharded command prints it.
    let printed = ok(&[study, &["--quiet"]].concat());
    let mut args = vec!["merge"];
    args.extend(parts.iter().map(|p| s(p)));
    assert!(ok(&args) == printed, "{study:?}: merge to standard output");
}

#[test]
fn n_shards_merged_give_the_unsharded_output_byte_for_byte() {
    let dir = scratch("merge");
    let cfg = short_config(&dir, 15.0);
    let sweep = [
        "sweep",
        "--config",
        &cfg,
        "--x",
        "delay=0:2:4",
        "--y",
        "lambda=0.1:3:3",
    ];
    let check = |name, study: &[&str], n, stdout| {
        shards_merge_to_the_unsharded_bytes(&dir, name, study, n, stdout)
    };
    check("sweep", &sweep, 3, true);
    check(
        "sweep-json",
        &[&sweep[..], &["--format", "json"]].concat(),
        5,
        true,
    );
    let mc = ["montecarlo", "--config", &cfg, "--runs", "7", "--seed", "4"];
    check("mc", &mc, 3, true);
    check(
        "mc-json",
        &[&mc[..], &["--format", "json"]].concat(),
        2,
        true,
    );
    // More shards than runs: some parts hold no run at all.
    check(
        "mc-empty",
        &["montecarlo", "--config", &cfg, "--runs", "2"],
        4,
        false,
    );
    // The paper scenarios in full (about 15 s a study in a debug build): JSON, which has every
    // digit of the means, rather than the Markdown table.
    check(
        "ablation",
        &["ablation", "--runs", "1", "--format", "json"],
        3,
        false,
    );
    check(
        "family",
        &["family", "--runs", "3", "--format", "json"],
        2,
        false,
    );
    check("reproduce", &["reproduce", "--runs", "2"], 2, false);
    std::fs::remove_dir_all(&dir).ok();
}

/// Keeps the header and `runs` run lines of `part`, then half of the next line (torn).
fn kill_after(part: &Path, runs: usize) -> Vec<u8> {
    let text = std::fs::read(part).unwrap();
    let lines: Vec<&[u8]> = text.split_inclusive(|&b| b == b'\n').collect();
    assert!(lines.len() > runs + 2, "the part has too few runs to cut");
    let mut kept: Vec<u8> = lines[..=runs].concat();
    let torn = lines[runs + 1];
    let whole = kept.clone();
    kept.extend_from_slice(&torn[..torn.len() / 2]);
    std::fs::write(part, &kept).unwrap();
    whole
}

#[test]
fn a_study_killed_halfway_and_resumed_gives_the_same_output() {
    let dir = scratch("resume");
    let cfg = short_config(&dir, 12.0);
    let sweep = [
        "sweep",
        "--config",
        &cfg,
        "--x",
        "mu=0.5:2:4",
        "--y",
        "lambda=0.2:2:3",
    ];
    let full = dir.join("full.csv");
    ok(&[&sweep[..], &["--out", s(&full), "--quiet"]].concat());

    // A shard: cut after 2 of its 6 runs, inside the third line.
    let part = dir.join("part-1.jsonl");
    let shard = [
        &sweep[..],
        &["--shard", "1/2", "--out", s(&part), "--quiet"],
    ]
    .concat();
    ok(&shard);
    let whole = kill_after(&part, 2);
    let err = fails(&shard);
    assert!(
        err.contains("--resume") && err.contains("2 finished runs"),
        "{err}"
    );
    ok(&[&shard[..], &["--resume"]].concat());
    let resumed = std::fs::read(&part).unwrap();
    assert!(
        resumed.starts_with(&whole),
        "the finished runs are kept as they were"
    );
    assert_eq!(resumed.iter().filter(|&&b| b == b'\n').count(), 1 + 6);
    let part2 = dir.join("part-2.jsonl");
    ok(&[
        &sweep[..],
        &["--shard", "2/2", "--out", s(&part2), "--quiet"],
    ]
    .concat());
    let merged = dir.join("merged.csv");
    ok(&["merge", s(&part), s(&part2), "--out", s(&merged)]);
    assert!(std::fs::read(&merged).unwrap() == std::fs::read(&full).unwrap());

    // Unsharded: the journal OUT.partial is a part of shard 1/1; an interrupted run leaves it,
    // and `--out OUT --resume` finishes OUT and removes it.
    let out = dir.join("resumed.csv");
    let journal = dir.join("resumed.csv.partial");
    ok(&[
        &sweep[..],
        &["--shard", "1/1", "--out", s(&journal), "--quiet"],
    ]
    .concat());
    kill_after(&journal, 5);
    let unsharded = [&sweep[..], &["--out", s(&out), "--quiet"]].concat();
    let err = fails(&unsharded);
    assert!(err.contains("5 finished runs"), "{err}");
    ok(&[&unsharded[..], &["--resume"]].concat());
    assert!(std::fs::read(&out).unwrap() == std::fs::read(&full).unwrap());
    assert!(!journal.exists());
    // Killed before its header was whole: nothing to keep, the run starts afresh.
    std::fs::write(&journal, b"{\"auvlab_part\":1,\"auv").unwrap();
    ok(&[&unsharded[..], &["--resume"]].concat());
    assert!(std::fs::read(&out).unwrap() == std::fs::read(&full).unwrap());
    // Resuming a finished study with no journal runs it again, to the same bytes.
    ok(&[&unsharded[..], &["--resume"]].concat());
    assert!(std::fs::read(&out).unwrap() == std::fs::read(&full).unwrap());

    // A part of another study or shard is not resumed into.
    let other = [
        "sweep",
        "--config",
        &cfg,
        "--x",
        "mu=0.5:2:4",
        "--y",
        "lambda=0.2:2:2",
    ];
    let err = fails(
        &[
            &other[..],
            &["--shard", "1/2", "--out", s(&part), "--resume"],
        ]
        .concat(),
    );
    assert!(
        err.contains("another study") && err.contains("study.spec"),
        "{err}"
    );
    let err = fails(
        &[
            &sweep[..],
            &["--shard", "2/2", "--out", s(&part), "--resume"],
        ]
        .concat(),
    );
    assert!(err.contains("holds shard 1/2, not 2/2"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn merge_refuses_other_studies_and_names_missing_and_duplicated_runs() {
    let dir = scratch("refuse");
    let cfg = short_config(&dir, 10.0);
    let mc = |seed: &str, shard: &str, part: &Path| {
        let args = [
            "montecarlo",
            "--config",
            &cfg,
            "--runs",
            "9",
            "--seed",
            seed,
        ];
        ok(&[&args[..], &["--shard", shard, "--out", s(part), "--quiet"]].concat());
    };
    let [a1, a2, a3, b2] = ["a1", "a2", "a3", "b2"].map(|n| dir.join(format!("{n}.jsonl")));
    mc("1", "1/3", &a1);
    mc("1", "2/3", &a2);
    mc("1", "3/3", &a3);
    mc("2", "2/3", &b2);
    let out = dir.join("out.csv");

    let err = fails(&["merge", s(&a1), s(&b2), s(&a3), "--out", s(&out)]);
    assert!(
        err.contains("not a part of the same study") && err.contains("study.spec"),
        "{err}"
    );
    assert!(err.contains(s(&a1)) && err.contains(s(&b2)), "{err}");

    let err = fails(&["merge", s(&a1), s(&a3), "--out", s(&out)]);
    assert!(
        err.contains("3 of 9 runs are in none of the parts") && err.contains(": 1, 4, 7"),
        "{err}"
    );
    assert!(err.contains("shard 2/3: no part given"), "{err}");

    // A part cut short is named as incomplete, its torn line too.
    std::fs::copy(&a2, dir.join("cut.jsonl")).unwrap();
    let cut = dir.join("cut.jsonl");
    kill_after(&cut, 1);
    let err = fails(&["merge", s(&a1), s(&cut), s(&a3)]);
    assert!(
        err.contains("2 of 9 runs") && err.contains("incomplete"),
        "{err}"
    );
    assert!(err.contains("torn line"), "{err}");

    let err = fails(&["merge", s(&a1), s(&a2), s(&a3), s(&a2)]);
    assert!(
        err.contains("3 runs are in more than one part: 1 (twice in"),
        "{err}"
    );

    let config = dir.join("short.json");
    let err = fails(&["merge", s(&a1), s(&config)]);
    assert!(
        err.contains(s(&config)) && err.contains("not a part"),
        "{err}"
    );
    let err = fails(&["merge", s(&a1), s(&a2), s(&a3), "--out", s(&a1)]);
    assert!(err.contains("is one of the parts"), "{err}");
    assert!(!out.exists(), "nothing written by a refused merge");

    let err = fails(&["montecarlo", "--runs", "2", "--shard", "1/2"]);
    assert!(err.contains("--shard needs --out"), "{err}");
    let err = fails(&["montecarlo", "--runs", "2", "--resume"]);
    assert!(err.contains("--resume needs --out"), "{err}");
    let err = fails(&[
        "montecarlo",
        "--runs",
        "2",
        "--shard",
        "3/2",
        "--out",
        s(&out),
    ]);
    assert!(err.contains("K/N"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn progress_goes_to_standard_error_as_plain_lines_and_never_into_the_report() {
    let dir = scratch("progress");
    let cfg = short_config(&dir, 10.0);
    let args = [
        "montecarlo",
        "--config",
        &cfg,
        "--runs",
        "6",
        "--threads",
        "1",
    ];
    let quiet = auvlab_env(&[&args[..], &["--quiet"]].concat(), &[]);
    assert_eq!(quiet.code, 0);
    assert_eq!(quiet.stderr, "", "--quiet");
    // Not a terminal: plain lines, the last one with the count and the rate.
    let shown = auvlab_env(&args, &[("AUVLAB_PROGRESS_SECS", "0")]);
    assert_eq!(shown.code, 0, "{}", shown.stderr);
    assert!(shown.stdout == quiet.stdout, "the report is the same");
    assert!(!shown.stderr.contains('\r'), "{:?}", shown.stderr);
    let last = shown.stderr.lines().last().unwrap_or_default();
    assert!(
        last.starts_with("montecarlo: 6/6 runs in ") && last.ends_with(" runs/s)"),
        "{:?}",
        shown.stderr
    );
    // A resumed shard counts the runs it kept.
    let part = dir.join("p.jsonl");
    let shard = [&args[..], &["--shard", "2/2", "--out", s(&part)]].concat();
    assert_eq!(auvlab_env(&shard, &[]).code, 0);
    let resumed = auvlab_env(
        &[&shard[..], &["--resume"]].concat(),
        &[("AUVLAB_PROGRESS_SECS", "0")],
    );
    assert_eq!(resumed.code, 0, "{}", resumed.stderr);
    assert!(
        resumed
            .stderr
            .starts_with("montecarlo shard 2/2: 3/3 runs in "),
        "{}",
        resumed.stderr
    );
    // By default a short study writes nothing there when standard error is not a terminal.
    assert_eq!(auvlab_env(&args, &[]).stderr, "");
    std::fs::remove_dir_all(&dir).ok();
}
