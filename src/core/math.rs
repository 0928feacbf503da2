//! Platform-independent elementary functions.
//!
//! `f64::sin` and friends may differ in the last bits between the native C library and the
//! wasm32 target; [`libm`] is the same pure-Rust code everywhere, which keeps results
//! bit-identical across targets.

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

/// Square root (IEEE-exact on every target; here for symmetry).
#[inline]
pub fn sqrt(x: f64) -> f64 {
    libm::sqrt(x)
}

/// Wraps an angle in radians to (−π, π].
#[inline]
pub fn wrap_pi(a: f64) -> f64 {
    let two_pi = 2.0 * core::f64::consts::PI;
    let mut w = a - two_pi * libm::floor((a + core::f64::consts::PI) / two_pi);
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
    fn wrap_pi_range() {
        for &a in &[0.0, PI, -PI, 3.0 * PI, -3.0 * PI, 7.5, -7.5, 1e-12] {
            let w = wrap_pi(a);
            assert!(w > -PI && w <= PI, "{a} -> {w}");
            assert!((sin(w) - sin(a)).abs() < 1e-9 && (cos(w) - cos(a)).abs() < 1e-9);
        }
        assert_eq!(wrap_pi(-PI), PI);
    }
}
