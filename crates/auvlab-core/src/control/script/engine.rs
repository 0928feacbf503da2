//! The sandboxed Rhai engine every script controller runs in: its limits, the functions it
//! offers (libm's math) and what it switches off.

use rhai::{Dynamic, Engine, EvalAltResult, Position, Scope, AST};

use super::{ScriptError, MAX_SOURCE_BYTES};

/// Most operations (Rhai's count: roughly one per expression node or statement) one sample,
/// or `init`, may take: far more than a law needs (the MFAC template runs well within it),
/// while an endless loop stops here within milliseconds.
pub const MAX_OPERATIONS: u64 = 200_000;

/// The engine's other limits (`unchecked` is off, so Rhai enforces them).
pub mod limits {
    /// Deepest chain of function calls (recursion).
    pub const CALL_LEVELS: usize = 32;
    /// Deepest expression at the top level; in functions.
    pub const EXPR_DEPTHS: (usize, usize) = (64, 32);
    /// Longest string, in bytes.
    pub const STRING_BYTES: usize = 4096;
    /// Most elements of an array, counting those of arrays inside it (and blob bytes).
    pub const ARRAY_ELEMENTS: usize = 4096;
    /// Most entries of an object map, counting those of maps inside it.
    pub const MAP_ENTRIES: usize = 256;
    /// Most variables alive at once.
    pub const VARIABLES: usize = 256;
    /// Most functions a script defines.
    pub const FUNCTIONS: usize = 64;
}

/// The variables a script body sees (see the module docs), in the order they are pushed.
pub(super) const FIXED: [&str; 6] = ["ts", "u_limit", "nu_scale", "tau_scale", "p", "state"];
/// The per-sample variables, pushed after [`FIXED`] each sample.
pub(super) const PER_SAMPLE: [&str; 5] = ["k", "t", "x", "refs", "u_prev"];

/// A sandboxed engine: limits set, libm's math registered over Rhai's, `**`, `eval`,
/// `print` and `debug` off, undeclared variables refused. Only the packages a law needs
/// (the language core, arithmetic, logic, math, arrays, maps, ranges, basic strings): the
/// blob, bit-field and further string functions stay out of the binary.
pub(super) fn engine() -> Engine {
    use rhai::packages::{
        BasicArrayPackage, BasicMapPackage, BasicMathPackage, CorePackage, LogicPackage, Package,
    };
    let mut e = Engine::new_raw();
    e.register_global_module(CorePackage::new().as_shared_module())
        .register_global_module(LogicPackage::new().as_shared_module())
        .register_global_module(BasicMathPackage::new().as_shared_module())
        .register_global_module(BasicArrayPackage::new().as_shared_module())
        .register_global_module(BasicMapPackage::new().as_shared_module());
    e.set_max_operations(MAX_OPERATIONS)
        .set_max_call_levels(limits::CALL_LEVELS)
        .set_max_expr_depths(limits::EXPR_DEPTHS.0, limits::EXPR_DEPTHS.1)
        .set_max_string_size(limits::STRING_BYTES)
        .set_max_array_size(limits::ARRAY_ELEMENTS)
        .set_max_map_size(limits::MAP_ENTRIES)
        .set_max_variables(limits::VARIABLES)
        .set_max_functions(limits::FUNCTIONS)
        .set_strict_variables(true);
    // print/debug would write to stdout (corrupting `auvlab run --format json`).
    e.on_print(|_| {});
    e.on_debug(|_, _, _| {});
    for symbol in ["eval", "**", "**="] {
        e.disable_symbol(symbol);
    }
    register_math(&mut e);
    register_linear_algebra(&mut e);
    e
}

/// A one-argument math function.
pub(super) type Unary = fn(f64) -> f64;
/// A two-argument one.
pub(super) type Binary = fn(f64, f64) -> f64;

