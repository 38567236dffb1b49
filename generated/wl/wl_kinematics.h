/* SPDX-License-Identifier: MIT */
/*
 * Part of wlgen's C library, which `wlgen generate` copies into its output's wl/ folder.
 * Firmware may ship this file, changed or not, in source or object form, under terms of
 * its choice and without this notice or any other attribution: the additional permission
 * for generated files in wlgen's LICENSE (wlgen itself is MIT licensed).
 */
/*
 * wl_kinematics.h: the vehicle descriptor and the kinematics every vehicle
 * shares: argument checks, the steer choice, the velocity IK, the motion
 * sequences of the wheel-locomotor design (1-arc, point turn, crab, move, the
 * 2-arc) and their pose bookkeeping.
 *
 * A generated vehicle (<name>.c) defines one const wl_vehicle_t with its
 * tables and its wheel map, and thin wrappers (<name>_arc, ...) that call the
 * functions below; firmware calls the wrappers, whose header documents the
 * contracts.  The velocity IK and the per-wheel steer choice are inline here
 * so that every vehicle's constants fold into them (the fast path).
 */
#ifndef WL_KINEMATICS_H
#define WL_KINEMATICS_H

#include "wl_core.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Where the members of a vehicle's <name>_segment_t and <name>_sequence_t lie (offsetof, sizeof):
 * their per-wheel arrays have the vehicle's exact size, so the library reaches them through this. */
typedef struct {
    unsigned short seg_size, seg_mode, seg_steer, seg_drive, seg_twist, seg_length, seg_heading, seg_icr, seg_icr_valid;
    unsigned short seq_size, seq_count, seq_segment, seq_pose, seq_cost;
} wl_seq_layout_t;

/* A vehicle's wheel map and steer choice: per wheel the steer angle and the signed rolling
 * magnitude for a twist (arguments already checked), *top = max |drive|.  WL_OK or WL_ESTEER_LIMIT. */
typedef wl_status_t (*wl_wheels_fn_t)(const wl_real_t twist[3], const wl_real_t *prev, wl_real_t *steer,
    wl_real_t *drive, wl_real_t *top);

/* Everything the library needs to know about one vehicle (const: lives in flash). */
typedef struct {
    int n_wheels;
    wl_kind_t kind;
    int has_steering; /* 0: no steered wheel; 1: steered wheels, each within [steer_min, steer_max];
                       * WL_OWN_RANGES: some steered wheel has its own steer limits (after odo_p's rows);
                       * WL_STEER_OFFSETS: some wheel has a steering-axis offset (the n offsets, m, follow
                       * odo_p's rows: wl_wheel_offsets); WL_OWN_RANGES_OFFSETS: both (the offsets first) */
    wl_real_t x_ref; /* reference point R = (x_ref, 0) */
    wl_real_t steer_min; /* rad: the vehicle's steer limits (limits.steer) */
    wl_real_t steer_max; /* rad */
    wl_real_t steer_rate; /* rad/s */
    wl_real_t wheel_speed; /* m/s in force (the file's, else the default): velocity commands are scaled to it,
                               * the runtime drives position moves at it */
    wl_real_t wheel_accel; /* m/s^2 */
    wl_real_t steer_threshold; /* rad */
    wl_real_t command_timeout; /* s */
    const wl_real_t *wheel_x; /* m, n_wheels entries */
    const wl_real_t *wheel_y;
    const wl_real_t *odo_p; /* least-squares odometry: 3 rows of 2 n_wheels (row-major); has_steering
                             * WL_STEER_OFFSETS or WL_OWN_RANGES_OFFSETS: then the n_wheels offsets
                             * (wl_wheel_offsets); WL_OWN_RANGES(_OFFSETS): then every wheel's steer limits,
                             * n_wheels minima and n_wheels maxima (wl_wheel_range); the table grows only for
                             * such vehicles */
    const unsigned char *steered; /* n_wheels flags: 1 for a steered wheel (0: its steer angle is always 0) */
    wl_icr_set_t icr;
    wl_wheels_fn_t wheels;
    wl_seq_layout_t layout;
} wl_vehicle_t;

/* has_steering of a vehicle some of whose steered wheels have their own steer limits (wl_vehicle_t), of one
 * with steering-axis offsets, and of one with both. */
#define WL_OWN_RANGES 2
#define WL_STEER_OFFSETS 3
#define WL_OWN_RANGES_OFFSETS 4

/* Some steered wheel of the vehicle has its own steer limits (has_steering WL_OWN_RANGES or
 * WL_OWN_RANGES_OFFSETS). */
WL_INLINE wl_bool_t wl_own_ranges(const wl_vehicle_t *veh)
{
#ifdef WL_NO_OWN_RANGES /* left out (wl_common.h): a vehicle with its own ranges does not compile */
    (void)veh;
    return 0 != 0;
#else
    return veh->has_steering == WL_OWN_RANGES || veh->has_steering == WL_OWN_RANGES_OFFSETS;
#endif
}

/* Wheel i's steer limits [*lo, *hi] (rad): its own (has_steering WL_OWN_RANGES: after odo_p's 6 n_wheels
 * entries, 7 n_wheels with offsets), else the vehicle's [steer_min, steer_max]; a fixed wheel's [0, 0].  O(1), no stack beyond its frame. */
