/* SPDX-License-Identifier: MIT */
/*
 * Part of wlgen's C library, which `wlgen generate` copies into its output's wl/ folder.
 * Firmware may ship this file, changed or not, in source or object form, under terms of
 * its choice and without this notice or any other attribution: the additional permission
 * for generated files in wlgen's LICENSE (wlgen itself is MIT licensed).
 */
/* wl_runtime.c: the motion-sequence state machine.  Contracts: wl_runtime.h and every <name>_runtime.h */
#include "wl_runtime.h"

#include "wl_maps.h"

/* One runtime's members, found through its vehicle's layout. */
typedef struct {
    const wl_vehicle_t *veh;
    const wl_seq_layout_t *l;
    wl_rt_t *rt;
    void *seq;
    void *partial;
    wl_real_t *vel_steer;
    wl_real_t *vel_speed;
    wl_real_t *vel_twist;
    wl_real_t *last_pos;
    wl_real_t *odo_u;
    wl_real_t *steer;
    wl_real_t *odo_cs;
    wl_wheel_state_t *meas;
    int n;
} wl_rtv_t;

WL_INLINE wl_rtv_t wl_view(const wl_rt_vehicle_t *d, void *rt)
{
    unsigned char *b = (unsigned char *)rt;
    wl_rtv_t v;
    v.veh = d->veh;
    v.l = &d->veh->layout;
    v.rt = (wl_rt_t *)rt;
    v.seq = b + d->seq;
    v.partial = b + d->partial;
    v.vel_steer = (void *)(b + d->vel_steer);
    v.vel_speed = (void *)(b + d->vel_speed);
    v.vel_twist = (void *)(b + d->vel_twist);
    v.last_pos = (void *)(b + d->last_pos);
    v.odo_u = (void *)(b + d->odo_u);
    v.steer = (void *)(b + d->steer);
    v.odo_cs = (void *)(b + d->odo_cs);
    v.meas = (void *)(b + d->meas);
    v.n = d->veh->n_wheels;
    return v;
}

/* Finite, from the bits (WL_ISFINITE: no float flag folds it). */
static int wl_fin(wl_real_t x)
{
    return WL_ISFINITE(x);
}

/* The least divisor of the runtime's ratios: a largest distance or speed change below it (subnormal, or 0)
 * is divided as if it were this, so no quotient, nor the reciprocal that -freciprocal-math
 * (-funsafe-math-optimizations, -ffast-math) divides by instead, can overflow.  Far below any distance or
 * speed a motor resolves, and a normal number in float and double. */
#define WL_RT_MIN_DIVISOR WL_C(1e-30)

/* x / top for 0 <= x <= top (the ratio of a wheel's share to the largest): in [0, 1] whatever the flags,
 * with top taken as at least WL_RT_MIN_DIVISOR. */
static wl_real_t wl_share(wl_real_t x, wl_real_t top)
{
    const wl_real_t f = x / (top > WL_RT_MIN_DIVISOR ? top : WL_RT_MIN_DIVISOR);
    return f < WL_C(1.0) ? f : WL_C(1.0);
}

#ifndef WL_NO_POSITION /* position driving: the sequence's count and current segment */
static unsigned wl_count(const wl_rtv_t *v)
{
    return *wl_sequence_count(v->l, v->seq);
}

static wl_segment_ref_t wl_current(const wl_rtv_t *v)
{
    return wl_segment_ref(v->l, wl_sequence_segment(v->l, v->seq, v->rt->segment));
}
#endif

static void wl_set_state(wl_rt_t *rt, wl_state_t s, unsigned *ev)
{
    if (rt->state != s) {
        rt->state = s;
        *ev |= WL_EV_STATE;
    }
}

/* Advance the runtime's clock to now: the wrap-safe difference since the latest call, counted into
 * clock_ms (the microseconds carried).  A time 2^31 us or more behind counts as none passing and
 * becomes the new reference.  Returns the microseconds that passed. */
static uint32_t wl_advance(wl_rt_t *rt, wl_time_t now)
{
    const uint32_t d = (uint32_t)(now - rt->now);
    uint32_t total, ms;
    if (d >= 0x80000000u) {
        /* behind (or absurdly far ahead): no time passes, and the clock follows, so one bad time
         * cannot hold the watchdog and the time-outs back until the real time catches up with it */
        rt->now = now;
        return 0u;
    }
    rt->now = now;
    total = rt->carry_us + d; /* < 2^31 + 1000: no overflow */
    ms = total / 1000u;
    rt->carry_us = total - ms * 1000u;
    rt->clock_ms += ms;
    return d;
}

/* Milliseconds since a mark of clock_ms (wrap-safe). */
static uint32_t wl_since(const wl_rt_t *rt, uint32_t mark_ms)
{
    return (uint32_t)(rt->clock_ms - mark_ms);
}

/* A time-out in seconds as milliseconds (saturating at UINT32_MAX: 49.7 days). */
static uint32_t wl_ms(wl_real_t seconds)
{
    const wl_real_t ms = seconds * WL_C(1000.0);
    return ms >= WL_C(4294967040.0) ? UINT32_MAX : (ms > WL_C(0.0) ? (uint32_t)ms : 0u);
}

/* pose <- pose * exp(fraction * twist) */
static void wl_advance_pose(wl_real_t pose[3], const wl_real_t twist[3], wl_real_t fraction)
{
    wl_real_t t[3], d[3], out[3];
    int i;
    for (i = 0; i < 3; i++) {
        t[i] = twist[i] * fraction;
    }
    if (wl_twist_pose(t, d) != WL_OK) {
        return;
    }
    wl_map_compose(pose, d, out);
    for (i = 0; i < 3; i++) {
        pose[i] = out[i];
    }
}

/* The largest |turn| of one odometry step that takes the series below (rad); beyond it, or from a
 * heading outside [-pi, pi] (a pose set so), wl_advance_pose. */
#ifdef WL_DOUBLE
#define WL_ODO_SERIES_MAX WL_C(0.05)
#else
#define WL_ODO_SERIES_MAX WL_C(0.5)
#endif

/* The odometry's pose update of every step: pose <- pose * exp(tw), as wl_advance_pose, with one
 * sincos (of the heading) instead of five sin/cos and an atan2: for |w| <= WL_ODO_SERIES_MAX
 * sin(w)/w and (1 - cos w)/w from their Taylor series to w^8 and w^7 (the first term left out is
 * below 2.5e-11 relative at 0.5, 2.4e-21 at 0.05), the heading wrapped into [-pi, pi] by one
 * 2 pi.  A twist wl_twist_pose refuses (non-finite or beyond WL_INPUT_MAX) leaves the pose as it is. */
WL_INLINE void wl_odom_advance(wl_real_t pose[3], const wl_real_t tw[3])
{
    const wl_real_t w = tw[2], h0 = pose[2];
    if (WL_FABS(w) <= WL_ODO_SERIES_MAX && WL_FABS(h0) <= WL_PI) {
        const wl_real_t w2 = w * w;
        /* clang-format off */
        const wl_real_t a = WL_C(1.0) - w2 * (WL_C(1.0) / WL_C(6.0)) * (WL_C(1.0) - w2 * (WL_C(1.0) / WL_C(20.0))
            * (WL_C(1.0) - w2 * (WL_C(1.0) / WL_C(42.0)) * (WL_C(1.0) - w2 * (WL_C(1.0) / WL_C(72.0)))));
        const wl_real_t b = w * WL_C(0.5) * (WL_C(1.0) - w2 * (WL_C(1.0) / WL_C(12.0)) * (WL_C(1.0) - w2
            * (WL_C(1.0) / WL_C(30.0)) * (WL_C(1.0) - w2 * (WL_C(1.0) / WL_C(56.0)))));
        /* clang-format on */
        wl_real_t dx, dy, c, s, h;
        if (!wl_arg_ok(tw[0]) || !wl_arg_ok(tw[1])) {
            return;
        }
        dx = a * tw[0] - b * tw[1];
        dy = b * tw[0] + a * tw[1];
        WL_SINCOS(h0, &s, &c);
        pose[0] += c * dx - s * dy;
        pose[1] += s * dx + c * dy;
        h = h0 + w;
        pose[2] = h > WL_PI ? h - WL_C(2.0) * WL_PI : (h < -WL_PI ? h + WL_C(2.0) * WL_PI : h);
        return;
    }
    wl_advance_pose(pose, tw, WL_C(1.0));
}

/* Every wheel's state from the HAL; the first wheel that reports a fault (or reads NaN), else -1. */
WL_INLINE int wl_read_all(const wl_rtv_t *v)
{
    const wl_real_t *off = wl_wheel_offsets(v->veh);
    int i, fault = -1;
    for (i = 0; i < v->n; i++) {
        wl_wheel_state_t st;
        st.steer = WL_C(0.0);
        st.position = WL_C(0.0);
        st.velocity = WL_C(0.0);
        st.fault = 0;
        v->rt->hal.read(v->rt->hal.user, i, &st);
        /* A sensor that reads NaN is a fault, never a number to act on. */
        wl_bits_t top = WL_ABS_BITS(st.steer), b = WL_ABS_BITS(st.position);
        top = b > top ? b : top;
        b = WL_ABS_BITS(st.velocity);
        top = b > top ? b : top;
        if (top >= WL_INF_BITS) { /* one test for the three (magnitude bits; NaN above infinity) */
            st.fault = 1;
            st.steer = v->meas[i].steer;
            st.position = v->meas[i].position;
            st.velocity = WL_C(0.0);
        }
        v->meas[i] = st;
        if (off != NULL) {
            /* a wheel offset D from its steering axis that steers by da rolls -D da with the body at rest: the
             * odometry sees the distance the body's motion rolled it, d + D da (booked into last_pos) */
            v->last_pos[i] -= off[i] * (st.steer - v->steer[i]);
        }
        if (st.steer != v->steer[i]) { /* odometry's cos and sin of the angle: recomputed only when it changes */
            WL_SINCOS(st.steer, &v->odo_cs[2 * i + 1], &v->odo_cs[2 * i]);
        }
        v->steer[i] = st.steer;
        if (st.fault && fault < 0) {
            fault = i;
        }
    }
    return fault;
}

