//! Files in and out: config import (dialog or drag-and-drop), exports (config JSON, results
//! CSV, figures SVG, screenshot PNG) and the shareable link. Dialogs run off the UI thread
//! natively and as futures in the browser; their results come back through an [`Inbox`].

use std::sync::{Arc, Mutex};

#[cfg(target_arch = "wasm32")]
use crate::app::{state, style};
use crate::app::{AuvLabApp, Notice};

/// Something that finished outside the frame loop.
#[derive(Debug)]
pub enum IoEvent {
    /// A config file's text arrived (from a dialog or a dropped file).
    Imported {
        /// File name, for messages.
        name: String,
        /// Its contents.
        text: String,
    },
    /// A message for the status line (saved, cancelled, failed…).
    Notice(Notice),
    /// A screenshot of the window, for PNG export.
    Screenshot(Arc<egui::ColorImage>),
}

/// Events from dialogs, file reads and screenshots, drained once per frame.
#[derive(Clone, Debug, Default)]
pub struct Inbox(Arc<Mutex<Vec<IoEvent>>>);

impl Inbox {
    /// Queues an event and wakes the UI.
    pub fn push(&self, ctx: &egui::Context, e: IoEvent) {
        if let Ok(mut q) = self.0.lock() {
            q.push(e);
        }
        ctx.request_repaint();
    }

    /// Takes every queued event.
    pub fn drain(&self) -> Vec<IoEvent> {
        self.0
            .lock()
            .map(|mut q| std::mem::take(&mut *q))
            .unwrap_or_default()
    }
}

/// Largest file imported, bytes.
const MAX_IMPORT_BYTES: usize = crate::core::config::MAX_CONFIG_BYTES;

fn bytes_to_text(bytes: Vec<u8>) -> Result<String, String> {
    if bytes.len() > MAX_IMPORT_BYTES {
        return Err(too_large(bytes.len() as u64));
    }
    String::from_utf8(bytes).map_err(|_| "it is not a text (UTF-8) file".to_string())
}

/// Why a file of `n` bytes is refused.
fn too_large(n: u64) -> String {
    format!("{n} bytes is too large for a config (at most {MAX_IMPORT_BYTES})")
}

/// Opens a file dialog for a config JSON.
pub fn import_dialog(ctx: &egui::Context, inbox: &Inbox) {
    let dialog = rfd::AsyncFileDialog::new()
        .add_filter("auvlab config", &["json"])
        .set_title("Import an auvlab config");
    let (ctx, inbox) = (ctx.clone(), inbox.clone());
    spawn(async move {
        let Some(file) = dialog.pick_file().await else {
            return;
        };
        let name = file.file_name();
        let e = match bytes_to_text(file.read().await) {
            Ok(text) => IoEvent::Imported { name, text },
            Err(msg) => IoEvent::Notice(Notice::error(format!("Could not import {name}: {msg}"))),
        };
        inbox.push(&ctx, e);
    });
}

/// Offers `bytes` for saving as `file_name`: natively a save dialog; on the web the browser's
/// download of a Blob, started at once (no dialog of ours in between), with a notice only
/// once it was handed to the browser.
#[cfg(target_arch = "wasm32")]
pub fn save_dialog(ctx: &egui::Context, inbox: &Inbox, file_name: &str, bytes: Vec<u8>) {
    let msg = match download(file_name, &bytes) {
        Ok(()) => Notice::info(format!(
            "Saved {file_name}: handed to the browser's downloads."
        )),
        Err(e) => Notice::error(format!("Could not download {file_name}: {e}")),
    };
    inbox.push(ctx, IoEvent::Notice(msg));
}

/// Starts a browser download of `bytes` named `file_name`: a Blob, an object URL and a click
/// on a detached `<a download>` (web only).
#[cfg(target_arch = "wasm32")]
fn download(file_name: &str, bytes: &[u8]) -> Result<(), String> {
    use wasm_bindgen::JsCast as _;
    let js = |e: wasm_bindgen::JsValue| format!("{e:?}");
    let parts = js_sys::Array::of1(&js_sys::Uint8Array::from(bytes));
    let options = web_sys::BlobPropertyBag::new();
    options.set_type("application/octet-stream");
    let blob =
        web_sys::Blob::new_with_u8_array_sequence_and_options(&parts, &options).map_err(js)?;
    let url = web_sys::Url::create_object_url_with_blob(&blob).map_err(js)?;
    let document = web_sys::window()
        .and_then(|w| w.document())
        .ok_or("no document")?;
    let a: web_sys::HtmlAnchorElement = document
        .create_element("a")
        .map_err(js)?
        .dyn_into()
        .map_err(|_| "not an anchor element".to_string())?;
    a.set_href(&url);
    a.set_download(file_name);
    a.click();
    // The browser has taken the data once the click is handled; free the URL after that.
    let revoke = wasm_bindgen::closure::Closure::once_into_js(move || {
        let _ = web_sys::Url::revoke_object_url(&url);
    });
    if let Some(w) = web_sys::window() {
        let _ =
            w.set_timeout_with_callback_and_timeout_and_arguments_0(revoke.unchecked_ref(), 10_000);
    }
    Ok(())
}

