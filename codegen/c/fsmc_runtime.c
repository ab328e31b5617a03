/*
 * fsmc_runtime.c: the kernels of fsmc_runtime.h (docs/c-backend.md).
 *
 * Each f64 kernel computes the same bits as its Rust counterpart in
 * fsmc_runtime::math / fsmc_runtime::fuzzy, which call the `libm` crate (a
 * port of the FreeBSD msun / musl algorithms). Equality comes from running
 * the same algorithm: the same range reduction, the same polynomial
 * coefficients (mathematical constants, written here as exact hex floats),
 * and the same IEEE operations in the same order. C99 evaluates double
 * expressions in double on every target with FLT_EVAL_METHOD 0 (SSE2,
 * AArch64, Cortex-M); contraction into fused multiply-adds is switched off
 * below, whatever the build flags.
 *
 * The kernel test (tests/codegen_c.rs) compares every kernel with the Rust
 * one on dense grids, random bit patterns and special values.
 */
#if defined(__clang__) || !defined(__GNUC__)
#pragma STDC FP_CONTRACT OFF
#else
#pragma GCC optimize("fp-contract=off")
#endif

#include <stdint.h>
#include "fsmc_runtime.h"

/* ------------------------------------------------------------------ */
/* Bit access (union punning is defined behaviour in C99 TC3).         */

typedef union {
    double f;
    uint64_t u;
} f64_bits;

static uint64_t to_bits(double x)
{
    f64_bits b;
    b.f = x;
    return b.u;
}

static double from_bits(uint64_t u)
{
    f64_bits b;
    b.u = u;
    return b.f;
}

/* The high 32 bits (sign, exponent, top of the significand): the musl
 * algorithms choose their branches on it. */
static uint32_t high_word(double x)
{
    return (uint32_t)(to_bits(x) >> 32);
}

static const uint64_t SIGN_BIT = (uint64_t)1 << 63;

bool fsmc_is_finite(double x)
{
    return (to_bits(x) & ~SIGN_BIT) < 0x7ff0000000000000u;
}

static bool is_nan(double x)
{
    return (to_bits(x) & ~SIGN_BIT) > 0x7ff0000000000000u;
}

/* ------------------------------------------------------------------ */
/* Exact operations: any correct implementation gives the same bits.   */

double fsmc_abs(double x)
{
    return from_bits(to_bits(x) & ~SIGN_BIT);
}

/* max and min as IEEE maxNum/minNum, in libm's form: the other operand when
 * one is NaN; on equal values (±0) the first for max, the second for min. */
double fsmc_max(double x, double y)
{
    return (is_nan(x) || x < y) ? y : x;
}

double fsmc_min(double x, double y)
{
    return (is_nan(y) || x < y) ? x : y;
}

/* Two nested comparisons, as fsmc_runtime::math::clamp: NaN maps to lo. */
double fsmc_clamp(double x, double lo, double hi)
{
    if (x >= hi) {
        return hi;
    } else if (x >= lo) {
        return x;
    } else {
        return lo;
    }
}

double fsmc_sign(double x)
{
    if (x > 0.0) {
        return 1.0;
    } else if (x < 0.0) {
        return -1.0;
    } else {
        return 0.0;
    }
}

/* floor, exactly: clear the fraction bits (rounding toward −∞ for negative
 * non-integers). */
static double floor_exact(double x)
{
    uint64_t u = to_bits(x);
    int e = (int)((u >> 52) & 0x7ff) - 1023;
    if (e >= 52) {
        return x; /* an integer, ∞ or NaN */
    }
    if (e >= 0) {
        uint64_t frac = ((uint64_t)1 << (52 - e)) - 1;
        if ((u & frac) == 0) {
            return x;
        }
        if (u & SIGN_BIT) {
            u += frac;
        }
        return from_bits(u & ~frac);
    }
    /* |x| < 1 */
    if (!(u & SIGN_BIT)) {
        return 0.0;
    }
    return (u << 1) != 0 ? -1.0 : x;
}

/* Correctly rounded square root, digit by digit on the integer significand
 * (the method of fdlibm's e_sqrt.c, written on one 64-bit word): 54 result
 * bits (one more than the significand), then round to nearest with the
 * remainder as sticky bit. A square root is never exactly halfway between
 * two doubles, so no tie arises. IEEE-exact, hence equal to libm, to
 * hardware sqrt and to Rust's f64::sqrt. */
double fsmc_sqrt(double x)
{
    uint64_t u = to_bits(x);
    if (u << 1 == 0) {
        return x; /* ±0 */
    }
    if (u & SIGN_BIT) {
        return is_nan(x) ? x + x : (x - x) / (x - x); /* NaN for x < 0 */
    }
    if (u >= 0x7ff0000000000000u) {
        return x + x; /* +∞ or NaN */
    }
    int e = (int)(u >> 52);
    uint64_t m = u & 0x000fffffffffffffu;
    if (e == 0) {
        /* subnormal: normalize */
        while (!(m & 0x0010000000000000u)) {
            m <<= 1;
            e -= 1;
        }
        e += 1;
    } else {
        m |= 0x0010000000000000u;
    }
    e -= 1023; /* x = m 2^(e - 52), m in [2^52, 2^53) */
    if (e & 1) {
        m <<= 1; /* make the exponent even */
        e -= 1;
    }
    m <<= 1;
    uint64_t q = 0, s = 0, bit = (uint64_t)1 << 53;
    while (bit != 0) {
        uint64_t t = s + bit;
        if (t <= m) {
            s = t + bit;
            m -= t;
            q += bit;
        }
        m <<= 1;
        bit >>= 1;
    }
    /* q: 54 bits, the last the rounding bit; m != 0: inexact. */
    if (m != 0) {
        q += q & 1;
    }
    q >>= 1;
    /* q in [2^52, 2^53]; adding it to the biased exponent one below
     * carries the implicit bit (and a round-up to 2^53) into the exponent. */
    return from_bits(((uint64_t)(e / 2 + 1022) << 52) + q);
}

/* x 2^n without double rounding near the subnormal range (musl's scalbn). */
static double scale_by_power_of_two(double x, int n)
{
    const double two_1023 = 0x1p1023;
    const double two_m969 = 0x1p-1022 * 0x1p53;
    if (n > 1023) {
        x *= two_1023;
        n -= 1023;
        if (n > 1023) {
            x *= two_1023;
            n -= 1023;
            if (n > 1023) {
                n = 1023;
            }
        }
    } else if (n < -1022) {
        x *= two_m969;
        n += 1022 - 53;
        if (n < -1022) {
            x *= two_m969;
            n += 1022 - 53;
            if (n < -1022) {
                n = -1022;
            }
        }
    }
    return x * from_bits((uint64_t)(0x3ff + n) << 52);
}

/* ------------------------------------------------------------------ */
/* exp, expm1, tanh (msun e_exp.c, s_expm1.c, s_tanh.c).               */

/* ln 2 split so that k ln2_hi is exact for |k| < 2^11. */
static const double LN2_HI = 0x1.62e42feep-1;
static const double LN2_LO = 0x1.a39ef35793c76p-33;
static const double INV_LN2 = 0x1.71547652b82fep+0;

/* exp(x) = 2^k exp(r), x = k ln2 + r, |r| <= ln2/2; exp(r) from a degree-5
 * Remez fit R(r²) of r (e^r + 1)/(e^r − 1) (error below 2^-59). */
double fsmc_exp(double x)
{
    static const double P1 = 0x1.555555555553ep-3;
    static const double P2 = -0x1.6c16c16bebd93p-9;
    static const double P3 = 0x1.1566aaf25de2cp-14;
    static const double P4 = -0x1.bbd41c5d26bf1p-20;
    static const double P5 = 0x1.6376972bea4d0p-25;
    uint32_t hx = high_word(x);
    int sign = (int)(hx >> 31);
    double hi, lo;
    int k;
    hx &= 0x7fffffff;
    if (hx >= 0x4086232b) { /* |x| >= 708.39 */
        if (is_nan(x)) {
            return x;
        }
        if (x > 0x1.62e42fefa39efp+9) { /* overflow */
            return x * 0x1p1023;
        }
        if (x < -0x1.74910d52d3051p+9) { /* underflow to 0 */
            return 0.0;
        }
    }
    if (hx > 0x3fd62e42) { /* |x| > ln2/2 */
        if (hx >= 0x3ff0a2b2) { /* |x| >= 1.5 ln2 */
            k = (int)(INV_LN2 * x + (sign ? -0.5 : 0.5));
        } else {
            k = 1 - sign - sign;
        }
        hi = x - k * LN2_HI;
        lo = k * LN2_LO;
        x = hi - lo;
    } else if (hx > 0x3e300000) { /* |x| > 2^-28 */
        k = 0;
        hi = x;
        lo = 0.0;
    } else {
        return 1.0 + x;
    }
    double xx = x * x;
    double c = x - xx * (P1 + xx * (P2 + xx * (P3 + xx * (P4 + xx * P5))));
    double y = 1.0 + (x * c / (2.0 - c) - lo + hi);
    return k == 0 ? y : scale_by_power_of_two(y, k);
}

/* e^x − 1, accurate near 0: the same reduction as exp, a degree-5 fit in
 * x²/2, and a correction term c for the rounding of the reduced argument. */
