/* SPDX-License-Identifier: MIT */
/*
 * Part of wlgen's C library, which `wlgen generate` copies into its output's wl/ folder.
 * Firmware may ship this file, changed or not, in source or object form, under terms of
 * its choice and without this notice or any other attribution: the additional permission
 * for generated files in wlgen's LICENSE (wlgen itself is MIT licensed).
 */
/* wl_plan2arc.c: the optimal 2-arc planner.  Method and contract: wl_plan2arc.h, wlgen/backends/plan2arc.py */
#include "wl_plan2arc.h"

#include <stdbool.h>

#include "wl_maps.h"

#ifndef WL_NO_TWO_ARC /* the whole planner (wl_common.h): a build without it compiles this file to nothing */

#define WL_P2A_HALF_PI (WL_C(0.5) * WL_PI)
#define WL_P2A_TWO_PI (WL_C(2.0) * WL_PI)
#define WL_P2A_NOT_CHEAPER 0
#define WL_P2A_ACCEPTED 1
#define WL_P2A_REJECTED 2
#define WL_P2A_PRUNE_REL WL_C(1e-3) /* PRUNE_REL of wlgen/backends/plan2arc.py */
/* Work counting (wl_plan2arc_stats) only in a build with WL_P2A_STATS: none in the hot loops otherwise. */
#ifdef WL_P2A_STATS
#define WL_P2A_COUNT(stats, field) \
    do {                           \
        if ((stats) != NULL) {     \
            (stats)->field++;      \
        }                          \
    } while (0)
#else
#define WL_P2A_COUNT(stats, field) ((void)(stats))
#endif
/* Intervals an S with WL_P2A_ENDPOINT_CAP finite endpoints can have (single points count once). */
#if WL_P2A_ENDPOINT_CAP + 1 < WL_P2A_MAX_INTERVALS
#define WL_P2A_IV_CAP (WL_P2A_ENDPOINT_CAP + 1)
#else
#define WL_P2A_IV_CAP WL_P2A_MAX_INTERVALS
#endif

typedef struct {
    wl_real_t g[4]; /* xg, yg, r, phi (WL_P2A_G_*): the goal of R in R's start frame, its distance and direction,
                     * as wl_map_p2a_goal writes them */
    wl_real_t reach_bound; /* wl_p2a_reach_bound(r + |x_ref|), once per solve: r + |x_ref| is the scale of the
                            * goal's rounding, the r of the reach bound */
} wl_p2a_goal_t;

#define WL_P2A_G_R 2
#define WL_P2A_G_PHI 3

/* The stationary points of L1 and L2 of a half branch: t of each (has_*: it exists). */
typedef struct {
    int has_ts, has_tu;
    wl_real_t ts, tu;
} wl_p2a_stationary_t;

/* S as the membership test reads it: every interval widened by the endpoint slack, once per solve. */
typedef struct {
    int n;
    int all; /* S is the whole line (every steered wheel reaches every line of travel) */
    wl_real_t lo[WL_P2A_IV_CAP]; /* lo - slack(lo), or -inf */
    wl_real_t hi[WL_P2A_IV_CAP]; /* hi + slack(hi), or +inf */
} wl_p2a_set_t;

typedef struct {
    const wl_icr_set_t *S;
    const wl_p2a_set_t *W;
    wl_p2a_stats_t *stats; /* may be NULL */
    int found;
    wl_real_t cost; /* 2 max(|L1|, |L2|) of arc */
    wl_real_t total; /* |L1| + |L2| of arc: breaks ties */
    wl_real_t min_cost; /* cheapest accepted so far */
    wl_real_t arc[4]; /* theta1, L1, theta2, L2 */
} wl_p2a_best_t;

/* One half of one branch Theta = 2h (see _branch_setup in wlgen/backends/plan2arc.py). */
typedef struct {
    const wl_icr_set_t *S;
    const wl_p2a_set_t *W;
    wl_p2a_stats_t *stats; /* may be NULL */
    wl_real_t k[8]; /* r', sigma, sin hr, hr, psi, tlo, thi, h: the constants of wl_map_p2a_eval (WL_P2A_K_*) */
    wl_real_t sh, theta, blo, bhi, cpsi, spsi;
    int inf_inside; /* S holds a neighbourhood of rho = infinity (wl_p2a_inf_inside) */
} wl_p2a_branch_t;

/* The branch constants by name: indices into wl_p2a_branch_t.k (kinematics.BRANCH_FIELDS). */
#define WL_P2A_K_R 0
#define WL_P2A_K_SIGMA 1
#define WL_P2A_K_SHR 2
#define WL_P2A_K_HR 3
#define WL_P2A_K_PSI 4
#define WL_P2A_K_TLO 5
#define WL_P2A_K_THI 6
#define WL_P2A_K_H 7

/* WL_P2A_TWO_PI - 2 pi, the rounding of 2 pi in this precision (the low part of a split 2 pi). */
#ifdef WL_DOUBLE
#define WL_P2A_TWO_PI_ERR WL_C(-2.4492935982947064e-16)
#else
#define WL_P2A_TWO_PI_ERR WL_C(1.748455600074497e-07)
#endif

/* a - 2 pi k in (-pi, pi], k an integer: fmod by M = WL_P2A_TWO_PI is exact (a = k M + w), and
 * a - 2 pi k = w + k (M - 2 pi) takes the rounding of M out (|k| <= WL_INPUT_MAX / 2 pi < 2^18, so k is
 * exact); fmod alone would be k (M - 2 pi) off: 0.028 rad in float at a = 1e6.  An exact multiple of M
 * (w = 0: 2 pi, -4 pi as this precision writes them) is k whole turns while k (M - 2 pi) is within
 * WL_P2A_HEADING_SNAP, the heading planned as 0 anyway (so the goal of R stays the goal of the origin). */
static wl_real_t wl_p2a_wrap(wl_real_t a)
{
    wl_real_t w = WL_FMOD(a, WL_P2A_TWO_PI);
    const wl_real_t k = WL_FLOOR((a - w) / WL_P2A_TWO_PI + WL_C(0.5));
    const wl_real_t d = k * WL_P2A_TWO_PI_ERR;
    if (w != WL_C(0.0) || WL_FABS(d) > WL_P2A_HEADING_SNAP) {
        w += d;
    }
    if (w > WL_PI) { /* one turn more: M (its rounding once, not k times; -pi and pi stay one heading) */
        w -= WL_P2A_TWO_PI;
    } else if (w <= -WL_PI) {
        w += WL_P2A_TWO_PI;
    } else {
        /* already in (-pi, pi] */
    }
    return w;
}

/* x - n pi with n the nearest integer to x / pi. */
static wl_real_t wl_p2a_rem_pi(wl_real_t x)
{
    return x - WL_PI * WL_FLOOR(x / WL_PI + WL_C(0.5));
}

