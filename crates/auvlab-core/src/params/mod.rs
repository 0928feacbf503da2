//! The parameter table: one entry per number of a [`Config`], the single source of its path,
//! symbol, unit, valid range, slider range and scale, default, equation and help.
//!
//! [`Config::validate`] checks every entry through it; the dashboard's rows, their hover texts,
//! the sweep axes, the command line's `params` listing and `--x KEY=…` keys, the property-test
//! strategies and the README's parameter list all read it, so that none can disagree with the
//! validation. Numbers that are not parameters have no entry: `schema_version`,
//! `simulation.seed` (identifiers) and the trajectory's waypoints (data, validated by
//! [`crate::trajectory::Trajectory::validate`]).

mod rules;
mod table;

use std::sync::OnceLock;

use serde::Serialize;

use super::config::Config;
use super::error::FieldError;

/// An interval of allowed values; each end is open (excluded) or closed (included).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Bounds {
    /// Lower end (may be −∞).
    pub min: f64,
    /// Upper end (may be +∞).
    pub max: f64,
    /// Whether `min` itself is excluded.
    pub min_open: bool,
    /// Whether `max` itself is excluded.
    pub max_open: bool,
}

impl Bounds {
    /// [min, max].
    pub const fn closed(min: f64, max: f64) -> Self {
        Self {
            min,
            max,
            min_open: false,
            max_open: false,
        }
    }

    /// (min, max].
    pub const fn open_min(min: f64, max: f64) -> Self {
        Self {
            min,
            max,
            min_open: true,
            max_open: false,
        }
    }

    /// [min, max).
    pub const fn open_max(min: f64, max: f64) -> Self {
        Self {
            min,
            max,
            min_open: false,
            max_open: true,
        }
    }

    /// (min, max).
    pub const fn open(min: f64, max: f64) -> Self {
        Self {
            min,
            max,
            min_open: true,
            max_open: true,
        }
    }

    /// Whether `v` is finite and inside.
    pub fn contains(&self, v: f64) -> bool {
        v.is_finite()
            && if self.min_open {
                v > self.min
            } else {
                v >= self.min
            }
            && if self.max_open {
                v < self.max
            } else {
                v <= self.max
            }
    }

    /// Both intervals at once (the tighter end of each side).
    pub fn intersect(&self, other: &Bounds) -> Bounds {
        let (min, min_open) = if other.min > self.min || (other.min == self.min && other.min_open) {
            (other.min, other.min_open)
        } else {
            (self.min, self.min_open)
        };
        let (max, max_open) = if other.max < self.max || (other.max == self.max && other.max_open) {
            (other.max, other.max_open)
        } else {
            (self.max, self.max_open)
        };
        Bounds {
            min,
            max,
            min_open,
            max_open,
        }
    }

    /// The largest closed interval an entry field can offer: an open end moved inside by a
    /// millionth of its size (by 1e-6 at 0), an infinite end to the largest finite number.
    pub fn entry_range(&self) -> (f64, f64) {
        let inside = |end: f64| if end == 0.0 { 1e-6 } else { end.abs() * 1e-6 };
        let lo = if self.min.is_infinite() {
            f64::MIN
        } else if self.min_open {
            self.min + inside(self.min)
        } else {
            self.min
        };
        let hi = if self.max.is_infinite() {
            f64::MAX
        } else if self.max_open {
            self.max - inside(self.max)
        } else {
            self.max
        };
        (lo, hi.max(lo))
    }

    /// "(0, 1000000]", "[1, 5]", "(−∞, ∞)".
    pub fn describe(&self) -> String {
        let end = |v: f64| {
            if v == f64::INFINITY {
                "∞".to_string()
            } else if v == f64::NEG_INFINITY {
                "−∞".to_string()
            } else {
                v.to_string()
            }
        };
        format!(
            "{}{}, {}{}",
            if self.min_open { "(" } else { "[" },
            end(self.min),
            end(self.max),
            if self.max_open { ")" } else { "]" }
        )
    }
}

