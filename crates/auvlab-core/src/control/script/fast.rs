//! The script controllers' fast path (issue 29's speed target): a script's body lowered from
//! Rhai's syntax tree to a small tree of its own, with every variable resolved to a slot at
//! compile time and typed values shared copy-on-write, run by a direct evaluator.
//!
//! It is an accelerator, never a second semantics. The lowering accepts a subset of Rhai
//! (the constructs a control law uses: numbers, booleans, strings compared for equality,
//! arrays, object maps, `let`/`const`, assignment and op-assignment to variables, elements
//! and properties, `if`, `while`, `loop`, `do`, `for` over ranges and arrays, `break`,
//! `continue`, `return`, the operators on numbers and the helpers of [`super::engine`]);
//! a script with anything else (its own functions other than `init`, method calls, closures,
//! `switch`, `try`, string building, …) runs in Rhai's interpreter as before. At run time
//! every operation whose outcome could differ from Rhai's — a type the evaluator does not
//! handle, an integer overflow or a division by zero, an index out of range, a value near a
//! size limit, half the operation limit used up — *bails out*: the sample's state is put back
//! and that sample runs in Rhai, which gives its result or its exact error message. So a
//! result of this path is always one Rhai gives; the differential tests (`fast_tests.rs`)
//! check it bit for bit.
//!
//! Float comparisons copy Rhai's checked build (`unchecked` off): `a < b` is a relative test
//! with f64 ε, not IEEE `<` (see [`compare`]).

use std::collections::BTreeMap;
use std::sync::Arc;

use smallvec::SmallVec;

use rhai::{ASTFlags, Dynamic, Expr, FnCallExpr, Stmt, StmtBlock, AST, FLOAT, INT};

use super::engine::{self, la, Floats, Rows, FIXED, MAX_OPERATIONS, PER_SAMPLE, ZIPS};

/// A script value: Rhai's types a law uses, arrays and maps shared and copied on write.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum V {
    Unit,
    Bool(bool),
    Int(INT),
    Float(FLOAT),
    Str(Arc<str>),
    /// Arrays never change length here (joining them is left to Rhai): a slice.
    Arr(Arc<[V]>),
    Map(Arc<BTreeMap<Arc<str>, V>>),
}

impl V {
    fn float_array(x: &[f64]) -> V {
        V::Arr(x.iter().map(|&x| V::Float(x)).collect())
    }

    fn matrix(m: &Rows) -> V {
        V::Arr((0..m.count).map(|i| V::float_array(m.row(i))).collect())
    }

    /// The value of a Rhai value, `None` for a type this path does not carry.
    pub(super) fn from_dynamic(d: &Dynamic) -> Option<V> {
        if d.is_unit() {
            Some(V::Unit)
        } else if let Ok(b) = d.as_bool() {
            Some(V::Bool(b))
        } else if let Ok(i) = d.as_int() {
            Some(V::Int(i))
        } else if let Ok(x) = d.as_float() {
            Some(V::Float(x))
        } else if let Ok(s) = d.as_immutable_string_ref() {
            Some(V::Str(Arc::from(s.as_str())))
        } else if let Ok(a) = d.as_array_ref() {
            let items = a
                .iter()
                .map(V::from_dynamic)
                .collect::<Option<Arc<[_]>>>()?;
            Some(V::Arr(items))
        } else if let Ok(m) = d.as_map_ref() {
            let entries = m
                .iter()
                .map(|(k, v)| Some((Arc::from(k.as_str()), V::from_dynamic(v)?)))
                .collect::<Option<BTreeMap<_, _>>>()?;
            Some(V::Map(Arc::new(entries)))
        } else {
            None
        }
    }

    /// The Rhai value of this value.
    pub(super) fn to_dynamic(&self) -> Dynamic {
        match self {
            V::Unit => Dynamic::UNIT,
            V::Bool(b) => (*b).into(),
            V::Int(i) => (*i).into(),
            V::Float(x) => (*x).into(),
            V::Str(s) => s.as_ref().into(),
            V::Arr(a) => Dynamic::from_array(a.iter().map(V::to_dynamic).collect()),
            V::Map(m) => Dynamic::from_map(
                m.iter()
                    .map(|(k, v)| (k.as_ref().into(), v.to_dynamic()))
                    .collect(),
            ),
        }
    }

    /// As f64 (integers converted), as the helpers read numbers.
    fn number(&self) -> Option<f64> {
        match self {
            V::Float(x) => Some(*x),
            V::Int(i) => Some(*i as f64),
            _ => None,
        }
    }
}

/// Why the fast path stops a sample: it bails out to Rhai, or a loop or the body ends early.
enum Stop {
    Bail,
    Break(V),
    Continue,
    Return(V),
}

type Out = Result<V, Stop>;

/// A binary operator on numbers (and `==`/`!=` on booleans and strings).
#[derive(Clone, Copy, Debug)]
enum Op {
    Add,
    Sub,
    Mul,
    Div,
    Rem,
    Eq,
    Ne,
    Lt,
    Le,
    Gt,
    Ge,
}

impl Op {
    fn of(name: &str) -> Option<Op> {
        Some(match name {
            "+" => Op::Add,
            "-" => Op::Sub,
            "*" => Op::Mul,
            "/" => Op::Div,
            "%" => Op::Rem,
            "==" => Op::Eq,
            "!=" => Op::Ne,
            "<" => Op::Lt,
            "<=" => Op::Le,
            ">" => Op::Gt,
            ">=" => Op::Ge,
            _ => return None,
        })
    }
}

