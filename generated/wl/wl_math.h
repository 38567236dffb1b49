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
 *                      (WL_SINCOS_ERR); beyond it wl_reduce_pio2_big (integer Payne-Hanek),
 *                      measured within the same bound; inf gives NaN, NaN stays NaN; no libm call.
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
#include <stdint.h>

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

/* fabsf and copysignf by their GCC/clang built-in names: one instruction (or a bit operation on a core
 * without an FPU) even in -ffreestanding or -fno-builtin builds, where the plain names are calls into libm. */
#if defined(__GNUC__) || defined(__clang__)
#define WL_FABSF(x) __builtin_fabsf(x)
#define WL_COPYSIGNF(x, y) __builtin_copysignf((x), (y))
#else
#define WL_FABSF(x) fabsf(x)
#define WL_COPYSIGNF(x, y) copysignf((x), (y))
#endif

/* The bits of a float and back (IEEE 754 binary32). */
static inline uint32_t wl_f2u(float x)
{
    union {
        float f;
        uint32_t u;
    } c;
    c.f = x;
    return c.u;
}

static inline float wl_u2f(uint32_t u)
{
    union {
        float f;
        uint32_t u;
    } c;
    c.u = u;
    return c.f;
}

#define WL_F_INF_BITS UINT32_C(0x7f800000)
#define WL_F_NAN_BITS UINT32_C(0x7fc00000) /* the quiet NaN answered for sin/cos of an infinity, fmod's domain errors */
#define WL_PIO4_BITS UINT32_C(0x3f490fdb) /* 0.785398163f: |x| at or below, no reduction */
#define WL_TRIG_MAX_BITS UINT32_C(0x46000000) /* WL_TRIG_MAX = 8192: at or below, Cody-Waite */

/* x = k pi/2 + r, |r| <= pi/4 (a few ulp over); returns k.  Caller: |x| <= WL_TRIG_MAX. */
static inline int wl_reduce_pio2(float x, float *r)
{
    const float q = x * 0.636619747f; /* 2/pi */
    const int k = (int)(q >= 0.0f ? q + 0.5f : q - 0.5f);
    const float kf = (float)k;
    *r = ((x - kf * 1.5703125f) - kf * 4.837512969970703e-4f) - kf * 7.549790126404332e-8f;
    return k;
}

/* Payne-Hanek for a finite x with WL_TRIG_MAX < |x| (ux: the bits of |x|): x = k pi/2 + r, |r| <= pi/4;
 * returns k & 3.  Integer arithmetic only (no double, no libm, no 64-bit float conversion): x = m 2^s
 * (m the 24-bit significand), and x 2/pi mod 4 = (m W mod 2^96) 2^-94 with W the 96 bits of 2/pi
 * from weight 2^-(s - 1) on (the bits before it give multiples of 4; the bits after it, less than
 * 2^-71 of a quarter turn).  The fraction keeps 62 bits (a float's nearest approach to a multiple of
 * pi/2 is above 2^-30 of it) and goes to float by exact parts: r within 2 ulp of its own. */
