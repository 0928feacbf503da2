//! The job runner of the batch views: a sweep or Monte Carlo study over a base config, run in
//! the background by [`crate::parallel`] on the desktop and by Web Workers in the browser
//! ([`crate::web::workers`]), or, where workers cannot start, stepped a bounded number of
//! samples per frame (as the main runner does), so that the window never freezes. Either way
//! it reports progress, can be cancelled (keeping the runs done), and gives its results in run
//! order.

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
    /// The runs done in this thread or by the workers so far.
    #[cfg(any(target_arch = "wasm32", test))]
    stepped: Runs,
    /// The runs left to step in frames, the next one last.
    #[cfg(any(target_arch = "wasm32", test))]
    pending: Vec<usize>,
    /// The workers running the job (browser), if they could start.
    #[cfg(target_arch = "wasm32")]
    workers: Option<crate::web::workers::WorkerBatch>,
    /// Where the runs are computed, for the progress line (browser).
    #[cfg(target_arch = "wasm32")]
    place: String,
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
            pending: (0..total).rev().collect(),
            #[cfg(target_arch = "wasm32")]
            workers: None,
            #[cfg(target_arch = "wasm32")]
            place: String::new(),
            #[cfg(any(target_arch = "wasm32", test))]
            current: None,
        }
    }

    /// Starts the work: on rayon's pool on the desktop, in Web Workers in the browser (or in
    /// [`Job::poll`] where they cannot start).
    pub(super) fn start(kind: Kind, base: Config, total: usize) -> Self {
        #[cfg_attr(not(target_arch = "wasm32"), allow(unused_mut))]
        let mut job = Self::new(kind, base, total);
        #[cfg(target_arch = "wasm32")]
        {
            let (kind, base) = (job.kind.clone(), job.base.clone());
            match crate::web::workers::WorkerBatch::start(total, move |i| kind.config(&base, i)) {
                Ok(workers) => {
                    job.place = format!("in {} Web Workers", workers.workers());
                    job.workers = Some(workers);
                }
                Err(why) => job.place = format!("in this tab, one run after another ({why})"),
            }
        }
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

    /// Does this frame's share of the work (browser only; the pool does it on the desktop):
    /// collects what the workers finished, or steps runs here if there are none.
    pub(super) fn poll(&mut self) {
        #[cfg(target_arch = "wasm32")]
        if !self.poll_workers() {
            self.step_samples(crate::app::runner::SAMPLES_PER_FRAME);
        }
    }

    /// Whether the work needs a frame as often as possible (it is stepped in frames).
    pub(super) fn steps_in_frames(&self) -> bool {
        #[cfg(target_arch = "wasm32")]
        return self.workers.is_none();
        #[cfg(not(target_arch = "wasm32"))]
        false
    }

    /// Where the runs are computed, if worth saying (browser).
    pub(super) fn place(&self) -> &str {
        #[cfg(target_arch = "wasm32")]
        return &self.place;
        #[cfg(not(target_arch = "wasm32"))]
        ""
    }

    /// Collects the workers' finished runs; `false` if there are no workers (any more), and
    /// the runs left are to be stepped here.
    #[cfg(target_arch = "wasm32")]
    fn poll_workers(&mut self) -> bool {
        let Some(workers) = &mut self.workers else {
            return false;
        };
        for (i, metrics) in workers.take_finished() {
            self.stepped[i] = metrics;
            self.progress.finish_one();
        }
        if self.progress.cancelled() {
            workers.cancel();
        } else if let Some((why, left)) = workers.failed() {
            self.place = format!("in this tab, one run after another (the workers stopped: {why})");
            self.pending = left.into_iter().rev().collect();
            self.workers = None;
            return false;
        }
        if self.progress.cancelled() || self.progress.done() >= self.total {
            self.hand_over();
        }
        true
    }

    /// Publishes the runs done (all, or those before a cancel) as the job's results.
    #[cfg(any(target_arch = "wasm32", test))]
    fn hand_over(&mut self) {
        if let Ok(mut slot) = self.results.lock() {
            slot.get_or_insert_with(|| std::mem::take(&mut self.stepped));
        }
    }

    /// Simulates at most `budget` samples of the remaining runs, one run after another, and
    /// hands over the results once all are done or the job is cancelled.
    #[cfg(any(target_arch = "wasm32", test))]
    fn step_samples(&mut self, mut budget: usize) {
        while budget > 0 && !self.progress.cancelled() {
            if self.current.is_none() {
                let Some(i) = self.pending.pop() else {
                    break;
                };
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
        if self.progress.cancelled() || self.progress.done() >= self.total {
            self.hand_over();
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
