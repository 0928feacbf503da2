//! Sensitivity sweeps (heat maps) and Monte Carlo studies (box plots) over the current
//! config. Runs go to background threads on the desktop; in the browser they are stepped a
//! bounded number of samples per frame (as the main runner does), so the window never
//! freezes. Progress is shown and a run can be cancelled (keeping what is done).

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use egui::{Color32, Ui};
use egui_plot::{BoxElem, BoxPlot, BoxSpread, Legend, Plot, Polygon};

use crate::app::style;
use crate::core::batch::{
    Axis, Interval, MonteCarloSpec, RunMetrics, Spread, SweepMetric, SweepParam, SweepSpec,
};
use crate::core::config::{Config, ControllerKind};
use crate::core::control::CONTROLLER_COUNT;
#[cfg(any(target_arch = "wasm32", test))]
use crate::core::sim::Simulation;

/// Largest sweep the dashboard runs (the command line takes more).
const MAX_GUI_RUNS: usize = 2000;

#[derive(Clone, Debug)]
enum Kind {
    Sweep(SweepSpec),
    MonteCarlo(MonteCarloSpec),
}

impl Kind {
    #[cfg(not(target_arch = "wasm32"))]
    fn run(&self, base: &Config, i: usize) -> Option<RunMetrics> {
        match self {
            Kind::Sweep(s) => s.run(base, i).ok(),
            Kind::MonteCarlo(m) => m.run(base, i).ok(),
        }
    }

    #[cfg(any(target_arch = "wasm32", test))]
    fn config(&self, base: &Config, i: usize) -> Config {
        match self {
            Kind::Sweep(s) => s.config(base, i),
            Kind::MonteCarlo(m) => m.config(base, i),
        }
    }
}

struct Job {
    kind: Kind,
    base: Arc<Config>,
    total: usize,
    results: Arc<Mutex<Vec<Option<RunMetrics>>>>,
    done: Arc<AtomicUsize>,
    cancel: Arc<AtomicBool>,
    /// Next run to start (stepped in frames).
    #[cfg(any(target_arch = "wasm32", test))]
    next: usize,
    /// The run being stepped and its number.
    #[cfg(any(target_arch = "wasm32", test))]
    current: Option<(usize, Simulation)>,
}

impl Job {
    /// A job that has not started working.
    fn new(kind: Kind, base: Config, total: usize) -> Self {
        Self {
            kind,
            base: Arc::new(base),
            total,
            results: Arc::new(Mutex::new(vec![None; total])),
            done: Arc::new(AtomicUsize::new(0)),
            cancel: Arc::new(AtomicBool::new(false)),
            #[cfg(any(target_arch = "wasm32", test))]
            next: 0,
            #[cfg(any(target_arch = "wasm32", test))]
            current: None,
        }
    }