static inline int wl_reduce_pio2_big(uint32_t ux, float *r)
{
    /* 2/pi with 12 zero bits in front, most significant bit first: bit p of the table is the bit of weight
     * 2^-(p - 11) (bits 0..11 are the integer part and 11 leading zeros, so a float as low as 2^13 starts
     * its window at bit 0).  Bits up to 2^-244: enough for every float (the window of x < 2^128 ends at 2^-199). */
    static const uint32_t wl_two_over_pi_bits[8] = { 0x000a2f98u, 0x36e4e441u, 0x529fc275u, 0x7d1f534du, 0xdc0db629u,
        0x5993c439u, 0x041fe516u, 0x3abdebbcu };
    const uint32_t m = (ux & UINT32_C(0x007fffff)) | UINT32_C(0x00800000);
    const unsigned p = (unsigned)(ux >> 23) - 140u; /* window start: 0 for 2^13 <= |x| < 2^14 */
    const unsigned w = p >> 5, sh = p & 31u;
    uint32_t w0 = wl_two_over_pi_bits[w], w1 = wl_two_over_pi_bits[w + 1u], w2 = wl_two_over_pi_bits[w + 2u];
    uint64_t p2, p1, c, f;
    uint32_t hi, top;
    int k, neg = 0, e = 0;
    if (sh != 0u) {
        w0 = (w0 << sh) | (w1 >> (32u - sh));
        w1 = (w1 << sh) | (w2 >> (32u - sh));
        w2 = (w2 << sh) | (wl_two_over_pi_bits[w + 3u] >> (32u - sh));
    }
    p2 = (uint64_t)m * w2;
    p1 = (uint64_t)m * w1;
    c = (p2 >> 32) + (p1 & (uint64_t)0xffffffffu);
    hi = (uint32_t)((c >> 32) + (p1 >> 32) + (uint64_t)m * w0); /* bits 64..95 of m W */
    k = (int)(hi >> 30);
    f = ((uint64_t)(hi & UINT32_C(0x3fffffff)) << 32) | (c & (uint64_t)0xffffffffu); /* fraction 2^62 */
    if (f >= (UINT64_C(1) << 61)) { /* past half a quarter: r negative, one quarter more */
        f = (UINT64_C(1) << 62) - f;
        neg = 1;
        k = (k + 1) & 3;
    }
    if (f == 0u) {
        *r = 0.0f;
        return k;
    }
    while (f < (UINT64_C(1) << 61)) { /* normalise: bit 61 set */
        f <<= 1;
        e++;
    }
    top = (uint32_t)(f >> 30); /* 32 bits, the top one set: r = top 2^-(32 + e) pi/2 */
    {
        const int be = 127 - 32 - e; /* the biased exponent of 2^-(32 + e), e <= 61: normal */
        const float scale = wl_u2f((uint32_t)be << 23);
        const uint32_t th = top & 0xfff00000u, tl = top & UINT32_C(0x000fffff);
        const float thi = (float)th * scale; /* 12 bits: exact */
        const float tlo = (float)tl * scale; /* 20 bits: exact */
        /* pi/2 = 1.5703125 + 4.83826792e-4 (+ 1.3e-11): thi 1.5703125 is exact (12 bits times 8) */
        const float v = thi * 1.5703125f + (thi * 4.83826792e-4f + tlo * 1.57079637f);
        *r = neg ? -v : v;
    }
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
    const uint32_t ux = wl_f2u(x) & UINT32_C(0x7fffffff);
    float r = x, z, v;
    int k = 0;
    if (ux > WL_PIO4_BITS) { /* else no reduction: steer angles, small turns */
        if (ux <= WL_TRIG_MAX_BITS) {
            k = wl_reduce_pio2(x, &r);
        } else if (ux < WL_F_INF_BITS) {
            k = wl_reduce_pio2_big(ux, &r);
            if (x < 0.0f) { /* x = -(k pi/2 + r) */
                k = -k;
                r = -r;
            }
        } else {
            return ux == WL_F_INF_BITS ? wl_u2f(WL_F_NAN_BITS) : x; /* inf: NaN; NaN stays itself */
        }
    }
    z = r * r;
    k = (k + quarter) & 3;
    v = (k & 1) ? wl_cos_kernel(z) : wl_sin_kernel(r, z);
    return (k & 2) ? -v : v;
}

