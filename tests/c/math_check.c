/*
 * tests/test_math.py's measurement of the float kernels of csrc/wl_math.h against double libm.
 *     math_check            max |error| of sin, cos, sincos (dense over |x| <= WL_TRIG_MAX; every 251st float beyond,
 *     the Payne-Hanek reduction, up to FLT_MAX) and atan2
 *     and x / sin x (relative error, every 16th float of |x| <= WL_XCSC_MAX, and the quotient beyond)
 *     prints: SIN <max err> <at x>, COS ..., ATAN <max err> <at t>, ATAN2 <max err> <y> <x>, XCSC <max rel err> <at x>,
 *     SIN_BIG, COS_BIG <max err> <at x> (|x| > WL_TRIG_MAX),
 *     SPECIAL <mismatches> (zeros, infinities, NaN as libm; floor and ceil bit for bit over a dense range),
 *     FMOD <mismatches> (wl_fmodf bit for bit fmodf: 20 million random pairs, a third with near exponents, special
 *     values), SQRT <mismatches> (wl_sqrtf_soft and wl_sqrtf bit for bit sqrtf: every 31st bit pattern, both signs)
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "wl_math.h"

static float from_bits(uint32_t u)
{
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

static uint32_t bits(float f)
{
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    return u;
}

static volatile float sink;

/* Every float of [0, hi] with the given stride in its bit pattern, both signs. */
static void trig(float hi, uint32_t stride, double *es, float *xs, double *ec, float *xc)
{
    uint32_t u, top = bits(hi);
    for (u = 0; u <= top; u += stride) {
        int sgn;
        for (sgn = 0; sgn < 2; sgn++) {
            const float x = sgn ? -from_bits(u) : from_bits(u);
            float ss, cc;
            double s, c;
            wl_sincosf(x, &ss, &cc);
            s = fabs((double)wl_sinf(x) - sin((double)x));
            c = fabs((double)wl_cosf(x) - cos((double)x));
            /* wl_sincosf: the same polynomials, the same answers */
            if (bits(ss) != bits(wl_sinf(x)) || bits(cc) != bits(wl_cosf(x))) {
                s = 1.0;
            }
            if (s > *es) {
                *es = s;
                *xs = x;
            }
            if (c > *ec) {
                *ec = c;
                *xc = x;
            }
        }
    }
}

static uint64_t rng_state = 0x9e3779b97f4a7c15ull;
static uint32_t rnd(void)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return (uint32_t)(rng_state >> 11);
}

static int same(float a, float b)
{
    return (a != a && b != b) || bits(a) == bits(b);
}