/* Odometry: fit one body twist to the wheel motions since the last step (twist = P u, u the
 * wheels' rolling vectors, P the pseudo-inverse of the rigid-body map; skid steered: longitudinal
 * components only, P's lateral columns zero). */
WL_INLINE void wl_odometry(const wl_rtv_t *v)
{
    const int n = v->n;
    wl_real_t *d = v->odo_u + n; /* the distances rolled since the last step, in the fit's scratch (see wl_fit_twist) */
    wl_real_t tw[3], res, yaw = WL_C(0.0);
    const wl_real_t *gyro = NULL;
    int i;
    for (i = 0; i < n; i++) {
        d[i] = v->meas[i].position - v->last_pos[i];
        v->last_pos[i] = v->meas[i].position;
    }
    if (v->rt->gyro_on != 0) { /* the gyro's heading change since the last step replaces the wheels' yaw */
        yaw = v->rt->gyro - v->rt->gyro_last;
        yaw = WL_ATAN2(WL_SIN(yaw), WL_COS(yaw)); /* across a wrap of the heading at +-pi */
        v->rt->gyro_last = v->rt->gyro;
        gyro = &yaw;
    }
    const wl_wheel_motion_t m = { v->steer, v->odo_cs, d, gyro };
    wl_fit_twist(v->veh, &m, v->odo_u, tw, NULL, &res);
    v->rt->slip += WL_SQRT(res / (wl_real_t)n);
    wl_odom_advance(v->rt->odom, tw);
}

WL_INLINE int wl_at_rest(const wl_rtv_t *v)
{
    int i;
    for (i = 0; i < v->n; i++) {
        if (WL_FABS(v->meas[i].velocity) > WL_RT_VEL_TOL) {
            return 0;
        }
    }
    return 1;
}

#ifndef WL_NO_POSITION /* position driving: a sequence's checks, progress and the segment cut short */
/* The largest wheel distance or twist component rt_position accepts in a segment:
 * WL_RT_DRIVE_FACTOR * WL_INPUT_MAX * (1 + r), r = |x_ref| + the farthest wheel's distance from R (m).
 * The kinematics stay below it: a segment's motion at R is at most (pi / sqrt 2) WL_INPUT_MAX long and
 * turns by at most WL_INPUT_MAX rad, so a wheel rolls at most (pi / sqrt 2 + r) WL_INPUT_MAX. */
static wl_real_t wl_drive_bound(const wl_vehicle_t *veh)
{
    wl_real_t r2 = WL_C(0.0);
    int i;
    for (i = 0; i < veh->n_wheels; i++) {
        const wl_real_t dx = veh->wheel_x[i] - veh->x_ref, dy = veh->wheel_y[i];
        const wl_real_t q = dx * dx + dy * dy;
        r2 = q > r2 ? q : r2;
    }
    return WL_RT_DRIVE_FACTOR * WL_INPUT_MAX * (WL_C(1.0) + WL_FABS(veh->x_ref) + WL_SQRT(r2));
}

/* A sequence rt_position may drive (rt_position's contract, <name>_runtime.h): count <= WL_MAX_SEGMENTS,
 * every mode a wl_mode_t, every steered wheel's angle inside its limits (wl_wheel_range) and every fixed
 * wheel's 0, every drive distance and twist component finite and within wl_drive_bound (a steer segment
 * drives nothing, or with steering-axis offsets at most |D| (WL_PREV_MAX + the larger steer limit)), and every
 * other member finite.  Finiteness and the magnitude bounds are tested on the
 * bits, so a NaN fails them whatever the float flags. */
static int wl_seq_valid(const wl_rtv_t *v, const void *seq)
{
    const wl_vehicle_t *veh = v->veh;
    const unsigned count = *wl_sequence_count(v->l, (void *)(size_t)seq);
    const wl_real_t dmax = wl_drive_bound(veh);
    const wl_real_t *off = wl_wheel_offsets(veh);
    unsigned s;
    int i;
    if (count > (unsigned)WL_MAX_SEGMENTS) {
        return 0;
    }
    for (s = 0u; s < count; s++) {
        const wl_segment_ref_t g = wl_segment_ref(v->l, wl_sequence_segment(v->l, (void *)(size_t)seq, s));
        const int mode = (int)*g.mode;
        if (mode < (int)WL_STEERING_IN_PLACE || mode > (int)WL_TURNING_IN_PLACE) {
            return 0;
        }
        for (i = 0; i < v->n; i++) {
            wl_real_t lo, hi;
            wl_real_t reach, roll, dlim;
            wl_wheel_range(veh, i, &lo, &hi); /* its own limits, or the vehicle's; a fixed wheel's [0, 0] */
            /* a steer segment rolls a wheel with a steering-axis offset D by |D| times its steer change: from a
             * prev_steer (|angle| <= WL_PREV_MAX, inside the limits or not) to an angle inside them */
            reach = WL_PREV_MAX + (hi > -lo ? hi : -lo);
            roll = off != NULL ? WL_FABS(off[i]) * reach : WL_C(0.0);
            dlim = mode == (int)WL_STEERING_IN_PLACE ? roll : dmax;
            /* finiteness from the bits first (a NaN passes a float compare under -fno-honor-nans), then the
             * range; |drive| <= dlim as bits (exact for non-negative bounds) */
            if (!wl_fin(g.steer[i]) || !(g.steer[i] >= lo && g.steer[i] <= hi)
                || WL_ABS_BITS(g.drive[i]) > WL_ABS_BITS(dlim)) {
                return 0;
            }
        }
        for (i = 0; i < 3; i++) {
            if (WL_ABS_BITS(g.twist[i]) > WL_ABS_BITS(dmax)) {
                return 0;
            }
        }
        if (!wl_fin(*g.length) || !wl_fin(*g.heading) || !wl_fin(g.icr[0]) || !wl_fin(g.icr[1])) {
            return 0;
        }
    }
    return 1;
}

/* Fraction of a drive segment actually driven, weighted by |distance|. */
static wl_real_t wl_progress(const wl_rtv_t *v, const wl_segment_ref_t *seg)
{
    wl_real_t num = WL_C(0.0), den = WL_C(0.0), f;
    int i;
    for (i = 0; i < v->n; i++) {
        num += seg->drive[i] >= WL_C(0.0) ? v->meas[i].position : -v->meas[i].position;
        den += WL_FABS(seg->drive[i]);
    }
    if (!(den >= WL_RT_MIN_DIVISOR)) { /* nothing (or a subnormal distance) to drive: no division by it */
        return WL_C(0.0);
    }
    /* Braking may roll past the segment's end: no clamp at 1, only a sanity bound. */
    f = num / den;
    return f < WL_C(-10.0) ? WL_C(-10.0) : (f > WL_C(10.0) ? WL_C(10.0) : f);
}

/* Book a cut-short drive segment into the crude pose (once the wheels rest, so the distance
 * rolled while braking counts too). */
static void wl_finalize(const wl_rtv_t *v)
{
    if (v->rt->partial_active != 0) {
        const wl_segment_ref_t p = wl_segment_ref(v->l, v->partial);
        wl_advance_pose(v->rt->crude, p.twist, wl_progress(v, &p));
        v->rt->partial_active = 0;
    }
}

/* Copy segment `from` into the partial slot. */
static void wl_keep_partial(const wl_rtv_t *v, const wl_segment_ref_t *from)
{
    const wl_segment_ref_t to = wl_segment_ref(v->l, v->partial);
    int i;
    *to.mode = *from->mode;
    for (i = 0; i < v->n; i++) {
        to.steer[i] = from->steer[i];
        to.drive[i] = from->drive[i];
    }
    for (i = 0; i < 3; i++) {
        to.twist[i] = from->twist[i];
    }
    *to.length = *from->length;
    *to.heading = *from->heading;
    to.icr[0] = from->icr[0];
    to.icr[1] = from->icr[1];
    *to.icr_valid = *from->icr_valid;
}
#endif

/* Leave whatever motion is running, remembering a partly driven segment. */
static void wl_abandon(const wl_rtv_t *v)
{
#ifndef WL_NO_POSITION
    if (v->rt->state == WL_POSITION_DRIVING && v->rt->segment < wl_count(v)) {
        const wl_segment_ref_t cur = wl_current(v);
        wl_finalize(v);
        wl_keep_partial(v, &cur);
        v->rt->partial_active = 1;
    }
#endif
    *wl_sequence_count(v->l, v->seq) = 0u;
    v->rt->segment = 0u;
    v->rt->pending = 0;
}

/* Drive every wheel to its target speed (target NULL: to rest) along one common profile: each
 * wheel's acceleration scaled by its speed change, the largest at wheel_accel, so every wheel arrives
 * together and the set-points stay a rigid-body motion through the ramp. */
static void wl_drive_coordinated(const wl_rtv_t *v, const wl_real_t *target)
{
    const wl_real_t amax = v->veh->wheel_accel;
    wl_real_t top = WL_C(0.0);
    int i;
    for (i = 0; i < v->n; i++) {
        const wl_real_t dv = WL_FABS((target != NULL ? target[i] : WL_C(0.0)) - v->meas[i].velocity);
        top = dv > top ? dv : top;
    }
    for (i = 0; i < v->n; i++) {
        const wl_real_t goal = target != NULL ? target[i] : WL_C(0.0);
        const wl_real_t f = top > WL_C(0.0) ? wl_share(WL_FABS(goal - v->meas[i].velocity), top) : WL_C(1.0);
        v->rt->hal.drive_at(v->rt->hal.user, i, goal, amax * (f > WL_C(0.01) ? f : WL_C(0.01)));
    }
}

/* Hold the steer motors where they are and bring the drives to rest: coordinated (a commanded stop, the
 * watchdog, a refused command: the wheels decelerate together), or, on a motor fault, stop_all. */
