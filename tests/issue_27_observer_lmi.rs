//! Issue 27: the observer's gains from Theorem 2's LMIs, and their certificate.
//!
//! The certificate holds for both presets and for random premise boxes and mismatches, or
//! the solve reports infeasible — never a wrong certificate; the CLI's JSON carries it in a
//! form an independent eigenvalue check confirms.

use std::process::Command;

use auvlab::core::config::Config;
use auvlab::core::lmi::DMatrix;
use auvlab::core::observer::{lmi, ObserverGains};
use auvlab::core::stability::{build_observer, certificate, theorem2};
use auvlab::core::trajectory::Preset;
use proptest::prelude::*;

fn matrix(rows: &[Vec<f64>]) -> DMatrix<f64> {
    DMatrix::from_fn(rows.len(), rows[0].len(), |r, c| rows[r][c])
}

/// The independent check: P ≻ 0 and λ_max(EᵀPE − a²P) < 0 for every E, from the JSON.
fn certificate_holds(cert: &serde_json::Value) -> bool {
    let p: Vec<Vec<f64>> = serde_json::from_value(cert["P"].clone()).unwrap();
    let a = cert["decay_rate"].as_f64().unwrap();
    let es: Vec<Vec<Vec<f64>>> = serde_json::from_value(cert["error_matrices"].clone()).unwrap();
    let p = matrix(&p);
    p.clone().symmetric_eigenvalues().min() > 0.0
        && es.iter().all(|e| {
            let e = matrix(e);
            let m = e.transpose() * &p * &e - &p * (a * a);
            ((&m + m.transpose()) * 0.5).symmetric_eigenvalues().max() < 0.0
        })
}

#[test]
fn both_presets_get_a_verified_lmi_design() {
    for preset in [Preset::Comb, Preset::Hexagon] {
        let mut cfg = Config::preset(preset);
        cfg.observer.gains = ObserverGains::Lmi;
        let obs = build_observer(&cfg);
        assert_eq!(obs.gains_in_use(), ObserverGains::Lmi, "{preset:?}");
        let cert = certificate(&cfg, &obs);
        assert!(cert.feasible && cert.method == "lmi", "{cert:?}");
        assert_eq!(cert.decay_rate, 0.7);
        assert_eq!(cert.error_matrices.len(), 8 + 28);
        // The smallest-gain objective (observer/lmi.rs, *Objective*): max ‖G_i‖₂ ≈ 2.24,
        // where minimising ‖Y_i‖ alone gave 4.5.
        let largest = obs
            .rule_gains()
            .iter()
            .map(|g| g.singular_values().max())
            .fold(0.0, f64::max);
        assert!(largest < 2.5, "{largest}");
        assert!((cert.gain_bound.unwrap() - largest).abs() < 1e-9);
        assert!(certificate_holds(&serde_json::to_value(&cert).unwrap()));
        // The design rate is met, and a faster one exists (the check: about 0.2).
        let fastest = cert.fastest_feasible_rate.unwrap();
        assert!(fastest < 0.7, "{fastest}");
        // Every error matrix's spectral radius is at most the rate.
        for e in obs.error_matrices() {
            let rho = e
                .matrix
                .complex_eigenvalues()
                .iter()
                .map(|z| z.norm())
                .fold(0.0, f64::max);
            assert!(rho < 0.7 + 1e-9, "{:?}: {rho}", e.rules);
        }
        let checks = theorem2(&cfg);
        assert!(
            checks[0].detail.starts_with("LMI feasible"),
            "{:?}",
            checks[0]
        );
        assert!(checks.iter().take(3).all(|c| c.passed), "{checks:#?}");
    }
}

#[test]
fn pole_placement_gains_are_certified_by_the_analysis_lmi() {
    let mut cfg = Config::default();
    cfg.observer.gains = ObserverGains::PolePlacement;
    let obs = build_observer(&cfg);
    let cert = certificate(&cfg, &obs);
    assert_eq!(cert.method, "pole_placement");
    if cert.feasible {
        assert!(certificate_holds(&serde_json::to_value(&cert).unwrap()));
        assert!(cert.decay_rate >= cfg.observer.pole - 1e-9);
    }
}

#[test]
fn an_impossible_rate_is_reported_and_the_observer_falls_back() {
    let mut cfg = Config::default();
    cfg.observer.gains = ObserverGains::Lmi;
    cfg.observer.decay_rate = 0.02;
    let obs = build_observer(&cfg);
    assert!(matches!(obs.lmi_design(), Some(Err(_))));
    assert_eq!(obs.gains_in_use(), ObserverGains::PolePlacement);
    let cert = certificate(&cfg, &obs);
    assert!(
        !cert.feasible && cert.method == "pole_placement",
        "{cert:?}"
    );
    assert!(cert.message.contains("pole-placement"), "{}", cert.message);
    assert!(theorem2(&cfg)[0].detail.starts_with("LMI infeasible"));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]
    /// Any premise box and mismatch: a certificate that holds, or none.
    #[test]
    fn a_certificate_is_right_or_absent(
        u in 0.2f64..3.0, v in 0.05f64..1.5, r in 0.05f64..1.5,
        mismatch in -0.5f64..1.0, rate in 0.3f64..0.95,
    ) {
        let mut cfg = Config::default();
        cfg.observer.gains = ObserverGains::Lmi;
        cfg.observer.premise_max = [u, v, r];
        cfg.observer.model_mismatch = mismatch;
        cfg.observer.decay_rate = rate;
        let obs = build_observer(&cfg);
        let (models, c) = obs.certificate_models();
        match obs.lmi_design().unwrap() {
            Ok(d) => {
                let errors = lmi::predictor_error_matrices(&models, &c, &d.gains);
                prop_assert!(errors.len() == 36);
                for e in &errors {
                    prop_assert!(lmi::decrease_eigenvalue(&d.p, &e.matrix, rate) < 0.0);
                }
            }
            Err(_) => prop_assert_eq!(obs.gains_in_use(), ObserverGains::PolePlacement),
        }
    }
}

#[test]
fn the_cli_json_carries_a_certificate_numpy_would_confirm() {
    let dir = std::env::temp_dir().join(format!("auvlab-issue27-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("lmi.json");
    let mut cfg = Config::preset(Preset::Hexagon);
    cfg.observer.gains = ObserverGains::Lmi;
    std::fs::write(&path, serde_json::to_string(&cfg).unwrap()).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_auvlab"))
        .args([
            "stability",
            "--config",
            path.to_str().unwrap(),
            "--format",
            "json",
        ])
        .output()
        .unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let cert = &doc["observer_lmi"];
    for key in [
        "method",
        "feasible",
        "decay_rate",
        "P",
        "gains",
        "error_matrices",
    ] {
        assert!(!cert[key].is_null(), "missing {key}");
    }
    assert_eq!(cert["method"], "lmi");
    assert_eq!(cert["feasible"], true);
    assert_eq!(cert["gains"].as_array().unwrap().len(), 8);
    assert!(certificate_holds(cert));
    let checks = doc["checks"].as_array().unwrap();
    let head = checks
        .iter()
        .find(|c| {
            c["name"]
                .as_str()
                .unwrap()
                .starts_with("Theorem 2: observer LMIs")
        })
        .unwrap();
    assert_eq!(head["passed"], true);
}
