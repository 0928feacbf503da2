//! What opening, moving between and closing lessons does to the user's own work: the first
//! lesson opened sets the pins aside (a lesson shows its own runs, never someone else's
//! dashed curves; the pins set aside are part of the persisted state) and keeps the state
//! from before it, so that the lesson panel can bring everything back; closing the lessons
//! restores the pins. Notices about a lesson name it and go when another lesson opens.

use std::sync::Arc;

use super::{scenario, state, AuvLabApp, Notice, Tab};
use crate::core::sim::RunResult;
use crate::lessons::Lesson;

/// What the first lesson opened keeps besides the pins (which are in
/// [`state::Persisted::pins_aside`]).
#[derive(Clone, Debug)]
pub struct Aside {
    /// The runs of the pins set aside, as far as they were simulated (they need not be
    /// simulated again when the pins come back).
    runs: Vec<Option<Arc<RunResult>>>,
    /// The whole state before the first lesson, when a lesson replaced the user's custom
    /// scenario.
    before: Option<state::Persisted>,
    /// The first lesson's id (named in the notices).
    lesson: u32,
}

/// A sentence on what is set aside: `pins` pins and, if `scenario`, the custom scenario
/// (`None` when nothing is).
fn summary(pins: usize, scenario: bool) -> Option<String> {
    let what = match (scenario, pins) {
        (false, 0) => return None,
        (false, 1) => "your pin is".to_string(),
        (false, n) => format!("your {n} pins are"),
        (true, 0) => "your custom scenario is".into(),
        (true, 1) => "your custom scenario and your pin are".into(),
        (true, n) => format!("your custom scenario and your {n} pins are"),
    };
    Some(format!("{what} set aside while the lessons are open"))
}

impl AuvLabApp {
    /// Opens lesson `index` (0-based): its config becomes the custom scenario and its tab is
    /// shown. The first lesson opened sets the pins aside (they come back when the lessons
    /// close) and keeps what it replaced, which the lesson panel can bring back; moving to
    /// another lesson drops the pins made in the one before and the notices about it.
    pub fn open_lesson(&mut self, index: usize) {
        let Some(lesson) = self.lessons.lessons.get(index).cloned() else {
            self.notify(Notice::error(format!("There is no lesson {}.", index + 1)));
            return;
        };
        let cfg = match lesson.config() {
            Ok(cfg) => cfg,
            Err(e) => return self.notify(Notice::error(e.to_string())),
        };
        let first = self.lessons.open.is_none();
        let pins_before = self.state.pins.len();
        // The offer to bring back what an earlier round of lessons replaced goes back into
        // the lesson panel, which makes the same offer.
        let carried = match self.undo_lesson.take() {
            Some(_) if first => self.undo.take().map(|u| u.before),
            _ => None,
        };
        let replaced = scenario::open_lesson(&mut self.state, &lesson, cfg);
        let runs = std::mem::take(&mut self.pinned);
        let pins = std::mem::take(&mut self.state.pins);
        // Pins already aside (restored with a lesson open) are the user's; those shown then
        // are a lesson's.
        let setting_aside = first && self.state.pins_aside.is_empty();
        if setting_aside {
            self.state.pins_aside = pins;
        }
        if first {
            self.aside = Some(Aside {
                runs: if setting_aside { runs } else { Vec::new() },
                before: replaced.map(|u| u.before).or(carried),
                lesson: lesson.id,
            });
        }
        self.config_replaced();
        if let Some(t) = Tab::from_key(&lesson.tab) {
            self.tab = t;
        }
        self.lessons.set_open(index);
        self.forget_other_lessons(lesson.id);
        let removed = if first { 0 } else { pins_before };
        if let Some(text) = self.set_aside_notice(first, removed, &lesson) {
            self.notify(Notice::warning(text).about_lesson(lesson.id));
        }
    }

