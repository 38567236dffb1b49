/*
 * Unit tests of static functions of the 2-arc planner (csrc/wl_plan2arc.c, included here whole), called with
 * crafted arguments for the cases the public wl_plan2arc reaches only by rounding coincidences (the known
 * gaps of tests/coverage/untested.tsv, issue 22 point 11):
 *   - wl_p2a_in_s: on the whole line a NaN ICR is not admissible (a straight arc, and any other number, is);
 *     on a set that is not the whole line an infinite ICR is admissible (it is the straight line) while a
 *     finite one in a gap is not;
 *   - wl_p2a_better: a candidate neither cheaper nor within TIE_REL of the cheapest is not better, however
 *     short its total |L1| + |L2| (a shorter one within the tie is);
 *   - the ITP root search (wl_p2a_root_next, _update): on a sign change with no root value, from a bracket
 *     whose crossing is near beta = 0 (the numbers there are closer than the final width), the search ends
 *     after exactly WL_P2A_N_BISECT steps because the bracket has narrowed to WL_P2A_ROOT_TOL of its first
 *     width, with the crossing inside it;
 *   - wl_p2a_solve_branch on a crafted half branch whose |L1| - |L2| rises steeply from beta = 0 and is flat
 *     beyond (|L1| with a pole of x / sin x just left of the piece): the ITP search uses every one of its
 *     WL_P2A_ROOT_STEPS steps (its worst case: the first two steps shrink the bracket by half only, the rest
 *     are forced bisections), i.e. exactly WL_P2A_ROOT_STEPS evaluations of the point map for the search, and
 *     the bracket it leaves is within WL_P2A_ROOT_TOL of the first width and holds the crossing;
 *   - wl_p2a_solve_branch with an endpoint e of S for which A = r - 2 e sh cos psi is exactly 0 and
 *     B = 2 e sh sin psi is not: the endpoint's two line angles (beta_e = atan2(B, 0) = pi/2 mod pi, and
 *     hr + beta_e) are breakpoints (two more evaluations than without the endpoint), while an endpoint with
 *     A = B = 0 adds none;
 *   - wl_p2a_stationary where the fitted polynomial's estimate falls outside the bracket (clamped to the end
 *     it passed) and, in double, where a Newton step would leave the bracket (the step is not taken): the
 *     root returned is inside the bracket and, where the bracket is the true one, a zero of G to within the
 *     fit's error.
 *   - wl_p2a_gap and wl_p2a_arc_out / wl_p2a_piece_out (a piece whose ICR stays in one gap of S is not tested at its
 *     midpoint) on crafted values: every way out (a pole between the ends, |t| too small, an end in or near S, the
 *     ends in two gaps, NaN);
 *   - wl_p2a_solve_branch on a half whose last breakpoint is 0 and equal to its upper end 0: evaluated on its own
 *     (the sign of a zero the end's stored evaluation may not share).
 * Built with wl_math.c (the planner's functions come from the included file) and -DWL_P2A_STATS (the work
 * counters):
 *     cc -std=c99 -DWL_P2A_STATS -I csrc tests/c/test_p2a_units.c csrc/wl_math.c -lm   (-DWL_DOUBLE for double)
 * Prints "ok" (exit 0), or each failed check and exits 1.
 */
#include "../../csrc/wl_plan2arc.c"

#include <math.h>
#include <stdio.h>

#ifndef WL_P2A_STATS
#error "tests/c/test_p2a_units.c counts the planner's work: build it with -DWL_P2A_STATS"
#endif

static int failures;

