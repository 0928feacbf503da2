//! The script editor (issue 29): up to three control laws written in Rhai
//! ([`crate::core::control::script`]), each with a name, its source and a switch, a template
//! to start from, Run, and a verdict on the run shown: a parse error at its line, a runtime
//! error at sample k with its message and line, or the law's metrics beside the built-in
//! MFAC's.
//!
//! The text being edited is a draft: Run puts it into the config (so it is saved, exported
//! and carried by a link like every setting) and the dashboard re-runs. A draft that does not
//! parse is not run, so the other controllers' results stay on screen. The drafts live in
//! egui's memory, not in the app's state; a config replaced from outside (a preset, an
//! import, a link, a lesson) replaces them.

use egui::text::{LayoutJob, TextFormat};
use egui::{Color32, FontId, RichText, Ui};

use crate::app::runner::RunView;
use crate::app::style;
use crate::core::config::{Config, ControllerKind};
use crate::core::control::script::{self, ScriptError, ScriptSpec, MAX_SCRIPTS, TEMPLATES};

/// The script controllers, slot by slot (slot i is `controllers.scripts[i]`).
const KINDS: [ControllerKind; MAX_SCRIPTS] = [
    ControllerKind::Script1,
    ControllerKind::Script2,
    ControllerKind::Script3,
];

/// What the editor remembers between frames (in egui's memory).
#[derive(Clone, Debug, Default)]
struct EditorState {
    /// The slot shown (0-based).
    slot: usize,
    /// The chosen template (index into [`TEMPLATES`]).
    template: usize,
    /// Per slot: the text being edited and the config entry it started from.
    drafts: [Option<Draft>; MAX_SCRIPTS],
    /// The last source checked, its verdict and whether it runs on the fast path (checked
    /// again only when it changes).
    checked: Option<Checked>,
    /// A script Run could not put into the config, and why (shown while it is unchanged).
    refused: Option<(ScriptSpec, String)>,
}