WL_INLINE void wl_wheel_range(const wl_vehicle_t *veh, int i, wl_real_t *lo, wl_real_t *hi)
{
    if (veh->steered[i] == 0u) {
        *lo = WL_C(0.0);
        *hi = WL_C(0.0);
    } else if (wl_own_ranges(veh)) {
        const int at = veh->has_steering == WL_OWN_RANGES_OFFSETS ? 7 * veh->n_wheels : 6 * veh->n_wheels;
        *lo = veh->odo_p[at + i];
        *hi = veh->odo_p[at + veh->n_wheels + i];
    } else {
        *lo = veh->steer_min;
        *hi = veh->steer_max;
    }
}

/* A vehicle with steering-axis offsets (has_steering WL_STEER_OFFSETS or WL_OWN_RANGES_OFFSETS): the contact
 * point of wheel i lies offset[i] from its steering axis (wheel_x[i], wheel_y[i]) along its axle, at steer a at
 * (x, y) + offset (-sin a, cos a).  The offsets of its wheels (n_wheels reals, m; 0 for a wheel without one),
 * or NULL when it has none. */
WL_INLINE const wl_real_t *wl_wheel_offsets(const wl_vehicle_t *veh)
{
#ifdef WL_NO_STEER_OFFSETS /* left out (wl_common.h): a vehicle with offsets does not compile */
    (void)veh;
    return NULL;
#else
    return veh->has_steering == WL_STEER_OFFSETS || veh->has_steering == WL_OWN_RANGES_OFFSETS
        ? veh->odo_p + 6 * veh->n_wheels
        : NULL;
#endif
}

/* A wheel map's drives on a vehicle with steering-axis offsets (inlined into its <name>_wheels): roll[i] (the
 * map's -w offset[i]) added to drive[i] whatever representation the steer choice took, *top = max |drive|. */
WL_INLINE void wl_roll_drives(const wl_real_t *roll, int n, wl_real_t *drive, wl_real_t *top)
{
    wl_real_t t = WL_C(0.0);
    int i;
    for (i = 0; i < n; i++) {
        drive[i] += roll[i];
        t = WL_FABS(drive[i]) > t ? WL_FABS(drive[i]) : t;
    }
    *top = t;
}

/* A vehicle's steer-choice constants, the same for each of its steered wheels: one static const table per
 * vehicle (<name>_steer in <name>.c, from wlgen/emit_c.py), passed by pointer.  The per-wheel functions
 * below are inlined with it (WL_INLINE_WHEEL), so its members fold as literals. */
typedef struct {
    wl_real_t lo, hi; /* rad: the steer limits */
    wl_real_t fast_lo, fast_hi; /* wl_steer_wheel's fast range: [lo - LIMIT_EPS, hi + LIMIT_EPS] within +-FAST_BOUND */
    wl_real_t mid, inner; /* wl_steer_wheel's first test |angle - mid| <= inner (abi.steer_first_tests) */
    wl_real_t prev_mid, prev_inner; /* wl_steer_wheel_prev's first test */
    int clamp; /* [fast_lo, fast_hi] reaches LIMIT_EPS past a limit: clamp a fast-path angle */
    int narrow; /* the limits lie inside (-pi, pi): only a and a -/+ pi can fit */
} wl_steer_limits_t;

/* A vehicle's wheel map as it goes over the wheels (a local of <name>_wheels): the map's outputs per wheel
 * (ang: line-of-travel angle, mag: rolling magnitude), prev_steer (NULL for the per-wheel functions from 0),
 * the outputs steer and drive, slow (a steered wheel rolling no faster has the ICR on its contact point: it is
 * at rest) and top = max |drive| of the wheels so far. */
typedef struct {
    const wl_real_t *ang;
    const wl_real_t *mag;
    const wl_real_t *prev;
    wl_real_t *steer;
    wl_real_t *drive;
    wl_real_t slow;
    wl_real_t top;
} wl_wheels_run_t;

/* One steered wheel as the slow path takes it, by value (in FPU registers where the ABI passes floats so): a,
 * mag its line-of-travel angle and rolling magnitude, slow (a wheel rolling no faster is at rest), p its
 * previous angle (0 from prev_steer NULL). */
typedef struct {
    wl_real_t a, mag, slow, p;
} wl_steer_case_t;

/* The steer limits [lo, hi] (rad), by value: the slow path gets the numbers of the vehicle's wl_steer_limits_t,
 * not the table, so the table folds away. */
typedef struct {
    wl_real_t lo, hi;
} wl_steer_range_t;

/* The rare cases of one steered wheel (the per-wheel functions' slow path), out of line.  At rest (mag <=
 * slow): the ICR is on (or at rounding distance from) the contact point, so the wheel keeps p clamped into the
 * limits and drives the tiny projection mag cos(a - p).  Rolling: of the representations a + k pi (drive
 * negated for odd k) inside [lo, hi] (LIMIT_EPS slack, clamped), the nearest to p, ties within TIE_EPS to
 * forward drive (Python: wlgen.motion.steer_pick); narrow: the limits lie inside (-pi, pi), so only a and
 * a -/+ pi can fit.  *top becomes max(*top, |*drive|).  WL_ESTEER_LIMIT when none fits (steer, drive, top
 * untouched). */
