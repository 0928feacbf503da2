//! The lesson panel: one guided step of the paper's argument at a time ([`crate::lessons`]),
//! with back/next, where to look, the question, and the answer written from the run shown.

use egui::{RichText, Ui};

use crate::app::runner::RunView;
use crate::lessons::Lesson;

/// What the user asked the panel for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LessonAction {
    /// Load lesson number `index` (0-based) into the dashboard.
    Open(usize),
    /// Close the panel (the scenario stays; the pins set aside come back).
    Close,
    /// Bring back everything from before the first lesson and close the panel.
    RestoreBefore,
    /// Pin the run of the lesson with this id (for a lesson that compares with it).
    PinLesson(u32),
}

/// What the panel shows besides the lesson: the run and what the lessons set aside.
#[derive(Clone, Copy, Debug)]
pub struct PanelContext<'a> {
    /// The run shown.
    pub view: Option<&'a RunView>,
    /// Its generation.
    pub generation: u64,
    /// Whether a run is in progress.
    pub busy: bool,
    /// What the lessons set aside, in a sentence, if anything.
    pub set_aside: Option<&'a str>,
    /// The lesson whose run the open one compares with, if it can still be pinned.
    pub pinnable: Option<u32>,
}

/// The lessons and which one is open.
#[derive(Clone, Debug)]
pub struct LessonPanel {
    /// The built-in lessons (empty if their files failed to parse, with the reason).
    pub lessons: Vec<Lesson>,
    /// Why the built-in lessons could not be read, if they could not.
    pub error: Option<String>,
    /// The open lesson (0-based), if any.
    pub open: Option<usize>,
    /// The answer of the open lesson, once its run has finished: (run generation, text).
    answer: Option<(u64, Result<String, AnswerError>)>,
    /// Whether the answer is unfolded.
    pub show_answer: bool,
    /// The open lesson's config, worked out once when it opens (compared with the run shown
    /// every frame).
    config: Option<crate::core::config::Config>,
}

/// Why a lesson's answer could not be worked out from its run.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct AnswerError(pub String);

impl Default for LessonPanel {
    fn default() -> Self {
        let (lessons, error) = match crate::lessons::built_in() {
            Ok(l) => (l, None),
            Err(e) => (Vec::new(), Some(e.to_string())),
        };
        Self {
            lessons,
            error,
            open: None,
            answer: None,
            show_answer: false,
            config: None,
        }
    }
}

impl LessonPanel {
    /// The open lesson.
    pub fn current(&self) -> Option<&Lesson> {
        self.lessons.get(self.open?)
    }

    /// Marks lesson `index` open (the app loads its config).
    pub fn set_open(&mut self, index: usize) {
        self.open = Some(index);
        self.answer = None;
        self.show_answer = false;
        self.config = self.lessons.get(index).and_then(|l| l.config().ok());
    }

    /// The id of the lesson the open one compares with (its `compare_with`), if it exists.
    pub fn comparison(&self) -> Option<u32> {
        let id = self.current()?.compare_with?;
        self.lessons.iter().any(|l| l.id == id).then_some(id)
    }

    /// Whether `result` is the run of the open lesson's own scenario.
    pub fn shows_lesson_run(&self, result: &crate::core::sim::RunResult) -> bool {
        self.shows_lesson_config(&result.config)
    }

    /// Whether `cfg` is the open lesson's own scenario.
    pub fn shows_lesson_config(&self, cfg: &crate::core::config::Config) -> bool {
        self.open.is_some() && self.config.as_ref() == Some(cfg)
    }

    /// The answer for the run `view` (generation `generation`) if that run is the open
    /// lesson's, worked out once per run.
    pub fn answer_for(
        &mut self,
        view: Option<&RunView>,
        generation: u64,
        busy: bool,
    ) -> Option<&Result<String, AnswerError>> {
        let view = view?;
        let fresh = self.answer.as_ref().is_none_or(|(g, _)| *g != generation);
        if fresh {
            let lesson = self.current()?;
            if busy || self.config.as_ref() != Some(&view.result.config) {
                // The run shown is not (or not yet) the lesson's.
                return None;
            }
            let text = lesson
                .answer(&view.result)
                .map_err(|e| AnswerError(e.to_string()));
            self.answer = Some((generation, text));
        }
        self.answer.as_ref().map(|(_, a)| a)
    }