static void wl_halt_as(const wl_rtv_t *v, int coordinated)
{
    /* Velocity driving on settled wheels: they keep their commanded angles (the measured ones carry the
     * encoder's quantisation, and the stop must stay the same rigid-body motion). */
    const wl_bool_t keep = v->rt->state == WL_VELOCITY_DRIVING && v->rt->converging == 0;
    int i;
    for (i = 0; i < v->n; i++) {
        /* a measured angle outside the limits (a sensor's offset, a wheel pushed) is held at the limit;
         * a fixed wheel is always sent 0, whatever its sensor reads */
        const wl_real_t m = v->meas[i].steer;
        wl_real_t lo, hi, hold;
        wl_wheel_range(v->veh, i, &lo, &hi); /* the wheel's own limits */
        hold = v->veh->steered[i] ? (m < lo ? lo : (m > hi ? hi : m)) : WL_C(0.0);
        v->rt->hal.steer_to(v->rt->hal.user, i, keep ? v->vel_steer[i] : hold);
    }
    v->rt->converging = 0;
    if (coordinated != 0) {
        wl_drive_coordinated(v, NULL);
    } else {
        v->rt->hal.stop_all(v->rt->hal.user, v->veh->wheel_accel);
    }
}

static void wl_halt(const wl_rtv_t *v)
{
    wl_halt_as(v, 1);
}

#ifndef WL_NO_POSITION
static wl_real_t wl_drive_time(wl_real_t dist, wl_real_t speed, wl_real_t accel)
{
    if (dist >= speed * speed / accel) {
        return dist / speed + speed / accel;
    }
    return WL_C(2.0) * WL_SQRT(dist / accel);
}
#endif

static void wl_steer_phase(const wl_rtv_t *v, const wl_real_t *target, wl_state_t s, unsigned *ev)
{
    wl_real_t worst = WL_C(0.0);
    int i;
    for (i = 0; i < v->n; i++) {
        wl_real_t e = WL_FABS(target[i] - v->meas[i].steer), lo, hi, span;
        wl_wheel_range(v->veh, i, &lo, &hi);
        /* a reading farther than its wheel's span (a fixed wheel: the vehicle's; a bad sensor) cannot stretch the
         * time-out */
        span = v->veh->steered[i] != 0u ? hi - lo : v->veh->steer_max - v->veh->steer_min;
        e = e < span ? e : span;
        worst = e > worst ? e : worst;
        v->rt->hal.steer_to(v->rt->hal.user, i, target[i]);
    }
    v->rt->phase_start_ms = v->rt->clock_ms;
    v->rt->phase_limit_ms = wl_ms(WL_C(2.0) * worst / v->veh->steer_rate + WL_RT_MARGIN);
    wl_set_state(v->rt, s, ev);
}

#ifndef WL_NO_POSITION
/* The fraction of its steer speed limit a wheel with a steering-axis offset rolls at in a steer segment: its
 * steer angle follows its drive (wl_roll_follow), with this margin below the steer rate. */
#define WL_RT_ROLL_SHARE WL_C(0.9)

/* A steer segment on a vehicle with steering-axis offsets (off): every wheel homed, a wheel that rolls (|drive|
 * above WL_RT_POS_TOL) driven to its distance -D da at |D| WL_RT_ROLL_SHARE steer_rate at most (its steer set-point
 * then follows the drive, wl_roll_follow: from its start angle), the time-out long enough for the slowest. */
/* The speed an offset wheel rolls at in a steer segment: |D| WL_RT_ROLL_SHARE steer_rate, at most wheel_speed. */
static wl_real_t wl_roll_speed(const wl_rtv_t *v, wl_real_t off)
{
    const wl_real_t cap = WL_FABS(off) * WL_RT_ROLL_SHARE * v->veh->steer_rate;
    return cap < v->veh->wheel_speed ? cap : v->veh->wheel_speed;
}

static WL_NOINLINE void wl_roll_begin(const wl_rtv_t *v, const wl_segment_ref_t *seg, const wl_real_t *off)
{
    const wl_real_t vmax = v->veh->wheel_speed, amax = v->veh->wheel_accel;
    wl_real_t worst = WL_C(0.0);
    int i;
    for (i = 0; i < v->n; i++) {
        const wl_real_t d = seg->drive[i], speed = wl_roll_speed(v, off[i]);
        v->rt->hal.set_home(v->rt->hal.user, i);
        v->last_pos[i] = WL_C(0.0);
        v->meas[i].position = WL_C(0.0);
        if (WL_FABS(d) > WL_RT_POS_TOL) {
            const wl_real_t t = wl_drive_time(WL_FABS(d), speed, amax);
            worst = t > worst ? t : worst;
            v->rt->hal.steer_to(v->rt->hal.user, i, seg->steer[i] + d / off[i]);
            v->rt->hal.drive_to(v->rt->hal.user, i, d, speed, amax);
        } else {
            v->rt->hal.drive_to(v->rt->hal.user, i, WL_C(0.0), vmax, amax);
        }
    }
    {
        const uint32_t limit = wl_ms(WL_C(2.0) * worst + WL_RT_MARGIN);
        v->rt->phase_limit_ms = v->rt->phase_limit_ms > limit ? v->rt->phase_limit_ms : limit;
    }
}

/* A step of a steer segment with steering-axis offsets: a rolling wheel's steer set-point follows its drive, the
 * start angle moved by the fraction f of its distance -D da the drive will have rolled by the end of the step
 * (its position, and dt at the speed of the profile wl_roll_begin sent it at that position: from rest at
 * wheel_accel, its roll speed, braking to the distance; not the measured velocity, which the ground's drag on the
 * wheel makes jitter), so the contact point rolls as the wheel steers instead of scrubbing. */
static WL_NOINLINE void wl_roll_follow(const wl_rtv_t *v, const wl_real_t *off, wl_real_t dt)
{
    const wl_segment_ref_t seg = wl_current(v);
    const wl_real_t amax2 = WL_C(2.0) * v->veh->wheel_accel;
    int i;
    for (i = 0; i < v->n; i++) {
        const wl_real_t d = seg.drive[i];
        if (WL_FABS(d) > WL_RT_POS_TOL) {
            /* the distance rolled along d's direction and the distance left; the profile's speed there, from the
             * nearer end (a wheel rolled back, or past its distance, rolls on at no speed; a reading that is not a
             * number gives no roll: f = 0) */
            const wl_real_t pos = v->meas[i].position * (d > WL_C(0.0) ? WL_C(1.0) : -WL_C(1.0));
            const wl_real_t left = WL_FABS(d) - pos, speed = wl_roll_speed(v, off[i]);
            const wl_real_t edge = amax2 * (pos < left ? pos : left);
            const wl_real_t s2 = edge < speed * speed ? edge : speed * speed;
            const wl_real_t x = pos + (s2 > WL_C(0.0) ? WL_SQRT(s2) : WL_C(0.0)) * dt;
            const wl_real_t f = x > WL_C(0.0) ? wl_share(x, WL_FABS(d)) : WL_C(0.0);
            v->rt->hal.steer_to(v->rt->hal.user, i, seg.steer[i] + (WL_C(1.0) - f) * d / off[i]);
        }
    }
}

/* Begin segment rt->segment (or finish the sequence). */
static void wl_begin_segment(const wl_rtv_t *v, unsigned *ev)
{
    const wl_real_t vmax = v->veh->wheel_speed, amax = v->veh->wheel_accel;
    wl_segment_ref_t seg;
    wl_real_t top = WL_C(0.0);
    int i;
    if (v->rt->segment >= wl_count(v)) {
        *wl_sequence_count(v->l, v->seq) = 0u;
        v->rt->segment = 0u;
        *ev |= WL_EV_DONE;
        wl_set_state(v->rt, WL_IDLE, ev);
        return;
    }
    seg = wl_current(v);
    if (*seg.mode == WL_STEERING_IN_PLACE) {
        const wl_real_t *off = wl_wheel_offsets(v->veh);
        wl_steer_phase(v, seg.steer, WL_POSITION_STEERING, ev);
        if (off != NULL) {
            wl_roll_begin(v, &seg, off);
        }
        return;
    }
    wl_finalize(v);
    for (i = 0; i < v->n; i++) {
        top = WL_FABS(seg.drive[i]) > top ? WL_FABS(seg.drive[i]) : top;
    }
    for (i = 0; i < v->n; i++) {
        /* Same profile shape for every wheel, scaled by its distance: all start and stop together. */
        const wl_real_t f = top > WL_C(0.0) ? wl_share(WL_FABS(seg.drive[i]), top) : WL_C(0.0);
        const wl_real_t speed = f > WL_C(0.0) ? vmax * f : vmax;
        const wl_real_t accel = f > WL_C(0.0) ? amax * f : amax;
        v->rt->hal.set_home(v->rt->hal.user, i);
        v->last_pos[i] = WL_C(0.0);
        v->meas[i].position = WL_C(0.0);
        v->rt->hal.steer_to(v->rt->hal.user, i, seg.steer[i]);
        v->rt->hal.drive_to(v->rt->hal.user, i, seg.drive[i], speed, accel);
    }
    v->rt->phase_start_ms = v->rt->clock_ms;
    v->rt->phase_limit_ms = wl_ms(WL_C(2.0) * wl_drive_time(top, vmax, amax) + WL_RT_MARGIN);
    wl_set_state(v->rt, WL_POSITION_DRIVING, ev);
}
#endif

static int wl_steered_in(const wl_rtv_t *v, const wl_real_t *target)
{
    int i;
    for (i = 0; i < v->n; i++) {
        if (WL_FABS(target[i] - v->meas[i].steer) > v->veh->steer_threshold) {
            return 0;
        }
    }
    return 1;
}

/* Enter STOPPING with a time-out: twice the time the fastest wheel needs to brake, plus the margin.  A
 * speed reading above wheel_speed (a runaway motor, a bad sensor) counts as wheel_speed, so the time-out
 * is at most 2 wheel_speed / wheel_accel + WL_RT_MARGIN. */
static void wl_stopping(const wl_rtv_t *v, unsigned *ev)
{
    wl_real_t top = WL_C(0.0);
    int i;
    for (i = 0; i < v->n; i++) {
        top = WL_FABS(v->meas[i].velocity) > top ? WL_FABS(v->meas[i].velocity) : top;
    }
    top = top < v->veh->wheel_speed ? top : v->veh->wheel_speed;
    v->rt->phase_start_ms = v->rt->clock_ms;
    v->rt->phase_limit_ms = wl_ms(WL_C(2.0) * top / v->veh->wheel_accel + WL_RT_MARGIN);
    wl_set_state(v->rt, WL_STOPPING, ev);
}

