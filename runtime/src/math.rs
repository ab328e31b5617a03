//! Scalar kernels shared by generated controllers and the interpreter.
//!
//! Both backends call exactly these functions, in the same order, so their
//! outputs agree bit for bit. They wrap the `libm` crate (pure Rust, the same
//! on every target) rather than the platform's libm.

/// sin(x).
#[inline]
pub fn sin(x: f64) -> f64 {
    libm::sin(x)
}

/// cos(x).
#[inline]
pub fn cos(x: f64) -> f64 {
    libm::cos(x)
}

/// tan(x).
#[inline]
pub fn tan(x: f64) -> f64 {
    libm::tan(x)
}

/// atan2(y, x).
#[inline]
pub fn atan2(y: f64, x: f64) -> f64 {
    libm::atan2(y, x)
}

/// asin(x).
#[inline]
pub fn asin(x: f64) -> f64 {
    libm::asin(x)
}

/// tanh(x).
#[inline]
pub fn tanh(x: f64) -> f64 {
    libm::tanh(x)
}

/// exp(x).
#[inline]
pub fn exp(x: f64) -> f64 {
    libm::exp(x)
}

/// Square root (IEEE-exact, so `libm` and hardware agree).
#[inline]
pub fn sqrt(x: f64) -> f64 {
    libm::sqrt(x)
}

/// |x|.
#[inline]
pub fn abs(x: f64) -> f64 {
    libm::fabs(x)
}

/// Clamp `x` into `[lo, hi]`; NaN maps to `lo` so a clamp never lets NaN out.
///
/// Two independent selects (a max, then a min), which compile to branch-free
/// code, instead of a chain of two branches. For `lo < hi` this is the
/// nested form `if x >= hi { hi } else if x >= lo { x } else { lo }` bit for
/// bit on every input, NaN, ±0 and ±∞ included (tested below): NaN fails
/// `x >= lo` and becomes `lo`, which is below `hi`; `x ≥ hi` passes the first
/// select unchanged and becomes `hi`.
#[inline]
pub fn clamp(x: f64, lo: f64, hi: f64) -> f64 {
    let y = if x >= lo { x } else { lo };
    if y >= hi {
        hi
    } else {
        y
    }
}

/// sign(x) ∈ {−1, 0, 1} (0 at 0 and NaN).
#[inline]
pub fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// Wrap an angle to (−π, π].
#[inline]
pub fn wrap_pi(x: f64) -> f64 {
    const TWO_PI: f64 = 2.0 * core::f64::consts::PI;
    // Already in range (the usual case): exactly x, and no floor.
    if x > -core::f64::consts::PI && x <= core::f64::consts::PI {
        return x;
    }
    let mut y = x - TWO_PI * libm::floor((x + core::f64::consts::PI) / TWO_PI);
    // floor puts y in [−π, π); move −π to +π.
    if y <= -core::f64::consts::PI {
        y += TWO_PI;
    }
    y
}

/// max(x, y); if one is NaN, the other (IEEE maxNum).
#[inline]
pub fn max(x: f64, y: f64) -> f64 {
    libm::fmax(x, y)
}

/// min(x, y); if one is NaN, the other (IEEE minNum).
#[inline]
pub fn min(x: f64, y: f64) -> f64 {
    libm::fmin(x, y)
}

/// (sin(x), cos(x)) with one shared argument reduction.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f64::consts::PI;

    #[test]
    fn clamp_never_returns_nan() {
        assert_eq!(clamp(f64::NAN, -1.0, 1.0), -1.0);
        assert_eq!(clamp(2.0, -1.0, 1.0), 1.0);
        assert_eq!(clamp(-2.0, -1.0, 1.0), -1.0);
        assert_eq!(clamp(0.5, -1.0, 1.0), 0.5);
    }

    #[test]
    fn clamp_is_the_nested_form_bit_for_bit() {
        fn nested(x: f64, lo: f64, hi: f64) -> f64 {
            if x >= hi {
                hi
            } else if x >= lo {
                x
            } else {
                lo
            }
        }
        let special = [
            f64::NAN,
            -f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.92,
            -0.92,
            270.0,
            1e-300,
            -1e-300,
            f64::MAX,
            f64::MIN,
            f64::MIN_POSITIVE,
            12.0,
            30.0,
        ];
        for &lo in &special {
            for &hi in &special {
                if lo.partial_cmp(&hi) != Some(core::cmp::Ordering::Less) {
                    continue;
                }
                for &x in &special {
                    let (a, b) = (clamp(x, lo, hi), nested(x, lo, hi));
                    assert_eq!(a.to_bits(), b.to_bits(), "clamp({x}, {lo}, {hi})");
                }
            }
        }
    }

    #[test]
    fn wrap_pi_range() {
        for k in -20..=20 {
            let x = k as f64 * 0.7;
            let y = wrap_pi(x);
            assert!(y > -PI && y <= PI, "{x} -> {y}");
            let n = (x - y) / (2.0 * PI);
            assert!((n - libm::round(n)).abs() < 1e-9);
        }
        assert_eq!(wrap_pi(PI), PI);
        assert_eq!(wrap_pi(-PI), PI);
    }
}
