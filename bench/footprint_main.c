/* SPDX-License-Identifier: MIT */
/*
 * The firmware of bench/footprint.py: a main() that calls exactly the functions of one configuration,
 * with volatile inputs and a volatile sink so that nothing folds away; linked for a target at -Os with
 * -ffunction-sections -fdata-sections -Wl,--gc-sections, its size minus the empty image's (FP_CONFIG 0:
 * the same main() returning 0, the same start-up, the same HAL) is what wlgen costs in flash.
 *
 *     -DFP_CONFIG=N -DVEH=rocky8 [-DVEH2=rocky8b]   (with the vehicles' and wl/'s include paths)
 *
 * FP_CONFIG: 0 empty; 5 velocity IK and forward kinematics (velocity, wheels_to_twist); 1 velocity driving
 * (velocity, twist, wheels_to_twist, odometry_step); 2 runtime, velocity commands (rt_init, rt_velocity, rt_step,
 * rt_stop, rt_pose); 3 position without the 2-arc (1 + rt_twist + arc,
 * turn, crab, move + 2 + rt_position; move_pose is the 2-arc on most vehicles); 4 everything (every public function, _two_arc included).
 * VEH2: a second vehicle, called the same way (what a second vehicle adds).
 */
#include <stddef.h>
#include <stdint.h>

#define FP_STR2(x) #x
#define FP_STR(x) FP_STR2(x)
#define FP_CAT2(a, b) a##b
#define FP_CAT(a, b) FP_CAT2(a, b)

#include FP_STR(FP_CAT(VEH, _runtime.h))
#ifdef VEH2
#include FP_STR(FP_CAT(VEH2, _runtime.h))
#endif

#ifndef FP_CONFIG
#define FP_CONFIG 0
#endif

/* Inputs the compiler cannot see through, a sink it must write. */
volatile float fp_in[8];
volatile uint32_t fp_now;
volatile unsigned fp_sink;

/* ---------------------------------------------------------------- the firmware's HAL (in every image) */
static void hal_steer_to(void *u, int i, wl_real_t a) { (void)u, (void)i, fp_in[0] = a; }
static void hal_drive_to(void *u, int i, wl_real_t p, wl_real_t s, wl_real_t a)
{
    (void)u, (void)i, (void)s, (void)a;
    fp_in[1] = p;
}
static void hal_drive_at(void *u, int i, wl_real_t v, wl_real_t a)
{
    (void)u, (void)i, (void)a;
    fp_in[2] = v;
}
static void hal_read(void *u, int i, wl_wheel_state_t *st)
{
    (void)u, (void)i;
    st->steer = fp_in[3];
    st->position = fp_in[4];
    st->velocity = fp_in[5];
    st->fault = 0;
}
static void hal_set_home(void *u, int i) { (void)u, (void)i; }
static void hal_stop_all(void *u, wl_real_t a) { (void)u, fp_in[6] = a; }

static const wl_hal_t fp_hal = { NULL, hal_steer_to, hal_drive_to, hal_drive_at, hal_read, hal_set_home, hal_stop_all };
const wl_hal_t *volatile fp_hal_used = &fp_hal; /* kept in the empty image too: the HAL is the firmware's */

#define IN(k) ((wl_real_t)fp_in[k])
#define SINK(x) (fp_sink += (unsigned)(x))

/* ---------------------------------------------------------------- per vehicle V */
/* velocity driving: IK, twist, forward kinematics, odometry */
#define FP_VELOCITY(V)                                                                                             \
    static void FP_CAT(fp_velocity_, V)(void)                                                                      \
    {                                                                                                              \
        static FP_CAT(V, _wheel_cmd_t) cmd;                                                                        \
        static wl_real_t pose[3], tw[3];                                                                           \
        SINK(FP_CAT(V, _velocity)(IN(0), IN(1), IN(2), NULL, &cmd));                                               \
        SINK(FP_CAT(V, _twist)(IN(0), IN(1), IN(2), cmd.steer, &cmd));                                             \
        SINK(FP_CAT(V, _wheels_to_twist)(cmd.steer, cmd.speed, tw, NULL));                                         \
        SINK(FP_CAT(V, _odometry_step)(pose, cmd.steer, cmd.speed, NULL, NULL, NULL));                             \
        SINK(pose[0] > tw[0]);                                                                                     \
    }

/* the runtime driving velocity commands */
#define FP_RUNTIME(V)                                                                                              \
    static FP_CAT(V, _runtime_t) FP_CAT(fp_rt_, V);                                                                \
    static void FP_CAT(fp_runtime_, V)(void)                                                                       \
    {                                                                                                              \
        static wl_real_t crude[3], odom[3], slip;                                                                  \
        SINK(FP_CAT(V, _rt_init)(&FP_CAT(fp_rt_, V), &fp_hal, fp_now));                                            \
        SINK(FP_CAT(V, _rt_velocity)(&FP_CAT(fp_rt_, V), IN(0), IN(1), IN(2), fp_now));                            \
        SINK(FP_CAT(V, _rt_step)(&FP_CAT(fp_rt_, V), fp_now));                                                     \
        SINK(FP_CAT(V, _rt_stop)(&FP_CAT(fp_rt_, V), fp_now));                                                     \
        FP_CAT(V, _rt_pose)(&FP_CAT(fp_rt_, V), crude, odom, &slip);                                               \
        SINK(crude[0] > odom[0] + slip);                                                                           \
    }

