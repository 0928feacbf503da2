//! The x–y view: reference path and waypoints, each controller's path up to the playback
//! cursor with the vehicle drawn at its pose, and the trajectory editor (drag a waypoint,
//! click to add one at the end, select and delete), plus the waypoint table.

use egui::{Color32, Ui};
use egui_plot::{Legend, Line, LineStyle, MarkerShape, Plot, PlotPoint, Points, Polygon};

use crate::app::panels::plots::{self, decimate::reduce_path, decimate::Window};
use crate::app::runner::RunView;
use crate::app::style;
use crate::core::error::FieldError;
use crate::core::trajectory::{Trajectory, Waypoint, MAX_COORD_M, MAX_TIME_S};

/// Editing state of the x–y view.
#[derive(Debug, Default)]
pub struct PathEditor {
    /// Edit mode on: dragging moves waypoints instead of panning the view.
    pub editing: bool,
    /// Selected waypoint.
    pub selected: Option<usize>,
    dragging: Option<usize>,
}

/// Pick radius around a waypoint, in points (screen).
const PICK_RADIUS: f32 = 10.0;
/// Speed assumed for a waypoint added after the last one, m/s.
const DEFAULT_LEG_SPEED: f64 = 0.5;

fn vehicle_outline(x: f64, y: f64, psi: f64, length: f64) -> Vec<[f64; 2]> {
    let (s, c) = psi.sin_cos();
    let pts = [(0.6, 0.0), (-0.4, 0.25), (-0.25, 0.0), (-0.4, -0.25)];
    pts.iter()
        .map(|(a, b)| {
            let (px, py) = (a * length, b * length);
            [x + c * px - s * py, y + s * px + c * py]
        })
        .collect()
}

impl PathEditor {
    /// Draws the view, with the `pins` (pin number, run) faded behind; returns true when the
    /// trajectory was edited.
    pub fn ui(
        &mut self,
        ui: &mut Ui,
        traj: &mut Trajectory,
        view: Option<&RunView>,
        cursor: f64,
        show_vehicles: &mut bool,
        pins: &[(usize, std::sync::Arc<crate::core::sim::RunResult>)],
    ) -> bool {
        let mut changed = self.toolbar_ui(ui, traj, show_vehicles);
        let mut drawing = Drawing {
            wp: traj.waypoints.iter().map(|w| [w.x, w.y]).collect(),
            selected: self.selected,
            refc: style::reference_colour(ui),
            lines: pinned_lines(pins, view.map(|v| &v.result)),
            poses: Vec::new(),
            from: plots::Provenance::new(view, pins),
            cache_id: ui.make_persistent_id("paths reduced"),
        };
        if let Some(v) = view {
            let (lines, poses) = (&mut drawing.lines, &mut drawing.poses);
            live_lines(v, cursor, *show_vehicles, lines, poses);
        }
        let ppp = ui.ctx().pixels_per_point();
        let resp = paths_plot(self.editing).show(ui, move |plot_ui| {
            let used = drawing.draw(plot_ui, ppp);
            (plot_ui.pointer_coordinate(), *plot_ui.transform(), used)
        });
        let (pointer, transform, used) = resp.inner;
        if plots::needs_another_frame(&used, &plots::window_of(&resp.transform, ppp)) {
            ui.ctx().request_repaint();
        }
        if self.editing {
            changed |= self.handle_edit(&resp.response, pointer, &transform, traj);
        }
        changed
    }

    /// The switches above the view, the selected waypoint and its Delete (button or key).
    /// Returns whether a waypoint was deleted.
    fn toolbar_ui(&mut self, ui: &mut Ui, traj: &mut Trajectory, show_vehicles: &mut bool) -> bool {
        let mut changed = false;
        ui.horizontal(|ui| {
            ui.checkbox(show_vehicles, "vehicles")
                .on_hover_text("Draw each vehicle at its pose at the playback time.");
            ui.toggle_value(&mut self.editing, "Edit trajectory")
                .on_hover_text("Drag a waypoint to move it, click empty space to add one after the last, click a waypoint to select it, Delete removes it.");
            if self.editing {
                if let Some(i) = self.selected {
                    ui.label(format!("waypoint {i} selected"));
                    if ui.button("delete").clicked() {
                        changed |= self.delete(traj, i);
                    }
                } else {
                    ui.small("click a waypoint to select it");
                }
            }
        });
        if self.editing {
            if let Some(i) = self.selected {
                let del = ui.input(|inp| {
                    inp.key_pressed(egui::Key::Delete) || inp.key_pressed(egui::Key::Backspace)
                });
                if del && ui.memory(|m| m.focused().is_none()) {
                    changed |= self.delete(traj, i);
                }
            }
        }
        changed
    }

