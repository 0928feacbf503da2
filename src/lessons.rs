//! Guided lessons through the paper's argument: each loads a scenario, says where to look,
//! asks one question and answers it from *that run's own numbers* once it has finished.
//!
//! # Format
//!
//! A lesson is a JSON file (the built-in ones are `assets/lessons/NN.json`):
//!
//! ```json
//! {
//!   "id": 3,
//!   "title": "Add the 1.2 s delay",
//!   "text": "A few sentences, with the equation numbers.",
//!   "preset": "comb",
//!   "changes": {"controllers.enabled": {"mfac": true, "mfapc": false, "fmfapc": false},
//!               "recording.true_pjm": true},
//!   "tab": "inputs",
//!   "look_at": "Which tab and curves to look at.",
//!   "question": "One question.",
//!   "answer": "F_u is at its limit {MFAC.saturated_fraction.0:%0} % of the time …",
//!   "metrics": ["saturated_fraction", "input_reversals_per_min", "mad_x"]
//! }
//! ```
//!
//! * `preset` is `comb` or `hexagon`; `changes` maps dotted config paths (those of
//!   `auvlab config`) to their new values. The lesson's config is the preset with those
//!   changes, validated as any config.
//! * `tab` is one of `paths`, `outputs`, `velocities`, `inputs`, `errors`, `pjm`, `observer`,
//!   `stability`, `step`, `sweep`, `montecarlo`, `script` (the script editor).
//! * `answer` is a template. `{path}` inserts a number or text of the run: `FMFAPC.mad_x`
//!   (any key of `auvlab run`'s metrics JSON, per controller; arrays by index, e.g.
//!   `MFAC.saturated_fraction.0`), `config.current.speed` (any config value),
//!   `observer.est_err_u`, `observer.meas_err_u` (RMS surge-speed error of FMFAPC's observer
//!   estimate and of the delayed measurement, m/s), `observer.est_err_pos`,
//!   `observer.meas_err_pos` (RMS position error, m), `stability.passed`, `stability.total`,
//!   `stability.failed` (Theorem 1's checks on FMFAPC's run, or the first controller's).
//!   `{path:2}` gives 2 decimals, `{path:%0}` a percentage with none. `{?a<b|yes|no}` (or
//!   `>`, or a single path, true when it is neither null, false nor 0) picks a phrase.
//! * `metrics` (optional) names the metrics table's columns the lesson refers to, by the
//!   keys of [`METRIC_COLUMNS`]; the presentation mode's metrics strip shows those. Without
//!   it the strip shows [`DEFAULT_METRICS`].
//! * `compare_with` (optional) is the id of a lesson whose run this one compares with; the
//!   lesson panel then offers to pin that run.
//!
//! * `script` (optional) starts the lesson with a script controller (slot 1, switched on):
//!   `{"name": "My MFAC", "template": "mfac_partial.rhai"}` (a file of
//!   `assets/controllers/`) or `{"name": …, "source": "…"}`. In the answer its metrics are
//!   under `script1` (e.g. `{script1.mad_x:3}`) as well as under its name.
//!
//! A referenced number the run does not have is an error, never a blank.

use serde::{Deserialize, Serialize};
use serde_json::{json, Map, Value};

use crate::core::config::{Config, ControllerKind};
use crate::core::sim::RunResult;
use crate::core::stability;
use crate::core::trajectory::Preset;
use crate::core::valid::ValidConfig;
use crate::core::ConfigError;

/// The built-in lessons' files, in order.
const BUILT_IN: [&str; 9] = [
    include_str!("../assets/lessons/01.json"),
    include_str!("../assets/lessons/02.json"),
    include_str!("../assets/lessons/03.json"),
    include_str!("../assets/lessons/04.json"),
    include_str!("../assets/lessons/05.json"),
    include_str!("../assets/lessons/06.json"),
    include_str!("../assets/lessons/07.json"),
    include_str!("../assets/lessons/08.json"),
    include_str!("../assets/lessons/09.json"),
];

/// The tabs a lesson may open (the dashboard's, by their lower-case names).
pub const TABS: [&str; 12] = [
    "paths",
    "outputs",
    "velocities",
    "inputs",
    "errors",
    "pjm",
    "observer",
    "stability",
    "step",
    "sweep",
    "montecarlo",
    "script",
];

