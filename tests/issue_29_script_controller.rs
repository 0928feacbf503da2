//! Issue 29: script controllers. The MFAC template reproduces the built-in MFAC; hostile
//! scripts end their own lane with a clear error and nothing else; configs carry the scripts
//! and check them with the error's line and column.

use auvlab::core::config::{Config, ControllerKind};
use auvlab::core::control::script::{self, ScriptSpec};
use auvlab::core::control::Enabled;
use auvlab::core::sim::Simulation;
use auvlab::core::trajectory::Preset;
use auvlab::core::{RunResult, ValidConfig};

/// `preset` with the built-in MFAC and `source` as script 1 (named "Mine").
fn with_script(preset: Preset, source: &str) -> Config {
    let mut cfg = Config::preset(preset);
    cfg.controllers.scripts = vec![ScriptSpec {
        name: "Mine".into(),
        source: source.into(),
        uses_observer: false,
    }];
    cfg.controllers.enabled = Enabled::only(&[ControllerKind::Mfac, ControllerKind::Script1]);
    cfg
}

fn run(cfg: &Config) -> RunResult {
    Simulation::new(cfg).expect("a valid config").run()
}

/// Largest |a − b| over every number of two JSON values of the same shape.
fn max_difference(a: &serde_json::Value, b: &serde_json::Value) -> f64 {
    use serde_json::Value as V;
    match (a, b) {
        (V::Number(x), V::Number(y)) => (x.as_f64().unwrap() - y.as_f64().unwrap()).abs(),
        (V::Array(x), V::Array(y)) if x.len() == y.len() => x
            .iter()
            .zip(y)
            .map(|(x, y)| max_difference(x, y))
            .fold(0.0, f64::max),
        (V::Object(x), V::Object(y)) if x.len() == y.len() => x
            .iter()
            .map(|(k, v)| max_difference(v, &y[k]))
            .fold(0.0, f64::max),
        (x, y) if x == y => 0.0,
        _ => f64::INFINITY,
    }
}

#[test]
fn the_mfac_template_reproduces_the_built_in_mfac_on_both_presets() {
    for preset in [Preset::Comb, Preset::Hexagon] {
        let mut cfg = with_script(preset, script::MFAC_TEMPLATE);
        cfg.recording.true_pjm = true;
        let r = run(&cfg);
        let builtin = r.lane(ControllerKind::Mfac).unwrap();
        let mine = r.lane(ControllerKind::Script1).unwrap();
        assert_eq!(mine.diverged, None, "{preset:?}");
        let a = serde_json::to_value(builtin.metrics).unwrap();
        let b = serde_json::to_value(mine.metrics).unwrap();
        let diff = max_difference(&a, &b);
        println!("{preset:?}: largest metric difference {diff:e}");
        assert!(diff <= 1e-9, "{preset:?}: {diff}\n{a}\n{b}");
        // The same numbers operation for operation: the paths and Φ̂ agree bit for bit.
        assert_eq!(builtin.series.eta, mine.series.eta, "{preset:?}");
        assert_eq!(builtin.series.phi, mine.series.phi, "{preset:?}");
        assert_eq!(builtin.series.f_d, mine.series.f_d, "{preset:?}");
        assert_eq!(builtin.series.resets, mine.series.resets, "{preset:?}");
    }
}

#[test]
fn a_script_controller_has_its_name_colour_and_lane() {
    let cfg = with_script(Preset::Comb, script::template("pi.rhai").unwrap());
    assert_eq!(cfg.controllers.name_of(ControllerKind::Script1), "Mine");
    assert_eq!(cfg.controllers.name_of(ControllerKind::Script2), "Script 2");
    assert_eq!(cfg.controllers.name_of(ControllerKind::Mfac), "MFAC");
    assert_eq!(
        ControllerKind::from_key("script1"),
        Some(ControllerKind::Script1)
    );
    let mut short = cfg.clone();
    short.simulation.duration = Some(60.0);
    let r = run(&short);
    let lane = r.lane(ControllerKind::Script1).unwrap();
    assert_eq!(lane.diverged, None);
    assert_eq!(lane.series.len(), 601);
    // A PI that has no PJM records none.
    assert!(lane.series.phi.is_empty());
    assert!(lane.metrics.x.mad.is_finite());
    // The figures' legends name it by its script's name too.
    let svg = auvlab::figures::outputs_svg(&r);
    assert!(
        svg.contains(">Mine<"),
        "the outputs figure does not name the script"
    );
    assert!(!svg.contains("Script 1"));
}

