//! SVG figures like the paper's Figures 1–4, drawn from run results.
//!
//! Two layers, in their own files:
//!
//! * the generic SVG line-plot writer: [`Figure`] (a title, notes, a legend and a grid of
//!   [`Panel`]s), each panel with axes, "nice" ticks ([`nice_ticks`]), axis titles,
//!   [`Line`]s, [`Marker`]s and vertical [`Rule`]s. It knows nothing about runs. Its files,
//!   each using only those listed before it: `xml.rs` (escaping, an infallible text buffer),
//!   `elements.rs` (the data a figure is drawn from), `axis.rs` (ranges and ticks),
//!   `decimation.rs`, `path.rs` (clipped polylines), `marker.rs`, `panel.rs` (one panel),
//!   `legend.rs` and `svg.rs` (the document);
//! * the paper's figures built on it from a [`RunResult`] (this file): [`paths_svg`]
//!   (Figure 1a/3a), [`outputs_svg`] (1b–d/3b–d), [`inputs_svg`] (1e–g/3e–g), [`pjm_svg`]
//!   (2a/4a) and [`errors_svg`] (2b–d/4b–d); [`figure_set`] returns all five with file names.
//!
//! Long lines are thinned by [`decimate`] (`decimation.rs`), which keeps every bucket's
//! minimum and maximum so peaks survive ([`decimate_by`] with another [`Keep`] rule for
//! other budgets); the dashboard reduces its plots per pixel column instead
//! (`app::panels::plots::decimate`).
//!
//! Colours are fixed per controller ([`controller_colour`], from its
//! [`crate::core::control::controller::ControllerSpec`], the palette the dashboard uses too):
//! FMFAPC green, MFAPC blue, MFAC red, PI purple, Smith-PI orange; the reference is black and
//! dashed. A controller that diverged simply has a shorter series: what there is is drawn,
//! its legend entry says when it diverged, the time plots mark that instant with a dotted
//! vertical rule, and the notes under the title give the reason.
//!
//! Coordinates: x–y plots use the inertial frame of the simulation (x to the right, y up,
//! both in m, equal scale on both axes); the heading ψ is measured from the x axis towards
//! the y axis. Time is in s from the start of the run.
//!
//! The output is plain SVG 1.1 with presentation attributes only (no CSS, no scripts, no
//! external resources), so browsers, Inkscape and ImageMagick all render it. Every number
//! written is finite: points that are NaN, infinite or absurdly large (|v| ≥ 1e150) break the
//! line instead. This module uses neither the file system nor a clock, so it runs unchanged in
//! the browser build.

mod axis;
mod decimation;
mod elements;
mod legend;
mod marker;
mod panel;
mod path;
mod svg;
mod xml;

pub use axis::nice_ticks;
pub use decimation::{decimate, decimate_by, decimate_keeping, Keep, BREAK};
pub use elements::{Line, LineStyle, Marker, MarkerShape, Panel, Rule};
pub use svg::{Figure, MAX_POINTS};
pub use xml::escape_xml;

use crate::core::config::{Config, ControllerKind};
use crate::core::sim::{LaneResult, RunResult};
use decimation::plottable;

/// Line colour of the reference (black; drawn dashed).
pub const REFERENCE_COLOUR: &str = "#000000";

/// The fixed colour of a controller's lines as `#rrggbb`: its registry colour
/// ([`crate::core::control::controller::ControllerSpec::colour`], sRGB), as on the dashboard.
pub fn controller_colour(kind: ControllerKind) -> String {
    let [r, g, b] = kind.spec().colour;
    format!("#{r:02x}{g:02x}{b:02x}")
}

/// Legend text of a lane of `r`: the controller's name (a script's own), and when it
/// diverged.
fn lane_label(r: &RunResult, l: &LaneResult) -> String {
    let name = r.name_of(l.controller);
    match &l.diverged {
        Some(d) => format!("{name} (diverged at t = {:.1} s)", d.time),
        None => name.to_string(),
    }
}

/// One line of `lane` against time, from `f` of each sample (lengths may differ in a
/// hand-made result: the shorter wins).
fn time_line<T>(r: &RunResult, l: &LaneResult, values: &[T], f: impl Fn(&T) -> f64) -> Line {
    let points = l
        .series
        .t
        .iter()
        .zip(values)
        .map(|(&t, v)| [t, f(v)])
        .collect();
    lane_line(r, l, points)
}

/// Drawing layer of the reference: on top of everything (it is dashed, so lines under it
/// stay visible).
const REFERENCE_LAYER: i32 = 3;

/// A lane's line: its colour and legend text, on its layer (earlier in the table order is
/// drawn on top: FMFAPC above MFAPC above MFAC above the references).
fn lane_line(r: &RunResult, l: &LaneResult, points: Vec<[f64; 2]>) -> Line {
    let layer = 2 - l.controller.index() as i32;
    Line::new(lane_label(r, l), controller_colour(l.controller), points).on_layer(layer)
}

