//! Runs simulations for the dashboard and keeps the latest results with a playback cursor.
//!
//! A parameter change starts a new run of the whole scenario; it is stepped a bounded chunk
//! per frame (a chunk larger than a paper scenario, so those appear at once), so a long run
//! shows its progress and the window never freezes. The last complete result stays on screen
//! until the new one is ready. Playback only moves a cursor over the finished result.
//!
//! The plant's true Jacobian (`recording.true_pjm`, three extra plant steps a sample: half
//! as much work again) is left out of a run unless a panel that shows it is open; the run
//! with it follows once the pointer is released, so a slider drag pays only for the paths
//! and the metrics table (issue 30).
//!
//! Where a [`RunService`] is attached (the browser's run worker, `web::dashboard`), runs are
//! computed there instead, whole, while the frames only draw: the last complete result stays
//! on screen until the next one arrives, which wakes the UI. One run is out at a time; a
//! request made meanwhile waits, and only the newest one. Until the service is ready, or if
//! it fails, runs are stepped in frames as above.

pub mod transfer;

use std::sync::Arc;

use crate::core::config::Config;
use crate::core::error::ConfigError;
use crate::core::sim::{Recording, RunResult, Simulation};
use crate::core::trajectory::Preset;
use crate::core::valid::ValidConfig;

/// Samples simulated per frame (for all controllers together) where runs are stepped in
/// frames (in the browser until the run worker has loaded, or if it fails): more than a
/// paper scenario has (4,201), so that a slider drag shows its result in the frame that
/// handles it. Longer runs are stepped over several frames.
#[cfg(target_arch = "wasm32")]
pub const SAMPLES_PER_FRAME: usize = 4500;
/// Samples simulated per frame (for all controllers together): more than a paper scenario
/// has (4,201), about 20 ms of a release build.
#[cfg(not(target_arch = "wasm32"))]
pub const SAMPLES_PER_FRAME: usize = 10_000;

/// A run computed away from the frames, as it comes back.
pub enum Reply {
    /// Packed ([`transfer::pack`]): the metrics as JSON text and the series.
    Packed {
        /// The lanes' metrics and stops (JSON text).
        meta: String,
        /// The series.
        data: Box<dyn transfer::Source>,
    },
    /// Its metrics would not come back exactly (a NaN or an infinite one): the page computes
    /// it itself.
    Local,
}

/// Somewhere that computes the dashboard's runs away from the frames (the browser's run
/// worker): it answers the runs submitted in the order they were, and wakes the UI when an
/// answer arrives.
pub trait RunService {
    /// Whether it takes runs now (a worker has loaded).
    fn ready(&self) -> bool;
    /// Starts computing `cfg`; an error says why it cannot (the service is then dropped).
    fn submit(&mut self, cfg: &Config) -> Result<(), String>;
    /// The answer to the oldest submitted run, if it came; an error if the service failed
    /// (it is then dropped, and the run is computed in frames).
    fn take(&mut self) -> Option<Result<Reply, String>>;
}

/// A finished run, ready to draw.
#[derive(Debug)]
pub struct RunView {
    /// Everything the run produced.
    pub result: RunResult,
    /// Run length in s.
    pub duration: f64,
    /// Sample time in s.
    pub sample_time: f64,
    /// The paper preset the run's config is, if any (its Table 3/4 values go beside ours);
    /// worked out once per run rather than every frame.
    pub paper: Option<Preset>,
    /// Which completed run this is ([`Runner::generation`] once it came): the plots reuse
    /// what they drew from a result while this stays the same.
    pub generation: u64,
}

impl RunView {
    /// Index of the last sample at or before time `t` (s), within the longest lane (a lane
    /// that diverged stops early; the others go on).
    pub fn index_at(&self, t: f64) -> usize {
        let n = self
            .result
            .lanes
            .iter()
            .map(|l| l.series.len())
            .max()
            .unwrap_or(0);
        if n == 0 {
            return 0;
        }
        let i = (t / self.sample_time + 1e-9).floor().max(0.0) as usize;
        i.min(n - 1)
    }
}

