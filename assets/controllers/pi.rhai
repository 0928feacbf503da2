// A PI law per velocity axis, in normalised units (a template to start from):
//   e(k) = x_d(k+1) − x(k),   I(k) = I(k−1) + T_s e(k)   (only while not pushing a limit),
//   u(k) = K_p e(k) + K_i I(k),  clamped to ±u_limit.
// The gains below are round numbers for the default normalisation, not a tuning; the
// built-in PI (crates/auvlab-core/src/control/pi.rs) is tuned by the SIMC rule instead.

fn init(c) {
    #{
        kp: [2.0, 1.0, 2.0],     // proportional gain per axis (input per unit of x̄ error)
        ki: [1.0, 0.5, 1.0],     // integral gain per axis (per unit of x̄ error · s)
        integral: [0.0, 0.0, 0.0],
    }
}

let u = [0.0, 0.0, 0.0];
for i in 0..3 {
    let e = refs[0][i] - x[i];
    let candidate = state.kp[i] * e + state.ki[i] * (state.integral[i] + ts * e);
    // Conditional integration (anti-windup): hold the integral while the output is at its
    // limit and the error would push it further.
    let saturated = (candidate > u_limit[i] && e > 0.0) || (candidate < -u_limit[i] && e < 0.0);
    if !saturated {
        state.integral[i] += ts * e;
    }
    u[i] = clamp(state.kp[i] * e + state.ki[i] * state.integral[i], -u_limit[i], u_limit[i]);
}
u
