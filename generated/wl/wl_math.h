/* SPDX-License-Identifier: MIT */
/*
 * Part of wlgen's C library, which `wlgen generate` copies into its output's wl/ folder.
 * Firmware may ship this file, changed or not, in source or object form, under terms of
 * its choice and without this notice or any other attribution: the additional permission
 * for generated files in wlgen's LICENSE (wlgen itself is MIT licensed).
 */
/*
 * wl_math.h: the float math kernels of the wlgen C library (float builds; a WL_DOUBLE build keeps libm).
 * Part of the fixed library, included by wl_common.h: WL_SIN, WL_COS and WL_ATAN2 are these, WL_FMIN
 * and WL_FMAX are comparisons (the FPv4-SP has no min/max instruction: fminf/fmaxf are library calls).
 *
 * The arguments that occur are bounded (headings and turns within a few multiples of 2 pi, steer
 * angles inside the limits, ratios of bounded lengths), so the kernels are minimax polynomials on a
 * small interval with a cheap exact-enough reduction, no table, no call:
 *
 *   wl_sinf, wl_cosf,  |x| <= WL_TRIG_MAX (8192): x = k pi/2 + r, |r| <= pi/4 (Cody-Waite in three
 *   wl_sincosf         parts: k P1 and k P2 are exact for |k| < 2^13), sin r = r + r^3 S(r^2) (degree
 *                      2 in r^2), cos r = 1 - r^2/2 + r^4 C(r^2) (degree 2), the quadrant from k & 3.
 *                      Polynomial error (exact arithmetic) 3.8e-9 relative (sin), 9.6e-11 (cos).
 *                      Max |error| against a double reference over the whole domain: 1.2e-7
 *                      (WL_SINCOS_ERR); outside it (and for inf, NaN) the libm call.
 *   wl_atan2f          any arguments: t = min(|x|, |y|) / max(|x|, |y|) in [0, 1], atan t =
 *                      t + t^3 A(t^2) (degree 7 in t^2, polynomial error 7.4e-9), then pi/2 - a,
 *                      pi - a on the pair (t, t^3 A) with each rounding carried (Fast2Sum), and the
 *                      sign.  Max |error| against a double reference: 2.4e-7 rad (WL_ATAN2_ERR,
 *                      one float ulp of a result in [2, 4); measured 1.8e-7, 0.75 ulp); zeros,
 *                      infinities and NaN answered as IEEE 754 (and libm) answer them, no call.
 *
 * The errors are measured by tests/test_math.py (tests/c/math_check.c), against sin, cos and atan2 in
 * double: every 64th float of [-2 pi, 2 pi] (34 million) and every 512th of [-8192, 8192] (4 million),
 * measured max 9.4e-8; every 16th float t of [0, 1] (67 million), measured 8.1e-8; 2 million random
 * (y, x) in every quadrant over 41 binades, measured 1.8e-7.
 * The coefficients were fitted for this file (Lawson's iteration of weighted least squares on
 * Chebyshev nodes, minimising the absolute error of the kernel).
 */
#ifndef WL_MATH_H
#define WL_MATH_H

#include <float.h>
#include <math.h>

/* Every kernel is defined here as static inline (wl_*_inl) and once out of line in wl_math.c
 * (wl_*_ext).  Builds optimised for speed inline them; size-optimised builds (-Os) call the one copy. */
#if defined(__OPTIMIZE_SIZE__)
#define WL_MATH_OUT_OF_LINE 1
#else
#define WL_MATH_OUT_OF_LINE 0
#endif

#define WL_TRIG_MAX 8192.0f
#define WL_SINCOS_ERR 1.2e-7f /* rad: max |wl_sinf(x) - sin(x)|, |wl_cosf(x) - cos(x)|, |x| <= WL_TRIG_MAX */
#define WL_ATAN2_ERR 2.4e-7f /* rad: max |wl_atan2f(y, x) - atan2(y, x)| */
#define WL_XCSC_MAX 1.5709534f /* pi/2 (1 + 1e-4): wl_xcscf's polynomial domain */
#define WL_XCSC_ERR 1.5e-7f /* relative: max |wl_xcscf(x) sin(x) / x - 1|, |x| <= WL_XCSC_MAX */

/* x = k pi/2 + r, |r| <= pi/4 (a few ulp over); returns k.  Caller: |x| <= WL_TRIG_MAX. */
static inline int wl_reduce_pio2(float x, float *r)
{
    const float q = x * 0.636619747f; /* 2/pi */
    const int k = (int)(q >= 0.0f ? q + 0.5f : q - 0.5f);
    const float kf = (float)k;
    *r = ((x - kf * 1.5703125f) - kf * 4.837512969970703e-4f) - kf * 7.549790126404332e-8f;
    return k;
}

static inline float wl_sin_kernel(float r, float z)
{
    return r + r * z * (-0.166666546f + z * (8.33216076e-3f + z * -1.95152826e-4f));
}

static inline float wl_cos_kernel(float z)
{
    return 1.0f - 0.5f * z + z * z * (4.16666469e-2f + z * (-1.38873675e-3f + z * 2.44384510e-5f));
}

/* sin x (quarter 0) or cos x = sin(x + pi/2) (quarter 1): one reduction, the quadrant shifted. */
static inline float wl_trig_inl(float x, int quarter)
{
    float r = x, z, v;
    int k = 0;
    if (!(fabsf(x) <= 0.785398163f)) { /* else no reduction: steer angles, small turns */
        if (!(x >= -WL_TRIG_MAX && x <= WL_TRIG_MAX)) {
            return quarter ? cosf(x) : sinf(x); /* large, inf or NaN */
        }
        k = wl_reduce_pio2(x, &r);
    }
    z = r * r;
    k = (k + quarter) & 3;
    v = (k & 1) ? wl_cos_kernel(z) : wl_sin_kernel(r, z);
    return (k & 2) ? -v : v;
}

