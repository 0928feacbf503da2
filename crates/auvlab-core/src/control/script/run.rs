//! The script controller itself: a compiled script, its scope (the persisting `state` and the
//! fixed variables) and what one sample does.

use std::sync::Arc;

use rhai::{Array, Dynamic, Engine, Map, Scope, AST, FLOAT, INT};

use super::engine::{self, FIXED};
use super::fast::{self, Program, V};
use crate::control::controller::{BuildContext, Controller, PjmView};
use crate::control::{ControllersConfig, ResetMask};
use crate::{Mat3, Vec3};

/// A control law written as a script (see [`super`] for what it sees). Clones share the
/// engine and the compiled script.
#[derive(Clone)]
pub struct ScriptController {
    name: String,
    engine: Arc<Engine>,
    ast: Option<Arc<AST>>,
    /// The [`FIXED`] variables; per-sample ones are pushed after them and rewound.
    scope: Scope<'static>,
    horizon: usize,
    u_limit: Vec3,
    ts: f64,
    k: usize,
    u_prev: Vec3,
    /// Whether `state.phi` is its PJM (decided by the initial state).
    has_pjm: bool,
    pjm: Option<PjmView>,
    failure: Option<String>,
    /// The body lowered for the fast path (the script module's *Determinism and cost*),
    /// `None` where it stays in Rhai.
    fast: Option<Arc<Program>>,
    /// The fast path's variables; while it runs, `state` lives here (slot of `state` in
    /// [`FIXED`]), not in `scope`.
    frame: Vec<V>,
    /// Samples the fast path handed to Rhai.
    interpreted_samples: usize,
}

impl std::fmt::Debug for ScriptController {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ScriptController")
            .field("name", &self.name)
            .field("k", &self.k)
            .field("failure", &self.failure)
            .finish_non_exhaustive()
    }
}

fn vec_dyn(v: &Vec3) -> Dynamic {
    Dynamic::from_array(v.iter().map(|&c| Dynamic::from_float(c)).collect())
}

fn mat_dyn(m: &Mat3) -> Dynamic {
    Dynamic::from_array(
        (0..3)
            .map(|r| vec_dyn(&Vec3::new(m[(r, 0)], m[(r, 1)], m[(r, 2)])))
            .collect(),
    )
}

/// The parameters a script sees as `p` (see the module docs).
fn params_map(p: &ControllersConfig, step_factors: &Vec3) -> Dynamic {
    let mut m = Map::new();
    let mut put = |k: &str, v: Dynamic| {
        m.insert(k.into(), v);
    };
    put("lambda", p.lambda.into());
    put("mu", p.mu.into());
    put("zeta", p.zeta.into());
    put("rho", vec_dyn(step_factors));
    put("phi_init", mat_dyn(&p.phi_init_matrix()));
    put("beta1", p.reset.beta1.into());
    put("beta2", p.reset.beta2.into());
    put("alpha", p.reset.alpha.into());
    put("reset_enabled", p.reset.enabled.into());
    put("learn_couplings", p.reset.learn_couplings.into());
    let disturbance = match p.estimator_disturbance {
        crate::control::pjm::EstimatorDisturbance::Trend => "trend",
        crate::control::pjm::EstimatorDisturbance::Eq12 => "eq12",
    };
    put("estimator_disturbance", disturbance.into());
    put("horizon_n", (p.horizon_n as INT).into());
    put("horizon_nu", (p.horizon_nu as INT).into());
    put("nominal_pjm", p.normalisation.nominal_pjm.into());
    Dynamic::from_map(m)
}

/// A number (float or integer) as f64.
fn number(d: &Dynamic) -> Option<f64> {
    d.as_float()
        .ok()
        .or_else(|| d.as_int().ok().map(|i| i as FLOAT))
}

/// Three finite numbers, or why not (`what` names the value in the message).
fn three(d: &Dynamic, what: &str) -> Result<Vec3, String> {
    three_labelled(d, &|| what.to_string())
}

/// [`three`] with the value's name made only for a message.
fn three_labelled(d: &Dynamic, label: &dyn Fn() -> String) -> Result<Vec3, String> {
    let arr = d.as_array_ref().map_err(|_| {
        format!(
            "{} must be an array of three numbers, got a {}",
            label(),
            d.type_name()
        )
    })?;
    if arr.len() != 3 {
        return Err(format!(
            "{} must be an array of three numbers, got {} elements",
            label(),
            arr.len()
        ));
    }
    let mut v = Vec3::zeros();
    for (i, e) in arr.iter().enumerate() {
        let x = number(e)
            .ok_or_else(|| format!("{}[{i}] must be a number, got a {}", label(), e.type_name()))?;
        if !x.is_finite() {
            return Err(format!("{}[{i}] = {x} is not finite", label()));
        }
        v[i] = x;
    }
    Ok(v)
}

