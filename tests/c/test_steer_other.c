/*
 * The slow steer choice of one rolling steered wheel, wl_steer_other (csrc/wl_kinematics.h), called directly
 * with the cases the per-wheel fast paths leave to it and random motions rarely give:
 *   - narrow limits (inside (-pi, pi)): an angle inside whose flip is not is taken, driven forward, even with
 *     the previous angle nearer the flip; both inside and the flip nearer: the flip, driven backwards; neither
 *     inside: WL_ESTEER_LIMIT with steer, drive and top untouched;
 *   - wide limits (the search over a + k pi): a candidate within WL_LIMIT_EPS past the upper (lower) limit is
 *     clamped onto it and chosen when the previous angle is there (odd k: driven backwards); limits that hold
 *     no a + k pi (|k| <= 3; a range the vehicle file does not allow, lo < 0 < hi being required):
 *     WL_ESTEER_LIMIT, outputs untouched;
 *   - *top becomes max(*top, |drive|).
 * Written for issue 22 point 11 (tests/coverage/run.py: branches no other test took).  Built with the library:
 *     cc -std=c99 -I csrc tests/c/test_steer_other.c csrc/(all .c files) -lm      (-DWL_DOUBLE for double)
 * Prints "ok" (exit 0), or each failed check and exits 1.
 */
#include <stdio.h>

#include "wl_kinematics.h"

static int failures;

#define CHECK(cond)                                                         \
    do {                                                                    \
        if (!(cond)) {                                                      \
            printf("%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond); \
            failures++;                                                     \
        }                                                                   \
    } while (0)

static wl_real_t steer, drive, top;

/* wl_steer_other for a wheel at angle a rolling at mag 2 (slow 0.001), previous angle p, limits [lo, hi]. */
static wl_status_t pick(wl_real_t a, wl_real_t p, wl_real_t lo, wl_real_t hi, int narrow)
{
    const wl_steer_case_t c = { a, WL_C(2.0), WL_C(0.001), p };
    const wl_steer_range_t r = { lo, hi };
    steer = WL_C(9.0);
    drive = WL_C(9.0);
    top = WL_C(0.5);
    return wl_steer_other(c, r, narrow, &steer, &drive, &top);
}

int main(void)
{
    const wl_real_t d = WL_C(6e-7); /* < WL_LIMIT_EPS */
    /* narrow [-3, 3]: a = 0.1 inside, its flip 0.1 - pi outside: a, though p is at the flip */
    CHECK(pick(WL_C(0.1), WL_C(-3.0), WL_C(-3.0), WL_C(3.0), 1) == WL_OK);
    CHECK(steer == WL_C(0.1) && drive == WL_C(2.0) && top == WL_C(2.0));
    /* both inside, p nearer the flip: the flip, backwards */
    CHECK(pick(WL_C(0.5), WL_C(-2.5), WL_C(-3.0), WL_C(3.0), 1) == WL_OK);
    CHECK(steer == WL_C(0.5) - WL_PI && drive == WL_C(-2.0) && top == WL_C(2.0));
    /* both inside, p nearer a: a */
    CHECK(pick(WL_C(0.5), WL_C(0.4), WL_C(-3.0), WL_C(3.0), 1) == WL_OK && steer == WL_C(0.5) && drive == WL_C(2.0));
    /* narrow [-0.5, 0.5]: neither 1.5 nor 1.5 - pi fits */
    CHECK(pick(WL_C(1.5), WL_C(0.0), WL_C(-0.5), WL_C(0.5), 1) == WL_ESTEER_LIMIT);
    CHECK(steer == WL_C(9.0) && drive == WL_C(9.0) && top == WL_C(0.5));
    /* wide [-3.5, 3.5]: a + pi lands d past 3.5, p at the limit: clamped onto it, backwards */
    CHECK(pick(WL_C(3.5) - WL_PI + d, WL_C(3.5), WL_C(-3.5), WL_C(3.5), 0) == WL_OK);
    CHECK(steer == WL_C(3.5) && drive == WL_C(-2.0) && top == WL_C(2.0));
    /* a - pi lands d past -3.5 */
    CHECK(pick(WL_C(-3.5) + WL_PI - d, WL_C(-3.5), WL_C(-3.5), WL_C(3.5), 0) == WL_OK);
    CHECK(steer == WL_C(-3.5) && drive == WL_C(-2.0) && top == WL_C(2.0));
    /* the same a with p at 0: a itself, forward (its flip is pi away from p) */
    CHECK(pick(WL_C(3.5) - WL_PI + d, WL_C(0.0), WL_C(-3.5), WL_C(3.5), 0) == WL_OK);
    CHECK(steer == WL_C(3.5) - WL_PI + d && drive == WL_C(2.0));
    /* wide limits [3.2, 3.3] hold none of 0 + k pi */
    CHECK(pick(WL_C(0.0), WL_C(3.25), WL_C(3.2), WL_C(3.3), 0) == WL_ESTEER_LIMIT);
    CHECK(steer == WL_C(9.0) && drive == WL_C(9.0) && top == WL_C(0.5));
    if (failures != 0) {
        printf("%d failed\n", failures);
        return 1;
    }
    printf("ok\n");
    return 0;
}
