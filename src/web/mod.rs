//! The browser entry point and the page's JavaScript API.
//!
//! `start` runs the dashboard on the `<canvas id="auvlab_canvas">` of `web/index.html`.
//! Scripts on the page (and the browser tests) can drive the simulation directly:
//!
//! ```js
//! const metrics = JSON.parse(window.wasmBindings.simulate(configJson));
//! // {"FMFAPC": {"std_x": …, "mad_x": …, …, "diverged": null}, "MFAPC": {…}, "MFAC": {…}}
//! const config = window.wasmBindings.preset_config("hexagon");
//! ```
//!
//! The metrics JSON is the same as `auvlab run --format json` prints natively.
//! `batch_run(configJson)` is what the dashboard's batch workers ([`workers`]) call: one run's
//! metrics as JSON of [`RunMetrics`] (`null` for a controller that is off or diverged).
//! `observer_lmi(configJson)` is Theorem 2's certificate of the config's observer, the
//! `observer_lmi` object of `auvlab stability --format json`; `observer_gains(configJson)`
//! just its gains (the LMI design alone, with `observer.gains` `"lmi"`).
//! `dashboard_run(configJson, spare)` is what the dashboard's run worker ([`dashboard`])
//! calls: a whole run with its series, packed (into `spare`, a `Float64Array` the page sent
//! back, where it fits).
//!
//! After each frame that shows a new result, `window.auvlabShown` is
//! `{generation, at}`: the count of results shown so far and `performance.now()` (ms) at the
//! end of that frame's UI pass (the GPU paint follows). The browser test times a slider drag
//! from its `pointermove` event to this.
//!
//! `window.auvlabCopied` is the text the dashboard last put on the clipboard (File → Copy
//! link, Copy config JSON): the browser test opens the copied link in a new page.
//!
//! While a sweep or Monte Carlo study runs and after it ends, `window.auvlabBatch` is
//! `{runs, done, place, started, finished, frame_s, refresh_s}`: its size, the runs done (set
//! at the end), where it runs (e.g. `"in 2 Web Workers"`), `performance.now()` (ms) when it
//! started and when its results were taken (`null` before), and at the end the time a frame
//! took and the progress refresh interval chosen from it (s; the batch panel's progress pacer
//! in `app/panels/batch`). The browser test times a sweep with it.

pub mod dashboard;
pub mod platform;
pub mod workers;

use wasm_bindgen::prelude::*;

use crate::app::platform::BatchReport;
use crate::core::batch::RunMetrics;
use crate::core::config::Config;
use crate::core::sim::{Recording, RunResult, Simulation};
use crate::core::trajectory::Preset;
use crate::core::valid::ValidConfig;

/// Starts the dashboard on the page's canvas; shows a message on the page if it cannot. In a
/// worker (no window) it does nothing: there the module only serves [`batch_run`].
pub fn start() {
    if web_sys::window().is_none() {
        return;
    }
    wasm_bindgen_futures::spawn_local(async {
        if let Err(e) = start_app().await {
            let msg = e.to_string();
            web_sys::console::error_1(&JsValue::from_str(&msg));
            show_error(&msg);
        }
    });
}

/// Why the dashboard could not start on the page.
#[derive(Debug, thiserror::Error)]
enum StartError {
    /// No `document` (not a page).
    #[error("no document")]
    NoDocument,
    /// `web/index.html` was changed.
    #[error("the page has no element with id auvlab_canvas")]
    NoCanvas,
    /// The element is something else.
    #[error("auvlab_canvas is not a canvas")]
    NotACanvas,
    /// eframe refused (no WebGL/WebGPU, …).
    #[error("the dashboard could not start: {0}")]
    Eframe(String),
}

async fn start_app() -> Result<(), StartError> {
    use wasm_bindgen::JsCast as _;
    let document = web_sys::window()
        .and_then(|w| w.document())
        .ok_or(StartError::NoDocument)?;
    let canvas = document
        .get_element_by_id("auvlab_canvas")
        .ok_or(StartError::NoCanvas)?
        .dyn_into::<web_sys::HtmlCanvasElement>()
        .map_err(|_| StartError::NotACanvas)?;
    let runner = eframe::WebRunner::new();
    runner
        .start(
            canvas,
            eframe::WebOptions::default(),
            Box::new(|cc| {
                let mut app = crate::app::AuvLabApp::new(cc, Box::new(platform::Browser));
                // Without the worker the dashboard's runs stay in frames, as before.
                match dashboard::RunWorker::start(&cc.egui_ctx) {
                    Ok(worker) => app.runner.set_service(Box::new(worker)),
                    Err(e) => web_sys::console::warn_1(
                        &format!("dashboard runs stay in frames: {e}").into(),
                    ),
                }
                Ok(Box::new(app))
            }),
        )
        .await
        .map_err(|e| StartError::Eframe(format!("{e:?}")))?;
    if let Some(loading) = document.get_element_by_id("loading") {
        loading.remove();
    }
    Ok(())
}

fn show_error(msg: &str) {
    let Some(document) = web_sys::window().and_then(|w| w.document()) else {
        return;
    };
    if let Some(el) = document.get_element_by_id("loading") {
        el.set_text_content(Some(&format!("auvlab could not start: {msg}")));
    }
}

/// Runs a config (JSON text, the format `auvlab config` prints) to the end and returns the
/// metrics per controller as JSON text; throws a JS error with the validation message on bad
/// input.
#[wasm_bindgen]
pub fn simulate(config_json: &str) -> Result<String, JsValue> {
    Ok(crate::report::metrics_json(&run_json(config_json)?))
}

