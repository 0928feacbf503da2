//! What the dashboard keeps between sessions and shares in links: the active config, the
//! scenario choice (and the user's own scenario, so picking a preset never loses it), and view
//! preferences. A link's config is validated when read; a stored one before it runs (an
//! invalid stored config is kept, for the user to fix).

use base64::Engine as _;
use serde::{Deserialize, Serialize};

use crate::core::config::{Config, MAX_CONFIG_BYTES};
use crate::core::trajectory::Preset;

/// Storage key of the persisted state.
pub const STORAGE_KEY: &str = "auvlab_state_v1";
/// Prefix of the URL fragment that carries a config.
pub const HASH_PREFIX: &str = "#cfg=";
/// Longest URL fragment accepted, in bytes (bounds the work a crafted link can cause).
pub const MAX_HASH_BYTES: usize = 64 * 1024;

/// Which scenario is active.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Scenario {
    /// Scenario 1 of the paper, unchanged.
    #[default]
    Comb,
    /// Scenario 2 of the paper, unchanged.
    Hexagon,
    /// The user's own scenario (an edited preset or an imported config).
    Custom,
}

impl Scenario {
    /// Label in the scenario selector.
    pub fn label(self) -> &'static str {
        match self {
            Scenario::Comb => "Scenario 1 – comb",
            Scenario::Hexagon => "Scenario 2 – hexagon",
            Scenario::Custom => "Custom",
        }
    }

    /// The paper preset behind this choice, if any.
    pub fn preset(self) -> Option<Preset> {
        match self {
            Scenario::Comb => Some(Preset::Comb),
            Scenario::Hexagon => Some(Preset::Hexagon),
            Scenario::Custom => None,
        }
    }
}

/// Playback speed of the live view.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Speed {
    /// Real time.
    X1,
    /// 10× real time.
    X10,
    /// 30× real time.
    X30,
    /// 100× real time.
    X100,
    /// Show the whole run at once.
    Instant,
}

impl Speed {
    /// All speeds, slowest first.
    pub const ALL: [Speed; 5] = [
        Speed::X1,
        Speed::X10,
        Speed::X30,
        Speed::X100,
        Speed::Instant,
    ];

    /// Simulated seconds per real second (infinite for instant).
    pub fn factor(self) -> f64 {
        match self {
            Speed::X1 => 1.0,
            Speed::X10 => 10.0,
            Speed::X30 => 30.0,
            Speed::X100 => 100.0,
            Speed::Instant => f64::INFINITY,
        }
    }

    /// Label in the speed selector.
    pub fn label(self) -> &'static str {
        match self {
            Speed::X1 => "1×",
            Speed::X10 => "10×",
            Speed::X30 => "30×",
            Speed::X100 => "100×",
            Speed::Instant => "instant",
        }
    }
}

/// The persisted part of the app (JSON in eframe's storage).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Persisted {
    /// Active scenario.
    pub scenario: Scenario,
    /// The config being simulated.
    pub config: Config,
    /// The user's own scenario, kept while a preset is shown.
    pub custom: Option<Config>,
    /// Playback speed.
    pub speed: Speed,
    /// Show the vehicles' poses on the path plot.
    pub show_vehicles: bool,
    /// Pinned runs' configs (at most [`MAX_PINS`]), drawn faded behind the live run and
    /// compared in the metrics table; re-simulated when restored (runs are deterministic).
    pub pins: Vec<Config>,
    /// The pins the first lesson opened set aside (shown again when the lessons close; kept
    /// here so that a reload with a lesson open does not lose them).
    pub pins_aside: Vec<Config>,
    /// The metrics table's columns the user switched off (keys of
    /// [`crate::lessons::METRIC_COLUMNS`]); the column picker edits it.
    pub hidden_columns: Vec<String>,
}

/// The columns hidden until the user picks: RMSE and the maximum error, which say what MAD
/// says with more weight on the worst samples (the table then fits a 1366 px screen).
pub const DEFAULT_HIDDEN_COLUMNS: [&str; 2] = ["rmse", "max_abs"];

/// Most runs that can be pinned at once.
pub const MAX_PINS: usize = 4;

impl Default for Persisted {
    fn default() -> Self {
        Self {
            scenario: Scenario::Comb,
            // The PJM tab shows the plant's true Jacobian beside the estimate from the start:
            // an estimate far from the truth should be seen, not looked for.
            config: Config {
                recording: crate::core::config::RecordingConfig { true_pjm: true },
                ..Config::preset(Preset::Comb)
            },
            custom: None,
            speed: Speed::X30,
            show_vehicles: true,
            pins: Vec::new(),
            pins_aside: Vec::new(),
            hidden_columns: DEFAULT_HIDDEN_COLUMNS.map(String::from).to_vec(),
        }
    }
}

