/* SPDX-License-Identifier: MIT */
/*
 * Part of wlgen's C library, which `wlgen generate` copies into its output's wl/ folder.
 * Firmware may ship this file, changed or not, in source or object form, under terms of
 * its choice and without this notice or any other attribution: the additional permission
 * for generated files in wlgen's LICENSE (wlgen itself is MIT licensed).
 */
/*
 * wl_plan2arc.h: the optimal 2-arc planner on any admissible ICR set.
 *
 * The cheapest pair of arcs about ICRs on the reference line x = x_ref that
 * takes the origin to the goal pose (x, y, heading), both ICRs inside the
 * admissible set S, cost |L1| + |L2| + ||L1| - |L2||, L measured at R.  The
 * method and the argument for global optimality are in wlgen/backends/plan2arc.py (the
 * Python planner, the same search with the same function names, cross-checked
 * against this one): two branches theta1 + theta2 = H (mod 2 pi), each split
 * into two halves; on each half the candidates are the breakpoints (ends,
 * rho = inf, L = 0, the stationary points of L1 and L2, rho1 or rho2 on a
 * finite endpoint of S), the ends of every feasible piece between them and
 * the crossing |L1| = |L2| inside it (the ITP method: at most N_BISECT + 1
 * steps, a final bracket no wider than N_BISECT bisection steps would leave;
 * the stationary points are closed-form up to a fitted polynomial and
 * WL_P2A_STAT_NEWTON Newton steps); the branch theta1 + theta2 = H -+ 2 pi
 * is skipped when its lower bound max(r, |Theta| rho_min) on the cost is above
 * the cheapest of the first branch by more than TIE_REL, and so is a piece whose
 * bound from |L1|, |L2| at its ends (both monotone on it) is; H == 0 is the closed-form
 * S-curve / straight line.  Every candidate is accepted only if both ICRs are
 * in S and the arcs, composed, reach the goal of R.  Costs within TIE_REL of
 * the cheapest tie and go to the smaller |L1| + |L2|.  The point maps
 * (wl_map_p2a_*) are emitted from CasADi into wl_maps.h; the tolerances and
 * the work bound come from wlgen/abi.py through wl_abi.h.
 *
 * Worst-case work (fixed; no recursion, no allocation, no data-dependent loop
 * bound), E = S->n_end finite endpoints: at most WL_P2A_MAX_EVAL(E) =
 * 4 (NB + (NB - 1) (WL_P2A_N_BISECT + 1 + 2 + 2 WL_P2A_N_NUDGE)), NB = 8 + 2 E, point
 * evaluations (each followed by at most one membership scan of S per ICR and
 * one reach test) and WL_P2A_MAX_STAT = 4 WL_P2A_STAT_NEWTON
 * stationary-function evaluations (float: 1,180 to 2,524 and 0 for E = 0 to 4); four
 * insertion sorts of at most WL_P2A_MAX_BREAKPOINTS(E) values; H == 0: n^2
 * interval-pair intersections per direction, at most 2 directions.
 */
#ifndef WL_PLAN2ARC_H
#define WL_PLAN2ARC_H

#include "wl_core.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Work done by one solve (for tests and budgets): counted only when the library is built with
 * -DWL_P2A_STATS (no counting in the hot loops otherwise; the fields then stay 0). */
typedef struct {
    long n_eval; /* point evaluations (wl_map_p2a_eval) */
    long n_stat; /* stationary-function evaluations (wl_map_p2a_stat) */
} wl_p2a_stats_t;

/*
 * Plan the 2-arc to the goal pose goal = (x, y, heading) of the origin (start frame) for a
 * reference point (x_ref, 0) and the admissible set S (at most WL_P2A_MAX_INTERVALS
 * intervals, WL_P2A_ENDPOINT_CAP endpoints).  arcs = {theta1, L1, theta2, L2} (L at R),
 * *cost = |L1| + |L2| + ||L1| - |L2||.  stats may be NULL; when given it is reset and, in a
 * -DWL_P2A_STATS build, counts the work.  Returns WL_OK (R ends within WL_P2A_REACH_TOL_ABS + WL_P2A_REACH_TOL_REL r
 * of its goal, r the goal's distance from R plus |x_ref|, and no arc is longer than WL_P2A_LENGTH_MAX: docs/planner.md),
 * WL_ENO_SOLUTION (no admissible pair reaches the goal so, in this precision) or
 * WL_EINVAL (NULL pointers, a non-finite or |value| > WL_INPUT_MAX argument, S too large);
 * arcs and cost are zero unless WL_OK.
 * Stack: at most 1112 + 32 x WL_P2A_ENDPOINT_CAP bytes with float, 1744 + 64 x WL_P2A_ENDPOINT_CAP
 * with WL_DOUBLE (its buffers hold WL_P2A_MAX_BREAKPOINTS(WL_P2A_ENDPOINT_CAP) breakpoints; every build
 * docs/targets.md lists; python3 -m wlgen.tools.stack).
 *
 * Example (a car whose S is everything outside |rho| < 2 m):
 *     static const wl_real_t lo[2] = { WL_C(0.0), WL_C(2.0) }, hi[2] = { WL_C(-2.0), WL_C(0.0) };
 *     static const unsigned char lo_fin[2] = { 0, 1 }, hi_fin[2] = { 1, 0 };
 *     static const wl_real_t ends[2] = { WL_C(-2.0), WL_C(2.0) };
 *     const wl_icr_set_t S = { 2, lo, hi, lo_fin, hi_fin, 2, ends };
 *     const wl_real_t goal[3] = { WL_C(4.0), WL_C(1.0), WL_C(0.0) };
 *     wl_real_t arcs[4], cost;
 *     if (wl_plan2arc(&S, WL_C(0.0), goal, arcs, &cost, NULL) == WL_OK) { ... }
 */
#ifndef WL_NO_TWO_ARC
WL_CHECK_RESULT wl_status_t wl_plan2arc(const wl_icr_set_t *S, wl_real_t x_ref, const wl_real_t goal[3],
    wl_real_t arcs[4], wl_real_t *cost, wl_p2a_stats_t *stats);
#endif

#if defined(WL_P2A_STATS) && !defined(WL_NO_TWO_ARC)
/*
 * Test access, in -DWL_P2A_STATS builds only: the stationary point the planner uses for c, the
 * non-trivial root of G(w) = sin w sin(w + c) - w sin c in [-pi/2, pi/2] (see _stationary in
 * wlgen/backends/plan2arc.py).  Returns 1 with *root, or 0 (and *root untouched) when there is none.
 * Work: one sincos, a degree-WL_P2A_STAT_DEG polynomial, WL_P2A_STAT_NEWTON Newton steps.
 *
 *     wl_real_t w;
 *     if (wl_p2a_stationary_point(WL_C(1.0), &w)) { ... w is 0.866... ... }
 */
int wl_p2a_stationary_point(wl_real_t c, wl_real_t *root);

/*
 * Test access, in -DWL_P2A_STATS builds only: the planner's acceptance rule for a candidate whose arcs
 * (|L1| + |L2| = total) end res from the goal of R, at distance r from R (abi.p2a_reach_ok): 1 accepted, 0 not.
 */
int wl_p2a_reach_accepts(wl_real_t res, wl_real_t r, wl_real_t total);
#endif

#ifdef __cplusplus
}
#endif

#endif /* WL_PLAN2ARC_H */
