//! Sensitivity sweeps (heat maps) and Monte Carlo studies (box plots) over the current
//! config: the panel's state and its progress line here, the job runner in `job`, the two
//! views in `sweep` and `montecarlo`. Runs go to the platform's workers (rayon's pool on the
//! desktop, Web Workers in the browser); where workers cannot start they are stepped a bounded
//! number of samples per frame, so the window never freezes. Progress is shown and a run can be
//! cancelled (keeping what is done).

mod job;
mod montecarlo;
mod sweep;

use egui::Ui;

use crate::app::platform::{BatchReport, Platform};
use crate::app::runner::SAMPLES_PER_FRAME;
use crate::app::style;
use crate::core::batch::{Axis, MonteCarloSpec, RunMetrics, SweepMetric, SweepParam, SweepSpec};
use crate::core::config::{Config, ControllerKind};
use crate::core::control::CONTROLLER_COUNT;
use job::{Job, Kind};

/// Largest sweep the dashboard runs (the command line takes more).
const MAX_GUI_RUNS: usize = 2000;
/// Shortest frame interval while a batch runs elsewhere (the progress bar's refresh), s.
const PROGRESS_REFRESH_MIN_S: f64 = 0.5;
/// Longest such interval, s: progress still moves visibly.
const PROGRESS_REFRESH_MAX_S: f64 = 3.0;
/// Largest share of one core that painting the progress may take from the runs.
const PROGRESS_PAINT_SHARE: f64 = 0.25;

/// Paces the frames that show a batch's progress while the runs happen elsewhere (Web Workers,
/// rayon's pool), so that painting leaves the cores to the work. In a browser without a GPU,
/// software rendering takes 0.4–0.6 s a frame (headless Chromium on a 2-core VM, where a 2 Hz
/// refresh made a 1,000-run sweep take 32–37 s instead of 26–28 s), and the page waits for
/// it. The pacer measures that cost P: a probe frame asks for the next at once, so the gap
/// between them is P. The first frame of a batch is a probe, and so is every 6th after it.
/// Frames are then asked for P / 0.25 apart (painting takes at most a quarter of a core),
/// within [0.5 s, 3 s]: every 0.5 s where painting is cheap.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ProgressPacer {
    /// When the last frame was asked for (egui time, s) and the interval asked (s).
    asked: Option<(f64, f64)>,
    /// Frames since the last probe.
    since_probe: u32,
    /// Probes measured so far.
    probes: u32,
    /// Estimated time the page takes for a frame, s.
    cost: f64,
}

impl ProgressPacer {
    /// Regular frames between two probes (a probe costs one extra frame).
    const PROBE_EVERY: u32 = 5;

    /// The interval to ask for now, at egui time `now` (s), after learning from this frame.
    fn next(&mut self, now: f64) -> f64 {
        if let Some((at, 0.0)) = self.asked {
            let gap = now - at;
            // NaN says nothing about the cost.
            if gap.is_finite() && gap >= 0.0 {
                self.cost = if self.probes == 0 {
                    gap
                } else {
                    0.5 * (self.cost + gap)
                };
                self.probes += 1;
            }
        }
        let interval = if self.asked.is_none() || self.since_probe >= Self::PROBE_EVERY {
            self.since_probe = 0;
            0.0
        } else {
            self.since_probe += 1;
            self.refresh()
        };
        self.asked = Some((now, interval));
        interval
    }

    /// The estimated time the page takes for a frame, s.
    pub fn cost(&self) -> f64 {
        self.cost
    }

    /// The interval between regular frames, s.
    pub fn refresh(&self) -> f64 {
        (self.cost / PROGRESS_PAINT_SHARE).clamp(PROGRESS_REFRESH_MIN_S, PROGRESS_REFRESH_MAX_S)
    }
}

/// State of the sweep and Monte Carlo views.
pub struct BatchPanel {
    /// The sweep to run.
    pub sweep: SweepSpec,
    /// Metric shown on the heat maps.
    pub metric: SweepMetric,
    /// One colour scale for all heat maps (false: each its own, the default).
    pub shared_scale: bool,
    /// The Monte Carlo study to run.
    pub monte_carlo: MonteCarloSpec,
    job: Option<Job>,
    sweep_result: Option<Finished<SweepSpec>>,
    mc_result: Option<Finished<MonteCarloSpec>>,
    message: Option<String>,
    pacer: ProgressPacer,
    /// Frames still to paint after a batch finished: egui_plot sizes its axes from the
    /// frame before, so the first frame of new heat maps or box plots draws their axis
    /// labels over the ticks until something else repaints.
    settle_frames: u8,
}

/// The outcome of a batch job.
struct Finished<S> {
    spec: S,
    /// Which controllers ran (in table order): the others have no metrics because they were
    /// switched off, not because they diverged.
    enabled: [bool; CONTROLLER_COUNT],
    /// Each controller's name in the config the batch ran (a script's own name).
    names: [String; CONTROLLER_COUNT],
    runs: Vec<Option<RunMetrics>>,
}