/// A function the fast path runs itself (what Rhai would resolve the same call to).
#[derive(Clone, Copy, Debug)]
enum Native {
    Dot,
    MatVec,
    MatTVec,
    FrobeniusSq,
    Zip(usize),
    VecScale,
    Outer,
    MatAdd,
    MatScale,
    PjmReset,
    Unary(engine::Unary),
    Binary(engine::Binary),
    Clamp,
    Abs,
    Floor,
    Ceiling,
    Round,
    Min,
    Max,
    Neg,
    Plus,
    Not,
}

impl Native {
    fn of(name: &str, arity: usize) -> Option<Native> {
        let unary = || engine::UNARY.iter().find(|(n, _)| *n == name).map(|p| p.1);
        let binary = || engine::BINARY.iter().find(|(n, _)| *n == name).map(|p| p.1);
        Some(match (name, arity) {
            ("dot", 2) => Native::Dot,
            ("mat_vec", 2) => Native::MatVec,
            ("mat_t_vec", 2) => Native::MatTVec,
            ("frobenius_sq", 1) => Native::FrobeniusSq,
            ("vec_scale", 2) => Native::VecScale,
            ("outer", 2) => Native::Outer,
            ("mat_add", 2) => Native::MatAdd,
            ("mat_scale", 2) => Native::MatScale,
            ("pjm_reset", 7) => Native::PjmReset,
            ("clamp", 3) => Native::Clamp,
            ("abs", 1) => Native::Abs,
            ("floor", 1) => Native::Floor,
            ("ceiling", 1) => Native::Ceiling,
            ("round", 1) => Native::Round,
            ("min", 2) => Native::Min,
            ("max", 2) => Native::Max,
            ("-", 1) => Native::Neg,
            ("+", 1) => Native::Plus,
            ("!", 1) => Native::Not,
            (_, 2) if ZIPS.iter().any(|(n, _)| *n == name) => {
                Native::Zip(ZIPS.iter().position(|(n, _)| *n == name)?)
            }
            (_, 1) => Native::Unary(unary()?),
            (_, 2) => Native::Binary(binary()?),
            _ => return None,
        })
    }
}

/// An expression, lowered.
#[derive(Debug)]
enum Node {
    Const(V),
    Slot(usize),
    Array(Vec<Node>),
    Map(Vec<(Arc<str>, Node)>),
    /// A read through indices and properties: the base, then each step; whether every step
    /// is a property or a constant or variable index (walked without evaluating keys first).
    Chain(Box<Node>, Vec<Step>, bool),
    Bin(Op, Box<[Node; 2]>),
    Call(Native, Vec<Node>),
    And(Vec<Node>),
    Or(Vec<Node>),
    Block(Block),
}

/// One step of a chain: `[index]` or `.property`.
#[derive(Debug)]
enum Step {
    Index(Node),
    Prop(Arc<str>),
}

/// A statement, lowered.
#[derive(Debug)]
enum Ins {
    Noop,
    Expr(Node),
    Let(usize, Node),
    /// `place op= value` (`op` None: plain `=`); `steps` empty: the variable itself.
    Assign {
        slot: usize,
        steps: Vec<Step>,
        op: Option<Op>,
        value: Node,
    },
    /// An assignment Rhai refuses (to a constant): always Rhai's error.
    Refused,
    If(Node, Block, Block),
    /// `while cond {…}`; `loop {…}` has no condition.
    While(Option<Node>, Block),
    /// `do {…} while cond` (`until`: `do {…} until cond`).
    Do(Block, Node, bool),
    /// `for var in a..b` / `a..=b` (inclusive).
    ForRange(usize, Option<usize>, Node, Node, bool, Block),
    /// `for var in array`.
    ForEach(usize, Option<usize>, Node, Block),
    Break(Option<Node>),
    Continue,
    Return(Option<Node>),
    Block(Block),
}

type Block = Vec<Ins>;

/// A script body the fast path can run: its lowered statements and how many slots its
/// variables take (the first `FIXED.len() + PER_SAMPLE.len()` are those of `run.rs`).
#[derive(Debug)]
pub(super) struct Program {
    body: Block,
    slots: usize,
}

/// Slots of the variables given from outside, in `FIXED` then `PER_SAMPLE` order.
pub(super) const OUTSIDE: usize = FIXED.len() + PER_SAMPLE.len();
/// The slot of `state`, the only outside variable a script may change.
pub(super) const STATE_SLOT: usize = FIXED.len() - 1;

/// Why a script is left to Rhai (for tests and the docs).
type Unsupported = &'static str;

/// Compile-time scope: names visible now, innermost last, with their slot and constness.
struct Lowering<'a> {
    names: Vec<(&'a str, usize, bool)>,
    slots: usize,
    script_fns: Vec<(String, usize)>,
    /// The values of the fixed variables before `state` (they never change in a run).
    fixed: &'a [V],
}

impl Program {
    /// Lowers `ast`'s body, or says what keeps it in Rhai's interpreter.
    /// `fixed` holds the values of the [`FIXED`] variables before `state`: reads of their
    /// elements and properties (`p.zeta`, `u_limit[0]`) are folded to constants.
    pub(super) fn lower(ast: &AST, fixed: &[V]) -> Result<Program, Unsupported> {
        let mut l = Lowering {
            names: Vec::new(),
            slots: 0,
            fixed,
            script_fns: ast
                .iter_fn_def()
                .map(|f| (f.name.to_string(), f.params.len()))
                .collect(),
        };
        for (i, name) in FIXED.iter().chain(PER_SAMPLE.iter()).enumerate() {
            l.names.push((name, i, i != STATE_SLOT));
        }
        l.slots = OUTSIDE;
        let body = l.stmts(ast.statements())?;
        // Rhai's own limit is on variables alive at once; stay well inside it.
        if l.slots > engine::limits::VARIABLES / 2 {
            return Err("too many variables");
        }
        Ok(Program {
            body,
            slots: l.slots,
        })
    }

