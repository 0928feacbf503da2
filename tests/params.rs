//! The parameter table (issue 15): every number of a config has exactly one entry, every
//! slider offers only values the validation accepts, and the README lists the table as it is.

use auvlab::core::batch::SweepParam;
use auvlab::core::config::Config;
use auvlab::core::current::CurrentVariation;
use auvlab::core::params::{self, Bounds};
use auvlab::core::trajectory::Preset;
use serde_json::Value;

/// A config with every optional section present, so that all its numbers appear in JSON.
fn everything_present() -> Config {
    let mut c = Config::preset(Preset::Hexagon);
    c.current.variation = Some(CurrentVariation::default());
    c.observer.assumed_delay_s = Some(1.0);
    c.controllers.normalisation.tau_scale = Some([3.9, 20.0, 14.0]);
    c.controllers.normalisation.nu_scale = Some([0.05, 0.1, 0.3]);
    c.simulation.duration = Some(100.0);
    c
}

fn number_paths(v: &Value, path: String, out: &mut Vec<String>) {
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                let p = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                number_paths(x, p, out);
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                number_paths(x, format!("{path}[{i}]"), out);
            }
        }
        Value::Number(_) => out.push(path),
        _ => {}
    }
}

#[test]
fn every_number_in_a_config_has_one_entry_and_every_entry_a_number() {
    let cfg = everything_present();
    cfg.validate().unwrap();
    let json: Value = serde_json::from_str(&cfg.to_json()).unwrap();
    let mut paths = Vec::new();
    number_paths(&json, String::new(), &mut paths);
    for p in &paths {
        let spec =
            params::find_number(p).unwrap_or_else(|| panic!("{p} has no entry in core::params"));
        let in_file = json
            .pointer(&format!("/{}", p.replace(['.', '['], "/").replace(']', "")))
            .and_then(Value::as_f64)
            .unwrap();
        if spec.is_list_field() {
            // One entry for a field of every element: its range holds for this one.
            assert_eq!(spec.get(&cfg), None, "{p}");
            assert!(spec.valid.contains(in_file), "{p} = {in_file}");
        } else {
            // The entry reads the same value the file holds.
            assert_eq!(spec.get(&cfg), Some(in_file), "{p}");
        }
    }
    for spec in params::all() {
        assert!(
            paths
                .iter()
                .any(|p| params::find_number(p).map(|s| s.path) == Some(spec.path)),
            "entry {} is no number of a config",
            spec.path
        );
    }
}

/// Issue 26: `auvlab params` covers every number `auvlab config --preset comb` prints,
/// `simulation.seed`, `schema_version` and the waypoints included.
#[test]
fn issue_26_every_number_of_the_comb_preset_has_an_entry() {
    let cfg = Config::preset(Preset::Comb);
    let json: Value = serde_json::from_str(&cfg.to_json()).unwrap();
    let mut paths = Vec::new();
    number_paths(&json, String::new(), &mut paths);
    let missing: Vec<&String> = paths
        .iter()
        .filter(|p| params::find_number(p).is_none())
        .collect();
    assert!(missing.is_empty(), "numbers without an entry: {missing:?}");
    for p in [
        "simulation.seed",
        "schema_version",
        "trajectory.waypoints[].x",
    ] {
        assert!(params::rows().iter().any(|r| r.path == p), "{p}");
    }
}

/// The end of a slider must itself be valid: inside a closed end, strictly inside an open one.
fn inside(b: &Bounds, lo: f64, hi: f64) -> bool {
    b.contains(lo) && b.contains(hi) && lo < hi
}

#[test]
fn every_slider_lies_inside_its_valid_range_in_both_presets() {
    for preset in [Preset::Comb, Preset::Hexagon] {
        let cfg = everything_present_for(preset);
        for spec in params::all() {
            let Some(s) = spec.slider else { continue };
            assert!(
                inside(&spec.valid, s.min, s.max),
                "{}: slider {}..{} outside {}",
                spec.path,
                s.min,
                s.max,
                spec.valid.describe()
            );
            // What a widget really offers, cut to the rules that depend on other values.
            let (lo, hi) = spec.slider_in(&cfg).unwrap();
            for v in [lo, hi] {
                let mut c = cfg.clone();
                spec.set(&mut c, v);
                assert!(
                    c.validate().is_ok(),
                    "{}'s slider offers {v}, which validation refuses: {:?}",
                    spec.path,
                    c.validate()
                );
            }
        }
    }
}

fn everything_present_for(preset: Preset) -> Config {
    let mut c = everything_present();
    let p = Config::preset(preset);
    c.trajectory = p.trajectory;
    c.current.speed = p.current.speed;
    c.current.direction_deg = p.current.direction_deg;
    c
}

/// Issue 15's example: the φ_ii(1) slider ran 0.01–3 while validation needs β₁ < |φ| < αβ₁.
#[test]
fn issue_15_the_phi_slider_offers_only_what_the_reset_band_accepts() {
    let cfg = Config::default();
    let spec = params::spec("controllers.phi_init[1][1]");
    let (lo, hi) = spec.slider_in(&cfg).unwrap();
    let r = &cfg.controllers.reset;
    assert!(lo > r.beta1 && hi < r.alpha * r.beta1, "{lo}..{hi}");
    let mut c = cfg.clone();
    spec.set(&mut c, 3.0);
    let msg = c.validate().unwrap_err().to_string();
    assert!(
        msg.contains("controllers.phi_init[1][1]") && msg.contains("β₁ < |φ_ii(1)| < αβ₁"),
        "{msg}"
    );
}

#[test]
fn validation_names_field_value_and_range_from_the_table() {
    let mut c = Config::default();
    c.controllers.zeta = 2.5;
    let msg = c.validate().unwrap_err().to_string();
    assert!(
        msg.contains("controllers.zeta = 2.5: must be a number in (0, 2]"),
        "{msg}"
    );
    let mut c = Config::default();
    c.controllers.horizon_nu = 4;
    c.controllers.horizon_n = 3;
    let msg = c.validate().unwrap_err().to_string();
    assert!(
        msg.contains("controllers.horizon_n = 3: must be an integer with N in [4, 50] (N ≥ N_u)"),
        "{msg}"
    );
}

#[test]
fn sweep_axes_are_table_entries_with_defaults_inside_their_range() {
    for p in SweepParam::ALL {
        let spec = p.spec();
        let (from, to) = p.default_range();
        assert!(
            spec.valid.contains(from) && spec.valid.contains(to),
            "{}",
            p.key()
        );
        assert_eq!(SweepParam::from_key(spec.path), Some(p));
        let mut c = Config::default();
        p.apply(&mut c, to);
        assert_eq!(spec.get(&c), Some(to), "{}", p.key());
    }
}

#[test]
fn the_readme_lists_the_table_as_it_is() {
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    assert!(
        readme.contains(&params::markdown()),
        "README's parameter list differs from `auvlab params --format md`; paste that output"
    );
}
