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

// The vector helpers (dot, mat_vec, mat_t_vec, frobenius_sq, vec_add, vec_sub, vec_mul,
// vec_scale) sum in the order of the built-in's matrix products, and run natively.

// Eqs 12 and 17 and §3.2's reset on the state (called as `state.estimate(dx, p)`, so
// `this` is the state): updates phi, f_d, resets and the trend dx_prev.
fn estimate(dx, p) {
    let du = this.du_prev;
    let predicted = mat_vec(this.phi, du);
    let disturbance = if p.estimator_disturbance == "trend" { this.dx_prev } else { this.f_d };
    let f_d = vec_sub(dx, predicted);                                   // eq 12
    let innovation = vec_sub(f_d, disturbance);
    let gain = p.zeta / (p.mu + dot(du, du));
    let phi = this.phi;
    let phi1 = p.phi_init;
    let beta1 = p.beta1;
    let upper = p.alpha * p.beta1;
    let beta2 = p.beta2;
    let resets = 0;
    for i in 0..3 {
        let row = phi[i];
        for j in 0..3 {
            let v = row[j] + innovation[i] * du[j] * gain;                // eq 17
            // The reset rule, with sign(0) = 0 as printed.
            let v1 = phi1[i][j];
            let a = abs(v);
            let sign_differs = (v > 0.0) != (v1 > 0.0) || (v < 0.0) != (v1 < 0.0);
            let sign_flipped = sign_differs && !(p.learn_couplings && v1 == 0.0);
            let out = if i == j { a <= beta1 || a >= upper } else { a >= beta2 };
            if !is_finite(a) || (p.reset_enabled && (out || sign_flipped)) {
                row[j] = v1;
                resets += 1 << (3 * i + j);
            } else {
                row[j] = v;
            }
        }
        phi[i] = row;
    }
    this.phi = phi;
    this.dx_prev = dx;
    this.f_d = f_d;
    this.resets = resets;
}

// One sample: Δx(k) (zero at the first sample), the estimate, then eq 34 with the clamp.
let dx = if k > 0 { vec_sub(x, state.x_prev) } else { [0.0, 0.0, 0.0] };
state.x_prev = x;
state.estimate(dx, p);

// Eq 34 is yours to write: the error x_d(k+1) − x(k) (refs[0], x), the step
// 1 / (λ + ‖Φ̂(k)‖²_F) (frobenius_sq, p.lambda), the change Δu(k) = ρ ∘ Φ̂ᵀ(k) error · step
// (mat_t_vec, vec_scale, vec_mul, p.rho), then u(k) = u(k−1) + Δu(k) clamped to ±u_limit
// (clamp), and the applied change u(k) − u(k−1) kept in state.du_prev for the estimator.
// TODO: replace the next line with eq 34.
let u = [0.0, 0.0, 0.0];
state.du_prev = vec_sub(u, state.u);
state.u = u;
u
