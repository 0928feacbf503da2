//! The parameter panel: every value of the config, grouped as in the paper, each with its
//! unit and the equation it belongs to.

use egui::Ui;

use crate::app::style;
use crate::app::widgets::param_ui;
use crate::core::config::{Config, ControllerKind};
use crate::core::control::pjm::EstimatorDisturbance;
use crate::core::control::{ControlLaw, DisturbancePrediction, LawDisturbance, ResetConfig};
use crate::core::current::CurrentVariation;
use crate::core::guidance::SwayReference;
use crate::core::observer::ObserverModel;
use crate::core::params;

/// Which controllers are enabled, as checkboxes in their colours. Returns true on change.
pub fn controllers_ui(ui: &mut Ui, cfg: &mut Config) -> bool {
    // A script slot is offered once it holds a script (`controllers.scripts`): switched on
    // without one, the config would be refused.
    let shown: Vec<(ControllerKind, String)> = ControllerKind::ALL
        .into_iter()
        .filter(|&k| !k.is_script() || cfg.controllers.script(k).is_some())
        .map(|k| (k, cfg.controllers.name_of(k).to_string()))
        .collect();
    let e = &mut cfg.controllers.enabled;
    let mut changed = false;
    let mut references_heading = true;
    for (kind, name) in shown {
        let spec = kind.spec();
        if !spec.from_paper && std::mem::take(&mut references_heading) {
            ui.label(egui::RichText::new("Classical references (not in the paper)").small());
        }
        let mut on = e.includes(kind);
        ui.horizontal(|ui| {
            let (rect, _) = ui.allocate_exact_size(egui::vec2(12.0, 12.0), egui::Sense::hover());
            ui.painter()
                .rect_filled(rect, 2.0, style::controller_colour(kind));
            let help = format!("{}.", spec.description);
            changed |= ui.checkbox(&mut on, name).on_hover_text(help).changed();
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

/// One part of a parameter section, in the order drawn.
enum Part {
    /// Rows from the parameter table (label, slider, entry, unit, help), in a grid of this
    /// id, for these config paths.
    Rows(&'static str, &'static [&'static str]),
    /// Widgets for what is not a number (switches, laws, modes) or a note computed from the
    /// config; returns whether the config changed.
    Other(fn(&mut Ui, &mut Config) -> bool),
}

/// A collapsible section of the parameter panel.
struct Section {
    /// Its title.
    title: &'static str,
    /// Whether it starts open.
    open: bool,
    /// What it shows, in order.
    parts: &'static [Part],
}

/// The parameter panel: sections and their rows, in order. Every number's label, range,
/// unit and help comes from the parameter table ([`crate::core::params`]); a new entry
/// shows by adding its path here (a test fails for a table entry that is nowhere).
const SECTIONS: &[Section] = &[
    Section {
        title: "Controller (Table 2)",
        open: true,
        parts: &[
            Part::Rows(
                "table2",
                &[
                    "controllers.lambda",
                    "controllers.mu",
                    "controllers.zeta",
                    "controllers.rho",
                ],
            ),
            Part::Other(detune_ui),
        ],
    },
    Section {
        title: "MFAPC prediction (eqs 13–24)",
        open: true,
        parts: &[
            Part::Rows(
                "mfapc",
                &[
                    "controllers.horizon_nu",
                    "controllers.horizon_n",
                    "controllers.ar_order",
                    "controllers.delta",
                ],
            ),
            Part::Other(prediction_law_ui),
            Part::Other(disturbance_modes_ui),
        ],
    },
    Section {
        title: "PJM reset (§3.2)",
        open: false,
        parts: &[
            Part::Other(reset_switches_ui),
            Part::Rows(
                "reset",
                &[
                    "controllers.reset.beta1",
                    "controllers.reset.alpha",
                    "controllers.reset.beta2",
                    "controllers.phi_init[0][0]",
                    "controllers.phi_init[1][1]",
                    "controllers.phi_init[2][2]",
                ],
            ),
            Part::Other(normalisation_ui),
        ],
    },
    Section {
        title: "Delay (§2.3)",
        open: true,
        parts: &[
            Part::Rows(
                "delay",
                &[
                    "delay.seconds",
                    "delay.jitter_seconds",
                    "delay.jitter_period_s",
                    "delay.input_seconds",
                ],
            ),
            Part::Other(delay_note_ui),
        ],
    },
    Section {
        title: "Ocean current",
        open: true,
        parts: &[
            Part::Rows("current", &["current.speed", "current.direction_deg"]),
            Part::Other(current_variation_ui),
            Part::Rows(
                "variation",
                &[
                    "current.variation.speed_std",
                    "current.variation.direction_std_deg",
                    "current.variation.time_constant_s",
                ],
            ),
        ],
    },
    Section {
        title: "Plant and observer",
        open: false,
        parts: &[
            Part::Rows(
                "plant",
                &[
                    "plant.added_mass_scale",
                    "plant.damping_scale",
                    "observer.model_mismatch",
                    "observer.pole",
                    "observer.decay_rate",
                ],
            ),
            Part::Other(observer_ablations_ui),
            Part::Rows("assumed_delay", &["observer.assumed_delay_s"]),
        ],
    },
    Section {
        title: "Guidance (shared)",
        open: false,
        parts: &[
            Part::Rows(
                "guidance",
                &[
                    "guidance.position_gain",
                    "guidance.heading_gain",
                    "guidance.max_speed",
                    "guidance.max_yaw_rate_deg_s",
                    "guidance.surge_authority",
                ],
            ),
            Part::Other(sway_reference_ui),
            Part::Rows(
                "guidance2",
                &["guidance.max_sway_change", "guidance.drift_time_constant_s"],
            ),
        ],
    },
    Section {
        title: "Classical references (PI, Smith-PI)",
        open: false,
        parts: &[
            Part::Other(classical_note_ui),
            Part::Rows("pi", &["controllers.pi.tau_c_factor"]),
        ],
    },
    Section {
        title: "Sensor faults (Remark 4)",
        open: false,
        parts: &[
            Part::Rows(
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
            ),
            Part::Other(position_quantisation_ui),
        ],
    },
    Section {
        title: "Simulation",
        open: false,
        parts: &[
            Part::Other(sample_time_and_seed_ui),
            Part::Other(fixed_duration_ui),
            Part::Rows("duration", &["simulation.duration"]),
        ],
    },
];

/// Table entries the sections leave out, by path prefix: each is shown another way or is
/// left to config files (they change what is compared, not how). A table entry neither in
/// [`SECTIONS`] nor here fails a test.
#[cfg(test)]
const NOT_IN_SECTIONS: &[&str] = &[
    // Shown by `sample_time_and_seed_ui` (the seed as an exact whole number).
    "simulation.sample_time",
    "simulation.seed",
    // The version of the file format, not a parameter.
    "schema_version",
    // The output scale: c by `normalisation_ui` (while the scales derive from it), the
    // scales themselves as its note; set explicitly in files only.
    "controllers.normalisation.",
    // Φ̂(1) off the diagonal starts at 0 (the normalisation button puts it back there).
    "controllers.phi_init[",
    // The observer's premise box and the vehicle's coefficients (Table 1): files only; the
    // panel scales the vehicle through `plant.*_scale`.
    "observer.premise_max[",
    "plant.vehicle.",
    // One row for the position: y follows x; the other channels' steps are files only.
    "sensors.quantisation[",
    // The waypoint table.
    "trajectory.waypoints[].",
];

/// All parameter sections, in the order of the panel's section table. Returns true when anything
/// changed.
pub fn parameters_ui(ui: &mut Ui, cfg: &mut Config) -> bool {
    let mut changed = false;
    for section in SECTIONS {
        changed |= section_ui(ui, cfg, section);
    }
    changed
}

/// One collapsible section, its parts in order. Returns whether anything changed.
fn section_ui(ui: &mut Ui, cfg: &mut Config, section: &Section) -> bool {
    egui::CollapsingHeader::new(section.title)
        .default_open(section.open)
        .show(ui, |ui| {
            let mut changed = false;
            for part in section.parts {
                changed |= match part {
                    Part::Rows(id, paths) => rows_ui(ui, cfg, id, paths),
                    Part::Other(draw) => draw(ui, cfg),
                };
            }
            changed
        })
        .body_returned
        .unwrap_or(false)
}

/// The switch for detuning MFAC and MFAPC for the delay.
fn detune_ui(ui: &mut Ui, cfg: &mut Config) -> bool {
    ui.checkbox(&mut cfg.controllers.detune_for_delay, "MFAC, MFAPC detuned for the delay (not the paper)")
        .on_hover_text("One written rule (gain margin 2): each input's ρ is scaled down until that axis's nominal loop, closed through the delay MFAC and MFAPC see, stays stable at twice the gain. FMFAPC is not changed. Off (the default): one parameter set for all three, as in Table 2. The Stability tab shows the factors.")
        .changed()
}

/// The AR prediction switch and the choice of control law (eq 22 or 23).
fn prediction_law_ui(ui: &mut Ui, cfg: &mut Config) -> bool {
    let p = &mut cfg.controllers;
    let mut changed = ui
        .checkbox(
            &mut p.ar_prediction,
            "AR prediction of Φ̂(k+1) … (eqs 18–20)",
        )
        .on_hover_text("Ablation: off holds Φ̂(k) over the control horizon.")
        .changed();
    ui.horizontal(|ui| {
        ui.label("Law").on_hover_text("Eq 22 solves the regularised least squares exactly; eq 23 is the paper's simplification, used in its proof (Appendix A).");
        changed |= ui.radio_value(&mut p.law, ControlLaw::Eq22, "eq 22").changed();
        changed |= ui.radio_value(&mut p.law, ControlLaw::Eq23, "eq 23").changed();
    });
    changed
}

/// How the disturbance estimate enters the prediction, the law and the estimator.
fn disturbance_modes_ui(ui: &mut Ui, cfg: &mut Config) -> bool {
    let p = &mut cfg.controllers;
    let mut changed = combo_ui(
        ui,
        "fn_mode",
        (
            "F_N",
            "How the disturbance estimate f̂_d (eq 12) enters the N-step prediction (eq 15).",
        ),
        &mut p.disturbance_prediction,
        &[
            (DisturbancePrediction::Held, "held (eq 15 literally)"),
            (DisturbancePrediction::Accumulated, "accumulated (Σ eq 13)"),
            (DisturbancePrediction::Off, "off (eq 22 as printed)"),
        ],
    );
    changed |= combo_ui(
        ui,
        "law_disturbance",
        ("f̂_d in F_N", "Which disturbance estimate F_N is built from. Eq 12 (the default): the trend less the step the last input change made, which is what persists under eqs 13–15's data model. Estimator's: the trend Δx̂(k) the estimator subtracts, one model for both; measured, it multiplies FMFAPC's input effort by 7–14 at the same MAD (README, Defaults)."),
        &mut p.law_disturbance,
        &[
            (LawDisturbance::Eq12, "eq 12 as printed"),
            (LawDisturbance::Estimator, "the estimator's (trend)"),
        ],
    );
    changed |= combo_ui(
        ui,
        "estimator_disturbance",
        ("f̂_d in eq 17", "Which disturbance the PJM estimator subtracts. Trend: Δx̂(k−1), the disturbance of sample k−1, unbiased for a vehicle whose speed integrates the force. Eq 12: the printed f̂_d(k−1), one sample old; it drives Φ̂ towards Φ/(1 − ρ), ρ the autocorrelation of Δu."),
        &mut p.estimator_disturbance,
        &[
            (EstimatorDisturbance::Trend, "trend Δx̂(k−1)"),
            (EstimatorDisturbance::Eq12, "eq 12 as printed"),
        ],
    );
    changed
}

/// A labelled combo box (`label` = its text and hover help) choosing `value` among
/// `options` (each with its text). Returns whether the choice changed.
fn combo_ui<T: PartialEq + Copy>(
    ui: &mut Ui,
    id: &str,
    (label, help): (&str, &str),
    value: &mut T,
    options: &[(T, &str)],
) -> bool {
    let mut changed = false;
    ui.horizontal(|ui| {
        let label = ui.label(label).on_hover_text(help);
        let shown = options
            .iter()
            .find(|(v, _)| v == value)
            .map_or("", |(_, t)| t);
        egui::ComboBox::from_id_salt(id)
            .selected_text(shown)
            .show_ui(ui, |ui| {
                for (v, text) in options {
                    changed |= ui.selectable_value(value, *v, *text).changed();
                }
            })
            .response
            .labelled_by(label.id);
    });
    changed
}

/// The reset rules' switches.
fn reset_switches_ui(ui: &mut Ui, cfg: &mut Config) -> bool {
    let mut changed = ui
        .checkbox(&mut cfg.controllers.reset.enabled, "reset rules on")
        .on_hover_text("Ablation: off keeps every estimate and prediction as computed (a non-finite one is still put back).")
        .changed();
    changed |= ui
        .checkbox(&mut cfg.controllers.reset.learn_couplings, "learn couplings (not §3.2)")
        .on_hover_text("§3.2 as printed (off, the default): sign(0) = 0, so an element of Φ̂ that starts at 0 is reset whenever it leaves 0 and a diagonal Φ̂(1) stays diagonal. On: such an element learns freely within ±β₂ (an earlier default of this tool; under the delay MFAC then learns a surge → yaw coupling and leaves the comb).")
        .changed();
    changed
}

/// The delay in samples, and a warning when it is not a whole number of them.
fn delay_note_ui(ui: &mut Ui, cfg: &mut Config) -> bool {
    let ts = cfg.simulation.sample_time;
    let d = &cfg.delay;
    let n = (d.seconds / ts).round();
    if (n * ts - d.seconds).abs() > 1e-9 {
        ui.label(style::warn_text(ui, format!("Note: d is not a whole number of samples: the plant's measurement is interpolated, but the observer assumes {n:.0} samples ({:.2} s) and compensates {:+.2} s too much.", n * ts, n * ts - d.seconds)).small());
    } else {
        ui.small(format!(
            "= {n:.0} samples of {ts} s; the observer compensates them."
        ));
    }
    false
}

/// The switch for a varying current (its rows follow).
fn current_variation_ui(ui: &mut Ui, cfg: &mut Config) -> bool {
    let c = &mut cfg.current;
    let mut varying = c.variation.is_some();
    let changed = ui
        .checkbox(&mut varying, "varies (Gauss–Markov)")
        .on_hover_text(
            "Slow random variation of speed and direction (first-order Gauss–Markov, seeded).",
        )
        .changed();
    if changed {
        c.variation = varying.then(CurrentVariation::default);
    }
    changed
}

/// The observer's ablations: disturbance states, fuzzy or single model, its own delay.
fn observer_ablations_ui(ui: &mut Ui, cfg: &mut Config) -> bool {
    let true_delay = cfg.delay.seconds;
    let o = &mut cfg.observer;
    ui.label("Observer ablations");
    let mut changed = ui
        .checkbox(&mut o.disturbance_states, "disturbance states b̂ (off = eq 25's form)")
        .on_hover_text("The lumped current and model-error acceleration as three extra observer states; off, only the velocities are observed.")
        .changed();
    ui.horizontal(|ui| {
        changed |= ui
            .radio_value(&mut o.model, ObserverModel::Fuzzy, "fuzzy, 8 rules (eq 7)")
            .changed();
        changed |= ui
            .radio_value(&mut o.model, ObserverModel::Single, "one linear model")
            .on_hover_text(
                "Linearised at the centre of the premise box: what the fuzzy blend adds.",
            )
            .changed();
    });
    let mut own = o.assumed_delay_s.is_some();
    ui.horizontal(|ui| {
        if ui
            .checkbox(&mut own, "assumed delay")
            .on_hover_text(
                "Ablation: the delay the observer compensates, independent of the true one.",
            )
            .changed()
        {
            o.assumed_delay_s = own.then_some(true_delay);
            changed = true;
        }
        if o.assumed_delay_s.is_none() {
            ui.weak("= the true delay");
        }
    });
    changed
}

/// The sway reference of the guidance law.
fn sway_reference_ui(ui: &mut Ui, cfg: &mut Config) -> bool {
    let g = &mut cfg.guidance;
    let mut changed = false;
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
    changed
}

/// What the classical references are.
fn classical_note_ui(ui: &mut Ui, _cfg: &mut Config) -> bool {
    ui.small("Not in the paper. Gains from Skogestad's SIMC rule on the nominal model (the observer's), linearised at the path's mean speed; no tuning against the others. Switch them on under Controllers.");
    false
}

/// One row for x and y: a position sensor quantises both alike, so y follows x.
fn position_quantisation_ui(_ui: &mut Ui, cfg: &mut Config) -> bool {
    let q = &mut cfg.sensors.quantisation;
    q[1] = q[0];
    false
}

/// The sample time (from the table) and the seed, an exact whole number, in one grid.
fn sample_time_and_seed_ui(ui: &mut Ui, cfg: &mut Config) -> bool {
    grid(ui, "simulation", |ui| {
        let mut c = param_ui(ui, cfg, "simulation.sample_time");
        let seed = params::spec("simulation.seed");
        ui.label(seed.label).on_hover_text(seed.hover_text(cfg));
        ui.label("");
        c |= ui
            .add(egui::DragValue::new(&mut cfg.simulation.seed))
            .changed();
        ui.end_row();
        c
    })
}

/// The switch between a fixed duration and running to the last waypoint.
fn fixed_duration_ui(ui: &mut Ui, cfg: &mut Config) -> bool {
    let end_time = cfg.trajectory.end_time();
    let sim = &mut cfg.simulation;
    let mut fixed = sim.duration.is_some();
    let mut changed = false;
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
    let derived = ResetConfig {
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
    let nu_scale = cfg.nu_scale();
    let tau_scale = cfg.tau_scale();
    ui.small(format!(
        "Normalisation (controller units): τ ⊘ [{:.3} N, {:.3} N, {:.3} N·m] (the actuator limits), ν ⊘ [{:.4} m/s, {:.4} m/s, {:.4} rad/s] (the speed change full thrust gives the nominal vehicle in {:.2} s).",
        tau_scale.x,
        tau_scale.y,
        tau_scale.z,
        nu_scale.x,
        nu_scale.y,
        nu_scale.z,
        cfg.simulation.sample_time / cfg.controllers.normalisation.nominal_pjm
    ));
    changed
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_parameter_of_the_table_has_a_row() {
        let shown: Vec<&str> = SECTIONS
            .iter()
            .flat_map(|s| s.parts)
            .filter_map(|p| match p {
                Part::Rows(_, paths) => Some(*paths),
                Part::Other(_) => None,
            })
            .flatten()
            .copied()
            .collect();
        for path in &shown {
            assert!(params::find(path).is_some(), "{path} is not in the table");
        }
        let missing: Vec<&str> = params::all()
            .iter()
            .map(|p| p.path)
            .filter(|p| !shown.contains(p) && !NOT_IN_SECTIONS.iter().any(|n| p.starts_with(n)))
            .collect();
        assert!(missing.is_empty(), "no row for {missing:?}");
    }
}
