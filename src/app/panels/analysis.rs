//! Stability indicators (Theorems 1 and 2, checked numerically) and the step-by-step view of
//! one controller sample with the equation behind every number. Both explain the result on
//! screen, so they use its config, not the editor's.

use egui::{RichText, Ui};

use crate::app::runner::{RunView, SAMPLES_PER_FRAME};
use crate::app::style;
use crate::core::config::{Config, ControllerKind};
use crate::core::control::mfac::MfacTrace;
use crate::core::control::mfapc::MfapcTrace;
use crate::core::control::pi::{Pi, SimcTuning};
use crate::core::control::smith::SmithPi;
use crate::core::control::ControlLaw;
use crate::core::sim::Simulation;
use crate::core::stability::{delayed_loop_checks, loop_damping, theorem1, theorem2, Check};
use crate::core::{Mat3, Vec3};

/// Why the step view cannot show a step.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum StepError {
    /// The result's config does not run (it did when the result was made).
    #[error("{0}")]
    Config(String),
    /// The controller chosen is not in the run.
    #[error("that controller is not running")]
    NotRunning,
    /// It diverged before the sample.
    #[error("{0} had diverged before this sample: {1}")]
    Diverged(ControllerKind, String),
    /// The run has no sample yet.
    #[error("no sample yet")]
    NoSample,
    /// The re-run was dropped.
    #[error("no replay")]
    NoReplay,
}

/// Titled groups of checks.
type Sections = Vec<(String, Vec<Check>)>;

/// Cached results of the expensive views.
#[derive(Default)]
pub struct AnalysisPanel {
    stability: Option<(u64, Sections)>,
    replay: Option<Replay>,
    teaching: Option<(u64, usize, ControllerKind, Result<Step, StepError>)>,
    /// Controller shown in the step view.
    pub teach_kind: Option<ControllerKind>,
}

/// The step view's re-run of a result, kept between frames: it moves forward with the
/// cursor a bounded chunk per frame, and starts again only when the cursor goes back or a new
/// result arrives (re-running from t = 0 every frame froze playback and scrubbing).
struct Replay {
    /// [`crate::app::runner::Runner::generation`] of the result it re-runs.
    generation: u64,
    sim: Simulation,
}

impl Replay {
    fn new(cfg: &Config, generation: u64) -> Result<Self, StepError> {
        Ok(Self {
            generation,
            sim: Simulation::with_recording(cfg, true)
                .map_err(|e| StepError::Config(e.to_string()))?,
        })
    }

    /// Samples processed once sample `k` is (fewer if the run ends first).
    fn target(&self, k: usize) -> usize {
        (k + 1).min(self.sim.samples_total())
    }

    /// Steps at most `budget` samples towards sample `k`; true once it is processed.
    fn advance_to(&mut self, k: usize, budget: usize) -> bool {
        let target = self.target(k);
        for _ in 0..budget {
            if self.sim.samples_done() >= target {
                break;
            }
            self.sim.step();
        }
        self.sim.samples_done() >= target
    }
}

/// The numbers of one controller sample.
#[derive(Clone, Debug, PartialEq)]
struct Step {
    t: f64,
    trace: Option<MfapcTrace>,
    mfac: Option<MfacTrace>,
    pi: Option<PiStep>,
    x: Vec3,
    x_d: Vec3,
}

/// A PI reference's numbers: its tuning, its integral and (Smith-PI) the prediction.
#[derive(Clone, Debug, PartialEq)]
struct PiStep {
    tuning: SimcTuning,
    integral: Vec3,
    correction: Option<Vec3>,
}

fn checks_ui(ui: &mut Ui, checks: &[Check]) {
    egui::Grid::new(ui.next_auto_id())
        .striped(true)
        .num_columns(3)
        .show(ui, |ui| {
            for c in checks {
                let verdict = if c.passed {
                    RichText::new("PASS")
                        .color(egui::Color32::from_rgb(60, 170, 60))
                        .strong()
                } else {
                    RichText::new("FAIL")
                        .color(ui.visuals().error_fg_color)
                        .strong()
                };
                ui.label(verdict);
                ui.label(&c.name);
                ui.vertical(|ui| {
                    ui.label(&c.detail);
                    if !c.caveat.is_empty() {
                        ui.small(&c.caveat);
                    }
                });
                ui.end_row();
            }
        });
}