static double expm1_kernel(double x)
{
    static const double Q1 = -0x1.11111111110f4p-5;
    static const double Q2 = 0x1.a01a019fe5585p-10;
    static const double Q3 = -0x1.4ce199eaadbb7p-14;
    static const double Q4 = 0x1.0cfca86e65239p-18;
    static const double Q5 = -0x1.afdb76e09c32dp-23;
    uint64_t u = to_bits(x);
    uint32_t hx = (uint32_t)(u >> 32) & 0x7fffffff;
    int sign = (int)(u >> 63);
    double hi, lo, c, t, y;
    int k;
    if (hx >= 0x4043687a) { /* |x| >= 56 ln2 */
        if (is_nan(x)) {
            return x;
        }
        if (sign) {
            return -1.0;
        }
        if (x > 0x1.62e42fefa39efp+9) {
            return x * 0x1p1023;
        }
    }
    if (hx > 0x3fd62e42) { /* |x| > ln2/2 */
        if (hx < 0x3ff0a2b2) { /* |x| < 1.5 ln2 */
            if (!sign) {
                hi = x - LN2_HI;
                lo = LN2_LO;
                k = 1;
            } else {
                hi = x + LN2_HI;
                lo = -LN2_LO;
                k = -1;
            }
        } else {
            k = (int)(INV_LN2 * x + (sign ? -0.5 : 0.5));
            t = k;
            hi = x - t * LN2_HI;
            lo = t * LN2_LO;
        }
        x = hi - lo;
        c = (hi - x) - lo;
    } else if (hx < 0x3c900000) { /* |x| < 2^-54 */
        return x;
    } else {
        c = 0.0;
        k = 0;
    }
    double hfx = 0.5 * x;
    double hxs = x * hfx;
    double r1 = 1.0 + hxs * (Q1 + hxs * (Q2 + hxs * (Q3 + hxs * (Q4 + hxs * Q5))));
    t = 3.0 - r1 * hfx;
    double e = hxs * ((r1 - t) / (6.0 - x * t));
    if (k == 0) {
        return x - (x * e - hxs);
    }
    e = x * (e - c) - c;
    e -= hxs;
    if (k == -1) {
        return 0.5 * (x - e) - 0.5;
    }
    if (k == 1) {
        if (x < -0.25) {
            return -2.0 * (e - (x + 0.5));
        }
        return 1.0 + 2.0 * (x - e);
    }
    double two_k = from_bits((uint64_t)(0x3ff + k) << 52);
    if (k < 0 || k > 56) {
        y = x - e + 1.0;
        if (k == 1024) {
            y = y * 2.0 * 0x1p1023;
        } else {
            y = y * two_k;
        }
        return y - 1.0;
    }
    double two_minus_k = from_bits((uint64_t)(0x3ff - k) << 52);
    if (k < 20) {
        y = (x - e + (1.0 - two_minus_k)) * two_k;
    } else {
        y = (x - (e + two_minus_k) + 1.0) * two_k;
    }
    return y;
}

/* tanh from expm1 of 2|x|, in three ranges (log(5/3)/2, log(3)/2, 20). */
double fsmc_tanh(double x)
{
    uint64_t u = to_bits(x);
    bool negative = (u >> 63) != 0;
    u &= ~SIGN_BIT;
    x = from_bits(u);
    uint32_t w = (uint32_t)(u >> 32);
    double t;
    if (w > 0x3fe193ea) { /* |x| > log(3)/2, or NaN */
        if (w > 0x40340000) { /* |x| > 20, or NaN */
            t = 1.0 - 0.0 / x;
        } else {
            t = expm1_kernel(2.0 * x);
            t = 1.0 - 2.0 / (t + 2.0);
        }
    } else if (w > 0x3fd058ae) { /* |x| > log(5/3)/2 */
        t = expm1_kernel(2.0 * x);
        t = t / (t + 2.0);
    } else if (w >= 0x00100000) { /* normal */
        t = expm1_kernel(-2.0 * x);
        t = -t / (t + 2.0);
    } else {
        t = x; /* subnormal */
    }
    return negative ? -t : t;
}

/* ------------------------------------------------------------------ */
/* atan, atan2, asin (msun s_atan.c, e_atan2.c, e_asin.c).             */

static const double PI = 0x1.921fb54442d18p+1;
/* π − PI: the part of π a double misses. */
static const double PI_LO = 0x1.1a62633145c07p-53;
static const double PIO2_HI = 0x1.921fb54442d18p+0;
static const double PIO2_LO = 0x1.1a62633145c07p-54;

/* atan(x): reduced to one of four intervals around atan(0.5), atan(1),
 * atan(1.5), atan(∞), then an odd polynomial of degree 23 in two halves. */
static double atan_kernel(double x)
{
    static const double ATAN_HI[4] = {
        0x1.dac670561bb4fp-2, 0x1.921fb54442d18p-1,
        0x1.f730bd281f69bp-1, 0x1.921fb54442d18p+0,
    };
    static const double ATAN_LO[4] = {
        0x1.a2b7f222f65e2p-56, 0x1.1a62633145c07p-55,
        0x1.007887af0cbbdp-56, 0x1.1a62633145c07p-54,
    };
    static const double AT[11] = {
        0x1.555555555550dp-2, -0x1.999999998ebc4p-3, 0x1.24924920083ffp-3,
        -0x1.c71c6fe231671p-4, 0x1.745cdc54c206ep-4, -0x1.3b0f2af749a6dp-4,
        0x1.10d66a0d03d51p-4, -0x1.dde2d52defd9ap-5, 0x1.97b4b24760debp-5,
        -0x1.2b4442c6a6c2fp-5, 0x1.0ad3ae322da11p-6,
    };
    uint32_t ix = high_word(x);
    uint32_t sign = ix >> 31;
    int id;
    ix &= 0x7fffffff;
    if (ix >= 0x44100000) { /* |x| >= 2^66, or NaN */
        if (is_nan(x)) {
            return x;
        }
        double z = ATAN_HI[3] + 0x1p-120;
        return sign ? -z : z;
    }
    if (ix < 0x3fdc0000) { /* |x| < 0.4375 */
        if (ix < 0x3e400000) { /* |x| < 2^-27 */
            return x;
        }
        id = -1;
    } else {
        x = fsmc_abs(x);
        if (ix < 0x3ff30000) { /* |x| < 1.1875 */
            if (ix < 0x3fe60000) { /* 7/16 <= |x| < 11/16 */
                id = 0;
                x = (2.0 * x - 1.0) / (2.0 + x);
            } else { /* 11/16 <= |x| < 19/16 */
                id = 1;
                x = (x - 1.0) / (x + 1.0);
            }
        } else if (ix < 0x40038000) { /* |x| < 2.4375 */
            id = 2;
            x = (x - 1.5) / (1.0 + 1.5 * x);
        } else { /* 2.4375 <= |x| < 2^66 */
            id = 3;
            x = -1.0 / x;
        }
    }
    double z = x * x;
    double w = z * z;
    double s1 = z * (AT[0] + w * (AT[2] + w * (AT[4] + w * (AT[6] + w * (AT[8] + w * AT[10])))));
    double s2 = w * (AT[1] + w * (AT[3] + w * (AT[5] + w * (AT[7] + w * AT[9]))));
    if (id < 0) {
        return x - x * (s1 + s2);
    }
    z = ATAN_HI[id] - (x * (s1 + s2) - ATAN_LO[id] - x);
    return sign ? -z : z;
}

/* atan2 by quadrant, every special case of msun's e_atan2.c. */
static double atan2_full(double y, double x)
{
    if (is_nan(x) || is_nan(y)) {
        return x + y;
    }
    uint64_t ux = to_bits(x), uy = to_bits(y);
    uint32_t ix = (uint32_t)(ux >> 32), lx = (uint32_t)ux;
    uint32_t iy = (uint32_t)(uy >> 32), ly = (uint32_t)uy;
    if (((ix - 0x3ff00000) | lx) == 0) { /* x = 1 */
        return atan_kernel(y);
    }
    uint32_t m = ((iy >> 31) & 1) | ((ix >> 30) & 2); /* 2 sign(x) + sign(y) */
    ix &= 0x7fffffff;
    iy &= 0x7fffffff;
    if ((iy | ly) == 0) { /* y = ±0 */
        switch (m) {
        case 0:
        case 1:
            return y;
        case 2:
            return PI;
        default:
            return -PI;
        }
    }
    if ((ix | lx) == 0) { /* x = ±0 */
        return (m & 1) ? -PI / 2.0 : PI / 2.0;
    }
    if (ix == 0x7ff00000) { /* x = ±∞ */
        if (iy == 0x7ff00000) {
            switch (m) {
            case 0:
                return PI / 4.0;
            case 1:
                return -PI / 4.0;
            case 2:
                return 3.0 * PI / 4.0;
            default:
                return -3.0 * PI / 4.0;
            }
        }
        switch (m) {
        case 0:
            return 0.0;
        case 1:
            return -0.0;
        case 2:
            return PI;
        default:
            return -PI;
        }
    }
    if (ix + (64u << 20) < iy || iy == 0x7ff00000) { /* |y/x| > 2^64 */
        return (m & 1) ? -PI / 2.0 : PI / 2.0;
    }
    double z;
    if ((m & 2) && iy + (64u << 20) < ix) { /* |y/x| < 2^-64, x < 0 */
        z = 0.0;
    } else {
        z = atan_kernel(fsmc_abs(y / x));
    }
    switch (m) {
    case 0:
        return z;
    case 1:
        return -z;
    case 2:
        return PI - (z - PI_LO);
    default:
        return (z - PI_LO) - PI;
    }
}

/* As fsmc_runtime::math::atan2: the usual case (|y/x| within 2^±60, so
 * neither input is 0, ∞ or NaN) goes straight to atan(|y/x|) and the
 * quadrant, the path atan2_full takes for those inputs; every other input
 * is atan2_full. */
double fsmc_atan2(double y, double x)
{
    const double big = 0x1p60;
    const double small = 0x1p-60;
    double q = fsmc_abs(y / x);
    if (q < big && q > small) {
        double z = atan_kernel(q);
        if (x < 0.0) {
            return y < 0.0 ? (z - PI_LO) - PI : PI - (z - PI_LO);
        }
        return y < 0.0 ? -z : z;
    }
    return atan2_full(y, x);
}

/* asin: for |x| < 0.5, x + x R(x²) with a rational R of degree 6/4; above,
 * from asin x = π/2 − 2 asin(sqrt((1 − |x|)/2)) with sqrt split in two. */