/// A valid range that depends on other values of the config (e.g. N ≥ N_u).
#[derive(Clone, Copy, Debug)]
pub struct Dependency {
    /// The rule in words and symbols, for errors and help ("N ≥ N_u").
    pub rule: &'static str,
    /// The tighter bounds for a given config.
    pub bounds: fn(&Config) -> Bounds,
    /// Whether the bounds apply to |value| rather than the value.
    pub on_magnitude: bool,
    /// Whether [`ParamSpec::set`] moves the other values along so that the rule keeps holding
    /// (then a widget may offer the static range).
    pub kept_by_set: bool,
}

/// How a slider maps its track to values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Scale {
    /// Evenly spaced values.
    Linear,
    /// Evenly spaced decades (both ends > 0).
    Log,
}

/// The span a dashboard slider explores (the entry field beside it accepts the whole valid
/// range).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Slider {
    /// Left end.
    pub min: f64,
    /// Right end.
    pub max: f64,
    /// Scale of the track.
    pub scale: Scale,
}

#[derive(Clone, Copy)]
enum Access {
    Real {
        get: fn(&Config) -> Option<f64>,
        set: fn(&mut Config, f64),
    },
    Integer {
        get: fn(&Config) -> usize,
        set: fn(&mut Config, usize),
    },
    /// A 64-bit whole number (the seed): read as f64, exact up to 2⁵³.
    Whole64 {
        get: fn(&Config) -> u64,
        set: fn(&mut Config, u64),
    },
    /// One coordinate of every element of a list (the waypoints): no single value, checked
    /// by the list's own validation ([`crate::trajectory::Trajectory::validate`]).
    Elements,
}

/// One number of the config.
#[derive(Clone, Copy)]
pub struct ParamSpec {
    /// Dotted path in the config file, with indices: `controllers.lambda`,
    /// `controllers.phi_init[1][1]`.
    pub path: &'static str,
    /// The label of its dashboard row (short; may be the symbol).
    pub label: &'static str,
    /// The paper's (or our) symbol.
    pub symbol: &'static str,
    /// Unit, "" for dimensionless.
    pub unit: &'static str,
    /// The range validation accepts.
    pub valid: Bounds,
    /// A tighter range that depends on other values.
    pub depends: Option<Dependency>,
    /// The dashboard slider, if the dashboard has a row for it.
    pub slider: Option<Slider>,
    /// Decimals the entry field shows.
    pub decimals: usize,
    /// Where it comes from: an equation or section of the paper, or "ours".
    pub equation: &'static str,
    /// One line: what it is and what raising it does.
    pub help: &'static str,
    /// Whether the value is a whole number.
    pub integer: bool,
    /// Whether the value may be absent (`null` or a missing optional section).
    pub optional: bool,
    access: Access,
}

impl std::fmt::Debug for ParamSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ParamSpec")
            .field("path", &self.path)
            .finish()
    }
}

impl ParamSpec {
    /// The value in `cfg` (`None` when its optional section is absent).
    pub fn get(&self, cfg: &Config) -> Option<f64> {
        match self.access {
            Access::Real { get, .. } => get(cfg),
            Access::Integer { get, .. } => Some(get(cfg) as f64),
            Access::Whole64 { get, .. } => Some(get(cfg) as f64),
            Access::Elements => None,
        }
    }

    /// Sets the value (rounded for whole numbers; a no-op when its optional section is
    /// absent). Coupled values move along (N_u ≤ N).
    pub fn set(&self, cfg: &mut Config, v: f64) {
        match self.access {
            Access::Real { set, .. } => set(cfg, v),
            Access::Integer { set, .. } => set(cfg, v.round().max(self.valid.min) as usize),
            // `as` saturates: a value above 2⁶⁴ − 1 gives the largest seed.
            Access::Whole64 { set, .. } => set(cfg, v.round().max(0.0) as u64),
            Access::Elements => {}
        }
    }

    /// Scenario 1's value (the paper's Table 2 and our documented defaults).
    pub fn default_value(&self) -> Option<f64> {
        // Built once: dashboard rows ask for it in their hover text every frame.
        static SCENARIO_ONE: OnceLock<Config> = OnceLock::new();
        self.get(SCENARIO_ONE.get_or_init(Config::default))
    }