static inline float wl_atan2f_inl(float y, float x)
{
    const float ax = WL_FABSF(x), ay = WL_FABSF(y);
    const float mx = ax > ay ? ax : ay, mn = ax > ay ? ay : ax;
    float t, z, a, hi, lo, s;
    if (!(mx > 0.0f && mx <= FLT_MAX)) { /* zeros, infinities, NaN: IEEE 754's answers */
        if (x != x || y != y) {
            return x + y;
        }
        if (mx == 0.0f) {
            return WL_COPYSIGNF(WL_COPYSIGNF(1.0f, x) < 0.0f ? 3.14159274f : 0.0f, y);
        }
        if (mn > FLT_MAX) {
            return WL_COPYSIGNF(x < 0.0f ? 2.35619450f : 0.785398163f, y);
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
    return WL_COPYSIGNF(a, y);
}

/* sin x and cos x with one reduction. */
static inline void wl_sincosf_inl(float x, float *s, float *c)
{
    const uint32_t ux = wl_f2u(x) & UINT32_C(0x7fffffff);
    float r = x, z, sr, cr;
    int k = 0;
    if (ux > WL_PIO4_BITS) {
        if (ux <= WL_TRIG_MAX_BITS) {
            k = wl_reduce_pio2(x, &r);
        } else if (ux < WL_F_INF_BITS) {
            k = wl_reduce_pio2_big(ux, &r);
            if (x < 0.0f) {
                k = -k;
                r = -r;
            }
        } else {
            *s = ux == WL_F_INF_BITS ? wl_u2f(WL_F_NAN_BITS) : x;
            *c = *s;
            return;
        }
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
    if (!(WL_FABSF(x) < 8388608.0f)) {
        return x;
    }
    t = (float)(int)x; /* truncated towards 0 */
    return WL_COPYSIGNF(t > x ? t - 1.0f : t, x);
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

/* fmodf(x, y), exact (the remainder of two floats is a float) and bit for bit libm's, in integer arithmetic:
 * the significands' long division, one bit a step, ey - ex + 1 steps at most (the library's calls: 17 for
 * a heading of 1e6 rad by 2 pi, one or two for a steer angle).  NaN for an infinite x, a zero or NaN y,
 * and a NaN x; x for an infinite y. */
static inline float wl_fmodf(float x, float y)
{
    const uint32_t bx = wl_f2u(x), sx = bx & 0x80000000u;
    const uint32_t ux = bx & UINT32_C(0x7fffffff), uy = wl_f2u(y) & UINT32_C(0x7fffffff);
    uint32_t mx, my;
    int ex, ey;
    if (ux >= WL_F_INF_BITS || uy > WL_F_INF_BITS || uy == 0u) {
        return ux > WL_F_INF_BITS ? x : (uy > WL_F_INF_BITS ? y : wl_u2f(WL_F_NAN_BITS));
    }
    if (ux < uy) {
        return x; /* |x| < |y|, an infinite y included */
    }
    ex = (int)(ux >> 23);
    ey = (int)(uy >> 23);
    mx = ux & UINT32_C(0x007fffff);
    my = uy & UINT32_C(0x007fffff);
    if (ex == 0) { /* subnormal: normalise */
        ex = 1;
        while (mx < UINT32_C(0x00800000)) {
            mx <<= 1;
            ex--;
        }
    } else {
        mx |= UINT32_C(0x00800000);
    }
    if (ey == 0) {
        ey = 1;
        while (my < UINT32_C(0x00800000)) {
            my <<= 1;
            ey--;
        }
    } else {
        my |= UINT32_C(0x00800000);
    }
    for (; ex > ey; ex--) {
        if (mx >= my) {
            mx -= my;
        }
        mx <<= 1;
    }
    if (mx >= my) {
        mx -= my;
    }
    if (mx == 0u) {
        return wl_u2f(sx); /* an exact multiple: a zero of x's sign */
    }
    while (mx < UINT32_C(0x00800000)) {
        mx <<= 1;
        ex--;
    }
    /* below the normal range the shift drops only zeros: the remainder is a multiple of y's ulp */
    if (ex > 0) {
        mx = ((uint32_t)ex << 23) | (mx & UINT32_C(0x007fffff));
    } else {
        const int sh = 1 - ex;
        mx >>= (unsigned)sh;
    }
    return wl_u2f(mx | sx);
}

/* sqrtf, correctly rounded, never a libm call: the FPU's instruction where there is one (Cortex-M4F's
 * vsqrt.f32, RISC-V F's fsqrt.s; through the built-in, a compiler without -fno-math-errno would keep a
 * call to sqrtf for the errno of a negative argument), otherwise the significand's square root bit by
 * bit in integer arithmetic (wl_sqrtf_soft; 26 steps).  The library takes it of sums of squares only. */
static inline float wl_sqrtf_soft(float x)
{
    const uint32_t bx = wl_f2u(x);
    uint32_t m, q = 0u, sq = 0u, bit;
    int e;
    if (bx >= UINT32_C(0x7f800000) || bx == 0u) { /* +inf, NaN, a negative number, +-0 */
        return (bx <= UINT32_C(0x7f800000) || (bx & UINT32_C(0x7fffffff)) > WL_F_INF_BITS || bx == 0x80000000u)
            ? x
            : wl_u2f(WL_F_NAN_BITS);
    }
    e = (int)(bx >> 23);
    m = bx & UINT32_C(0x007fffff);
    if (e == 0) { /* subnormal: normalise */
        e = 1;
        while (m < UINT32_C(0x00800000)) {
            m <<= 1;
            e--;
        }
    } else {
        m |= UINT32_C(0x00800000);
    }
    e -= 127; /* x = m 2^(e - 23), m in [2^23, 2^24) */
    if ((e & 1) != 0) {
        m <<= 1; /* an even exponent: x = m 2^(e - 1 - 23) */
        e--;
    }
    m <<= 1; /* the remainder, scaled one bit a step; sq: twice the root so far */
    for (bit = UINT32_C(0x01000000); bit != 0u; bit >>= 1) { /* 25 bits of the root: 24 and a rounding bit */
        const uint32_t t = sq + bit;
        if (t <= m) {
            sq = t + bit;
            m -= t;
            q += bit;
        }
        m <<= 1;
    }
    if (m != 0u) { /* inexact: round to nearest (a root is never half-way between two floats) */
        q += q & 1u;
    }
    {
        const int half = e / 2;
        return wl_u2f((q >> 1) + UINT32_C(0x3f000000) + ((uint32_t)half << 23));
    }
}

static inline float wl_sqrtf(float x)
{
#if defined(__GNUC__) && defined(__ARM_FP) && ((__ARM_FP & 4) != 0) && !defined(__SOFTFP__)
    float r;
    __asm__("vsqrt.f32 %0, %1" : "=t"(r) : "t"(x));
    return r;
#elif defined(__GNUC__) && defined(__riscv) && defined(__riscv_flen) && (__riscv_flen >= 32)
    float r;
    __asm__("fsqrt.s %0, %1" : "=f"(r) : "f"(x));
    return r;
#elif defined(__SOFTFP__) || (defined(__riscv) && !defined(__riscv_flen)) || defined(WL_SOFT_SQRT)
    return wl_sqrtf_soft(x);
#else
    return sqrtf(x); /* a host with a square root instruction and libm */
#endif
}

#endif /* WL_MATH_H */