impl Persisted {
    /// Parses stored state; `Err` explains why it was refused (too large or unreadable).
    ///
    /// Configs that fail validation are kept: they are the user's work (say, a trajectory
    /// left half-edited at quit), so the app shows them in the editor with the validation
    /// error instead of dropping them.
    pub fn restore(text: &str) -> Result<Self, RestoreError> {
        if text.len() > 4 * MAX_CONFIG_BYTES {
            return Err(RestoreError::TooLarge);
        }
        serde_json::from_str(text).map_err(RestoreError::Unreadable)
    }

    /// JSON for storage.
    pub fn to_storage(&self) -> Result<String, serde_json::Error> {
        serde_json::to_string(self)
    }

    /// Shows a config that came with the page's link (see [`LinkOutcome`]). A link that
    /// holds what is already shown or a paper preset changes no user data, so reloading a
    /// page (whose link the app rewrites after every run) never touches the custom scenario.
    pub fn adopt_link(&mut self, cfg: Config) -> LinkOutcome {
        if same_scenario(&cfg, &self.config) {
            return LinkOutcome::Unchanged;
        }
        if let Some(p) = preset_of(&cfg) {
            let s = Scenario::of_preset(p);
            self.scenario = s;
            self.config = cfg;
            return LinkOutcome::Preset(s);
        }
        let replaced = self
            .custom
            .as_ref()
            .is_some_and(|c| !same_scenario(c, &cfg));
        self.custom = Some(cfg.clone());
        self.config = cfg;
        self.scenario = Scenario::Custom;
        LinkOutcome::Custom { replaced }
    }
}

/// What [`Persisted::adopt_link`] did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LinkOutcome {
    /// The link holds the config already shown; nothing changed.
    Unchanged,
    /// The link holds this paper preset, which is now shown; the custom scenario is kept.
    Preset(Scenario),
    /// The link's config is now the custom scenario; `replaced` when a different custom
    /// scenario was there before.
    Custom {
        /// A different custom scenario was replaced.
        replaced: bool,
    },
}

impl Scenario {
    /// The choice that shows preset `p`.
    pub fn of_preset(p: Preset) -> Self {
        match p {
            Preset::Comb => Scenario::Comb,
            Preset::Hexagon => Scenario::Hexagon,
        }
    }
}

/// Whether `a` and `b` describe the same scenario: equal but for the label and the
/// recording options (`recording.true_pjm` only adds a trace to the plots).
pub fn same_scenario(a: &Config, b: &Config) -> bool {
    a.same_physics(b)
}

/// The paper preset that `cfg` is (by [`same_scenario`]), if any.
pub fn preset_of(cfg: &Config) -> Option<Preset> {
    [Preset::Comb, Preset::Hexagon]
        .into_iter()
        .find(|p| same_scenario(cfg, &Config::preset(*p)))
}

/// The URL fragment (`#cfg=…`) that carries `cfg`: compact JSON, base64url without padding.
pub fn config_to_hash(cfg: &Config) -> String {
    // A config is plain numbers, strings and enums (no map with non-string keys), which
    // serde_json always writes: the default is never taken.
    let json = serde_json::to_string(cfg).unwrap_or_default();
    format!(
        "{HASH_PREFIX}{}",
        base64::engine::general_purpose::URL_SAFE_NO_PAD.encode(json)
    )
}

/// The parts of a link's fragment: `#cfg=…` or `#lesson=N` first, then `&pins=…` and
/// `&present` in any order.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct LinkParts {
    /// `#cfg=…`, `#lesson=N` or empty.
    pub main: String,
    /// The base64 payload of `pins=…`, if present.
    pub pins: Option<String>,
    /// Whether `present` is there.
    pub present: bool,
}

/// Splits a fragment into its [`LinkParts`].
pub fn split_hash(hash: &str) -> LinkParts {
    let mut parts = LinkParts::default();
    for (i, part) in hash.trim_start_matches('#').split('&').enumerate() {
        if part == "present" {
            parts.present = true;
        } else if let Some(p) = part.strip_prefix("pins=") {
            parts.pins = Some(p.to_string());
        } else if i == 0 && !part.is_empty() {
            parts.main = format!("#{part}");
        }
    }
    parts
}