    /// The bounds that hold in `cfg`: the static ones, tightened by the dependency.
    pub fn bounds_in(&self, cfg: &Config) -> Bounds {
        match self.depends {
            Some(d) => self.valid.intersect(&(d.bounds)(cfg)),
            None => self.valid,
        }
    }

    /// The slider span a widget offers in `cfg`: the table's slider, cut to the bounds that
    /// hold there (unless `set` keeps the dependency), so that it never offers a refused value.
    pub fn slider_in(&self, cfg: &Config) -> Option<(f64, f64)> {
        let s = self.slider?;
        let b = match self.depends {
            Some(d) if !d.kept_by_set => self.bounds_in(cfg),
            _ => self.valid,
        };
        let (lo, hi) = b.entry_range();
        let lo = s.min.max(lo);
        Some((lo, s.max.min(hi).max(lo)))
    }

    /// The closed range an exact entry accepts in `cfg`.
    pub fn entry_range_in(&self, cfg: &Config) -> (f64, f64) {
        match self.depends {
            Some(d) if !d.kept_by_set => self.bounds_in(cfg).entry_range(),
            _ => self.valid.entry_range(),
        }
    }

    /// "a number in (0, 2]" / "an integer in [1, 5]", with the dependency's rule.
    pub fn allowed_in(&self, cfg: &Config) -> String {
        let what = if self.integer {
            "an integer"
        } else {
            "a number"
        };
        match self.depends {
            Some(d) => {
                let symbol = if d.on_magnitude {
                    format!("|{}|", self.symbol)
                } else {
                    self.symbol.to_string()
                };
                format!(
                    "{what} with {symbol} in {} ({})",
                    self.bounds_in(cfg).describe(),
                    d.rule
                )
            }
            None => format!("{what} in {}", self.valid.describe()),
        }
    }

    /// Checks the value in `cfg`, adding an error naming the field, value and range.
    pub fn check(&self, cfg: &Config, errors: &mut Vec<FieldError>) {
        let Some(v) = self.get(cfg) else {
            return;
        };
        let ok = self.valid.contains(v)
            && match self.depends {
                Some(d) => (d.bounds)(cfg).contains(if d.on_magnitude { v.abs() } else { v }),
                None => true,
            };
        if !ok {
            errors.push(FieldError::new(self.path, v, self.allowed_in(cfg)));
        }
    }

    /// The hover text of its dashboard row: help, equation, accepted range, slider span and
    /// scenario 1's value.
    pub fn hover_text(&self, cfg: &Config) -> String {
        let unit = if self.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", self.unit)
        };
        let mut s = format!("{} {}", self.symbol, self.help);
        if !self.equation.is_empty() {
            s.push_str(&format!(" ({})", self.equation));
        }
        s.push_str(&format!("\nAccepts {}{unit}", self.allowed_in(cfg)));
        if let Some((lo, hi)) = self.slider_in(cfg) {
            s.push_str(&format!("; the slider spans {lo} to {hi}"));
        }
        s.push('.');
        if let Some(d) = self.default_value() {
            s.push_str(&format!(" Scenario 1's value: {d}{unit}."));
        }
        s
    }

    /// "d (s)", "λ": the symbol with its unit, for axis labels.
    pub fn symbol_with_unit(&self) -> String {
        if self.unit.is_empty() {
            self.symbol.to_string()
        } else {
            format!("{} ({})", self.symbol, self.unit)
        }
    }
}

/// Every entry, in the order of the config file.
pub fn all() -> &'static [ParamSpec] {
    static TABLE: OnceLock<Vec<ParamSpec>> = OnceLock::new();
    TABLE.get_or_init(table::entries)
}

/// The entry with this path.
pub fn find(path: &str) -> Option<&'static ParamSpec> {
    all().iter().find(|p| p.path == path)
}

/// The entry of the number at `path` as a config file writes it: a list element's index is
/// the list's entry (`trajectory.waypoints[3].x` is `trajectory.waypoints[].x`).
pub fn find_number(path: &str) -> Option<&'static ParamSpec> {
    find(path).or_else(|| {
        let (list, rest) = path.split_once('[')?;
        let (index, field) = rest.split_once(']')?;
        index.parse::<usize>().ok()?;
        all()
            .iter()
            .find(|p| p.path.strip_prefix(list).and_then(|r| r.strip_prefix("[]")) == Some(field))
    })
}

