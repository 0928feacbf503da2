//! The one seam between the dashboard and where it runs: everything the browser and the
//! desktop do differently (batch workers, file dialogs and downloads, dropped files, the
//! clipboard, the page's link and the hooks the browser test reads) is a method of
//! [`Platform`]. The app calls only this trait; the implementations live outside `app/`
//! (the browser module `web/` and the desktop module `desktop/`) and are handed in by the entry
//! points.
//!
//! Persistence needs no method: eframe's storage is the same interface on both (a file on
//! the desktop, `localStorage` in the browser).

use std::sync::{Arc, Mutex, PoisonError};

use crate::core::batch::RunMetrics;
use crate::core::config::Config;
use crate::parallel::Progress;

use super::Notice;

/// The config of run `i` of a batch (shared with whichever thread or worker runs it).
pub type RunConfigs = Arc<dyn Fn(usize) -> Config + Send + Sync>;

/// Each run's metrics (`None`: invalid, diverged in every lane, or not run), in run order.
pub type Runs = Vec<Option<RunMetrics>>;

/// What batch workers report when polled.
#[derive(Debug)]
pub enum WorkerPoll {
    /// Still working.
    Running,
    /// The work has ended (every run done, or cancelled: those done), in run order.
    Done(Runs),
    /// The workers cannot go on: why, the runs done so far (in run order) and those left,
    /// which the caller then runs itself.
    Failed {
        /// Why they stopped, for the progress line.
        why: String,
        /// The runs done (`None` for those not done).
        runs: Runs,
        /// The runs left to do.
        left: Vec<usize>,
    },
}

/// A batch running away from the frame loop (a thread pool, Web Workers). Cancelling is
/// asked through the [`Progress`] given to [`Platform::start_batch`]; the workers count each
/// finished run in it.
pub trait BatchWorkers {
    /// Collects what has finished; call once a frame.
    fn poll(&mut self) -> WorkerPoll;

    /// Where the runs are computed, for the progress line (empty if not worth saying).
    fn place(&self) -> String;
}

/// Why a batch cannot start on workers (it then runs in frames).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct WorkersUnavailable(pub String);

/// A batch's state as the browser test reads it (`window.auvlabBatch`, see the browser module's docs).
#[derive(Clone, Debug, PartialEq)]
pub struct BatchReport<'a> {
    /// How many runs the batch has.
    pub runs: usize,
    /// How many have finished (0 when it starts).
    pub done: usize,
    /// Where it runs (e.g. "in 2 Web Workers").
    pub place: &'a str,
    /// When its results were taken: the time a progress frame took and the refresh interval
    /// chosen from it, s; `None` when it starts.
    pub pacing: Option<(f64, f64)>,
}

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
        // A panic while the queue was held cannot leave it half-changed (push and take are
        // single steps), so the queue is used as it is.
        self.0
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .push(e);
        ctx.request_repaint();
    }

    /// Takes every queued event.
    pub fn drain(&self) -> Vec<IoEvent> {
        std::mem::take(&mut *self.0.lock().unwrap_or_else(PoisonError::into_inner))
    }
}

/// Everything the dashboard needs from where it runs.
pub trait Platform {
    /// Starts `total` runs (run `i` being `configs(i)`) on workers, which count finished runs
    /// in `progress` and stop when it is cancelled; an error says why there are none (the
    /// batch is then stepped in frames).
    fn start_batch(
        &self,
        total: usize,
        configs: RunConfigs,
        progress: Arc<Progress>,
    ) -> Result<Box<dyn BatchWorkers>, WorkersUnavailable>;

    /// Opens a file dialog for a config or lesson JSON; the file arrives in `inbox`.
    fn import_dialog(&self, ctx: &egui::Context, inbox: &Inbox);

    /// Offers `bytes` for saving as `file_name`; a notice saying how it went arrives in
    /// `inbox`.
    fn save(&self, ctx: &egui::Context, inbox: &Inbox, file_name: &str, bytes: Vec<u8>);

    /// Reads a file dropped on the window (`name` for messages); it arrives in `inbox`.
    fn read_dropped(
        &self,
        ctx: &egui::Context,
        inbox: &Inbox,
        file: egui::DroppedFileHandle,
        name: String,
    );

    /// Puts `text` on the clipboard.
    fn copy_text(&self, ctx: &egui::Context, text: String) {
        ctx.copy_text(text);
    }

    /// The address a shareable link starts with (the page without its fragment), if the
    /// app has links at all (the desktop has none).
    fn link_base(&self) -> Option<String> {
        None
    }

    /// The fragment of the link the app was opened with (`#cfg=…`), if any.
    fn link_fragment(&self) -> Option<String> {
        None
    }

    /// Replaces the fragment of the app's link (without reloading anything).
    fn set_link_fragment(&self, _fragment: &str) {}

    /// Tells the page that the frame ending now shows result number `generation`.
    fn publish_shown(&self, _generation: u64) {}

    /// Tells the page that a batch started or ended.
    fn publish_batch(&self, _report: &BatchReport<'_>) {}
}
