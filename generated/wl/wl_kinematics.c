/* SPDX-License-Identifier: MIT */
/*
 * Part of wlgen's C library, which `wlgen generate` copies into its output's wl/ folder.
 * Firmware may ship this file, changed or not, in source or object form, under terms of
 * its choice and without this notice or any other attribution: the additional permission
 * for generated files in wlgen's LICENSE (wlgen itself is MIT licensed).
 */
/* wl_kinematics.c: argument checks, steer choice, motion sequences.  Contracts: wl_kinematics.h */
#include "wl_kinematics.h"

#include <stdbool.h>

#include "wl_maps.h"
#include "wl_plan2arc.h"

/* ------------------------------------------------------------------------
 * Sequence layout access
 * ------------------------------------------------------------------------ */

#ifndef WL_NO_POSITION
static wl_real_t *wl_seq_pose(const wl_seq_layout_t *layout, void *seq)
{
    return (void *)((unsigned char *)seq + layout->seq_pose);
}

static wl_real_t *wl_seq_cost(const wl_seq_layout_t *layout, void *seq)
{
    return (void *)((unsigned char *)seq + layout->seq_cost);
}
#endif

/* ------------------------------------------------------------------------
 * Checks and the steer choice
 * ------------------------------------------------------------------------ */

#ifndef WL_NO_POSITION /* a sequence's check (wl_finish) */
/* Every x[i] finite (from the bits). */
static int wl_all_finite(const wl_real_t *x, int n)
{
    int i;
    for (i = 0; i < n; i++) {
        if (!WL_ISFINITE(x[i])) { /* the bits: x - x == 0 folds to true under -fno-honor-nans */
            return 0;
        }
    }
    return 1;
}
#endif

static void wl_clear(wl_real_t *x, int n)
{
    int i;
    for (i = 0; i < n; i++) {
        x[i] = WL_C(0.0);
    }
}

/* The steer choice of a rolling steered wheel (see wl_steer_other). */
static WL_CHECK_RESULT wl_status_t wl_steer_pick(const wl_steer_case_t *c, const wl_steer_range_t *r, int narrow,
    wl_real_t *steer, wl_real_t *drive)
{
    const wl_real_t a = c->a, mag = c->mag, p = c->p, lo = r->lo, hi = r->hi;
    wl_real_t best_dist = WL_C(0.0), best = WL_C(0.0);
    bool found = false, best_even = false;
    int k;
    if (narrow != 0) {
        /* Only a and a -/+ pi can land inside limits within (-pi, pi). */
        wl_real_t c0 = a, c1 = a > WL_C(0.0) ? a - WL_PI : a + WL_PI;
        const bool ok0 = c0 >= lo - WL_LIMIT_EPS && c0 <= hi + WL_LIMIT_EPS;
        const bool ok1 = c1 >= lo - WL_LIMIT_EPS && c1 <= hi + WL_LIMIT_EPS;
        c0 = c0 < lo ? lo : (c0 > hi ? hi : c0);
        c1 = c1 < lo ? lo : (c1 > hi ? hi : c1);
        if (ok0 && (!ok1 || WL_FABS(c0 - p) <= WL_FABS(c1 - p) + WL_TIE_EPS)) {
            *steer = c0;
            *drive = mag;
            return WL_OK;
        }
        if (ok1) {
            *steer = c1;
            *drive = -mag;
            return WL_OK;
        }
        return WL_ESTEER_LIMIT;
    }
    for (k = -3; k <= 3; k++) {
        wl_real_t cand = a + (wl_real_t)k * WL_PI, dist;
        const bool even = (k % 2) == 0;
        if (cand < lo - WL_LIMIT_EPS || cand > hi + WL_LIMIT_EPS) {
            continue;
        }
        cand = cand < lo ? lo : (cand > hi ? hi : cand);
        dist = WL_FABS(cand - p);
        if (!found || dist < best_dist - WL_TIE_EPS || (dist <= best_dist + WL_TIE_EPS && even && !best_even)) {
            found = true;
            best = cand;
            best_dist = dist;
            best_even = even;
        }
    }
    if (!found) {
        return WL_ESTEER_LIMIT;
    }
    *steer = best;
    *drive = best_even ? mag : -mag;
    return WL_OK;
}

wl_status_t wl_steer_other(wl_steer_case_t c, wl_steer_range_t r, int narrow, wl_real_t *steer, wl_real_t *drive,
    wl_real_t *top)
{
    if (!(c.mag > c.slow)) {
        /* At rest: any angle rolls nowhere, so the wheel keeps its previous angle, clamped into the limits (a
         * set-point never leaves them). */
        const wl_real_t q = c.p < r.lo ? r.lo : (c.p > r.hi ? r.hi : c.p);
        wl_real_t s, co; /* sincos, not cos: the same bits, and the velocity IK links one trig kernel, not two */
        WL_SINCOS(c.a - q, &s, &co);
        *steer = q;
        *drive = c.mag * co;
    } else if (wl_steer_pick(&c, &r, narrow, steer, drive) != WL_OK) {
        return WL_ESTEER_LIMIT;
    } else {
        /* rolling: wl_steer_pick has set *steer and *drive */
    }
    *top = WL_FABS(*drive) > *top ? WL_FABS(*drive) : *top; /* rolling: |drive| = mag */
    return WL_OK;
}