    /// Starts the work: worker threads on the desktop, [`Job::poll`] in the browser.
    fn start(kind: Kind, base: Config, total: usize) -> Self {
        let job = Self::new(kind, base, total);
        #[cfg(not(target_arch = "wasm32"))]
        {
            let workers = std::thread::available_parallelism().map_or(1, |n| n.get());
            let next = Arc::new(AtomicUsize::new(0));
            for _ in 0..workers {
                let (kind, base, results, done, cancel, next) = (
                    job.kind.clone(),
                    job.base.clone(),
                    job.results.clone(),
                    job.done.clone(),
                    job.cancel.clone(),
                    next.clone(),
                );
                std::thread::spawn(move || loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    if i >= total || cancel.load(Ordering::Relaxed) {
                        break;
                    }
                    let r = kind.run(&base, i);
                    if let Ok(mut v) = results.lock() {
                        v[i] = r;
                    }
                    done.fetch_add(1, Ordering::Relaxed);
                });
            }
        }
        job
    }

    /// Does this frame's share of the work (browser only; threads do it on the desktop).
    fn poll(&mut self) {
        #[cfg(target_arch = "wasm32")]
        self.step_samples(crate::app::runner::SAMPLES_PER_FRAME);
    }

    /// Simulates at most `budget` samples of the remaining runs, one run after another.
    #[cfg(any(target_arch = "wasm32", test))]
    fn step_samples(&mut self, mut budget: usize) {
        while budget > 0 && !self.cancel.load(Ordering::Relaxed) {
            if self.current.is_none() {
                if self.next >= self.total {
                    return;
                }
                let i = self.next;
                self.next += 1;
                match Simulation::with_recording(&self.kind.config(&self.base, i), false) {
                    Ok(sim) => self.current = Some((i, sim)),
                    Err(_) => {
                        // An invalid run counts as done, without metrics, as on the desktop.
                        self.done.fetch_add(1, Ordering::Relaxed);
                        continue;
                    }
                }
            }
            let Some((_, sim)) = &mut self.current else {
                return;
            };
            while budget > 0 && !sim.finished() {
                sim.step();
                budget -= 1;
            }
            if sim.finished() {
                if let Some((i, sim)) = self.current.take() {
                    let r = RunMetrics::of(&sim.into_result());
                    if let Ok(mut v) = self.results.lock() {
                        v[i] = Some(r);
                    }
                    self.done.fetch_add(1, Ordering::Relaxed);
                }
            }
        }
    }

    /// Fraction of the job done.
    fn progress(&self) -> f32 {
        let done = self.done.load(Ordering::Relaxed) as f32 + self.partial();
        done / self.total.max(1) as f32
    }

    /// Fraction of the run being stepped, so that one long run still shows progress.
    #[cfg(any(target_arch = "wasm32", test))]
    fn partial(&self) -> f32 {
        self.current.as_ref().map_or(0.0, |(_, sim)| {
            sim.samples_done() as f32 / sim.samples_total().max(1) as f32
        })
    }

    /// Worker threads report whole runs only.
    #[cfg(not(any(target_arch = "wasm32", test)))]
    fn partial(&self) -> f32 {
        0.0
    }

    fn finished(&self) -> bool {
        let d = self.done.load(Ordering::Relaxed);
        d >= self.total || (self.cancel.load(Ordering::Relaxed) && self.idle())
    }

    fn idle(&self) -> bool {
        // Workers hold a clone of the results; when only ours is left they have all stopped
        // (in the browser there are none).
        Arc::strong_count(&self.results) == 1
    }

    fn take_results(&self) -> Vec<Option<RunMetrics>> {
        self.results.lock().map(|v| v.clone()).unwrap_or_default()
    }
}

/// State of the sweep and Monte Carlo views.
pub struct BatchPanel {
    /// The sweep to run.
    pub sweep: SweepSpec,
    /// Metric shown on the heat maps.
    pub metric: SweepMetric,
    /// The Monte Carlo study to run.
    pub monte_carlo: MonteCarloSpec,
    job: Option<Job>,
    sweep_result: Option<Finished<SweepSpec>>,
    mc_result: Option<Finished<MonteCarloSpec>>,
    message: Option<String>,
}

/// The outcome of a batch job.
struct Finished<S> {
    spec: S,
    /// Which controllers ran (in table order): the others have no metrics because they were
    /// switched off, not because they diverged.
    enabled: [bool; CONTROLLER_COUNT],
    runs: Vec<Option<RunMetrics>>,
}

impl<S> Finished<S> {
    fn new(spec: S, base: &Config, runs: Vec<Option<RunMetrics>>) -> Self {
        Self {
            spec,
            enabled: ControllerKind::ALL.map(|k| base.controllers.enabled.includes(k)),
            runs,
        }
    }
}

