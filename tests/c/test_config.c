/*
 * The configuration macros of wl_common.h (WL_NO_TWO_ARC, WL_NO_POSITION) on one generated vehicle: what a
 * configuration keeps works, and works as in the full build.  Built by tests/test_c_options.py once per
 * configuration with the strict flags:
 *     cc -DVEH=rocky8 -DVEH_U=ROCKY8 [-DWL_NO_POSITION | -DWL_NO_TWO_ARC] -I generated/rocky8 -I generated/wl
 *        -I targets (the .c files of generated/rocky8 and generated/wl) tests/c/test_config.c -lm
 * It drives a scripted session through the runtime (velocity and twist commands, the watchdog, a stop, a
 * motor fault and its clearing, a NaN reading) and the velocity kinematics (velocity, twist, twist_to_wheels,
 * wheels_to_twist, odometry_step, twist_pose), and, where the configuration has them, the position moves
 * (crab, move, arc, turn driven to the end; move_pose and two_arc where present).  Every HAL call and every
 * result is printed as one line ("hal ...", "kin ...", with %a floats), then "ok": tests/test_c_options.py
 * checks that the velocity part of the output is the same in every configuration (nothing but the left-out
 * code changed) and that each position part is the same where it runs.  Exit status 0 when every check holds.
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

/* A HAL whose motors obey at once and print every call. */
typedef struct {
    wl_wheel_state_t w[VEH_N];
    int fault_wheel;
    int nan_wheel;
    int nonfinite;
} fake_t;

static void fk_num(fake_t *f, wl_real_t x)
{
    if (!isfinite(x)) {
        f->nonfinite++;
    }
}
static void fk_steer_to(void *u, int i, wl_real_t a)
{
    fake_t *f = (fake_t *)u;
    fk_num(f, a);
    printf("hal steer_to %d %a\n", i, (double)a);
    f->w[i].steer = a;
}
static void fk_drive_to(void *u, int i, wl_real_t p, wl_real_t v, wl_real_t a)
{
    fake_t *f = (fake_t *)u;
    fk_num(f, p);
    fk_num(f, v);
    fk_num(f, a);
    printf("hal drive_to %d %a %a %a\n", i, (double)p, (double)v, (double)a);
    f->w[i].position = p;
    f->w[i].velocity = WL_C(0.0);
}
static void fk_drive_at(void *u, int i, wl_real_t v, wl_real_t a)
{
    fake_t *f = (fake_t *)u;
    fk_num(f, v);
    fk_num(f, a);
    printf("hal drive_at %d %a %a\n", i, (double)v, (double)a);
    f->w[i].velocity = v;
}
static void fk_read(void *u, int i, wl_wheel_state_t *s)
{
    fake_t *f = (fake_t *)u;
    *s = f->w[i];
    s->fault = i == f->fault_wheel;
    if (i == f->nan_wheel) {
        s->position = (wl_real_t)NAN;
    }
}
static void fk_set_home(void *u, int i)
{
    printf("hal set_home %d\n", i);
    ((fake_t *)u)->w[i].position = WL_C(0.0);
}
static void fk_stop_all(void *u, wl_real_t a)
{
    fake_t *f = (fake_t *)u;
    int i;
    fk_num(f, a);
    printf("hal stop_all %a\n", (double)a);
    for (i = 0; i < VEH_N; i++) {
        f->w[i].velocity = WL_C(0.0);
    }
}

/* Motors that roll: every wheel's position advances by its velocity over dt. */
static void fk_roll(fake_t *f, wl_real_t dt)
{
    int i;
    for (i = 0; i < VEH_N; i++) {
        f->w[i].position += f->w[i].velocity * dt;
    }
}

static void print_vec(const char *what, const wl_real_t *x, int n)
{
    int i;
    printf("kin %s", what);
    for (i = 0; i < n; i++) {
        printf(" %a", (double)x[i]);
    }
    printf("\n");
}

static wl_time_t step(F(runtime_t) *rt, fake_t *fk, wl_time_t t, int ticks)
{
    int k;
    for (k = 0; k < ticks; k++) {
        unsigned ev;
        fk_roll(fk, WL_C(0.01));
        t += 10000u;
        ev = F(rt_step)(rt, t);
        if (ev != 0u) {
            printf("rt ev %u state %d error %d\n", ev, (int)F(rt_state)(rt), (int)F(rt_error)(rt));
        }
    }
    return t;
}