WL_CHECK_RESULT wl_status_t wl_steer_other(wl_steer_case_t c, wl_steer_range_t r, int narrow, wl_real_t *steer,
    wl_real_t *drive, wl_real_t *top);

/* wl_steer_other with the table's numbers; run->top becomes max(run->top, |*drive|). */
WL_CHECK_RESULT WL_INLINE wl_status_t wl_steer_slow(const wl_steer_limits_t *lim, wl_wheels_run_t *run,
    const wl_steer_case_t *c, wl_real_t *steer, wl_real_t *drive)
{
    const wl_steer_range_t r = { lim->lo, lim->hi };
    wl_real_t top = run->top; /* a local, so that run itself does not escape (-O2 keeps it in registers) */
    const wl_status_t st = wl_steer_other(*c, r, lim->narrow, steer, drive, &top);
    run->top = top;
    return st;
}

/*
 * Steered wheel i of a vehicle's wheel map (a = run->ang[i], mag = run->mag[i] in; run->steer[i],
 * run->drive[i] out) from a previous angle of 0 (prev_steer NULL), inlined per wheel with the vehicle's
 * constants.  At -Os it is wl_steer_wheel_prev with run->prev NULL read as 0: one out-of-line copy of the
 * steer choice per vehicle, not two.  The fast paths: the wheel rolls and a itself, or its
 * flip a -/+ pi (drive negated), lies in [fast_lo, fast_hi] (inside the limits, |angle| <=
 * FAST_BOUND < (pi - TIE_EPS - 2 LIMIT_EPS) / 2): that one is then nearer 0 than any other
 * representation.  clamp: [fast_lo, fast_hi] reaches LIMIT_EPS past a limit.  Everything else is
 * wl_steer_other.  run->top becomes max(run->top, |drive|).  mid, inner: the first test |angle - mid| <= inner
 * (one compare for a range, abi.inner_range) passes only for an angle inside both [lo, hi] and the fast
 * range (narrow limits: inside [lo, hi] with its flip outside, abi.unique_range), so that angle is the
 * choice as is, without the two-sided tests and the clamp below.
 */
WL_CHECK_RESULT WL_INLINE_WHEEL wl_status_t wl_steer_wheel_prev(const wl_steer_limits_t *lim, wl_wheels_run_t *run,
    int i);

WL_CHECK_RESULT WL_INLINE_WHEEL wl_status_t wl_steer_wheel(const wl_steer_limits_t *lim, wl_wheels_run_t *run, int i)
{
#if defined(__OPTIMIZE_SIZE__)
    /* -Os: the one out-of-line copy of wl_steer_wheel_prev, which reads run->prev NULL as a previous angle of 0
     * (its fast tests are exact for any previous angle, so the choice is the same, bit for bit). */
    return wl_steer_wheel_prev(lim, run, i);
#else
    const wl_real_t a = run->ang[i], mag = run->mag[i];
    wl_real_t *const steer = &run->steer[i], *const drive = &run->drive[i];
    if (mag > run->slow) { /* mag = sqrt(...) >= 0 for a steered wheel */
        wl_real_t flip;
        if (WL_FABS(a - lim->mid) <= lim->inner) {
            *steer = a;
            *drive = mag;
            run->top = mag > run->top ? mag : run->top;
            return WL_OK;
        }
        flip = a > WL_C(0.0) ? a - WL_PI : a + WL_PI;
        if (WL_FABS(flip - lim->mid) <= lim->inner) {
            *steer = flip;
            *drive = -mag;
            run->top = mag > run->top ? mag : run->top;
            return WL_OK;
        }
        if (a >= lim->fast_lo && a <= lim->fast_hi) {
            *steer = lim->clamp ? (a < lim->lo ? lim->lo : (a > lim->hi ? lim->hi : a)) : a;
            *drive = mag;
            run->top = mag > run->top ? mag : run->top;
            return WL_OK;
        }
        if (flip >= lim->fast_lo && flip <= lim->fast_hi) {
            *steer = lim->clamp ? (flip < lim->lo ? lim->lo : (flip > lim->hi ? lim->hi : flip)) : flip;
            *drive = -mag;
            run->top = mag > run->top ? mag : run->top;
            return WL_OK;
        }
    }
    {
        const wl_steer_case_t c = { a, mag, run->slow, WL_C(0.0) };
        return wl_steer_slow(lim, run, &c, steer, drive);
    }
#endif
}

/* The steer choice of one steered wheel from its previous angle p (prev_steer not NULL; unrolled per
 * wheel in each vehicle's wheels function).  A rolling wheel: a when it is inside the limits and
 * within FAST_NEAR of p (then it is the nearest representation: FAST_NEAR < pi/2); else with narrow
 * limits wl_steer_pick's choice between a and its flip, inline; with wider limits the flip when it
 * is inside and within FAST_NEAR of p, else (and for a wheel at rest) wl_steer_other.
 * run->top becomes max(run->top, |drive|).  WL_OK or WL_ESTEER_LIMIT.  prev_mid, prev_inner: as mid, inner in
 * wl_steer_wheel, for [lo, hi] (narrow limits: for the angles whose flip is outside them, abi.unique_range):
 * a (or its flip) passing |angle - prev_mid| <= prev_inner, and within FAST_NEAR of p unless narrow, is the
 * choice, no further tests. */
