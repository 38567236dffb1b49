/*
 * The library's 2-arc planner (csrc/wl_plan2arc.c) on goals and admissible sets at its edges:
 *   - a heading of exactly 1024 turns as this precision writes 2 pi (1024 M): float plans it as its true
 *     remainder 1024 (M - 2 pi), 1.8e-4 rad, the same arcs as that heading given directly; double's remainder
 *     (2.5e-13) is within WL_P2A_HEADING_SNAP and the heading is planned as 0, the same arcs as heading 0;
 *   - sets of one interval with a finite end, [WL_P2A_RHO_TOL_ABS / 100, inf) (its lower bound on |rho| rounds
 *     to 0) and (-inf, -2]: the plan is found and both ICRs (rho = L / theta of each arc turning) lie in the set;
 *   - a turn in place (goal (0, 0, 1)) with 0 an endpoint of S = [0, inf): planned about R, no length, cost 0;
 *   - the car's set given in decreasing order (wl_plan2arc does not require order): the same cost;
 *   - a goal straight sideways with no heading change, (0, 1, 0), on the whole line: the S-curve of two half
 *     circles of radius 1/4, cost pi / 2;
 *   - a goal (1, y, 0) with y the smallest subnormal: the S-curve's radius overflows, the straight line is
 *     planned (no turn, L1 + L2 = 1).
 * Written for issue 22 point 11 (tests/coverage/run.py: branches no other test took).  Built with the library:
 *     cc -std=c99 -I csrc tests/c/test_plan2arc_edges.c csrc/(all .c files) -lm      (-DWL_DOUBLE for double)
 * Prints "ok" (exit 0), or each failed check and exits 1.
 */
#include <math.h>
#include <stdio.h>

#include "icr_sets.h"

static int failures;