/* The velocity part: the same in every configuration. */
static void velocity_part(void)
{
    F(runtime_t) rt;
    F(wheel_cmd_t) cmd;
    fake_t fk;
    wl_hal_t hal = { 0, fk_steer_to, fk_drive_to, fk_drive_at, fk_read, fk_set_home, fk_stop_all };
    wl_real_t steer[VEH_N], drive[VEH_N], tw[3] = { WL_C(0.4), WL_C(0.0), WL_C(0.05) }, pose[3], crude[3], odom[3];
    wl_real_t res[VEH_N], slip;
    wl_time_t t = 4294000000u; /* just before the microsecond clock wraps */
    int i;
    memset(&fk, 0, sizeof fk);
    fk.fault_wheel = -1;
    fk.nan_wheel = -1;
    hal.user = &fk;
    tw[1] = U(KIND) == WL_FULLY_STEERED ? WL_C(0.1) : -tw[2] * U(X_REF); /* an arc about R where it must be */
    printf("part velocity\n");
    /* the kinematics */
    CHECK(F(velocity)(WL_C(0.5), WL_C(0.1), WL_C(0.0), NULL, &cmd) == WL_OK);
    print_vec("velocity steer", cmd.steer, VEH_N);
    print_vec("velocity speed", cmd.speed, VEH_N);
    CHECK(F(twist)(WL_C(0.5), WL_C(0.0), WL_C(0.3), cmd.steer, &cmd) == WL_OK || cmd.limited == 0);
    print_vec("twist steer", cmd.steer, VEH_N);
    print_vec("twist speed", cmd.speed, VEH_N);
    CHECK(F(twist_to_wheels)(tw, NULL, steer, drive) == WL_OK);
    print_vec("twist_to_wheels steer", steer, VEH_N);
    print_vec("twist_to_wheels drive", drive, VEH_N);
    CHECK(F(wheels_to_twist)(steer, drive, pose, res) == WL_OK);
    print_vec("wheels_to_twist", pose, 3);
    for (i = 0; i < 3; i++) {
        CHECK(WL_FABS(pose[i] - tw[i]) <= WL_C(1e-4)); /* the forward kinematics invert the wheel map */
    }
    pose[0] = pose[1] = pose[2] = WL_C(0.0);
    CHECK(F(odometry_step)(pose, steer, drive, NULL, NULL, NULL) == WL_OK);
    print_vec("odometry_step", pose, 3);
    CHECK(F(twist_pose)(tw, pose) == WL_OK);
    print_vec("twist_pose", pose, 3);
    /* the runtime: a velocity command steered into, driven, refreshed, then left to the watchdog */
    CHECK(F(rt_init)(&rt, &hal, t) == WL_OK && F(rt_state)(&rt) == WL_IDLE);
    CHECK(F(rt_velocity)(&rt, WL_C(0.3), WL_C(0.1), WL_C(0.0), t) == WL_OK);
    t = step(&rt, &fk, t, 5);
    CHECK(F(rt_state)(&rt) == WL_VELOCITY_DRIVING);
    CHECK(F(rt_twist)(&rt, WL_C(0.3), WL_C(0.0), WL_C(-0.1), t) == WL_OK);
    t = step(&rt, &fk, t, 20);
    CHECK(F(rt_velocity)(&rt, WL_C(0.3), WL_C(0.0), WL_C(0.0), t) == WL_OK);
    t = step(&rt, &fk, t, (int)(U(COMMAND_TIMEOUT) * WL_C(100.0)) + 300); /* the watchdog stops it: at rest */
    CHECK(F(rt_state)(&rt) == WL_IDLE);
    F(rt_pose)(&rt, crude, odom, &slip);
    print_vec("rt_pose crude", crude, 3);
    print_vec("rt_pose odom", odom, 3);
    CHECK(isfinite(slip) && odom[0] > WL_C(0.1));
    /* a stop while driving, a refused command, a fault, its clearing, a NaN reading */
    CHECK(F(rt_velocity)(&rt, WL_C(0.2), WL_C(0.0), WL_C(0.0), t) == WL_OK);
    t = step(&rt, &fk, t, 10);
    CHECK(F(rt_stop)(&rt, t) == WL_OK);
    t = step(&rt, &fk, t, 200);
    CHECK(F(rt_state)(&rt) == WL_IDLE);
    CHECK(F(rt_velocity)(&rt, (wl_real_t)NAN, WL_C(0.0), WL_C(0.0), t) == WL_EINVAL);
    CHECK(F(rt_velocity)(&rt, WL_C(0.2), WL_C(0.0), WL_C(0.0), t) == WL_OK);
    fk.fault_wheel = 0;
    t = step(&rt, &fk, t, 2);
    CHECK(F(rt_state)(&rt) == WL_FAULT && F(rt_error)(&rt) == WL_EFAULT);
    CHECK(F(rt_velocity)(&rt, WL_C(0.2), WL_C(0.0), WL_C(0.0), t) == WL_EFAULT);
    fk.fault_wheel = -1;
    CHECK(F(rt_clear_fault)(&rt, t) == WL_OK);
    t = step(&rt, &fk, t, 200);
    CHECK(F(rt_state)(&rt) == WL_IDLE);
    fk.nan_wheel = 1;
    t = step(&rt, &fk, t, 1);
    CHECK(F(rt_state)(&rt) == WL_FAULT);
    F(rt_set_pose)(&rt, tw);
    F(rt_gyro)(&rt, WL_C(0.5));
    F(rt_pose)(&rt, crude, odom, &slip);
    print_vec("rt_set_pose", odom, 3);
    CHECK(fk.nonfinite == 0);
    (void)t;
}

