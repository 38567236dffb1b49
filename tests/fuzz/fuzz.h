/*
 * Shared pieces of the libFuzzer harnesses (docs/reliability.md): the byte reader, the number
 * decoder, the invariant check that aborts, counters, and the checks of one vehicle's outputs.
 * Included once per vehicle translation unit (VEH, VEH_U: targets/wl_veh.h), so everything is static.
 */
#ifndef FUZZ_H
#define FUZZ_H

#include "wl_veh.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef FUZZ_INJECT
#define FUZZ_INJECT 0 /* test hook: 1..5 plant one defect (see docs/reliability.md); the harness must abort */
#endif

/* An invariant: on violation, say which and abort (libFuzzer saves the input as a crash). */
#define FZ_CHECK(cond, what)                                                                      \
    do {                                                                                          \
        if (!(cond)) {                                                                            \
            fprintf(stderr, "INVARIANT VIOLATED (%s:%d, vehicle %s): %s [%s]\n", __FILE__, __LINE__, \
                WL_VEH_STR(VEH), what, #cond);                                                     \
            abort();                                                                              \
        }                                                                                         \
    } while (0)

/* FUZZ_TRACE set in the environment: every call is printed (to reproduce a finding by hand). */
static int fz_tracing(void)
{
    static int on = -1;
    if (on < 0) {
        on = getenv("FUZZ_TRACE") != NULL;
    }
    return on;
}
#define FZ_TRACE(...)                          \
    do {                                       \
        if (fz_tracing()) {                    \
            fprintf(stderr, __VA_ARGS__);      \
        }                                      \
    } while (0)

typedef struct {
    const uint8_t *d;
    size_t n;
} fz_in_t;

static unsigned fz_byte(fz_in_t *in)
{
    if (in->n == 0) {
        return 0u;
    }
    in->n--;
    return *in->d++;
}

static uint32_t fz_u32(fz_in_t *in)
{
    uint32_t x = 0;
    int i;
    for (i = 0; i < 4; i++) {
        x = (x << 8) | fz_byte(in);
    }
    return x;
}

/* A number: any bit pattern, a special value, or a plausible command value of many magnitudes. */
static wl_real_t fz_real(fz_in_t *in)
{
    static const double special[] = {
        0.0, -0.0, 1.0, -1.0, 0.5, 2.0, 3.14159265358979, -3.14159265358979, 6.28318530717959, 1.5707963267949,
        1e6, -1e6, 1000000.0000001, 1e-12, 1.0000001e-12, -1e-12, 2.2250738585e-313, 5e-324, 1e-300, 1e-38, 1e-45,
        1e30, 1e300, 100.0, 100.0001, -100.0, 0.6, -0.35, 0.5000001, 1e-6, 1e-9};
    const unsigned sel = fz_byte(in) % 8u;
    const uint32_t u = fz_u32(in);
    double x;
    switch (sel) {
    case 0: { /* raw bits of a wl_real_t */
        wl_real_t r;
        uint32_t lo = fz_u32(in);
        unsigned char b[8];
        memcpy(b, &u, 4);
        memcpy(b + 4, &lo, 4);
        memcpy(&r, b, sizeof r);
        return r;
    }
    case 1:
        x = special[u % (sizeof special / sizeof special[0])];
        if (u & 0x80000000u) {
            x = -x;
        }
        break;
    case 2: x = (u & 1u ? NAN : (u & 2u ? INFINITY : -INFINITY)); break;
    case 3: x = ((double)(u & 0xffffu) / 32768.0 - 1.0) * 10.0; break;            /* +-10 */
    case 4: x = ((double)(u & 0xffffu) / 32768.0 - 1.0) * 3.2; break;             /* +-pi */
    case 5: x = (u & 1u ? -1.0 : 1.0) * pow(10.0, (double)((u >> 1) % 800u) / 10.0 - 50.0); break; /* 1e-50..1e30 */
    case 6: x = (double)(int32_t)u / 2147483648.0 * 1e6; break;                    /* +-INPUT_MAX */
    default: x = (double)(int8_t)(u & 0xffu); break;                                /* small integers */
    }
    return (wl_real_t)x;
}

/* The rounding unit of wl_real_t. */
#define FZ_EPS (sizeof(wl_real_t) == sizeof(float) ? 1.1920929e-7 : 2.220446049250313e-16)

static int fz_valid_status(wl_status_t st)
{
    return (int)st >= (int)WL_OK && (int)st <= (int)WL_EDRIVE_TIMEOUT;
}

static int fz_arg_ok(wl_real_t x)
{
    return isfinite(x) && WL_FABS(x) <= WL_INPUT_MAX;
}

static int fz_prev_ok(const wl_real_t *prev)
{
    int i;
    for (i = 0; prev != NULL && U(HAS_STEERING) && i < VEH_N; i++) { /* no steered wheel: not read */
        if (!(isfinite(prev[i]) && WL_FABS(prev[i]) <= WL_PREV_MAX)) {
            return 0;
        }
    }
    return 1;
}

/* The steer set-point of wheel i is inside its limits: [STEER_MIN, STEER_MAX], 0 for a fixed wheel. */
static int fz_steer_ok(int i, wl_real_t a)
{
    if (!F(wheel_steered)[i]) {
        return a == WL_C(0.0);
    }
    return a >= U(STEER_MIN) && a <= U(STEER_MAX);
}

/* The counters a campaign reports (tests/fuzz/campaign.sh), printed at exit when FUZZ_STATS is set. */
typedef struct {
    unsigned long calls, refused, faults_injected, nan_readings, stuck, out_of_limit, time_abuse, stops, tampered;
} fz_stats_t;
extern fz_stats_t fz_stats; /* main.c */

#endif /* FUZZ_H */
