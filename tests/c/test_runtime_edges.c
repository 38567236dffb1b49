/*
 * The runtime against steer sensors that disagree with the motors, and two motor faults at once, one generated
 * vehicle (docs/reliability.md: nothing outside the vehicle's limits reaches a motor):
 *   - a stop while the steer sensors read beyond the limits (a sensor offset, a wheel pushed): every steer
 *     set-point is inside the limits (a reading past a limit is held at that limit, a fixed wheel is sent 0);
 *   - a velocity drive during which one wheel's reading jumps more than pi/2 from its set-point: that wheel
 *     is not driven (speed 0: driven hard across its line of travel it would only scrub) while the others are;
 *   - a steer phase with a reading stuck far beyond the limits: the phase times out (WL_ESTEER_TIMEOUT) within
 *     twice the limits' span at the steer rate plus WL_RT_MARGIN, not the stretched time the reading implies;
 *   - two wheels faulting in one step: WL_FAULT, and the fault cannot be cleared while either one persists;
 *   - a clock jump of nearly 2^31 us while velocity driving: the watchdog stops it, the pose stays finite;
 *   - a velocity command interrupting a position drive half way: the velocity drive starts, the pose moves on;
 *   - a drive stopped while the encoders read 50 times its distances: the pose moves at most 10 times them;
 *   - a hand-made drive segment of zero distances: accepted, it ends at once and drives nothing.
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

/* A stop with every reading beyond a limit (alternately above and below): all set-points inside. */
static void stop_with_readings_beyond_the_limits(void)
{
    int i;
    start();
    for (i = 0; i < VEH_N; i++) {
        m.has_read[i] = 1;
        m.read[i] = i % 2 == 0 ? U(STEER_MAX) + WL_C(0.5) : U(STEER_MIN) - WL_C(0.5);
    }
    steps(1);
    CHECK(F(rt_stop)(&rt, t += 10000u) == WL_OK);
    for (i = 0; i < VEH_N; i++) {
        const wl_real_t want = !F(wheel_steered)[i] ? WL_C(0.0) : (i % 2 == 0 ? U(STEER_MAX) : U(STEER_MIN));
        CHECK(m.last_steer_set[i] == want);
    }
    /* the same on a fault (every motor told to stop) */
    memset(m.last_steer_set, 0x7f, sizeof m.last_steer_set);
    m.fault[0] = 1;
    steps(1);
    CHECK(F(rt_state)(&rt) == WL_FAULT);
    for (i = 0; i < VEH_N; i++) {
        const wl_real_t want = !F(wheel_steered)[i] ? WL_C(0.0) : (i % 2 == 0 ? U(STEER_MAX) : U(STEER_MIN));
        CHECK(m.last_steer_set[i] == want);
    }
    CHECK(m.outside == 0);
}

/* One wheel's reading jumps 2 rad off its set-point while driving: that wheel's speed 0, the others driven. */
static void velocity_with_a_reading_across_the_line_of_travel(void)
{
    const wl_real_t v = WL_C(0.2);
    int i, driven = 0;
    start();
    /* a small error on wheel 0 (within the steer threshold: steered in), so the speeds are re-sent every step */
    m.off[0] = U(STEER_THRESHOLD) * WL_C(0.5);
    steps(1); /* read */
    CHECK(F(rt_velocity)(&rt, v, WL_C(0.0), WL_C(0.0), t) == WL_OK);
    steps(3);
    CHECK(F(rt_state)(&rt) == WL_VELOCITY_DRIVING);
    m.off[0] = WL_C(2.0);
    steps(1);
    CHECK(F(rt_state)(&rt) == WL_VELOCITY_DRIVING);
    CHECK(m.last_speed[0] == WL_C(0.0));
    for (i = 1; i < VEH_N; i++) {
        driven += m.last_speed[i] != WL_C(0.0);
    }
    CHECK(VEH_N == 1 || driven > 0);
    CHECK(m.outside == 0);
}

