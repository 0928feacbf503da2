//! Reports from results: the paper's tables, metrics JSON and time-series CSV. Shared by the
//! command line, the wasm API and the dashboard's exports, so all three print the same numbers.

use serde_json::{json, Map, Value};

use crate::core::ablation::ScriptRows;
use crate::core::batch::{Interval, Neighbourhood, RunMetrics};
use crate::core::config::{Config, ControllerKind};
use crate::core::metrics::Metrics;
use crate::core::sim::{RunResult, Simulation};
use crate::core::trajectory::Preset;
use crate::text::Text;

/// One row of the paper's Tables 3–4: STD and MAD of x (m), y (m) and yaw (°).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TableRow {
    /// STD_x, MAD_x, STD_y, MAD_y, STD_yaw, MAD_yaw.
    pub values: [f64; 6],
}

/// The paper's Table 3 (scenario 1, comb), rows FMFAPC, MFAPC, MFAC.
pub const PAPER_TABLE_3: [(ControllerKind, [f64; 6]); 3] = [
    (
        ControllerKind::Fmfapc,
        [19.356, 1.094, 20.066, 0.556, 24.373, 11.225],
    ),
    (
        ControllerKind::Mfapc,
        [19.733, 1.791, 20.154, 1.449, 25.043, 12.613],
    ),
    (
        ControllerKind::Mfac,
        [19.992, 3.406, 20.108, 1.985, 30.327, 15.74],
    ),
];

/// The paper's Table 4 (scenario 2, hexagon), rows FMFAPC, MFAPC, MFAC.
pub const PAPER_TABLE_4: [(ControllerKind, [f64; 6]); 3] = [
    (
        ControllerKind::Fmfapc,
        [26.461, 2.850, 31.150, 2.213, 45.020, 6.242],
    ),
    (
        ControllerKind::Mfapc,
        [26.024, 3.133, 31.418, 2.520, 45.551, 14.403],
    ),
    (
        ControllerKind::Mfac,
        [28.509, 3.213, 33.049, 7.965, 48.557, 27.807],
    ),
];

/// The paper's values for a preset and controller (`None` for a controller the paper does
/// not have).
pub fn paper_row(preset: Preset, kind: ControllerKind) -> Option<[f64; 6]> {
    let table = match preset {
        Preset::Comb => &PAPER_TABLE_3,
        Preset::Hexagon => &PAPER_TABLE_4,
    };
    table.iter().find(|(k, _)| *k == kind).map(|(_, v)| *v)
}

/// Column keys of the metrics JSON, in table order.
pub const METRIC_KEYS: [&str; 6] = [
    "std_x",
    "mad_x",
    "std_y",
    "mad_y",
    "std_yaw_deg",
    "mad_yaw_deg",
];

/// The six table values of a controller's metrics.
pub fn table_values(m: &Metrics) -> [f64; 6] {
    [m.x.std, m.x.mad, m.y.std, m.y.mad, m.yaw.std, m.yaw.mad]
}

/// Our run of both paper scenarios.
#[derive(Clone, Debug)]
pub struct Reproduction {
    /// (preset, results) for comb and hexagon.
    pub runs: Vec<(Preset, RunResult)>,
}

/// The config `auvlab reproduce` runs for `preset`: the preset's (Table 2 parameters,
/// d = 1.2 s, 0.2 m/s current) with `scripts` beside the paper's three controllers.
pub fn reproduced_config(preset: Preset, scripts: &ScriptRows) -> Config {
    let mut c = Config::preset(preset);
    scripts.add_to(&mut c);
    c
}

/// Runs both paper scenarios ([`reproduced_config`]), metrics only. A scenario whose config
/// is refused (a script that does not parse) is left out; the command line checks scripts
/// before it gets here.
pub fn reproduce(scripts: &ScriptRows) -> Reproduction {
    let runs = [Preset::Comb, Preset::Hexagon]
        .into_iter()
        .filter_map(|p| {
            let sim = Simulation::with_recording(&reproduced_config(p, scripts), false).ok()?;
            Some((p, sim.run()))
        })
        .collect();
    Reproduction { runs }
}

/// The width of the name column of a text table: the built-ins' 8, or the longest name.
fn name_width<'a>(names: impl IntoIterator<Item = &'a str>) -> usize {
    names
        .into_iter()
        .map(|n| n.chars().count())
        .fold(8, usize::max)
}