    /// The panel; returns what the user asked for.
    pub fn ui(&mut self, ui: &mut Ui, context: &PanelContext<'_>) -> Option<LessonAction> {
        let (view, generation, busy) = (context.view, context.generation, context.busy);
        let mut action = None;
        let n = self.lessons.len();
        let Some(i) = self.open.filter(|&i| i < n) else {
            return Some(LessonAction::Close);
        };
        nav_ui(ui, i, n, &mut action);
        ui.add(egui::ProgressBar::new((i + 1) as f32 / n as f32).desired_height(4.0));
        if let Some(aside) = context.set_aside {
            aside_ui(ui, aside, &mut action);
        }
        let lesson = self.lessons[i].clone();
        egui::ScrollArea::vertical().id_salt("lesson_text").show(ui, |ui| {
            ui.heading(&lesson.title);
            ui.label(&lesson.text);
            ui.add_space(4.0);
            ui.label(RichText::new("Look at").strong());
            ui.label(&lesson.look_at);
            ui.add_space(4.0);
            ui.label(RichText::new("Question").strong());
            ui.label(&lesson.question);
            if let Some(id) = context.pinnable {
                ui.add_space(4.0);
                if ui
                    .button(format!("Pin lesson {id}'s run to compare"))
                    .on_hover_text(format!("Runs lesson {id}'s scenario and pins it: drawn dashed behind this lesson's runs, with Δ rows in the table."))
                    .clicked()
                {
                    action = Some(LessonAction::PinLesson(id));
                }
            }
            ui.add_space(4.0);
            let show = &mut self.show_answer;
            ui.checkbox(show, "Show the answer (from this run's numbers)");
            let show = *show;
            match self.answer_for(view, generation, busy) {
                None => {
                    ui.label(RichText::new("The lesson's run is not finished yet (or the scenario was changed: reopen the lesson).").weak());
                }
                Some(Ok(text)) if show => {
                    ui.label(text.as_str());
                }
                Some(Ok(_)) => {}
                Some(Err(e)) => {
                    ui.label(crate::app::style::error_text(ui, e.to_string()));
                }
            }
            ui.add_space(8.0);
            ui.label(RichText::new(format!("Link to this lesson: #lesson={}. Lessons are JSON files in assets/lessons/ (see the README).", lesson.id)).weak());
        });
        action
    }
}

/// Back, "Lesson i of n", Next and Close.
fn nav_ui(ui: &mut Ui, i: usize, n: usize, action: &mut Option<LessonAction>) {
    ui.horizontal(|ui| {
        if ui.add_enabled(i > 0, egui::Button::new("Back")).clicked() {
            *action = Some(LessonAction::Open(i - 1));
        }
        ui.label(format!("Lesson {} of {n}", i + 1));
        if ui
            .add_enabled(i + 1 < n, egui::Button::new("Next"))
            .clicked()
        {
            *action = Some(LessonAction::Open(i + 1));
        }
        if ui
            .button("Close")
            .on_hover_text(
                "Close the lesson; its scenario stays and your pins set aside come back.",
            )
            .clicked()
        {
            *action = Some(LessonAction::Close);
        }
    });
}

/// The line on what the lessons set aside, with its button.
fn aside_ui(ui: &mut Ui, aside: &str, action: &mut Option<LessonAction>) {
    ui.horizontal_wrapped(|ui| {
        let mut text = aside.to_string();
        if let Some(c) = text.get_mut(0..1) {
            c.make_ascii_uppercase();
        }
        ui.label(RichText::new(format!("{text}.")).small());
        if ui
            .small_button("Bring back")
            .on_hover_text("Back to your own scenario and pins, as before the first lesson; closes the lesson.")
            .clicked()
        {
            *action = Some(LessonAction::RestoreBefore);
        }
    });
}