    /// Slots a frame needs.
    pub(super) fn slots(&self) -> usize {
        self.slots
    }

    /// Runs one sample in `frame` (its outside slots set): the body's value, or `None` to run
    /// this sample in Rhai instead (the frame is then undefined apart from its outside slots,
    /// which the caller restores).
    pub(super) fn run(&self, frame: &mut [V]) -> Option<V> {
        let mut ev = Eval { ops: 0 };
        match ev.block(&self.body, frame) {
            Ok(v) | Err(Stop::Return(v)) => Some(v),
            Err(Stop::Bail | Stop::Break(_) | Stop::Continue) => None,
        }
    }
}

impl<'a> Lowering<'a> {
    fn lookup(&self, name: &str) -> Result<(usize, bool), Unsupported> {
        self.names
            .iter()
            .rev()
            .find(|(n, ..)| *n == name)
            .map(|&(_, slot, constant)| (slot, constant))
            .ok_or("an undeclared variable")
    }

    fn declare(&mut self, name: &'a str, constant: bool) -> usize {
        let slot = self.slots;
        self.slots += 1;
        self.names.push((name, slot, constant));
        slot
    }

    /// Lowers a block in a scope of its own.
    fn block(&mut self, b: &'a StmtBlock) -> Result<Block, Unsupported> {
        let depth = self.names.len();
        let out = self.stmts(b.statements());
        self.names.truncate(depth);
        out
    }

    fn stmts(&mut self, s: &'a [Stmt]) -> Result<Block, Unsupported> {
        s.iter().map(|s| self.stmt(s)).collect()
    }

    fn stmt(&mut self, s: &'a Stmt) -> Result<Ins, Unsupported> {
        Ok(match s {
            Stmt::Noop(_) => Ins::Noop,
            Stmt::Expr(e) => Ins::Expr(self.expr(e)?),
            Stmt::FnCall(f, _) => Ins::Expr(self.call(f)?),
            Stmt::Block(b) => Ins::Block(self.block(b)?),
            Stmt::Var(x, flags, _) => {
                if flags.contains(ASTFlags::EXPORTED) {
                    return Err("export");
                }
                let value = self.expr(&x.1)?;
                let slot = self.declare(x.0.name.as_str(), flags.contains(ASTFlags::CONSTANT));
                Ins::Let(slot, value)
            }
            Stmt::Assignment(x) => {
                let (op_info, bin) = &**x;
                let op = if op_info.is_op_assignment() {
                    let (.., op_syntax) = op_info.get_op_assignment_info().ok_or("op")?;
                    Some(Op::of(op_syntax).ok_or("an op-assignment")?)
                } else {
                    None
                };
                let value = self.expr(&bin.rhs)?;
                let (base, steps) = match &bin.lhs {
                    Expr::Variable(..) => (&bin.lhs, Vec::new()),
                    Expr::Index(..) | Expr::Dot(..) => self.chain(&bin.lhs)?,
                    _ => return Err("an assignment target"),
                };
                let Expr::Variable(v, ..) = base else {
                    return Err("an assignment to a temporary");
                };
                let (slot, constant) = self.lookup(v.1.as_str())?;
                if constant {
                    Ins::Refused
                } else {
                    Ins::Assign {
                        slot,
                        steps,
                        op,
                        value,
                    }
                }
            }
            Stmt::If(x, _) => Ins::If(
                self.expr(&x.expr)?,
                self.block(&x.body)?,
                self.block(&x.branch)?,
            ),
            Stmt::While(x, _) => {
                let cond = match x.expr {
                    Expr::Unit(_) | Expr::BoolConstant(true, _) => None,
                    ref e => Some(self.expr(e)?),
                };
                Ins::While(cond, self.block(&x.body)?)
            }
            Stmt::Do(x, flags, _) => Ins::Do(
                self.block(&x.body)?,
                self.expr(&x.expr)?,
                flags.contains(ASTFlags::NEGATED),
            ),
            Stmt::For(x, _) => self.for_loop(x)?,
            Stmt::BreakLoop(e, flags, _) => {
                if flags.contains(ASTFlags::BREAK) {
                    Ins::Break(e.as_deref().map(|e| self.expr(e)).transpose()?)
                } else {
                    Ins::Continue
                }
            }
            Stmt::Return(e, flags, _) => {
                if flags.contains(ASTFlags::BREAK) {
                    return Err("throw");
                }
                Ins::Return(e.as_deref().map(|e| self.expr(e)).transpose()?)
            }
            _ => return Err("a statement kind (switch, try, …)"),
        })
    }