/// A source, its check and its fast-path verdict ([`script::fast_path_verdict`]).
type Checked = (String, Result<(), ScriptError>, Result<(), &'static str>);

/// One slot's edit in progress.
#[derive(Clone, Debug)]
struct Draft {
    /// What is being edited (name, source, observer switch).
    spec: ScriptSpec,
    /// The config's entry when the draft was taken (`None`: the slot was empty).
    base: Option<ScriptSpec>,
}

/// The editor panel over `cfg`, with the verdict of `view` (the run on screen). Returns
/// whether it changed the config (the caller re-runs).
pub fn editor_ui(ui: &mut Ui, cfg: &mut Config, view: Option<&RunView>, busy: bool) -> bool {
    let id = egui::Id::unique("script_editor");
    let mut st: EditorState = ui.data_mut(|d| d.get_temp(id)).unwrap_or_default();
    let changed = editor_body(ui, &mut st, cfg, view, busy);
    ui.data_mut(|d| d.insert_temp(id, st));
    changed
}

impl crate::app::AuvLabApp {
    /// The script editor tab: [`editor_ui`] over the app's config; an edit re-runs.
    pub(in crate::app) fn script_editor_ui(&mut self, ui: &mut Ui) {
        let view = self.runner.view.clone();
        let busy = self.runner.busy();
        if editor_ui(ui, &mut self.state.config, view.as_deref(), busy) {
            self.config_edited();
        }
    }
}

fn editor_body(
    ui: &mut Ui,
    st: &mut EditorState,
    cfg: &mut Config,
    view: Option<&RunView>,
    busy: bool,
) -> bool {
    slot_picker_ui(ui, st, cfg);
    let slot = st.slot;
    let entry = cfg.controllers.scripts.get(slot).cloned();
    let draft = st.drafts[slot].get_or_insert_with(|| fresh_draft(entry.as_ref()));
    if draft.base != entry {
        // The config was replaced (preset, import, link, lesson): show what it holds now.
        *draft = fresh_draft(entry.as_ref());
    }
    let mut spec = draft.spec.clone();
    let (mut run, mut changed) = header_ui(ui, cfg, slot, &mut spec);
    if cfg.controllers.scripts.get(slot) != entry.as_ref() {
        // Removed: the next frame shows what is left.
        st.drafts = Default::default();
        return true;
    }
    template_ui(ui, st, &mut spec);
    let verdict = check_cached(st, &spec.source);
    let shown = ShownRun {
        view,
        busy,
        edited: entry.as_ref() != Some(&spec),
    };
    match st.refused.as_ref().filter(|(s, _)| *s == spec) {
        Some((_, why)) => {
            let text = format!("Not run – {why}");
            ui.label(style::error_text(ui, text));
        }
        None => verdict_ui(ui, cfg, slot, &verdict, &shown),
    }
    let marked = marked_line(&verdict, &spec, entry.as_ref(), view, slot);
    run |= code_ui(ui, &mut spec.source, marked);
    engine_note_ui(ui, st);
    help_ui(ui);
    if run && check_cached(st, &spec.source).is_ok() {
        // Checked as a whole before it replaces the config (a name taken by another
        // controller, say): a refused script leaves the config, and the results, as they are.
        let mut candidate = cfg.clone();
        commit(&mut candidate, slot, &spec);
        match crate::core::valid::ValidConfig::new(candidate.clone()) {
            Ok(_) => {
                *cfg = candidate;
                st.refused = None;
                changed = true;
            }
            Err(e) => st.refused = Some((spec.clone(), e.to_string())),
        }
    }
    st.drafts[slot] = Some(Draft {
        base: cfg.controllers.scripts.get(slot).cloned(),
        spec,
    });
    changed
}

/// The name, the observer switch, Run, the on/off switch and Remove. Returns (Run pressed,
/// config changed).
fn header_ui(ui: &mut Ui, cfg: &mut Config, slot: usize, spec: &mut ScriptSpec) -> (bool, bool) {
    let (mut run, mut changed) = (false, false);
    ui.horizontal_wrapped(|ui| {
        ui.label("Name");
        ui.add(
            egui::TextEdit::singleline(&mut spec.name)
                .hint_text(script::DEFAULT_NAMES[slot])
                .desired_width(140.0),
        );
        ui.checkbox(&mut spec.uses_observer, "uses the observer")
            .on_hover_text(
                "Feed the law the fuzzy observer's estimate instead of the delayed \
                 measurement, as FMFAPC is.",
            );
        run = ui
            .button(RichText::new("▶ Run").strong())
            .on_hover_text("Put this script into the config and fly it (Ctrl+Enter in the code).")
            .clicked();
        changed |= switch_ui(ui, cfg, slot);
        if slot < cfg.controllers.scripts.len()
            && ui
                .button("Remove")
                .on_hover_text("Delete this script from the config.")
                .clicked()
        {
            remove_slot(cfg, slot);
            changed = true;
        }
    });
    (run, changed)
}

/// The run on screen and whether it can be this draft's.
struct ShownRun<'a> {
    view: Option<&'a RunView>,
    busy: bool,
    /// The draft differs from the config (Run not pressed since).
    edited: bool,
}

/// A draft of `entry` (or a new script from the empty template).
fn fresh_draft(entry: Option<&ScriptSpec>) -> Draft {
    let spec = entry.cloned().unwrap_or_else(|| ScriptSpec {
        name: String::new(),
        source: script::template("empty.rhai").unwrap_or_default().into(),
        uses_observer: false,
    });
    Draft {
        spec,
        base: entry.cloned(),
    }
}

/// Tabs for the slots that hold a script, and one to start the next.
fn slot_picker_ui(ui: &mut Ui, st: &mut EditorState, cfg: &Config) {
    let used = cfg.controllers.scripts.len().min(MAX_SCRIPTS);
    st.slot = st.slot.min(used.min(MAX_SCRIPTS - 1));
    ui.horizontal(|ui| {
        for (slot, kind) in KINDS.iter().enumerate().take(used) {
            let (rect, _) = ui.allocate_exact_size(egui::vec2(10.0, 10.0), egui::Sense::hover());
            ui.painter()
                .rect_filled(rect, 2.0, style::controller_colour(*kind));
            ui.selectable_value(&mut st.slot, slot, cfg.controllers.name_of(*kind));
        }
        if used < MAX_SCRIPTS {
            ui.selectable_value(&mut st.slot, used, "+ New script")
                .on_hover_text(format!("Up to {MAX_SCRIPTS} script controllers."));
        }
    });
}

