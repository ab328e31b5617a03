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

/// atan2(y, x), bit for bit `libm::atan2`.
///
/// The usual case (both finite and non-zero, |y/x| within 2^±60) goes
/// straight to `atan(|y/x|)` and the quadrant, which is the path `libm::atan2`
/// takes for those inputs, without its ten special-case tests; every other
/// input is `libm::atan2` itself (tested against it below).
#[inline]
pub fn atan2(y: f64, x: f64) -> f64 {
    /// 2^60 and 2^−60: inside these, `libm::atan2` neither rounds to ±π/2
    /// nor to 0 / ±π, and the ratio is finite and non-zero (so neither
    /// input is 0, ∞ or NaN).
    const BIG: f64 = 1.152_921_504_606_847e18;
    const SMALL: f64 = 8.673_617_379_884_035e-19;
    /// π and the part of π a double misses: π − (z − PI_LO) rounds like libm.
    const PI: f64 = core::f64::consts::PI;
    const PI_LO: f64 = 1.224_646_799_147_353_2e-16;
    let q = libm::fabs(y / x);
    if q < BIG && q > SMALL {
        let z = libm::atan(q);
        match (x < 0.0, y < 0.0) {
            (false, false) => z,
            (false, true) => -z,
            (true, false) => PI - (z - PI_LO),
            (true, true) => (z - PI_LO) - PI,
        }
    } else {
        libm::atan2(y, x)
    }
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
    fn atan2_is_libm_bit_for_bit() {
        let special = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            5e-324,
            f64::MAX,
            f64::MIN,
            1.152_921_504_606_847e18,
            8.673_617_379_884_035e-19,
            3.0,
            -2.5,
            1e-300,
            1e300,
        ];
        let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        let mut xs = [0.0; 18 + 800];
        xs[..18].copy_from_slice(&special);
        for k in 0..400 {
            // Random bit patterns (every exponent) and ordinary magnitudes.
            xs[18 + 2 * k] = f64::from_bits(next());
            let m = (next() >> 11) as f64 / (1u64 << 53) as f64;
            let e = (next() % 160) as i32 - 80;
            let sign = if next() & 1 == 0 { 1.0 } else { -1.0 };
            xs[19 + 2 * k] = sign * m * libm::exp2(e as f64);
        }
        for &y in &xs {
            for &x in &xs {
                let (a, b) = (atan2(y, x), libm::atan2(y, x));
                assert!(
                    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
                    "atan2({y:e}, {x:e}) = {a:e}, libm {b:e}"
                );
            }
        }
        // Ratios right at the edges of the fast path, both signs, both ways.
        for k in 55..=70 {
            for &x in &[1.0, -1.0, 3.7, -0.3, 1e-200, -1e200] {
                for ulps in -3i64..=3 {
                    let t = f64::from_bits((libm::exp2(k as f64).to_bits() as i64 + ulps) as u64);
                    for (y, x) in [(x * t, x), (x / t, x), (-x * t, x), (-x / t, x)] {
                        let (a, b) = (atan2(y, x), libm::atan2(y, x));
                        assert_eq!(a.to_bits(), b.to_bits(), "atan2({y:e}, {x:e})");
                    }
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