    fn for_loop(
        &mut self,
        x: &'a (rhai::Ident, Option<rhai::Ident>, rhai::FlowControl),
    ) -> Result<Ins, Unsupported> {
        let (var, counter, flow) = x;
        // The iterable is evaluated before the loop variables exist.
        let range = match &flow.expr {
            Expr::FnCall(f, _) if (f.name == ".." || f.name == "..=") && f.args.len() == 2 => {
                Some((
                    self.expr(&f.args[0])?,
                    self.expr(&f.args[1])?,
                    f.name == "..=",
                ))
            }
            Expr::DynamicConstant(d, _) if d.is::<std::ops::Range<INT>>() => {
                let r = d.clone().cast::<std::ops::Range<INT>>();
                Some((
                    Node::Const(V::Int(r.start)),
                    Node::Const(V::Int(r.end)),
                    false,
                ))
            }
            Expr::DynamicConstant(d, _) if d.is::<std::ops::RangeInclusive<INT>>() => {
                let r = d.clone().cast::<std::ops::RangeInclusive<INT>>();
                let (a, b) = (V::Int(*r.start()), V::Int(*r.end()));
                Some((Node::Const(a), Node::Const(b), true))
            }
            _ => None,
        };
        let items = match range {
            Some(_) => None,
            None => Some(self.expr(&flow.expr)?),
        };
        let depth = self.names.len();
        let counter = counter
            .as_ref()
            .map(|c| self.declare(c.name.as_str(), false));
        let slot = self.declare(var.name.as_str(), false);
        let body = self.block(&flow.body);
        self.names.truncate(depth);
        let body = body?;
        Ok(match (range, items) {
            (Some((a, b, inclusive)), _) => Ins::ForRange(slot, counter, a, b, inclusive, body),
            (None, Some(items)) => Ins::ForEach(slot, counter, items, body),
            (None, None) => unreachable!("one of the two is set"),
        })
    }

    fn exprs(&mut self, e: &'a [Expr]) -> Result<Vec<Node>, Unsupported> {
        e.iter().map(|e| self.expr(e)).collect()
    }

    fn expr(&mut self, e: &'a Expr) -> Result<Node, Unsupported> {
        Ok(match e {
            Expr::Unit(_) => Node::Const(V::Unit),
            Expr::BoolConstant(b, _) => Node::Const(V::Bool(*b)),
            Expr::IntegerConstant(i, _) => Node::Const(V::Int(*i)),
            Expr::FloatConstant(x, _) => Node::Const(V::Float(**x)),
            Expr::StringConstant(s, _) => Node::Const(V::Str(Arc::from(s.as_str()))),
            Expr::DynamicConstant(d, _) => {
                Node::Const(V::from_dynamic(d).ok_or("a constant of another type")?)
            }
            Expr::Array(items, _) => Node::Array(self.exprs(items)?),
            Expr::Map(x, _) => Node::Map(
                x.0.iter()
                    .map(|(k, v)| Ok((Arc::from(k.name.as_str()), self.expr(v)?)))
                    .collect::<Result<_, Unsupported>>()?,
            ),
            Expr::Variable(v, ..) => Node::Slot(self.lookup(v.1.as_str())?.0),
            Expr::Index(..) | Expr::Dot(..) => {
                let (base, steps) = self.chain(e)?;
                let simple = steps.iter().all(|s| match s {
                    Step::Prop(_) => true,
                    Step::Index(n) => matches!(n, Node::Const(_) | Node::Slot(_)),
                });
                let base = self.expr(base)?;
                match self.folded(&base, &steps) {
                    Some(v) => Node::Const(v),
                    None => Node::Chain(Box::new(base), steps, simple),
                }
            }
            Expr::FnCall(f, _) => self.call(f)?,
            Expr::And(items, _) => Node::And(self.exprs(items)?),
            Expr::Or(items, _) => Node::Or(self.exprs(items)?),
            Expr::Stmt(b) => Node::Block(self.block(b)?),
            _ => return Err("an expression kind (method call, closure, char, interpolation, …)"),
        })
    }

    /// The value of a chain into a fixed variable through properties and constant indices,
    /// `None` for any other chain or one that would fail (left to run time).
    fn folded(&self, base: &Node, steps: &[Step]) -> Option<V> {
        let Node::Slot(slot) = base else { return None };
        let mut at = self.fixed.get(*slot)?;
        for step in steps {
            at = match (at, step) {
                (V::Map(m), Step::Prop(p)) => m.get(p).unwrap_or(&V::Unit),
                (V::Arr(a), Step::Index(Node::Const(V::Int(i)))) => &a[index(*i, a.len()).ok()?],
                _ => return None,
            };
        }
        Some(at.clone())
    }

    /// A chain `base[i].p…`: Rhai nests it to the right (`Index { lhs: base, rhs: Index {
    /// lhs: i, rhs: … } }`); the BREAK flag on an `Index` marks its rhs as a whole index
    /// expression rather than the chain going on.
    fn chain(&mut self, e: &'a Expr) -> Result<(&'a Expr, Vec<Step>), Unsupported> {
        let mut steps = Vec::new();
        let (Expr::Index(x, flags, _) | Expr::Dot(x, flags, _)) = e else {
            unreachable!("called on a chain");
        };
        if flags.contains(ASTFlags::NEGATED) {
            return Err("an elvis operator");
        }
        let first_is_index = matches!(e, Expr::Index(..));
        self.steps(
            first_is_index,
            flags.contains(ASTFlags::BREAK),
            &x.rhs,
            &mut steps,
        )?;
        Ok((&x.lhs, steps))
    }