/// The dashboard's simulation runner and playback state.
#[derive(Default)]
pub struct Runner {
    job: Option<Simulation>,
    /// Latest complete run.
    pub view: Option<Arc<RunView>>,
    /// Playback cursor, s.
    pub cursor: f64,
    /// Whether the cursor is moving.
    pub playing: bool,
    /// Completed runs so far (lets views notice a new result).
    pub generation: u64,
    /// The result before the latest, whose buffers the next run records into.
    spare: Option<RunResult>,
    /// The run still owed when the one in progress leaves out the true Jacobian that its
    /// config asks for: the config as asked.
    owed: Option<ValidConfig>,
    /// Whether a panel showing the true Jacobian is open (runs then include it at once,
    /// unless a drag is going on).
    truth_shown: bool,
    /// Whether a pointer button is held (a slider drag, say): runs then leave the true
    /// Jacobian out even where it is shown, and the run with it follows on release.
    dragging: bool,
    /// Where runs are computed away from the frames, if anywhere.
    service: Option<Box<dyn RunService>>,
    /// The run the service is computing.
    in_flight: Option<ValidConfig>,
    /// The newest run requested while one was in flight: it goes out when that one is back.
    queued: Option<ValidConfig>,
}

impl Runner {
    /// Starts simulating `cfg` (dropping any run in progress, but not its buffers).
    /// Without a panel that shows the true Jacobian, or during a drag, a config asking for it
    /// runs first without it and the run with it is owed (see [`Runner::advance`]): the
    /// truth costs three extra plant steps a sample, half again a drag frame's run.
    pub fn request(&mut self, cfg: &Config) -> Result<(), ConfigError> {
        // An invalid config must leave the run in progress (of the last valid one) alone.
        let cfg = ValidConfig::new(cfg.clone())?;
        if cfg.recording.true_pjm && (!self.truth_shown || self.dragging) {
            self.start(&cfg.with_true_pjm(false));
            self.owed = Some(cfg);
        } else {
            self.start(&cfg);
            self.owed = None;
        }
        Ok(())
    }

    /// Computes runs on `service` from now on (once it is ready).
    pub fn set_service(&mut self, service: Box<dyn RunService>) {
        self.service = Some(service);
    }

    /// Starts `cfg` on the service if it is ready (or queues it behind the run out there),
    /// else in frames.
    fn start(&mut self, cfg: &ValidConfig) {
        let Some(service) = self.service.as_mut().filter(|s| s.ready()) else {
            return self.start_local(cfg);
        };
        // A run in frames is dropped, as a newer request drops it there; its buffers stay.
        if let Some(job) = self.job.take() {
            self.spare = Some(job.into_result());
        }
        if self.in_flight.is_some() {
            self.queued = Some(cfg.clone());
            return;
        }
        match service.submit(cfg.config()) {
            Ok(()) => self.in_flight = Some(cfg.clone()),
            Err(_) => {
                self.service = None;
                self.start_local(cfg);
            }
        }
    }

    /// Starts `cfg` in frames, recording into the buffers of the run in progress or of the
    /// spare.
    fn start_local(&mut self, cfg: &ValidConfig) {
        let old = self.job.take().map(Simulation::into_result);
        let recording = match old.or_else(|| self.spare.take()) {
            Some(old) => Recording::Into(Box::new(old)),
            None => Recording::Series,
        };
        self.job = Some(Simulation::start(cfg, recording));
    }

    /// Says whether a panel showing the true Jacobian is open; when one opens over a result
    /// without the truth that its config asked for, that run starts now.
    pub fn show_truth(&mut self, shown: bool) {
        self.truth_shown = shown;
        if shown {
            self.pay_owed();
        }
    }

    /// Says whether a pointer button is held this frame (call it before the widgets, which
    /// may request runs).
    pub fn set_dragging(&mut self, dragging: bool) {
        self.dragging = dragging;
    }

    /// Starts the owed run (with the true Jacobian), if any, unless a run is in progress or
    /// a drag is going on.
    fn pay_owed(&mut self) {
        if !self.busy() && !self.dragging {
            if let Some(cfg) = self.owed.take() {
                self.start(&cfg);
            }
        }
    }

    /// Whether a run was requested and has not been stepped yet.
    pub fn unstarted(&self) -> bool {
        self.job.as_ref().is_some_and(|j| j.samples_done() == 0)
    }

    /// Whether a run is in progress (in frames or on the service).
    pub fn busy(&self) -> bool {
        self.job.is_some() || self.in_flight.is_some()
    }

    /// Whether the run in progress needs frames to go on (one stepped in frames; the
    /// service wakes the UI itself when its answer comes).
    pub fn needs_frames(&self) -> bool {
        self.job.is_some()
    }

    /// Whether a run with the true Jacobian is owed (it starts when the pointer is released).
    pub fn truth_owed(&self) -> bool {
        self.owed.is_some()
    }

    /// Fraction of the run in progress that is done.
    pub fn progress(&self) -> Option<f32> {
        self.job
            .as_ref()
            .map(|j| j.samples_done() as f32 / j.samples_total().max(1) as f32)
    }

