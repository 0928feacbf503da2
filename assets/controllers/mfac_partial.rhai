// Exercise: MFAC (eq 34) yourself. The PJM estimator of §3.2 (eqs 12, 17, reset) is done;
// the control law at the end is left for you (marked TODO). When it is right, this
// controller's metrics equal the built-in MFAC's.
//
//   f̂_d(k) = Δx(k) − Φ̂(k−1) Δu(k−1)                                        (eq 12)
//   Φ̂(k)   = Φ̂(k−1) + ζ [Δx(k) − Φ̂(k−1)Δu(k−1) − d(k−1)] Δuᵀ(k−1) / (μ + ‖Δu(k−1)‖²)  (eq 17)
//   reset: φ_ii back to φ_ii(1) if |φ_ii| ≤ β₁, |φ_ii| ≥ αβ₁ or its sign changed;
//          φ_ij back to φ_ij(1) if |φ_ij| ≥ β₂ or its sign changed (sign(0) = 0)   (§3.2)
//   u(k)   = u(k−1) + ρ Φ̂ᵀ(k) [x_d(k+1) − x(k)] / (λ + ‖Φ̂(k)‖²)                  (eq 34)
//
// d(k−1) is the trend Δx(k−1) (controllers.estimator_disturbance = "trend", the default)
// or eq 12's f̂_d(k−1) ("eq12"). Every parameter comes from `p`, so sweeps apply here too.

// The initial state: Φ̂(1), the last input and its change. `phi`, `f_d` and `resets` are
// also what the lab plots as this controller's PJM.
fn init(c) {
    #{
        phi: c.p.phi_init, f_d: [0.0, 0.0, 0.0], resets: 0,
        u: [0.0, 0.0, 0.0], du_prev: [0.0, 0.0, 0.0],
        x_prev: [0.0, 0.0, 0.0], dx_prev: [0.0, 0.0, 0.0],
    }
}

// The vector and matrix helpers (dot, mat_vec, mat_t_vec, frobenius_sq, vec_*, outer,
// mat_add, mat_scale, pjm_reset) run natively and sum in the order of the built-in's
// matrix products, so this script gives its numbers to the last bit.

// One sample. Δx(k) (zero at the first sample):
let dx = if k > 0 { vec_sub(x, state.x_prev) } else { [0.0, 0.0, 0.0] };
state.x_prev = x;

// The estimator (§3.2): eq 12's f̂_d(k), eq 17's update of Φ̂ with the innovation
// Δx(k) − Φ̂(k−1)Δu(k−1) − d(k−1), then the reset rule (pjm_reset: φ_ii back to φ_ii(1) if
// |φ_ii| ≤ β₁, |φ_ii| ≥ αβ₁ or its sign changed; φ_ij if |φ_ij| ≥ β₂ or its sign changed;
// a non-finite element always).
let du = state.du_prev;
let f_d = vec_sub(dx, mat_vec(state.phi, du));                              // eq 12
let d = if p.estimator_disturbance == "trend" { state.dx_prev } else { state.f_d };
let gain = p.zeta / (p.mu + dot(du, du));
let phi = mat_add(state.phi, mat_scale(outer(vec_sub(f_d, d), du), gain));  // eq 17
let reset = pjm_reset(phi, p.phi_init, p.beta1, p.beta2, p.alpha, p.reset_enabled,
                      p.learn_couplings);
state.phi = reset.phi;
state.resets = reset.resets;
state.f_d = f_d;
state.dx_prev = dx;

// The law, eq 34, clamped to the actuator limits:
// Eq 34 is yours to write: the error x_d(k+1) − x(k) (refs[0], x), the step
// 1 / (λ + ‖Φ̂(k)‖²_F) (frobenius_sq, p.lambda), the change Δu(k) = ρ ∘ Φ̂ᵀ(k) error · step
// (mat_t_vec, vec_scale, vec_mul, p.rho), then u(k) = u(k−1) + Δu(k) clamped to ±u_limit
// (clamp), and the applied change u(k) − u(k−1) kept in state.du_prev for the estimator.
// TODO: replace the next line with eq 34.
let u = [0.0, 0.0, 0.0];
state.du_prev = vec_sub(u, state.u);
state.u = u;
u