/// The reference of the longest recorded lane, as one line per component.
fn reference_line(r: &RunResult, f: impl Fn(&[f64; 3]) -> f64) -> Option<Line> {
    let lane = r
        .lanes
        .iter()
        .max_by_key(|l| l.series.t.len().min(l.series.reference.len()))?;
    let s = &lane.series;
    if s.t.is_empty() || s.reference.is_empty() {
        return None;
    }
    let points =
        s.t.iter()
            .zip(&s.reference)
            .map(|(&t, v)| [t, f(v)])
            .collect();
    Some(
        Line::new("reference", REFERENCE_COLOUR, points)
            .styled(LineStyle::Dashed)
            .on_layer(REFERENCE_LAYER),
    )
}

/// Run parameters and divergence reasons, for the notes under a title.
fn run_notes(r: &RunResult) -> Vec<String> {
    let c: &Config = &r.config;
    let mut notes = vec![format!(
        "T_s = {} s · measurement delay d = {} s · current {:.2} m/s towards {}° · seed {}",
        c.simulation.sample_time,
        c.delay.seconds,
        c.current.speed,
        c.current.direction_deg,
        c.simulation.seed
    )];
    for l in &r.lanes {
        if let Some(d) = &l.diverged {
            let value = if d.value.abs() < 1e6 {
                format!("{:.3}", d.value)
            } else {
                format!("{:.3e}", d.value)
            };
            notes.push(format!(
                "{} diverged at t = {:.1} s: {} = {value} ({})",
                r.name_of(l.controller),
                d.time,
                d.quantity,
                d.bound
            ));
        }
    }
    notes
}

fn figure(r: &RunResult, what: &str) -> Figure {
    let name = if r.config.name.trim().is_empty() {
        "auvlab run".to_string()
    } else {
        r.config.name.clone()
    };
    let mut f = Figure::new(format!("{name}: {what}"));
    f.notes = run_notes(r);
    f
}

/// Time axis of the run: [0, duration], widened to any recorded sample outside it.
fn time_range(r: &RunResult) -> Option<[f64; 2]> {
    let mut lo: f64 = 0.0;
    let mut hi = r.config.duration();
    for l in &r.lanes {
        for &t in l.series.t.iter().filter(|t| t.is_finite()) {
            lo = lo.min(t);
            hi = hi.max(t);
        }
    }
    (hi.is_finite() && hi > lo).then_some([lo, hi])
}

/// Rules at the divergence time of each diverged lane.
fn divergence_rules(r: &RunResult) -> Vec<Rule> {
    r.lanes
        .iter()
        .filter_map(|l| {
            l.diverged.as_ref().map(|d| Rule {
                x: d.time,
                colour: controller_colour(l.controller),
                label: format!("{} diverged", r.name_of(l.controller)),
            })
        })
        .collect()
}

/// Panels of three time series: for each `(title, y label, component)` one panel with the
/// reference (if `with_reference`) and every lane; `scale` converts the stored unit.
fn time_panels(
    r: &RunResult,
    specs: &[(&str, &str, usize, f64)],
    values: impl Fn(&LaneResult) -> &[[f64; 3]],
    with_reference: bool,
) -> Vec<Panel> {
    let x_range = time_range(r);
    specs
        .iter()
        .map(|&(title, y_label, i, scale)| {
            let mut p = Panel::new(title, "t (s)", y_label);
            p.x_range = x_range;
            p.rules = divergence_rules(r);
            if with_reference {
                p.lines.extend(reference_line(r, |v| v[i] * scale));
            }
            for l in &r.lanes {
                p.lines.push(time_line(r, l, values(l), |v| v[i] * scale));
            }
            p
        })
        .collect()
}

/// Figure 1a / 3a: the x–y paths of every controller over the reference.
///
/// Inertial frame, x to the right and y up, both in m, equal scale. The reference is the
/// waypoint polyline (black, dashed) with the waypoints as hollow squares; each controller's
/// true path η = (x, y) is drawn in its colour, with a triangle at its final pose pointing along
/// its final heading ψ.
pub fn paths_svg(r: &RunResult) -> String {
    let mut f = figure(r, "x–y tracking paths");
    f.width = 760.0;
    let mut p = Panel::new("(a) Tracking paths", "x (m)", "y (m)");
    p.equal_aspect = true;
    let wps = &r.config.trajectory.waypoints;
    p.lines.push(
        Line::new(
            "reference",
            REFERENCE_COLOUR,
            wps.iter().map(|w| [w.x, w.y]).collect(),
        )
        .styled(LineStyle::Dashed)
        .on_layer(REFERENCE_LAYER),
    );
    for l in &r.lanes {
        let points = l.series.eta.iter().map(|e| [e[0], e[1]]).collect();
        p.lines.push(lane_line(r, l, points));
    }
    for w in wps {
        p.markers.push(Marker {
            at: [w.x, w.y],
            shape: MarkerShape::Square,
            colour: REFERENCE_COLOUR.into(),
            filled: false,
            legend: Some("waypoint".into()),
        });
    }
    for l in &r.lanes {
        // The last pose that can be drawn (a diverged series may end in NaN).
        if let Some(e) = l.series.eta.iter().rev().find(|e| plottable(&[e[0], e[1]])) {
            p.markers.push(Marker {
                at: [e[0], e[1]],
                shape: MarkerShape::Heading(e[2]),
                colour: controller_colour(l.controller),
                filled: true,
                legend: Some("final pose (points along ψ)".into()),
            });
        }
    }
    f.panels.push(p);
    f.to_svg()
}