#ifndef WL_NO_POSITION
static void drive_to_end(const F(sequence_t) *seq, const char *what)
{
    F(runtime_t) rt;
    fake_t fk;
    wl_hal_t hal = { 0, fk_steer_to, fk_drive_to, fk_drive_at, fk_read, fk_set_home, fk_stop_all };
    wl_time_t t = 1000u;
    int k;
    memset(&fk, 0, sizeof fk);
    fk.fault_wheel = -1;
    fk.nan_wheel = -1;
    hal.user = &fk;
    printf("part %s count %u\n", what, seq->count);
    print_vec("pose", seq->pose, 3);
    CHECK(F(rt_init)(&rt, &hal, t) == WL_OK);
    CHECK(F(rt_position)(&rt, seq, t) == WL_OK);
    for (k = 0; k < 100 && F(rt_state)(&rt) != WL_IDLE; k++) {
        t = step(&rt, &fk, t, 1); /* the fake motors arrive at once */
    }
    CHECK(F(rt_state)(&rt) == WL_IDLE && F(rt_error)(&rt) == WL_OK);
    CHECK(fk.nonfinite == 0);
}

static void position_part(void)
{
    F(sequence_t) seq;
    if (U(KIND) == WL_FULLY_STEERED) {
        CHECK(F(crab)(WL_C(1.0), WL_C(0.5), NULL, &seq) == WL_OK);
        drive_to_end(&seq, "crab");
    }
    CHECK(F(move)(WL_C(3.0), WL_C(0.3), NULL, &seq) == WL_OK);
    drive_to_end(&seq, "move");
    CHECK(F(arc)(WL_C(3.0), WL_C(0.3), NULL, &seq) == WL_OK);
    drive_to_end(&seq, "arc");
    {
        const wl_status_t st = F(turn)(WL_C(0.5), NULL, &seq); /* not every vehicle turns in place */
        CHECK(st == WL_OK || (U(KIND) == WL_PARTIALLY_STEERED && st == WL_ESTEER_LIMIT));
        drive_to_end(&seq, "turn");
    }
#if !defined(WL_NO_TWO_ARC)
    CHECK(F(two_arc)(WL_C(3.0), WL_C(1.0), WL_C(0.0), NULL, &seq) == WL_OK);
    drive_to_end(&seq, "two_arc");
#endif
#if !defined(WL_NO_TWO_ARC) || defined(TEST_FULLY_STEERED)
    CHECK(F(move_pose)(WL_C(2.0), WL_C(1.0), WL_C(0.3), NULL, &seq) == WL_OK);
    drive_to_end(&seq, "move_pose");
#endif
}
#endif

int main(void)
{
    velocity_part();
#ifndef WL_NO_POSITION
    position_part();
#endif
    if (failures == 0) {
        printf("ok\n");
    }
    return failures != 0;
}
