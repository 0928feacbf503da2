//! The central views and what each shows.

/// The central views.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Tab {
    /// x–y paths and the trajectory editor.
    #[default]
    Paths,
    /// x, y, ψ against time.
    Outputs,
    /// u, v, r against the guidance references.
    Velocities,
    /// F_u, F_v, M_r.
    Inputs,
    /// Tracking errors.
    Errors,
    /// PJM traces and disturbance estimate.
    Pjm,
    /// FMFAPC's observer against the truth.
    Observer,
    /// Theorems 1 and 2 checked numerically.
    Stability,
    /// One controller step, number by number.
    Step,
    /// Two-parameter sensitivity sweep.
    Sweep,
    /// Monte Carlo study.
    MonteCarlo,
    /// The script controllers' editor (issue 29).
    Script,
}

impl Tab {
    /// The tab a lesson names (`paths`, `outputs`, …, see [`crate::lessons::TABS`]).
    pub fn from_key(key: &str) -> Option<Tab> {
        crate::lessons::TABS
            .iter()
            .position(|k| *k == key)
            .map(|i| Tab::ALL[i])
    }

    /// One line on what the tab shows, with its equations (its header and its hover text).
    pub fn what_you_see(self) -> &'static str {
        match self {
            Tab::Paths => "The x–y paths of every controller over the reference (§4.2); drag waypoints in Edit trajectory.",
            Tab::Outputs => "The outputs x, y, ψ against the reference (Figures 1b–d, 3b–d); ψ_d is the path heading.",
            Tab::Velocities => "The velocity state x = ν = [u, v, r] (eq 4) against the guidance's references x_d(k+1) the controllers track.",
            Tab::Inputs => "The inputs τ = [F_u, F_v, M_r] (eq 2) each controller commands, against the actuator limits (Figures 1e–g, 3e–g).",
            Tab::Errors => "The tracking errors x_d − x, y_d − y, ψ_d − ψ whose mean absolute values are eq 35's MAD (Figures 2b–d, 4b–d).",
            Tab::Pjm => "The pseudo-Jacobian estimate Φ̂(k) (eqs 16–17, reset §3.2) against the plant's true one-sample Jacobian, and f̂_d (eq 12).",
            Tab::Observer => "FMFAPC's fuzzy state observer (eqs 25–33): its estimate over the delay against the delayed measurement and the truth.",
            Tab::Stability => "Theorem 1 (eq A14) and Theorem 2 (eqs 28–33) checked for these parameters, and Assumption 3 on the true Jacobian.",
            Tab::Step => "One controller sample, number by number: eqs 12, 16–17, 18–20, 15, 23–24 (or 34 for MFAC; SIMC for the PI references).",
            Tab::Sweep => "A two-parameter sweep: one metric (eq 35) per controller and grid cell, as a heat map.",
            Tab::MonteCarlo => "Seeded runs with a random current and delay jitter: the spread of one metric per controller, with the 95 % CI of its mean.",
            Tab::Script => "Write a control law in Rhai and fly it beside the built-ins: same plant, delay, guidance and metrics (eq 35).",
        }
    }

    /// Every tab, in the order of the tab bar.
    pub const ALL: [Tab; 12] = [
        Tab::Paths,
        Tab::Outputs,
        Tab::Velocities,
        Tab::Inputs,
        Tab::Errors,
        Tab::Pjm,
        Tab::Observer,
        Tab::Stability,
        Tab::Step,
        Tab::Sweep,
        Tab::MonteCarlo,
        Tab::Script,
    ];

    pub(super) fn label(self) -> &'static str {
        match self {
            Tab::Paths => "Paths",
            Tab::Outputs => "Outputs x, y, ψ",
            Tab::Velocities => "Velocities u, v, r",
            Tab::Inputs => "Inputs τ",
            Tab::Errors => "Errors",
            Tab::Pjm => "PJM traces",
            Tab::Observer => "Observer",
            Tab::Stability => "Stability",
            Tab::Step => "Step by step",
            Tab::Sweep => "Sweep",
            Tab::MonteCarlo => "Monte Carlo",
            Tab::Script => "Script",
        }
    }
}