/// The one-argument math functions a script calls, libm's, under Rhai's names.
pub(super) const UNARY: [(&str, Unary); 16] = [
    ("sin", libm::sin),
    ("cos", libm::cos),
    ("tan", libm::tan),
    ("asin", libm::asin),
    ("acos", libm::acos),
    ("atan", libm::atan),
    ("sinh", libm::sinh),
    ("cosh", libm::cosh),
    ("tanh", libm::tanh),
    ("asinh", libm::asinh),
    ("acosh", libm::acosh),
    ("atanh", libm::atanh),
    ("exp", libm::exp),
    ("ln", libm::log),
    ("sqrt", libm::sqrt),
    ("log", libm::log10),
];

/// The two-argument ones.
pub(super) const BINARY: [(&str, Binary); 4] = [
    ("log", la::log_base),
    ("atan", libm::atan2),
    ("hypot", libm::hypot),
    ("pow", libm::pow),
];

/// libm's functions under Rhai's names (the engine's own namespace is searched before its
/// packages, whose versions call the platform's libm and may differ in the last bit).
fn register_math(e: &mut Engine) {
    for (name, f) in UNARY {
        e.register_fn(name, f);
    }
    for (name, f) in BINARY {
        e.register_fn(name, f);
    }
    e.register_fn("clamp", la::clamp);
}

/// Numbers read from a script array: up to [`Floats::STACK`] (a 3-vector, a 3×3 matrix) on the
/// stack, longer arrays on the heap. The helpers below run once or more per statement of a
/// law, so they read their arguments without allocating (issue 29's speed target).
pub(super) struct Floats {
    len: usize,
    stack: [f64; Floats::STACK],
    heap: Vec<f64>,
}

impl Floats {
    const STACK: usize = 9;

    pub(super) fn new() -> Self {
        Self {
            len: 0,
            stack: [0.0; Self::STACK],
            heap: Vec::new(),
        }
    }

    pub(super) fn push(&mut self, x: f64) {
        if self.len < Self::STACK {
            self.stack[self.len] = x;
        } else {
            if self.heap.is_empty() {
                self.heap.extend_from_slice(&self.stack);
            }
            self.heap.push(x);
        }
        self.len += 1;
    }
}

impl FromIterator<f64> for Floats {
    fn from_iter<I: IntoIterator<Item = f64>>(iter: I) -> Self {
        let mut out = Floats::new();
        for x in iter {
            out.push(x);
        }
        out
    }
}

impl std::ops::Deref for Floats {
    type Target = [f64];
    fn deref(&self) -> &[f64] {
        if self.len <= Self::STACK {
            &self.stack[..self.len]
        } else {
            &self.heap
        }
    }
}

type R<T> = Result<T, Box<EvalAltResult>>;

/// A script value as f64 (integers converted), or a runtime error naming `what`.
fn number_of(d: &Dynamic, what: &str) -> R<f64> {
    d.as_float()
        .or_else(|_| d.as_int().map(|i| i as f64))
        .map_err(|t| format!("{what}: an array of numbers holds a {t}").into())
}

/// An array of numbers as f64s, or a runtime error naming `what`.
fn floats(a: &rhai::Array, what: &str) -> R<Floats> {
    let mut out = Floats::new();
    for d in a {
        out.push(number_of(d, what)?);
    }
    Ok(out)
}

/// Σ a_i b_i from i = 0 up, as the core's (nalgebra's) products sum.
pub(super) fn dot_of(a: &[f64], b: &[f64]) -> R<f64> {
    if a.len() != b.len() || a.is_empty() {
        return Err(format!("dot: lengths {} and {}", a.len(), b.len()).into());
    }
    Ok(a.iter()
        .zip(b)
        .skip(1)
        .fold(a[0] * b[0], |s, (x, y)| s + x * y))
}

/// A matrix, row-major: read from an array of equally long arrays of numbers, or made by a
/// helper.
pub(super) struct Rows {
    pub(super) count: usize,
    pub(super) width: usize,
    pub(super) data: Floats,
}

impl Rows {
    /// The matrix of `count` rows of `width` numbers with element (i, j) = f(i, j).
    fn from_fn(count: usize, width: usize, f: impl Fn(usize, usize) -> f64) -> Self {
        let data = (0..count)
            .flat_map(|i| (0..width).map(move |j| (i, j)))
            .map(|(i, j)| f(i, j))
            .collect();
        Self { count, width, data }
    }