/* A steer phase with one reading stuck at 10 rad: it times out within 2 (max - min) / rate + margin. */
static void steer_phase_with_a_reading_far_beyond_the_limits(void)
{
    const int w = first_steered();
    const double bound = 2.0 * (double)(U(STEER_MAX) - U(STEER_MIN)) / (double)U(STEER_RATE) + (double)WL_RT_MARGIN;
    F(sequence_t) seq;
    double elapsed = 0.0;
    if (w < 0) {
        return; /* nothing steers */
    }
    start();
    m.has_read[w] = 1;
    m.read[w] = WL_C(10.0);
    steps(1); /* read */
    /* a motion that begins by steering in place: an arc (a long one for a car's limits), else a turn */
    if (F(arc)(WL_C(8.0), WL_C(0.5), NULL, &seq) != WL_OK || seq.segment[0].mode != WL_STEERING_IN_PLACE) {
        CHECK(F(turn)(WL_C(0.5), NULL, &seq) == WL_OK && seq.segment[0].mode == WL_STEERING_IN_PLACE);
    }
    CHECK(F(rt_position)(&rt, &seq, t) == WL_OK);
    while (F(rt_state)(&rt) != WL_IDLE && F(rt_state)(&rt) != WL_FAULT && elapsed < 1000.0) {
        steps(1);
        elapsed += 0.01;
    }
    CHECK(F(rt_error)(&rt) == WL_ESTEER_TIMEOUT);
    CHECK(elapsed <= bound + 0.05);
    CHECK(m.outside == 0);
}

/* Two wheels fault in one step: WL_FAULT; not cleared while the second still faults. */
static void two_faults_at_once(void)
{
    if (VEH_N < 2) {
        return;
    }
    start();
    m.fault[0] = 1;
    m.fault[VEH_N - 1] = 1;
    steps(1);
    CHECK(F(rt_state)(&rt) == WL_FAULT && F(rt_error)(&rt) == WL_EFAULT);
    m.fault[0] = 0;
    CHECK(F(rt_clear_fault)(&rt, t += 10000u) == WL_EFAULT && F(rt_state)(&rt) == WL_FAULT);
    m.fault[VEH_N - 1] = 0;
    CHECK(F(rt_clear_fault)(&rt, t += 10000u) == WL_OK && F(rt_state)(&rt) != WL_FAULT);
    CHECK(m.outside == 0);
}

/* A clock jump of nearly 2^31 us (the largest step forward; more reads as a clock going backwards) while
 * velocity driving: the watchdog stops the drive, and the pose estimate stays finite. */
static void velocity_drive_across_a_clock_jump(void)
{
    wl_real_t crude[3];
    start();
    CHECK(F(rt_velocity)(&rt, WL_C(0.2), WL_C(0.0), WL_C(0.0), t) == WL_OK);
    steps(3);
    CHECK(F(rt_state)(&rt) == WL_VELOCITY_DRIVING);
    (void)F(rt_step)(&rt, t += 0x7fff0000u);
    CHECK(F(rt_state)(&rt) == WL_STOPPING || F(rt_state)(&rt) == WL_IDLE);
    F(rt_pose)(&rt, crude, NULL, NULL);
    CHECK(isfinite(crude[0]) && isfinite(crude[1]) && isfinite(crude[2]));
    CHECK(m.outside == 0);
}

/* A velocity command that interrupts a position drive half way: the drive's part is kept for the pose,
 * the velocity drive starts, the pose estimate stays finite and moves forward. */