/// Runs one run of a batch (a config as JSON text) to the end and returns its metrics as JSON
/// text of [`RunMetrics`]; throws a JS error with the validation message on bad input.
#[wasm_bindgen]
pub fn batch_run(config_json: &str) -> Result<String, JsValue> {
    serde_json::to_string(&RunMetrics::of(&run_json(config_json)?)).map_err(js_error)
}

/// Theorem 2's certificate for the observer a config (JSON text) builds, as JSON text: the
/// `observer_lmi` object of `auvlab stability --format json` (with `observer.gains` `"lmi"`
/// the gains are designed here, in wasm; the browser test compares them with the native
/// ones). Throws a JS error with the validation message on bad input.
#[wasm_bindgen]
pub fn observer_lmi(config_json: &str) -> Result<String, JsValue> {
    use crate::core::stability;
    let cfg = ValidConfig::from_json(config_json).map_err(js_error)?;
    let certificate = stability::certificate(&cfg, &stability::build_observer(&cfg));
    serde_json::to_string(&certificate).map_err(js_error)
}

/// The observer gains G_i (one matrix per rule, as rows) that a config (JSON text) builds:
/// with `observer.gains` `"lmi"`, Theorem 2's design alone, which the browser test times
/// (issue 27's 50 ms). Throws a JS error with the validation message on bad input.
#[wasm_bindgen]
pub fn observer_gains(config_json: &str) -> Result<String, JsValue> {
    let cfg = ValidConfig::from_json(config_json).map_err(js_error)?;
    let observer = crate::core::stability::build_observer(&cfg);
    let gains: Vec<Vec<Vec<f64>>> = observer
        .rule_gains()
        .iter()
        .map(|g| g.row_iter().map(|r| r.iter().copied().collect()).collect())
        .collect();
    serde_json::to_string(&gains).map_err(js_error)
}

/// Reads a config (JSON text) and runs it to the end, metrics only.
fn run_json(config_json: &str) -> Result<RunResult, JsValue> {
    let cfg = ValidConfig::from_json(config_json).map_err(js_error)?;
    Ok(Simulation::start(&cfg, Recording::MetricsOnly).run())
}

/// A JavaScript `Error` carrying `msg`, so that callers can `catch (e) { e.message }`.
fn js_error(msg: impl std::fmt::Display) -> JsValue {
    js_sys::Error::new(&msg.to_string()).into()
}

/// The complete config of a paper scenario (`"comb"` or `"hexagon"`) as JSON text.
#[wasm_bindgen]
pub fn preset_config(name: &str) -> Result<String, JsValue> {
    let preset = match name {
        "comb" => Preset::Comb,
        "hexagon" => Preset::Hexagon,
        other => {
            return Err(js_error(format!(
                "unknown preset {other:?}: use \"comb\" or \"hexagon\""
            )))
        }
    };
    Ok(Config::preset(preset).to_json())
}

/// Publishes `window.auvlabShown = {generation, at}` (see the module docs); called by the
/// dashboard at the end of a frame that shows result number `generation`.
pub fn publish_shown(generation: u64) {
    let info = js_object(&[
        ("generation", (generation as f64).into()),
        ("at", now_ms().into()),
    ]);
    set_on_window("auvlabShown", &info);
}

/// Publishes `window.auvlabCopied = text` (see the module docs).
pub fn publish_copied(text: &str) {
    set_on_window("auvlabCopied", &text.into());
}

/// Publishes `window.auvlabBatch` (see the module docs) when a batch starts (`pacing`
/// `None`) or when its results are taken (`pacing` is what paced its progress frames).
pub fn publish_batch(report: &BatchReport<'_>) {
    let (frame_s, refresh_s) = report
        .pacing
        .map_or((JsValue::NULL, JsValue::NULL), |(cost, refresh)| {
            (cost.into(), refresh.into())
        });
    let (started, finished) = if report.pacing.is_some() {
        // `undefined` where there is no earlier object: the test then sees no start time.
        let previous = web_sys::window()
            .and_then(|w| js_sys::Reflect::get(&w, &"auvlabBatch".into()).ok())
            .unwrap_or_default();
        // Likewise `undefined` for an object without a start time.
        let started = js_sys::Reflect::get(&previous, &"started".into()).unwrap_or_default();
        (started, now_ms().into())
    } else {
        (now_ms().into(), JsValue::NULL)
    };
    let info = js_object(&[
        ("runs", (report.runs as f64).into()),
        ("done", (report.done as f64).into()),
        ("place", report.place.into()),
        ("started", started),
        ("finished", finished),
        ("frame_s", frame_s),
        ("refresh_s", refresh_s),
    ]);
    set_on_window("auvlabBatch", &info);
}

/// Sets `window[name] = value` (nothing without a window).
fn set_on_window(name: &str, value: &JsValue) {
    if let Some(window) = web_sys::window() {
        // Setting a property of `window` fails only if it is frozen; the hooks are for tests.
        let _ = js_sys::Reflect::set(&window, &name.into(), value);
    }
}

/// A plain JS object with these properties.
fn js_object(fields: &[(&str, JsValue)]) -> JsValue {
    let object = js_sys::Object::new();
    for (name, value) in fields {
        // Setting a data property on a fresh object cannot fail.
        let _ = js_sys::Reflect::set(&object, &(*name).into(), value);
    }
    object.into()
}

/// `performance.now()`, ms (NaN without a window or `performance`).
fn now_ms() -> f64 {
    web_sys::window()
        .and_then(|w| w.performance())
        .map_or(f64::NAN, |p| p.now())
}
