//! Time plots: outputs, inputs, errors, PJM traces and the disturbance estimate, drawn from
//! the latest run up to the playback cursor.

use egui::{Color32, Ui};

use crate::app::runner::RunView;
use crate::app::style;
use crate::core::config::ControllerKind;
use crate::core::sim::{LaneResult, RunResult, Series};

pub mod decimate;
mod plot;

pub use plot::{
    cached_points, input_plot_ui, ladder_step, legend_row_ui, needs_another_frame,
    nice_grid_spacer, readout, tick_label, time_plot_ui, truth_colour, window_bits, window_of,
    with_ticks, x_axis, y_axis, Curve, Provenance, Samples, X_LABEL_SPACING, Y_LABEL_SPACING,
};
use plot::{plot_ui, PIN_PREFIX};

/// Pinned runs (pin number, run), drawn faded and dashed behind the live ones.
pub type Pins = [(usize, std::sync::Arc<RunResult>)];

/// Whether `kind` is on in the live run: a pinned run's curves of a controller switched
/// off since (or by a lesson) would compare against nothing on screen.
pub fn live_has(live: &RunResult, kind: ControllerKind) -> bool {
    live.lanes.iter().any(|l| l.controller == kind)
}

/// One faded, dashed curve per controller of each pinned run that is on in the `live` run:
/// `value(series, i)` for the samples up to time `cursor` (s); with `pjm`, only for
/// controllers that estimate a PJM.
fn pinned_curves<'a>(
    pins: &'a Pins,
    live: &RunResult,
    cursor: f64,
    pjm: bool,
    value: impl Fn(&Series, usize) -> f64 + Copy + 'a,
) -> Vec<Curve<'a>> {
    let mut out = Vec::new();
    for (i, r) in pins {
        let shown = r
            .lanes
            .iter()
            .filter(|l| (!pjm || !l.series.phi.is_empty()) && live_has(live, l.controller));
        for l in shown {
            let s = &l.series;
            let ts = r.config.simulation.sample_time;
            let last = ((cursor / ts).floor().max(0.0) as usize).min(s.len().saturating_sub(1));
            out.push(Curve {
                name: format!("{PIN_PREFIX}{} {}", i + 1, r.name_of(l.controller)),
                colour: style::controller_colour(l.controller).gamma_multiply(0.4),
                samples: Samples::upto(&s.t, last, move |k| value(s, k)),
                dashed: true,
            });
        }
    }
    out
}

fn lanes(view: &RunView) -> impl Iterator<Item = &LaneResult> {
    view.result.lanes.iter()
}

fn diverged_note(ui: &mut Ui, view: &RunView) {
    for l in lanes(view) {
        if let Some(d) = &l.diverged {
            ui.label(style::error_text(
                ui,
                format!("{}: {d} – its curves stop there.", l.controller),
            ));
        }
    }
}

/// Control outputs x, y, ψ against their references (paper Figures 1b–d, 3b–d).
pub fn outputs_ui(ui: &mut Ui, view: &RunView, cursor: f64, pins: &Pins) {
    diverged_note(ui, view);
    let from = Provenance::new(Some(view), pins);
    let last = view.index_at(cursor);
    let refc = style::reference_colour(ui);
    let labels = ["x (m)", "y (m)", "ψ (°)"];
    let (axes, h) = stack_ui(ui, "outputs", &labels);
    for axis in axes {
        let label = labels[axis];
        let mut curves = pinned_curves(pins, &view.result, cursor, false, |s, i| {
            scale(axis, s.eta[i][axis])
        });
        if let Some(first) = view.result.lanes.first() {
            let s = &first.series;
            curves.push(Curve {
                name: "reference".into(),
                colour: refc,
                samples: Samples::upto(&s.t, last, |i| scale(axis, s.reference[i][axis])),
                dashed: true,
            });
        }
        for l in lanes(view) {
            let s = &l.series;
            curves.push(Curve {
                name: view.result.name_of(l.controller).into(),
                colour: style::controller_colour(l.controller),
                samples: Samples::upto(&s.t, last, |i| scale(axis, s.eta[i][axis])),
                dashed: false,
            });
        }
        time_plot_ui(ui, (&format!("out{axis}"), &from), label, curves, cursor, h);
    }
}

