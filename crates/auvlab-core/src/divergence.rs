//! When a run counts as diverged: bounds on the true state, the distance from the reference
//! and the finiteness of the controller's numbers, checked after every plant step
//! ([`check_divergence`]). A diverged lane stops and reports a [`Divergence`]; the other
//! lanes go on.

pub use super::error::Divergence;
use super::math;
use super::plant::PlantState;
use super::trajectory::Reference;
use super::{Mat3, Vec3};

/// Largest speed over ground (m/s) before a run counts as diverged: 4× the top speed.
pub const MAX_SPEED: f64 = 5.0;
/// Largest yaw rate (rad/s) before a run counts as diverged.
pub const MAX_YAW_RATE: f64 = 3.0;
/// Largest distance from the reference (m) before a run counts as diverged.
pub const MAX_TRACKING_ERROR: f64 = 1000.0;

/// Checks the true state `s` at time `t` (s) against `reference` (the reference at `t`),
/// and the commanded input `tau` (N, N, N·m) and PJM estimate `phi` (normalised) for
/// finiteness; returns the first bound broken, or `None`.
#[inline]
pub fn check_divergence(
    s: &PlantState,
    tau: &Vec3,
    phi: &Mat3,
    t: f64,
    reference: &Reference,
) -> Option<Divergence> {
    // Every lane passes this every sample: first the bounds all at once, without branches
    // or the names of the quantities; only a run that breaks one looks for which.
    if within_bounds(s, tau, phi, reference) {
        None
    } else {
        first_broken_bound(s, tau, phi, t, reference)
    }
}

/// Whether [`first_broken_bound`] finds nothing: the same tests, joined with `&`. (A NaN
/// fails `≤`, as it fails the `is_finite` tests there.)
#[inline]
fn within_bounds(s: &PlantState, tau: &Vec3, phi: &Mat3, reference: &Reference) -> bool {
    let within = |value: f64, bound: f64| value.is_finite() & (value.abs() <= bound);
    let (dx, dy) = (
        s.eta.x - reference.position.x,
        s.eta.y - reference.position.y,
    );
    let dist = math::sqrt(dx * dx + dy * dy);
    let finite = tau
        .iter()
        .chain(phi.iter())
        .fold(true, |ok, v| ok & v.is_finite());
    within(s.eta.x, MAX_TRACKING_ERROR + reference.position.x.abs())
        & within(s.eta.y, MAX_TRACKING_ERROR + reference.position.y.abs())
        & within(s.nu.x, MAX_SPEED)
        & within(s.nu.y, MAX_SPEED)
        & within(s.nu.z, MAX_YAW_RATE)
        & within(s.eta.z, 1e6)
        // The full check breaks on `dist > bound` only, so a NaN distance passes here too.
        & ((dist <= MAX_TRACKING_ERROR) | dist.is_nan())
        & finite
}

/// [`check_divergence`]'s verdict, the first bound broken in a fixed order.
#[cold]
#[inline(never)]
fn first_broken_bound(
    s: &PlantState,
    tau: &Vec3,
    phi: &Mat3,
    t: f64,
    reference: &Reference,
) -> Option<Divergence> {
    let checks: [(&str, f64, f64); 6] = [
        (
            "x position",
            s.eta.x,
            MAX_TRACKING_ERROR + reference.position.x.abs(),
        ),
        (
            "y position",
            s.eta.y,
            MAX_TRACKING_ERROR + reference.position.y.abs(),
        ),
        ("surge speed u", s.nu.x, MAX_SPEED),
        ("sway speed v", s.nu.y, MAX_SPEED),
        ("yaw rate r", s.nu.z, MAX_YAW_RATE),
        ("heading ψ", s.eta.z, 1e6),
    ];
    for (name, value, bound) in checks {
        if !value.is_finite() || value.abs() > bound {
            return Some(Divergence {
                time: t,
                quantity: name.to_string(),
                value,
                bound: format!("|{name}| ≤ {bound}"),
            });
        }
    }
    let (dx, dy) = (
        s.eta.x - reference.position.x,
        s.eta.y - reference.position.y,
    );
    let dist = math::sqrt(dx * dx + dy * dy);
    if dist > MAX_TRACKING_ERROR {
        return Some(Divergence {
            time: t,
            quantity: "distance from the reference".to_string(),
            value: dist,
            bound: format!("≤ {MAX_TRACKING_ERROR} m"),
        });
    }
    let finite = tau.iter().all(|v| v.is_finite()) && phi.iter().all(|v| v.is_finite());
    if !finite {
        return Some(Divergence {
            time: t,
            quantity: "control input or PJM".to_string(),
            value: f64::NAN,
            bound: "finite".to_string(),
        });
    }
    None
}

