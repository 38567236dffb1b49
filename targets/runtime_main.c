/* SPDX-License-Identifier: MIT */
/*
 * The runtime cross-check: one fixed scenario through a vehicle's generated
 * kinematics and runtime (<name>_runtime.h) against simulated motors, built
 * twice from this same file: for the emulated Cortex-M4F (semihosting) and for
 * the host (-DWL_HOST, stdio).  tests/test_targets.py compares the two
 * transcripts: the same events at the same ticks, poses within 1e-4.
 *
 *     -DVEH=rocky8 -DVEH_U=ROCKY8 (targets/wl_veh.h)
 *
 * The simulated motors: steer motors turn towards their target at the
 * vehicle's steer rate; a drive motor commanded to a position runs there at the
 * commanded speed, one commanded to a velocity runs at it; stop_all halts them.
 *
 * Output, one line per phase:
 *     <phase> <ticks> <state> <error> <event bits seen> <crude x 3> <odometry x 3> <slip>
 * floats as 32-bit patterns in hex; then END.
 */
#include "wl_veh.h"

#include <stddef.h>
#include <stdint.h>
#include <string.h>


#ifdef WL_HOST
#include <stdio.h>
static void out_s(const char *s) { fputs(s, stdout); }
static void out_u(uint32_t u) { printf("%lu", (unsigned long)u); }
static void out_f(float x)
{
    uint32_t u;
    memcpy(&u, &x, sizeof u);
    printf("%08lx", (unsigned long)u);
}
#else
#include "semihost.h"
static void out_s(const char *s) { sh_puts(s); }
static void out_u(uint32_t u) { sh_putu(u); }
static void out_f(float x) { sh_putf(x); }
#endif

#define DT WL_C(0.01)
#define DT_US 10000u /* DT in the runtime's microsecond clock */

typedef struct {
    wl_real_t steer[VEH_N], steer_target[VEH_N];
    wl_real_t pos[VEH_N], home[VEH_N], target[VEH_N], speed[VEH_N], vel[VEH_N];
    int mode[VEH_N]; /* 0 idle, 1 to a position, 2 at a velocity */
} sim_t;

static void hal_steer_to(void *u, int i, wl_real_t a) { ((sim_t *)u)->steer_target[i] = a; }

static void hal_drive_to(void *u, int i, wl_real_t p, wl_real_t s, wl_real_t a)
{
    sim_t *m = (sim_t *)u;
    (void)a;
    m->mode[i] = 1;
    m->target[i] = m->home[i] + p;
    m->speed[i] = s > WL_C(0.0) ? s : -s;
}

static void hal_drive_at(void *u, int i, wl_real_t v, wl_real_t a)
{
    sim_t *m = (sim_t *)u;
    (void)a;
    m->mode[i] = 2;
    m->vel[i] = v;
}

static void hal_read(void *u, int i, wl_wheel_state_t *st)
{
    const sim_t *m = (const sim_t *)u;
    st->steer = m->steer[i];
    st->position = m->pos[i] - m->home[i];
    st->velocity = m->vel[i];
    st->fault = 0;
}

static void hal_set_home(void *u, int i)
{
    sim_t *m = (sim_t *)u;
    m->home[i] = m->pos[i];
}

static void hal_stop_all(void *u, wl_real_t a)
{
    sim_t *m = (sim_t *)u;
    int i;
    (void)a;
    for (i = 0; i < VEH_N; i++) {
        m->mode[i] = 0;
        m->vel[i] = WL_C(0.0);
    }
}

static void sim_advance(sim_t *m, wl_real_t dt)
{
    const wl_real_t step = U(STEER_RATE) * dt;
    int i;
    for (i = 0; i < VEH_N; i++) {
        const wl_real_t e = m->steer_target[i] - m->steer[i];
        m->steer[i] += e > step ? step : (e < -step ? -step : e);
        if (m->mode[i] == 1) {
            const wl_real_t d = m->target[i] - m->pos[i], lim = m->speed[i] * dt;
            const wl_real_t mv = d > lim ? lim : (d < -lim ? -lim : d);
            m->pos[i] += mv;
            m->vel[i] = mv / dt;
        } else if (m->mode[i] == 2) {
            m->pos[i] += m->vel[i] * dt;
        } else {
            m->vel[i] = WL_C(0.0);
        }
    }
}

