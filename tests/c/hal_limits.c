/*
 * What reaches the motors when the library is built with value-changing float flags (tests/test_fastmath.py):
 * the library and the vehicle are compiled with the flags, this file without them, so its checks are plain
 * IEEE 754.  Every HAL call the runtime makes must carry finite set-points inside the vehicle's limits
 * (speed in [0, wheel_speed], accel in [0, wheel_accel], both finite), and NaN arguments must be refused.
 *
 * The cases (issue 22, point 3): a position arc of 1e-40 m (its wheel distances subnormal), velocity
 * commands of 1e-40 m/s, and a joystick command decaying by halves from 0.5 m/s through the subnormals
 * to 0, each followed by steps; car4_velocity(NaN, 0.1, 0) and car4_arc(NaN, 0) must be refused.
 * Built for the host (-DWL_HOST, stdio) and for the emulated Cortex-M4F (semihosting).  Prints "ok", or
 * one line per violation and "FAILED".
 *     -DVEH=car4 -DVEH_U=CAR4 (targets/wl_veh.h)
 */
#include "wl_veh.h"

#include <stdint.h>
#include <string.h>

#ifdef WL_HOST
#include <stdio.h>
static void out_s(const char *s)
{
    fputs(s, stdout);
}
static void out_f(float x)
{
    printf("%.9g", (double)x);
}
#else
#include "semihost.h"
static void out_s(const char *s)
{
    sh_puts(s);
}
static void out_f(float x)
{
    sh_putf(x);
}
#endif

static int bad;
static const char *where = "";

/* Finite and within [lo, hi], decided on the bits (this file's compiler flags cannot matter either). */
static int within(wl_real_t x, wl_real_t lo, wl_real_t hi)
{
    float f = (float)x;
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    if ((u & 0x7fffffffu) >= 0x7f800000u) {
        return 0;
    }
    return x >= lo && x <= hi;
}

static void report(const char *what, wl_real_t x)
{
    bad++;
    out_s(where);
    out_s(": ");
    out_s(what);
    out_s(" = ");
    out_f((float)x);
    out_s("\n");
}

#define SPEED_MAX U(RT_WHEEL_SPEED)
#define ACCEL_MAX U(RT_WHEEL_ACCEL)

static void hal_steer_to(void *u, int i, wl_real_t a)
{
    (void)u;
    (void)i;
    if (!within(a, U(STEER_MIN), U(STEER_MAX))) {
        report("steer_to angle", a);
    }
}

static void hal_drive_to(void *u, int i, wl_real_t p, wl_real_t s, wl_real_t a)
{
    (void)u;
    (void)i;
    if (!within(p, -U(RT_DRIVE_MAX), U(RT_DRIVE_MAX))) {
        report("drive_to position", p);
    }
    if (!within(s, WL_C(0.0), SPEED_MAX)) {
        report("drive_to speed", s);
    }
    if (!within(a, WL_C(0.0), ACCEL_MAX)) {
        report("drive_to accel", a);
    }
}

static void hal_drive_at(void *u, int i, wl_real_t v, wl_real_t a)
{
    (void)u;
    (void)i;
    if (!within(v, -SPEED_MAX, SPEED_MAX)) {
        report("drive_at velocity", v);
    }
    if (!within(a, WL_C(0.0), ACCEL_MAX)) {
        report("drive_at accel", a);
    }
}

static void hal_read(void *u, int i, wl_wheel_state_t *st)
{
    (void)u;
    (void)i;
    st->steer = WL_C(0.0);
    st->position = WL_C(0.0);
    st->velocity = WL_C(0.0);
    st->fault = 0;
}

static void hal_set_home(void *u, int i)
{
    (void)u;
    (void)i;
}

static void hal_stop_all(void *u, wl_real_t a)
{
    (void)u;
    if (!within(a, WL_C(0.0), ACCEL_MAX)) {
        report("stop_all accel", a);
    }
}

static F(runtime_t) rt;
static wl_time_t now;

static void steps(int n)
{
    int i;
    for (i = 0; i < n; i++) {
        now += 1000u;
        (void)F(rt_step)(&rt, now);
    }
}

static void expect(int cond, const char *what)
{
    if (!cond) {
        bad++;
        out_s(what);
        out_s("\n");
    }
}

int main(void)
{
    const wl_hal_t hal = { 0, hal_steer_to, hal_drive_to, hal_drive_at, hal_read, hal_set_home, hal_stop_all };
    volatile wl_real_t tiny = (wl_real_t)1e-40f, nan_in, v;
    F(sequence_t) seq;
    F(wheel_cmd_t) cmd;
    wl_status_t st;
    uint32_t nan_bits = 0x7fc00000u;
    float nf;
    int k;
    memcpy(&nf, &nan_bits, sizeof nf);
    nan_in = (wl_real_t)nf;
    now = 0u;
    expect(F(rt_init)(&rt, &hal, now) == WL_OK, "rt_init refused");

    /* The position arc of 1e-40 m: its drive segment's distances are subnormal. */
    where = "arc(1e-40)";
    st = F(arc)(tiny, WL_C(0.0), NULL, &seq);
    if (st == WL_OK) {
        expect(F(rt_position)(&rt, &seq, now += 1000u) == WL_OK, "rt_position refused arc(1e-40)");
        steps(50);
    }
    expect(F(rt_stop)(&rt, now += 1000u) == WL_OK, "rt_stop refused");
    steps(10);

    /* A velocity command of 1e-40 m/s. */
    where = "rt_velocity(1e-40)";
    st = F(rt_velocity)(&rt, tiny, WL_C(0.0), WL_C(0.0), now += 1000u);
    expect(st == WL_OK, "rt_velocity refused 1e-40 m/s");
    steps(20);

    /* A joystick command decaying towards zero by halves: every binade down through the subnormals to 0. */
    where = "decaying command";
    v = WL_C(0.5);
    for (k = 0; k < 200; k++) {
        st = F(rt_velocity)(&rt, v, WL_C(0.0), WL_C(0.0), now += 1000u);
        expect(st == WL_OK, "rt_velocity refused a decaying command");
        steps(2);
        v = v * WL_C(0.5);
    }
    where = "decaying turn";
    v = WL_C(0.5);
    for (k = 0; k < 200; k++) {
        st = F(rt_velocity)(&rt, WL_C(0.0), v, WL_C(0.0), now += 1000u);
        steps(2);
        v = v * WL_C(0.5);
    }
    expect(F(rt_stop)(&rt, now += 1000u) == WL_OK, "rt_stop refused");
    steps(10);

    /* NaN arguments: refused, whatever the float flags. */
    where = "NaN";
    expect(F(velocity)(nan_in, WL_C(0.1), WL_C(0.0), NULL, &cmd) != WL_OK, "velocity(NaN, 0.1, 0) accepted");
    expect(F(velocity)(WL_C(0.1), nan_in, WL_C(0.0), NULL, &cmd) != WL_OK, "velocity(0.1, NaN, 0) accepted");
    expect(F(arc)(nan_in, WL_C(0.0), NULL, &seq) != WL_OK, "arc(NaN, 0) accepted");
    expect(F(arc)(WL_C(1.0), nan_in, NULL, &seq) != WL_OK, "arc(1, NaN) accepted");
    expect(F(rt_velocity)(&rt, nan_in, WL_C(0.1), WL_C(0.0), now += 1000u) != WL_OK, "rt_velocity(NaN) accepted");
    steps(10);

    out_s(bad ? "FAILED\n" : "ok\n");
    return 0;
}