/* Fully steered, each wheel its own limits (WL_OWN_RANGES): every steer angle strictly inside its wheel's limits
 * (none clamped onto one: the motion is exactly rigid).  A wheel at the origin is left out: its line of travel is
 * the translation's at every yaw fraction, so a limit it sits on does not bound the fraction. */
static int wl_inside_own(const wl_vehicle_t *veh, const wl_real_t *steer)
{
    int i;
    for (i = 0; i < veh->n_wheels; i++) {
        wl_real_t lo, hi;
        wl_wheel_range(veh, i, &lo, &hi);
        if ((steer[i] == lo || steer[i] == hi) && WL_FABS(veh->wheel_x[i]) + WL_FABS(veh->wheel_y[i]) != WL_C(0.0)) {
            return 0;
        }
    }
    return 1;
}

/* A crab direction c (rad, |c| < 3 pi) every wheel of a fully steered vehicle admits: c + k pi inside its limits
 * for some k in -2..2 (LIMIT_EPS slack, as the steer choice takes it). */
static int wl_crab_admitted(const wl_vehicle_t *veh, wl_real_t c)
{
    int i, k;
    for (i = 0; i < veh->n_wheels; i++) {
        wl_real_t lo, hi;
        int hit = 0;
        wl_wheel_range(veh, i, &lo, &hi);
        for (k = -2; k <= 2; k++) {
            const wl_real_t t = c + (wl_real_t)k * WL_PI;
            if (t >= lo - WL_LIMIT_EPS && t <= hi + WL_LIMIT_EPS) {
                hit = 1;
            }
        }
        if (hit == 0) {
            return 0;
        }
    }
    return 1;
}

/* The angular distance of two directions |c - a| < 4 pi (rad, in [0, pi]). */
static wl_real_t wl_angle_apart(wl_real_t c, wl_real_t a)
{
    wl_real_t d = WL_FABS(c - a);
    d = d > WL_C(2.0) * WL_PI ? d - WL_C(2.0) * WL_PI : d;
    return d > WL_PI ? WL_C(2.0) * WL_PI - d : d;
}

/* Fully steered, with per-wheel limits (WL_OWN_RANGES): the direction nearest a (in [-pi, pi]) every wheel admits.  The
 * set they admit is the intersection of each wheel's limits and their flips, its ends among the ends, each -/+ pi,
 * of the limits narrower than pi (a wider range admits every direction); 0 is in every range.  Python:
 * crab_candidates. */
static wl_real_t wl_crab_nearest(const wl_vehicle_t *veh, wl_real_t a)
{
    wl_real_t best = WL_C(0.0), bestd = wl_angle_apart(WL_C(0.0), a);
    int i, j;
    for (i = 0; i < veh->n_wheels; i++) {
        wl_real_t lo, hi;
        wl_wheel_range(veh, i, &lo, &hi);
        if (hi - lo < WL_PI) {
            const wl_real_t cand[6] = { lo, hi, lo + WL_PI, hi + WL_PI, lo - WL_PI, hi - WL_PI };
            for (j = 0; j < 6; j++) {
                const wl_real_t d = wl_angle_apart(cand[j], a);
                if (d < bestd && wl_crab_admitted(veh, cand[j]) != 0) {
                    bestd = d;
                    best = cand[j];
                }
            }
        }
    }
    return best;
}

/* Fully steered, each wheel its own limits: the next fraction below top (0: none) where some wheel's line of
 * travel meets an end of its range, sin(e) ux - cos(e) uy = 0 with (ux, uy) = (vx - f w y, vy + f w x); these
 * split [0, 1] into pieces the limits admit whole or not at all (a range that lets a wheel flip can admit yaw
 * fractions in pieces).  O(n_wheels) sincos.  Python: PythonBackend._yaw_bracket. */
static wl_real_t wl_yaw_piece(const wl_vehicle_t *veh, const wl_real_t twist[3], wl_real_t w, wl_real_t top)
{
    wl_real_t nxt = WL_C(0.0);
    int i, e;
    for (i = 0; i < veh->n_wheels; i++) {
        wl_real_t r[2];
        wl_wheel_range(veh, i, &r[0], &r[1]);
        for (e = 0; e < 2 && r[1] - r[0] < WL_PI; e++) {
            wl_real_t s, c, den;
            WL_SINCOS(r[e], &s, &c);
            den = w * (s * veh->wheel_y[i] + c * veh->wheel_x[i]);
            if (den != WL_C(0.0)) {
                const wl_real_t f = (s * twist[0] - c * twist[1]) / den;
                nxt = f > nxt && f < top ? f : nxt;
            }
        }
    }
    return nxt;
}