static wl_real_t wl_p2a_slack(wl_real_t e)
{
    return WL_P2A_RHO_TOL_ABS + WL_P2A_RHO_TOL_REL * WL_FABS(e);
}

static void wl_p2a_widen(const wl_icr_set_t *S, wl_p2a_set_t *W)
{
    int i;
    W->n = S->n;
    W->all = S->n == 1 && !S->lo_fin[0] && !S->hi_fin[0];
    for (i = 0; i < S->n; i++) {
        W->lo[i] = S->lo_fin[i] ? S->lo[i] - wl_p2a_slack(S->lo[i]) : -(wl_real_t)INFINITY;
        W->hi[i] = S->hi_fin[i] ? S->hi[i] + wl_p2a_slack(S->hi[i]) : (wl_real_t)INFINITY;
    }
}

/* rho in S (with the endpoint slack); straight (rho = +-inf) is always admissible, NaN never. */
WL_INLINE int wl_p2a_in_s(const wl_p2a_set_t *W, wl_real_t rho, int straight)
{
    int i;
    if (W->all != 0) {
        return straight || rho == rho; /* anything but NaN */
    }
    if (straight || WL_ISINF(rho)) {
        return 1;
    }
    for (i = 0; i < W->n; i++) {
        if (rho >= W->lo[i] && rho <= W->hi[i]) {
            return 1;
        }
    }
    return 0;
}

/* Costs within TIE_REL of the cheapest found so far tie; a tie goes to the smaller |L1| + |L2|
 * (the optimum is often not unique; see "Ties" in wlgen/backends/plan2arc.py). */
static int wl_p2a_within_tie(const wl_p2a_best_t *best, wl_real_t cost)
{
    return !best->found || cost <= best->min_cost * (WL_C(1.0) + WL_P2A_TIE_REL);
}

static int wl_p2a_better(const wl_p2a_best_t *best, wl_real_t cost, wl_real_t total)
{
    if (!best->found) {
        return WL_ISFINITE(cost);
    }
    if (cost < best->cost * (WL_C(1.0) - WL_P2A_TIE_REL)) {
        return 1;
    }
    return wl_p2a_within_tie(best, cost) && total < best->total * (WL_C(1.0) - WL_P2A_TIE_REL);
}

/* The reach bound WL_P2A_REACH_TOL_ABS + WL_P2A_REACH_TOL_REL r (abi.p2a_reach_bound) of a goal at distance r. */
static wl_real_t wl_p2a_reach_bound(wl_real_t r)
{
    return WL_P2A_REACH_TOL_ABS + WL_P2A_REACH_TOL_REL * r;
}

/* The acceptance rule (abi.p2a_reach_ok): res, the computed distance of R's end from its goal, plus its
 * rounding, WL_P2A_REACH_ERR_REL per m of total = |L1| + |L2|, within the reach bound (wl_p2a_reach_bound);
 * NaN fails.  res >= 0, so the rule fails whatever res when the rounding charge alone exceeds the bound
 * (wl_p2a_reach_too_long: no composition needed). */
static int wl_p2a_reach_ok(wl_real_t res, wl_real_t bound, wl_real_t total)
{
    return res + WL_P2A_REACH_ERR_REL * total <= bound;
}

static int wl_p2a_reach_too_long(wl_real_t bound, wl_real_t total)
{
    return !(WL_P2A_REACH_ERR_REL * total <= bound);
}

#ifdef WL_P2A_STATS
int wl_p2a_reach_accepts(wl_real_t res, wl_real_t r, wl_real_t total)
{
    const wl_real_t bound = wl_p2a_reach_bound(r);
    return !wl_p2a_reach_too_long(bound, total) && wl_p2a_reach_ok(res, bound, total);
}
#endif

/* Record the candidate if it is cheaper (or tied and shorter), both ICRs are admissible and the arcs reach the goal.
 * rho1, rho2: the ICRs (from R on the reference line); straight: WL_P2A_STRAIGHT1 | WL_P2A_STRAIGHT2, the arcs
 * that are straight (rho = infinity).  Scalars, not an array of ICRs: they stay in registers. */
#define WL_P2A_STRAIGHT1 1
#define WL_P2A_STRAIGHT2 2
static int wl_p2a_accept(wl_p2a_best_t *best, const wl_real_t arc[4], wl_real_t rho1, wl_real_t rho2, int straight,
    const wl_p2a_goal_t *goal)
{
    const wl_real_t cost = WL_C(2.0) * WL_FMAX(WL_FABS(arc[1]), WL_FABS(arc[3]));
    const wl_real_t total = WL_FABS(arc[1]) + WL_FABS(arc[3]);
    wl_real_t res = WL_C(0.0);
    int i;
    if (!wl_p2a_better(best, cost, total)) {
        return WL_P2A_NOT_CHEAPER;
    }
    if (!(wl_p2a_in_s(best->W, rho1, straight & WL_P2A_STRAIGHT1)
            && wl_p2a_in_s(best->W, rho2, straight & WL_P2A_STRAIGHT2))) {
        return WL_P2A_REJECTED;
    }
    for (i = 0; i < 4; i++) {
        if (!WL_ISFINITE(arc[i])) {
            return WL_P2A_REJECTED;
        }
    }
    if (!(cost <= WL_C(2.0) * WL_P2A_LENGTH_MAX)) {
        return WL_P2A_REJECTED; /* an arc longer than WL_P2A_LENGTH_MAX */
    }
    if (wl_p2a_reach_too_long(goal->reach_bound, total) != 0) {
        return WL_P2A_REJECTED; /* the reach rule fails whatever the arcs' end (see wl_p2a_reach_ok) */
    }
    wl_map_p2a_reach(arc, goal->g, &res); /* reads xg, yg */
    if (!wl_p2a_reach_ok(res, goal->reach_bound, total)) {
        return WL_P2A_REJECTED;
    }
    best->min_cost = best->found && best->min_cost < cost ? best->min_cost : cost;
    best->found = 1;
    best->cost = cost;
    best->total = total;
    for (i = 0; i < 4; i++) {
        best->arc[i] = arc[i];
    }
    return WL_P2A_ACCEPTED;
}

/* e = (t, u, a, b, L1, L2) at beta. */
static void wl_p2a_eval(const wl_p2a_branch_t *br, wl_real_t beta, wl_real_t e[6])
{
    WL_P2A_COUNT(br->stats, n_eval);
    wl_map_p2a_eval(&beta, br->k, e);
}

/* |L1| - |L2| at beta. */
static wl_real_t wl_p2a_absdiff(const wl_p2a_branch_t *br, wl_real_t beta)
{
    wl_real_t e[6];
    wl_p2a_eval(br, beta, e);
    return WL_FABS(e[4]) - WL_FABS(e[5]);
}