impl Default for BatchPanel {
    fn default() -> Self {
        let axis = |param: SweepParam, steps| {
            let (from, to) = param.default_range();
            Axis {
                param,
                from,
                to,
                steps,
            }
        };
        Self {
            sweep: SweepSpec {
                x: axis(SweepParam::Delay, 9),
                y: axis(SweepParam::Lambda, 8),
            },
            metric: SweepMetric::MadX,
            monte_carlo: MonteCarloSpec {
                runs: 60,
                ..Default::default()
            },
            job: None,
            sweep_result: None,
            mc_result: None,
            message: None,
        }
    }
}

fn axis_ui(ui: &mut Ui, id: &str, a: &mut Axis) {
    ui.horizontal(|ui| {
        let before = a.param;
        egui::ComboBox::from_id_salt(id)
            .selected_text(a.param.label())
            .show_ui(ui, |ui| {
                for p in SweepParam::ALL {
                    ui.selectable_value(&mut a.param, p, p.label());
                }
            });
        if a.param != before {
            (a.from, a.to) = a.param.default_range();
        }
        ui.label("from");
        ui.add(egui::DragValue::new(&mut a.from).speed(0.01));
        ui.label("to");
        ui.add(egui::DragValue::new(&mut a.to).speed(0.01));
        ui.label("steps");
        ui.add(egui::DragValue::new(&mut a.steps).range(1..=60));
    });
}

/// The extent (low, high) of cell `i` of axis `a` on the heat map: halfway to the values
/// beside it. From the values themselves, so that the rounded values of an integer axis give
/// cells that neither overlap nor leave gaps.
fn cell_extent(a: &Axis, i: usize) -> (f64, f64) {
    let v = a.value(i);
    let prev = (i > 0).then(|| a.value(i - 1));
    let next = (i + 1 < a.steps).then(|| a.value(i + 1));
    // The outer edge of an end cell mirrors its inner edge (half a unit if that is empty).
    let mirror = |inner: f64, away: f64| {
        if inner != v {
            2.0 * v - inner
        } else {
            v + away * 0.5
        }
    };
    let (lo, hi) = match (prev, next) {
        (Some(p), Some(n)) => ((p + v) / 2.0, (v + n) / 2.0),
        (Some(p), None) => {
            let lo = (p + v) / 2.0;
            (lo, mirror(lo, if p <= v { 1.0 } else { -1.0 }))
        }
        (None, Some(n)) => {
            let hi = (v + n) / 2.0;
            (mirror(hi, if n >= v { -1.0 } else { 1.0 }), hi)
        }
        (None, None) => (v - 0.5, v + 0.5),
    };
    (lo.min(hi), lo.max(hi))
}