static double asin_rational(double z)
{
    static const double PS0 = 0x1.5555555555555p-3;
    static const double PS1 = -0x1.4d61203eb6f7dp-2;
    static const double PS2 = 0x1.9c1550e884455p-3;
    static const double PS3 = -0x1.48228b5688f3bp-5;
    static const double PS4 = 0x1.9efe07501b288p-11;
    static const double PS5 = 0x1.23de10dfdf709p-15;
    static const double QS1 = -0x1.33a271c8a2d4bp+1;
    static const double QS2 = 0x1.02ae59c598ac8p+1;
    static const double QS3 = -0x1.6066c1b8d0159p-1;
    static const double QS4 = 0x1.3b8c5b12e9282p-4;
    double p = z * (PS0 + z * (PS1 + z * (PS2 + z * (PS3 + z * (PS4 + z * PS5)))));
    double q = 1.0 + z * (QS1 + z * (QS2 + z * (QS3 + z * QS4)));
    return p / q;
}

double fsmc_asin(double x)
{
    uint32_t hx = high_word(x);
    uint32_t ix = hx & 0x7fffffff;
    if (ix >= 0x3ff00000) { /* |x| >= 1, or NaN */
        uint32_t lx = (uint32_t)to_bits(x);
        if (((ix - 0x3ff00000) | lx) == 0) {
            return x * PIO2_HI + 0x1p-120;
        }
        return 0.0 / (x - x);
    }
    if (ix < 0x3fe00000) { /* |x| < 0.5 */
        if (ix >= 0x00100000 && ix < 0x3e500000) {
            return x;
        }
        return x + x * asin_rational(x * x);
    }
    double z = (1.0 - fsmc_abs(x)) * 0.5;
    double s = fsmc_sqrt(z);
    double r = asin_rational(z);
    if (ix >= 0x3fef3333) { /* |x| > 0.975 */
        x = PIO2_HI - (2.0 * (s + s * r) - PIO2_LO);
    } else {
        /* f + c = sqrt(z), f with its low word cleared */
        double f = from_bits(to_bits(s) & 0xffffffff00000000u);
        double c = (z - f * f) / (s + f);
        x = 0.5 * PIO2_HI - (2.0 * s * r - (PIO2_LO - 2.0 * c) - (0.5 * PIO2_HI - 2.0 * f));
    }
    return (hx >> 31) ? -x : x;
}

/* ------------------------------------------------------------------ */
/* sin and cos (msun k_sin.c, k_cos.c, e_rem_pio2.c, s_sin.c, s_cos.c). */

/* sin on [−π/4, π/4] of x + y (y the tail of a reduced argument; used
 * when `has_tail`), an odd polynomial of degree 13. */
static double sin_kernel(double x, double y, bool has_tail)
{
    static const double S1 = -0x1.5555555555549p-3;
    static const double S2 = 0x1.111111110f8a6p-7;
    static const double S3 = -0x1.a01a019c161d5p-13;
    static const double S4 = 0x1.71de357b1fe7dp-19;
    static const double S5 = -0x1.ae5e68a2b9cebp-26;
    static const double S6 = 0x1.5d93a5acfd57cp-33;
    double z = x * x;
    double w = z * z;
    double r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    double v = z * x;
    if (!has_tail) {
        return x + v * (S1 + z * r);
    }
    return x - ((z * (0.5 * y - v * r) - y) - v * S1);
}

/* cos on [−π/4, π/4] of x + y, an even polynomial of degree 14 with the
 * leading 1 − x²/2 added in two parts for accuracy. */
static double cos_kernel(double x, double y)
{
    static const double C1 = 0x1.555555555554cp-5;
    static const double C2 = -0x1.6c16c16c15177p-10;
    static const double C3 = 0x1.a01a019cb1590p-16;
    static const double C4 = -0x1.27e4f809c52adp-22;
    static const double C5 = 0x1.1ee9ebdb4b1c4p-29;
    static const double C6 = -0x1.8fae9be8838d4p-37;
    double z = x * x;
    double w = z * z;
    double r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    double hz = 0.5 * z;
    w = 1.0 - hz;
    return w + (((1.0 - w) - hz) + (z * r - x * y));
}

/* π/2 in four pieces: PIO2_1 (33 bits) + PIO2_2 (33 bits) + PIO2_3, each
 * with its tail PIO2_nT, so n PIO2_k is exact for |n| < 2^20. */
static const double INV_PIO2 = 0x1.45f306dc9c883p-1;
static const double PIO2_1 = 0x1.921fb544p+0;
static const double PIO2_1T = 0x1.0b4611a626331p-34;
static const double PIO2_2 = 0x1.0b4611a6p-34;
static const double PIO2_2T = 0x1.3198a2e037073p-69;
static const double PIO2_3 = 0x1.3198a2ep-69;
static const double PIO2_3T = 0x1.b839a252049c1p-104;

/* x − n π/2 = y0 + y1 for n = rint(x 2/π), in up to three rounds of
 * Cody–Waite reduction until the result is free of cancellation. */
static int reduce_medium(double x, uint32_t ix, double *y0, double *y1)
{
    const double to_int = 0x1.8p52;
    double fn = x * INV_PIO2 + to_int - to_int;
    int n = (int)fn;
    double r = x - fn * PIO2_1;
    double w = fn * PIO2_1T;
    double y = r - w;
    int ex = (int)(ix >> 20);
    int ey = (int)((to_bits(y) >> 52) & 0x7ff);
    if (ex - ey > 16) {
        double t = r;
        w = fn * PIO2_2;
        r = t - w;
        w = fn * PIO2_2T - ((t - r) - w);
        y = r - w;
        ey = (int)((to_bits(y) >> 52) & 0x7ff);
        if (ex - ey > 49) {
            t = r;
            w = fn * PIO2_3;
            r = t - w;
            w = fn * PIO2_3T - ((t - r) - w);
            y = r - w;
        }
    }
    *y0 = y;
    *y1 = (r - y) - w;
    return n;
}

static int reduce_large(double x, double *y0, double *y1);

/* One multiple k of π/2 subtracted in one round (|x| near k π/2, k ≤ 4). */
static int reduce_small(double x, int k, double *y0, double *y1)
{
    double hi = k * PIO2_1, lo = k * PIO2_1T;
    double z;
    if (x >= 0.0) {
        z = x - hi;
        *y0 = z - lo;
        *y1 = (z - *y0) - lo;
        return k;
    }
    z = x + hi;
    *y0 = z + lo;
    *y1 = (z - *y0) + lo;
    return -k;
}

/* x − n π/2 = y0 + y1, |y0| <= π/4 (about); returns n. */
static int reduce_pio2(double x, double *y0, double *y1)
{
    uint32_t ix = high_word(x) & 0x7fffffff;
    if (ix <= 0x400f6a7a) { /* |x| <= 5π/4 */
        if ((ix & 0xfffff) == 0x921fb) { /* |x| near π/2 or π */
            return reduce_medium(x, ix, y0, y1);
        }
        return reduce_small(x, ix <= 0x4002d97c ? 1 : 2, y0, y1);
    }
    if (ix <= 0x401c463b) { /* |x| <= 9π/4 */
        if (ix <= 0x4015fdbc) { /* |x| <= 7π/4 */
            if (ix == 0x4012d97c) { /* |x| near 3π/2 */
                return reduce_medium(x, ix, y0, y1);
            }
            return reduce_small(x, 3, y0, y1);
        }
        if (ix == 0x401921fb) { /* |x| near 2π */
            return reduce_medium(x, ix, y0, y1);
        }
        return reduce_small(x, 4, y0, y1);
    }
    if (ix < 0x413921fb) { /* |x| < 2^20 π/2 */
        return reduce_medium(x, ix, y0, y1);
    }
    if (ix >= 0x7ff00000) { /* ∞ or NaN */
        *y0 = *y1 = x - x;
        return 0;
    }
    return reduce_large(x, y0, y1);
}

double fsmc_sin(double x)
{
    uint32_t ix = high_word(x) & 0x7fffffff;
    double y0, y1;
    if (ix <= 0x3fe921fb) { /* |x| <= π/4 */
        if (ix < 0x3e500000) { /* |x| < 2^-26 */
            return x;
        }
        return sin_kernel(x, 0.0, false);
    }
    if (ix >= 0x7ff00000) {
        return x - x;
    }
    switch (reduce_pio2(x, &y0, &y1) & 3) {
    case 0:
        return sin_kernel(y0, y1, true);
    case 1:
        return cos_kernel(y0, y1);
    case 2:
        return -sin_kernel(y0, y1, true);
    default:
        return -cos_kernel(y0, y1);
    }
}

double fsmc_cos(double x)
{
    uint32_t ix = high_word(x) & 0x7fffffff;
    double y0, y1;
    if (ix <= 0x3fe921fb) { /* |x| <= π/4 */
        if (ix < 0x3e46a09e) { /* |x| < 2^-27 √2 */
            return 1.0;
        }
        return cos_kernel(x, 0.0);
    }
    if (ix >= 0x7ff00000) {
        return x - x;
    }
    switch (reduce_pio2(x, &y0, &y1) & 3) {
    case 0:
        return cos_kernel(y0, y1);
    case 1:
        return -sin_kernel(y0, y1, true);
    case 2:
        return -cos_kernel(y0, y1);
    default:
        return sin_kernel(y0, y1, true);
    }
}

/* msun's sincos: both kernels on one reduction. */
static void sin_cos_reduced(double x, double *s, double *c)
{
    uint32_t ix = high_word(x) & 0x7fffffff;
    double y0, y1;
    if (ix <= 0x3fe921fb) { /* |x| <= π/4 */
        if (ix < 0x3e46a09e) { /* |x| < 2^-27 √2 */
            *s = x;
            *c = 1.0;
            return;
        }
        *s = sin_kernel(x, 0.0, false);
        *c = cos_kernel(x, 0.0);
        return;
    }
    if (ix >= 0x7ff00000) {
        *s = *c = x - x;
        return;
    }
    int n = reduce_pio2(x, &y0, &y1);
    double sn = sin_kernel(y0, y1, true);
    double cn = cos_kernel(y0, y1);
    switch (n & 3) {
    case 0:
        *s = sn;
        *c = cn;
        break;
    case 1:
        *s = cn;
        *c = -sn;
        break;
    case 2:
        *s = -sn;
        *c = -cn;
        break;
    default:
        *s = -cn;
        *c = sn;
        break;
    }
}

