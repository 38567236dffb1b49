/* The plain baseline (see plain.h): written the way an embedded engineer writes it for one vehicle. */
#include "plain.h"

#include <math.h>

static const float plain_x[PLAIN_N] = PLAIN_X_INIT;
static const float plain_y[PLAIN_N] = PLAIN_Y_INIT;
static const unsigned char plain_steered[PLAIN_N] = PLAIN_STEERED_INIT;

#define PLAIN_PI 3.14159265358979f
#define PLAIN_EPS 1.0e-6f /* the limit tolerance wlgen uses (WL_LIMIT_EPS), so both agree on the boundary */

int plain_velocity(float v, float w, float crab, const float *prev, float steer[PLAIN_N], float speed[PLAIN_N])
{
    float vx, vy;
    int i;
#if PLAIN_KIND == 0
    vx = v * cosf(crab);
    vy = v * sinf(crab);
#else
    (void)crab;
    vx = v;
    vy = -w * PLAIN_X_REF;
#endif
    for (i = 0; i < PLAIN_N; i++) {
        const float ux = vx - w * plain_y[i];
        const float uy = vy + w * plain_x[i];
        if (plain_steered[i]) {
            const float a = atan2f(uy, ux), s = sqrtf(ux * ux + uy * uy);
            const float f = a > 0.0f ? a - PLAIN_PI : a + PLAIN_PI;
            const float p = prev != 0 ? prev[i] : 0.0f;
            const int oka = a >= PLAIN_STEER_MIN - PLAIN_EPS && a <= PLAIN_STEER_MAX + PLAIN_EPS;
            const int okf = f >= PLAIN_STEER_MIN - PLAIN_EPS && f <= PLAIN_STEER_MAX + PLAIN_EPS;
            float c;
            if (oka && (!okf || fabsf(a - p) <= fabsf(f - p))) {
                c = a;
                speed[i] = s;
            } else if (okf) {
                c = f;
                speed[i] = -s;
            } else {
                return 3;
            }
            steer[i] = c < PLAIN_STEER_MIN ? PLAIN_STEER_MIN : (c > PLAIN_STEER_MAX ? PLAIN_STEER_MAX : c);
        } else {
            steer[i] = 0.0f;
            speed[i] = ux;
        }
    }
    return 0;
}