/// The metrics table's columns a lesson may name in `metrics` (the dashboard's table uses
/// the same keys): eq 35's MAD and STD (m, m, °), RMSE and maximum error (x / y, m), the
/// cross-track error (mean / max, m), the control effort, the share at each actuator limit,
/// the input reversals per minute, the PJM estimate's error and the status.
pub const METRIC_COLUMNS: [&str; 14] = [
    "mad_x",
    "mad_y",
    "mad_yaw_deg",
    "std_x",
    "std_y",
    "std_yaw_deg",
    "rmse",
    "max_abs",
    "cross_track",
    "control_effort",
    "saturated_fraction",
    "input_reversals_per_min",
    "pjm_rel_error",
    "status",
];

/// The metrics strip of a lesson without a `metrics` field: the MAD columns.
pub const DEFAULT_METRICS: [&str; 3] = ["mad_x", "mad_y", "mad_yaw_deg"];

/// One lesson (see the module docs for the format).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Lesson {
    /// Number shown as "lesson N" and used in links (`#lesson=N`).
    pub id: u32,
    /// Title.
    pub title: String,
    /// What it is about, with equation numbers.
    pub text: String,
    /// Scenario it starts from: `comb` or `hexagon`.
    pub preset: Preset,
    /// Dotted config paths and their new values.
    #[serde(default)]
    pub changes: Map<String, Value>,
    /// The tab it opens.
    pub tab: String,
    /// Where to look.
    pub look_at: String,
    /// The question.
    pub question: String,
    /// The answer's template.
    pub answer: String,
    /// The metrics table's columns it refers to ([`METRIC_COLUMNS`] keys), if it names them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub metrics: Option<Vec<String>>,
    /// The id of a lesson whose run this one compares with: the lesson panel offers to pin
    /// it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub compare_with: Option<u32>,
    /// A script the lesson starts with: script controller 1, switched on (issue 29).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub script: Option<LessonScript>,
}

/// A lesson's starting script (`"script": {"name": …, "template": "mfac_partial.rhai"}`,
/// or `"source"` instead of `"template"`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LessonScript {
    /// The script's name (its row in the table; the answer reaches it as `script1`).
    pub name: String,
    /// A template of `assets/controllers/` by file name, e.g. `mfac_partial.rhai`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub template: Option<String>,
    /// The source itself (when no template is named).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub source: Option<String>,
}

/// Why a lesson cannot be read, set up or answered.
#[derive(Debug, thiserror::Error)]
pub enum LessonError {
    /// The text is not a lesson file.
    #[error("not a lesson file: {0}")]
    NotALesson(#[source] serde_json::Error),
    /// The lesson names a tab the dashboard does not have.
    #[error("lesson {id}: tab {tab:?} is none of {}", TABS.join(", "))]
    UnknownTab {
        /// The lesson's id.
        id: u32,
        /// The tab it names.
        tab: String,
    },
    /// The lesson names a metrics column the table does not have.
    #[error("lesson {id}: metric {metric:?} is none of {}", METRIC_COLUMNS.join(", "))]
    UnknownMetric {
        /// The lesson's id.
        id: u32,
        /// The column it names.
        metric: String,
    },
    /// A config could not be turned into JSON (a bug; configs are plain data).
    #[error("lesson {id}: {source}")]
    Serialise {
        /// The lesson's id.
        id: u32,
        /// serde_json's error.
        source: serde_json::Error,
    },
    /// The starting script names no template of `assets/controllers/` and gives no source.
    #[error("lesson {id}: its script needs a `source` or one of the templates {}", crate::core::control::script::TEMPLATES.map(|t| t.0).join(", "))]
    NoScript {
        /// The lesson's id.
        id: u32,
    },
    /// A change names a path the config does not have.
    #[error("lesson {id}: the config has no `{path}`")]
    NoSuchPath {
        /// The lesson's id.
        id: u32,
        /// The dotted path.
        path: String,
    },
    /// The preset with the lesson's changes is not a valid config.
    #[error("lesson {id}: its config is not valid: {source}")]
    InvalidConfig {
        /// The lesson's id.
        id: u32,
        /// What is wrong with it.
        source: ConfigError,
    },
    /// The answer's template does not fit the run.
    #[error("lesson {id}: {source}")]
    Answer {
        /// The lesson's id.
        id: u32,
        /// What is wrong with the template.
        source: TemplateError,
    },
}

/// Why an answer template cannot be filled in (the syntax of the module docs).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum TemplateError {
    /// A `{` without its `}` (the rest of the template).
    #[error("unclosed `{{` in {0:?}")]
    Unclosed(String),
    /// A path that is no value of the run.
    #[error("`{0}` is not a value of this run")]
    NotAValue(String),
    /// An operand of a comparison that is no number of the run.
    #[error("`{0}` is not a number of this run")]
    NotANumber(String),
    /// A format other than `:N` or `:%N` (the whole field).
    #[error("`{0}`: the format is :N or :%N")]
    Format(String),
    /// A value that is neither a number nor text (an object or a list).
    #[error("`{0}` is not a number or text")]
    NotText(String),
}

