/*
 * The benchmark driver: the same file runs on the host (ns per call, and
 * under callgrind for instruction counts) and on the emulated Cortex-M4F
 * (instruction counts from SysTick under QEMU -icount, see targets/board.h).
 *
 * Built by bench/bench.py, once per vehicle:
 *     -DVEH=rocky8 -DVEH_U=ROCKY8 [-DBENCH_RUNTIME]   (the vehicle: tests/c/wl_veh.h)
 *     [-DBENCH_TARGET]   (the M4 image: SysTick, semihosting)
 * with bench_cmds.h (the command lists), bench_vehicle.h (for hand.c) and
 * cas.h / cas.c (CasADi's own code generation of the same maps) written by bench.py.
 *
 * Every runner calls one implementation over its command list; the
 * generated code is used only through its public header.
 *
 * Output lines:
 *     CAL <loop iterations> <ticks>           (target only: ticks of 2 * n instructions)
 *     RUN <runner> <calls> <elapsed> <refused> (ns on the host, SysTick ticks on the target;
 *                                             calls in the last round that returned non-zero)
 *     CHECK <impl> <commands> <status mismatches> <max |impl - wlgen|>
 */
#ifndef BENCH_TARGET
#define _POSIX_C_SOURCE 199309L /* clock_gettime */
#endif
#include "wl_veh.h"

#include <math.h>
#include <stddef.h>
#include <stdint.h>

#include "cas.h"
#include "hand.h"


typedef struct {
    float a, b, c;
} bcmd_t;

#include "bench_cmds.h"

#define STUB_HAL_HOST_CLOCK /* ns per call on the host */
#include "stub_hal.h"

volatile unsigned bench_sink;
static unsigned g_refused; /* calls of the last runner that did not return 0 (WL_OK) */

static F(wheel_cmd_t) g_cmd;
static F(sequence_t) g_seq;
static float g_steer[VEH_N], g_speed[VEH_N], g_scale;

/* ---------------------------------------------------------------- CasADi's raw code, wrapped */
static int cas_velocity(float v, float w, float crab, float steer[VEH_N], float speed[VEH_N], float *scale)
    __attribute__((noinline));
static int cas_velocity(float v, float w, float crab, float steer[VEH_N], float speed[VEH_N], float *scale)
{
    const casadi_real *arg[CAS_SZ_ARG];
    casadi_real *res[CAS_SZ_RES];
    casadi_int iw[CAS_SZ_IW + 1];
    casadi_real work[CAS_SZ_W + 1];
    casadi_real twist[3], ang[VEH_N], mag[VEH_N], ux[VEH_N], uy[VEH_N];
    if (!(fabsf(v) <= 1.0e6f && fabsf(w) <= 1.0e6f && fabsf(crab) <= 1.0e6f)) {
        return 1;
    }
#if HAND_KIND != 0
    if (crab != 0.0f) {
        return 2;
    }
#endif
    arg[0] = &v;
    arg[1] = &crab;
    arg[2] = &w;
    res[0] = twist;
    velocity_twist(arg, res, iw, work, 0);
    arg[0] = twist;
    res[0] = ang;
    res[1] = mag;
    res[2] = ux;
    res[3] = uy;
    wheels(arg, res, iw, work, 0);
    return hand_select(ang, mag, steer, speed, scale);
}

/* The loop overhead every runner shares (subtracted on the target). */
static int bench_nop(float a, float b, float c) __attribute__((noinline));
static int bench_nop(float a, float b, float c)
{
    return a > b + c;
}

/* ---------------------------------------------------------------- runners */
#define RUNNER(id, list, call)                                         \
    static stamp_t run_##id(void) __attribute__((noinline));           \
    static stamp_t run_##id(void)                                      \
    {                                                                  \
        int i;                                                         \
        unsigned s = 0;                                                \
        stamp_t t0 = NOW(), t1;                                        \
        for (i = 0; i < (int)(sizeof list / sizeof list[0]); i++) {    \
            const bcmd_t *c = &list[i];                                \
            s += (call) != 0;                                          \
        }                                                              \
        t1 = NOW();                                                    \
        bench_sink += s;                                               \
        g_refused = s;                                                 \
        return ELAPSED(t0, t1);                                        \
    }

