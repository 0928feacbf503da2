//! Where FMFAPC's gain comes from: the full method, each of its ablations, the paper's two
//! baselines and the two classical references, each alone on the same plant, guidance and
//! parameters, over the same seeded neighbourhood of a paper scenario
//! ([`Neighbourhood`]). `auvlab ablation` prints the result; the README has its table.
//! Script controllers ([`ScriptRows`], `auvlab ablation --scripts`) join as rows of their
//! own after the built-in variants, on the same scenarios, neighbourhood and parameters.

use serde::{Deserialize, Serialize};
use serde_json::{json, Map, Value};

use super::batch::{Interval, Neighbourhood};
use super::config::{Config, ControllerKind};
use super::control::script::ScriptSpec;
use super::control::{ControllersConfig, DisturbancePrediction, Enabled, LawDisturbance};
use super::error::ConfigError;
use super::metrics::Metrics;
use super::observer::{ObserverGains, ObserverModel};
use super::sim::Simulation;
use super::trajectory::Preset;

/// One variant: a controller and what is changed in its config.
#[derive(Clone, Copy, Debug)]
pub struct Variant {
    /// Short name (table row, JSON `name`).
    pub name: &'static str,
    /// One line: what is switched off or changed, with the config key.
    pub description: &'static str,
    /// The controller that runs (alone).
    pub kind: ControllerKind,
    /// The change to the scenario's config.
    pub apply: fn(&mut Config),
}

impl Variant {
    /// The config of this variant on `base`: only its controller runs, with its change.
    pub fn config(&self, base: &Config) -> Config {
        let mut c = base.clone();
        c.controllers.enabled = Enabled::only(&[self.kind]);
        (self.apply)(&mut c);
        c
    }
}

/// Every variant, the full method first.
pub const VARIANTS: [Variant; 19] = [
    Variant {
        name: "FMFAPC",
        description: "the full method (defaults)",
        kind: ControllerKind::Fmfapc,
        apply: |_| {},
    },
    Variant {
        name: "FMFAPC, no disturbance states",
        description: "observer.disturbance_states = false (eq 25's form)",
        kind: ControllerKind::Fmfapc,
        apply: |c| c.observer.disturbance_states = false,
    },
    Variant {
        name: "FMFAPC, one linear model",
        description: "observer.model = single (one rule at the premise box centre)",
        kind: ControllerKind::Fmfapc,
        apply: |c| c.observer.model = ObserverModel::Single,
    },
    Variant {
        name: "FMFAPC, LMI gains",
        description: "observer.gains = lmi (Theorem 2's LMI design at observer.decay_rate instead of pole placement)",
        kind: ControllerKind::Fmfapc,
        apply: |c| c.observer.gains = ObserverGains::Lmi,
    },
    Variant {
        name: "FMFAPC, assumed delay ½",
        description: "observer.assumed_delay_s = half the true delay",
        kind: ControllerKind::Fmfapc,
        apply: |c| c.observer.assumed_delay_s = Some(0.5 * c.delay.seconds),
    },
    Variant {
        name: "FMFAPC, no delay compensation",
        description: "observer.assumed_delay_s = 0 (the observer only filters)",
        kind: ControllerKind::Fmfapc,
        apply: |c| c.observer.assumed_delay_s = Some(0.0),
    },
    Variant {
        name: "FMFAPC, F_N off",
        description: "controllers.disturbance_prediction = off",
        kind: ControllerKind::Fmfapc,
        apply: |c| c.controllers.disturbance_prediction = DisturbancePrediction::Off,
    },
    Variant {
        name: "FMFAPC, AR prediction off",
        description: "controllers.ar_prediction = false (Φ̂ held over N_u)",
        kind: ControllerKind::Fmfapc,
        apply: |c| c.controllers.ar_prediction = false,
    },
    Variant {
        name: "FMFAPC, one disturbance model",
        description: "controllers.law_disturbance = estimator (F_N from the trend the estimator subtracts)",
        kind: ControllerKind::Fmfapc,
        apply: |c| c.controllers.law_disturbance = LawDisturbance::Estimator,
    },
    Variant {
        name: "FMFAPC, reset rules off",
        description: "controllers.reset.enabled = false",
        kind: ControllerKind::Fmfapc,
        apply: |c| c.controllers.reset.enabled = false,
    },
    Variant {
        name: "MFAPC",
        description: "no observer: MFAPC on the delayed measurement",
        kind: ControllerKind::Mfapc,
        apply: |_| {},
    },
    Variant {
        name: "MFAC",
        description: "eq 34 on the delayed measurement",
        kind: ControllerKind::Mfac,
        apply: |_| {},
    },
    Variant {
        name: "MFAPC, detuned for the delay",
        description: "controllers.detune_for_delay = true (each input's ρ by the gain-margin-2 rule)",
        kind: ControllerKind::Mfapc,
        apply: |c| c.controllers.detune_for_delay = true,
    },
    Variant {
        name: "MFAC, detuned for the delay",
        description: "controllers.detune_for_delay = true (each input's ρ by the gain-margin-2 rule)",
        kind: ControllerKind::Mfac,
        apply: |c| c.controllers.detune_for_delay = true,
    },
    Variant {
        name: "MFAPC, one disturbance model",
        description: "controllers.law_disturbance = estimator (F_N from the trend the estimator subtracts)",
        kind: ControllerKind::Mfapc,
        apply: |c| c.controllers.law_disturbance = LawDisturbance::Estimator,
    },
    Variant {
        name: "MFAPC, couplings learned",
        description: "controllers.reset.learn_couplings = true (no sign test for a Φ̂ element that starts at 0)",
        kind: ControllerKind::Mfapc,
        apply: |c| c.controllers.reset.learn_couplings = true,
    },
    Variant {
        name: "MFAC, couplings learned",
        description: "controllers.reset.learn_couplings = true (no sign test for a Φ̂ element that starts at 0)",
        kind: ControllerKind::Mfac,
        apply: |c| c.controllers.reset.learn_couplings = true,
    },
    Variant {
        name: "PI",
        description: "SIMC-tuned PI per velocity axis, anti-windup",
        kind: ControllerKind::Pi,
        apply: |_| {},
    },
    Variant {
        name: "Smith-PI",
        description: "the PI behind a Smith predictor on the observer's model",
        kind: ControllerKind::SmithPi,
        apply: |_| {},
    },
];