/* rho = L / theta of an arc of length L (at R) and half angle half, 0 when straight (see _radius). */
WL_INLINE wl_real_t wl_p2a_radius(wl_real_t length, wl_real_t half)
{
    return half != WL_C(0.0) ? length / (WL_C(2.0) * half) : WL_C(0.0);
}

/* Both ICRs at beta in S; *diff: |L1| - |L2| there (the root search's first trial is often beta). */
static int wl_p2a_feasible_at(const wl_p2a_branch_t *br, wl_real_t beta, wl_real_t *diff)
{
    wl_real_t e[6];
    wl_p2a_eval(br, beta, e);
    *diff = WL_FABS(e[4]) - WL_FABS(e[5]);
    return wl_p2a_in_s(br->W, wl_p2a_radius(e[4], e[0]), e[0] == WL_C(0.0))
        && wl_p2a_in_s(br->W, wl_p2a_radius(e[5], e[1]), e[1] == WL_C(0.0));
}

/* The candidate of the evaluation e = (t, u, a, b, L1, L2) (see _consider). */
static int wl_p2a_consider_e(const wl_p2a_branch_t *br, const wl_real_t e[6], const wl_p2a_goal_t *goal,
    wl_p2a_best_t *best)
{
    wl_real_t arc[4];
    if (!wl_p2a_within_tie(best, WL_C(2.0) * WL_FMAX(WL_FABS(e[4]), WL_FABS(e[5])))) {
        return WL_P2A_NOT_CHEAPER;
    }
    arc[0] = WL_C(2.0) * e[0];
    arc[1] = e[4];
    arc[2] = br->theta - arc[0];
    if (arc[2] > WL_PI) {
        arc[2] = WL_PI;
    } else if (arc[2] < -WL_PI) {
        arc[2] = -WL_PI;
    } else {
        /* inside [-pi, pi] */
    }
    arc[3] = e[5];
    return wl_p2a_accept(best, arc, wl_p2a_radius(e[4], e[0]), wl_p2a_radius(e[5], e[1]),
        (e[0] == WL_C(0.0) ? WL_P2A_STRAIGHT1 : 0) | (e[1] == WL_C(0.0) ? WL_P2A_STRAIGHT2 : 0), goal);
}

/* The candidate at beta (see _consider). */
static int wl_p2a_consider(const wl_p2a_branch_t *br, wl_real_t beta, const wl_p2a_goal_t *goal, wl_p2a_best_t *best)
{
    wl_real_t e[6];
    wl_p2a_eval(br, beta, e);
    return wl_p2a_consider_e(br, e, goal, best);
}

/* A sign change of f bracketed by [lo, hi] (f(lo) = flo, f(hi) = fhi of opposite signs), narrowed by the
 * ITP method (Oliveira and Takahashi, ACM TOMS 47(1), 2020): the regula falsi point, moved towards the
 * midpoint by kappa w^2 (kappa = WL_P2A_ITP_K1 / first width), projected into the ball about the midpoint
 * that keeps the worst case.  WL_P2A_ROOT_STEPS = WL_P2A_N_BISECT + WL_P2A_ROOT_N0 steps always leave a
 * bracket no wider than WL_P2A_N_BISECT bisection steps would, and on a smooth f the steps converge
 * superlinearly.  It stops at that width, at two adjacent numbers (no trial point strictly inside) or at
 * f = 0.  See _root in wlgen/backends/plan2arc.py (the same steps). */
typedef struct {
    wl_real_t lo, hi, flo, fhi;
    wl_real_t tol; /* final width: WL_P2A_ROOT_TOL times the first */
    wl_real_t rad0; /* eps 2^(n_max - j): the projection ball is rad0 - w / 2 about the midpoint */
    wl_real_t kappa; /* WL_P2A_ITP_K1 / first width */
} wl_p2a_root_t;

#define WL_P2A_ROOT_STEPS (WL_P2A_N_BISECT + WL_P2A_ROOT_N0)

static void wl_p2a_root_init(wl_p2a_root_t *s, wl_real_t lo, wl_real_t hi, wl_real_t flo, wl_real_t fhi)
{
    const wl_real_t w0 = hi - lo;
    s->lo = lo;
    s->hi = hi;
    s->flo = flo;
    s->fhi = fhi;
    s->tol = WL_P2A_ROOT_TOL * w0;
    s->rad0 = w0 * (wl_real_t)(1UL << WL_P2A_ROOT_N0) * WL_C(0.5);
    s->kappa = WL_P2A_ITP_K1 / w0;
}

/* The next trial point, strictly inside (lo, hi); 0: the search is over (final width or adjacent ends). */
static int wl_p2a_root_next(wl_p2a_root_t *s, wl_real_t *x)
{
    const wl_real_t lo = s->lo, hi = s->hi, w = hi - lo;
    const wl_real_t mid = WL_C(0.5) * (lo + hi);
    wl_real_t xf = (s->fhi * lo - s->flo * hi) / (s->fhi - s->flo); /* regula falsi; NaN from infinite values */
    wl_real_t d, sigma, xt, rad, v;
    if (!(w > s->tol)) {
        return 0;
    }
    if (!(xf >= lo && xf <= hi)) {
        xf = mid;
    }
    d = s->kappa * w * w;
    sigma = mid >= xf ? WL_C(1.0) : WL_C(-1.0);
    xt = d <= WL_FABS(mid - xf) ? xf + sigma * d : mid;
    rad = s->rad0 - WL_C(0.5) * w;
    v = WL_FABS(xt - mid) <= rad ? xt : mid - sigma * rad;
    if (!(v > lo && v < hi)) {
        v = mid;
        if (!(v > lo && v < hi)) {
            return 0; /* lo, hi adjacent */
        }
    }
    *x = v;
    return 1;
}

/* Narrow the bracket by f(x) = fx; 1: fx == 0, the bracket is the single point x. */
static int wl_p2a_root_update(wl_p2a_root_t *s, wl_real_t x, wl_real_t fx)
{
    s->rad0 *= WL_C(0.5);
    if (fx == WL_C(0.0)) {
        s->lo = x;
        s->hi = x;
        return 1;
    }
    if ((fx > WL_C(0.0)) == (s->flo > WL_C(0.0))) {
        s->lo = x;
        s->flo = fx;
    } else {
        s->hi = x;
        s->fhi = fx;
    }
    return 0;
}

/* G(w) and G'(w) (the map p2a_stat). */
static void wl_p2a_g(wl_p2a_stats_t *stats, wl_real_t w, wl_real_t sc, wl_real_t cc, wl_real_t *g, wl_real_t *dg)
{
    WL_P2A_COUNT(stats, n_stat);
    wl_map_p2a_stat(&w, &sc, &cc, g, dg);
}