wl_status_t wl_velocity_saturate_own(const wl_vehicle_t *veh, wl_real_t twist[3], const wl_real_t *prev,
    wl_real_t *steer, wl_real_t *drive, wl_real_t *top)
{
    const wl_real_t w = twist[2];
    wl_real_t lo = WL_C(0.0), hi = WL_C(1.0);
    int i;
    twist[2] = WL_C(0.0);
    if (veh->wheels(twist, prev, steer, drive, top) != WL_OK) {
        /* even the translation is not admitted: its direction turned to the nearest every wheel allows */
        const wl_real_t a = WL_ATAN2(twist[1], twist[0]), sp = WL_SQRT(twist[0] * twist[0] + twist[1] * twist[1]);
        wl_real_t s, co;
        WL_SINCOS(wl_crab_nearest(veh, a), &s, &co);
        twist[0] = sp * co;
        twist[1] = sp * s;
        return veh->wheels(twist, prev, steer, drive, top);
    }
    /* from the top, the first piece whose midpoint is admitted: [its midpoint, its upper end] is bisected */
    for (i = 0; i <= 2 * veh->n_wheels; i++) {
        const wl_real_t nxt = wl_yaw_piece(veh, twist, w, hi);
        lo = WL_C(0.5) * (nxt + hi);
        twist[2] = lo * w;
        if (nxt == WL_C(0.0)
            || (veh->wheels(twist, prev, steer, drive, top) == WL_OK && wl_inside_own(veh, steer) != 0)) {
            lo = nxt == WL_C(0.0) ? WL_C(0.0) : lo;
            break;
        }
        hi = nxt;
    }
    for (i = 0; i < WL_SAT_STEPS; i++) {
        const wl_real_t mid = WL_C(0.5) * (lo + hi);
        twist[2] = mid * w;
        if (veh->wheels(twist, prev, steer, drive, top) == WL_OK && wl_inside_own(veh, steer) != 0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    twist[2] = lo * w;
    return veh->wheels(twist, prev, steer, drive, top);
}

/* Every steer angle strictly inside the limits (none clamped onto one: the motion is exactly rigid). */
static int wl_inside(const wl_vehicle_t *veh, const wl_real_t *steer)
{
    int i;
    for (i = 0; i < veh->n_wheels; i++) {
        if (steer[i] == veh->steer_min || steer[i] == veh->steer_max) {
            return 0;
        }
    }
    return 1;
}

wl_status_t wl_velocity_saturate(const wl_vehicle_t *veh, wl_real_t twist[3], const wl_real_t *prev, wl_real_t *steer,
    wl_real_t *drive, wl_real_t *top)
{
    int i;
    if (veh->kind != WL_FULLY_STEERED) {
        const wl_real_t v = twist[0];
        wl_real_t k = WL_C(0.0);
        if (v != WL_C(0.0)) {
            const wl_real_t want = twist[2] / v;
            wl_real_t best = WL_FABS(want); /* k = 0: straight, always admissible */
            for (i = 0; i < veh->icr.n_end; i++) {
                const wl_real_t e = veh->icr.ends[i];
                if (e != WL_C(0.0) && WL_FABS(WL_C(1.0) / e - want) < best) {
                    best = WL_FABS(WL_C(1.0) / e - want);
                    k = WL_C(1.0) / e;
                }
            }
        }
        twist[2] = k * v;
        twist[1] = -twist[2] * veh->x_ref;
        return veh->wheels(twist, prev, steer, drive, top);
    }
    {
        const wl_real_t w = twist[2];
        wl_real_t lo = WL_C(0.0), hi = WL_C(1.0);
        twist[2] = WL_C(0.0);
        if (veh->wheels(twist, prev, steer, drive, top) != WL_OK) {
            /* even the translation is not admitted: its direction turned to the nearest the limits allow */
            const wl_real_t a = WL_ATAN2(twist[1], twist[0]), sp = WL_SQRT(twist[0] * twist[0] + twist[1] * twist[1]);
            const wl_real_t cand[6] = { veh->steer_min, veh->steer_max, veh->steer_min + WL_PI, veh->steer_max + WL_PI,
                veh->steer_min - WL_PI, veh->steer_max - WL_PI };
            wl_real_t best = cand[0], bestd = WL_C(10.0);
            for (i = 0; i < 6; i++) {
                /* the angular distance of cand and a: |cand - a| < 2 pi, so no fmod.  a in [-pi, pi] is not
                 * admitted and lo < 0 < hi (the file format's rule), so a lies in (hi - pi, lo + pi) less
                 * [lo, hi], beyond LIMIT_EPS of every admitted direction: the farthest candidates, hi + pi and
                 * lo - pi, are less than 2 pi - LIMIT_EPS from it */
                wl_real_t d = WL_FABS(cand[i] - a);
                d = d > WL_PI ? WL_C(2.0) * WL_PI - d : d;
                if (d < bestd) {
                    bestd = d;
                    best = cand[i];
                }
            }
            wl_real_t s, co;
            WL_SINCOS(best, &s, &co); /* one kernel, the same bits as cos and sin */
            twist[0] = sp * co;
            twist[1] = sp * s;
            return veh->wheels(twist, prev, steer, drive, top);
        }
        for (i = 0; i < WL_SAT_STEPS; i++) {
            const wl_real_t mid = WL_C(0.5) * (lo + hi);
            twist[2] = mid * w;
            if (veh->wheels(twist, prev, steer, drive, top) == WL_OK && wl_inside(veh, steer)) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        twist[2] = lo * w;
        return veh->wheels(twist, prev, steer, drive, top);
    }
}

wl_mode_t wl_segment_mode(const wl_real_t twist[3], wl_real_t x_ref)
{
    if (twist[2] == WL_C(0.0)) {
        return twist[1] == WL_C(0.0) ? WL_DRIVING_STRAIGHT_LINE : WL_DRIVING_CRAB_LINE;
    }
    if (twist[0] == WL_C(0.0) && twist[1] + twist[2] * x_ref == WL_C(0.0)) {
        return WL_TURNING_IN_PLACE;
    }
    return WL_DRIVING_ARC;
}

wl_status_t wl_twist_to_wheels(const wl_vehicle_t *veh, const wl_real_t twist[3], const wl_real_t *prev_steer,
    wl_real_t *steer, wl_real_t *drive)
{
    wl_status_t st = WL_EINVAL;
    if (twist == NULL || steer == NULL || drive == NULL) {
        return WL_EINVAL;
    }
    if (wl_arg_ok(twist[0]) && wl_arg_ok(twist[1]) && wl_arg_ok(twist[2])
        && wl_prev_ok(veh->has_steering ? prev_steer : NULL, veh->n_wheels)) {
        wl_real_t top;
        st = veh->wheels(twist, prev_steer, steer, drive, &top);
    }
    if (st != WL_OK) {
        wl_clear(steer, veh->n_wheels);
        wl_clear(drive, veh->n_wheels);
    }
    return st;
}

/* Wheel i of wheel motions mo with a steering-axis offset off[i]: cos and sin of its steer angle (mo->cs, else
 * computed) into cs[0], cs[1], its contact point (x, y) + offset (-sin, cos) into p, its rolling vector into u. */
WL_INLINE void wl_contact(const wl_vehicle_t *veh, const wl_wheel_motion_t *mo, int i, wl_real_t p[2], wl_real_t u[2])
{
    const wl_real_t *off = wl_wheel_offsets(veh);
    wl_real_t c, s;
    if (mo->cs != NULL) {
        c = mo->cs[2 * i];
        s = mo->cs[2 * i + 1];
    } else {
        WL_SINCOS(mo->steer[i], &s, &c);
    }
    p[0] = veh->wheel_x[i] - off[i] * s;
    p[1] = veh->wheel_y[i] + off[i] * c;
    u[0] = mo->drive[i] * c;
    u[1] = mo->drive[i] * s;
}

void wl_fit_offsets(const wl_vehicle_t *veh, const wl_wheel_motion_t *mo, wl_real_t twist[3], wl_real_t *residual,
    wl_real_t *sum_sq)
{
    const int n = veh->n_wheels;
    const wl_real_t inv_n = WL_C(1.0) / (wl_real_t)n;
    wl_real_t cx = WL_C(0.0), cy = WL_C(0.0), mx = WL_C(0.0), my = WL_C(0.0), num = WL_C(0.0), den = WL_C(0.0);
    wl_real_t w, res = WL_C(0.0), p[2], u[2];
    int i;
    for (i = 0; i < n; i++) { /* the centroid of the contact points, the mean of their velocities u_i */
        wl_contact(veh, mo, i, p, u);
        cx += p[0];
        cy += p[1];
        mx += u[0];
        my += u[1];
    }
    cx *= inv_n;
    cy *= inv_n;
    mx *= inv_n;
    my *= inv_n;
    for (i = 0; i < n; i++) { /* the motions about the centroid: w = sum (d x (u - mean)) / sum |d|^2 */
        wl_real_t dx, dy;
        wl_contact(veh, mo, i, p, u);
        dx = p[0] - cx;
        dy = p[1] - cy;
        num += dx * (u[1] - my) - dy * (u[0] - mx);
        den += dx * dx + dy * dy;
    }
    /* den > 0: the file format keeps every |offset| below half the distance to any other wheel, on two wheels
     * at least (two distinct contact points) */
    w = mo->yaw != NULL ? *mo->yaw : num / den;
    twist[0] = mx + w * cy;
    twist[1] = my - w * cx;
    twist[2] = w;
    for (i = 0; i < n; i++) {
        wl_real_t ex, ey, e2;
        wl_contact(veh, mo, i, p, u);
        ex = u[0] - (twist[0] - w * p[1]);
        ey = u[1] - (twist[1] + w * p[0]);
        e2 = ex * ex + ey * ey;
        res += e2;
        if (residual != NULL) {
            residual[i] = WL_SQRT(e2);
        }
    }
    *sum_sq = res;
}

/* The forward kinematics' arguments: finite and within WL_INPUT_MAX. */
static int wl_wheel_motion_ok(const wl_vehicle_t *veh, const wl_real_t *steer, const wl_real_t *drive,
    const wl_real_t *yaw)
{
    int i;
    for (i = 0; i < veh->n_wheels; i++) {
        if (!wl_arg_ok(steer[i]) || !wl_arg_ok(drive[i])) {
            return 0;
        }
    }
    return yaw == NULL || wl_arg_ok(*yaw);
}

static WL_CHECK_RESULT wl_status_t wl_forward(const wl_vehicle_t *veh, const wl_wheel_motion_t *m, wl_real_t twist[3],
    wl_real_t *residual)
{
    wl_real_t u[2 * WL_MAX_WHEELS], sum_sq;
    int i;
    if (!wl_wheel_motion_ok(veh, m->steer, m->drive, m->yaw)) {
        wl_clear(twist, 3);
        if (residual != NULL) {
            wl_clear(residual, veh->n_wheels);
        }
        return WL_EINVAL;
    }
    wl_fit_fixed(veh, m, u, twist, residual, &sum_sq);
    for (i = 0; i < 3; i++) {
        if (!WL_ISFINITE(twist[i])) {
            wl_clear(twist, 3);
            return WL_ENUMERIC;
        }
    }
    return WL_OK;
}

/* wl_forward on a vehicle with steering-axis offsets: the fit at the contact points, without wl_forward's
 * scratch (so its frame is not under wl_fit_offsets' sin/cos). */
static WL_CHECK_RESULT wl_status_t wl_forward_offsets(const wl_vehicle_t *veh, const wl_wheel_motion_t *m,
    wl_real_t twist[3], wl_real_t *residual)
{
    wl_real_t sum_sq;
    int i;
    if (!wl_wheel_motion_ok(veh, m->steer, m->drive, m->yaw)) {
        wl_clear(twist, 3);
        if (residual != NULL) {
            wl_clear(residual, veh->n_wheels);
        }
        return WL_EINVAL;
    }
    wl_fit_offsets(veh, m, twist, residual, &sum_sq);
    for (i = 0; i < 3; i++) {
        if (!WL_ISFINITE(twist[i])) {
            wl_clear(twist, 3);
            return WL_ENUMERIC;
        }
    }
    return WL_OK;
}

wl_status_t wl_wheels_to_twist(const wl_vehicle_t *veh, const wl_real_t *steer, const wl_real_t *drive,
    wl_real_t twist[3], wl_real_t *residual)
{
    const wl_wheel_motion_t m = { steer, NULL, drive, NULL };
    if (steer == NULL || drive == NULL || twist == NULL) {
        return WL_EINVAL;
    }
    return wl_wheel_offsets(veh) != NULL ? wl_forward_offsets(veh, &m, twist, residual)
                                         : wl_forward(veh, &m, twist, residual);
}

/* One wheel's share of wl_twist_cov: the two noise directions of its rolling vector (ux, uy) through its
 * columns of the fit's linear map, each outer product added into cov. */
static void wl_cov_wheel(const wl_vehicle_t *veh, int gyro, int i, const wl_real_t uv[2], const wl_real_t noise[2],
    wl_real_t cov[9])
{
    const int m = 2 * veh->n_wheels;
    const wl_real_t inv_n = WL_C(1.0) / (wl_real_t)veh->n_wheels;
    const wl_real_t *P = veh->odo_p;
    wl_real_t cx[3], cy[3], dir[2][3];
    int r, k, j;
    for (r = 0; r < 3; r++) { /* the fit's columns of wheel i: d twist / d u_i */
        cx[r] = P[r * m + 2 * i];
        cy[r] = P[r * m + 2 * i + 1];
    }
    if (gyro != 0) { /* w given: vx, vy the wheels' mean, w not from the wheels */
        cx[0] = inv_n;
        cy[0] = WL_C(0.0);
        cx[1] = WL_C(0.0);
        cy[1] = veh->kind == WL_SKID_STEERED ? WL_C(0.0) : inv_n;
        cx[2] = WL_C(0.0);
        cy[2] = WL_C(0.0);
    }
    for (r = 0; r < 3; r++) {
        dir[0][r] = noise[0] * (cx[r] * uv[0] + cy[r] * uv[1]); /* rolling error: along u_i */
        dir[1][r] = noise[1] * (cy[r] * uv[0] - cx[r] * uv[1]); /* steer error: along u_i rotated a quarter turn */
    }
    for (k = 0; k < 2; k++) {
        for (r = 0; r < 3; r++) {
            for (j = 0; j < 3; j++) {
                cov[3 * r + j] += dir[k][r] * dir[k][j];
            }
        }
    }
}

void wl_twist_cov(const wl_vehicle_t *veh, const wl_real_t *u, int gyro, wl_real_t wheel_noise, wl_real_t steer_noise,
    wl_real_t cov[9])
{
    int i;
    wl_clear(cov, 9);
    for (i = 0; i < veh->n_wheels; i++) {
        const wl_real_t noise[2] = { wheel_noise, veh->steered[i] != 0u ? steer_noise : WL_C(0.0) };
        wl_cov_wheel(veh, gyro, i, u + 2 * i, noise, cov);
    }
}

wl_status_t wl_wheels_to_twist_cov(const wl_vehicle_t *veh, const wl_real_t *steer, const wl_real_t *drive,
    wl_real_t wheel_noise, wl_real_t steer_noise, wl_real_t cov[9])
{
    int i;
    if (steer == NULL || drive == NULL || cov == NULL) {
        return WL_EINVAL;
    }
    wl_clear(cov, 9);
    if (!wl_wheel_motion_ok(veh, steer, drive, NULL)) {
        return WL_EINVAL;
    }
    for (i = 0; i < veh->n_wheels; i++) {
        const wl_real_t noise[2] = { wheel_noise, veh->steered[i] != 0u ? steer_noise : WL_C(0.0) };
        wl_real_t uv[2], s, c;
        WL_SINCOS(steer[i], &s, &c);
        uv[0] = drive[i] * c;
        uv[1] = drive[i] * s;
        wl_cov_wheel(veh, 0, i, uv, noise, cov);
    }
    return WL_OK;
}

wl_status_t wl_odometry_step(const wl_vehicle_t *veh, wl_real_t pose[3], const wl_wheel_motion_t *m, wl_real_t twist[3],
    wl_real_t *residual)
{
    wl_real_t tw[3], step[3], out[3];
    wl_wheel_motion_t mo;
    wl_status_t st;
    int i;
    if (m == NULL || pose == NULL || m->steer == NULL || m->drive == NULL || !wl_arg_ok(pose[0]) || !wl_arg_ok(pose[1])
        || !wl_arg_ok(pose[2])) {
        if (twist != NULL) {
            wl_clear(twist, 3);
        }
        if (residual != NULL) {
            wl_clear(residual, veh->n_wheels); /* every output zeroed, as on the other failures */
        }
        return WL_EINVAL;
    }
    mo = *m;
    mo.cs = NULL; /* the angles' cos and sin are computed here */
    st =
        wl_wheel_offsets(veh) != NULL ? wl_forward_offsets(veh, &mo, tw, residual) : wl_forward(veh, &mo, tw, residual);
    if (twist != NULL) {
        for (i = 0; i < 3; i++) {
            twist[i] = tw[i];
        }
    }
    if (st != WL_OK) {
        return st;
    }
    wl_map_exp(tw, step);
    wl_map_compose(pose, step, out);
    for (i = 0; i < 3; i++) {
        pose[i] = out[i];
    }
    return WL_OK;
}

wl_status_t wl_twist_pose(const wl_real_t twist[3], wl_real_t pose[3])
{
    if (twist == NULL || pose == NULL) {
        return WL_EINVAL;
    }
    if (!wl_arg_ok(twist[0]) || !wl_arg_ok(twist[1]) || !wl_arg_ok(twist[2])) {
        return WL_EINVAL;
    }
    wl_map_exp(twist, pose);
    return WL_OK;
}

void wl_pose_compose(const wl_real_t a[3], const wl_real_t b[3], wl_real_t out[3])
{
    wl_map_compose(a, b, out);
}

/* ------------------------------------------------------------------------
 * Motion sequences (left out with WL_NO_POSITION)
 * ------------------------------------------------------------------------ */

#ifndef WL_NO_POSITION

static void wl_seq_init(const wl_vehicle_t *veh, void *seq)
{
    *wl_sequence_count(&veh->layout, seq) = 0u;
    wl_clear(wl_seq_pose(&veh->layout, seq), 3);
    *wl_seq_cost(&veh->layout, seq) = WL_C(0.0);
}

/* A twist turning by |w| <= WL_STRAIGHT_HEADING is driven straight (its ICR would lie beyond 1e18 m,
 * or overflow to inf for a subnormal heading): w = 0, and vy = 0 unless the vehicle is fully steered
 * (every other vehicle's twists are arcs about R: vy = -w x_ref).  Python: motion.straight_twist. */
static void wl_straight_twist(const wl_real_t in[3], int fully, wl_real_t out[3])
{
    const bool straight = WL_FABS(in[2]) <= WL_STRAIGHT_HEADING;
    out[0] = in[0];
    out[1] = (straight && (fully == 0)) ? WL_C(0.0) : in[1];
    out[2] = straight ? WL_C(0.0) : in[2];
}

/* The drives of a steer segment on a vehicle with steering-axis offsets: steering by da from prev (NULL: 0) to
 * steer moves a contact point offset D from its axis by -D da along its heading, and the wheel rolls it.  Out of
 * line: wl_append's frame stays that of a vehicle without offsets. */
static WL_NOINLINE void wl_steer_rolls(const wl_vehicle_t *veh, const wl_real_t *prev, const wl_real_t *steer,
    wl_real_t *drive)
{
    const wl_real_t *off = wl_wheel_offsets(veh);
    int i;
    for (i = 0; i < veh->n_wheels; i++) {
        drive[i] = off[i] * ((prev != NULL ? prev[i] : WL_C(0.0)) - steer[i]);
    }
}

/* Append the steer segment (if the vehicle steers) and the drive segment of one constant
 * twist, steering from the angles of the last segment (the first from prev_steer); the pose
 * is composed with the segment's motion. */
static WL_CHECK_RESULT wl_status_t wl_append(const wl_vehicle_t *veh, void *seq, const wl_real_t twist_in[3],
    const wl_real_t *prev_steer)
{
    const wl_seq_layout_t *l = &veh->layout;
    const unsigned steer_segments = veh->has_steering ? 1u : 0u;
    unsigned *count = wl_sequence_count(l, seq);
    wl_real_t *seq_pose = wl_seq_pose(l, seq);
    wl_segment_ref_t seg;
    wl_real_t step[3], pose[3], top;
    const wl_real_t x_ref[1] = { veh->x_ref };
    const wl_real_t *prev = prev_steer;
    wl_status_t st;
    int i, n = veh->n_wheels;
    wl_real_t twist[3];
    wl_straight_twist(twist_in, veh->kind == WL_FULLY_STEERED, twist);
    if (*count > 0u) {
        prev = wl_segment_ref(l, wl_sequence_segment(l, seq, *count - 1u)).steer;
    }
    if (twist[0] == WL_C(0.0) && twist[1] == WL_C(0.0) && twist[2] == WL_C(0.0)) {
        return WL_OK;
    }
    if (*count + 1u + steer_segments > (unsigned)WL_MAX_SEGMENTS) {
        return WL_EINVAL;
    }
    seg = wl_segment_ref(l, wl_sequence_segment(l, seq, *count + steer_segments));
    /* The wheel map itself, not wl_twist_to_wheels: a segment's twist may exceed WL_INPUT_MAX (a move's arc is
     * up to pi / sqrt 2 times its goal's distance), and its arguments and prev_steer were checked already. */
    st = veh->wheels(twist, prev, seg.steer, seg.drive, &top);
    if (st != WL_OK) {
        return st;
    }
    *seg.mode = wl_segment_mode(twist, veh->x_ref);
    for (i = 0; i < 3; i++) {
        seg.twist[i] = twist[i];
    }
    wl_map_geometry(twist, x_ref, seg.length, seg.icr);
    *seg.heading = twist[2];
    *seg.icr_valid = twist[2] != WL_C(0.0);
    if (!*seg.icr_valid) {
        wl_clear(seg.icr, 2);
    }
    if (steer_segments != 0u) {
        wl_segment_ref_t pre = wl_segment_ref(l, wl_sequence_segment(l, seq, *count));
        *pre.mode = WL_STEERING_IN_PLACE;
        for (i = 0; i < n; i++) {
            pre.steer[i] = seg.steer[i];
        }
        wl_clear(pre.drive, n);
        if (wl_wheel_offsets(veh) != NULL) {
            wl_steer_rolls(veh, prev, seg.steer, pre.drive);
        }
        wl_clear(pre.twist, 3);
        wl_clear(pre.icr, 2);
        *pre.length = WL_C(0.0);
        *pre.heading = WL_C(0.0);
        *pre.icr_valid = 0;
    }
    *count += 1u + steer_segments;
    wl_map_exp(twist, step);
    wl_map_compose(seq_pose, step, pose);
    for (i = 0; i < 3; i++) {
        seq_pose[i] = pose[i];
    }
    return WL_OK;
}

/* Final checks shared by every position function: on failure, or if anything came out
 * non-finite, the sequence is emptied. */
static WL_CHECK_RESULT wl_status_t wl_finish(const wl_vehicle_t *veh, void *seq, wl_status_t st)
{
    const wl_seq_layout_t *l = &veh->layout;
    wl_real_t *pose = wl_seq_pose(l, seq);
    unsigned s, count = *wl_sequence_count(l, seq);
    if (st == WL_OK) {
        bool ok = (wl_all_finite(pose, 3) != 0) && WL_ISFINITE(*wl_seq_cost(l, seq));
        /* A segment's reals are contiguous from steer[] to icr[]: steer, drive, twist, length, heading, icr. */
        const size_t reals = ((size_t)l->seg_icr + 2u * sizeof(wl_real_t) - (size_t)l->seg_steer) / sizeof(wl_real_t);
        const int span = (int)reals;
        for (s = 0u; s < count && ok; s++) {
            ok = wl_all_finite(wl_segment_ref(l, wl_sequence_segment(l, seq, s)).steer, span) != 0;
        }
        if (!ok) {
            st = WL_ENUMERIC;
        }
    }
    if (st != WL_OK) {
        wl_seq_init(veh, seq);
        return st;
    }
    if (pose[2] <= -WL_PI) {
        pose[2] += WL_C(2.0) * WL_PI;
    }
    return WL_OK;
}

wl_status_t wl_arc(const wl_vehicle_t *veh, wl_real_t length, wl_real_t heading, const wl_real_t *prev_steer, void *seq)
{
    const wl_real_t a[1] = { length }, h[1] = { heading }, x_ref[1] = { veh->x_ref };
    wl_real_t twist[3];
    if (seq == NULL) {
        return WL_EINVAL;
    }
    wl_seq_init(veh, seq);
    if (!wl_arg_ok(length) || !wl_arg_ok(heading)) {
        return wl_finish(veh, seq, WL_EINVAL);
    }
    if (!wl_prev_ok(veh->has_steering ? prev_steer : NULL, veh->n_wheels)) {
        return wl_finish(veh, seq, WL_EINVAL); /* checked up front, even for a motion with no segment */
    }
    wl_map_arc_twist(a, h, x_ref, twist);
    return wl_finish(veh, seq, wl_append(veh, seq, twist, prev_steer));
}

wl_status_t wl_crab(const wl_vehicle_t *veh, wl_real_t x, wl_real_t y, const wl_real_t *prev_steer, void *seq)
{
    wl_real_t twist[3];
    if (seq == NULL) {
        return WL_EINVAL;
    }
    wl_seq_init(veh, seq);
    if (!wl_arg_ok(x) || !wl_arg_ok(y)) {
        return wl_finish(veh, seq, WL_EINVAL);
    }
    if (!wl_prev_ok(veh->has_steering ? prev_steer : NULL, veh->n_wheels)) {
        return wl_finish(veh, seq, WL_EINVAL); /* checked up front, even for a motion with no segment */
    }
    if (veh->kind != WL_FULLY_STEERED) {
        return wl_finish(veh, seq, WL_EUNSUPPORTED);
    }
    twist[0] = x;
    twist[1] = y;
    twist[2] = WL_C(0.0);
    return wl_finish(veh, seq, wl_append(veh, seq, twist, prev_steer));
}

wl_status_t wl_move(const wl_vehicle_t *veh, wl_real_t x, wl_real_t y, const wl_real_t *prev_steer, void *seq)
{
    const wl_real_t gx[1] = { x }, gy[1] = { y }, x_ref[1] = { veh->x_ref };
    wl_real_t length[1], heading[1], twist[3];
    if (veh->kind == WL_FULLY_STEERED) {
        return wl_crab(veh, x, y, prev_steer, seq);
    }
    if (seq == NULL) {
        return WL_EINVAL;
    }
    wl_seq_init(veh, seq);
    if (!wl_arg_ok(x) || !wl_arg_ok(y)) {
        return wl_finish(veh, seq, WL_EINVAL);
    }
    if (!wl_prev_ok(veh->has_steering ? prev_steer : NULL, veh->n_wheels)) {
        return wl_finish(veh, seq, WL_EINVAL); /* checked up front, even for a motion with no segment */
    }
    wl_map_move_arc(gx, gy, x_ref, length, heading);
    wl_map_arc_twist(length, heading, x_ref, twist);
    return wl_finish(veh, seq, wl_append(veh, seq, twist, prev_steer));
}

wl_status_t wl_move_pose(const wl_vehicle_t *veh, wl_real_t x, wl_real_t y, wl_real_t heading,
    const wl_real_t *prev_steer, void *seq)
{
    const wl_real_t gx[1] = { x }, gy[1] = { y }, gh[1] = { heading };
    wl_real_t twist[3];
    if (veh->kind != WL_FULLY_STEERED) {
#ifndef WL_NO_TWO_ARC
        return wl_two_arc(veh, x, y, heading, prev_steer, seq);
#else
        return WL_EUNSUPPORTED; /* the 2-arc is left out (and <name>_move_pose with it: never called so) */
#endif
    }
    if (seq == NULL) {
        return WL_EINVAL;
    }
    wl_seq_init(veh, seq);
    if (!wl_arg_ok(x) || !wl_arg_ok(y) || !wl_arg_ok(heading)) {
        return wl_finish(veh, seq, WL_EINVAL);
    }
    if (!wl_prev_ok(veh->has_steering ? prev_steer : NULL, veh->n_wheels)) {
        return wl_finish(veh, seq, WL_EINVAL); /* checked up front, even for a motion with no segment */
    }
    wl_map_pose_twist(gx, gy, gh, twist);
    return wl_finish(veh, seq, wl_append(veh, seq, twist, prev_steer));
}

#ifndef WL_NO_TWO_ARC
wl_status_t wl_two_arc(const wl_vehicle_t *veh, wl_real_t x, wl_real_t y, wl_real_t heading,
    const wl_real_t *prev_steer, void *seq)
{
    const wl_real_t x_ref[1] = { veh->x_ref }, goal[3] = { x, y, heading };
    wl_real_t arcs[4], cost = WL_C(0.0);
    wl_status_t st;
    int k;
    if (seq == NULL) {
        return WL_EINVAL;
    }
    wl_seq_init(veh, seq);
    if (!wl_arg_ok(x) || !wl_arg_ok(y) || !wl_arg_ok(heading)) {
        return wl_finish(veh, seq, WL_EINVAL);
    }
    if (!wl_prev_ok(veh->has_steering ? prev_steer : NULL, veh->n_wheels)) {
        return wl_finish(veh, seq, WL_EINVAL); /* checked up front, even for a motion with no segment */
    }
    st = wl_plan2arc(&veh->icr, veh->x_ref, goal, arcs, &cost, NULL);
    for (k = 0; k < 2 && st == WL_OK; k++) {
        const wl_real_t a[1] = { arcs[2 * k + 1] }, h[1] = { arcs[2 * k] };
        wl_real_t twist[3];
        wl_map_arc_twist(a, h, x_ref, twist);
        st = wl_append(veh, seq, twist, prev_steer);
    }
    *wl_seq_cost(&veh->layout, seq) = cost;
    return wl_finish(veh, seq, st);
}
#endif /* WL_NO_TWO_ARC */
#endif /* WL_NO_POSITION */
