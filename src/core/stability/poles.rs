//! Where the gains come from: closed-loop poles of the laws on the nominal decoupled axes.

use nalgebra::SMatrix;
use serde::{Deserialize, Serialize};

use super::super::config::Config;
use super::{check, Check};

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

/// Where the gains come from: the closed loop of eq 34 (MFAC) and of eq 23 (MFAPC, FMFAPC
/// without delay) on each nominal decoupled axis x̄(k+1) = a x̄(k) + b ū(k) of the vehicle,
/// with the estimate at Φ̂(1), in the controllers' units. a = e^{−T_s d/M} with the nominal
/// damping d linearised at 0.5 m/s surge (sway and yaw at rest), b its zero-order-hold gain.
/// Returns [surge, sway, yaw] poles for (MFAC, eq 23).
pub fn nominal_axis_poles(cfg: &Config) -> [(AxisPole, AxisPole); 3] {
    let p = &cfg.controllers;
    let v = &cfg.plant.vehicle;
    let ts = cfg.simulation.sample_time;
    let m = v.mass_diag();
    let d = [-v.x_u - 2.0 * v.x_uu * 0.5, -v.y_v, -v.n_r];
    let tau_s = cfg.tau_scale();
    let nu_s = cfg.nu_scale();
    let phi1 = p.phi_init_matrix();
    let frob2 = phi1.norm_squared();
    let n = p.horizon_n.max(1);
    let nu = p.horizon_nu.clamp(1, n);
    let blocks: f64 = (1..=n).map(|i| i.min(nu) as f64).sum();
    let shift_sum = match p.disturbance_prediction {
        super::super::control::DisturbancePrediction::Accumulated => (n * (n + 1) / 2) as f64,
        super::super::control::DisturbancePrediction::Held => n as f64,
        super::super::control::DisturbancePrediction::Off => 0.0,
    };
    core::array::from_fn(|i| {
        let a = (-ts * d[i] / m[i]).exp();
        let b = (1.0 - a) / d[i] * tau_s[i] / nu_s[i];
        let phi = phi1[(i, i)];
        // MFAC: u(k) = u(k−1) − g x(k); state [x, u(k−1)].
        let g = p.rho * phi / (p.lambda + frob2);
        let mfac = SMatrix::<f64, 2, 2>::new(a - b * g, b, -g, 1.0);
        // Eq 23's first block: Δu = G (−N x − S f_d), f_d = Δx − φ̂ Δu(k−1);
        // state [x(k), x(k−1), u(k−1), Δu(k−1)].
        let gp = p.rho * phi / (p.lambda + blocks * frob2);
        let du = [
            -gp * (n as f64 + shift_sum),
            gp * shift_sum,
            0.0,
            gp * shift_sum * phi,
        ];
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