/* The non-trivial root of G(w) = sin w sin(w + c) - w sin c in [-pi/2, pi/2] (0: none): ws P(|ws|) with P the
 * fitted polynomial WL_P2A_STAT_POLY, then WL_P2A_STAT_NEWTON Newton steps kept inside the bracket (see
 * _stationary: no search, at most WL_P2A_STAT_NEWTON evaluations of G). */
static int wl_p2a_stationary(wl_p2a_stats_t *stats, wl_real_t c, wl_real_t *root)
{
    static const wl_real_t poly[WL_P2A_STAT_DEG + 1] = WL_P2A_STAT_POLY;
    wl_real_t sc, cc, lo, hi, glo, ghi, ws, z, p, w;
    int i;
    WL_SINCOS(c, &sc, &cc);
    ws = wl_p2a_rem_pi(WL_P2A_HALF_PI - c);
    if (ws > WL_C(0.0)) {
        lo = ws;
        hi = WL_P2A_HALF_PI;
    } else if (ws < WL_C(0.0)) {
        lo = -WL_P2A_HALF_PI;
        hi = ws;
    } else {
        return 0;
    }
    glo = cc - lo * sc; /* G at the ends, closed-form (see _stationary) */
    ghi = cc - hi * sc;
    if (glo == WL_C(0.0)) {
        *root = lo;
        return 1;
    }
    if (ghi == WL_C(0.0)) {
        *root = hi;
        return 1;
    }
    if ((glo > WL_C(0.0)) == (ghi > WL_C(0.0))) {
        return 0;
    }
    z = WL_FABS(ws);
    p = poly[WL_P2A_STAT_DEG];
    for (i = WL_P2A_STAT_DEG - 1; i >= 0; i--) {
        p = p * z + poly[i];
    }
    w = ws * p;
    w = w < lo ? lo : (w > hi ? hi : w);
    for (i = 0; i < WL_P2A_STAT_NEWTON; i++) { /* none in float: the loop compiles away */
        wl_real_t g, dg, x;
        wl_p2a_g(stats, w, sc, cc, &g, &dg);
        if (g == WL_C(0.0) || dg == WL_C(0.0)) {
            break;
        }
        x = w - g / dg;
        if (!(x >= lo && x <= hi)) {
            break;
        }
        w = x;
    }
    *root = w;
    return 1;
}

#ifdef WL_P2A_STATS
int wl_p2a_stationary_point(wl_real_t c, wl_real_t *root)
{
    return root != NULL && wl_p2a_stationary(NULL, c, root);
}
#endif

WL_INLINE int wl_p2a_add(wl_real_t *buf, int n, wl_real_t v, wl_real_t lo, wl_real_t hi)
{
    if (n < WL_P2A_MAX_BREAKPOINTS(WL_P2A_ENDPOINT_CAP) && lo <= v && v <= hi) {
        buf[n] = v;
        n++;
    }
    return n;
}

/* Append the member of base + k pi lying in [lo, hi] (at most one: hi - lo < pi). */
WL_INLINE int wl_p2a_add_mod_pi(wl_real_t *buf, int n, wl_real_t base, wl_real_t lo, wl_real_t hi)
{
    const wl_real_t k = WL_CEIL((lo - base) / WL_PI);
    return wl_p2a_add(buf, n, k == WL_C(0.0) ? base : base + k * WL_PI, lo, hi);
}

/* Half `half` (0: lower, 1: upper t) of branch k (0: Theta = H; 1: Theta = H -+ 2 pi); hm != 0,
 * shr = sin(hm / 2) (once per solve); goal: its r and phi. */
static void wl_p2a_setup(wl_p2a_branch_t *br, wl_real_t hm, wl_real_t shr, int k, int half, const wl_p2a_goal_t *goal)
{
    const wl_real_t hh = WL_C(0.5) * hm, r = goal->g[WL_P2A_G_R], phi = goal->g[WL_P2A_G_PHI];
    wl_real_t tlo, thi, tmid, nr;
    int n;
    br->k[WL_P2A_K_HR] = hh;
    br->k[WL_P2A_K_SHR] = shr;
    if (k == 0) {
        br->theta = hm;
        br->k[WL_P2A_K_SIGMA] = WL_C(1.0);
        if (hh >= WL_C(0.0)) {
            tlo = hh - WL_P2A_HALF_PI;
            thi = WL_P2A_HALF_PI;
        } else {
            tlo = -WL_P2A_HALF_PI;
            thi = hh + WL_P2A_HALF_PI;
        }
    } else {
        br->k[WL_P2A_K_SIGMA] = WL_C(-1.0);
        if (hm > WL_C(0.0)) {
            br->theta = hm - WL_P2A_TWO_PI;
            tlo = -WL_P2A_HALF_PI;
            thi = hh - WL_P2A_HALF_PI;
        } else {
            br->theta = hm + WL_P2A_TWO_PI;
            tlo = hh + WL_P2A_HALF_PI;
            thi = WL_P2A_HALF_PI;
        }
    }
    tmid = WL_C(0.5) * (tlo + thi);
    if (half == 0) {
        br->k[WL_P2A_K_TLO] = tlo;
        br->k[WL_P2A_K_THI] = tmid;
    } else {
        br->k[WL_P2A_K_TLO] = tmid;
        br->k[WL_P2A_K_THI] = thi;
    }
    br->k[WL_P2A_K_H] = WL_C(0.5) * br->theta;
    br->sh = br->k[WL_P2A_K_SIGMA] * br->k[WL_P2A_K_SHR];
    /* cheap-region centre (in t) phi - h + hr/2, moved by n pi next to this half's centre */
    nr = WL_FLOOR(
        (WL_C(0.5) * (br->k[WL_P2A_K_TLO] + br->k[WL_P2A_K_THI]) - (phi - br->k[WL_P2A_K_H] + WL_C(0.5) * hh)) / WL_PI
        + WL_C(0.5));
    n = (int)nr;
    br->k[WL_P2A_K_R] = (n % 2 == 0) ? r : -r;
    br->k[WL_P2A_K_PSI] = (phi + nr * WL_PI) - br->k[WL_P2A_K_H];
    WL_SINCOS(br->k[WL_P2A_K_PSI], &br->spsi, &br->cpsi);
    br->blo = br->k[WL_P2A_K_TLO] - br->k[WL_P2A_K_PSI];
    br->bhi = br->k[WL_P2A_K_THI] - br->k[WL_P2A_K_PSI];
}

/* An end of a feasible piece that rounding put just outside S: try points slightly inside. */
static const wl_real_t wl_p2a_nudge[WL_P2A_N_NUDGE] = WL_P2A_NUDGES;

