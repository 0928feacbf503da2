//! Batches on every core in the browser: a sweep or Monte Carlo study run by Web Workers.
//!
//! Each worker is `web/batch-worker.js` (embedded here, started from a `blob:` URL as a
//! module worker) holding its own instance of this app's wasm: it gets the page's compiled
//! `WebAssembly.Module` and the wasm-bindgen glue's URL, so nothing is downloaded or compiled
//! twice. Configs go in as JSON text, metrics come out as JSON text of [`RunMetrics`]
//! (serde_json's `float_roundtrip` makes both exact, so a worker's result equals the one the
//! page would compute itself).
//!
//! The work is handed out from the workers' message handlers, not from the frame loop: a
//! worker that reports a run gets the next one at once, however slowly the page paints.
//! Cancelling terminates the workers (a run in progress is dropped, those done are kept).
//! When workers cannot start (no `Worker`, no glue URL, the import fails, none ready within
//! [`START_TIMEOUT_MS`]) the batch reports which runs are left, and the caller steps them in
//! frames as before.

use std::cell::RefCell;
use std::collections::VecDeque;
use std::rc::Rc;

use wasm_bindgen::prelude::*;

use crate::core::batch::RunMetrics;
use crate::core::config::Config;
use crate::web::{js_object, now_ms};

/// The worker's script (see its header for the messages).
const WORKER_JS: &str = include_str!("../../web/batch-worker.js");
/// Most workers one batch starts: each holds a wasm instance (tens of MB), and beyond the
/// cores more workers only share them.
const MAX_WORKERS: usize = 8;
/// Runs sent ahead to each worker: it starts the next as soon as one ends, even while the
/// page is busy painting and cannot answer at once (measured: with one run at a time a
/// 1,000-run sweep took 2.4× as long).
const QUEUE_DEPTH: usize = 8;
/// How long the workers may take to load before the batch runs in frames instead, ms.
pub const START_TIMEOUT_MS: f64 = 20_000.0;

/// Where one worker is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum WorkerState {
    /// Loading the wasm.
    Starting,
    /// Loaded: running what it was sent.
    Ready,
    /// Failed to load, or its instance trapped.
    Dead,
}

/// What the workers' handlers share with the batch.
struct Shared {
    workers: Vec<web_sys::Worker>,
    states: Vec<WorkerState>,
    /// The runs sent to each worker and not yet reported, oldest first (it runs them in
    /// order).
    queued: Vec<VecDeque<usize>>,
    /// The config of run `i`, as JSON text.
    config_json: Box<dyn Fn(usize) -> String>,
    /// Lowest run that may not have been handed out yet.
    next: usize,
    total: usize,
    /// Finished runs not yet taken: (run, metrics; `None` if invalid or failed).
    finished: Vec<(usize, Option<RunMetrics>)>,
    /// Runs finished so far (taken or not).
    done: Vec<bool>,
    /// Why the last worker that died did.
    last_error: Option<String>,
}

impl Shared {
    /// Tops worker `w` up to [`QUEUE_DEPTH`] runs.
    fn feed(&mut self, w: usize) {
        while self.states[w] == WorkerState::Ready && self.queued[w].len() < QUEUE_DEPTH {
            self.skip_taken();
            if self.next >= self.total {
                return;
            }
            let i = self.next;
            let msg = js_object(&[
                ("type", "run".into()),
                ("id", (i as f64).into()),
                ("config", (self.config_json)(i).into()),
            ]);
            match self.workers[w].post_message(&msg) {
                Ok(()) => self.queued[w].push_back(i),
                // Cannot happen for plain data; should it, the worker's runs go to the others.
                Err(e) => self.kill(w, js_message(&e)),
            }
        }
    }

    /// Marks worker `w` dead; its runs are handed out again.
    fn kill(&mut self, w: usize, why: String) {
        if let Some(&first) = self.queued[w].iter().min() {
            self.next = self.next.min(first);
        }
        self.queued[w].clear();
        self.states[w] = WorkerState::Dead;
        self.workers[w].terminate();
        self.last_error = Some(why);
        for other in 0..self.states.len() {
            self.feed(other);
        }
    }

    /// Moves `next` past runs that are done or queued.
    fn skip_taken(&mut self) {
        while self.next < self.total
            && (self.done[self.next] || self.queued.iter().any(|q| q.contains(&self.next)))
        {
            self.next += 1;
        }
    }

