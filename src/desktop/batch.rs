//! Batches on rayon's pool: every run of a batch as one task of [`crate::parallel`].

use std::sync::{Arc, Mutex, PoisonError};

use crate::app::platform::{BatchWorkers, RunConfigs, Runs, WorkerPoll};
use crate::core::batch::RunMetrics;
use crate::core::sim::Simulation;
use crate::parallel::Progress;

/// A batch on the pool; its results arrive all at once when the pool is done.
pub(super) struct PoolBatch {
    results: Arc<Mutex<Option<Runs>>>,
}

impl PoolBatch {
    /// Starts `total` runs on the pool, counting them in `progress` (which also cancels).
    pub(super) fn start(total: usize, configs: RunConfigs, progress: Arc<Progress>) -> Self {
        let results: Arc<Mutex<Option<Runs>>> = Arc::default();
        let slot = results.clone();
        crate::parallel::spawn_indexed(
            total,
            progress,
            move |i| run(&configs(i)),
            move |runs| {
                // A panicking run leaves the whole batch without metrics (shown as failed).
                let runs = runs.map_or_else(
                    || vec![None; total],
                    |r| r.into_iter().map(Option::flatten).collect(),
                );
                *slot.lock().unwrap_or_else(PoisonError::into_inner) = Some(runs);
            },
        );
        Self { results }
    }
}

/// One run's metrics; `None` if its config is invalid.
fn run(cfg: &crate::core::config::Config) -> Option<RunMetrics> {
    Simulation::with_recording(cfg, false)
        .ok()
        .map(|sim| RunMetrics::of(&sim.run()))
}

impl BatchWorkers for PoolBatch {
    fn poll(&mut self) -> WorkerPoll {
        // The slot is written once, in one step: a poisoned lock still holds whole results.
        match self
            .results
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .take()
        {
            Some(runs) => WorkerPoll::Done(runs),
            None => WorkerPoll::Running,
        }
    }

    fn place(&self) -> String {
        String::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::batch::MonteCarloSpec;
    use crate::core::config::Config;

    #[test]
    fn pooled_batches_match_whole_runs_in_order() {
        let mut base = Config::default();
        base.simulation.duration = Some(10.0);
        let spec = MonteCarloSpec {
            runs: 6,
            ..Default::default()
        };
        let progress = Arc::new(Progress::default());
        let (s, b) = (spec.clone(), base.clone());
        let mut batch = PoolBatch::start(6, Arc::new(move |i| s.config(&b, i)), progress.clone());
        let results = loop {
            if let WorkerPoll::Done(r) = batch.poll() {
                break r;
            }
            std::thread::sleep(std::time::Duration::from_millis(5));
        };
        let expected: Vec<_> = (0..6).map(|i| spec.run(&base, i).ok()).collect();
        assert_eq!(results, expected);
        assert_eq!(progress.done(), 6);
    }
}