static void wl_fail(const wl_rtv_t *v, wl_status_t why, unsigned *ev)
{
    wl_abandon(v);
    v->rt->error = why;
    wl_halt(v);
    *ev |= WL_EV_FAILED;
    wl_stopping(v, ev);
}

/* Velocity driving at the current command: the wheels steer while they drive, each at its speed scaled by
 * the cosine of its steer error (no wheel driven hard across its line of travel), along one common ramp;
 * while an error exceeds WL_CONVERGED the speeds are re-sent every step (converging). */
#define WL_CONVERGED WL_C(0.001)

/* A wheel with a steering-axis offset D that steers by da rolls -D da: the speed that rolls wheel i as its steer
 * motor turns toward its velocity set-point over the next step of dt s (the motor's rate limit: at most steer_rate
 * dt of the error); 0 with dt 0 (no step yet).  off: the vehicle's offsets (not NULL). */
static wl_real_t wl_steer_roll(const wl_rtv_t *v, const wl_real_t *off, int i, wl_real_t dt)
{
    const wl_real_t err = v->vel_steer[i] - v->meas[i].steer, reach = v->veh->steer_rate * dt;
    if (!(dt > WL_C(0.0))) {
        return WL_C(0.0);
    }
    return -off[i] * (err < -reach ? -reach : (err > reach ? reach : err)) / dt;
}

/* A speed into [-wheel_speed, wheel_speed]. */
static wl_real_t wl_speed_cap(const wl_rtv_t *v, wl_real_t x)
{
    const wl_real_t m = v->veh->wheel_speed;
    return x < -m ? -m : (x > m ? m : x);
}

static void wl_velocity_speeds(const wl_rtv_t *v, int start, wl_real_t dt)
{
    const wl_real_t *off = wl_wheel_offsets(v->veh);
    wl_real_t target[WL_MAX_WHEELS];
    int i, converging = 0;
    for (i = 0; i < v->n; i++) {
        const wl_real_t err = v->vel_steer[i] - v->meas[i].steer;
        const wl_real_t c = WL_COS(err);
        target[i] = v->vel_speed[i] * (c > WL_C(0.0) ? c : WL_C(0.0));
        if (off != NULL) { /* a wheel offset from its steering axis rolls as it steers: -D da/dt, within wheel_speed */
            target[i] = wl_speed_cap(v, target[i] + wl_steer_roll(v, off, i, dt));
        }
        if (WL_FABS(err) > WL_CONVERGED) {
            converging = 1;
        }
        if (start != 0) {
            v->rt->hal.steer_to(v->rt->hal.user, i, v->vel_steer[i]);
        }
    }
    if (converging == 0) {
        for (i = 0; i < v->n; i++) {
            target[i] = v->vel_speed[i];
        }
    }
    wl_drive_coordinated(v, target);
    v->rt->converging = converging;
}

/* Velocity steering (the wheels at rest, steering onto the command's angles) on a vehicle with steering-axis
 * offsets: each wheel driven at the speed that rolls it as it steers (wl_steer_roll), within wheel_speed. */
static WL_NOINLINE void wl_roll_speeds(const wl_rtv_t *v, wl_real_t dt)
{
    const wl_real_t *off = wl_wheel_offsets(v->veh);
    wl_real_t target[WL_MAX_WHEELS];
    int i;
    for (i = 0; i < v->n; i++) {
        target[i] = wl_speed_cap(v, wl_steer_roll(v, off, i, dt));
    }
    wl_drive_coordinated(v, target);
}

/* The crude pose of a velocity drive: exp(twist * t) from where it began (no per-tick sum for float
 * rounding to bias); into out (may be rt->crude).  Outside velocity driving: rt->crude itself. */
static void wl_crude_of(const wl_rt_t *rt, const wl_real_t *twist, wl_real_t out[3])
{
    int i;
    if (rt->state != WL_VELOCITY_DRIVING) {
        for (i = 0; i < 3; i++) {
            out[i] = rt->crude[i];
        }
        return;
    }
    for (i = 0; i < 3; i++) {
        out[i] = rt->crude_base[i];
    }
    wl_advance_pose(out, twist, (wl_real_t)rt->vel_us * WL_C(1e-6));
}

/* Bring rt->crude up to date before the state or the velocity command changes. */
static void wl_crude_now(const wl_rtv_t *v)
{
    wl_crude_of(v->rt, v->vel_twist, v->rt->crude);
}

static void wl_start_velocity_drive(const wl_rtv_t *v)
{
    int i;
    for (i = 0; i < 3; i++) {
        v->rt->crude_base[i] = v->rt->crude[i];
    }
    v->rt->vel_us = 0u;
    wl_velocity_speeds(v, 1, WL_C(0.0));
}

wl_status_t wl_rt_init(const wl_rt_vehicle_t *d, void *rt_, const wl_hal_t *hal, wl_time_t now)
{
    wl_rtv_t v;
    wl_rt_t *rt;
    int i;
    if (rt_ == NULL || hal == NULL || hal->steer_to == NULL || hal->drive_to == NULL || hal->drive_at == NULL
        || hal->read == NULL || hal->set_home == NULL || hal->stop_all == NULL) {
        return WL_EINVAL;
    }
    v = wl_view(d, rt_);
    rt = v.rt;
    rt->hal = *hal;
    rt->state = WL_IDLE;
    rt->error = WL_OK;
    *wl_sequence_count(v.l, v.seq) = 0u;
    rt->segment = 0u;
    rt->partial_active = 0;
    rt->pending = 0;
    rt->now = now;
    rt->carry_us = 0u;
    rt->clock_ms = 0u;
    rt->phase_start_ms = 0u;
    rt->phase_limit_ms = 0u;
    rt->command_start_ms = 0u;
    rt->command_limit_ms = wl_ms(v.veh->command_timeout);
    rt->fault_wheel = -1;
    rt->slip = WL_C(0.0);
    rt->vel_us = 0u;
    rt->converging = 0;
    rt->pending_ev = 0u;
    rt->gyro_on = 0;
    rt->gyro = WL_C(0.0);
    rt->gyro_last = WL_C(0.0);
    for (i = 0; i < 3; i++) {
        rt->crude[i] = WL_C(0.0);
        rt->crude_base[i] = WL_C(0.0);
        rt->odom[i] = WL_C(0.0);
        v.vel_twist[i] = WL_C(0.0);
    }
    for (i = 0; i < v.n; i++) {
        v.meas[i].steer = WL_C(0.0);
        v.meas[i].position = WL_C(0.0);
        v.meas[i].velocity = WL_C(0.0);
        v.meas[i].fault = 0;
        v.vel_steer[i] = WL_C(0.0);
        v.vel_speed[i] = WL_C(0.0);
        v.steer[i] = WL_C(0.0); /* with its cos and sin: wl_read_all updates them as the angle changes */
        v.odo_cs[2 * i] = WL_C(1.0);
        v.odo_cs[2 * i + 1] = WL_C(0.0);
    }
    (void)wl_read_all(&v);
    for (i = 0; i < v.n; i++) {
        v.last_pos[i] = v.meas[i].position;
    }
    return WL_OK;
}

static void wl_copy_bytes(void *to, const void *from, size_t size)
{
    const unsigned char *src = (const unsigned char *)from;
    unsigned char *dst = (unsigned char *)to;
    size_t i;
    for (i = 0; i < size; i++) {
        dst[i] = src[i];
    }
}

#ifndef WL_NO_POSITION
wl_status_t wl_rt_position(const wl_rt_vehicle_t *d, void *rt_, const void *seq, wl_time_t now)
{
    unsigned ev = 0u;
    wl_rtv_t v;
    if (rt_ == NULL || seq == NULL) {
        return WL_EINVAL;
    }
    v = wl_view(d, rt_);
    (void)wl_advance(v.rt, now); /* every call is the clock's latest, refused or not */
    if (!wl_seq_valid(&v, seq)) {
        return WL_EINVAL;
    }
    if (v.rt->state == WL_FAULT) {
        v.rt->error = WL_EFAULT;
        return WL_EFAULT;
    }
    wl_crude_now(&v);
    wl_abandon(&v);
    wl_copy_bytes(v.seq, seq, v.l->seq_size);
    v.rt->segment = 0u;
    v.rt->error = WL_OK;
    if (!wl_at_rest(&v)) {
        /* Steering in place needs wheels at rest: brake first, then start. */
        wl_halt(&v);
        v.rt->pending = 1;
        wl_stopping(&v, &ev);
        v.rt->pending_ev |= ev;
        return WL_OK;
    }
    wl_finalize(&v);
    wl_begin_segment(&v, &ev);
    v.rt->pending_ev |= ev;
    return WL_OK;
}
#endif

wl_status_t wl_rt_velocity(const wl_rt_vehicle_t *d, void *rt_, wl_status_t ik, const void *cmd, wl_time_t now)
{
    unsigned ev = 0u;
    wl_rtv_t v;
    if (rt_ == NULL || cmd == NULL) {
        return WL_EINVAL;
    }
    v = wl_view(d, rt_);
    (void)wl_advance(v.rt, now); /* every call is the clock's latest, refused or not */
    if (v.rt->state == WL_FAULT) {
        v.rt->error = WL_EFAULT;
        return WL_EFAULT;
    }
    if (ik != WL_OK) {
        /* A refused command never leaves an older one running: the vehicle stops (its normal ramp), and a
         * sequence waiting in STOPPING for the wheels to rest is dropped. */
        v.rt->error = ik;
        if (v.rt->state != WL_IDLE && (v.rt->state != WL_STOPPING || v.rt->pending)) {
            wl_crude_now(&v);
            wl_abandon(&v);
            wl_halt(&v);
            wl_stopping(&v, &ev);
            v.rt->pending_ev |= ev;
        }
        return ik;
    }
    wl_crude_now(&v);
    wl_abandon(&v);
#ifndef WL_NO_POSITION
    wl_finalize(&v);
#endif
    wl_copy_bytes((unsigned char *)rt_ + d->vel, cmd, d->vel_size);
    v.rt->command_start_ms = v.rt->clock_ms;
    v.rt->error = WL_OK;
    if (wl_steered_in(&v, v.vel_steer) != 0) {
        wl_start_velocity_drive(&v);
        wl_set_state(v.rt, WL_VELOCITY_DRIVING, &ev);
    } else {
        wl_drive_coordinated(&v, NULL); /* to rest while the wheels steer */
        wl_steer_phase(&v, v.vel_steer, WL_VELOCITY_STEERING, &ev);
    }
    v.rt->pending_ev |= ev;
    return WL_OK;
}

