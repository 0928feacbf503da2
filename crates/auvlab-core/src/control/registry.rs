//! The list of controllers (`controllers!` at the end of this file) that the runner, the
//! metrics table, the plots, the CLI and the config all read. The interface each implements
//! is [`super::controller`]; this file only names them, so that the list depends on the
//! controllers and never the reverse.
//!
//! # Adding a controller
//!
//! 1. Write one file in `crates/auvlab-core/src/control/` with a `Clone` type that implements
//!    [`Controller`](super::controller::Controller) and a `pub const SPEC: ControllerSpec`
//!    that says its name, colour, what it is and how to build it from a
//!    [`BuildContext`](super::controller::BuildContext) (see `pi.rs`, the PI controller, as
//!    the example).
//! 2. Add `pub mod your_file;` to `control/mod.rs` and one line to the `controllers!` list
//!    at the end of this file:
//!    `/// One-line doc. YourVariant = "YOURNAME" => your_file::SPEC,`
//!
//! Everything else (the config key `controllers.enabled.<key>`, the lane in the runner, the
//! row in every table, the colour in every plot, the CSV rows, `auvlab run`'s output and the
//! dashboard's on/off switch) follows from the spec.

use serde::{Deserialize, Serialize};

use super::controller::ControllerSpec;

/// Generates [`ControllerKind`], its list `ALL` and the spec lookup from one line per
/// controller.
macro_rules! controllers {
    ($( $(#[$doc:meta])* $variant:ident = $name:literal => $spec:path ),+ $(,)?) => {
        /// Which controller: one variant per entry of the controller list in
        /// `core/control/registry.rs`; serialised by its name.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
        pub enum ControllerKind {
            $( $(#[$doc])* #[serde(rename = $name)] $variant, )+
        }

        /// How many controllers the lab has.
        pub const CONTROLLER_COUNT: usize = [$($name),+].len();

        impl ControllerKind {
            /// Every controller, in table order (the paper's three first).
            pub const ALL: [ControllerKind; CONTROLLER_COUNT] = [$(ControllerKind::$variant),+];

            /// What the lab knows about it.
            pub fn spec(self) -> &'static ControllerSpec {
                match self {
                    $( ControllerKind::$variant => &$spec, )+
                }
            }
        }
    };
}

impl ControllerKind {
    /// Name as in the tables (the paper's, for its three).
    pub fn name(self) -> &'static str {
        self.spec().name
    }

    /// Whether it is one of the script controllers (`script1` … `script3`, whose law is in
    /// the config: [`super::script`]).
    pub fn is_script(self) -> bool {
        self.script_slot().is_some()
    }

    /// Which script slot (0-based, the entry of `controllers.scripts`) it is, if it is a
    /// script controller.
    pub fn script_slot(self) -> Option<usize> {
        match self {
            Self::Script1 => Some(0),
            Self::Script2 => Some(1),
            Self::Script3 => Some(2),
            _ => None,
        }
    }

    /// Position in [`ControllerKind::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// The controller whose `controllers.enabled` key or name (any case) is `s`.
    pub fn from_key(s: &str) -> Option<Self> {
        Self::ALL
            .into_iter()
            .find(|k| k.spec().key.eq_ignore_ascii_case(s) || k.name().eq_ignore_ascii_case(s))
    }
}

impl std::fmt::Display for ControllerKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Which controllers run (config key `controllers.enabled`): an object with one boolean per
/// controller key (`{"fmfapc": true, "mfapc": true, "mfac": true, "pi": false,
/// "smith_pi": false}`); a key left out takes the controller's default
/// ([`ControllerSpec::enabled_by_default`]). The script controllers' keys (`script1` …
/// `script3`) are written only when on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Enabled([bool; CONTROLLER_COUNT]);

impl Enabled {
    /// Whether controller `kind` runs.
    pub fn includes(&self, kind: ControllerKind) -> bool {
        self.0[kind.index()]
    }

    /// Switches controller `kind` on or off.
    pub fn set(&mut self, kind: ControllerKind, on: bool) {
        self.0[kind.index()] = on;
    }

    /// Only `kinds` run.
    pub fn only(kinds: &[ControllerKind]) -> Self {
        let mut e = Self([false; CONTROLLER_COUNT]);
        for &k in kinds {
            e.set(k, true);
        }
        e
    }

    /// The controllers that run, in table order.
    pub fn kinds(&self) -> impl Iterator<Item = ControllerKind> + '_ {
        ControllerKind::ALL
            .into_iter()
            .filter(|k| self.includes(*k))
    }
}

impl Default for Enabled {
    fn default() -> Self {
        Self(ControllerKind::ALL.map(|k| k.spec().enabled_by_default))
    }
}

impl Serialize for Enabled {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        // A script controller's switch only when on, so that configs without scripts read
        // as before issue 29.
        let shown = |k: &ControllerKind| self.includes(*k) || !k.is_script();
        let mut m = s.serialize_map(Some(
            ControllerKind::ALL.iter().filter(|k| shown(k)).count(),
        ))?;
        for k in ControllerKind::ALL.iter().filter(|k| shown(k)) {
            m.serialize_entry(k.spec().key, &self.includes(*k))?;
        }
        m.end()
    }
}

impl<'de> Deserialize<'de> for Enabled {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let map = std::collections::BTreeMap::<String, bool>::deserialize(d)?;
        let mut e = Self::default();
        for (key, on) in map {
            let kind = ControllerKind::ALL
                .into_iter()
                .find(|k| k.spec().key == key)
                .ok_or_else(|| {
                    let keys: Vec<&str> = ControllerKind::ALL.map(|k| k.spec().key).to_vec();
                    serde::de::Error::custom(format!(
                        "unknown controller `{key}`, expected one of {}",
                        keys.join(", ")
                    ))
                })?;
            e.set(kind, on);
        }
        Ok(e)
    }
}

controllers! {
    /// MFAPC fed by the fuzzy state observer (the paper's proposal).
    Fmfapc = "FMFAPC" => super::mfapc::FMFAPC_SPEC,
    /// MFAPC (eqs 11–24) on the delayed measurement.
    Mfapc = "MFAPC" => super::mfapc::SPEC,
    /// MFAC (eq 34) on the delayed measurement.
    Mfac = "MFAC" => super::mfac::SPEC,
    /// PI on each velocity axis, SIMC-tuned from the nominal model (a classical reference).
    Pi = "PI" => super::pi::SPEC,
    /// The same PI with a Smith predictor on the observer's nominal model.
    SmithPi = "Smith-PI" => super::smith::SPEC,
    /// Script controller 1 (`controllers.scripts[0]`; named by its script).
    Script1 = "Script 1" => super::script::SPEC1,
    /// Script controller 2 (`controllers.scripts[1]`).
    Script2 = "Script 2" => super::script::SPEC2,
    /// Script controller 3 (`controllers.scripts[2]`).
    Script3 = "Script 3" => super::script::SPEC3,
}