    fn nearest(
        traj: &Trajectory,
        transform: &egui_plot::PlotTransform,
        screen: egui::Pos2,
    ) -> Option<usize> {
        traj.waypoints
            .iter()
            .enumerate()
            .map(|(i, w)| {
                (
                    i,
                    transform
                        .position_from_point(&PlotPoint::new(w.x, w.y))
                        .distance(screen),
                )
            })
            .filter(|(_, d)| *d <= PICK_RADIUS)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(i, _)| i)
    }

    fn handle_edit(
        &mut self,
        response: &egui::Response,
        pointer: Option<PlotPoint>,
        transform: &egui_plot::PlotTransform,
        traj: &mut Trajectory,
    ) -> bool {
        let screen = response.interact_pointer_pos().or(response.hover_pos());
        let mut changed = false;
        if response.drag_started() {
            self.dragging = screen.and_then(|s| Self::nearest(traj, transform, s));
            if self.dragging.is_some() {
                self.selected = self.dragging;
            }
        }
        if let (Some(i), Some(p)) = (self.dragging, pointer) {
            if response.dragged() {
                if let Some(w) = traj.waypoints.get_mut(i) {
                    changed |= move_waypoint(w, p.x, p.y);
                }
            }
        }
        if response.drag_stopped() {
            self.dragging = None;
        }
        if response.clicked() {
            match screen.and_then(|s| Self::nearest(traj, transform, s)) {
                Some(i) => self.selected = Some(i),
                None => {
                    if let Some(p) = pointer {
                        changed |= append_waypoint(traj, p.x, p.y);
                        self.selected = Some(traj.waypoints.len() - 1);
                    }
                }
            }
        }
        changed
    }

    /// Forgets the selection and any drag: they point into a trajectory that has just been
    /// replaced (by a scenario switch, an import, a reset or an undo).
    pub fn trajectory_replaced(&mut self) {
        self.selected = None;
        self.dragging = None;
    }

    fn delete(&mut self, traj: &mut Trajectory, i: usize) -> bool {
        if i < traj.waypoints.len() {
            traj.waypoints.remove(i);
            self.selected = None;
            return true;
        }
        false
    }
}

/// Rounds a coordinate to the editor's 0.1 m grid.
fn snap(v: f64) -> f64 {
    (v * 10.0).round() / 10.0
}

/// Moves `w` to (x, y) on the 0.1 m grid; true only if that moved it, so that holding a
/// dragged waypoint still does not restart the run every frame.
fn move_waypoint(w: &mut Waypoint, x: f64, y: f64) -> bool {
    if !(x.is_finite() && y.is_finite()) {
        return false;
    }
    let (x, y) = (snap(x), snap(y));
    if (w.x, w.y) == (x, y) {
        return false;
    }
    (w.x, w.y) = (x, y);
    true
}

/// Adds a waypoint at (x, y) after the last one, timed at the previous leg's speed.
pub fn append_waypoint(traj: &mut Trajectory, x: f64, y: f64) -> bool {
    if !(x.is_finite() && y.is_finite()) {
        return false;
    }
    let (x, y) = (snap(x), snap(y));
    let w = traj.waypoints.as_slice();
    let speed = match w {
        [.., a, b] if b.t > a.t => {
            let d = ((b.x - a.x).powi(2) + (b.y - a.y).powi(2)).sqrt();
            let s = d / (b.t - a.t);
            if s > 0.05 {
                s
            } else {
                DEFAULT_LEG_SPEED
            }
        }
        _ => DEFAULT_LEG_SPEED,
    };
    let t = match w.last() {
        Some(l) => {
            let d = ((x - l.x).powi(2) + (y - l.y).powi(2)).sqrt();
            (l.t + (d / speed).max(1.0)).round()
        }
        None => 0.0,
    };
    traj.waypoints.push(Waypoint::new(t, x, y));
    true
}

