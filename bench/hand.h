/*
 * The hand-written baseline of the benchmark: velocity inverse kinematics as
 * an embedded engineer would write it for one vehicle, without wlgen.
 * The vehicle's constants come from bench_vehicle.h (written by bench.py from
 * the vehicle file: wheel positions, steer limits, wheel speed limit).
 */
#ifndef HAND_H
#define HAND_H

#include "bench_vehicle.h"

/* 0: ok, 1: bad argument, 2: unsupported (crab on a vehicle that cannot crab), 3: steer limit. */
int hand_velocity(float v, float w, float crab, float steer[HAND_N], float speed[HAND_N], float *scale);

/* The same decisions applied to a wheel map computed elsewhere (used with CasADi's generated map). */
int hand_select(const float ang[HAND_N], const float mag[HAND_N], float steer[HAND_N], float speed[HAND_N],
    float *scale);

#endif