    fn steps(
        &mut self,
        is_index: bool,
        is_leaf: bool,
        e: &'a Expr,
        out: &mut Vec<Step>,
    ) -> Result<(), Unsupported> {
        let step = |l: &mut Self, e: &'a Expr| -> Result<Step, Unsupported> {
            if is_index {
                Ok(Step::Index(l.expr(e)?))
            } else if let Expr::Property(p, _) = e {
                Ok(Step::Prop(Arc::from(p.2.as_str())))
            } else {
                Err("a method call")
            }
        };
        match e {
            Expr::Index(x, flags, _) | Expr::Dot(x, flags, _) if !(is_index && is_leaf) => {
                if flags.contains(ASTFlags::NEGATED) {
                    return Err("an elvis operator");
                }
                out.push(step(self, &x.lhs)?);
                let next_is_index = matches!(e, Expr::Index(..));
                self.steps(next_is_index, flags.contains(ASTFlags::BREAK), &x.rhs, out)
            }
            _ => {
                out.push(step(self, e)?);
                Ok(())
            }
        }
    }

    fn call(&mut self, f: &'a FnCallExpr) -> Result<Node, Unsupported> {
        if f.capture_parent_scope {
            return Err("a call capturing its scope");
        }
        let arity = f.args.len();
        if self
            .script_fns
            .iter()
            .any(|(n, a)| n == f.name.as_str() && *a == arity)
        {
            return Err("a call of the script's own function");
        }
        let args = self.exprs(&f.args)?;
        if arity == 2 {
            if let Some(op) = Op::of(f.name.as_str()) {
                let [a, b]: [Node; 2] = args.try_into().expect("two arguments");
                return Ok(Node::Bin(op, Box::new([a, b])));
            }
        }
        let native = Native::of(f.name.as_str(), arity).ok_or("a function of Rhai's packages")?;
        Ok(Node::Call(native, args))
    }
}

/// The evaluator's state for one sample.
struct Eval {
    ops: u64,
}

/// Half of each limit: values, operations and variables near a limit go to Rhai, which
/// enforces its limits exactly.
const OPS_BAIL: u64 = MAX_OPERATIONS / 2;

impl Eval {
    fn tick(&mut self) -> Result<(), Stop> {
        self.ops += 1;
        if self.ops > OPS_BAIL {
            Err(Stop::Bail)
        } else {
            Ok(())
        }
    }

    fn block(&mut self, b: &[Ins], frame: &mut [V]) -> Out {
        let mut last = V::Unit;
        for s in b {
            last = self.ins(s, frame)?;
        }
        Ok(last)
    }

    fn bool_of(&mut self, n: &Node, frame: &mut [V]) -> Result<bool, Stop> {
        match self.expr(n, frame)? {
            V::Bool(b) => Ok(b),
            _ => Err(Stop::Bail),
        }
    }

    /// Runs a loop body: `Ok(None)` to go on, `Ok(Some(v))` when it breaks with v.
    fn body(&mut self, b: &[Ins], frame: &mut [V]) -> Result<Option<V>, Stop> {
        match self.block(b, frame) {
            Ok(_) | Err(Stop::Continue) => Ok(None),
            Err(Stop::Break(v)) => Ok(Some(v)),
            Err(e) => Err(e),
        }
    }

    fn ins(&mut self, s: &Ins, frame: &mut [V]) -> Out {
        self.tick()?;
        match s {
            Ins::Noop => Ok(V::Unit),
            Ins::Expr(e) => self.expr(e, frame),
            Ins::Let(slot, e) => {
                frame[*slot] = self.expr(e, frame)?;
                Ok(V::Unit)
            }
            Ins::Assign {
                slot,
                steps,
                op,
                value,
            } => {
                let value = self.expr(value, frame)?;
                self.assign(*slot, steps, *op, value, frame)?;
                Ok(V::Unit)
            }
            Ins::Refused => Err(Stop::Bail),
            Ins::If(c, then, otherwise) => {
                if self.bool_of(c, frame)? {
                    self.block(then, frame)
                } else {
                    self.block(otherwise, frame)
                }
            }
            Ins::While(..) | Ins::Do(..) | Ins::ForRange(..) | Ins::ForEach(..) => {
                self.looped(s, frame)
            }
            Ins::Break(e) => {
                let v = match e {
                    Some(e) => self.expr(e, frame)?,
                    None => V::Unit,
                };
                Err(Stop::Break(v))
            }
            Ins::Continue => Err(Stop::Continue),
            Ins::Return(e) => {
                let v = match e {
                    Some(e) => self.expr(e, frame)?,
                    None => V::Unit,
                };
                Err(Stop::Return(v))
            }
            Ins::Block(b) => self.block(b, frame),
        }
    }

    /// The loop statements.
    fn looped(&mut self, s: &Ins, frame: &mut [V]) -> Out {
        match s {
            Ins::While(cond, b) => loop {
                if let Some(c) = cond {
                    if !self.bool_of(c, frame)? {
                        break Ok(V::Unit);
                    }
                } else {
                    self.tick()?;
                }
                if let Some(v) = self.body(b, frame)? {
                    break Ok(v);
                }
            },
            // As in Rhai, `continue` in a `do` loop runs the body again without the test.
            Ins::Do(b, c, until) => loop {
                match self.block(b, frame) {
                    Ok(_) => {}
                    Err(Stop::Continue) => continue,
                    Err(Stop::Break(v)) => break Ok(v),
                    Err(e) => break Err(e),
                }
                if self.bool_of(c, frame)? == *until {
                    break Ok(V::Unit);
                }
            },
            Ins::ForRange(slot, counter, a, b, inclusive, body) => {
                let (V::Int(a), V::Int(b)) = (self.expr(a, frame)?, self.expr(b, frame)?) else {
                    return Err(Stop::Bail);
                };
                // A reversed range is left to Rhai's iterator.
                if a > b {
                    return Err(Stop::Bail);
                }
                let end = if *inclusive {
                    b.checked_add(1).ok_or(Stop::Bail)?
                } else {
                    b
                };
                for (n, i) in (a..end).enumerate() {
                    self.tick()?;
                    if let Some(c) = counter {
                        frame[*c] = V::Int(n as INT);
                    }
                    frame[*slot] = V::Int(i);
                    if let Some(v) = self.body(body, frame)? {
                        return Ok(v);
                    }
                }
                Ok(V::Unit)
            }
            Ins::ForEach(slot, counter, items, body) => {
                let V::Arr(items) = self.expr(items, frame)? else {
                    return Err(Stop::Bail);
                };
                for (n, item) in items.iter().enumerate() {
                    self.tick()?;
                    if let Some(c) = counter {
                        frame[*c] = V::Int(n as INT);
                    }
                    frame[*slot] = item.clone();
                    if let Some(v) = self.body(body, frame)? {
                        return Ok(v);
                    }
                }
                Ok(V::Unit)
            }
            _ => unreachable!("not a loop"),
        }
    }