RUNNER(empty, cmds_velocity, bench_nop(c->a, c->b, c->c))
RUNNER(velocity_wlgen, cmds_velocity, F(velocity)(c->a, c->b, c->c, NULL, &g_cmd))
RUNNER(velocity_hand, cmds_velocity, hand_velocity(c->a, c->b, c->c, g_steer, g_speed, &g_scale))
RUNNER(velocity_casadi, cmds_velocity, cas_velocity(c->a, c->b, c->c, g_steer, g_speed, &g_scale))
#ifdef HAVE_arc
RUNNER(arc_wlgen, cmds_arc, F(arc)(c->a, c->b, NULL, &g_seq))
#endif
#ifdef HAVE_turn
RUNNER(turn_wlgen, cmds_turn, F(turn)(c->a, NULL, &g_seq))
#endif
#ifdef HAVE_move
RUNNER(move_wlgen, cmds_move, F(move)(c->a, c->b, NULL, &g_seq))
#endif
#ifdef HAVE_crab
RUNNER(crab_wlgen, cmds_crab, F(crab)(c->a, c->b, NULL, &g_seq))
#endif
#ifdef HAVE_move_pose
RUNNER(move_pose_wlgen, cmds_move_pose, F(move_pose)(c->a, c->b, c->c, NULL, &g_seq))
#endif
#ifdef HAVE_two_arc
RUNNER(two_arc_wlgen, cmds_two_arc, F(two_arc)(c->a, c->b, c->c, NULL, &g_seq))
#endif

#ifdef BENCH_RUNTIME
/* The stub HAL (stub_hal.h): the runtime drives at steady state (VELOCITY_DRIVING),
 * the common case of a control loop. */
static sim_t g_sim;
static F(runtime_t) g_rt;
/* The runtime's clock: microseconds since the integer clock (ABI 2); seconds before it (a --baseline tree). */
#if WL_ABI_VERSION >= 2
typedef wl_time_t bench_time_t;
#define BENCH_TICK 1000u
#else
typedef float bench_time_t;
#define BENCH_TICK 0.001f
#endif
static bench_time_t g_now;
#define RT_STEPS 32

static stamp_t run_rt_step_wlgen(void) __attribute__((noinline));
static stamp_t run_rt_step_wlgen(void)
{
    int i;
    unsigned s = 0;
    stamp_t t0, t1;
    /* Untimed: a fresh velocity command keeps the watchdog quiet. */
    bench_sink += (unsigned)F(rt_velocity)(&g_rt, cmds_velocity[0].a, cmds_velocity[0].b, 0.0f, g_now); /* the status, used */
    t0 = NOW();
    for (i = 0; i < RT_STEPS; i++) {
        g_now += BENCH_TICK; /* 1 kHz */
        s += F(rt_step)(&g_rt, g_now);
    }
    t1 = NOW();
    bench_sink += s;
    g_refused = 0u;
    return ELAPSED(t0, t1);
}

static void rt_setup(void)
{
    wl_hal_t hal;
    stub_hal(&hal, &g_sim);
    g_now = 0;
    bench_sink += (unsigned)F(rt_init)(&g_rt, &hal, g_now); /* the status, used */
    bench_sink += (unsigned)F(rt_velocity)(&g_rt, cmds_velocity[0].a, cmds_velocity[0].b, 0.0f, g_now); /* the status, used */
    (void)F(rt_step)(&g_rt, g_now);
    (void)F(rt_step)(&g_rt, g_now + BENCH_TICK);
    g_now += 2 * BENCH_TICK;
}
#endif

typedef struct {
    const char *name;
    stamp_t (*run)(void);
    int calls; /* calls of the measured function per run */
} runner_t;

#define N_OF(list) ((int)(sizeof list / sizeof list[0]))