static void wl_p2a_inward(const wl_p2a_branch_t *br, wl_real_t end, wl_real_t other, const wl_p2a_goal_t *goal,
    wl_p2a_best_t *best)
{
    int i;
    for (i = 0; i < WL_P2A_N_NUDGE; i++) {
        if (wl_p2a_consider(br, end + wl_p2a_nudge[i] * (other - end), goal, best) != WL_P2A_REJECTED) {
            return;
        }
    }
}

/* A lower bound on 2 max(|L1|, |L2|) inside a piece from |L1|, |L2| at its ends (see _piece_bound). */
static wl_real_t wl_p2a_piece_bound(wl_real_t l1a, wl_real_t l1b, wl_real_t l2a, wl_real_t l2b)
{
    const wl_real_t m1 = l1a < l1b ? l1a : l1b;
    const wl_real_t m2 = l2a < l2b ? l2a : l2b;
    const wl_real_t m = m1 > m2 ? m1 : m2;
    return WL_C(2.0) * (WL_C(1.0) - WL_P2A_PRUNE_REL) * m;
}

/* The sines' absolute error in one evaluation of a chord (wl_p2a_half_skip) or, times x / sin x < 2, of |L|
 * (wl_p2a_piece_too_long), per unit of |r / sin hr|: the kernel's error (float: WL_SINCOS_ERR) and the rounding of
 * hr - beta (|hr - beta| < 8), with room to spare; a bound compares two evaluations, so it takes twice this. */
#ifdef WL_DOUBLE
#define WL_P2A_SIN_SLOP WL_C(4e-15)
#else
#define WL_P2A_SIN_SLOP WL_C(1e-6)
#endif

/* The smaller |chord| at the ends ca, cb of a half, less slop, if the chord keeps one sign over it (0 otherwise). */
static wl_real_t wl_p2a_chord_min(wl_real_t ca, wl_real_t cb, wl_real_t slop)
{
    if ((ca > WL_C(0.0) && cb > WL_C(0.0)) || (ca < WL_C(0.0) && cb < WL_C(0.0))) {
        const wl_real_t a = WL_FABS(ca), b = WL_FABS(cb);
        return (a < b ? a : b) - slop;
    }
    return WL_C(0.0);
}

/* No candidate of a half branch could be chosen (see _half_skip), from the evaluations el, eh at its ends.
 * |L1| >= |a| = |r sin(beta) / sin hr| and |L2| >= |b| = |r sin(hr - beta) / sin hr| (an arc is no shorter than its
 * chord); a half is shorter than pi, so a chord without a sign change between the ends has no zero on it, and |sin|
 * is concave between its zeros: the chord is at least its smaller end value there, less the sines' error.  So
 * every candidate costs at least 2 max and its |L1| + |L2| is at least the sum of these bounds (shrunk by
 * PRUNE_REL): the half is skipped when the cost bound is above the cheapest so far by more than the tie tolerance,
 * or the reach rule fails on the length bound alone (wl_p2a_reach_too_long); NaN skips nothing. */
static int wl_p2a_half_skip(const wl_p2a_branch_t *br, const wl_real_t el[6], const wl_real_t eh[6],
    const wl_p2a_goal_t *goal, const wl_p2a_best_t *best)
{
    const wl_real_t slop = WL_C(2.0) * WL_P2A_SIN_SLOP * WL_FABS(br->k[WL_P2A_K_R] / br->k[WL_P2A_K_SHR]);
    const wl_real_t ma = wl_p2a_chord_min(el[2], eh[2], slop), mb = wl_p2a_chord_min(el[3], eh[3], slop);
    const wl_real_t cost_lb = WL_C(2.0) * (WL_C(1.0) - WL_P2A_PRUNE_REL) * (ma > mb ? ma : mb);
    if (best->found && cost_lb > best->min_cost * (WL_C(1.0) + WL_P2A_TIE_REL)) {
        return 1;
    }
    return wl_p2a_reach_too_long(goal->reach_bound, (WL_C(1.0) - WL_P2A_PRUNE_REL) * (ma + mb));
}

/* The reach rule fails on every point of a piece (see _piece_too_long): |L1| and |L2| are monotone on it, so
 * |L1| + |L2| is at least the sum of their smaller end values, less their sines' error, shrunk by PRUNE_REL. */
static int wl_p2a_piece_too_long(const wl_p2a_branch_t *br, const wl_real_t L1[], const wl_real_t L2[], int i,
    const wl_p2a_goal_t *goal)
{
    const wl_real_t slop =
        WL_C(4.0) * WL_P2A_SIN_SLOP * WL_FABS(br->k[WL_P2A_K_R] / br->k[WL_P2A_K_SHR]); /* two |L|: x / sin x < 2 */
    const wl_real_t a1 = WL_FABS(L1[i]), b1 = WL_FABS(L1[i + 1]), a2 = WL_FABS(L2[i]), b2 = WL_FABS(L2[i + 1]);
    const wl_real_t m1 = a1 < b1 ? a1 : b1;
    const wl_real_t m2 = a2 < b2 ? a2 : b2;
    return wl_p2a_reach_too_long(goal->reach_bound, (WL_C(1.0) - WL_P2A_PRUNE_REL) * (m1 + m2 - slop));
}

/* The gap of W (the number of its intervals below) that rho lies in, more than m from every interval; -1: rho is
 * within m of an interval, or NaN. */
static int wl_p2a_gap(const wl_p2a_set_t *W, wl_real_t rho, wl_real_t m)
{
    int i, below = 0;
    for (i = 0; i < W->n; i++) {
        if (rho > W->hi[i] + m) {
            below++;
        } else if (!(rho < W->lo[i] - m)) {
            return -1; /* near or inside interval i, or NaN */
        } else {
            /* interval i is above rho */
        }
    }
    return below;
}

/* |t| (or |u|) at both ends of a piece at least this for wl_p2a_arc_out: sin t stays away from 0. */
#define WL_P2A_OUT_TMIN WL_C(0.015625)

/* One ICR (half angle t, length L at the ends a, b of a piece) is outside S on the whole piece, its midpoint
 * included as wl_p2a_feasible_at computes it (see _arc_out).  With t of one sign at both ends and |t| >= OUT_TMIN,
 * rho = L / (2 t) = r sin(.) / (2 sin hr sin t) has no pole on the piece and is monotone there (its derivative is
 * r sin(const) / (2 sin hr sin^2 t)), so it stays between its end values; both ends in one gap of W by more than
 * the margin m put the whole piece there, and the computed rho anywhere on it is within the sines' and the
 * divisions' error of the exact one, far less than m (relative 1e-5 + 1e-7 r / (|sin hr| |t|) in float). */
