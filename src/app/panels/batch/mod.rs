//! Sensitivity sweeps (heat maps) and Monte Carlo studies (box plots) over the current
//! config: the panel's state and its progress line here, the job runner in `job`, the two
//! views in `sweep` and `montecarlo`. Runs go to rayon's pool on the desktop and to Web
//! Workers in the browser; where workers cannot start they are stepped a bounded number of
//! samples per frame, so the window never freezes. Progress is shown and a run can be
//! cancelled (keeping what is done).

mod job;
mod montecarlo;
mod sweep;

use egui::Ui;

use crate::core::batch::{Axis, MonteCarloSpec, RunMetrics, SweepMetric, SweepParam, SweepSpec};
use crate::core::config::{Config, ControllerKind};
use crate::core::control::CONTROLLER_COUNT;
use job::{Job, Kind};

/// Largest sweep the dashboard runs (the command line takes more).
const MAX_GUI_RUNS: usize = 2000;
/// Frame interval while a batch runs elsewhere (the progress bar's refresh).
const PROGRESS_REFRESH: std::time::Duration = std::time::Duration::from_millis(500);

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

impl BatchPanel {
    /// Whether a batch is running.
    pub fn busy(&self) -> bool {
        self.job.is_some()
    }

    /// How soon the next frame is needed: at once while runs are stepped in frames, a few
    /// times a second (for the progress bar) while a pool or workers do them, so that painting
    /// leaves the cores to the work; `None` when no batch runs.
    pub fn repaint_after(&self) -> Option<std::time::Duration> {
        let job = self.job.as_ref()?;
        Some(if job.steps_in_frames() {
            std::time::Duration::ZERO
        } else {
            PROGRESS_REFRESH
        })
    }

    /// Moves a running job on and collects it when done; call every frame, whatever tab is
    /// open (in the browser this is where the work happens).
    pub fn poll(&mut self) {
        let Some(job) = self.job.as_mut() else {
            return;
        };
        job.poll();
        let Some(results) = job.take_results() else {
            return;
        };
        let n_done = results.iter().filter(|r| r.is_some()).count();
        #[cfg(target_arch = "wasm32")]
        crate::web::publish_batch(job.total(), job.counter().done(), job.place(), true);
        match job.kind() {
            Kind::Sweep(s) => {
                self.sweep_result = Some(Finished::new(s.clone(), job.base(), results))
            }
            Kind::MonteCarlo(m) => {
                self.mc_result = Some(Finished::new(m.clone(), job.base(), results))
            }
        }
        self.message = job
            .counter()
            .cancelled()
            .then(|| format!("Cancelled: {n_done} runs done."));
        self.job = None;
    }

    /// Starts `kind` over `base` (`total` runs), unless one is running.
    fn start(&mut self, kind: Kind, base: &Config, total: usize) {
        if self.job.is_none() {
            self.message = None;
            let job = Job::start(kind, base.clone(), total);
            #[cfg(target_arch = "wasm32")]
            crate::web::publish_batch(total, 0, job.place(), false);
            self.job = Some(job);
        }
    }

    /// The running job's progress bar and Cancel button, and the last job's message.
    fn progress_ui(&mut self, ui: &mut Ui) {
        if let Some(job) = &self.job {
            let (d, t) = (job.counter().done(), job.total());
            ui.horizontal(|ui| {
                ui.add(
                    egui::ProgressBar::new(job.progress())
                        .text(format!("{d} / {t} runs"))
                        .desired_width(300.0),
                );
                if ui.button("Cancel").clicked() {
                    job.counter().cancel();
                }
                if !job.place().is_empty() {
                    ui.weak(job.place());
                }
            });
        }
        if let Some(m) = &self.message {
            ui.label(m.as_str());
        }
    }
}
