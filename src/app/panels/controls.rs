//! The parameter panel: every value of the config, grouped as in the paper, each with its
//! unit and the equation it belongs to.

use egui::Ui;

use crate::app::style;
use crate::app::widgets::{int_param, Param};
use crate::core::config::{Config, ControllerKind};
use crate::core::control::pjm::EstimatorDisturbance;
use crate::core::control::{
    ControlLaw, DisturbancePrediction, ResetParams, MAX_AR_ORDER, MAX_N, MAX_NU,
};
use crate::core::current::CurrentVariation;
use crate::core::guidance::SwayReference;
use crate::core::observer::ObserverModel;
use crate::core::trajectory::Preset;

/// Which controllers are enabled, as checkboxes in their colours. Returns true on change.
pub fn controllers_ui(ui: &mut Ui, cfg: &mut Config) -> bool {
    let e = &mut cfg.controllers.enabled;
    let mut changed = false;
    let mut references_heading = true;
    for kind in ControllerKind::ALL {
        let spec = kind.spec();
        if !spec.from_paper && std::mem::take(&mut references_heading) {
            ui.label(egui::RichText::new("Classical references (not in the paper)").small());
        }
        let mut on = e.includes(kind);
        ui.horizontal(|ui| {
            let (rect, _) = ui.allocate_exact_size(egui::vec2(12.0, 12.0), egui::Sense::hover());
            ui.painter()
                .rect_filled(rect, 2.0, style::controller_color(kind));
            let help = format!("{}.", spec.description);
            changed |= ui
                .checkbox(&mut on, kind.name())
                .on_hover_text(help)
                .changed();
        });
        e.set(kind, on);
    }
    changed
}

fn grid(ui: &mut Ui, id: &str, add: impl FnOnce(&mut Ui) -> bool) -> bool {
    egui::Grid::new(id)
        .num_columns(3)
        .spacing([6.0, 4.0])
        .show(ui, add)
        .inner
}