/// Offers `bytes` for saving as `file_name`: natively a save dialog (off the UI thread), with
/// a notice saying whether the file was written.
#[cfg(not(target_arch = "wasm32"))]
pub fn save_dialog(ctx: &egui::Context, inbox: &Inbox, file_name: &str, bytes: Vec<u8>) {
    let dialog = rfd::AsyncFileDialog::new()
        .set_file_name(file_name)
        .set_title("Save");
    let (ctx, inbox, name) = (ctx.clone(), inbox.clone(), file_name.to_string());
    spawn(async move {
        let Some(handle) = dialog.save_file().await else {
            let n = Notice::info(format!("Saving {name} cancelled."));
            inbox.push(&ctx, IoEvent::Notice(n));
            return;
        };
        let msg = match handle.write(&bytes).await {
            Ok(()) => Notice::info(format!("Saved {}.", handle.file_name())),
            Err(e) => Notice::error(format!("Could not save {name}: {e}")),
        };
        inbox.push(&ctx, IoEvent::Notice(msg));
    });
}

/// Reads files dropped on the window and queues them as imports.
pub fn handle_drops(ctx: &egui::Context, inbox: &Inbox) {
    let dropped = ctx.input(|i| i.raw.dropped_files.clone());
    for f in dropped {
        let name = f.path().file_name().map_or_else(
            || "dropped file".to_string(),
            |n| n.to_string_lossy().into_owned(),
        );
        #[cfg(not(target_arch = "wasm32"))]
        inbox.push(ctx, read_dropped(&*f, name));
        #[cfg(target_arch = "wasm32")]
        {
            let (ctx, inbox) = (ctx.clone(), inbox.clone());
            spawn(async move {
                let e = match f.bytes_async().await.and_then(bytes_to_text) {
                    Ok(text) => IoEvent::Imported { name, text },
                    Err(msg) => {
                        IoEvent::Notice(Notice::error(format!("Could not read {name}: {msg}")))
                    }
                };
                inbox.push(&ctx, e);
            });
        }
    }
}

/// Reads a file dropped on the desktop window, refusing one that is too large by its size
/// on disk before reading any of it (it is read on the UI thread).
#[cfg(not(target_arch = "wasm32"))]
fn read_dropped(f: &dyn egui::DroppedFile, name: String) -> IoEvent {
    let size = std::fs::metadata(f.path()).map(|m| m.len());
    let text = match size {
        Ok(n) if n > MAX_IMPORT_BYTES as u64 => Err(too_large(n)),
        // The size is checked again after reading: the file may have grown meanwhile.
        _ => f.bytes().and_then(bytes_to_text),
    };
    match text {
        Ok(text) => IoEvent::Imported { name, text },
        Err(msg) => IoEvent::Notice(Notice::error(format!("Could not read {name}: {msg}"))),
    }
}

/// Encodes an RGBA screenshot as PNG.
pub fn encode_png(image: &egui::ColorImage) -> Result<Vec<u8>, String> {
    let [w, h] = image.size;
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w as u32, h as u32);
        enc.set_color(png::ColorType::Rgba);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header().map_err(|e| e.to_string())?;
        let rgba: Vec<u8> = image.pixels.iter().flat_map(|p| p.to_array()).collect();
        writer.write_image_data(&rgba).map_err(|e| e.to_string())?;
    }
    Ok(out)
}

#[cfg(not(target_arch = "wasm32"))]
fn spawn(fut: impl std::future::Future<Output = ()> + Send + 'static) {
    // Native dialogs block; keep them off the UI thread.
    std::thread::spawn(move || futures_lite_block_on(fut));
}

#[cfg(target_arch = "wasm32")]
fn spawn(fut: impl std::future::Future<Output = ()> + 'static) {
    wasm_bindgen_futures::spawn_local(fut);
}

/// A minimal executor for one future on its own thread (the dialog futures need nothing more).
#[cfg(not(target_arch = "wasm32"))]
fn futures_lite_block_on<F: std::future::Future>(fut: F) -> F::Output {
    use std::task::{Context, Poll, Wake, Waker};
    struct ThreadWaker(std::thread::Thread);
    impl Wake for ThreadWaker {
        fn wake(self: Arc<Self>) {
            self.0.unpark();
        }
    }
    let waker = Waker::from(Arc::new(ThreadWaker(std::thread::current())));
    let mut cx = Context::from_waker(&waker);
    let mut fut = std::pin::pin!(fut);
    loop {
        match fut.as_mut().poll(&mut cx) {
            Poll::Ready(v) => return v,
            Poll::Pending => std::thread::park(),
        }
    }
}