    /// Handles one message of worker `w`.
    fn on_message(&mut self, w: usize, data: &JsValue) {
        // A missing field reads as `undefined`, which the match below treats as unknown.
        let field = |name: &str| js_sys::Reflect::get(data, &name.into()).unwrap_or_default();
        match field("type").as_string().as_deref() {
            Some("ready") => {
                self.states[w] = WorkerState::Ready;
                self.feed(w);
            }
            Some("failed") => {
                // The worker's script always sends a text; without one the reason is unknown.
                let why = field("error")
                    .as_string()
                    .unwrap_or_else(|| "no reason given".into());
                self.kill(w, format!("a worker could not load the wasm: {why}"));
            }
            Some("done") => {
                // Runs come back in the order they were sent.
                let Some(i) = self.queued[w].pop_front() else {
                    return;
                };
                let metrics = field("metrics")
                    .as_string()
                    .and_then(|json| serde_json::from_str::<RunMetrics>(&json).ok());
                self.done[i] = true;
                self.finished.push((i, metrics));
                if field("fatal").is_truthy() {
                    let why = field("error")
                        .as_string()
                        .unwrap_or_else(|| "no reason given".into());
                    self.kill(w, format!("a worker's wasm instance trapped: {why}"));
                } else {
                    self.feed(w);
                }
            }
            _ => {}
        }
    }
}

/// A batch running in Web Workers.
pub struct WorkerBatch {
    shared: Rc<RefCell<Shared>>,
    started_at: f64,
    /// The workers' message and error handlers (dropping them would detach them).
    _handlers: Vec<Closure<dyn FnMut(JsValue)>>,
}

impl WorkerBatch {
    /// Starts `total` runs, the config of run `i` being `config(i)`, on one worker per core
    /// (at most `MAX_WORKERS`, at most `total`); an error says why workers are not used.
    pub fn start(
        total: usize,
        config: impl Fn(usize) -> Config + 'static,
    ) -> Result<Self, WorkerError> {
        let window = web_sys::window().ok_or(WorkerError::NoWindow)?;
        let glue = glue_url(&window).ok_or(WorkerError::NoGlue)?;
        let cores = window.navigator().hardware_concurrency() as usize;
        let count = cores.clamp(1, MAX_WORKERS).min(total.max(1));
        let url = script_url(WORKER_JS)?;
        let mut workers = Vec::with_capacity(count);
        let options = web_sys::WorkerOptions::new();
        options.set_type(web_sys::WorkerType::Module);
        for w in 0..count {
            options.set_name(&format!("auvlab batch {}", w + 1));
            match web_sys::Worker::new_with_options(&url, &options) {
                Ok(worker) => workers.push(worker),
                Err(e) => {
                    workers.iter().for_each(web_sys::Worker::terminate);
                    // Revoking only frees the script's memory early; it goes with the page.
                    let _ = web_sys::Url::revoke_object_url(&url);
                    return Err(WorkerError::Start(js_message(&e)));
                }
            }
        }
        // The workers have fetched the script by the time they run it; the URL can go (failing
        // to revoke it only keeps its memory until the page closes).
        let _ = web_sys::Url::revoke_object_url(&url);
        let shared = Rc::new(RefCell::new(Shared {
            states: vec![WorkerState::Starting; workers.len()],
            queued: vec![VecDeque::new(); workers.len()],
            workers,
            config_json: Box::new(move |i| config(i).to_json()),
            next: 0,
            total,
            finished: Vec::new(),
            done: vec![false; total],
            last_error: None,
        }));
        let mut handlers = Vec::new();
        let init = js_object(&[
            ("type", "init".into()),
            ("glue", glue.into()),
            ("module", wasm_bindgen::module()),
        ]);
        for w in 0..count {
            let (on_message, on_error) = handlers_of(&shared, w);
            let s = shared.borrow();
            s.workers[w].set_onmessage(Some(on_message.as_ref().unchecked_ref()));
            s.workers[w].set_onerror(Some(on_error.as_ref().unchecked_ref()));
            if let Err(e) = s.workers[w].post_message(&init) {
                // Cannot happen for plain data; should it, the worker never loads and the
                // batch falls back as for any worker that does not start.
                web_sys::console::warn_1(&e);
            }
            handlers.push(on_message);
            handlers.push(on_error);
        }
        Ok(Self {
            shared,
            started_at: now_ms(),
            _handlers: handlers,
        })
    }

    /// How many workers run the batch.
    pub fn workers(&self) -> usize {
        let s = self.shared.borrow();
        s.states
            .iter()
            .filter(|&&st| st != WorkerState::Dead)
            .count()
    }

    /// The runs finished since the last call: (run, its metrics; `None` if its config was
    /// invalid, every lane diverged, or the run failed).
    pub fn take_finished(&mut self) -> Vec<(usize, Option<RunMetrics>)> {
        std::mem::take(&mut self.shared.borrow_mut().finished)
    }