#[test]
fn configs_without_scripts_serialise_as_before_and_scripts_round_trip() {
    let plain = serde_json::to_value(Config::preset(Preset::Comb)).unwrap();
    let c = &plain["controllers"];
    assert!(c.get("scripts").is_none());
    assert!(c["enabled"].get("script1").is_none());
    let cfg = with_script(Preset::Hexagon, script::MFAC_TEMPLATE);
    let text = serde_json::to_string(&cfg).unwrap();
    let back = ValidConfig::from_json(&text).unwrap();
    assert_eq!(back.config(), &cfg);
    assert!(text.contains("\"script1\":true"));
}

#[test]
fn a_parse_error_is_a_config_error_with_line_and_column() {
    let err = script::check_source("let a = 1;\nlet b = (a + ;\n").unwrap_err();
    assert_eq!(err.line, Some(2));
    assert!(err.column.is_some(), "{err}");
    // An undeclared variable is found when the script is checked, not at sample 3000.
    let err = script::check_source("let a = 1;\n[a, b, 0.0]").unwrap_err();
    assert_eq!((err.line, err.column), (Some(2), Some(5)), "{err}");
    let cfg = with_script(Preset::Comb, "[0.0, 0.0,\n");
    let msg = ValidConfig::new(cfg).unwrap_err().to_string();
    assert!(msg.contains("controllers.scripts[0].source"), "{msg}");
    assert!(msg.contains("line 2"), "{msg}");
    // `**` (the platform's powf) is off; pow is libm's.
    assert!(script::check_source("2.0 ** 0.5").is_err());
    assert!(script::check_source("let y = pow(2.0, 0.5); [y, 0, 0]").is_ok());
}

#[test]
fn bad_script_entries_and_switches_are_named() {
    let mut cfg = with_script(Preset::Comb, "[0.0, 0.0, 0.0]");
    cfg.controllers.scripts[0].name = "MFAC".into();
    cfg.controllers.scripts[0].source = "x".repeat(script::MAX_SOURCE_BYTES + 1);
    cfg.controllers.enabled.set(ControllerKind::Script3, true);
    let msg = ValidConfig::new(cfg).unwrap_err().to_string();
    assert!(msg.contains("controllers.scripts[0].name"), "{msg}");
    assert!(
        msg.contains("controllers.scripts[0].source = 65537 bytes"),
        "{msg}"
    );
    assert!(msg.contains("controllers.enabled.script3"), "{msg}");
    let mut four = with_script(Preset::Comb, "[0.0, 0.0, 0.0]");
    four.controllers.scripts = vec![ScriptSpec::default(); 4];
    let msg = ValidConfig::new(four).unwrap_err().to_string();
    assert!(msg.contains("at most 3 scripts"), "{msg}");
}

/// Runs `source` as script 1 beside the built-in MFAC for 20 s: the script's lane must stop
/// with an error containing `expected`, the MFAC lane must finish.
fn fails_with(source: &str, expected: &str) -> String {
    let mut cfg = with_script(Preset::Comb, source);
    cfg.simulation.duration = Some(20.0);
    ValidConfig::check(&cfg).unwrap_or_else(|e| panic!("{e}"));
    let r = run(&cfg);
    let mfac = r.lane(ControllerKind::Mfac).unwrap();
    assert_eq!(mfac.diverged, None);
    assert_eq!(mfac.series.len(), 201);
    let lane = r.lane(ControllerKind::Script1).unwrap();
    let d = lane.diverged.as_ref().expect("the script's lane stopped");
    let text = d.to_string();
    assert!(text.contains("script controller 'Mine'"), "{text}");
    assert!(text.contains(expected), "{text}");
    text
}