/// The slot's on/off switch (only once the slot holds a script); true on change.
fn switch_ui(ui: &mut Ui, cfg: &mut Config, slot: usize) -> bool {
    if slot >= cfg.controllers.scripts.len() {
        return false;
    }
    let kind = KINDS[slot];
    let mut on = cfg.controllers.enabled.includes(kind);
    let changed = ui
        .checkbox(&mut on, "fly it")
        .on_hover_text("Switch this controller on or off (controllers.enabled).")
        .changed();
    cfg.controllers.enabled.set(kind, on);
    changed
}

/// Puts `spec` into slot `slot` of the config (appending a new one) and switches it on.
fn commit(cfg: &mut Config, slot: usize, spec: &ScriptSpec) {
    let scripts = &mut cfg.controllers.scripts;
    if slot < scripts.len() {
        scripts[slot] = spec.clone();
    } else {
        scripts.push(spec.clone());
    }
    cfg.controllers
        .enabled
        .set(KINDS[slot.min(MAX_SCRIPTS - 1)], true);
}

/// Deletes slot `slot`; the scripts after it move up a slot with their switches.
fn remove_slot(cfg: &mut Config, slot: usize) {
    let c = &mut cfg.controllers;
    if slot >= c.scripts.len() {
        return;
    }
    c.scripts.remove(slot);
    for i in slot..MAX_SCRIPTS {
        let next_on = i + 1 < MAX_SCRIPTS && c.enabled.includes(KINDS[i + 1]);
        c.enabled.set(KINDS[i], next_on && i < c.scripts.len());
    }
}

/// The template picker: a template replaces the draft's text (the config keeps the last run
/// script until Run).
fn template_ui(ui: &mut Ui, st: &mut EditorState, spec: &mut ScriptSpec) {
    ui.horizontal(|ui| {
        st.template = st.template.min(TEMPLATES.len() - 1);
        egui::ComboBox::from_label("template")
            .selected_text(TEMPLATES[st.template].0)
            .show_ui(ui, |ui| {
                for (i, (name, _)) in TEMPLATES.iter().enumerate() {
                    ui.selectable_value(&mut st.template, i, *name);
                }
            });
        if ui
            .button("Load")
            .on_hover_text("Replace the text with this template (assets/controllers/).")
            .clicked()
        {
            let (file, source) = TEMPLATES[st.template];
            spec.source = source.to_string();
            if spec.name.trim().is_empty() {
                spec.name = template_name(file);
            }
        }
    });
}

/// The name a template's script gets: `mfac.rhai` → "MFAC script".
fn template_name(file: &str) -> String {
    let stem = file.trim_end_matches(".rhai");
    match stem {
        "mfac" => "MFAC script".into(),
        "mfac_partial" => "My MFAC".into(),
        "pi" => "PI script".into(),
        _ => "My law".into(),
    }
}

/// The check of `source`, cached while it stays the same.
fn check_cached(st: &mut EditorState, source: &str) -> Result<(), ScriptError> {
    match &st.checked {
        Some((s, v, _)) if s == source => v.clone(),
        _ => {
            let v = script::check_source(source);
            let fast = v
                .as_ref()
                .map_or(Ok(()), |_| script::fast_path_verdict(source));
            st.checked = Some((source.to_string(), v.clone(), fast));
            v
        }
    }
}

/// Under the code: which engine runs the script (checked with it), so that a user whose law
/// runs slowly sees why.
fn engine_note_ui(ui: &mut Ui, st: &EditorState) {
    let Some((_, Ok(()), fast)) = &st.checked else {
        return;
    };
    let text = match fast {
        Ok(()) => "Runs on the fast path: about a quarter of the work of Rhai's interpreter.".to_string(),
        Err(what) => format!(
            "Runs in Rhai's interpreter, about 4× the fast path's work: the fast path does not take {what}."
        ),
    };
    ui.label(RichText::new(text).weak().small());
}

