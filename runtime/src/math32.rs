//! The scalar kernels of [`crate::math`] in single precision, the project's
//! own: pure `f32`, no `f64` anywhere, no `libm` f32 function that computes
//! in double (`libm::sinf` and friends do). Generated f32 code, the f32
//! interpreter and the IR evaluator call exactly these, so they agree bit for
//! bit; the C backend ships a transliteration of them (`docs/precision.md`).
//!
//! Every kernel is a fixed sequence of IEEE-754 binary32 operations (`+ − × ÷`,
//! comparisons, `sqrt`, conversions between `f32` and `i32`, and bit
//! manipulation of the exponent), written in the order it must be evaluated:
//! no fused multiply-add (Rust never contracts `a * b + c`), no extended
//! precision. The polynomials are Cephes' single-precision minimax fits
//! (S. L. Moshier, *Cephes Math Library*), evaluated by Horner's rule as
//! written. Square root is `libm::sqrtf`: IEEE-exact (correctly rounded), an
//! instruction on x86 and a pure integer routine elsewhere, never double.
//!
//! Accuracy is stated against the correctly rounded result (the f64 `libm`
//! function, rounded to f32), measured by the tests below over the range
//! named; `docs/precision.md` collects the figures.

use core::f32::consts::{FRAC_PI_2, FRAC_PI_4, PI};

/// π/2 − f32(π/2), π/4 − f32(π/4), π − f32(π): the parts the rounded
/// constants miss, added back where a result is a constant plus a small term.
const FRAC_PI_2_LO: f32 = -4.371_139e-8;
const FRAC_PI_4_LO: f32 = -2.185_569_4e-8;
const PI_LO: f32 = -8.742_278e-8;

/// |x| (the sign bit cleared).
#[inline]
pub fn abs(x: f32) -> f32 {
    f32::from_bits(x.to_bits() & 0x7fff_ffff)
}

/// Square root, correctly rounded (`libm::sqrtf`: see the module doc).
#[inline]
pub fn sqrt(x: f32) -> f32 {
    libm::sqrtf(x)
}

