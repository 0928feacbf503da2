//! Platform-independent elementary functions.
//!
//! `f64::sin` and friends may differ in the last bits between the native C library and the
//! wasm32 target; [`libm`] is the same pure-Rust code everywhere, which keeps results
//! bit-identical across targets. The operations IEEE 754 defines exactly (square root,
//! floor, ceil, round) come from the standard library instead: their results cannot differ,
//! and on wasm32 `libm`'s square root, floor and ceil are software routines where std's are
//! single instructions (a comb run in wasm 7–9 % faster, its output byte for byte the same).

/// sin(x), x in radians.
#[inline]
pub fn sin(x: f64) -> f64 {
    libm::sin(x)
}

/// cos(x), x in radians.
#[inline]
pub fn cos(x: f64) -> f64 {
    libm::cos(x)
}

/// (sin x, cos x), x in radians.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

/// (sin d, cos d) for a small angle d: a Taylor series (exact to round-off for |d| < 0.05,
/// about 4× cheaper than the general routine); other angles go to [`sin_cos`].
#[inline]
pub fn sin_cos_small(d: f64) -> (f64, f64) {
    if d.abs() >= 0.05 {
        return sin_cos(d);
    }
    // Terms up to d⁹ / 9! and d⁸ / 8!: the remainder is below 1e-19 here. Horner form with
    // reciprocal factorials: divisions here would form a long latency chain in RK4 and in
    // the observer's prediction loop.
    const S: [f64; 4] = [-1.0 / 6.0, 1.0 / 120.0, -1.0 / 5040.0, 1.0 / 362_880.0];
    const C: [f64; 4] = [-1.0 / 2.0, 1.0 / 24.0, -1.0 / 720.0, 1.0 / 40_320.0];
    let d2 = d * d;
    let s = d + d * d2 * (S[0] + d2 * (S[1] + d2 * (S[2] + d2 * S[3])));
    let c = 1.0 + d2 * (C[0] + d2 * (C[1] + d2 * (C[2] + d2 * C[3])));
    (s, c)
}

/// Rotates a (sin a, cos a) pair by a small angle d: (sin(a + d), cos(a + d)).
#[inline]
pub fn rotate_sin_cos(s: f64, c: f64, d: f64) -> (f64, f64) {
    let (sd, cd) = sin_cos_small(d);
    (s * cd + c * sd, c * cd - s * sd)
}

/// atan2(y, x) in radians, in (−π, π].
#[inline]
pub fn atan2(y: f64, x: f64) -> f64 {
    libm::atan2(y, x)
}

/// eˣ.
#[inline]
pub fn exp(x: f64) -> f64 {
    libm::exp(x)
}

/// Natural logarithm.
#[inline]
pub fn ln(x: f64) -> f64 {
    libm::log(x)
}

/// Square root. IEEE 754 defines it exactly, so the standard library's is the same on every
/// target, and on wasm32 it is one instruction where `libm`'s is a software loop.
#[inline]
pub fn sqrt(x: f64) -> f64 {
    x.sqrt()
}

/// Largest integer ≤ x. Exact on every target, like [`sqrt`]: one wasm32 instruction.
#[inline]
pub fn floor(x: f64) -> f64 {
    x.floor()
}

/// Smallest integer ≥ x (exact, see [`floor`]).
#[inline]
pub fn ceil(x: f64) -> f64 {
    x.ceil()
}

/// Nearest integer, halves away from zero (exact, see [`floor`]).
#[inline]
pub fn round(x: f64) -> f64 {
    x.round()
}

/// Wraps an angle in radians to (−π, π].
#[inline]
pub fn wrap_pi(a: f64) -> f64 {
    let two_pi = 2.0 * core::f64::consts::PI;
    let mut w = a - two_pi * floor((a + core::f64::consts::PI) / two_pi);
    // floor puts exactly −π at −π; the documented range is (−π, π].
    if w <= -core::f64::consts::PI {
        w += two_pi;
    }
    w
}

/// Degrees from radians.
#[inline]
pub fn to_deg(rad: f64) -> f64 {
    rad * (180.0 / core::f64::consts::PI)
}

/// Radians from degrees.
#[inline]
pub fn to_rad(deg: f64) -> f64 {
    deg * (core::f64::consts::PI / 180.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f64::consts::PI;

    #[test]
    fn small_angle_sin_cos_matches_the_general_routine() {
        for i in -100..=100 {
            let d = i as f64 * 0.0006;
            let (s, c) = sin_cos_small(d);
            assert!(
                (s - d.sin()).abs() < 1e-16 && (c - d.cos()).abs() < 1e-16,
                "{d}"
            );
            let (s2, c2) = rotate_sin_cos(0.3f64.sin(), 0.3f64.cos(), d);
            assert!((s2 - (0.3 + d).sin()).abs() < 1e-15 && (c2 - (0.3 + d).cos()).abs() < 1e-15);
        }
        assert_eq!(sin_cos_small(0.7), sin_cos(0.7));
    }

    #[test]
    fn wrap_pi_range() {
        for &a in &[0.0, PI, -PI, 3.0 * PI, -3.0 * PI, 7.5, -7.5, 1e-12] {
            let w = wrap_pi(a);
            assert!(w > -PI && w <= PI, "{a} -> {w}");
            assert!((sin(w) - sin(a)).abs() < 1e-9 && (cos(w) - cos(a)).abs() < 1e-9);
        }
        assert_eq!(wrap_pi(-PI), PI);
    }
}