/// Whether the entry is one coordinate of every element of a list (it has no single value).
impl ParamSpec {
    /// Whether this entry stands for one field of every element of a list.
    pub fn is_list_field(&self) -> bool {
        matches!(self.access, Access::Elements)
    }
}

/// The entry with this path; for paths the code names itself (a typo is a bug).
pub fn spec(path: &str) -> &'static ParamSpec {
    find(path).unwrap_or_else(|| panic!("no parameter {path} in core::params"))
}

/// Checks every entry's value in `cfg`.
pub fn validate(cfg: &Config, errors: &mut Vec<FieldError>) {
    for p in all() {
        p.check(cfg, errors);
    }
}

/// One entry as `auvlab params --format json` prints it.
#[derive(Serialize)]
pub struct ParamRow {
    /// See [`ParamSpec::path`].
    pub path: &'static str,
    /// See [`ParamSpec::symbol`].
    pub symbol: &'static str,
    /// See [`ParamSpec::unit`].
    pub unit: &'static str,
    /// Lower end of the valid range (`null` for −∞).
    pub min: Option<f64>,
    /// Upper end (`null` for +∞).
    pub max: Option<f64>,
    /// Whether `min` is excluded.
    pub min_open: bool,
    /// Whether `max` is excluded.
    pub max_open: bool,
    /// The rule that tightens the range, if any.
    pub depends: Option<&'static str>,
    /// Scenario 1's value (`null` when absent there).
    pub default: Option<f64>,
    /// The dashboard slider.
    pub slider: Option<Slider>,
    /// Whole number.
    pub integer: bool,
    /// See [`ParamSpec::equation`].
    pub equation: &'static str,
    /// One line: what it is and what raising it does.
    pub help: &'static str,
}

/// The table as rows for JSON.
pub fn rows() -> Vec<ParamRow> {
    let finite = |v: f64| v.is_finite().then_some(v);
    all()
        .iter()
        .map(|p| ParamRow {
            path: p.path,
            symbol: p.symbol,
            unit: p.unit,
            min: finite(p.valid.min),
            max: finite(p.valid.max),
            min_open: p.valid.min_open,
            max_open: p.valid.max_open,
            depends: p.depends.map(|d| d.rule),
            default: p.default_value(),
            slider: p.slider,
            integer: p.integer,
            equation: p.equation,
            help: p.help,
        })
        .collect()
}

/// `v` with at most 6 decimals and no trailing zeros (0.010000000000000002 → "0.01").
pub fn short(v: f64) -> String {
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.into()
    }
}

/// The table as Markdown (the README's parameter list is this text).
pub fn markdown() -> String {
    let mut s = String::from(
        "| path | symbol | unit | valid | default | equation | what it is |\n|---|---|---|---|---|---|---|\n",
    );
    for p in all() {
        let valid = match p.depends {
            Some(d) => format!("{}; {}", p.valid.describe(), d.rule),
            None => p.valid.describe(),
        };
        let default = p.default_value().map_or("—".into(), short);
        s.push_str(&format!(
            "| `{}` | {} | {} | {} | {} | {} | {} |\n",
            p.path,
            p.symbol,
            p.unit,
            valid.replace('|', "\\|"),
            default,
            p.equation,
            p.help.replace('|', "\\|")
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_describe_contain_and_intersect() {
        let b = Bounds::open_min(0.0, 2.0);
        assert_eq!(b.describe(), "(0, 2]");
        assert!(!b.contains(0.0) && b.contains(2.0) && !b.contains(f64::NAN));
        let c = b.intersect(&Bounds::open(0.5, 2.0));
        assert_eq!(c.describe(), "(0.5, 2)");
        let (lo, hi) = Bounds::open_max(0.0, 1.0).entry_range();
        assert!(lo == 0.0 && hi < 1.0 && hi > 0.999);
    }

    #[test]
    fn paths_are_unique() {
        let mut seen = std::collections::HashSet::new();
        for p in all() {
            assert!(seen.insert(p.path), "{} twice", p.path);
        }
    }
}
