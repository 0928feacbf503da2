//! The one executor for batches of independent runs (sweeps, Monte Carlo studies, the
//! reproduce statistics, the ablation study): rayon's work-stealing pool natively, with
//! progress and cancel. Results come back in job order whichever thread ran them, so a
//! batch's output does not depend on the number of threads.
//!
//! In the browser there are no threads: the batch panel steps its runs a bounded number of
//! samples per frame instead, and shares only [`Progress`] with this module.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// How far a batch has got, and whether it should stop; shared with whoever shows it.
#[derive(Debug, Default)]
pub struct Progress {
    done: AtomicUsize,
    cancel: AtomicBool,
}

impl Progress {
    /// Jobs finished so far.
    pub fn done(&self) -> usize {
        self.done.load(Ordering::Relaxed)
    }

    /// Counts one more finished job; returns the count with it.
    pub fn finish_one(&self) -> usize {
        self.done.fetch_add(1, Ordering::Relaxed) + 1
    }

    /// Asks the batch to stop: jobs not yet started are skipped, those running finish.
    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }

    /// Whether [`Progress::cancel`] was called.
    pub fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }
}

/// Runs `job(0)` … `job(n - 1)` on `threads` workers (None: rayon's global pool, one thread
/// per core) and returns their results in job order; a job skipped after a cancel is `None`.
/// `on_done(d)` is called after each job with the number finished so far (for a progress
/// line), from whichever thread ran it.
#[cfg(not(target_arch = "wasm32"))]
pub fn run_indexed<T: Send>(
    n: usize,
    threads: Option<usize>,
    progress: &Progress,
    on_done: impl Fn(usize) + Sync,
    job: impl Fn(usize) -> T + Sync,
) -> Vec<Option<T>> {
    use rayon::prelude::*;
    let work = || {
        (0..n)
            .into_par_iter()
            // One run per task: runs take milliseconds to seconds, and unevenly (a diverged
            // run stops early), so the finest split balances best at no measurable cost.
            .with_max_len(1)
            .map(|i| {
                if progress.cancelled() {
                    return None;
                }
                let r = job(i);
                on_done(progress.finish_one());
                Some(r)
            })
            // An indexed collect: slot i holds job i's result.
            .collect()
    };
    match threads {
        None => work(),
        Some(t) => match rayon::ThreadPoolBuilder::new()
            .num_threads(t.clamp(1, 256))
            .build()
        {
            Ok(pool) => pool.install(work),
            // No threads to be had: the global pool still does the work.
            Err(_) => work(),
        },
    }
}

/// Starts [`run_indexed`] in the background on the global pool, for callers that must not
/// block (the dashboard's frame loop), and hands the results to `finish` when all jobs have
/// finished or been skipped; `None` if a job panicked (the batch then has no results rather
/// than taking the app down).
#[cfg(not(target_arch = "wasm32"))]
pub fn spawn_indexed<T: Send + 'static>(
    n: usize,
    progress: std::sync::Arc<Progress>,
    job: impl Fn(usize) -> T + Send + Sync + 'static,
    finish: impl FnOnce(Option<Vec<Option<T>>>) + Send + 'static,
) {
    rayon::spawn(move || {
        let results = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            run_indexed(n, None, &progress, |_| {}, job)
        }));
        finish(results.ok());
    });
}

#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests {
    use super::*;

    #[test]
    fn results_are_in_job_order_on_any_number_of_threads() {
        // Later jobs finish first on several threads; their slots must not move.
        let job = |i: usize| {
            std::thread::sleep(std::time::Duration::from_micros(((20 - i) * 50) as u64));
            i * i
        };
        let expected: Vec<Option<usize>> = (0..20).map(|i| Some(i * i)).collect();
        for threads in [Some(1), Some(3), None] {
            let p = Progress::default();
            assert_eq!(run_indexed(20, threads, &p, |_| {}, job), expected);
            assert_eq!(p.done(), 20);
        }
    }

    #[test]
    fn a_cancelled_batch_skips_the_jobs_not_started() {
        let p = Progress::default();
        let r = run_indexed(
            50,
            Some(1),
            &p,
            |d| {
                if d == 5 {
                    p.cancel();
                }
            },
            |i| i,
        );
        assert_eq!(r.iter().flatten().count(), 5);
        assert_eq!(r[..5], [Some(0), Some(1), Some(2), Some(3), Some(4)]);
    }
}
