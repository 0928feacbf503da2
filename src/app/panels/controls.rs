//! The parameter panel: every value of the config, grouped as in the paper, each with its
//! unit and the equation it belongs to.

use egui::Ui;

use crate::app::style;
use crate::app::widgets::param_ui;
use crate::core::config::{Config, ControllerKind};
use crate::core::control::pjm::EstimatorDisturbance;
use crate::core::control::{ControlLaw, DisturbancePrediction, LawDisturbance, ResetParams};
use crate::core::current::CurrentVariation;
use crate::core::guidance::SwayReference;
use crate::core::observer::ObserverModel;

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

/// Rows for each path, from the parameter table. Returns whether any changed.
fn rows_ui(ui: &mut Ui, cfg: &mut Config, id: &str, paths: &[&str]) -> bool {
    grid(ui, id, |ui| {
        let mut c = false;
        for path in paths {
            c |= param_ui(ui, cfg, path);
        }
        c
    })
}

/// All parameter sections. Returns true when anything changed.
pub fn parameters_ui(ui: &mut Ui, cfg: &mut Config) -> bool {
    let mut changed = false;
    egui::CollapsingHeader::new("Controller (Table 2)")
        .default_open(true)
        .show(ui, |ui| {
            changed |= rows_ui(
                ui,
                cfg,
                "table2",
                &[
                    "controllers.lambda",
                    "controllers.mu",
                    "controllers.zeta",
                    "controllers.rho",
                ],
            );
            changed |= ui
                .checkbox(&mut cfg.controllers.detune_for_delay, "MFAC, MFAPC detuned for the delay (not the paper)")
                .on_hover_text("One written rule (gain margin 2): each input's ρ is scaled down until that axis's nominal loop, closed through the delay MFAC and MFAPC see, stays stable at twice the gain. FMFAPC is not changed. Off (the default): one parameter set for all three, as in Table 2. The Stability tab shows the factors.")
                .changed();
        });

    egui::CollapsingHeader::new("MFAPC prediction (eqs 13–24)")
        .default_open(true)
        .show(ui, |ui| {
            changed |= rows_ui(
                ui,
                cfg,
                "mfapc",
                &[
                    "controllers.horizon_nu",
                    "controllers.horizon_n",
                    "controllers.ar_order",
                    "controllers.delta",
                ],
            );
            let p = &mut cfg.controllers;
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
                    .label("f̂_d in F_N")
                    .on_hover_text("Which disturbance estimate F_N is built from. Eq 12 (the default): the trend less the step the last input change made, which is what persists under eqs 13–15's data model. Estimator's: the trend Δx̂(k) the estimator subtracts, one model for both; measured, it multiplies FMFAPC's input effort by 7–14 at the same MAD (README, Defaults).");
                egui::ComboBox::from_id_salt("law_disturbance")
                    .selected_text(match p.law_disturbance {
                        LawDisturbance::Eq12 => "eq 12 as printed",
                        LawDisturbance::Estimator => "the estimator's (trend)",
                    })
                    .show_ui(ui, |ui| {
                        changed |= ui.selectable_value(&mut p.law_disturbance, LawDisturbance::Eq12, "eq 12 as printed").changed();
                        changed |= ui.selectable_value(&mut p.law_disturbance, LawDisturbance::Estimator, "the estimator's (trend)").changed();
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
        changed |= ui
            .checkbox(&mut cfg.controllers.reset.enabled, "reset rules on")
            .on_hover_text("Ablation: off keeps every estimate and prediction as computed (a non-finite one is still put back).")
            .changed();
        changed |= ui
            .checkbox(&mut cfg.controllers.reset.learn_couplings, "learn couplings (not §3.2)")
            .on_hover_text("§3.2 as printed (off, the default): sign(0) = 0, so an element of Φ̂ that starts at 0 is reset whenever it leaves 0 and a diagonal Φ̂(1) stays diagonal. On: such an element learns freely within ±β₂ (an earlier default of this tool; under the delay MFAC then learns a surge → yaw coupling and leaves the comb).")
            .changed();
        changed |= rows_ui(
            ui,
            cfg,
            "reset",
            &[
                "controllers.reset.beta1",
                "controllers.reset.alpha",
                "controllers.reset.beta2",
                "controllers.phi_init[0][0]",
                "controllers.phi_init[1][1]",
                "controllers.phi_init[2][2]",
            ],
        );
        changed |= normalisation_ui(ui, cfg);
    });

    egui::CollapsingHeader::new("Delay (§2.3)")
        .default_open(true)
        .show(ui, |ui| {
            let ts = cfg.simulation.sample_time;
            changed |= rows_ui(
                ui,
                cfg,
                "delay",
                &["delay.seconds", "delay.jitter_seconds", "delay.jitter_period_s", "delay.input_seconds"],
            );
            let d = &cfg.delay;
            let n = (d.seconds / ts).round();
            if (n * ts - d.seconds).abs() > 1e-9 {
                ui.label(style::warn_text(ui, format!("Note: d is not a whole number of samples: the plant's measurement is interpolated, but the observer assumes {n:.0} samples ({:.2} s) and compensates {:+.2} s too much.", n * ts, n * ts - d.seconds)).small());
            } else {
                ui.small(format!("= {n:.0} samples of {ts} s; the observer compensates them."));
            }
        });

    egui::CollapsingHeader::new("Ocean current").default_open(true).show(ui, |ui| {
        changed |= rows_ui(ui, cfg, "current", &["current.speed", "current.direction_deg"]);
        let c = &mut cfg.current;
        let mut varying = c.variation.is_some();
        if ui
            .checkbox(&mut varying, "varies (Gauss–Markov)")
            .on_hover_text("Slow random variation of speed and direction (first-order Gauss–Markov, seeded).")
            .changed()
        {
            c.variation = varying.then(CurrentVariation::default);
            changed = true;
        }
        changed |= rows_ui(
            ui,
            cfg,
            "variation",
            &[
                "current.variation.speed_std",
                "current.variation.direction_std_deg",
                "current.variation.time_constant_s",
            ],
        );
    });

    egui::CollapsingHeader::new("Plant and observer").show(ui, |ui| {
        changed |= rows_ui(
            ui,
            cfg,
            "plant",
            &["plant.added_mass_scale", "plant.damping_scale", "observer.model_mismatch", "observer.pole"],
        );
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
            if o.assumed_delay_s.is_none() {
                ui.weak("= the true delay");
            }
        });
        changed |= rows_ui(ui, cfg, "assumed_delay", &["observer.assumed_delay_s"]);
    });

    egui::CollapsingHeader::new("Guidance (shared)").show(ui, |ui| {
        changed |= rows_ui(
            ui,
            cfg,
            "guidance",
            &[
                "guidance.position_gain",
                "guidance.heading_gain",
                "guidance.max_speed",
                "guidance.max_yaw_rate_deg_s",
                "guidance.surge_authority",
            ],
        );
        let g = &mut cfg.guidance;
        ui.horizontal(|ui| {
            ui.label("sway");
            changed |= ui
                .radio_value(&mut g.sway_reference, SwayReference::Drift, "drift (crab by heading)")
                .on_hover_text("The sway the vehicle settles at with its sway thrust off: the path is held by heading. The 20 N sway thrust holds only 0.08 m/s through the water, less than the current.")
                .changed();
            changed |= ui
                .radio_value(&mut g.sway_reference, SwayReference::Track, "track (push towards the path)")
                .on_hover_text("Up to Δv_max more sway towards the path than the vehicle has: against a cross-current the sway thrusters sit at their limit.")
                .changed();
        });
        changed |= rows_ui(
            ui,
            cfg,
            "guidance2",
            &["guidance.max_sway_change", "guidance.drift_time_constant_s"],
        );
    });

    egui::CollapsingHeader::new("Classical references (PI, Smith-PI)").show(ui, |ui| {
        ui.small("Not in the paper. Gains from Skogestad's SIMC rule on the nominal model (the observer's), linearised at the path's mean speed; no tuning against the others. Switch them on under Controllers.");
        changed |= rows_ui(ui, cfg, "pi", &["controllers.pi.tau_c_factor"]);
    });

    egui::CollapsingHeader::new("Sensor faults (Remark 4)").show(ui, |ui| {
        changed |= rows_ui(
            ui,
            cfg,
            "sensors",
            &[
                "sensors.noise_std[0]",
                "sensors.noise_std[1]",
                "sensors.noise_std[2]",
                "sensors.noise_std[3]",
                "sensors.noise_std[4]",
                "sensors.noise_std[5]",
                "sensors.dropout_probability",
                "sensors.quantisation[0]",
            ],
        );
        // One row for x and y: a position sensor quantises both alike.
        let q = &mut cfg.sensors.quantisation;
        q[1] = q[0];
    });

    egui::CollapsingHeader::new("Simulation").show(ui, |ui| {
        changed |= grid(ui, "simulation", |ui| {
            let mut c = param_ui(ui, cfg, "simulation.sample_time");
            ui.label("seed").on_hover_text(
                "Seed of every random process (current variation, delay jitter, sensor faults).",
            );
            ui.label("");
            c |= ui
                .add(egui::DragValue::new(&mut cfg.simulation.seed))
                .changed();
            ui.end_row();
            c
        });
        let end_time = cfg.trajectory.end_time();
        let sim = &mut cfg.simulation;
        let mut fixed = sim.duration.is_some();
        ui.horizontal(|ui| {
            if ui
                .checkbox(&mut fixed, "fixed duration")
                .on_hover_text("Off: run until the last waypoint's time.")
                .changed()
            {
                sim.duration = fixed.then_some(end_time.max(1.0));
                changed = true;
            }
        });
        changed |= rows_ui(ui, cfg, "duration", &["simulation.duration"]);
    });
    changed
}

/// The output scale's rule, its c and a button that re-derives Φ̂(1) and the reset bounds from
/// it. Returns whether anything changed.
fn normalisation_ui(ui: &mut Ui, cfg: &mut Config) -> bool {
    let mut changed = false;
    if cfg.controllers.normalisation.nu_scale.is_none() {
        changed |= rows_ui(
            ui,
            cfg,
            "normalisation",
            &["controllers.normalisation.nominal_pjm"],
        );
    }
    let c = cfg.controllers.normalisation.nominal_pjm;
    let p = &mut cfg.controllers;
    let derived = ResetParams {
        beta1: 0.1 * c,
        beta2: 0.5 * c,
        alpha: 30.0,
        enabled: p.reset.enabled,
        learn_couplings: p.reset.learn_couplings,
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
