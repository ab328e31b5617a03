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
            #[inline(always)]
            fn from_f64(x: f64) -> Self {
                x as $t
            }
            #[inline(always)]
            fn to_f64(self) -> f64 {
                self as f64
            }
            #[inline(always)]
            fn to_index(self) -> usize {
                self as usize
            }
            #[inline(always)]
            fn is_finite(self) -> bool {
                <$t>::is_finite(self)
            }
            #[inline(always)]
            fn abs(x: Self) -> Self {
                $m::abs(x)
            }
            #[inline(always)]
            fn sqrt(x: Self) -> Self {
                $m::sqrt(x)
            }
            #[inline(always)]
            fn sin_cos(x: Self) -> (Self, Self) {
                $m::sin_cos(x)
            }
            #[inline(always)]
            fn sin(x: Self) -> Self {
                $m::sin(x)
            }
            #[inline(always)]
            fn cos(x: Self) -> Self {
                $m::cos(x)
            }
            #[inline(always)]
            fn atan2(y: Self, x: Self) -> Self {
                $m::atan2(y, x)
            }
            #[inline(always)]
            fn asin(x: Self) -> Self {
                $m::asin(x)
            }
            #[inline(always)]
            fn tanh(x: Self) -> Self {
                $m::tanh(x)
            }
            #[inline(always)]
            fn exp(x: Self) -> Self {
                $m::exp(x)
            }
            #[inline(always)]
            fn sign(x: Self) -> Self {
                $m::sign(x)
            }
            #[inline(always)]
            fn wrap_pi(x: Self) -> Self {
                $m::wrap_pi(x)
            }
            #[inline(always)]
            fn max(x: Self, y: Self) -> Self {
                $m::max(x, y)
            }
            #[inline(always)]
            fn min(x: Self, y: Self) -> Self {
                $m::min(x, y)
            }
            #[inline(always)]
            fn clamp(x: Self, lo: Self, hi: Self) -> Self {
                $m::clamp(x, lo, hi)
            }
        }
    };
}

real!(f64, math);
real!(f32, math32);
