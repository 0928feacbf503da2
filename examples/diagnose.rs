//! Dev diagnostics: `cargo run --example diagnose -- CONFIG.json...` prints, per controller,
//! MAD, actuator-limit shares, reverse-surge share and how close Φ̂ follows the true PJM.
use auvlab::core::config::Config;
use auvlab::core::sim::Simulation;

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[v.len() / 2]
}

fn main() {
    for path in std::env::args().skip(1) {
        let text = std::fs::read_to_string(&path).unwrap();
        let mut cfg = Config::from_json(&text).unwrap();
        cfg.simulation.true_pjm = true;
        let tau_max = cfg.plant.vehicle.tau_max;
        let ts = cfg.simulation.sample_time;
        let r = Simulation::new(&cfg).unwrap().run();
        println!("== {path}");
        for l in &r.lanes {
            let s = &l.series;
            let n = s.len();
            let mut sat = [0usize; 3];
            let mut rev = 0usize;
            let mut fwd = 0usize;
            let mut within = [0usize; 3];
            let mut after = 0usize;
            let mut rel = Vec::new();
            let mut est_d = [vec![], vec![], vec![]];
            let mut tru_d = [vec![], vec![], vec![]];
            for k in 0..n {
                for a in 0..3 {
                    if s.tau[k][a].abs() >= tau_max[a] * 0.999 {
                        sat[a] += 1;
                    }
                }
                if s.nu_ref[k][0] > 0.05 {
                    fwd += 1;
                    if s.tau[k][0] < 0.0 {
                        rev += 1;
                    }
                }
                if s.t[k] >= 30.0 {
                    after += 1;
                    let (e, t) = (&s.phi[k], &s.phi_true[k]);
                    let mut num = 0.0;
                    let mut den = 0.0;
                    for i in 0..9 {
                        num += (e[i] - t[i]).powi(2);
                        den += t[i].powi(2);
                    }
                    rel.push((num / den).sqrt());
                    for a in 0..3 {
                        let q = e[4 * a] / t[4 * a];
                        if (0.5..=2.0).contains(&q) {
                            within[a] += 1;
                        }
                        est_d[a].push(e[4 * a]);
                        tru_d[a].push(t[4 * a]);
                    }
                }
            }
            let pct = |c: usize, d: usize| 100.0 * c as f64 / d.max(1) as f64;
            let m = &l.metrics;
            println!(
                "{:7} MAD x/y/yaw {:7.3} {:7.3} {:7.2}  sat% {:5.1} {:5.1} {:5.1}  rev% {:5.1}  in2x% {:5.1} {:5.1} {:5.1}  relerr {:.3}  est {:.3} {:.3} {:.3} true {:.3} {:.3} {:.3} {}",
                l.controller.name(),
                m.x.mad, m.y.mad, m.yaw.mad,
                pct(sat[0], n), pct(sat[1], n), pct(sat[2], n),
                pct(rev, fwd),
                pct(within[0], after), pct(within[1], after), pct(within[2], after),
                median(rel),
                median(est_d[0].clone()), median(est_d[1].clone()), median(est_d[2].clone()),
                median(tru_d[0].clone()), median(tru_d[1].clone()), median(tru_d[2].clone()),
                l.diverged.as_ref().map(|d| format!("DIVERGED {d:?}")).unwrap_or_default()
            );
            let _ = ts;
        }
    }
}
