//! Script controllers (issue 29): a control law written in [Rhai](https://rhai.rs), a small
//! sandboxed interpreter, that flies the same loop as the built-in controllers. Up to three
//! run at once ([`ControllerKind::Script1`](super::ControllerKind::Script1) … `Script3`,
//! config keys `controllers.enabled.script1` … `script3`, off by default); each one's source is
//! part of the config (`controllers.scripts[0]` … `[2]`, [`ScriptSpec`]; the slot of a controller is
//! [`ControllerKind::script_slot`](super::ControllerKind::script_slot)), so it travels with
//! saved, exported and shared configs, and `auvlab run`, batches and ablations run it like
//! any controller.
//!
//! # What a law sees
//!
//! The script's top level (its *body*) runs once per sample k and its last expression is the
//! normalised input ū(k) = `[u_surge, u_sway, u_yaw]` (τ ⊘ τ_s; three numbers, each clamped
//! to ±`u_limit` like every controller's output). The body sees these variables (read-only,
//! in the normalised units of [`crate::control`] unless a unit is given):
//!
//! | name | value |
//! |---|---|
//! | `k` | sample index k (integer, 0 at the first sample) |
//! | `t` | time t = k T_s in s |
//! | `ts` | sample time T_s in s |
//! | `x` | x̄(k) = ν ⊘ ν_s, the velocity the lane believes, `[u, v, r]`: the delayed measurement with the configured sensor faults, or the fuzzy observer's estimate of the present state when the script's `uses_observer` is set |
//! | `refs` | the shared guidance's velocity references: `refs[i-1]` = x̄_d(k+i), i = 1..=N (N = `controllers.horizon_n`), each `[u, v, r]`; `refs[0]` is the one-step reference of MFAC's eq 34 |
//! | `u_prev` | ū(k−1) as the lane commanded it (after its actuator clamp; zeros at k = 0) |
//! | `u_limit` | ±limit of each input, τ_max ⊘ τ_s (1 by default) |
//! | `nu_scale` | ν_s in m/s, m/s, rad/s |
//! | `tau_scale` | τ_s in N, N, N·m |
//! | `p` | the shared controller parameters: `lambda`, `mu`, `zeta`, `rho` (the step factor of each input, `[ρ_u, ρ_v, ρ_r]`), `phi_init` (Φ̂(1), 3×3 row-major), `beta1`, `beta2`, `alpha`, `reset_enabled`, `learn_couplings` (§3.2's reset rule), `estimator_disturbance` (`"trend"` or `"eq12"`), `horizon_n`, `horizon_nu`, `nominal_pjm` (c) |
//! | `state` | an object map that persists from sample to sample (the script's own memory; everything else it declares with `let` is forgotten after the sample) |
//!
//! If the script defines `fn init(c)`, it is called once before sample 0 with a map `c` of
//! `ts`, `u_limit`, `nu_scale`, `tau_scale`, `n` (= N) and `p`, and its result (an object map)
//! is the initial `state`; without it `state` starts as `#{}`. Functions (`fn name(a, b)
//! {…}`) see only their arguments, as everywhere in Rhai.
//!
//! Named values the law exposes in `state` are plotted like a built-in's: `state.phi`
//! (a 3×3 array, row-major) is its Φ̂(k), shown in the PJM views and metrics beside the true
//! Jacobian, with optional `state.phi_pred` (3×3, Φ̂(k+1); default `phi`), `state.f_d`
//! (3 numbers, f̂_d(k); default zeros) and `state.resets` (an integer, bit 3i + j set when
//! element (i, j) was reset). Whether the law has a PJM is decided by the state `init`
//! returns: `phi` present then means it must stay a 3×3 array of finite numbers.
//!
//! # Language and sandbox
//!
//! Rhai with 64-bit floats and integers, arrays, object maps, functions, `if`/`while`/
//! `for`/`loop`. The math functions (`sin`, `cos`, `tan`, `asin`, `acos`, `atan`, `atan(y,
//! x)`, the hyperbolic ones, `exp`, `ln`, `log(x)` (base 10), `log(x, base)`, `sqrt`,
//! `hypot`, `pow(x, y)`) are [libm](https://docs.rs/libm)'s, as in the rest of the core; also
//! `abs`, `floor`, `ceiling`, `round`, `min`, `max`, `clamp(x, lo, hi)`. Vector helpers run
//! natively and sum in the order of the core's own (nalgebra) products, so that a script can
//! reproduce a built-in bit for bit: `dot(a, b)` (Σ aᵢbᵢ from i = 0 up), `mat_vec(A, v)` (A v,
//! each row a `dot`), `mat_t_vec(A, v)` (Aᵀ v), `frobenius_sq(A)` (‖A‖²_F, column by column),
//! `vec_add`, `vec_sub`, `vec_mul` (element-wise) and `vec_scale(v, s)`; matrices are arrays
//! of rows. (`+` on two arrays joins them, as Rhai's arrays do.) The `**` operator is
//! switched off (its float form is the platform's `powf`; use `pow`), as are `eval`, `print`
//! and `debug` (they do nothing). There is no file, network, clock, module or DOM access.
//! Undeclared variables are errors when the script is checked (strict variables). Each
//! sample (and `init`) may take at most [`MAX_OPERATIONS`] operations; strings, arrays and
//! maps, call depth and expression depth are bounded too ([`limits`]).
//!
//! # Failures
//!
//! A script that does not parse is a config error naming `controllers.scripts[i].source`
//! with its line and column ([`check_source`], [`ControllersConfig::validate_scripts`]). A
//! script that fails while running (a runtime error, the operation limit, a size limit, a
//! non-finite or malformed output) stops its lane at that sample with a
//! [`Divergence`](crate::divergence::Divergence) whose text is `stopped at t = … s: script
//! controller 'NAME': runtime error at sample k: MESSAGE (line L, column C)`
//! ([`crate::divergence::script_error`]; [`failure_location`] reads k, L and C back); the
//! other lanes and the runner go on. A failure in `init` reads `… runtime error in init: …`
//! and stops the lane at sample 0.
//!
//! # Determinism and cost
//!
//! Rhai's arithmetic on floats is Rust's f64 `+ − × ÷ %`, IEEE-exact on every platform, and
//! its transcendental functions here are libm's (registered over Rhai's own, which call the
//! platform's); the `**` operator that would call `powf` is off. Object maps are ordered
//! (B-trees) and nothing reads a clock or a random seed, so the same config gives
//! bit-identical results natively and in wasm32. Unlike the built-ins, a script lane
//! allocates on every sample (the interpreter's values and the variables above); that is
//! its documented exception to the core's no-allocation rule.
//!
//! Samples run on a *fast path* where they can (`fast.rs`): the body is lowered once from
//! Rhai's syntax tree to a tree of its own with variables resolved to slots, reads of the
//! fixed variables (`p.zeta`) folded and arrays shared copy-on-write, about four times
//! cheaper than Rhai's interpreter for the MFAC template. It takes the constructs a law
//! uses; a script with others (its own functions, method calls, `switch`, …) runs in the
//! interpreter throughout ([`ScriptController::uses_fast_path`]). On any doubt at run time
//! (a type it does not handle, an integer overflow, an index out of range, a value near a
//! limit, half the operation limit) it hands that sample, with the state as the sample found
//! it, to the interpreter, so every result and every error text is Rhai's own
//! ([`ScriptController::interpreted_samples`]); differential tests hold the two paths to
//! the same bits.

