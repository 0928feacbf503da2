//! Notices: short messages in a corner over the view (information and warnings expire,
//! errors stay until dismissed), with the pending Undo offer above them. A notice about a
//! lesson names it and goes when another lesson opens.

use super::{style, AuvLabApp};

/// How a notice is shown.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Severity {
    /// Information (saved, copied, loaded…).
    Info,
    /// Something the user should know that changed their work (it expires like
    /// information: the action it may offer is the Undo offer, which stays).
    Warning,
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
    /// egui time (s) it was first drawn; information and warnings expire
    /// [`NOTICE_SECONDS`] later.
    pub shown_at: Option<f64>,
    /// The lesson (its id) it is about, if any: it goes when another lesson opens.
    pub lesson: Option<u32>,
}

/// How long an information notice or a warning stays, s (errors stay until dismissed).
pub const NOTICE_SECONDS: f64 = 8.0;

impl Notice {
    /// An information line.
    pub fn info(text: impl Into<String>) -> Self {
        Self {
            text: text.into(),
            severity: Severity::Info,
            shown_at: None,
            lesson: None,
        }
    }

    /// A warning line (expires as information does).
    pub fn warning(text: impl Into<String>) -> Self {
        Self {
            text: text.into(),
            severity: Severity::Warning,
            shown_at: None,
            lesson: None,
        }
    }

    /// The same notice, about lesson `id`.
    pub fn about_lesson(mut self, id: u32) -> Self {
        self.lesson = Some(id);
        self
    }

    /// An error line.
    pub fn error(text: impl Into<String>) -> Self {
        Self {
            text: text.into(),
            severity: Severity::Error,
            shown_at: None,
            lesson: None,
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

    /// A lesson other than `id` opened: the notices and the Undo offer about another lesson
    /// go (they would name the wrong one).
    pub(super) fn forget_other_lessons(&mut self, id: u32) {
        self.notices.retain(|n| n.lesson.is_none_or(|l| l == id));
        if self.undo_lesson.is_some_and(|l| l != id) {
            self.undo = None;
            self.undo_lesson = None;
        }
    }

    /// The notice corner: an overlay at the bottom right of the window, so that a notice
    /// never moves what the user was about to click. Information expires after
    /// [`NOTICE_SECONDS`], warnings too; errors and the Undo offer stay until dismissed.
    pub(super) fn notices_ui(&mut self, ctx: &egui::Context) {
        let now = ctx.input(|i| i.time);
        for n in &mut self.notices {
            n.shown_at.get_or_insert(now);
        }
        self.notices.retain(|n| {
            n.severity == Severity::Error || n.shown_at.is_none_or(|t| now - t < NOTICE_SECONDS)
        });
        if self.notices.iter().any(|n| n.severity != Severity::Error) {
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
                                Severity::Warning => style::warn_text(ui, &n.text),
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
