/* SPDX-License-Identifier: MIT */
/*
 * Part of wlgen's C library, which `wlgen generate` copies into its output's wl/ folder.
 * Firmware may ship this file, changed or not, in source or object form, under terms of
 * its choice and without this notice or any other attribution: the additional permission
 * for generated files in wlgen's LICENSE (wlgen itself is MIT licensed).
 */
/*
 * wl_core.h: what the kinematics (wl_kinematics) and the 2-arc planner (wl_plan2arc) both need: the
 * argument checks and the admissible ICR set.  The library's files use each other in one direction only:
 * wl_runtime -> wl_kinematics -> wl_plan2arc -> wl_core -> wl_common (tests/test_c_shape.py checks it).
 */
#ifndef WL_CORE_H
#define WL_CORE_H

#include "wl_common.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The ICR offsets rho (from R, on the reference line) that every steered wheel can follow:
 * n closed intervals [lo, hi] in increasing order (lo_fin / hi_fin 0: unbounded), and the
 * n_end finite endpoints in order (a single-point interval counts once). */
typedef struct {
    int n;
    const wl_real_t *lo;
    const wl_real_t *hi;
    const unsigned char *lo_fin;
    const unsigned char *hi_fin;
    int n_end;
    const wl_real_t *ends;
} wl_icr_set_t;

/* |x| <= WL_INPUT_MAX, false for NaN and +/-inf too: the magnitude as bits against the bound's (NaN above
 * infinity), one integer compare that no float flag can fold (a float compare under clang's -fno-honor-nans
 * lets NaN through). */
WL_INLINE int wl_arg_ok(wl_real_t x)
{
    return WL_ABS_BITS(x) <= WL_ABS_BITS(WL_INPUT_MAX);
}

/* prev_steer NULL, or n finite angles with |angle| <= WL_PREV_MAX: each magnitude as bits (NaN above
 * infinity) against the bound's, one integer compare per angle. */
WL_INLINE int wl_prev_ok(const wl_real_t *prev, int n)
{
    int i;
    if (prev == NULL) {
        return 1;
    }
    for (i = 0; i < n; i++) {
        if (WL_ABS_BITS(prev[i]) > WL_ABS_BITS(WL_PREV_MAX)) {
            return 0;
        }
    }
    return 1;
}

#ifdef __cplusplus
}
#endif

#endif /* WL_CORE_H */
