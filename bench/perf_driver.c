/*
 * The performance benchmark's driver (bench/perf.py): the same file on the host
 * (callgrind) and on the emulated Cortex-M4F (SysTick under QEMU -icount).
 *     -DVEH=rocky8 -DVEH_U=ROCKY8 [-DBENCH_TARGET] [-DPERF_REPS=n]
 * with perf_cmds.h (command sets, prev_steer rows, 2-arc goals) and
 * plain_vehicle.h written by perf.py.
 *
 * Output lines:
 *     CAL <loop iterations> <ticks>                     (target only)
 *     VEL <set> <impl> <calls> <elapsed> <refused>      (velocity IK over one command set)
 *     CHECK <set> <commands> <status mismatches> <max |plain - wlgen|>
 *     ARC <goal> <elapsed> <status>                     (one 2-arc solve)
 *     ARC0 <elapsed>                                     (the empty measurement of one solve)
 *     RT <calls> <elapsed>                              (rt_step in steady velocity driving)
 * elapsed: SysTick ticks on the target, 0 on the host (the host counts with callgrind).
 */
#include "wl_veh.h"

#include <math.h>
#include <stddef.h>
#include <stdint.h>

#include "plain.h"

typedef struct {
    float a, b, c;
    int prev; /* row of perf_prev, -1: prev_steer NULL */
} vcmd_t;

typedef struct {
    float x, y, h;
} goal_t;

#include "perf_cmds.h"

#ifndef BENCH_RUNTIME
#define BENCH_RUNTIME /* rt_step is always measured: the stub HAL */
#endif
#define STUB_HAL_ROLLING /* its wheels roll: odometry sees real motion */
#include "stub_hal.h"

#ifndef PERF_REPS
#define PERF_REPS 16
#endif

volatile unsigned perf_sink;
static F(wheel_cmd_t) g_cmd;
static F(sequence_t) g_seq;
static float g_steer[VEH_N], g_speed[VEH_N];

static const float *prev_of(const vcmd_t *c) { return c->prev < 0 ? NULL : perf_prev[c->prev]; }

static int perf_nop(float a, float b, float c, const float *p) __attribute__((noinline));
static int perf_nop(float a, float b, float c, const float *p) { return a > b + c && p != NULL; }

/* One pass of impl over a command set: 0 nop (loop overhead), 1 wlgen, 2 plain. */
static stamp_t run_set(const vcmd_t *cmds, int n, int impl, unsigned *refused) __attribute__((noinline));
static stamp_t run_set(const vcmd_t *cmds, int n, int impl, unsigned *refused)
{
    int i;
    unsigned s = 0;
    stamp_t t0 = NOW(), t1;
    if (impl == 0) {
        for (i = 0; i < n; i++) {
            s += perf_nop(cmds[i].a, cmds[i].b, cmds[i].c, prev_of(&cmds[i])) != 0;
        }
    } else if (impl == 1) {
        for (i = 0; i < n; i++) {
            s += F(velocity)(cmds[i].a, cmds[i].b, cmds[i].c, prev_of(&cmds[i]), &g_cmd) != 0;
        }
    } else {
        for (i = 0; i < n; i++) {
            s += plain_velocity(cmds[i].a, cmds[i].b, cmds[i].c, prev_of(&cmds[i]), g_steer, g_speed) != 0;
        }
    }
    t1 = NOW();
    perf_sink += s;
    *refused = s;
    return ELAPSED(t0, t1);
}

static void check_set(int set, const vcmd_t *cmds, int n)
{
    int i, k, mismatch = 0;
    float worst = 0.0f;
    for (i = 0; i < n; i++) {
        const vcmd_t *c = &cmds[i];
        const int a = (int)F(velocity)(c->a, c->b, c->c, prev_of(c), &g_cmd);
        const int b = plain_velocity(c->a, c->b, c->c, prev_of(c), g_steer, g_speed);
        if ((a == 0) != (b == 0)) {
            mismatch++;
            continue;
        }
        for (k = 0; k < VEH_N && a == 0; k++) {
            const float ds = fabsf(g_cmd.steer[k] - g_steer[k]), dv = fabsf(g_cmd.speed[k] - g_speed[k]);
            worst = ds > worst ? ds : worst;
            worst = dv > worst ? dv : worst;
        }
    }
    out_s("CHECK ");
    out_u((unsigned long)set);
    out_s(" ");
    out_u((unsigned long)n);
    out_s(" ");
    out_u((unsigned long)mismatch);
    out_s(" ");
    out_g(worst);
    out_s("\n");
}

static void bench_sets(int reps)
{
    int set, impl, k;
    for (set = 0; set < PERF_N_SETS; set++) {
        const vcmd_t *cmds = perf_sets[set];
        const int n = perf_set_n[set];
        if (n == 0) {
            continue;
        }
        check_set(set, cmds, n);
        for (impl = 0; impl < 3; impl++) {
            unsigned long total = 0;
            unsigned refused = 0;
            (void)run_set(cmds, n, impl, &refused); /* warm-up */
            for (k = 0; k < reps; k++) {
                total += (unsigned long)run_set(cmds, n, impl, &refused);
            }
            out_s("VEL ");
            out_u((unsigned long)set);
            out_s(impl == 0 ? " nop " : (impl == 1 ? " wlgen " : " plain "));
            out_u((unsigned long)n * (unsigned long)reps);
            out_s(" ");
            out_u(total);
            out_s(" ");
            out_u(refused);
            out_s("\n");
        }
    }
}