#[test]
fn hostile_scripts_end_their_own_lane_with_a_clear_error() {
    let endless = fails_with("loop { }", "operation limit reached");
    assert!(endless.contains("runtime error at sample 0"), "{endless}");
    // Late failures keep the samples before them.
    let late = fails_with(
        "if k == 30 { let a = []; a.pad(1000000, 0.0); }\n[0.0, 0.0, 0.0]",
        "runtime error at sample 30",
    );
    assert!(late.contains("over its limit"), "{late}");
    assert!(late.contains("stopped at t = 3.0 s"), "{late}");
    // Growing the state a little every sample until the limit.
    fails_with(
        "if k == 0 { state.a = []; }\nstate.a.pad(state.a.len() + 100, 1.0);\n[0.0, 0.0, 0.0]",
        "over its limit",
    );
    fails_with(
        "let s = \"x\"; for i in 0..20 { s += s; }\n[0.0, 0.0, 0.0]",
        "over its limit",
    );
    fails_with(
        "fn deep(n) { deep(n + 1) }\ndeep(0)",
        "call depth limit reached",
    );
    fails_with("[0.0, 1.0 / 0.0, 0.0]", "is not finite");
    fails_with("let z = 0.0; [z / z, 0.0, 0.0]", "[0] = NaN is not finite");
    fails_with("[1.0, 2.0]", "got 2 elements");
    fails_with("42", "must be an array of three numbers, got a i64");
    fails_with("[1.0, \"a\", 0.0]", "[1] must be a number");
    fails_with("let a = 1 / 0; [0.0, 0.0, 0.0]", "line 1");
    fails_with(
        "fn init(c) { 3 }\n[0.0, 0.0, 0.0]",
        "init must return an object map",
    );
    fails_with(
        "fn init(c) { #{ phi: c.p.phi_init } }\nstate.phi = 1;\n[0.0, 0.0, 0.0]",
        "state.phi must be a 3×3 array",
    );
    // The native helpers refuse wrong shapes with an error, never a panic.
    fails_with("mat_vec([1.0], [1.0])", "mat_vec: a matrix row is a");
    fails_with("mat_t_vec([[1.0], [2.0, 3.0]], [1.0, 2.0])", "not a matrix");
    fails_with("dot([], [])", "dot: lengths 0 and 0");
    fails_with("vec_add([1.0], [1.0, 2.0])", "vec_add: lengths 1 and 2");
    fails_with("frobenius_sq([[]]) + clamp(1.0, 2.0, 0.0); 7", "got a i64");
    let text = fails_with("let m = #{}; m.x.y = 1; [0.0, 0.0, 0.0]", "line 1");
    assert!(text.contains("runtime error at sample 0"), "{text}");
}

#[test]
fn a_script_has_no_clock_files_or_modules() {
    for source in [
        "timestamp()",
        "import \"std\" as s; [0.0, 0.0, 0.0]",
        "eval(\"1\")",
    ] {
        let bad = script::check_source(source).is_err() || {
            let cfg = with_script(Preset::Comb, source);
            let mut cfg = cfg;
            cfg.simulation.duration = Some(1.0);
            run(&cfg)
                .lane(ControllerKind::Script1)
                .unwrap()
                .diverged
                .is_some()
        };
        assert!(bad, "{source} ran");
    }
}

#[test]
fn the_same_script_config_gives_bit_identical_results() {
    let mut cfg = with_script(Preset::Hexagon, script::MFAC_TEMPLATE);
    cfg.simulation.duration = Some(60.0);
    cfg.sensors.noise_std = [0.1, 0.1, 1.0, 0.01, 0.01, 0.5];
    cfg.controllers.scripts.push(ScriptSpec {
        name: "Trig".into(),
        source: "[0.1 * sin(t) + 0.05 * exp(-t) + pow(0.5, t), atan(x[1], 1.0), 0.1 * tanh(x[2])]"
            .into(),
        uses_observer: true,
    });
    cfg.controllers.enabled.set(ControllerKind::Script2, true);
    let a = run(&cfg);
    assert_eq!(a, run(&cfg));
    assert_eq!(a.lanes.len(), 3);
    assert!(a.lanes.iter().all(|l| l.diverged.is_none()));
    // The observer's lane records the rule weights; the script with uses_observer has them.
    assert!(!a
        .lane(ControllerKind::Script2)
        .unwrap()
        .series
        .weights
        .is_empty());
}

