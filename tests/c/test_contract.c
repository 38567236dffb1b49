/*
 * The argument contract of one generated vehicle's public C API, function by function (the headers'
 * comments): a NULL pointer where an output or the runtime is required, and a NaN, infinite or
 * |x| > WL_INPUT_MAX argument, give WL_EINVAL (the outputs zeroed where the header says so) and nothing is
 * sent to a motor; the optional outputs (NULL allowed) are skipped; the runtime's accessors answer a NULL
 * runtime with their stated defaults; a faulted runtime refuses motions with WL_EFAULT until the fault
 * is cleared; rt_set_pose keeps the parts of the pose it is given that are not finite.  Written for
 * issue 22 point 11 (tests/coverage/run.py: branches no other test took).  Compiled once per vehicle:
 *     cc -DVEH=rocky8 -DVEH_U=ROCKY8 -I generated/rocky8 -I generated/wl -I targets ...
 * Prints "ok" (exit 0), or each failed check and exits 1.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "wl_veh.h"

static int failures;

#define CHECK(cond)                                                         \
    do {                                                                    \
        if (!(cond)) {                                                      \
            printf("%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond); \
            failures++;                                                     \
        }                                                                   \
    } while (0)

/* Ideal motors: each arrives at once; the HAL calls are counted, a fault can be set on wheel 0. */
typedef struct {
    wl_real_t steer[VEH_N], pos[VEH_N], vel[VEH_N];
    long calls;
    int fault;
} motors_t;

static void m_steer_to(void *u, int i, wl_real_t a)
{
    motors_t *m = (motors_t *)u;
    m->steer[i] = a;
    m->calls++;
}

static void m_drive_to(void *u, int i, wl_real_t p, wl_real_t s, wl_real_t a)
{
    motors_t *m = (motors_t *)u;
    (void)s;
    (void)a;
    m->pos[i] = p;
    m->vel[i] = WL_C(0.0);
    m->calls++;
}

static void m_drive_at(void *u, int i, wl_real_t v, wl_real_t a)
{
    motors_t *m = (motors_t *)u;
    (void)a;
    m->vel[i] = v;
    m->calls++;
}

static void m_read(void *u, int i, wl_wheel_state_t *st)
{
    const motors_t *m = (const motors_t *)u;
    st->steer = m->steer[i];
    st->position = m->pos[i];
    st->velocity = m->vel[i];
    st->fault = i == 0 ? m->fault : 0;
}

static void m_set_home(void *u, int i)
{
    motors_t *m = (motors_t *)u;
    m->pos[i] = WL_C(0.0);
}

static void m_stop_all(void *u, wl_real_t accel)
{
    motors_t *m = (motors_t *)u;
    int i;
    (void)accel;
    for (i = 0; i < VEH_N; i++) {
        m->vel[i] = WL_C(0.0);
    }
    m->calls++;
}

static int all_zero(const wl_real_t *x, int n)
{
    int i;
    for (i = 0; i < n; i++) {
        if (x[i] != WL_C(0.0)) {
            return 0;
        }
    }
    return 1;
}

