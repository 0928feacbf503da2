//! The fast path (`fast.rs`) against Rhai's interpreter, sample by sample: the same script,
//! fed the same inputs, must give the same inputs ū (bit for bit), the same failure text and
//! the same state, whether its samples run on the fast path or in the interpreter.

use proptest::prelude::*;

use super::fast::V;
use crate::control::controller::{BuildContext, Controller};
use crate::control::script::{ScriptController, ScriptSpec, TEMPLATES};
use crate::control::ControllersConfig;
use crate::plant::VehicleConfig;
use crate::Vec3;

/// Runs `source` for `samples` samples on both paths; returns the fast one for more checks.
fn both(source: &str, samples: usize) -> ScriptController {
    let p = ControllersConfig {
        scripts: vec![ScriptSpec {
            name: "probe".into(),
            source: source.into(),
            uses_observer: false,
        }],
        ..ControllersConfig::default()
    };
    let v = VehicleConfig::t_sea_i();
    let ctx = BuildContext {
        params: &p,
        // Limits far out: the outputs are compared before any clamp could make them equal.
        u_limit: Vec3::new(1e6, 1e5, 1e4),
        sample_time: 0.1,
        nu_scale: Vec3::repeat(1.0),
        tau_scale: Vec3::repeat(1.0),
        step_factors: Vec3::repeat(p.rho),
        nominal: &v,
        assumed_measurement_delay: 0,
        input_delay: 0,
        operating_speed: 0.5,
        sway_error_from_command: false,
    };
    let mut fast = ScriptController::with_fast_path(&ctx, 0, true);
    let mut slow = ScriptController::with_fast_path(&ctx, 0, false);
    assert!(!slow.uses_fast_path());
    for k in 0..samples {
        let t = k as f64 * 0.1;
        let x = Vec3::new(0.5 * (0.3 * t).sin(), 0.2 * (0.7 * t).cos(), -0.1 * t.sin());
        let refs: Vec<Vec3> = (1..=p.horizon_n)
            .map(|i| Vec3::new(0.6, 0.05 * (t + i as f64).sin(), 0.01 * i as f64))
            .collect();
        let (a, b) = (fast.step(&x, &refs), slow.step(&x, &refs));
        let bits = |u: Vec3| u.map(f64::to_bits);
        assert_eq!(bits(a), bits(b), "sample {k} of\n{source}");
        assert_eq!(fast.failure(), slow.failure(), "sample {k} of\n{source}");
        let pjm = |c: &ScriptController| c.pjm().map(|p| format!("{p:?}"));
        assert_eq!(pjm(&fast), pjm(&slow), "PJM at sample {k} of\n{source}");
        // Through V, whose Debug prints each float exactly (f64's shortest round trip).
        let state =
            |c: &ScriptController| format!("{:?}", c.state().map(|m| V::from_dynamic(&m.into())));
        assert_eq!(
            state(&fast),
            state(&slow),
            "state at sample {k} of\n{source}"
        );
        fast.commanded(&a);
        slow.commanded(&b);
    }
    fast
}

#[test]
fn the_templates_run_on_the_fast_path_and_agree_with_the_interpreter() {
    for (name, source) in TEMPLATES {
        let c = both(source, 300);
        assert!(c.uses_fast_path(), "{name}");
        // The partial template fails at its TODO; the others never leave the fast path.
        if name != "mfac_partial.rhai" {
            assert_eq!(c.interpreted_samples(), 0, "{name}");
        }
    }
}

/// Scripts that probe what could differ between the two paths: Rhai's float comparisons
/// (relative, with ε), integer and float arithmetic mixed, negative indices, loops with
/// counters and break values, maps, op-assignment, early return, block values, shadowing,
/// strings, NaN through the helpers.
const PROBES: [&str; 14] = [
    "let a = 0.1 + 0.2; let b = 0.3;
     [if a == b { 1.0 } else { 0.0 }, if a < b { 1.0 } else { 0.0 }, if a >= b { 1.0 } else { 0.0 }]",
    "let i = 3; let f = 2.5; [i + f, i / 2 + 0.0, (i % 2) * f - k]",
    "[x[-1], x[0] * refs[-1][2], refs[0][-3]]",
    "let s = 0.0; for (v, n) in x { s += v * n; }
     let m = 0; while m < 5 { m += 1; if m == 3 { continue; } s -= 0.01; }
     let b = loop { m -= 1; if m < 2 { break m * 2; } };
     let d = 0; do { d += 1; } until d >= 4;
     let e = 0; do { e += 1; if e < 3 { continue; } } while e < 0;
     [s, b + 0.0, d + e + 0.0]",
    "let r = for i in 0..=10 { if i * i > k { break i; } };
     [r + 0.0, 0.0, 0.0]",
    "if k == 0 { state.acc = 0.0; state.m = [[0.0, 1.0], [2.0, 3.0]]; }
     state.acc += x[0]; state.m[1][0] = t; state.count = k;
     [state.acc, state.m[1][0], state.m[0][1]]",
    "if k > 5 { return [1.0, 2.0, 3.0]; } let u = [0.5, 0.25, k + 0.0]; u;",
    "let a = 1.0; let a = a + 1.0; { let a = 10.0; } [a, { let b = a * 2.0; b }, -a]",
    "let mode = if p.estimator_disturbance == \"trend\" { 1.0 } else { 2.0 };
     [mode, if p.reset_enabled && !p.learn_couplings { 1.0 } else { 0.0 }, p.lambda]",
    "[min(x[0], 0.1), max(k, 2.5), abs(-x[1]) + floor(t) + round(x[2]) + min(3, k)]",
    "[clamp(x[0] / 0.0, -1.0, 1.0), clamp(0.0 / 0.0, -1.0, 1.0), 0.0]",
    "let big = 9223372036854775800; [0.0, (big + k) / 2 + 0.0, 0.0]",
    "let z = [0.0, 0.0, 0.0]; z[k % 3] = sqrt(t) + atan(x[0], x[1]) + pow(t, 1.5); z",
    "let phi = mat_scale(outer(x, refs[0]), 2.0);
     let r = pjm_reset(mat_add(phi, p.phi_init), p.phi_init, p.beta1, p.beta2, p.alpha, true, false);
     state.phi = r.phi; state.resets = r.resets;
     vec_add(mat_vec(r.phi, x), vec_scale(mat_t_vec(phi, x), frobenius_sq(phi)))",
];