/// The `&pins=…` part that carries `pins` (empty without pins).
pub fn pins_to_hash(pins: &[Config]) -> String {
    if pins.is_empty() {
        return String::new();
    }
    // Configs always serialise (see `config_to_hash`): the default is never taken.
    let json = serde_json::to_string(pins).unwrap_or_default();
    format!(
        "&pins={}",
        base64::engine::general_purpose::URL_SAFE_NO_PAD.encode(json)
    )
}

/// The pinned configs of a `pins=` payload (each validated), at most [`MAX_PINS`].
pub fn pins_from_hash(payload: &str) -> Result<Vec<Config>, LinkError> {
    if payload.len() > MAX_HASH_BYTES {
        return Err(LinkError::PinsTooLarge);
    }
    let bytes = base64::engine::general_purpose::URL_SAFE_NO_PAD
        .decode(payload.trim_end_matches('='))
        .map_err(LinkError::PinsNotBase64)?;
    let values: Vec<serde_json::Value> =
        serde_json::from_slice(&bytes).map_err(LinkError::PinsDamaged)?;
    if values.len() > MAX_PINS {
        return Err(LinkError::TooManyPins(values.len()));
    }
    values
        .iter()
        .enumerate()
        .map(|(i, v)| {
            Config::from_json(&v.to_string())
                .map_err(|e| LinkError::PinRefused(i + 1, e.to_string()))
        })
        .collect()
}

/// What differs between a pinned config and the live one, in a few words, pinned value
/// first: `d 0.6 → 1.2 s, λ 0.56 → 1` (numbers by their symbol and unit in the parameter
/// table, [`crate::core::params`]; a controller switched on or off by its name; the label
/// and the recording options do not count; a changed trajectory is "trajectory").
pub fn pin_label(pin: &Config, live: &Config) -> String {
    let (a, b) = (config_leaves(pin), config_leaves(live));
    let mut paths: Vec<&String> = a.keys().chain(b.keys()).collect();
    paths.sort();
    paths.dedup();
    let diffs: Vec<String> = paths
        .into_iter()
        .filter(|p| a.get(*p) != b.get(*p))
        .map(|path| difference_label(path, a.get(path), b.get(path)))
        .collect();
    match diffs.len() {
        0 => "same as the live run".into(),
        1..=3 => diffs.join(", "),
        n => format!("{}, and {} more", diffs[..2].join(", "), n - 2),
    }
}

/// Every leaf of `cfg` by its path as the parameter table writes it
/// (`controllers.phi_init[1][1]`), the trajectory as one leaf; without the label and the
/// recording options.
fn config_leaves(cfg: &Config) -> std::collections::BTreeMap<String, serde_json::Value> {
    fn walk(
        v: &serde_json::Value,
        at: &str,
        out: &mut std::collections::BTreeMap<String, serde_json::Value>,
    ) {
        match v {
            serde_json::Value::Object(m) => {
                for (k, x) in m {
                    let path = if at.is_empty() {
                        k.clone()
                    } else {
                        format!("{at}.{k}")
                    };
                    match path.as_str() {
                        "name" | "recording" => {}
                        "trajectory" => {
                            out.insert(path, x.clone());
                        }
                        _ => walk(x, &path, out),
                    }
                }
            }
            serde_json::Value::Array(items) => {
                for (i, x) in items.iter().enumerate() {
                    walk(x, &format!("{at}[{i}]"), out);
                }
            }
            other => {
                out.insert(at.to_string(), other.clone());
            }
        }
    }
    let mut out = std::collections::BTreeMap::new();
    // Configs always serialise (see `config_to_hash`): the default is never taken.
    walk(&serde_json::to_value(cfg).unwrap_or_default(), "", &mut out);
    out
}