/// The plots of a three-plot tab to draw, and their height: all three stacked, or in
/// presentation mode the one picked above them at the whole height, so that one large plot
/// fills the view of a lecture hall (issue 28). The pick is kept per tab.
fn stack_ui(ui: &mut Ui, tab: &str, labels: &[&str; 3]) -> (Vec<usize>, f32) {
    // Each plot has its legend row (about 22 px) above it.
    if !style::presenting(ui.ctx()) {
        return (
            vec![0, 1, 2],
            (ui.available_height() / 3.0 - 30.0).max(100.0),
        );
    }
    let id = egui::Id::unique(("one_plot", tab));
    let mut pick: usize = ui.data_mut(|d| *d.get_persisted_mut_or_default(id));
    ui.horizontal(|ui| {
        ui.label("plot");
        for (i, label) in labels.iter().enumerate() {
            ui.selectable_value(&mut pick, i, *label);
        }
    });
    let pick = pick.min(2);
    ui.data_mut(|d| d.insert_persisted(id, pick));
    (vec![pick], (ui.available_height() - 40.0).max(100.0))
}

fn scale(axis: usize, v: f64) -> f64 {
    if axis == 2 {
        v.to_degrees()
    } else {
        v
    }
}

/// Control inputs F_u, F_v, M_r (paper Figures 1e–g, 3e–g), each on an axis that spans its
/// actuator limit (`plant.vehicle.tau_max`) whatever the run uses of it.
pub fn inputs_ui(ui: &mut Ui, view: &RunView, cursor: f64, pins: &Pins) {
    diverged_note(ui, view);
    let from = Provenance::new(Some(view), pins);
    let last = view.index_at(cursor);
    let tau_max = view.result.config.plant.vehicle.tau_max;
    let labels = ["F_u (N)", "F_v (N)", "M_r (N·m)"];
    let units = ["N", "N", "N·m"];
    let (axes, h) = stack_ui(ui, "inputs", &labels);
    for axis in axes {
        let (label, unit) = (labels[axis], units[axis]);
        let mut curves = pinned_curves(pins, &view.result, cursor, false, |s, i| s.tau[i][axis]);
        curves.extend(lanes(view).map(|l| Curve {
            name: view.result.name_of(l.controller).into(),
            colour: style::controller_colour(l.controller),
            samples: Samples::upto(&l.series.t, last, |i| l.series.tau[i][axis]),
            dashed: false,
        }));
        let limit = (tau_max[axis], unit);
        input_plot_ui(
            ui,
            (&format!("in{axis}"), &from),
            label,
            curves,
            cursor,
            h,
            limit,
        );
    }
}

/// Tracking errors x_d − x, y_d − y, ψ_d − ψ (paper Figures 2b–d, 4b–d).
pub fn errors_ui(ui: &mut Ui, view: &RunView, cursor: f64, pins: &Pins) {
    diverged_note(ui, view);
    let from = Provenance::new(Some(view), pins);
    let last = view.index_at(cursor);
    let labels = ["x_d − x (m)", "y_d − y (m)", "ψ_d − ψ (°)"];
    let (axes, h) = stack_ui(ui, "errors", &labels);
    for axis in axes {
        let label = labels[axis];
        let mut curves = pinned_curves(pins, &view.result, cursor, false, |s, i| {
            scale(axis, s.error[i][axis])
        });
        curves.extend(lanes(view).map(|l| Curve {
            name: view.result.name_of(l.controller).into(),
            colour: style::controller_colour(l.controller),
            samples: Samples::upto(&l.series.t, last, |i| scale(axis, l.series.error[i][axis])),
            dashed: false,
        }));
        time_plot_ui(ui, (&format!("err{axis}"), &from), label, curves, cursor, h);
    }
}

