/* SPDX-License-Identifier: MIT */
/*
 * Part of wlgen's C library, which `wlgen generate` copies into its output's wl/ folder.
 * Firmware may ship this file, changed or not, in source or object form, under terms of
 * its choice and without this notice or any other attribution: the additional permission
 * for generated files in wlgen's LICENSE (wlgen itself is MIT licensed).
 */
/*
 * wl_common.h: precision, math macros, the motor HAL and the vehicle
 * descriptor shared by the wlgen C library (wl_*.c) and every generated
 * vehicle.  Part of the fixed library: `wlgen generate` copies this folder
 * unchanged into OUTPUT/wl/; the per-vehicle folders hold only what depends
 * on the vehicle.
 *
 * Compile-time options: every macro the library and the generated vehicles
 * read that a build may set, here in one place with its default.  Set them
 * for the whole build (the wl/ files and every vehicle alike), e.g.
 * cc -DWL_DOUBLE ...; tests/test_c_options.py builds and tests each one.
 *
 *   WL_DOUBLE            precision.  Not defined (default): wl_real_t is float,
 *                        for MCUs with a single-precision FPU (the float kernels
 *                        of wl_math.h, float literals only).  Defined: double,
 *                        and libm's double functions.
 *   WL_P2A_ENDPOINT_CAP  the most finite endpoints of an admissible ICR set the
 *                        2-arc planner's stack buffers hold (WL_P2A_MAX_BREAKPOINTS
 *                        of it each).  Default WL_P2A_MAX_ENDPOINTS (wl_abi.h, the
 *                        most any vehicle file can have).  Define it as the largest
 *                        <NAME>_P2A_N_ENDPOINTS of the firmware's vehicles to shrink
 *                        that stack; every vehicle header checks its own count
 *                        against it (#error), and wl_plan2arc refuses a larger set
 *                        (WL_EINVAL).
 *   WL_NO_TWO_ARC        leave out the 2-arc planner (a firmware that plans
 *                        with the other moves only): wl_plan2arc.c compiles to
 *                        nothing, and <name>_two_arc, and <name>_move_pose on a
 *                        vehicle that is not fully steered (there it is the
 *                        2-arc), are not declared.  The other position moves
 *                        and the runtime's position driving stay.
 *   WL_NO_POSITION       velocity driving only: leave out every position move
 *                        (<name>_arc, _turn, _crab, _move, _move_pose and, as
 *                        if WL_NO_TWO_ARC were defined too, _two_arc) and the
 *                        runtime's position driving (<name>_rt_position and the
 *                        WL_POSITION_* states of <name>_rt_step).  What stays:
 *                        <name>_velocity, _twist, _twist_to_wheels, _twist_pose,
 *                        _wheels_to_twist, _odometry_step, and the runtime's
 *                        velocity driving, stop, watchdog, faults and odometry,
 *                        unchanged.  The types and the <name>_runtime_t layout
 *                        are the same in every configuration.  Flash each one
 *                        costs: docs/footprint.md.
 *   WL_NO_OWN_RANGES     leave out per-wheel steer limits (a vehicle file's
 *                        axles[].wheels[].steer): every steered wheel has the
 *                        vehicle's limits.steer.  The header of a vehicle whose
 *                        wheels have their own refuses to compile (#error).
 *   WL_NO_STEER_OFFSETS  leave out steering-axis offsets (a vehicle file's
 *                        axles[].wheels[].steer_offset): every contact point is
 *                        on its steering axis.  The header of a vehicle with
 *                        offsets refuses to compile (#error).  Both are for a
 *                        firmware whose vehicles use neither (the code is kept
 *                        otherwise because the descriptor chooses it at run
 *                        time); what they save: docs/footprint.md.  The library
 *                        and every vehicle are compiled with the same macros, as
 *                        with WL_DOUBLE.
 *   WL_SOFT_SQRT         float builds: the square root in integer arithmetic
 *                        (wl_sqrtf_soft, correctly rounded) also where the FPU's
 *                        instruction or the host's sqrtf would be used; the
 *                        default on soft-float targets.  For an FPU without a
 *                        square root, and for testing the soft path on a host.
 *   WL_P2A_STATS         work counting, for tests and budgets.  Not defined
 *                        (default): no counting in the planner's loops, a
 *                        wl_p2a_stats_t stays 0.  Defined: wl_plan2arc counts its
 *                        evaluations, and wl_plan2arc.h declares the test access
 *                        wl_p2a_stationary_point.
 *
 * Not options (set by the compiler, listed here for completeness): at -Os
 * (__OPTIMIZE_SIZE__) the per-wheel steer choice and the float kernels are
 * called out of line instead of inlined (WL_INLINE_WHEEL below,
 * WL_MATH_OUT_OF_LINE in wl_math.h); -ffinite-math-only, and -ffast-math or
 * -Ofast without -fno-finite-math-only, are refused (#error below).
 *
 * Float flags (docs/runtime.md, "Compiler flags"; tests/test_fastmath.py builds and tests each):
 * every finiteness test of the library reads the value's bits (WL_ISFINITE below), which no float flag
 * changes, and every division is by a value bounded away from zero, so accepted are -ffast-math
 * -fno-finite-math-only, -funsafe-math-optimizations (-freciprocal-math, -fassociative-math,
 * -fno-signed-zeros, -fno-trapping-math), -fno-math-errno, and clang's -fno-honor-nans alone.
 * Refused: whatever defines __FINITE_MATH_ONLY__ to 1 (gcc and clang -ffinite-math-only, -ffast-math and
 * -Ofast without -fno-finite-math-only, clang -fno-honor-nans -fno-honor-infinities together): the
 * compiler may then assume every computed value finite and fold a test of it either way.  Not supported,
 * though no macro shows it (so not refused): clang's -fno-honor-infinities alone (the 2-arc planner
 * computes with infinities as values).
 */