mod engine;
mod fast;
#[cfg(test)]
mod fast_tests;
mod run;

pub use engine::limits;
pub use engine::MAX_OPERATIONS;
pub use run::ScriptController;

use serde::{Deserialize, Serialize};

use super::controller::{BuildContext, ControllerSpec};
use super::ControllersConfig;
use crate::error::FieldError;

/// How many script controllers can run at once.
pub const MAX_SCRIPTS: usize = 3;
/// Largest script source, in bytes (UTF-8).
pub const MAX_SOURCE_BYTES: usize = 64 * 1024;
/// Longest script name, in characters.
pub const MAX_NAME_CHARS: usize = 40;

/// One script controller (an entry of config key `controllers.scripts`; entry i is the
/// controller `script{i+1}`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ScriptSpec {
    /// Its name in tables, legends and JSON; empty = "Script 1" etc.
    pub name: String,
    /// The Rhai source (see the module docs for what it sees and returns).
    pub source: String,
    /// Feed it the fuzzy state observer's estimate instead of the delayed measurement, as
    /// FMFAPC is. Default off.
    pub uses_observer: bool,
}

/// The built-in templates (`assets/controllers/`), compiled into the core so that the
/// dashboard has them in wasm too: (file name, source).
pub const TEMPLATES: [(&str, &str); 4] = [
    ("mfac.rhai", MFAC_TEMPLATE),
    (
        "pi.rhai",
        include_str!("../../../../../assets/controllers/pi.rhai"),
    ),
    (
        "empty.rhai",
        include_str!("../../../../../assets/controllers/empty.rhai"),
    ),
    (
        "mfac_partial.rhai",
        include_str!("../../../../../assets/controllers/mfac_partial.rhai"),
    ),
];

