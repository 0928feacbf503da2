//! The entries of [`super::all`], in the order of the config file.
//!
//! Valid ranges are what the model and the numerics allow (a mass > 0, a pole inside the unit
//! circle, ζ ∈ (0, 2] for the estimator's step, eq 17) with generous finite caps that bound a
//! run's work; slider spans are what a student usefully explores and lie inside them (a test
//! checks it).

use super::rules::{n_at_least_nu, ALPHA, BETA1, BETA2, PHI_DIAGONAL, PHI_OFF_DIAGONAL};
use super::{Access, Bounds, Dependency, ParamSpec, Scale, Slider};
use crate::config::{Config, SCHEMA_VERSION};
use crate::control::{MAX_AR_ORDER, MAX_N, MAX_NU};
use crate::trajectory::{MAX_COORD_M, MAX_TIME_S};

/// A real field: `real!(c => c.controllers.lambda)`.
macro_rules! real {
    ($c:ident => $place:expr) => {
        Access::Real {
            get: |$c: &Config| Some($place),
            set: |$c: &mut Config, v: f64| $place = v,
        }
    };
}

/// A real inside an optional section: `optional!(c => c.current.variation, s => s.speed_std)`.
macro_rules! optional {
    ($c:ident => $section:expr, $s:ident => $inner:expr) => {
        Access::Real {
            get: |$c: &Config| $section.as_ref().map(|$s| $inner),
            set: |$c: &mut Config, v: f64| {
                if let Some($s) = $section.as_mut() {
                    $inner = v
                }
            },
        }
    };
}

fn entry(
    path: &'static str,
    label: &'static str,
    symbol: &'static str,
    unit: &'static str,
    valid: Bounds,
    access: Access,
) -> ParamSpec {
    ParamSpec {
        path,
        label,
        symbol,
        unit,
        valid,
        depends: None,
        slider: None,
        decimals: 3,
        equation: "",
        help: "",
        integer: matches!(access, Access::Integer { .. } | Access::Whole64 { .. }),
        optional: false,
        access,
    }
}

impl ParamSpec {
    fn slider(mut self, min: f64, max: f64) -> Self {
        self.slider = Some(Slider {
            min,
            max,
            scale: Scale::Linear,
        });
        self
    }

    fn log(mut self, min: f64, max: f64) -> Self {
        self.slider = Some(Slider {
            min,
            max,
            scale: Scale::Log,
        });
        self
    }

    fn eq(mut self, equation: &'static str) -> Self {
        self.equation = equation;
        self
    }

    fn help(mut self, help: &'static str) -> Self {
        self.help = help;
        self
    }

    fn decimals(mut self, d: usize) -> Self {
        self.decimals = d;
        self
    }

    fn optional(mut self) -> Self {
        self.optional = true;
        self
    }

    fn depends(mut self, d: Dependency) -> Self {
        self.depends = Some(d);
        self
    }
}

const ANY: Bounds = Bounds::open(f64::NEG_INFINITY, f64::INFINITY);

macro_rules! phi {
    ($i:literal, $j:literal, $symbol:literal) => {{
        let e = entry(
            concat!("controllers.phi_init[", $i, "][", $j, "]"),
            $symbol,
            $symbol,
            "",
            ANY,
            real!(c => c.controllers.phi_init[$i][$j]),
        )
        .eq("§3.2, eq 16")
        .decimals(4);
        if $i == $j {
            e.log(0.01, 3.0)
                .depends(PHI_DIAGONAL)
                .help("Initial PJM diagonal element in controller units, also the reset target; raising it makes the first moves smaller.")
        } else {
            e.depends(PHI_OFF_DIAGONAL)
                .help("Initial off-diagonal PJM element in controller units, also the reset target.")
        }
    }};
}

macro_rules! indexed {
    ($path:literal, $i:literal, $label:expr, $symbol:expr, $unit:expr, $valid:expr, $c:ident => $place:expr) => {
        entry(
            concat!($path, "[", $i, "]"),
            $label,
            $symbol,
            $unit,
            $valid,
            real!($c => $place[$i]),
        )
    };
}

