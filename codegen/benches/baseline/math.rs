//! FROZEN BASELINE (issue 13): runtime/src/math.rs as of d56681d, so the frozen
//! controllers keep today's kernels while the runtime changes.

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

/// (sin(x), cos(x)) with one shared argument reduction.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}