    /// A read through a chain (see [`Node::Chain`]).
    fn chain(&mut self, base: &Node, steps: &[Step], simple: bool, frame: &mut [V]) -> Out {
        // Simple steps (the usual ones) are walked as they are; others' keys are
        // evaluated first.
        let keys = if simple {
            Keys::new()
        } else {
            self.keys(steps, frame)?
        };
        // A variable's value is read in place, a temporary one after it is made.
        let owned;
        let mut at = match base {
            Node::Slot(s) => &frame[*s],
            other => {
                owned = self.expr(other, frame)?;
                &owned
            }
        };
        for (n, step) in steps.iter().enumerate() {
            let key = if simple {
                match step {
                    Step::Prop(p) => KeyRef::Name(p),
                    Step::Index(Node::Const(v)) => KeyRef::of(v)?,
                    Step::Index(Node::Slot(s)) => KeyRef::of(&frame[*s])?,
                    Step::Index(_) => unreachable!("not simple"),
                }
            } else {
                match &keys[n] {
                    Key::At(i) => KeyRef::At(*i),
                    Key::Name(p) => KeyRef::Name(p),
                }
            };
            at = match (at, key) {
                (V::Arr(a), KeyRef::At(i)) => &a[index(i, a.len())?],
                (V::Map(m), KeyRef::Name(name)) => m.get(name).unwrap_or(&V::Unit),
                _ => return Err(Stop::Bail),
            };
        }
        Ok(at.clone())
    }

    /// A native call; the common arities on the stack without a collection's bookkeeping.
    fn call(&mut self, f: Native, args: &[Node], frame: &mut [V]) -> Out {
        match args {
            [a] => {
                let a = self.expr(a, frame)?;
                native(f, &[a])
            }
            [a, b] => {
                let (a, b) = (self.expr(a, frame)?, self.expr(b, frame)?);
                native(f, &[a, b])
            }
            [a, b, c] => {
                let (a, b) = (self.expr(a, frame)?, self.expr(b, frame)?);
                let c = self.expr(c, frame)?;
                native(f, &[a, b, c])
            }
            _ => {
                let args = args
                    .iter()
                    .map(|e| self.expr(e, frame))
                    .collect::<Result<SmallVec<[V; 7]>, _>>()?;
                native(f, &args)
            }
        }
        .ok_or(Stop::Bail)
    }

    /// The keys of a chain's steps, evaluated before the chain is walked.
    fn keys(&mut self, steps: &[Step], frame: &mut [V]) -> Result<Keys, Stop> {
        steps
            .iter()
            .map(|s| match s {
                Step::Prop(p) => Ok(Key::Name(p.clone())),
                Step::Index(e) => match self.expr(e, frame)? {
                    V::Int(i) => Ok(Key::At(i)),
                    V::Str(s) => Ok(Key::Name(s)),
                    _ => Err(Stop::Bail),
                },
            })
            .collect()
    }

    fn assign(
        &mut self,
        slot: usize,
        steps: &[Step],
        op: Option<Op>,
        value: V,
        frame: &mut [V],
    ) -> Result<(), Stop> {
        let keys = self.keys(steps, frame)?;
        self.tick()?;
        let container = matches!(value, V::Arr(_) | V::Map(_));
        let mut target = &mut frame[slot];
        let mut inserted = false;
        for (n, key) in keys.iter().enumerate() {
            let last = n + 1 == keys.len();
            target = match (target, key) {
                (V::Arr(a), Key::At(i)) => {
                    let i = index(*i, a.len())?;
                    &mut slice_mut(a)[i]
                }
                (V::Map(m), Key::Name(name)) => {
                    let m = Arc::make_mut(m);
                    if last && op.is_none() && !m.contains_key(name) {
                        inserted = true;
                        m.entry(name.clone()).or_insert(V::Unit)
                    } else {
                        m.get_mut(name).ok_or(Stop::Bail)?
                    }
                }
                _ => return Err(Stop::Bail),
            };
        }
        // Only a value larger than the one it replaces (or a new key) can break a limit.
        let grows =
            inserted || (container && sizes(&value).iter().zip(sizes(target)).any(|(n, o)| *n > o));
        *target = match op {
            None => value,
            // `int op= float` may change the variable's type in Rhai: left to it.
            Some(_) if matches!((&*target, &value), (V::Int(_), V::Float(_))) => {
                return Err(Stop::Bail)
            }
            Some(op) => binary(op, target, &value)?,
        };
        if grows {
            within_limits(&frame[slot])?;
        }
        Ok(())
    }