#[test]
fn probes_agree_with_the_interpreter() {
    for source in PROBES {
        let c = both(source, 40);
        assert!(c.uses_fast_path(), "not lowered:\n{source}");
        // Only the ones that overflow or divide by zero on purpose leave the fast path.
        if !source.contains("big") && !source.contains("/ 0.0") {
            assert_eq!(c.interpreted_samples(), 0, "{source}");
        }
    }
}

#[test]
fn failures_and_doubts_go_to_the_interpreter_with_its_own_message() {
    // Each fails (or bails) at some sample; `both` checks the texts are the same.
    let failing = [
        "loop {}",
        "let a = [1.0]; loop { a += a; }",
        "x = [1.0, 2.0, 3.0]; x",
        "x + 1.0",
        "[x[5], 0.0, 0.0]",
        "let i = 9223372036854775807; [i + k + 0.0, 0.0, 0.0]",
        "[1.0 / k, 0.0, 0.0]",
        "[1 / k + 0.0, 0.0, 0.0]",
        "[0.0, 0.0]",
        "[t / 0.0, 0.0, 0.0]",
        "fn init(c) { #{ phi: c.p.phi_init } } if k == 3 { state.phi = 1.0; } [0.0, 0.0, 0.0]",
    ];
    for source in failing {
        let c = both(source, 8);
        assert!(c.failure().is_some(), "did not fail:\n{source}");
    }
    // Left to the interpreter whole: a method call, a function of its own.
    for source in [
        "[x.len() + 0.0, 0.0, 0.0]",
        "fn f(a) { a * 2.0 } [f(1.0), 0.0, 0.0]",
    ] {
        assert!(!both(source, 5).uses_fast_path(), "{source}");
    }
}

/// Random expressions over numbers: ints, floats (0, −0, tiny, huge, NaN through 0/0), the
/// inputs, every operator and comparison, `if`, min/max/abs.
fn expr() -> impl Strategy<Value = String> {
    let leaf = prop_oneof![
        (-4i64..5).prop_map(|i| i.to_string()),
        prop::sample::select(vec![
            "0.0",
            "-0.0",
            "1e-17",
            "0.1",
            "0.3",
            "2.5",
            "1e300",
            "-1e300",
            "(0.0 / 0.0)",
        ])
        .prop_map(str::to_string),
        prop::sample::select(vec![
            "x[0]",
            "x[1]",
            "x[2]",
            "refs[0][0]",
            "refs[1][2]",
            "t",
            "k"
        ])
        .prop_map(str::to_string),
    ];
    leaf.prop_recursive(4, 24, 3, |inner| {
        let op = prop::sample::select(vec!["+", "-", "*", "/", "%"]);
        let cmp = prop::sample::select(vec!["==", "!=", "<", "<=", ">", ">="]);
        let f = prop::sample::select(vec!["min", "max"]);
        prop_oneof![
            (inner.clone(), op, inner.clone()).prop_map(|(a, o, b)| format!("({a} {o} {b})")),
            (
                inner.clone(),
                cmp,
                inner.clone(),
                inner.clone(),
                inner.clone()
            )
                .prop_map(|(a, c, b, y, n)| format!("(if {a} {c} {b} {{ {y} }} else {{ {n} }})")),
            (f, inner.clone(), inner.clone()).prop_map(|(f, a, b)| format!("{f}({a}, {b})")),
            inner.clone().prop_map(|a| format!("abs({a})")),
            inner.prop_map(|a| format!("-({a})")),
        ]
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn random_arithmetic_agrees_with_the_interpreter(a in expr(), b in expr(), c in expr()) {
        // Kept in the state, which is compared unclamped (the output is clamped to the limits).
        let source = format!("state.v = [{a}, {b}, {c}]; [0.0, 0.0, 0.0]");
        both(&source, 12);
    }
}