/// Velocities u, v, r against the guidance references x_d(k+1) the controllers track.
pub fn velocities_ui(ui: &mut Ui, view: &RunView, cursor: f64, pins: &Pins) {
    let from = Provenance::new(Some(view), pins);
    let last = view.index_at(cursor);
    let labels = ["u (m/s)", "v (m/s)", "r (°/s)"];
    let (axes, h) = stack_ui(ui, "velocities", &labels);
    for axis in axes {
        let label = labels[axis];
        let mut curves = pinned_curves(pins, &view.result, cursor, false, |s, i| {
            scale(axis, s.nu[i][axis])
        });
        for l in lanes(view) {
            let s = &l.series;
            let c = style::controller_colour(l.controller);
            curves.push(Curve {
                name: view.result.name_of(l.controller).into(),
                colour: c,
                samples: Samples::upto(&s.t, last, |i| scale(axis, s.nu[i][axis])),
                dashed: false,
            });
            curves.push(Curve {
                name: format!("{} reference", view.result.name_of(l.controller)),
                colour: c.gamma_multiply(0.6),
                samples: Samples::upto(&s.t, last, |i| scale(axis, s.nu_ref[i][axis])),
                dashed: true,
            });
        }
        time_plot_ui(ui, (&format!("vel{axis}"), &from), label, curves, cursor, h);
    }
}

/// The 9 elements of Φ̂(k) per controller (paper Figures 2a, 4a), and f̂_d. Returns true
/// when the user switched the true-Jacobian comparison (which needs a new run).
pub fn pjm_ui(
    ui: &mut Ui,
    view: &RunView,
    cursor: f64,
    show_predicted: &mut bool,
    true_pjm: &mut bool,
    pins: &Pins,
) -> bool {
    let mut rerun = false;
    let from = Provenance::new(Some(view), pins);
    // Sized to the view, scrolled when the window is too short for all ten plots.
    let avail = ui.available_height();
    egui::ScrollArea::vertical()
        .id_salt("pjm_scroll")
        .auto_shrink([false; 2])
        .show(ui, |ui| {
            rerun = pjm_header_ui(ui, view, show_predicted, true_pjm);
            pjm_legend_ui(ui, view, *show_predicted, pins);
            let h = ((avail - 220.0) / 3.0 - 10.0).max(90.0);
            ui.columns(3, |cols| {
                for (c, col) in cols.iter_mut().enumerate() {
                    for r in 0..3 {
                        let e = 3 * r + c;
                        let shown = (*show_predicted, truth_colour(col));
                        let curves = pjm_curves(view, cursor, e, shown, pins);
                        let title = format!("φ{}{}", r + 1, c + 1);
                        plot_ui(
                            col,
                            (&format!("phi{e}"), &from),
                            &title,
                            curves,
                            cursor,
                            h,
                            None,
                        );
                    }
                }
            });
            disturbance_estimate_ui(ui, view, cursor);
        });
    rerun
}

/// The PJM view's switches, its notes and how far each Φ̂ is from the truth. Returns
/// whether the true-Jacobian switch changed.
fn pjm_header_ui(
    ui: &mut Ui,
    view: &RunView,
    show_predicted: &mut bool,
    true_pjm: &mut bool,
) -> bool {
    let mut rerun = false;
    // Wrapped: a row wider than a narrow view (1024 points with a lesson open) would widen
    // the scrolled content and push the third PJM column out of sight.
    ui.horizontal_wrapped(|ui| {
        ui.checkbox(show_predicted, "AR prediction Φ̂(k+1) (eqs 18–20), dashed, paler");
        rerun = ui
            .checkbox(true_pjm, "true Jacobian ∂x̄(k+1)/∂ū(k) of the plant, dashed")
            .on_hover_text("Finite differences of the true plant over one sample, in the same normalised units: what the estimator (eq 17) tries to learn. MFAC and MFAPC see the state 1.2 s late, so for them the data hide this relation.")
            .changed();
    });
    ui.small("Normalised units (see the reset panel): the nominal one-sample Jacobian is Φ̂(1). Jumps back to Φ̂(1) are resets (§3.2).");
    if *true_pjm && !view.result.config.recording.true_pjm {
        ui.small("The true Jacobian follows when the pointer is released: a drag's runs leave it out to keep up with the slider.");
    }
    for l in lanes(view) {
        if let (Some(e), Some(w)) = (l.metrics.pjm_rel_error, l.metrics.pjm_within_factor2) {
            ui.small(format!(
                "{}: after 30 s Φ̂ is off the true Jacobian by a median {:.0} % (‖Φ̂ − Φ‖_F / ‖Φ‖_F); φ̂_uu, φ̂_vv, φ̂_rr within 2× of the truth in {:.0} %, {:.0} %, {:.0} % of the samples.",
                l.controller,
                100.0 * e,
                100.0 * w[0],
                100.0 * w[1],
                100.0 * w[2]
            ));
        }
    }
    rerun
}