/* As fsmc_runtime::math::sin_cos: for 0 < |x| <= π/4 two polynomials of
 * degree 13 and 14 (Chebyshev fits on x² ∈ [0, (π/4)²]; coefficients as
 * in the Rust runtime), paired in powers of x⁴; else msun's sincos. */
void fsmc_sin_cos(double x, double *s, double *c)
{
    static const double S3 = -0.16666666666666666;
    static const double S5 = 0.008333333333330948;
    static const double S7 = -0.00019841269836758574;
    static const double S9 = 2.755731610255244e-06;
    static const double S11 = -2.5051131845003624e-08;
    static const double S13 = 1.5918129294866608e-10;
    static const double C4 = 0.041666666666666664;
    static const double C6 = -0.0013888888888887398;
    static const double C8 = 2.480158729876569e-05;
    static const double C10 = -2.7557317271729793e-07;
    static const double C12 = 2.08761462684032e-09;
    static const double C14 = -1.1382632425521717e-11;
    const uint64_t pi_4_bits = 0x3fe921fb54442d18u;
    uint64_t mag = to_bits(x) & ~SIGN_BIT;
    if (mag - 1 < pi_4_bits) { /* 0 < |x| <= π/4 (0 wraps to the top) */
        double z = x * x;
        double z2 = z * z;
        double p = (S3 + z * S5) + z2 * ((S7 + z * S9) + z2 * (S11 + z * S13));
        double q = (-0.5 + z * C4) + z2 * ((C6 + z * C8) + z2 * ((C10 + z * C12) + z2 * C14));
        *s = x + x * z * p;
        *c = 1.0 + z * q;
    } else if (x == 0.0) {
        *s = x; /* sin(±0) = ±0 */
        *c = 1.0;
    } else {
        sin_cos_reduced(x, s, c);
    }
}

/* Wrap an angle to (−π, π], as fsmc_runtime::math::wrap_pi. */
double fsmc_wrap_pi(double x)
{
    const double two_pi = 2.0 * PI;
    if (x > -PI && x <= PI) {
        return x;
    }
    double y = x - two_pi * floor_exact((x + PI) / two_pi);
    if (y <= -PI) {
        y += two_pi;
    }
    return y;
}

/* ------------------------------------------------------------------ */
/* Fuzzy kernels (fsmc_runtime::fuzzy; docs/model.md §3.7).            */

/* Layout of a closed-form table: [n, deg P, deg Q], n + 1 knots, n + 1
 * values, n + 1 pieces of 8 coefficients (fsmc_runtime::fuzzy::closed_form). */
enum { CLOSED_FORM_HEADER = 3, CLOSED_FORM_COEFFS = 8 };

/* Layouts of the two-input tables (fsmc_runtime::fuzzy::{bilinear,
 * rule_cells}): header lengths, numbers per term slot, most rules fired
 * at once in a cell. */
enum {
    BILINEAR_HEADER = 2,
    RULE_CELLS_HEADER = 11,
    RULE_CELLS_SLOT = 4,
    RULE_CELLS_MAX_FIRED = 16,
    RULE_CELLS_PARTITION_TERMS = 16
};

/* The fuzzy kernels are written once, for a float type T, the suffix S
 * of their names and T's −∞; instantiated for double and for float below.
 * Each performs the same IEEE operations in either type (+ − × ÷ and
 * comparisons only), as the generic kernels of fsmc_runtime::fuzzy. */
#define FSMC_FUZZY_KERNELS(T, S, MINUS_INFINITY) \
static T membership##S(T x, const T t[3])                                             \
{                                                                                     \
    T a = t[0], b = t[1], c = t[2];                                                   \
    if (x == b) {                                                                     \
        return (T)1.0;                                                                \
    } else if (x > a && x < b) {                                                      \
        return (x - a) / (b - a);                                                     \
    } else if (x > b && x < c) {                                                      \
        return (c - x) / (c - b);                                                     \
    }                                                                                 \
    return (T)0.0;                                                                    \
}                                                                                     \
                                                                                      \
T fsmc_center_of_average##S(T x, const T (*input)[3], size_t n_input,                 \
                              const T *peaks, size_t n_peaks)                         \
{                                                                                     \
    T num = (T)0.0, den = (T)0.0;                                                     \
    size_t n = n_input < n_peaks ? n_input : n_peaks;                                 \
    for (size_t i = 0; i < n; i++) {                                                  \
        T mu = membership##S(x, input[i]);                                            \
        if (mu > (T)0.0) {                                                            \
            num += peaks[i] * mu;                                                     \
            den += mu;                                                                \
        }                                                                             \
    }                                                                                 \
    return den > (T)0.0 ? num / den : (T)0.0;                                         \
}                                                                                     \
                                                                                      \
T fsmc_piecewise_linear##S(T x, const T *knots, size_t n_knots,                       \
                             const T *values, size_t n_values,                        \
                             const T *slopes, size_t n_slopes)                        \
{                                                                                     \
    size_t n = n_knots < n_values ? n_knots : n_values;                               \
    if (n == 0) {                                                                     \
        return (T)0.0;                                                                \
    }                                                                                 \
    if (x <= knots[0]) {                                                              \
        return values[0];                                                             \
    }                                                                                 \
    if (x >= knots[n - 1]) {                                                          \
        return values[n - 1];                                                         \
    }                                                                                 \
    size_t i = 0;                                                                     \
    while (i + 2 < n && x > knots[i + 1]) {                                           \
        i++;                                                                          \
    }                                                                                 \
    if (i >= n_slopes) {                                                              \
        return values[i];                                                             \
    }                                                                                 \
    T lo = knots[i], hi = knots[i + 1];                                               \
    if (x - lo <= hi - x) {                                                           \
        return values[i] + (x - lo) * slopes[i];                                      \
    }                                                                                 \
    return values[i + 1] - (hi - x) * slopes[i];                                      \
}                                                                                     \
                                                                                      \
/* A table entry read as a count, saturating as Rust's `as usize` does. */            \
static size_t table_count##S(T v)                                                     \
{                                                                                     \
    if (!(v >= (T)1.0)) {                                                             \
        return 0;                                                                     \
    }                                                                                 \
    if (v >= (T)1e9) {                                                                 \
        return 1000000000u;                                                           \
    }                                                                                 \
    return (size_t)v;                                                                 \
}                                                                                     \
                                                                                      \
T fsmc_closed_form##S(T x, const T *table, size_t n_table)                            \
{                                                                                     \
    if (n_table < CLOSED_FORM_HEADER) {                                               \
        return (T)0.0;                                                                \
    }                                                                                 \
    size_t n = table_count##S(table[0]);                                              \
    size_t deg_p = table_count##S(table[1]), deg_q = table_count##S(table[2]);        \
    size_t knots_at = CLOSED_FORM_HEADER;                                             \
    size_t values_at = knots_at + n + 1;                                              \
    size_t coeffs_at = values_at + n + 1;                                             \
    if (n_table != coeffs_at + (n + 1) * CLOSED_FORM_COEFFS) {                        \
        return (T)0.0;                                                                \
    }                                                                                 \
    const T *knots = table + knots_at;                                                \
    size_t k = 0, len = n + 1;                                                        \
    while (len > 1) {                                                                 \
        size_t half = len / 2;                                                        \
        k = x >= knots[k + half] ? k + half : k;                                      \
        len -= half;                                                                  \
    }                                                                                 \
    const T *c = table + coeffs_at + k * CLOSED_FORM_COEFFS;                          \
    T t = x - knots[k];                                                               \
    T v;                                                                              \
    if (deg_p <= 1 && deg_q <= 1) {                                                   \
        v = (c[0] + t * c[1]) / (c[4] + t * c[5]);                                    \
    } else {                                                                          \
        T p = c[0] + t * (c[1] + t * (c[2] + t * c[3]));                              \
        T q = c[4] + t * (c[5] + t * c[6]);                                           \
        v = p / q;                                                                    \
    }                                                                                 \
    return x == knots[k] ? table[values_at + k] : v;                                  \
}                                                                                     \
                                                                                      \
/* The knots of min(h, tri(t)): where it leaves 0, reaches h, leaves h and            \
 * returns to 0. */                                                                   \
static void clip_knots##S(const T t[3], T h, T k[4])                                  \
{                                                                                     \
    k[0] = t[0];                                                                      \
    k[1] = t[0] + h * (t[1] - t[0]);                                                  \
    k[2] = t[2] - h * (t[2] - t[1]);                                                  \
    k[3] = t[2];                                                                      \
}                                                                                     \
                                                                                      \
/* Value and slope at y of the piece of min(h, tri(t)) holding on the                 \
 * knot-free interval around mid. */                                                  \
static void clipped_line##S(const T t[3], T h, T mid, T y,                            \
                         T *value, T *slope)                                          \
{                                                                                     \
    T k[4];                                                                           \
    clip_knots##S(t, h, k);                                                           \
    if (mid <= k[0] || mid >= k[3]) {                                                 \
        *value = (T)0.0;                                                              \
        *slope = (T)0.0;                                                              \
    } else if (mid < k[1]) {                                                          \
        *value = (y - t[0]) / (t[1] - t[0]);                                          \
        *slope = (T)1.0 / (t[1] - t[0]);                                              \
    } else if (mid > k[2]) {                                                          \
        *value = (t[2] - y) / (t[2] - t[1]);                                          \
        *slope = -(T)1.0 / (t[2] - t[1]);                                             \
    } else {                                                                          \
        *value = h;                                                                   \
        *slope = (T)0.0;                                                              \
    }                                                                                 \
}                                                                                     \
                                                                                      \
