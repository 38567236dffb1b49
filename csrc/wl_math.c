/* SPDX-License-Identifier: MIT */
/*
 * Part of wlgen's C library, which `wlgen generate` copies into its output's wl/ folder.
 * Firmware may ship this file, changed or not, in source or object form, under terms of
 * its choice and without this notice or any other attribution: the additional permission
 * for generated files in wlgen's LICENSE (wlgen itself is MIT licensed).
 */
/* wl_math.c: the one out-of-line copy of the float kernels of wl_math.h (called by -Os builds). */
#ifndef WL_DOUBLE
#include "wl_math.h" /* alone: wl_common.h includes it (the library's files use each other one way) */

float wl_trig_ext(float x, int quarter)
{
    return wl_trig_inl(x, quarter);
}

void wl_sincosf_ext(float x, float *s, float *c)
{
    wl_sincosf_inl(x, s, c);
}

float wl_atan2f_ext(float y, float x)
{
    return wl_atan2f_inl(y, x);
}
#else
typedef int wl_math_double_build_t; /* a double build uses libm (ISO C: no empty file) */
#endif