/// Metrics whose spread over a [`Neighbourhood`] `reproduce --runs N` reports: (key, value).
pub const STATISTIC_KEYS: [&str; 9] = [
    "mad_x",
    "mad_y",
    "mad_yaw_deg",
    "std_x",
    "std_y",
    "std_yaw_deg",
    "saturated_u",
    "saturated_v",
    "saturated_r",
];

fn statistic_values(m: &Metrics) -> [f64; 9] {
    [
        m.x.mad,
        m.y.mad,
        m.yaw.mad,
        m.x.std,
        m.y.std,
        m.yaw.std,
        m.saturated_fraction[0],
        m.saturated_fraction[1],
        m.saturated_fraction[2],
    ]
}

/// One controller's row of [`Statistics`]: its name (a script's own), the [`Interval`] of
/// each of [`STATISTIC_KEYS`] (`None` when no run finished) and how many runs diverged.
pub type StatisticsRow = (String, Vec<Option<Interval>>, usize);

/// Per preset and controller, the [`Interval`] of each of [`STATISTIC_KEYS`] over the runs
/// of a neighbourhood, and how many of those runs diverged.
#[derive(Clone, Debug, Default)]
pub struct Statistics {
    /// (preset, one row per controller).
    pub scenarios: Vec<(Preset, Vec<StatisticsRow>)>,
    /// Runs per scenario.
    pub runs: usize,
}

/// The statistics of `results[preset]` = the batch metrics of each run of the neighbourhood.
/// Only the controllers in `kinds` get a row (the others were switched off), each under its
/// name.
pub fn statistics(
    results: &[(Preset, Vec<RunMetrics>)],
    kinds: &[(ControllerKind, String)],
) -> Statistics {
    let mut out = Statistics::default();
    for (preset, runs) in results {
        out.runs = runs.len();
        let mut rows = Vec::new();
        for (kind, name) in kinds {
            let idx = kind.index();
            let ok: Vec<[f64; 9]> = runs
                .iter()
                .filter_map(|r| r.metrics[idx].as_ref().map(statistic_values))
                .collect();
            let diverged = runs.len() - ok.len();
            let intervals = (0..STATISTIC_KEYS.len())
                .map(|k| Interval::of(&ok.iter().map(|v| v[k]).collect::<Vec<_>>()))
                .collect();
            rows.push((name.clone(), intervals, diverged));
        }
        out.scenarios.push((*preset, rows));
    }
    out
}

/// `{"comb": {"FMFAPC": {"mad_x": {"mean", "std", "ci95", "n"}, …, "diverged": k}, …}, …}`.
pub fn statistics_value(st: &Statistics) -> Value {
    let mut top = Map::new();
    for (p, rows) in &st.scenarios {
        let mut scen = Map::new();
        for (name, intervals, diverged) in rows {
            let mut obj = Map::new();
            for (key, iv) in STATISTIC_KEYS.iter().zip(intervals) {
                obj.insert(
                    (*key).to_string(),
                    iv.map_or(
                        Value::Null,
                        |i| json!({"mean": i.mean, "std": i.std, "ci95": i.ci95, "n": i.n}),
                    ),
                );
            }
            obj.insert("diverged".into(), json!(diverged));
            scen.insert(name.clone(), Value::Object(obj));
        }
        top.insert(preset_key(*p).to_string(), Value::Object(scen));
    }
    Value::Object(top)
}

/// The statistics as text: mean ± 95 % interval (and the standard deviation) per metric.
pub fn statistics_text(st: &Statistics) -> String {
    let mut s = Text::default();
    writeln!(
        s,
        "Over {} runs per scenario: Table 2 and a seeded neighbourhood (λ and guidance gains ±{:.0} %, current direction ±{:.0}°, speed ±{:.0} %); mean ± 95 % CI (std)",
        st.runs,
        100.0 * Neighbourhood::GAIN_BAND,
        Neighbourhood::DIRECTION_BAND_DEG,
        100.0 * Neighbourhood::SPEED_BAND
    );
    let w = name_width(
        st.scenarios
            .iter()
            .flat_map(|(_, rows)| rows.iter().map(|r| r.0.as_str())),
    );
    for (p, rows) in &st.scenarios {
        writeln!(s, "\n{}", preset_key(*p));
        writeln!(
            s,
            "{:<w$} {:>24} {:>24} {:>24} {:>28}",
            "", "MAD_x (m)", "MAD_y (m)", "MAD_yaw (°)", "at limit F_u/F_v/M_r (%)"
        );
        for (name, iv, diverged) in rows {
            write!(s, "{name:<w$}");
            for i in iv.iter().take(3) {
                match i {
                    Some(i) => {
                        if i.ci95.is_finite() {
                            write!(s, " {:>9.3} ± {:>5.3} ({:>5.3})", i.mean, i.ci95, i.std);
                        } else {
                            write!(s, " {:>9.3}   (one run)  ", i.mean);
                        }
                    }
                    None => write!(s, " {:>24}", "–"),
                }
            }
            let sat: Vec<String> = iv[6..9]
                .iter()
                .map(|i| i.map_or("–".into(), |i| format!("{:.1}", 100.0 * i.mean)))
                .collect();
            write!(s, " {:>28}", sat.join(" / "));
            if *diverged > 0 {
                write!(s, "  ({diverged} diverged)");
            }
            s.push('\n');
        }
    }
    s.into_string()
}

