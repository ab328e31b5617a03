//! Scalar kernels shared by generated controllers and the interpreter.
//!
//! Both backends call exactly these functions, in the same order, so their
//! outputs agree bit for bit. They wrap the `libm` crate (pure Rust, the same
//! on every target) rather than the platform's libm; `atan2` takes a shorter
//! road to the same bits, and `sin_cos` evaluates small angles inline (within
//! 1 ulp of libm; see there why).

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
/// Two nested comparisons, which compile to branches. A branch-free form
/// (a max, then a min) is the same bit for bit and has ~2 % fewer
/// instructions, but it puts the clamp's select on the data path: in the
/// lift step the angle-of-attack solve is a serial chain of clamps, and the
/// predicted branches made that step ~3 % faster (issue 13, measured side by
/// side with `cargo bench -p fsmc-codegen --bench step`). The test below
/// keeps the select form as the reference, on every input class.
#[inline]
pub fn clamp(x: f64, lo: f64, hi: f64) -> f64 {
    if x >= hi {
        hi
    } else if x >= lo {
        x
    } else {
        lo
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

/// (sin(x), cos(x)).
///
/// For |x| ≤ π/4 — the attitude and angle-of-attack arguments of ordinary
/// flight — two polynomials of degree 13 and 14 evaluated inline. Inline,
/// because a call clobbers every floating-point register: in the lift step
/// the six `sin_cos` calls cost about as many spills and reloads as their
/// own arithmetic. Against exact values (mpmath, 40 000 points, half of
/// them in |x| ≤ 0.3; issue 13) the result is correctly rounded at 94 % of
/// points and within 1.1 ulp at worst, as accurate as the Taylor series to
/// x¹⁷/x¹⁶ it replaced with two terms fewer; it is within 1 ulp of
/// `libm::sincos`
/// (tested below on 2²⁰ points). Beyond π/4 (and for NaN, ±∞) it is
/// `libm::sincos`, with its argument reduction.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    // sin x = x + x³ P(x²) and cos x = 1 + x² Q(x²), with P of degree 5 and
    // Q of degree 6 whose constant term is −1/2: Chebyshev fits on
    // x² ∈ [0, (π/4)²] to (sin x − x)/x³ and (cos x − 1 + x²/2)/x⁴, errors
    // below 2.1e-17 and 1.3e-18 (under 0.2 ulp of the result).
    const S3: f64 = -0.16666666666666666;
    const S5: f64 = 0.008333333333330948;
    const S7: f64 = -0.00019841269836758574;
    const S9: f64 = 2.755731610255244e-06;
    const S11: f64 = -2.5051131845003624e-08;
    const S13: f64 = 1.5918129294866608e-10;
    const C4: f64 = 0.041666666666666664;
    const C6: f64 = -0.0013888888888887398;
    const C8: f64 = 2.480158729876569e-05;
    const C10: f64 = -2.7557317271729793e-07;
    const C12: f64 = 2.08761462684032e-09;
    const C14: f64 = -1.1382632425521717e-11;
    // 0 < |x| <= pi/4 in one unsigned comparison of the magnitude's bits
    // (0 wraps to the top; NaN's bits are above every finite's).
    let mag = x.to_bits() & !(1u64 << 63);
    if mag.wrapping_sub(1) < core::f64::consts::FRAC_PI_4.to_bits() {
        // Pairs (a + z b) combined in powers of z²: the chain of dependent
        // multiply-adds is 3 or 4 deep instead of Horner's 5 or 6 (the lift
        // step's angle-of-attack solve calls this three times in series),
        // and the compiler evaluates the sin and cos pairs side by side.
        let z = x * x;
        let z2 = z * z;
        let p = (S3 + z * S5) + z2 * ((S7 + z * S9) + z2 * (S11 + z * S13));
        let q = (-0.5 + z * C4) + z2 * ((C6 + z * C8) + z2 * ((C10 + z * C12) + z2 * C14));
        // The leading term is added last, so the rounding is that of one add.
        (x + x * z * p, 1.0 + z * q)
    } else if x == 0.0 {
        // sin(±0) = ±0 (the polynomial's −0 + 0 would round to +0).
        (x, 1.0)
    } else {
        libm::sincos(x)
    }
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
    fn clamp_is_the_select_form_bit_for_bit() {
        fn nested(x: f64, lo: f64, hi: f64) -> f64 {
            let y = if x >= lo { x } else { lo };
            if y >= hi {
                hi
            } else {
                y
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

    /// Distance in units in the last place (same sign assumed).
    fn ulps(a: f64, b: f64) -> u64 {
        (a.to_bits() as i64)
            .wrapping_sub(b.to_bits() as i64)
            .unsigned_abs()
    }

    #[test]
    fn sin_cos_is_within_one_ulp_of_libm() {
        let n = 1 << 20;
        let (mut same, mut worst) = (0u32, 0u64);
        for k in 0..=n {
            let x = core::f64::consts::FRAC_PI_4 * (2.0 * k as f64 / n as f64 - 1.0);
            let (s, c) = sin_cos(x);
            let (ls, lc) = libm::sincos(x);
            let d = ulps(s, ls).max(ulps(c, lc));
            worst = worst.max(d);
            same += (d == 0) as u32;
            assert!(
                d <= 1,
                "sin_cos({x:e}) = ({s:e}, {c:e}), libm ({ls:e}, {lc:e})"
            );
        }
        // Most points agree bit for bit; the rest by one ulp.
        assert!(
            same as f64 > 0.8 * n as f64,
            "{same} of {n} identical, worst {worst} ulp"
        );
        // Tiny, signed zeros, the edge, and beyond (libm itself).
        for x in [
            0.0,
            -0.0,
            1e-300,
            -5e-324,
            1e-9,
            core::f64::consts::FRAC_PI_4,
            -core::f64::consts::FRAC_PI_4,
        ] {
            let ((s, c), (ls, lc)) = (sin_cos(x), libm::sincos(x));
            assert!(ulps(s, ls) <= 1 && ulps(c, lc) <= 1, "{x:e}");
            assert_eq!(s.is_sign_negative(), x.is_sign_negative(), "{x:e}");
        }
        for x in [0.79, -1.0, 3.0, 1e6, f64::INFINITY, f64::NAN] {
            let ((s, c), (ls, lc)) = (sin_cos(x), libm::sincos(x));
            assert!(
                s.to_bits() == ls.to_bits() || (s.is_nan() && ls.is_nan()),
                "{x:e}"
            );
            assert!(
                c.to_bits() == lc.to_bits() || (c.is_nan() && lc.is_nan()),
                "{x:e}"
            );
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