    fn expr(&mut self, n: &Node, frame: &mut [V]) -> Out {
        self.tick()?;
        match n {
            Node::Const(v) => Ok(v.clone()),
            Node::Slot(s) => Ok(frame[*s].clone()),
            Node::Array(items) => {
                let v = V::Arr(
                    items
                        .iter()
                        .map(|e| self.expr(e, frame))
                        .collect::<Result<_, _>>()?,
                );
                within_limits(&v)?;
                Ok(v)
            }
            Node::Map(entries) => {
                let mut m = BTreeMap::new();
                for (k, e) in entries {
                    m.insert(k.clone(), self.expr(e, frame)?);
                }
                let v = V::Map(Arc::new(m));
                within_limits(&v)?;
                Ok(v)
            }
            Node::Chain(base, steps, simple) => self.chain(base, steps, *simple, frame),
            Node::Bin(op, ab) => {
                let a = self.expr(&ab[0], frame)?;
                let b = self.expr(&ab[1], frame)?;
                binary(*op, &a, &b)
            }
            Node::Call(f, args) => self.call(*f, args, frame),
            Node::And(items) => {
                for e in items {
                    if !self.bool_of(e, frame)? {
                        return Ok(V::Bool(false));
                    }
                }
                Ok(V::Bool(true))
            }
            Node::Or(items) => {
                for e in items {
                    if self.bool_of(e, frame)? {
                        return Ok(V::Bool(true));
                    }
                }
                Ok(V::Bool(false))
            }
            Node::Block(b) => self.block(b, frame),
        }
    }
}

/// A chain's keys (a few: no allocation).
type Keys = SmallVec<[Key; 4]>;

/// A chain step's key.
enum Key {
    At(INT),
    Name(Arc<str>),
}

/// A chain step's key, borrowed.
#[derive(Clone, Copy)]
enum KeyRef<'a> {
    At(INT),
    Name(&'a str),
}

impl<'a> KeyRef<'a> {
    /// An index value as a key: an integer, or a string (a map's entry).
    fn of(v: &'a V) -> Result<Self, Stop> {
        match v {
            V::Int(i) => Ok(KeyRef::At(*i)),
            V::Str(s) => Ok(KeyRef::Name(s)),
            _ => Err(Stop::Bail),
        }
    }
}

/// Rhai's indexing: from the end for a negative index.
fn index(i: INT, len: usize) -> Result<usize, Stop> {
    let i = if i < 0 { len as INT + i } else { i };
    if (0..len as INT).contains(&i) {
        Ok(i as usize)
    } else {
        Err(Stop::Bail)
    }
}

/// A value's array elements, map entries and string bytes, nested ones included (what
/// Rhai's data limits count).
fn sizes(v: &V) -> [usize; 3] {
    fn count(v: &V, sizes: &mut [usize; 3]) {
        match v {
            V::Arr(a) => {
                sizes[0] += a.len();
                a.iter().for_each(|v| count(v, sizes));
            }
            V::Map(m) => {
                sizes[1] += m.len();
                m.values().for_each(|v| count(v, sizes));
            }
            V::Str(s) => sizes[2] += s.len(),
            _ => {}
        }
    }
    let mut out = [0; 3];
    count(v, &mut out);
    out
}

/// An array's elements to change, copied first if another value shares them.
fn slice_mut(a: &mut Arc<[V]>) -> &mut [V] {
    if Arc::get_mut(a).is_none() {
        *a = a.iter().cloned().collect();
    }
    Arc::get_mut(a).expect("just made unique")
}

/// Bails out when a value holds more than half of a data limit (Rhai checks them exactly).
fn within_limits(v: &V) -> Result<(), Stop> {
    let sizes = sizes(v);
    let limits = engine::limits::ARRAY_ELEMENTS / 2;
    let ok = sizes[0] <= limits
        && sizes[1] <= engine::limits::MAP_ENTRIES / 2
        && sizes[2] <= engine::limits::STRING_BYTES / 2;
    if ok {
        Ok(())
    } else {
        Err(Stop::Bail)
    }
}

/// Rhai's float comparison in its checked build: relative to the larger magnitude, with f64 ε.
fn compare(op: Op, x: f64, y: f64) -> bool {
    let max = if x * y == 0.0 {
        1.0
    } else {
        x.abs().max(y.abs())
    };
    if max == 0.0 {
        return matches!(op, Op::Eq | Op::Ge | Op::Le);
    }
    match op {
        Op::Eq => (x - y).abs() / max <= FLOAT::EPSILON,
        Op::Ne => (x - y).abs() / max > FLOAT::EPSILON,
        Op::Gt => (x - y) / max > FLOAT::EPSILON,
        Op::Ge => (x - y) / max > -FLOAT::EPSILON,
        Op::Lt => (y - x) / max > FLOAT::EPSILON,
        Op::Le => (y - x) / max > -FLOAT::EPSILON,
        _ => unreachable!("not a comparison"),
    }
}

/// A binary operator as Rhai's built-ins compute it; `Bail` where they fail or where the
/// types are not numbers (booleans and strings: `==`/`!=` only).
fn binary(op: Op, a: &V, b: &V) -> Out {
    use V::{Bool, Float, Int, Str};
    let v = match (a, b) {
        (Int(x), Int(y)) => {
            let (x, y) = (*x, *y);
            match op {
                Op::Add => Int(x.checked_add(y).ok_or(Stop::Bail)?),
                Op::Sub => Int(x.checked_sub(y).ok_or(Stop::Bail)?),
                Op::Mul => Int(x.checked_mul(y).ok_or(Stop::Bail)?),
                Op::Div => Int(x.checked_div(y).ok_or(Stop::Bail)?),
                Op::Rem => Int(x.checked_rem(y).ok_or(Stop::Bail)?),
                Op::Eq => Bool(x == y),
                Op::Ne => Bool(x != y),
                Op::Lt => Bool(x < y),
                Op::Le => Bool(x <= y),
                Op::Gt => Bool(x > y),
                Op::Ge => Bool(x >= y),
            }
        }
        (Float(_) | Int(_), Float(_) | Int(_)) => {
            let (x, y) = (a.number().expect("a number"), b.number().expect("a number"));
            match op {
                Op::Add => Float(x + y),
                Op::Sub => Float(x - y),
                Op::Mul => Float(x * y),
                Op::Div => Float(x / y),
                Op::Rem => Float(x % y),
                cmp => Bool(compare(cmp, x, y)),
            }
        }
        (Bool(x), Bool(y)) => match op {
            Op::Eq => Bool(x == y),
            Op::Ne => Bool(x != y),
            _ => return Err(Stop::Bail),
        },
        (Str(x), Str(y)) => match op {
            Op::Eq => Bool(x == y),
            Op::Ne => Bool(x != y),
            _ => return Err(Stop::Bail),
        },
        _ => return Err(Stop::Bail),
    };
    Ok(v)
}