/* Exact centroid over [lo, hi] of the max of the clipped consequents                 \
 * (eq. (T)4.51), integrated in closed form between breakpoints: the sweep of         \
 * fsmc_runtime::fuzzy::centroid_parts, with each fired rule's strength               \
 * recomputed where it is needed (the Rust `Lazy` form; the same values in            \
 * the same order as its stack-held form, so the same bits). */                       \
T fsmc_centroid##S(T x, const T (*input)[3], size_t n_input,                          \
                     const T (*consequents)[3], size_t n_consequents,                 \
                     T lo, T hi)                                                      \
{                                                                                     \
    const T minus_infinity = MINUS_INFINITY;                                          \
    size_t n = n_input;                                                               \
    size_t rules = n_input < n_consequents ? n_input : n_consequents;                 \
    T area = (T)0.0, moment = (T)0.0, pos = lo;                                       \
    /* Every knot ends one outer interval: at most 4n + 1 of them. */                 \
    size_t max_outer = 4 * n + 2, outer = 0;                                          \
    while (pos < hi && outer < max_outer) {                                           \
        outer++;                                                                      \
        /* The next knot of any clipped triangle after pos. */                        \
        T next = hi;                                                                  \
        for (size_t i = 0; i < rules; i++) {                                          \
            T h = membership##S(x, input[i]);                                         \
            if (h > (T)0.0) {                                                         \
                T k[4];                                                               \
                clip_knots##S(consequents[i], h, k);                                  \
                for (int j = 0; j < 4; j++) {                                         \
                    if (k[j] > pos && k[j] < next) {                                  \
                        next = k[j];                                                  \
                    }                                                                 \
                }                                                                     \
            }                                                                         \
        }                                                                             \
        T mid = (T)0.5 * (pos + next);                                                \
        /* On (pos, next) each clipped triangle is one line; sweep the upper          \
         * envelope: the highest line at y (ties: the steepest) until a               \
         * steeper one overtakes it. */                                               \
        T y = pos;                                                                    \
        size_t inner = 0;                                                             \
        while (y < next) {                                                            \
            inner++;                                                                  \
            T v0 = minus_infinity, m0 = minus_infinity;                               \
            for (size_t i = 0; i < rules; i++) {                                      \
                T h = membership##S(x, input[i]);                                     \
                if (h > (T)0.0) {                                                     \
                    T v, m;                                                           \
                    clipped_line##S(consequents[i], h, mid, y, &v, &m);               \
                    if (v > v0 || (v == v0 && m > m0)) {                              \
                        v0 = v;                                                       \
                        m0 = m;                                                       \
                    }                                                                 \
                }                                                                     \
            }                                                                         \
            if (v0 == minus_infinity) {                                               \
                v0 = (T)0.0;                                                          \
                m0 = (T)0.0;                                                          \
            }                                                                         \
            /* A steeper line meeting the active one at y (up to rounding,            \
             * or NaN) takes over now; slopes only grow, so this settles              \
             * within n rounds. */                                                    \
            for (size_t round = 0; round < n; round++) {                              \
                bool switched = false;                                                \
                for (size_t i = 0; i < rules; i++) {                                  \
                    T h = membership##S(x, input[i]);                                 \
                    if (h > (T)0.0) {                                                 \
                        T v, m;                                                       \
                        clipped_line##S(consequents[i], h, mid, y, &v, &m);           \
                        if (m > m0 && !(y + (v0 - v) / (m - m0) > y)) {               \
                            v0 = v;                                                   \
                            m0 = m;                                                   \
                            switched = true;                                          \
                        }                                                             \
                    }                                                                 \
                }                                                                     \
                if (!switched) {                                                      \
                    break;                                                            \
                }                                                                     \
            }                                                                         \
            T z = next;                                                               \
            if (inner <= max_outer) {                                                 \
                for (size_t i = 0; i < rules; i++) {                                  \
                    T h = membership##S(x, input[i]);                                 \
                    if (h > (T)0.0) {                                                 \
                        T v, m;                                                       \
                        clipped_line##S(consequents[i], h, mid, y, &v, &m);           \
                        if (m > m0) {                                                 \
                            T cross = y + (v0 - v) / (m - m0);                        \
                            if (cross > y && cross < z) {                             \
                                z = cross;                                            \
                            }                                                         \
                        }                                                             \
                    }                                                                 \
                }                                                                     \
            }                                                                         \
            T v1 = v0 + m0 * (z - y);                                                 \
            T w = z - y;                                                              \
            /* Exact for a linear μ: trapezoid for the area, Simpson for y μ. */      \
            area += (T)0.5 * w * (v0 + v1);                                           \
            moment += w / (T)6.0 * (y * ((T)2.0 * v0 + v1) + z * (v0 + (T)2.0 * v1)); \
            y = z;                                                                    \
        }                                                                             \
        pos = next;                                                                   \
    }                                                                                 \
    return area > (T)0.0 ? moment / area : (T)0.0;                                    \
}                                                                                     \
                                                                                      \
/* The largest k < len with knots[k] <= x (0 below knots[0] and for NaN):             \
 * the branch-free binary search of fsmc_runtime::fuzzy::cell_of. */                  \
static size_t cell_of##S(T x, const T *knots, size_t len)                             \
{                                                                                     \
    size_t k = 0;                                                                     \
    while (len > 1) {                                                                 \
        size_t half = len / 2;                                                        \
        k = x >= knots[k + half] ? k + half : k;                                      \
        len -= half;                                                                  \
    }                                                                                 \
    return k;                                                                         \
}                                                                                     \
                                                                                      \
/* fsmc_runtime::fuzzy::bilinear: product AND and centre of average over              \
 * complementary partitions, bilinear in the cell of (x, y). Layout: [n, m],          \
 * n peaks of s, m of ds, n - 1 and m - 1 inverse widths, 4 coefficients per          \
 * cell. */                                                                           \
T fsmc_bilinear##S(T x, T y, const T *table, size_t n_table)                          \
{                                                                                     \
    if (n_table < BILINEAR_HEADER) {                                                  \
        return (T)0.0;                                                                \
    }                                                                                 \
    size_t n = table_count##S(table[0]), m = table_count##S(table[1]);                \
    if (n < 2 || m < 2 || n > n_table || m > n_table) {                               \
        return (T)0.0;                                                                \
    }                                                                                 \
    size_t xs_at = BILINEAR_HEADER, ys_at = xs_at + n;                                \
    size_t ix_at = ys_at + m, iy_at = ix_at + n - 1, cells_at = iy_at + m - 1;        \
    if (n_table != cells_at + 4 * (n - 1) * (m - 1)) {                                \
        return (T)0.0;                                                                \
    }                                                                                 \
    size_t i = cell_of##S(x, table + xs_at, n - 1);                                   \
    size_t j = cell_of##S(y, table + ys_at, m - 1);                                   \
    T p = fsmc_clamp##S((x - table[xs_at + i]) * table[ix_at + i], (T)0.0, (T)1.0);   \
    T q = fsmc_clamp##S((y - table[ys_at + j]) * table[iy_at + j], (T)0.0, (T)1.0);   \
    const T *c = table + cells_at + 4 * (i * (m - 1) + j);                            \
    return c[0] + p * c[1] + q * (c[2] + p * c[3]);                                   \
}                                                                                     \
                                                                                      \
/* The exact centroid sweep of fsmc_runtime::fuzzy::sweep over `fired`                \
 * rules of strengths h[k] > 0 and consequents t[k], n the bound of the               \
 * rule base's rules (as the Rust kernel passes it): the same operations in           \
 * the same order as fsmc_centroid, the strengths given. */                           \
static T centroid_of_fired##S(const T *h, const T (*t)[3], size_t fired, size_t n,    \
                              T lo, T hi)                                             \
{                                                                                     \
    const T minus_infinity = MINUS_INFINITY;                                          \
    T area = (T)0.0, moment = (T)0.0, pos = lo;                                       \
    size_t max_outer = 4 * n + 2, outer = 0;                                          \
    while (pos < hi && outer < max_outer) {                                           \
        outer++;                                                                      \
        T next = hi;                                                                  \
        for (size_t i = 0; i < fired; i++) {                                          \
            T k[4];                                                                   \
            clip_knots##S(t[i], h[i], k);                                             \
            for (int j = 0; j < 4; j++) {                                             \
                if (k[j] > pos && k[j] < next) {                                      \
                    next = k[j];                                                      \
                }                                                                     \
            }                                                                         \
        }                                                                             \
        T mid = (T)0.5 * (pos + next);                                                \
        T y = pos;                                                                    \
        size_t inner = 0;                                                             \
        while (y < next) {                                                            \
            inner++;                                                                  \
            T v0 = minus_infinity, m0 = minus_infinity;                               \
            for (size_t i = 0; i < fired; i++) {                                      \
                T v, m;                                                               \
                clipped_line##S(t[i], h[i], mid, y, &v, &m);                          \
                if (v > v0 || (v == v0 && m > m0)) {                                  \
                    v0 = v;                                                           \
                    m0 = m;                                                           \
                }                                                                     \
            }                                                                         \
            if (v0 == minus_infinity) {                                               \
                v0 = (T)0.0;                                                          \
                m0 = (T)0.0;                                                          \
            }                                                                         \
            for (size_t round = 0; round < n; round++) {                              \
                bool switched = false;                                                \
                for (size_t i = 0; i < fired; i++) {                                  \
                    T v, m;                                                           \
                    clipped_line##S(t[i], h[i], mid, y, &v, &m);                      \
                    if (m > m0 && !(y + (v0 - v) / (m - m0) > y)) {                   \
                        v0 = v;                                                       \
                        m0 = m;                                                       \
                        switched = true;                                              \
                    }                                                                 \
                }                                                                     \
                if (!switched) {                                                      \
                    break;                                                            \
                }                                                                     \
            }                                                                         \
            T z = next;                                                               \
            if (inner <= max_outer) {                                                 \
                for (size_t i = 0; i < fired; i++) {                                  \
                    T v, m;                                                           \
                    clipped_line##S(t[i], h[i], mid, y, &v, &m);                      \
                    if (m > m0) {                                                     \
                        T cross = y + (v0 - v) / (m - m0);                            \
                        if (cross > y && cross < z) {                                 \
                            z = cross;                                                \
                        }                                                             \
                    }                                                                 \
                }                                                                     \
            }                                                                         \
            T v1 = v0 + m0 * (z - y);                                                 \
            T w = z - y;                                                              \
            area += (T)0.5 * w * (v0 + v1);                                           \
            moment += w / (T)6.0 * (y * ((T)2.0 * v0 + v1) + z * (v0 + (T)2.0 * v1)); \
            y = z;                                                                    \
        }                                                                             \
        pos = next;                                                                   \
    }                                                                                 \
    return area > (T)0.0 ? moment / area : (T)0.0;                                    \
}                                                                                     \
                                                                                      \
