/*
 * The float kernels of csrc/wl_math.h at the special values, against libm: zeros of both signs, +-1, the largest
 * and subnormal magnitudes, infinities and NaN for wl_sinf, wl_cosf, wl_sincosf, wl_atan2f (every pair),
 * wl_fminf, wl_fmaxf (a NaN loses to a number), wl_floorf and wl_ceilf (bit for bit, also on integers past 2^23),
 * wl_xcscf beyond its polynomial (the quotient x / wl_sinf(x)), sin and cos outside the Cody-Waite domain
 * (the integer Payne-Hanek reduction, every binade to 2^127), wl_fmodf and wl_sqrtf_soft bit for bit.  The cheap part of tests/c/math_check.c's SPECIAL line, for the coverage run (its dense
 * sweeps take minutes in a -O0 coverage build); written for issue 22 point 11.
 *     cc -std=c99 -I csrc tests/c/test_math_special.c -lm
 * Prints "ok" (exit 0), or each mismatch and exits 1.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "wl_math.h"

static int same(float a, float b)
{
    return memcmp(&a, &b, sizeof a) == 0 || (a != a && b != b);
}

static int near(float got, double want, double tol)
{
    return fabs((double)got - want) <= tol;
}

int main(void)
{
    const float sp[] = { 0.0f, -0.0f, 1.0f, -1.0f, 3.0e38f, -3.0e38f, 1.0e-40f, -1.0e-40f, INFINITY, -INFINITY, NAN };
    const int n = (int)(sizeof sp / sizeof sp[0]);
    int a, b, k, bad = 0;
    for (a = 0; a < n; a++) {
        const float x = sp[a];
        float s, c;
        for (b = 0; b < n; b++) {
            const float y = sp[b], r = wl_atan2f(x, y), ref = atan2f(x, y);
            if (!same(r, ref) && !near(r, (double)ref, (double)WL_ATAN2_ERR)) {
                printf("atan2(%g, %g) = %g, libm %g\n", (double)x, (double)y, (double)r, (double)ref);
                bad++;
            }
            if (!(x == 0.0f && y == 0.0f)
                && (!same(wl_fminf(x, y), fminf(x, y)) || !same(wl_fmaxf(x, y), fmaxf(x, y)))) {
                printf("fmin/fmax(%g, %g)\n", (double)x, (double)y);
                bad++;
            }
        }
        wl_sincosf(x, &s, &c);
        if ((!same(wl_sinf(x), sinf(x)) && !near(wl_sinf(x), sin((double)x), 1e-7))
            || (!same(wl_cosf(x), cosf(x)) && !near(wl_cosf(x), cos((double)x), 1e-7)) || !same(s, wl_sinf(x))
            || !same(c, wl_cosf(x))) {
            printf("sin/cos(%g)\n", (double)x);
            bad++;
        }
        if (!same(wl_floorf(x), floorf(x)) || !same(wl_ceilf(x), ceilf(x))) {
            printf("floor/ceil(%g)\n", (double)x);
            bad++;
        }
    }
    for (k = 0; k < 8; k++) { /* around and past 2^23: floor and ceil of integers and halves */
        const float x = (k & 1 ? -1.0f : 1.0f) * (k & 2 ? 8388608.0f : 8388607.5f) * (k & 4 ? 4.0f : 1.0f);
        if (!same(wl_floorf(x), floorf(x)) || !same(wl_ceilf(x), ceilf(x))) {
            printf("floor/ceil(%.9g)\n", (double)x);
            bad++;
        }
    }
    for (k = 0; k < 6; k++) { /* beyond the polynomial: the quotient x / wl_sinf(x); NaN stays NaN */
        const float x =
            k == 5 ? NAN : (k & 1 ? -1.0f : 1.0f) * (k & 2 ? 3.0f : (k & 4 ? 1.0e30f : nextafterf(WL_XCSC_MAX, 4.0f)));
        if (!same(wl_xcscf(x), x / wl_sinf(x))) {
            printf("xcsc(%g)\n", (double)x);
            bad++;
        }
    }
    for (k = 0; k < 4 + 2 * 116; k++) { /* outside the Cody-Waite domain (wl_reduce_pio2_big): within
                                            * WL_SINCOS_ERR of sin, cos in double, sincos the same bits */
        const float x = (k & 1 ? -1.0f : 1.0f)
            * (k < 4 ? (k & 2 ? 1.0e6f : nextafterf(WL_TRIG_MAX, 1.0e9f)) : ldexpf(1.37f, 12 + (k - 4) / 2));
        float s, c;
        wl_sincosf(x, &s, &c);
        if (!near(wl_sinf(x), sin((double)x), (double)WL_SINCOS_ERR)
            || !near(wl_cosf(x), cos((double)x), (double)WL_SINCOS_ERR) || !same(s, wl_sinf(x))
            || !same(c, wl_cosf(x))) {
            printf("sin/cos(%g) outside the domain\n", (double)x);
            bad++;
        }
    }
    { /* wl_fmodf bit for bit fmodf: the special values, subnormals, and quotients of every size */
        const float fm[] = { 0.0f, -0.0f, 1.0f, -1.0f, 2.0f, 7.0f, 5.5f, 1.0e-45f, 3.0e-41f, 1.0e-40f, 1.1754942e-38f,
            1.0e-30f, 6.28318548f, 628318.8f, 1.0e30f, 3.4e38f, INFINITY, -INFINITY, NAN, -7.25f, -1.0e-40f };
        const int nf = (int)(sizeof fm / sizeof fm[0]);
        for (a = 0; a < nf; a++) {
            for (b = 0; b < nf; b++) {
                if (!same(wl_fmodf(fm[a], fm[b]), fmodf(fm[a], fm[b]))) {
                    printf("fmod(%g, %g)\n", (double)fm[a], (double)fm[b]);
                    bad++;
                }
            }
        }
        /* wl_sqrtf_soft (the soft-float targets' square root) bit for bit sqrtf */
        for (a = 0; a < nf; a++) {
            if (!same(wl_sqrtf_soft(fm[a]), sqrtf(fm[a]))) {
                printf("sqrt_soft(%g)\n", (double)fm[a]);
                bad++;
            }
        }
        for (k = 0; k < 64; k++) {
            const float x = ldexpf(1.0f + (float)k / 64.0f, k - 32);
            if (!same(wl_sqrtf_soft(x), sqrtf(x)) || !same(wl_sqrtf(x), sqrtf(x))) {
                printf("sqrt(%g)\n", (double)x);
                bad++;
            }
        }
    }
    if (bad != 0) {
        printf("FAILED %d\n", bad);
        return 1;
    }
    printf("ok\n");
    return 0;
}