/// An array of numbers, `None` otherwise.
fn floats(v: &V) -> Option<Floats> {
    let V::Arr(a) = v else { return None };
    let mut out = Floats::new();
    for x in a.iter() {
        out.push(x.number()?);
    }
    Some(out)
}

/// A matrix (rows of one length of numbers), `None` otherwise.
fn rows(v: &V) -> Option<Rows> {
    let V::Arr(m) = v else { return None };
    let mut data = Floats::new();
    let mut width = None;
    for r in m.iter() {
        let V::Arr(r) = r else { return None };
        if *width.get_or_insert(r.len()) != r.len() {
            return None;
        }
        for x in r.iter() {
            data.push(x.number()?);
        }
    }
    Some(Rows {
        count: m.len(),
        width: width?,
        data,
    })
}

fn float(v: &V) -> Option<f64> {
    match v {
        V::Float(x) => Some(*x),
        _ => None,
    }
}

/// A native call as Rhai resolves it: the engine's helpers take floats exactly (an integer
/// argument makes Rhai look elsewhere, so it is left to Rhai); `None` where the call fails
/// or is not one of these.
fn native(f: Native, a: &[V]) -> Option<V> {
    use V::{Bool, Float, Int};
    Some(match f {
        Native::Dot => Float(engine::dot_of(&floats(&a[0])?, &floats(&a[1])?).ok()?),
        Native::MatVec => {
            let v = floats(&a[1])?;
            V::float_array(&la::mat_vec(&rows(&a[0])?, &v).ok()?)
        }
        Native::MatTVec => V::float_array(&la::mat_t_vec(&rows(&a[0])?, &floats(&a[1])?).ok()?),
        Native::FrobeniusSq => Float(la::frobenius_sq(&rows(&a[0])?).ok()?),
        Native::Zip(i) => {
            let (name, op) = ZIPS[i];
            V::float_array(&la::zip(name, &floats(&a[0])?, &floats(&a[1])?, op).ok()?)
        }
        Native::VecScale => V::float_array(&la::scale(&floats(&a[0])?, float(&a[1])?)),
        Native::Outer => {
            let v = V::matrix(&la::outer(&floats(&a[0])?, &floats(&a[1])?));
            within_limits(&v).ok()?;
            v
        }
        Native::MatAdd => V::matrix(&la::mat_add(&rows(&a[0])?, &rows(&a[1])?).ok()?),
        Native::MatScale => V::matrix(&la::mat_scale(&rows(&a[0])?, float(&a[1])?)),
        Native::PjmReset => {
            let (Bool(enabled), Bool(learn_couplings)) = (&a[5], &a[6]) else {
                return None;
            };
            let rule = crate::control::ResetConfig {
                beta1: float(&a[2])?,
                beta2: float(&a[3])?,
                alpha: float(&a[4])?,
                enabled: *enabled,
                learn_couplings: *learn_couplings,
            };
            let (phi, resets) = la::pjm_reset(&rows(&a[0])?, &rows(&a[1])?, &rule).ok()?;
            let mut m = BTreeMap::new();
            m.insert(Arc::from("phi"), V::matrix(&phi));
            m.insert(Arc::from("resets"), Int(resets.into()));
            V::Map(Arc::new(m))
        }
        Native::Unary(f) => Float(f(float(&a[0])?)),
        Native::Binary(f) => Float(f(float(&a[0])?, float(&a[1])?)),
        Native::Clamp => Float(la::clamp(float(&a[0])?, float(&a[1])?, float(&a[2])?)),
        Native::Abs => match a[0] {
            Float(x) => Float(x.abs()),
            Int(i) => Int(i.checked_abs()?),
            _ => return None,
        },
        Native::Floor => Float(float(&a[0])?.floor()),
        Native::Ceiling => Float(float(&a[0])?.ceil()),
        Native::Round => Float(float(&a[0])?.round()),
        Native::Min | Native::Max => {
            // Rhai's logic package: min keeps x when x <= y, max when x >= y.
            let min = matches!(f, Native::Min);
            match (&a[0], &a[1]) {
                (Int(x), Int(y)) => Int(if (x <= y) == min || x == y { *x } else { *y }),
                (x, y) => {
                    let (x, y) = (x.number()?, y.number()?);
                    let keep_x = if min { x <= y } else { x >= y };
                    Float(if keep_x { x } else { y })
                }
            }
        }
        Native::Neg => match a[0] {
            Float(x) => Float(-x),
            Int(i) => Int(i.checked_neg()?),
            _ => return None,
        },
        Native::Plus => match a[0] {
            Float(_) | Int(_) => a[0].clone(),
            _ => return None,
        },
        Native::Not => match a[0] {
            Bool(b) => Bool(!b),
            _ => return None,
        },
    })
}
