//! [`Real`]: the two float types a controller computes in, `f64` and `f32`,
//! with the kernels of each ([`crate::math`] for f64, [`crate::math32`] for
//! f32). Code written once over `F: Real` (the fuzzy kernels, the runtime
//! types, the interpreter) performs the same IEEE operations in the same
//! order in either precision, so the f64 instance is bit for bit the code
//! it replaced.
use core::fmt::Debug;
use core::ops::{Add, AddAssign, Div, Mul, Neg, Sub};

use crate::{math, math32};

/// A controller's float type.
pub trait Real:
    Copy
    + Default
    + Debug
    + PartialEq
    + PartialOrd
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + 'static
{
    const ZERO: Self;
    const ONE: Self;
    const HALF: Self;
    const TWO: Self;
    const SIX: Self;
    const NEG_INFINITY: Self;
    /// The type's name (`f32`, `f64`).
    const NAME: &'static str;

    /// `x` rounded to nearest (exact for f64).
    fn from_f64(x: f64) -> Self;
    /// The value widened exactly (the host side of an f32 controller).
    fn to_f64(self) -> f64;
    /// A table's integer header entry (`n as usize`, saturating; 0 for NaN).
    fn to_index(self) -> usize;
    fn is_finite(self) -> bool;

    fn abs(x: Self) -> Self;
    fn sqrt(x: Self) -> Self;
    fn sin_cos(x: Self) -> (Self, Self);
    fn sin(x: Self) -> Self;
    fn cos(x: Self) -> Self;
    fn atan2(y: Self, x: Self) -> Self;
    fn asin(x: Self) -> Self;
    fn tanh(x: Self) -> Self;
    fn exp(x: Self) -> Self;
    fn sign(x: Self) -> Self;
    fn wrap_pi(x: Self) -> Self;
    fn max(x: Self, y: Self) -> Self;
    fn min(x: Self, y: Self) -> Self;
    fn clamp(x: Self, lo: Self, hi: Self) -> Self;
}

macro_rules! real {
    ($t:ty, $m:ident) => {
        impl Real for $t {
            const ZERO: Self = 0.0;
            const ONE: Self = 1.0;
            const HALF: Self = 0.5;
            const TWO: Self = 2.0;
            const SIX: Self = 6.0;
            const NEG_INFINITY: Self = <$t>::NEG_INFINITY;
            const NAME: &'static str = stringify!($t);
            #[inline]
            fn from_f64(x: f64) -> Self {
                x as $t
            }
            #[inline]
            fn to_f64(self) -> f64 {
                self as f64
            }
            #[inline]
            fn to_index(self) -> usize {
                self as usize
            }
            #[inline]
            fn is_finite(self) -> bool {
                <$t>::is_finite(self)
            }
            #[inline]
            fn abs(x: Self) -> Self {
                $m::abs(x)
            }
            #[inline]
            fn sqrt(x: Self) -> Self {
                $m::sqrt(x)
            }
            #[inline]
            fn sin_cos(x: Self) -> (Self, Self) {
                $m::sin_cos(x)
            }
            #[inline]
            fn sin(x: Self) -> Self {
                $m::sin(x)
            }
            #[inline]
            fn cos(x: Self) -> Self {
                $m::cos(x)
            }
            #[inline]
            fn atan2(y: Self, x: Self) -> Self {
                $m::atan2(y, x)
            }
            #[inline]
            fn asin(x: Self) -> Self {
                $m::asin(x)
            }
            #[inline]
            fn tanh(x: Self) -> Self {
                $m::tanh(x)
            }
            #[inline]
            fn exp(x: Self) -> Self {
                $m::exp(x)
            }
            #[inline]
            fn sign(x: Self) -> Self {
                $m::sign(x)
            }
            #[inline]
            fn wrap_pi(x: Self) -> Self {
                $m::wrap_pi(x)
            }
            #[inline]
            fn max(x: Self, y: Self) -> Self {
                $m::max(x, y)
            }
            #[inline]
            fn min(x: Self, y: Self) -> Self {
                $m::min(x, y)
            }
            #[inline]
            fn clamp(x: Self, lo: Self, hi: Self) -> Self {
                $m::clamp(x, lo, hi)
            }
        }
    };
}

real!(f64, math);
real!(f32, math32);