static sim_t sim;
static F(runtime_t) rt;
static F(sequence_t) seq;
static wl_time_t now; /* microseconds; starts just before the clock wraps */

/* Step until one of `until` event bits (or max ticks); print the phase line. */
static void run_phase(const char *name, unsigned until, int max_ticks)
{
    unsigned seen = 0u;
    int k;
    wl_real_t crude[3], odom[3], slip;
    for (k = 1; k <= max_ticks; k++) {
        sim_advance(&sim, DT);
        now += DT_US;
        seen |= F(rt_step)(&rt, now);
        if (seen & until) {
            break;
        }
    }
    F(rt_pose)(&rt, crude, odom, &slip);
    out_s(name);
    out_s(" ");
    out_u((uint32_t)(k > max_ticks ? max_ticks : k));
    out_s(" ");
    out_u((uint32_t)F(rt_state)(&rt));
    out_s(" ");
    out_u((uint32_t)F(rt_error)(&rt));
    out_s(" ");
    out_u(seen);
    for (k = 0; k < 3; k++) {
        out_s(" ");
        out_f(crude[k]);
    }
    for (k = 0; k < 3; k++) {
        out_s(" ");
        out_f(odom[k]);
    }
    out_s(" ");
    out_f(slip);
    out_s("\n");
}

static void refused(const char *what, wl_status_t st)
{
    out_s("REFUSED ");
    out_s(what);
    out_s(" ");
    out_u((uint32_t)st);
    out_s("\n");
}

int main(void)
{
    wl_hal_t hal;
    wl_status_t st;
    memset(&sim, 0, sizeof sim);
    hal.user = &sim;
    hal.steer_to = hal_steer_to;
    hal.drive_to = hal_drive_to;
    hal.drive_at = hal_drive_at;
    hal.read = hal_read;
    hal.set_home = hal_set_home;
    hal.stop_all = hal_stop_all;
    now = 4294000000u;
    st = F(rt_init)(&rt, &hal, now);
    if (st != WL_OK) {
        refused("init", st);
        return 1;
    }
    /* A gentle arc (straight if the vehicle cannot turn that tightly). */
    st = F(arc)(WL_C(0.6), WL_C(0.3), F(rt_steer)(&rt), &seq);
    if (st != WL_OK) {
        st = F(arc)(WL_C(0.6), WL_C(0.0), F(rt_steer)(&rt), &seq);
    }
    if (st == WL_OK && (st = F(rt_position)(&rt, &seq, now)) == WL_OK) {
        run_phase("ARC", WL_EV_DONE | WL_EV_FAILED, 4000);
    } else {
        refused("arc", st);
    }
    /* move(x, y): the vehicle's own single motion to a point. */
    st = F(move)(WL_C(0.8), WL_C(0.3), F(rt_steer)(&rt), &seq);
    if (st == WL_OK && (st = F(rt_position)(&rt, &seq, now)) == WL_OK) {
        run_phase("MOVE", WL_EV_DONE | WL_EV_FAILED, 4000);
    } else {
        refused("move", st);
    }
    /* Velocity driving, then stop. */
    st = F(rt_velocity)(&rt, WL_C(0.1), WL_C(0.02), WL_C(0.0), now);
    if (st == WL_OK) {
        run_phase("VELOCITY", 0u, 150);
        st = F(rt_stop)(&rt, now);
        run_phase("STOP", 0u, 100);
    } else {
        refused("velocity", st);
    }
    /* The watchdog: one command, then silence. */
    st = F(rt_velocity)(&rt, WL_C(0.05), WL_C(0.0), WL_C(0.0), now);
    if (st == WL_OK) {
        run_phase("WATCHDOG", WL_EV_TIMEOUT, (int)(U(COMMAND_TIMEOUT) / DT) + 200);
    } else {
        refused("watchdog", st);
    }
    out_s("END\n");
#ifdef WL_HOST
    fflush(stdout);
#endif
    return 0;
}