/* control.velocity_transition: continuous.  A velocity command whose steer change exceeds steer_threshold
 * moves the driven twist (vel_twist, with its set-points vel_steer and vel_speed) to the command's along a way
 * chosen on the command: the straight segment between them, or a pair way (wl_blend_pair: two wheels, the one
 * farthest from its new angle and one other, steering linearly, the rest as the rigid-body motion has them),
 * whichever WL_BLEND_SAMPLES points of it judge the quickest.  Each tick it moves by the largest step of
 * WL_BLEND_BISECT halvings whose set-points (the vehicle's wheel map from the driven angles) change no steer angle
 * by more than steer_rate dt and no speed by more than wheel_accel dt; the set-points of that one twist are sent
 * (a rigid-body motion every tick).  No step, or none left within the budget, falls back: the driven twist scaled
 * to rest (the ICR and the angles held), then steering in place and the ramp of a command from rest. */
#define WL_BLEND_BISECT 12
#define WL_BLEND_DT_MAX WL_C(0.05) /* s: the longest tick whose rates a step is granted */
#define WL_BLEND_FACTOR WL_C(2.0) /* the budget: this times the endpoints' steer and speed times, ... */
#define WL_BLEND_SLACK WL_C(0.1) /* ... plus this (s) */
#define WL_BLEND_SAMPLES 16 /* points of the way a command's transition is judged on */
#define WL_BLEND_NEVER WL_C(1e30) /* s: the time of a way the wheel map fails on */

/* A <name>_wheel_cmd_t's steer[], speed[] and twist[] (the layout of vel). */
typedef struct {
    wl_real_t *steer;
    wl_real_t *speed;
    wl_real_t *twist;
} wl_cmd_view_t;

static wl_cmd_view_t wl_cmd_at(const wl_rt_vehicle_t *d, void *base)
{
    unsigned char *b = (unsigned char *)base;
    wl_cmd_view_t c;
    c.steer = (void *)(b + (d->vel_steer - d->vel));
    c.speed = (void *)(b + (d->vel_speed - d->vel));
    c.twist = (void *)(b + (d->vel_twist - d->vel));
    return c;
}

static wl_rt_blend_t *wl_blend_of(const wl_rt_blend_vehicle_t *bd, void *rt)
{
    return (void *)((unsigned char *)rt + bd->blend);
}

/* The set-points of twist tw into c (the vehicle's wheel map from the angles prev; above wheel_speed, speeds
 * and twist scaled to it); 0 where the map fails (a steer angle outside the limits). */
static int wl_blend_map(const wl_rtv_t *v, const wl_real_t tw[3], const wl_real_t *prev, const wl_cmd_view_t *c)
{
    wl_real_t top = WL_C(0.0), sc;
    int i;
    if (v->veh->wheels(tw, prev, c->steer, c->speed, &top) != WL_OK) {
        return 0;
    }
    if (!wl_fin(top)) { /* a finite twist within the commands' bounds maps to finite speeds: a guard */
        return 0;
    }
    sc = wl_share(v->veh->wheel_speed, top); /* 1 up to wheel_speed (a way between two commands within it) */
    for (i = 0; i < 3; i++) {
        c->twist[i] = tw[i] * sc;
    }
    for (i = 0; i < v->n; i++) {
        c->speed[i] *= sc;
    }
    return 1;
}

/* The time (s) the set-points of b take from those of a at steer_rate and wheel_accel: the slowest wheel's. */
static wl_real_t wl_blend_time(const wl_rtv_t *v, const wl_real_t *a_steer, const wl_real_t *a_speed,
    const wl_cmd_view_t *b)
{
    wl_real_t t = WL_C(0.0);
    int i;
    for (i = 0; i < v->n; i++) {
        const wl_real_t ts = WL_FABS(b->steer[i] - a_steer[i]) / v->veh->steer_rate;
        const wl_real_t tv = WL_FABS(b->speed[i] - a_speed[i]) / v->veh->wheel_accel;
        t = ts > t ? ts : t;
        t = tv > t ? tv : t;
    }
    return t;
}

/* The set-points of twist tw into c and the time (s) they take from ps, pv (steer, speed) at the rates;
 * WL_BLEND_NEVER where the wheel map fails on tw. */
static wl_real_t wl_blend_cost(const wl_rtv_t *v, const wl_real_t tw[3], const wl_real_t *ps, const wl_real_t *pv,
    const wl_cmd_view_t *c)
{
    return wl_blend_map(v, tw, ps, c) != 0 ? wl_blend_time(v, ps, pv, c) : WL_BLEND_NEVER;
}

/* The set-points of twist tw into c, and whether they are within one tick of dt of the driven ones. */
static int wl_blend_try(const wl_rtv_t *v, const wl_real_t tw[3], wl_real_t dt, const wl_cmd_view_t *c)
{
    return wl_blend_cost(v, tw, v->vel_steer, v->vel_speed, c) <= dt;
}

/* Drive the set-points of c from now on (each drive reaching its speed within dt); the crude pose booked up to
 * now and rebased on c's twist. */
static void wl_blend_send(const wl_rtv_t *v, const wl_cmd_view_t *c, wl_real_t dt)
{
    const wl_real_t amax = v->veh->wheel_accel, amin = WL_C(0.01) * amax;
    const wl_real_t reach = amax * dt; /* the largest speed change of a tick: at wheel_accel */
    int i;
    wl_crude_now(v);
    for (i = 0; i < 3; i++) {
        v->rt->crude_base[i] = v->rt->crude[i];
        v->vel_twist[i] = c->twist[i];
    }
    v->rt->vel_us = 0u;
    for (i = 0; i < v->n; i++) {
        /* the acceleration that reaches the new speed within the tick (at least 1 % of wheel_accel, at most it) */
        const wl_real_t a = amin + (amax - amin) * wl_share(WL_FABS(c->speed[i] - v->vel_speed[i]), reach);
        v->vel_steer[i] = c->steer[i];
        v->vel_speed[i] = c->speed[i];
        v->rt->hal.steer_to(v->rt->hal.user, i, c->steer[i]);
        v->rt->hal.drive_at(v->rt->hal.user, i, c->speed[i], a);
    }
}

/* The fallback's tick: the driven twist scaled towards rest by wheel_accel dt at the fastest wheel (the angles
 * held); at rest the command's set-points and steering in place (WL_VELOCITY_STEERING); wheels that do not come
 * to rest within the time-out of STOPPING: STOPPING itself. */
static unsigned wl_blend_rest(const wl_rt_blend_vehicle_t *bd, void *rt_, wl_rt_blend_t *b, wl_real_t dt)
{
    const wl_rtv_t v = wl_view(bd->rt, rt_);
    const wl_cmd_view_t c = wl_cmd_at(bd->rt, (unsigned char *)rt_ + bd->trial);
    wl_real_t top = WL_C(0.0), f;
    unsigned ev = 0u;
    int i;
    for (i = 0; i < v.n; i++) {
        top = WL_FABS(v.vel_speed[i]) > top ? WL_FABS(v.vel_speed[i]) : top;
    }
    if (top > WL_C(0.0)) {
        f = WL_C(1.0) - wl_share(v.veh->wheel_accel * dt, top);
        for (i = 0; i < v.n; i++) {
            c.steer[i] = v.vel_steer[i];
            c.speed[i] = v.vel_speed[i] * f;
        }
        for (i = 0; i < 3; i++) {
            c.twist[i] = v.vel_twist[i] * f;
        }
        wl_blend_send(&v, &c, dt);
    } else if (wl_at_rest(&v) != 0) {
        wl_crude_now(&v);
        wl_copy_bytes((unsigned char *)rt_ + bd->rt->vel, (unsigned char *)rt_ + bd->goal, bd->rt->vel_size);
        b->phase = 0;
        wl_steer_phase(&v, v.vel_steer, WL_VELOCITY_STEERING, &ev);
    } else if (wl_since(v.rt, v.rt->phase_start_ms) > v.rt->phase_limit_ms) {
        b->phase = 0;
        wl_halt(&v);
        wl_stopping(&v, &ev);
    } else {
        /* the drives still coming to rest */
    }
    return ev;
}

/* Begin the fallback: slowing to rest (phase 2), with the time-out of STOPPING from the fastest speed. */
static unsigned wl_blend_fall(const wl_rtv_t *v, wl_rt_blend_t *b)
{
    b->phase = 2;
    v->rt->phase_start_ms = v->rt->clock_ms;
    v->rt->phase_limit_ms = wl_ms(WL_C(2.0) * v->veh->wheel_speed / v->veh->wheel_accel + WL_RT_MARGIN);
    return WL_EV_STEER_STOP;
}

/* The steered wheel whose steer set-point is farthest from the command's (0 on a vehicle with none, which never
 * transitions: its steer angles always hold). */
static int wl_blend_far(const wl_rtv_t *v, const wl_cmd_view_t *goal)
{
    wl_real_t far = WL_C(-1.0);
    int i, k = 0;
    for (i = 0; i < v->n; i++) {
        const wl_real_t e = WL_FABS(goal->steer[i] - v->vel_steer[i]);
        if (v->veh->steered[i] != 0u && e > far) {
            far = e;
            k = i;
        }
    }
    return k;
}

/* The rigid-body condition wheel i puts on a twist t at steer angle a: n . t = 0 (its contact point's velocity
 * along the angle), n into nv. */
static void wl_blend_normal(const wl_rtv_t *v, int i, wl_real_t a, wl_real_t nv[3])
{
    wl_real_t sa, ca;
    WL_SINCOS(a, &sa, &ca);
    nv[0] = -sa;
    nv[1] = ca;
    nv[2] = v->veh->wheel_x[i] * ca + v->veh->wheel_y[i] * sa;
}