static int arc_nop(float x, float y, float h) __attribute__((noinline));
static int arc_nop(float x, float y, float h) { return x > y + h; }

static void bench_two_arc(void)
{
    int i;
    stamp_t t0, t1, best0 = 0;
    for (i = 0; i < 8; i++) {
        int s;
        t0 = NOW();
        s = arc_nop(perf_goals[0].x, perf_goals[0].y, perf_goals[0].h);
        t1 = NOW();
        perf_sink += (unsigned)s;
        if (i == 0 || ELAPSED(t0, t1) < best0) {
            best0 = ELAPSED(t0, t1);
        }
    }
    out_s("ARC0 ");
    out_u((unsigned long)best0);
    out_s("\n");
    for (i = 0; i < PERF_N_GOALS; i++) {
        int s;
        t0 = NOW();
        s = (int)F(two_arc)(perf_goals[i].x, perf_goals[i].y, perf_goals[i].h, NULL, &g_seq);
        t1 = NOW();
        out_s("ARC ");
        out_u((unsigned long)i);
        out_s(" ");
        out_u((unsigned long)ELAPSED(t0, t1));
        out_s(" ");
        out_u((unsigned long)s);
        out_s("\n");
    }
}

/* ---------------------------------------------------------------- rt_step */
static sim_t g_sim;
static F(runtime_t) g_rt;
#define RT_STEPS 32

static void bench_rt(int reps)
{
    wl_hal_t hal;
    wl_time_t now = 0;
    unsigned long total = 0, total0 = 0;
    unsigned s = 0;
    int r, i;
    stub_hal(&hal, &g_sim);
    perf_sink += (unsigned)F(rt_init)(&g_rt, &hal, now); /* the status, used */
    perf_sink += (unsigned)F(rt_velocity)(&g_rt, perf_rt_cmd.a, perf_rt_cmd.b, perf_rt_cmd.c, now); /* the status, used */
    for (i = 0; i < 200; i++) { /* steer, then ramp to the commanded speeds: steady driving */
        now += 1000u;
        s += F(rt_step)(&g_rt, now);
    }
    for (r = 0; r < reps; r++) {
        stamp_t t0, t1;
        /* Untimed: a fresh command with the same values keeps the watchdog quiet. */
        perf_sink += (unsigned)F(rt_velocity)(&g_rt, perf_rt_cmd.a, perf_rt_cmd.b, perf_rt_cmd.c, now); /* the status, used */
        t0 = NOW();
        for (i = 0; i < RT_STEPS; i++) {
            now += 1000u; /* 1 kHz */
            s += F(rt_step)(&g_rt, now);
        }
        t1 = NOW();
        total += (unsigned long)ELAPSED(t0, t1);
        t0 = NOW();
        for (i = 0; i < RT_STEPS; i++) {
            now += 1000u;
            s += (unsigned)arc_nop((float)i, 0.0f, 0.0f);
        }
        t1 = NOW();
        total0 += (unsigned long)ELAPSED(t0, t1);
    }
    perf_sink += s;
    out_s("RT ");
    out_u((unsigned long)RT_STEPS * (unsigned long)reps);
    out_s(" ");
    out_u(total);
    out_s(" ");
    out_u(total0);
    out_s(" ");
    out_u((unsigned long)F(rt_state)(&g_rt));
    out_s("\n");
}

/* ---------------------------------------------------------------- rt_step in every state */
#define RT_STATES 7 /* WL_IDLE .. WL_FAULT */
static unsigned long g_st_max[RT_STATES], g_st_sum[RT_STATES], g_st_n[RT_STATES];
static stamp_t g_st_base;

/* One timed rt_step at 1 kHz, booked to the state it starts in. */
static void rt_timed(wl_time_t *now)
{
    const int st = (int)F(rt_state)(&g_rt);
    stamp_t t0, t1;
    unsigned long e;
    *now += 1000u;
    t0 = NOW();
    perf_sink += (unsigned)F(rt_step)(&g_rt, *now);
    t1 = NOW();
    e = (unsigned long)ELAPSED(t0, t1);
    e = e > (unsigned long)g_st_base ? e - (unsigned long)g_st_base : 0ul;
    if (st >= 0 && st < RT_STATES) {
        g_st_max[st] = e > g_st_max[st] ? e : g_st_max[st];
        g_st_sum[st] += e;
        g_st_n[st] += 1ul;
    }
}

/* Step until the runtime is in state want (at most limit steps), re-sending the velocity command (v, w, crab)
 * every 32 steps when resend is set (the watchdog stays quiet). */
static void rt_until(wl_time_t *now, int want, int limit, int resend, float v, float w, float c)
{
    int i;
    for (i = 0; i < limit && (int)F(rt_state)(&g_rt) != want; i++) {
        if (resend && i % 32 == 31) {
            perf_sink += (unsigned)F(rt_velocity)(&g_rt, v, w, c, *now);
        }
        rt_timed(now);
    }
}