    /// If the workers cannot go on (all dead, or none loaded within [`START_TIMEOUT_MS`]):
    /// why, and the runs not done, for the caller to run itself. The workers are stopped.
    pub fn failed(&mut self) -> Option<(String, Vec<usize>)> {
        let mut s = self.shared.borrow_mut();
        let all_dead = s.states.iter().all(|&st| st == WorkerState::Dead);
        let stuck = s.states.iter().all(|&st| st == WorkerState::Starting)
            && now_ms() - self.started_at > START_TIMEOUT_MS;
        if !(all_dead || stuck) {
            return None;
        }
        let why = if stuck {
            format!("no worker loaded within {} s", START_TIMEOUT_MS / 1000.0)
        } else {
            s.last_error
                .clone()
                .unwrap_or_else(|| "every worker stopped".into())
        };
        s.workers.iter().for_each(web_sys::Worker::terminate);
        s.states.fill(WorkerState::Dead);
        let left = (0..s.total).filter(|&i| !s.done[i]).collect();
        Some((why, left))
    }

    /// Stops the workers; runs in progress are dropped. Their handlers are detached first,
    /// so that no message still on its way reaches a dropped handler.
    pub fn cancel(&mut self) {
        let mut s = self.shared.borrow_mut();
        for worker in &s.workers {
            worker.set_onmessage(None);
            worker.set_onerror(None);
            worker.terminate();
        }
        s.states.fill(WorkerState::Dead);
    }
}

impl Drop for WorkerBatch {
    fn drop(&mut self) {
        self.cancel();
    }
}

/// A JS event handler kept alive on the Rust side.
type Handler = Closure<dyn FnMut(JsValue)>;

/// Worker `w`'s message and error handlers, which hand its events to `shared`.
fn handlers_of(shared: &Rc<RefCell<Shared>>, w: usize) -> (Handler, Handler) {
    let on_message = {
        let shared = shared.clone();
        Closure::<dyn FnMut(JsValue)>::new(move |event: JsValue| {
            // A message event always has `data`; `undefined` reads as an unknown message.
            let data = js_sys::Reflect::get(&event, &"data".into()).unwrap_or_default();
            shared.borrow_mut().on_message(w, &data);
        })
    };
    let on_error = {
        let shared = shared.clone();
        Closure::<dyn FnMut(JsValue)>::new(move |event: JsValue| {
            let message = js_sys::Reflect::get(&event, &"message".into())
                .ok()
                .and_then(|m| m.as_string())
                .unwrap_or_else(|| "unknown error".into());
            shared
                .borrow_mut()
                .kill(w, format!("a worker failed: {message}"));
        })
    };
    (on_message, on_error)
}

/// The URL of the page's wasm-bindgen script: Trunk preloads it with
/// `<link rel="modulepreload" href="…/auvlab-<hash>.js">`.
pub(super) fn glue_url(window: &web_sys::Window) -> Option<String> {
    let link = window
        .document()?
        .query_selector("link[rel=modulepreload][href$='.js']")
        .ok()??;
    // The `href` property is the absolute URL (the attribute may be relative).
    js_sys::Reflect::get(&link, &"href".into())
        .ok()?
        .as_string()
}

/// A `blob:` URL of a worker's script.
pub(super) fn script_url(script: &str) -> Result<String, WorkerError> {
    let parts = js_sys::Array::of1(&script.into());
    let options = web_sys::BlobPropertyBag::new();
    options.set_type("text/javascript");
    let blob = web_sys::Blob::new_with_str_sequence_and_options(&parts, &options)
        .map_err(|e| WorkerError::Script(js_message(&e)))?;
    web_sys::Url::create_object_url_with_blob(&blob)
        .map_err(|e| WorkerError::ScriptUrl(js_message(&e)))
}

/// Why a batch's workers (or the dashboard's run worker) could not start (the batch then
/// runs in frames).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum WorkerError {
    /// Not on a page.
    #[error("no window")]
    NoWindow,
    /// The page does not preload the wasm-bindgen glue the workers import.
    #[error("the page names no wasm-bindgen script")]
    NoGlue,
    /// `new Worker` threw.
    #[error("cannot start a worker: {0}")]
    Start(String),
    /// The script's Blob could not be made.
    #[error("cannot make the worker's script: {0}")]
    Script(String),
    /// The script's URL could not be made.
    #[error("cannot make the worker's script URL: {0}")]
    ScriptUrl(String),
}

/// The message of a thrown JS value (an `Error`'s `message`, or the value as text).
pub(super) fn js_message(e: &JsValue) -> String {
    js_sys::Reflect::get(e, &"message".into())
        .ok()
        .and_then(|m| m.as_string())
        .or_else(|| e.as_string())
        .unwrap_or_else(|| format!("{e:?}"))
}