    /// Advances the run in progress by one frame's worth; returns true when it completed now.
    /// With `settled` (no pointer button held: no drag going on) a run owed its true
    /// Jacobian starts first; during a drag each new value asks for a run of its own anyway.
    pub fn advance(&mut self, settled: bool) -> bool {
        if settled {
            self.pay_owed();
        }
        if let Some(result) = self.poll_service() {
            self.show(result);
            return true;
        }
        let Some(job) = self.job.as_mut() else {
            return false;
        };
        let mut budget = SAMPLES_PER_FRAME;
        while budget > 0 && job.step() {
            budget -= 1;
        }
        if !job.finished() {
            return false;
        }
        let Some(job) = self.job.take() else {
            return false;
        };
        self.show(job.into_result());
        true
    }

    /// The service's answer to the run in flight, if it came and could be read; sends the
    /// queued run out. A run the service could not give back is started in frames.
    fn poll_service(&mut self) -> Option<RunResult> {
        self.in_flight.as_ref()?;
        let reply = self.service.as_mut()?.take()?;
        let cfg = self.in_flight.take()?;
        let result = match reply {
            Ok(Reply::Packed { meta, data }) => {
                transfer::unpack(&meta, &*data, cfg.config().clone(), self.spare.take()).ok()
            }
            Ok(Reply::Local) => None,
            Err(_) => {
                self.service = None;
                None
            }
        };
        // The newest request goes next; a run it supersedes is not needed any more.
        match self.queued.take() {
            Some(next) => self.start(&next),
            None if result.is_none() => self.start_local(&cfg),
            None => {}
        }
        result
    }

    /// Puts a finished run on screen (the cursor stays at the end if it was there).
    fn show(&mut self, result: RunResult) {
        let old_duration = self.view.as_ref().map(|v| v.duration);
        let at_end = old_duration.is_none_or(|d| self.cursor >= d - 1e-9);
        let duration = result.config.duration();
        let sample_time = result.config.simulation.sample_time;
        let paper = crate::app::state::preset_of(&result.config);
        let previous = self.view.replace(Arc::new(RunView {
            result,
            duration,
            sample_time,
            paper,
            generation: self.generation + 1,
        }));
        // Unless a panel still holds it, the replaced result lends its buffers to the next run.
        self.spare = previous
            .and_then(|v| Arc::try_unwrap(v).ok())
            .map(|v| v.result);
        self.cursor = if at_end {
            duration
        } else {
            self.cursor.min(duration)
        };
        self.generation += 1;
    }

    /// Moves the cursor by `dt` seconds of real time at `factor` simulated seconds per second.
    pub fn tick(&mut self, dt: f64, factor: f64) {
        let Some(view) = &self.view else {
            return;
        };
        if !self.playing {
            return;
        }
        if factor.is_infinite() {
            self.cursor = view.duration;
        } else {
            self.cursor += dt * factor;
        }
        if self.cursor >= view.duration {
            self.cursor = view.duration;
            self.playing = false;
        }
    }

    /// Play from where the cursor is (from the start if it is at the end).
    pub fn play(&mut self) {
        if let Some(v) = &self.view {
            if self.cursor >= v.duration - 1e-9 {
                self.cursor = 0.0;
            }
        }
        self.playing = true;
    }

    /// Back to t = 0 and play.
    pub fn restart(&mut self) {
        self.cursor = 0.0;
        self.playing = true;
    }