#ifndef WL_COMMON_H
#define WL_COMMON_H

#if defined(WL_NO_POSITION) && !defined(WL_NO_TWO_ARC)
#define WL_NO_TWO_ARC /* no position moves, so no 2-arc either */
#endif

#ifndef WL_P2A_ENDPOINT_CAP
#define WL_P2A_ENDPOINT_CAP WL_P2A_MAX_ENDPOINTS /* wl_abi.h */
#endif

#include <math.h>
#include <stddef.h>
#include <stdint.h>

#include "wl_abi.h"

/* The checks that keep NaN and infinity from the motors test the bits of the values (WL_ISFINITE), and no
 * float flag changes those; but -ffinite-math-only (part of -ffast-math and -Ofast) lets the compiler assume
 * no computed value is NaN or infinite, so a test of one may be folded either way.  Refused: every build
 * with __FINITE_MATH_ONLY__ set.  The other value-changing flags are accepted (list: above). */
#if defined(__FINITE_MATH_ONLY__) && __FINITE_MATH_ONLY__
/* clang-format off */
#error "wlgen's C must not be built with -ffast-math, -Ofast or -ffinite-math-only (or clang's -fno-honor-nans with -fno-honor-infinities): the compiler could assume no value is NaN or infinite and drop the checks that keep them from the motors. Add -fno-finite-math-only (accepted: -ffast-math -fno-finite-math-only, -funsafe-math-optimizations, -fno-math-errno, clang's -fno-honor-nans alone)"
/* clang-format on */
#endif