static const runner_t runners[] = {
    { "empty", run_empty, N_OF(cmds_velocity) },
    { "velocity_wlgen", run_velocity_wlgen, N_OF(cmds_velocity) },
    { "velocity_hand", run_velocity_hand, N_OF(cmds_velocity) },
    { "velocity_casadi", run_velocity_casadi, N_OF(cmds_velocity) },
#ifdef HAVE_arc
    { "arc_wlgen", run_arc_wlgen, N_OF(cmds_arc) },
#endif
#ifdef HAVE_turn
    { "turn_wlgen", run_turn_wlgen, N_OF(cmds_turn) },
#endif
#ifdef HAVE_move
    { "move_wlgen", run_move_wlgen, N_OF(cmds_move) },
#endif
#ifdef HAVE_crab
    { "crab_wlgen", run_crab_wlgen, N_OF(cmds_crab) },
#endif
#ifdef HAVE_move_pose
    { "move_pose_wlgen", run_move_pose_wlgen, N_OF(cmds_move_pose) },
#endif
#ifdef HAVE_two_arc
    { "two_arc_wlgen", run_two_arc_wlgen, N_OF(cmds_two_arc) },
#endif
#ifdef BENCH_RUNTIME
    { "rt_step_wlgen", run_rt_step_wlgen, RT_STEPS },
#endif
};

/* The baselines must compute what the generated code computes. */
static void check(const char *impl, int casadi)
{
    int i, k, mismatch = 0;
    float worst = 0.0f;
    for (i = 0; i < N_OF(cmds_velocity); i++) {
        const bcmd_t *c = &cmds_velocity[i];
        const int a = (int)F(velocity)(c->a, c->b, c->c, NULL, &g_cmd);
        const int b = casadi ? cas_velocity(c->a, c->b, c->c, g_steer, g_speed, &g_scale)
                             : hand_velocity(c->a, c->b, c->c, g_steer, g_speed, &g_scale);
        if ((a == 0) != (b == 0)) {
            mismatch++;
            continue;
        }
        if (a != 0) {
            continue;
        }
        for (k = 0; k < VEH_N; k++) {
            worst = fmaxf(worst, fabsf(g_cmd.steer[k] - g_steer[k]));
            worst = fmaxf(worst, fabsf(g_cmd.speed[k] - g_speed[k]));
        }
        worst = fmaxf(worst, fabsf(g_cmd.scale - g_scale));
    }
    out_s("CHECK ");
    out_s(impl);
    out_s(" ");
    out_u((unsigned long)N_OF(cmds_velocity));
    out_s(" ");
    out_u((unsigned long)mismatch);
    out_s(" ");
    out_g(worst);
    out_s("\n");
}

static void run_all(int reps, const char *only)
{
    size_t r;
    for (r = 0; r < sizeof runners / sizeof runners[0]; r++) {
        unsigned long total = 0;
        int k;
#ifndef BENCH_TARGET
        if (only != NULL && strcmp(only, runners[r].name) != 0) {
            continue;
        }
#else
        (void)only;
#endif
        (void)runners[r].run(); /* warm-up (and first-call effects) */
        for (k = 0; k < reps; k++) {
            total += (unsigned long)runners[r].run();
        }
        out_s("RUN ");
        out_s(runners[r].name);
        out_s(" ");
        out_u((unsigned long)runners[r].calls * (unsigned long)reps);
        out_s(" ");
        out_u(total);
        out_s(" ");
        out_u(g_refused);
        out_s("\n");
    }
}

#ifdef BENCH_TARGET
int main(void)
{
#ifdef BENCH_RUNTIME
    rt_setup();
#endif
    out_s("CAL 100000 ");
    out_u(board_calibrate(100000u));
    out_s("\n");
    check("hand", 0);
    check("casadi", 1);
    run_all(BENCH_REPS, NULL);
    out_s("END\n");
    return 0;
}
#else
#include <stdlib.h>
/* bench_host            check, then ns per call of every runner (best of 5 rounds)
 * bench_host cg NAME    run only runner NAME, BENCH_REPS times (for callgrind) */
int main(int argc, char **argv)
{
    int round;
#ifdef BENCH_RUNTIME
    rt_setup();
#endif
    if (argc == 3 && strcmp(argv[1], "cg") == 0) {
        run_all(BENCH_CG_REPS, argv[2]);
        return 0;
    }
    check("hand", 0);
    check("casadi", 1);
    for (round = 0; round < 5; round++) {
        run_all(BENCH_REPS, argc == 2 ? argv[1] : NULL);
    }
    return 0;
}
#endif