/* fsmc_runtime::fuzzy::partition_between: adds to (area, 6 moment) the               \
 * interval [p, q] between adjacent peaks of a complementary output                   \
 * partition, the left term clipped at a, the right one at b. */                      \
static void partition_between##S(T *area, T *moment6, T p, T q, T a, T b)             \
{                                                                                     \
    T three = (T)3.0;                                                                 \
    T w = q - p;                                                                      \
    T m = b < a ? b : a;                                                              \
    if (m > (T)0.5) {                                                                 \
        m = (T)0.5;                                                                   \
    }                                                                                 \
    T a2 = a * a, b2 = b * b, mm = m * ((T)1.0 - m);                                  \
    T i0 = (a - (T)0.5 * a2) + (b - (T)0.5 * b2) - mm;                                \
    T i1 = three * (a - a2) + a2 * a + (three * b - b2 * b) - three * mm;             \
    *area += w * i0;                                                                  \
    *moment6 += w * ((T)6.0 * p * i0 + w * i1);                                       \
}                                                                                     \
                                                                                      \
/* fsmc_runtime::fuzzy::partition_ramp: adds to (area, 6 moment) the ramp             \
 * from foot (membership 0) to peak (1) clipped at h, cut at cut. */                  \
static void partition_ramp##S(T *area, T *moment6, T h, T foot, T peak, T cut)        \
{                                                                                     \
    T three = (T)3.0;                                                                 \
    T d = peak - foot;                                                                \
    T tc = (cut - foot) / d;                                                          \
    if (!(tc > (T)0.0)) {                                                             \
        tc = (T)0.0;                                                                  \
    }                                                                                 \
    T c = tc < h ? tc : h;                                                            \
    T j0 = (h - (T)0.5 * (h * h)) - ((T)0.5 * (c * c) + h * (tc - c));                \
    T j1 = (three * h - h * h * h) - ((T)2.0 * (c * c * c) + three * h * (tc * tc - c * c));\
    T width = d < (T)0.0 ? -d : d;                                                    \
    *area += width * j0;                                                              \
    *moment6 += width * ((T)6.0 * foot * j0 + d * j1);                                \
}                                                                                     \
                                                                                      \
/* fsmc_runtime::fuzzy::rule_cells_partition: the centroid of the clipped             \
 * output terms when they are a complementary triangular partition, in                \
 * closed form (the derivation is in the Rust kernel's docs); out[r] the              \
 * consequent of fired rule r, w[r] its strength. */                                  \
static T partition_centroid##S(const size_t *out, const T *w, size_t fired,           \
                               const T *terms, size_t n, T lo, T hi)                  \
{                                                                                     \
    if (n > RULE_CELLS_PARTITION_TERMS || fired == 0) {                               \
        return (T)0.0;                                                                \
    }                                                                                 \
    T hs[RULE_CELLS_PARTITION_TERMS] = { (T)0.0 };                                    \
    size_t first = n, last = 0;                                                       \
    for (size_t r = 0; r < fired; r++) {                                              \
        size_t o = out[r];                                                            \
        if (w[r] > hs[o]) {                                                           \
            hs[o] = w[r];                                                             \
        }                                                                             \
        first = o < first ? o : first;                                                \
        last = o > last ? o : last;                                                   \
    }                                                                                 \
    T area = (T)0.0, moment6 = (T)0.0;                                                \
    if (first == 0 && lo < terms[1] && terms[0] < terms[1]) {                         \
        partition_ramp##S(&area, &moment6, hs[0], terms[0], terms[1], lo);            \
    }                                                                                 \
    size_t end = last + 1 < n - 1 ? last + 1 : n - 1;                                 \
    for (size_t k = first > 0 ? first - 1 : 0; k < end; k++) {                        \
        partition_between##S(&area, &moment6, terms[3 * k + 1], terms[3 * k + 4], hs[k],\
                             hs[k + 1]);                                              \
    }                                                                                 \
    if (last + 1 == n) {                                                              \
        T b = terms[3 * n - 2], c = terms[3 * n - 1];                                 \
        if (hi > b && c > b) {                                                        \
            partition_ramp##S(&area, &moment6, hs[n - 1], c, b, hi);                  \
        }                                                                             \
    }                                                                                 \
    return area > (T)0.0 ? moment6 / ((T)6.0 * area) : (T)0.0;                        \
}                                                                                     \
/* fsmc_runtime::fuzzy::rule_cells: any two-input rule base, only the rules           \
 * the cell of (x, y) can fire, in row-major rule order (layout in the Rust           \
 * kernel's docs). */                                                                 \
T fsmc_rule_cells##S(T x, T y, const T *table, size_t n_table)                        \
{                                                                                     \
    if (n_table < RULE_CELLS_HEADER) {                                                \
        return (T)0.0;                                                                \
    }                                                                                 \
    size_t cnt[7];                                                                    \
    for (int k = 0; k < 7; k++) {                                                     \
        cnt[k] = table_count##S(table[2 + k]);                                        \
        if (cnt[k] > n_table) {                                                       \
            return (T)0.0;                                                            \
        }                                                                             \
    }                                                                                 \
    size_t n = cnt[0], m = cnt[1], ks = cnt[2], kr = cnt[3];                          \
    size_t terms_s = cnt[4], terms_r = cnt[5], outputs = cnt[6];                      \
    if (n < 2 || m < 2) {                                                             \
        return (T)0.0;                                                                \
    }                                                                                 \
    size_t row_s = 1 + ks * RULE_CELLS_SLOT, row_r = 1 + kr * RULE_CELLS_SLOT;        \
    size_t rules = terms_s * terms_r;                                                 \
    size_t xs_at = RULE_CELLS_HEADER, ys_at = xs_at + n, cs_at = ys_at + m;           \
    size_t cr_at = cs_at + (n - 1) * row_s, cons_at = cr_at + (m - 1) * row_r;        \
    size_t out_at = cons_at + rules;                                                  \
    if (n_table != out_at + 3 * outputs) {                                            \
        return (T)0.0;                                                                \
    }                                                                                 \
    const T *rs = table + cs_at + cell_of##S(x, table + xs_at, n - 1) * row_s;        \
    const T *rr = table + cr_at + cell_of##S(y, table + ys_at, m - 1) * row_r;        \
    size_t used_s = table_count##S(rs[0]), used_r = table_count##S(rr[0]);            \
    used_s = used_s < ks ? used_s : ks;                                               \
    used_r = used_r < kr ? used_r : kr;                                               \
    T strength[RULE_CELLS_MAX_FIRED];                                                 \
    size_t out[RULE_CELLS_MAX_FIRED];                                                 \
    T consequent[RULE_CELLS_MAX_FIRED][3];                                            \
    size_t fired = 0;                                                                 \
    for (size_t a = 0; a < used_s; a++) {                                             \
        const T *sa = rs + 1 + a * RULE_CELLS_SLOT;                                   \
        T mu = membership##S(x, sa + 1);                                              \
        for (size_t b = 0; b < used_r; b++) {                                         \
            const T *sb = rr + 1 + b * RULE_CELLS_SLOT;                               \
            T nu = membership##S(y, sb + 1);                                          \
            T w = table[0] == (T)1.0 ? mu * nu : (nu < mu ? nu : mu);                 \
            if (w > (T)0.0 && fired < RULE_CELLS_MAX_FIRED) {                         \
                size_t rule = table_count##S(sa[0]) * terms_r + table_count##S(sb[0]);\
                if (rule < rules) {                                                   \
                    size_t o = table_count##S(table[cons_at + rule]);                 \
                    if (o < outputs) {                                                \
                        const T *c = table + out_at + 3 * o;                          \
                        strength[fired] = w;                                          \
                        out[fired] = o;                                               \
                        consequent[fired][0] = c[0];                                  \
                        consequent[fired][1] = c[1];                                  \
                        consequent[fired][2] = c[2];                                  \
                        fired++;                                                      \
                    }                                                                 \
                }                                                                     \
            }                                                                         \
        }                                                                             \
    }                                                                                 \
    if (table[1] == (T)2.0) {                                                         \
        return partition_centroid##S(out, strength, fired, table + out_at, outputs,   \
                                     table[9], table[10]);                            \
    }                                                                                 \
    if (table[1] == (T)1.0) {                                                         \
        return centroid_of_fired##S(strength, (const T (*)[3])consequent, fired, rules,\
                                    table[9], table[10]);                             \
    }                                                                                 \
    T num = (T)0.0, den = (T)0.0;                                                     \
    for (size_t k = 0; k < fired; k++) {                                              \
        num += consequent[k][1] * strength[k];                                        \
        den += strength[k];                                                           \
    }                                                                                 \
    return den > (T)0.0 ? num / den : (T)0.0;                                         \
}                                                                                     \
                                                                                      

FSMC_FUZZY_KERNELS(double, , from_bits(0xfff0000000000000u))

