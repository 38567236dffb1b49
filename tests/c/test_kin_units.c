/*
 * wl_velocity_saturate (csrc/wl_kinematics.c) for a partially steered vehicle whose admissible ICR set has an
 * endpoint at exactly rho = 0 (R itself on the boundary of S), a hand-made wl_vehicle_t: the saturation
 * chooses the curvature among straight (k = 0) and 1 / e of the endpoints e; the endpoint 0 offers no
 * curvature (a turn about R itself, which no speed v != 0 of R can follow) and is skipped: no division by
 * zero is raised, and the twist handed to the wheel map is (v, -k v x_ref, k v) with k the nearest of the
 * others.  The wheel map here only records the twist.  Written for issue 22 point 11 (tests/coverage/run.py:
 * the known gap of tests/coverage/untested.tsv; no example or coverage vehicle file has such an endpoint:
 * each end is y + dx cot(limit) rounded, exactly 0 only if it rounds to 0).  Built with the library:
 *     cc -std=c99 -I csrc tests/c/test_kin_units.c csrc/(all .c files) -lm      (-DWL_DOUBLE for double)
 * Prints "ok" (exit 0), or each failed check and exits 1.
 */
#include <fenv.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "wl_kinematics.h"

static int failures;

#define CHECK(cond)                                                         \
    do {                                                                    \
        if (!(cond)) {                                                      \
            printf("%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond); \
            failures++;                                                     \
        }                                                                   \
    } while (0)

static wl_real_t seen[3];
static int calls;

static wl_status_t record(const wl_real_t twist[3], const wl_real_t *prev, wl_real_t *steer, wl_real_t *drive,
    wl_real_t *top)
{
    (void)prev;
    seen[0] = twist[0];
    seen[1] = twist[1];
    seen[2] = twist[2];
    steer[0] = WL_C(0.0);
    drive[0] = twist[0];
    *top = WL_FABS(twist[0]);
    calls++;
    return WL_OK;
}

/* S = (-inf, 0] u [1.5, inf) with x_ref = 0.2 (ends 0 and 1.5), or its mirror (-inf, -1.5] u [0, inf). */
static const wl_real_t lo_a[2] = { WL_C(0.0), WL_C(1.5) }, hi_a[2] = { WL_C(0.0), WL_C(0.0) };
static const wl_real_t lo_b[2] = { WL_C(0.0), WL_C(0.0) }, hi_b[2] = { WL_C(-1.5), WL_C(0.0) };
static const unsigned char lo_fin[2] = { 0, 1 }, hi_fin[2] = { 1, 0 };
static const wl_real_t ends_a[2] = { WL_C(0.0), WL_C(1.5) }, ends_b[2] = { WL_C(-1.5), WL_C(-0.0) };

static wl_vehicle_t vehicle(int mirror)
{
    wl_vehicle_t v;
    memset(&v, 0, sizeof v);
    v.n_wheels = 1;
    v.kind = WL_PARTIALLY_STEERED;
    v.has_steering = 1;
    v.x_ref = WL_C(0.2);
    v.steer_min = WL_C(-1.0);
    v.steer_max = WL_C(1.0);
    v.steer_rate = WL_C(1.0);
    v.wheel_speed = WL_C(1.0);
    v.wheel_accel = WL_C(1.0);
    v.steer_threshold = WL_C(0.1);
    v.command_timeout = WL_C(1.0);
    v.wheel_x = NULL;
    v.wheel_y = NULL;
    v.odo_p = NULL;
    v.steered = NULL;
    v.icr.n = 2;
    v.icr.lo = mirror ? lo_b : lo_a;
    v.icr.hi = mirror ? hi_b : hi_a;
    v.icr.lo_fin = lo_fin;
    v.icr.hi_fin = hi_fin;
    v.icr.n_end = 2;
    v.icr.ends = mirror ? ends_b : ends_a;
    v.wheels = record;
    return v;
}

/* Saturate (v, 0, w) on the vehicle; 1 if the twist the wheel map got is (v, -k v x_ref, k v). */
static int saturates_to(int mirror, wl_real_t v, wl_real_t w, wl_real_t k)
{
    const wl_vehicle_t veh = vehicle(mirror);
    wl_real_t twist[3], steer[1], drive[1], top = WL_C(-1.0);
    int raised;
    twist[0] = v;
    twist[1] = WL_C(0.0);
    twist[2] = w;
    calls = 0;
    feclearexcept(FE_DIVBYZERO);
    CHECK(wl_velocity_saturate(&veh, twist, NULL, steer, drive, &top) == WL_OK);
    raised = fetestexcept(FE_DIVBYZERO) != 0;
    CHECK(!raised); /* the endpoint 0 is skipped, not divided by */
    CHECK(calls == 1 && top == WL_FABS(v));
    CHECK(seen[0] == v && twist[0] == v);
    CHECK(seen[2] == twist[2] && seen[1] == twist[1]);
    CHECK(seen[1] == -seen[2] * veh.x_ref);
    return !raised && seen[2] == k * v && WL_FABS(seen[1] + k * v * WL_C(0.2)) <= WL_C(1e-6) * WL_FABS(v);
}

int main(void)
{
    const wl_real_t k15 = WL_C(1.0) / WL_C(1.5);
    /* w / v = 10: straight is 10 away, 1 / 1.5 is 9.33 away; rho = 0 (curvature infinite) is no candidate */
    CHECK(saturates_to(0, WL_C(1.0), WL_C(10.0), k15));
    CHECK(saturates_to(0, WL_C(-2.0), WL_C(-20.0), k15)); /* backwards: the same curvature, w = k v */
    /* w / v = -10: straight (10 away) is nearer than 1 / 1.5 (10.67 away) */
    CHECK(saturates_to(0, WL_C(1.0), WL_C(-10.0), WL_C(0.0)));
    /* w / v = 1e6, far beyond every curvature: still 1 / 1.5, the largest admissible */
    CHECK(saturates_to(0, WL_C(1e-3), WL_C(1e3), k15));
    /* the mirror set, its endpoint written -0 (1 / -0 would be -inf): -1 / 1.5 for w / v = -10 */
    CHECK(saturates_to(1, WL_C(1.0), WL_C(-10.0), -k15));
    CHECK(saturates_to(1, WL_C(1.0), WL_C(10.0), WL_C(0.0)));
    if (failures != 0) {
        printf("%d failed\n", failures);
        return 1;
    }
    printf("ok\n");
    return 0;
}
