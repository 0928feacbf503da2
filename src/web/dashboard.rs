//! The dashboard's run worker (issue 30): a Web Worker with its own instance of this app's
//! wasm (started as the batch workers are, [`super::workers`]) computes each run the
//! dashboard asks for, a slider drag's say, so that the page's frames only draw. The run
//! comes back whole and packed ([`transfer`]): its metrics as JSON text and its series as a
//! `Float64Array` whose buffer is transferred, then copied once into the page's recycled
//! buffers. The worker's message wakes the UI, and the frame after it shows the result.
//!
//! The worker is [`RunService`] of the dashboard's runner, which computes runs in frames as
//! before until the worker has loaded, and for good if it fails.

use std::cell::RefCell;
use std::collections::VecDeque;
use std::rc::Rc;

use wasm_bindgen::prelude::*;

use crate::app::runner::{transfer, Reply, RunService};
use crate::core::config::Config;
use crate::core::sim::{Recording, RunResult, Simulation};
use crate::core::valid::ValidConfig;

use super::workers::{glue_url, js_message, script_url, WorkerError};
use super::{js_error, js_object};

/// The worker's script (see its header for the messages).
const WORKER_JS: &str = include_str!("dashboard-worker.js");

thread_local! {
    /// In the worker: the last run, whose buffers the next one records into.
    static SPARE: RefCell<Option<RunResult>> = const { RefCell::new(None) };
}

/// Runs a config (JSON text) to the end with its time series, as the dashboard shows it:
/// what the run worker calls. Returns `{meta, data}`, the run packed ([`transfer::pack`];
/// `data` a `Float64Array`: `spare`, the array the page sent back, when it has the length,
/// so that no megabytes are allocated for each run and collected after), or `{meta: null}`
/// when its metrics would not come back exactly (the page then computes it itself). Throws
/// a JS error with the validation message on bad input.
#[wasm_bindgen]
pub fn dashboard_run(
    config_json: &str,
    spare: Option<js_sys::Float64Array>,
) -> Result<JsValue, JsValue> {
    let cfg = ValidConfig::from_json(config_json).map_err(js_error)?;
    let recording = match SPARE.with_borrow_mut(Option::take) {
        Some(old) => Recording::Into(Box::new(old)),
        None => Recording::Series,
    };
    let result = Simulation::start(&cfg, recording).run();
    let packed = transfer::pack(&result);
    SPARE.set(Some(result));
    Ok(match packed {
        Some(p) => {
            let data = match spare.filter(|a| a.length() as usize == p.data.len()) {
                Some(a) => {
                    a.copy_from(&p.data);
                    a
                }
                None => js_sys::Float64Array::from(&p.data[..]),
            };
            js_object(&[("meta", p.meta.into()), ("data", data.into())])
        }
        None => js_object(&[("meta", JsValue::NULL)]),
    })
}

/// A packed run's series as the page receives them; once read (dropped), the array goes
/// back to the worker for its next run.
struct Received {
    data: js_sys::Float64Array,
    worker: web_sys::Worker,
}

impl Drop for Received {
    fn drop(&mut self) {
        let msg = js_object(&[("type", "spare".into()), ("data", self.data.clone().into())]);
        let transfer = js_sys::Array::of1(&self.data.buffer());
        // Failing to, the worker allocates a fresh array for its next run.
        let _ = self.worker.post_message_with_transfer(&msg, &transfer);
    }
}

impl transfer::Source for Received {
    fn len(&self) -> usize {
        self.data.length() as usize
    }

    fn copy_to(&self, at: usize, dst: &mut [f64]) {
        // In range, checked by the caller; an array this long has u32 indices.
        self.data
            .subarray(at as u32, (at + dst.len()) as u32)
            .copy_to(dst);
    }
}

/// What the worker's handlers share with the runner's end.
struct State {
    /// The worker (its answers' arrays go back to it).
    worker: web_sys::Worker,
    /// Loaded, and not failed since.
    ready: bool,
    /// Its answers not taken yet, oldest first.
    answers: VecDeque<Result<Reply, String>>,
}

