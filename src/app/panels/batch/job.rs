//! The job runner of the batch views: a sweep or Monte Carlo study over a base config, run in
//! the background by [`crate::parallel`] on the desktop and stepped a bounded number of
//! samples per frame in the browser (as the main runner does), so that the window never
//! freezes. Either way it reports progress, can be cancelled (keeping the runs done), and
//! gives its results in run order.

use std::sync::{Arc, Mutex};

use crate::core::batch::{MonteCarloSpec, RunMetrics, SweepSpec};
use crate::core::config::Config;
#[cfg(any(target_arch = "wasm32", test))]
use crate::core::sim::Simulation;
use crate::parallel::Progress;

/// What a job runs.
#[derive(Clone, Debug)]
pub(super) enum Kind {
    /// A two-parameter sweep.
    Sweep(SweepSpec),
    /// A Monte Carlo study.
    MonteCarlo(MonteCarloSpec),
}

impl Kind {
    /// Run `i` as a whole; `None` if its config is invalid.
    #[cfg(not(target_arch = "wasm32"))]
    fn run(&self, base: &Config, i: usize) -> Option<RunMetrics> {
        match self {
            Kind::Sweep(s) => s.run(base, i).ok(),
            Kind::MonteCarlo(m) => m.run(base, i).ok(),
        }
    }

    /// The config of run `i`.
    #[cfg(any(target_arch = "wasm32", test))]
    fn config(&self, base: &Config, i: usize) -> Config {
        match self {
            Kind::Sweep(s) => s.config(base, i),
            Kind::MonteCarlo(m) => m.config(base, i),
        }
    }
}

/// Each run's metrics (`None`: invalid, diverged in every lane, or not run), in run order.
type Runs = Vec<Option<RunMetrics>>;

/// A running batch.
pub(super) struct Job {
    kind: Kind,
    base: Arc<Config>,
    total: usize,
    progress: Arc<Progress>,
    /// Filled once when the work ends (every run done, or cancelled: those done).
    results: Arc<Mutex<Option<Runs>>>,
    /// The runs stepped in frames so far.
    #[cfg(any(target_arch = "wasm32", test))]
    stepped: Runs,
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
            progress: Arc::default(),
            results: Arc::default(),
            #[cfg(any(target_arch = "wasm32", test))]
            stepped: vec![None; total],
            #[cfg(any(target_arch = "wasm32", test))]
            next: 0,
            #[cfg(any(target_arch = "wasm32", test))]
            current: None,
        }
    }

    /// Starts the work: on rayon's pool on the desktop, in [`Job::poll`] in the browser.
    pub(super) fn start(kind: Kind, base: Config, total: usize) -> Self {
        let job = Self::new(kind, base, total);
        #[cfg(not(target_arch = "wasm32"))]
        {
            let (kind, base, results) = (job.kind.clone(), job.base.clone(), job.results.clone());
            crate::parallel::spawn_indexed(
                total,
                job.progress.clone(),
                move |i| kind.run(&base, i),
                move |runs| {
                    // A panicking run leaves the whole batch without metrics (shown as failed).
                    let runs = runs.map_or_else(
                        || vec![None; total],
                        |r| r.into_iter().map(Option::flatten).collect(),
                    );
                    if let Ok(mut slot) = results.lock() {
                        *slot = Some(runs);
                    }
                },
            );
        }
        job
    }

    /// Does this frame's share of the work (browser only; the pool does it on the desktop).
    pub(super) fn poll(&mut self) {
        #[cfg(target_arch = "wasm32")]
        self.step_samples(crate::app::runner::SAMPLES_PER_FRAME);
    }

    /// Simulates at most `budget` samples of the remaining runs, one run after another, and
    /// hands over the results once all are done or the job is cancelled.
    #[cfg(any(target_arch = "wasm32", test))]
    fn step_samples(&mut self, mut budget: usize) {
        while budget > 0 && !self.progress.cancelled() {
            if self.current.is_none() {
                if self.next >= self.total {
                    break;
                }
                let i = self.next;
                self.next += 1;
                match Simulation::with_recording(&self.kind.config(&self.base, i), false) {
                    Ok(sim) => self.current = Some((i, sim)),
                    Err(_) => {
                        // An invalid run counts as done, without metrics, as on the desktop.
                        self.progress.finish_one();
                        continue;
                    }
                }
            }
            let Some((_, sim)) = &mut self.current else {
                break;
            };
            while budget > 0 && !sim.finished() {
                sim.step();
                budget -= 1;
            }
            if sim.finished() {
                if let Some((i, sim)) = self.current.take() {
                    self.stepped[i] = Some(RunMetrics::of(&sim.into_result()));
                    self.progress.finish_one();
                }
            }
        }
        let ended = self.progress.cancelled() || self.progress.done() >= self.total;
        if ended {
            if let Ok(mut slot) = self.results.lock() {
                slot.get_or_insert_with(|| std::mem::take(&mut self.stepped));
            }
        }
    }

    /// What the job runs.
    pub(super) fn kind(&self) -> &Kind {
        &self.kind
    }

    /// The config it varies.
    pub(super) fn base(&self) -> &Config {
        &self.base
    }

    /// How many runs it has.
    pub(super) fn total(&self) -> usize {
        self.total
    }

    /// Runs done so far, and the cancel switch.
    pub(super) fn counter(&self) -> &Progress {
        &self.progress
    }

    /// Fraction of the job done.
    pub(super) fn progress(&self) -> f32 {
        let done = self.progress.done() as f32 + self.partial();
        done / self.total.max(1) as f32
    }

    /// Fraction of the run being stepped, so that one long run still shows progress.
    #[cfg(any(target_arch = "wasm32", test))]
    fn partial(&self) -> f32 {
        self.current.as_ref().map_or(0.0, |(_, sim)| {
            sim.samples_done() as f32 / sim.samples_total().max(1) as f32
        })
    }

    /// The pool reports whole runs only.
    #[cfg(not(any(target_arch = "wasm32", test)))]
    fn partial(&self) -> f32 {
        0.0
    }

    /// The results, once the work has ended (`None` before).
    pub(super) fn take_results(&self) -> Option<Runs> {
        self.results.lock().ok().and_then(|mut r| r.take())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::config::ControllerKind;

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
        assert_eq!(job.counter().done(), 0);
        let (_, sim) = job.current.as_ref().unwrap();
        assert_eq!(sim.samples_done(), 100);
        assert!((job.progress() - 100.0 / 151.0 / 3.0).abs() < 1e-6);
        let mut frames = 1;
        let results = loop {
            if let Some(r) = job.take_results() {
                break r;
            }
            job.step_samples(100);
            frames += 1;
        };
        assert_eq!(frames, 5, "453 samples in frames of 100");
        let expected: Vec<_> = (0..3).map(|i| spec.run(&base, i).ok()).collect();
        assert_eq!(results, expected);
        assert!(expected[0].as_ref().unwrap().metrics[1].is_none());
    }

    #[test]
    fn pooled_jobs_match_whole_runs_in_order() {
        let mut base = Config::default();
        base.simulation.duration = Some(10.0);
        let spec = MonteCarloSpec {
            runs: 6,
            ..Default::default()
        };
        let job = Job::start(Kind::MonteCarlo(spec.clone()), base.clone(), 6);
        let results = loop {
            if let Some(r) = job.take_results() {
                break r;
            }
            std::thread::sleep(std::time::Duration::from_millis(5));
        };
        let expected: Vec<_> = (0..6).map(|i| spec.run(&base, i).ok()).collect();
        assert_eq!(results, expected);
        assert_eq!(job.counter().done(), 6);
    }
}