/// The legend of the nine PJM plots: each estimating controller, the truth (one neutral
/// entry for every controller's), the AR prediction and the pinned runs, where drawn.
fn pjm_legend_ui(ui: &mut Ui, view: &RunView, show_predicted: bool, pins: &Pins) {
    let entry = |name: &str, colour: Color32, dashed: bool| Curve {
        name: name.into(),
        colour,
        samples: Samples::none(),
        dashed,
    };
    let estimating: Vec<&LaneResult> = lanes(view).filter(|l| !l.series.phi.is_empty()).collect();
    let mut legend: Vec<Curve> = estimating
        .iter()
        .map(|l| {
            entry(
                view.result.name_of(l.controller),
                style::controller_colour(l.controller),
                false,
            )
        })
        .collect();
    if estimating.iter().any(|l| !l.series.phi_true.is_empty()) {
        legend.push(entry("true Jacobian (each run's)", truth_colour(ui), true));
    }
    let predicting = estimating
        .iter()
        .find(|l| l.controller != ControllerKind::Mfac);
    if let Some(l) = predicting.filter(|_| show_predicted) {
        let paler = style::controller_colour(l.controller).gamma_multiply(0.6);
        legend.push(entry("AR prediction (paler)", paler, true));
    }
    let pinned = pinned_curves(pins, &view.result, 0.0, true, |_, _| 0.0);
    legend.extend(pinned);
    legend_row_ui(ui, &legend);
}

/// The curves of Φ̂ element `e` (row-major): the pins', then each estimating controller's
/// estimate, the truth where recorded and, if `show_predicted`, its AR prediction.
fn pjm_curves<'a>(
    view: &'a RunView,
    cursor: f64,
    e: usize,
    (show_predicted, truth): (bool, Color32),
    pins: &'a Pins,
) -> Vec<Curve<'a>> {
    let last = view.index_at(cursor);
    let mut curves = pinned_curves(pins, &view.result, cursor, true, move |s, i| s.phi[i][e]);
    // Controllers without a PJM estimate (the PI references) have nothing here.
    for l in lanes(view).filter(|l| !l.series.phi.is_empty()) {
        let colour = style::controller_colour(l.controller);
        curves.push(Curve {
            name: view.result.name_of(l.controller).into(),
            colour,
            samples: Samples::upto(&l.series.t, last, move |i| l.series.phi[i][e]),
            dashed: false,
        });
        if !l.series.phi_true.is_empty() {
            // The neutral truth colour, dashed: never the estimate's colour, so that an
            // estimate far from the truth is seen at a glance.
            curves.push(Curve {
                name: format!("{} true", view.result.name_of(l.controller)),
                colour: truth,
                samples: Samples::upto(
                    &l.series.t,
                    last.min(l.series.phi_true.len().saturating_sub(1)),
                    move |i| l.series.phi_true[i][e],
                ),
                dashed: true,
            });
        }
        if show_predicted && l.controller != ControllerKind::Mfac {
            curves.push(Curve {
                name: format!("{} predicted", view.result.name_of(l.controller)),
                colour: colour.gamma_multiply(0.6),
                samples: Samples::upto(&l.series.t, last, move |i| l.series.phi_pred[i][e]),
                dashed: true,
            });
        }
    }
    curves
}

