//! The egui dashboard.

/// The dashboard application.
#[derive(Default)]
pub struct AuvLabApp {}

impl AuvLabApp {
    /// Creates the app, restoring saved state when there is any.
    pub fn new(_cc: &eframe::CreationContext<'_>) -> Self {
        Self::default()
    }
}

impl eframe::App for AuvLabApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        egui::CentralPanel::default().show_inside(ui, |ui| {
            ui.heading("auvlab");
        });
    }
}

/// Opens the dashboard in a native window (blocks until it is closed).
#[cfg(not(target_arch = "wasm32"))]
pub fn run_native() -> eframe::Result {
    let native_options = eframe::NativeOptions::default();
    eframe::run_native(
        "auvlab",
        native_options,
        Box::new(|cc| Ok(Box::new(AuvLabApp::new(cc)))),
    )
}