static void velocity_command_interrupting_a_position_drive(void)
{
    F(sequence_t) seq;
    wl_real_t crude[3];
    int i, k;
    start();
    CHECK(F(move)(WL_C(1.0), WL_C(0.0), NULL, &seq) == WL_OK);
    CHECK(F(rt_position)(&rt, &seq, t) == WL_OK);
    for (k = 0; k < 20 && F(rt_state)(&rt) != WL_POSITION_DRIVING; k++) {
        steps(1);
    }
    CHECK(F(rt_state)(&rt) == WL_POSITION_DRIVING);
    for (i = 0; i < VEH_N; i++) {
        m.pos[i] *= WL_C(0.5); /* half way (the ideal motors had arrived at once) */
        m.vel[i] = WL_C(0.1);
    }
    CHECK(F(rt_velocity)(&rt, WL_C(0.2), WL_C(0.0), WL_C(0.0), t += 10000u) == WL_OK);
    steps(20);
    CHECK(F(rt_state)(&rt) == WL_VELOCITY_DRIVING || F(rt_state)(&rt) == WL_VELOCITY_STEERING);
    F(rt_pose)(&rt, crude, NULL, NULL);
    CHECK(isfinite(crude[0]) && isfinite(crude[1]) && isfinite(crude[2]) && crude[0] > WL_C(0.0));
    CHECK(m.outside == 0);
}

/* A drive cut short by a stop while the encoders read factor (+-50) times the segment's distances (a runaway reading):
 * the distance booked into the pose estimate is at most 10 times the segment's motion, never unbounded. */
static void stop_with_encoders_far_past_the_segment(wl_real_t factor)
{
    F(sequence_t) seq;
    wl_real_t crude[3];
    int i, k;
    start();
    CHECK(F(move)(WL_C(0.5), WL_C(0.0), NULL, &seq) == WL_OK);
    CHECK(F(rt_position)(&rt, &seq, t) == WL_OK);
    for (k = 0; k < 20 && F(rt_state)(&rt) != WL_POSITION_DRIVING; k++) {
        steps(1);
    }
    CHECK(F(rt_state)(&rt) == WL_POSITION_DRIVING);
    for (i = 0; i < VEH_N; i++) {
        m.pos[i] *= factor;
        m.vel[i] = WL_C(0.1); /* still rolling: the stop cuts the segment short */
    }
    CHECK(F(rt_stop)(&rt, t += 10000u) == WL_OK);
    steps(50);
    F(rt_pose)(&rt, crude, NULL, NULL);
    CHECK(isfinite(crude[0]) && fabs((double)crude[0]) <= 10.0 * 0.5 + 1e-3
        && fabs((double)crude[1]) <= 10.0 * 0.5 + 1e-3);
    CHECK(m.outside == 0);
}

/* A drive segment whose distances are all 0 (a hand-made sequence within the bounds rt_position checks): it is
 * accepted and ends at once, no wheel driven anywhere. */
static void drive_segment_of_zero_distances(void)
{
    F(sequence_t) seq;
    unsigned s;
    int i;
    start();
    CHECK(F(move)(WL_C(0.5), WL_C(0.0), NULL, &seq) == WL_OK);
    for (s = 0u; s < seq.count; s++) {
        for (i = 0; i < VEH_N; i++) {
            seq.segment[s].drive[i] = WL_C(0.0);
        }
    }
    if (F(rt_position)(&rt, &seq, t) == WL_OK) {
        steps(50);
        CHECK(F(rt_state)(&rt) == WL_IDLE);
        for (i = 0; i < VEH_N; i++) {
            CHECK(m.pos[i] == WL_C(0.0));
        }
    }
    CHECK(m.outside == 0);
}

int main(void)
{
    stop_with_encoders_far_past_the_segment(WL_C(50.0));
    stop_with_encoders_far_past_the_segment(WL_C(-50.0));
    drive_segment_of_zero_distances();
    velocity_drive_across_a_clock_jump();
    velocity_command_interrupting_a_position_drive();
    stop_with_readings_beyond_the_limits();
    velocity_with_a_reading_across_the_line_of_travel();
    steer_phase_with_a_reading_far_beyond_the_limits();
    two_faults_at_once();
    if (failures != 0) {
        printf("FAILED %d\n", failures);
        return 1;
    }
    printf("ok\n");
    return 0;
}