/// The scenarios of the study.
pub const SCENARIOS: [Preset; 2] = [Preset::Comb, Preset::Hexagon];

/// Script controllers that a study runs beside its built-in rows (`--scripts CONFIG` of
/// `auvlab ablation` and `auvlab reproduce`): the scripts of a config and the script slots
/// it switches on. Each keeps the scenario's plant, parameters and neighbourhood; only
/// `controllers.scripts` and the script controllers' switches come from that config.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ScriptRows {
    /// `controllers.scripts` of the config they come from (entry i is slot `script{i+1}`).
    pub scripts: Vec<ScriptSpec>,
    /// The script controllers that config switches on, in table order.
    pub kinds: Vec<ControllerKind>,
}

impl ScriptRows {
    /// The script controllers `cfg` switches on, with its scripts; `None` when it switches
    /// none on.
    pub fn of(cfg: &Config) -> Option<Self> {
        let kinds: Vec<ControllerKind> = cfg
            .controllers
            .enabled
            .kinds()
            .filter(|k| k.is_script())
            .collect();
        (!kinds.is_empty()).then(|| ScriptRows {
            scripts: cfg.controllers.scripts.clone(),
            kinds,
        })
    }

    /// No script controllers (a study without `--scripts`).
    pub fn is_empty(&self) -> bool {
        self.kinds.is_empty()
    }

    /// Adds these script controllers to `c`: its scripts replaced by these, their
    /// controllers switched on; its other controllers and every parameter stay.
    pub fn add_to(&self, c: &mut Config) {
        if self.is_empty() {
            return;
        }
        c.controllers.scripts = self.scripts.clone();
        for &k in &self.kinds {
            c.controllers.enabled.set(k, true);
        }
    }

    /// The name script controller `kind` goes by: its script's name, or "Script 1" etc.
    pub fn name(&self, kind: ControllerKind) -> String {
        let controllers = ControllersConfig {
            scripts: self.scripts.clone(),
            ..ControllersConfig::default()
        };
        controllers.name_of(kind).to_string()
    }

    /// The config of script controller `kind` alone on `base`, as a variant's
    /// ([`Variant::config`]).
    pub fn config(&self, kind: ControllerKind, base: &Config) -> Config {
        let mut c = base.clone();
        c.controllers.scripts = self.scripts.clone();
        c.controllers.enabled = Enabled::only(&[kind]);
        c
    }

    /// The study's row labels: every built-in variant's, then each script's (its name, and
    /// its slot and what it reads as the description).
    pub fn rows(&self) -> Vec<Row> {
        let built_in = VARIANTS.iter().map(|v| Row {
            name: v.name.to_string(),
            description: v.description.to_string(),
        });
        let scripts = self.kinds.iter().map(|&k| {
            let slot = k.script_slot().unwrap_or(0);
            let reads = if self.scripts.get(slot).is_some_and(|s| s.uses_observer) {
                "the fuzzy observer's estimate"
            } else {
                "the delayed measurement"
            };
            Row {
                name: self.name(k),
                description: format!("script controller controllers.scripts[{slot}], on {reads}"),
            }
        });
        built_in.chain(scripts).collect()
    }

