//! Scenario management: the paper's presets beside the user's own scenario, imports, lessons'
//! configs, the reset, and the single Undo of whatever replaced something the user made.
//!
//! Plain functions over [`Persisted`], without egui, so that the rules are tested without a
//! window. Each returns the [`Undo`] to offer, if the action replaced a different custom
//! scenario (or reset anything); the app shell then re-runs, tells the trajectory editor and
//! shows the notices.

use super::state::{same_scenario, Persisted, Scenario};
use crate::core::config::Config;
use crate::lessons::Lesson;

/// The way back from the latest action that replaced something the user made.
#[derive(Clone, Debug, PartialEq)]
pub struct Undo {
    /// What happened, shown beside the Undo button.
    pub what: String,
    /// The whole state before it.
    pub before: Persisted,
}

/// `cfg` with the shown config's recording options, which are view choices that follow the
/// user from scenario to scenario rather than part of a scenario.
pub fn with_view_options(state: &Persisted, mut cfg: Config) -> Config {
    cfg.recording.clone_from(&state.config.recording);
    cfg
}

/// The user changed `state.config`: a preset becomes Custom (the preset itself stays
/// available), and the edited config is the custom scenario. The Undo, if editing the preset
/// replaced a different custom scenario.
pub fn config_edited(state: &mut Persisted) -> Option<Undo> {
    let mut undo = None;
    if let Some(p) = state.scenario.preset() {
        if let Some(old) = &state.custom {
            if !same_scenario(old, &state.config) {
                // The config is already edited; before the edit it was the preset.
                let mut before = state.clone();
                before.config = with_view_options(state, Config::preset(p));
                undo = Some(Undo {
                    what: format!(
                        "Editing {} replaced your previous custom scenario.",
                        state.scenario.label()
                    ),
                    before,
                });
            }
        }
        state.scenario = Scenario::Custom;
        state.config.name = "Custom".into();
    }
    state.custom = Some(state.config.clone());
    undo
}

/// Turns the recording of the true Jacobian on or off: a view option, so a preset stays that
/// preset (and keeps the paper's values beside the metrics).
pub fn set_true_pjm(state: &mut Persisted, on: bool) {
    state.config.recording.true_pjm = on;
    if state.scenario == Scenario::Custom {
        if let Some(c) = &mut state.custom {
            c.recording.true_pjm = on;
        }
    }
}

/// Switches to scenario `s`; the custom scenario is kept while a preset is shown.
pub fn select(state: &mut Persisted, s: Scenario) {
    match s.preset() {
        Some(p) => state.config = with_view_options(state, Config::preset(p)),
        None => {
            if let Some(c) = &state.custom {
                let c = with_view_options(state, c.clone());
                state.custom = Some(c.clone());
                state.config = c;
            } else {
                state.config.name = "Custom".into();
                state.custom = Some(state.config.clone());
            }
        }
    }
    state.scenario = s;
}

/// What an imported file holds.
#[derive(Clone, Debug)]
pub enum Import {
    /// A lesson ([`crate::lessons`]): it opens as a lesson, after the built-in ones.
    Lesson(Box<Lesson>),
    /// A config (validated): it becomes the custom scenario.
    Config(Box<Config>),
}

/// Reads file `name`: a lesson if it has a question, a config otherwise. The error is the
/// notice to show, naming the file.
pub fn read_import(name: &str, text: &str) -> Result<Import, ImportError> {
    // Text that is not JSON is read as a config below, whose error says why.
    let is_lesson =
        serde_json::from_str::<serde_json::Value>(text).is_ok_and(|v| v.get("question").is_some());
    if is_lesson {
        Lesson::from_json(text)
            .map(|l| Import::Lesson(Box::new(l)))
            .map_err(|e| ImportError::Lesson(name.to_string(), e.to_string()))
    } else {
        Config::from_json(text)
            .map(|c| Import::Config(Box::new(c)))
            .map_err(|e| ImportError::Config(name.to_string(), e.to_string()))
    }
}

/// Why an imported file was refused (the file's name, the reason).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ImportError {
    /// A lesson that does not read.
    #[error("{0} was not opened: {1}")]
    Lesson(String, String),
    /// A config that does not read or is not valid.
    #[error("{0} was not imported: {1}")]
    Config(String, String),
}

