/* SPDX-License-Identifier: MIT */
/*
 * wl_veh.h: the one harness header of the tests, the firmware images and the
 * benchmark.  The vehicle under test is chosen on the command line:
 *     cc -DVEH=rocky8 -DVEH_U=ROCKY8 -I generated/rocky8 -I generated/wl -I targets ...
 * and F(x) names its symbol <name>_x, U(x) its macro <NAME>_x.
 */
#ifndef WL_VEH_H
#define WL_VEH_H

#define WL_VEH_STR2(x) #x
#define WL_VEH_STR(x) WL_VEH_STR2(x)
#define WL_VEH_CAT2(a, b) a##_##b
#define WL_VEH_CAT(a, b) WL_VEH_CAT2(a, b)

#include WL_VEH_STR(VEH.h)
#include WL_VEH_STR(WL_VEH_CAT(VEH, runtime).h)

#define F(x) WL_VEH_CAT(VEH, x)
#define U(x) WL_VEH_CAT(VEH_U, x)
#ifndef VEH_N
#define VEH_N U(N_WHEELS)
#endif

#endif /* WL_VEH_H */
