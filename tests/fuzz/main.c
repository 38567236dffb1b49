/*
 * libFuzzer entry of one harness (-DHARNESS=kinematics|plan2arc|runtime) over several vehicles
 * (-DFUZZ_VEHICLES="X(asym3) X(car4) ..."): the first input byte picks the vehicle, the rest is
 * that vehicle's harness input.  With FUZZ_STATS set in the environment, the counters of the run
 * (calls, faults injected, ...) are printed at exit.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "wl_common.h"

typedef struct {
    unsigned long calls, refused, faults_injected, nan_readings, stuck, out_of_limit, time_abuse, stops, tampered;
} fz_stats_t;
fz_stats_t fz_stats;

#define FZ_CAT3(a, b, c) a##_##b##_##c
#define FZ_FN(v, h) FZ_CAT3(v, fuzz, h)
#define X(v) int FZ_FN(v, HARNESS)(const uint8_t *data, size_t size);
FUZZ_VEHICLES
#undef X
#define X(v) FZ_FN(v, HARNESS),
static int (*const harness[])(const uint8_t *, size_t) = { FUZZ_VEHICLES };
#undef X

static void fz_report(void)
{
    printf("FUZZ_STATS calls=%lu refused=%lu faults_injected=%lu nan_readings=%lu stuck=%lu out_of_limit=%lu "
           "time_abuse=%lu stops=%lu tampered=%lu\n", fz_stats.calls, fz_stats.refused, fz_stats.faults_injected,
           fz_stats.nan_readings, fz_stats.stuck, fz_stats.out_of_limit, fz_stats.time_abuse, fz_stats.stops,
           fz_stats.tampered);
}

int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    if (getenv("FUZZ_STATS") != NULL) {
        atexit(fz_report);
    }
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const size_t n = sizeof harness / sizeof harness[0];
    if (size < 1) {
        return 0;
    }
    return harness[data[0] % n](data + 1, size - 1);
}