impl State {
    /// Handles one message of the worker.
    fn on_message(&mut self, data: &JsValue) {
        // A missing field reads as `undefined`, which the match below treats as unknown.
        let field = |name: &str| js_sys::Reflect::get(data, &name.into()).unwrap_or_default();
        match field("type").as_string().as_deref() {
            Some("ready") => self.ready = true,
            Some("failed") => {
                // Never ready: the runner keeps computing in frames.
                let why = field("error").as_string().unwrap_or_default();
                web_sys::console::warn_1(&format!("the run worker did not load: {why}").into());
            }
            Some("done") => {
                let answer = if let Some(error) = field("error").as_string() {
                    Err(error)
                } else if let Some(meta) = field("meta").as_string() {
                    field("data")
                        .dyn_into::<js_sys::Float64Array>()
                        .map(|data| Reply::Packed {
                            meta,
                            data: Box::new(Received {
                                data,
                                worker: self.worker.clone(),
                            }),
                        })
                        .map_err(|_| "the run worker sent no series".to_string())
                } else {
                    Ok(Reply::Local)
                };
                self.answers.push_back(answer);
            }
            _ => {}
        }
    }

    /// The worker failed: no more runs go to it, and one out there is answered by the error.
    fn fail(&mut self, why: String) {
        self.ready = false;
        self.answers.push_back(Err(why));
    }
}

/// The page's end of the run worker.
pub struct RunWorker {
    worker: web_sys::Worker,
    state: Rc<RefCell<State>>,
    /// Its message and error handlers (dropping them would detach them).
    _handlers: [Closure<dyn FnMut(JsValue)>; 2],
}

impl RunWorker {
    /// Starts the worker; its answers wake `ctx`. An error says why there is none (the
    /// dashboard's runs then stay in frames).
    pub fn start(ctx: &egui::Context) -> Result<Self, WorkerError> {
        let window = web_sys::window().ok_or(WorkerError::NoWindow)?;
        let glue = glue_url(&window).ok_or(WorkerError::NoGlue)?;
        let url = script_url(WORKER_JS)?;
        let options = web_sys::WorkerOptions::new();
        options.set_type(web_sys::WorkerType::Module);
        options.set_name("auvlab dashboard runs");
        let worker = web_sys::Worker::new_with_options(&url, &options);
        // Fetched by the time it runs: the URL can go (failing to only keeps its memory).
        let _ = web_sys::Url::revoke_object_url(&url);
        let worker = worker.map_err(|e| WorkerError::Start(js_message(&e)))?;
        let state = Rc::new(RefCell::new(State {
            worker: worker.clone(),
            ready: false,
            answers: VecDeque::new(),
        }));
        let on_message = {
            let (state, ctx) = (state.clone(), ctx.clone());
            Closure::<dyn FnMut(JsValue)>::new(move |event: JsValue| {
                // A message event always has `data`; `undefined` reads as an unknown message.
                let data = js_sys::Reflect::get(&event, &"data".into()).unwrap_or_default();
                state.borrow_mut().on_message(&data);
                ctx.request_repaint();
            })
        };
        let on_error = {
            let (state, ctx) = (state.clone(), ctx.clone());
            Closure::<dyn FnMut(JsValue)>::new(move |event: JsValue| {
                let message = js_sys::Reflect::get(&event, &"message".into())
                    .ok()
                    .and_then(|m| m.as_string())
                    .unwrap_or_else(|| "unknown error".into());
                state
                    .borrow_mut()
                    .fail(format!("the run worker failed: {message}"));
                ctx.request_repaint();
            })
        };
        worker.set_onmessage(Some(on_message.as_ref().unchecked_ref()));
        worker.set_onerror(Some(on_error.as_ref().unchecked_ref()));
        let init = js_object(&[
            ("type", "init".into()),
            ("glue", glue.into()),
            ("module", wasm_bindgen::module()),
        ]);
        worker
            .post_message(&init)
            .map_err(|e| WorkerError::Start(js_message(&e)))?;
        Ok(Self {
            worker,
            state,
            _handlers: [on_message, on_error],
        })
    }
}

impl RunService for RunWorker {
    fn ready(&self) -> bool {
        self.state.borrow().ready
    }

    fn submit(&mut self, cfg: &Config) -> Result<(), String> {
        let msg = js_object(&[("type", "run".into()), ("config", cfg.to_json().into())]);
        self.worker.post_message(&msg).map_err(|e| js_message(&e))
    }

    fn take(&mut self) -> Option<Result<Reply, String>> {
        self.state.borrow_mut().answers.pop_front()
    }
}

impl Drop for RunWorker {
    fn drop(&mut self) {
        self.worker.set_onmessage(None);
        self.worker.set_onerror(None);
        self.worker.terminate();
    }
}