/// The line to mark (1-based): a parse error's, else the line of the run's runtime error if the run
/// shown is of this very script.
fn marked_line(
    verdict: &Result<(), ScriptError>,
    spec: &ScriptSpec,
    entry: Option<&ScriptSpec>,
    view: Option<&RunView>,
    slot: usize,
) -> Option<usize> {
    if let Err(e) = verdict {
        return e.line;
    }
    let view = view?;
    let ran = view.result.config.controllers.scripts.get(slot)?;
    if entry != Some(ran) || ran.source != spec.source {
        return None;
    }
    let lane = view.result.lane(KINDS[slot])?;
    let text = lane.diverged.as_ref()?.to_string();
    let (_, line, _) = script::failure_location(&text)?;
    line
}

/// Size of the code's monospace font, in points.
const CODE_SIZE: f32 = 13.0;

/// The code editor with its line numbers, `marked` (1-based) in red. Returns whether
/// Ctrl+Enter (Cmd+Enter) was pressed in it.
fn code_ui(ui: &mut Ui, source: &mut String, marked: Option<usize>) -> bool {
    let font = FontId::monospace(CODE_SIZE);
    let dark = ui.visuals().dark_mode;
    let plain = ui.visuals().text_color();
    let id = egui::Id::unique("script_code");
    let run = ui.memory(|m| m.has_focus(id))
        && ui.input_mut(|i| i.consume_key(egui::Modifiers::COMMAND, egui::Key::Enter));
    let lines = source.split('\n').count();
    let label = ui.label(RichText::new("Rhai source").small().weak()).id;
    let height = (ui.available_height() - 40.0).max(120.0);
    egui::ScrollArea::both()
        .id_salt("script_code_scroll")
        .max_height(height)
        .auto_shrink([false, true])
        .show(ui, |ui| {
            ui.horizontal_top(|ui| {
                ui.spacing_mut().item_spacing.x = 0.0;
                gutter_ui(ui, lines, marked, &font);
                let mut layouter = |ui: &Ui, buf: &dyn egui::TextBuffer, _wrap: f32| {
                    let mut job = highlight(buf.as_str(), marked, &font, dark, plain);
                    // Code does not wrap: one row per line, beside its number.
                    job.wrap.max_width = f32::INFINITY;
                    ui.fonts_mut(|f| f.layout_job(job))
                };
                ui.add(
                    egui::TextEdit::multiline(source)
                        .id(id)
                        .code_editor()
                        .font(font.clone())
                        .margin(egui::Margin::symmetric(4, GUTTER_TOP as i8))
                        .desired_rows(20)
                        .desired_width(ui.available_width().max(300.0))
                        .lock_focus(true)
                        .layouter(&mut layouter),
                )
                .labelled_by(label);
            });
        });
    run
}

/// The code's top margin inside its frame, which the gutter repeats so the rows line up.
const GUTTER_TOP: f32 = 2.0;

/// Line numbers 1..=`lines`, right-aligned, `marked` in red with a pointer.
fn gutter_ui(ui: &mut Ui, lines: usize, marked: Option<usize>, font: &FontId) {
    let width = lines.max(1).to_string().len().max(2);
    let weak = ui.visuals().weak_text_color();
    let red = ui.visuals().error_fg_color;
    let mut job = LayoutJob::default();
    for n in 1..=lines.max(1) {
        let (text, colour) = if marked == Some(n) {
            (format!("▶{n:>width$} "), red)
        } else {
            (format!(" {n:>width$} "), weak)
        };
        let sep = if n < lines { "\n" } else { "" };
        job.append(
            &format!("{text}{sep}"),
            0.0,
            TextFormat::simple(font.clone(), colour),
        );
    }
    ui.vertical(|ui| {
        ui.add_space(GUTTER_TOP + 1.0);
        ui.add(egui::Label::new(job).selectable(false).extend());
    });
}

/// What a piece of Rhai source is, for its colour.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Token {
    Plain,
    Keyword,
    /// One of the variables every law sees (`x`, `refs`, `state`, …).
    Given,
    Number,
    Text,
    Comment,
}

const KEYWORDS: [&str; 16] = [
    "let", "const", "fn", "if", "else", "for", "in", "while", "loop", "break", "continue",
    "return", "true", "false", "this", "throw",
];
const GIVEN: [&str; 11] = [
    "k",
    "t",
    "ts",
    "x",
    "refs",
    "u_prev",
    "u_limit",
    "nu_scale",
    "tau_scale",
    "p",
    "state",
];