/// The page's address without its fragment (web only).
#[cfg(target_arch = "wasm32")]
pub fn page_url() -> Option<String> {
    let loc = web_sys::window()?.location();
    let href = loc.href().ok()?;
    Some(href.split('#').next().unwrap_or(&href).to_string())
}

/// The page's URL fragment, e.g. `#cfg=…` (web only).
#[cfg(target_arch = "wasm32")]
pub fn page_hash() -> Option<String> {
    web_sys::window()?.location().hash().ok()
}

/// Replaces the page's URL fragment without reloading (web only).
#[cfg(target_arch = "wasm32")]
pub fn set_page_hash(hash: &str) {
    if let Some(h) = web_sys::window().and_then(|w| w.history().ok()) {
        let _ = h.replace_state_with_url(&wasm_bindgen::JsValue::NULL, "", Some(hash));
    }
}

/// The app's side of the inbox and the link.
impl AuvLabApp {
    /// Takes this frame's dropped files and finished dialogs.
    pub(super) fn handle_io(&mut self, ctx: &egui::Context) {
        handle_drops(ctx, &self.inbox);
        for e in self.inbox.drain() {
            match e {
                IoEvent::Imported { name, text } => self.import_config(&name, &text),
                IoEvent::Notice(n) => self.notify(n),
                IoEvent::Screenshot(img) => match encode_png(&img) {
                    Ok(png) => save_dialog(ctx, &self.inbox, "auvlab-screenshot.png", png),
                    Err(e) => self.notify(Notice::error(format!(
                        "Could not encode the screenshot: {e}"
                    ))),
                },
            }
        }
    }

    /// Puts the finished run's config in the page's link (that of the editor may be invalid
    /// by now), so that the address bar always opens what is shown.
    #[cfg(target_arch = "wasm32")]
    pub(super) fn update_hash(&mut self, ctx: &egui::Context) {
        let Some(v) = &self.runner.view else {
            return;
        };
        // While a lesson's own scenario is shown, the link opens the lesson.
        let hash = match self.lessons.current() {
            Some(l) if self.lessons.shows_lesson_run(&v.result) => format!("#lesson={}", l.id),
            _ => state::config_to_hash(&v.result.config),
        };
        let hash = format!(
            "{hash}{}{}",
            state::pins_to_hash(&self.state.pins),
            if style::presenting(ctx) {
                "&present"
            } else {
                ""
            }
        );
        if hash != self.last_hash {
            set_page_hash(&hash);
            self.last_hash = hash;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn png_encoding_of_a_tiny_image() {
        let img = egui::ColorImage::new([2, 3], vec![egui::Color32::RED; 6]);
        let png = encode_png(&img).unwrap();
        assert_eq!(&png[1..4], b"PNG");
        assert!(bytes_to_text(vec![0xff, 0xfe]).is_err());
        assert_eq!(bytes_to_text(b"{}".to_vec()).unwrap(), "{}");
    }

    /// A dropped file that records whether it was read.
    #[derive(Debug)]
    struct Dropped {
        path: std::path::PathBuf,
        read: std::sync::atomic::AtomicBool,
    }

    impl egui::DroppedFile for Dropped {
        fn path(&self) -> &std::path::Path {
            &self.path
        }

        fn bytes(&self) -> Result<Vec<u8>, String> {
            self.read.store(true, std::sync::atomic::Ordering::Relaxed);
            std::fs::read(&self.path).map_err(|e| e.to_string())
        }
    }

    #[test]
    fn an_oversized_dropped_file_is_refused_unread() {
        let dir = std::env::temp_dir().join(format!("auvlab-drop-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("big.json");
        std::fs::write(&path, vec![b' '; MAX_IMPORT_BYTES + 1]).unwrap();
        let f = Dropped {
            path: path.clone(),
            read: Default::default(),
        };
        match read_dropped(&f, "big.json".into()) {
            IoEvent::Notice(n) => {
                assert_eq!(n.severity, crate::app::Severity::Error);
                assert!(n.text.contains("too large"), "{}", n.text);
            }
            e => panic!("not refused: {e:?}"),
        }
        assert!(
            !f.read.into_inner(),
            "the file was read before its size was checked"
        );
        std::fs::write(&path, b"{}").unwrap();
        let small = Dropped {
            path,
            read: Default::default(),
        };
        assert!(matches!(
            read_dropped(&small, "small.json".into()),
            IoEvent::Imported { text, .. } if text == "{}"
        ));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