    pub(super) fn row(&self, i: usize) -> &[f64] {
        &self.data[i * self.width..(i + 1) * self.width]
    }

    fn iter(&self) -> impl Iterator<Item = &[f64]> {
        (0..self.count).map(|i| self.row(i))
    }

    /// Column j, top to bottom.
    fn col(&self, j: usize) -> Floats {
        self.iter().map(|r| r[j]).collect()
    }
}

/// The rows of a matrix (an array of equally long arrays of numbers).
fn rows(m: &rhai::Array, what: &str) -> R<Rows> {
    let mut data = Floats::new();
    let mut width = None;
    let mut ragged = false;
    for r in m {
        let r = r
            .as_array_ref()
            .map_err(|t| format!("{what}: a matrix row is a {t}"))?;
        for d in r.iter() {
            data.push(number_of(d, what)?);
        }
        ragged |= *width.get_or_insert(r.len()) != r.len();
    }
    match width {
        Some(width) if !ragged => Ok(Rows {
            count: m.len(),
            width,
            data,
        }),
        _ => Err(format!("{what}: not a matrix (rows of one length)").into()),
    }
}

fn float_array(v: &[f64]) -> rhai::Array {
    v.iter().map(|&x| Dynamic::from_float(x)).collect()
}

/// A script matrix (array of rows).
fn matrix_array(m: &Rows) -> rhai::Array {
    m.iter()
        .map(|r| Dynamic::from_array(float_array(r)))
        .collect()
}

/// The vector and matrix helpers' arithmetic, shared by the interpreter's functions below
/// and the fast path ([`super::fast`]) so that both give the same numbers: sums run in the
/// order of the core's own (nalgebra) products, element by element, so a script can
/// reproduce a built-in controller bit for bit (module docs, *Language*).
pub(super) mod la {
    use super::{dot_of, Floats, Rows, R};

    /// A v, each row a [`dot_of`].
    pub fn mat_vec(m: &Rows, v: &[f64]) -> R<Floats> {
        m.iter().map(|r| dot_of(r, v)).collect()
    }

    /// Aᵀ v, column j's [`dot_of`] with v.
    pub fn mat_t_vec(m: &Rows, v: &[f64]) -> R<Floats> {
        if m.count != v.len() {
            return Err(format!("mat_t_vec: {} rows, vector of {}", m.count, v.len()).into());
        }
        (0..m.width).map(|j| dot_of(&m.col(j), v)).collect()
    }

    /// ‖A‖²_F column by column, each column's squares summed downwards (nalgebra's
    /// norm_squared).
    pub fn frobenius_sq(m: &Rows) -> R<f64> {
        (0..m.width).try_fold(0.0, |s, j| {
            let c = m.col(j);
            Ok(s + dot_of(&c, &c)?)
        })
    }

    /// Element-wise f(a_i, b_i).
    pub fn zip(name: &str, a: &[f64], b: &[f64], f: fn(f64, f64) -> f64) -> R<Floats> {
        if a.len() != b.len() {
            return Err(format!("{name}: lengths {} and {}", a.len(), b.len()).into());
        }
        Ok(a.iter().zip(b).map(|(x, y)| f(*x, *y)).collect())
    }

    /// a s.
    pub fn scale(a: &[f64], s: f64) -> Floats {
        a.iter().map(|x| x * s).collect()
    }

    /// a bᵀ.
    pub fn outer(a: &[f64], b: &[f64]) -> Rows {
        Rows::from_fn(a.len(), b.len(), |i, j| a[i] * b[j])
    }

    /// A + B.
    pub fn mat_add(a: &Rows, b: &Rows) -> R<Rows> {
        if a.count != b.count || a.width != b.width {
            return Err("mat_add: matrices of different sizes".into());
        }
        Ok(Rows::from_fn(a.count, a.width, |i, j| {
            a.row(i)[j] + b.row(i)[j]
        }))
    }

