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

// A v, summed left to right as the built-in's matrix product is.
fn mat_vec(a, v) {
    [
        a[0][0] * v[0] + a[0][1] * v[1] + a[0][2] * v[2],
        a[1][0] * v[0] + a[1][1] * v[1] + a[1][2] * v[2],
        a[2][0] * v[0] + a[2][1] * v[1] + a[2][2] * v[2],
    ]
}

// Aᵀ v.
fn mat_t_vec(a, v) {
    [
        a[0][0] * v[0] + a[1][0] * v[1] + a[2][0] * v[2],
        a[0][1] * v[0] + a[1][1] * v[1] + a[2][1] * v[2],
        a[0][2] * v[0] + a[1][2] * v[1] + a[2][2] * v[2],
    ]
}

// ‖A‖²_F, column by column.
fn frobenius_sq(a) {
    let n = 0.0;
    for j in 0..3 {
        n += a[0][j] * a[0][j] + a[1][j] * a[1][j] + a[2][j] * a[2][j];
    }
    n
}

// Eqs 12 and 17 and §3.2's reset on the state (called as `state.estimate(dx, p)`, so
// `this` is the state): updates phi, f_d, resets and the trend dx_prev.
fn estimate(dx, p) {
    let du = this.du_prev;
    let predicted = mat_vec(this.phi, du);
    let disturbance = if p.estimator_disturbance == "trend" { this.dx_prev } else { this.f_d };
    let innovation = [0.0, 0.0, 0.0];
    let f_d = [0.0, 0.0, 0.0];
    for i in 0..3 {
        f_d[i] = dx[i] - predicted[i];
        innovation[i] = dx[i] - predicted[i] - disturbance[i];
    }
    let gain = p.zeta / (p.mu + (du[0] * du[0] + du[1] * du[1] + du[2] * du[2]));
    let phi = this.phi;
    let phi1 = p.phi_init;
    let resets = 0;
    for i in 0..3 {
        for j in 0..3 {
            let v = phi[i][j] + innovation[i] * du[j] * gain;
            // The reset rule, with sign(0) = 0 as printed.
            let v1 = phi1[i][j];
            let a = abs(v);
            let sign_differs = (v > 0.0) != (v1 > 0.0) || (v < 0.0) != (v1 < 0.0);
            let sign_flipped = sign_differs && !(p.learn_couplings && v1 == 0.0);
            let out = if i == j { a <= p.beta1 || a >= p.alpha * p.beta1 } else { a >= p.beta2 };
            if !is_finite(a) || (p.reset_enabled && (out || sign_flipped)) {
                phi[i][j] = v1;
                resets += 1 << (3 * i + j);
            } else {
                phi[i][j] = v;
            }
        }
    }
    this.phi = phi;
    this.dx_prev = dx;
    this.f_d = f_d;
    this.resets = resets;
}

// One sample: Δx(k) (zero at the first sample), the estimate, then eq 34 with the clamp.
let dx = [0.0, 0.0, 0.0];
if k > 0 {
    for i in 0..3 { dx[i] = x[i] - state.x_prev[i]; }
}
state.x_prev = x;
state.estimate(dx, p);

// Eq 34 is yours to write: the error x_d(k+1) − x(k) with refs[0] and x, the step
// 1 / (λ + ‖Φ̂(k)‖²_F) (frobenius_sq), the change ρ Φ̂ᵀ(k) error · step (mat_t_vec, p.rho),
// then u(k) = u(k−1) + Δu(k) clamped to ±u_limit, and remember the applied change
// Δu(k) = u(k) − u(k−1) in state.du_prev for the estimator.
// TODO: replace this line with eq 34.
let u = [0.0, 0.0, 0.0];
for i in 0..3 { state.du_prev[i] = u[i] - state.u[i]; }
state.u = u;
u