/// f̂_d (eq 12) of each controller that estimates it, its three axes in one plot.
fn disturbance_estimate_ui(ui: &mut Ui, view: &RunView, cursor: f64) {
    let last = view.index_at(cursor);
    let curves: Vec<Curve> = lanes(view)
        .filter(|l| !l.series.f_d.is_empty())
        .flat_map(|l| {
            (0..3).map(move |a| Curve {
                // One legend entry per controller; the axis is the line style.
                name: view.result.name_of(l.controller).to_string(),
                colour: style::controller_colour(l.controller).gamma_multiply([1.0, 0.7, 0.45][a]),
                samples: Samples::upto(&l.series.t, last, move |i| l.series.f_d[i][a]),
                dashed: a > 0,
            })
        })
        .collect();
    ui.small("f̂_d (eq 12), normalised: u solid, v and r dashed and paler.");
    time_plot_ui(
        ui,
        ("fd", &Provenance::new(Some(view), &[])),
        "f̂_d (–)",
        curves,
        cursor,
        140.0,
    );
}

/// What FMFAPC's fuzzy state observer believes, against the delayed measurement MFAC and
/// MFAPC use and the truth; estimation errors; rule weights h_i(z) (eq 7).
pub fn observer_ui(ui: &mut Ui, view: &RunView, cursor: f64) {
    let Some(l) = view
        .result
        .lanes
        .iter()
        .find(|l| l.controller == ControllerKind::Fmfapc)
    else {
        ui.label("Switch FMFAPC on to see its observer.");
        return;
    };
    let s = &l.series;
    let last = view.index_at(cursor).min(s.len().saturating_sub(1));
    ui.small("The observer corrects its estimate of the delayed state with the measurement, then predicts the present over the delay with the inputs it sent (module docs of core::observer). Its estimate targets the state when the next command acts.");
    // Three rows of two plots, each with its legend and t axis (about 45 points); scrolled
    // where the rule weights' longer legend does not fit.
    let avail = ui.available_height();
    let plots = ObserverPlots {
        from: Provenance::new(Some(view), &[]),
        s,
        last,
        cursor,
        h: ((avail - 20.0) / 3.0 - 45.0).max(90.0),
        estimate: style::controller_colour(ControllerKind::Fmfapc),
        // Amber: neither grey (the truth's) nor a controller's colour.
        measurement: Color32::from_rgb(230, 160, 40),
        truth: truth_colour(ui),
    };
    egui::ScrollArea::vertical()
        .id_salt("observer_scroll")
        .auto_shrink([false; 2])
        .show(ui, |ui| {
            ui.columns(2, |cols| {
                let axes = [(3usize, "u (m/s)"), (5, "r (°/s)")];
                for (col, (axis, label)) in cols.iter_mut().zip(axes) {
                    plots.axis_ui(col, axis, label);
                }
            });
            ui.columns(2, |cols| {
                plots.position_error_ui(&mut cols[0]);
                plots.rule_weights_ui(&mut cols[1]);
            });
        });
}

/// The observer view's run, cursor, plot height and colours.
struct ObserverPlots<'a> {
    /// The run's provenance (no pins: the observer view shows none).
    from: Provenance,
    s: &'a Series,
    /// The last sample shown.
    last: usize,
    cursor: f64,
    /// Height of each plot.
    h: f32,
    estimate: Color32,
    measurement: Color32,
    truth: Color32,
}

