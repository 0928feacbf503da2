//! Issue 16, item 5: 10,000 seeded random configs (mutations of the presets: numbers at and
//! past their edges, wrong types, missing and unknown keys, random trajectories) through
//! `Config::from_json` and a shortened run. Each is accepted and runs to the end (or reports
//! a divergence), or is refused with a message that names the field; none panics.

use auvlab::core::config::Config;
use auvlab::core::sim::Simulation;
use auvlab::core::trajectory::Preset;
use serde_json::{json, Value};

/// A small deterministic generator (SplitMix64), so that a failing case can be replayed.
struct Gen(u64);

impl Gen {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Every leaf of `v` as a JSON pointer.
fn leaves(v: &Value, at: String, out: &mut Vec<String>) {
    match v {
        Value::Object(m) => m
            .iter()
            .for_each(|(k, x)| leaves(x, format!("{at}/{k}"), out)),
        Value::Array(a) => a
            .iter()
            .enumerate()
            .for_each(|(i, x)| leaves(x, format!("{at}/{i}"), out)),
        _ => out.push(at),
    }
}

/// Every object of `v` as a JSON pointer.
fn objects(v: &Value, at: String, out: &mut Vec<String>) {
    match v {
        Value::Object(m) => {
            out.push(at.clone());
            m.iter()
                .for_each(|(k, x)| objects(x, format!("{at}/{k}"), out));
        }
        Value::Array(a) => a
            .iter()
            .enumerate()
            .for_each(|(i, x)| objects(x, format!("{at}/{i}"), out)),
        _ => {}
    }
}

fn odd_value(g: &mut Gen) -> Value {
    match g.below(16) {
        0 => json!(0),
        1 => json!(-1),
        2 => json!(1e-300),
        3 => json!(1e300),
        4 => json!(-1e300),
        5 => json!(1e9),
        6 => json!(u64::MAX),
        7 => json!("NaN"),
        8 => json!(true),
        9 => Value::Null,
        10 => json!([]),
        11 => json!({}),
        12 => json!(0.5),
        13 => json!(-0.0),
        14 => json!(2.0),
        _ => json!(20.0 * g.unit() - 10.0),
    }
}

fn random_trajectory(g: &mut Gen) -> Value {
    let n = g.below(7);
    let mut t = 0.0;
    let points: Vec<Value> = (0..n)
        .map(|_| {
            // Mostly increasing times, sometimes not.
            t += if g.below(8) == 0 { -5.0 } else { 50.0 * g.unit() };
            let scale = [1.0, 100.0, 1e6][g.below(3)];
            json!({"t": t, "x": scale * (2.0 * g.unit() - 1.0), "y": scale * (2.0 * g.unit() - 1.0)})
        })
        .collect();
    json!({ "waypoints": points })
}

/// Mutates `v`; returns the top-level keys it touched.
fn mutate(v: &mut Value, g: &mut Gen) -> Vec<String> {
    let top = |p: &str| p.split('/').nth(1).unwrap_or("").to_string();
    let mut touched = Vec::new();
    for _ in 0..1 + g.below(3) {
        match g.below(10) {
            0..=5 => {
                let mut ls = Vec::new();
                leaves(v, String::new(), &mut ls);
                let p = &ls[g.below(ls.len())];
                let leaf = v.pointer_mut(p).unwrap();
                // Half of the time a plausible change (the number × 0.5 … 2), else an odd value.
                *leaf = match leaf.as_f64() {
                    Some(x) if g.below(2) == 0 => json!(x * (0.5 + 1.5 * g.unit())),
                    _ => odd_value(g),
                };
                touched.push(top(p));
            }
            6 => {
                let mut os = Vec::new();
                objects(v, String::new(), &mut os);
                let p = &os[g.below(os.len())];
                if let Some(Value::Object(m)) = v.pointer_mut(p) {
                    if let Some(k) = m.keys().nth(g.below(m.len().max(1))).cloned() {
                        m.remove(&k);
                        touched.push(if p.is_empty() { k } else { top(p) });
                    }
                }
            }
            7 => {
                let mut os = Vec::new();
                objects(v, String::new(), &mut os);
                let p = &os[g.below(os.len())];
                if let Some(Value::Object(m)) = v.pointer_mut(p) {
                    m.insert("no_such_key".into(), json!(1));
                    touched.push(if p.is_empty() {
                        "no_such_key".into()
                    } else {
                        top(p)
                    });
                }
            }
            _ => {
                v["trajectory"] = random_trajectory(g);
                touched.push("trajectory".into());
            }
        }
    }
    touched
}

#[test]
fn ten_thousand_random_configs_are_run_or_refused_with_the_field_named() {
    let presets = [
        Config::preset(Preset::Comb),
        Config::preset(Preset::Hexagon),
    ];
    let bases: Vec<Value> = presets
        .iter()
        .map(|c| serde_json::from_str(&c.to_json()).unwrap())
        .collect();
    let mut g = Gen(16);
    let (mut accepted, mut refused) = (0, 0);
    for case in 0..10_000 {
        let mut v = bases[case % 2].clone();
        let touched = mutate(&mut v, &mut g);
        let text = v.to_string();
        let outcome = std::panic::catch_unwind(|| match Config::from_json(&text) {
            Ok(mut cfg) => {
                // A short run: at most 30 samples of whatever sample time it has.
                let short = cfg.duration().min(30.0 * cfg.simulation.sample_time);
                cfg.simulation.duration = Some(short);
                if let Ok(sim) = Simulation::with_recording(&cfg, false) {
                    for l in sim.run().lanes {
                        let m = l.metrics;
                        assert!(
                            l.diverged.is_some() || (m.x.mad.is_finite() && m.y.mad.is_finite()),
                            "{}: non-finite metrics without a divergence",
                            l.controller
                        );
                    }
                }
                Ok(())
            }
            Err(e) => Err(e.to_string()),
        });
        match outcome {
            Err(_) => panic!("case {case} panicked; config: {text}"),
            Ok(Ok(())) => accepted += 1,
            Ok(Err(msg)) => {
                refused += 1;
                assert!(
                    touched.iter().any(|k| msg.contains(k.as_str())),
                    "case {case}: the message {msg:?} names none of {touched:?}; config: {text}"
                );
            }
        }
    }
    // Both outcomes are exercised.
    assert!(
        accepted > 1000 && refused > 1000,
        "{accepted} accepted, {refused} refused"
    );
}
