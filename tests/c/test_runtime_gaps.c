/*
 * The runtime of one generated vehicle in the rarer cases of its state machine and its odometry:
 *   - a velocity command that has to steer, with one steer reading stuck far beyond the limits: the velocity
 *     steer phase times out, WL_ESTEER_TIMEOUT, within twice the limits' span at the steer rate plus
 *     WL_RT_MARGIN (or the watchdog ends it first, where command_timeout is shorter than that);
 *   - a velocity command refused (a NaN) while velocity driving: the vehicle stops and rests, WL_IDLE, the
 *     error WL_EINVAL; while stopping: with no sequence waiting the stop goes on to rest
 *     (WL_IDLE); with a position sequence waiting for the wheels to rest, the sequence is dropped (the
 *     vehicle ends at rest, WL_IDLE, its pose where the stop left it);
 *   - a sequence whose segment has a NaN icr[1] (only), or icr[0] (only): refused, WL_EINVAL, the runtime
 *     stays WL_IDLE;
 *   - odometry from a heading outside [-pi, pi] (rt_set_pose): a step rolled forward moves the pose along
 *     that heading;
 *   - runaway encoders (a jump of 10 WL_INPUT_MAX in one step): turning (the wheels' jumps opposed), forward,
 *     and, on a vehicle whose every wheel is steered, sideways: the odometry pose stays where it was;
 *   - a drive segment of zero distances (hand-made) cut short by a stop before any step: nothing booked
 *     into the crude pose.
 * Written for issue 22 point 11 (tests/coverage/run.py: branches no other test took).  Compiled once per
 * vehicle:  cc -DVEH=rocky8 -DVEH_U=ROCKY8 -I generated/rocky8 -I generated/wl -I targets ...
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

/* Ideal motors (each arrives at once) whose steer readings can be offset (off[i]) or replaced (read[i] if
 * has_read[i]). */
typedef struct {
    wl_real_t steer[VEH_N], pos[VEH_N], vel[VEH_N], read[VEH_N], off[VEH_N];
    int has_read[VEH_N], fault[VEH_N];
    wl_real_t last_steer_set[VEH_N], last_speed[VEH_N];
    int outside; /* steer set-points outside the limits, or non-finite */
} motors_t;

static void m_steer_to(void *u, int i, wl_real_t a)
{
    motors_t *m = (motors_t *)u;
    if (!(a >= U(STEER_MIN) && a <= U(STEER_MAX)) || (!F(wheel_steered)[i] && a != WL_C(0.0))) {
        m->outside++;
    }
    m->steer[i] = a;
    m->last_steer_set[i] = a;
}

static void m_drive_to(void *u, int i, wl_real_t p, wl_real_t s, wl_real_t a)
{
    motors_t *m = (motors_t *)u;
    (void)a;
    m->pos[i] = p;
    m->vel[i] = WL_C(0.0);
    m->last_speed[i] = s;
}

static void m_drive_at(void *u, int i, wl_real_t v, wl_real_t a)
{
    motors_t *m = (motors_t *)u;
    (void)a;
    m->vel[i] = v;
    m->last_speed[i] = v;
}

static void m_read(void *u, int i, wl_wheel_state_t *st)
{
    const motors_t *m = (const motors_t *)u;
    st->steer = m->has_read[i] ? m->read[i] : m->steer[i] + m->off[i];
    st->position = m->pos[i];
    st->velocity = m->vel[i];
    st->fault = m->fault[i];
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
}

static F(runtime_t) rt;
static motors_t m;
static wl_time_t t;

static void start(void)
{
    static wl_hal_t hal = { 0, m_steer_to, m_drive_to, m_drive_at, m_read, m_set_home, m_stop_all };
    memset(&m, 0, sizeof m);
    hal.user = &m;
    t = 5000u;
    CHECK(F(rt_init)(&rt, &hal, t) == WL_OK);
}

static void steps(int n)
{
    int k;
    for (k = 0; k < n; k++) {
        (void)F(rt_step)(&rt, t += 10000u);
    }
}

static int first_steered(void)
{
    int i;
    for (i = 0; i < VEH_N; i++) {
        if (F(wheel_steered)[i]) {
            return i;
        }
    }
    return -1;
}

static void run_until_settled(int max_steps)
{
    int k;
    for (k = 0; k < max_steps && F(rt_state)(&rt) != WL_IDLE && F(rt_state)(&rt) != WL_FAULT; k++) {
        steps(1);
    }
}

/* A velocity command that has to steer while one reading is stuck at 10 rad: the steer phase times out within
 * 2 (max - min) / rate + margin, before the watchdog where command_timeout is longer (corner6's is not). */