/// A lane stopped by its controller at time `t` (s) for `reason` (a script controller's
/// error, [`crate::control::controller::Controller::failure`]): no bound was broken, so
/// `bound` is empty and `value` NaN, and the text is the reason.
pub fn script_error(t: f64, reason: &str) -> Divergence {
    Divergence {
        time: t,
        quantity: reason.to_string(),
        value: f64::NAN,
        bound: String::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(x: f64, u: f64) -> PlantState {
        PlantState {
            eta: Vec3::new(x, 0.0, 0.0),
            nu: Vec3::new(u, 0.0, 0.0),
        }
    }

    /// The fast test and the search for the broken bound agree on every state: values in
    /// range, at the bounds, past them and non-finite, in each quantity.
    #[test]
    fn the_quick_test_passes_exactly_the_states_the_full_check_passes() {
        let r = Reference {
            position: crate::Vec2::new(30.0, -20.0),
            ..Default::default()
        };
        let values = [
            0.0,
            2.9,
            3.0,
            3.1,
            5.0,
            5.1,
            1030.0,
            1031.0,
            f64::NAN,
            f64::INFINITY,
        ];
        let mut broken = 0;
        for slot in 0..15 {
            for &v in &values {
                for sign in [1.0, -1.0] {
                    let mut s = state(30.0, 1.0);
                    let (mut tau, mut phi) = (Vec3::zeros(), Mat3::identity());
                    match slot {
                        0..=2 => s.eta[slot] += sign * v,
                        3..=5 => s.nu[slot - 3] = sign * v,
                        6 => s.eta.y = -20.0 + sign * v,
                        7..=9 => tau[slot - 7] = sign * v,
                        _ => phi[slot - 10] = sign * v,
                    }
                    let full = first_broken_bound(&s, &tau, &phi, 1.0, &r);
                    assert_eq!(within_bounds(&s, &tau, &phi, &r), full.is_none(), "{s:?}");
                    broken += full.is_some() as usize;
                }
            }
        }
        assert!(broken > 50, "only {broken} states broke a bound");
    }

    #[test]
    fn a_state_within_every_bound_passes() {
        let r = Reference::default();
        let ok = check_divergence(
            &state(10.0, 1.0),
            &Vec3::zeros(),
            &Mat3::identity(),
            3.0,
            &r,
        );
        assert_eq!(ok, None);
    }

    #[test]
    fn the_first_broken_bound_is_reported_with_its_time() {
        let r = Reference::default();
        let fast = check_divergence(&state(0.0, 6.0), &Vec3::zeros(), &Mat3::zeros(), 2.5, &r);
        let d = fast.expect("surge over MAX_SPEED");
        assert_eq!(
            (d.time, d.quantity.as_str(), d.value),
            (2.5, "surge speed u", 6.0)
        );
        let far = check_divergence(&state(2e3, 0.0), &Vec3::zeros(), &Mat3::zeros(), 1.0, &r);
        assert_eq!(far.unwrap().quantity, "x position");
        let nan_phi = Mat3::from_element(f64::NAN);
        let bad = check_divergence(&state(0.0, 0.0), &Vec3::zeros(), &nan_phi, 1.0, &r);
        assert_eq!(bad.unwrap().quantity, "control input or PJM");
    }
}