/* 2/π in 24-bit chunks, most significant first: bits 24 i + 1 … 24 i + 24
 * of its binary expansion (computed from π by Machin's formula; 66
 * chunks reach every double's exponent). */
static const int32_t TWO_OVER_PI[66] = {
    0xA2F983, 0x6E4E44, 0x1529FC, 0x2757D1, 0xF534DD, 0xC0DB62,
    0x95993C, 0x439041, 0xFE5163, 0xABDEBB, 0xC561B7, 0x246E3A,
    0x424DD2, 0xE00649, 0x2EEA09, 0xD1921C, 0xFE1DEB, 0x1CB129,
    0xA73EE8, 0x8235F5, 0x2EBB44, 0x84E99C, 0x7026B4, 0x5F7E41,
    0x3991D6, 0x398353, 0x39F49C, 0x845F8B, 0xBDF928, 0x3B1FF8,
    0x97FFDE, 0x05980F, 0xEF2F11, 0x8B5A0A, 0x6D1F6D, 0x367ECF,
    0x27CB09, 0xB74F46, 0x3F669E, 0x5FEA2D, 0x7527BA, 0xC7EBE5,
    0xF17B3D, 0x0739F7, 0x8A5292, 0xEA6BFB, 0x5FB11F, 0x8D5D08,
    0x560330, 0x46FC7B, 0x6BABF0, 0xCFBC20, 0x9AF436, 0x1DA9E3,
    0x91615E, 0xE61B08, 0x659985, 0x5F14A0, 0x68408D, 0xFFD880,
    0x4D7327, 0x310606, 0x1556CA, 0x73A8C9, 0x60E27B, 0xC08C6B,
};

/* π/2 in 24-bit pieces: PIO2_CHUNKS[k] holds bits 24 k + 1 … 24 k + 24. */
static const double PIO2_CHUNKS[5] = {
    0x1.921fb4p+0, 0x1.4442dp-24, 0x1.846988p-48, 0x1.8cc516p-72, 0x1.01b838p-96,
};

/* The large-argument reduction of msun's k_rem_pio2.c (Payne and Hanek),
 * for one double in two parts: the 24-bit chunks `tx` of |x| (x = Σ tx[i]
 * 2^(e0 − 24 i)) times just enough chunks of 2/π, the integer part taken
 * mod 8, the fraction converted back to a sum of doubles and multiplied by
 * π/2. Chunks are added until the fraction is not lost to cancellation. */
static int reduce_chunks(const double *tx, int nx, int e0, double *y0, double *y1)
{
    const double two_24 = 0x1p24, two_m24 = 0x1p-24;
    enum { JK = 4, JP = 4 };
    double f[20] = { 0.0 }, fq[20] = { 0.0 }, q[20] = { 0.0 }, fw, z;
    int32_t iq[20] = { 0 };
    int jx = nx - 1, jv = (e0 - 3) / 24, n, ih, jz, i, j, k;
    if (jv < 0) {
        jv = 0;
    }
    int q0 = e0 - 24 * (jv + 1);
    /* f[0 … jx + JK] = TWO_OVER_PI[jv − jx …] (0 before the start) */
    for (i = 0, j = jv - jx; i <= jx + JK; i++, j++) {
        f[i] = j < 0 ? 0.0 : (double)TWO_OVER_PI[j];
    }
    for (i = 0; i <= JK; i++) {
        for (j = 0, fw = 0.0; j <= jx; j++) {
            fw += tx[j] * f[jx + i - j];
        }
        q[i] = fw;
    }
    jz = JK;
    for (;;) {
        /* q[] into 24-bit integers iq[], least significant first */
        for (i = 0, j = jz, z = q[jz]; j > 0; i++, j--) {
            fw = (double)(int32_t)(two_m24 * z);
            iq[i] = (int32_t)(z - two_24 * fw);
            z = q[j - 1] + fw;
        }
        z = scale_by_power_of_two(z, q0);
        z -= 8.0 * floor_exact(z * 0.125); /* the integer part mod 8 */
        n = (int32_t)z;
        z -= n;
        ih = 0;
        if (q0 > 0) { /* iq[jz − 1] holds bits of n */
            i = iq[jz - 1] >> (24 - q0);
            n += i;
            iq[jz - 1] -= i << (24 - q0);
            ih = iq[jz - 1] >> (23 - q0);
        } else if (q0 == 0) {
            ih = iq[jz - 1] >> 23;
        } else if (z >= 0.5) {
            ih = 2;
        }
        if (ih > 0) { /* fraction > 1/2: take 1 − fraction, n + 1 */
            int carry = 0;
            n += 1;
            for (i = 0; i < jz; i++) {
                j = iq[i];
                if (carry == 0) {
                    if (j != 0) {
                        carry = 1;
                        iq[i] = 0x1000000 - j;
                    }
                } else {
                    iq[i] = 0xffffff - j;
                }
            }
            if (q0 == 1) {
                iq[jz - 1] &= 0x7fffff;
            } else if (q0 == 2) {
                iq[jz - 1] &= 0x3fffff;
            }
            if (ih == 2) {
                z = 1.0 - z;
                if (carry != 0) {
                    z -= scale_by_power_of_two(1.0, q0);
                }
            }
        }
        if (z != 0.0) {
            break;
        }
        for (i = jz - 1, j = 0; i >= JK; i--) {
            j |= iq[i];
        }
        if (j != 0) {
            break;
        }
        /* the fraction cancelled: more chunks of 2/π */
        for (k = 1; iq[JK - k] == 0; k++) {
        }
        for (i = jz + 1; i <= jz + k; i++) {
            f[jx + i] = (double)TWO_OVER_PI[jv + i];
            for (j = 0, fw = 0.0; j <= jx; j++) {
                fw += tx[j] * f[jx + i - j];
            }
            q[i] = fw;
        }
        jz += k;
    }
    if (z == 0.0) { /* drop zero chunks */
        jz -= 1;
        q0 -= 24;
        while (iq[jz] == 0) {
            jz--;
            q0 -= 24;
        }
    } else { /* the rest of z as one or two chunks */
        z = scale_by_power_of_two(z, -q0);
        if (z >= two_24) {
            fw = (double)(int32_t)(two_m24 * z);
            iq[jz] = (int32_t)(z - two_24 * fw);
            jz++;
            q0 += 24;
            iq[jz] = (int32_t)fw;
        } else {
            iq[jz] = (int32_t)z;
        }
    }
    /* chunks back to doubles, then times π/2 */
    fw = scale_by_power_of_two(1.0, q0);
    for (i = jz; i >= 0; i--) {
        q[i] = fw * (double)iq[i];
        fw *= two_m24;
    }
    for (i = jz; i >= 0; i--) {
        for (fw = 0.0, k = 0; k <= JP && k <= jz - i; k++) {
            fw += PIO2_CHUNKS[k] * q[i + k];
        }
        fq[jz - i] = fw;
    }
    /* the sum in two parts */
    for (fw = 0.0, i = jz; i >= 0; i--) {
        fw += fq[i];
    }
    *y0 = ih == 0 ? fw : -fw;
    fw = fq[0] - fw;
    for (i = 1; i <= jz; i++) {
        fw += fq[i];
    }
    *y1 = ih == 0 ? fw : -fw;
    return n & 7;
}

/* |x| >= 2^20 π/2: |x| split into three 24-bit chunks for reduce_chunks. */
static int reduce_large(double x, double *y0, double *y1)
{
    uint64_t u = to_bits(x);
    uint32_t ix = (uint32_t)(u >> 32) & 0x7fffffff;
    /* z = |x| scaled to [2^23, 2^24) */
    double z = from_bits((u & 0x000fffffffffffffu) | ((uint64_t)(0x3ff + 23) << 52));
    double tx[3];
    for (int i = 0; i < 2; i++) {
        tx[i] = (double)(int32_t)z;
        z = (z - tx[i]) * 0x1p24;
    }
    tx[2] = z;
    int nx = 3;
    while (nx > 1 && tx[nx - 1] == 0.0) {
        nx--;
    }
    int n = reduce_chunks(tx, nx, (int)(ix >> 20) - (0x3ff + 23), y0, y1);
    if (u >> 63) {
        *y0 = -*y0;
        *y1 = -*y1;
        return -n;
    }
    return n;
}

/* ================================================================== */
/* f32 kernels: fsmc_runtime::math32 transliterated. Pure binary32: no  */
/* double anywhere (-Wdouble-promotion clean), the same operations in   */
/* the same order; polynomials are Cephes' single-precision fits.       */

typedef union {
    float f;
    uint32_t u;
} f32_bits;

static uint32_t to_bits32(float x)
{
    f32_bits b;
    b.f = x;
    return b.u;
}

static float from_bits32(uint32_t u)
{
    f32_bits b;
    b.u = u;
    return b.f;
}

static bool is_nan_f32(float x)
{
    return (to_bits32(x) & 0x7fffffffu) > 0x7f800000u;
}

bool fsmc_is_finite_f32(float x)
{
    return (to_bits32(x) & 0x7fffffffu) < 0x7f800000u;
}

/* π, π/2, π/4 rounded to float, and what each misses. */
static const float PI_F32 = 0x1.921fb6p+1f;
static const float PI_2_F32 = 0x1.921fb6p+0f;
static const float PI_4_F32 = 0x1.921fb6p-1f;
static const float PI_LO_F32 = -8.742278e-8f;
static const float PI_2_LO_F32 = -4.371139e-8f;
static const float PI_4_LO_F32 = -2.1855694e-8f;

float fsmc_abs_f32(float x)
{
    return from_bits32(to_bits32(x) & 0x7fffffffu);
}

/* Correctly rounded, digit by digit as fsmc_sqrt (25 result bits, then
 * round to nearest with the remainder as sticky bit): equal to any IEEE
 * sqrtf, hardware VSQRT.F32 included. */
