//! Sensitivity sweeps (heat maps) and Monte Carlo studies (box plots) over the current
//! config. Runs go to background threads on the desktop and one per frame in the browser, so
//! the window never freezes; progress is shown and a run can be cancelled (keeping what is
//! done).

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use egui::{Color32, Ui};
use egui_plot::{BoxElem, BoxPlot, BoxSpread, Legend, Plot, Polygon};

use crate::app::style;
use crate::core::batch::{
    Axis, MonteCarloSpec, RunMetrics, Spread, SweepMetric, SweepParam, SweepSpec,
};
use crate::core::config::{Config, ControllerKind};

/// Largest sweep the dashboard runs (the command line takes more).
const MAX_GUI_RUNS: usize = 2000;

#[derive(Clone, Debug)]
enum Kind {
    Sweep(SweepSpec),
    MonteCarlo(MonteCarloSpec),
}

impl Kind {
    fn run(&self, base: &Config, i: usize) -> Option<RunMetrics> {
        match self {
            Kind::Sweep(s) => s.run(base, i).ok(),
            Kind::MonteCarlo(m) => m.run(base, i).ok(),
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
    #[cfg(target_arch = "wasm32")]
    next: usize,
}

impl Job {
    fn start(kind: Kind, base: Config, total: usize) -> Self {
        let job = Self {
            kind,
            base: Arc::new(base),
            total,
            results: Arc::new(Mutex::new(vec![None; total])),
            done: Arc::new(AtomicUsize::new(0)),
            cancel: Arc::new(AtomicBool::new(false)),
            #[cfg(target_arch = "wasm32")]
            next: 0,
        };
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

    /// Does this frame's share of the work (browser only) and returns (done, total).
    fn poll(&mut self) -> (usize, usize) {
        #[cfg(target_arch = "wasm32")]
        if self.next < self.total && !self.cancel.load(Ordering::Relaxed) {
            let r = self.kind.run(&self.base, self.next);
            if let Ok(mut v) = self.results.lock() {
                v[self.next] = r;
            }
            self.next += 1;
            self.done.fetch_add(1, Ordering::Relaxed);
        }
        (self.done.load(Ordering::Relaxed), self.total)
    }

    fn finished(&self) -> bool {
        let d = self.done.load(Ordering::Relaxed);
        d >= self.total || (self.cancel.load(Ordering::Relaxed) && self.idle())
    }

    #[cfg(not(target_arch = "wasm32"))]
    fn idle(&self) -> bool {
        // Workers hold a clone of the results; when only ours is left they have all stopped.
        Arc::strong_count(&self.results) == 1
    }

    #[cfg(target_arch = "wasm32")]
    fn idle(&self) -> bool {
        true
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
    sweep_result: Option<(SweepSpec, Vec<Option<RunMetrics>>)>,
    mc_result: Option<(MonteCarloSpec, Vec<Option<RunMetrics>>)>,
    message: Option<String>,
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

    fn poll(&mut self) {
        let Some(job) = self.job.as_mut() else {
            return;
        };
        job.poll();
        if job.finished() {
            let results = job.take_results();
            let cancelled = job.cancel.load(Ordering::Relaxed);
            let n_done = results.iter().filter(|r| r.is_some()).count();
            match &job.kind {
                Kind::Sweep(s) => self.sweep_result = Some((s.clone(), results)),
                Kind::MonteCarlo(m) => self.mc_result = Some((m.clone(), results)),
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
                    egui::ProgressBar::new(d as f32 / t.max(1) as f32)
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
        self.poll();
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
        let Some((spec, results)) = &self.sweep_result else {
            return;
        };
        let metric = self.metric;
        let values: Vec<[Option<f64>; 3]> = results
            .iter()
            .map(|r| match r {
                Some(r) => r.metrics.map(|m| m.map(|m| metric.of(&m))),
                None => [None; 3],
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
        ui.horizontal(|ui| {
            ui.label(format!("{}: colour from {lo:.3} ", metric.key()));
            for i in 0..=20 {
                let (r, _) = ui.allocate_exact_size(egui::vec2(8.0, 12.0), egui::Sense::hover());
                ui.painter().rect_filled(r, 0.0, colormap(i as f64 / 20.0));
            }
            ui.label(format!(
                " to {hi:.3}; grey: diverged or not run. Hover a cell for its value."
            ));
        });
        let (dx, dy) = (
            if spec.x.steps > 1 {
                (spec.x.to - spec.x.from) / (spec.x.steps - 1) as f64
            } else {
                1.0
            },
            if spec.y.steps > 1 {
                (spec.y.to - spec.y.from) / (spec.y.steps - 1) as f64
            } else {
                1.0
            },
        );
        let h = (ui.available_height() - 10.0).max(150.0);
        ui.columns(3, |cols| {
            for (k, (col, kind)) in cols.iter_mut().zip(ControllerKind::ALL).enumerate() {
                col.horizontal(|ui| style::controller_label(ui, kind));
                let cells: Vec<(String, Color32, Vec<[f64; 2]>)> = values
                    .iter()
                    .enumerate()
                    .map(|(i, v)| {
                        let (ix, iy) = spec.cell(i);
                        let (x, y) = (spec.x.value(ix), spec.y.value(iy));
                        let rect = vec![
                            [x - dx / 2.0, y - dy / 2.0],
                            [x + dx / 2.0, y - dy / 2.0],
                            [x + dx / 2.0, y + dy / 2.0],
                            [x - dx / 2.0, y + dy / 2.0],
                        ];
                        match v[k] {
                            Some(val) => (
                                format!(
                                    "{} = {x:.3}, {} = {y:.3}: {val:.3}",
                                    spec.x.param.label(),
                                    spec.y.param.label()
                                ),
                                colormap(if hi > lo { (val - lo) / (hi - lo) } else { 0.5 }),
                                rect,
                            ),
                            None => (
                                "diverged or not run".to_string(),
                                Color32::from_gray(90),
                                rect,
                            ),
                        }
                    })
                    .collect();
                Plot::new(format!("heat{k}"))
                    .height(h)
                    .x_axis_label(spec.x.param.label())
                    .y_axis_label(spec.y.param.label())
                    .show(col, move |p| {
                        for (name, c, rect) in cells {
                            p.polygon(
                                Polygon::new(name, rect)
                                    .fill_color(c)
                                    .stroke(egui::Stroke::new(0.5, c)),
                            );
                        }
                    });
            }
        });
    }

    /// The Monte Carlo view.
    pub fn monte_carlo_ui(&mut self, ui: &mut Ui, base: &Config) {
        self.poll();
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
        let Some((_, results)) = &self.mc_result else {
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
                "std",
                "median",
                "q1 – q3",
                "min – max",
            ] {
                ui.strong(h);
            }
            ui.end_row();
            for (k, kind) in ControllerKind::ALL.into_iter().enumerate() {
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
                        for _ in 0..5 {
                            ui.label("–");
                        }
                    }
                }
                ui.end_row();
            }
        });
        Plot::new("mc_box")
            .legend(Legend::default())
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