fn preset_key(p: Preset) -> &'static str {
    match p {
        Preset::Comb => "comb",
        Preset::Hexagon => "hexagon",
    }
}

fn metrics_object(m: &Metrics) -> Map<String, Value> {
    let mut obj = Map::new();
    for (k, v) in METRIC_KEYS.iter().zip(table_values(m)) {
        obj.insert((*k).to_string(), json!(v));
    }
    obj
}

/// `{"comb": {"FMFAPC": {"std_x": …, …}, …}, "hexagon": {…}}`.
pub fn tables_value(r: &Reproduction) -> Value {
    let mut top = Map::new();
    for (p, run) in &r.runs {
        let mut scen = Map::new();
        for lane in &run.lanes {
            scen.insert(
                run.name_of(lane.controller).to_string(),
                Value::Object(metrics_object(&lane.metrics)),
            );
        }
        top.insert(preset_key(*p).to_string(), Value::Object(scen));
    }
    Value::Object(top)
}

/// Tables 3 and 4 as text: our values with the paper's beside them, three decimals.
pub fn tables_text(r: &Reproduction) -> String {
    let mut s = Text::default();
    let w = name_width(
        r.runs
            .iter()
            .flat_map(|(_, run)| run.lanes.iter().map(|l| run.name_of(l.controller))),
    );
    for (p, run) in &r.runs {
        let (title, table) = match p {
            Preset::Comb => ("Table 3 – scenario 1 (comb)", 3),
            Preset::Hexagon => ("Table 4 – scenario 2 (hexagon)", 4),
        };
        writeln!(s, "{title}: ours / paper (Table {table})");
        writeln!(
            s,
            "{:<w$} {:>17} {:>17} {:>17} {:>17} {:>17} {:>17}",
            "", "STD_x (m)", "MAD_x (m)", "STD_y (m)", "MAD_y (m)", "STD_yaw (°)", "MAD_yaw (°)"
        );
        for lane in &run.lanes {
            let ours = table_values(&lane.metrics);
            write!(s, "{:<w$}", run.name_of(lane.controller));
            match paper_row(*p, lane.controller) {
                Some(paper) => {
                    for (o, q) in ours.iter().zip(paper) {
                        write!(s, " {:>8.3} / {:>6.3}", o, q);
                    }
                }
                None => {
                    for o in ours {
                        write!(s, " {:>8.3} /      –", o);
                    }
                }
            }
            if let Some(d) = &lane.diverged {
                write!(s, "  ({d})");
            }
            s.push('\n');
        }
        s.push('\n');
    }
    s.push_str(
        "STD is eq 35's spread of the output itself; MAD is the mean absolute tracking error.\n",
    );
    s.into_string()
}

/// `{"FMFAPC": {<metric keys>, "diverged": null or "<reason>", …}, …}` for one run, with
/// RMSE, maxima, cross-track error and control effort as extra keys.
pub fn metrics_json(r: &RunResult) -> String {
    // A `Value` always serialises; its alternate Display is `to_string_pretty`'s text.
    format!("{:#}", metrics_value(r))
}