/// One difference: `λ 0.56 → 1`, `d 0.6 → 1.2 s`, `FMFAPC on → off`, `law "a" → "b"`.
fn difference_label(
    path: &str,
    pinned: Option<&serde_json::Value>,
    live: Option<&serde_json::Value>,
) -> String {
    use serde_json::Value;
    if path == "trajectory" {
        return "trajectory".into();
    }
    let text = |v: Option<&Value>| match v {
        None | Some(Value::Null) => "–".to_string(),
        Some(Value::Number(n)) => {
            let x = n.as_f64().unwrap_or(f64::NAN);
            // Four significant digits at most: a label, not a record.
            let t = format!("{:.4}", x);
            let t = t.trim_end_matches('0').trim_end_matches('.');
            if t == "-0" {
                "0".into()
            } else {
                t.to_string()
            }
        }
        Some(Value::String(s)) => s.clone(),
        Some(other) => other.to_string(),
    };
    if let Some(key) = path.strip_prefix("controllers.enabled.") {
        let name = crate::core::config::ControllerKind::from_key(key).map_or(key, |k| k.name());
        let on = |v: Option<&Value>| {
            if v == Some(&Value::Bool(true)) {
                "on"
            } else {
                "off"
            }
        };
        return format!("{name} {} → {}", on(pinned), on(live));
    }
    match crate::core::params::find_number(path) {
        Some(spec) => {
            let unit = if spec.unit.is_empty() {
                String::new()
            } else {
                format!(" {}", spec.unit)
            };
            format!("{} {} → {}{unit}", spec.symbol, text(pinned), text(live))
        }
        None => {
            // Not a number of the table (a switch or a mode): its last name part.
            let name = path.rsplit('.').next().unwrap_or(path);
            format!("{name} {} → {}", text(pinned), text(live))
        }
    }
}

/// Reads a config from a URL fragment. `Ok(None)` when the fragment carries no config;
/// `Err` with a message for a broken, oversized or invalid one.
pub fn config_from_hash(hash: &str) -> Result<Option<Config>, LinkError> {
    let Some(payload) = hash.strip_prefix(HASH_PREFIX) else {
        return Ok(None);
    };
    // Further parts (`&pins=…`, `&present`) are not the config's.
    let payload = payload.split('&').next().unwrap_or(payload);
    if hash.len() > MAX_HASH_BYTES {
        return Err(LinkError::ConfigTooLarge(hash.len()));
    }
    let bytes = base64::engine::general_purpose::URL_SAFE_NO_PAD
        .decode(payload.trim_end_matches('='))
        .map_err(LinkError::ConfigNotBase64)?;
    let text = String::from_utf8(bytes).map_err(|_| LinkError::NotUtf8)?;
    Config::from_json(&text)
        .map(Some)
        .map_err(|e| LinkError::ConfigRefused(e.to_string()))
}

/// Why stored state was refused.
#[derive(Debug, thiserror::Error)]
pub enum RestoreError {
    /// Over four times the largest config.
    #[error("the saved state is too large")]
    TooLarge,
    /// Not JSON of the state.
    #[error("the saved state could not be read ({0})")]
    Unreadable(serde_json::Error),
}

/// Why a link's config or pins were refused.
#[derive(Debug, thiserror::Error)]
pub enum LinkError {
    /// The pins' payload is over [`MAX_HASH_BYTES`].
    #[error("the link's pins are over {MAX_HASH_BYTES} bytes")]
    PinsTooLarge,
    /// The pins' payload is not base64.
    #[error("the link's pins are damaged (not base64: {0})")]
    PinsNotBase64(base64::DecodeError),
    /// The pins' payload is not a JSON list.
    #[error("the link's pins are damaged: {0}")]
    PinsDamaged(serde_json::Error),
    /// Over [`MAX_PINS`] pins.
    #[error("the link has {0} pins; at most {MAX_PINS}")]
    TooManyPins(usize),
    /// Pin number `.0` (from 1) is not a valid config.
    #[error("the link's pin {0} was refused: {1}")]
    PinRefused(usize, String),
    /// The fragment (this many bytes) is over [`MAX_HASH_BYTES`].
    #[error("the link's config is {0} bytes; at most {MAX_HASH_BYTES} are accepted")]
    ConfigTooLarge(usize),
    /// The config's payload is not base64.
    #[error("the link is damaged (not base64: {0})")]
    ConfigNotBase64(base64::DecodeError),
    /// The config's payload is not text.
    #[error("the link is damaged (not UTF-8 text)")]
    NotUtf8,
    /// The config is not valid.
    #[error("the link's config was refused: {0}")]
    ConfigRefused(String),
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::config::ControllerKind;

