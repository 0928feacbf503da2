//! What a run leaves: per controller its metrics, why it stopped early and its time series
//! ([`LaneResult`]), and the whole run ([`RunResult`]). Its own module, below the runner
//! ([`crate::sim`]) and the stability checks ([`crate::stability`]) that both read it.

use serde::{Deserialize, Serialize};

use crate::config::{Config, ControllerKind};
use crate::divergence::Divergence;
use crate::metrics::Metrics;
use crate::series::Series;

/// Results of one controller.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LaneResult {
    /// Which controller.
    pub controller: ControllerKind,
    /// Metrics over the run (up to divergence).
    pub metrics: Metrics,
    /// Why it stopped early, or `null`.
    pub diverged: Option<Divergence>,
    /// Time series (empty when recording was off).
    pub series: Series,
}

/// Results of a whole run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunResult {
    /// The configuration that produced it.
    pub config: Config,
    /// One entry per enabled controller, in table order ([`ControllerKind::ALL`]).
    pub lanes: Vec<LaneResult>,
}

impl RunResult {
    /// The result of one controller, if it ran.
    pub fn lane(&self, kind: ControllerKind) -> Option<&LaneResult> {
        self.lanes.iter().find(|l| l.controller == kind)
    }

    /// The name controller `kind` is shown by: a script controller's own name, else the
    /// built-in's ("MFAC", …).
    pub fn name_of(&self, kind: ControllerKind) -> &str {
        self.config.controllers.name_of(kind)
    }
}