    /// The warning for opening `lesson` (`first`: no lesson was open; `removed`: pins of
    /// the lesson before that went).
    fn set_aside_notice(&self, first: bool, removed: usize, lesson: &Lesson) -> Option<String> {
        let head = format!("Lesson {} ({})", lesson.id, lesson.title);
        if first {
            let what = self.set_aside_summary()?;
            let them = if what.contains(" are ") { "them" } else { "it" };
            Some(format!(
                "{head}: {what}; the lesson panel brings {them} back."
            ))
        } else if removed > 0 {
            Some(format!(
                "{head}: the {removed} pin(s) of the lesson before were removed."
            ))
        } else {
            None
        }
    }

    /// Closes the lesson panel: the pins set aside come back (the lesson's scenario stays;
    /// if it replaced the user's custom scenario, the Undo offer brings that back).
    pub fn close_lessons(&mut self) {
        let id = self.lessons.current().map(|l| l.id);
        self.lessons.open = None;
        let aside = self.aside.take();
        self.state.pins = std::mem::take(&mut self.state.pins_aside);
        self.pinned = aside.as_ref().map_or_else(Vec::new, |a| a.runs.clone());
        if let Some(Aside {
            before: Some(mut before),
            lesson,
            ..
        }) = aside
        {
            before.pins.clone_from(&self.state.pins);
            before.pins_aside.clear();
            self.undo = Some(scenario::Undo {
                what: format!(
                    "Lesson {lesson} replaced your custom scenario; Undo brings it back."
                ),
                before,
            });
            self.undo_lesson = Some(lesson);
        }
        if !self.state.pins.is_empty() {
            let n = self.state.pins.len();
            let closed = id.map_or(String::new(), |id| format!("Lesson {id} closed: "));
            self.notify(Notice::info(format!("{closed}your {n} pin(s) are back.")));
        }
    }

    /// Brings back everything from before the first lesson (scenario, pins) and closes the
    /// lessons.
    pub fn restore_before_lessons(&mut self) {
        let aside = self.aside.take();
        self.lessons.open = None;
        let pins = std::mem::take(&mut self.state.pins_aside);
        let scenario_back = match aside.as_ref().and_then(|a| a.before.clone()) {
            Some(before) => {
                self.state = before;
                self.config_replaced();
                true
            }
            None => false,
        };
        self.state.pins = pins;
        self.state.pins_aside.clear();
        self.pinned = aside.map_or_else(Vec::new, |a| a.runs);
        self.notify(Notice::info(if scenario_back {
            "Your scenario and pins from before the lessons are back."
        } else {
            "Your pins are back; the lesson's scenario stays."
        }));
    }

    /// What the lessons set aside, in a sentence for the lesson panel (`None` when nothing
    /// is).
    pub fn set_aside_summary(&self) -> Option<String> {
        let scenario = self.aside.as_ref().is_some_and(|a| a.before.is_some());
        summary(self.state.pins_aside.len(), scenario)
    }

    /// The lesson whose run the open one compares with, while that run is not pinned yet.
    pub(super) fn comparison_to_offer(&self) -> Option<u32> {
        let id = self.lessons.comparison()?;
        let lesson = self.lessons.lessons.iter().find(|l| l.id == id)?;
        let cfg = scenario::with_view_options(&self.state, lesson.config().ok()?);
        (!self.state.pins.contains(&cfg)).then_some(id)
    }

    /// Pins the run of lesson `id`'s config (re-simulated in the next frames), for a lesson
    /// that compares with another.
    pub fn pin_lesson_run(&mut self, id: u32) {
        let Some(lesson) = self.lessons.lessons.iter().find(|l| l.id == id) else {
            return self.notify(Notice::error(format!("There is no lesson {id}.")));
        };
        let cfg = match lesson.config() {
            Ok(cfg) => scenario::with_view_options(&self.state, cfg),
            Err(e) => return self.notify(Notice::error(e.to_string())),
        };
        if self.state.pins.len() >= state::MAX_PINS {
            return self.notify(Notice::error(format!(
                "At most {} runs can be pinned: remove one first.",
                state::MAX_PINS
            )));
        }
        if !self.state.pins.contains(&cfg) {
            self.state.pins.push(cfg);
            self.pinned.resize(self.state.pins.len(), None);
        }
    }
}
