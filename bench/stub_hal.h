/*
 * stub_hal.h: what the two benchmark drivers (bench/driver.c, bench/perf_driver.c)
 * share, included by both after wl_veh.h (and after _POSIX_C_SOURCE on the host).
 *
 * Timing and output, on the Cortex-M4F image (-DBENCH_TARGET: SysTick ticks,
 * semihosting; targets/board.h, targets/semihost.h) and on the host (stdout):
 *     stamp_t, NOW(), ELAPSED(t0, t1), out_s(), out_u(), out_g()
 * On the host NOW() is 0 (the instructions are counted with callgrind) unless
 * the driver defines STUB_HAL_HOST_CLOCK before the include: CLOCK_MONOTONIC
 * nanoseconds (clock_gettime, which wants _POSIX_C_SOURCE >= 199309L).
 *
 * With BENCH_RUNTIME defined: a stub HAL whose motors are where they were told
 * at once (sim_t, the hal_* callbacks, stub_hal() to fill a wl_hal_t), so the
 * runtime drives at steady state.  hal_read reports the drive position 0,
 * unless the driver defines STUB_HAL_ROLLING: then every read rolls the wheel
 * by vel * 1 ms (one read a step at 1 kHz: the odometry sees real motion).
 */
#ifndef BENCH_STUB_HAL_H
#define BENCH_STUB_HAL_H

#include <stdint.h>

/* ---------------------------------------------------------------- timing and output */
#ifdef BENCH_TARGET
#include "board.h"
#include "semihost.h"
typedef uint32_t stamp_t;
#define NOW() board_systick()
#define ELAPSED(t0, t1) board_ticks((t0), (t1))
static void out_s(const char *s) { sh_puts(s); }
static void out_u(unsigned long u) { sh_putu((uint32_t)u); }
static void out_g(float x)
{
    /* max differences: printed as bits, decoded by the Python side (m4image._f) */
    sh_putc('x');
    sh_putf(x);
}
#else
#include <stdio.h>
#include <string.h>
#ifdef STUB_HAL_HOST_CLOCK
#include <time.h>
typedef unsigned long long stamp_t;
static stamp_t host_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (stamp_t)ts.tv_sec * 1000000000ull + (stamp_t)ts.tv_nsec;
}
#define NOW() host_now()
#else
typedef unsigned long stamp_t;
#define NOW() 0ul
#endif
#define ELAPSED(t0, t1) ((t1) - (t0))
static void out_s(const char *s) { fputs(s, stdout); }
static void out_u(unsigned long u) { printf("%lu", u); }
static void out_g(float x) { printf("%.9g", (double)x); }
#endif

/* ---------------------------------------------------------------- the stub HAL */
#ifdef BENCH_RUNTIME
typedef struct {
    wl_real_t steer[VEH_N], vel[VEH_N], pos[VEH_N];
    int fault; /* every wheel reports a motor fault while set */
} sim_t;
static void hal_steer_to(void *u, int i, wl_real_t a) { ((sim_t *)u)->steer[i] = a; }
static void hal_drive_to(void *u, int i, wl_real_t p, wl_real_t s, wl_real_t a)
{
    (void)s, (void)a;
#ifdef STUB_HAL_ROLLING
    ((sim_t *)u)->pos[i] = p; /* where it was told, at once */
    ((sim_t *)u)->vel[i] = 0.0f;
#else
    (void)u, (void)i, (void)p;
#endif
}
static void hal_drive_at(void *u, int i, wl_real_t v, wl_real_t a)
{
    (void)a;
    ((sim_t *)u)->vel[i] = v;
}
static void hal_read(void *u, int i, wl_wheel_state_t *st)
{
#ifdef STUB_HAL_ROLLING
    sim_t *s = (sim_t *)u;
    s->pos[i] += s->vel[i] * 0.001f;
#define STUB_HAL_POSITION s->pos[i]
#else
    const sim_t *s = (const sim_t *)u;
#define STUB_HAL_POSITION 0.0f
#endif
    st->steer = s->steer[i];
    st->position = STUB_HAL_POSITION;
    st->velocity = s->vel[i];
    st->fault = s->fault;
#undef STUB_HAL_POSITION
}
static void hal_set_home(void *u, int i) { (void)u, (void)i; }
static void hal_stop_all(void *u, wl_real_t a) { (void)u, (void)a; }

/* hal: the stub HAL's callbacks on the motors of sim. */
static void stub_hal(wl_hal_t *hal, sim_t *sim)
{
    hal->user = sim;
    hal->steer_to = hal_steer_to;
    hal->drive_to = hal_drive_to;
    hal->drive_at = hal_drive_at;
    hal->read = hal_read;
    hal->set_home = hal_set_home;
    hal->stop_all = hal_stop_all;
}
#endif

#endif /* BENCH_STUB_HAL_H */