/* velocity IK and forward kinematics only */
#define FP_IKFK(V)                                                                                                 \
    static void FP_CAT(fp_ikfk_, V)(void)                                                                          \
    {                                                                                                              \
        static FP_CAT(V, _wheel_cmd_t) cmd;                                                                        \
        static wl_real_t tw[3];                                                                                    \
        SINK(FP_CAT(V, _velocity)(IN(0), IN(1), IN(2), NULL, &cmd));                                               \
        SINK(FP_CAT(V, _wheels_to_twist)(cmd.steer, cmd.speed, tw, NULL));                                         \
        SINK(tw[0] > tw[1]);                                                                                       \
    }

/* position moves without the 2-arc, driven by the runtime (and twist commands) */
#define FP_POSITION(V)                                                                                             \
    static void FP_CAT(fp_position_, V)(void)                                                                      \
    {                                                                                                              \
        static FP_CAT(V, _sequence_t) seq;                                                                         \
        SINK(FP_CAT(V, _rt_twist)(&FP_CAT(fp_rt_, V), IN(0), IN(1), IN(2), fp_now));                               \
        SINK(FP_CAT(V, _arc)(IN(0), IN(1), NULL, &seq));                                                           \
        SINK(FP_CAT(V, _turn)(IN(0), NULL, &seq));                                                                 \
        SINK(FP_CAT(V, _crab)(IN(0), IN(1), NULL, &seq));                                                          \
        SINK(FP_CAT(V, _move)(IN(0), IN(1), NULL, &seq));                                                          \
        SINK(FP_CAT(V, _rt_position)(&FP_CAT(fp_rt_, V), &seq, fp_now));                                           \
    }

/* the rest of the public API: the 2-arc and the other runtime and kinematics functions */
#define FP_REST(V)                                                                                                 \
    static void FP_CAT(fp_rest_, V)(void)                                                                          \
    {                                                                                                              \
        static FP_CAT(V, _sequence_t) seq;                                                                         \
        static wl_real_t tw[3], pose[3], steer[sizeof seq.segment[0].steer / sizeof seq.segment[0].steer[0]];     \
        static wl_real_t drive[sizeof steer / sizeof steer[0]];                                                    \
        SINK(FP_CAT(V, _two_arc)(IN(0), IN(1), IN(2), NULL, &seq));                                                \
        SINK(FP_CAT(V, _move_pose)(IN(0), IN(1), IN(2), NULL, &seq));                                              \
        SINK(FP_CAT(V, _rt_position)(&FP_CAT(fp_rt_, V), &seq, fp_now));                                           \
        tw[0] = IN(0), tw[1] = IN(1), tw[2] = IN(2);                                                               \
        SINK(FP_CAT(V, _twist_to_wheels)(tw, NULL, steer, drive));                                                 \
        SINK(FP_CAT(V, _twist_pose)(tw, pose));                                                                    \
        SINK(FP_CAT(V, _rt_clear_fault)(&FP_CAT(fp_rt_, V), fp_now));                                              \
        SINK(FP_CAT(V, _rt_state)(&FP_CAT(fp_rt_, V)));                                                            \
        SINK(FP_CAT(V, _rt_error)(&FP_CAT(fp_rt_, V)));                                                            \
        SINK(FP_CAT(V, _rt_steer)(&FP_CAT(fp_rt_, V))[0] > pose[0]);                                               \
        FP_CAT(V, _rt_set_pose)(&FP_CAT(fp_rt_, V), pose);                                                         \
        FP_CAT(V, _rt_gyro)(&FP_CAT(fp_rt_, V), IN(3));                                                            \
    }

#if FP_CONFIG == 1 || FP_CONFIG == 3 || FP_CONFIG == 4
#define FP_HAS_VELOCITY 1
#endif
#if FP_CONFIG >= 2 && FP_CONFIG <= 4
#define FP_HAS_RUNTIME 1
#endif
#if FP_CONFIG == 3 || FP_CONFIG == 4
#define FP_HAS_POSITION 1
#endif
#if FP_CONFIG == 4
#define FP_HAS_REST 1
#endif
#if FP_CONFIG == 5
#define FP_HAS_IKFK 1
#endif

#ifdef FP_HAS_IKFK
FP_IKFK(VEH)
#ifdef VEH2
FP_IKFK(VEH2)
#endif
#endif

#ifdef FP_HAS_VELOCITY
FP_VELOCITY(VEH)
#ifdef VEH2
FP_VELOCITY(VEH2)
#endif
#endif
#ifdef FP_HAS_RUNTIME
FP_RUNTIME(VEH)
#ifdef VEH2
FP_RUNTIME(VEH2)
#endif
#endif
#ifdef FP_HAS_POSITION
FP_POSITION(VEH)
#ifdef VEH2
FP_POSITION(VEH2)
#endif
#endif
#ifdef FP_HAS_REST
FP_REST(VEH)
#ifdef VEH2
FP_REST(VEH2)
#endif
#endif

int main(void)
{
#ifdef FP_HAS_IKFK
    FP_CAT(fp_ikfk_, VEH)();
#ifdef VEH2
    FP_CAT(fp_ikfk_, VEH2)();
#endif
#endif
#ifdef FP_HAS_VELOCITY
    FP_CAT(fp_velocity_, VEH)();
#ifdef VEH2
    FP_CAT(fp_velocity_, VEH2)();
#endif
#endif
#ifdef FP_HAS_RUNTIME
    FP_CAT(fp_runtime_, VEH)();
#ifdef VEH2
    FP_CAT(fp_runtime_, VEH2)();
#endif
#endif
#ifdef FP_HAS_POSITION
    FP_CAT(fp_position_, VEH)();
#ifdef VEH2
    FP_CAT(fp_position_, VEH2)();
#endif
#endif
#ifdef FP_HAS_REST
    FP_CAT(fp_rest_, VEH)();
#ifdef VEH2
    FP_CAT(fp_rest_, VEH2)();
#endif
#endif
    return 0;
}
