//! Benchmarks (run with `cargo bench`): one full comb run (420 s at T_s = 0.1 s, all three
//! controllers) with and without recording the time series, the hexagon run, and the
//! observer's LMI design (Theorem 2).
//! Prints the median and minimum of repeated runs; the README quotes these numbers.

use std::hint::black_box;
use std::time::Instant;

use auvlab::core::batch::{Axis, SweepParam, SweepSpec};
use auvlab::core::config::{Config, ControllerKind};
use auvlab::core::control::Enabled;
use auvlab::core::sim::{Recording, RunResult, Simulation};
use auvlab::core::trajectory::Preset;
use auvlab::core::valid::ValidConfig;

fn time_runs(name: &str, reps: usize, mut f: impl FnMut()) {
    // Warm up caches and the branch predictor.
    for _ in 0..3 {
        f();
    }
    let mut ms: Vec<f64> = (0..reps)
        .map(|_| {
            let t0 = Instant::now();
            f();
            t0.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    ms.sort_by(f64::total_cmp);
    println!(
        "{name:<48} median {:>7.3} ms   min {:>7.3} ms   ({reps} runs)",
        ms[ms.len() / 2],
        ms[0]
    );
}

/// Theorem 2's LMI design for the default premise box (issue 27: ≤ 50 ms in wasm), alone
/// and inside the observer's construction, and the design of the other preset's box.
fn lmi_design(reps: usize) {
    use auvlab::core::observer::lmi;
    use auvlab::core::stability::build_observer;
    for preset in [Preset::Comb, Preset::Hexagon] {
        let cfg = Config::preset(preset);
        let (models, c) = build_observer(&cfg).certificate_models();
        time_runs(
            &format!("{preset:?}: observer LMI design (a = 0.7)"),
            reps,
            || {
                black_box(lmi::design(black_box(&models), &c, cfg.observer.decay_rate).unwrap());
            },
        );
    }
    let mut cfg = Config::default();
    cfg.observer.gains = auvlab::core::observer::ObserverGains::Lmi;
    time_runs("AuvObserver::new with the LMI design", reps, || {
        black_box(build_observer(black_box(&cfg)));
    });
}

/// The run a λ slider drag in the dashboard starts on every frame (`app::runner::Runner`):
/// the comb preset checked once more ([`ValidConfig`]), without the true Jacobian (no panel
/// showing it is open), recording the time series into the buffers of the previous frame's
/// result. λ moves a little from run to run, as under a dragging hand.
/// `cargo bench --bench simulation -- drag` runs this entry alone; under callgrind, collect
/// only inside [`drag_run`] (`--toggle-collect='*drag_run*'`) and divide by its calls.
fn drag_runs(reps: usize) {
    let base = Config::preset(Preset::Comb);
    let mut previous = None;
    let mut frame = 0usize;
    time_runs(
        "Comb: the dashboard's drag run (series, recycled)",
        reps,
        || {
            frame += 1;
            let mut cfg = base.clone();
            cfg.controllers.lambda = base.controllers.lambda * (1.0 + 0.01 * (frame % 10) as f64);
            previous = Some(drag_run(black_box(&cfg), previous.take()));
        },
    );
}

/// One drag frame's run of `cfg`, into the buffers of `previous` when there is one.
#[inline(never)]
fn drag_run(cfg: &Config, previous: Option<RunResult>) -> RunResult {
    let valid = ValidConfig::new(cfg.clone())
        .expect("the comb preset is valid")
        .with_true_pjm(false);
    let recording = match previous {
        Some(old) => Recording::Into(Box::new(old)),
        None => Recording::Series,
    };
    black_box(Simulation::start(&valid, recording).run())
}

/// Whole runs of both presets, then (not in the quick mode) a sweep and an ablation study on
/// every core.
fn whole_runs(reps: usize, quick: bool) {
    for preset in [Preset::Comb, Preset::Hexagon] {
        let cfg = Config::preset(preset);
        time_runs(
            &format!("{preset:?}: 3 controllers, metrics only"),
            reps,
            || {
                let r = Simulation::with_recording(black_box(&cfg), false)
                    .unwrap()
                    .run();
                black_box(r);
            },
        );
        time_runs(
            &format!("{preset:?}: 3 controllers, full time series"),
            reps,
            || {
                let r = Simulation::new(black_box(&cfg)).unwrap().run();
                black_box(r);
            },
        );
        // What the desktop dashboard does on every parameter change.
        let mut previous = None;
        time_runs(
            &format!("{preset:?}: 3 controllers, series, buffers reused"),
            reps,
            || {
                let sim = match previous.take() {
                    Some(old) => Simulation::recycling(black_box(&cfg), old),
                    None => Simulation::new(black_box(&cfg)),
                };
                previous = Some(black_box(sim.unwrap().run()));
            },
        );
    }
    // A 1,000-run sweep of scenario 1 (three controllers per run) on every core, through the
    // executor the CLI and the dashboard use (rayon's global pool).
    if !quick {
        let base = Config::preset(Preset::Comb);
        let spec = SweepSpec {
            x: Axis {
                param: SweepParam::Delay,
                from: 0.0,
                to: 2.0,
                steps: 40,
            },
            y: Axis {
                param: SweepParam::Lambda,
                from: 0.1,
                to: 3.0,
                steps: 25,
            },
        };
        // Five sweeps: the machine's noise is a few per cent, so report median and best.
        let mut secs: Vec<f64> = (0..5)
            .map(|_| {
                let t0 = Instant::now();
                let r = auvlab::cli::run_parallel(spec.runs(), None, |i| spec.run(&base, i));
                black_box(r.unwrap());
                t0.elapsed().as_secs_f64()
            })
            .collect();
        secs.sort_by(f64::total_cmp);
        println!(
            "{:<48} median {:>7.2} s   min {:>7.2} s   (5 sweeps on {} threads)",
            "Sweep of 1000 comb runs (3 controllers each)",
            secs[2],
            secs[0],
            rayon::current_num_threads()
        );
        // `auvlab ablation --runs 20`: every variant on both scenarios.
        use auvlab::core::ablation;
        let nb = auvlab::core::batch::Neighbourhood { runs: 20, seed: 1 };
        let mut secs: Vec<f64> = (0..5)
            .map(|_| {
                let t0 = Instant::now();
                let r = auvlab::cli::run_parallel(ablation::job_count(20), None, |i| {
                    let (v, sc, k) = ablation::job(i, 20);
                    ablation::run_one(&ablation::VARIANTS[v], ablation::SCENARIOS[sc], &nb, k)
                });
                black_box(r.unwrap());
                t0.elapsed().as_secs_f64()
            })
            .collect();
        secs.sort_by(f64::total_cmp);
        println!(
            "{:<48} median {:>7.2} s   min {:>7.2} s   (5 studies on {} threads)",
            "Ablation study, 20 runs (12 variants, 2 scen.)",
            secs[2],
            secs[0],
            rayon::current_num_threads()
        );
    }
}

fn main() {
    // `cargo test --benches` runs this with --bench absent; keep that quick.
    let quick = !std::env::args().any(|a| a == "--bench");
    let reps = if quick { 3 } else { 50 };
    // `cargo bench --bench simulation -- script`: the script controller's entries only.
    let script_only = std::env::args().any(|a| a == "script");
    // `cargo bench --bench simulation -- drag`: the dashboard's drag run only.
    let drag_only = std::env::args().any(|a| a == "drag");
    if !script_only && !drag_only {
        lmi_design(reps);
    }
    // `cargo bench --bench simulation -- lmi`: the LMI design only.
    if std::env::args().any(|a| a == "lmi") {
        return;
    }
    if !script_only {
        drag_runs(reps);
    }
    if drag_only {
        return;
    }
    if !script_only {
        whole_runs(reps, quick);
    }
    let mut one = Config::preset(Preset::Comb);
    for kind in ControllerKind::ALL
        .into_iter()
        .filter(|k| !k.is_script() && (!script_only || *k == ControllerKind::Mfac))
    {
        let name = kind.name();
        one.controllers.enabled = Enabled::only(&[kind]);
        time_runs(&format!("Comb: {name} alone, metrics only"), reps, || {
            black_box(
                Simulation::with_recording(black_box(&one), false)
                    .unwrap()
                    .run(),
            );
        });
    }
    // Issue 29: MFAC written as a script (the template), for the interpreter's cost.
    one.controllers.scripts = vec![auvlab::core::control::script::ScriptSpec {
        name: "MFAC script".into(),
        source: auvlab::core::control::script::MFAC_TEMPLATE.into(),
        uses_observer: false,
    }];
    one.controllers.enabled = Enabled::only(&[ControllerKind::Script1]);
    time_runs("Comb: MFAC as a script alone, metrics only", reps, || {
        black_box(
            Simulation::with_recording(black_box(&one), false)
                .unwrap()
                .run(),
        );
    });
}