impl Lesson {
    /// Parses a lesson file and checks that its config is valid and its tab exists.
    pub fn from_json(text: &str) -> Result<Self, LessonError> {
        let lesson: Lesson = serde_json::from_str(text).map_err(LessonError::NotALesson)?;
        if !TABS.contains(&lesson.tab.as_str()) {
            return Err(LessonError::UnknownTab {
                id: lesson.id,
                tab: lesson.tab,
            });
        }
        if let Some(bad) = lesson
            .metrics
            .iter()
            .flatten()
            .find(|m| !METRIC_COLUMNS.contains(&m.as_str()))
        {
            return Err(LessonError::UnknownMetric {
                id: lesson.id,
                metric: bad.clone(),
            });
        }
        lesson.config()?;
        Ok(lesson)
    }

    /// The metrics columns it refers to: its `metrics`, or [`DEFAULT_METRICS`].
    pub fn metric_columns(&self) -> Vec<&str> {
        match &self.metrics {
            Some(m) => m.iter().map(String::as_str).collect(),
            None => DEFAULT_METRICS.to_vec(),
        }
    }

    /// The config it runs: its preset with its changes.
    pub fn config(&self) -> Result<Config, LessonError> {
        let id = self.id;
        let mut v = serde_json::to_value(Config::preset(self.preset))
            .map_err(|source| LessonError::Serialise { id, source })?;
        for (path, value) in &self.changes {
            let mut at = &mut v;
            for key in path.split('.') {
                at = at
                    .as_object_mut()
                    .and_then(|o| o.get_mut(key))
                    .ok_or_else(|| LessonError::NoSuchPath {
                        id,
                        path: path.clone(),
                    })?;
            }
            *at = value.clone();
        }
        if let Some(s) = &self.script {
            let source = match (&s.template, &s.source) {
                (Some(t), _) => crate::core::control::script::template(t),
                (None, Some(src)) => Some(src.as_str()),
                (None, None) => None,
            };
            let source = source.ok_or(LessonError::NoScript { id })?;
            // No indexing (which panics on a value of another type): a bad `changes` entry
            // for these paths is then the config check's error.
            let controllers = v.get_mut("controllers").and_then(Value::as_object_mut);
            let controllers = controllers.ok_or_else(|| LessonError::NoSuchPath {
                id,
                path: "controllers".into(),
            })?;
            let script = json!([{"name": s.name, "source": source}]);
            controllers.insert("scripts".into(), script);
            if let Some(e) = controllers
                .get_mut("enabled")
                .and_then(Value::as_object_mut)
            {
                e.insert("script1".into(), json!(true));
            }
        }
        let mut cfg = ValidConfig::from_json(&v.to_string())
            .map_err(|source| LessonError::InvalidConfig { id, source })?
            .into_inner();
        cfg.name = format!("Lesson {}: {}", self.id, self.title);
        Ok(cfg)
    }

    /// The answer, written from `result` (the run of [`Lesson::config`]).
    pub fn answer(&self, result: &RunResult) -> Result<String, LessonError> {
        render(&self.answer, &context(result)).map_err(|source| LessonError::Answer {
            id: self.id,
            source,
        })
    }
}

/// The built-in lessons, in order.
pub fn built_in() -> Result<Vec<Lesson>, LessonError> {
    BUILT_IN.iter().map(|t| Lesson::from_json(t)).collect()
}