/// The value behind [`metrics_json`].
pub fn metrics_value(r: &RunResult) -> Value {
    let mut top = Map::new();
    for lane in &r.lanes {
        let m = &lane.metrics;
        let mut obj = metrics_object(m);
        obj.insert(
            "diverged".into(),
            lane.diverged
                .as_ref()
                .map_or(Value::Null, |d| json!(d.to_string())),
        );
        obj.insert("rmse_x".into(), json!(m.x.rmse));
        obj.insert("rmse_y".into(), json!(m.y.rmse));
        obj.insert("rmse_yaw_deg".into(), json!(m.yaw.rmse));
        obj.insert("max_x".into(), json!(m.x.max_abs));
        obj.insert("max_y".into(), json!(m.y.max_abs));
        obj.insert("max_yaw_deg".into(), json!(m.yaw.max_abs));
        obj.insert("cross_track_mean".into(), json!(m.cross_track_mean));
        obj.insert("cross_track_max".into(), json!(m.cross_track_max));
        obj.insert("control_effort".into(), json!(m.control_effort));
        obj.insert("saturated_fraction".into(), json!(m.saturated_fraction));
        obj.insert(
            "input_reversals_per_min".into(),
            json!(m.input_reversals_per_min),
        );
        if let Some(e) = m.pjm_rel_error {
            obj.insert("pjm_rel_error".into(), json!(e));
        }
        if let Some(w) = m.pjm_within_factor2 {
            obj.insert("pjm_within_factor2".into(), json!(w));
        }
        obj.insert("samples".into(), json!(m.samples));
        // A script controller goes by its script's name (issue 29).
        let name = r.config.controllers.name_of(lane.controller);
        top.insert(name.to_string(), Value::Object(obj));
    }
    Value::Object(top)
}

/// A CSV cell: as it is, or in double quotes (inner ones doubled) when it holds a comma, a
/// quote or a line break (RFC 4180). Every CSV the lab writes passes its texts (controller
/// names, config values) through here.
pub fn csv_cell(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

/// The cells of one CSV line as [`csv_cell`] writes them (RFC 4180 quoting; a quoted cell
/// holds no line break here): for tools and tests that read the lab's CSVs back.
pub fn csv_cells(line: &str) -> Vec<String> {
    let (mut out, mut cell, mut quoted, mut chars) =
        (Vec::new(), String::new(), false, line.chars().peekable());
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cell.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => out.push(std::mem::take(&mut cell)),
            _ => cell.push(c),
        }
    }
    out.push(cell);
    out
}

/// Every leaf of `v` as (dotted path, value): object keys and array indices joined by dots
/// (`trajectory.waypoints.0.x`); an empty object or array is a leaf.
pub fn flatten_json(v: &Value) -> Vec<(String, Value)> {
    fn walk(prefix: &str, v: &Value, out: &mut Vec<(String, Value)>) {
        let join = |k: &str| {
            if prefix.is_empty() {
                k.to_string()
            } else {
                format!("{prefix}.{k}")
            }
        };
        match v {
            Value::Object(m) if !m.is_empty() => {
                for (k, x) in m {
                    walk(&join(k), x, out);
                }
            }
            Value::Array(a) if !a.is_empty() => {
                for (i, x) in a.iter().enumerate() {
                    walk(&join(&i.to_string()), x, out);
                }
            }
            _ => out.push((prefix.to_string(), v.clone())),
        }
    }
    let mut out = Vec::new();
    walk("", v, &mut out);
    out
}

/// The lines that open every CSV export, each starting with `#` so that
/// `pandas.read_csv(path, comment="#")` skips them: what the file is (`what`, one
/// spreadsheet cell: commas become semicolons), then the config that made it, one `# config,<dotted path>,<JSON value>` row per value (three cells in a
/// spreadsheet; [`flatten_json`]'s paths, so the config rebuilds from them).
pub fn config_comment_lines(what: &str, config: &Config) -> String {
    let mut s = Text::default();
    // One cell in a spreadsheet: no comma on this line.
    writeln!(
        s,
        "# auvlab {} {}. The lines starting with # describe it: pandas reads the table with comment=\"#\".",
        env!("CARGO_PKG_VERSION"),
        what.replace(',', ";")
    );
    s.push_str("# config,path,value (JSON)\n");
    // A Config is plain data: serialising it cannot fail.
    let value = serde_json::to_value(config).unwrap_or(Value::Null);
    for (path, v) in flatten_json(&value) {
        writeln!(
            s,
            "# config,{},{}",
            csv_cell(&path),
            csv_cell(&v.to_string())
        );
    }
    s.into_string()
}

