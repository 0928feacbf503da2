//! The recorded time series of one controller's run ([`Series`]) and what a lane hands it at
//! each sample ([`StepRecord`]).

use serde::{Deserialize, Serialize};

use super::control::controller::PjmView;
use super::control::mat_to_array;
use super::observer::AUV_RULES;
use super::plant::PlantState;
use super::trajectory::Reference;
use super::{Mat3, Vec3};

/// Time series of one controller's run, one entry per sample (struct of arrays).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Series {
    /// Time in s.
    pub t: Vec<f64>,
    /// True pose η = [x, y, ψ] (m, m, rad; ψ continuous).
    pub eta: Vec<[f64; 3]>,
    /// True velocity ν = [u, v, r] (m/s, m/s, rad/s).
    pub nu: Vec<[f64; 3]>,
    /// Reference [x_d, y_d, ψ_d] (m, m, rad; ψ_d = path heading, continuous).
    pub reference: Vec<[f64; 3]>,
    /// Velocity reference x_d(k+1) = ν_d from guidance (m/s, m/s, rad/s).
    pub nu_ref: Vec<[f64; 3]>,
    /// Commanded input τ = [F_u, F_v, M_r] (N, N, N·m).
    pub tau: Vec<[f64; 3]>,
    /// Estimated PJM Φ̂(k), row-major, normalised units. This and `phi_pred`, `f_d` and
    /// `resets` are empty for a controller without a PJM estimate (the PI references).
    pub phi: Vec<[f64; 9]>,
    /// Predicted PJM Φ̂(k+1) (MFAPC and FMFAPC; equal to Φ̂(k) for MFAC).
    pub phi_pred: Vec<[f64; 9]>,
    /// Disturbance estimate f̂_d(k) (eq 12), normalised units.
    pub f_d: Vec<[f64; 3]>,
    /// What the controller believed: [x̂, ŷ, ψ̂, û, v̂, r̂] (the delayed measurement, or the
    /// observer's estimate for FMFAPC).
    pub believed: Vec<[f64; 6]>,
    /// The measurement the controller received: [x, y, ψ, u, v, r] from d ago.
    pub measured: Vec<[f64; 6]>,
    /// Tracking error [x_d − x, y_d − y, wrap(ψ_d − ψ)] (m, m, rad).
    pub error: Vec<[f64; 3]>,
    /// Reset mask of Φ̂(k) (bit 3i + j: element (i, j) was reset).
    pub resets: Vec<u16>,
    /// Observer rule weights h_i (FMFAPC only; empty otherwise).
    pub weights: Vec<[f64; AUV_RULES]>,
    /// The plant's true one-sample Jacobian ∂x̄(k+1)/∂ū(k), row-major, normalised units
    /// (only with `recording.true_pjm`; empty otherwise).
    pub phi_true: Vec<[f64; 9]>,
}

/// What one lane records at one sample k (t = k T_s): one entry of every [`Series`] vector
/// it has.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepRecord {
    /// Time t in s.
    pub t: f64,
    /// The true state at t (inertial pose, body velocity).
    pub state: PlantState,
    /// The reference at t.
    pub reference: Reference,
    /// Velocity reference x_d(k+1) = ν_d from guidance (m/s, m/s, rad/s).
    pub nu_ref: Vec3,
    /// Commanded input τ(k) after the actuator clamp (N, N, N·m).
    pub tau: Vec3,
    /// The controller's PJM estimate after its step, if it has one.
    pub pjm: Option<PjmView>,
    /// What the controller believed: the delayed measurement, or the observer's estimate.
    pub believed: PlantState,
    /// The measurement the controller received (from d ago, with any sensor faults).
    pub measured: PlantState,
    /// Tracking error [x_d − x, y_d − y, wrap(ψ_d − ψ)] (m, m, rad).
    pub error: [f64; 3],
    /// The observer's rule weights h_i (eq 7), when the lane has an observer.
    pub weights: Option<[f64; AUV_RULES]>,
    /// The plant's true one-sample Jacobian (normalised units), when it is computed.
    pub phi_true: Option<Mat3>,
}

impl Series {
    /// Empties the series for a run of `n` samples, keeping (and where needed growing) the
    /// buffers it has: a re-run then writes into memory that is already mapped.
    pub(crate) fn prepare(
        &mut self,
        n: usize,
        with_weights: bool,
        with_pjm: bool,
        with_true_pjm: bool,
    ) {
        fn reuse<T>(v: &mut Vec<T>, n: usize) {
            v.clear();
            v.reserve_exact(n);
        }
        reuse(&mut self.t, n);
        reuse(&mut self.eta, n);
        reuse(&mut self.nu, n);
        reuse(&mut self.reference, n);
        reuse(&mut self.nu_ref, n);
        reuse(&mut self.tau, n);
        reuse(&mut self.phi, if with_pjm { n } else { 0 });
        reuse(&mut self.phi_pred, if with_pjm { n } else { 0 });
        reuse(&mut self.f_d, if with_pjm { n } else { 0 });
        reuse(&mut self.believed, n);
        reuse(&mut self.measured, n);
        reuse(&mut self.error, n);
        reuse(&mut self.resets, if with_pjm { n } else { 0 });
        reuse(&mut self.weights, if with_weights { n } else { 0 });
        reuse(&mut self.phi_true, if with_true_pjm { n } else { 0 });
    }

    /// Appends one sample. The optional parts go only to their vectors, which therefore stay
    /// empty for a lane that never has them (within the capacity reserved when the
    /// simulation was built, so no allocation). Inlined, so that a lane's record goes
    /// straight into the vectors instead of being assembled first.
    #[inline]
    pub fn push(&mut self, r: &StepRecord) {
        let st = &r.state;
        self.t.push(r.t);
        self.eta.push(st.eta.into());
        self.nu.push(st.nu.into());
        self.reference.push([
            r.reference.position.x,
            r.reference.position.y,
            r.reference.heading,
        ]);
        self.nu_ref.push(r.nu_ref.into());
        self.tau.push(r.tau.into());
        if let Some(v) = &r.pjm {
            self.phi.push(mat_to_array(&v.phi));
            self.phi_pred.push(mat_to_array(&v.phi_pred));
            self.f_d.push(v.f_d.into());
            self.resets.push(v.resets);
        }
        self.believed.push(six(&r.believed));
        self.measured.push(six(&r.measured));
        self.error.push(r.error);
        if let Some(w) = r.weights {
            self.weights.push(w);
        }
        if let Some(j) = &r.phi_true {
            self.phi_true.push(mat_to_array(j));
        }
    }

    /// Number of samples recorded.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
}

/// [x, y, ψ, u, v, r] of a state.
fn six(s: &PlantState) -> [f64; 6] {
    [s.eta.x, s.eta.y, s.eta.z, s.nu.x, s.nu.y, s.nu.z]
}
