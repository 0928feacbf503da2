//! The job runner of the batch views: a sweep or Monte Carlo study over a base config, run in
//! the background by the platform's workers ([`crate::app::platform::Platform::start_batch`]:
//! rayon's pool on the desktop, Web Workers in the browser) or, where workers cannot start,
//! stepped a bounded number of samples per frame (as the main runner does), so that the
//! window never freezes. Either way it reports progress, can be cancelled (keeping the runs
//! done), and gives its results in run order.

use std::sync::Arc;

use crate::app::platform::{BatchWorkers, Platform, RunConfigs, Runs, WorkerPoll};
use crate::core::batch::{MonteCarloSpec, RunMetrics, SweepSpec};
use crate::core::config::Config;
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
    /// The config of run `i`.
    fn config(&self, base: &Config, i: usize) -> Config {
        match self {
            Kind::Sweep(s) => s.config(base, i),
            Kind::MonteCarlo(m) => m.config(base, i),
        }
    }
}

/// Runs stepped in this thread, a bounded number of samples per frame.
struct Frames {
    /// The runs done so far.
    stepped: Runs,
    /// The runs left, the next one last.
    pending: Vec<usize>,
    /// The run being stepped and its number.
    current: Option<(usize, Simulation)>,
}

/// A running batch.
pub(super) struct Job {
    kind: Kind,
    base: Arc<Config>,
    total: usize,
    progress: Arc<Progress>,
    /// Filled once when the work ends (every run done, or cancelled: those done).
    results: Option<Runs>,
    /// The platform's workers running the job, if they could start (and have not failed).
    workers: Option<Box<dyn BatchWorkers>>,
    /// The work done here when there are no workers.
    frames: Frames,
    /// Where the runs are computed when that is here, for the progress line.
    place: String,
}

impl Job {
    /// A job that has not started working: its runs are stepped in [`Job::poll`].
    fn new(kind: Kind, base: Config, total: usize) -> Self {
        Self {
            kind,
            base: Arc::new(base),
            total,
            progress: Arc::default(),
            results: None,
            workers: None,
            frames: Frames {
                stepped: vec![None; total],
                pending: (0..total).rev().collect(),
                current: None,
            },
            place: String::new(),
        }
    }

    /// Starts the work on the platform's workers (or in [`Job::poll`] where they cannot
    /// start).
    pub(super) fn start(platform: &dyn Platform, kind: Kind, base: Config, total: usize) -> Self {
        let mut job = Self::new(kind, base, total);
        let (kind, base) = (job.kind.clone(), job.base.clone());
        let configs: RunConfigs = Arc::new(move |i| kind.config(&base, i));
        match platform.start_batch(total, configs, job.progress.clone()) {
            Ok(workers) => job.workers = Some(workers),
            Err(why) => job.place = format!("in this tab, one run after another ({why})"),
        }
        job
    }

    /// Does this frame's share of the work: collects what the workers finished, or steps
    /// runs here if there are none.
    pub(super) fn poll(&mut self, samples_per_frame: usize) {
        if !self.poll_workers() {
            self.step_samples(samples_per_frame);
        }
    }

    /// Whether the work needs a frame as often as possible (it is stepped in frames).
    pub(super) fn steps_in_frames(&self) -> bool {
        self.workers.is_none()
    }

    /// Where the runs are computed, if worth saying.
    pub(super) fn place(&self) -> String {
        match &self.workers {
            Some(w) => w.place(),
            None => self.place.clone(),
        }
    }

    /// Collects the workers' results; `false` if there are no workers (any more), and the
    /// runs left are to be stepped here.
    fn poll_workers(&mut self) -> bool {
        let Some(workers) = &mut self.workers else {
            return false;
        };
        match workers.poll() {
            WorkerPoll::Running => {}
            WorkerPoll::Done(runs) => self.set_results(runs),
            WorkerPoll::Failed { why, runs, left } => {
                self.place =
                    format!("in this tab, one run after another (the workers stopped: {why})");
                self.frames.stepped = runs;
                self.frames.pending = left.into_iter().rev().collect();
                self.workers = None;
                return false;
            }
        }
        true
    }

    /// Publishes `runs` as the job's results (once).
    fn set_results(&mut self, runs: Runs) {
        self.results.get_or_insert(runs);
    }

    /// Publishes the runs stepped (all, or those before a cancel) as the job's results.
    fn hand_over(&mut self) {
        let runs = std::mem::take(&mut self.frames.stepped);
        self.set_results(runs);
    }

    /// Simulates at most `budget` samples of the remaining runs, one run after another, and
    /// hands over the results once all are done or the job is cancelled.
    fn step_samples(&mut self, mut budget: usize) {
        let f = &mut self.frames;
        while budget > 0 && !self.progress.cancelled() {
            if f.current.is_none() {
                let Some(i) = f.pending.pop() else {
                    break;
                };
                match Simulation::with_recording(&self.kind.config(&self.base, i), false) {
                    Ok(sim) => f.current = Some((i, sim)),
                    Err(_) => {
                        // An invalid run counts as done, without metrics, as on workers.
                        self.progress.finish_one();
                        continue;
                    }
                }
            }
            let Some((_, sim)) = &mut f.current else {
                break;
            };
            while budget > 0 && !sim.finished() {
                sim.step();
                budget -= 1;
            }
            if sim.finished() {
                if let Some((i, sim)) = f.current.take() {
                    f.stepped[i] = Some(RunMetrics::of(&sim.into_result()));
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

    /// Fraction of the run being stepped here, so that one long run still shows progress
    /// (workers report whole runs only).
    fn partial(&self) -> f32 {
        self.frames.current.as_ref().map_or(0.0, |(_, sim)| {
            sim.samples_done() as f32 / sim.samples_total().max(1) as f32
        })
    }

    /// The results, once the work has ended (`None` before).
    pub(super) fn take_results(&mut self) -> Option<Runs> {
        self.results.take()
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
        let (_, sim) = job.frames.current.as_ref().unwrap();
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
}
