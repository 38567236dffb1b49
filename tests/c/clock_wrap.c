/*
 * The watchdog across the wrap of the microsecond clock (tests/test_clock_wrap.py; issue 22, point 12a).
 *
 * One velocity command, then silence: rt_step every DT us until the watchdog stops the drive
 * (WL_EV_TIMEOUT).  Run from now = 0 and from starts just before 2^32, so that the wrap falls between
 * the command and its time-out: on the command's own tick, on the first step, in the middle, on the step
 * before the time-out and on the time-out's own step.  The clock counts differences only, so every run
 * must time out at the same step.  Prints, per run, "RUN <dt_us> <start> <steps to WL_EV_TIMEOUT>"
 * (-1: none within the bound), then END.
 *     -DVEH=car4 -DVEH_U=CAR4 (targets/wl_veh.h)
 */
#include "wl_veh.h"

#include <stdio.h>
#include <string.h>

/* Motors that obey at once: a steer motor is where it was sent, a drive at its commanded speed. */
typedef struct {
    wl_wheel_state_t w[VEH_N];
} sim_t;

static void hal_steer_to(void *u, int i, wl_real_t a)
{
    ((sim_t *)u)->w[i].steer = a;
}
static void hal_drive_to(void *u, int i, wl_real_t p, wl_real_t v, wl_real_t a)
{
    (void)a;
    (void)v;
    ((sim_t *)u)->w[i].position = p;
}
static void hal_drive_at(void *u, int i, wl_real_t v, wl_real_t a)
{
    (void)a;
    ((sim_t *)u)->w[i].velocity = v;
}
static void hal_read(void *u, int i, wl_wheel_state_t *s)
{
    *s = ((sim_t *)u)->w[i];
}
static void hal_set_home(void *u, int i)
{
    ((sim_t *)u)->w[i].position = WL_C(0.0);
}
static void hal_stop_all(void *u, wl_real_t a)
{
    sim_t *m = (sim_t *)u;
    int i;
    (void)a;
    for (i = 0; i < VEH_N; i++) {
        m->w[i].velocity = WL_C(0.0);
    }
}

/* Steps from the command to WL_EV_TIMEOUT, the command given at `start`; -1 if none within `bound`. */
static long timeout_step(wl_time_t start, uint32_t dt, long bound)
{
    static F(runtime_t) rt;
    sim_t sim;
    wl_hal_t hal = { 0, hal_steer_to, hal_drive_to, hal_drive_at, hal_read, hal_set_home, hal_stop_all };
    wl_time_t now = start;
    long k;
    memset(&sim, 0, sizeof sim);
    hal.user = &sim;
    if (F(rt_init)(&rt, &hal, now) != WL_OK) {
        return -2;
    }
    if (F(rt_velocity)(&rt, WL_C(0.2), WL_C(0.0), WL_C(0.0), now) != WL_OK) {
        return -3;
    }
    for (k = 1; k <= bound; k++) {
        now += dt; /* wraps at 2^32, as the firmware's counter does */
        if (F(rt_step)(&rt, now) & WL_EV_TIMEOUT) {
            return k;
        }
    }
    return -1;
}

int main(void)
{
    static const uint32_t dts[] = { 1000u, 10000u, 7000u, 333u };
    const double timeout_us = 1e6 * (double)U(COMMAND_TIMEOUT);
    unsigned d;
    for (d = 0; d < sizeof dts / sizeof dts[0]; d++) {
        const uint32_t dt = dts[d];
        const long n = (long)(timeout_us / dt) + 2; /* about the steps to the time-out */
        const long bound = 2 * n + 100;
        /* the step (counted from the command, 0) after which the wrap falls, and where within the step */
        const long at[] = { 0, 1, n / 2, n - 3, n - 2, n - 1, n, n + 1 };
        const uint32_t within[] = { 1u, dt / 2u, dt - 1u };
        unsigned a, w;
        printf("RUN %lu 0 %ld\n", (unsigned long)dt, timeout_step(0u, dt, bound));
        for (a = 0; a < sizeof at / sizeof at[0]; a++) {
            for (w = 0; w < sizeof within / sizeof within[0]; w++) {
                /* the clock passes 2^32 within step at[a] + 1: start + (at + 1) dt - within = 2^32 */
                const wl_time_t start = (wl_time_t)(0u - ((uint32_t)(at[a] + 1) * dt - within[w]));
                printf("RUN %lu %lu %ld\n", (unsigned long)dt, (unsigned long)start, timeout_step(start, dt, bound));
            }
        }
    }
    printf("END\n");
    return 0;
}