WL_CHECK_RESULT WL_INLINE_WHEEL wl_status_t wl_steer_wheel_prev(const wl_steer_limits_t *lim, wl_wheels_run_t *run,
    int i)
{
#if defined(__OPTIMIZE_SIZE__)
    const wl_real_t p = run->prev != NULL ? run->prev[i] : WL_C(0.0); /* -Os: wl_steer_wheel's copy too */
#else
    const wl_real_t p = run->prev[i];
#endif
    const wl_real_t a = run->ang[i], mag = run->mag[i], lo = lim->lo, hi = lim->hi;
    wl_real_t *const steer = &run->steer[i], *const drive = &run->drive[i];
    const int narrow = lim->narrow;
    if (mag > run->slow) {
        const wl_real_t flip = a > WL_C(0.0) ? a - WL_PI : a + WL_PI;
        /* the fast tests.  narrow: [mid - inner, mid + inner] holds only angles whose flip is outside the
         * limits (abi.unique_range), so such an angle is the only candidate, whatever p is.  Otherwise: the
         * angle and its flip are pi apart, so at most one is within FAST_NEAR < pi/2 of p, and then it is
         * the one every rule below would choose. */
        if (WL_FABS(a - lim->prev_mid) <= lim->prev_inner && ((narrow != 0) || WL_FABS(a - p) <= WL_FAST_NEAR)) {
            *steer = a;
            *drive = mag;
            run->top = mag > run->top ? mag : run->top;
            return WL_OK;
        }
        if (WL_FABS(flip - lim->prev_mid) <= lim->prev_inner && ((narrow != 0) || WL_FABS(flip - p) <= WL_FAST_NEAR)) {
            *steer = flip;
            *drive = -mag;
            run->top = mag > run->top ? mag : run->top;
            return WL_OK;
        }
        const wl_bool_t ok0 = a >= lo - WL_LIMIT_EPS && a <= hi + WL_LIMIT_EPS;
        if (ok0 && WL_FABS(a - p) <= WL_FAST_NEAR) {
            *steer = a < lo ? lo : (a > hi ? hi : a);
            *drive = mag;
            run->top = mag > run->top ? mag : run->top;
            return WL_OK;
        }
        if (narrow != 0) { /* wl_steer_pick's choice between a and its flip, inline */
            const wl_bool_t ok1 = flip >= lo - WL_LIMIT_EPS && flip <= hi + WL_LIMIT_EPS;
            const wl_real_t c0 = a < lo ? lo : (a > hi ? hi : a), c1 = flip < lo ? lo : (flip > hi ? hi : flip);
            run->top = mag > run->top ? mag : run->top;
            if (ok0 && (!ok1 || WL_FABS(c0 - p) <= WL_FABS(c1 - p) + WL_TIE_EPS)) {
                *steer = c0;
                *drive = mag;
                return WL_OK;
            }
            *steer = c1;
            *drive = -mag;
            return ok1 ? WL_OK : WL_ESTEER_LIMIT;
        }
        if (flip >= lo - WL_LIMIT_EPS && flip <= hi + WL_LIMIT_EPS && WL_FABS(flip - p) <= WL_FAST_NEAR) {
            *steer = flip < lo ? lo : (flip > hi ? hi : flip);
            *drive = -mag;
            run->top = mag > run->top ? mag : run->top;
            return WL_OK;
        }
    }
    {
        const wl_steer_case_t c = { a, mag, run->slow, p };
        return wl_steer_slow(lim, run, &c, steer, drive);
    }
}

/* A fixed wheel: steer 0, drive its signed x velocity. */
WL_INLINE void wl_fixed_wheel(wl_wheels_run_t *run, int i)
{
    const wl_real_t mag = run->mag[i];
    run->steer[i] = WL_C(0.0);
    run->drive[i] = mag;
    /* run->top on the left: from top = 0 (the first wheel) the compare folds, as |mag| >= 0 */
    run->top = run->top > WL_FABS(mag) ? run->top : WL_FABS(mag);
}

/* The velocity map of a vehicle: (v, crab, w) -> twist at the origin. */
typedef void (*wl_velocity_twist_fn_t)(const wl_real_t *v, const wl_real_t *crab, const wl_real_t *w, wl_real_t *twist);

/*
 * Saturation of a velocity twist the steer limits do not admit (WL_ESTEER_LIMIT from the wheel map):
 * partially steered: the speed of R kept, the curvature w / v clamped to the nearest admissible one
 * (the curvatures of the admissible ICR set's endpoints, or 0: straight; v = 0: the point turn becomes
 * standing still); fully steered: the velocity of the origin kept and the yaw rate scaled by the
 * largest fraction in [0, 1] that the limits admit (WL_SAT_STEPS bisection steps, wl_abi.h), or, where even the
 * pure translation is not admitted, its direction turned to the nearest the limits allow and no yaw.  A fully
 * steered vehicle whose wheels have their own limits (has_steering WL_OWN_RANGES) is saturated by
 * wl_velocity_saturate_own instead (wl_wheel_cmd_inline calls the one that applies).
 * twist is replaced; steer, drive, *top as from the wheel map.  Python: PythonBackend._saturate.
 */