    /// How many runs a study of `runs` per scenario makes with these rows.
    pub fn job_count(&self, runs: usize) -> usize {
        (VARIANTS.len() + self.kinds.len()) * SCENARIOS.len() * runs
    }

    /// Job `i` of [`Self::job_count`]: a built-in variant's run ([`run_one`]; no failure
    /// text) or a script controller's, with its lane's divergence text when it stopped (a
    /// script's own error names its sample and line).
    pub fn run_job(
        &self,
        i: usize,
        nb: &Neighbourhood,
    ) -> Result<(Option<Metrics>, Option<String>), ConfigError> {
        let (v, s, r) = job(i, nb.runs);
        let Some(&kind) = v
            .checked_sub(VARIANTS.len())
            .and_then(|j| self.kinds.get(j))
        else {
            return Ok((run_one(&VARIANTS[v], SCENARIOS[s], nb, r)?, None));
        };
        let cfg = self.config(kind, &nb.config(&Config::preset(SCENARIOS[s]), r));
        let result = Simulation::with_recording(&cfg, false)?.run();
        Ok(match result.lane(kind) {
            Some(l) => match &l.diverged {
                None => (Some(l.metrics), None),
                Some(d) => (None, Some(d.to_string())),
            },
            None => (None, None),
        })
    }
}

/// A row of the study's table: what ran.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Row {
    /// Its name (a variant's, or a script's).
    pub name: String,
    /// One line: what is changed, or which script.
    pub description: String,
}

/// The metrics reported, as JSON keys.
pub const KEYS: [&str; 4] = ["mad_x", "mad_y", "mad_yaw_deg", "control_effort"];

fn values(m: &Metrics) -> [f64; 4] {
    [m.x.mad, m.y.mad, m.yaw.mad, m.control_effort]
}

/// Run number `run` of the neighbourhood of `preset` for `variant`: its metrics, or `None`
/// if it diverged.
pub fn run_one(
    variant: &Variant,
    preset: Preset,
    nb: &Neighbourhood,
    run: usize,
) -> Result<Option<Metrics>, ConfigError> {
    let cfg = variant.config(&nb.config(&Config::preset(preset), run));
    let r = Simulation::with_recording(&cfg, false)?.run();
    Ok(r.lane(variant.kind)
        .filter(|l| l.diverged.is_none())
        .map(|l| l.metrics))
}

/// The study's job `i` of [`job_count`]`(runs)`: (variant, scenario, run).
pub fn job(i: usize, runs: usize) -> (usize, usize, usize) {
    let per_variant = SCENARIOS.len() * runs;
    (i / per_variant, (i % per_variant) / runs, i % runs)
}

/// How many runs a study of `runs` per scenario makes.
pub fn job_count(runs: usize) -> usize {
    VARIANTS.len() * SCENARIOS.len() * runs
}

/// One variant on one scenario: the interval of each of [`KEYS`] and how many runs diverged.
#[derive(Clone, Debug, PartialEq)]
pub struct Cell {
    /// One per key (`None` when no run finished).
    pub intervals: [Option<Interval>; 4],
    /// Runs that diverged.
    pub diverged: usize,
}

/// The study: per row (variant or script), per scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct Study {
    /// Runs per scenario.
    pub runs: usize,
    /// The rows, in job order.
    pub rows: Vec<Row>,
    /// `cells[row][scenario]`.
    pub cells: Vec<[Cell; 2]>,
}

/// Collects the results of every job (in job order, see [`job`]) of the built-in variants
/// into a [`Study`].
pub fn collect(results: &[Option<Metrics>], runs: usize) -> Study {
    collect_rows(results, runs, ScriptRows::default().rows())
}

/// Collects the results of every job of `rows` (in job order) into a [`Study`].
pub fn collect_rows(results: &[Option<Metrics>], runs: usize, rows: Vec<Row>) -> Study {
    let cells = (0..rows.len())
        .map(|v| {
            [0, 1].map(|s| {
                let start = (v * SCENARIOS.len() + s) * runs;
                let ok: Vec<[f64; 4]> = results[start..start + runs]
                    .iter()
                    .flatten()
                    .map(values)
                    .collect();
                Cell {
                    intervals: [0, 1, 2, 3]
                        .map(|k| Interval::of(&ok.iter().map(|v| v[k]).collect::<Vec<_>>())),
                    diverged: runs - ok.len(),
                }
            })
        })
        .collect();
    Study { runs, rows, cells }
}

