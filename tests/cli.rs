//! The command line as a user runs it: outputs and error handling.
#![cfg(not(target_arch = "wasm32"))]

use std::process::Command;

mod common;
use common::auvlab;

#[test]
fn config_then_run_gives_metrics_for_every_controller() {
    let dir = std::env::temp_dir().join(format!("auvlab-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (code, cfg, _) = auvlab(&["config", "--preset", "hexagon"]);
    assert_eq!(code, 0);
    let mut v: serde_json::Value = serde_json::from_str(&cfg).unwrap();
    v["simulation"]["duration"] = serde_json::json!(30.0);
    let path = dir.join("hex.json");
    std::fs::write(&path, v.to_string()).unwrap();
    let (code, out, err) = auvlab(&["run", "--config", path.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let m: serde_json::Value = serde_json::from_str(&out).unwrap();
    for k in ["FMFAPC", "MFAPC", "MFAC"] {
        assert!(
            m[k]["mad_x"].is_number() && m[k]["diverged"].is_null(),
            "{k}: {}",
            m[k]
        );
    }
    let csv = dir.join("s.csv");
    let (code, _, _) = auvlab(&[
        "run",
        "--config",
        path.to_str().unwrap(),
        "--format",
        "csv",
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(code, 0);
    // The table under the `#` lines of its config and metrics (issue 28).
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with("# auvlab "), "{}", &text[..60]);
    assert_eq!(
        text.lines().filter(|l| !l.starts_with('#')).count(),
        1 + 3 * 301
    );
}

/// Issue 11: with `recording.true_pjm` the metrics say how saturated the inputs were and how
/// far the estimate was from the plant's Jacobian; the CSV carries that Jacobian; and
/// `reproduce --runs N` adds the spread over a neighbourhood.
#[test]
fn issue_11_run_reports_saturation_and_pjm_error_and_reproduce_its_spread() {
    let dir = std::env::temp_dir().join(format!("auvlab-cli-pjm-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (_, cfg, _) = auvlab(&["config", "--preset", "comb"]);
    let mut v: serde_json::Value = serde_json::from_str(&cfg).unwrap();
    v["simulation"]["duration"] = serde_json::json!(40.0);
    v["recording"]["true_pjm"] = serde_json::json!(true);
    let path = dir.join("comb.json");
    std::fs::write(&path, v.to_string()).unwrap();
    let (code, out, err) = auvlab(&["run", "--config", path.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let m: serde_json::Value = serde_json::from_str(&out).unwrap();
    for k in ["FMFAPC", "MFAPC", "MFAC"] {
        let sat = m[k]["saturated_fraction"].as_array().unwrap();
        assert!(
            sat.len() == 3
                && sat
                    .iter()
                    .all(|x| (0.0..=1.0).contains(&x.as_f64().unwrap()))
        );
        assert!(
            m[k]["pjm_rel_error"].as_f64().unwrap() >= 0.0,
            "{k}: {}",
            m[k]
        );
        assert_eq!(m[k]["pjm_within_factor2"].as_array().unwrap().len(), 3);
    }
    let (code, csv, _) = auvlab(&["run", "--config", path.to_str().unwrap(), "--format", "csv"]);
    assert_eq!(code, 0);
    let mut table = csv.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<&str> = table.next().unwrap().split(',').collect();
    assert!(
        header.ends_with(&["phi_true32", "phi_true33"]),
        "{header:?}"
    );
    let row: Vec<&str> = table.nth(4).unwrap().split(',').collect();
    assert_eq!(row.len(), header.len());
    // Without the option the keys are absent rather than made up.
    v["recording"]["true_pjm"] = serde_json::json!(false);
    std::fs::write(&path, v.to_string()).unwrap();
    let (_, out, _) = auvlab(&["run", "--config", path.to_str().unwrap()]);
    let m: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(m["FMFAPC"].get("pjm_rel_error").is_none());

    let (code, out, err) = auvlab(&["reproduce", "--runs", "3", "--format", "json"]);
    assert_eq!(code, 0, "{err}");
    let r: serde_json::Value = serde_json::from_str(&out).unwrap();
    let s = &r["statistics"]["hexagon"]["FMFAPC"]["mad_x"];
    assert!(
        s["mean"].is_number() && s["std"].is_number() && s["ci95"].is_number(),
        "{s}"
    );
    assert!(r["comb"]["MFAC"]["mad_x"].is_number());
    let (code, _, err) = auvlab(&["reproduce", "--runs", "0"]);
    assert!(code != 0 && err.contains("--runs"), "{err}");

    // The statistics of one run are that run, with no interval.
    let (code, out, err) = auvlab(&["reproduce", "--runs", "1", "--format", "json"]);
    assert_eq!(code, 0, "{err}");
    let r: serde_json::Value = serde_json::from_str(&out).unwrap();
    for scenario in ["comb", "hexagon"] {
        for kind in ["FMFAPC", "MFAPC", "MFAC"] {
            let s = &r["statistics"][scenario][kind];
            assert_eq!(
                s["mad_x"]["mean"], r[scenario][kind]["mad_x"],
                "{scenario} {kind}"
            );
            assert_eq!(s["mad_yaw_deg"]["mean"], r[scenario][kind]["mad_yaw_deg"]);
            assert!(s["mad_x"]["ci95"].is_null() && s["mad_x"]["n"] == 1, "{s}");
        }
        // Switched-off references get no row.
        assert!(r["statistics"][scenario].get("PI").is_none());
    }
}

/// Issue 13: `auvlab lessons --format json` lists every lesson with its full config.
#[test]
fn lessons_list_their_questions_and_full_configs() {
    let (code, out, err) = auvlab(&["lessons", "--format", "json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let lessons = v.as_array().unwrap();
    assert!(lessons.len() >= 8);
    for (i, l) in lessons.iter().enumerate() {
        assert_eq!(l["id"], i + 1);
        assert!(l["title"].is_string() && l["question"].is_string());
        // A complete config: it runs as it is.
        let cfg = auvlab::core::config::Config::from_json(&l["config"].to_string()).unwrap();
        assert!(cfg.name.starts_with("Lesson "));
    }
}

/// Issue 12: `auvlab ablation` has every variant, both scenarios and the documented keys.
#[test]
fn ablation_lists_every_variant_with_intervals() {
    let (code, out, err) = auvlab(&["ablation", "--runs", "2", "--format", "json"]);
    assert_eq!(code, 0, "{err}");
    let r: serde_json::Value = serde_json::from_str(&out).unwrap();
    let variants = r["variants"].as_array().unwrap();
    let names: Vec<&str> = variants
        .iter()
        .map(|v| v["name"].as_str().unwrap())
        .collect();
    for want in [
        "FMFAPC",
        "MFAPC",
        "MFAC",
        "PI",
        "Smith-PI",
        "FMFAPC, F_N off",
    ] {
        assert!(names.contains(&want), "{want} missing from {names:?}");
    }
    for v in variants {
        assert!(v["description"].is_string());
        for scenario in ["comb", "hexagon"] {
            for key in ["mad_x", "mad_y", "mad_yaw_deg", "control_effort"] {
                let iv = &v[scenario][key];
                assert!(
                    iv["mean"].is_number() && iv["ci95"].is_number(),
                    "{} {scenario} {key}: {iv}",
                    v["name"]
                );
            }
        }
    }
    let (code, out, err) = auvlab(&["ablation", "--runs", "1", "--format", "md"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("| Smith-PI |"), "{out}");
    let (code, _, err) = auvlab(&["ablation", "--runs", "0"]);
    assert!(code != 0 && err.contains("--runs"), "{err}");
}

#[test]
fn bad_input_gives_one_clear_message_and_a_failure_code() {
    let dir = std::env::temp_dir().join(format!("auvlab-cli-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.json");
    std::fs::write(&bad, r#"{"controllers": {"zeta": 3.0}}"#).unwrap();
    let (code, out, err) = auvlab(&["run", "--config", bad.to_str().unwrap()]);
    assert_ne!(code, 0);
    assert!(out.is_empty());
    assert!(
        err.contains("controllers.zeta = 3") && err.contains("(0, 2]"),
        "{err}"
    );
    let (code, _, err) = auvlab(&["run", "--config", "/nonexistent/x.json"]);
    assert_ne!(code, 0);
    assert!(
        err.starts_with("error: cannot read /nonexistent/x.json"),
        "{err}"
    );
    let (code, _, err) = auvlab(&["sweep", "--x", "lambda=1:2", "--y", "delay=0:1:2"]);
    assert_ne!(code, 0);
    assert!(err.contains("PARAM=FROM:TO:STEPS"), "{err}");
    let (code, _, err) = auvlab(&["reproduce", "--format", "xml"]);
    assert_ne!(code, 0);
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn reproduce_json_has_both_scenarios_and_the_documented_keys() {
    let (code, out, _) = auvlab(&["reproduce", "--format", "json"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for sc in ["comb", "hexagon"] {
        for k in ["FMFAPC", "MFAPC", "MFAC"] {
            for key in [
                "std_x",
                "mad_x",
                "std_y",
                "mad_y",
                "std_yaw_deg",
                "mad_yaw_deg",
            ] {
                assert!(v[sc][k][key].is_number(), "{sc}.{k}.{key}");
            }
        }
    }
}

/// Regression: `--out` naming the input config replaced the config with the results.
#[test]
fn the_output_may_not_overwrite_the_input_config() {
    let dir = std::env::temp_dir().join(format!("auvlab-cli-same-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (_, cfg, _) = auvlab(&["config"]);
    let path = dir.join("c.json");
    std::fs::write(&path, &cfg).unwrap();
    let p = path.to_str().unwrap();
    let (code, _, err) = auvlab(&["run", "--config", p, "--out", p]);
    assert_ne!(code, 0);
    assert!(err.contains("is the input config"), "{err}");
    assert_eq!(std::fs::read_to_string(&path).unwrap(), cfg);
}

/// Regression: controllers switched off were reported as diverged in batch outputs.
#[test]
fn batch_reports_leave_out_controllers_that_are_off() {
    let dir = std::env::temp_dir().join(format!("auvlab-cli-off-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (_, cfg, _) = auvlab(&["config"]);
    let mut v: serde_json::Value = serde_json::from_str(&cfg).unwrap();
    v["controllers"]["enabled"]["mfac"] = serde_json::json!(false);
    v["simulation"]["duration"] = serde_json::json!(20.0);
    let path = dir.join("no_mfac.json");
    std::fs::write(&path, v.to_string()).unwrap();
    let p = path.to_str().unwrap();
    let (code, csv, err) = auvlab(&[
        "sweep",
        "--config",
        p,
        "--x",
        "lambda=0.3:0.6:2",
        "--y",
        "mu=0.5:1:2",
    ]);
    assert_eq!(code, 0, "{err}");
    // Under the `#` lines of its base config (issue 28).
    assert!(csv
        .lines()
        .any(|l| l == "# config,controllers.enabled.mfac,false"));
    let mut table = csv.lines().filter(|l| !l.starts_with('#'));
    assert_eq!(table.next(), Some("lambda,mu,FMFAPC_mad_x,MFAPC_mad_x"));
    assert_eq!(table.count(), 4);
    let (code, json, err) = auvlab(&[
        "montecarlo",
        "--config",
        p,
        "--runs",
        "3",
        "--format",
        "json",
    ]);
    assert_eq!(code, 0, "{err}");
    let m: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert!(m.get("MFAC").is_none(), "{m}");
    assert_eq!(m["MFAPC"]["diverged_runs"], 0);
}

/// Issue 25: `auvlab stability --format json` has, per paper controller, the check of its
/// nominal loop through the delay it sees, with the largest |z| as `value`; a config file
/// with the detuning switch on turns the baselines' checks to passed.
#[test]
fn issue_25_stability_json_has_the_delayed_loop_check_per_paper_controller() {
    let delayed = |args: &[&str]| {
        let (code, out, err) = auvlab(args);
        assert_eq!(code, 0, "{err}");
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        let checks = v["checks"].as_array().unwrap().clone();
        assert!(
            checks.iter().any(|c| c["controller"].is_null()),
            "general checks"
        );
        ["MFAC", "MFAPC", "FMFAPC"].map(|k| {
            let c = checks
                .iter()
                .find(|c| c["controller"] == k && c["name"].as_str().unwrap().contains("delay"))
                .unwrap_or_else(|| panic!("no delayed-loop check for {k}: {v}"))
                .clone();
            (c["passed"].as_bool().unwrap(), c["value"].as_f64().unwrap())
        })
    };
    let [mfac, mfapc, fmfapc] = delayed(&["stability", "--preset", "comb", "--format", "json"]);
    assert!(
        !mfac.0 && mfac.1 > 1.0 && !mfapc.0 && mfapc.1 > 1.0,
        "{mfac:?} {mfapc:?}"
    );
    assert!(fmfapc.0 && fmfapc.1 < 1.0, "{fmfapc:?}");

    let dir = std::env::temp_dir().join(format!("auvlab-cli-stab-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (_, cfg, _) = auvlab(&["config", "--preset", "hexagon"]);
    let mut v: serde_json::Value = serde_json::from_str(&cfg).unwrap();
    v["controllers"]["detune_for_delay"] = serde_json::json!(true);
    let path = dir.join("detuned.json");
    std::fs::write(&path, v.to_string()).unwrap();
    let [mfac, mfapc, _] = delayed(&[
        "stability",
        "--config",
        path.to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert!(
        mfac.0 && mfac.1 < 1.0 && mfapc.0 && mfapc.1 < 1.0,
        "{mfac:?} {mfapc:?}"
    );
    // --preset and --config together are refused.
    let (code, _, err) = auvlab(&[
        "stability",
        "--config",
        path.to_str().unwrap(),
        "--preset",
        "comb",
    ]);
    assert_ne!(code, 0, "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// Issue 26: an output that cannot be written fails the command (exit code ≠ 0) with a
/// message that names the path, for every subcommand with `--out`, and for standard output
/// when it is closed; nothing is reported as done.
#[test]
fn issue_26_an_output_that_cannot_be_written_fails_with_its_path() {
    let dir = std::env::temp_dir().join(format!("auvlab-cli-26-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (code, cfg, _) = auvlab(&["config", "--preset", "comb"]);
    assert_eq!(code, 0);
    let mut v: serde_json::Value = serde_json::from_str(&cfg).unwrap();
    v["simulation"]["duration"] = serde_json::json!(5.0);
    let config = dir.join("short.json");
    std::fs::write(&config, v.to_string()).unwrap();
    let config = config.to_str().unwrap();
    // A directory that does not exist: the write (of the .part file) fails.
    let out = dir.join("no-such-dir").join("out.txt");
    let out = out.to_str().unwrap();
    let cases: [&[&str]; 5] = [
        &["run", "--config", config, "--out", out],
        &["stability", "--config", config, "--out", out],
        &[
            "sweep",
            "--config",
            config,
            "--x",
            "lambda=0.5:1:2",
            "--y",
            "mu=0.5:1:1",
            "--out",
            out,
        ],
        &[
            "montecarlo",
            "--config",
            config,
            "--runs",
            "2",
            "--out",
            out,
        ],
        &["family", "--runs", "1", "--out", out],
    ];
    for args in cases {
        let (code, stdout, err) = auvlab(args);
        assert_ne!(code, 0, "{args:?} succeeded: {stdout}");
        assert!(
            err.contains(out),
            "{args:?}: the message names no path: {err}"
        );
        assert!(err.starts_with("error: cannot write"), "{args:?}: {err}");
    }

    // Standard output closed (a pipe whose reader is gone): the error is reported, exit ≠ 0.
    // 60 s of CSV (≈ 0.7 MB) is more than a pipe buffers, so the write fails whenever the
    // reader goes.
    v["simulation"]["duration"] = serde_json::json!(60.0);
    let long = dir.join("long.json");
    std::fs::write(&long, v.to_string()).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_auvlab"))
        .args(["run", "--config", long.to_str().unwrap(), "--format", "csv"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let result = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&result.stderr);
    assert_ne!(result.status.code(), Some(0), "{err}");
    assert!(err.contains("cannot write to standard output"), "{err}");
}

// ---- Issue 29: script controllers on the command line ----

/// A 40 s comb config with the built-in MFAC and `source` as script 1, named `name`,
/// written to a fresh directory; (directory, config path).
fn issue29_config(tag: &str, name: &str, source: &str) -> (std::path::PathBuf, String) {
    let dir = std::env::temp_dir().join(format!("auvlab-cli-29-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (code, cfg, _) = auvlab(&["config", "--preset", "comb"]);
    assert_eq!(code, 0);
    let mut v: serde_json::Value = serde_json::from_str(&cfg).unwrap();
    v["simulation"]["duration"] = serde_json::json!(40.0);
    v["controllers"]["scripts"] = serde_json::json!([{"name": name, "source": source}]);
    v["controllers"]["enabled"] =
        serde_json::json!({"fmfapc": false, "mfapc": false, "mfac": true, "script1": true});
    let path = dir.join("script.json");
    std::fs::write(&path, v.to_string()).unwrap();
    (dir, path.to_str().unwrap().to_string())
}

#[test]
fn issue29_run_lists_a_script_controller_under_its_name_with_the_same_keys() {
    let mfac = std::fs::read_to_string("assets/controllers/mfac.rhai").unwrap();
    let (dir, path) = issue29_config("json", "My MFAC", &mfac);
    let (code, out, err) = auvlab(&["run", "--config", &path]);
    assert_eq!(code, 0, "{err}");
    let m: serde_json::Value = serde_json::from_str(&out).unwrap();
    let (mine, builtin) = (
        m["My MFAC"].as_object().unwrap(),
        m["MFAC"].as_object().unwrap(),
    );
    assert!(m.get("Script 1").is_none(), "named by its script: {out}");
    let keys =
        |o: &serde_json::Map<String, serde_json::Value>| o.keys().cloned().collect::<Vec<_>>();
    assert_eq!(keys(mine), keys(builtin));
    assert_eq!(mine["mad_x"], builtin["mad_x"], "the template is MFAC");
    // The CSV names it too, and a sweep over a base config with a script runs it.
    let (code, csv, err) = auvlab(&["run", "--config", &path, "--format", "csv"]);
    assert_eq!(code, 0, "{err}");
    assert!(csv.lines().any(|l| l.starts_with("My MFAC,")));
    let (code, sweep, err) = auvlab(&[
        "sweep",
        "--config",
        &path,
        "--x",
        "lambda=0.5:1:2",
        "--y",
        "zeta=0.5:0.8:1",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(sweep.contains("My MFAC"), "{sweep}");
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn issue29_a_failing_script_makes_run_exit_non_zero_with_its_sample_and_line() {
    let source = "let a = [1.0];\nif k == 5 { a[7] }\n[0.0, 0.0, 0.0]\n";
    let (dir, path) = issue29_config("fail", "Broken", source);
    let (code, out, err) = auvlab(&["run", "--config", &path]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("script controller 'Broken' failed at sample 5, line 2"),
        "{err}"
    );
    // The output is still written: the other controllers' metrics stand.
    let m: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(m["MFAC"]["diverged"].is_null());
    // A script that does not parse is a config error naming its field and line.
    let (dir2, path) = issue29_config("parse", "Typo", "let a = ;\n[0.0, 0.0, 0.0]");
    let (code, _, err) = auvlab(&["run", "--config", &path]);
    assert_eq!(code, 1);
    assert!(
        err.contains("controllers.scripts[0].source") && err.contains("line 1"),
        "{err}"
    );
    std::fs::remove_dir_all(dir).ok();
    std::fs::remove_dir_all(dir2).ok();
}