static void kinematics(void)
{
    const wl_real_t nan = (wl_real_t)NAN, big = WL_INPUT_MAX * WL_C(2.0);
    const wl_real_t tw[3] = { WL_C(0.3), WL_C(0.0), WL_C(0.1) };
    wl_real_t prev_bad[VEH_N], steer[VEH_N], drive[VEH_N], res[VEH_N], twist[3], pose[3];
    F(sequence_t) seq;
    int i, k;
    for (i = 0; i < VEH_N; i++) {
        prev_bad[i] = i == VEH_N - 1 ? nan : WL_C(0.0);
        steer[i] = WL_C(0.0);
        drive[i] = WL_C(0.1);
    }
    /* the sequence functions: no output, or a bad argument */
    CHECK(F(velocity)(WL_C(0.5), WL_C(0.0), WL_C(0.0), NULL, NULL) == WL_EINVAL);
    CHECK(F(arc)(WL_C(1.0), WL_C(0.1), NULL, NULL) == WL_EINVAL);
    CHECK(F(turn)(WL_C(0.5), NULL, NULL) == WL_EINVAL);
    CHECK(F(crab)(WL_C(1.0), WL_C(0.5), NULL, NULL) == WL_EINVAL);
    CHECK(F(move)(WL_C(1.0), WL_C(0.5), NULL, NULL) == WL_EINVAL);
    CHECK(F(move_pose)(WL_C(1.0), WL_C(0.5), WL_C(0.2), NULL, NULL) == WL_EINVAL);
    CHECK(F(two_arc)(WL_C(1.0), WL_C(0.5), WL_C(0.2), NULL, NULL) == WL_EINVAL);
    CHECK(F(move_pose)(nan, WL_C(0.5), WL_C(0.2), NULL, &seq) == WL_EINVAL && seq.count == 0u);
    CHECK(F(move_pose)(WL_C(1.0), big, WL_C(0.2), NULL, &seq) == WL_EINVAL && seq.count == 0u);
    CHECK(F(two_arc)(WL_C(1.0), WL_C(0.5), nan, NULL, &seq) == WL_EINVAL && seq.count == 0u);
    /* previous steer angles: read only by a vehicle with steering, and then one NaN is refused */
    {
        const wl_status_t st = F(move_pose)(WL_C(1.0), WL_C(0.5), WL_C(0.2), prev_bad, &seq);
        CHECK(U(HAS_STEERING) ? st == WL_EINVAL : st != WL_EINVAL);
    }
    /* the final pose's heading is reported in (-pi, pi], also for a commanded heading of -pi or next to it */
    for (k = 0; k < 5; k++) {
        static const double h[5] = { -3.14159265358979323846, -3.1415926, -3.1415927, 3.1415927, -3.1416 };
        const wl_real_t hd = (wl_real_t)h[k];
        if (F(turn)(hd, NULL, &seq) == WL_OK) {
            CHECK(seq.pose[2] > -WL_PI && seq.pose[2] <= WL_PI);
        }
        if (F(move_pose)(WL_C(1.0), WL_C(0.0), hd, NULL, &seq) == WL_OK) {
            CHECK(seq.pose[2] > -WL_PI && seq.pose[2] <= WL_PI);
        }
    }
    /* twist_to_wheels */
    CHECK(F(twist_to_wheels)(NULL, NULL, steer, drive) == WL_EINVAL);
    CHECK(F(twist_to_wheels)(tw, NULL, NULL, drive) == WL_EINVAL);
    CHECK(F(twist_to_wheels)(tw, NULL, steer, NULL) == WL_EINVAL);
    for (k = 0; k < 3; k++) {
        wl_real_t t[3] = { WL_C(0.3), WL_C(0.0), WL_C(0.1) };
        t[k] = k == 1 ? big : nan;
        CHECK(F(twist_to_wheels)(t, NULL, steer, drive) == WL_EINVAL && all_zero(steer, VEH_N));
    }
    CHECK(F(twist_to_wheels)(tw, prev_bad, steer, drive) == (U(HAS_STEERING) ? WL_EINVAL : WL_OK));
    for (i = 0; i < VEH_N; i++) {
        steer[i] = WL_C(0.0);
        drive[i] = WL_C(0.1);
    }
    /* twist_pose: NULL, then each component bad in turn */
    CHECK(F(twist_pose)(NULL, pose) == WL_EINVAL);
    CHECK(F(twist_pose)(tw, NULL) == WL_EINVAL);
    for (k = 0; k < 3; k++) {
        wl_real_t t[3] = { WL_C(0.3), WL_C(0.0), WL_C(0.1) };
        t[k] = k == 1 ? big : nan;
        pose[0] = pose[1] = pose[2] = WL_C(7.0);
        CHECK(F(twist_pose)(t, pose) == WL_EINVAL);
    }
    CHECK(F(twist_pose)(tw, pose) == WL_OK && pose[0] > WL_C(0.29) && pose[0] < WL_C(0.3) && pose[2] == tw[2]);
    /* wheels_to_twist: NULL inputs and outputs, a NaN steer angle (twist and residual zeroed) */
    CHECK(F(wheels_to_twist)(NULL, drive, twist, NULL) == WL_EINVAL);
    CHECK(F(wheels_to_twist)(steer, NULL, twist, NULL) == WL_EINVAL);
    CHECK(F(wheels_to_twist)(steer, drive, NULL, NULL) == WL_EINVAL);
    steer[0] = nan;
    twist[0] = twist[1] = twist[2] = WL_C(7.0);
    res[0] = WL_C(7.0);
    CHECK(F(wheels_to_twist)(steer, drive, twist, res) == WL_EINVAL && all_zero(twist, 3) && all_zero(res, VEH_N));
    steer[0] = WL_C(0.0);
    drive[VEH_N - 1] = (wl_real_t)INFINITY;
    CHECK(F(wheels_to_twist)(steer, drive, twist, res) == WL_EINVAL && all_zero(twist, 3));
    drive[VEH_N - 1] = WL_C(0.1);
    /* every wheel straight ahead and rolled 0.1 m: the body moved 0.1 m forward, no turn, no residual */
    CHECK(F(wheels_to_twist)(steer, drive, twist, res) == WL_OK);
    CHECK(fabs((double)twist[0] - 0.1) < 1e-5 && fabs((double)twist[1]) < 1e-5 && fabs((double)twist[2]) < 1e-5);
    /* odometry_step: NULL pose or measurements, a non-finite pose (unchanged, optional outputs zeroed) */
    CHECK(F(odometry_step)(NULL, steer, drive, NULL, NULL, NULL) == WL_EINVAL);
    pose[0] = pose[1] = pose[2] = WL_C(0.0);
    CHECK(F(odometry_step)(pose, NULL, drive, NULL, twist, res) == WL_EINVAL && all_zero(pose, 3));
    CHECK(F(odometry_step)(pose, steer, NULL, NULL, NULL, NULL) == WL_EINVAL && all_zero(pose, 3));
    for (k = 0; k < 3; k++) {
        pose[0] = pose[1] = pose[2] = WL_C(0.0);
        pose[k] = k == 2 ? (wl_real_t)INFINITY : nan;
        twist[0] = twist[1] = twist[2] = WL_C(7.0);
        res[0] = WL_C(7.0);
        CHECK(F(odometry_step)(pose, steer, drive, NULL, twist, res) == WL_EINVAL);
        CHECK(all_zero(twist, 3) && all_zero(res, VEH_N));
        CHECK(k == 2 ? pose[2] == (wl_real_t)INFINITY : pose[k] != pose[k]);
    }
    {
        const wl_real_t yaw_bad = nan;
        pose[0] = pose[1] = pose[2] = WL_C(0.0);
        CHECK(F(odometry_step)(pose, steer, drive, &yaw_bad, NULL, NULL) == WL_EINVAL && all_zero(pose, 3));
    }
    pose[0] = pose[1] = pose[2] = WL_C(0.0);
    CHECK(F(odometry_step)(pose, steer, drive, NULL, NULL, NULL) == WL_OK); /* no optional output */
    CHECK(fabs((double)pose[0] - 0.1) < 1e-5 && fabs((double)pose[1]) < 1e-5 && fabs((double)pose[2]) < 1e-5);
}

