//! Native file dialogs (run off the UI thread, as they block) and dropped files read from
//! disk.

use std::sync::Arc;

use crate::app::io::{bytes_to_text, read_event, ReadError, MAX_IMPORT_BYTES};
use crate::app::platform::{Inbox, IoEvent};
use crate::app::Notice;

/// Opens a file dialog for a config JSON.
pub(super) fn import_dialog(ctx: &egui::Context, inbox: &Inbox) {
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

/// Offers `bytes` for saving as `file_name` in a save dialog (off the UI thread), with a
/// notice saying whether the file was written.
pub(super) fn save_dialog(ctx: &egui::Context, inbox: &Inbox, file_name: &str, bytes: Vec<u8>) {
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

/// Reads a file dropped on the window, refusing one that is too large by its size on disk
/// before reading any of it (it is read on the UI thread).
pub(super) fn read_dropped(f: &dyn egui::DroppedFile, name: String) -> IoEvent {
    let size = std::fs::metadata(f.path()).map(|m| m.len());
    let text = match size {
        Ok(n) if n > MAX_IMPORT_BYTES as u64 => Err(ReadError::TooLarge(n)),
        // The size is checked again after reading: the file may have grown meanwhile.
        _ => f
            .bytes()
            .map_err(ReadError::Unreadable)
            .and_then(bytes_to_text),
    };
    read_event(name, text)
}

fn spawn(fut: impl std::future::Future<Output = ()> + Send + 'static) {
    // Native dialogs block; keep them off the UI thread.
    std::thread::spawn(move || block_on(fut));
}

/// A minimal executor for one future on its own thread (the dialog futures need nothing more).
fn block_on<F: std::future::Future>(fut: F) -> F::Output {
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

#[cfg(test)]
mod tests {
    use super::*;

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