static inline float wl_atan2f_inl(float y, float x)
{
    const float ax = fabsf(x), ay = fabsf(y);
    const float mx = ax > ay ? ax : ay, mn = ax > ay ? ay : ax;
    float t, z, a, hi, lo, s;
    if (!(mx > 0.0f && mx <= FLT_MAX)) { /* zeros, infinities, NaN: IEEE 754's answers */
        if (x != x || y != y) {
            return x + y;
        }
        if (mx == 0.0f) {
            return copysignf(copysignf(1.0f, x) < 0.0f ? 3.14159274f : 0.0f, y);
        }
        if (mn > FLT_MAX) {
            return copysignf(x < 0.0f ? 2.35619450f : 0.785398163f, y);
        }
        /* one infinity: t = 0 below */
    }
    t = mn / mx;
    z = t * t;
    /* atan t = hi + lo, hi = t exactly; pi/2 - and pi - are taken on the pair, the rounding of each
     * subtraction caught exactly (Fast2Sum: the constant is the larger) and carried in lo. */
    hi = t;
    /* clang-format off */
    lo = t * z * (-0.333329871f + z * (0.199903965f + z * (-0.141859747f + z * (0.105739300f
        + z * (-7.36670167e-2f + z * (4.11218085e-2f + z * (-1.51325049e-2f + z * 2.62223676e-3f)))))));
    /* clang-format on */
    if (ay > ax) {
        s = 1.57079637f - hi; /* pi/2 in two parts: 1.57079637f - 4.37113883e-8f */
        lo = (((1.57079637f - s) - hi) + -4.37113883e-8f) - lo;
        hi = s;
    }
    if (x < 0.0f) {
        s = 3.14159274f - hi; /* pi: 3.14159274f - 8.74227766e-8f */
        lo = (((3.14159274f - s) - hi) + -8.74227766e-8f) - lo;
        hi = s;
    }
    a = hi + lo;
    return copysignf(a, y);
}

/* sin x and cos x with one reduction. */
static inline void wl_sincosf_inl(float x, float *s, float *c)
{
    float r = x, z, sr, cr;
    int k = 0;
    if (!(fabsf(x) <= 0.785398163f)) {
        if (!(x >= -WL_TRIG_MAX && x <= WL_TRIG_MAX)) {
            *s = sinf(x);
            *c = cosf(x);
            return;
        }
        k = wl_reduce_pio2(x, &r);
    }
    z = r * r;
    sr = wl_sin_kernel(r, z);
    cr = wl_cos_kernel(z);
    *s = (k & 1) ? cr : sr;
    *c = (k & 1) ? -sr : cr;
    if ((k & 2) != 0) {
        *s = -*s;
        *c = -*c;
    }
}

float wl_trig_ext(float x, int quarter);
void wl_sincosf_ext(float x, float *s, float *c);
float wl_atan2f_ext(float y, float x);

static inline float wl_sinf(float x)
{
    return WL_MATH_OUT_OF_LINE ? wl_trig_ext(x, 0) : wl_trig_inl(x, 0);
}

static inline float wl_cosf(float x)
{
    return WL_MATH_OUT_OF_LINE ? wl_trig_ext(x, 1) : wl_trig_inl(x, 1);
}

static inline float wl_atan2f(float y, float x)
{
    return WL_MATH_OUT_OF_LINE ? wl_atan2f_ext(y, x) : wl_atan2f_inl(y, x);
}

static inline void wl_sincosf(float x, float *s, float *c)
{
    if (WL_MATH_OUT_OF_LINE) {
        wl_sincosf_ext(x, s, c);
    } else {
        wl_sincosf_inl(x, s, c);
    }
}

/* x / sin x (1 at x = 0): for |x| <= WL_XCSC_MAX one polynomial in x^2 (no sin, no division),
 * beyond it (and for inf/NaN) the quotient x / wl_sinf(x). */
static inline float wl_xcscf(float x)
{
    const float z = x * x;
    if (!(z <= WL_XCSC_MAX * WL_XCSC_MAX)) {
        return x / wl_sinf(x);
    }
    /* clang-format off */
    return 1.0f + z * (0.166665664f + z * (1.94523723e-2f + z * (2.02974005e-3f + z * (2.33886685e-4f
        + z * (7.78788187e-6f + z * 5.61290048e-6f)))));
    /* clang-format on */
}

/* floor and ceil, exact for every float (the FPU of a Cortex-M4F has no rounding instruction, and newlib's
 * floorf is a call): below 2^23 in magnitude by a conversion to int, otherwise x (integral, inf or NaN). */
static inline float wl_floorf(float x)
{
    float t;
    if (!(fabsf(x) < 8388608.0f)) {
        return x;
    }
    t = (float)(int)x; /* truncated towards 0 */
    return copysignf(t > x ? t - 1.0f : t, x);
}

static inline float wl_ceilf(float x)
{
    return -wl_floorf(-x);
}

/* min and max as comparisons; a NaN argument loses to a number, as with fminf/fmaxf. */
static inline float wl_fminf(float a, float b)
{
    return a < b ? a : (b == b ? b : a);
}

static inline float wl_fmaxf(float a, float b)
{
    return a > b ? a : (b == b ? b : a);
}

#endif /* WL_MATH_H */
