//! Where the gains come from: closed-loop poles of the laws on the nominal decoupled axes.

use nalgebra::SMatrix;
use serde::{Deserialize, Serialize};

use super::{check, Check};
use crate::config::Config;
use crate::control::pjm::EstimatorDisturbance;
use crate::control::{DisturbancePrediction, LawDisturbance};
use crate::math;

/// The dominant closed-loop pole of one law on one nominal axis.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct AxisPole {
    /// |z| of the slowest pole (< 1: stable).
    pub modulus: f64,
    /// Its angle in rad per sample (0: real, no ringing).
    pub angle: f64,
    /// Its damping ratio ζ = −ln|z| / |ln z| (1 for a real pole, small = rings).
    pub damping: f64,
}

fn dominant(ev: &[nalgebra::Complex<f64>]) -> AxisPole {
    let z = ev
        .iter()
        .copied()
        .max_by(|a, b| a.norm().total_cmp(&b.norm()))
        // A square matrix has an eigenvalue; the default (0) is never taken.
        .unwrap_or_default();
    let modulus = z.norm();
    let angle = z.im.atan2(z.re).abs();
    let ln_r = modulus.max(1e-300).ln();
    let damping = if angle == 0.0 {
        1.0
    } else {
        -ln_r / (ln_r * ln_r + angle * angle).sqrt()
    };
    AxisPole {
        modulus,
        angle,
        damping,
    }
}

/// One nominal decoupled axis of the vehicle in the controllers' units,
/// x̄(k+1) = a x̄(k) + b ū(k): a = e^{−T_s d/M} with the nominal damping d linearised at
/// 0.5 m/s surge (sway and yaw at rest), b its zero-order-hold gain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct NominalAxis {
    /// Pole of the axis per sample.
    pub a: f64,
    /// Input gain per sample (normalised output per normalised input).
    pub b: f64,
}

/// The three nominal axes [surge, sway, yaw] of `cfg`'s design vehicle.
pub(super) fn nominal_axes(cfg: &Config) -> [NominalAxis; 3] {
    let v = &cfg.plant.vehicle;
    let ts = cfg.simulation.sample_time;
    let m = v.mass_diag();
    let d = [-v.x_u - 2.0 * v.x_uu * 0.5, -v.y_v, -v.n_r];
    let tau_s = cfg.tau_scale();
    let nu_s = cfg.nu_scale();
    core::array::from_fn(|i| {
        let a = math::exp(-ts * d[i] / m[i]);
        NominalAxis {
            a,
            b: (1.0 - a) / d[i] * tau_s[i] / nu_s[i],
        }
    })
}

/// A control law on one axis, for a zero reference, in incremental form:
/// Δū(k) = k_y y(k) + k_y1 y(k−1) + k_du Δū(k−1), ū(k) = ū(k−1) + Δū(k), where y is the
/// output the law sees (the axis's x̄, possibly delayed).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct AxisLaw {
    /// Gain on y(k).
    pub k_y: f64,
    /// Gain on y(k−1).
    pub k_y1: f64,
    /// Gain on Δū(k−1).
    pub k_du: f64,
}

/// Eq 34 on axis `i` with the estimate at Φ̂(1) and step factor `rho`:
/// Δū = −ρ φ̂_ii y / (λ + ‖Φ̂‖²_F).
pub(super) fn mfac_axis_law(cfg: &Config, i: usize, rho: f64) -> AxisLaw {
    let p = &cfg.controllers;
    let phi1 = p.phi_init_matrix();
    AxisLaw {
        k_y: -rho * phi1[(i, i)] / (p.lambda + phi1.norm_squared()),
        k_y1: 0.0,
        k_du: 0.0,
    }
}

/// Eq 23's first block on axis `i` with the estimate at Φ̂(1) (held over N_u) and step
/// factor `rho`: Δū = G (−N y(k) − S f̂_d), with F_N's disturbance estimate
/// (eq 12's f̂_d = Δy(k) − φ̂ Δū(k−1), or the trend Δy(k)), S the sum of F_N's row weights
/// (N(N+1)/2 accumulated, N held, 0 off) and G = ρ φ̂ / (λ + Σ_i min(i, N_u) ‖Φ̂‖²_F).
pub(super) fn mfapc_axis_law(cfg: &Config, i: usize, rho: f64) -> AxisLaw {
    let p = &cfg.controllers;
    let phi1 = p.phi_init_matrix();
    let n = p.horizon_n.max(1);
    let nu = p.horizon_nu.clamp(1, n);
    let blocks: f64 = (1..=n).map(|i| i.min(nu) as f64).sum();
    let shift_sum = match p.disturbance_prediction {
        DisturbancePrediction::Accumulated => (n * (n + 1) / 2) as f64,
        DisturbancePrediction::Held => n as f64,
        DisturbancePrediction::Off => 0.0,
    };
    let phi = phi1[(i, i)];
    let g = rho * phi / (p.lambda + blocks * phi1.norm_squared());
    let trend = p.law_disturbance == LawDisturbance::Estimator
        && p.estimator_disturbance == EstimatorDisturbance::Trend;
    AxisLaw {
        k_y: -g * (n as f64 + shift_sum),
        k_y1: g * shift_sum,
        k_du: if trend { 0.0 } else { g * shift_sum * phi },
    }
}

