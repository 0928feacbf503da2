//! Notices: short messages in a corner over the view (information expires, errors stay
//! until dismissed), with the pending Undo offer above them.

use super::{style, AuvLabApp};

/// How a notice is shown.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Severity {
    /// Information (saved, copied, loaded…).
    Info,
    /// Something failed or was refused.
    Error,
}

/// A message in the notice corner (bottom right, over the view: it never moves the layout).
#[derive(Clone, Debug, PartialEq)]
pub struct Notice {
    /// The text.
    pub text: String,
    /// How it is shown.
    pub severity: Severity,
    /// egui time (s) it was first drawn; information expires [`NOTICE_SECONDS`] later.
    pub shown_at: Option<f64>,
}

/// How long an information notice stays, s (errors stay until dismissed).
pub const NOTICE_SECONDS: f64 = 8.0;

impl Notice {
    /// An information line.
    pub fn info(text: impl Into<String>) -> Self {
        Self {
            text: text.into(),
            severity: Severity::Info,
            shown_at: None,
        }
    }

    /// An error line.
    pub fn error(text: impl Into<String>) -> Self {
        Self {
            text: text.into(),
            severity: Severity::Error,
            shown_at: None,
        }
    }
}

impl AuvLabApp {
    /// Shows `n`, keeping the five newest.
    pub(super) fn notify(&mut self, n: Notice) {
        self.notices.push(n);
        if self.notices.len() > 5 {
            self.notices.remove(0);
        }
    }

    /// The notice corner: an overlay at the bottom right of the window, so that a notice
    /// never moves what the user was about to click. Information expires after
    /// [`NOTICE_SECONDS`]; errors and the Undo offer stay until dismissed.
    pub(super) fn notices_ui(&mut self, ctx: &egui::Context) {
        let now = ctx.input(|i| i.time);
        for n in &mut self.notices {
            n.shown_at.get_or_insert(now);
        }
        self.notices.retain(|n| {
            n.severity == Severity::Error || n.shown_at.is_none_or(|t| now - t < NOTICE_SECONDS)
        });
        if self.notices.iter().any(|n| n.severity == Severity::Info) {
            ctx.request_repaint_after(std::time::Duration::from_millis(500));
        }
        if self.notices.is_empty() && self.undo.is_none() {
            return;
        }
        let (mut undo, mut keep, mut dismiss) = (false, false, None);
        egui::Area::new(egui::Id::unique("notices"))
            .anchor(egui::Align2::RIGHT_BOTTOM, [-12.0, -12.0])
            .order(egui::Order::Foreground)
            .show(ctx, |ui| {
                ui.set_max_width(460.0);
                egui::Frame::popup(ui.style()).show(ui, |ui| {
                    if let Some(u) = &self.undo {
                        ui.horizontal_wrapped(|ui| {
                            ui.label(style::warn_text(ui, &u.what));
                            undo = ui
                                .button("Undo")
                                .on_hover_text("Back to everything as it was before.")
                                .clicked();
                            keep = ui.small_button("dismiss").clicked();
                        });
                    }
                    for (i, n) in self.notices.iter().enumerate().rev().take(3) {
                        ui.horizontal_wrapped(|ui| {
                            let text = match n.severity {
                                Severity::Error => style::error_text(ui, &n.text),
                                Severity::Info => egui::RichText::new(&n.text),
                            };
                            ui.label(text);
                            if ui.small_button("×").on_hover_text("Dismiss").clicked() {
                                dismiss = Some(i);
                            }
                        });
                    }
                });
            });
        if undo {
            self.undo();
        } else if keep {
            self.undo = None;
        }
        if let Some(i) = dismiss {
            self.notices.remove(i);
        }
    }
}