/// Viridis-like colour for t in [0, 1].
fn colormap(t: f64) -> Color32 {
    let stops = [
        (68, 1, 84),
        (59, 82, 139),
        (33, 145, 140),
        (94, 201, 98),
        (253, 231, 37),
    ];
    let t = t.clamp(0.0, 1.0) * (stops.len() - 1) as f64;
    let i = (t.floor() as usize).min(stops.len() - 2);
    let f = t - i as f64;
    let mix = |a: u8, b: u8| (a as f64 + (b as f64 - a as f64) * f).round() as u8;
    let (a, b) = (stops[i], stops[i + 1]);
    Color32::from_rgb(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

impl BatchPanel {
    /// Whether a batch is running (the app keeps repainting).
    pub fn busy(&self) -> bool {
        self.job.is_some()
    }

    /// Moves a running job on and collects it when done; call every frame, whatever tab is
    /// open (in the browser this is where the work happens).
    pub fn poll(&mut self) {
        let Some(job) = self.job.as_mut() else {
            return;
        };
        job.poll();
        if job.finished() {
            let results = job.take_results();
            let cancelled = job.cancel.load(Ordering::Relaxed);
            let n_done = results.iter().filter(|r| r.is_some()).count();
            match &job.kind {
                Kind::Sweep(s) => {
                    self.sweep_result = Some(Finished::new(s.clone(), &job.base, results))
                }
                Kind::MonteCarlo(m) => {
                    self.mc_result = Some(Finished::new(m.clone(), &job.base, results))
                }
            }
            self.message = cancelled.then(|| format!("Cancelled: {n_done} runs done."));
            self.job = None;
        }
    }

    fn progress_ui(&mut self, ui: &mut Ui) {
        if let Some(job) = &self.job {
            let (d, t) = (job.done.load(Ordering::Relaxed), job.total);
            ui.horizontal(|ui| {
                ui.add(
                    egui::ProgressBar::new(job.progress())
                        .text(format!("{d} / {t} runs"))
                        .desired_width(300.0),
                );
                if ui.button("Cancel").clicked() {
                    job.cancel.store(true, Ordering::Relaxed);
                }
            });
        }
        if let Some(m) = &self.message {
            ui.label(m.as_str());
        }
    }

    /// The sweep view.
    pub fn sweep_ui(&mut self, ui: &mut Ui, base: &Config) {
        ui.small("Runs the current configuration over a grid of two parameters, three controllers per run, metrics only.");
        axis_ui(ui, "sweep_x", &mut self.sweep.x);
        axis_ui(ui, "sweep_y", &mut self.sweep.y);
        ui.horizontal(|ui| {
            ui.label("metric");
            egui::ComboBox::from_id_salt("sweep_metric")
                .selected_text(self.metric.key())
                .show_ui(ui, |ui| {
                    for m in SweepMetric::ALL {
                        ui.selectable_value(&mut self.metric, m, m.key());
                    }
                });
            let runs = self.sweep.runs();
            let can = self.job.is_none() && runs <= MAX_GUI_RUNS;
            if ui
                .add_enabled(can, egui::Button::new(format!("Run sweep ({runs} runs)")))
                .clicked()
            {
                match self.sweep.validate(base) {
                    Ok(()) => {
                        self.message = None;
                        self.job = Some(Job::start(
                            Kind::Sweep(self.sweep.clone()),
                            base.clone(),
                            runs,
                        ));
                    }
                    Err(e) => self.message = Some(format!("Cannot run this sweep: {e}")),
                }
            }
            if runs > MAX_GUI_RUNS {
                ui.label(style::warn_text(
                    ui,
                    format!("at most {MAX_GUI_RUNS} runs here; use `auvlab sweep` for more"),
                ));
            }
        });
        self.progress_ui(ui);
        let Some(Finished {
            spec,
            enabled,
            runs: results,
        }) = &self.sweep_result
        else {
            return;
        };
        let metric = self.metric;
        let values: Vec<[Option<f64>; CONTROLLER_COUNT]> = results
            .iter()
            .map(|r| match r {
                Some(r) => r.metrics.map(|m| m.map(|m| metric.of(&m))),
                None => [None; CONTROLLER_COUNT],
            })
            .collect();
        let finite = values
            .iter()
            .flatten()
            .flatten()
            .copied()
            .filter(|v| v.is_finite());
        let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
        if !lo.is_finite() {
            ui.label("No finished runs.");
            return;
        }
        colour_bar_ui(ui, metric, lo, hi);
        let h = (ui.available_height() - 10.0).max(150.0);
        // The paper's three always have a column (saying when they were off); the classical
        // references only when they ran.
        let shown: Vec<ControllerKind> = ControllerKind::ALL
            .into_iter()
            .filter(|k| enabled[k.index()] || k.spec().from_paper)
            .collect();
        ui.columns(shown.len(), |cols| {
            for (col, &kind) in cols.iter_mut().zip(&shown) {
                let k = kind.index();
                col.horizontal(|ui| style::controller_label(ui, kind));
                if !enabled[k] {
                    col.label("switched off: not run");
                    continue;
                }
                let cells: Vec<(String, Color32, Vec<[f64; 2]>)> = values
                    .iter()
                    .enumerate()
                    .map(|(i, v)| {
                        let (ix, iy) = spec.cell(i);
                        let (x, y) = (spec.x.value(ix), spec.y.value(iy));
                        let ((x0, x1), (y0, y1)) =
                            (cell_extent(&spec.x, ix), cell_extent(&spec.y, iy));
                        let rect = vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]];
                        match v[k] {
                            Some(val) => (
                                format!(
                                    "{} = {x:.3}, {} = {y:.3}: {} = {val:.3} {}",
                                    spec.x.param.label(),
                                    spec.y.param.label(),
                                    metric.key(),
                                    metric.unit()
                                ),
                                colormap(if hi > lo { (val - lo) / (hi - lo) } else { 0.5 }),
                                rect,
                            ),
                            None => (
                                "diverged or failed".to_string(),
                                Color32::from_gray(90),
                                rect,
                            ),
                        }
                    })
                    .collect();
                let resp = Plot::new(format!("heat{k}"))
                    .height(h)
                    .x_axis_label(spec.x.param.label())
                    .y_axis_label(spec.y.param.label())
                    // The cell readout below replaces egui_plot's coordinates.
                    .label_formatter(|_| None)
                    .show(col, move |p| {
                        let at = p
                            .response()
                            .hovered()
                            .then(|| p.pointer_coordinate())
                            .flatten();
                        let mut hovered = None;
                        for (name, c, rect) in cells {
                            if let Some(at) = at {
                                let (x0, y0, x1, y1) =
                                    (rect[0][0], rect[0][1], rect[2][0], rect[2][1]);
                                if (x0..=x1).contains(&at.x) && (y0..=y1).contains(&at.y) {
                                    hovered = Some(format!("{} {name}", kind.name()));
                                }
                            }
                            p.polygon(
                                Polygon::new(name, rect)
                                    .fill_color(c)
                                    .stroke(egui::Stroke::new(0.5, c)),
                            );
                        }
                        hovered
                    });
                if let Some(text) = resp.inner {
                    resp.response.on_hover_text_at_pointer(text);
                }
            }
        });
    }

    /// The Monte Carlo view.
    pub fn monte_carlo_ui(&mut self, ui: &mut Ui, base: &Config) {
        ui.small("Seeded runs of the current configuration with a random current (uniform speed and direction) and delay jitter.");
        let mc = &mut self.monte_carlo;
        ui.horizontal(|ui| {
            ui.label("runs");
            ui.add(egui::DragValue::new(&mut mc.runs).range(1..=MAX_GUI_RUNS));
            ui.label("current speed from");
            ui.add(
                egui::DragValue::new(&mut mc.current_speed.0)
                    .range(0.0..=3.0)
                    .speed(0.01)
                    .suffix(" m/s"),
            );
            ui.label("to");
            ui.add(
                egui::DragValue::new(&mut mc.current_speed.1)
                    .range(0.0..=3.0)
                    .speed(0.01)
                    .suffix(" m/s"),
            );
            ui.label("delay jitter ±");
            ui.add(
                egui::DragValue::new(&mut mc.delay_jitter)
                    .range(0.0..=5.0)
                    .speed(0.01)
                    .suffix(" s"),
            );
            ui.label("seed");
            ui.add(egui::DragValue::new(&mut mc.seed));
        });
        ui.horizontal(|ui| {
            ui.label("metric");
            egui::ComboBox::from_id_salt("mc_metric")
                .selected_text(self.metric.key())
                .show_ui(ui, |ui| {
                    for m in SweepMetric::ALL {
                        ui.selectable_value(&mut self.metric, m, m.key());
                    }
                });
            if ui
                .add_enabled(
                    self.job.is_none(),
                    egui::Button::new(format!("Run {} runs", self.monte_carlo.runs)),
                )
                .clicked()
            {
                match self.monte_carlo.validate(base) {
                    Ok(()) => {
                        self.message = None;
                        let n = self.monte_carlo.runs;
                        self.job = Some(Job::start(
                            Kind::MonteCarlo(self.monte_carlo.clone()),
                            base.clone(),
                            n,
                        ));
                    }
                    Err(e) => self.message = Some(format!("Cannot run this study: {e}")),
                }
            }
        });
        self.progress_ui(ui);
        let Some(Finished {
            enabled,
            runs: results,
            ..
        }) = &self.mc_result
        else {
            return;
        };
        let metric = self.metric;
        let mut boxes = Vec::new();
        egui::Grid::new("mc_table").striped(true).show(ui, |ui| {
            for h in [
                "controller",
                "runs",
                "diverged",
                "mean",
                "95 % CI of the mean",
                "std",
                "median",
                "q1 – q3",
                "min – max",
            ] {
                ui.strong(h);
            }
            ui.end_row();
            for (k, kind) in ControllerKind::ALL.into_iter().enumerate() {
                if !enabled[k] {
                    // The classical references are off unless asked for: no row for them.
                    if kind.spec().from_paper {
                        ui.horizontal(|ui| style::controller_label(ui, kind));
                        ui.label("–");
                        ui.label("not run (switched off)");
                        for _ in 0..6 {
                            ui.label("–");
                        }
                        ui.end_row();
                    }
                    continue;
                }
                let vals: Vec<f64> = results
                    .iter()
                    .flatten()
                    .filter_map(|r| r.metrics[k].map(|m| metric.of(&m)))
                    .collect();
                let diverged = results
                    .iter()
                    .flatten()
                    .filter(|r| r.metrics[k].is_none())
                    .count();
                ui.horizontal(|ui| style::controller_label(ui, kind));
                ui.label(vals.len().to_string());
                ui.label(diverged.to_string());
                match Spread::of(&vals) {
                    Some(s) => {
                        ui.monospace(format!("{:.3}", s.mean));
                        match Interval::of(&vals).filter(|i| i.ci95.is_finite()) {
                            Some(i) => ui.monospace(format!(
                                "{:.3} – {:.3}",
                                i.mean - i.ci95,
                                i.mean + i.ci95
                            )),
                            None => ui.label("– (one run)"),
                        }
                        .on_hover_text("Student's t interval of the mean over the finished runs, as `auvlab reproduce --runs N` reports it.");
                        ui.monospace(format!("{:.3}", s.std));
                        ui.monospace(format!("{:.3}", s.median));
                        ui.monospace(format!("{:.3} – {:.3}", s.q1, s.q3));
                        ui.monospace(format!("{:.3} – {:.3}", s.min, s.max));
                        let c = style::controller_color(kind);
                        boxes.push(
                            BoxPlot::new(
                                kind.name(),
                                vec![BoxElem::new(
                                    k as f64,
                                    BoxSpread::new(s.min, s.q1, s.median, s.q3, s.max),
                                )
                                .fill(c.gamma_multiply(0.4))
                                .stroke(egui::Stroke::new(1.5, c))
                                .box_width(0.5)],
                            )
                            .color(c),
                        );
                    }
                    None => {
                        for _ in 0..6 {
                            ui.label("–");
                        }
                    }
                }
                ui.end_row();
            }
        });
        Plot::new("mc_box")
            .legend(Legend::default().follow_insertion_order(true))
            .y_axis_label(metric.key())
            .x_axis_formatter(|m, _| {
                ControllerKind::ALL
                    .get(m.value.round() as usize)
                    .map_or(String::new(), |k| k.name().to_string())
            })
            .show(ui, move |p| {
                for b in boxes {
                    p.box_plot(b);
                }
            });
    }
}

