/*
 * C-level checks of one generated vehicle, built with every warning and with
 * AddressSanitizer + UndefinedBehaviorSanitizer.  Compiled once per vehicle:
 *     cc -DVEH=rocky8 -DVEH_U=ROCKY8 -I generated/rocky8 -I generated/wl -I targets ...
 * Exit status 0: every check passed; otherwise the first failure is printed.
 */
#include "wl_veh.h"

#include <math.h>
#include <stdio.h>
#include <string.h>


static int failures;

#define CHECK(cond)                                                         \
    do {                                                                    \
        if (!(cond)) {                                                      \
            printf("%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond); \
            failures++;                                                     \
        }                                                                   \
    } while (0)

static int finite_seq(const F(sequence_t) *s)
{
    unsigned k;
    int i;
    if (!isfinite(s->pose[0]) || !isfinite(s->pose[1]) || !isfinite(s->pose[2]) || !isfinite(s->cost)) {
        return 0;
    }
    for (k = 0; k < s->count; k++) {
        for (i = 0; i < VEH_N; i++) {
            if (!isfinite(s->segment[k].steer[i]) || !isfinite(s->segment[k].drive[i])) {
                return 0;
            }
        }
    }
    return 1;
}

static void check_seq(wl_status_t st, const F(sequence_t) *s)
{
    unsigned k;
    int i;
    CHECK(finite_seq(s));
    CHECK(s->count <= 4u);
    if (st != WL_OK) {
        CHECK(s->count == 0u);
        return;
    }
    for (k = 0; k < s->count; k++) {
        for (i = 0; i < VEH_N; i++) {
            const wl_real_t a = s->segment[k].steer[i];
            CHECK(a >= F(wheel_steered)[i] * (U(STEER_MIN) - WL_C(1e-5)));
            CHECK(a <= F(wheel_steered)[i] * (U(STEER_MAX) + WL_C(1e-5)));
        }
    }
    CHECK(s->pose[2] > -WL_PI - WL_C(1e-6) && s->pose[2] <= WL_PI + WL_C(1e-6));
}

/* Deterministic pseudo-random numbers over many magnitudes. */
static unsigned long rng_state = 12345u;
static wl_real_t rnd(void)
{
    static const wl_real_t mags[] = { WL_C(1e-9), WL_C(1e-3), WL_C(1.0), WL_C(10.0), WL_C(1e3), WL_C(1e5) };
    unsigned long r;
    rng_state = rng_state * 1103515245u + 12345u;
    r = (rng_state >> 8) & 0xffffu;
    return (wl_real_t)((double)r / 32768.0 - 1.0) * mags[(rng_state >> 4) % 6u];
}

/* A HAL whose motors obey at once; it counts every non-finite value it is sent. */
typedef struct {
    wl_wheel_state_t w[VEH_N];
    int nonfinite;
    int fault_wheel;
    long calls; /* motor commands sent (steer_to, drive_to, drive_at, set_home, stop_all) */
} fake_t;

static void fk_check(fake_t *f, wl_real_t x)
{
    f->calls++;
    if (!isfinite(x)) {
        f->nonfinite++;
    }
}
static void fk_steer_to(void *u, int i, wl_real_t a)
{
    fake_t *f = (fake_t *)u;
    fk_check(f, a);
    f->w[i].steer = a;
}
static void fk_drive_to(void *u, int i, wl_real_t p, wl_real_t v, wl_real_t a)
{
    fake_t *f = (fake_t *)u;
    fk_check(f, p);
    fk_check(f, v);
    fk_check(f, a);
    f->w[i].position = p;
    f->w[i].velocity = WL_C(0.0);
}
static void fk_drive_at(void *u, int i, wl_real_t v, wl_real_t a)
{
    fake_t *f = (fake_t *)u;
    fk_check(f, v);
    fk_check(f, a);
    f->w[i].velocity = v;
}
static void fk_read(void *u, int i, wl_wheel_state_t *s)
{
    fake_t *f = (fake_t *)u;
    *s = f->w[i];
    s->fault = i == f->fault_wheel;
}
static void fk_set_home(void *u, int i)
{
    ((fake_t *)u)->calls++;
    ((fake_t *)u)->w[i].position = WL_C(0.0);
}
static void fk_stop_all(void *u, wl_real_t a)
{
    fake_t *f = (fake_t *)u;
    int i;
    fk_check(f, a);
    for (i = 0; i < VEH_N; i++) {
        f->w[i].velocity = WL_C(0.0);
    }
}

static void runtime_checks(void)
{
    F(runtime_t) rt;
    F(sequence_t) seq;
    fake_t fk;
    wl_hal_t hal = { 0, fk_steer_to, fk_drive_to, fk_drive_at, fk_read, fk_set_home, fk_stop_all };
    wl_time_t t = 4294000000u; /* just before the microsecond clock wraps */
    int k;
    memset(&fk, 0, sizeof fk);
    fk.fault_wheel = -1;
    hal.user = &fk;
    CHECK(F(rt_init)(NULL, &hal, t) == WL_EINVAL);
    hal.read = NULL;
    CHECK(F(rt_init)(&rt, &hal, t) == WL_EINVAL);
    hal.read = fk_read;
    CHECK(F(rt_init)(&rt, &hal, t) == WL_OK && F(rt_state)(&rt) == WL_IDLE);
    CHECK(F(rt_step)(NULL, t) == 0u);
    CHECK(F(rt_velocity)(&rt, (wl_real_t)NAN, WL_C(0.0), WL_C(0.0), t) == WL_EINVAL && F(rt_state)(&rt) == WL_IDLE);
    CHECK(F(rt_position)(&rt, NULL, t) == WL_EINVAL);
    /* a move, driven by motors that arrive at once, with abusive clocks in between */
    CHECK(F(turn)(WL_C(0.3), F(rt_steer)(&rt), &seq) == WL_OK || F(arc)(WL_C(5.0), WL_C(0.3), NULL, &seq) == WL_OK);
    CHECK(F(rt_position)(&rt, &seq, t) == WL_OK);
    for (k = 0; k < 50 && F(rt_state)(&rt) != WL_IDLE; k++) {
        t += 10000u; /* 10 ms, across the wrap */
        (void)F(rt_step)(&rt, k % 3 == 1 ? t - 5000000u : (k % 7 == 3 ? t + 0x80000000u : t)); /* behind: no time */
    }
    CHECK(F(rt_state)(&rt) == WL_IDLE);
    /* a velocity command, then a fault: latched, commands refused, cleared */
    CHECK(F(rt_velocity)(&rt, WL_C(0.05), WL_C(0.0), WL_C(0.0), t) == WL_OK);
    fk.fault_wheel = 0;
    (void)F(rt_step)(&rt, t += 10000u);
    CHECK(F(rt_state)(&rt) == WL_FAULT);
    CHECK(F(rt_velocity)(&rt, WL_C(0.05), WL_C(0.0), WL_C(0.0), t) == WL_EFAULT);
    CHECK(F(rt_clear_fault)(&rt, t) == WL_EFAULT);
    fk.fault_wheel = -1;
    CHECK(F(rt_clear_fault)(&rt, t) == WL_OK);
    (void)F(rt_step)(&rt, t += 10000u);
    CHECK(F(rt_state)(&rt) == WL_IDLE);
    /* a gyro that says the vehicle did not turn: the odometry's heading stays, the wheels' turn is slip;
     * a NaN heading switches the gyro off, nothing non-finite reaches the estimates */
    {
        wl_real_t crude[3], odom[3], slip0, slip1;
        F(rt_gyro)(NULL, WL_C(0.0));
        F(rt_pose)(&rt, crude, odom, &slip0);
        F(rt_gyro)(&rt, WL_C(1.0));
        CHECK(F(turn)(WL_C(0.3), F(rt_steer)(&rt), &seq) == WL_OK || F(arc)(WL_C(5.0), WL_C(0.3), NULL, &seq) == WL_OK);
        CHECK(F(rt_position)(&rt, &seq, t) == WL_OK);
        for (k = 0; k < 50 && F(rt_state)(&rt) != WL_IDLE; k++) {
            F(rt_gyro)(&rt, k == 7 ? (wl_real_t)NAN : WL_C(1.0));
            (void)F(rt_step)(&rt, t += 10000u);
        }
        F(rt_pose)(&rt, crude, odom, &slip1);
        CHECK(F(rt_state)(&rt) == WL_IDLE && isfinite(odom[0]) && isfinite(odom[1]) && isfinite(odom[2]) && isfinite(slip1));
        CHECK(slip1 > slip0 && WL_FABS(crude[2] - odom[2]) > WL_C(0.2));
        F(rt_gyro)(&rt, (wl_real_t)INFINITY);
    }
    /* a sensor reading NaN is a fault, never a number acted on */
    fk.w[1].position = (wl_real_t)NAN;
    (void)F(rt_step)(&rt, t += 10000u);
    CHECK(F(rt_state)(&rt) == WL_FAULT);
    CHECK(fk.nonfinite == 0);
}

/* rt_position checks a whole sequence before it acts: each tampering below is refused with WL_EINVAL,
 * no motor command is sent and the motion under way keeps going. */
static void position_checks(void)
{
    F(runtime_t) rt;
    F(sequence_t) good, bad;
    fake_t fk;
    wl_hal_t hal = { 0, fk_steer_to, fk_drive_to, fk_drive_at, fk_read, fk_set_home, fk_stop_all };
    wl_time_t t = 1000u;
    unsigned k, drive_seg, steer_seg = 99u;
    int i, m, fixed = -1, steered = -1;
    long calls;
    memset(&fk, 0, sizeof fk);
    fk.fault_wheel = -1;
    hal.user = &fk;
    CHECK(F(rt_init)(&rt, &hal, t) == WL_OK);
    for (i = 0; i < VEH_N; i++) {
        if (F(wheel_steered)[i]) {
            steered = i;
        } else {
            fixed = i;
        }
    }
    /* the longest motions the kinematics make are accepted */
    if (F(arc)(WL_INPUT_MAX, WL_INPUT_MAX, NULL, &good) == WL_OK) {
        CHECK(F(rt_position)(&rt, &good, t) == WL_OK);
    }
    if (F(move)(-WL_INPUT_MAX, WL_INPUT_MAX, NULL, &good) == WL_OK) {
        CHECK(F(rt_position)(&rt, &good, t) == WL_OK);
    }
    CHECK(F(rt_stop)(&rt, t) == WL_OK);
    CHECK(F(arc)(WL_C(2.0), WL_C(0.2), NULL, &good) == WL_OK && good.count >= 1u);
    drive_seg = good.count - 1u;
    for (k = 0; k < good.count; k++) {
        if (good.segment[k].mode == WL_STEERING_IN_PLACE) {
            steer_seg = k;
        }
    }
    CHECK(F(rt_position)(&rt, &good, t) == WL_OK); /* under way (the fake motors arrive at the next step) */
    CHECK(F(rt_state)(&rt) == WL_POSITION_STEERING || F(rt_state)(&rt) == WL_POSITION_DRIVING);
    for (m = 0; m < 19; m++) {
        const wl_state_t before = F(rt_state)(&rt);
        memcpy(&bad, &good, sizeof bad);
        switch (m) {
        case 0: bad.count = WL_MAX_SEGMENTS + 1u; break;
        case 1: bad.count = 0xffffffffu; break;
        case 2: memset(&bad.segment[drive_seg].mode, 0xff, sizeof bad.segment[drive_seg].mode); break;
        case 3: bad.segment[drive_seg].mode = (wl_mode_t)(WL_TURNING_IN_PLACE + 1); break;
        case 4: bad.segment[drive_seg].drive[0] = (wl_real_t)NAN; break;
        case 5: bad.segment[drive_seg].drive[0] = -(wl_real_t)INFINITY; break;
        case 6: bad.segment[drive_seg].drive[0] = U(RT_DRIVE_MAX) * WL_C(1.01); break;
        case 7: bad.segment[drive_seg].twist[2] = U(RT_DRIVE_MAX) * WL_C(1.01); break;
        case 8: bad.segment[drive_seg].length = (wl_real_t)NAN; break;
        case 9: bad.segment[drive_seg].icr[1] = (wl_real_t)INFINITY; break;
        case 10: bad.segment[drive_seg].heading = (wl_real_t)NAN; break;
        case 11: bad.segment[drive_seg].steer[0] = (wl_real_t)NAN; break;
        case 12:
            if (steered < 0) continue;
            bad.segment[drive_seg].steer[steered] = U(STEER_MAX) + WL_C(0.01);
            break;
        case 13:
            if (steered < 0) continue;
            bad.segment[drive_seg].steer[steered] = U(STEER_MIN) - WL_C(0.01);
            break;
        case 14:
            if (steered < 0) continue;
            bad.segment[drive_seg].steer[steered] = WL_C(50.0);
            break;
        case 15:
            if (fixed < 0) continue;
            bad.segment[drive_seg].steer[fixed] = WL_C(0.1);
            break;
        case 16:
            if (steer_seg == 99u) continue;
            bad.segment[steer_seg].drive[0] = WL_C(0.5);
            break;
        case 17:
            if (steer_seg == 99u) continue;
            bad.segment[steer_seg].steer[steered] = WL_C(3.0);
            break;
        default: bad.segment[drive_seg].twist[0] = (wl_real_t)NAN; break;
        }
        calls = fk.calls;
        CHECK(F(rt_position)(&rt, &bad, t) == WL_EINVAL);
        CHECK(fk.calls == calls && F(rt_state)(&rt) == before);
    }
    /* at the edges: a steered wheel at its limit, a drive just inside the bound */
    memcpy(&bad, &good, sizeof bad);
    if (steered >= 0) {
        bad.segment[drive_seg].steer[steered] = U(STEER_MAX);
    }
    bad.segment[drive_seg].drive[0] = U(RT_DRIVE_MAX) * WL_C(0.99);
    CHECK(F(rt_position)(&rt, &bad, t) == WL_OK);
    CHECK(fk.nonfinite == 0);
}

int main(void)
{
    F(sequence_t) seq;
    F(wheel_cmd_t) cmd;
    wl_real_t prev[VEH_N], steer[VEH_N], drive[VEH_N], tw[3] = { WL_C(1.0), WL_C(0.0), WL_C(0.1) }, pose[3];
    const wl_real_t bad[] = { (wl_real_t)NAN, (wl_real_t)INFINITY, -(wl_real_t)INFINITY, WL_C(2e6) };
    int i, b, n;

    /* NULL outputs */
    CHECK(F(arc)(WL_C(1.0), WL_C(0.0), NULL, NULL) == WL_EINVAL);
    CHECK(F(velocity)(WL_C(1.0), WL_C(0.0), WL_C(0.0), NULL, NULL) == WL_EINVAL);
    CHECK(F(twist_to_wheels)(NULL, NULL, steer, drive) == WL_EINVAL);
    CHECK(F(twist_pose)(tw, NULL) == WL_EINVAL);

    /* Zero moves are empty sequences. */
    CHECK(F(arc)(WL_C(0.0), WL_C(0.0), NULL, &seq) == WL_OK && seq.count == 0u);
    CHECK(F(turn)(WL_C(0.0), NULL, &seq) == WL_OK && seq.count == 0u);
    CHECK(F(move)(WL_C(0.0), WL_C(0.0), NULL, &seq) == WL_OK && seq.count == 0u);

    /* Bad numbers: an error, an empty sequence, nothing non-finite. */
    for (b = 0; b < 4; b++) {
        wl_status_t st;
        st = F(arc)(bad[b], WL_C(1.0), NULL, &seq);
        CHECK(st == WL_EINVAL);
        check_seq(st, &seq);
        st = F(arc)(WL_C(1.0), bad[b], NULL, &seq);
        CHECK(st == WL_EINVAL);
        check_seq(st, &seq);
        st = F(move)(bad[b], WL_C(1.0), NULL, &seq);
        CHECK(st == WL_EINVAL);
        check_seq(st, &seq);
        st = F(move_pose)(WL_C(1.0), WL_C(1.0), bad[b], NULL, &seq);
        CHECK(st == WL_EINVAL);
        check_seq(st, &seq);
        st = F(velocity)(bad[b], WL_C(0.0), WL_C(0.0), NULL, &cmd);
        CHECK(st == WL_EINVAL && cmd.scale == WL_C(0.0));
        for (i = 0; i < VEH_N; i++) {
            prev[i] = bad[b];
        }
        /* A vehicle without steered wheels does not read prev_steer (the header says so). */
        CHECK(F(arc)(WL_C(1.0), WL_C(0.3), prev, &seq) == (U(HAS_STEERING) ? WL_EINVAL : WL_OK));
        CHECK(F(velocity)(WL_C(1.0), WL_C(0.3), WL_C(0.0), prev, &cmd) == (U(HAS_STEERING) ? WL_EINVAL : WL_OK));
        for (i = 0; i < VEH_N; i++) {
            CHECK(isfinite(cmd.steer[i]) && isfinite(cmd.speed[i]));
        }
    }

    /* Many commands over many magnitudes: never a crash, never a non-finite output. */
    for (n = 0; n < 20000; n++) {
        wl_status_t st;
        const wl_real_t a = rnd(), c = rnd(), h = rnd();
        for (i = 0; i < VEH_N; i++) {
            prev[i] = rnd() > WL_C(0.0) ? WL_C(0.5) : WL_C(-0.5);
        }
        switch (n % 7) {
        case 0: st = F(arc)(a, h, prev, &seq); break;
        case 1: st = F(turn)(h, prev, &seq); break;
        case 2: st = F(crab)(a, c, prev, &seq); break;
        case 3: st = F(move)(a, c, prev, &seq); break;
        case 4: st = F(move_pose)(a, c, h, prev, &seq); break;
        case 5: st = F(two_arc)(a, c, h, prev, &seq); break;
        default:
            st = F(velocity)(a, c, U(KIND) == WL_FULLY_STEERED ? h : WL_C(0.0), prev, &cmd);
            for (i = 0; i < VEH_N; i++) {
                CHECK(isfinite(cmd.steer[i]) && isfinite(cmd.speed[i]));
            }
            CHECK(isfinite(cmd.scale) && cmd.scale <= WL_C(1.0));
            continue;
        }
        CHECK(st == WL_OK || st == WL_ESTEER_LIMIT || st == WL_EUNSUPPORTED || st == WL_ENO_SOLUTION
            || (st == WL_EINVAL && (WL_FABS(a) > WL_INPUT_MAX || WL_FABS(c) > WL_INPUT_MAX)));
        check_seq(st, &seq);
    }

    /* odometry_step with a pose beyond WL_INPUT_MAX: refused, the pose kept, every output zeroed */
    {
        wl_real_t p[3] = { WL_C(2e6), WL_C(0.0), WL_C(0.0) }, twr[3] = { WL_C(1.0), WL_C(1.0), WL_C(1.0) }, res[VEH_N];
        for (i = 0; i < VEH_N; i++) {
            steer[i] = WL_C(0.0);
            drive[i] = WL_C(0.1);
            res[i] = WL_C(1.0);
        }
        CHECK(F(odometry_step)(p, steer, drive, NULL, twr, res) == WL_EINVAL && p[0] == WL_C(2e6));
        CHECK(twr[0] == WL_C(0.0) && twr[1] == WL_C(0.0) && twr[2] == WL_C(0.0));
        for (i = 0; i < VEH_N; i++) {
            CHECK(res[i] == WL_C(0.0));
        }
    }
    CHECK(F(twist_to_wheels)(tw, NULL, steer, drive) == WL_OK);
    CHECK(F(twist_pose)(tw, pose) == WL_OK && isfinite(pose[0]) && pose[2] == WL_C(0.1));
    runtime_checks();
    position_checks();
    if (failures == 0) {
        printf("ok\n");
    }
    return failures != 0;
}
