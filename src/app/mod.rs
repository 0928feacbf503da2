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