macro_rules! coefficient {
    ($name:ident, $symbol:literal, $unit:literal, $what:literal) => {
        entry(
            concat!("plant.vehicle.", stringify!($name)),
            $symbol,
            $symbol,
            $unit,
            Bounds::closed(-1e7, 0.0),
            real!(c => c.plant.vehicle.$name),
        )
        .eq("eqs 2–3")
        .help($what)
    };
}

/// Every entry. Help texts say what raising a value does where that is not plain.
// structure: data table (one entry per number of a config)
pub(super) fn entries() -> Vec<ParamSpec> {
    let noise_unit = ["m", "m", "°", "m/s", "m/s", "°/s"];
    let mut t = vec![
        // ---- current
        entry("current.speed", "speed", "V_c", "m/s", Bounds::closed(0.0, 3.0), real!(c => c.current.speed))
            .slider(0.0, 1.0).eq("§4.2").help("Speed of the ocean current (paper: 0.2 m/s)."),
        entry("current.direction_deg", "direction", "β_c", "°", Bounds::closed(-360.0, 360.0), real!(c => c.current.direction_deg))
            .slider(-180.0, 180.0).decimals(1).eq("§4.2").help("Direction the current flows towards, from the x axis towards y (90° = along +y)."),
        entry("current.variation.speed_std", "σ speed", "σ_V", "m/s", Bounds::closed(0.0, 1.0), optional!(c => c.current.variation, s => s.speed_std))
            .optional().slider(0.0, 0.3).eq("ours").help("Stationary standard deviation of the current speed (Gauss–Markov)."),
        entry("current.variation.direction_std_deg", "σ direction", "σ_β", "°", Bounds::closed(0.0, 180.0), optional!(c => c.current.variation, s => s.direction_std_deg))
            .optional().slider(0.0, 90.0).decimals(1).eq("ours").help("Stationary standard deviation of the current direction (Gauss–Markov)."),
        entry("current.variation.time_constant_s", "T", "T_c", "s", Bounds::open_min(0.0, 1e5), optional!(c => c.current.variation, s => s.time_constant_s))
            .optional().log(1.0, 600.0).decimals(1).eq("ours").help("Correlation time of the current's variation; raising it makes the current change more slowly."),
        // ---- delay
        entry("delay.seconds", "d", "d", "s", Bounds::closed(0.0, 10.0), real!(c => c.delay.seconds))
            .slider(0.0, 5.0).decimals(2).eq("§2.3, Table 2")
            .help("Measurement delay: the controllers see η, ν from d seconds ago (Table 2: 1.2 s); non-multiples of T_s are interpolated."),
        entry("delay.jitter_seconds", "band ±", "Δd", "s", Bounds::closed(0.0, 5.0), real!(c => c.delay.jitter_seconds))
            .slider(0.0, 2.0).decimals(2).eq("ours").help("Uncertain delay: d varies uniformly within ± this band (seeded), redrawn every period."),
        entry("delay.jitter_period_s", "period", "T_d", "s", Bounds::open_min(0.0, 1e4), real!(c => c.delay.jitter_period_s))
            .slider(0.1, 20.0).eq("ours").help("How long each drawn delay holds."),
        entry("delay.input_seconds", "input", "d_in", "s", Bounds::closed(0.0, 5.0), real!(c => c.delay.input_seconds))
            .slider(0.0, 3.0).decimals(2).eq("ours").help("Actuation delay (rounded to whole samples)."),
        // ---- controllers (Table 2 and the MFAPC prediction)
        entry("controllers.lambda", "λ", "λ", "", Bounds::open_min(0.0, 1e6), real!(c => c.controllers.lambda))
            .log(0.01, 10.0).eq("eqs 21–23, 34").help("Weight on input changes; raising it makes the inputs smoother and the tracking slower (Table 2: 0.56)."),
        entry("controllers.mu", "μ", "μ", "", Bounds::open_min(0.0, 1e6), real!(c => c.controllers.mu))
            .log(0.01, 100.0).eq("eqs 16–17").help("Penalty of the PJM estimator; raising it makes Φ̂ follow the data more slowly (Table 2: 1)."),
        entry("controllers.zeta", "ζ", "ζ", "", Bounds::open_min(0.0, 2.0), real!(c => c.controllers.zeta))
            .slider(0.01, 2.0).eq("eq 17").help("Step of the PJM estimator; raising it moves Φ̂ further per sample (Table 2: 0.8)."),
        entry("controllers.rho", "ρ", "ρ", "", Bounds::open_min(0.0, 1.0), real!(c => c.controllers.rho))
            .slider(0.01, 1.0).eq("eqs 24, 34").help("Step factor of the control laws; raising it applies more of each computed move (Table 2: 1)."),
        entry("controllers.horizon_n", "N", "N", "samples", Bounds::closed(1.0, MAX_N as f64),
            Access::Integer { get: |c| c.controllers.horizon_n, set: |c, n| {
                c.controllers.horizon_n = n;
                c.controllers.horizon_nu = c.controllers.horizon_nu.min(n);
            } })
            .slider(1.0, MAX_N as f64).eq("eqs 13–15")
            .depends(Dependency { rule: "N ≥ N_u", bounds: n_at_least_nu, on_magnitude: false, kept_by_set: true })
            .help("Prediction horizon; raising it makes the law look further ahead and act more cautiously."),
        entry("controllers.horizon_nu", "N_u", "N_u", "samples", Bounds::closed(1.0, MAX_NU as f64),
            Access::Integer { get: |c| c.controllers.horizon_nu, set: |c, n| {
                c.controllers.horizon_nu = n;
                c.controllers.horizon_n = c.controllers.horizon_n.max(n);
            } })
            .slider(1.0, MAX_NU as f64).eq("eqs 15, 22").help("Control horizon: input moves optimised; above 1 the AR-predicted PJMs (eqs 18–20) are used."),
        entry("controllers.ar_order", "n_p", "n_p", "", Bounds::closed(1.0, MAX_AR_ORDER as f64),
            Access::Integer { get: |c| c.controllers.ar_order, set: |c, n| c.controllers.ar_order = n })
            .slider(1.0, MAX_AR_ORDER as f64).eq("eq 18, Remark 3").help("Order of the AR model that predicts future PJMs (Remark 3: 2–7)."),
        entry("controllers.delta", "δ", "δ", "", Bounds::open_min(0.0, 1.0), real!(c => c.controllers.delta))
            .slider(0.01, 1.0).eq("eqs 19–20").help("Penalty of the AR coefficient update; raising it makes the AR model adapt more slowly."),
        entry("controllers.reset.beta1", "β₁", "β₁", "", Bounds::open_min(0.0, 1e3), real!(c => c.controllers.reset.beta1))
            .log(0.001, 1.0).decimals(4).eq("§3.2").depends(BETA1)
        .help("Lower bound on |φ_ii|; below it the element is reset to φ_ii(1)."),
        entry("controllers.reset.beta2", "β₂", "β₂", "", Bounds::open_min(0.0, 1e3), real!(c => c.controllers.reset.beta2))
            .log(0.01, 5.0).eq("§3.2").depends(BETA2)
        .help("|φ_ij| ≥ β₂ (i ≠ j) resets the off-diagonal element."),
        entry("controllers.reset.alpha", "α", "α", "", Bounds::closed(1.0, 1e6), real!(c => c.controllers.reset.alpha))
            .log(1.0, 1000.0).eq("§3.2").depends(ALPHA)
        .help("|φ_ii| ≥ αβ₁ also resets; raising it lets the estimate grow further."),
        phi!(0, 0, "φ₁₁(1)"),
        phi!(0, 1, "φ₁₂(1)"),
        phi!(0, 2, "φ₁₃(1)"),
        phi!(1, 0, "φ₂₁(1)"),
        phi!(1, 1, "φ₂₂(1)"),
        phi!(1, 2, "φ₂₃(1)"),
        phi!(2, 0, "φ₃₁(1)"),
        phi!(2, 1, "φ₃₂(1)"),
        phi!(2, 2, "φ₃₃(1)"),
    ];
    for (i, symbol) in ["τ_s,1", "τ_s,2", "τ_s,3"].into_iter().enumerate() {
        let unit = ["N", "N", "N·m"][i];
        let (access, nu_access) = match i {
            0 => (
                optional!(c => c.controllers.normalisation.tau_scale, s => s[0]),
                optional!(c => c.controllers.normalisation.nu_scale, s => s[0]),
            ),
            1 => (
                optional!(c => c.controllers.normalisation.tau_scale, s => s[1]),
                optional!(c => c.controllers.normalisation.nu_scale, s => s[1]),
            ),
            _ => (
                optional!(c => c.controllers.normalisation.tau_scale, s => s[2]),
                optional!(c => c.controllers.normalisation.nu_scale, s => s[2]),
            ),
        };
        let tau_path = [
            "controllers.normalisation.tau_scale[0]",
            "controllers.normalisation.tau_scale[1]",
            "controllers.normalisation.tau_scale[2]",
        ][i];
        let nu_path = [
            "controllers.normalisation.nu_scale[0]",
            "controllers.normalisation.nu_scale[1]",
            "controllers.normalisation.nu_scale[2]",
        ][i];
        let nu_symbol = ["ν_s,1", "ν_s,2", "ν_s,3"][i];
        let nu_unit = ["m/s", "m/s", "rad/s"][i];
        t.push(
            entry(
                tau_path,
                symbol,
                symbol,
                unit,
                Bounds::open_min(0.0, 1e6),
                access,
            )
            .optional()
            .eq("ours")
            .help("Input scale of the controllers' normalised units (null = the actuator limit)."),
        );
        t.push(
            entry(
                nu_path,
                nu_symbol,
                nu_symbol,
                nu_unit,
                Bounds::open_min(0.0, 1e3),
                nu_access,
            )
            .optional()
            .eq("ours")
            .help("Output scale of the controllers' normalised units (null = T_s τ_s / (c M_ii))."),
        );
    }
    t.extend([
        entry("controllers.normalisation.nominal_pjm", "c", "c", "", Bounds::open_min(0.0, 10.0), real!(c => c.controllers.normalisation.nominal_pjm))
            .log(0.01, 2.0).eq("ours (README: Defaults)")
            .help("Nominal one-sample Jacobian in controller units: ν_s,i = T_s τ_max,i / (c M_ii); raising it makes the unit of output smaller. Default 0.1 = 1/N."),
        entry("controllers.pi.tau_c_factor", "τ_c/θ", "τ_c/θ", "", Bounds::open_min(0.0, 100.0), real!(c => c.controllers.pi.tau_c_factor))
            .log(0.25, 10.0).decimals(2).eq("SIMC (Skogestad 2003)")
            .help("The PI references' closed-loop time constant as a multiple of the dead time (1 = 'tight control'); raising it is slower and more robust."),
        // ---- guidance
        entry("guidance.position_gain", "K_p", "K_p", "1/s", Bounds::open_min(0.0, 10.0), real!(c => c.guidance.position_gain))
            .log(0.01, 1.0).eq("ours").help("Position gain of the guidance law: 1 m of error asks for K_p m/s more."),
        entry("guidance.heading_gain", "K_ψ", "K_ψ", "1/s", Bounds::open_min(0.0, 20.0), real!(c => c.guidance.heading_gain))
            .log(0.05, 5.0).eq("ours").help("Heading gain: yaw-rate reference per radian of heading error."),
        entry("guidance.max_speed", "U_max", "U_max", "m/s", Bounds::open_min(0.0, 5.0), real!(c => c.guidance.max_speed))
            .slider(0.1, 2.0).eq("ours").help("Largest commanded speed over ground."),
        entry("guidance.max_yaw_rate_deg_s", "r_max", "r_max", "°/s", Bounds::open_min(0.0, 180.0), real!(c => c.guidance.max_yaw_rate_deg_s))
            .slider(1.0, 30.0).decimals(1).eq("ours").help("Largest commanded yaw rate."),
        entry("guidance.max_sway_change", "Δv_max", "Δv_max", "m/s", Bounds::open_min(0.0, 5.0), real!(c => c.guidance.max_sway_change))
            .log(0.005, 0.5).eq("ours").help("With sway 'track': largest sway-speed change the reference asks for."),
        entry("guidance.surge_authority", "κ surge", "κ", "", Bounds::open_min(0.0, 1.0), real!(c => c.guidance.surge_authority))
            .slider(0.05, 1.0).eq("ours")
            .help("Share of the last command's thrust headroom the surge reference may ask for to speed up or brake (a rate limit that the thruster can follow)."),
        entry("guidance.drift_time_constant_s", "T_β", "T_β", "s", Bounds::closed(0.0, 1e4), real!(c => c.guidance.drift_time_constant_s))
            .slider(0.0, 60.0).decimals(1).eq("ours").help("Filter time of the drift angle the heading compensates (0 = off)."),
        // ---- observer
        entry("observer.model_mismatch", "observer mismatch", "δ_m", "", Bounds::open_min(-0.9, 5.0), real!(c => c.observer.model_mismatch))
            .slider(-0.5, 1.0).eq("§3.4, ours")
            .help("The observer's mass, I_z, added mass and damping are the truth × (1 + δ_m), thrust as commanded: an input gain 1/(1 + δ_m) off on every axis."),
        entry("observer.pole", "observer pole", "p_o", "", Bounds::open_max(0.0, 1.0), real!(c => c.observer.pole))
            .slider(0.0, 0.99).eq("§3.4, eq 33")
            .help("With observer.gains = pole_placement: pole of every rule's estimation-error dynamics per sample; raising it makes the observer slower and less sensitive to noise (0 = deadbeat)."),
        entry("observer.decay_rate", "observer decay rate", "a", "1/sample", Bounds::open(0.0, 1.0), real!(c => c.observer.decay_rate))
            .slider(0.2, 0.99).eq("§3.4, Theorem 2, eqs 31, 33")
            .help("With observer.gains = lmi: the common Lyapunov function V = eᵀPe of the estimation error falls at least by a² per sample for any rule weights; the LMI design picks the smallest gains that achieve it (smaller a = faster, more noise)."),
        entry("observer.assumed_delay_s", "assumed delay", "d̂", "s", Bounds::closed(0.0, 10.0), optional!(c => c.observer.assumed_delay_s, s => *s))
            .optional().slider(0.0, 5.0).decimals(2).eq("ours")
            .help("Ablation: the delay the observer compensates (null = the true delay)."),
    ]);
    for (i, (symbol, unit)) in [("u_max", "m/s"), ("|v|_max", "m/s"), ("|r|_max", "rad/s")]
        .into_iter()
        .enumerate()
    {
        let access = match i {
            0 => real!(c => c.observer.premise_max[0]),
            1 => real!(c => c.observer.premise_max[1]),
            _ => real!(c => c.observer.premise_max[2]),
        };
        let path = [
            "observer.premise_max[0]",
            "observer.premise_max[1]",
            "observer.premise_max[2]",
        ][i];
        t.push(entry(path, symbol, symbol, unit, Bounds::open_min(0.0, 10.0), access)
            .eq("§2.3, eq 7").help("Half-width of the fuzzy premise box on this axis (the rules' centres lie at ± this)."));
    }
    t.extend([
        entry("plant.vehicle.mass", "m", "m", "kg", Bounds::open_min(0.0, 1e6), real!(c => c.plant.vehicle.mass))
            .eq("eq 2").help("Vehicle mass (T-SEA I: 65 kg)."),
        entry("plant.vehicle.inertia_z", "I_z", "I_z", "kg·m²", Bounds::open_min(0.0, 1e7), real!(c => c.plant.vehicle.inertia_z))
            .eq("eq 2").help("Yaw moment of inertia."),
        coefficient!(x_udot, "X_u̇", "kg", "Surge added-mass derivative (≤ 0)."),
        coefficient!(y_vdot, "Y_v̇", "kg", "Sway added-mass derivative (≤ 0)."),
        coefficient!(n_rdot, "N_ṙ", "kg·m²", "Yaw added-inertia derivative (≤ 0)."),
        coefficient!(x_u, "X_u", "kg/s", "Linear surge damping (≤ 0)."),
        coefficient!(y_v, "Y_v", "kg/s", "Linear sway damping (≤ 0)."),
        coefficient!(n_r, "N_r", "kg·m²/s", "Linear yaw damping (≤ 0)."),
        coefficient!(x_uu, "X_u|u|", "kg/m", "Quadratic surge damping (≤ 0)."),
        coefficient!(y_vv, "Y_v|v|", "kg/m", "Quadratic sway damping (≤ 0)."),
        coefficient!(n_rr, "N_r|r|", "kg·m²", "Quadratic yaw damping (≤ 0)."),
        indexed!("plant.vehicle.tau_max", 0, "F_u,max", "F_u,max", "N", Bounds::open_min(0.0, 1e6), c => c.plant.vehicle.tau_max)
            .eq("§4.1").help("Surge thrust limit."),
        indexed!("plant.vehicle.tau_max", 1, "F_v,max", "F_v,max", "N", Bounds::open_min(0.0, 1e6), c => c.plant.vehicle.tau_max)
            .eq("§4.1").help("Sway thrust limit."),
        indexed!("plant.vehicle.tau_max", 2, "M_r,max", "M_r,max", "N·m", Bounds::open_min(0.0, 1e6), c => c.plant.vehicle.tau_max)
            .eq("§4.1").help("Yaw moment limit."),
        entry("plant.added_mass_scale", "added mass ×", "k_M", "", Bounds::closed(0.1, 5.0), real!(c => c.plant.added_mass_scale))
            .log(0.3, 3.0).eq("ours").help("Plant uncertainty: the true added-mass coefficients are the T-SEA I values × this."),
        entry("plant.damping_scale", "damping ×", "k_D", "", Bounds::closed(0.1, 5.0), real!(c => c.plant.damping_scale))
            .log(0.3, 3.0).eq("ours").help("Plant uncertainty: the true damping coefficients are the T-SEA I values × this."),
    ]);
    let noise_top = [2.0, 2.0, 10.0, 0.1, 0.1, 5.0];
    let noise = [
        indexed!("sensors.noise_std", 0, "σ x", "σ_x", "m", Bounds::closed(0.0, 1e3), c => c.sensors.noise_std),
        indexed!("sensors.noise_std", 1, "σ y", "σ_y", "m", Bounds::closed(0.0, 1e3), c => c.sensors.noise_std),
        indexed!("sensors.noise_std", 2, "σ ψ", "σ_ψ", "°", Bounds::closed(0.0, 1e3), c => c.sensors.noise_std),
        indexed!("sensors.noise_std", 3, "σ u", "σ_u", "m/s", Bounds::closed(0.0, 1e3), c => c.sensors.noise_std),
        indexed!("sensors.noise_std", 4, "σ v", "σ_v", "m/s", Bounds::closed(0.0, 1e3), c => c.sensors.noise_std),
        indexed!("sensors.noise_std", 5, "σ r", "σ_r", "°/s", Bounds::closed(0.0, 1e3), c => c.sensors.noise_std),
    ];
    for (i, e) in noise.into_iter().enumerate() {
        debug_assert_eq!(e.unit, noise_unit[i]);
        t.push(e.slider(0.0, noise_top[i]).eq("Remark 4").help("Standard deviation of white measurement noise (seeded, the same for every controller)."));
    }
    t.push(
        entry(
            "sensors.dropout_probability",
            "dropout",
            "p_drop",
            "",
            Bounds::open_max(0.0, 1.0),
            real!(c => c.sensors.dropout_probability),
        )
        .slider(0.0, 0.9)
        .eq("Remark 4")
        .help(
            "Probability that a sample is lost; the controller then sees the previous one again.",
        ),
    );
    let quanta = [
        indexed!("sensors.quantisation", 0, "quantum x, y", "q_x", "m", Bounds::closed(0.0, 1e3), c => c.sensors.quantisation),
        indexed!("sensors.quantisation", 1, "q_y", "q_y", "m", Bounds::closed(0.0, 1e3), c => c.sensors.quantisation),
        indexed!("sensors.quantisation", 2, "q_ψ", "q_ψ", "°", Bounds::closed(0.0, 1e3), c => c.sensors.quantisation),
        indexed!("sensors.quantisation", 3, "q_u", "q_u", "m/s", Bounds::closed(0.0, 1e3), c => c.sensors.quantisation),
        indexed!("sensors.quantisation", 4, "q_v", "q_v", "m/s", Bounds::closed(0.0, 1e3), c => c.sensors.quantisation),
        indexed!("sensors.quantisation", 5, "q_r", "q_r", "°/s", Bounds::closed(0.0, 1e3), c => c.sensors.quantisation),
    ];
    for (i, e) in quanta.into_iter().enumerate() {
        // The dashboard has one row for x and y together.
        let e = if i == 0 { e.slider(0.0, 2.0) } else { e };
        t.push(
            e.eq("Remark 4")
                .help("Quantisation step of the measurement (0 = none)."),
        );
    }
    t.extend([
        entry(
            "simulation.sample_time",
            "T_s",
            "T_s",
            "s",
            Bounds::closed(0.01, 1.0),
            real!(c => c.simulation.sample_time),
        )
        .slider(0.02, 0.5)
        .eq("§4.2")
        .help(
            "Controller sample time; the plant is integrated with RK4 substeps inside each sample.",
        ),
        entry(
            "simulation.duration",
            "duration",
            "T",
            "s",
            Bounds::open_min(0.0, MAX_TIME_S),
            optional!(c => c.simulation.duration, s => *s),
        )
        .optional()
        .eq("ours")
        .help("Run length (null = the time of the last waypoint)."),
        entry(
            "simulation.seed",
            "seed",
            "seed",
            "",
            Bounds::closed(0.0, u64::MAX as f64),
            Access::Whole64 { get: |c| c.simulation.seed, set: |c, s| c.simulation.seed = s },
        )
        .decimals(0)
        .eq("ours")
        .help("Seed of every random draw of a run (current variation, delay jitter, sensor faults); the same seed gives the same run. Exact up to 2⁵³ where it passes through a number field."),
        entry(
            "schema_version",
            "schema",
            "schema",
            "",
            Bounds::closed(SCHEMA_VERSION as f64, SCHEMA_VERSION as f64),
            Access::Integer { get: |c| c.schema_version as usize, set: |c, _| c.schema_version = SCHEMA_VERSION },
        )
        .decimals(0)
        .eq("ours")
        .help("The config format's version; this build reads and writes only its own."),
    ]);
    for (field, symbol, unit, bounds, help) in [
        (
            "t",
            "t_i",
            "s",
            Bounds::closed(0.0, MAX_TIME_S),
            "Time the reference reaches the waypoint; strictly increasing along the list.",
        ),
        (
            "x",
            "x_i",
            "m",
            Bounds::closed(-MAX_COORD_M, MAX_COORD_M),
            "Waypoint inertial x coordinate.",
        ),
        (
            "y",
            "y_i",
            "m",
            Bounds::closed(-MAX_COORD_M, MAX_COORD_M),
            "Waypoint inertial y coordinate.",
        ),
    ] {
        let path = match field {
            "t" => "trajectory.waypoints[].t",
            "x" => "trajectory.waypoints[].x",
            _ => "trajectory.waypoints[].y",
        };
        t.push(
            entry(path, symbol, symbol, unit, bounds, Access::Elements)
                .eq("§4.2")
                .help(help),
        );
    }
    t
}