/// Colours of the tokens: a few hues that read on the dark and the light theme.
fn colour(token: Token, dark: bool, plain: Color32) -> Color32 {
    let rgb = |d: [u8; 3], l: [u8; 3]| {
        let c = if dark { d } else { l };
        Color32::from_rgb(c[0], c[1], c[2])
    };
    match token {
        Token::Plain => plain,
        Token::Keyword => rgb([206, 145, 220], [150, 30, 170]),
        Token::Given => rgb([110, 175, 235], [20, 80, 170]),
        Token::Number => rgb([170, 215, 150], [20, 120, 60]),
        Token::Text => rgb([230, 170, 120], [170, 60, 20]),
        Token::Comment => rgb([130, 140, 130], [110, 120, 110]),
    }
}

/// The source as a coloured layout, line `marked` (1-based) on a red background.
fn highlight(
    text: &str,
    marked: Option<usize>,
    font: &FontId,
    dark: bool,
    plain: Color32,
) -> LayoutJob {
    let mark = if dark {
        Color32::from_rgb(100, 30, 30)
    } else {
        Color32::from_rgb(255, 205, 205)
    };
    let mut job = LayoutJob::default();
    for (i, line) in text.split_inclusive('\n').enumerate() {
        let background = if marked == Some(i + 1) {
            mark
        } else {
            Color32::TRANSPARENT
        };
        for (token, piece) in tokens(line) {
            let format = TextFormat {
                font_id: font.clone(),
                color: colour(token, dark, plain),
                background,
                ..Default::default()
            };
            job.append(piece, 0.0, format);
        }
    }
    job
}

/// One line of Rhai cut into coloured pieces (a light tokeniser: `//` comments, strings,
/// numbers, words; a block comment is drawn plain).
fn tokens(line: &str) -> Vec<(Token, &str)> {
    let mut out = Vec::new();
    let mut rest = line;
    while let Some(first) = rest.chars().next() {
        let word = |c: char| c.is_alphanumeric() || c == '_';
        let end_of = |pred: &dyn Fn(char) -> bool| {
            rest.char_indices()
                .find(|&(i, c)| i > 0 && !pred(c))
                .map_or(rest.len(), |(i, _)| i)
        };
        let (token, len) = if rest.starts_with("//") {
            (Token::Comment, rest.trim_end_matches('\n').len().max(2))
        } else if first == '"' {
            let close = rest[1..].find('"').map_or(rest.len(), |i| i + 2);
            (Token::Text, close)
        } else if first.is_ascii_digit() {
            (
                Token::Number,
                end_of(&|c| c.is_ascii_alphanumeric() || c == '.' || c == '_'),
            )
        } else if word(first) {
            let len = end_of(&word);
            let w = &rest[..len];
            let token = if KEYWORDS.contains(&w) {
                Token::Keyword
            } else if GIVEN.contains(&w) {
                Token::Given
            } else {
                Token::Plain
            };
            (token, len)
        } else {
            (Token::Plain, end_of(&|c| !word(c) && c != '"' && c != '/'))
        };
        out.push((token, &rest[..len]));
        rest = &rest[len..];
    }
    out
}