/// The waypoint table, editable, with its validation problems listed under it. Returns true
/// when a value changed.
pub fn waypoint_table_ui(ui: &mut Ui, traj: &mut Trajectory, selected: &mut Option<usize>) -> bool {
    let mut changed = false;
    let mut remove = None;
    egui::ScrollArea::vertical()
        .id_salt("waypoints")
        .max_height(220.0)
        .show(ui, |ui| {
            egui::Grid::new("waypoint_table")
                .striped(true)
                .num_columns(5)
                .show(ui, |ui| {
                    ui.strong("#");
                    ui.strong("t (s)");
                    ui.strong("x (m)");
                    ui.strong("y (m)");
                    ui.label("");
                    ui.end_row();
                    for (i, w) in traj.waypoints.iter_mut().enumerate() {
                        if ui
                            .selectable_label(*selected == Some(i), i.to_string())
                            .clicked()
                        {
                            *selected = Some(i);
                        }
                        changed |= ui
                            .add(
                                egui::DragValue::new(&mut w.t)
                                    .speed(0.5)
                                    .range(0.0..=MAX_TIME_S),
                            )
                            .changed();
                        changed |= ui
                            .add(
                                egui::DragValue::new(&mut w.x)
                                    .speed(0.2)
                                    .range(-MAX_COORD_M..=MAX_COORD_M),
                            )
                            .changed();
                        changed |= ui
                            .add(
                                egui::DragValue::new(&mut w.y)
                                    .speed(0.2)
                                    .range(-MAX_COORD_M..=MAX_COORD_M),
                            )
                            .changed();
                        if ui
                            .small_button("del")
                            .on_hover_text("Delete this waypoint")
                            .clicked()
                        {
                            remove = Some(i);
                        }
                        ui.end_row();
                    }
                });
        });
    if let Some(i) = remove {
        traj.waypoints.remove(i);
        *selected = None;
        changed = true;
    }
    if ui
        .button("+ add waypoint")
        .on_hover_text("Adds one 10 m further along x after the last.")
        .clicked()
    {
        let (x, y) = traj
            .waypoints
            .last()
            .map_or((0.0, 0.0), |w| (w.x + 10.0, w.y));
        changed |= append_waypoint(traj, x, y);
    }
    let mut errors: Vec<FieldError> = Vec::new();
    traj.validate(&mut errors);
    for e in &errors {
        ui.label(style::error_text(ui, format!("Invalid: {e}")));
    }
    changed
}

/// A path line: legend name (empty: none), colour, and the poses [x, y, ψ] it goes through.
type PathLine<'a> = (String, Color32, &'a [[f64; 3]]);

/// What the x–y view draws.
struct Drawing<'a> {
    /// The waypoints.
    wp: Vec<[f64; 2]>,
    /// The selected waypoint.
    selected: Option<usize>,
    /// The reference's colour.
    refc: Color32,
    /// The pinned and live paths.
    lines: Vec<PathLine<'a>>,
    /// The vehicles' outlines at the playback time, with their colours.
    poses: Vec<(Color32, Vec<[f64; 2]>)>,
    /// Which runs the paths come from (a key of their reduced points).
    from: plots::Provenance,
    /// Where the reduced points are cached.
    cache_id: egui::Id,
}

/// What the paths' reduced points were computed for: the runs, each line's name and
/// length, the window bit for bit.
type PathKey = (plots::Provenance, Vec<(String, usize)>, [u64; 6]);

impl Drawing<'_> {
    /// Draws it all into the plot (`pixels_per_point` physical pixels a point); returns the
    /// window the paths were reduced for.
    fn draw(self, plot_ui: &mut egui_plot::PlotUi<'_>, pixels_per_point: f32) -> Window {
        plot_ui.line(
            Line::new("reference", self.wp.clone())
                .color(self.refc)
                .style(LineStyle::dashed_loose())
                .allow_band(false),
        );
        plot_ui.points(
            Points::new("waypoints", self.wp.clone())
                .color(self.refc)
                .radius(3.5)
                .shape(MarkerShape::Circle),
        );
        if let Some(p) = self.selected.and_then(|i| self.wp.get(i)) {
            plot_ui.points(
                Points::new("selected", vec![*p])
                    .color(Color32::YELLOW)
                    .radius(7.0)
                    .filled(false),
            );
        }
        let window = plots::window_of(plot_ui.transform(), pixels_per_point);
        let key: PathKey = (
            self.from,
            self.lines
                .iter()
                .map(|l| (l.0.clone(), l.2.len()))
                .collect(),
            plots::window_bits(&window),
        );
        let reduced = plots::cached_points(plot_ui.ctx(), self.cache_id, key, || {
            let xy = |poses: &[[f64; 3]], i: usize| [poses[i][0], poses[i][1]];
            let lines = self.lines.iter();
            lines
                .map(|l| reduce_path(l.2.len(), |i| xy(l.2, i), &window))
                .collect()
        });
        for ((name, colour, _), pts) in self.lines.into_iter().zip(reduced.iter()) {
            plot_ui.line(
                Line::new(name, pts.clone())
                    .color(colour)
                    .width(1.5)
                    .allow_band(false),
            );
        }
        for (colour, outline) in self.poses {
            plot_ui.polygon(
                Polygon::new("", outline)
                    .fill_color(colour)
                    .stroke(egui::Stroke::new(1.0, colour)),
            );
        }
        window
    }
}