/// Makes `cfg` the shown custom scenario; the state before it, if it replaced a custom
/// scenario for which `replaces` holds.
fn adopt(
    state: &mut Persisted,
    cfg: Config,
    replaces: impl Fn(&Config) -> bool,
) -> Option<Persisted> {
    let before = state.clone();
    let replaced = before.custom.as_ref().is_some_and(replaces);
    state.config = cfg.clone();
    state.custom = Some(cfg);
    state.scenario = Scenario::Custom;
    replaced.then_some(before)
}

/// Makes the config imported from file `name` the custom scenario. The Undo, if that
/// replaced a different custom scenario.
pub fn import_config(state: &mut Persisted, name: &str, cfg: Config) -> Option<Undo> {
    let what = format!("Importing {name} replaced your previous custom scenario.");
    let new = cfg.clone();
    adopt(state, cfg, |c| !same_scenario(c, &new)).map(|before| Undo { what, before })
}

/// Makes `lesson`'s config `cfg` the custom scenario. The Undo, if that replaced a different
/// custom scenario of the user's (another lesson's is not the user's).
pub fn open_lesson(state: &mut Persisted, lesson: &Lesson, cfg: Config) -> Option<Undo> {
    let what = format!("Lesson {} replaced your custom scenario.", lesson.id);
    let new = cfg.clone();
    adopt(state, cfg, |c| {
        !same_scenario(c, &new) && !c.name.starts_with("Lesson ")
    })
    .map(|before| Undo { what, before })
}

/// Back to the defaults (scenario 1, Table 2). The Undo, unless the state was the defaults
/// already.
pub fn reset(state: &mut Persisted) -> Option<Undo> {
    let before = std::mem::take(state);
    if before == *state {
        return None;
    }
    let what = if before.custom.is_some() {
        "Reset to the defaults (scenario 1, Table 2); your custom scenario was cleared."
    } else {
        "Reset to the defaults (scenario 1, Table 2)."
    };
    Some(Undo {
        what: what.into(),
        before,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::trajectory::Preset;

    fn my_custom() -> Config {
        let mut c = Config::preset(Preset::Comb);
        c.name = "Custom".into();
        c.controllers.lambda = 2.0;
        c
    }

    #[test]
    fn editing_a_preset_keeps_it_and_offers_back_a_replaced_custom_scenario() {
        let mut s = Persisted {
            custom: Some(my_custom()),
            ..Default::default()
        };
        let preset = s.config.clone();
        s.config.controllers.lambda = 3.0;
        let undo = config_edited(&mut s).expect("a different custom scenario was replaced");
        assert_eq!(s.scenario, Scenario::Custom);
        assert_eq!(s.custom.as_ref().unwrap().controllers.lambda, 3.0);
        assert_eq!(
            undo.before.config, preset,
            "before the edit it was the preset"
        );
        assert_eq!(undo.before.custom, Some(my_custom()));
        // Editing the custom scenario itself replaces nothing.
        s.config.controllers.mu = 0.5;
        assert!(config_edited(&mut s).is_none());
        // Picking a preset keeps the custom scenario, and picking Custom brings it back with
        // the view options of the moment.
        select(&mut s, Scenario::Hexagon);
        assert!(same_scenario(&s.config, &Config::preset(Preset::Hexagon)));
        assert!(s.config.recording.true_pjm, "the view option followed");
        set_true_pjm(&mut s, false);
        select(&mut s, Scenario::Custom);
        assert_eq!(s.config.controllers.mu, 0.5);
        assert!(!s.config.recording.true_pjm);
    }

    #[test]
    fn imports_and_resets_offer_the_state_before() {
        let mut s = Persisted::default();
        let Ok(Import::Config(cfg)) = read_import("mine.json", &my_custom().to_json()) else {
            panic!("a config file is a config");
        };
        assert!(
            import_config(&mut s, "mine.json", *cfg).is_none(),
            "nothing replaced"
        );
        let mut other = my_custom();
        other.controllers.lambda = 1.5;
        let undo = import_config(&mut s, "other.json", other.clone()).unwrap();
        assert_eq!(s.custom, Some(other));
        assert_eq!(undo.before.custom, Some(my_custom()));
        let undo = reset(&mut s).expect("something was reset");
        assert_eq!(s, Persisted::default());
        assert!(undo.what.contains("custom scenario was cleared"));
        assert!(reset(&mut s).is_none(), "already at the defaults");
        let err = read_import("bad.json", "{").unwrap_err();
        let err = err.to_string();
        assert!(err.starts_with("bad.json was not imported: "), "{err}");
    }
}