    /// A s.
    pub fn mat_scale(a: &Rows, s: f64) -> Rows {
        Rows::from_fn(a.count, a.width, |i, j| a.row(i)[j] * s)
    }

    /// A 3×3 matrix, or a runtime error naming `what`.
    pub fn mat3(r: &Rows, what: &str) -> R<crate::Mat3> {
        if r.count != 3 || r.width != 3 {
            return Err(format!(
                "{what}: a 3×3 matrix is needed, got {}×{}",
                r.count, r.width
            )
            .into());
        }
        Ok(crate::Mat3::from_fn(|i, j| r.row(i)[j]))
    }

    /// §3.2's reset rule, the built-in's own code (ResetConfig::apply): Φ̂ after the reset
    /// and the reset mask.
    pub fn pjm_reset(
        phi: &Rows,
        phi_init: &Rows,
        rule: &crate::control::ResetConfig,
    ) -> R<(Rows, crate::control::ResetMask)> {
        let (mut phi, phi1) = (mat3(phi, "pjm_reset")?, mat3(phi_init, "pjm_reset")?);
        let resets = rule.apply(&mut phi, &phi1);
        Ok((Rows::from_fn(3, 3, |i, j| phi[(i, j)]), resets))
    }

    /// `clamp(x, lo, hi)`: f64::clamp panics on lo > hi; this returns lo then, and NaN
    /// stays NaN.
    pub fn clamp(x: f64, lo: f64, hi: f64) -> f64 {
        if x < lo {
            lo
        } else if x > hi {
            hi
        } else {
            x
        }
    }

    /// `log(x, base)`.
    pub fn log_base(x: f64, base: f64) -> f64 {
        libm::log(x) / libm::log(base)
    }
}

/// Vector and matrix helpers (their arithmetic: [`la`]).
fn register_linear_algebra(e: &mut Engine) {
    e.register_fn("dot", |a: rhai::Array, b: rhai::Array| -> R<f64> {
        dot_of(&floats(&a, "dot")?, &floats(&b, "dot")?)
    });
    e.register_fn(
        "mat_vec",
        |m: rhai::Array, v: rhai::Array| -> R<rhai::Array> {
            let v = floats(&v, "mat_vec")?;
            Ok(float_array(&la::mat_vec(&rows(&m, "mat_vec")?, &v)?))
        },
    );
    e.register_fn(
        "mat_t_vec",
        |m: rhai::Array, v: rhai::Array| -> R<rhai::Array> {
            let (m, v) = (rows(&m, "mat_t_vec")?, floats(&v, "mat_t_vec")?);
            Ok(float_array(&la::mat_t_vec(&m, &v)?))
        },
    );
    e.register_fn("frobenius_sq", |m: rhai::Array| -> R<f64> {
        la::frobenius_sq(&rows(&m, "frobenius_sq")?)
    });
    let zip = |name: &'static str, f: fn(f64, f64) -> f64| {
        move |a: rhai::Array, b: rhai::Array| -> R<rhai::Array> {
            let (a, b) = (floats(&a, name)?, floats(&b, name)?);
            Ok(float_array(&la::zip(name, &a, &b, f)?))
        }
    };
    register_matrix_helpers(e);
    for (name, f) in ZIPS {
        e.register_fn(name, zip(name, f));
    }
    e.register_fn("vec_scale", |a: rhai::Array, s: f64| -> R<rhai::Array> {
        Ok(float_array(&la::scale(&floats(&a, "vec_scale")?, s)))
    });
}

/// The element-wise helpers: name and operation.
pub(super) const ZIPS: [(&str, Binary); 3] = [
    ("vec_add", |x, y| x + y),
    ("vec_sub", |x, y| x - y),
    ("vec_mul", |x, y| x * y),
];