/// MFAC (eq 34 with §3.2's estimator and reset) as a script: the same numbers as the
/// built-in [`super::mfac::Mfac`], operation for operation.
pub const MFAC_TEMPLATE: &str = include_str!("../../../../../assets/controllers/mfac.rhai");

/// What a law can see and do, in plain text (`assets/controllers/interface.txt`): the
/// dashboard editor's help; the README quotes it verbatim (a test compares them).
pub const INTERFACE_HELP: &str = include_str!("../../../../../assets/controllers/interface.txt");

/// A template's source by file name (e.g. `"mfac.rhai"`).
pub fn template(name: &str) -> Option<&'static str> {
    TEMPLATES.iter().find(|(n, _)| *n == name).map(|(_, s)| *s)
}

/// Why a script cannot be used, with where in its source (1-based; `None` where the engine
/// gives no position).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ScriptError {
    /// Line of the error.
    pub line: Option<usize>,
    /// Column (character position in the line) of the error.
    pub column: Option<usize>,
    /// What is wrong, without the position.
    pub message: String,
}

impl std::fmt::Display for ScriptError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match (self.line, self.column) {
            (Some(l), Some(c)) => write!(f, "line {l}, column {c}: {}", self.message),
            (Some(l), None) => write!(f, "line {l}: {}", self.message),
            _ => f.write_str(&self.message),
        }
    }
}

impl std::error::Error for ScriptError {}

/// Checks that `source` is a script the engine accepts (size, syntax, declared variables,
/// limits on depth), without running it: what the config check and the dashboard's editor
/// call. The error says the line and column.
pub fn check_source(source: &str) -> Result<(), ScriptError> {
    engine::compile(&engine::engine(), source).map(|_| ())
}

/// Whether `source` (a script that parses) runs on the fast path, or what it uses that keeps
/// it in Rhai's interpreter (a phrase such as "a method call"); see *Determinism and cost*.
/// For the editor, which tells the user.
pub fn fast_path_verdict(source: &str) -> Result<(), &'static str> {
    let ast = engine::compile(&engine::engine(), source).map_err(|_| "a parse error")?;
    fast::Program::lower(&ast, &[]).map(|_| ())
}

/// Where a script's run failed, read back from its lane's divergence text (the result of a
/// run keeps only that text): the sample k and, when the engine knew it, the line and
/// column. `None` for a text that is not a script error. For the editor's verdict.
pub fn failure_location(text: &str) -> Option<(usize, Option<usize>, Option<usize>)> {
    let number_after = |tag: &str| -> Option<usize> {
        let rest = &text[text.rfind(tag)? + tag.len()..];
        let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
        digits.parse().ok()
    };
    if !text.contains("script controller '") {
        return None;
    }
    let k = number_after("at sample ").unwrap_or(0);
    Some((k, number_after("(line "), number_after(", column ")))
}