/* The pair way's twist at u (0: the driven twist, 1: the command's) into x: the twist in which wheels k and j point
 * at their steer set-points moved the fraction u of the way to the command's (both steering linearly in u, the
 * rest of the wheels as the rigid-body motion has them), its size the projection of the straight way's twist at u
 * onto it (so no larger than that); where that turns more than 60 degrees from the straight way's twist (as where
 * the two wheels' conditions are parallel and fix none), the straight way's twist.  On a vehicle with fixed wheels
 * (all on one axle line: fixed wheels on two drive only straight and never steer) j is a fixed wheel, so the twist
 * rolls them all. */
static void wl_blend_pair(const wl_rtv_t *v, const wl_cmd_view_t *goal, const int kj[2], wl_real_t u, wl_real_t x[3])
{
    wl_real_t nk[3], nj[3], t[3], l[3], tt = WL_C(0.0), ll = WL_C(0.0), tl = WL_C(0.0);
    int i;
    wl_blend_normal(v, kj[0], v->vel_steer[kj[0]] + u * (goal->steer[kj[0]] - v->vel_steer[kj[0]]), nk);
    wl_blend_normal(v, kj[1], v->vel_steer[kj[1]] + u * (goal->steer[kj[1]] - v->vel_steer[kj[1]]), nj);
    t[0] = nk[1] * nj[2] - nk[2] * nj[1];
    t[1] = nk[2] * nj[0] - nk[0] * nj[2];
    t[2] = nk[0] * nj[1] - nk[1] * nj[0];
    for (i = 0; i < 3; i++) {
        l[i] = v->vel_twist[i] + u * (goal->twist[i] - v->vel_twist[i]);
        tt += t[i] * t[i];
        ll += l[i] * l[i];
        tl += t[i] * l[i];
    }
    if (!(tl * WL_FABS(tl) > WL_C(0.25) * tt * ll)) {
        /* more than 60 degrees from the straight way's twist, or no twist (tt or ll 0, or not finite) */
        for (i = 0; i < 3; i++) {
            x[i] = l[i];
        }
    } else {
        for (i = 0; i < 3; i++) {
            x[i] = t[i] * (tl / tt);
        }
    }
}

/* The way's twist at u into x (kj: the pair way of wheels kj, NULL: the straight segment). */
static void wl_blend_at(const wl_rtv_t *v, const wl_cmd_view_t *goal, const int *kj, wl_real_t u, wl_real_t x[3])
{
    int i;
    if (kj != NULL) {
        wl_blend_pair(v, goal, kj, u, x);
    } else {
        for (i = 0; i < 3; i++) {
            x[i] = v->vel_twist[i] + u * (goal->twist[i] - v->vel_twist[i]);
        }
    }
}

/* The largest step along a way to the command (pair: the pair way of wheels kj, else the straight segment) of
 * WL_BLEND_BISECT halvings whose set-points are within one tick of dt of the driven ones: its fraction of the way
 * (0: none), its set-points in *best.  *cand: scratch (best and cand swap). */
static wl_real_t wl_blend_step(const wl_rtv_t *v, const wl_cmd_view_t *goal, const int *kj, wl_real_t dt,
    wl_cmd_view_t *best, wl_cmd_view_t *cand)
{
    wl_real_t lo = WL_C(0.0), hi = WL_C(1.0), x[3];
    int k;
    for (k = 0; k < WL_BLEND_BISECT; k++) {
        const wl_real_t mid = WL_C(0.5) * (lo + hi);
        wl_blend_at(v, goal, kj, mid, x);
        if (wl_blend_try(v, x, dt, cand) != 0) {
            const wl_cmd_view_t t = *best;
            *best = *cand;
            *cand = t;
            lo = mid;
        } else {
            hi = mid;
        }
    }
    return lo;
}

/* The time a way from the driven twist to goal's (kj: the pair way of wheels kj, NULL: the straight way) takes at
 * the rates, estimated at WL_BLEND_SAMPLES points on it (between neighbours the slowest wheel's time, summed);
 * WL_BLEND_NEVER where the map fails on the way.  a, b: scratch. */
static wl_real_t wl_blend_way(const wl_rtv_t *v, const wl_cmd_view_t *goal, const int *kj, wl_cmd_view_t a,
    wl_cmd_view_t b)
{
    const wl_real_t *ps = v->vel_steer, *pv = v->vel_speed;
    wl_real_t total = WL_C(0.0), x[3];
    int k;
    for (k = 1; k <= WL_BLEND_SAMPLES; k++) {
        const wl_real_t u = (wl_real_t)k / (wl_real_t)WL_BLEND_SAMPLES;
        const wl_cmd_view_t t = a;
        wl_blend_at(v, goal, kj, u, x);
        {
            const wl_real_t step = wl_blend_cost(v, x, ps, pv, &a);
            if (step >= WL_BLEND_NEVER) {
                return WL_BLEND_NEVER;
            }
            total += step;
        }
        ps = a.steer;
        pv = a.speed;
        a = b;
        b = t;
    }
    return total;
}

/* One tick of the transition (the runtime in WL_VELOCITY_DRIVING): the largest step along the command's way. */
static unsigned wl_blend_tick(const wl_rt_blend_vehicle_t *bd, void *rt_, wl_rt_blend_t *b)
{
    const wl_rtv_t v = wl_view(bd->rt, rt_);
    const wl_cmd_view_t goal = wl_cmd_at(bd->rt, (unsigned char *)rt_ + bd->goal);
    wl_cmd_view_t best = wl_cmd_at(bd->rt, (unsigned char *)rt_ + bd->trial);
    wl_cmd_view_t cand = wl_cmd_at(bd->rt, (unsigned char *)rt_ + bd->trial + bd->rt->vel_size);
    const uint32_t us = (uint32_t)(v.rt->now - b->last);
    wl_real_t dt, lo;
    unsigned ev = 0u;
    if (us == 0u || us >= 0x80000000u) {
        b->last = v.rt->now;
        return 0u; /* no time passed (or a time behind): no step */
    }
    b->last = v.rt->now;
    dt = (wl_real_t)us * WL_C(1e-6);
    dt = dt < WL_BLEND_DT_MAX ? dt : WL_BLEND_DT_MAX;
    if (b->phase != 1) {
        return wl_blend_rest(bd, rt_, b, dt);
    }
    if (wl_blend_try(&v, goal.twist, dt, &best) != 0) {
        wl_blend_send(&v, &best, dt); /* the command reached */
        b->phase = 0;
        return 0u;
    }
    lo = wl_blend_step(&v, &goal, b->pair[1] >= 0 ? b->pair : NULL, dt, &best, &cand);
    if (lo > WL_C(0.0) && (wl_real_t)wl_since(v.rt, b->start_ms) * WL_C(1e-3) <= b->budget) {
        wl_blend_send(&v, &best, dt);
        return 0u;
    }
    /* no step, or too slow a one, to the command: slow to rest where the vehicle is, then steer in place */
    ev = wl_blend_fall(&v, b);
    return ev | wl_blend_rest(bd, rt_, b, dt);
}

void wl_rt_blend_init(const wl_rt_blend_vehicle_t *bd, void *rt)
{
    if (bd != NULL && rt != NULL) {
        wl_rt_blend_t *b = wl_blend_of(bd, rt);
        b->budget = WL_C(0.0);
        b->pair[0] = -1;
        b->pair[1] = -1;
        b->start_ms = 0u;
        b->last = 0u;
        b->phase = 0;
    }
}

wl_status_t wl_rt_velocity_blend(const wl_rt_blend_vehicle_t *bd, void *rt_, wl_status_t ik, const void *cmd,
    wl_time_t now)
{
    wl_rtv_t v;
    wl_cmd_view_t in;
    wl_rt_blend_t *b;
    wl_cmd_view_t s0, s1;
    wl_real_t dsteer = WL_C(0.0), top = WL_C(0.0), goal_top = WL_C(0.0), way;
    int i;
    if (bd == NULL || rt_ == NULL || cmd == NULL) {
        return WL_EINVAL;
    }
    v = wl_view(bd->rt, rt_);
    b = wl_blend_of(bd, rt_);
    if (b->phase == 0) {
        b->last = v.rt->now; /* the set-points were last sent at the latest call before this one */
    }
    b->phase = 0;
    wl_copy_bytes((unsigned char *)rt_ + bd->goal, cmd, bd->rt->vel_size);
    in = wl_cmd_at(bd->rt, (unsigned char *)rt_ + bd->goal);
    s0 = wl_cmd_at(bd->rt, (unsigned char *)rt_ + bd->trial);
    s1 = wl_cmd_at(bd->rt, (unsigned char *)rt_ + bd->trial + bd->rt->vel_size);
    if (ik != WL_OK || v.rt->state != WL_VELOCITY_DRIVING || v.rt->converging != 0
        || wl_steered_in(&v, in.steer) != 0) {
        return wl_rt_velocity(bd->rt, rt_, ik, cmd, now); /* as control.velocity_transition: stop */
    }
    (void)wl_advance(v.rt, now);
    wl_crude_now(&v);
    wl_abandon(&v);
#ifndef WL_NO_POSITION
    wl_finalize(&v);
#endif
    for (i = 0; i < v.n; i++) {
        dsteer = WL_FABS(in.steer[i] - v.vel_steer[i]) > dsteer ? WL_FABS(in.steer[i] - v.vel_steer[i]) : dsteer;
        top = WL_FABS(v.vel_speed[i]) > top ? WL_FABS(v.vel_speed[i]) : top;
        goal_top = WL_FABS(in.speed[i]) > goal_top ? WL_FABS(in.speed[i]) : goal_top;
    }
    v.rt->command_start_ms = v.rt->clock_ms;
    v.rt->error = WL_OK;
    /* the way: the straight one, or the quickest pair way of the wheel farthest from its new angle and another (a
     * fixed one on a vehicle with fixed wheels) */
    b->pair[0] = wl_blend_far(&v, &in);
    b->pair[1] = -1;
    way = wl_blend_way(&v, &in, NULL, s0, s1);
    for (i = 0; i < v.n; i++) {
        const int kj[2] = { b->pair[0], i };
        const wl_real_t t = i != b->pair[0] && (v.veh->kind == WL_FULLY_STEERED || v.veh->steered[i] == 0u)
            ? wl_blend_way(&v, &in, kj, s0, s1)
            : WL_BLEND_NEVER;
        if (t < way) {
            way = t;
            b->pair[1] = i;
        }
    }
    b->budget = WL_BLEND_FACTOR * way + WL_BLEND_SLACK;
    b->start_ms = v.rt->clock_ms;
    b->phase = 1;
    /* the way fails, or is slower than the fallback would be (to rest, steer, drive up): the fallback now */
    if (way > (top + goal_top) / v.veh->wheel_accel + dsteer / v.veh->steer_rate) {
        v.rt->pending_ev |= wl_blend_fall(&v, b);
    }
    return WL_OK;
}