impl<S> Finished<S> {
    fn new(spec: S, base: &Config, runs: Vec<Option<RunMetrics>>) -> Self {
        Self {
            spec,
            enabled: ControllerKind::ALL.map(|k| base.controllers.enabled.includes(k)),
            names: ControllerKind::ALL.map(|k| base.controllers.name_of(k).to_string()),
            runs,
        }
    }
}

/// A coloured swatch and the controller's `name` (a script controller's is its script's).
fn controller_label(ui: &mut Ui, kind: ControllerKind, name: &str) {
    let (rect, _) = ui.allocate_exact_size(egui::vec2(12.0, 12.0), egui::Sense::hover());
    ui.painter()
        .rect_filled(rect, 2.0, style::controller_colour(kind));
    ui.label(name);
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
            shared_scale: false,
            monte_carlo: MonteCarloSpec {
                runs: 60,
                ..Default::default()
            },
            job: None,
            sweep_result: None,
            mc_result: None,
            message: None,
            pacer: ProgressPacer::default(),
            settle_frames: 0,
        }
    }
}

impl BatchPanel {
    /// Whether a batch is running.
    pub fn busy(&self) -> bool {
        self.job.is_some()
    }

    /// How soon the next frame is needed, asked at egui time `now` (s): at once while runs
    /// are stepped in frames, every 0.5–3 s (for the progress bar, see [`ProgressPacer`])
    /// while a pool or workers do them; at once for two frames after one finished; `None`
    /// otherwise.
    pub fn repaint_after(&mut self, now: f64) -> Option<std::time::Duration> {
        let Some(job) = self.job.as_ref() else {
            self.pacer = ProgressPacer::default();
            if self.settle_frames > 0 {
                self.settle_frames -= 1;
                return Some(std::time::Duration::ZERO);
            }
            return None;
        };
        Some(if job.steps_in_frames() {
            std::time::Duration::ZERO
        } else {
            std::time::Duration::from_secs_f64(self.pacer.next(now))
        })
    }

    /// Moves a running job on and collects it when done; call every frame, whatever tab is
    /// open (in the browser this is where the work happens).
    pub fn poll(&mut self, platform: &dyn Platform) {
        let Some(job) = self.job.as_mut() else {
            return;
        };
        job.poll(SAMPLES_PER_FRAME);
        let Some(results) = job.take_results() else {
            return;
        };
        let n_done = results.iter().filter(|r| r.is_some()).count();
        platform.publish_batch(&BatchReport {
            runs: job.total(),
            done: job.counter().done(),
            place: &job.place(),
            pacing: Some((self.pacer.cost(), self.pacer.refresh())),
        });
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
        self.settle_frames = 2;
    }

    /// Starts `kind` over `base` (`total` runs), unless one is running.
    fn start(&mut self, platform: &dyn Platform, kind: Kind, base: &Config, total: usize) {
        if self.job.is_none() {
            self.message = None;
            let job = Job::start(platform, kind, base.clone(), total);
            platform.publish_batch(&BatchReport {
                runs: total,
                done: 0,
                place: &job.place(),
                pacing: None,
            });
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
                let place = job.place();
                if !place.is_empty() {
                    ui.weak(place);
                }
            });
        }
        if let Some(m) = &self.message {
            ui.label(m.as_str());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The regular interval the pacer settles on when every frame takes `paint` seconds: a
    /// frame asked for after I seconds comes after max(I, paint).
    fn settle(paint: f64) -> f64 {
        let mut pacer = ProgressPacer::default();
        let (mut now, mut interval) = (0.0, pacer.next(0.0));
        assert_eq!(interval, 0.0, "the first frame probes");
        let mut probes = 0;
        for _ in 0..60 {
            now += interval.max(paint);
            interval = pacer.next(now);
            probes += usize::from(interval == 0.0);
        }
        assert_eq!(probes, 10, "one probe in six frames");
        pacer.refresh()
    }

    #[test]
    fn progress_refresh_stays_at_half_a_second_where_painting_is_cheap() {
        assert_eq!(settle(0.016), PROGRESS_REFRESH_MIN_S);
        assert_eq!(settle(0.1), PROGRESS_REFRESH_MIN_S);
    }

    #[test]
    fn progress_refresh_slows_so_dear_frames_take_a_quarter_of_a_core() {
        // 0.5 s a frame (software rendering): a frame every 2 s.
        assert!((settle(0.5) - 2.0).abs() < 1e-9, "{}", settle(0.5));
        assert_eq!(settle(5.0), PROGRESS_REFRESH_MAX_S);
    }

    #[test]
    fn frames_brought_early_by_input_say_nothing_about_the_cost() {
        let mut pacer = ProgressPacer::default();
        assert_eq!(pacer.next(0.0), 0.0);
        assert!(
            (pacer.next(0.6) - 2.4).abs() < 1e-12,
            "the probe measured 0.6 s"
        );
        // A mouse move 0.1 s later, then a NaN clock: the estimate stands.
        assert!((pacer.next(0.7) - 2.4).abs() < 1e-12);
        assert!((pacer.next(f64::NAN) - 2.4).abs() < 1e-12);
        assert_eq!(pacer.cost(), 0.6);
    }
}