/// A 3×3 array of finite numbers (row-major), or why not.
fn three_by_three(d: &Dynamic, what: &str) -> Result<Mat3, String> {
    let arr = d
        .as_array_ref()
        .map_err(|_| format!("{what} must be a 3×3 array, got a {}", d.type_name()))?;
    if arr.len() != 3 {
        return Err(format!(
            "{what} must be a 3×3 array, got {} rows",
            arr.len()
        ));
    }
    let mut m = Mat3::zeros();
    for (r, row) in arr.iter().enumerate() {
        // The row's label is made only on failure: this runs every sample.
        let v = three_labelled(row, &|| format!("{what}[{r}]"))?;
        for c in 0..3 {
            m[(r, c)] = v[c];
        }
    }
    Ok(m)
}

/// The PJM view a state map exposes (module docs), `None` without `phi`.
fn pjm_of(state: &Map) -> Result<Option<PjmView>, String> {
    let Some(phi) = state.get("phi") else {
        return Ok(None);
    };
    let phi = three_by_three(phi, "state.phi")?;
    let phi_pred = match state.get("phi_pred") {
        Some(d) => three_by_three(d, "state.phi_pred")?,
        None => phi,
    };
    let f_d = match state.get("f_d") {
        Some(d) => three(d, "state.f_d")?,
        None => Vec3::zeros(),
    };
    let resets = match state.get("resets") {
        Some(d) => d
            .as_int()
            .ok()
            .and_then(|i| ResetMask::try_from(i).ok())
            .filter(|&i| i < 1 << 9)
            .ok_or("state.resets must be an integer in 0..512")?,
        None => 0,
    };
    Ok(Some(PjmView {
        phi,
        phi_pred,
        f_d,
        resets,
    }))
}

impl ScriptController {
    /// The script of slot `slot` (0-based, `controllers.scripts[slot]`) for one lane. It
    /// compiles the script and runs its `init`; if either fails (a config that was checked
    /// only fails in `init`), the controller reports the failure at its first sample.
    pub fn new(ctx: &BuildContext, slot: usize) -> Self {
        Self::with_fast_path(ctx, slot, true)
    }

    /// [`Self::new`], with the fast path (the script module's *Determinism and cost*) or,
    /// `fast` false, every sample in
    /// Rhai's interpreter: the reference the fast path is tested against.
    pub fn with_fast_path(ctx: &BuildContext, slot: usize, fast: bool) -> Self {
        let spec = ctx.params.scripts.get(slot);
        let name = super::name_in(ctx.params, slot).to_string();
        let engine = Arc::new(engine::engine());
        let horizon = ctx.params.horizon_n.clamp(1, crate::control::MAX_N);
        let mut scope = Scope::new();
        let fixed: [Dynamic; 5] = [
            ctx.sample_time.into(),
            vec_dyn(&ctx.u_limit),
            vec_dyn(&ctx.nu_scale),
            vec_dyn(&ctx.tau_scale),
            params_map(ctx.params, &ctx.step_factors),
        ];
        let mut init_ctx = Map::new();
        for (name, value) in FIXED.iter().zip(&fixed) {
            scope.push_constant_dynamic(*name, value.clone());
            init_ctx.insert((*name).into(), value.clone());
        }
        init_ctx.insert("n".into(), (horizon as INT).into());
        let mut c = Self {
            name,
            engine,
            ast: None,
            scope,
            horizon,
            u_limit: ctx.u_limit,
            ts: ctx.sample_time,
            k: 0,
            u_prev: Vec3::zeros(),
            has_pjm: false,
            pjm: None,
            failure: None,
            fast: None,
            frame: Vec::new(),
            interpreted_samples: 0,
        };
        let source = spec.map_or("", |s| s.source.as_str());
        let started = engine::compile(&c.engine, source)
            .map_err(|e| format!("script error at {e}"))
            .and_then(|ast| c.start(ast, init_ctx));
        if let Err(msg) = started {
            c.fail_with(msg);
        } else if fast {
            c.start_fast_path();
        }
        c
    }

    /// Lowers the body for the fast path and moves the fixed variables into its frame; a
    /// script it cannot take (or whose state holds a type it does not carry) stays in Rhai.
    fn start_fast_path(&mut self) {
        let fixed: Option<Vec<V>> = FIXED
            .iter()
            .map(|name| self.scope.get(name).and_then(V::from_dynamic))
            .collect();
        let Some(fixed) = fixed else { return };
        let lowered = self
            .ast
            .as_deref()
            .map(|ast| Program::lower(ast, &fixed[..fast::STATE_SLOT]));
        let Some(Ok(program)) = lowered else { return };
        let mut frame = fixed;
        frame.resize(program.slots(), V::Unit);
        self.frame = frame;
        self.fast = Some(Arc::new(program));
    }