static void velocity_steer_phase_times_out(void)
{
    const int w = first_steered();
    const double bound = 2.0 * (double)(U(STEER_MAX) - U(STEER_MIN)) / (double)U(STEER_RATE) + (double)WL_RT_MARGIN;
    double elapsed = 0.0;
    if (w < 0) {
        return;
    }
    start();
    m.has_read[w] = 1;
    m.read[w] = WL_C(10.0);
    steps(1);
    CHECK(F(rt_velocity)(&rt, WL_C(0.1), WL_C(0.05), WL_C(0.0), t) == WL_OK);
    steps(1);
    CHECK(F(rt_state)(&rt) == WL_VELOCITY_STEERING);
    while (F(rt_state)(&rt) == WL_VELOCITY_STEERING && elapsed < 1000.0) {
        steps(1);
        elapsed += 0.01;
    }
    CHECK(F(rt_state)(&rt) != WL_VELOCITY_STEERING && F(rt_state)(&rt) != WL_VELOCITY_DRIVING);
    if (bound + 0.05 < (double)U(COMMAND_TIMEOUT)) {
        CHECK(F(rt_error)(&rt) == WL_ESTEER_TIMEOUT && elapsed <= bound + 0.05);
    } else {
        CHECK(elapsed <= (double)U(COMMAND_TIMEOUT) + 0.05); /* the watchdog came first */
    }
    CHECK(m.outside == 0);
}

/* A refused velocity command while stopping, without and with a sequence waiting. */
static void refused_velocity_while_stopping(void)
{
    const wl_real_t nan = (wl_real_t)NAN;
    F(sequence_t) seq;
    wl_real_t crude[3];
    int i;
    /* a position drive stopped: STOPPING until the wheels rest; a refused command leaves the stop as it is */
    start();
    CHECK(F(move)(WL_C(0.5), WL_C(0.0), NULL, &seq) == WL_OK);
    CHECK(F(rt_position)(&rt, &seq, t) == WL_OK);
    for (i = 0; i < 20 && F(rt_state)(&rt) != WL_POSITION_DRIVING; i++) {
        steps(1);
    }
    for (i = 0; i < VEH_N; i++) {
        m.pos[i] *= WL_C(0.5);
        m.vel[i] = WL_C(0.1);
    }
    CHECK(F(rt_stop)(&rt, t += 10000u) == WL_OK && F(rt_state)(&rt) == WL_STOPPING);
    CHECK(F(rt_velocity)(&rt, nan, WL_C(0.0), WL_C(0.0), t += 10000u) == WL_EINVAL);
    CHECK(F(rt_state)(&rt) == WL_STOPPING);
    run_until_settled(500);
    CHECK(F(rt_state)(&rt) == WL_IDLE);
    /* velocity driving: a refused command stops the vehicle (every wheel speed 0 once at rest) */
    start();
    CHECK(F(rt_velocity)(&rt, WL_C(0.2), WL_C(0.0), WL_C(0.0), t) == WL_OK);
    steps(3);
    CHECK(F(rt_state)(&rt) == WL_VELOCITY_DRIVING);
    CHECK(F(rt_velocity)(&rt, nan, WL_C(0.0), WL_C(0.0), t += 10000u) == WL_EINVAL);
    CHECK(F(rt_state)(&rt) == WL_STOPPING || F(rt_state)(&rt) == WL_IDLE);
    run_until_settled(500);
    CHECK(F(rt_state)(&rt) == WL_IDLE && F(rt_error)(&rt) == WL_EINVAL);
    for (i = 0; i < VEH_N; i++) {
        CHECK(m.vel[i] == WL_C(0.0));
    }
    /* velocity driving, then a position sequence: it waits in STOPPING for the wheels to rest; a refused
     * velocity command then drops it: the vehicle comes to rest and stays there */
    start();
    CHECK(F(rt_velocity)(&rt, WL_C(0.2), WL_C(0.0), WL_C(0.0), t) == WL_OK);
    steps(3);
    CHECK(F(rt_state)(&rt) == WL_VELOCITY_DRIVING);
    CHECK(F(move)(WL_C(0.5), WL_C(0.0), NULL, &seq) == WL_OK);
    CHECK(F(rt_position)(&rt, &seq, t += 10000u) == WL_OK && F(rt_state)(&rt) == WL_STOPPING);
    CHECK(F(rt_velocity)(&rt, nan, WL_C(0.0), WL_C(0.0), t += 10000u) == WL_EINVAL);
    run_until_settled(500);
    CHECK(F(rt_state)(&rt) == WL_IDLE);
    F(rt_pose)(&rt, crude, NULL, NULL);
    steps(50);
    {
        wl_real_t later[3];
        F(rt_pose)(&rt, later, NULL, NULL);
        CHECK(later[0] == crude[0] && later[1] == crude[1] && later[2] == crude[2]); /* the sequence never ran */
    }
    CHECK(m.outside == 0);
}