WL_CHECK_RESULT wl_status_t wl_velocity_saturate(const wl_vehicle_t *veh, wl_real_t twist[3], const wl_real_t *prev,
    wl_real_t *steer, wl_real_t *drive, wl_real_t *top);

/*
 * wl_velocity_saturate of a fully steered vehicle whose wheels have their own limits (WL_OWN_RANGES), each wheel
 * within its own: the yaw rate scaled by the largest admitted fraction (the pieces of [0, 1] between the fractions
 * where a wheel meets an end of its range, from the top, the first admitted one bisected, WL_SAT_STEPS steps), or
 * the translation turned to the nearest direction every wheel admits, itself or flipped.  Work: at most
 * 2 n_wheels + 1 + WL_SAT_STEPS + 2 wheel maps and O(n_wheels^2) sincos and compares; its own frame on top of the
 * wheel map's stack.  Python: PythonBackend._saturate.
 */
WL_CHECK_RESULT wl_status_t wl_velocity_saturate_own(const wl_vehicle_t *veh, wl_real_t twist[3], const wl_real_t *prev,
    wl_real_t *steer, wl_real_t *drive, wl_real_t *top);

/* A vehicle's velocity IK constants: one static const table per vehicle (<name>_velocity_ik in <name>.c),
 * passed by pointer to the inlined wl_velocity_inline, so its members fold as constants. */
typedef struct {
    int n; /* wheels */
    int crab_ok; /* a crab velocity is allowed (fully steered) */
    wl_real_t speed_max; /* m/s: the wheel speed limit commands are scaled to, or 0 */
    wl_velocity_twist_fn_t velocity_twist; /* the vehicle's velocity map */
    wl_wheels_fn_t wheels; /* the vehicle's wheel map and steer choice */
    const wl_vehicle_t *saturate; /* the vehicle, to saturate a command the steer limits do not admit;
                                            * NULL: refuse it */
    wl_real_t x_ref; /* m: the reference line x = x_ref, where a vehicle not fully steered has its ICRs */
    int refuse; /* control.velocity_limit: refuse (a command the vehicle cannot follow is refused, not saturated) */
} wl_velocity_ik_t;

/* Where the velocity IK writes: the members of a vehicle's <name>_wheel_cmd_t (n steer angles, n speeds,
 * the scale, the twist, the limited flag). */
typedef struct {
    wl_real_t *steer;
    wl_real_t *speed;
    wl_real_t *scale;
    wl_real_t *twist;
    int *limited;
} wl_wheel_cmd_ref_t;

/*
 * The velocity IK once the twist at the origin is known (st: WL_OK; WL_ESTEER_LIMIT, a twist known not to be
 * followed as it is; or the arguments' refusal): the wheel map and steer choice (ik->saturate: the vehicle, to
 * saturate a command the steer limits do not admit; NULL: refuse it), then one scale for the wheel speed limit.  On failure every output is zeroed.
 * twist is overwritten by the saturation.  Python: wlgen.backends.motion.PythonBackend._wheel_command.
 */
WL_CHECK_RESULT WL_INLINE wl_status_t wl_wheel_cmd_inline(const wl_velocity_ik_t *ik, wl_status_t st,
    wl_real_t twist[3], const wl_real_t *prev, const wl_wheel_cmd_ref_t *out)
{
    wl_real_t top = WL_C(0.0);
    wl_real_t *const steer = out->steer, *const speed = out->speed;
    int i;
    if (st == WL_OK) {
        st = ik->wheels(twist, prev, steer, speed, &top);
    }
    *out->limited = 0;
    if (st == WL_ESTEER_LIMIT && ik->saturate != NULL) {
        /* a fully steered vehicle whose wheels have their own limits: its own saturation (one of the two is
         * called, so the deeper of them bounds the stack) */
        st = wl_own_ranges(ik->saturate) && ik->saturate->kind == WL_FULLY_STEERED
            ? wl_velocity_saturate_own(ik->saturate, twist, prev, steer, speed, &top)
            : wl_velocity_saturate(ik->saturate, twist, prev, steer, speed, &top);
        *out->limited = 1;
    }
    if (st != WL_OK) {
        *out->limited = 0;
        *out->scale = WL_C(0.0);
        for (i = 0; i < ik->n; i++) {
            steer[i] = WL_C(0.0);
            speed[i] = WL_C(0.0);
        }
        for (i = 0; i < 3; i++) {
            out->twist[i] = WL_C(0.0);
        }
        return st;
    }
    if (ik->speed_max > WL_C(0.0) && top > ik->speed_max) {
        const wl_real_t sc = ik->speed_max / top;
        for (i = 0; i < ik->n; i++) {
            speed[i] *= sc;
        }
        for (i = 0; i < 3; i++) {
            out->twist[i] = twist[i] * sc;
        }
        *out->scale = sc;
    } else {
        for (i = 0; i < 3; i++) {
            out->twist[i] = twist[i];
        }
        *out->scale = WL_C(1.0);
    }
    return WL_OK;
}

/*
 * The velocity IK, inlined into each vehicle's <name>_velocity with its constants (ik: n wheels,
 * crab allowed, wheel speed limit or 0, its maps, the saturation): arguments checked, the twist from the
 * velocity map, then wl_wheel_cmd_inline.  Python: wlgen.backends.motion.PythonBackend.velocity.
 */
