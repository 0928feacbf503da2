//! Model-free adaptive control, the paper's baseline (eq 34):
//!
//! ```text
//! u(k) = u(k−1) + ρ Φ̂ᵀ(k) [x_d(k+1) − x(k)] / (λ + ‖Φ̂(k)‖²)
//! ```
//!
//! Φ̂ comes from the same estimator (eq 17) and reset rules as MFAPC (§4.1: "the reset
//! algorithm for Φ̂(k) is kept consistent with the proposed control scheme"), so MFAC and
//! MFAPC differ only in the control law. Signals are normalised (see [`super`]); the input is
//! clamped to ±`u_limit` and the *applied* change enters the estimator, so there is no wind-up.

use super::controller::{BuildContext, Controller, ControllerSpec, PjmView};
use super::pjm::{PjmEstimator, PjmUpdate};
use super::ControllersConfig;
use crate::{Mat3, Vec3};

/// MFAC in the controller list.
pub const SPEC: ControllerSpec = ControllerSpec {
    name: "MFAC",
    key: "mfac",
    description: "MFAC (eq 34) on the delayed measurement",
    colour: [214, 39, 40],
    uses_observer: false,
    enabled_by_default: true,
    from_paper: true,
    build: |ctx: &BuildContext| {
        Box::new(Mfac::new(ctx.params, ctx.u_limit).with_step_factors(ctx.step_factors))
    },
};

/// Numbers of the last step, for the teaching view (normalised units; equation numbers in
/// the field docs), as [`super::mfapc::MfapcTrace`] is for MFAPC.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MfacTrace {
    /// Δx̄(k) = x̄(k) − x̄(k−1) (eq 12).
    pub dx: Vec3,
    /// Δū(k−1), the change applied at the previous sample (eq 17).
    pub du_prev: Vec3,
    /// Estimator update (eqs 12, 17, reset).
    pub update: PjmUpdate,
    /// Φ̂(k) after the reset rules: the PJM of the law.
    pub phi: Mat3,
    /// x̄_d(k+1) − x̄(k), the error the law acts on.
    pub error: Vec3,
    /// Step size 1 / (λ + ‖Φ̂(k)‖²_F) of eq 34, without ρ.
    pub gain: f64,
    /// Δū(k) = ρ ∘ gain · Φ̂ᵀ(k) [x̄_d(k+1) − x̄(k)] (eq 34; ρ per input), before saturation.
    pub du: Vec3,
    /// Applied input ū(k) = ū(k−1) + Δū(k), clamped to ±`u_limit`.
    pub u: Vec3,
}

/// MFAC state.
#[derive(Clone, Debug)]
pub struct Mfac {
    lambda: f64,
    rho: Vec3,
    u_limit: Vec3,
    estimator: PjmEstimator,
    u: Vec3,
    du_prev: Vec3,
    x_prev: Option<Vec3>,
    trace: MfacTrace,
}

impl Mfac {
    /// A controller with the shared parameters `p`; normalised inputs stay within ±`u_limit`.
    pub fn new(p: &ControllersConfig, u_limit: Vec3) -> Self {
        Self {
            lambda: p.lambda,
            rho: Vec3::repeat(p.rho),
            u_limit,
            estimator: PjmEstimator::new(
                p.mu,
                p.zeta,
                p.reset,
                p.estimator_disturbance,
                p.phi_init_matrix(),
            ),
            u: Vec3::zeros(),
            du_prev: Vec3::zeros(),
            x_prev: None,
            trace: MfacTrace::default(),
        }
    }

    /// The same controller with its own step factor on each input (`rho` = [ρ_u, ρ_v, ρ_r]),
    /// as the delay-detuned baseline uses (`controllers.detune_for_delay`, which the
    /// simulation applies through this; [`Mfac::new`] alone runs ρ on every input).
    pub fn with_step_factors(mut self, rho: Vec3) -> Self {
        self.rho = rho;
        self
    }

    /// The PJM estimator.
    pub fn estimator(&self) -> &PjmEstimator {
        &self.estimator
    }

    /// What the last estimator update did.
    pub fn last_update(&self) -> &PjmUpdate {
        &self.trace.update
    }