unsigned wl_rt_step_blend(const wl_rt_blend_vehicle_t *bd, void *rt_, wl_time_t now)
{
    unsigned ev;
    wl_rt_blend_t *b;
    if (bd == NULL || rt_ == NULL) {
        return 0u;
    }
    ev = wl_rt_step(bd->rt, rt_, now);
    b = wl_blend_of(bd, rt_);
    if (b->phase != 0) {
        if (((const wl_rt_t *)rt_)->state == WL_VELOCITY_DRIVING) {
            ev |= wl_blend_tick(bd, rt_, b);
        } else {
            b->phase = 0; /* stopped, faulted or given a sequence: the transition is over */
        }
    }
    return ev;
}

wl_status_t wl_rt_stop(const wl_rt_vehicle_t *d, void *rt_, wl_time_t now)
{
    unsigned ev = 0u;
    wl_rtv_t v;
    if (rt_ == NULL) {
        return WL_EINVAL;
    }
    v = wl_view(d, rt_);
    (void)wl_advance(v.rt, now);
    wl_crude_now(&v);
    wl_abandon(&v);
    wl_halt(&v);
    if (v.rt->state != WL_FAULT) {
        wl_stopping(&v, &ev);
    }
    v.rt->pending_ev |= ev;
    return WL_OK;
}

wl_status_t wl_rt_clear_fault(const wl_rt_vehicle_t *d, void *rt_, wl_time_t now)
{
    unsigned ev = 0u;
    wl_rtv_t v;
    int i;
    if (rt_ == NULL) {
        return WL_EINVAL;
    }
    v = wl_view(d, rt_);
    (void)wl_advance(v.rt, now);
    (void)wl_read_all(&v);
    for (i = 0; i < v.n; i++) {
        if (v.meas[i].fault != 0) {
            return WL_EFAULT;
        }
    }
    if (v.rt->state == WL_FAULT) {
        v.rt->fault_wheel = -1;
        v.rt->error = WL_OK;
        wl_halt(&v);
        wl_stopping(&v, &ev);
    }
    v.rt->pending_ev |= ev;
    return WL_OK;
}

#ifndef WL_NO_POSITION
static int wl_arrived(const wl_rtv_t *v)
{
    const wl_segment_ref_t seg = wl_current(v);
    int i;
    for (i = 0; i < v->n; i++) {
        const wl_real_t tol = WL_RT_POS_TOL + WL_RT_POS_REL * WL_FABS(seg.drive[i]);
        if (WL_FABS(v->meas[i].position - seg.drive[i]) > tol) {
            return 0;
        }
    }
    return wl_at_rest(v);
}
#endif

/* The part of a step that changes state or talks to the motors (everything but steady driving). */
static unsigned wl_step_events(const wl_rt_vehicle_t *d, void *rt_, int fault_wheel, wl_real_t dt)
{
    wl_rtv_t v = wl_view(d, rt_);
    wl_rt_t *rt = v.rt;
    unsigned ev = rt->pending_ev;
    rt->pending_ev = 0u;
    wl_crude_now(&v);
#ifndef WL_NO_POSITION
    if (rt->partial_active && wl_at_rest(&v)) {
        wl_finalize(&v);
    }
#endif
    if (fault_wheel >= 0) {
        wl_abandon(&v);
        wl_halt_as(&v, 0);
        rt->fault_wheel = fault_wheel;
        rt->error = WL_EFAULT;
        ev |= WL_EV_FAULT;
        wl_set_state(rt, WL_FAULT, &ev);
        return ev;
    }
    switch (rt->state) {
#ifndef WL_NO_POSITION
    case WL_POSITION_STEERING: {
        /* with steering-axis offsets the wheels roll as they steer: done when steered in and rolled */
        const wl_real_t *off = wl_wheel_offsets(v.veh);
        if (wl_steered_in(&v, wl_current(&v).steer) != 0 && (off == NULL || wl_arrived(&v) != 0)) {
            rt->segment++;
            wl_begin_segment(&v, &ev);
        } else if (wl_since(rt, rt->phase_start_ms) > rt->phase_limit_ms) {
            wl_fail(&v, WL_ESTEER_TIMEOUT, &ev);
        } else if (off != NULL) {
            wl_roll_follow(&v, off, dt);
        } else {
            /* still steering */
        }
        break;
    }
    case WL_POSITION_DRIVING:
        if (wl_arrived(&v) != 0) {
            wl_advance_pose(rt->crude, wl_current(&v).twist, WL_C(1.0));
            rt->segment++;
            wl_begin_segment(&v, &ev);
        } else if (wl_since(rt, rt->phase_start_ms) > rt->phase_limit_ms) {
            wl_fail(&v, WL_EDRIVE_TIMEOUT, &ev);
        } else {
            /* still driving */
        }
        break;
#endif
    case WL_VELOCITY_STEERING:
    case WL_VELOCITY_DRIVING:
        if (wl_since(rt, rt->command_start_ms) >= rt->command_limit_ms) {
            wl_halt(&v);
            ev |= WL_EV_TIMEOUT;
            wl_stopping(&v, &ev);
        } else if (rt->state == WL_VELOCITY_DRIVING && rt->converging != 0) {
            wl_velocity_speeds(&v, 0, dt);
        } else if (rt->state == WL_VELOCITY_STEERING) {
            if (wl_steered_in(&v, v.vel_steer) != 0) {
                wl_start_velocity_drive(&v);
                wl_set_state(rt, WL_VELOCITY_DRIVING, &ev);
            } else if (wl_since(rt, rt->phase_start_ms) > rt->phase_limit_ms) {
                wl_fail(&v, WL_ESTEER_TIMEOUT, &ev);
            } else if (wl_wheel_offsets(v.veh) != NULL) {
                wl_roll_speeds(&v, dt); /* wheels offset from their steering axes roll as they steer */
            } else {
                /* still steering */
            }
        } else {
            /* driving on settled wheels: nothing to re-send */
        }
        break;
    case WL_STOPPING:
        if (wl_at_rest(&v) != 0) {
#ifndef WL_NO_POSITION
            if (rt->pending != 0) {
                rt->pending = 0;
                wl_begin_segment(&v, &ev); /* the sequence rt_position gave while the wheels were rolling */
            } else {
                wl_set_state(rt, WL_IDLE, &ev);
            }
#else
            wl_set_state(rt, WL_IDLE, &ev);
#endif
        } else if (wl_since(rt, rt->phase_start_ms) > rt->phase_limit_ms) {
            /* a drive that does not come to rest: latched as a fault (every motor told to stop) */
            wl_abandon(&v);
            wl_halt_as(&v, 0);
            rt->error = WL_EDRIVE_TIMEOUT;
            ev |= WL_EV_FAILED | WL_EV_FAULT;
            wl_set_state(rt, WL_FAULT, &ev);
        } else {
            /* still coming to rest */
        }
        break;
    case WL_IDLE:
    case WL_FAULT:
    default:
        break;
    }
    return ev;
}

unsigned wl_rt_step(const wl_rt_vehicle_t *d, void *rt_, wl_time_t now)
{
    wl_rtv_t v;
    wl_rt_t *rt;
    uint32_t dt_us;
    int fault;
    if (rt_ == NULL) {
        return 0u;
    }
    v = wl_view(d, rt_); /* never leaves this function: the compiler keeps what it needs in registers */
    rt = v.rt;
    dt_us = wl_advance(rt, now);
    fault = wl_read_all(&v);
    wl_odometry(&v);
    if (rt->state == WL_FAULT) {
        fault = -1; /* latched already */
    }
    if (rt->state == WL_VELOCITY_DRIVING) {
        /* The crude estimate of velocity driving is exp(twist * t) from where the drive began: only t is
         * counted here, the pose computed when it is read or the drive ends (wl_crude_now). */
        rt->vel_us = rt->vel_us > UINT32_MAX - dt_us ? UINT32_MAX : rt->vel_us + dt_us;
    }
    if (fault < 0 && !rt->partial_active && rt->state == WL_VELOCITY_DRIVING && !rt->converging
        && wl_since(rt, rt->command_start_ms) < rt->command_limit_ms) {
        const unsigned ev = rt->pending_ev; /* steady velocity driving: nothing changes */
        rt->pending_ev = 0u;
        return ev;
    }
    return wl_step_events(d, rt_, fault, (wl_real_t)dt_us * WL_C(1e-6));
}

wl_state_t wl_rt_state(const void *rt)
{
    return rt != NULL ? ((const wl_rt_t *)rt)->state : WL_FAULT;
}

wl_status_t wl_rt_error(const void *rt)
{
    return rt != NULL ? ((const wl_rt_t *)rt)->error : WL_EINVAL;
}

const wl_real_t *wl_rt_steer(const wl_rt_vehicle_t *d, const void *rt)
{
    return rt != NULL ? (const void *)((const unsigned char *)rt + d->steer) : NULL;
}

void wl_rt_pose(const wl_rt_vehicle_t *d, const void *rt_, wl_real_t crude[3], wl_real_t odom[3], wl_real_t *slip)
{
    const wl_rt_t *rt = (const wl_rt_t *)rt_;
    int i;
    if (rt == NULL) {
        return;
    }
    if (crude != NULL) {
        wl_crude_of(rt, (const void *)((const unsigned char *)rt_ + d->vel_twist), crude);
    }
    for (i = 0; i < 3; i++) {
        if (odom != NULL) {
            odom[i] = rt->odom[i];
        }
    }
    if (slip != NULL) {
        *slip = rt->slip;
    }
}