    /// Whether its samples run on the fast path (the script module's *Determinism and
    /// cost*) rather than in Rhai's
    /// interpreter (a script the fast path cannot take runs in the interpreter throughout).
    pub fn uses_fast_path(&self) -> bool {
        self.fast.is_some()
    }

    /// How many samples so far ran in Rhai's interpreter although the fast path was on
    /// (the fast path hands a sample over on any doubt; see the script module's
    /// *Determinism and cost*).
    pub fn interpreted_samples(&self) -> usize {
        self.interpreted_samples
    }

    /// Runs `init` (if the script has one) into `state` and reads its PJM view.
    fn start(&mut self, ast: AST, init_ctx: Map) -> Result<(), String> {
        let has_init = ast
            .iter_functions()
            .any(|f| f.name == "init" && f.params.len() == 1);
        let state = if has_init {
            let opts = rhai::CallFnOptions::new().eval_ast(false);
            let mut scope = Scope::new();
            let out = self
                .engine
                .call_fn_with_options::<Dynamic>(
                    opts,
                    &mut scope,
                    &ast,
                    "init",
                    (Dynamic::from_map(init_ctx),),
                )
                .map_err(|e| format!("runtime error in init: {}", engine::runtime_message(e)))?;
            if !out.is_map() {
                return Err(format!(
                    "init must return an object map (the initial state), got a {}",
                    out.type_name()
                ));
            }
            out
        } else {
            Dynamic::from_map(Map::new())
        };
        self.pjm = pjm_of(&state.as_map_ref().expect("checked above"))?;
        self.has_pjm = self.pjm.is_some();
        // `state` is the last fixed variable, and the only one the script may change.
        self.scope.push_dynamic("state", state);
        self.ast = Some(Arc::new(ast));
        Ok(())
    }

    /// Its name (the script's, or "Script 1" etc.).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The current `state` map of the script (for views that show a script's memory).
    pub fn state(&self) -> Option<Map> {
        if self.fast.is_some() {
            return self.frame[fast::STATE_SLOT].to_dynamic().try_cast::<Map>();
        }
        self.scope
            .get("state")
            .and_then(|d| d.clone().try_cast::<Map>())
    }

    fn fail_with(&mut self, msg: String) {
        self.failure = Some(format!("script controller '{}': {msg}", self.name));
    }

    /// One sample of the script: ū(k) or the error text. On the fast path unless it hands
    /// the sample over, then in Rhai with the state as the sample found it.
    fn run(&mut self, x: &Vec3, refs: &[Vec3]) -> Result<Vec3, String> {
        let Some(program) = self.fast.clone() else {
            return self.interpret(x, refs);
        };
        let state = self.frame[fast::STATE_SLOT].clone();
        let f = &mut self.frame;
        let base = FIXED.len();
        f[base] = V::Int(self.k as rhai::INT);
        f[base + 1] = V::Float(self.k as FLOAT * self.ts);
        set_vec(&mut f[base + 2], x);
        set_refs(&mut f[base + 3], refs);
        set_vec(&mut f[base + 4], &self.u_prev);
        if let Some(out) = program.run(f) {
            if let (Some(u), Some(pjm)) = (three_v(&out), self.pjm_fast()) {
                self.pjm = pjm;
                return Ok(u.zip_map(&self.u_limit, |v, lim| v.clamp(-lim, lim)));
            }
            // A malformed output or state: Rhai's run below gives the message.
        }
        self.interpreted_samples += 1;
        self.scope.set_value("state", state.to_dynamic());
        let out = self.interpret(x, refs);
        let state = self.scope.get("state").and_then(V::from_dynamic);
        match state {
            Some(state) => self.frame[fast::STATE_SLOT] = state,
            // The script put a value in its state the fast path does not carry.
            None => self.fast = None,
        }
        out
    }

    /// The PJM view of the fast path's state, `Some(None)` without one; `None` when the
    /// state is malformed (Rhai's run then says how).
    fn pjm_fast(&self) -> Option<Option<PjmView>> {
        if !self.has_pjm {
            return Some(None);
        }
        let V::Map(state) = &self.frame[fast::STATE_SLOT] else {
            return None;
        };
        let phi = mat3_v(state.get("phi")?)?;
        let phi_pred = match state.get("phi_pred") {
            Some(m) => mat3_v(m)?,
            None => phi,
        };
        let f_d = match state.get("f_d") {
            Some(v) => three_v(v)?,
            None => Vec3::zeros(),
        };
        let resets = match state.get("resets") {
            Some(V::Int(i)) => ResetMask::try_from(*i).ok().filter(|&i| i < 1 << 9)?,
            Some(_) => return None,
            None => 0,
        };
        Some(Some(PjmView {
            phi,
            phi_pred,
            f_d,
            resets,
        }))
    }