fn mat_ui(ui: &mut Ui, m: &Mat3, mask: u16) {
    egui::Grid::new(ui.next_auto_id()).show(ui, |ui| {
        for r in 0..3 {
            for c in 0..3 {
                let text = RichText::new(format!("{:>9.4}", m[(r, c)])).monospace();
                if mask & (1 << (3 * r + c)) != 0 {
                    ui.label(text.color(ui.visuals().warn_fg_color))
                        .on_hover_text("reset to Φ̂(1) this sample (§3.2)");
                } else {
                    ui.label(text);
                }
            }
            ui.end_row();
        }
    });
}

fn vec_text(v: &Vec3) -> String {
    format!("[{:.4}, {:.4}, {:.4}]", v.x, v.y, v.z)
}

impl AnalysisPanel {
    /// Theorem 1 per controller and Theorem 2 for the observer, for the latest run.
    pub fn stability_ui(&mut self, ui: &mut Ui, view: &RunView, generation: u64) {
        let cfg = &view.result.config;
        if self
            .stability
            .as_ref()
            .is_none_or(|(g, _)| *g != generation)
        {
            let mut sections = vec![(
                "Theorem 1 – parameters (Assumption 3, eq A14)".to_string(),
                theorem1(cfg, None),
            )];
            sections.push((
                "Where the gains come from – nominal loops (normalisation, λ, ρ, N, N_u)"
                    .to_string(),
                loop_damping(cfg),
            ));
            sections.push((
                "Through the delay – each paper controller's nominal loop with the delay it sees"
                    .to_string(),
                delayed_loop_checks(cfg),
            ));
            for l in &view.result.lanes {
                let own: Vec<Check> = theorem1(cfg, Some(l)).into_iter().skip(3).collect();
                sections.push((format!("Theorem 1 – what {} estimated", l.controller), own));
            }
            if cfg.controllers.enabled.includes(ControllerKind::Fmfapc) {
                sections.push((
                    "Theorem 2 – the fuzzy state observer (eqs 28–33)".to_string(),
                    theorem2(cfg),
                ));
            }
            self.stability = Some((generation, sections));
        }
        ui.small("Checked numerically for the current parameters and the last run. A FAIL means the paper's sufficient condition is not met here, not that the run diverged; a PASS is only as strong as its caveat.");
        egui::ScrollArea::vertical()
            .id_salt("stability")
            .show(ui, |ui| {
                if let Some((_, sections)) = &self.stability {
                    for (title, checks) in sections {
                        ui.heading(title);
                        checks_ui(ui, checks);
                        ui.separator();
                    }
                }
            });
    }

    /// One controller step at the playback cursor, recomputed by re-running to that sample.
    pub fn teaching_ui(&mut self, ui: &mut Ui, view: &RunView, cursor: f64, generation: u64) {
        let kinds: Vec<ControllerKind> = view.result.lanes.iter().map(|l| l.controller).collect();
        let Some(&first) = kinds.first() else {
            ui.label("No controller is running.");
            return;
        };
        let mut kind = self
            .teach_kind
            .filter(|k| kinds.contains(k))
            .unwrap_or(first);
        let k = view.index_at(cursor);
        sample_choice_ui(ui, &kinds, &mut kind, k, view.sample_time);
        self.teach_kind = Some(kind);
        let cfg = &view.result.config;
        if !self.step_ready(ui, cfg, generation, k, kind) {
            return;
        }
        let Some((_, _, _, result)) = &self.teaching else {
            return;
        };
        match result {
            Ok(step) => {
                let step = step.clone();
                egui::ScrollArea::vertical()
                    .id_salt("teaching")
                    .show(ui, |ui| step_ui(ui, &step, cfg.controllers.law));
            }
            Err(e) => {
                ui.label(style::error_text(ui, e.to_string()));
            }
        }
    }

