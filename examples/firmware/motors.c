/* motors.c: the first-order stub motors of motors.h. */
#include "motors.h"

#include <math.h>

static float clampf(float x, float lo, float hi)
{
    return x < lo ? lo : (x > hi ? hi : x);
}

void motors_init(motors_t *m, int n_wheels, float steer_rate)
{
    int i;
    m->n = n_wheels;
    for (i = 0; i < n_wheels; i++) {
        motor_wheel_t *w = &m->wheel[i];
        w->steer = w->steer_target = 0.0f;
        w->steer_rate = steer_rate;
        w->position = w->home = w->velocity = 0.0f;
        w->position_mode = 0;
        w->target = 0.0f;
        w->speed_limit = 0.0f;
        w->accel_limit = 1.0f;
    }
}

/* Move x towards target as a first-order system with time constant MOTOR_TAU_S, at most rate * dt. */
static float first_order(float x, float target, float rate, float dt)
{
    float step = (target - x) * (dt / (MOTOR_TAU_S > dt ? MOTOR_TAU_S : dt));
    return x + clampf(step, -rate * dt, rate * dt);
}

void motors_advance(motors_t *m, float dt)
{
    int i;
    for (i = 0; i < m->n; i++) {
        motor_wheel_t *w = &m->wheel[i];
        float v_wanted, v_old = w->velocity;
        w->steer = first_order(w->steer, w->steer_target, w->steer_rate, dt);
        if (w->position_mode) {
            /* The position loop: as fast as allowed, braking in time to stop at the target. */
            float error = w->target - (w->position - w->home);
            v_wanted = copysignf(fminf(w->speed_limit, sqrtf(2.0f * w->accel_limit * fabsf(error))), error);
        } else {
            v_wanted = w->target;
        }
        w->velocity = first_order(w->velocity, v_wanted, w->accel_limit, dt);
        w->position += 0.5f * (v_old + w->velocity) * dt;
        if (w->position_mode) {
            float error = w->target - (w->position - w->home);
            if (fabsf(error) < 1e-5f && fabsf(w->velocity) < w->accel_limit * dt) {
                w->position = w->home + w->target; /* arrived: the controller holds the target */
                w->velocity = 0.0f;
            }
        }
    }
}