impl ObserverPlots<'_> {
    /// Truth, delayed measurement and estimate of the velocity `axis` (3: u, 5: r) of the
    /// recorded state, and the estimate's and the measurement's errors.
    fn axis_ui(&self, ui: &mut Ui, axis: usize, label: &str) {
        let (s, last) = (self.s, self.last);
        let sc = |v: f64| if axis == 5 { v.to_degrees() } else { v };
        let curves = vec![
            Curve {
                name: "true".into(),
                colour: self.truth,
                samples: Samples::upto(&s.t, last, |i| sc(s.nu[i][axis - 3])),
                dashed: false,
            },
            Curve {
                name: "delayed measurement".into(),
                colour: self.measurement,
                samples: Samples::upto(&s.t, last, |i| sc(s.measured[i][axis])),
                dashed: true,
            },
            Curve {
                name: "observer estimate".into(),
                colour: self.estimate,
                samples: Samples::upto(&s.t, last, |i| sc(s.believed[i][axis])),
                dashed: false,
            },
        ];
        time_plot_ui(
            ui,
            (&format!("obs{axis}"), &self.from),
            label,
            curves,
            self.cursor,
            self.h,
        );
        let err = vec![
            Curve {
                name: "estimate − true".into(),
                colour: self.estimate,
                samples: Samples::upto(&s.t, last, |i| sc(s.believed[i][axis] - s.nu[i][axis - 3])),
                dashed: false,
            },
            Curve {
                name: "measurement − true".into(),
                colour: self.measurement,
                samples: Samples::upto(&s.t, last, |i| sc(s.measured[i][axis] - s.nu[i][axis - 3])),
                dashed: true,
            },
        ];
        let (id, title) = (format!("obserr{axis}"), format!("error {label}"));
        time_plot_ui(ui, (&id, &self.from), &title, err, self.cursor, self.h);
    }

    /// The estimate's and the measurement's horizontal distance from the true position.
    fn position_error_ui(&self, ui: &mut Ui) {
        let (s, last) = (self.s, self.last);
        // Horizontal distance (m) of a recorded [x, y, …] from the true position.
        let position_error =
            |v: &[f64; 6], i: usize| (v[0] - s.eta[i][0]).hypot(v[1] - s.eta[i][1]);
        let pos = vec![
            Curve {
                name: "estimate − true".into(),
                colour: self.estimate,
                samples: Samples::upto(&s.t, last, |i| position_error(&s.believed[i], i)),
                dashed: false,
            },
            Curve {
                name: "measurement − true".into(),
                colour: self.measurement,
                samples: Samples::upto(&s.t, last, |i| position_error(&s.measured[i], i)),
                dashed: true,
            },
        ];
        time_plot_ui(
            ui,
            ("obspos", &self.from),
            "position error (m)",
            pos,
            self.cursor,
            self.h,
        );
    }

    /// The fuzzy rules' weights h_i(z) (eq 7), where recorded.
    fn rule_weights_ui(&self, ui: &mut Ui) {
        let (s, last) = (self.s, self.last);
        if s.weights.is_empty() {
            return;
        }
        let names = ["u low", "u high"];
        let rules = s.weights[0].len();
        let curves = (0..rules)
            .map(|r| Curve {
                name: format!(
                    "rule {}: {} |v| {} |r| {}",
                    r + 1,
                    names[r & 1],
                    ["low", "high"][(r >> 1) & 1],
                    ["low", "high"][(r >> 2) & 1]
                ),
                colour: rule_colour(r, rules),
                samples: Samples::upto(&s.t, last.min(s.weights.len() - 1), move |i| {
                    s.weights[i][r]
                }),
                dashed: false,
            })
            .collect();
        time_plot_ui(
            ui,
            ("weights", &self.from),
            "h_i(z) (eq 7)",
            curves,
            self.cursor,
            self.h,
        );
    }
}

/// Colour of fuzzy rule `r` of `rules`: hues evenly around the wheel, alternately lighter
/// and darker so that neighbours differ in two ways (the weights' curves cross often).
fn rule_colour(r: usize, rules: usize) -> Color32 {
    let hue = r as f32 / rules.max(1) as f32;
    let value = if r.is_multiple_of(2) { 0.95 } else { 0.7 };
    egui::ecolor::Hsva::new(hue, 0.8, value, 1.0).into()
}