static int wl_p2a_arc_out(const wl_p2a_branch_t *br, wl_real_t ta, wl_real_t tb, wl_real_t la, wl_real_t lb)
{
    const wl_real_t aa = WL_FABS(ta), ab = WL_FABS(tb);
    const wl_real_t tmin = aa < ab ? aa : ab;
    wl_real_t ra, rb, m;
    int g;
    if (!(tmin >= WL_P2A_OUT_TMIN) || ((ta > WL_C(0.0)) != (tb > WL_C(0.0)))) {
        return 0;
    }
    ra = la / (WL_C(2.0) * ta); /* wl_p2a_radius, t != 0 */
    rb = lb / (WL_C(2.0) * tb);
    m = WL_P2A_PRUNE_REL * (WL_FABS(ra) + WL_FABS(rb))
        + WL_C(64.0) * WL_P2A_SIN_SLOP * WL_FABS(br->k[WL_P2A_K_R] / br->k[WL_P2A_K_SHR]) / tmin;
    g = wl_p2a_gap(br->W, ra, m);
    return g >= 0 && g == wl_p2a_gap(br->W, rb, m);
}

/* t = beta + psi and u = h - t at beta: wl_map_p2a_eval's values but for its clamps into [tlo, thi] and
 * [-pi/2, pi/2], which only take out rounding (beta is in [blo, bhi]); wl_p2a_arc_out's margin covers that. */
static void wl_p2a_tu(const wl_p2a_branch_t *br, wl_real_t beta, wl_real_t *t, wl_real_t *u)
{
    *t = beta + br->k[WL_P2A_K_PSI];
    *u = br->k[WL_P2A_K_H] - *t;
}

/* No point of the piece [bl, bh] is feasible, known from its ends' L1 and L2 (L1[i], L1[i + 1], L2[i], L2[i + 1])
 * without evaluating its midpoint: rho1 or rho2 outside S all along it (wl_p2a_arc_out). */
static int wl_p2a_piece_out(const wl_p2a_branch_t *br, wl_real_t bl, wl_real_t bh, const wl_real_t L1[],
    const wl_real_t L2[], int i)
{
    wl_real_t ta, ua, tb, ub;
    wl_p2a_tu(br, bl, &ta, &ua);
    wl_p2a_tu(br, bh, &tb, &ub);
    return wl_p2a_arc_out(br, ta, tb, L1[i], L1[i + 1]) != 0 || wl_p2a_arc_out(br, ua, ub, L2[i], L2[i + 1]) != 0;
}

/* All candidates of one half branch; sp: t of the stationary points of L1, L2. */
static void wl_p2a_solve_branch(const wl_p2a_branch_t *br, const wl_p2a_stationary_t *sp, const wl_p2a_goal_t *goal,
    wl_p2a_best_t *best)
{
    const wl_real_t lo = br->blo, hi = br->bhi;
    wl_real_t bp[WL_P2A_MAX_BREAKPOINTS(WL_P2A_ENDPOINT_CAP)];
    unsigned char status[WL_P2A_MAX_BREAKPOINTS(WL_P2A_ENDPOINT_CAP)];
    wl_real_t L1[WL_P2A_MAX_BREAKPOINTS(WL_P2A_ENDPOINT_CAP)]; /* L1 and L2 at each breakpoint */
    wl_real_t L2[WL_P2A_MAX_BREAKPOINTS(WL_P2A_ENDPOINT_CAP)];
    int n = 0, i, j;
    const wl_real_t two_sh = WL_C(2.0) * br->sh, r = br->k[WL_P2A_K_R], cpsi = br->cpsi, spsi = br->spsi,
                    hr = br->k[WL_P2A_K_HR];
    const wl_real_t *ends = br->S->ends;
    const int n_end = br->S->n_end;
    wl_real_t ehi[6]; /* the evaluation at hi, the last breakpoint's */
    {
        wl_real_t elo[6]; /* at lo, the first breakpoint (bp[0]: the sort below is stable), considered first */
        wl_p2a_eval(br, lo, elo);
        wl_p2a_eval(br, hi, ehi);
        if (wl_p2a_half_skip(br, elo, ehi, goal, best) != 0) {
            return; /* no candidate of the half could be chosen */
        }
        L1[0] = elo[4];
        L2[0] = elo[5];
        status[0] = (unsigned char)wl_p2a_consider_e(br, elo, goal, best);
    }
    n = wl_p2a_add(bp, n, lo, lo, hi);
    n = wl_p2a_add(bp, n, hi, lo, hi);
    if (!br->inf_inside || br->cpsi == WL_C(0.0)) { /* see _solve_branch */
        n = wl_p2a_add(bp, n, -br->k[WL_P2A_K_PSI], lo, hi); /* t = 0 */
        n = wl_p2a_add(bp, n, br->k[WL_P2A_K_H] - br->k[WL_P2A_K_PSI], lo, hi); /* u = 0 */
    }
    n = wl_p2a_add_mod_pi(bp, n, WL_C(0.0), lo, hi); /* L1 = 0 */
    n = wl_p2a_add_mod_pi(bp, n, br->k[WL_P2A_K_HR], lo, hi); /* L2 = 0 (beta = h = hr mod pi) */
    if (sp->has_ts != 0) {
        n = wl_p2a_add(bp, n, sp->ts - br->k[WL_P2A_K_PSI], lo, hi); /* L1 stationary */
    }
    if (sp->has_tu != 0) {
        n = wl_p2a_add(bp, n, sp->tu - br->k[WL_P2A_K_PSI], lo, hi); /* L2 stationary */
    }
    for (i = 0; i < n_end; i++) {
        /* rho1 = e: A sin(beta) - B cos(beta) = 0, one line angle beta_e (mod pi); rho2 = e: hr + beta_e */
        const wl_real_t e = ends[i];
        wl_real_t A = r - e * two_sh * cpsi, B = e * two_sh * spsi;
        if (A == WL_C(0.0) && B == WL_C(0.0)) {
            continue;
        }
        if (A < WL_C(0.0)) {
            A = -A;
            B = -B;
        }
        {
            const wl_real_t be = WL_ATAN2(B, A);
            n = wl_p2a_add_mod_pi(bp, n, be, lo, hi);
            n = wl_p2a_add_mod_pi(bp, n, hr + be, lo, hi);
        }
    }
    for (i = 1; i < n; i++) { /* insertion sort */
        const wl_real_t key = bp[i];
        j = i - 1;
        while (j >= 0 && bp[j] > key) {
            bp[j + 1] = bp[j];
            j--;
        }
        bp[j + 1] = key;
    }
    for (i = 1; i < n; i++) {
        wl_real_t e[6];
        const wl_real_t *ev = e;
        /* bp[n - 1] is hi when it is not 0 (every breakpoint is in [lo, hi]; a nonzero value equal to hi is hi) */
        if (i == n - 1 && bp[i] != WL_C(0.0)) {
            ev = ehi;
        } else {
            wl_p2a_eval(br, bp[i], e);
        }
        L1[i] = ev[4];
        L2[i] = ev[5];
        status[i] = (unsigned char)wl_p2a_consider_e(br, ev, goal, best);
    }
    for (i = 0; i + 1 < n; i++) {
        const wl_real_t bl = bp[i], bh = bp[i + 1];
        const wl_real_t dl = WL_FABS(L1[i]) - WL_FABS(L2[i]), dh = WL_FABS(L1[i + 1]) - WL_FABS(L2[i + 1]);
        const bool crossing = (dl > WL_C(0.0) && dh < WL_C(0.0)) || (dl < WL_C(0.0) && dh > WL_C(0.0));
        const wl_real_t mid = WL_C(0.5) * (bl + bh);
        wl_real_t dmid = WL_C(0.0);
        int have_mid = 0;
        if (!(bh > bl)) {
            continue;
        }
        if (!crossing && (int)status[i] != WL_P2A_REJECTED && (int)status[i + 1] != WL_P2A_REJECTED) {
            continue; /* nothing inside the piece to look at: its ends were candidates already */
        }
        if (best->found
            && wl_p2a_piece_bound(WL_FABS(L1[i]), WL_FABS(L1[i + 1]), WL_FABS(L2[i]), WL_FABS(L2[i + 1]))
                > best->min_cost * (WL_C(1.0) + WL_P2A_TIE_REL)) {
            continue; /* no point of the piece could be chosen: skip its midpoint, nudges and crossing */
        }
        if (wl_p2a_piece_too_long(br, L1, L2, i, goal) != 0) {
            continue; /* no point of the piece is short enough to be accepted */
        }
        if (br->W->all == 0) {
            /* an accepted end has both ICRs in S: wl_p2a_piece_out cannot hold, so it is not computed */
            if ((int)status[i] != WL_P2A_ACCEPTED && (int)status[i + 1] != WL_P2A_ACCEPTED
                && wl_p2a_piece_out(br, bl, bh, L1, L2, i) != 0) {
                continue; /* an ICR outside S all along the piece: the midpoint's is too */
            }
            if (!wl_p2a_feasible_at(br, mid, &dmid)) {
                continue;
            }
            have_mid = 1;
        } /* else: every ICR is admissible, the midpoint is (every value is finite, so no ICR is NaN) */
        if ((int)status[i] == WL_P2A_REJECTED) {
            wl_p2a_inward(br, bl, bh, goal, best);
        }
        if ((int)status[i + 1] == WL_P2A_REJECTED) {
            wl_p2a_inward(br, bh, bl, goal, best);
        }
        if (crossing) {
            wl_p2a_root_t rs;
            wl_p2a_root_init(&rs, bl, bh, dl, dh);
            for (j = 0; j < WL_P2A_ROOT_STEPS; j++) {
                wl_real_t m;
                if (!wl_p2a_root_next(&rs, &m)
                    || wl_p2a_root_update(&rs, m, have_mid && m == mid ? dmid : wl_p2a_absdiff(br, m))) {
                    break;
                }
            }
            (void)wl_p2a_consider(br, WL_C(0.5) * (rs.lo + rs.hi), goal, best);
        }
    }
}