    #[test]
    fn links_carry_pins_and_presentation_beside_the_config_or_lesson() {
        let mut a = Config::preset(Preset::Comb);
        a.delay.seconds = 0.6;
        let b = Config::preset(Preset::Hexagon);
        let pins = vec![a.clone(), b.clone()];
        let hash = format!("#lesson=3{}&present", pins_to_hash(&pins));
        let parts = split_hash(&hash);
        assert_eq!(parts.main, "#lesson=3");
        assert!(parts.present);
        assert_eq!(
            pins_from_hash(parts.pins.as_deref().unwrap()).unwrap(),
            pins
        );
        let with_cfg = format!("{}{}", config_to_hash(&b), pins_to_hash(&pins));
        assert_eq!(config_from_hash(&with_cfg).unwrap(), Some(b.clone()));
        assert!(pins_from_hash("!!")
            .unwrap_err()
            .to_string()
            .contains("damaged"));
        let live = Config::preset(Preset::Comb);
        assert_eq!(pin_label(&a, &live), "d 0.6 → 1.2 s");
        let mut c = live.clone();
        c.controllers.lambda = 1.5;
        c.controllers.enabled.set(ControllerKind::Fmfapc, false);
        assert_eq!(pin_label(&live, &c), "FMFAPC on → off, λ 0.56 → 1.5");
        assert_eq!(pin_label(&live, &live), "same as the live run");
        assert!(pin_label(&b, &live).contains("trajectory"));
    }

    #[test]
    fn hash_round_trip_and_rejections() {
        let mut cfg = Config::preset(Preset::Hexagon);
        cfg.controllers.lambda = 0.7;
        let hash = config_to_hash(&cfg);
        assert_eq!(config_from_hash(&hash).unwrap(), Some(cfg));
        assert_eq!(config_from_hash("#other").unwrap(), None);
        assert!(config_from_hash("#cfg=!!!")
            .unwrap_err()
            .to_string()
            .contains("damaged"));
        let bad = format!(
            "{HASH_PREFIX}{}",
            base64::engine::general_purpose::URL_SAFE_NO_PAD
                .encode(r#"{"controllers":{"zeta":9}}"#)
        );
        assert!(config_from_hash(&bad)
            .unwrap_err()
            .to_string()
            .contains("controllers.zeta"));
        let huge = format!("{HASH_PREFIX}{}", "A".repeat(MAX_HASH_BYTES));
        assert!(config_from_hash(&huge)
            .unwrap_err()
            .to_string()
            .contains("at most"));
    }

    #[test]
    fn stored_state_keeps_invalid_configs_and_refuses_unreadable_text() {
        let p = Persisted::default();
        assert_eq!(Persisted::restore(&p.to_storage().unwrap()).unwrap(), p);
        assert!(Persisted::restore("not json").is_err());
        let huge = format!("\"{}\"", "x".repeat(4 * MAX_CONFIG_BYTES));
        assert!(Persisted::restore(&huge)
            .unwrap_err()
            .to_string()
            .contains("too large"));
        // A custom scenario left with two waypoints at the same t, and an invalid active
        // config: both survive, for the editor to show with their errors.
        let mut broken = p;
        broken.config.controllers.mu = -1.0;
        let mut custom = Config::preset(Preset::Hexagon);
        custom.trajectory.waypoints[2].t = custom.trajectory.waypoints[1].t;
        assert!(custom.validate().is_err());
        broken.custom = Some(custom);
        assert_eq!(
            Persisted::restore(&broken.to_storage().unwrap()).unwrap(),
            broken
        );
    }

    #[test]
    fn a_link_to_the_shown_config_or_a_preset_keeps_the_custom_scenario() {
        let mut mine = Config::preset(Preset::Comb);
        mine.name = "Custom".into();
        mine.controllers.lambda = 2.0;
        let stored = Persisted {
            scenario: Scenario::Hexagon,
            config: Config::preset(Preset::Hexagon),
            custom: Some(mine.clone()),
            ..Persisted::default()
        };
        // Reloading the page: its link holds the shown preset.
        let mut p = stored.clone();
        assert_eq!(
            p.adopt_link(Config::preset(Preset::Hexagon)),
            LinkOutcome::Unchanged
        );
        assert_eq!(p, stored);
        // A link to the other preset shows it and keeps the custom scenario.
        let mut comb = Config::preset(Preset::Comb);
        comb.recording.true_pjm = true;
        assert_eq!(p.adopt_link(comb), LinkOutcome::Preset(Scenario::Comb));
        assert_eq!(p.custom.as_ref(), Some(&mine));
        // A link to the custom scenario itself replaces nothing.
        assert_eq!(
            p.adopt_link(mine.clone()),
            LinkOutcome::Custom { replaced: false }
        );
        assert_eq!(
            (p.scenario, p.custom.as_ref()),
            (Scenario::Custom, Some(&mine))
        );
        // Someone else's scenario replaces it, and says so.
        let mut theirs = mine.clone();
        theirs.controllers.lambda = 3.0;
        assert_eq!(
            p.adopt_link(theirs.clone()),
            LinkOutcome::Custom { replaced: true }
        );
        assert_eq!(p.custom, Some(theirs));
    }
}