/// `[{"id", "title", "question", "config"}, …]` for `auvlab lessons --format json`.
pub fn list_json(lessons: &[Lesson]) -> Result<Value, LessonError> {
    lessons
        .iter()
        .map(|l| {
            Ok(json!({
                "id": l.id,
                "title": l.title,
                "question": l.question,
                "config": serde_json::to_value(l.config()?)
                    .map_err(|source| LessonError::Serialise { id: l.id, source })?,
            }))
        })
        .collect::<Result<Vec<_>, LessonError>>()
        .map(Value::Array)
}

/// What an answer may refer to (see the module docs).
pub fn context(r: &RunResult) -> Value {
    let mut top = match crate::report::metrics_value(r) {
        Value::Object(m) => m,
        _ => Map::new(),
    };
    // A script controller is also under its slot's key (`script1` …), so that an answer
    // reaches it whatever the student names the script.
    for lane in r.lanes.iter().filter(|l| l.controller.is_script()) {
        let name = r.config.controllers.name_of(lane.controller);
        if let Some(v) = top.get(name).cloned() {
            top.insert(lane.controller.spec().key.into(), v);
        }
    }
    top.insert(
        "config".into(),
        serde_json::to_value(&r.config).unwrap_or(Value::Null),
    );
    if let Some(l) = r.lane(ControllerKind::Fmfapc) {
        let s = &l.series;
        let rms = |f: &dyn Fn(usize) -> f64| {
            let n = s.len().max(1) as f64;
            ((0..s.len()).map(|i| f(i).powi(2)).sum::<f64>() / n).sqrt()
        };
        let pos = |v: &[f64; 6], i: usize| (v[0] - s.eta[i][0]).hypot(v[1] - s.eta[i][1]);
        top.insert(
            "observer".into(),
            json!({
                "est_err_u": rms(&|i| s.believed[i][3] - s.nu[i][0]),
                "meas_err_u": rms(&|i| s.measured[i][3] - s.nu[i][0]),
                "est_err_pos": rms(&|i| pos(&s.believed[i], i)),
                "meas_err_pos": rms(&|i| pos(&s.measured[i], i)),
            }),
        );
    }
    let lane = r.lane(ControllerKind::Fmfapc).or(r.lanes.first());
    if let Some(l) = lane {
        let checks = stability::theorem1(&r.config, Some(l));
        let failed: Vec<&str> = checks
            .iter()
            .filter(|c| !c.passed)
            .map(|c| c.name.as_str())
            .collect();
        top.insert(
            "stability".into(),
            json!({
                "passed": checks.len() - failed.len(),
                "total": checks.len(),
                "failed": if failed.is_empty() { "none".to_string() } else { failed.join("; ") },
            }),
        );
    }
    Value::Object(top)
}

/// The value at dotted `path` in `ctx` (object keys and array indices).
fn lookup<'a>(ctx: &'a Value, path: &str) -> Option<&'a Value> {
    path.split('.').try_fold(ctx, |v, key| match v {
        Value::Object(m) => m.get(key),
        Value::Array(a) => a.get(key.parse::<usize>().ok()?),
        _ => None,
    })
}

fn number(ctx: &Value, operand: &str) -> Result<f64, TemplateError> {
    if let Ok(x) = operand.trim().parse::<f64>() {
        return Ok(x);
    }
    lookup(ctx, operand.trim())
        .and_then(Value::as_f64)
        .ok_or_else(|| TemplateError::NotANumber(operand.to_string()))
}

fn truthy(v: Option<&Value>) -> bool {
    match v {
        None | Some(Value::Null) | Some(Value::Bool(false)) => false,
        Some(Value::Number(n)) => n.as_f64() != Some(0.0),
        _ => true,
    }
}

/// Fills in `template` from `ctx` (the syntax of the module docs).
pub fn render(template: &str, ctx: &Value) -> Result<String, TemplateError> {
    let mut out = String::with_capacity(template.len() + 64);
    let mut rest = template;
    while let Some(start) = rest.find('{') {
        out.push_str(&rest[..start]);
        let end = rest[start..]
            .find('}')
            .ok_or_else(|| TemplateError::Unclosed(rest[start..].to_string()))?
            + start;
        out.push_str(&field(&rest[start + 1..end], ctx)?);
        rest = &rest[end + 1..];
    }
    out.push_str(rest);
    Ok(out)
}

