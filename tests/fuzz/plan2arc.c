/*
 * 2-arc planner harness, one vehicle: wl_plan2arc on the vehicle's admissible ICR set S, or on a
 * decoded S (1 to 4 sorted intervals, finite or open ends), with decoded goals.  After every solve
 * (docs/reliability.md): WL_OK, WL_ENO_SOLUTION or WL_EINVAL, the latter exactly for a bad argument;
 * arcs and cost zero unless WL_OK; the work within the stated worst case (WL_P2A_MAX_EVAL(E) point
 * and WL_P2A_MAX_STAT stationary evaluations, counted by a -DWL_P2A_STATS build); on WL_OK finite
 * arcs with the documented cost whose composition reaches the goal, and each ICR inside S.
 */
#include "fuzz.h"

#include "icr_sets.h" /* tests/c/ */
#include "wl_plan2arc.h"

/* rho inside S with a generous slack (the planner's own slack is far smaller) */
static int in_s(const wl_icr_set_t *S, double rho, double theta)
{
    int k;
    if (theta == 0.0) {
        return 1; /* straight: always admissible */
    }
    for (k = 0; k < S->n; k++) {
        const double lo = S->lo_fin[k] ? (double)S->lo[k] : -INFINITY, hi = S->hi_fin[k] ? (double)S->hi[k] : INFINITY;
        const double slack = 1e-3 * (1.0 + fabs(rho));
        if (rho >= lo - slack && rho <= hi + slack) {
            return 1;
        }
    }
    return 0;
}