    /// One sample forward, paused.
    pub fn step_once(&mut self) {
        self.playing = false;
        if let Some(v) = &self.view {
            self.cursor = (self.cursor + v.sample_time).min(v.duration);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_request_runs_to_a_view_and_playback_moves_the_cursor() {
        let mut cfg = Config::default();
        cfg.simulation.duration = Some(20.0);
        let mut r = Runner::default();
        r.request(&cfg).unwrap();
        while !r.advance(true) {}
        let v = r.view.clone().unwrap();
        assert_eq!(v.result.lanes.len(), 3);
        assert_eq!(r.cursor, 20.0);
        assert_eq!(v.index_at(20.0), 200);
        r.play();
        assert_eq!(r.cursor, 0.0);
        r.tick(0.5, 10.0);
        assert!((r.cursor - 5.0).abs() < 1e-12);
        assert_eq!(v.index_at(r.cursor), 50);
        r.step_once();
        assert!(!r.playing && (r.cursor - 5.1).abs() < 1e-9);
        r.playing = true;
        r.tick(1.0, f64::INFINITY);
        assert_eq!(r.cursor, 20.0);
        assert!(!r.playing);
        cfg.controllers.zeta = 3.0;
        assert!(r.request(&cfg).is_err());
    }

    #[test]
    fn re_runs_reuse_buffers_and_an_invalid_request_keeps_the_run_in_progress() {
        let mut cfg = Config::default();
        cfg.simulation.duration = Some(10.0);
        let mut r = Runner::default();
        r.request(&cfg).unwrap();
        while !r.advance(true) {}
        cfg.controllers.lambda = 1.0;
        r.request(&cfg).unwrap();
        while !r.advance(true) {}
        // The first result was replaced and nobody holds it: it waits as the spare.
        assert!(r.spare.is_some());
        cfg.controllers.lambda = 2.0;
        r.request(&cfg).unwrap();
        assert!(r.spare.is_none() && r.busy());
        let mut bad = cfg.clone();
        bad.controllers.zeta = 3.0;
        assert!(r.request(&bad).is_err());
        assert!(r.busy(), "the valid run in progress was dropped");
        while !r.advance(true) {}
        let fresh = Simulation::new(&cfg).unwrap().run();
        assert_eq!(r.view.as_ref().unwrap().result, fresh);
    }

    #[test]
    fn a_paper_run_appears_in_one_frame_and_a_long_one_in_bounded_chunks() {
        let mut r = Runner::default();
        r.request(&Config::default()).unwrap();
        assert!(
            r.advance(true),
            "the comb scenario took more than one frame"
        );
        let mut long = Config::default();
        long.simulation.duration = Some(2000.0);
        r.request(&long).unwrap();
        assert!(!r.advance(true), "20,001 samples in one frame");
        let p = r.progress().unwrap();
        let expected = SAMPLES_PER_FRAME as f32 / 20_001.0;
        assert!(
            (p - expected).abs() < 1e-3,
            "progress {p}, expected {expected}"
        );
    }

    #[test]
    fn issue_30_the_true_jacobian_follows_once_settled_and_changes_nothing_else() {
        let mut cfg = Config::default();
        cfg.simulation.duration = Some(30.0);
        cfg.recording.true_pjm = true;
        let full = Simulation::new(&cfg).unwrap().run();
        let first = cfg.clone();
        let mut r = Runner::default();
        r.request(&cfg).unwrap();
        // A drag: the pointer is held, so the run without the truth is all there is.
        while !r.advance(false) {}
        assert!(r.truth_owed() && !r.busy());
        assert!(
            !r.advance(false),
            "a run started while the pointer was held"
        );
        let fast = r.view.clone().unwrap();
        assert!(!fast.result.config.recording.true_pjm);
        for (a, b) in fast.result.lanes.iter().zip(&full.lanes) {
            assert!(a.series.phi_true.is_empty() && !b.series.phi_true.is_empty());
            assert_eq!(a.series.eta, b.series.eta, "{:?}", a.controller);
            assert_eq!(a.series.tau, b.series.tau, "{:?}", a.controller);
            assert_eq!(a.metrics.x, b.metrics.x, "{:?}", a.controller);
            assert_eq!(a.metrics.control_effort, b.metrics.control_effort);
        }
        // Released: the owed run comes, and it is the full one.
        while !r.advance(true) {}
        assert!(!r.truth_owed());
        assert_eq!(r.view.as_ref().unwrap().result, full);
        // With the PJM tab open the truth is part of the first run.
        cfg.controllers.lambda = 1.0;
        r.show_truth(true);
        r.request(&cfg).unwrap();
        assert!(!r.truth_owed());
        while !r.advance(false) {}
        assert_eq!(
            r.view.as_ref().unwrap().result,
            Simulation::new(&cfg).unwrap().run()
        );
        // A tab showing the truth opened over a result without it starts the owed run.
        r.show_truth(false);
        cfg.controllers.lambda = 2.0;
        r.request(&cfg).unwrap();
        while !r.advance(false) {}
        r.show_truth(true);
        assert!(r.busy() && !r.truth_owed());
        while !r.advance(true) {}
        // A drag with the truth shown: runs without it, the full one on release.
        r.set_dragging(true);
        r.request(&first).unwrap();
        while !r.advance(false) {}
        assert!(r.truth_owed());
        assert!(!r.view.as_ref().unwrap().result.config.recording.true_pjm);
        r.show_truth(true);
        assert!(!r.busy(), "the truth's run started during the drag");
        r.set_dragging(false);
        while !r.advance(true) {}
        assert!(!r.truth_owed());
        assert_eq!(r.view.as_ref().unwrap().result, full);
    }

    /// A service in the test's hands: it answers (computing the run natively and packing
    /// it, as the browser's worker does) only when told to.
    #[derive(Default)]
    struct Fake {
        ready: bool,
        submitted: Vec<Config>,
        answered: usize,
        /// Answers it may give now: `Ok(true)` packed, `Ok(false)` "compute it yourself".
        answers: std::collections::VecDeque<Result<bool, String>>,
    }

    struct Handle(std::rc::Rc<std::cell::RefCell<Fake>>);

    impl RunService for Handle {
        fn ready(&self) -> bool {
            self.0.borrow().ready
        }

        fn submit(&mut self, cfg: &Config) -> Result<(), String> {
            self.0.borrow_mut().submitted.push(cfg.clone());
            Ok(())
        }

        fn take(&mut self) -> Option<Result<Reply, String>> {
            let mut f = self.0.borrow_mut();
            let answer = f.answers.pop_front()?;
            let cfg = f.submitted[f.answered].clone();
            f.answered += 1;
            Some(answer.map(|packed| {
                if !packed {
                    return Reply::Local;
                }
                let p = transfer::pack(&Simulation::new(&cfg).unwrap().run()).unwrap();
                Reply::Packed {
                    meta: p.meta,
                    data: Box::new(p.data),
                }
            }))
        }
    }

    #[test]
    fn issue_30_runs_on_a_service_come_whole_in_order_and_the_newest_request_wins() {
        let fake = std::rc::Rc::new(std::cell::RefCell::new(Fake::default()));
        let mut r = Runner::default();
        r.set_service(Box::new(Handle(fake.clone())));
        let mut cfg = Config::default();
        cfg.simulation.duration = Some(20.0);
        let run = |c: &Config| Simulation::new(c).unwrap().run();
        // Not ready yet: in frames, as without a service.
        r.request(&cfg).unwrap();
        assert!(r.needs_frames());
        while !r.advance(true) {}
        assert_eq!(r.view.as_ref().unwrap().result, run(&cfg));
        assert!(fake.borrow().submitted.is_empty());
        // Ready: the run goes out and the frames only wait (no frames asked for).
        fake.borrow_mut().ready = true;
        let mut first = cfg.clone();
        first.controllers.lambda = 1.0;
        r.request(&first).unwrap();
        assert!(r.busy() && !r.needs_frames() && !r.unstarted());
        assert!(!r.advance(true) && !r.advance(true));
        assert_eq!(r.generation, 1, "a result came before the service answered");
        // Two more requests while it is out: only the newest goes, after it.
        let mut second = cfg.clone();
        second.controllers.lambda = 1.5;
        r.request(&second).unwrap();
        let mut third = cfg.clone();
        third.controllers.lambda = 2.0;
        r.request(&third).unwrap();
        assert_eq!(fake.borrow().submitted.len(), 1);
        fake.borrow_mut().answers.push_back(Ok(true));
        assert!(r.advance(true));
        assert_eq!(r.view.as_ref().unwrap().result, run(&first));
        assert_eq!(fake.borrow().submitted, vec![first.clone(), third.clone()]);
        fake.borrow_mut().answers.push_back(Ok(true));
        assert!(r.advance(true));
        assert_eq!(r.view.as_ref().unwrap().result, run(&third));
        assert!(!r.busy());
        // A run the service cannot send exactly is computed in frames (this short one in
        // the frame that heard so).
        r.request(&second).unwrap();
        assert!(!r.advance(true));
        fake.borrow_mut().answers.push_back(Ok(false));
        while !r.advance(true) {}
        assert_eq!(r.view.as_ref().unwrap().result, run(&second));
        assert_eq!(r.generation, 4);
        // A service that fails is dropped; its run and the later ones are computed in frames.
        r.request(&first).unwrap();
        fake.borrow_mut().answers.push_back(Err("trapped".into()));
        while !r.advance(true) {}
        assert_eq!(r.view.as_ref().unwrap().result, run(&first));
        r.request(&third).unwrap();
        assert!(r.needs_frames());
        assert_eq!(fake.borrow().submitted.len(), 4);
    }

    #[test]
    fn the_time_index_follows_the_longest_lane() {
        let mut cfg = Config::default();
        cfg.simulation.duration = Some(10.0);
        let mut result = Simulation::new(&cfg).unwrap().run();
        // As if the first controller had diverged after 3 samples.
        result.lanes[0].series = Default::default();
        let s = &mut result.lanes[0].series;
        s.t = vec![0.0, 0.1, 0.2];
        let v = RunView {
            result,
            duration: 10.0,
            sample_time: 0.1,
            paper: None,
            generation: 1,
        };
        assert_eq!(v.index_at(5.0), 50);
        assert_eq!(v.index_at(99.0), 100);
    }
}