WL_CHECK_RESULT WL_INLINE wl_status_t wl_velocity_inline(const wl_velocity_ik_t *ik, wl_real_t v, wl_real_t w,
    wl_real_t crab, const wl_real_t *prev, const wl_wheel_cmd_ref_t *out)
{
    const wl_real_t cmd_v[1] = { v }, cmd_w[1] = { w }, cmd_crab[1] = { crab };
    wl_real_t twist[3] = { WL_C(0.0), WL_C(0.0), WL_C(0.0) };
    wl_status_t st = WL_EINVAL;
    if (wl_arg_ok(v) && wl_arg_ok(w) && wl_prev_ok(prev, ik->n)) {
        /* crab: checked like v and w where it is allowed; elsewhere only +-0 is (one integer test of its
         * magnitude's bits, which wl_arg_ok passes too), any other crab refused: WL_EINVAL when wl_arg_ok
         * fails it, else WL_EUNSUPPORTED */
        if (((ik->crab_ok != 0) && (wl_arg_ok(crab) != 0))
            || ((ik->crab_ok == 0) && (WL_ABS_BITS(crab) == WL_ABS_BITS(WL_C(0.0))))) {
            ik->velocity_twist(cmd_v, cmd_crab, cmd_w, twist);
            st = WL_OK;
        } else if (wl_arg_ok(crab) != 0) {
            st = WL_EUNSUPPORTED;
        } else {
            st = WL_EINVAL;
        }
    }
    return wl_wheel_cmd_inline(ik, st, twist, prev, out);
}

/*
 * A twist (vx, vy, wz) of the body frame at the vehicle file's origin (x forward, y left, yaw counter-clockwise:
 * REP 103), inlined into each vehicle's <name>_twist: arguments checked, the lateral velocity at R checked
 * for a vehicle that is not fully steered, then wl_wheel_cmd_inline (a twist no admissible ICR gives is saturated
 * or refused as a velocity command is).
 * Python: wlgen.backends.motion.PythonBackend.twist.
 */
WL_CHECK_RESULT WL_INLINE wl_status_t wl_twist_inline(const wl_velocity_ik_t *ik, wl_real_t vx, wl_real_t vy,
    wl_real_t wz, const wl_real_t *prev, const wl_wheel_cmd_ref_t *out)
{
    wl_real_t twist[3];
    wl_status_t st = WL_EINVAL;
    int projected = 0;
    twist[0] = vx;
    twist[1] = vy;
    twist[2] = wz;
    if (wl_arg_ok(vx) && wl_arg_ok(vy) && wl_arg_ok(wz) && wl_prev_ok(prev, ik->n)) {
        st = WL_OK;
        if (ik->crab_ok == 0) {
            /* Not fully steered: the ICR on the reference line, i.e. R moving along the body's x axis.  R's
             * direction of travel within WL_LIMIT_EPS rad of it counts as on it (rounding: snapped); farther
             * off, no ICR the vehicle has gives the twist: its sideways part at R dropped (saturated, as a
             * velocity command's curvature is) or the twist refused. */
            const wl_real_t at_r = wz * ik->x_ref;
            const wl_bool_t on_line = WL_FABS(vy + at_r) <= WL_LIMIT_EPS * (WL_FABS(vx) + WL_FABS(vy) + WL_FABS(at_r));
            twist[1] = -at_r;
            if (!on_line) {
                projected = 1;
                st = ik->refuse != 0 ? WL_ESTEER_LIMIT : WL_OK;
            }
        }
    }
    st = wl_wheel_cmd_inline(ik, st, twist, prev, out);
    if (st == WL_OK && projected != 0) {
        *out->limited = 1;
    }
    return st;
}

/* Measured wheel motions, the forward kinematics' input: per wheel the steer angle (rad) and the distance
 * rolled (m) or speed (m/s); cs: NULL, or (cos, sin) of every steer angle, cs[2 i], cs[2 i + 1] (the runtime
 * keeps them while the angles do not change); yaw: NULL, or a measured heading change (a gyro's). */
typedef struct {
    const wl_real_t *steer;
    const wl_real_t *cs;
    const wl_real_t *drive;
    const wl_real_t *yaw;
} wl_wheel_motion_t;

/* wl_fit_twist on a vehicle with steering-axis offsets (u not used): the contact points move with the angles,
 * (x_i, y_i) + offset_i (-sin a_i, cos a_i), so the fit is the rigid-body least squares of the velocities u_i =
 * drive_i (cos a_i, sin a_i) at those points: w from the motions about their centroid (or *mo->yaw), then the mean
 * velocity carried to the origin; the residuals at the contact points.  Work O(n), one division, and with mo->cs
 * NULL three sin/cos per wheel. */
void wl_fit_offsets(const wl_vehicle_t *veh, const wl_wheel_motion_t *mo, wl_real_t twist[3], wl_real_t *residual,
    wl_real_t *sum_sq);