fn field(spec: &str, ctx: &Value) -> Result<String, TemplateError> {
    if let Some(choice) = spec.strip_prefix('?') {
        let mut parts = choice.splitn(3, '|');
        let (cond, yes, no) = (
            parts.next().unwrap_or(""),
            parts.next().unwrap_or(""),
            parts.next().unwrap_or(""),
        );
        let holds = if let Some((a, b)) = cond.split_once('<') {
            number(ctx, a)? < number(ctx, b)?
        } else if let Some((a, b)) = cond.split_once('>') {
            number(ctx, a)? > number(ctx, b)?
        } else {
            let path = cond.trim();
            if !path_exists(ctx, path) {
                return Err(TemplateError::NotAValue(path.to_string()));
            }
            truthy(lookup(ctx, path))
        };
        return Ok(if holds { yes } else { no }.to_string());
    }
    let (path, format) = match spec.split_once(':') {
        Some((p, f)) => (p.trim(), Some(f.trim())),
        None => (spec.trim(), None),
    };
    let value = lookup(ctx, path).ok_or_else(|| TemplateError::NotAValue(path.to_string()))?;
    match (value, format) {
        (Value::Number(n), None) if n.is_i64() || n.is_u64() => Ok(n.to_string()),
        (Value::Number(n), f) => {
            let x = n.as_f64().unwrap_or(f64::NAN);
            let (scale, decimals) = match f {
                Some(f) if f.starts_with('%') => (100.0, &f[1..]),
                Some(f) => (1.0, f),
                None => (1.0, "3"),
            };
            let decimals: usize = decimals
                .parse()
                .map_err(|_| TemplateError::Format(spec.to_string()))?;
            Ok(format!("{:.*}", decimals, scale * x))
        }
        (Value::String(s), _) => Ok(s.clone()),
        (Value::Null, _) => Ok("–".into()),
        (Value::Bool(b), _) => Ok(if *b { "yes" } else { "no" }.into()),
        _ => Err(TemplateError::NotText(path.to_string())),
    }
}

/// Whether `path` names something in `ctx`; a controller's key that is `null` (e.g.
/// `diverged`) exists.
fn path_exists(ctx: &Value, path: &str) -> bool {
    lookup(ctx, path).is_some()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn templates_format_numbers_percentages_and_choices() {
        let ctx = json!({"A": {"x": 0.123456, "f": [0.25, 1.0], "d": null}, "B": {"x": 2.0}});
        let t = "{A.x:2} {A.f.0:%0} % {?A.x<B.x|less|more} {?A.d|bad|fine} {A.d}";
        assert_eq!(render(t, &ctx).unwrap(), "0.12 25 % less fine –");
        assert_eq!(
            render("{A.nope}", &ctx),
            Err(TemplateError::NotAValue("A.nope".into()))
        );
        assert_eq!(
            render("{A.nope}", &ctx).unwrap_err().to_string(),
            "`A.nope` is not a value of this run"
        );
        assert!(render("{?A.x>C.y|a|b}", &ctx).is_err());
        assert!(render("{A.x", &ctx).is_err());
    }

    #[test]
    fn a_lesson_with_an_unknown_path_or_tab_is_refused() {
        let mut l = built_in().unwrap().remove(0);
        l.changes.insert("controllers.no_such".into(), json!(1));
        assert!(matches!(
            l.config(),
            Err(LessonError::NoSuchPath { ref path, .. }) if path == "controllers.no_such"
        ));
        let mut v = serde_json::to_value(built_in().unwrap().remove(0)).unwrap();
        v["tab"] = json!("nowhere");
        let err = Lesson::from_json(&v.to_string()).unwrap_err().to_string();
        assert!(err.contains("tab \"nowhere\" is none of paths"), "{err}");
        v["tab"] = json!("paths");
        v["metrics"] = json!(["mad_x", "share"]);
        let err = Lesson::from_json(&v.to_string()).unwrap_err().to_string();
        assert!(err.contains("metric \"share\" is none of mad_x"), "{err}");
        v.as_object_mut().unwrap().remove("metrics");
        let l = Lesson::from_json(&v.to_string()).unwrap();
        assert_eq!(l.metric_columns(), DEFAULT_METRICS.to_vec());
    }
}