/* A session that passes through every state: idle, velocity steering and driving (a command, then one that
 * steers the other way), stopping, a position move (the first 2-arc goal: steering, driving), a motor fault.
 * Prints "RTS <state> <steps> <max ticks> <sum ticks>" per state; the overhead (NOW() around an empty
 * call, the least of 8) is subtracted from each step. */
static void bench_rt_states(void)
{
    wl_hal_t hal;
    wl_time_t now = 0;
    int i, st;
    const float v = perf_rt_cmd.a, w = perf_rt_cmd.b, c = perf_rt_cmd.c;
    for (i = 0; i < 8; i++) {
        stamp_t t0, t1;
        t0 = NOW();
        perf_sink += (unsigned)arc_nop((float)i, 0.0f, 0.0f);
        t1 = NOW();
        if (i == 0 || ELAPSED(t0, t1) < g_st_base) {
            g_st_base = ELAPSED(t0, t1);
        }
    }
    for (i = 0; i < VEH_N; i++) {
        g_sim.steer[i] = g_sim.vel[i] = g_sim.pos[i] = 0.0f;
    }
    g_sim.fault = 0;
    stub_hal(&hal, &g_sim);
    perf_sink += (unsigned)F(rt_init)(&g_rt, &hal, now);
    for (i = 0; i < 20; i++) {
        rt_timed(&now);
    }
    perf_sink += (unsigned)F(rt_velocity)(&g_rt, v, w, c, now);
    rt_until(&now, (int)WL_VELOCITY_DRIVING, 20000, 1, v, w, c);
    for (i = 0; i < 200; i++) {
        if (i % 32 == 0) {
            perf_sink += (unsigned)F(rt_velocity)(&g_rt, v, w, c, now);
        }
        rt_timed(&now);
    }
    perf_sink += (unsigned)F(rt_velocity)(&g_rt, -v, -w, -c, now); /* the other way */
    for (i = 0; i < 400; i++) {
        if (i % 32 == 31) {
            perf_sink += (unsigned)F(rt_velocity)(&g_rt, -v, -w, -c, now);
        }
        rt_timed(&now);
    }
    perf_sink += (unsigned)F(rt_stop)(&g_rt, now);
    rt_until(&now, (int)WL_IDLE, 20000, 0, v, w, c);
#ifndef WL_NO_POSITION
    for (i = 0; i < PERF_N_GOALS; i++) { /* the first goal the planner answers */
        if (F(two_arc)(perf_goals[i].x, perf_goals[i].y, perf_goals[i].h, NULL, &g_seq) == WL_OK) {
            break;
        }
    }
    if (i < PERF_N_GOALS && F(rt_position)(&g_rt, &g_seq, now) == WL_OK) {
        rt_timed(&now);
        rt_until(&now, (int)WL_IDLE, 200000, 0, v, w, c);
    }
#endif
    perf_sink += (unsigned)F(rt_velocity)(&g_rt, v, w, c, now);
    for (i = 0; i < 50; i++) {
        rt_timed(&now);
    }
    g_sim.fault = 1; /* every motor reports a fault */
    for (i = 0; i < 50; i++) {
        rt_timed(&now);
    }
    for (st = 0; st < RT_STATES; st++) {
        out_s("RTS ");
        out_u((unsigned long)st);
        out_s(" ");
        out_u(g_st_n[st]);
        out_s(" ");
        out_u(g_st_max[st]);
        out_s(" ");
        out_u(g_st_sum[st]);
        out_s("\n");
    }
}

#ifdef BENCH_TARGET
int main(void)
{
    out_s("CAL 100000 ");
    out_u(board_calibrate(100000u));
    out_s("\n");
    bench_sets(PERF_REPS);
    bench_two_arc();
    bench_rt(PERF_REPS);
    bench_rt_states();
    out_s("END\n");
    return 0;
}
#else
/* perf_host vel SET IMPL | arc | rt : one measurement, for callgrind; no argument: the checks. */
#include <stdlib.h>
int main(int argc, char **argv)
{
    unsigned refused = 0;
    if (argc >= 2 && strcmp(argv[1], "vel") == 0 && argc == 4) {
        const int set = atoi(argv[2]), impl = atoi(argv[3]);
        int k;
        for (k = 0; k < PERF_REPS; k++) {
            (void)run_set(perf_sets[set], perf_set_n[set], impl, &refused);
        }
        printf("REFUSED %u\n", refused);
        return 0;
    }
    if (argc == 2 && strcmp(argv[1], "arc") == 0) {
        bench_two_arc();
        return 0;
    }
    if (argc == 2 && strcmp(argv[1], "rt") == 0) {
        bench_rt(PERF_REPS);
        return 0;
    }
    {
        int set;
        for (set = 0; set < PERF_N_SETS; set++) {
            if (perf_set_n[set] > 0) {
                check_set(set, perf_sets[set], perf_set_n[set]);
            }
        }
    }
    return 0;
}
#endif