/* wl_fit_twist on a vehicle without steering-axis offsets: the fixed pseudo-inverse P. */
WL_INLINE void wl_fit_fixed(const wl_vehicle_t *veh, const wl_wheel_motion_t *mo, wl_real_t *u, wl_real_t twist[3],
    wl_real_t *residual, wl_real_t *sum_sq)
{
    const wl_real_t *steer = mo->steer, *cs = mo->cs, *drive = mo->drive, *yaw = mo->yaw;
    const int n = veh->n_wheels, m = 2 * n;
    const wl_bool_t skid = veh->kind == WL_SKID_STEERED;
    const wl_real_t *P0 = veh->odo_p, *P1 = P0 + m, *P2 = P1 + m;
    const wl_real_t *wx = veh->wheel_x, *wy = veh->wheel_y;
    wl_real_t t0 = WL_C(0.0), t1 = WL_C(0.0), t2 = WL_C(0.0), res = WL_C(0.0);
    int i;
    for (i = 0; i < n; i++) {
        wl_real_t c, s, ux, uy;
        if (cs != NULL) {
            c = cs[2 * i];
            s = cs[2 * i + 1];
        } else {
            WL_SINCOS(steer[i], &s, &c);
        }
        ux = drive[i] * c;
        uy = drive[i] * s;
        u[2 * i] = ux;
        u[2 * i + 1] = uy;
        t0 += P0[2 * i] * ux;
        t0 += P0[2 * i + 1] * uy;
        t1 += P1[2 * i] * ux;
        t1 += P1[2 * i + 1] * uy;
        t2 += P2[2 * i] * ux;
        t2 += P2[2 * i + 1] * uy;
    }
    if (yaw != NULL) {
        /* w given: vx, vy the least squares of the wheels with that w (the mean of their implied values). */
        t2 = *yaw;
        t0 = WL_C(0.0);
        t1 = WL_C(0.0);
        for (i = 0; i < n; i++) {
            t0 += u[2 * i] + t2 * wy[i];
            t1 += u[2 * i + 1] - t2 * wx[i];
        }
        t0 /= (wl_real_t)n;
        t1 = skid ? WL_C(0.0) : t1 / (wl_real_t)n;
    }
    for (i = 0; i < n; i++) {
        const wl_real_t ex = u[2 * i] - (t0 - t2 * wy[i]);
        const wl_real_t ey = skid ? WL_C(0.0) : u[2 * i + 1] - (t1 + t2 * wx[i]);
        const wl_real_t e2 = ex * ex + ey * ey;
        res += e2;
        if (residual != NULL) {
            residual[i] = WL_SQRT(e2);
        }
    }
    twist[0] = t0;
    twist[1] = t1;
    twist[2] = t2;
    *sum_sq = res;
}

/*
 * Forward kinematics: the least-squares body twist (vx, vy, w) at the origin of wheel motions, and per
 * wheel the norm of its rolling vector minus the fitted rigid motion at its contact point.  u_i =
 * drive_i (cos steer_i, sin steer_i); twist = P u with P the descriptor's pseudo-inverse (with steering-axis offsets:
 * wl_fit_offsets).  Skid steered:
 * only the longitudinal components (the model does not describe the lateral scrub): vy = 0 and the
 * residual is longitudinal.  yaw (may be NULL): a measured heading change (gyro) that replaces the fitted
 * w, vx and vy then refitted for it.  u: scratch of 2 n reals; drive may be its second half (u + n):
 * u[2 i] and u[2 i + 1] are written after drive[i] is read, and never over a drive[j] still to be read.
 * residual may be NULL; *sum_sq = the sum of the squared residuals.  The wheel motions: mo (wl_wheel_motion_t).
 */
WL_INLINE void wl_fit_twist(const wl_vehicle_t *veh, const wl_wheel_motion_t *mo, wl_real_t *u, wl_real_t twist[3],
    wl_real_t *residual, wl_real_t *sum_sq)
{
    if (wl_wheel_offsets(veh) != NULL) {
        wl_fit_offsets(veh, mo, twist, residual, sum_sq); /* u not needed */
    } else {
        wl_fit_fixed(veh, mo, u, twist, residual, sum_sq);
    }
}

/* Forward kinematics with argument checks (see <name>_wheels_to_twist); outputs zeroed on failure. */
WL_CHECK_RESULT wl_status_t wl_wheels_to_twist(const wl_vehicle_t *veh, const wl_real_t *steer, const wl_real_t *drive,
    wl_real_t twist[3], wl_real_t *residual);

/* Odometry over one interval: pose <- pose * exp(twist of the wheel motions m; m->cs is not read, m->yaw as in
 * wl_fit_twist) (see <name>_odometry_step); pose unchanged and outputs zeroed on failure. */
WL_CHECK_RESULT wl_status_t wl_odometry_step(const wl_vehicle_t *veh, wl_real_t pose[3], const wl_wheel_motion_t *m,
    wl_real_t twist[3], wl_real_t *residual);

/* Covariance of the least-squares twist (row-major 3 x 3, vx, vy, w) of wheel motions whose rolling vectors are
 * u (2 n reals, u_i = d_i (cos a_i, sin a_i)), under the encoder noise model of the vehicle file's odometry:
 * section: wheel i's measured rolling distance d_i + wheel_noise |d_i| n_i and, steered wheels only, its steer
 * angle a_i + steer_noise m_i, n_i and m_i independent standard normal.  Linearised: the measured u_i moves by
 * wheel_noise |d_i| n_i along u_i / |u_i| and by d_i steer_noise m_i perpendicular to it, so the twist's
 * covariance is the sum over the wheels of (wheel_noise P_i u_i)(...)^T + (steer_noise P_i u_i^perp)(...)^T,
 * P_i the wheel's two columns of the fit's linear map: the pseudo-inverse veh->odo_p, or with gyro != 0 the
 * fit with the yaw given (vx, vy the wheels' mean, w exact: the gyro's own noise is not modelled). */