#define CHECK(cond)                                                         \
    do {                                                                    \
        if (!(cond)) {                                                      \
            printf("%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond); \
            failures++;                                                     \
        }                                                                   \
    } while (0)

static const double PI_D = 3.141592653589793;

/* S = the whole line, and S = (-inf, -2] u [2, inf) (the car of wl_plan2arc.h's example). */
static const wl_real_t all_lo[1] = { WL_C(0.0) }, all_hi[1] = { WL_C(0.0) };
static const unsigned char all_fin[1] = { 0 };
static const wl_icr_set_t S_ALL = { 1, all_lo, all_hi, all_fin, all_fin, 0, NULL };
static const wl_real_t car_lo[2] = { WL_C(0.0), WL_C(2.0) }, car_hi[2] = { WL_C(-2.0), WL_C(0.0) };
static const unsigned char car_lo_fin[2] = { 0, 1 }, car_hi_fin[2] = { 1, 0 };
static const wl_real_t car_ends[2] = { WL_C(-2.0), WL_C(2.0) };
static const wl_icr_set_t S_CAR = { 2, car_lo, car_hi, car_lo_fin, car_hi_fin, 2, car_ends };

static void test_in_s_nan_on_the_whole_line(void)
{
    wl_p2a_set_t W;
    wl_p2a_widen(&S_ALL, &W);
    CHECK(W.all == 1);
    CHECK(wl_p2a_in_s(&W, (wl_real_t)NAN, 0) == 0); /* a NaN ICR: never admissible */
    CHECK(wl_p2a_in_s(&W, (wl_real_t)NAN, 1) == 1); /* a straight arc: always (its rho is not read) */
    CHECK(wl_p2a_in_s(&W, WL_C(-3.5), 0) == 1);
    CHECK(wl_p2a_in_s(&W, (wl_real_t)INFINITY, 0) == 1);
}

static void test_in_s_infinite_on_a_set_with_a_gap(void)
{
    wl_p2a_set_t W;
    wl_p2a_widen(&S_CAR, &W);
    CHECK(W.all == 0 && W.n == 2);
    /* rho = +-inf is the straight line: admissible on every S, before any interval is looked at */
    CHECK(wl_p2a_in_s(&W, (wl_real_t)INFINITY, 0) == 1);
    CHECK(wl_p2a_in_s(&W, -(wl_real_t)INFINITY, 0) == 1);
    CHECK(wl_p2a_in_s(&W, WL_C(0.0), 0) == 0); /* inside the gap (-2, 2) */
    CHECK(wl_p2a_in_s(&W, WL_C(1.0), 0) == 0);
    CHECK(wl_p2a_in_s(&W, WL_C(2.0), 0) == 1);
    CHECK(wl_p2a_in_s(&W, WL_C(-7.0), 0) == 1);
    CHECK(wl_p2a_in_s(&W, (wl_real_t)NAN, 0) == 0);
}

static void test_better_outside_the_tie(void)
{
    wl_p2a_best_t best;
    best.S = &S_ALL;
    best.W = NULL;
    best.stats = NULL;
    best.found = 1;
    best.cost = WL_C(10.0);
    best.total = WL_C(10.0);
    best.min_cost = WL_C(10.0);
    /* within the tie and shorter: better */
    CHECK(wl_p2a_better(&best, WL_C(10.0) * (WL_C(1.0) + WL_C(0.5) * WL_P2A_TIE_REL), WL_C(1.0)) == 1);
    /* neither cheaper nor within the tie: not better, however short (a candidate is never taken for its
     * total alone when it costs more than the tie allows) */
    CHECK(wl_p2a_better(&best, WL_C(10.0) * (WL_C(1.0) + WL_C(3.0) * WL_P2A_TIE_REL), WL_C(1.0)) == 0);
    CHECK(wl_p2a_better(&best, WL_C(20.0), WL_C(0.0)) == 0);
    /* cheaper beyond the tie: better whatever its total */
    CHECK(wl_p2a_better(&best, WL_C(5.0), WL_C(100.0)) == 1);
}

/* A sign change at X0 with no zero: -1 below, +1 from X0 on. */
#define X0 WL_C(1e-7)
static wl_real_t step_f(wl_real_t x)
{
    return x < X0 ? WL_C(-1.0) : WL_C(1.0);
}

static void test_root_ends_at_the_final_width(void)
{
    wl_p2a_root_t rs;
    wl_real_t m = WL_C(0.0), x = WL_C(-9.0);
    int j, stopped = -1, zero = 0;
    wl_p2a_root_init(&rs, WL_C(0.0), WL_C(1.0), step_f(WL_C(0.0)), step_f(WL_C(1.0)));
    CHECK(rs.tol == WL_P2A_ROOT_TOL);
    for (j = 0; j < WL_P2A_ROOT_STEPS; j++) { /* as in wl_p2a_solve_branch */
        if (!wl_p2a_root_next(&rs, &m)) {
            stopped = j;
            break;
        }
        if (wl_p2a_root_update(&rs, m, step_f(m))) {
            zero = 1;
            break;
        }
    }
    /* equal values of opposite sign: the ITP points are the midpoints, so the bracket halves each step and
     * after WL_P2A_N_BISECT steps it is exactly WL_P2A_ROOT_TOL wide; the next call ends the search */
    CHECK(zero == 0);
    CHECK(stopped == WL_P2A_N_BISECT);
    CHECK(rs.hi - rs.lo == WL_P2A_ROOT_TOL);
    CHECK(rs.lo < X0 && X0 <= rs.hi);
    CHECK(nextafter((double)rs.lo, 1.0) < (double)rs.hi); /* not ended by adjacent numbers */
    CHECK(wl_p2a_root_next(&rs, &x) == 0 && x == WL_C(-9.0)); /* over: no trial point written */
}

/* A reach bound no arc length exceeds (wl_p2a_reach_too_long never holds): the goals of these tests are not reached
 * anyway (their candidates are cut by the best), only the search's work is looked at. */
#define NO_LENGTH_LIMIT WL_C(1e30)

/* The crafted half branch: t = beta + psi (psi = pi + P_POLE, no clamp), u = h - t clamped to pi/2,
 * L1 = sigma sin(beta) t / sin t (sigma = 0.55), L2 = sin(pi/2 - beta) (pi/2) / 1 = (pi/2) cos beta:
 * |L1| - |L2| is -pi/2 at beta = 0 and rises through 0 at about P_POLE / 0.1 = 5e-5 (the pole of t / sin t
 * at t = pi lies at beta = -P_POLE), then stays small and positive up to beta = 0.5. */
#define P_POLE 5e-6
static void branch_itp(wl_p2a_branch_t *br, const wl_p2a_set_t *W, wl_p2a_stats_t *stats)
{
    br->S = &S_ALL;
    br->W = W;
    br->stats = stats;
    br->k[WL_P2A_K_R] = WL_C(1.0);
    br->k[WL_P2A_K_SIGMA] = WL_C(0.55);
    br->k[WL_P2A_K_SHR] = WL_C(1.0);
    br->k[WL_P2A_K_HR] = WL_P2A_HALF_PI;
    br->k[WL_P2A_K_PSI] = (wl_real_t)(PI_D + P_POLE);
    br->k[WL_P2A_K_TLO] = WL_C(-4.0);
    br->k[WL_P2A_K_THI] = WL_C(4.0);
    br->k[WL_P2A_K_H] = WL_C(10.0);
    br->sh = WL_C(1.0);
    br->theta = WL_C(0.0);
    br->blo = WL_C(0.0);
    br->bhi = WL_C(0.5);
    br->cpsi = WL_C(-1.0);
    br->spsi = WL_C(0.0);
    br->inf_inside = 0; /* t = 0 at beta = -psi, u = 0 at h - psi: both outside [0, 0.5] */
}

/* A best that no candidate beats (cost and total 0); min_cost: what candidates and pieces must tie (100: all). */
static void best_none(wl_p2a_best_t *best, const wl_p2a_set_t *W, wl_real_t min_cost)
{
    int i;
    best->S = &S_ALL;
    best->W = W;
    best->stats = NULL;
    best->found = 1;
    best->cost = WL_C(0.0);
    best->total = WL_C(0.0);
    best->min_cost = min_cost;
    for (i = 0; i < 4; i++) {
        best->arc[i] = WL_C(7.0);
    }
}

/* The evaluations of wl_p2a_solve_branch on br (none of its candidates cheaper than the best, nothing pruned). */
static long solve_evals(const wl_p2a_branch_t *br, wl_p2a_stats_t *stats, const wl_p2a_set_t *W)
{
    const wl_p2a_stationary_t sp = { 0, 0, WL_C(0.0), WL_C(0.0) };
    const wl_p2a_goal_t goal = { { WL_C(0.0), WL_C(0.0), WL_C(0.0), WL_C(0.0) }, NO_LENGTH_LIMIT };
    wl_p2a_best_t best;
    best_none(&best, W, WL_C(100.0));
    stats->n_eval = 0;
    stats->n_stat = 0;
    wl_p2a_solve_branch(br, &sp, &goal, &best);
    CHECK(best.found == 1 && best.cost == WL_C(0.0) && best.arc[0] == WL_C(7.0)); /* nothing was cheaper */
    CHECK(stats->n_stat == 0);
    return stats->n_eval;
}

/* The same search as wl_p2a_solve_branch's on the piece [0, 0.5], step by step: its evaluations; *ended: it
 * ended on its own (a trial point refused or f = 0) before the bound; the final bracket in *rs. */
static long search_evals(const wl_p2a_branch_t *br, wl_p2a_root_t *rs, int *ended)
{
    wl_real_t m = WL_C(0.0);
    long evals = 0;
    int j;
    *ended = 0;
    wl_p2a_root_init(rs, WL_C(0.0), WL_C(0.5), wl_p2a_absdiff(br, WL_C(0.0)), wl_p2a_absdiff(br, WL_C(0.5)));
    for (j = 0; j < WL_P2A_ROOT_STEPS; j++) {
        if (!wl_p2a_root_next(rs, &m)) {
            *ended = 1;
            break;
        }
        evals++;
        if (wl_p2a_root_update(rs, m, wl_p2a_absdiff(br, m))) {
            *ended = 1;
            break;
        }
        if (j == WL_P2A_ROOT_STEPS - 2) {
            CHECK(rs->hi - rs->lo > WL_P2A_ROOT_TOL * WL_C(0.5)); /* one step before the bound: still wider */
        }
    }
    return evals;
}

static void test_root_search_uses_every_step(void)
{
    wl_p2a_set_t W;
    wl_p2a_branch_t br, twin;
    wl_p2a_stats_t stats = { 0, 0 };
    wl_p2a_root_t rs;
    long n_solve, n_search, n_solve_twin, n_search_twin;
    int ended = 0, ended_twin = 0;
    wl_p2a_widen(&S_ALL, &W);
    branch_itp(&br, &W, &stats);
    CHECK(wl_p2a_absdiff(&br, WL_C(0.0)) < WL_C(-1.5) && wl_p2a_absdiff(&br, WL_C(0.5)) > WL_C(0.0));
    /* The search never ends on its own before the bound (no trial point refused, no f = 0): it takes
     * WL_P2A_ROOT_STEPS evaluations, and the bound leaves the width ITP guarantees, WL_P2A_ROOT_TOL of the
     * first, around the crossing: what the candidate at the bracket's middle relies on. */
    n_search = search_evals(&br, &rs, &ended);
    CHECK(ended == 0 && n_search == WL_P2A_ROOT_STEPS);
    CHECK(rs.hi - rs.lo <= WL_P2A_ROOT_TOL * WL_C(0.5) * (WL_C(1.0) + WL_C(1e-3)));
    CHECK(rs.flo < WL_C(0.0) && rs.fhi > WL_C(0.0) && rs.lo > WL_C(1e-6) && rs.hi < WL_C(1e-3));
    /* The twin: the pole of t / sin t 0.3 away (a smooth |L1| - |L2|, the same breakpoints and crossing
     * piece): its search ends on its own, early.  wl_p2a_solve_branch does the same work on both but for the
     * searches: the crafted branch's takes all WL_P2A_ROOT_STEPS evaluations there too (and no more). */
    twin = br;
    twin.k[WL_P2A_K_PSI] = (wl_real_t)(PI_D + 0.3);
    CHECK(wl_p2a_absdiff(&twin, WL_C(0.0)) < WL_C(0.0) && wl_p2a_absdiff(&twin, WL_C(0.5)) > WL_C(0.0));
    n_search_twin = search_evals(&twin, &rs, &ended_twin);
    CHECK(ended_twin == 1 && n_search_twin < WL_P2A_ROOT_STEPS / 2);
    n_solve = solve_evals(&br, &stats, &W);
    n_solve_twin = solve_evals(&twin, &stats, &W);
    CHECK(n_solve > n_search && n_solve - n_search == n_solve_twin - n_search_twin);
}

/* A half branch for the endpoint breakpoints: r = 1, 2 sh = 1, cos psi = 1, sin psi = spsi (the map's k
 * are not read for breakpoints), [blo, bhi] = [-0.5, 2.6], hr = 0.5: L1 = 0 at 0, L2 = 0 at 0.5; t = 0 and
 * u = 0 are not breakpoints (inf_inside, cos psi != 0) and there are no stationary points. */
static void branch_ends(wl_p2a_branch_t *br, const wl_icr_set_t *S, const wl_p2a_set_t *W, wl_p2a_stats_t *stats,
    wl_real_t spsi)
{
    branch_itp(br, W, stats);
    br->S = S;
    br->k[WL_P2A_K_R] = WL_C(1.0);
    br->sh = WL_C(0.5);
    br->cpsi = WL_C(1.0);
    br->spsi = spsi;
    br->k[WL_P2A_K_HR] = WL_C(0.5);
    br->blo = WL_C(-0.5);
    br->bhi = WL_C(2.6);
    br->inf_inside = 1;
}

static long breakpoints(const wl_icr_set_t *S, wl_real_t spsi)
{
    wl_p2a_set_t W;
    wl_p2a_branch_t br;
    wl_p2a_stats_t stats = { 0, 0 };
    const wl_p2a_stationary_t sp = { 0, 0, WL_C(0.0), WL_C(0.0) };
    const wl_p2a_goal_t goal = { { WL_C(0.0), WL_C(0.0), WL_C(0.0), WL_C(0.0) }, NO_LENGTH_LIMIT };
    wl_p2a_best_t best;
    wl_p2a_widen(&S_ALL, &W);
    branch_ends(&br, S, &W, &stats, spsi);
    best_none(&best, &W, WL_C(0.0)); /* min_cost 0: every candidate is cut, and every piece without a zero */
    wl_p2a_solve_branch(&br, &sp, &goal, &best);
    CHECK(best.found == 1 && best.arc[0] == WL_C(7.0));
    return stats.n_eval; /* one per breakpoint, and the search of the piece [0, 0.5] (the same in each call) */
}

static void test_endpoint_with_a_zero(void)
{
    static const wl_real_t one[1] = { WL_C(1.0) };
    const wl_icr_set_t S_E = { 1, all_lo, all_hi, all_fin, all_fin, 1, one };
    const wl_icr_set_t S_NONE = { 1, all_lo, all_hi, all_fin, all_fin, 0, NULL };
    /* without endpoints: lo = -0.5, hi = 2.6, L1 = 0 at 0 and L2 = 0 at hr = 0.5 */
    const long base = breakpoints(&S_NONE, WL_C(0.5));
    CHECK(base >= 4);
    /* e = 1: A = 1 - 1 x 1 x 1 = 0 exactly, B = 0.5: rho1 = e on the line sin(beta) A = cos(beta) B, i.e.
     * cos beta = 0: beta_e = atan2(B, 0) = pi/2 and rho2 = e at hr + pi/2 = 2.07, both inside [-0.5, 2.6]
     * and beyond the piece [0, 0.5]: two more evaluations, nothing else changes */
    CHECK(WL_C(1.0) - WL_C(1.0) * (WL_C(2.0) * WL_C(0.5)) * WL_C(1.0) == WL_C(0.0));
    CHECK(fabs((double)WL_ATAN2(WL_C(0.5), WL_C(0.0)) - 0.5 * PI_D) < 1e-6);
    CHECK(breakpoints(&S_E, WL_C(0.5)) == base + 2);
    CHECK(breakpoints(&S_E, WL_C(-0.5)) == base + 2); /* beta_e = -pi/2: pi/2 and hr + pi/2 again mod pi */
    /* sin psi = 0 too: A = B = 0, the endpoint defines no line (every beta or none): no breakpoint */
    CHECK(breakpoints(&S_E, WL_C(0.0)) == base);
}

/* wl_p2a_gap: the gap of W = widened (-inf, -2] u [2, inf) a value lies in, more than m from both intervals. */
static void test_gap(void)
{
    wl_p2a_set_t W;
    wl_p2a_widen(&S_CAR, &W);
    CHECK(wl_p2a_gap(&W, WL_C(0.0), WL_C(0.1)) == 1); /* above the first interval, below the second */
    CHECK(wl_p2a_gap(&W, WL_C(-1.95), WL_C(0.1)) == -1); /* within m of the first */
    CHECK(wl_p2a_gap(&W, WL_C(1.95), WL_C(0.1)) == -1); /* within m of the second */
    CHECK(wl_p2a_gap(&W, WL_C(5.0), WL_C(0.1)) == -1); /* inside the second */
    CHECK(wl_p2a_gap(&W, (wl_real_t)NAN, WL_C(0.1)) == -1);
}

/* wl_p2a_arc_out and wl_p2a_piece_out on the crafted branch (r = 1, sin hr = 1, psi = pi + P_POLE, h = 10):
 * an ICR of one sign of t at both ends, |t| >= WL_P2A_OUT_TMIN, its rho at both ends in one gap of S. */
static void test_arc_out(void)
{
    static const wl_real_t b_lo[1] = { WL_C(-1.0) }, b_hi[1] = { WL_C(1.0) };
    static const unsigned char b_fin[1] = { 1 };
    static const wl_real_t b_ends[2] = { WL_C(-1.0), WL_C(1.0) };
    const wl_icr_set_t S_B = { 1, b_lo, b_hi, b_fin, b_fin, 2, b_ends }; /* [-1, 1]: gaps below and above */
    wl_p2a_set_t W, WB;
    wl_p2a_branch_t br;
    wl_p2a_stats_t stats = { 0, 0 };
    wl_p2a_widen(&S_CAR, &W);
    wl_p2a_widen(&S_B, &WB);
    branch_itp(&br, &W, &stats);
    CHECK(wl_p2a_arc_out(&br, WL_C(0.5), WL_C(0.5), WL_C(0.0), WL_C(0.5)) == 1); /* rho 0 and 0.5: the gap */
    CHECK(wl_p2a_arc_out(&br, WL_C(0.5), WL_C(0.01), WL_C(0.0), WL_C(0.0)) == 0); /* |t| below OUT_TMIN */
    CHECK(wl_p2a_arc_out(&br, WL_C(0.5), WL_C(-0.5), WL_C(0.0), WL_C(0.0)) == 0); /* a pole between */
    CHECK(wl_p2a_arc_out(&br, WL_C(0.5), WL_C(0.5), WL_C(3.0), WL_C(0.0)) == 0); /* rho 3 in S */
    CHECK(wl_p2a_arc_out(&br, WL_C(0.5), WL_C(0.5), WL_C(0.0), WL_C(5.0)) == 0); /* rho 0, then 5 in S */
    br.W = &WB;
    CHECK(wl_p2a_arc_out(&br, WL_C(0.5), WL_C(0.5), WL_C(-3.0), WL_C(3.0)) == 0); /* rho -3, 3: two gaps */
    CHECK(wl_p2a_arc_out(&br, WL_C(0.5), WL_C(0.5), WL_C(3.0), WL_C(4.0)) == 1); /* both above [-1, 1] */
    br.W = &W;
    /* on [0, 0.5]: t = beta + psi about 3.1 to 3.6, u = h - t about 6.9 to 6.4 (no clamp is needed here) */
    {
        static const wl_real_t l0[2] = { WL_C(0.0), WL_C(0.0) }, l20[2] = { WL_C(20.0), WL_C(20.0) };
        static const wl_real_t l40[2] = { WL_C(40.0), WL_C(40.0) };
        CHECK(wl_p2a_piece_out(&br, WL_C(0.0), WL_C(0.5), l0, l40, 0) == 1);
        CHECK(wl_p2a_piece_out(&br, WL_C(0.0), WL_C(0.5), l20, l0, 0) == 1);
        CHECK(wl_p2a_piece_out(&br, WL_C(0.0), WL_C(0.5), l20, l40, 0) == 0);
    }
}

/* The last breakpoint is 0 and equal to hi = 0: evaluated on its own (the stored evaluation at hi is not used for
 * it, whose sign of zero may differ), and the half is solved as usual: nothing cheaper than the best. */
static void test_last_breakpoint_zero(void)
{
    wl_p2a_set_t W;
    wl_p2a_branch_t br;
    wl_p2a_stats_t stats = { 0, 0 };
    wl_p2a_widen(&S_ALL, &W);
    branch_ends(&br, &S_ALL, &W, &stats, WL_C(0.5));
    br.bhi = WL_C(0.0); /* [-0.5, 0]: hi, and L1 = 0 at beta = 0, the last breakpoint */
    /* the ends (2), then bp[1] = hi and bp[2] = 0 evaluated: at least 4 evaluations before the pieces */
    CHECK(solve_evals(&br, &stats, &W) >= 4);
}

/* G(w) = sin w sin(w + c) - w sin c in double, in the form the planner evaluates it, from sin c and cos c
 * (no rounding of w + c for a large c). */
static double g_sc(double w, double c)
{
    const double sc = sin(c), cc = cos(c);
    return sin(w) * (sin(w) * cc + cos(w) * sc) - w * sc;
}

#ifndef WL_DOUBLE
/* The root of G in [lo, hi] by bisection (G(lo), G(hi) of opposite signs). */
static double g_root(double lo, double hi, double c)
{
    int i;
    const int neg_lo = g_sc(lo, c) < 0.0;
    for (i = 0; i < 200; i++) {
        const double mid = 0.5 * (lo + hi);
        if ((g_sc(mid, c) < 0.0) == neg_lo) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    return 0.5 * (lo + hi);
}
#endif

/* The stationary point for c and its bracket [lo, hi] as wl_p2a_stationary sets it up. */
static int stationary(wl_real_t c, wl_real_t *root, wl_real_t *lo, wl_real_t *hi)
{
    const wl_real_t ws = wl_p2a_rem_pi(WL_P2A_HALF_PI - c);
    *lo = ws > WL_C(0.0) ? ws : -WL_P2A_HALF_PI;
    *hi = ws > WL_C(0.0) ? WL_P2A_HALF_PI : ws;
    *root = WL_C(9.0);
    return wl_p2a_stationary(NULL, c, root);
}

/* The polynomial's estimate ws P(|ws|), before the clamp. */
static wl_real_t estimate(wl_real_t c)
{
    static const wl_real_t poly[WL_P2A_STAT_DEG + 1] = WL_P2A_STAT_POLY;
    const wl_real_t ws = wl_p2a_rem_pi(WL_P2A_HALF_PI - c);
    wl_real_t p = poly[WL_P2A_STAT_DEG];
    int i;
    for (i = WL_P2A_STAT_DEG - 1; i >= 0; i--) {
        p = p * WL_FABS(ws) + poly[i];
    }
    return ws * p;
}

static void test_stationary_estimate_clamped(void)
{
    wl_real_t root, lo, hi;
#ifdef WL_DOUBLE
    /* c far beyond the planner's |psi| (< 4): the reduction of pi/2 - c to ws is off by about 1e-8, enough
     * for the estimate to pass the end the bracket test left (its fit is 1.75e-8 inside near the end):
     * clamped to that end, then Newton steps from there stay inside */
    const wl_real_t c_lo = 314159267.93366045, c_hi = -942477795.51002645;
    CHECK(stationary(c_lo, &root, &lo, &hi) == 1);
    CHECK(estimate(c_lo) < lo && lo == -WL_P2A_HALF_PI);
    CHECK(root >= lo && root <= hi);
    CHECK(fabs(g_sc(root, c_lo)) <= 1e-9);
    CHECK(stationary(c_hi, &root, &lo, &hi) == 1);
    CHECK(estimate(c_hi) > hi && hi == WL_P2A_HALF_PI);
    CHECK(root >= lo && root <= hi);
    CHECK(fabs(g_sc(root, c_hi)) <= 1e-9);
#else
    /* c = 3.7085042 (about pi + atan(2 / pi), where the root reaches pi/2): the estimate is past pi/2 by
     * float rounding and is clamped to the upper end, the true root's float (1 ulp at most away) */
    const wl_real_t c_hi = 3.7085041999816895f, c_lo = -9.9916896820068359f;
    CHECK(stationary(c_hi, &root, &lo, &hi) == 1);
    CHECK(estimate(c_hi) > hi && root == hi && hi == WL_P2A_HALF_PI);
    CHECK(fabs((double)root - g_root((double)lo, 0.5 * PI_D, (double)c_hi)) <= 2.5e-7);
    /* c = -9.99169 (beyond the planner's |psi|, the mirror case of the lower end -pi/2): clamped to -pi/2 */
    CHECK(stationary(c_lo, &root, &lo, &hi) == 1);
    CHECK(estimate(c_lo) < lo && root == lo && lo == -WL_P2A_HALF_PI);
    CHECK(fabs(g_sc((double)root, (double)c_lo)) <= 1e-5);
#endif
}

static void test_stationary_newton_kept_inside(void)
{
#ifdef WL_DOUBLE
    /* c = +-0.5669115049410095 (+-atan(2 / pi), and the same +-pi): G(+-pi/2) = cos c -+ (pi/2) sin c is 0
     * there, the root is the bracket's end +-pi/2 and the estimate 1.75e-8 inside it; the Newton step from
     * the estimate would leave the bracket past that end: it is not taken, the estimate is the root kept,
     * inside the bracket and within the fit's error of the end */
    static const wl_real_t cs[4] = { 0.5669115049410095, -0.5669115049410095, 3.7085041585308027, -3.7085041585308027 };
    int i;
    for (i = 0; i < 4; i++) {
        wl_real_t root, lo, hi;
        const wl_real_t est = estimate(cs[i]);
        CHECK(stationary(cs[i], &root, &lo, &hi) == 1);
        CHECK(est >= lo && est <= hi); /* no clamp: the Newton step is what would leave */
        CHECK(root == est && root >= lo && root <= hi);
        CHECK(fabs(fabs(root) - 0.5 * PI_D) <= 1e-7 && fabs(g_sc(root, cs[i])) <= 1e-7);
    }
#endif
}

int main(void)
{
    test_in_s_nan_on_the_whole_line();
    test_in_s_infinite_on_a_set_with_a_gap();
    test_better_outside_the_tie();
    test_root_ends_at_the_final_width();
    test_root_search_uses_every_step();
    test_endpoint_with_a_zero();
    test_gap();
    test_arc_out();
    test_last_breakpoint_zero();
    test_stationary_estimate_clamped();
    test_stationary_newton_kept_inside();
    if (failures != 0) {
        printf("%d failed\n", failures);
        return 1;
    }
    printf("ok\n");
    return 0;
}