int main(void)
{
    double es = 0, ec = 0, ea = 0, e2 = 0;
    float xs = 0, xc = 0, ta = 0, y2 = 0, x2 = 0;
    uint32_t u, i;
    int bad = 0, k;
    trig(6.2831855f, 64u, &es, &xs, &ec, &xc);
    trig(WL_TRIG_MAX, 512u, &es, &xs, &ec, &xc);
    printf("SIN %.9g %.9g\nCOS %.9g %.9g\n", es, (double)xs, ec, (double)xc);
    /* Beyond WL_TRIG_MAX: the Payne-Hanek reduction, every 251st float up to FLT_MAX, both signs. */
    {
        double eb = 0, ecb = 0;
        float xb = 0, xcb = 0;
        for (u = bits(WL_TRIG_MAX) + 1u; u < 0x7f800000u; u += 251u) {
            int sgn;
            for (sgn = 0; sgn < 2; sgn++) {
                const float x = sgn ? -from_bits(u) : from_bits(u);
                float ss, cc;
                double s = fabs((double)wl_sinf(x) - sin((double)x));
                const double c = fabs((double)wl_cosf(x) - cos((double)x));
                wl_sincosf(x, &ss, &cc);
                if (bits(ss) != bits(wl_sinf(x)) || bits(cc) != bits(wl_cosf(x))) {
                    s = 1.0;
                }
                if (s > eb) {
                    eb = s;
                    xb = x;
                }
                if (c > ecb) {
                    ecb = c;
                    xcb = x;
                }
            }
        }
        printf("SIN_BIG %.9g %.9g\nCOS_BIG %.9g %.9g\n", eb, (double)xb, ecb, (double)xcb);
    }
    /* The atan kernel through wl_atan2f(t, 1): every 16th float t in [0, 1] (67 million). */
    for (u = 0; u <= bits(1.0f); u += 16u) {
        const float t = from_bits(u);
        const double e = fabs((double)wl_atan2f(t, 1.0f) - atan((double)t));
        if (e > ea) {
            ea = e;
            ta = t;
        }
    }
    printf("ATAN %.9g %.9g\n", ea, (double)ta);
    /* Every octant and quadrant: random (y, x), mantissas uniform, exponents over 2^-20 .. 2^20, signs random. */
    for (i = 0; i < 2000000u; i++) {
        const float y = ldexpf(1.0f + (float)(rnd() & 0xffffff) / 16777216.0f, (int)(rnd() % 41u) - 20)
            * ((rnd() & 1u) ? -1.0f : 1.0f);
        const float x = ldexpf(1.0f + (float)(rnd() & 0xffffff) / 16777216.0f, (int)(rnd() % 41u) - 20)
            * ((rnd() & 1u) ? -1.0f : 1.0f);
        const double e = fabs((double)wl_atan2f(y, x) - atan2((double)y, (double)x));
        if (e > e2) {
            e2 = e;
            y2 = y;
            x2 = x;
        }
    }
    printf("ATAN2 %.9g %.9g %.9g\n", e2, (double)y2, (double)x2);
    /* x / sin x: every 16th float of [0, WL_XCSC_MAX], both signs, relative to double (1 at 0). */
    {
        double ex = 0.0;
        float xx = 0.0f;
        for (u = 0; u <= bits(WL_XCSC_MAX); u += 16u) {
            int sgn;
            for (sgn = 0; sgn < 2; sgn++) {
                const float x = sgn ? -from_bits(u) : from_bits(u);
                const double ref = x == 0.0f ? 1.0 : (double)x / sin((double)x);
                const double e = fabs((double)wl_xcscf(x) / ref - 1.0);
                if (e > ex) {
                    ex = e;
                    xx = x;
                }
            }
        }
        printf("XCSC %.9g %.9g\n", ex, (double)xx);
    }
    /* Zeros, infinities, NaN: the same as libm; min/max lose a NaN like fminf/fmaxf. */
    {
        const float sp[] = { 0.0f, -0.0f, 1.0f, -1.0f, 3.0e38f, -3.0e38f, 1.0e-40f, -1.0e-40f, INFINITY, -INFINITY, NAN };
        const int n = (int)(sizeof sp / sizeof sp[0]);
        int a, b;
        for (a = 0; a < n; a++) {
            for (b = 0; b < n; b++) {
                const float r = wl_atan2f(sp[a], sp[b]), ref = atan2f(sp[a], sp[b]);
                if (!same(r, ref) && !(fabs((double)r - (double)ref) <= (double)WL_ATAN2_ERR)) {
                    printf("atan2(%g, %g) = %g, libm %g\n", (double)sp[a], (double)sp[b], (double)r, (double)ref);
                    bad++;
                }
                if (!same(wl_fminf(sp[a], sp[b]), fminf(sp[a], sp[b])) && !(sp[a] == 0.0f && sp[b] == 0.0f)) {
                    printf("fmin(%g, %g)\n", (double)sp[a], (double)sp[b]);
                    bad++;
                }
                if (!same(wl_fmaxf(sp[a], sp[b]), fmaxf(sp[a], sp[b])) && !(sp[a] == 0.0f && sp[b] == 0.0f)) {
                    printf("fmax(%g, %g)\n", (double)sp[a], (double)sp[b]);
                    bad++;
                }
            }
            if (!same(wl_sinf(sp[a]), sinf(sp[a])) && !(fabs((double)wl_sinf(sp[a]) - sin((double)sp[a])) <= 1e-7)) {
                printf("sin(%g)\n", (double)sp[a]);
                bad++;
            }
            if (!same(wl_cosf(sp[a]), cosf(sp[a])) && !(fabs((double)wl_cosf(sp[a]) - cos((double)sp[a])) <= 1e-7)) {
                printf("cos(%g)\n", (double)sp[a]);
                bad++;
            }
        }
        for (a = 0; a < n; a++) { /* floor and ceil: bit for bit libm's */
            bad += !same(wl_floorf(sp[a]), floorf(sp[a])) || !same(wl_ceilf(sp[a]), ceilf(sp[a]));
        }
        for (u = 0; u <= bits(3.0e7f); u += 97u) { /* every 97th float up to past 2^24, both signs */
            const float x = from_bits(u);
            if (!same(wl_floorf(x), floorf(x)) || !same(wl_ceilf(x), ceilf(x)) || !same(wl_floorf(-x), floorf(-x))
                || !same(wl_ceilf(-x), ceilf(-x))) {
                printf("floor/ceil(%.9g)\n", (double)x);
                bad++;
            }
        }
        for (k = 0; k < 6; k++) { /* beyond the polynomial: the quotient x / wl_sinf(x); NaN stays NaN */
            const float x = k == 5 ? NAN : (k & 1 ? -1.0f : 1.0f) * (k & 2 ? 3.0f : (k & 4 ? 1.0e30f : nextafterf(WL_XCSC_MAX, 4.0f)));
            bad += !same(wl_xcscf(x), x / wl_sinf(x));
        }
        for (k = 0; k < 4; k++) { /* just outside the Cody-Waite domain: within the bound of libm's answer */
            const float x = (k & 1 ? -1.0f : 1.0f) * (k & 2 ? 1.0e6f : nextafterf(WL_TRIG_MAX, 1.0e9f));
            bad += !(fabs((double)wl_sinf(x) - (double)sinf(x)) <= 2.0 * (double)WL_SINCOS_ERR);
            bad += !(fabs((double)wl_cosf(x) - (double)cosf(x)) <= 2.0 * (double)WL_SINCOS_ERR);
        }
    }
    printf("SPECIAL %d\n", bad);
    /* fmod, bit for bit */
    {
        static const float sp[] = { 0.0f, -0.0f, 1.0f, -1.0f, INFINITY, -INFINITY, NAN, 1e-45f, -1e-45f, 1.1754942e-38f,
            3.4e38f, 6.28318548f, -6.28318548f, 1.0e6f, -1.0e6f, 628318.8f };
        const int n = (int)(sizeof sp / sizeof sp[0]);
        int a, b;
        bad = 0;
        for (i = 0; i < 20000000u; i++) {
            const uint32_t ua = rnd() ^ (rnd() << 21);
            uint32_t ub = rnd() ^ (rnd() << 21);
            if (i % 3u == 0u) { /* exponents near each other: the long division's every step count */
                const uint32_t ea8 = (ua >> 23) & 0xffu, d = rnd() % 24u;
                ub = (ub & 0x807fffffu) | ((ea8 > d ? ea8 - d : 0u) << 23);
            }
            bad += !same(wl_fmodf(from_bits(ua), from_bits(ub)), fmodf(from_bits(ua), from_bits(ub)));
        }
        for (a = 0; a < n; a++) {
            for (b = 0; b < n; b++) {
                bad += !same(wl_fmodf(sp[a], sp[b]), fmodf(sp[a], sp[b]));
            }
        }
        printf("FMOD %d\n", bad);
    }
    /* sqrt, bit for bit: the integer path (soft-float targets) and the one this build uses */
    bad = 0;
    for (u = 0; u < 0xffffffe0u; u += 31u) {
        const float x = from_bits(u);
        bad += !same(wl_sqrtf_soft(x), sqrtf(x)) || !same(wl_sqrtf(x), sqrtf(x));
    }
    {
        static const float sq[] = { 0.0f, -0.0f, INFINITY, -INFINITY, NAN, -1.0f, 1e-45f, 3.4028235e38f, 4.0f, 2.0f };
        for (k = 0; k < (int)(sizeof sq / sizeof sq[0]); k++) {
            bad += !same(wl_sqrtf_soft(sq[k]), sqrtf(sq[k]));
        }
    }
    printf("SQRT %d\n", bad);
    sink = 0.0f;
    return 0;
}