float fsmc_sqrt_f32(float x)
{
    uint32_t u = to_bits32(x);
    if (u << 1 == 0) {
        return x;
    }
    if (u & 0x80000000u) {
        return is_nan_f32(x) ? x + x : (x - x) / (x - x);
    }
    if (u >= 0x7f800000u) {
        return x + x;
    }
    int e = (int)(u >> 23);
    uint32_t m = u & 0x007fffffu;
    if (e == 0) {
        while (!(m & 0x00800000u)) {
            m <<= 1;
            e -= 1;
        }
        e += 1;
    } else {
        m |= 0x00800000u;
    }
    e -= 127;
    if (e & 1) {
        m <<= 1;
        e -= 1;
    }
    m <<= 1;
    uint32_t q = 0, s = 0, bit = (uint32_t)1 << 24;
    while (bit != 0) {
        uint32_t t = s + bit;
        if (t <= m) {
            s = t + bit;
            m -= t;
            q += bit;
        }
        m <<= 1;
        bit >>= 1;
    }
    if (m != 0) {
        q += q & 1;
    }
    q >>= 1;
    return from_bits32(((uint32_t)(e / 2 + 126) << 23) + q);
}

float fsmc_clamp_f32(float x, float lo, float hi)
{
    if (x >= hi) {
        return hi;
    } else if (x >= lo) {
        return x;
    } else {
        return lo;
    }
}

float fsmc_sign_f32(float x)
{
    if (x > 0.0f) {
        return 1.0f;
    } else if (x < 0.0f) {
        return -1.0f;
    } else {
        return 0.0f;
    }
}

float fsmc_max_f32(float x, float y)
{
    return (is_nan_f32(x) || x < y) ? y : x;
}

float fsmc_min_f32(float x, float y)
{
    return (is_nan_f32(x) || y < x) ? y : x;
}

static float floor_f32(float v)
{
    if (fsmc_abs_f32(v) >= 8388608.0f || is_nan_f32(v)) {
        return v;
    }
    float t = (float)(int32_t)v;
    return t > v ? t - 1.0f : t;
}

/* float to int32 as Rust's `as i32`: toward zero, saturating, NaN to 0. */
static int32_t saturate_i32(float v)
{
    if (is_nan_f32(v)) {
        return 0;
    }
    if (v >= 2147483648.0f) {
        return INT32_MAX;
    }
    if (v < -2147483648.0f) {
        return INT32_MIN;
    }
    return (int32_t)v;
}

/* Round half away from zero to an integer. */
static int32_t round_to_i32(float v)
{
    return v >= 0.0f ? saturate_i32(v + 0.5f) : saturate_i32(v - 0.5f);
}

float fsmc_wrap_pi_f32(float x)
{
    const float two_pi = 2.0f * PI_F32;
    if (x > -PI_F32 && x <= PI_F32) {
        return x;
    }
    float y = x - two_pi * floor_f32((x + PI_F32) / two_pi);
    if (y <= -PI_F32) {
        y += two_pi;
    }
    return y;
}

/* sin and cos on [−π/4, π/4]: Cephes' odd degree-7 and even degree-8 fits,
 * the cos leading 1 − r²/2 added in two parts. */
static void sin_cos_reduced_f32(float r, float *s, float *c)
{
    float z = r * r;
    float p = (-1.9515296e-4f * z + 8.332161e-3f) * z - 1.6666655e-1f;
    *s = r + r * z * p;
    float q = (2.4433157e-5f * z - 1.3887316e-3f) * z + 4.1666646e-2f;
    float hz = 0.5f * z;
    float w = 1.0f - hz;
    *c = w + (((1.0f - w) - hz) + z * z * q);
}

/* Beyond this |x| the four-part reduction is inexact (math32::sin_cos). */
static const float SIN_COS_RANGE_F32 = 6433.0f;

void fsmc_sin_cos_f32(float x, float *s, float *c)
{
    const float p1 = 1.5703125f, p2 = 4.837513e-4f, p3 = 7.5495336e-8f, p4 = 2.563344e-12f;
    const float two_over_pi = 0.63661975f;
    float sr, cr;
    if (fsmc_abs_f32(x) <= PI_4_F32) {
        if (x == 0.0f) {
            *s = x;
            *c = 1.0f;
            return;
        }
        sin_cos_reduced_f32(x, s, c);
        return;
    }
    if (!fsmc_is_finite_f32(x)) {
        *s = *c = from_bits32(0x7fc00000u);
        return;
    }
    int32_t k = round_to_i32(x * two_over_pi);
    float kf = (float)k;
    float r = (((x - kf * p1) - kf * p2) - kf * p3) - kf * p4;
    if (fsmc_abs_f32(x) > SIN_COS_RANGE_F32) {
        r = fsmc_clamp_f32(r, -PI_4_F32, PI_4_F32);
    }
    sin_cos_reduced_f32(r, &sr, &cr);
    switch (k & 3) {
    case 0:
        *s = sr;
        *c = cr;
        break;
    case 1:
        *s = cr;
        *c = -sr;
        break;
    case 2:
        *s = -sr;
        *c = -cr;
        break;
    default:
        *s = -cr;
        *c = sr;
        break;
    }
}

float fsmc_sin_f32(float x)
{
    float s, c;
    fsmc_sin_cos_f32(x, &s, &c);
    return s;
}

float fsmc_cos_f32(float x)
{
    float s, c;
    fsmc_sin_cos_f32(x, &s, &c);
    return c;
}

/* atan on [0, 1]: above tan(π/8) from atan t = π/4 + atan((t−1)/(t+1)). */
static float atan_unit_f32(float t)
{
    float u, hi, lo;
    if (t > 0.41421357f) {
        u = (t - 1.0f) / (t + 1.0f);
        hi = PI_4_F32;
        lo = PI_4_LO_F32;
    } else {
        u = t;
        hi = 0.0f;
        lo = 0.0f;
    }
    float z = u * u;
    float p = ((8.053745e-2f * z - 1.3877686e-1f) * z + 1.9977711e-1f) * z - 3.333295e-1f;
    float a = u + p * z * u;
    return hi + (a + lo);
}

float fsmc_atan2_f32(float y, float x)
{
    if (is_nan_f32(x) || is_nan_f32(y)) {
        return x + y;
    }
    float ax = fsmc_abs_f32(x), ay = fsmc_abs_f32(y), a;
    if (ax == ay) {
        a = ax == 0.0f ? 0.0f : PI_4_F32;
    } else if (ay < ax) {
        a = atan_unit_f32(ay / ax);
    } else {
        a = PI_2_F32 - (atan_unit_f32(ax / ay) - PI_2_LO_F32);
    }
    if (to_bits32(x) & 0x80000000u) {
        a = PI_F32 - (a - PI_LO_F32);
    }
    return (to_bits32(y) & 0x80000000u) ? -a : a;
}

static float asin_poly_f32(float z)
{
    return (((4.21632e-2f * z + 2.418131e-2f) * z + 4.5470026e-2f) * z + 7.4953003e-2f) * z
        + 1.6666752e-1f;
}

float fsmc_asin_f32(float x)
{
    float a = fsmc_abs_f32(x), r;
    if (a > 1.0f || is_nan_f32(a)) {
        return from_bits32(0x7fc00000u);
    }
    if (a == 1.0f) {
        r = PI_2_F32;
    } else if (a > 0.5f) {
        /* s = √z = w + c, w its top 12 bits (w² exact) */
        float z = 0.5f * (1.0f - a);
        float s = fsmc_sqrt_f32(z);
        float w = from_bits32(to_bits32(s) & 0xfffff000u);
        float c = (z - w * w) / (s + w);
        float p = 2.0f * s * (z * asin_poly_f32(z)) - (PI_2_LO_F32 - 2.0f * c);
        float q = PI_4_F32 - 2.0f * w;
        r = PI_4_F32 - (p - q);
    } else {
        float z = a * a;
        r = a + a * z * asin_poly_f32(z);
    }
    return (to_bits32(x) & 0x80000000u) ? -r : r;
}

static float pow2_f32(int32_t e)
{
    return from_bits32((uint32_t)(e + 127) << 23);
}

static float scale_f32(float y, int32_t k)
{
    if (k > 127) {
        return y * pow2_f32(127) * pow2_f32(k - 127);
    } else if (k < -126) {
        return y * pow2_f32(-126) * pow2_f32(k + 126);
    }
    return y * pow2_f32(k);
}

float fsmc_exp_f32(float x)
{
    const float c1 = 0.6933594f, c2 = -2.1219444e-4f;
    const float log2_e = 0x1.715476p+0f;
    if (is_nan_f32(x)) {
        return x;
    }
    if (x > 88.72284f) {
        return from_bits32(0x7f800000u);
    }
    if (x < -103.97208f) {
        return 0.0f;
    }
    int32_t k = round_to_i32(x * log2_e);
    float kf = (float)k;
    float r = (x - kf * c1) - kf * c2;
    float z = r * r;
    float p = ((((1.9875692e-4f * r + 1.3982e-3f) * r + 8.333452e-3f) * r + 4.1665796e-2f) * r
                  + 1.6666665e-1f)
            * r
        + 0.5f;
    float y = (p * z + r) + 1.0f;
    return scale_f32(y, k);
}

float fsmc_tanh_f32(float x)
{
    float a = fsmc_abs_f32(x), r;
    if (is_nan_f32(x)) {
        return x;
    }
    if (a < 0.625f) {
        float z = a * a;
        float p = (((-5.7049887e-3f * z + 2.063909e-2f) * z - 5.3739716e-2f) * z + 1.3331442e-1f)
                * z
            - 3.333328e-1f;
        r = a + p * z * a;
    } else if (a < 9.02f) {
        r = 1.0f - 2.0f / (fsmc_exp_f32(a + a) + 1.0f);
    } else {
        r = 1.0f;
    }
    return (to_bits32(x) & 0x80000000u) ? -r : r;
}

FSMC_FUZZY_KERNELS(float, _f32, from_bits32(0xff800000u))
