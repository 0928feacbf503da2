//! Errors of the core: invalid configurations and diverging runs.

use std::fmt;

/// One invalid configuration value: which field, what it was, what is allowed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FieldError {
    /// Dotted path of the field in the config file, e.g. `controllers.zeta`.
    pub field: String,
    /// The offending value as text.
    pub value: String,
    /// What would be accepted, e.g. `a number in (0, 2]`.
    pub allowed: String,
}

impl FieldError {
    /// An error for `field` holding `value`, which should be `allowed`.
    pub fn new(
        field: impl Into<String>,
        value: impl fmt::Display,
        allowed: impl Into<String>,
    ) -> Self {
        Self {
            field: field.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }
}

impl fmt::Display for FieldError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} = {}: must be {}",
            self.field, self.value, self.allowed
        )
    }
}

/// Why a configuration cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The text is not valid JSON for a config (syntax, type, unknown field).
    #[error("config is not valid: {0}")]
    Parse(String),
    /// The config was written for another schema version.
    #[error(
        "config schema_version {found} is not supported (this build reads version {supported})"
    )]
    Version {
        /// Version in the file.
        found: u32,
        /// Version this build reads.
        supported: u32,
    },
    /// One or more values are out of range.
    #[error("{}", format_fields(.0))]
    Invalid(Vec<FieldError>),
}

fn format_fields(errors: &[FieldError]) -> String {
    match errors {
        [one] => format!("invalid config: {one}"),
        many => {
            let mut s = format!("invalid config ({} problems):", many.len());
            for e in many {
                s.push_str("\n  - ");
                s.push_str(&e.to_string());
            }
            s
        }
    }
}

/// Why one controller's run stopped early.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Divergence {
    /// Simulated time in s at which it was detected.
    pub time: f64,
    /// The quantity that left its bounds, e.g. `surge speed u`.
    pub quantity: String,
    /// Its value (may be NaN or infinite).
    pub value: f64,
    /// The bound it broke, as text.
    pub bound: String,
}

impl fmt::Display for Divergence {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // A controller's own failure (a script error) broke no bound: its reason alone.
        if self.bound.is_empty() {
            return write!(f, "stopped at t = {:.1} s: {}", self.time, self.quantity);
        }
        write!(
            f,
            "diverged at t = {:.1} s: {} = {} ({})",
            self.time, self.quantity, self.value, self.bound
        )
    }
}