/// The verdict on slot `slot`: a parse error, an edit not yet run, or what the run shown
/// says of it (a runtime error at sample k, or its metrics beside the built-in MFAC's).
fn verdict_ui(
    ui: &mut Ui,
    cfg: &Config,
    slot: usize,
    verdict: &Result<(), ScriptError>,
    shown: &ShownRun,
) {
    let kind = KINDS[slot];
    let weak = |ui: &mut Ui, t: &str| {
        ui.label(RichText::new(t).weak());
    };
    if let Err(e) = verdict {
        let text = format!("Does not parse – {e}. Not run: the other controllers' results stay.");
        ui.label(style::error_text(ui, text));
        return;
    }
    if shown.edited {
        return weak(ui, "Edited: press ▶ Run (or Ctrl+Enter) to fly it.");
    }
    if !cfg.controllers.enabled.includes(kind) {
        return weak(ui, "Switched off: tick “fly it” to run it.");
    }
    let Some(view) = shown
        .view
        .filter(|v| !shown.busy && v.result.config == *cfg)
    else {
        return weak(
            ui,
            "Running… (or the config cannot run: see the left panel).",
        );
    };
    let Some(lane) = view.result.lane(kind) else {
        return;
    };
    if let Some(d) = &lane.diverged {
        let text = d.to_string();
        match script::failure_location(&text) {
            Some((k, line, _)) => {
                let at = line.map(|l| format!(", line {l}")).unwrap_or_default();
                let msg = format!("Failed at sample {k}{at} – {text}");
                ui.label(style::error_text(ui, msg));
            }
            None => {
                let msg = format!("The law ran, but its vehicle left the path: {text}");
                ui.label(style::warn_text(ui, msg));
            }
        }
    }
    comparison_ui(ui, cfg, view, kind);
}

/// This law's main metrics beside the built-in MFAC's (when it flies), eq 35.
fn comparison_ui(ui: &mut Ui, cfg: &Config, view: &RunView, kind: ControllerKind) {
    let rows: Vec<_> = [kind, ControllerKind::Mfac]
        .into_iter()
        .filter_map(|k| view.result.lane(k).map(|l| (k, l)))
        .collect();
    egui::Grid::new("script_verdict")
        .num_columns(5)
        .spacing([12.0, 2.0])
        .show(ui, |ui| {
            for h in ["", "MAD_x (m)", "MAD_y (m)", "MAD_yaw (°)", "effort"] {
                ui.label(RichText::new(h).small());
            }
            ui.end_row();
            for (k, lane) in rows {
                let name = cfg.controllers.name_of(k).to_string();
                ui.label(RichText::new(name).color(style::controller_colour(k)));
                let m = &lane.metrics;
                for v in [m.x.mad, m.y.mad, m.yaw.mad, m.control_effort] {
                    ui.monospace(format!("{v:.4}"));
                }
                ui.end_row();
            }
        });
}

/// What a law can see and do ([`script::INTERFACE_HELP`], which the README quotes).
fn help_ui(ui: &mut Ui) {
    egui::CollapsingHeader::new("What a law can see and do")
        .id_salt("script_help")
        .show(ui, |ui| {
            ui.label(RichText::new(script::INTERFACE_HELP).monospace().small());
        });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tokeniser_keeps_every_character_and_colours_the_words() {
        let line = "let u = clamp(x[0], -1.5e0, 1.0); // \"the\" law\n";
        let t = tokens(line);
        assert_eq!(t.iter().map(|(_, s)| *s).collect::<String>(), line);
        assert!(t.contains(&(Token::Keyword, "let")));
        assert!(t.contains(&(Token::Given, "x")));
        assert!(t.contains(&(Token::Number, "1.5e0")));
        assert_eq!(t.last().map(|p| p.0), Some(Token::Plain), "the newline");
        assert!(t
            .iter()
            .any(|(k, s)| *k == Token::Comment && s.starts_with("// ")));
        let s = tokens("p.estimator_disturbance == \"trend\"");
        assert!(s.contains(&(Token::Text, "\"trend\"")));
    }

    #[test]
    fn removing_a_script_moves_the_later_ones_up_with_their_switches() {
        let mut cfg = Config::default();
        for name in ["a", "b", "c"] {
            let spec = ScriptSpec {
                name: name.into(),
                source: "[0.0, 0.0, 0.0]".into(),
                uses_observer: false,
            };
            let slot = cfg.controllers.scripts.len();
            commit(&mut cfg, slot, &spec);
        }
        cfg.controllers.enabled.set(ControllerKind::Script2, false);
        remove_slot(&mut cfg, 0);
        let names: Vec<_> = cfg
            .controllers
            .scripts
            .iter()
            .map(|s| s.name.as_str())
            .collect();
        assert_eq!(names, ["b", "c"]);
        let e = &cfg.controllers.enabled;
        assert!(!e.includes(ControllerKind::Script1));
        assert!(e.includes(ControllerKind::Script2));
        assert!(!e.includes(ControllerKind::Script3));
    }
}