void wl_twist_cov(const wl_vehicle_t *veh, const wl_real_t *u, int gyro, wl_real_t wheel_noise, wl_real_t steer_noise,
    wl_real_t cov[9]);

/* wl_twist_cov of measured steer angles and drive distances (see <name>_wheels_to_twist_cov), with argument
 * checks; cov zeroed on failure. */
WL_CHECK_RESULT wl_status_t wl_wheels_to_twist_cov(const wl_vehicle_t *veh, const wl_real_t *steer,
    const wl_real_t *drive, wl_real_t wheel_noise, wl_real_t steer_noise, wl_real_t cov[9]);

/* The segment mode of a constant twist (Python: wlgen.motion.segment_mode). */
wl_mode_t wl_segment_mode(const wl_real_t twist[3], wl_real_t x_ref);

/* The wheel map with argument checks; zeroed outputs on failure.  See <name>_twist_to_wheels. */
WL_CHECK_RESULT wl_status_t wl_twist_to_wheels(const wl_vehicle_t *veh, const wl_real_t twist[3],
    const wl_real_t *prev_steer, wl_real_t *steer, wl_real_t *drive);

/* exp(twist) with argument checks.  See <name>_twist_pose. */
WL_CHECK_RESULT wl_status_t wl_twist_pose(const wl_real_t twist[3], wl_real_t pose[3]);

/* Pose composition a then b (b in a's frame), heading wrapped: the library's one SE(2) composition. */
void wl_pose_compose(const wl_real_t a[3], const wl_real_t b[3], wl_real_t out[3]);

/* Motion sequences into a vehicle's <name>_sequence_t (seq, laid out as veh->layout says).
 * Contracts: the vehicle header (<name>_arc, ...).  Left out with WL_NO_POSITION; wl_two_arc with WL_NO_TWO_ARC
 * (wl_common.h), and then wl_move_pose answers WL_EUNSUPPORTED on a vehicle that is not fully steered. */
#ifndef WL_NO_POSITION
WL_CHECK_RESULT wl_status_t wl_arc(const wl_vehicle_t *veh, wl_real_t length, wl_real_t heading,
    const wl_real_t *prev_steer, void *seq);
WL_CHECK_RESULT wl_status_t wl_crab(const wl_vehicle_t *veh, wl_real_t x, wl_real_t y, const wl_real_t *prev_steer,
    void *seq);
WL_CHECK_RESULT wl_status_t wl_move(const wl_vehicle_t *veh, wl_real_t x, wl_real_t y, const wl_real_t *prev_steer,
    void *seq);
WL_CHECK_RESULT wl_status_t wl_move_pose(const wl_vehicle_t *veh, wl_real_t x, wl_real_t y, wl_real_t heading,
    const wl_real_t *prev_steer, void *seq);
#endif
#ifndef WL_NO_TWO_ARC
WL_CHECK_RESULT wl_status_t wl_two_arc(const wl_vehicle_t *veh, wl_real_t x, wl_real_t y, wl_real_t heading,
    const wl_real_t *prev_steer, void *seq);
#endif

/* Members of segment s of a sequence (the runtime reads sequences through these too). */
typedef struct {
    wl_mode_t *mode;
    wl_real_t *steer;
    wl_real_t *drive;
    wl_real_t *twist;
    wl_real_t *length;
    wl_real_t *heading;
    wl_real_t *icr;
    int *icr_valid;
} wl_segment_ref_t;

/* seg: a <name>_segment_t (inside a sequence, or alone). */
WL_INLINE wl_segment_ref_t wl_segment_ref(const wl_seq_layout_t *layout, void *seg)
{
    unsigned char *b = (unsigned char *)seg;
    wl_segment_ref_t r;
    r.mode = (wl_mode_t *)(void *)(b + layout->seg_mode);
    r.steer = (wl_real_t *)(void *)(b + layout->seg_steer);
    r.drive = (wl_real_t *)(void *)(b + layout->seg_drive);
    r.twist = (wl_real_t *)(void *)(b + layout->seg_twist);
    r.length = (wl_real_t *)(void *)(b + layout->seg_length);
    r.heading = (wl_real_t *)(void *)(b + layout->seg_heading);
    r.icr = (wl_real_t *)(void *)(b + layout->seg_icr);
    r.icr_valid = (int *)(void *)(b + layout->seg_icr_valid);
    return r;
}

/* Segment s of a <name>_sequence_t. */
WL_INLINE void *wl_sequence_segment(const wl_seq_layout_t *layout, void *seq, unsigned s)
{
    return (unsigned char *)seq + layout->seq_segment + (size_t)s * layout->seg_size;
}

WL_INLINE unsigned *wl_sequence_count(const wl_seq_layout_t *layout, void *seq)
{
    return (unsigned *)(void *)((unsigned char *)seq + layout->seq_count);
}

#ifdef __cplusplus
}
#endif

#endif /* WL_KINEMATICS_H */
