/* wl_math.c: the one out-of-line copy of the float kernels of wl_math.h (called by -Os builds). */
#include "wl_common.h"

#ifndef WL_DOUBLE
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