static void runtime(void)
{
    static F(runtime_t) rt;
    static motors_t m;
    wl_hal_t hal = { 0, m_steer_to, m_drive_to, m_drive_at, m_read, m_set_home, m_stop_all };
    F(sequence_t) seq;
    wl_real_t crude[3] = { WL_C(7.0), WL_C(7.0), WL_C(7.0) }, odom[3], slip = WL_C(7.0);
    wl_time_t t = 1000u;
    long calls;
    int k;
    hal.user = &m;
    /* rt_init: no runtime, no HAL, or any one callback missing */
    CHECK(F(rt_init)(NULL, &hal, t) == WL_EINVAL);
    CHECK(F(rt_init)(&rt, NULL, t) == WL_EINVAL);
    for (k = 0; k < 6; k++) {
        wl_hal_t h = hal;
        switch (k) {
        case 0:
            h.steer_to = NULL;
            break;
        case 1:
            h.drive_to = NULL;
            break;
        case 2:
            h.drive_at = NULL;
            break;
        case 3:
            h.read = NULL;
            break;
        case 4:
            h.set_home = NULL;
            break;
        default:
            h.stop_all = NULL;
            break;
        }
        CHECK(F(rt_init)(&rt, &h, t) == WL_EINVAL);
    }
    CHECK(m.calls == 0);
    CHECK(F(rt_init)(&rt, &hal, t) == WL_OK && F(rt_state)(&rt) == WL_IDLE);
    /* a NULL runtime: refused, or the accessors' defaults, and nothing written */
    CHECK(F(arc)(WL_C(1.0), WL_C(0.1), NULL, &seq) == WL_OK);
    CHECK(F(rt_position)(NULL, &seq, t) == WL_EINVAL);
    CHECK(F(rt_position)(&rt, NULL, t) == WL_EINVAL);
    CHECK(F(rt_velocity)(NULL, WL_C(0.1), WL_C(0.0), WL_C(0.0), t) == WL_EINVAL);
    CHECK(F(rt_stop)(NULL, t) == WL_EINVAL);
    CHECK(F(rt_clear_fault)(NULL, t) == WL_EINVAL);
    CHECK(F(rt_step)(NULL, t) == 0u);
    CHECK(F(rt_state)(NULL) == WL_FAULT);
    CHECK(F(rt_error)(NULL) == WL_EINVAL);
    CHECK(F(rt_steer)(NULL) == NULL);
    F(rt_pose)(NULL, crude, odom, &slip);
    CHECK(crude[0] == WL_C(7.0) && slip == WL_C(7.0));
    F(rt_pose)(&rt, NULL, NULL, NULL); /* every output optional */
    F(rt_pose)(&rt, crude, odom, &slip);
    CHECK(all_zero(crude, 3) && all_zero(odom, 3) && slip == WL_C(0.0));
    F(rt_set_pose)(NULL, crude);
    F(rt_set_pose)(&rt, NULL);
    F(rt_gyro)(NULL, WL_C(0.0));
    CHECK(m.calls == 0);
    /* rt_set_pose: the finite parts taken, a NaN part left as it was */
    {
        const wl_real_t p[3] = { WL_C(1.0), (wl_real_t)NAN, WL_C(0.5) };
        F(rt_set_pose)(&rt, p);
        F(rt_pose)(&rt, crude, odom, NULL);
        CHECK(crude[0] == WL_C(1.0) && crude[1] == WL_C(0.0) && crude[2] == WL_C(0.5));
        CHECK(odom[0] == WL_C(1.0) && odom[1] == WL_C(0.0) && odom[2] == WL_C(0.5));
    }
    /* gyro readings that are not finite or too large are dropped (the wheels' yaw goes on) */
    F(rt_gyro)(&rt, (wl_real_t)NAN);
    F(rt_gyro)(&rt, WL_INPUT_MAX * WL_C(2.0));
    CHECK(F(rt_step)(&rt, t += 10000u) == 0u || F(rt_state)(&rt) == WL_IDLE);
    F(rt_pose)(&rt, crude, odom, NULL);
    CHECK(crude[0] == WL_C(1.0) && odom[2] == WL_C(0.5));
    /* a motor fault: the runtime faults, refuses motions with WL_EFAULT until the fault is gone and cleared */
    m.fault = 1;
    (void)F(rt_step)(&rt, t += 10000u);
    CHECK(F(rt_state)(&rt) == WL_FAULT);
    calls = m.calls;
    CHECK(F(rt_position)(&rt, &seq, t += 10000u) == WL_EFAULT && F(rt_error)(&rt) == WL_EFAULT);
    CHECK(F(rt_velocity)(&rt, WL_C(0.1), WL_C(0.0), WL_C(0.0), t += 10000u) == WL_EFAULT);
    CHECK(m.calls == calls); /* nothing sent to a motor */
    CHECK(F(rt_clear_fault)(&rt, t += 10000u) == WL_EFAULT && F(rt_state)(&rt) == WL_FAULT);
    m.fault = 0;
    CHECK(F(rt_clear_fault)(&rt, t += 10000u) == WL_OK && F(rt_state)(&rt) != WL_FAULT);
    for (k = 0; k < 100 && F(rt_state)(&rt) != WL_IDLE; k++) {
        (void)F(rt_step)(&rt, t += 10000u); /* the stop that follows a cleared fault ends */
    }
    CHECK(F(rt_state)(&rt) == WL_IDLE && F(rt_error)(&rt) == WL_OK);
    CHECK(F(rt_position)(&rt, &seq, t += 10000u) == WL_OK);
}

int main(void)
{
    kinematics();
    runtime();
    if (failures != 0) {
        printf("FAILED %d\n", failures);
        return 1;
    }
    printf("ok\n");
    return 0;
}
