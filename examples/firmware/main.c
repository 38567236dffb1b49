/*
 * main.c: a small firmware around the C that `wlgen generate` writes for vehicles/rocky8.yaml
 * (a six-wheel, fully steered rover): the motor HAL, a control loop at a fixed rate, and a scenario
 * a rover could be sent by its operator:
 *
 *   t = 0 .. 2 s   drive at v = 0.3 m/s, w = 0.2 rad/s (the command repeated every 100 ms, as from a radio
 *                  link; the runtime's watchdog would stop the rover if the commands stopped coming)
 *   t = 2 s        stop (the wheels brake together)
 *   t = 3 s        print the pose, then move to the pose (1.5 m ahead, 0.5 m left, turned 0.5 rad)
 *                  relative to where the rover stands, and run until the move is done
 *   done           print the pose again and the time it took
 *
 * The motors are stubs (motors.c) and the clock is the tick counter, so the same program runs on the
 * host and on an emulated Cortex-M4F and prints the same poses as `wlgen simulate` (tests/
 * test_firmware_example.py checks that).  On a rover: replace motors.c by the motor controller
 * drivers, board_wait_tick() by a wait for the timer interrupt and board_now_us() by a free-running
 * microsecond counter.
 */
#include "console.h"
#include "motors.h"
#include "rocky8_runtime.h"

#define CONTROL_HZ 1000u                   /* the control loop's rate */
#define TICK_US (1000000u / CONTROL_HZ)    /* 1000 us a tick */
#define TICK_S (1.0f / (float)CONTROL_HZ)

/* ------------------------------------------------------------------ board: clock and tick */

static wl_time_t ticks; /* ticks since reset */

/* The runtime's clock: microseconds, wrapping at 2^32 (only differences count). */
static wl_time_t board_now_us(void)
{
    return ticks * TICK_US;
}

/* Wait for the next tick.  Here the stub motors advance by one tick instead (simulated time). */
static void board_wait_tick(motors_t *motors)
{
    motors_advance(motors, TICK_S);
    ticks++;
}

/* ------------------------------------------------------------------ the motor HAL (wl_hal_t) */
/* Each callback only queues a set-point or copies a reading: none waits for the motor. */

static void hal_steer_to(void *user, int wheel, wl_real_t angle)
{
    motors_t *m = user;
    m->wheel[wheel].steer_target = angle;
}

static void hal_drive_to(void *user, int wheel, wl_real_t position, wl_real_t speed, wl_real_t accel)
{
    motor_wheel_t *w = &((motors_t *)user)->wheel[wheel];
    w->position_mode = 1;
    w->target = position;
    w->speed_limit = speed;
    w->accel_limit = accel;
}

static void hal_drive_at(void *user, int wheel, wl_real_t velocity, wl_real_t accel)
{
    motor_wheel_t *w = &((motors_t *)user)->wheel[wheel];
    w->position_mode = 0;
    w->target = velocity;
    w->accel_limit = accel;
}

static void hal_read(void *user, int wheel, wl_wheel_state_t *state)
{
    const motor_wheel_t *w = &((motors_t *)user)->wheel[wheel];
    state->steer = w->steer;
    state->position = w->position - w->home;
    state->velocity = w->velocity;
    state->fault = 0; /* a real driver reports over-current, encoder loss, ... here */
}

static void hal_set_home(void *user, int wheel)
{
    motor_wheel_t *w = &((motors_t *)user)->wheel[wheel];
    w->home = w->position;
}

static void hal_stop_all(void *user, wl_real_t accel)
{
    motors_t *m = user;
    int i;
    for (i = 0; i < m->n; i++) {
        m->wheel[i].position_mode = 0;
        m->wheel[i].target = 0.0f;
        m->wheel[i].accel_limit = accel;
        m->wheel[i].steer_target = m->wheel[i].steer; /* hold the steering where it is */
    }
}

/* ------------------------------------------------------------------ reporting */

static void print_pose(const char *label, const rocky8_runtime_t *rt)
{
    wl_real_t crude[3], odom[3], slip;
    rocky8_rt_pose(rt, crude, odom, &slip);
    console_puts(label);
    console_puts(" t=");
    console_putfixed((float)ticks * TICK_S, 3);
    console_puts(" crude=");
    console_putfixed(crude[0], 6), console_puts(","), console_putfixed(crude[1], 6), console_puts(",");
    console_putfixed(crude[2], 6);
    console_puts(" odometry=");
    console_putfixed(odom[0], 6), console_puts(","), console_putfixed(odom[1], 6), console_puts(",");
    console_putfixed(odom[2], 6);
    console_puts("\n");
}

/* What to do about a refused command or a failed motion (see docs/integration.md). */
static void report(const char *what, wl_status_t status)
{
    if (status != WL_OK) {
        console_puts(what);
        console_puts(" refused: status ");
        console_putu((unsigned long)status);
        console_puts("\n");
    }
}

/* ------------------------------------------------------------------ main */

static motors_t motors;
static rocky8_runtime_t rt; /* all the runtime's state: 832 bytes, no allocation */

/* The HAL the runtime drives the motors through (rt_init copies it). */
static const wl_hal_t hal = {
    .user = &motors,
    .steer_to = hal_steer_to,
    .drive_to = hal_drive_to,
    .drive_at = hal_drive_at,
    .read = hal_read,
    .set_home = hal_set_home,
    .stop_all = hal_stop_all,
};

int main(void)
{
    rocky8_sequence_t seq;
    wl_status_t st;
    unsigned events = 0u;

    motors_init(&motors, ROCKY8_N_WHEELS, ROCKY8_STEER_RATE);
    if (rocky8_rt_init(&rt, &hal, board_now_us()) != WL_OK) {
        console_puts("rt_init refused the HAL\n");
        console_exit(1);
    }

    /* Velocity driving for 2 s, a fresh command every 100 ms; then stop and stand until t = 3 s. */
    while (ticks < 3u * CONTROL_HZ) {
        if (ticks < 2u * CONTROL_HZ && ticks % (CONTROL_HZ / 10u) == 0u) {
            report("velocity", rocky8_rt_velocity(&rt, WL_C(0.3), WL_C(0.2), WL_C(0.0), board_now_us()));
        }
        if (ticks == 2u * CONTROL_HZ) {
            report("stop", rocky8_rt_stop(&rt, board_now_us()));
        }
        events |= rocky8_rt_step(&rt, board_now_us());
        board_wait_tick(&motors);
    }
    print_pose("stopped", &rt);

    /* A move: plan it from where the wheels point now, then let the runtime drive it. */
    st = rocky8_move_pose(WL_C(1.5), WL_C(0.5), WL_C(0.5), rocky8_rt_steer(&rt), &seq);
    report("move (planning)", st);
    if (st == WL_OK) {
        report("move", rocky8_rt_position(&rt, &seq, board_now_us()));
    }
    for (;;) {
        unsigned ev = rocky8_rt_step(&rt, board_now_us());
        if (ev & WL_EV_FAILED) {
            report("move", rocky8_rt_error(&rt)); /* a steer or drive time-out: the rover has stopped */
            console_exit(1);
        }
        if (ev & WL_EV_DONE) {
            break;
        }
        if (ticks > 60u * CONTROL_HZ) {
            console_puts("move: not done after 60 s\n");
            console_exit(1);
        }
        board_wait_tick(&motors);
    }
    print_pose("moved", &rt);
    console_puts(events & WL_EV_FAILED ? "velocity driving failed\n" : "ok\n");
    console_exit(0);
    return 0;
}
