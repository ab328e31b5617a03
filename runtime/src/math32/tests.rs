//! Each kernel against the correctly rounded result (the f64 `libm`
//! function of the same f32 input, rounded to f32) over a dense sweep and
//! random points; the bounds asserted are the ones the doc comments state.
extern crate std;

use super::*;

/// Distance in units in the last place between two f32 (across zero too:
/// the bit patterns mapped to a monotonic integer line).
pub(crate) fn ulps(a: f32, b: f32) -> u32 {
    fn line(x: f32) -> i64 {
        let b = x.to_bits() as i32 as i64;
        if b < 0 {
            i32::MIN as i64 - b
        } else {
            b
        }
    }
    if a.is_nan() || b.is_nan() {
        return if a.is_nan() && b.is_nan() {
            0
        } else {
            u32::MAX
        };
    }
    (line(a) - line(b)).unsigned_abs().min(u32::MAX as u64) as u32
}

/// A small xorshift generator: the same points on every run.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    /// Uniform in [lo, hi].
    fn uniform(&mut self, lo: f32, hi: f32) -> f32 {
        let u = (self.next() >> 40) as f32 / (1u64 << 24) as f32;
        lo + (hi - lo) * u
    }
}

/// The dense sweep of `[lo, hi]` (n + 1 evenly spaced points) and `n`
/// random points in it.
fn points(lo: f32, hi: f32, n: usize, seed: u64) -> impl Iterator<Item = f32> {
    let mut rng = Rng(seed);
    let sweep = (0..=n).map(move |k| lo + (hi - lo) * (k as f32 / n as f32));
    sweep.chain((0..n).map(move |_| rng.uniform(lo, hi)))
}

/// The worst ulp of `f` against `reference` over `xs`, with the point.
fn worst(
    xs: impl Iterator<Item = f32>,
    f: impl Fn(f32) -> f32,
    reference: impl Fn(f64) -> f64,
) -> (u32, f32) {
    let mut w = (0, 0.0);
    for x in xs {
        let d = ulps(f(x), reference(x as f64) as f32);
        if d > w.0 {
            w = (d, x);
        }
    }
    std::eprintln!("worst {} ulp at {:e}", w.0, w.1);
    w
}

const N: usize = 200_000;

#[test]
fn sin_cos_within_1_ulp_over_two_pi() {
    let two_pi = 2.0 * PI;
    let (s, xs) = worst(points(-two_pi, two_pi, N, 1), sin, libm::sin);
    let (c, xc) = worst(points(-two_pi, two_pi, N, 2), cos, libm::cos);
    assert!(
        s <= 1 && c <= 1,
        "sin {s} ulp at {xs:e}, cos {c} ulp at {xc:e}"
    );
}

#[test]
fn sin_cos_within_1_ulp_to_100() {
    // Zeros included: the four-part reduction keeps r's relative error small.
    for (f, r) in [
        (sin as fn(f32) -> f32, libm::sin as fn(f64) -> f64),
        (cos, libm::cos),
    ] {
        let mut w = 0;
        for x in points(-100.0, 100.0, N, 3) {
            let exact = r(x as f64);
            let got = f(x);
            assert!((got as f64 - exact).abs() < 2e-7, "{x:e}");
            w = w.max(ulps(got, exact as f32));
        }
        std::eprintln!("to 100: worst {w} ulp");
        assert!(w <= 1, "{w} ulp");
    }
}

#[test]
fn sin_cos_special_values() {
    assert_eq!(sin_cos(0.0), (0.0, 1.0));
    assert!(sin(-0.0).is_sign_negative());
    for x in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
        let (s, c) = sin_cos(x);
        assert!(s.is_nan() && c.is_nan());
    }
    // Far out of range: bounded, finite.
    for x in [1e4, -3e5, 1e20, f32::MAX, f32::MIN] {
        let (s, c) = sin_cos(x);
        assert!(s.abs() <= 1.0 && c.abs() <= 1.0, "{x:e}");
    }
    // Small arguments are exact or 1 ulp.
    for x in [1e-30, -1e-10, 1e-4, 3e-3] {
        assert!(ulps(sin(x), libm::sin(x as f64) as f32) <= 1);
        assert!(ulps(cos(x), libm::cos(x as f64) as f32) <= 1);
    }
}

#[test]
fn atan2_within_2_ulp() {
    let mut rng = Rng(4);
    let mut w = (0, 0.0, 0.0);
    let mut check = |y: f32, x: f32| {
        let d = ulps(atan2(y, x), libm::atan2(y as f64, x as f64) as f32);
        if d > w.0 {
            w = (d, y, x);
        }
    };
    // A dense sweep of angles on circles of several radii.
    for k in 0..=N {
        let t = -PI + 2.0 * PI * (k as f32 / N as f32);
        let r = [1e-20, 1e-3, 1.0, 37.0, 1e20][k % 5];
        check(r * sin(t), r * cos(t));
    }
    for _ in 0..N {
        let m = |rng: &mut Rng| {
            let s = if rng.next() & 1 == 0 { 1.0 } else { -1.0 };
            s * rng.uniform(0.0, 1.0) * scale(1.0, (rng.next() % 41) as i32 - 20)
        };
        let (y, x) = (m(&mut rng), m(&mut rng));
        check(y, x);
    }
    std::eprintln!("atan2 worst {} ulp at ({:e}, {:e})", w.0, w.1, w.2);
    assert!(w.0 <= 2, "{} ulp at atan2({:e}, {:e})", w.0, w.1, w.2);
}