/* A segment with a NaN icr[1] only, or icr[0] only: refused. */
static void sequence_with_a_nan_icr(void)
{
    F(sequence_t) seq;
    start();
    if (F(arc)(WL_C(1.0), WL_C(0.3), NULL, &seq) != WL_OK) {
        CHECK(F(move)(WL_C(1.0), WL_C(0.0), NULL, &seq) == WL_OK);
    }
    CHECK(seq.count >= 1u);
    seq.segment[seq.count - 1u].icr[1] = (wl_real_t)NAN;
    CHECK(F(rt_position)(&rt, &seq, t) == WL_EINVAL);
    CHECK(F(rt_state)(&rt) == WL_IDLE);
    seq.segment[seq.count - 1u].icr[1] = WL_C(0.0);
    seq.segment[seq.count - 1u].icr[0] = (wl_real_t)NAN; /* and icr[0] only */
    CHECK(F(rt_position)(&rt, &seq, t) == WL_EINVAL);
    CHECK(F(rt_state)(&rt) == WL_IDLE);
    steps(5);
    CHECK(F(rt_state)(&rt) == WL_IDLE);
}

/* Odometry from a heading of 4 rad (outside [-pi, pi]): rolling forward 0.1 m moves along that heading. */
static void odometry_from_a_heading_outside_pi(void)
{
    const wl_real_t pose[3] = { WL_C(1.0), WL_C(2.0), WL_C(4.0) };
    wl_real_t odom[3];
    int i;
    start();
    steps(1);
    F(rt_set_pose)(&rt, pose);
    for (i = 0; i < VEH_N; i++) {
        m.pos[i] += WL_C(0.1); /* every wheel at steer 0 rolls 0.1 m: straight ahead */
    }
    steps(1);
    F(rt_pose)(&rt, NULL, odom, NULL);
    CHECK(WL_FABS(odom[0] - (WL_C(1.0) + WL_C(0.1) * WL_COS(WL_C(4.0)))) <= WL_C(1e-5));
    CHECK(WL_FABS(odom[1] - (WL_C(2.0) + WL_C(0.1) * WL_SIN(WL_C(4.0)))) <= WL_C(1e-5));
    CHECK(WL_FABS(WL_ATAN2(WL_SIN(odom[2] - WL_C(4.0)), WL_COS(odom[2] - WL_C(4.0)))) <= WL_C(1e-5));
}

/* Runaway encoders: a jump of 10 WL_INPUT_MAX in one step leaves the odometry pose as it was. */
static void odometry_with_runaway_encoders(void)
{
    const wl_real_t jump = WL_C(10.0) * WL_INPUT_MAX;
    wl_real_t before[3], after[3];
    int i, all_steered = 1, k;
    for (k = 0; k < 3; k++) {
        start();
        steps(1);
        if (k == 2) { /* sideways: every wheel read at pi/2 (only where every wheel steers) */
            for (i = 0; i < VEH_N; i++) {
                all_steered = all_steered && F(wheel_steered)[i];
                m.has_read[i] = 1;
                m.read[i] = WL_PI / WL_C(2.0);
            }
            if (!all_steered) {
                break;
            }
            steps(1);
        }
        F(rt_pose)(&rt, NULL, before, NULL);
        for (i = 0; i < VEH_N; i++) {
            /* k 0: left wheels forward, right ones back (a turn); else all forward */
            m.pos[i] += k == 0 && F(wheel_y)[i] < WL_C(0.0) ? -jump : jump;
        }
        steps(1);
        F(rt_pose)(&rt, NULL, after, NULL);
        CHECK(after[0] == before[0] && after[1] == before[1] && after[2] == before[2]);
    }
}

/* A hand-made drive segment of zero distances, stopped before any step: nothing booked. */
static void zero_segment_stopped_at_once(void)
{
    F(sequence_t) seq;
    wl_real_t crude[3];
    unsigned s;
    int i;
    start();
    steps(1);
    CHECK(F(move)(WL_C(0.5), WL_C(0.0), NULL, &seq) == WL_OK);
    for (s = 0u; s < seq.count; s++) {
        for (i = 0; i < VEH_N; i++) {
            seq.segment[s].drive[i] = WL_C(0.0);
        }
    }
    if (F(rt_position)(&rt, &seq, t) == WL_OK) {
        CHECK(F(rt_stop)(&rt, t) == WL_OK);
        run_until_settled(100);
        CHECK(F(rt_state)(&rt) == WL_IDLE);
        F(rt_pose)(&rt, crude, NULL, NULL);
        CHECK(crude[0] == WL_C(0.0) && crude[1] == WL_C(0.0) && crude[2] == WL_C(0.0));
    }
    CHECK(m.outside == 0);
}

int main(void)
{
    velocity_steer_phase_times_out();
    refused_velocity_while_stopping();
    sequence_with_a_nan_icr();
    odometry_from_a_heading_outside_pi();
    odometry_with_runaway_encoders();
    zero_segment_stopped_at_once();
    if (failures != 0) {
        printf("FAILED %d\n", failures);
        return 1;
    }
    printf("ok\n");
    return 0;
}