/// Legend entry of every pinned path (egui_plot merges entries of one name); the chips
/// above the view say what each pin is.
const PINNED_LEGEND: &str = "pinned runs (faded)";

/// The pinned runs' paths, faded, of the controllers on in the `live` run (all while there
/// is none). They come first, so that the live ones are drawn over them.
fn pinned_lines<'a>(
    pins: &'a [(usize, std::sync::Arc<crate::core::sim::RunResult>)],
    live: Option<&crate::core::sim::RunResult>,
) -> Vec<PathLine<'a>> {
    let mut lines = Vec::new();
    for (_, r) in pins {
        let on = |l: &&crate::core::sim::LaneResult| {
            live.is_none_or(|v| crate::app::panels::plots::live_has(v, l.controller))
        };
        for l in r.lanes.iter().filter(on) {
            lines.push((
                PINNED_LEGEND.to_string(),
                style::controller_colour(l.controller).gamma_multiply(0.35),
                &l.series.eta[..],
            ));
        }
    }
    lines
}

/// The run's paths up to the playback time `cursor` (into `lines`) and, if `show_vehicles`,
/// each vehicle's pose there (into `poses`).
fn live_lines<'a>(
    v: &'a RunView,
    cursor: f64,
    show_vehicles: bool,
    lines: &mut Vec<PathLine<'a>>,
    poses: &mut Vec<(Color32, Vec<[f64; 2]>)>,
) {
    let last = v.index_at(cursor);
    // In reverse table order: the legend (bottom up) then reads in table order, and the
    // first controller is drawn on top.
    for l in v.result.lanes.iter().rev() {
        let s = &l.series;
        let n = (last + 1).min(s.eta.len());
        let pts = &s.eta[..n];
        if let Some(e) = pts.last() {
            if show_vehicles {
                poses.push((
                    style::controller_colour(l.controller),
                    vehicle_outline(e[0], e[1], e[2], 2.5),
                ));
            }
        }
        // A script controller goes by its script's name (issue 29).
        let name = v.result.config.controllers.name_of(l.controller);
        let name = match &l.diverged {
            Some(d) => format!("{name} (diverged at {:.0} s)", d.time),
            None => name.to_string(),
        };
        lines.push((name, style::controller_colour(l.controller), pts));
    }
}

/// The x–y plot: equal axes, legend in table order, dragging the view only while not
/// editing.
fn paths_plot(editing: bool) -> Plot<'static> {
    use crate::app::panels::plots::{with_ticks, x_axis, y_axis};
    with_ticks(Plot::new("paths"))
        .data_aspect(1.0)
        // Bottom right, a corner both presets leave empty (top right hid the comb's end and
        // the vehicle there). A bottom corner lists the entries bottom up: `live_lines`
        // adds the controllers in reverse, so that they read in table order.
        .legend(
            Legend::default()
                .follow_insertion_order(true)
                .position(egui_plot::Corner::RightBottom),
        )
        // The tick rule of every plot (the default spacing left the hexagon's x axis with
        // 0 and 100 only).
        .custom_x_axes(vec![x_axis("x (m)")])
        .custom_y_axes(vec![y_axis("y (m)")])
        .allow_drag(!editing)
        .allow_double_click_reset(true)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn appended_waypoints_follow_the_last_legs_speed() {
        let mut t = Trajectory::comb();
        append_waypoint(&mut t, 60.0, 80.0);
        let w = t.waypoints.last().unwrap();
        // Last comb leg: 40 m in 90 s; 20 m more at that speed is 45 s.
        assert_eq!((w.x, w.y, w.t), (60.0, 80.0, 465.0));
        let mut one = Trajectory { waypoints: vec![] };
        append_waypoint(&mut one, 1.0, 2.0);
        assert_eq!(one.waypoints[0].t, 0.0);
        assert!(!append_waypoint(&mut one, f64::NAN, 0.0));
    }

    #[test]
    fn holding_a_dragged_waypoint_still_is_no_change() {
        let mut w = Waypoint::new(0.0, 1.0, 2.0);
        assert!(move_waypoint(&mut w, 3.04, 4.96));
        assert_eq!((w.x, w.y), (3.0, 5.0));
        // The pointer stays (or jitters within the grid): nothing to re-run.
        assert!(!move_waypoint(&mut w, 3.04, 4.96));
        assert!(!move_waypoint(&mut w, 2.97, 5.01));
        assert!(!move_waypoint(&mut w, f64::NAN, 5.0));
        assert!(move_waypoint(&mut w, 3.1, 5.0));
    }
}