    /// One sample in Rhai's interpreter.
    fn interpret(&mut self, x: &Vec3, refs: &[Vec3]) -> Result<Vec3, String> {
        let ast = self.ast.clone().ok_or("the script did not start")?;
        let base = self.scope.len();
        let k = self.k;
        self.scope
            .push_constant("k", k as INT)
            .push_constant("t", k as FLOAT * self.ts)
            .push_constant_dynamic("x", vec_dyn(x))
            .push_constant_dynamic("refs", refs.iter().map(vec_dyn).collect::<Array>().into())
            .push_constant_dynamic("u_prev", vec_dyn(&self.u_prev));
        let out = self
            .engine
            .eval_ast_with_scope::<Dynamic>(&mut self.scope, &ast);
        self.scope.rewind(base);
        let out = out.map_err(engine::runtime_message)?;
        let u = three(&out, "the returned input")?;
        if self.has_pjm {
            let state = self.scope.get("state").ok_or("state was removed")?;
            let map = state.as_map_ref().map_err(|_| {
                format!("state must stay an object map, got a {}", state.type_name())
            })?;
            self.pjm = Some(pjm_of(&map)?.ok_or("state.phi was removed")?);
        }
        Ok(u.zip_map(&self.u_limit, |v, lim| v.clamp(-lim, lim)))
    }
}

fn vec_v(v: &Vec3) -> V {
    V::Arr(v.iter().map(|&c| V::Float(c)).collect())
}

/// `*slot = vec_v(v)`, in place when the last sample's array is no longer shared.
fn set_vec(slot: &mut V, v: &Vec3) {
    if let V::Arr(a) = slot {
        if let Some(a @ [_, _, _]) = Arc::get_mut(a) {
            for (e, &c) in a.iter_mut().zip(v.iter()) {
                *e = V::Float(c);
            }
            return;
        }
    }
    *slot = vec_v(v);
}

/// `*slot` = the references as an array of arrays, in place where it can be (as [`set_vec`]).
fn set_refs(slot: &mut V, refs: &[Vec3]) {
    if let V::Arr(a) = slot {
        if let Some(a) = Arc::get_mut(a).filter(|a| a.len() == refs.len()) {
            for (e, r) in a.iter_mut().zip(refs) {
                set_vec(e, r);
            }
            return;
        }
    }
    *slot = V::Arr(refs.iter().map(vec_v).collect());
}

/// Three finite numbers, `None` otherwise (what [`three`] accepts).
fn three_v(v: &V) -> Option<Vec3> {
    let V::Arr(a) = v else { return None };
    if a.len() != 3 {
        return None;
    }
    let mut out = Vec3::zeros();
    for (o, e) in out.iter_mut().zip(a.iter()) {
        *o = match e {
            V::Float(x) => *x,
            V::Int(i) => *i as FLOAT,
            _ => return None,
        };
        if !o.is_finite() {
            return None;
        }
    }
    Some(out)
}

/// A 3×3 array of finite numbers, `None` otherwise (what [`three_by_three`] accepts).
fn mat3_v(v: &V) -> Option<Mat3> {
    let V::Arr(rows) = v else { return None };
    if rows.len() != 3 {
        return None;
    }
    let mut m = Mat3::zeros();
    for (r, row) in rows.iter().enumerate() {
        let row = three_v(row)?;
        for c in 0..3 {
            m[(r, c)] = row[c];
        }
    }
    Some(m)
}

impl Controller for ScriptController {
    fn horizon(&self) -> usize {
        self.horizon
    }

    fn step(&mut self, x: &Vec3, refs: &[Vec3]) -> Vec3 {
        if self.failure.is_some() {
            return Vec3::zeros();
        }
        let u = match self.run(x, refs) {
            Ok(u) => u,
            Err(msg) => {
                self.fail_with(format!("runtime error at sample {}: {msg}", self.k));
                Vec3::zeros()
            }
        };
        self.k += 1;
        u
    }

    fn pjm(&self) -> Option<PjmView> {
        self.pjm
    }

    fn commanded(&mut self, u: &Vec3) {
        self.u_prev = *u;
    }

    fn failure(&self) -> Option<&str> {
        self.failure.as_deref()
    }
}
