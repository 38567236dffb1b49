/*
 * The argument contract of the library's 2-arc planner (wl_plan2arc, csrc/wl_plan2arc.h): WL_EINVAL for a
 * NULL output or goal, for an admissible set that is not well formed or too large for the buffers (each
 * field in turn), and for a NaN, infinite or |x| > WL_INPUT_MAX x_ref or goal; the outputs (arcs, cost and
 * the work counters) zeroed whenever they can be written; and S = the whole line given with no endpoint
 * array (n_end 0, ends NULL) accepted, the plan reaching the goal.  Written for issue 22 point 11
 * (tests/coverage/run.py: branches no other test took).  Built with the whole library:
 *     cc -std=c99 -I csrc tests/c/test_plan2arc_contract.c csrc/(all .c files) -lm   (-DWL_DOUBLE for double)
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

/* A call whose outputs start non-zero: the status, and whether every output was zeroed. */
static wl_status_t plan(const wl_icr_set_t *S, wl_real_t x_ref, const wl_real_t *goal, int *zeroed)
{
    wl_real_t arcs[4] = { WL_C(9.0), WL_C(9.0), WL_C(9.0), WL_C(9.0) }, cost = WL_C(9.0);
    wl_p2a_stats_t stats;
    wl_status_t st;
    stats.n_eval = 7;
    stats.n_stat = 7;
    st = wl_plan2arc(S, x_ref, goal, arcs, &cost, &stats);
    *zeroed = arcs[0] == WL_C(0.0) && arcs[1] == WL_C(0.0) && arcs[2] == WL_C(0.0) && arcs[3] == WL_C(0.0)
        && cost == WL_C(0.0) && stats.n_eval == 0 && stats.n_stat == 0;
    return st;
}

int main(void)
{
    const wl_real_t nan = (wl_real_t)NAN, inf = (wl_real_t)INFINITY, big = WL_INPUT_MAX * WL_C(2.0);
    const wl_real_t goal[3] = { WL_C(2.0), WL_C(1.0), WL_C(0.5) };
    icr_set_buf_t buf;
    wl_real_t arcs[4], cost = WL_C(9.0);
    int k, zeroed;
    icr_set_begin(&buf);
    icr_set_add(&buf, -1.0, 0, -2.0, 1); /* (-inf, -2] and [2, inf): the ICR never between */
    icr_set_add(&buf, 2.0, 1, 1.0, 0);
    CHECK(plan(&buf.S, WL_C(0.0), goal, &zeroed) == WL_OK);
    /* no arcs or no cost: nothing to write */
    CHECK(wl_plan2arc(&buf.S, WL_C(0.0), goal, NULL, &cost, NULL) == WL_EINVAL && cost == WL_C(9.0));
    CHECK(wl_plan2arc(&buf.S, WL_C(0.0), goal, arcs, NULL, NULL) == WL_EINVAL);
    /* no goal */
    CHECK(plan(&buf.S, WL_C(0.0), NULL, &zeroed) == WL_EINVAL && zeroed);
    /* a set that is not well formed: each field in turn */
    CHECK(plan(NULL, WL_C(0.0), goal, &zeroed) == WL_EINVAL && zeroed);
    for (k = 0; k < 10; k++) {
        wl_icr_set_t S = buf.S;
        switch (k) {
        case 0:
            S.n = 0;
            break;
        case 1:
            S.n = WL_P2A_MAX_INTERVALS + 1;
            break;
        case 2:
            S.n_end = -1;
            break;
        case 3:
            S.n_end = WL_P2A_ENDPOINT_CAP + 1;
            break;
        case 4:
            S.lo = NULL;
            break;
        case 5:
            S.hi = NULL;
            break;
        case 6:
            S.lo_fin = NULL;
            break;
        case 7:
            S.hi_fin = NULL;
            break;
        case 8:
            S.ends = NULL;
            break;
        default:
            S.n = -1;
            break;
        }
        CHECK(plan(&S, WL_C(0.0), goal, &zeroed) == WL_EINVAL && zeroed);
    }
    /* a bad reference point or goal: each in turn, NaN, infinite, too large */
    for (k = 0; k < 12; k++) {
        const wl_real_t bad = k % 3 == 0 ? nan : (k % 3 == 1 ? -inf : big);
        wl_real_t g[3] = { WL_C(2.0), WL_C(1.0), WL_C(0.5) }, x_ref = WL_C(0.0);
        if (k / 3 == 0) {
            x_ref = bad;
        } else {
            g[k / 3 - 1] = bad;
        }
        CHECK(plan(&buf.S, x_ref, g, &zeroed) == WL_EINVAL && zeroed);
    }
    /* the whole line, with no endpoint array: accepted, the two arcs end at the goal */
    {
        const wl_real_t lo = WL_C(0.0), hi = WL_C(0.0);
        const unsigned char fin = 0u;
        wl_icr_set_t S;
        S.n = 1;
        S.lo = &lo;
        S.hi = &hi;
        S.lo_fin = &fin;
        S.hi_fin = &fin;
        S.n_end = 0;
        S.ends = NULL;
        CHECK(wl_plan2arc(&S, WL_C(0.0), goal, arcs, &cost, NULL) == WL_OK && cost > WL_C(0.0));
        {
            /* compose the arcs (theta, L): a turn of theta over arc length L, twice */
            double x = 0.0, y = 0.0, h = 0.0;
            int a;
            for (a = 0; a < 2; a++) {
                const double t = (double)arcs[2 * a], L = (double)arcs[2 * a + 1];
                const double c = fabs(t) > 1e-12 ? L / t : 0.0;
                if (fabs(t) > 1e-12) {
                    x += c * (sin(h + t) - sin(h));
                    y += c * (cos(h) - cos(h + t));
                } else {
                    x += L * cos(h);
                    y += L * sin(h);
                }
                h += t;
            }
            CHECK(fabs(x - 2.0) < 1e-3 && fabs(y - 1.0) < 1e-3
                && fabs(remainder(h - 0.5, 2.0 * 3.14159265358979323846)) < 1e-3);
        }
    }
    if (failures != 0) {
        printf("FAILED %d\n", failures);
        return 1;
    }
    printf("ok\n");
    return 0;
}
