/*
 * Hand-written velocity IK (the benchmark's baseline): per wheel, the body
 * velocity at the contact point, atan2f for the steer angle, sqrtf for the
 * rolling speed, a flip by pi (speed negated) into the steer limits, and one
 * common scale factor for the wheel speed limit.  Plain single-precision C,
 * no work arrays, no extra checks beyond rejecting NaN/huge arguments; the
 * same results as <vehicle>_velocity(v, w, crab, NULL, &cmd) (bench.py
 * checks that they agree on every benchmark command).
 */
#include "hand.h"

#include <math.h>

static const float hand_x[HAND_N] = HAND_X_INIT;
static const float hand_y[HAND_N] = HAND_Y_INIT;
static const unsigned char hand_steered[HAND_N] = HAND_STEERED_INIT;

#define HAND_PI 3.14159265358979f
#define HAND_INPUT_MAX 1.0e6f
#define HAND_LIMIT_EPS 1.0e-6f

/* One steered wheel: flip (a, s) by pi into [lo, hi] if needed; 0 if it cannot get there. */
static int hand_flip(float *a, float *s)
{
    if (*a > HAND_STEER_MAX + HAND_LIMIT_EPS) {
        *a -= HAND_PI;
        *s = -*s;
    } else if (*a < HAND_STEER_MIN - HAND_LIMIT_EPS) {
        *a += HAND_PI;
        *s = -*s;
    }
    if (*a > HAND_STEER_MAX + HAND_LIMIT_EPS || *a < HAND_STEER_MIN - HAND_LIMIT_EPS) {
        return 0;
    }
    *a = *a > HAND_STEER_MAX ? HAND_STEER_MAX : (*a < HAND_STEER_MIN ? HAND_STEER_MIN : *a);
    return 1;
}

static void hand_scale(float speed[HAND_N], float top, float *scale)
{
    int i;
    *scale = 1.0f;
#if HAND_HAS_SPEED_LIMIT
    if (top > HAND_SPEED_MAX) {
        const float k = HAND_SPEED_MAX / top;
        for (i = 0; i < HAND_N; i++) {
            speed[i] *= k;
        }
        *scale = k;
    }
#else
    (void)speed;
    (void)top;
    (void)i;
#endif
}

int hand_velocity(float v, float w, float crab, float steer[HAND_N], float speed[HAND_N], float *scale)
{
    float vx, vy, top = 0.0f;
    int i;
    if (!(fabsf(v) <= HAND_INPUT_MAX && fabsf(w) <= HAND_INPUT_MAX && fabsf(crab) <= HAND_INPUT_MAX)) {
        return 1; /* also catches NaN */
    }
#if HAND_KIND == 0
    vx = v * cosf(crab);
    vy = v * sinf(crab);
#else
    if (crab != 0.0f) {
        return 2;
    }
    vx = v;
    vy = -w * HAND_X_REF;
#endif
    for (i = 0; i < HAND_N; i++) {
        const float ux = vx - w * hand_y[i];
        const float uy = vy + w * hand_x[i];
        float a = 0.0f, s = ux;
        if (hand_steered[i]) {
            a = atan2f(uy, ux);
            s = sqrtf(ux * ux + uy * uy);
            if (!hand_flip(&a, &s)) {
                return 3;
            }
        }
        steer[i] = a;
        speed[i] = s;
        if (fabsf(s) > top) {
            top = fabsf(s);
        }
    }
    hand_scale(speed, top, scale);
    return 0;
}

int hand_select(const float ang[HAND_N], const float mag[HAND_N], float steer[HAND_N], float speed[HAND_N],
    float *scale)
{
    float top = 0.0f;
    int i;
    for (i = 0; i < HAND_N; i++) {
        float a = ang[i], s = mag[i];
        if (hand_steered[i] && !hand_flip(&a, &s)) {
            return 3;
        }
        steer[i] = a;
        speed[i] = s;
        if (fabsf(s) > top) {
            top = fabsf(s);
        }
    }
    hand_scale(speed, top, scale);
    return 0;
}