/// All parameter sections. Returns true when anything changed.
pub fn parameters_ui(ui: &mut Ui, cfg: &mut Config) -> bool {
    // What each hover text gives as "scenario 1's value".
    let def = Config::preset(Preset::Comb);
    let mut changed = false;
    egui::CollapsingHeader::new("Controller (Table 2)")
        .default_open(true)
        .show(ui, |ui| {
            changed |= grid(ui, "table2", |ui| {
                let p = &mut cfg.controllers;
                let mut c = false;
                c |= Param::new(
                    "λ",
                    "Weight on input changes, eqs 21–23 and 34 (Table 2: 0.56).",
                    0.01..=10.0,
                )
                .log()
                .hard(1e-6..=1e6)
                .default_value(def.controllers.lambda)
                .ui(ui, &mut p.lambda);
                c |= Param::new(
                    "μ",
                    "Penalty of the PJM estimator, eqs 16–17 (Table 2: 1).",
                    0.01..=100.0,
                )
                .log()
                .hard(1e-6..=1e6)
                .default_value(def.controllers.mu)
                .ui(ui, &mut p.mu);
                c |= Param::new(
                    "ζ",
                    "Step of the PJM estimator, eq 17, in (0, 2] (Table 2: 0.8).",
                    0.01..=2.0,
                )
                .hard(1e-6..=2.0)
                .default_value(def.controllers.zeta)
                .ui(ui, &mut p.zeta);
                c |= Param::new(
                    "ρ",
                    "Step factor of the control laws, eqs 24 and 34, in (0, 1] (Table 2: 1).",
                    0.01..=1.0,
                )
                .hard(1e-6..=1.0)
                .default_value(def.controllers.rho)
                .ui(ui, &mut p.rho);
                c
            });
        });

    egui::CollapsingHeader::new("MFAPC prediction (eqs 13–24)")
        .default_open(true)
        .show(ui, |ui| {
            let p = &mut cfg.controllers;
            changed |= grid(ui, "mfapc", |ui| {
                let mut c = false;
                let mut nu = p.horizon_nu;
                if int_param(ui, "N_u", "Control horizon N_u (eqs 15, 22): input moves optimised.", &mut nu, 1..=MAX_NU) {
                    p.horizon_nu = nu;
                    p.horizon_n = p.horizon_n.max(nu);
                    c = true;
                }
                let mut n = p.horizon_n;
                if int_param(ui, "N", "Prediction horizon N ≥ N_u (eqs 13–15), in samples.", &mut n, 1..=MAX_N) {
                    p.horizon_n = n;
                    p.horizon_nu = p.horizon_nu.min(n);
                    c = true;
                }
                c |= int_param(ui, "n_p", "Order of the AR model that predicts future PJMs (eq 18; Remark 3: 2–7).", &mut p.ar_order, 1..=MAX_AR_ORDER);
                c |= Param::new("δ", "Penalty of the AR coefficient update, eqs 19–20, in (0, 1].", 0.01..=1.0)
                    .hard(1e-6..=1.0)
                    .default_value(def.controllers.delta).ui(ui, &mut p.delta);
                c
            });
            changed |= ui
                .checkbox(&mut p.ar_prediction, "AR prediction of Φ̂(k+1) … (eqs 18–20)")
                .on_hover_text("Ablation: off holds Φ̂(k) over the control horizon.")
                .changed();
            ui.horizontal(|ui| {
                ui.label("Law").on_hover_text("Eq 22 solves the regularised least squares exactly; eq 23 is the paper's simplification, used in its proof (Appendix A).");
                changed |= ui.radio_value(&mut p.law, ControlLaw::Eq22, "eq 22").changed();
                changed |= ui.radio_value(&mut p.law, ControlLaw::Eq23, "eq 23").changed();
            });
            ui.horizontal(|ui| {
                let label = ui
                    .label("F_N")
                    .on_hover_text("How the disturbance estimate f̂_d (eq 12) enters the N-step prediction (eq 15).");
                egui::ComboBox::from_id_salt("fn_mode")
                    .selected_text(match p.disturbance_prediction {
                        DisturbancePrediction::Held => "held (eq 15 literally)",
                        DisturbancePrediction::Accumulated => "accumulated (Σ eq 13)",
                        DisturbancePrediction::Off => "off (eq 22 as printed)",
                    })
                    .show_ui(ui, |ui| {
                        changed |= ui.selectable_value(&mut p.disturbance_prediction, DisturbancePrediction::Held, "held (eq 15 literally)").changed();
                        changed |= ui
                            .selectable_value(&mut p.disturbance_prediction, DisturbancePrediction::Accumulated, "accumulated (Σ eq 13)")
                            .changed();
                        changed |= ui.selectable_value(&mut p.disturbance_prediction, DisturbancePrediction::Off, "off (eq 22 as printed)").changed();
                    })
                    .response
                    .labelled_by(label.id);
            });
            ui.horizontal(|ui| {
                let label = ui
                    .label("f̂_d in eq 17")
                    .on_hover_text("Which disturbance the PJM estimator subtracts. Trend: Δx̂(k−1), the disturbance of sample k−1, unbiased for a vehicle whose speed integrates the force. Eq 12: the printed f̂_d(k−1), one sample old; it drives Φ̂ towards Φ/(1 − ρ), ρ the autocorrelation of Δu.");
                egui::ComboBox::from_id_salt("estimator_disturbance")
                    .selected_text(match p.estimator_disturbance {
                        EstimatorDisturbance::Trend => "trend Δx̂(k−1)",
                        EstimatorDisturbance::Eq12 => "eq 12 as printed",
                    })
                    .show_ui(ui, |ui| {
                        changed |= ui.selectable_value(&mut p.estimator_disturbance, EstimatorDisturbance::Trend, "trend Δx̂(k−1)").changed();
                        changed |= ui.selectable_value(&mut p.estimator_disturbance, EstimatorDisturbance::Eq12, "eq 12 as printed").changed();
                    })
                    .response
                    .labelled_by(label.id);
            });
        });

    egui::CollapsingHeader::new("PJM reset (§3.2)").show(ui, |ui| {
        let p = &mut cfg.controllers;
        changed |= ui
            .checkbox(&mut p.reset.enabled, "reset rules on")
            .on_hover_text("Ablation: off keeps every estimate and prediction as computed (a non-finite one is still put back).")
            .changed();
        changed |= grid(ui, "reset", |ui| {
            let mut c = false;
            c |= Param::new(
                "β₁",
                "Lower bound on |φ_ii|; below it the element is reset to φ_ii(1).",
                0.001..=1.0,
            )
            .log()
            .hard(1e-9..=1e3)
            .decimals(4)
            .default_value(def.controllers.reset.beta1).ui(ui, &mut p.reset.beta1);
            c |= Param::new("α", "|φ_ii| ≥ αβ₁ also resets (α ≥ 1).", 1.0..=1000.0)
                .log()
                .hard(1.0..=1e6)
                .default_value(def.controllers.reset.alpha).ui(ui, &mut p.reset.alpha);
            c |= Param::new(
                "β₂",
                "|φ_ij| ≥ β₂ (i ≠ j) resets the off-diagonal element.",
                0.01..=5.0,
            )
            .log()
            .hard(1e-9..=1e3)
            .default_value(def.controllers.reset.beta2).ui(ui, &mut p.reset.beta2);
            for i in 0..3 {
                let label = ["φ₁₁(1)", "φ₂₂(1)", "φ₃₃(1)"][i];
                c |= Param::new(
                    label,
                    "Initial PJM diagonal Φ̂(1) (normalised units), also the reset target.",
                    0.01..=3.0,
                )
                .log()
                .hard(1e-9..=1e3)
                .default_value(def.controllers.phi_init[i][i]).ui(ui, &mut p.phi_init[i][i]);
            }
            c
        });
        changed |= normalisation_ui(ui, cfg);
    });

    egui::CollapsingHeader::new("Delay (§2.3)")
        .default_open(true)
        .show(ui, |ui| {
            let ts = cfg.simulation.sample_time;
            let d = &mut cfg.delay;
            changed |= grid(ui, "delay", |ui| {
                let mut c = false;
                c |= Param::new("d", "Measurement delay: the controllers see η, ν from d seconds ago (Table 2: 1.2 s). Non-multiples of T_s are interpolated.", 0.0..=5.0)
                    .unit("s")
                    .hard(0.0..=10.0)
                    .decimals(2)
                    .default_value(def.delay.seconds).ui(ui, &mut d.seconds);
                c |= Param::new("band ±", "Uncertain delay: d varies uniformly within ± this band (seeded), redrawn every period.", 0.0..=2.0)
                    .unit("s")
                    .hard(0.0..=5.0)
                    .decimals(2)
                    .default_value(def.delay.jitter_seconds).ui(ui, &mut d.jitter_seconds);
                c |= Param::new("period", "How long each drawn delay holds.", 0.1..=20.0)
                    .unit("s")
                    .hard(0.01..=1e4)
                    .default_value(def.delay.jitter_period_s).ui(ui, &mut d.jitter_period_s);
                c |= Param::new("input", "Actuation delay (rounded to whole samples).", 0.0..=3.0)
                    .unit("s")
                    .hard(0.0..=5.0)
                    .decimals(2)
                    .default_value(def.delay.input_seconds).ui(ui, &mut d.input_seconds);
                c
            });
            let n = (d.seconds / ts).round();
            if (n * ts - d.seconds).abs() > 1e-9 {
                ui.label(style::warn_text(ui, format!("Note: d is not a whole number of samples: the plant's measurement is interpolated, but the observer assumes {n:.0} samples ({:.2} s) and compensates {:+.2} s too much.", n * ts, n * ts - d.seconds)).small());
            } else {
                ui.small(format!("= {n:.0} samples of {ts} s; the observer compensates them."));
            }
        });

    egui::CollapsingHeader::new("Ocean current").default_open(true).show(ui, |ui| {
        let c = &mut cfg.current;
        changed |= grid(ui, "current", |ui| {
            let mut ch = false;
            ch |= Param::new("speed", "Current speed (paper: 0.2 m/s).", 0.0..=1.0)
                .unit("m/s")
                .hard(0.0..=3.0)
                .default_value(def.current.speed).ui(ui, &mut c.speed);
            ch |= Param::new("direction", "Direction the current flows towards, from the x axis towards y (90° = along +y).", -180.0..=180.0)
                .unit("°")
                .hard(-360.0..=360.0)
                .decimals(1)
                .default_value(def.current.direction_deg).ui(ui, &mut c.direction_deg);
            ch
        });
        let mut varying = c.variation.is_some();
        if ui
            .checkbox(&mut varying, "varies (Gauss–Markov)")
            .on_hover_text("Slow random variation of speed and direction (first-order Gauss–Markov, seeded).")
            .changed()
        {
            c.variation = varying.then(CurrentVariation::default);
            changed = true;
        }
        if let Some(v) = &mut c.variation {
            changed |= grid(ui, "variation", |ui| {
                let mut ch = false;
                ch |= Param::new("σ speed", "Stationary standard deviation of the speed.", 0.0..=0.3)
                    .unit("m/s")
                    .hard(0.0..=1.0)
                    .default_value(CurrentVariation::default().speed_std).ui(ui, &mut v.speed_std);
                ch |= Param::new("σ direction", "Stationary standard deviation of the direction.", 0.0..=90.0)
                    .unit("°")
                    .hard(0.0..=180.0)
                    .decimals(1)
                    .default_value(CurrentVariation::default().direction_std_deg).ui(ui, &mut v.direction_std_deg);
                ch |= Param::new("T", "Correlation time.", 1.0..=600.0)
                    .log()
                    .unit("s")
                    .hard(1e-3..=1e5)
                    .decimals(1)
                    .default_value(CurrentVariation::default().time_constant_s).ui(ui, &mut v.time_constant_s);
                ch
            });
        }
    });

    egui::CollapsingHeader::new("Plant and observer").show(ui, |ui| {
        changed |= grid(ui, "plant", |ui| {
            let mut c = false;
            c |= Param::new("added mass ×", "Plant uncertainty: the true added-mass coefficients are the T-SEA I values × this.", 0.3..=3.0)
                .log()
                .hard(0.1..=5.0)
                .default_value(def.plant.added_mass_scale).ui(ui, &mut cfg.plant.added_mass_scale);
            c |= Param::new("damping ×", "Plant uncertainty: the true damping coefficients are the T-SEA I values × this.", 0.3..=3.0)
                .log()
                .hard(0.1..=5.0)
                .default_value(def.plant.damping_scale).ui(ui, &mut cfg.plant.damping_scale);
            c |= Param::new("observer mismatch", "The observer's model has mass, I_z, added mass and damping × (1 + mismatch), thrust as commanded: an input gain 1/(1 + mismatch) off on every axis. It never knows the truth.", -0.5..=1.0)
                .hard(-0.89..=5.0)
                .default_value(def.observer.model_mismatch).ui(ui, &mut cfg.observer.model_mismatch);
            c |= Param::new("observer pole", "Pole of the observer's estimation-error dynamics per sample (0 = deadbeat, near 1 = slow).", 0.0..=0.99)
                .hard(0.0..=0.999)
                .default_value(def.observer.pole).ui(ui, &mut cfg.observer.pole);
            c
        });
        let o = &mut cfg.observer;
        ui.label("Observer ablations");
        changed |= ui
            .checkbox(&mut o.disturbance_states, "disturbance states b̂ (off = eq 25's form)")
            .on_hover_text("The lumped current and model-error acceleration as three extra observer states; off, only the velocities are observed.")
            .changed();
        ui.horizontal(|ui| {
            changed |= ui
                .radio_value(&mut o.model, ObserverModel::Fuzzy, "fuzzy, 8 rules (eq 7)")
                .changed();
            changed |= ui
                .radio_value(&mut o.model, ObserverModel::Single, "one linear model")
                .on_hover_text("Linearised at the centre of the premise box: what the fuzzy blend adds.")
                .changed();
        });
        let mut own = o.assumed_delay_s.is_some();
        ui.horizontal(|ui| {
            if ui
                .checkbox(&mut own, "assumed delay")
                .on_hover_text("Ablation: the delay the observer compensates, independent of the true one.")
                .changed()
            {
                o.assumed_delay_s = own.then_some(cfg.delay.seconds);
                changed = true;
            }
            if let Some(d) = &mut o.assumed_delay_s {
                changed |= ui
                    .add(egui::Slider::new(d, 0.0..=5.0).suffix(" s").step_by(0.1))
                    .changed();
            } else {
                ui.weak("= the true delay");
            }
        });
    });

    egui::CollapsingHeader::new("Guidance (shared)").show(ui, |ui| {
        let g = &mut cfg.guidance;
        changed |= grid(ui, "guidance", |ui| {
            let mut c = false;
            c |= Param::new(
                "K_p",
                "Position gain of the guidance law: 1 m of error asks for K_p m/s more.",
                0.01..=1.0,
            )
            .log()
            .unit("1/s")
            .hard(1e-4..=10.0)
            .default_value(def.guidance.position_gain).ui(ui, &mut g.position_gain);
            c |= Param::new(
                "K_ψ",
                "Heading gain: yaw-rate reference per radian of heading error.",
                0.05..=5.0,
            )
            .log()
            .unit("1/s")
            .hard(1e-4..=20.0)
            .default_value(def.guidance.heading_gain).ui(ui, &mut g.heading_gain);
            c |= Param::new("U_max", "Largest commanded speed over ground.", 0.1..=2.0)
                .unit("m/s")
                .hard(0.01..=5.0)
                .default_value(def.guidance.max_speed).ui(ui, &mut g.max_speed);
            c |= Param::new("r_max", "Largest commanded yaw rate.", 1.0..=30.0)
                .unit("°/s")
                .hard(0.01..=180.0)
                .decimals(1)
                .default_value(def.guidance.max_yaw_rate_deg_s).ui(ui, &mut g.max_yaw_rate_deg_s);
            c |= Param::new(
                "κ surge",
                "Share of the last command's thrust headroom the surge reference may ask for to speed up or brake (a rate limit that the thruster can follow).",
                0.05..=1.0,
            )
            .hard(1e-6..=1.0)
            .default_value(def.guidance.surge_authority).ui(ui, &mut g.surge_authority);
            ui.label("sway");
            ui.horizontal(|ui| {
                c |= ui
                    .radio_value(&mut g.sway_reference, SwayReference::Drift, "drift (crab by heading)")
                    .on_hover_text("The sway the vehicle settles at with its sway thrust off: the path is held by heading. The 20 N sway thrust holds only 0.08 m/s through the water, less than the current.")
                    .changed();
                c |= ui
                    .radio_value(&mut g.sway_reference, SwayReference::Track, "track (push towards the path)")
                    .on_hover_text("Up to Δv_max more sway towards the path than the vehicle has: against a cross-current the sway thrusters sit at their limit.")
                    .changed();
            });
            ui.end_row();
            c |= Param::new(
                "Δv_max",
                "With sway 'track': largest sway-speed change the reference asks for.",
                0.005..=0.5,
            )
            .log()
            .unit("m/s")
            .hard(1e-4..=5.0)
            .default_value(def.guidance.max_sway_change).ui(ui, &mut g.max_sway_change);
            c |= Param::new(
                "T_β",
                "Filter time of the drift angle the heading compensates (0 = off).",
                0.0..=60.0,
            )
            .unit("s")
            .hard(0.0..=1e4)
            .decimals(1)
            .default_value(def.guidance.drift_time_constant_s).ui(ui, &mut g.drift_time_constant_s);
            c
        });
    });

    egui::CollapsingHeader::new("Classical references (PI, Smith-PI)").show(ui, |ui| {
        ui.small("Not in the paper. Gains from Skogestad's SIMC rule on the nominal model (the observer's), linearised at the path's mean speed; no tuning against the others. Switch them on under Controllers.");
        changed |= grid(ui, "pi", |ui| {
            Param::new(
                "τ_c/θ",
                "SIMC's closed-loop time constant as a multiple of the loop's dead time θ (1 = Skogestad's 'tight control'). Larger is slower and more robust.",
                0.25..=10.0,
            )
            .log()
            .hard(1e-3..=100.0)
            .decimals(2)
            .default_value(def.controllers.pi.tau_c_factor).ui(ui, &mut cfg.controllers.pi.tau_c_factor)
        });
    });

    egui::CollapsingHeader::new("Sensor faults (Remark 4)").show(ui, |ui| {
        let s = &mut cfg.sensors;
        changed |= grid(ui, "sensors", |ui| {
            let mut c = false;
            let names = ["σ x", "σ y", "σ ψ", "σ u", "σ v", "σ r"];
            let units = ["m", "m", "°", "m/s", "m/s", "°/s"];
            let tops = [2.0, 2.0, 10.0, 0.1, 0.1, 5.0];
            for i in 0..6 {
                c |= Param::new(names[i], "Standard deviation of white measurement noise (seeded, the same for every controller).", 0.0..=tops[i])
                    .unit(units[i])
                    .hard(0.0..=1e3)
                    .default_value(def.sensors.noise_std[i]).ui(ui, &mut s.noise_std[i]);
            }
            c |= Param::new("dropout", "Probability that a sample is lost; the controller then sees the previous one again.", 0.0..=0.9)
                .hard(0.0..=0.999)
                .default_value(def.sensors.dropout_probability).ui(ui, &mut s.dropout_probability);
            c |= Param::new("quantum x, y", "Quantisation step of the position measurement (0 = none).", 0.0..=2.0)
                .unit("m")
                .hard(0.0..=1e3)
                .default_value(def.sensors.quantisation[0]).ui(ui, &mut s.quantisation[0]);
            s.quantisation[1] = s.quantisation[0];
            c
        });
    });

    egui::CollapsingHeader::new("Simulation").show(ui, |ui| {
        let sim = &mut cfg.simulation;
        changed |= grid(ui, "simulation", |ui| {
            let mut c = false;
            c |= Param::new("T_s", "Controller sample time; the plant is integrated with RK4 substeps inside each sample.", 0.02..=0.5)
                .unit("s")
                .hard(0.01..=1.0)
                .default_value(def.simulation.sample_time).ui(ui, &mut sim.sample_time);
            ui.label("seed").on_hover_text("Seed of every random process (current variation, delay jitter, sensor faults).");
            ui.label("");
            c |= ui.add(egui::DragValue::new(&mut sim.seed)).changed();
            ui.end_row();
            c
        });
        let mut fixed = sim.duration.is_some();
        ui.horizontal(|ui| {
            if ui
                .checkbox(&mut fixed, "fixed duration")
                .on_hover_text("Off: run until the last waypoint's time.")
                .changed()
            {
                sim.duration = fixed.then_some(cfg.trajectory.end_time().max(1.0));
                changed = true;
            }
            if let Some(d) = &mut sim.duration {
                changed |= ui
                    .add(egui::DragValue::new(d).range(1.0..=7200.0).suffix(" s"))
                    .changed();
            }
        });
    });
    changed
}