fn scenario_key(p: Preset) -> &'static str {
    match p {
        Preset::Comb => "comb",
        Preset::Hexagon => "hexagon",
    }
}

/// `{"runs": n, "variants": [{"name", "description", "comb": {"mad_x": {"mean", "std",
/// "ci95", "n"}, …, "diverged": k}, "hexagon": {…}}, …]}`; a metric no run finished is `null`,
/// an undefined interval (one run) has `"ci95": null`.
pub fn to_json(st: &Study) -> Value {
    let variants: Vec<Value> = st
        .rows
        .iter()
        .zip(&st.cells)
        .map(|(v, cells)| {
            let mut obj = Map::new();
            obj.insert("name".into(), json!(v.name));
            obj.insert("description".into(), json!(v.description));
            for (p, cell) in SCENARIOS.iter().zip(cells) {
                let mut m = Map::new();
                for (key, iv) in KEYS.iter().zip(&cell.intervals) {
                    m.insert(
                        (*key).into(),
                        iv.map_or(
                            Value::Null,
                            |i| json!({"mean": i.mean, "std": i.std, "ci95": i.ci95, "n": i.n}),
                        ),
                    );
                }
                m.insert("diverged".into(), json!(cell.diverged));
                obj.insert(scenario_key(*p).into(), Value::Object(m));
            }
            Value::Object(obj)
        })
        .collect();
    json!({"runs": st.runs, "variants": variants})
}

fn cell_text(iv: &Option<Interval>, digits: usize) -> String {
    match iv {
        None => "–".into(),
        Some(i) if i.ci95.is_finite() => format!("{:.digits$} ± {:.digits$}", i.mean, i.ci95),
        Some(i) => format!("{:.digits$}", i.mean),
    }
}

/// The study as a Markdown table: mean ± 95 % CI per scenario and metric.
pub fn to_markdown(st: &Study) -> String {
    let mut s = format!(
        "Each variant alone, {} run{} per scenario (Table 2 and a seeded neighbourhood: λ and guidance gains ±{:.0} %, current direction ±{:.0}°, speed ±{:.0} %); mean ± 95 % CI. MAD in m and degrees, effort Σ‖Δτ̄‖ (normalised).\n\n",
        st.runs,
        if st.runs == 1 { "" } else { "s" },
        100.0 * Neighbourhood::GAIN_BAND,
        Neighbourhood::DIRECTION_BAND_DEG,
        100.0 * Neighbourhood::SPEED_BAND
    );
    s.push_str("| variant | comb MAD_x | comb MAD_y | comb MAD_yaw | comb effort | hexagon MAD_x | hexagon MAD_y | hexagon MAD_yaw | hexagon effort |\n");
    s.push_str("|---|---|---|---|---|---|---|---|---|\n");
    for (v, cells) in st.rows.iter().zip(&st.cells) {
        s.push_str("| ");
        // A script's name may hold a bar, which would end the cell.
        s.push_str(&v.name.replace('|', "\\|"));
        for cell in cells {
            for (k, iv) in cell.intervals.iter().enumerate() {
                let digits = if k == 2 { 1 } else { 2 };
                s.push_str(" | ");
                s.push_str(&cell_text(iv, digits));
            }
        }
        s.push_str(" |\n");
    }
    let diverged: Vec<String> = st
        .rows
        .iter()
        .zip(&st.cells)
        .flat_map(|(v, cells)| {
            SCENARIOS
                .iter()
                .zip(cells)
                .filter(|(_, c)| c.diverged > 0)
                .map(move |(p, c)| format!("{} on {}: {}", v.name, scenario_key(*p), c.diverged))
        })
        .collect();
    if !diverged.is_empty() {
        s.push_str("\nDiverged runs (left out of the means): ");
        s.push_str(&diverged.join("; "));
        s.push('\n');
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jobs_cover_every_variant_scenario_and_run_once() {
        let runs = 3;
        let mut seen = std::collections::BTreeSet::new();
        for i in 0..job_count(runs) {
            let (v, s, r) = job(i, runs);
            assert!(v < VARIANTS.len() && s < 2 && r < runs);
            assert!(seen.insert((v, s, r)));
        }
    }

    #[test]
    fn each_variant_runs_only_its_controller() {
        for v in &VARIANTS {
            let c = v.config(&Config::default());
            let on: Vec<_> = c.controllers.enabled.kinds().collect();
            assert_eq!(on, vec![v.kind], "{}", v.name);
            assert!(c.validate().is_ok(), "{}", v.name);
        }
    }
}