/// Clamp `x` into `[lo, hi]`; NaN maps to `lo` (as [`crate::math::clamp`]).
#[inline]
pub fn clamp(x: f32, lo: f32, hi: f32) -> f32 {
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
pub fn sign(x: f32) -> f32 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// max(x, y); if one is NaN, the other (IEEE maxNum; `max(−0, +0)` is −0,
/// the first argument, as `libm::fmaxf`).
#[inline]
pub fn max(x: f32, y: f32) -> f32 {
    if x.is_nan() || x < y {
        y
    } else {
        x
    }
}

/// min(x, y); if one is NaN, the other (IEEE minNum; `min(+0, −0)` is +0,
/// the first argument, as `libm::fminf`).
#[inline]
pub fn min(x: f32, y: f32) -> f32 {
    if x.is_nan() || y < x {
        y
    } else {
        x
    }
}

/// ⌊v⌋, exact: below 2^23 in magnitude through `i32`; beyond, every f32 is
/// an integer already (and NaN, ±∞ are returned as they are).
#[inline]
fn floor(v: f32) -> f32 {
    if abs(v) >= 8_388_608.0 || v.is_nan() {
        return v;
    }
    let t = v as i32 as f32;
    if t > v {
        t - 1.0
    } else {
        t
    }
}

/// Nearest integer of `v` (ties away from zero), for |v| < 2^31; the
/// argument reductions use it only on bounded arguments.
#[inline]
fn round_to_i32(v: f32) -> i32 {
    if v >= 0.0 {
        (v + 0.5) as i32
    } else {
        (v - 0.5) as i32
    }
}

/// Wrap an angle to (−π, π] (as [`crate::math::wrap_pi`], in f32:
/// `x − 2π ⌊(x + π) / 2π⌋`, the usual case `x` itself).
#[inline]
pub fn wrap_pi(x: f32) -> f32 {
    const TWO_PI: f32 = 2.0 * PI;
    if x > -PI && x <= PI {
        return x;
    }
    let mut y = x - TWO_PI * floor((x + PI) / TWO_PI);
    if y <= -PI {
        y += TWO_PI;
    }
    y
}

/// sin and cos on the reduced interval |r| ≤ π/4 (Cephes `sinf`/`cosf`
/// polynomials); cos as `w + (((1 − w) − z/2) + z² Q)` with `w = 1 − z/2`,
/// so the rounding of its leading `1 − z/2` is carried (fdlibm's `__kernel_cos`).
#[inline]
fn sin_cos_reduced(r: f32) -> (f32, f32) {
    let z = r * r;
    let p = (-1.951_529_6e-4 * z + 8.332_161e-3) * z - 1.666_665_5e-1;
    let s = r + r * z * p;
    let q = (2.443_315_7e-5 * z - 1.388_731_6e-3) * z + 4.166_664_6e-2;
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    let c = w + (((1.0 - w) - hz) + z * z * q);
    (s, c)
}

/// Largest |x| [`sin_cos`] reduces accurately: k·π/2 in four parts of 12,
/// 12, 12 and 24 bits, the first three products exact while k < 2^12.
const SIN_COS_RANGE: f32 = 6433.0;

/// (sin(x), cos(x)).
///
/// |x| ≤ π/4 goes straight to the polynomials; otherwise x is reduced by
/// the nearest multiple k of π/2 (Cody–Waite, π/2 = P1 + P2 + P3 + P4 with
/// P1, P2, P3 of 12 bits, so their products with k are exact for |x| ≤ 6433,
/// and P4 carries π/2 to 2^−60) and the
/// quadrant k mod 4 picks the signs. Beyond 6433 the reduced argument is
/// clamped to [−π/4, π/4], so the result stays in [−1, 1] but is not
/// accurate (no controller angle gets there); NaN and ±∞ give NaN.
///
/// Accuracy (tests below): at most 1 ulp from the correctly rounded sin and
/// cos over |x| ≤ 100, zeros of either included (a dense sweep and random
/// points over |x| ≤ 2π and over |x| ≤ 100).
#[inline]
pub fn sin_cos(x: f32) -> (f32, f32) {
    const P1: f32 = 1.570_312_5;
    const P2: f32 = 4.837_513e-4;
    const P3: f32 = 7.549_533_6e-8;
    const P4: f32 = 2.563_344e-12;
    const FRAC_2_PI: f32 = 0.636_619_75;
    if abs(x) <= FRAC_PI_4 {
        if x == 0.0 {
            // sin(±0) = ±0 (the polynomial's −0 + 0 would round to +0).
            return (x, 1.0);
        }
        return sin_cos_reduced(x);
    }
    if !x.is_finite() {
        return (f32::NAN, f32::NAN);
    }
    let k = round_to_i32(x * FRAC_2_PI);
    let kf = k as f32;
    let mut r = (((x - kf * P1) - kf * P2) - kf * P3) - kf * P4;
    if abs(x) > SIN_COS_RANGE {
        // Out of range the reduction is inexact: keep the result bounded.
        r = clamp(r, -FRAC_PI_4, FRAC_PI_4);
    }
    let (s, c) = sin_cos_reduced(r);
    match k & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// sin(x): the first half of [`sin_cos`].
#[inline]
pub fn sin(x: f32) -> f32 {
    sin_cos(x).0
}

/// cos(x): the second half of [`sin_cos`].
#[inline]
pub fn cos(x: f32) -> f32 {
    sin_cos(x).1
}

/// atan(t) for t ∈ [0, 1] (Cephes `atanf`): above tan(π/8) through
/// `π/4 + atan((t − 1)/(t + 1))`, the constant added last with its low part.
#[inline]
fn atan_unit(t: f32) -> f32 {
    let (u, hi, lo) = if t > 0.414_213_57 {
        ((t - 1.0) / (t + 1.0), FRAC_PI_4, FRAC_PI_4_LO)
    } else {
        (t, 0.0, 0.0)
    };
    let z = u * u;
    let p = ((8.053_745e-2 * z - 1.387_768_6e-1) * z + 1.997_771_1e-1) * z - 3.333_295e-1;
    let a = u + p * z * u;
    hi + (a + lo)
}

/// atan2(y, x) ∈ [−π, π], with IEEE's signed zeros and infinities
/// (`atan2(±0, −0) = ±π`, `atan2(±∞, ±∞) = ±π/4` or `±3π/4`); NaN if
/// either is.
///
/// The angle of (|x|, |y|) in [0, π/2] is `atan(|y|/|x|)` when |y| ≤ |x|,
/// else `π/2 − atan(|x|/|y|)`; then `π − a` for a negative x, and the sign
/// of y.
///
/// Accuracy (tests below): at most 2 ulp from the correctly rounded
/// atan2 over every quadrant, magnitudes 2^−20 … 2^20 (a dense sweep of
/// angles and random points).
#[inline]
pub fn atan2(y: f32, x: f32) -> f32 {
    if x.is_nan() || y.is_nan() {
        return x + y;
    }
    let (ax, ay) = (abs(x), abs(y));
    let a = if ax == ay {
        // 0/0, ∞/∞ and the diagonal: π/4 (0 for two zeros) without a division.
        if ax == 0.0 {
            0.0
        } else {
            FRAC_PI_4
        }
    } else if ay < ax {
        atan_unit(ay / ax)
    } else {
        FRAC_PI_2 - (atan_unit(ax / ay) - FRAC_PI_2_LO)
    };
    let a = if x.is_sign_negative() {
        PI - (a - PI_LO)
    } else {
        a
    };
    if y.is_sign_negative() {
        -a
    } else {
        a
    }
}

/// asin(x) for x ∈ [−1, 1], NaN outside (Cephes `asinf`): |x| ≤ 1/2 as
/// `x + x z P(z)` with `z = x²`; above, `π/2 − 2 asin(√((1 − |x|)/2))`
/// with √ split in a 12-bit head and its correction.
///
/// Accuracy (tests below): at most 1 ulp from the correctly rounded asin
/// over [−1, 1] (a dense sweep and random points).
#[inline]
pub fn asin(x: f32) -> f32 {
    let a = abs(x);
    if a > 1.0 || a.is_nan() {
        return f32::NAN;
    }
    let poly = |z: f32| {
        (((4.216_32e-2 * z + 2.418_131e-2) * z + 4.547_002_6e-2) * z + 7.495_300_3e-2) * z
            + 1.666_675_2e-1
    };
    let r = if a == 1.0 {
        FRAC_PI_2
    } else if a > 0.5 {
        // z exact (Sterbenz); s = w + c with w the top 12 bits of √z (so
        // w² is exact) and c its correction, so that π/2 − 2s loses nothing
        // (fdlibm's `__ieee754_asin`).
        let z = 0.5 * (1.0 - a);
        let s = sqrt(z);
        let w = f32::from_bits(s.to_bits() & 0xffff_f000);
        let c = (z - w * w) / (s + w);
        let p = 2.0 * s * (z * poly(z)) - (FRAC_PI_2_LO - 2.0 * c);
        let q = FRAC_PI_4 - 2.0 * w;
        FRAC_PI_4 - (p - q)
    } else {
        let z = a * a;
        a + a * z * poly(z)
    };
    if x.is_sign_negative() {
        -r
    } else {
        r
    }
}

/// 2^k · y for a y in [1/2, 2] and any k (two steps when 2^k alone is not
/// a normal f32).
#[inline]
fn scale(y: f32, k: i32) -> f32 {
    let pow2 = |e: i32| f32::from_bits(((e + 127) as u32) << 23);
    if k > 127 {
        y * pow2(127) * pow2(k - 127)
    } else if k < -126 {
        y * pow2(-126) * pow2(k + 126)
    } else {
        y * pow2(k)
    }
}

/// e^x (Cephes `expf`): x = k ln 2 + r with |r| ≤ ln 2 / 2 (ln 2 in two
/// parts, the first of 9 bits so `k·C1` is exact), e^r by a degree-7
/// polynomial, then 2^k. +∞ above 88.73, 0 below −103.98, NaN for NaN.
///
/// Accuracy (tests below): at most 1 ulp from the correctly rounded e^x
/// over [−87, 88] (normal results; a dense sweep and random points).
#[inline]
pub fn exp(x: f32) -> f32 {
    const C1: f32 = 0.693_359_4;
    const C2: f32 = -2.121_944_4e-4;
    if x.is_nan() {
        return x;
    }
    if x > 88.722_84 {
        return f32::INFINITY;
    }
    if x < -103.972_08 {
        return 0.0;
    }
    let k = round_to_i32(x * core::f32::consts::LOG2_E);
    let kf = k as f32;
    let r = (x - kf * C1) - kf * C2;
    let z = r * r;
    let p = ((((1.987_569_2e-4 * r + 1.398_2e-3) * r + 8.333_452e-3) * r + 4.166_579_6e-2) * r
        + 1.666_666_5e-1)
        * r
        + 0.5;
    let y = (p * z + r) + 1.0;
    scale(y, k)
}

/// tanh(x) (Cephes `tanhf`): |x| < 0.625 by an odd polynomial, up to 9.02 as
/// `1 − 2/(e^(2|x|) + 1)`, ±1 beyond; the sign of x, NaN for NaN.
///
/// Accuracy (tests below): at most 1 ulp from the correctly rounded tanh
/// over [−10, 10] (a dense sweep and random points).
#[inline]
pub fn tanh(x: f32) -> f32 {
    let a = abs(x);
    if x.is_nan() {
        return x;
    }
    let r = if a < 0.625 {
        let z = a * a;
        let p = (((-5.704_988_7e-3 * z + 2.063_909e-2) * z - 5.373_971_6e-2) * z + 1.333_144_2e-1)
            * z
            - 3.333_328e-1;
        a + p * z * a
    } else if a < 9.02 {
        1.0 - 2.0 / (exp(a + a) + 1.0)
    } else {
        1.0
    };
    if x.is_sign_negative() {
        -r
    } else {
        r
    }
}

#[cfg(test)]
mod tests;