/// The output scale's rule, its c and a button that re-derives Φ̂(1) and the reset bounds from
/// it. Returns whether anything changed.
fn normalisation_ui(ui: &mut Ui, cfg: &mut Config) -> bool {
    let def = Config::preset(Preset::Comb);
    let mut changed = false;
    let n = &mut cfg.controllers.normalisation;
    if n.nu_scale.is_none() {
        changed |= grid(ui, "normalisation", |ui| {
            Param::new(
                "c",
                "Nominal one-sample Jacobian in controller units: ν_s,i = T_s τ_max,i / (c M_ii), the speed change full thrust gives in T_s / c. Default 0.1 = 1/N (README: Defaults and where they come from).",
                0.01..=2.0,
            )
            .log()
            .hard(1e-6..=10.0)
            .decimals(3)
            .default_value(def.controllers.normalisation.nominal_pjm).ui(ui, &mut n.nominal_pjm)
        });
    }
    let c = cfg.controllers.normalisation.nominal_pjm;
    let p = &mut cfg.controllers;
    let derived = ResetParams {
        beta1: 0.1 * c,
        beta2: 0.5 * c,
        alpha: 30.0,
        enabled: p.reset.enabled,
    };
    let phi_matches = (0..3).all(|i| p.phi_init[i][i] == c)
        && (0..3).all(|i| (0..3).all(|j| i == j || p.phi_init[i][j] == 0.0));
    if p.normalisation.nu_scale.is_none()
        && (!phi_matches || p.reset != derived)
        && ui
            .button(format!("Φ̂(1) = {c}·I, β₁ = c/10, αβ₁ = 3c, β₂ = c/2"))
            .on_hover_text("The default rule: start from the nominal Jacobian and bound the estimate around it.")
            .clicked()
    {
        p.phi_init = [[c, 0.0, 0.0], [0.0, c, 0.0], [0.0, 0.0, c]];
        p.reset = derived;
        changed = true;
    }
    let nu = cfg.nu_scale();
    let tau = cfg.tau_scale();
    ui.small(format!(
        "Normalisation (controller units): τ ⊘ [{:.3} N, {:.3} N, {:.3} N·m] (the actuator limits), ν ⊘ [{:.4} m/s, {:.4} m/s, {:.4} rad/s] (the speed change full thrust gives the nominal vehicle in {:.2} s).",
        tau.x,
        tau.y,
        tau.z,
        nu.x,
        nu.y,
        nu.z,
        cfg.simulation.sample_time / cfg.controllers.normalisation.nominal_pjm
    ));
    changed
}
