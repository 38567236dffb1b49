/*
 * The 2-arc planner's stationary point (wl_p2a_stationary_point, the test access of -DWL_P2A_STATS builds,
 * csrc/wl_plan2arc.h) where G(w) = sin w sin(w + c) - w sin c is exactly 0 in this precision's closed form at
 * an end of the bracket [-pi/2, pi/2] it searches: that end is the root returned (float: c = 1.5657158, G 0 at
 * the lower end 0.0050805; c = -1.5629137, at the upper end -0.0078827; double: c = -1.5708020113840142 and
 * 1.5708020113837244, the ends +-5.68e-6), |G(root)| within rounding.  For c = 1 (the header's example, root
 * 0.866) and c = -1 the root is a zero of G.  Written for issue 22 point 11 (tests/coverage/run.py: branches no
 * other test took; float's two values of c found by scanning [-3.2, 3.2] in 20 million steps, double's by
 * scanning near pi/2 + 5.68e-6, where G's closed form at the end changes sign).  Built with the library and
 * -DWL_P2A_STATS:
 *     cc -std=c99 -DWL_P2A_STATS -I csrc tests/c/test_plan2arc_stationary.c csrc/(all .c files) -lm
 * Prints "ok" (exit 0), or each failed check and exits 1.
 */
#include <math.h>
#include <stdio.h>

#include "wl_plan2arc.h"

static int failures;

#define CHECK(cond)                                                         \
    do {                                                                    \
        if (!(cond)) {                                                      \
            printf("%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond); \
            failures++;                                                     \
        }                                                                   \
    } while (0)

static double g_of(double w, double c)
{
    return sin(w) * sin(w + c) - w * sin(c);
}

int main(void)
{
    wl_real_t root = WL_C(9.0);
    CHECK(wl_p2a_stationary_point(WL_C(1.0), &root) == 1 && fabs((double)root - 0.866) <= 1e-3);
    CHECK(fabs(g_of((double)root, 1.0)) <= 1e-5);
    CHECK(wl_p2a_stationary_point(WL_C(-1.0), &root) == 1 && fabs(g_of((double)root, -1.0)) <= 1e-5);
#ifdef WL_DOUBLE
    {
        /* c = -(pi/2 + 5.68e-6): G 0 at the lower end 5.68e-6; c = pi/2 + 5.68e-6: at the upper end -5.68e-6 */
        const wl_real_t c_lo = -1.5708020113840142, c_hi = 1.5708020113837244;
        CHECK(wl_p2a_stationary_point(c_lo, &root) == 1 && root > 5.6e-6 && root < 5.8e-6);
        CHECK(fabs(g_of(root, c_lo)) <= 1e-15);
        CHECK(wl_p2a_stationary_point(c_hi, &root) == 1 && root < -5.6e-6 && root > -5.8e-6);
        CHECK(fabs(g_of(root, c_hi)) <= 1e-15);
    }
#else
    {
        const double half_pi = 1.5707963267948966;
        const wl_real_t c_lo = 1.5657157897949219f, c_hi = -1.5629136562347412f;
        /* the bracket's end pi/2 - c (mod pi) is the root: 0.0050805 (lower end), -0.0078827 (upper end) */
        CHECK(wl_p2a_stationary_point(c_lo, &root) == 1 && root > WL_C(0.0));
        CHECK(fabs((double)root - (half_pi - (double)c_lo)) <= 1e-6 && fabs(g_of((double)root, (double)c_lo)) <= 1e-6);
        CHECK(wl_p2a_stationary_point(c_hi, &root) == 1 && root < WL_C(0.0));
        CHECK(fabs((double)root - (half_pi - (double)c_hi - 3.141592653589793)) <= 1e-6);
        CHECK(fabs(g_of((double)root, (double)c_hi)) <= 1e-6);
    }
#endif
    if (failures != 0) {
        printf("%d failed\n", failures);
        return 1;
    }
    printf("ok\n");
    return 0;
}
