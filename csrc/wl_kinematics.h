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

#include "wl_common.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The ICR offsets rho (from R, on the reference line) that every steered wheel can follow:
 * n closed intervals [lo, hi] in increasing order (lo_fin / hi_fin 0: unbounded), and the
 * n_end finite endpoints in order (a single-point interval counts once). */
typedef struct {
    int n;
    const wl_real_t *lo;
    const wl_real_t *hi;
    const unsigned char *lo_fin;
    const unsigned char *hi_fin;
    int n_end;
    const wl_real_t *ends;
} wl_icr_set_t;

/* Where the members of a vehicle's <name>_segment_t and <name>_sequence_t lie (offsetof, sizeof):
 * their per-wheel arrays have the vehicle's exact size, so the library reaches them through this. */
typedef struct {
    unsigned short seg_size, seg_mode, seg_steer, seg_drive, seg_twist, seg_length, seg_heading, seg_icr,
        seg_icr_valid;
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
    int has_steering;
    wl_real_t x_ref;          /* reference point R = (x_ref, 0) */
    wl_real_t steer_min;      /* rad */
    wl_real_t steer_max;      /* rad */
    wl_real_t steer_rate;     /* rad/s */
    wl_real_t wheel_speed;    /* m/s in force (the file's, else the default): velocity commands are scaled to it,
                               * the runtime drives position moves at it */
    wl_real_t wheel_accel;    /* m/s^2 */
    wl_real_t steer_threshold; /* rad */
    wl_real_t command_timeout; /* s */
    const wl_real_t *wheel_x;  /* m, n_wheels entries */
    const wl_real_t *wheel_y;
    const wl_real_t *odo_p;    /* least-squares odometry: 3 rows of 2 n_wheels (row-major) */
    const unsigned char *steered; /* n_wheels flags: 1 for a steered wheel (0: its steer angle is always 0) */
    wl_icr_set_t icr;
    wl_wheels_fn_t wheels;
    wl_seq_layout_t layout;
} wl_vehicle_t;

/* False for NaN and +/-inf too (every comparison with NaN is false). */
WL_INLINE int wl_arg_ok(wl_real_t x)
{
    return WL_FABS(x) <= WL_INPUT_MAX;
}

/* prev_steer NULL, or n finite angles with |angle| <= WL_PREV_MAX: each magnitude as bits (NaN above
 * infinity) against the bound's, one integer compare per angle. */
WL_INLINE int wl_prev_ok(const wl_real_t *prev, int n)
{
    int i;
    if (prev == NULL) {
        return 1;
    }
    for (i = 0; i < n; i++) {
        if (WL_ABS_BITS(prev[i]) > WL_ABS_BITS(WL_PREV_MAX)) {
            return 0;
        }
    }
    return 1;
}

/* The steer choice of one steered wheel on the slow path: of the representations a + k pi
 * (drive negated for odd k) inside [lo, hi] (LIMIT_EPS slack, clamped), the nearest to p, ties
 * within TIE_EPS to forward drive.  narrow: the limits lie inside (-pi, pi), so only a and
 * a -/+ pi can fit.  WL_ESTEER_LIMIT when none fits.  Python: wlgen.motion.steer_pick. */
wl_status_t wl_steer_pick(wl_real_t a, wl_real_t mag, wl_real_t p, wl_real_t lo, wl_real_t hi, int narrow,
    wl_real_t *steer, wl_real_t *drive);

/* The rare cases of one steered wheel, out of line: a wheel rolling no faster than `slow` has
 * the ICR on its contact point and keeps p (driving the tiny projection mag cos(a - p));
 * otherwise wl_steer_pick.  *top becomes max(*top, |drive|). */
wl_status_t wl_steer_other(wl_real_t a, wl_real_t mag, wl_real_t slow, wl_real_t p, wl_real_t lo, wl_real_t hi,
    int narrow, wl_real_t *steer, wl_real_t *drive, wl_real_t *top);

/*
 * One steered wheel of a vehicle's wheel map from a previous angle of 0 (prev_steer NULL), inlined
 * per wheel with the vehicle's constants.  The fast paths: the wheel rolls and a itself, or its
 * flip a -/+ pi (drive negated), lies in [fast_lo, fast_hi] (inside the limits, |angle| <=
 * FAST_BOUND < (pi - TIE_EPS - 2 LIMIT_EPS) / 2): that one is then nearer 0 than any other
 * representation.  clamp: [fast_lo, fast_hi] reaches LIMIT_EPS past a limit.  Everything else is
 * wl_steer_other.  *top becomes max(*top, |drive|).  mid, inner: the first test |angle - mid| <= inner
 * (one compare for a range, abi.inner_range) passes only for an angle inside both [lo, hi] and the fast
 * range (narrow limits: inside [lo, hi] with its flip outside, abi.unique_range), so that angle is the
 * choice as is, without the two-sided tests and the clamp below.
 */