/// The spec of script slot `slot` (0-based); its name when no script names it.
const fn spec(slot: usize, name: &'static str, colour: [u8; 3]) -> ControllerSpec {
    ControllerSpec {
        name,
        key: ["script1", "script2", "script3"][slot],
        description: "a control law written as a script (controllers.scripts)",
        colour,
        uses_observer: false,
        enabled_by_default: false,
        from_paper: false,
        build: [build_slot::<0>, build_slot::<1>, build_slot::<2>][slot],
    }
}

fn build_slot<const SLOT: usize>(ctx: &BuildContext) -> Box<dyn super::controller::Controller> {
    Box::new(ScriptController::new(ctx, SLOT))
}

/// The script controllers' names when their scripts give none.
pub const DEFAULT_NAMES: [&str; MAX_SCRIPTS] = ["Script 1", "Script 2", "Script 3"];

/// Script slot 1 in the controller list.
pub const SPEC1: ControllerSpec = spec(0, DEFAULT_NAMES[0], [23, 190, 207]);
/// Script slot 2 in the controller list.
pub const SPEC2: ControllerSpec = spec(1, DEFAULT_NAMES[1], [227, 119, 194]);
/// Script slot 3 in the controller list.
pub const SPEC3: ControllerSpec = spec(2, DEFAULT_NAMES[2], [140, 86, 75]);

/// Checks entry `i` of `controllers.scripts`: its name short and unlike `other_names`
/// (every other controller's), its source within [`MAX_SOURCE_BYTES`] and parsing
/// ([`check_source`]). [`ControllersConfig::validate_scripts`] checks the whole list.
pub fn validate_entry(i: usize, s: &ScriptSpec, other_names: &[&str], e: &mut Vec<FieldError>) {
    let field = |f: &str| format!("controllers.scripts[{i}].{f}");
    let chars = s.name.chars().count();
    let clash = other_names
        .iter()
        .any(|n| n.eq_ignore_ascii_case(s.name.trim()));
    if chars > MAX_NAME_CHARS || s.name.chars().any(char::is_control) || clash {
        e.push(FieldError::new(
            field("name"),
            format!("{:?}", s.name),
            format!(
                "at most {MAX_NAME_CHARS} printable characters, unlike every other controller's name"
            ),
        ));
    }
    if s.source.len() > MAX_SOURCE_BYTES {
        e.push(FieldError::new(
            field("source"),
            format!("{} bytes", s.source.len()),
            format!("at most {MAX_SOURCE_BYTES} bytes"),
        ));
    } else if let Err(err) = check_source(&s.source) {
        e.push(FieldError::new(
            field("source"),
            format!("a script with an error at {err}"),
            "a script that parses (see the script controllers' docs)",
        ));
    }
}

/// The name of script slot `slot` (0-based) in `p`: its script's name, or "Script 1" etc.
pub fn name_in(p: &ControllersConfig, slot: usize) -> &str {
    p.scripts
        .get(slot)
        .map(|s| s.name.trim())
        .filter(|n| !n.is_empty())
        .unwrap_or(DEFAULT_NAMES[slot.min(MAX_SCRIPTS - 1)])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failure_text_gives_back_its_sample_line_and_column() {
        let t = "stopped at t = 3.0 s: script controller 'Mine': runtime error at sample 30: \
                 Division by zero (line 4, column 12)";
        assert_eq!(failure_location(t), Some((30, Some(4), Some(12))));
        let t = "script controller 'A': runtime error at sample 7: operation limit reached";
        assert_eq!(failure_location(t), Some((7, None, None)));
        assert_eq!(
            failure_location("diverged at t = 1.0 s: surge speed u = 6"),
            None
        );
    }

    #[test]
    fn a_check_reports_line_and_column_and_the_templates_parse() {
        let e = check_source("let a = 1;\nlet b = a +;\n").unwrap_err();
        assert_eq!(e.line, Some(2));
        assert!(e.to_string().starts_with("line 2, column "), "{e}");
        for (name, source) in TEMPLATES {
            assert!(check_source(source).is_ok(), "{name}");
        }
    }
}
