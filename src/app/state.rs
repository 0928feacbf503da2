//! What the dashboard keeps between sessions and shares in links: the active config, the
//! scenario choice (and the user's own scenario, so picking a preset never loses it), and view
//! preferences. Everything loaded from storage or a link is re-validated.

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
}

impl Default for Persisted {
    fn default() -> Self {
        Self {
            scenario: Scenario::Comb,
            config: Config::preset(Preset::Comb),
            custom: None,
            speed: Speed::X30,
            show_vehicles: true,
        }
    }
}

impl Persisted {
    /// Parses stored state and re-validates its configs; `Err` explains why it was refused.
    pub fn restore(text: &str) -> Result<Self, String> {
        if text.len() > 4 * MAX_CONFIG_BYTES {
            return Err("the saved state is too large".into());
        }
        let p: Persisted = serde_json::from_str(text)
            .map_err(|e| format!("the saved state could not be read ({e})"))?;
        p.config
            .validate()
            .map_err(|e| format!("the saved config is not valid any more ({e})"))?;
        if let Some(c) = &p.custom {
            c.validate()
                .map_err(|e| format!("the saved custom scenario is not valid any more ({e})"))?;
        }
        Ok(p)
    }

    /// JSON for storage.
    pub fn to_storage(&self) -> String {
        serde_json::to_string(self).unwrap_or_default()
    }
}

/// The URL fragment (`#cfg=…`) that carries `cfg`: compact JSON, base64url without padding.
pub fn config_to_hash(cfg: &Config) -> String {
    let json = serde_json::to_string(cfg).unwrap_or_default();
    format!(
        "{HASH_PREFIX}{}",
        base64::engine::general_purpose::URL_SAFE_NO_PAD.encode(json)
    )
}

/// Reads a config from a URL fragment. `Ok(None)` when the fragment carries no config;
/// `Err` with a message for a broken, oversized or invalid one.
pub fn config_from_hash(hash: &str) -> Result<Option<Config>, String> {
    let Some(payload) = hash.strip_prefix(HASH_PREFIX) else {
        return Ok(None);
    };
    if hash.len() > MAX_HASH_BYTES {
        return Err(format!(
            "the link's config is {} bytes; at most {MAX_HASH_BYTES} are accepted",
            hash.len()
        ));
    }
    let bytes = base64::engine::general_purpose::URL_SAFE_NO_PAD
        .decode(payload.trim_end_matches('='))
        .map_err(|e| format!("the link is damaged (not base64: {e})"))?;
    let text =
        String::from_utf8(bytes).map_err(|_| "the link is damaged (not UTF-8 text)".to_string())?;
    Config::from_json(&text)
        .map(Some)
        .map_err(|e| format!("the link's config was refused: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hash_round_trip_and_rejections() {
        let mut cfg = Config::preset(Preset::Hexagon);
        cfg.controllers.lambda = 0.7;
        let hash = config_to_hash(&cfg);
        assert_eq!(config_from_hash(&hash).unwrap(), Some(cfg));
        assert_eq!(config_from_hash("#other").unwrap(), None);
        assert!(config_from_hash("#cfg=!!!")
            .unwrap_err()
            .contains("damaged"));
        let bad = format!(
            "{HASH_PREFIX}{}",
            base64::engine::general_purpose::URL_SAFE_NO_PAD
                .encode(r#"{"controllers":{"zeta":9}}"#)
        );
        assert!(config_from_hash(&bad)
            .unwrap_err()
            .contains("controllers.zeta"));
        let huge = format!("{HASH_PREFIX}{}", "A".repeat(MAX_HASH_BYTES));
        assert!(config_from_hash(&huge).unwrap_err().contains("at most"));
    }

    #[test]
    fn stored_state_is_revalidated() {
        let p = Persisted::default();
        assert_eq!(Persisted::restore(&p.to_storage()).unwrap(), p);
        assert!(Persisted::restore("not json").is_err());
        let mut broken = p;
        broken.config.controllers.mu = -1.0;
        let err = Persisted::restore(&broken.to_storage()).unwrap_err();
        assert!(err.contains("controllers.mu"), "{err}");
    }
}
