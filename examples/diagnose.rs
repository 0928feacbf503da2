//! What a control reviewer looks at, for any configs: per controller MAD, the share of
//! samples at each actuator limit, input reversals per minute, how far Φ̂ is from the plant's
//! true Jacobian, and the nominal loops' poles without and through the delay (Stability tab). The README's scan of the
//! output scale c (*Defaults and where they come from*) was made with it:
//!
//! ```text
//! cargo run --release --example diagnose -- [--c 0.05,0.1,0.2,0.5,1] CONFIG.json…
//! ```
//!
//! With `--c`, each config is also run with `controllers.normalisation.nominal_pjm` = c,
//! Φ̂(1) = c·I and the reset bounds c/10, 3c, c/2 (the default rule at another c).
use auvlab::core::config::Config;
use auvlab::core::sim::Simulation;
use auvlab::core::stability::{delayed_loops, nominal_axis_poles, theorem1};

fn with_scale(cfg: &Config, c: f64) -> Config {
    let mut cfg = cfg.clone();
    let p = &mut cfg.controllers;
    p.normalisation.nominal_pjm = c;
    p.phi_init = [[c, 0.0, 0.0], [0.0, c, 0.0], [0.0, 0.0, c]];
    p.reset.beta1 = 0.1 * c;
    p.reset.beta2 = 0.5 * c;
    cfg
}

fn report(label: &str, cfg: &Config) {
    let mut cfg = cfg.clone();
    cfg.recording.true_pjm = true;
    let r = match Simulation::new(&cfg) {
        Ok(s) => s.run(),
        Err(e) => {
            eprintln!("{label}: {e}");
            return;
        }
    };
    println!("== {label}");
    let poles = nominal_axis_poles(&cfg);
    let fmt = |p: &auvlab::core::stability::AxisPole| format!("{:.3}/{:.2}", p.modulus, p.damping);
    println!(
        "   nominal poles |z|/ζ surge, sway, yaw: eq 34 {} {} {}; eq 23 {} {} {}",
        fmt(&poles[0].0),
        fmt(&poles[1].0),
        fmt(&poles[2].0),
        fmt(&poles[0].1),
        fmt(&poles[1].1),
        fmt(&poles[2].1)
    );
    for l in delayed_loops(&cfg) {
        println!(
            "   {:7} through {} samples of delay: largest |z| surge, sway, yaw {:.3} {:.3} {:.3}",
            l.controller.name(),
            l.delay_samples,
            l.radius[0],
            l.radius[1],
            l.radius[2]
        );
    }
    for l in &r.lanes {
        let m = &l.metrics;
        let pct = |v: f64| 100.0 * v;
        let w = m.pjm_within_factor2.unwrap_or([f64::NAN; 3]);
        println!(
            "   {:7} MAD x/y/yaw {:7.3} {:7.3} {:6.2}  at limit % {:5.1} {:5.1} {:5.1}  reversals/min {:5.1} {:5.1} {:5.1}  Φ̂ within 2× % {:5.1} {:5.1} {:5.1}  rel. error {:.3}{}",
            l.controller.name(),
            m.x.mad,
            m.y.mad,
            m.yaw.mad,
            pct(m.saturated_fraction[0]),
            pct(m.saturated_fraction[1]),
            pct(m.saturated_fraction[2]),
            m.input_reversals_per_min[0],
            m.input_reversals_per_min[1],
            m.input_reversals_per_min[2],
            pct(w[0]),
            pct(w[1]),
            pct(w[2]),
            m.pjm_rel_error.unwrap_or(f64::NAN),
            l.diverged
                .as_ref()
                .map(|d| format!("  DIVERGED: {d}"))
                .unwrap_or_default()
        );
        for c in theorem1(&cfg, Some(l)) {
            if c.name.contains("true Jacobian") {
                println!("           {}", c.detail);
            }
        }
    }
}

fn main() {
    let mut scales: Vec<f64> = Vec::new();
    let mut args = std::env::args().skip(1).peekable();
    let mut paths = Vec::new();
    while let Some(a) = args.next() {
        if a == "--c" {
            let list = args.next().unwrap_or_default();
            scales = list
                .split(',')
                .filter_map(|v| v.trim().parse().ok())
                .collect();
        } else {
            paths.push(a);
        }
    }
    for path in paths {
        let cfg = match std::fs::read_to_string(&path)
            .map_err(|e| e.to_string())
            .and_then(|t| Config::from_json(&t).map_err(|e| e.to_string()))
        {
            Ok(c) => c,
            Err(e) => {
                eprintln!("{path}: {e}");
                continue;
            }
        };
        if scales.is_empty() {
            report(&path, &cfg);
        }
        for c in &scales {
            report(&format!("{path} at c = {c}"), &with_scale(&cfg, *c));
        }
    }
}