/* Point of S intersected with (S + D) nearest to target (0: empty). */
static int wl_p2a_nearest(const wl_icr_set_t *S, wl_real_t target, wl_real_t D, wl_real_t *out)
{
    wl_real_t best_d = WL_C(0.0);
    int found = 0, i, j;
    for (i = 0; i < S->n; i++) {
        for (j = 0; j < S->n; j++) {
            const int lo1 = S->lo_fin[i], lo2 = S->lo_fin[j];
            const int hi1 = S->hi_fin[i], hi2 = S->hi_fin[j];
            const wl_real_t a2 = S->lo[j] + D, b2 = S->hi[j] + D;
            wl_real_t lo = WL_C(0.0), hi = WL_C(0.0), val, d;
            if (lo1 != 0) {
                lo = S->lo[i];
            }
            if (lo2 && (!lo1 || a2 > lo)) {
                lo = a2;
            }
            if (hi1 != 0) {
                hi = S->hi[i];
            }
            if (hi2 && (!hi1 || b2 < hi)) {
                hi = b2;
            }
            if ((lo1 || lo2) && (hi1 || hi2) && lo > hi) {
                continue;
            }
            val = target;
            if ((lo1 || lo2) && val < lo) {
                val = lo;
            }
            if ((hi1 || hi2) && val > hi) {
                val = hi;
            }
            d = WL_FABS(val - target);
            if (!found || d < best_d) {
                found = 1;
                best_d = d;
                *out = val;
            }
        }
    }
    return found;
}

/* H == 0: the straight line or the S-curve (see _solve_scurve). */
static void wl_p2a_scurve(const wl_p2a_goal_t *goal, wl_p2a_best_t *best)
{
    const wl_real_t xg = goal->g[0], yg = goal->g[1];
    wl_real_t cand[2];
    int nc = 1, i;
    if (goal->g[WL_P2A_G_R] == WL_C(0.0)) {
        best->found = 1;
        best->cost = WL_C(0.0);
        best->total = WL_C(0.0);
        best->min_cost = WL_C(0.0);
        for (i = 0; i < 4; i++) {
            best->arc[i] = WL_C(0.0);
        }
        return;
    }
    if (xg > WL_C(0.0)) {
        cand[0] = WL_ATAN2(yg, xg);
    } else if (xg < WL_C(0.0)) {
        cand[0] = WL_ATAN2(-yg, -xg);
    } else {
        cand[0] = WL_P2A_HALF_PI;
        cand[1] = -WL_P2A_HALF_PI;
        nc = 2;
    }
    for (i = 0; i < nc; i++) {
        const wl_real_t t = cand[i];
        const wl_real_t s = xg * WL_COS(t) + yg * WL_SIN(t);
        wl_real_t arc[4], D = WL_C(0.0), v1 = WL_C(0.0), v2;
        if (t != WL_C(0.0)) {
            D = s / (WL_C(2.0) * WL_SIN(t));
        }
        if (t == WL_C(0.0) || !WL_ISFINITE(D)) {
            arc[0] = WL_C(0.0);
            arc[1] = WL_C(0.5) * s;
            arc[2] = WL_C(0.0);
            arc[3] = WL_C(0.5) * s;
            (void)wl_p2a_accept(best, arc, WL_C(0.0), WL_C(0.0), WL_P2A_STRAIGHT1 | WL_P2A_STRAIGHT2, goal);
            continue;
        }
        if (!wl_p2a_nearest(best->S, WL_C(0.5) * D, D, &v1)) {
            continue;
        }
        v2 = v1 - D;
        arc[0] = WL_C(2.0) * t;
        arc[1] = WL_C(2.0) * t * v1;
        arc[2] = WL_C(-2.0) * t;
        arc[3] = WL_C(-2.0) * t * v2;
        (void)wl_p2a_accept(best, arc, v1, v2, 0, goal);
    }
}