/// Where the gains come from: the closed loop of eq 34 (MFAC) and of eq 23 (MFAPC, FMFAPC
/// without delay) on each nominal decoupled axis (x̄(k+1) = a x̄(k) + b ū(k), the nominal
/// damping linearised at 0.5 m/s surge), with the estimate at Φ̂(1) and the configured ρ
/// (without `controllers.detune_for_delay`), in the controllers' units. Returns [surge, sway, yaw] poles for (MFAC, eq 23).
pub fn nominal_axis_poles(cfg: &Config) -> [(AxisPole, AxisPole); 3] {
    let axes = nominal_axes(cfg);
    let rho = cfg.controllers.rho;
    core::array::from_fn(|i| {
        let NominalAxis { a, b } = axes[i];
        // MFAC: u(k) = u(k−1) − g x(k); state [x, u(k−1)].
        let g = -mfac_axis_law(cfg, i, rho).k_y;
        let mfac = SMatrix::<f64, 2, 2>::new(a - b * g, b, -g, 1.0);
        // Eq 23: state [x(k), x(k−1), u(k−1), Δu(k−1)].
        let law = mfapc_axis_law(cfg, i, rho);
        let du = [law.k_y, law.k_y1, 0.0, law.k_du];
        let u = [du[0], du[1], 1.0 + du[2], du[3]];
        let mfapc = SMatrix::<f64, 4, 4>::from_row_slice(&[
            a + b * u[0],
            b * u[1],
            b * u[2],
            b * u[3],
            1.0,
            0.0,
            0.0,
            0.0,
            u[0],
            u[1],
            u[2],
            u[3],
            du[0],
            du[1],
            du[2],
            du[3],
        ]);
        (
            dominant(mfac.complex_eigenvalues().as_slice()),
            dominant(mfapc.complex_eigenvalues().as_slice()),
        )
    })
}

/// [`nominal_axis_poles`] as checks: a law passes when every axis is stable with ζ ≥ 0.4.
pub fn loop_damping(cfg: &Config) -> Vec<Check> {
    let poles = nominal_axis_poles(cfg);
    let describe = |pick: fn(&(AxisPole, AxisPole)) -> AxisPole| {
        let parts: Vec<String> = ["surge", "sway", "yaw"]
            .iter()
            .zip(&poles)
            .map(|(axis, pp)| {
                let z = pick(pp);
                if z.angle == 0.0 {
                    format!("{axis} |z| = {:.3} (real)", z.modulus)
                } else {
                    format!(
                        "{axis} |z| = {:.3}, ζ = {:.2}, period {:.1} s",
                        z.modulus,
                        z.damping,
                        std::f64::consts::TAU / z.angle * cfg.simulation.sample_time
                    )
                }
            })
            .collect();
        let ok = poles
            .iter()
            .all(|pp| pick(pp).modulus < 1.0 && pick(pp).damping >= 0.4);
        (ok, parts.join("; "))
    };
    let (ok_mfac, d_mfac) = describe(|p| p.0);
    let (ok_pc, d_pc) = describe(|p| p.1);
    let caveat = "One decoupled axis of the nominal vehicle at Φ̂ = Φ̂(1), no delay, no saturation: where the loop gains of λ, ρ, N, N_u and the normalisation put the poles. The real loop is coupled, nonlinear and adapts Φ̂.";
    vec![
        check(
            "Nominal loop of eq 34 (MFAC) rings little (ζ ≥ 0.4 on every axis)",
            ok_mfac,
            d_mfac,
            caveat,
        ),
        check(
            "Nominal loop of eq 23 (MFAPC, FMFAPC) rings little (ζ ≥ 0.4 on every axis)",
            ok_pc,
            d_pc,
            caveat,
        ),
    ]
}
