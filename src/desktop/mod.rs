//! The desktop side of the dashboard's platform seam ([`crate::app::platform::Platform`]):
//! batches on rayon's pool ([`crate::parallel`]), native file dialogs off the UI thread,
//! dropped files read from disk, and the native window ([`run_native`]). The desktop has no
//! page, so no links and no page hooks.

mod batch;
mod files;

use std::sync::Arc;

use crate::app::platform::{BatchWorkers, Inbox, Platform, RunConfigs, WorkersUnavailable};
use crate::app::AuvLabApp;
use crate::parallel::Progress;

/// The desktop platform.
#[derive(Clone, Copy, Debug, Default)]
pub struct Desktop;

impl Platform for Desktop {
    fn start_batch(
        &self,
        total: usize,
        configs: RunConfigs,
        progress: Arc<Progress>,
    ) -> Result<Box<dyn BatchWorkers>, WorkersUnavailable> {
        Ok(Box::new(batch::PoolBatch::start(total, configs, progress)))
    }

    fn import_dialog(&self, ctx: &egui::Context, inbox: &Inbox) {
        files::import_dialog(ctx, inbox);
    }

    fn save(&self, ctx: &egui::Context, inbox: &Inbox, file_name: &str, bytes: Vec<u8>) {
        files::save_dialog(ctx, inbox, file_name, bytes);
    }

    fn read_dropped(
        &self,
        ctx: &egui::Context,
        inbox: &Inbox,
        file: egui::DroppedFileHandle,
        name: String,
    ) {
        inbox.push(ctx, files::read_dropped(&*file, name));
    }
}

/// The dashboard on the desktop, its saved state restored.
pub fn app(cc: &eframe::CreationContext<'_>) -> AuvLabApp {
    AuvLabApp::new(cc, Box::new(Desktop))
}

/// Opens the dashboard in a native window (blocks until it is closed).
pub fn run_native() -> eframe::Result {
    let native_options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("auvlab – data-driven AUV tracking lab")
            .with_inner_size([1280.0, 800.0])
            .with_min_inner_size([900.0, 600.0]),
        ..Default::default()
    };
    eframe::run_native(
        "auvlab",
        native_options,
        Box::new(|cc| Ok(Box::new(app(cc)))),
    )
}