WL_INLINE_WHEEL wl_status_t wl_steer_wheel(wl_real_t a, wl_real_t mag, wl_real_t slow, wl_real_t lo, wl_real_t hi,
    wl_real_t fast_lo, wl_real_t fast_hi, int clamp, wl_real_t mid, wl_real_t inner, int narrow, wl_real_t *steer,
    wl_real_t *drive, wl_real_t *top)
{
    if (mag > slow) { /* mag = sqrt(...) >= 0 for a steered wheel */
        wl_real_t flip;
        if (WL_FABS(a - mid) <= inner) {
            *steer = a;
            *drive = mag;
            *top = mag > *top ? mag : *top;
            return WL_OK;
        }
        flip = a > WL_C(0.0) ? a - WL_PI : a + WL_PI;
        if (WL_FABS(flip - mid) <= inner) {
            *steer = flip;
            *drive = -mag;
            *top = mag > *top ? mag : *top;
            return WL_OK;
        }
        if (a >= fast_lo && a <= fast_hi) {
            *steer = clamp ? (a < lo ? lo : (a > hi ? hi : a)) : a;
            *drive = mag;
            *top = mag > *top ? mag : *top;
            return WL_OK;
        }
        if (flip >= fast_lo && flip <= fast_hi) {
            *steer = clamp ? (flip < lo ? lo : (flip > hi ? hi : flip)) : flip;
            *drive = -mag;
            *top = mag > *top ? mag : *top;
            return WL_OK;
        }
    }
    return wl_steer_other(a, mag, slow, WL_C(0.0), lo, hi, narrow, steer, drive, top);
}

/* The steer choice of one steered wheel from its previous angle p (prev_steer not NULL; unrolled per
 * wheel in each vehicle's wheels function).  A rolling wheel: a when it is inside the limits and
 * within FAST_NEAR of p (then it is the nearest representation: FAST_NEAR < pi/2); else with narrow
 * limits wl_steer_pick's choice between a and its flip, inline; with wider limits the flip when it
 * is inside and within FAST_NEAR of p, else (and for a wheel at rest) wl_steer_other.
 * *top becomes max(*top, |drive|).  WL_OK or WL_ESTEER_LIMIT.  mid, inner: as in wl_steer_wheel, for
 * [lo, hi] (narrow limits: for the angles whose flip is outside them, abi.unique_range): a (or its flip)
 * passing |angle - mid| <= inner, and within FAST_NEAR of p unless narrow, is the choice, no further tests. */
WL_INLINE_WHEEL wl_status_t wl_steer_wheel_prev(wl_real_t a, wl_real_t mag, wl_real_t slow, wl_real_t p, wl_real_t lo,
    wl_real_t hi, wl_real_t mid, wl_real_t inner, int narrow, wl_real_t *steer, wl_real_t *drive, wl_real_t *top)
{
    if (mag > slow) {
        const wl_real_t flip = a > WL_C(0.0) ? a - WL_PI : a + WL_PI;
        /* the fast tests.  narrow: [mid - inner, mid + inner] holds only angles whose flip is outside the
         * limits (abi.unique_range), so such an angle is the only candidate, whatever p is.  Otherwise: the
         * angle and its flip are pi apart, so at most one is within FAST_NEAR < pi/2 of p, and then it is
         * the one every rule below would choose. */
        if (WL_FABS(a - mid) <= inner && (narrow || WL_FABS(a - p) <= WL_FAST_NEAR)) {
            *steer = a;
            *drive = mag;
            *top = mag > *top ? mag : *top;
            return WL_OK;
        }
        if (WL_FABS(flip - mid) <= inner && (narrow || WL_FABS(flip - p) <= WL_FAST_NEAR)) {
            *steer = flip;
            *drive = -mag;
            *top = mag > *top ? mag : *top;
            return WL_OK;
        }
        const int ok0 = a >= lo - WL_LIMIT_EPS && a <= hi + WL_LIMIT_EPS;
        if (ok0 && WL_FABS(a - p) <= WL_FAST_NEAR) {
            *steer = a < lo ? lo : (a > hi ? hi : a);
            *drive = mag;
            *top = mag > *top ? mag : *top;
            return WL_OK;
        }
        if (narrow) { /* wl_steer_pick's choice between a and its flip, inline */
            const int ok1 = flip >= lo - WL_LIMIT_EPS && flip <= hi + WL_LIMIT_EPS;
            const wl_real_t c0 = a < lo ? lo : (a > hi ? hi : a), c1 = flip < lo ? lo : (flip > hi ? hi : flip);
            *top = mag > *top ? mag : *top;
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
            *top = mag > *top ? mag : *top;
            return WL_OK;
        }
    }
    return wl_steer_other(a, mag, slow, p, lo, hi, narrow, steer, drive, top);
}