/// The colour bar of the heat maps: the metric and its unit, the colours from `lo` to `hi` with
/// five ticks under them.
fn colour_bar_ui(ui: &mut Ui, metric: SweepMetric, lo: f64, hi: f64) {
    ui.horizontal(|ui| {
        ui.label(format!("{} ({})", metric.key(), metric.unit()));
        let (rect, _) = ui.allocate_exact_size(egui::vec2(260.0, 30.0), egui::Sense::hover());
        let bar =
            egui::Rect::from_min_size(rect.min + egui::vec2(10.0, 0.0), egui::vec2(240.0, 12.0));
        let steps = 48;
        for i in 0..steps {
            let w = bar.width() / steps as f32;
            let r = egui::Rect::from_min_size(
                bar.min + egui::vec2(w * i as f32, 0.0),
                egui::vec2(w + 0.5, bar.height()),
            );
            ui.painter()
                .rect_filled(r, 0.0, colormap((i as f64 + 0.5) / steps as f64));
        }
        let text = ui.visuals().text_color();
        for j in 0..=4 {
            let f = j as f64 / 4.0;
            let x = bar.left() + bar.width() * f as f32;
            ui.painter().line_segment(
                [
                    egui::pos2(x, bar.bottom()),
                    egui::pos2(x, bar.bottom() + 3.0),
                ],
                egui::Stroke::new(1.0, text),
            );
            ui.painter().text(
                egui::pos2(x, bar.bottom() + 4.0),
                egui::Align2::CENTER_TOP,
                crate::app::panels::plots::readout(lo + f * (hi - lo)),
                egui::FontId::proportional(11.0),
                text,
            );
        }
        ui.label("grey: diverged or failed. Hover a cell for its parameters and value.");
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stepped_jobs_do_bounded_work_per_frame_and_match_whole_runs() {
        let mut base = Config::default();
        base.simulation.duration = Some(15.0);
        base.controllers.enabled.set(ControllerKind::Mfapc, false);
        let spec = MonteCarloSpec {
            runs: 3,
            ..Default::default()
        };
        let kind = Kind::MonteCarlo(spec.clone());
        let mut job = Job::new(kind, base.clone(), 3);
        // 151 samples per run: a budget of 100 needs two frames for the first run.
        job.step_samples(100);
        assert_eq!(job.done.load(Ordering::Relaxed), 0);
        let (_, sim) = job.current.as_ref().unwrap();
        assert_eq!(sim.samples_done(), 100);
        assert!((job.progress() - 100.0 / 151.0 / 3.0).abs() < 1e-6);
        let mut frames = 1;
        while !job.finished() {
            job.step_samples(100);
            frames += 1;
        }
        assert_eq!(frames, 5, "453 samples in frames of 100");
        let expected: Vec<_> = (0..3).map(|i| spec.run(&base, i).ok()).collect();
        assert_eq!(job.take_results(), expected);
        assert!(expected[0].as_ref().unwrap().metrics[1].is_none());
    }

    #[test]
    fn integer_axis_cells_tile_without_overlap() {
        let a = Axis {
            param: SweepParam::HorizonNu,
            from: 1.0,
            to: 5.0,
            steps: 7,
        };
        let cells: Vec<(f64, f64)> = (0..a.steps).map(|i| cell_extent(&a, i)).collect();
        for (i, (lo, hi)) in cells.iter().enumerate() {
            let v = a.value(i);
            assert!(
                *lo <= v && v <= *hi && lo < hi,
                "cell {i}: {lo}..{hi} for {v}"
            );
        }
        for w in cells.windows(2) {
            assert_eq!(w[0].1, w[1].0, "{cells:?}");
        }
        // An evenly spaced real axis keeps its cells of one step.
        let b = Axis {
            param: SweepParam::Lambda,
            from: 0.5,
            to: 2.5,
            steps: 5,
        };
        assert_eq!(cell_extent(&b, 0), (0.25, 0.75));
        assert_eq!(cell_extent(&b, 4), (2.25, 2.75));
        let one = Axis { steps: 1, ..b };
        assert_eq!(cell_extent(&one, 0), (0.0, 1.0));
    }
}
