//! The rules of ranges that depend on other values: Φ̂(1) must start inside the reset band
//! of eq 16 (§3.2), and N ≥ N_u.

use super::{Bounds, Dependency};
use crate::config::Config;
use crate::control::MAX_N;

/// The diagonal of Φ̂(1) must lie strictly inside the reset band, else eq 16's reset fires on
/// the first sample (§3.2).
pub(super) fn phi_diagonal(c: &Config) -> Bounds {
    let r = &c.controllers.reset;
    Bounds::open(r.beta1, r.alpha * r.beta1)
}

pub(super) fn phi_off_diagonal(c: &Config) -> Bounds {
    let b2 = c.controllers.reset.beta2;
    Bounds::open(-b2, b2)
}

pub(super) fn phi_diagonal_magnitudes(c: &Config) -> (f64, f64) {
    let p = &c.controllers.phi_init;
    let d = [p[0][0].abs(), p[1][1].abs(), p[2][2].abs()];
    (d[0].min(d[1]).min(d[2]), d[0].max(d[1]).max(d[2]))
}

/// β₁ must stay below every |φ_ii(1)| and αβ₁ above: the reset band keeps Φ̂(1) inside.
pub(super) fn beta1_around_phi(c: &Config) -> Bounds {
    let (lo, hi) = phi_diagonal_magnitudes(c);
    Bounds::open(hi / c.controllers.reset.alpha, lo)
}

pub(super) fn alpha_around_phi(c: &Config) -> Bounds {
    let (_, hi) = phi_diagonal_magnitudes(c);
    Bounds::open(hi / c.controllers.reset.beta1, f64::INFINITY)
}

pub(super) fn beta2_above_phi(c: &Config) -> Bounds {
    let p = &c.controllers.phi_init;
    let mut most = 0.0f64;
    for (i, row) in p.iter().enumerate() {
        for (j, v) in row.iter().enumerate() {
            if i != j {
                most = most.max(v.abs());
            }
        }
    }
    Bounds::open(most, f64::INFINITY)
}

pub(super) const BETA1: Dependency = Dependency {
    rule: "max |φ_ii(1)| / α < β₁ < min |φ_ii(1)|, so that Φ̂(1) is not reset at once",
    bounds: beta1_around_phi,
    on_magnitude: false,
    kept_by_set: false,
};

pub(super) const ALPHA: Dependency = Dependency {
    rule: "αβ₁ > max |φ_ii(1)|, so that Φ̂(1) is not reset at once",
    bounds: alpha_around_phi,
    on_magnitude: false,
    kept_by_set: false,
};

pub(super) const BETA2: Dependency = Dependency {
    rule: "β₂ > max |φ_ij(1)| (i ≠ j), so that Φ̂(1) is not reset at once",
    bounds: beta2_above_phi,
    on_magnitude: false,
    kept_by_set: false,
};

pub(super) const PHI_DIAGONAL: Dependency = Dependency {
    rule: "β₁ < |φ_ii(1)| < αβ₁, else it is reset at once",
    bounds: phi_diagonal,
    on_magnitude: true,
    kept_by_set: false,
};

pub(super) const PHI_OFF_DIAGONAL: Dependency = Dependency {
    rule: "|φ_ij(1)| < β₂, else it is reset at once",
    bounds: phi_off_diagonal,
    on_magnitude: false,
    kept_by_set: false,
};

/// N ≥ N_u (eq 22 needs the control horizon inside the prediction horizon).
pub(super) fn n_at_least_nu(c: &Config) -> Bounds {
    Bounds::closed(c.controllers.horizon_nu as f64, MAX_N as f64)
}
