/* SPDX-License-Identifier: MIT */
#include "board.h"

#include <stdio.h>
#include <stdlib.h>

#define BOARD_MAX_WHEELS 32
#define BOARD_TICKS 3000u
#ifndef TWIST_VX /* the twist sent (tests/test_readme.py sets it; tests/test_docs.py's harness takes these) */
#define TWIST_VX 0.5f
#define TWIST_VY 0.2f
#define TWIST_WZ 0.3f
#endif

static wl_time_t ticks;
static float steer[BOARD_MAX_WHEELS], velocity[BOARD_MAX_WHEELS], position[BOARD_MAX_WHEELS];
static int n_seen;

static void note(int wheel)
{
    n_seen = wheel + 1 > n_seen ? wheel + 1 : n_seen;
}

static void steer_to(void *user, int wheel, wl_real_t angle)
{
    (void)user;
    note(wheel);
    steer[wheel] = (float)angle;
}

static void drive_to(void *user, int wheel, wl_real_t pos, wl_real_t speed, wl_real_t accel)
{
    (void)user, (void)speed, (void)accel;
    note(wheel);
    position[wheel] = (float)pos;
    velocity[wheel] = 0.0f;
}

static void drive_at(void *user, int wheel, wl_real_t v, wl_real_t accel)
{
    (void)user, (void)accel;
    note(wheel);
    velocity[wheel] = (float)v;
}

static void read_wheel(void *user, int wheel, wl_wheel_state_t *state)
{
    (void)user;
    state->steer = steer[wheel];
    state->position = position[wheel];
    state->velocity = velocity[wheel];
    state->fault = 0;
}

static void set_home(void *user, int wheel)
{
    (void)user;
    position[wheel] = 0.0f;
}

static void stop_all(void *user, wl_real_t accel)
{
    int i;
    (void)user, (void)accel;
    for (i = 0; i < BOARD_MAX_WHEELS; i++) {
        velocity[i] = 0.0f;
    }
}

wl_time_t board_micros(void)
{
    return ticks * 1000u;
}

void board_wait_tick(void)
{
    int i;
    for (i = 0; i < n_seen; i++) {
        position[i] += velocity[i] * 0.001f;
    }
    if (++ticks > BOARD_TICKS) {
        for (i = 0; i < n_seen; i++) {
            printf("%d %.7f %.7f\n", i, (double)steer[i], (double)velocity[i]);
        }
        exit(0);
    }
}

int board_twist(float *vx, float *vy, float *wz)
{
    if (ticks % 100u != 1u) {
        return 0;
    }
    *vx = TWIST_VX;
    *vy = TWIST_VY;
    *wz = TWIST_WZ;
    return 1;
}

wl_hal_t board_motors(void)
{
    wl_hal_t hal = { NULL, steer_to, drive_to, drive_at, read_wheel, set_home, stop_all };
    return hal;
}

void board_fault(wl_status_t why)
{
    printf("fault %d\n", (int)why);
    exit(3);
}
