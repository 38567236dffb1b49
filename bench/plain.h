/*
 * The plain hand-written baseline of the performance benchmark (bench/perf.py):
 * velocity IK as the shortest correct C for one vehicle, without wlgen.  Per
 * wheel: the body velocity at the wheel, atan2f, sqrtf, and a flip by pi into
 * the steer limits (the candidate nearer prev_steer when both fit); no argument
 * checks, no speed scaling, no zero-speed handling.  bench/hand.c does more
 * (argument checks, speed scaling); this is the lower bar.
 * The vehicle's constants come from plain_vehicle.h (written by perf.py).
 */
#ifndef PLAIN_H
#define PLAIN_H

#include "plain_vehicle.h"

/* 0: ok, 3: a wheel cannot reach its direction inside the limits.  prev may be NULL (all zero). */
int plain_velocity(float v, float w, float crab, const float *prev, float steer[PLAIN_N], float speed[PLAIN_N]);

#endif