    /// Numbers of the last step.
    pub fn trace(&self) -> &MfacTrace {
        &self.trace
    }

    /// Δu(k−1) used by the next estimator update (the last applied change).
    pub fn last_du(&self) -> &Vec3 {
        &self.du_prev
    }

    /// One step: the normalised output `x` = x(k) and reference `x_d_next` = x_d(k+1) give
    /// the normalised input u(k).
    pub fn step(&mut self, x: &Vec3, x_d_next: &Vec3) -> Vec3 {
        let dx = self.x_prev.map_or(Vec3::zeros(), |p| x - p);
        self.x_prev = Some(*x);
        // The step's numbers are written straight into the trace (no copy of it per step).
        let tr = &mut self.trace;
        tr.dx = dx;
        tr.du_prev = self.du_prev;
        tr.update = self.estimator.update(&dx, &self.du_prev);
        let phi = self.estimator.phi();
        tr.phi = *phi;
        tr.error = x_d_next - x;
        tr.gain = 1.0 / (self.lambda + phi.norm_squared());
        tr.du = (phi.transpose() * tr.error * tr.gain).component_mul(&self.rho);
        let u_new = (self.u + tr.du).zip_map(&self.u_limit, |v, lim| v.clamp(-lim, lim));
        tr.u = u_new;
        self.du_prev = u_new - self.u;
        self.u = u_new;
        u_new
    }
}

impl Controller for Mfac {
    fn horizon(&self) -> usize {
        1
    }

    fn step(&mut self, x: &Vec3, refs: &[Vec3]) -> Vec3 {
        Mfac::step(self, x, &refs[0])
    }

    fn pjm(&self) -> Option<PjmView> {
        let phi = *self.estimator.phi();
        Some(PjmView {
            phi,
            phi_pred: phi,
            f_d: *self.estimator.f_d(),
            resets: self.trace.update.reset,
        })
    }

    fn pjm_phi(&self) -> Option<Mat3> {
        Some(*self.estimator.phi())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Mat3;

    #[test]
    fn tracks_a_constant_reference_on_a_static_linear_plant() {
        // y(k+1) = Φ u(k): the plant MFAC's compact-form data model describes exactly.
        let phi = Mat3::new(1.0, 0.1, 0.0, 0.0, 0.8, 0.1, 0.05, 0.0, 1.2);
        let mut c = Mfac::new(&ControllersConfig::default(), Vec3::repeat(10.0));
        let target = Vec3::new(0.5, -0.3, 0.2);
        let mut y = Vec3::zeros();
        for _ in 0..300 {
            let u = c.step(&y, &target);
            y = phi * u;
        }
        assert!((y - target).norm() < 1e-6, "{y}");
    }

    #[test]
    fn the_trace_holds_the_numbers_of_eq_34() {
        let p = ControllersConfig::default();
        let mut c = Mfac::new(&p, Vec3::repeat(0.5));
        let target = Vec3::new(0.4, -0.2, 0.1);
        let mut x = Vec3::zeros();
        for _ in 0..5 {
            let u_prev = c.trace().u;
            let u = c.step(&x, &target);
            let tr = *c.trace();
            assert_eq!(tr.phi, *c.estimator().phi());
            assert_eq!(tr.gain, 1.0 / (p.lambda + tr.phi.norm_squared()));
            assert_eq!(tr.du, tr.phi.transpose() * (target - x) * tr.gain * p.rho);
            assert_eq!(tr.u, u);
            assert_eq!(u, (u_prev + tr.du).map(|v| v.clamp(-0.5, 0.5)));
            assert_eq!(c.last_du(), &(u - u_prev));
            x += Vec3::new(0.05, 0.02, -0.01);
        }
    }

    #[test]
    fn input_is_clamped_without_wind_up() {
        let mut c = Mfac::new(&ControllersConfig::default(), Vec3::repeat(1.0));
        for _ in 0..50 {
            let u = c.step(&Vec3::zeros(), &Vec3::new(100.0, 0.0, 0.0));
            assert!(u.x <= 1.0);
        }
        // Reverse the demand: the input leaves the limit at once.
        let u = c.step(&Vec3::zeros(), &Vec3::new(-100.0, 0.0, 0.0));
        assert!(u.x < 1.0);
    }
}