/* The tightest |rho| in S (0: S holds rho = 0), less its endpoint slack; as abi.tightest_radius. */
static wl_real_t wl_p2a_rho_lb(const wl_icr_set_t *S)
{
    wl_real_t m = (wl_real_t)INFINITY, lb;
    int i;
    for (i = 0; i < S->n; i++) {
        const bool a_le_0 = (S->lo_fin[i] == 0u) || S->lo[i] <= WL_C(0.0);
        const bool b_ge_0 = (S->hi_fin[i] == 0u) || S->hi[i] >= WL_C(0.0);
        wl_real_t d;
        if (a_le_0 && b_ge_0) {
            return WL_C(0.0);
        }
        d = a_le_0 ? -S->hi[i] : S->lo[i]; /* wholly below 0 (b < 0) or wholly above (a > 0) */
        if (d < m) {
            m = d;
        }
    }
    lb = m - wl_p2a_slack(m);
    return lb > WL_C(0.0) ? lb : WL_C(0.0);
}

/* A lower bound on 2 max(|L1|, |L2|) of any candidate of a branch with |Theta| = theta_abs (see _branch_bound). */
static wl_real_t wl_p2a_branch_bound(wl_real_t theta_abs, wl_real_t r, wl_real_t rho_lb)
{
    const wl_real_t turn = theta_abs * rho_lb;
    return (WL_C(1.0) - WL_P2A_PRUNE_REL) * (r > turn ? r : turn) - WL_P2A_REACH_TOL_ABS;
}

/* S holds a neighbourhood of rho = infinity: an interval unbounded below and one unbounded above (_inf_inside). */
static int wl_p2a_inf_inside(const wl_icr_set_t *S)
{
    int i;
    bool below = false, above = false;
    for (i = 0; i < S->n; i++) {
        below = below || (S->lo_fin[i] == 0u);
        above = above || (S->hi_fin[i] == 0u);
    }
    return below && above;
}

/* S well formed and within the fixed buffer sizes. */
static int wl_p2a_set_ok(const wl_icr_set_t *S)
{
    return S != NULL && S->n >= 1 && S->n <= WL_P2A_IV_CAP && S->n_end >= 0 && S->n_end <= WL_P2A_ENDPOINT_CAP
        && S->lo != NULL && S->hi != NULL && S->lo_fin != NULL && S->hi_fin != NULL
        && (S->n_end == 0 || S->ends != NULL);
}

wl_status_t wl_plan2arc(const wl_icr_set_t *S, wl_real_t x_ref, const wl_real_t goal_pose[3], wl_real_t arcs[4],
    wl_real_t *cost, wl_p2a_stats_t *stats)
{
    wl_p2a_best_t best;
    wl_p2a_goal_t goal;
    wl_p2a_set_t W;
    wl_real_t hm, x, y, heading;
    int i;
    if (arcs == NULL || cost == NULL) {
        return WL_EINVAL;
    }
    for (i = 0; i < 4; i++) {
        arcs[i] = WL_C(0.0);
    }
    *cost = WL_C(0.0);
    if (stats != NULL) {
        stats->n_eval = 0;
        stats->n_stat = 0;
    }
    if (goal_pose == NULL) {
        return WL_EINVAL;
    }
    x = goal_pose[0];
    y = goal_pose[1];
    heading = goal_pose[2];
    if (!wl_p2a_set_ok(S) || !wl_arg_ok(x_ref) || !wl_arg_ok(x) || !wl_arg_ok(y) || !wl_arg_ok(heading)) {
        return WL_EINVAL;
    }
    hm = wl_p2a_wrap(heading);
    wl_map_p2a_goal(&x, &y, &hm, &x_ref, goal.g);
    /* R's goal carries the rounding of x, y and of x_ref's turn */
    goal.reach_bound = wl_p2a_reach_bound(goal.g[WL_P2A_G_R] + WL_FABS(x_ref));
    wl_p2a_widen(S, &W);
    best.S = S;
    best.W = &W;
    best.stats = stats;
    best.found = 0;
    best.cost = WL_C(0.0);
    best.total = WL_C(0.0);
    best.min_cost = WL_C(0.0);
    for (i = 0; i < 4; i++) {
        best.arc[i] = WL_C(0.0);
    }
    if (WL_FABS(hm) <= WL_P2A_HEADING_SNAP) {
        wl_p2a_scurve(&goal, &best);
    } else {
        const wl_real_t rho_lb = wl_p2a_rho_lb(S);
        const int inf_inside = wl_p2a_inf_inside(S);
        const wl_real_t shr = WL_SIN(WL_C(0.5) * hm);
        int k, half;
        for (k = 0; k < 2; k++) {
            wl_p2a_branch_t br;
            wl_p2a_stationary_t sp;
            wl_real_t us = WL_C(0.0);
            /* Theta = H -+ 2 pi is skipped when none of its candidates could tie with the cheapest of Theta = H */
            if (k == 1 && best.found
                && wl_p2a_branch_bound(WL_P2A_TWO_PI - WL_FABS(hm), goal.g[WL_P2A_G_R], rho_lb)
                    > best.min_cost * (WL_C(1.0) + WL_P2A_TIE_REL)) {
                break;
            }
            br.S = S;
            br.W = &W;
            br.stats = stats;
            br.inf_inside = inf_inside;
            wl_p2a_setup(&br, hm, shr, k, 0, &goal);
            /* invariant under psi -> psi + n pi: the same for both halves */
            sp.ts = WL_C(0.0);
            sp.has_ts = wl_p2a_stationary(stats, -br.k[WL_P2A_K_PSI], &sp.ts); /* L1 in t: sin(t - psi) t / sin t */
            sp.has_tu = wl_p2a_stationary(stats, br.k[WL_P2A_K_PSI], &us); /* L2 in u: sin(u + psi) u / sin u */
            for (half = 0; half < 2; half++) {
                if (half != 0) {
                    wl_p2a_setup(&br, hm, shr, k, 1, &goal);
                }
                sp.tu = br.k[WL_P2A_K_H] - us;
                wl_p2a_solve_branch(&br, &sp, &goal, &best);
            }
        }
    }
    if (!best.found) {
        return WL_ENO_SOLUTION;
    }
    for (i = 0; i < 4; i++) {
        arcs[i] = best.arc[i];
    }
    *cost = WL_FABS(arcs[1]) + WL_FABS(arcs[3]) + WL_FABS(WL_FABS(arcs[1]) - WL_FABS(arcs[3]));
    return WL_OK;
}

#else
/* ISO C wants a declaration in every translation unit. */
typedef int wl_plan2arc_left_out_t;
#endif /* WL_NO_TWO_ARC */