#[test]
fn every_template_parses_and_the_partial_one_runs() {
    for (name, source) in script::TEMPLATES {
        script::check_source(source).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
    let partial = script::template("mfac_partial.rhai").unwrap();
    assert!(partial.contains("TODO"));
    let mut cfg = with_script(Preset::Comb, partial);
    cfg.simulation.duration = Some(10.0);
    assert!(run(&cfg)
        .lane(ControllerKind::Script1)
        .unwrap()
        .diverged
        .is_none());
}

/// Lesson 9 starts with the partial template beside the built-in MFAC; its answer tells the
/// student the law is not eq 34 yet, and once it is (the full template), that it is.
#[test]
fn lesson_9_sets_the_exercise_and_its_answer_compares_with_the_built_in() {
    let lessons = auvlab::lessons::built_in().unwrap();
    let lesson = lessons.iter().find(|l| l.id == 9).expect("lesson 9");
    assert_eq!(lesson.tab, "script");
    let cfg = lesson.config().unwrap();
    let partial = script::template("mfac_partial.rhai").unwrap();
    assert_eq!(cfg.controllers.scripts[0].source, partial);
    assert_eq!(cfg.controllers.scripts[0].name, "My MFAC");
    assert!(cfg.controllers.enabled.includes(ControllerKind::Script1));
    assert!(cfg.controllers.enabled.includes(ControllerKind::Mfac));
    let unfinished = lesson.answer(&run(&cfg)).unwrap();
    assert!(
        unfinished.contains("larger than MFAC's") || unfinished.contains("stopped early"),
        "{unfinished}"
    );
    let mut done = cfg.clone();
    done.controllers.scripts[0].source = script::MFAC_TEMPLATE.into();
    let finished = lesson.answer(&run(&done)).unwrap();
    for phrase in ["larger than", "smaller than", "stopped early"] {
        assert!(!finished.contains(phrase), "{finished}");
    }
    println!("unfinished: {unfinished}\nfinished: {finished}");
}

/// The editor's help (assets/controllers/interface.txt) is the README's, verbatim: one
/// source of truth for what a law can see and do.
#[test]
fn the_readme_quotes_the_editors_help() {
    let readme = std::fs::read_to_string("README.md").unwrap();
    // Quoted inside a list item: each line indented by two spaces.
    let quoted: String = script::INTERFACE_HELP
        .lines()
        .map(|l| format!("  {l}\n"))
        .collect();
    assert!(
        readme.contains(&quoted),
        "README.md must quote assets/controllers/interface.txt verbatim (in a text block)"
    );
}

/// The matrix helpers the MFAC template uses compute what they say and refuse wrong shapes
/// with a message (a runtime error at that sample, never a panic).
#[test]
fn the_matrix_helpers_compute_and_refuse_wrong_shapes() {
    // outer, mat_add, mat_scale: a bᵀ, A + B, s A; pjm_reset puts back an element out of
    // its bounds (φ_11 = 5 ≥ αβ₁) and keeps one within them.
    let ok = r#"
        let m = mat_add(mat_scale(outer([1.0, 2.0], [3.0, 4.0]), 2.0), [[1.0, 1.0], [1.0, 1.0]]);
        if m != [[7.0, 9.0], [13.0, 17.0]] { throw "outer/mat_add/mat_scale: " + m; }
        let phi1 = p.phi_init;
        let phi = phi1;
        phi[0][0] = 5.0;
        let r = pjm_reset(phi, phi1, p.beta1, p.beta2, p.alpha, true, false);
        if r.phi != phi1 || r.resets != 1 { throw "pjm_reset: " + r; }
        [0.0, 0.0, 0.0]
    "#;
    let mut cfg = with_script(Preset::Comb, ok);
    cfg.simulation.duration = Some(2.0);
    let r = run(&cfg);
    assert_eq!(r.lane(ControllerKind::Script1).unwrap().diverged, None);
    fails_with(
        "pjm_reset([[1.0]], p.phi_init, p.beta1, p.beta2, p.alpha, true, false)",
        "pjm_reset: a 3×3 matrix is needed, got 1×1",
    );
    fails_with(
        "mat_add([[1.0, 2.0]], [[1.0]]); [0.0, 0.0, 0.0]",
        "mat_add: matrices of different sizes",
    );
    fails_with("mat_scale([1.0], 2.0)", "mat_scale: a matrix row is a");
}
