// A script controller: this body runs once per sample k and its last expression is the
// normalised input [u_surge, u_sway, u_yaw] (each clamped to ±u_limit).
//
// What it sees (read-only; normalised units, x̄ = ν ⊘ ν_s, ū = τ ⊘ τ_s):
//   k, t, ts         sample index, time t = k·T_s (s), sample time T_s (s)
//   x                x̄(k) = [u, v, r]: the delayed measurement (with sensor faults), or the
//                    observer's estimate if the script's uses_observer is on
//   refs             refs[i-1] = x̄_d(k+i), i = 1..N: the guidance's references
//   u_prev           ū(k−1) as commanded (zeros at k = 0)
//   u_limit          the input limits τ_max ⊘ τ_s
//   nu_scale, tau_scale   ν_s (m/s, m/s, rad/s) and τ_s (N, N, N·m)
//   p                the shared parameters: p.lambda, p.mu, p.zeta, p.rho, p.phi_init, …
//   state            an object map kept from sample to sample (your memory)
//
// Set state.phi (a 3×3 array) in init to have your Φ̂ plotted in the PJM views.
// Math: sin cos tan asin acos atan exp ln log sqrt hypot pow abs floor round min max clamp.

// Optional: the initial state, called once before sample 0 (c has ts, u_limit, nu_scale,
// tau_scale, n and p).
fn init(c) {
    #{}
}

// Your law: here, no thrust at all.
[0.0, 0.0, 0.0]