/* A fixed wheel: steer 0, drive its signed x velocity. */
WL_INLINE void wl_fixed_wheel(wl_real_t mag, wl_real_t *steer, wl_real_t *drive, wl_real_t *top)
{
    *steer = WL_C(0.0);
    *drive = mag;
    *top = WL_FABS(mag) > *top ? WL_FABS(mag) : *top;
}

/* The velocity map of a vehicle: (v, crab, w) -> twist at the origin. */
typedef void (*wl_velocity_twist_fn_t)(const wl_real_t *v, const wl_real_t *crab, const wl_real_t *w,
    wl_real_t *twist);

/*
 * The velocity IK, inlined into each vehicle's <name>_velocity with its constants (n wheels,
 * crab allowed, wheel speed limit or 0, its maps): arguments checked, the twist from the
 * velocity map, the wheel map and steer choice (saturate: the vehicle, to saturate a command the steer
 * limits do not admit; NULL: refuse it), then one scale for the wheel speed limit.
 * On failure every output is zeroed.  Python: wlgen.motion.PythonBackend.velocity.
 */
/*
 * Saturation of a velocity twist the steer limits do not admit (WL_ESTEER_LIMIT from the wheel map):
 * partially steered: the speed of R kept, the curvature w / v clamped to the nearest admissible one
 * (the curvatures of the admissible ICR set's endpoints, or 0: straight; v = 0: the point turn becomes
 * standing still); fully steered: the velocity of the origin kept and the yaw rate scaled by the
 * largest fraction in [0, 1] that the limits admit (WL_SAT_STEPS bisection steps, wl_abi.h), or, where even the
 * pure translation is not admitted, its direction turned to the nearest the limits allow and no yaw.
 * twist is replaced; steer, drive, *top as from the wheel map.  Python: PythonBackend._saturate.
 */
wl_status_t wl_velocity_saturate(const wl_vehicle_t *veh, wl_real_t twist[3], const wl_real_t *prev, wl_real_t *steer,
    wl_real_t *drive, wl_real_t *top);

WL_INLINE wl_status_t wl_velocity_inline(int n, int crab_ok, wl_real_t speed_max, wl_velocity_twist_fn_t velocity_twist,
    wl_wheels_fn_t wheels, const wl_vehicle_t *saturate, wl_real_t v, wl_real_t w, wl_real_t crab,
    const wl_real_t *prev, wl_real_t *steer, wl_real_t *speed, wl_real_t *scale, wl_real_t twist_out[3], int *limited)
{
    const wl_real_t cmd_v[1] = { v }, cmd_w[1] = { w }, cmd_crab[1] = { crab };
    wl_real_t twist[3], top = WL_C(0.0);
    wl_status_t st = WL_EINVAL;
    int i;
    if (wl_arg_ok(v) && wl_arg_ok(w) && wl_arg_ok(crab) && wl_prev_ok(prev, n)) {
        st = WL_EUNSUPPORTED;
        if (crab_ok || crab == WL_C(0.0)) {
            velocity_twist(cmd_v, cmd_crab, cmd_w, twist);
            st = wheels(twist, prev, steer, speed, &top);
            *limited = 0;
            if (st == WL_ESTEER_LIMIT && saturate != NULL) {
                st = wl_velocity_saturate(saturate, twist, prev, steer, speed, &top);
                *limited = 1;
            }
        }
    }
    if (st != WL_OK) {
        *limited = 0;
        *scale = WL_C(0.0);
        for (i = 0; i < n; i++) {
            steer[i] = WL_C(0.0);
            speed[i] = WL_C(0.0);
        }
        for (i = 0; i < 3; i++) {
            twist_out[i] = WL_C(0.0);
        }
        return st;
    }
    if (speed_max > WL_C(0.0) && top > speed_max) {
        const wl_real_t sc = speed_max / top;
        for (i = 0; i < n; i++) {
            speed[i] *= sc;
        }
        for (i = 0; i < 3; i++) {
            twist_out[i] = twist[i] * sc;
        }
        *scale = sc;
    } else {
        for (i = 0; i < 3; i++) {
            twist_out[i] = twist[i];
        }
        *scale = WL_C(1.0);
    }
    return WL_OK;
}