#define CHECK(cond)                                                         \
    do {                                                                    \
        if (!(cond)) {                                                      \
            printf("%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond); \
            failures++;                                                     \
        }                                                                   \
    } while (0)

static wl_real_t arcs[4], cost;

static wl_status_t plan(const wl_icr_set_t *S, wl_real_t x, wl_real_t y, wl_real_t h)
{
    const wl_real_t goal[3] = { x, y, h };
    return wl_plan2arc(S, WL_C(0.0), goal, arcs, &cost, NULL);
}

/* Each turning arc's ICR rho = L / theta within [lo, hi] (an infinite end: unbounded), 1e-6 slack. */
static int icrs_in(double lo, double hi)
{
    int k;
    for (k = 0; k < 4; k += 2) {
        if (arcs[k] != WL_C(0.0)) {
            const double rho = (double)arcs[k + 1] / (double)arcs[k];
            if (!(rho >= lo - 1e-6 && rho <= hi + 1e-6)) {
                return 0;
            }
        }
    }
    return 1;
}

static int same_arcs(const wl_real_t *a)
{
    return a[0] == arcs[0] && a[1] == arcs[1] && a[2] == arcs[2] && a[3] == arcs[3];
}

int main(void)
{
    const wl_real_t M = WL_C(2.0) * WL_PI, turns = WL_C(1024.0);
    icr_set_buf_t all, right, left, zero, car, rac;
    wl_real_t first[4];
    int k;
    icr_set_begin(&all);
    icr_set_add(&all, 0.0, 0, 0.0, 0);
    icr_set_begin(&left);
    icr_set_add(&left, (double)WL_P2A_RHO_TOL_ABS * 0.01, 1, 0.0, 0);
    icr_set_begin(&right);
    icr_set_add(&right, 0.0, 0, -2.0, 1);

    /* 1024 M */
    CHECK(plan(&all.S, WL_C(2.0), WL_C(1.0), turns * M) == WL_OK);
    for (k = 0; k < 4; k++) {
        first[k] = arcs[k];
    }
#ifdef WL_DOUBLE
    CHECK(plan(&all.S, WL_C(2.0), WL_C(1.0), WL_C(0.0)) == WL_OK && same_arcs(first));
#else
    /* M - 2 pi in float: 1.748455600074497e-07 (M - 2 pi as double computes it, 1.7484556e-07) */
    CHECK(WL_FABS((wl_real_t)((double)M - 6.283185307179586) - WL_C(1.748455600074497e-07)) <= WL_C(1e-13));
    CHECK(plan(&all.S, WL_C(2.0), WL_C(1.0), turns * WL_C(1.748455600074497e-07)) == WL_OK && same_arcs(first));
    CHECK(plan(&all.S, WL_C(2.0), WL_C(1.0), WL_C(0.0)) == WL_OK && !same_arcs(first));
#endif

    /* one interval with a finite end */
    CHECK(plan(&left.S, WL_C(2.0), WL_C(1.0), WL_C(0.5)) == WL_OK && icrs_in(0.0, INFINITY));
    CHECK(plan(&right.S, WL_C(3.0), WL_C(-1.0), WL_C(-0.3)) == WL_OK && icrs_in(-INFINITY, -2.0));

    /* a turn in place with 0 an endpoint of S, [0, inf) (its line angle undefined: skipped): L = 0, cost 0 */
    icr_set_begin(&zero);
    icr_set_add(&zero, 0.0, 1, 0.0, 0);
    CHECK(plan(&zero.S, WL_C(0.0), WL_C(0.0), WL_C(1.0)) == WL_OK && cost == WL_C(0.0));
    CHECK(arcs[1] == WL_C(0.0) && arcs[3] == WL_C(0.0) && WL_FABS(arcs[0] + arcs[2] - WL_C(1.0)) <= WL_C(1e-6));

    /* the car's set (-inf, -2], [2, inf) given in decreasing order (wl_plan2arc does not ask for order): the
     * same plan as in increasing order */
    icr_set_begin(&car);
    icr_set_add(&car, 0.0, 0, -2.0, 1);
    icr_set_add(&car, 2.0, 1, 0.0, 0);
    icr_set_begin(&rac);
    icr_set_add(&rac, 2.0, 1, 0.0, 0);
    icr_set_add(&rac, 0.0, 0, -2.0, 1);
    CHECK(plan(&car.S, WL_C(3.0), WL_C(1.0), WL_C(0.4)) == WL_OK);
    for (k = 0; k < 4; k++) {
        first[k] = arcs[k];
    }
    {
        const wl_real_t c0 = cost;
        CHECK(plan(&rac.S, WL_C(3.0), WL_C(1.0), WL_C(0.4)) == WL_OK && WL_FABS(cost - c0) <= WL_C(1e-6) * c0);
        for (k = 0; k < 4; k += 2) { /* each turning arc's ICR in the set: |rho| >= 2 */
            CHECK(arcs[k] == WL_C(0.0) || WL_FABS(arcs[k + 1] / arcs[k]) >= WL_C(2.0) - WL_C(1e-5));
        }
    }

    /* straight sideways: two half circles of radius 1/4 */
    CHECK(plan(&all.S, WL_C(0.0), WL_C(1.0), WL_C(0.0)) == WL_OK);
    CHECK(WL_FABS(cost - WL_PI / WL_C(2.0)) <= WL_C(1e-5) && WL_FABS(WL_FABS(arcs[0]) - WL_PI) <= WL_C(1e-5));
    CHECK(arcs[2] == -arcs[0] && icrs_in(-0.25 - 1e-6, 0.25 + 1e-6));

    /* the smallest subnormal sideways: straight */
    {
#ifdef WL_DOUBLE
        const wl_real_t tiny = 4.9406564584124654e-324;
#else
        const wl_real_t tiny = 1.40129846e-45f;
#endif
        CHECK(tiny > WL_C(0.0));
        CHECK(plan(&all.S, WL_C(1.0), tiny, WL_C(0.0)) == WL_OK);
        CHECK(arcs[0] == WL_C(0.0) && arcs[2] == WL_C(0.0) && WL_FABS(arcs[1] + arcs[3] - WL_C(1.0)) <= WL_C(1e-6));
    }
    if (failures != 0) {
        printf("%d failed\n", failures);
        return 1;
    }
    printf("ok\n");
    return 0;
}