    /// Brings the step of sample `k` for `kind` of result `generation` up to date; false
    /// while the re-run is on its way there (its progress is shown, and the next frame asked
    /// for).
    fn step_ready(
        &mut self,
        ui: &mut Ui,
        cfg: &Config,
        generation: u64,
        k: usize,
        kind: ControllerKind,
    ) -> bool {
        let stale = self
            .teaching
            .as_ref()
            .is_none_or(|(g, kk, kd, _)| *g != generation || *kk != k || *kd != kind);
        if !stale {
            return true;
        }
        match self.replay_to(cfg, generation, k, SAMPLES_PER_FRAME) {
            Ok(false) => {
                // Not there yet: show how far, and come back next frame.
                if let Some(r) = &self.replay {
                    let target = r.target(k).max(1);
                    ui.add(
                        egui::ProgressBar::new(r.sim.samples_done() as f32 / target as f32)
                            .desired_width(300.0)
                            .text(format!("re-running to sample {k}…")),
                    );
                }
                ui.ctx().request_repaint();
                return false;
            }
            Ok(true) => {
                let step = match &self.replay {
                    Some(r) => step_of(cfg, &r.sim, kind),
                    None => Err(StepError::NoReplay),
                };
                self.teaching = Some((generation, k, kind, step));
            }
            Err(e) => self.teaching = Some((generation, k, kind, Err(e))),
        }
        true
    }
}

/// The choice of controller and the sample `k` shown (of `sample_time` s).
fn sample_choice_ui(
    ui: &mut Ui,
    kinds: &[ControllerKind],
    kind: &mut ControllerKind,
    k: usize,
    sample_time: f64,
) {
    ui.horizontal(|ui| {
        ui.label("controller");
        for c in kinds {
            ui.selectable_value(kind, *c, c.name());
        }
        ui.separator();
        ui.label(format!(
            "sample k = {k} (t = {:.1} s). Pause and use Step or the time slider to move.",
            k as f64 * sample_time
        ));
    });
}

/// The numbers of one step, for whichever controller it is (`law`: the MFAPC law used).
fn step_ui(ui: &mut Ui, step: &Step, law: ControlLaw) {
    ui.label(format!(
        "All in normalised units (ū = τ ⊘ τ_s, x̄ = ν ⊘ ν_s; see the PJM reset panel). t = {:.1} s.",
        step.t
    ));
    ui.label(format!(
        "x̄(k), the state the controller believes: {}",
        vec_text(&step.x)
    ));
    ui.label(format!(
        "x̄_d(k+1), from the shared guidance law: {}",
        vec_text(&step.x_d)
    ));
    if let Some(tr) = &step.trace {
        mfapc_step_ui(ui, tr, law);
    }
    if let Some(tr) = &step.mfac {
        mfac_step_ui(ui, tr);
    }
    if let Some(p) = &step.pi {
        pi_step_ui(ui, p, step);
    }
}

/// An MFAPC step: estimation and reset, AR prediction, Ξ̂₁, the law and the input.
fn mfapc_step_ui(ui: &mut Ui, tr: &MfapcTrace, law: ControlLaw) {
    ui.heading("1. PJM estimation (eqs 12, 16–17) and reset (§3.2)");
    ui.label(format!(
        "Δx̂(k) = {}    Δu(k−1) = {}",
        vec_text(&tr.dx),
        vec_text(&tr.du_prev)
    ));
    ui.label(format!(
        "f̂_d(k) = Δx̂(k) − Φ̂(k−1)Δu(k−1) = {} (eq 12)",
        vec_text(&tr.update.f_d)
    ));
    ui.columns(3, |c| {
        c[0].label("Φ̂(k−1)");
        mat_ui(&mut c[0], &tr.update.phi_before, 0);
        c[1].label("after eq 17");
        mat_ui(&mut c[1], &tr.update.phi_raw, 0);
        c[2].label("Φ̂(k) after reset (resets highlighted)");
        mat_ui(&mut c[2], &tr.phis[0], tr.update.reset);
    });
    // N and N_u, the prediction and control horizons.
    let (n, n_u) = tr.horizons;
    if n_u > 1 {
        ui.heading("2. AR prediction of future PJMs (eqs 18–20)");
        ui.columns(n_u - 1, |c| {
            for j in 1..n_u {
                c[j - 1].label(format!("Φ̂(k+{j})"));
                mat_ui(&mut c[j - 1], &tr.phis[j], tr.predicted_resets[j]);
            }
        });
    }
    ui.heading(format!(
        "3. Ξ̂₁ (eq 15): {n}×{n_u} blocks, N = {n}, N_u = {n_u}"
    ));
    ui.label(format!(
        "Row i holds Φ̂(k) … Φ̂(k+min(i, {n_u})−1); column block j appears in {} rows, so (Ξ̂₁ᵀΞ̂₁)_jl = (N − max(j,l)) Φ̂ᵀ(k+j)Φ̂(k+l).",
        (0..n_u).map(|j| (n - j).to_string()).collect::<Vec<_>>().join(", ")
    ));
    ui.heading(format!(
        "4. ΔU_N_u(k) by eq {}",
        match law {
            ControlLaw::Eq22 => "22 (Cholesky solve)",
            ControlLaw::Eq23 => "23",
        }
    ));
    for j in 0..n_u {
        ui.monospace(format!(
            "Δu(k+{j}) = [{:.5}, {:.5}, {:.5}]",
            tr.delta_u[3 * j],
            tr.delta_u[3 * j + 1],
            tr.delta_u[3 * j + 2]
        ));
    }
    ui.heading("5. Applied input (eq 24, saturated)");
    ui.label(format!("u(k) = u(k−1) + ρ gᵀΔU = {}", vec_text(&tr.u)));
}

