/*
 * Driver of bench/bench_2arc.py: one 2-arc solve per goal, through the public
 * <name>_two_arc, timed per call; run under callgrind with
 * --dump-before=bench_one it also gives the instructions of every call.
 * Built with -DVEH=<name> -DVEH_U=<NAME> (targets/wl_veh.h); goals come from bench_goals.h.
 */
#define _POSIX_C_SOURCE 199309L
#include "wl_veh.h"

#include <stdio.h>
#include <time.h>

#include "bench_goals.h"

static volatile int sink;

__attribute__((noinline)) static void bench_one(int i)
{
    F(sequence_t) seq;
    sink += (int)F(two_arc)(bench_goals[i][0], bench_goals[i][1], bench_goals[i][2], 0, &seq);
}

__attribute__((noinline)) static void bench_nop(int i)
{
    sink += i;
}

static double now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

int main(int argc, char **argv)
{
    int i, r;
    const int timed = argc > 1;
    if (!timed) {
        for (i = 0; i < BENCH_N; i++) {
            bench_one(i);
        }
        bench_nop(0); /* the dump before it closes the last call */
        return 0;
    }
    /* ns per call: best of 7 rounds per goal, minus the same for an empty call */
    for (i = 0; i < BENCH_N; i++) {
        double best = 1e30, best_nop = 1e30;
        for (r = 0; r < 7; r++) {
            double t0 = now_ns(), t1, t2;
            bench_one(i);
            t1 = now_ns();
            bench_nop(i);
            t2 = now_ns();
            best = t1 - t0 < best ? t1 - t0 : best;
            best_nop = t2 - t1 < best_nop ? t2 - t1 : best_nop;
        }
        printf("%.1f\n", best - best_nop);
    }
    return 0;
}