/// The run's metrics ([`metrics_value`]) as `#` lines: a header row `# metrics,controller,
/// <keys>` (arrays as `saturated_fraction.0` …) and one row per controller; an absent or
/// null value is an empty cell, a text (a divergence) is quoted.
fn metrics_comment_lines(r: &RunResult) -> String {
    let rows: Vec<(String, Vec<(String, Value)>)> = match metrics_value(r) {
        Value::Object(m) => m.into_iter().map(|(k, v)| (k, flatten_json(&v))).collect(),
        _ => Vec::new(),
    };
    let mut keys: Vec<String> = Vec::new();
    for (_, leaves) in &rows {
        for (k, _) in leaves {
            if !keys.contains(k) {
                keys.push(k.clone());
            }
        }
    }
    let mut s = Text::default();
    s.push_str("# metrics,controller");
    for k in &keys {
        write!(s, ",{}", csv_cell(k));
    }
    s.push('\n');
    for (name, leaves) in &rows {
        write!(s, "# metrics,{}", csv_cell(name));
        for k in &keys {
            let cell = match leaves.iter().find(|(key, _)| key == k).map(|(_, v)| v) {
                None | Some(Value::Null) => String::new(),
                Some(Value::String(text)) => csv_cell(text),
                Some(v) => csv_cell(&v.to_string()),
            };
            write!(s, ",{cell}");
        }
        s.push('\n');
    }
    s.into_string()
}