/*
 * Forward kinematics: the least-squares body twist (vx, vy, w) at the origin of wheel motions, and per
 * wheel the norm of its rolling vector minus the fitted rigid motion at its contact point.  u_i =
 * drive_i (cos steer_i, sin steer_i); twist = P u with P the descriptor's pseudo-inverse.  Skid steered:
 * only the longitudinal components (the model does not describe the lateral scrub): vy = 0 and the
 * residual is longitudinal.  yaw (may be NULL): a measured heading change (gyro) that replaces the fitted
 * w, vx and vy then refitted for it.  u: scratch of 2 n reals; drive may be its second half (u + n):
 * u[2 i] and u[2 i + 1] are written after drive[i] is read, and never over a drive[j] still to be read.
 * residual may be NULL; *sum_sq = the sum of the squared residuals.  cs: NULL, or (cos, sin) of every
 * steer angle, cs[2 i], cs[2 i + 1] (the runtime keeps them while the angles do not change).
 */
WL_INLINE void wl_fit_twist(const wl_vehicle_t *veh, const wl_real_t *steer, const wl_real_t *cs, const wl_real_t *drive,
    const wl_real_t *yaw, wl_real_t *u, wl_real_t twist[3], wl_real_t *residual, wl_real_t *sum_sq)
{
    const int n = veh->n_wheels, m = 2 * n, skid = veh->kind == WL_SKID_STEERED;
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

/* Forward kinematics with argument checks (see <name>_wheels_to_twist); outputs zeroed on failure. */
wl_status_t wl_wheels_to_twist(const wl_vehicle_t *veh, const wl_real_t *steer, const wl_real_t *drive,
    wl_real_t twist[3], wl_real_t *residual);

/* Odometry over one interval: pose <- pose * exp(twist of the wheel motions), yaw as in wl_fit_twist
 * (see <name>_odometry_step); pose unchanged and outputs zeroed on failure. */
wl_status_t wl_odometry_step(const wl_vehicle_t *veh, wl_real_t pose[3], const wl_real_t *steer,
    const wl_real_t *drive, const wl_real_t *yaw, wl_real_t twist[3], wl_real_t *residual);

/* The segment mode of a constant twist (Python: wlgen.motion.segment_mode). */
wl_mode_t wl_segment_mode(const wl_real_t twist[3], wl_real_t x_ref);

/* The wheel map with argument checks; zeroed outputs on failure.  See <name>_twist_to_wheels. */
wl_status_t wl_twist_to_wheels(const wl_vehicle_t *veh, const wl_real_t twist[3], const wl_real_t *prev_steer,
    wl_real_t *steer, wl_real_t *drive);

/* exp(twist) with argument checks.  See <name>_twist_pose. */
wl_status_t wl_twist_pose(const wl_real_t twist[3], wl_real_t pose[3]);

/* Pose composition a then b (b in a's frame), heading wrapped: the library's one SE(2) composition. */
void wl_pose_compose(const wl_real_t a[3], const wl_real_t b[3], wl_real_t out[3]);

/* Motion sequences into a vehicle's <name>_sequence_t (seq, laid out as veh->layout says).
 * Contracts: the vehicle header (<name>_arc, ...). */
wl_status_t wl_arc(const wl_vehicle_t *veh, wl_real_t length, wl_real_t heading, const wl_real_t *prev_steer,
    void *seq);
wl_status_t wl_crab(const wl_vehicle_t *veh, wl_real_t x, wl_real_t y, const wl_real_t *prev_steer, void *seq);
wl_status_t wl_move(const wl_vehicle_t *veh, wl_real_t x, wl_real_t y, const wl_real_t *prev_steer, void *seq);
wl_status_t wl_move_pose(const wl_vehicle_t *veh, wl_real_t x, wl_real_t y, wl_real_t heading,
    const wl_real_t *prev_steer, void *seq);
wl_status_t wl_two_arc(const wl_vehicle_t *veh, wl_real_t x, wl_real_t y, wl_real_t heading,
    const wl_real_t *prev_steer, void *seq);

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
    r.mode = (void *)(b + layout->seg_mode);
    r.steer = (void *)(b + layout->seg_steer);
    r.drive = (void *)(b + layout->seg_drive);
    r.twist = (void *)(b + layout->seg_twist);
    r.length = (void *)(b + layout->seg_length);
    r.heading = (void *)(b + layout->seg_heading);
    r.icr = (void *)(b + layout->seg_icr);
    r.icr_valid = (void *)(b + layout->seg_icr_valid);
    return r;
}

/* Segment s of a <name>_sequence_t. */
WL_INLINE void *wl_sequence_segment(const wl_seq_layout_t *layout, void *seq, unsigned s)
{
    return (unsigned char *)seq + layout->seq_segment + (size_t)s * layout->seg_size;
}

WL_INLINE unsigned *wl_sequence_count(const wl_seq_layout_t *layout, void *seq)
{
    return (void *)((unsigned char *)seq + layout->seq_count);
}

#ifdef __cplusplus
}
#endif

#endif /* WL_KINEMATICS_H */