#ifdef WL_DOUBLE
typedef double wl_real_t;
#define WL_C(x) x
#define WL_SQRT sqrt
#define WL_SIN sin
#define WL_COS cos
#define WL_TAN tan
#define WL_ASIN asin
#define WL_ACOS acos
#define WL_ATAN atan
#define WL_ATAN2 atan2
#define WL_EXP exp
#define WL_LOG log
#define WL_POW pow
#define WL_FABS fabs
#define WL_FLOOR floor
#define WL_CEIL ceil
#define WL_FMOD fmod
#define WL_FMIN fmin
#define WL_FMAX fmax
#define WL_HYPOT hypot
#define WL_COPYSIGN copysign
#define WL_XCSC(x) ((x) / sin(x))
#else
#include "wl_math.h"
typedef float wl_real_t;
/* Float literals: a float build never computes in double (-Wdouble-promotion clean). */
#define WL_C(x) x##f
/* No libm in a float build (docs/footprint.md): sqrt, sin, cos, atan2, fmod, floor, ceil, fmin and fmax are
 * the library's own kernels (errors: wl_math.h), fabs and copysign the compiler's built-ins.  The functions
 * the library has no kernel for are names that do not exist, so a use is an error at compile time, not a
 * libm call at link time. */
#define WL_SQRT wl_sqrtf
#define WL_SIN wl_sinf
#define WL_COS wl_cosf
#define WL_TAN wl_no_libm_in_float_builds_tan
#define WL_ASIN wl_no_libm_in_float_builds_asin
#define WL_ACOS wl_no_libm_in_float_builds_acos
#define WL_ATAN wl_no_libm_in_float_builds_atan
#define WL_ATAN2 wl_atan2f
#define WL_EXP wl_no_libm_in_float_builds_exp
#define WL_LOG wl_no_libm_in_float_builds_log
#define WL_POW wl_no_libm_in_float_builds_pow
#define WL_FABS WL_FABSF
#define WL_FLOOR wl_floorf
#define WL_CEIL wl_ceilf
#define WL_FMOD wl_fmodf
#define WL_FMIN wl_fminf
#define WL_FMAX wl_fmaxf
#define WL_HYPOT wl_no_libm_in_float_builds_hypot
#define WL_COPYSIGN WL_COPYSIGNF
#define WL_XCSC wl_xcscf
#endif

/* *s = sin x, *c = cos x (float: one reduction). */
#ifdef WL_DOUBLE
#define WL_SINCOS(x, s, c) (*(s) = sin(x), *(c) = cos(x))
#else
#define WL_SINCOS(x, s, c) wl_sincosf((x), (s), (c))
#endif

/* The magnitude bits of x (sign cleared): for IEEE 754 values, |x| <= |y| exactly when
 * WL_ABS_BITS(x) <= WL_ABS_BITS(y) as unsigned integers, and NaN is above every infinity, so one
 * integer comparison bounds a value and rejects NaN and infinity (no float compare and flag move). */
#ifdef WL_DOUBLE
typedef uint64_t wl_bits_t;
#define WL_SIGN_MASK UINT64_C(0x7fffffffffffffff)
#define WL_INF_BITS UINT64_C(0x7ff0000000000000) /* finite: WL_ABS_BITS(x) < WL_INF_BITS */
#else
typedef uint32_t wl_bits_t;
#define WL_SIGN_MASK UINT32_C(0x7fffffff)
#define WL_INF_BITS UINT32_C(0x7f800000) /* finite: WL_ABS_BITS(x) < WL_INF_BITS */
#endif
static inline wl_bits_t wl_abs_bits(wl_real_t x)
{
    union {
        wl_real_t f;
        wl_bits_t u;
    } c;
    c.f = x;
    return c.u & WL_SIGN_MASK;
}
#define WL_ABS_BITS(x) wl_abs_bits(x)
/* Finiteness and NaN from the bits: integer compares, which no float flag (-ffast-math -fno-finite-math-only,
 * -funsafe-math-optimizations, clang's -fno-honor-nans, ...) lets the compiler fold away, unlike isfinite,
 * isnan, isinf or x != x.  The library tests every value it checks this way. */
#define WL_ISFINITE(x) (wl_abs_bits(x) < WL_INF_BITS)
#define WL_ISNAN(x) (wl_abs_bits(x) > WL_INF_BITS)
#define WL_ISINF(x) (wl_abs_bits(x) == WL_INF_BITS)

/* A truth value kept in a variable (MISRA C:2012's essentially Boolean type, docs/misra.md): C99's _Bool,
 * C++'s bool.  The headers use it instead of <stdbool.h>, whose bool, true and false macros would reach
 * the firmware's own code. */