/// Time series of every controller as CSV, one row per controller and sample, after the
/// `#` lines of the config and the metrics that made it ([`config_comment_lines`]); with
/// `recording.true_pjm` the plant's one-sample Jacobian follows as `phi_true11` … `phi_true33`.
/// A controller without a PJM estimate (the PI references) leaves the `phi`, `fd` and
/// `resets` cells empty.
pub fn series_csv(r: &RunResult) -> String {
    let with_truth = r.config.recording.true_pjm;
    let mut s = Text::default();
    s.push_str(&config_comment_lines(
        "time series: one row per controller and sample under the config and metrics that made it",
        &r.config,
    ));
    s.push_str(&metrics_comment_lines(r));
    s.push_str(
        "controller,t_s,x_m,y_m,psi_rad,u_mps,v_mps,r_radps,x_ref_m,y_ref_m,psi_ref_rad,\
         u_ref_mps,v_ref_mps,r_ref_radps,F_u_N,F_v_N,M_r_Nm,\
         phi11,phi12,phi13,phi21,phi22,phi23,phi31,phi32,phi33,fd_u,fd_v,fd_r,\
         x_hat_m,y_hat_m,psi_hat_rad,u_hat_mps,v_hat_mps,r_hat_radps,\
         err_x_m,err_y_m,err_psi_rad,resets",
    );
    if with_truth {
        for i in 1..=3 {
            for j in 1..=3 {
                write!(s, ",phi_true{i}{j}");
            }
        }
    }
    s.push('\n');
    for lane in &r.lanes {
        let se = &lane.series;
        let name = csv_cell(r.config.controllers.name_of(lane.controller));
        for i in 0..se.len() {
            write!(s, "{name},{}", se.t[i]);
            let groups: [&[f64]; 5] = [
                &se.eta[i],
                &se.nu[i],
                &se.reference[i],
                &se.nu_ref[i],
                &se.tau[i],
            ];
            for g in groups {
                for v in g {
                    write!(s, ",{v}");
                }
            }
            match (se.phi.get(i), se.f_d.get(i)) {
                (Some(phi), Some(f_d)) => {
                    for v in phi.iter().chain(f_d) {
                        write!(s, ",{v}");
                    }
                }
                _ => s.push_str(",,,,,,,,,,,,"),
            }
            for v in se.believed[i].iter().chain(&se.error[i]) {
                write!(s, ",{v}");
            }
            match se.resets.get(i) {
                Some(m) => write!(s, ",{m}"),
                None => s.push(','),
            }
            if with_truth {
                let truth = se.phi_true.get(i).copied().unwrap_or([f64::NAN; 9]);
                for v in truth {
                    write!(s, ",{v}");
                }
            }
            s.push('\n');
        }
    }
    s.into_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metrics_json_has_the_documented_keys() {
        let mut cfg = Config::default();
        cfg.simulation.duration = Some(10.0);
        let r = Simulation::new(&cfg).unwrap().run();
        let v: Value = serde_json::from_str(&metrics_json(&r)).unwrap();
        for kind in ["FMFAPC", "MFAPC", "MFAC"] {
            for key in METRIC_KEYS {
                assert!(v[kind][key].is_number(), "{kind}.{key}");
            }
            assert!(v[kind]["diverged"].is_null());
        }
        let csv = series_csv(&r);
        let mut table = csv.lines().filter(|l| !l.starts_with('#'));
        let header_cols = table.next().unwrap().split(',').count();
        let rows: Vec<&str> = table.collect();
        assert!(rows.iter().all(|l| l.split(',').count() == header_cols));
        assert_eq!(rows.len(), 3 * 101);
    }

    /// Sets the dotted `path` of `root` (numeric segments index arrays) to `v`.
    fn set_path(root: &mut Value, path: &str, v: Value) {
        let mut at = root;
        for seg in path.split('.') {
            at = match seg.parse::<usize>() {
                Ok(i) => {
                    if !at.is_array() {
                        *at = Value::Array(Vec::new());
                    }
                    let a = at.as_array_mut().unwrap();
                    a.resize(a.len().max(i + 1), Value::Null);
                    &mut a[i]
                }
                Err(_) => {
                    if !at.is_object() {
                        *at = Value::Object(Map::new());
                    }
                    at.as_object_mut()
                        .unwrap()
                        .entry(seg)
                        .or_insert(Value::Null)
                }
            };
        }
        *at = v;
    }

    /// Issue 28: the CSV carries the config that made it (it rebuilds to the same config)
    /// and the metrics (the table's numbers), in `#` lines that a reader skips.
    #[test]
    fn the_csv_export_carries_its_config_and_metrics() {
        let mut cfg = Config::default();
        cfg.simulation.duration = Some(5.0);
        cfg.controllers.lambda = 0.75;
        let r = Simulation::new(&cfg).unwrap().run();
        let csv = series_csv(&r);
        assert!(csv.starts_with("# auvlab "), "{}", &csv[..80]);
        let mut rebuilt = Value::Null;
        let mut metric_keys = Vec::new();
        for line in csv.lines().take_while(|l| l.starts_with('#')) {
            let c = csv_cells(line);
            match (c[0].as_str(), c.get(1).map(String::as_str)) {
                ("# config", Some("path")) => {}
                ("# config", Some(path)) => {
                    set_path(&mut rebuilt, path, serde_json::from_str(&c[2]).unwrap())
                }
                ("# metrics", Some("controller")) => metric_keys = c[2..].to_vec(),
                ("# metrics", Some(name)) => {
                    let lane = r
                        .lanes
                        .iter()
                        .find(|l| l.controller.name() == name)
                        .unwrap();
                    let at = metric_keys.iter().position(|k| k == "mad_x").unwrap();
                    assert_eq!(
                        c[2 + at].parse::<f64>().unwrap(),
                        lane.metrics.x.mad,
                        "{name}"
                    );
                }
                _ => {}
            }
        }
        assert_eq!(rebuilt, serde_json::to_value(&r.config).unwrap());
        let back = Config::from_json(&rebuilt.to_string()).unwrap();
        assert_eq!(back.controllers.lambda, 0.75);
        assert_eq!(
            metric_keys.len(),
            metric_keys
                .iter()
                .collect::<std::collections::BTreeSet<_>>()
                .len()
        );
        python_reads(&csv, &r);
    }

    /// Python's csv module, where python3 is installed (and pandas, where that is too),
    /// reads the table under the `#` lines with every row as long as the header.
    fn python_reads(csv: &str, r: &RunResult) {
        let dir = std::env::temp_dir().join(format!("auvlab-csv-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("run.csv");
        std::fs::write(&path, csv).unwrap();
        let script = r##"
import csv, sys
path = sys.argv[1]
with open(path, newline="") as f:
    rows = list(csv.reader(line for line in f if not line.startswith("#")))
meta = [row for row in csv.reader(open(path, newline="")) if row[0].startswith("#")]
assert all(len(row) == len(rows[0]) for row in rows), "ragged rows"
assert all(len(row) == 3 for row in meta if row[0] == "# config"), "config rows"
try:
    import pandas
    frame = pandas.read_csv(path, comment="#")
    assert frame.shape == (len(rows) - 1, len(rows[0])), frame.shape
except ImportError:
    pass
print(len(rows) - 1, rows[0][1])
"##;
        match std::process::Command::new("python3")
            .arg("-c")
            .arg(script)
            .arg(&path)
            .output()
        {
            Ok(out) => {
                let text = String::from_utf8_lossy(&out.stdout);
                assert!(
                    out.status.success(),
                    "{}",
                    String::from_utf8_lossy(&out.stderr)
                );
                let samples: usize = r.lanes.iter().map(|l| l.series.len()).sum();
                assert_eq!(text.trim(), format!("{samples} t_s"));
            }
            Err(e) => eprintln!("python3 not run ({e}): the Rust reader above is the check"),
        }
        std::fs::remove_dir_all(&dir).ok();
    }
}