/// Figure 1b–d / 3b–d: the control outputs x (m), y (m) and yaw ψ (°, continuous) of every
/// controller against time (s), with the reference x_d, y_d and path heading ψ_d dashed.
pub fn outputs_svg(r: &RunResult) -> String {
    let mut f = figure(r, "control outputs");
    let deg = 180.0 / std::f64::consts::PI;
    f.panels = time_panels(
        r,
        &[
            ("(b) x position", "x (m)", 0, 1.0),
            ("(c) y position", "y (m)", 1, 1.0),
            ("(d) Yaw", "ψ (°)", 2, deg),
        ],
        |l| &l.series.eta,
        true,
    );
    f.to_svg()
}

/// Figure 1e–g / 3e–g: the commanded control inputs F_u (N), F_v (N) and M_r (N·m) of every
/// controller against time (s), as sent to the actuators (after saturation, before any
/// actuation delay).
pub fn inputs_svg(r: &RunResult) -> String {
    let mut f = figure(r, "control inputs");
    f.panels = time_panels(
        r,
        &[
            ("(e) Surge force", "F_u (N)", 0, 1.0),
            ("(f) Sway force", "F_v (N)", 1, 1.0),
            ("(g) Yaw moment", "M_r (N·m)", 2, 1.0),
        ],
        |l| &l.series.tau,
        false,
    );
    f.to_svg()
}

/// Figure 2a / 4a: the nine elements φ_ij of the estimated pseudo-Jacobian matrix Φ̂(k) of
/// every controller against time (s), one small panel each in a 3 × 3 grid laid out like
/// the matrix. Row i is the output (u, v, r), column j the input (F_u, F_v, M_r); the values
/// are in the controllers' normalised units (ν ⊘ ν_s per τ ⊘ τ_s, dimensionless).
pub fn pjm_svg(r: &RunResult) -> String {
    let mut f = figure(r, "estimated PJM Φ(k)");
    f.width = 1050.0;
    f.columns = 3;
    f.plot_height = 150.0;
    let outputs = ["u", "v", "r"];
    let inputs = ["F_u", "F_v", "M_r"];
    let x_range = time_range(r);
    for i in 0..3 {
        for j in 0..3 {
            // Plain-text subscripts: not every SVG renderer has fonts with ₁₂₃.
            let title = format!("φ_{}{}: {} per {}", i + 1, j + 1, outputs[i], inputs[j]);
            let mut p = Panel::new(title, "t (s)", "normalised (–)");
            p.x_range = x_range;
            p.rules = divergence_rules(r);
            for l in r.lanes.iter().filter(|l| !l.series.phi.is_empty()) {
                p.lines
                    .push(time_line(r, l, &l.series.phi, |v| v[3 * i + j]));
            }
            f.panels.push(p);
        }
    }
    f.to_svg()
}

/// Figure 2b–d / 4b–d: the tracking errors x_d − x (m), y_d − y (m) and the wrapped yaw
/// error ψ_d − ψ (°, in ±180°) of every controller against time (s).
pub fn errors_svg(r: &RunResult) -> String {
    let mut f = figure(r, "tracking errors");
    let deg = 180.0 / std::f64::consts::PI;
    for l in &r.lanes {
        let m = &l.metrics;
        f.notes.push(format!(
            "{}: MAD x {:.3} m, y {:.3} m, yaw {:.3}° over {} samples",
            r.name_of(l.controller),
            m.x.mad,
            m.y.mad,
            m.yaw.mad,
            m.samples
        ));
    }
    f.panels = time_panels(
        r,
        &[
            ("(b) x error", "x_d − x (m)", 0, 1.0),
            ("(c) y error", "y_d − y (m)", 1, 1.0),
            ("(d) Yaw error", "ψ_d − ψ (°)", 2, deg),
        ],
        |l| &l.series.error,
        false,
    );
    f.to_svg()
}

/// All five figures of a run as `(file name, SVG)`: `paths.svg`, `outputs.svg`,
/// `inputs.svg`, `pjm.svg`, `errors.svg`.
pub fn figure_set(r: &RunResult) -> Vec<(String, String)> {
    vec![
        ("paths.svg".to_string(), paths_svg(r)),
        ("outputs.svg".to_string(), outputs_svg(r)),
        ("inputs.svg".to_string(), inputs_svg(r)),
        ("pjm.svg".to_string(), pjm_svg(r)),
        ("errors.svg".to_string(), errors_svg(r)),
    ]
}