void wl_rt_set_pose(void *rt_, const wl_real_t pose[3])
{
    wl_rt_t *rt = (wl_rt_t *)rt_;
    int i;
    if (rt == NULL || pose == NULL) {
        return;
    }
    for (i = 0; i < 3; i++) {
        if (wl_fin(pose[i]) != 0) {
            rt->crude[i] = pose[i];
            rt->odom[i] = pose[i];
        }
        rt->crude_base[i] = rt->crude[i]; /* a velocity drive goes on from here */
    }
    rt->vel_us = 0u;
}

void wl_rt_gyro(void *rt_, wl_real_t heading)
{
    wl_rt_t *rt = (wl_rt_t *)rt_;
    if (rt == NULL) {
        return;
    }
    if (!wl_fin(heading) || WL_FABS(heading) > WL_INPUT_MAX) {
        rt->gyro_on = 0; /* a lost reading: the wheels' yaw until the next one */
        return;
    }
    if (!rt->gyro_on) {
        rt->gyro_last = heading; /* the first reading (or the first after a lost one) is the reference */
    }
    rt->gyro = heading;
    rt->gyro_on = 1;
}

/* The coefficients of the SE(2) exponential's translation, V(w) = [a -b; b a]: k = (a, b, da/dw, db/dw),
 * a = sin(w)/w, b = (1 - cos w)/w; for |w| <= 0.5 from their Taylor series (the first term left out below
 * 1e-8), else from one sincos. */
static void wl_exp_coef(wl_real_t w, wl_real_t k[4])
{
    const wl_real_t w2 = w * w;
    if (WL_FABS(w) <= WL_C(0.5)) {
        /* clang-format off */
        k[0] = WL_C(1.0) - w2 * (WL_C(1.0) / WL_C(6.0)) * (WL_C(1.0) - w2 * (WL_C(1.0) / WL_C(20.0))
            * (WL_C(1.0) - w2 * (WL_C(1.0) / WL_C(42.0)) * (WL_C(1.0) - w2 * (WL_C(1.0) / WL_C(72.0)))));
        k[1] = w * WL_C(0.5) * (WL_C(1.0) - w2 * (WL_C(1.0) / WL_C(12.0)) * (WL_C(1.0) - w2
            * (WL_C(1.0) / WL_C(30.0)) * (WL_C(1.0) - w2 * (WL_C(1.0) / WL_C(56.0)))));
        k[2] = -w * (WL_C(1.0) / WL_C(3.0)) * (WL_C(1.0) - w2 * (WL_C(1.0) / WL_C(10.0)) * (WL_C(1.0) - w2
            * (WL_C(1.0) / WL_C(28.0)) * (WL_C(1.0) - w2 * (WL_C(1.0) / WL_C(54.0)))));
        k[3] = WL_C(0.5) * (WL_C(1.0) - w2 * (WL_C(1.0) / WL_C(4.0)) * (WL_C(1.0) - w2 * (WL_C(1.0) / WL_C(18.0))
            * (WL_C(1.0) - w2 * (WL_C(1.0) / WL_C(40.0)))));
        /* clang-format on */
    } else {
        wl_real_t s, c;
        WL_SINCOS(w, &s, &c);
        k[0] = s / w;
        k[1] = (WL_C(1.0) - c) / w;
        k[2] = (c - k[0]) / w;
        k[3] = (s - k[1]) / w;
    }
}

/* out += A S A^T (3 x 3, row-major). */
static void wl_sandwich(const wl_real_t a[9], const wl_real_t s[9], wl_real_t out[9])
{
    wl_real_t as[9];
    int r, j, k;
    for (r = 0; r < 3; r++) {
        for (j = 0; j < 3; j++) {
            as[3 * r + j] = a[3 * r] * s[j] + a[3 * r + 1] * s[3 + j] + a[3 * r + 2] * s[6 + j];
        }
    }
    for (r = 0; r < 3; r++) {
        for (j = 0; j < 3; j++) {
            for (k = 0; k < 3; k++) {
                out[3 * r + j] += as[3 * r + k] * a[3 * j + k];
            }
        }
    }
}

/* The runtime's covariance, found through its vehicle's odometry descriptor. */
static wl_rt_odo_t *wl_odo(const wl_rt_odo_vehicle_t *o, void *rt)
{
    return (wl_rt_odo_t *)(void *)((unsigned char *)rt + o->odo);
}

/* The twist the odometry step just booked, from what it left: the rolling vectors u (odo_u) and, with the gyro's
 * yaw, the heading change (wrapped as wl_odom_advance wrapped it); the fit of wl_fit_twist, in the same order. */
static void wl_booked_twist(const wl_vehicle_t *veh, const wl_real_t *u, const wl_real_t *yaw, wl_real_t tw[3])
{
    const int n = veh->n_wheels, m = 2 * n;
    const wl_real_t *P = veh->odo_p;
    int i, r;
    for (r = 0; r < 3; r++) {
        tw[r] = WL_C(0.0);
        for (i = 0; i < m; i++) {
            tw[r] += P[r * m + i] * u[i];
        }
    }
    if (yaw != NULL) {
        tw[0] = WL_C(0.0);
        tw[1] = WL_C(0.0);
        tw[2] = *yaw;
        for (i = 0; i < n; i++) {
            tw[0] += u[2 * i] + *yaw * veh->wheel_y[i];
            tw[1] += u[2 * i + 1] - *yaw * veh->wheel_x[i];
        }
        tw[0] /= (wl_real_t)n;
        tw[1] = veh->kind == WL_SKID_STEERED ? WL_C(0.0) : tw[1] / (wl_real_t)n;
    }
}

/* P <- F P F^T + G S G^T over the step from odo->pose = p0 to rt->odom = p1 = p0 * exp(tw) (wl_odom_advance,
 * linearised exactly): S the twist's covariance (wl_twist_cov of the step's rolling vectors u), F = d p1 / d p0 =
 * [1 0 -(y1 - y0); 0 1 x1 - x0; 0 0 1], G = d p1 / d tw = [R(h0) V(w), R(h0) V'(w) (vx, vy); 0 0 1]. */
static void wl_odo_propagate(const wl_rt_vehicle_t *d, const wl_rt_odo_vehicle_t *o, const wl_rt_t *rt,
    const wl_real_t *u, wl_rt_odo_t *odo)
{
    const wl_real_t *p0 = odo->pose, *p1 = rt->odom;
    wl_real_t tw[3], sig[9], f[9], g[9], prev[9], k[4], yaw, s, c, lx, ly;
    wl_real_t *P = odo->cov;
    int i;
    yaw = p1[2] - p0[2];
    yaw = yaw > WL_PI ? yaw - WL_C(2.0) * WL_PI : (yaw < -WL_PI ? yaw + WL_C(2.0) * WL_PI : yaw);
    wl_booked_twist(d->veh, u, rt->gyro_on != 0 ? &yaw : NULL, tw);
    if (!wl_arg_ok(WL_FABS(tw[0]) + WL_FABS(tw[1]) + WL_FABS(tw[2]))) {
        return; /* refused: the pose stood */
    }
    wl_twist_cov(d->veh, u, rt->gyro_on, o->noise[0], o->noise[1], sig);
    wl_exp_coef(tw[2], k);
    WL_SINCOS(p0[2], &s, &c);
    lx = k[2] * tw[0] - k[3] * tw[1]; /* V'(w) (vx, vy) */
    ly = k[3] * tw[0] + k[2] * tw[1];
    g[0] = c * k[0] - s * k[1]; /* R(h0) V(w) */
    g[1] = -c * k[1] - s * k[0];
    g[2] = c * lx - s * ly;
    g[3] = s * k[0] + c * k[1];
    g[4] = c * k[0] - s * k[1];
    g[5] = s * lx + c * ly;
    g[6] = WL_C(0.0);
    g[7] = WL_C(0.0);
    g[8] = WL_C(1.0);
    for (i = 0; i < 9; i++) {
        f[i] = (i % 4 == 0) ? WL_C(1.0) : WL_C(0.0);
        prev[i] = P[i];
        P[i] = WL_C(0.0);
    }
    f[2] = -(p1[1] - p0[1]);
    f[5] = p1[0] - p0[0];
    wl_sandwich(f, prev, P);
    wl_sandwich(g, sig, P);
}

void wl_rt_odo_book(const wl_rt_vehicle_t *d, const wl_rt_odo_vehicle_t *o, void *rt_)
{
    const wl_rt_t *rt = (const wl_rt_t *)rt_;
    wl_rt_odo_t *odo;
    int i;
    if (rt == NULL) {
        return;
    }
    odo = wl_odo(o, rt_);
    if (o->noise[0] + o->noise[1] > WL_C(0.0)) { /* without noise the covariance stays 0 */
        wl_odo_propagate(d, o, rt, (const wl_real_t *)(const void *)((const unsigned char *)rt_ + d->odo_u), odo);
    }
    for (i = 0; i < 3; i++) {
        odo->pose[i] = rt->odom[i];
    }
}

void wl_rt_odo_reset(const wl_rt_odo_vehicle_t *o, void *rt_, int known)
{
    const wl_rt_t *rt = (const wl_rt_t *)rt_;
    wl_rt_odo_t *odo;
    int i;
    if (rt == NULL || known == 0) {
        return;
    }
    odo = wl_odo(o, rt_);
    for (i = 0; i < 9; i++) {
        odo->cov[i] = WL_C(0.0);
    }
    for (i = 0; i < 3; i++) {
        odo->pose[i] = rt->odom[i];
    }
}

void wl_rt_pose_cov(const wl_rt_odo_vehicle_t *o, const void *rt, wl_real_t cov[9])
{
    const wl_rt_odo_t *odo;
    int i;
    if (rt == NULL || cov == NULL) {
        return;
    }
    odo = (const wl_rt_odo_t *)(const void *)((const unsigned char *)rt + o->odo);
    for (i = 0; i < 9; i++) {
        cov[i] = odo->cov[i];
    }
}