/// An MFAC step: estimation and reset, the law.
fn mfac_step_ui(ui: &mut Ui, tr: &MfacTrace) {
    ui.heading("1. PJM estimation (eqs 12, 17) and reset (§3.2)");
    ui.label(format!(
        "Δx̂(k) = {}    Δu(k−1) = {}",
        vec_text(&tr.dx),
        vec_text(&tr.du_prev)
    ));
    ui.columns(2, |c| {
        c[0].label("Φ̂(k−1)");
        mat_ui(&mut c[0], &tr.update.phi_before, 0);
        c[1].label("Φ̂(k) (resets highlighted)");
        mat_ui(&mut c[1], &tr.phi, tr.update.reset);
    });
    ui.heading("2. MFAC law (eq 34)");
    ui.label(format!(
        "Δu = ρΦ̂ᵀ(k)[x̄_d(k+1) − x̄(k)] / (λ + ‖Φ̂‖²_F) = {} (before saturation)",
        vec_text(&tr.du)
    ));
    ui.label(format!("u(k) = {}", vec_text(&tr.u)));
}

impl AnalysisPanel {
    /// Moves the kept re-run of result `generation` (config `cfg`) at most `budget` samples
    /// towards sample `k`, starting it again if it is of another result or already past `k`.
    /// `Ok(true)` once sample `k` is processed, `Ok(false)` while on the way.
    fn replay_to(
        &mut self,
        cfg: &Config,
        generation: u64,
        k: usize,
        budget: usize,
    ) -> Result<bool, StepError> {
        let reusable = self
            .replay
            .as_ref()
            .is_some_and(|r| r.generation == generation && r.sim.samples_done() <= r.target(k));
        if !reusable {
            self.replay = None;
            self.replay = Some(Replay::new(cfg, generation)?);
        }
        Ok(self
            .replay
            .as_mut()
            .is_some_and(|r| r.advance_to(k, budget)))
    }
}

fn pi_step_ui(ui: &mut Ui, p: &PiStep, step: &Step) {
    ui.heading("1. SIMC tuning on the nominal model (see the README, classical references)");
    egui::Grid::new("pi_tuning").striped(true).show(ui, |ui| {
        for h in ["axis", "K", "T s", "θ s", "τ_c s", "K_c", "K_I"] {
            ui.strong(h);
        }
        ui.end_row();
        for (name, a) in ["surge", "sway", "yaw"].iter().zip(&p.tuning.axes) {
            ui.label(*name);
            for v in [a.gain, a.time_constant, a.dead_time, a.tau_c, a.kc, a.ki] {
                ui.monospace(format!("{v:.4}"));
            }
            ui.end_row();
        }
    });
    if let Some(c) = &p.correction {
        ui.heading("2. Smith predictor: x̄ + ν̄_m − ν̄_m(D samples earlier), as it stands for the next sample");
        ui.label(format!(
            "correction = {}    fed to the PI: {}",
            vec_text(c),
            vec_text(&(step.x + c))
        ));
    }
    ui.heading(if p.correction.is_some() {
        "3. PI law"
    } else {
        "2. PI law"
    });
    ui.label(format!(
        "τ = K_c e + K_I ∫e dt, e = ν_d − ν̂, with ∫e dt = {} (m, m, rad; held while the output is at a limit and the error pushes further)",
        vec_text(&p.integral)
    ));
}

