//! The browser side of the dashboard's platform seam ([`crate::app::platform::Platform`]):
//! batches in Web Workers ([`super::workers`]), downloads of Blobs, dropped files read as
//! futures, the page's URL fragment as the link, and the page hooks the browser test reads.

use std::sync::Arc;

use wasm_bindgen::JsCast as _;

use crate::app::io::{bytes_to_text, read_event, ReadError};
use crate::app::platform::{
    BatchReport, BatchWorkers, Inbox, IoEvent, Platform, RunConfigs, Runs, WorkerPoll,
    WorkersUnavailable,
};
use crate::app::Notice;
use crate::parallel::Progress;

use super::workers::WorkerBatch;

/// The browser platform.
#[derive(Clone, Copy, Debug, Default)]
pub struct Browser;

impl Platform for Browser {
    fn start_batch(
        &self,
        total: usize,
        configs: RunConfigs,
        progress: Arc<Progress>,
    ) -> Result<Box<dyn BatchWorkers>, WorkersUnavailable> {
        let workers = WorkerBatch::start(total, move |i| configs(i))
            .map_err(|e| WorkersUnavailable(e.to_string()))?;
        Ok(Box::new(WorkerJob {
            place: format!("in {} Web Workers", workers.workers()),
            workers,
            progress,
            stepped: vec![None; total],
            total,
        }))
    }

    fn import_dialog(&self, ctx: &egui::Context, inbox: &Inbox) {
        let dialog = rfd::AsyncFileDialog::new()
            .add_filter("auvlab config", &["json"])
            .set_title("Import an auvlab config");
        let (ctx, inbox) = (ctx.clone(), inbox.clone());
        wasm_bindgen_futures::spawn_local(async move {
            let Some(file) = dialog.pick_file().await else {
                return;
            };
            let name = file.file_name();
            let e = match bytes_to_text(file.read().await) {
                Ok(text) => IoEvent::Imported { name, text },
                Err(msg) => {
                    IoEvent::Notice(Notice::error(format!("Could not import {name}: {msg}")))
                }
            };
            inbox.push(&ctx, e);
        });
    }

    /// The browser's download of a Blob, started at once (no dialog of ours in between),
    /// with a notice only once it was handed to the browser.
    fn save(&self, ctx: &egui::Context, inbox: &Inbox, file_name: &str, bytes: Vec<u8>) {
        let msg = match download(file_name, &bytes) {
            Ok(()) => Notice::info(format!(
                "Saved {file_name}: handed to the browser's downloads."
            )),
            Err(e) => Notice::error(format!("Could not download {file_name}: {e}")),
        };
        inbox.push(ctx, IoEvent::Notice(msg));
    }

    fn read_dropped(
        &self,
        ctx: &egui::Context,
        inbox: &Inbox,
        file: egui::DroppedFileHandle,
        name: String,
    ) {
        let (ctx, inbox) = (ctx.clone(), inbox.clone());
        wasm_bindgen_futures::spawn_local(async move {
            let text = file
                .bytes_async()
                .await
                .map_err(ReadError::Unreadable)
                .and_then(bytes_to_text);
            inbox.push(&ctx, read_event(name, text));
        });
    }

    /// The clipboard, and `window.auvlabCopied` (the text last copied, for the browser test,
    /// which cannot read a headless clipboard everywhere).
    fn copy_text(&self, ctx: &egui::Context, text: String) {
        super::publish_copied(&text);
        ctx.copy_text(text);
    }

    fn link_base(&self) -> Option<String> {
        // Without a readable address the link is the fragment alone.
        let href = web_sys::window().and_then(|w| w.location().href().ok());
        Some(href.map_or_else(String::new, |h| {
            h.split('#').next().unwrap_or(&h).to_string()
        }))
    }

    fn link_fragment(&self) -> Option<String> {
        web_sys::window()?.location().hash().ok()
    }

    fn set_link_fragment(&self, fragment: &str) {
        let Some(history) = web_sys::window().and_then(|w| w.history().ok()) else {
            return;
        };
        if let Err(e) =
            history.replace_state_with_url(&wasm_bindgen::JsValue::NULL, "", Some(fragment))
        {
            // The address bar is a convenience; the dashboard goes on without it.
            web_sys::console::warn_1(&e);
        }
    }

    fn publish_shown(&self, generation: u64) {
        super::publish_shown(generation);
    }

    fn publish_batch(&self, report: &BatchReport<'_>) {
        super::publish_batch(report);
    }
}

/// A batch in Web Workers, as the batch panel polls it.
struct WorkerJob {
    workers: WorkerBatch,
    progress: Arc<Progress>,
    /// The runs the workers finished so far.
    stepped: Runs,
    total: usize,
    place: String,
}

impl BatchWorkers for WorkerJob {
    fn poll(&mut self) -> WorkerPoll {
        for (i, metrics) in self.workers.take_finished() {
            self.stepped[i] = metrics;
            self.progress.finish_one();
        }
        if self.progress.cancelled() {
            self.workers.cancel();
        } else if let Some((why, left)) = self.workers.failed() {
            let runs = std::mem::take(&mut self.stepped);
            return WorkerPoll::Failed { why, runs, left };
        }
        if self.progress.cancelled() || self.progress.done() >= self.total {
            return WorkerPoll::Done(std::mem::take(&mut self.stepped));
        }
        WorkerPoll::Running
    }

    fn place(&self) -> String {
        self.place.clone()
    }
}

/// Why a download could not start.
#[derive(Debug, thiserror::Error)]
enum DownloadError {
    /// A browser call threw.
    #[error("{0}")]
    Js(String),
    /// The page has no document.
    #[error("no document")]
    NoDocument,
}

/// Starts a browser download of `bytes` named `file_name`: a Blob, an object URL and a click
/// on a detached `<a download>`.
fn download(file_name: &str, bytes: &[u8]) -> Result<(), DownloadError> {
    let js = |e: wasm_bindgen::JsValue| DownloadError::Js(format!("{e:?}"));
    let parts = js_sys::Array::of1(&js_sys::Uint8Array::from(bytes));
    let options = web_sys::BlobPropertyBag::new();
    options.set_type("application/octet-stream");
    let blob =
        web_sys::Blob::new_with_u8_array_sequence_and_options(&parts, &options).map_err(js)?;
    let url = web_sys::Url::create_object_url_with_blob(&blob).map_err(js)?;
    let document = web_sys::window()
        .and_then(|w| w.document())
        .ok_or(DownloadError::NoDocument)?;
    let a: web_sys::HtmlAnchorElement = document
        .create_element("a")
        .map_err(js)?
        .dyn_into()
        .map_err(|_| DownloadError::Js("not an anchor element".into()))?;
    a.set_href(&url);
    a.set_download(file_name);
    a.click();
    // The browser has taken the data once the click is handled; free the URL after that.
    let revoke = wasm_bindgen::closure::Closure::once_into_js(move || {
        // Revoking only frees memory early; failing to, it is freed with the page.
        let _ = web_sys::Url::revoke_object_url(&url);
    });
    if let Some(w) = web_sys::window() {
        // Without the timer the URL lives until the page closes: a small leak, no failure.
        let _ =
            w.set_timeout_with_callback_and_timeout_and_arguments_0(revoke.unchecked_ref(), 10_000);
    }
    Ok(())
}