/// Matrix helpers for estimators written as scripts (eq 17 in three calls, §3.2's reset in
/// one): each runs natively, element by element in the built-in's order, so a script using
/// them reproduces the built-in MFAC bit for bit at a fraction of an interpreted loop's cost.
fn register_matrix_helpers(e: &mut Engine) {
    e.register_fn(
        "outer",
        |a: rhai::Array, b: rhai::Array| -> R<rhai::Array> {
            let (a, b) = (floats(&a, "outer")?, floats(&b, "outer")?);
            Ok(matrix_array(&la::outer(&a, &b)))
        },
    );
    e.register_fn(
        "mat_add",
        |a: rhai::Array, b: rhai::Array| -> R<rhai::Array> {
            let (a, b) = (rows(&a, "mat_add")?, rows(&b, "mat_add")?);
            Ok(matrix_array(&la::mat_add(&a, &b)?))
        },
    );
    e.register_fn("mat_scale", |a: rhai::Array, s: f64| -> R<rhai::Array> {
        Ok(matrix_array(&la::mat_scale(&rows(&a, "mat_scale")?, s)))
    });
    // Returns #{phi, resets}.
    #[allow(clippy::too_many_arguments)]
    fn pjm_reset(
        phi: rhai::Array,
        phi_init: rhai::Array,
        beta1: f64,
        beta2: f64,
        alpha: f64,
        enabled: bool,
        learn_couplings: bool,
    ) -> R<rhai::Map> {
        let rule = crate::control::ResetConfig {
            beta1,
            beta2,
            alpha,
            enabled,
            learn_couplings,
        };
        let (phi, phi_init) = (rows(&phi, "pjm_reset")?, rows(&phi_init, "pjm_reset")?);
        let (phi, resets) = la::pjm_reset(&phi, &phi_init, &rule)?;
        let mut out = rhai::Map::new();
        out.insert("phi".into(), Dynamic::from_array(matrix_array(&phi)));
        out.insert("resets".into(), Dynamic::from_int(resets.into()));
        Ok(out)
    }
    e.register_fn("pjm_reset", pjm_reset);
}

/// Compiles `source` against the variables a body sees (so that strict variables accept
/// them), checking its size first.
pub(super) fn compile(engine: &Engine, source: &str) -> Result<AST, ScriptError> {
    if source.len() > MAX_SOURCE_BYTES {
        return Err(ScriptError {
            line: None,
            column: None,
            message: format!(
                "the script has {} bytes, at most {MAX_SOURCE_BYTES}",
                source.len()
            ),
        });
    }
    // Plain (not constant) variables: the optimiser must not fold their compile-time values.
    let mut scope = Scope::new();
    for name in FIXED.iter().chain(PER_SAMPLE.iter()) {
        scope.push(*name, Dynamic::UNIT);
    }
    engine
        .compile_with_scope(&scope, source)
        .map_err(|err| located(err.1, err.0.to_string()))
}

/// A [`ScriptError`] at `pos`.
pub(super) fn located(pos: Position, message: String) -> ScriptError {
    ScriptError {
        line: pos.line(),
        column: pos.position(),
        message,
    }
}

/// The text of a runtime error: Rhai's message, with a clearer word for the limits.
// By value: Rhai hands its errors over boxed, and the message takes the error apart.
#[allow(clippy::boxed_local)]
pub(super) fn runtime_message(err: Box<EvalAltResult>) -> String {
    let at = |pos: Position| match (pos.line(), pos.position()) {
        (Some(l), Some(c)) => format!(" (line {l}, column {c})"),
        (Some(l), None) => format!(" (line {l})"),
        _ => String::new(),
    };
    match *err {
        EvalAltResult::ErrorTooManyOperations(pos) => format!(
            "operation limit reached ({MAX_OPERATIONS} per sample; an endless loop?){}",
            at(pos)
        ),
        EvalAltResult::ErrorStackOverflow(pos) => format!(
            "call depth limit reached ({} levels; endless recursion?){}",
            limits::CALL_LEVELS,
            at(pos)
        ),
        EvalAltResult::ErrorDataTooLarge(ref what, pos) => format!(
            "{what} over its limit (arrays {} elements, strings {} bytes, maps {} entries){}",
            limits::ARRAY_ELEMENTS,
            limits::STRING_BYTES,
            limits::MAP_ENTRIES,
            at(pos)
        ),
        mut text => {
            let pos = text.position();
            text.clear_position();
            format!("{text}{}", at(pos))
        }
    }
}