/// The numbers of sample `k` for `kind`, from `sim` just after it processed that sample.
fn step_of(cfg: &Config, sim: &Simulation, kind: ControllerKind) -> Result<Step, StepError> {
    let lane = sim.lane(kind).ok_or(StepError::NotRunning)?;
    if let Some(d) = lane.diverged() {
        return Err(StepError::Diverged(kind, d.to_string()));
    }
    let s = lane.series();
    let i = s.len().checked_sub(1).ok_or(StepError::NoSample)?;
    let inv_nu = cfg.nu_scale().map(|v| 1.0 / v);
    let b = &s.believed[i];
    let x = Vec3::new(b[3], b[4], b[5]).component_mul(&inv_nu);
    let x_d = Vec3::from(s.nu_ref[i]).component_mul(&inv_nu);
    let trace = lane.mfapc_trace().copied();
    let mfac = lane.mfac_trace().copied();
    let any = lane.controller().as_any();
    let pi = match (any.downcast_ref::<Pi>(), any.downcast_ref::<SmithPi>()) {
        (Some(p), _) => Some(PiStep {
            tuning: *p.tuning(),
            integral: *p.integral(),
            correction: None,
        }),
        (None, Some(s)) => Some(PiStep {
            tuning: *s.pi().tuning(),
            integral: *s.pi().integral(),
            correction: Some(s.correction()),
        }),
        _ => None,
    };
    Ok(Step {
        t: s.t[i],
        trace,
        mfac,
        pi,
        x,
        x_d,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::trajectory::Preset;

    /// What the step view showed before it kept its re-run: a fresh one to sample `k`.
    fn replay_from_scratch(
        cfg: &Config,
        k: usize,
        kind: ControllerKind,
    ) -> Result<Step, StepError> {
        let mut sim =
            Simulation::with_recording(cfg, true).map_err(|e| StepError::Config(e.to_string()))?;
        for _ in 0..=k {
            if !sim.step() {
                break;
            }
        }
        step_of(cfg, &sim, kind)
    }

    #[test]
    fn the_kept_replay_gives_the_numbers_of_a_fresh_one_forward_and_back() {
        let mut cfg = Config::preset(Preset::Hexagon);
        cfg.simulation.duration = Some(30.0);
        let mut panel = AnalysisPanel::default();
        let last = cfg.steps();
        // Forward as in playback, a jump back, a new result, and past the end.
        for (generation, k) in [
            (1, 0),
            (1, 1),
            (1, 40),
            (1, 41),
            (1, 12),
            (1, 200),
            (2, 200),
            (2, last + 5),
        ] {
            // A small budget: several frames per jump.
            while !panel.replay_to(&cfg, generation, k, 16).unwrap() {}
            let sim = &panel.replay.as_ref().unwrap().sim;
            for kind in ControllerKind::ALL {
                assert_eq!(
                    step_of(&cfg, sim, kind),
                    replay_from_scratch(&cfg, k, kind),
                    "k = {k}, {kind}"
                );
            }
        }
    }

    #[test]
    fn each_frame_of_the_replay_does_bounded_work() {
        let cfg = Config::preset(Preset::Comb);
        let mut panel = AnalysisPanel::default();
        assert!(!panel.replay_to(&cfg, 1, 1000, 300).unwrap());
        assert_eq!(panel.replay.as_ref().unwrap().sim.samples_done(), 300);
        assert!(!panel.replay_to(&cfg, 1, 1000, 300).unwrap());
        assert_eq!(panel.replay.as_ref().unwrap().sim.samples_done(), 600);
    }
}