#ifdef __cplusplus
typedef bool wl_bool_t;
#else
typedef _Bool wl_bool_t;
#endif

#define WL_BOOL(c) ((c) ? WL_C(1.0) : WL_C(0.0))
#define WL_SIGN(x) ((x) > WL_C(0.0) ? WL_C(1.0) : ((x) < WL_C(0.0) ? WL_C(-1.0) : WL_C(0.0)))
#define WL_PI WL_C(3.14159265358979323846)

/* Marks a function whose wl_status_t result the caller must look at (nanopb's checkreturn): GCC and
 * clang warn where a call ignores it (-Wunused-result, on by default; -Werror makes it an error).  GCC
 * warns even through a (void) cast: use the status. */
#if defined(__GNUC__) || defined(__clang__)
#define WL_CHECK_RESULT __attribute__((warn_unused_result))
#else
#define WL_CHECK_RESULT
#endif

/* Library functions instantiated per vehicle with its constants (the velocity IK and the steer
 * choice): always inlined where the compiler allows it, so the constants fold. */
#if defined(__GNUC__) || defined(__clang__)
#define WL_INLINE static inline __attribute__((always_inline))
#else
#define WL_INLINE static inline
#endif

/* A rarely taken part of a function kept out of line, so that its frame is not on the caller's deepest path
 * (the stack bounds the headers state are those of the common paths). */
#if defined(__GNUC__) || defined(__clang__)
#define WL_NOINLINE __attribute__((noinline))
#else
#define WL_NOINLINE
#endif

/* The per-wheel steer choices, unrolled once per wheel in each vehicle: inlined with the vehicle's
 * constants when optimising for speed; one out-of-line copy per vehicle file at -Os (flash). */
#if defined(__OPTIMIZE_SIZE__)
#define WL_INLINE_WHEEL static inline
#else
#define WL_INLINE_WHEEL WL_INLINE
#endif

/* Time as the runtime takes it: a free-running microsecond counter that wraps at 2^32 (71.6 minutes).
 * Only differences are used, wrap-safe, so any start value and any uptime work; successive calls must
 * be less than 2^31 us (35.8 minutes) apart.  A 1 kHz loop is exact (1000 us a tick); from a
 * millisecond tick, pass HAL_GetTick() * 1000u (the product wraps consistently). */
typedef uint32_t wl_time_t;

/* What the firmware reads back from one wheel's steer and drive motors. */
typedef struct {
    wl_real_t steer; /* rad, measured steer angle */
    wl_real_t position; /* m at the rim, drive position since the last set_home */
    wl_real_t velocity; /* m/s at the rim */
    int fault; /* nonzero while either motor of the wheel reports a fault */
} wl_wheel_state_t;

/*
 * The motor HAL the firmware provides.  Every call must return at once (queue
 * the set-point, do not wait for the motion).  `user` is passed back untouched.
 */
typedef struct {
    void *user;
    /* Steer motor `wheel` to `angle` (rad) at its own rate limit. */
    void (*steer_to)(void *user, int wheel, wl_real_t angle);
    /* Drive motor `wheel` to `position` (m, relative to its home) with a
     * trapezoidal profile limited to `speed` (m/s) and `accel` (m/s^2). */
    void (*drive_to)(void *user, int wheel, wl_real_t position, wl_real_t speed, wl_real_t accel);
    /* Drive motor `wheel` at `velocity` (m/s), ramping at `accel` (m/s^2). */
    void (*drive_at)(void *user, int wheel, wl_real_t velocity, wl_real_t accel);
    /* Read the state of wheel `wheel`. */
    void (*read)(void *user, int wheel, wl_wheel_state_t *state);
    /* Make the current drive position of `wheel` its new home (position 0). */
    void (*set_home)(void *user, int wheel);
    /* Bring every drive motor to rest, decelerating at `accel`; hold the steer motors. */
    void (*stop_all)(void *user, wl_real_t accel);
} wl_hal_t;

#endif /* WL_COMMON_H */