int F(fuzz_plan2arc)(const uint8_t *data, size_t size);
int F(fuzz_plan2arc)(const uint8_t *data, size_t size)
{
    fz_in_t in;
    icr_set_buf_t own;
    const wl_icr_set_t *S = &F(vehicle).icr;
    wl_real_t x_ref = F(vehicle).x_ref;
    int solves;
    in.d = data;
    in.n = size;
    if (fz_byte(&in) & 1u) {
        /* a decoded S: sorted breakpoints, each interval [b_2k, b_2k+1], the outer ends maybe open */
        double b[8];
        int n = 1 + (int)(fz_byte(&in) % 4u), k, j;
        for (k = 0; k < 2 * n; k++) {
            b[k] = (double)((int)(fz_byte(&in) % 200u) - 100) / 10.0 + (k > 0 ? 0.0 : 0.0);
        }
        for (k = 1; k < 2 * n; k++) { /* insertion sort */
            for (j = k; j > 0 && b[j] < b[j - 1]; j--) {
                const double t = b[j];
                b[j] = b[j - 1];
                b[j - 1] = t;
            }
        }
        icr_set_begin(&own);
        for (k = 0; k < n; k++) {
            const int lo_fin = !(k == 0 && (fz_byte(&in) & 1u));
            const int hi_fin = !(k == n - 1 && (fz_byte(&in) & 1u));
            if (k > 0 && !((wl_real_t)b[2 * k] > own.hi[k - 1])) {
                return 0; /* touching intervals are one interval: not a valid S */
            }
            icr_set_add(&own, b[2 * k], lo_fin, b[2 * k + 1], hi_fin);
        }
        S = &own.S;
        x_ref = (wl_real_t)((int)(fz_byte(&in) % 21u) - 10) / WL_C(10.0);
    }
    for (solves = 0; solves < 8 && in.n > 0; solves++) {
        const wl_real_t x = fz_real(&in), y = fz_real(&in), h = fz_real(&in);
        const wl_real_t goal[3] = { x, y, h };
        const int ok = fz_arg_ok(x) && fz_arg_ok(y) && fz_arg_ok(h);
        wl_real_t arcs[4] = { WL_C(9.0), WL_C(9.0), WL_C(9.0), WL_C(9.0) }, cost = WL_C(9.0);
        wl_p2a_stats_t stats;
        wl_status_t st;
        int k;
        fz_stats.calls++;
        st = wl_plan2arc(S, x_ref, goal, arcs, &cost, &stats);
        FZ_TRACE("%s plan2arc S(%d intervals, %d ends, first [%g, %g] fin %d %d) x_ref %g goal %.9g %.9g %.9g -> %d arcs %.9g %.9g %.9g %.9g cost %.9g evals %ld %ld\n",
            WL_VEH_STR(VEH), S->n, S->n_end, (double)S->lo[0], (double)S->hi[0], S->lo_fin[0], S->hi_fin[0], (double)x_ref,
            (double)x, (double)y, (double)h, (int)st, (double)arcs[0], (double)arcs[1], (double)arcs[2], (double)arcs[3],
            (double)cost, stats.n_eval, stats.n_stat);
#if FUZZ_INJECT == 4
        stats.n_eval += WL_P2A_MAX_EVAL(S->n_end) + 1; /* planted defect: more work than the bound */
#endif
        FZ_CHECK(fz_valid_status(st) && (st == WL_OK || st == WL_ENO_SOLUTION || st == WL_EINVAL),
            "plan2arc: undocumented status");
        FZ_CHECK((st == WL_EINVAL) == !ok, "plan2arc: WL_EINVAL must mean exactly a bad argument");
        FZ_CHECK(stats.n_eval >= 0 && stats.n_eval <= (long)WL_P2A_MAX_EVAL(S->n_end), "plan2arc: more point evaluations than WL_P2A_MAX_EVAL");
        FZ_CHECK(stats.n_stat >= 0 && stats.n_stat <= (long)WL_P2A_MAX_STAT, "plan2arc: more stationary evaluations than WL_P2A_MAX_STAT");
        if (st != WL_OK) {
            FZ_CHECK(arcs[0] == WL_C(0.0) && arcs[1] == WL_C(0.0) && arcs[2] == WL_C(0.0) && arcs[3] == WL_C(0.0)
                && cost == WL_C(0.0), "plan2arc: outputs not zeroed on failure");
            continue;
        }
        for (k = 0; k < 4; k++) {
            FZ_CHECK(isfinite(arcs[k]), "plan2arc: arc not finite");
        }
        {
            /* compose the two arcs about R (in double) and compare with the goal of the origin */
            const double L1 = arcs[1], L2 = arcs[3], t1 = arcs[0], t2 = arcs[2], xr = x_ref;
            const double c1 = fabs(L1) + fabs(L2) + fabs(fabs(L1) - fabs(L2));
            double px = 0.0, py = 0.0, ph = 0.0, err, herr, scale;
            int a;
            FZ_CHECK(fabs((double)cost - c1) <= 1e-4 * (1.0 + c1), "plan2arc: cost is not |L1| + |L2| + ||L1| - |L2||");
            FZ_CHECK(in_s(S, t1 != 0.0 ? L1 / t1 : 0.0, t1) && in_s(S, t2 != 0.0 ? L2 / t2 : 0.0, t2), "plan2arc: an ICR outside S");
            for (a = 0; a < 2; a++) { /* R moves along a circle of the arc's length and turn */
                const double L = a ? L2 : L1, t = a ? t2 : t1;
                const double dx = fabs(t) < 1e-9 ? L : L * sin(t) / t, dy = fabs(t) < 1e-9 ? L * t / 2.0 : L * (1.0 - cos(t)) / t;
                px += cos(ph) * dx - sin(ph) * dy;
                py += sin(ph) * dx + cos(ph) * dy;
                ph += t;
            }
            /* R starts at (xr, 0); the goal of R is the goal pose applied to (xr, 0) */
            {
                const double gx = (double)x + cos((double)h) * xr - xr, gy = (double)y + sin((double)h) * xr;
                scale = 1.0 + fabs((double)x) + fabs((double)y) + fabs(L1) + fabs(L2);
                err = hypot(px - gx, py - gy);
                herr = remainder(ph - (double)h, 2.0 * 3.14159265358979323846);
            }
            /* the heading's own rounding (below one ulp of |heading|, see below) moves R's goal by |x_ref| times it */
            FZ_CHECK(err <= 1e-3 * scale + 64.0 * FZ_EPS * fabs((double)h) * fabs(xr), "plan2arc: the arcs do not reach the goal");
            /* + a few roundings of |heading| itself: a float build wraps a heading of 1e6 rad to within 0.03 rad,
             * less than the float's own spacing there (0.0625): the input carries no finer information */
            FZ_CHECK(fabs(herr) <= 1e-3 + 2e-5 * scale + 64.0 * FZ_EPS * fabs((double)h),
                "plan2arc: the arcs do not reach the goal heading");
        }
    }
    return 0;
}