#[test]
fn atan2_special_values() {
    let inf = f32::INFINITY;
    let cases = [
        (0.0, 0.0),
        (-0.0, 0.0),
        (0.0, -0.0),
        (-0.0, -0.0),
        (1.0, 0.0),
        (-1.0, -0.0),
        (0.0, -1.0),
        (-0.0, -1.0),
        (inf, inf),
        (inf, -inf),
        (-inf, inf),
        (-inf, -inf),
        (1.0, inf),
        (1.0, -inf),
        (inf, 1.0),
        (-1.0, -inf),
        (3.0, 3.0),
        (-2.0, 2.0),
        (f32::MAX, f32::MIN_POSITIVE),
        (f32::MIN_POSITIVE, -f32::MAX),
    ];
    for (y, x) in cases {
        let (a, b) = (atan2(y, x), libm::atan2(y as f64, x as f64) as f32);
        assert!(ulps(a, b) <= 1, "atan2({y:e}, {x:e}) = {a:e}, exact {b:e}");
        assert_eq!(a.is_sign_negative(), b.is_sign_negative(), "{y} {x}");
    }
    assert!(atan2(f32::NAN, 1.0).is_nan() && atan2(1.0, f32::NAN).is_nan());
}

#[test]
fn asin_within_1_ulp() {
    let (w, x) = worst(points(-1.0, 1.0, N, 5), asin, libm::asin);
    assert!(w <= 1, "{w} ulp at {x:e}");
    assert_eq!(asin(1.0), FRAC_PI_2);
    assert!(asin(1.000_001).is_nan() && asin(f32::NAN).is_nan());
    assert!(asin(-0.0).is_sign_negative());
}

#[test]
fn exp_within_1_ulp() {
    let (w, x) = worst(points(-87.0, 88.0, N, 6), exp, libm::exp);
    assert!(w <= 1, "{w} ulp at {x:e}");
    let (w, x) = worst(points(-1.0, 1.0, N, 7), exp, libm::exp);
    assert!(w <= 1, "{w} ulp at {x:e}");
    assert_eq!(exp(0.0), 1.0);
    assert_eq!(exp(89.0), f32::INFINITY);
    assert_eq!(exp(-200.0), 0.0);
    assert!(exp(f32::NAN).is_nan());
    // Subnormal results stay close (double rounding in the two-step scale).
    let x = -100.0;
    assert!(ulps(exp(x), libm::exp(x as f64) as f32) <= 2);
}

#[test]
fn tanh_within_1_ulp() {
    let (w, x) = worst(points(-10.0, 10.0, N, 8), tanh, libm::tanh);
    assert!(w <= 1, "{w} ulp at {x:e}");
    let (w, x) = worst(points(-0.7, 0.7, N, 9), tanh, libm::tanh);
    assert!(w <= 1, "{w} ulp at {x:e}");
    assert_eq!(tanh(20.0), 1.0);
    assert_eq!(tanh(-f32::INFINITY), -1.0);
    assert!(tanh(f32::NAN).is_nan());
}

#[test]
fn sqrt_is_correctly_rounded() {
    let (w, x) = worst(points(0.0, 1e4, N, 10), sqrt, libm::sqrt);
    assert_eq!(w, 0, "at {x:e}");
    assert!(sqrt(-1.0).is_nan());
}

#[test]
fn trivial_kernels() {
    assert_eq!(clamp(f32::NAN, -1.0, 1.0), -1.0);
    assert_eq!(clamp(2.0, -1.0, 1.0), 1.0);
    assert_eq!(sign(-3.0), -1.0);
    assert_eq!(sign(f32::NAN), 0.0);
    assert_eq!(abs(-0.0).to_bits(), 0);
    assert_eq!(max(f32::NAN, 2.0), 2.0);
    assert_eq!(min(1.0, f32::NAN), 1.0);
    assert_eq!(max(1.0, 2.0), 2.0);
    assert_eq!(min(1.0, 2.0), 1.0);
    for k in -20..=20 {
        let x = k as f32 * 0.7;
        let y = wrap_pi(x);
        assert!(y > -PI && y <= PI, "{x} -> {y}");
        let exact = libm::remainder(x as f64, 2.0 * core::f64::consts::PI);
        assert!((y as f64 - exact).abs() < 1e-5, "{x}: {y} vs {exact}");
    }
    assert_eq!(wrap_pi(PI), PI);
    assert_eq!(wrap_pi(-PI), PI);
    assert!(wrap_pi(f32::NAN).is_nan());
    assert_eq!(floor(-2.5), -3.0);
    assert_eq!(floor(2.5), 2.0);
    assert_eq!(floor(-3.0), -3.0);
    assert_eq!(floor(1e10), 1e10);
}
