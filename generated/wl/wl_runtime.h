/* SPDX-License-Identifier: MIT */
/*
 * Part of wlgen's C library, which `wlgen generate` copies into its output's wl/ folder.
 * Firmware may ship this file, changed or not, in source or object form, under terms of
 * its choice and without this notice or any other attribution: the additional permission
 * for generated files in wlgen's LICENSE (wlgen itself is MIT licensed).
 */
/*
 * wl_runtime.h: the motion-sequence state machine of the wheel-locomotor
 * design, as a non-blocking C99 state machine shared by every vehicle.
 *
 * A generated vehicle's <name>_runtime_t begins with a wl_rt_t (the fixed
 * part) followed by its exactly sized arrays; <name>_runtime.c describes
 * where they lie (wl_rt_vehicle_t) and wraps the functions below under the
 * vehicle's prefix.  Firmware calls the wrappers: <name>_runtime.h documents
 * the contracts (states, events, time-outs, work per call).
 */
#ifndef WL_RUNTIME_H
#define WL_RUNTIME_H

#include "wl_kinematics.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The fixed part of every vehicle's runtime state.  Treat as opaque. */
typedef struct {
    wl_hal_t hal;
    wl_state_t state;
    wl_status_t error; /* why the last motion failed or was refused */
    unsigned segment; /* index of the current segment of the sequence */
    int partial_active; /* a drive segment cut short waits to be booked into the crude pose */
    int pending; /* the sequence waits for the wheels to come to rest before it starts */
    wl_time_t now; /* the clock at the latest call (us, wrapping) */
    uint32_t carry_us; /* microseconds not yet counted into clock_ms */
    uint32_t clock_ms; /* milliseconds since rt_init (wrapping; only differences are used) */
    uint32_t phase_start_ms; /* clock_ms when the current steer or drive phase began ... */
    uint32_t phase_limit_ms; /* ... and its time-out */
    uint32_t command_start_ms; /* clock_ms of the last velocity command ... */
    uint32_t command_limit_ms; /* ... and the watchdog's time-out (control.command_timeout) */
    wl_real_t crude[3]; /* the design's crude pose estimate */
    wl_real_t odom[3]; /* least-squares wheel odometry */
    wl_real_t slip; /* accumulated RMS residual of the odometry fit (m) */
    int fault_wheel; /* first wheel that reported a fault, -1 if none */
    wl_real_t crude_base[3]; /* the crude pose when the current velocity drive began ... */
    uint32_t vel_us; /* ... and the time since (us): crude = base * exp(twist * time), no per-tick sum */
    int converging; /* velocity driving while the wheels still steer onto their angles */
    unsigned pending_ev; /* events of commands (rt_position, ...), reported by the next rt_step */
    int gyro_on; /* a gyro heading was given (wl_rt_gyro): the odometry takes its yaw from it ... */
    wl_real_t gyro; /* ... the latest heading given ... */
    wl_real_t gyro_last; /* ... and the one at the last odometry step */
} wl_rt_t;

/* The odometry covariance of a vehicle whose file has an odometry: section: the last member (odo) of its
 * <name>_runtime_t.  Treat as opaque. */
typedef struct {
    wl_real_t cov[9]; /* the odometry pose's covariance, row-major 3 x 3 (x, y, heading) */
    wl_real_t pose[3]; /* the odometry pose it is the covariance of (the last step's) */
} wl_rt_odo_t;

/* Such a vehicle's covariance: where its <name>_runtime_t keeps the wl_rt_odo_t, and the file's noise model. */
typedef struct {
    unsigned short odo; /* offsetof(<name>_runtime_t, odo) */
    wl_real_t noise[2]; /* wheel_noise (m per m rolled), steer_noise (rad) */
} wl_rt_odo_vehicle_t;

/* Where a vehicle's <name>_runtime_t keeps its sized members (offsetof from the start). */
typedef struct {
    const wl_vehicle_t *veh;
    unsigned short seq; /* <name>_sequence_t being driven */
    unsigned short partial; /* <name>_segment_t cut short */
    unsigned short vel; /* <name>_wheel_cmd_t of the current velocity command ... */
    unsigned short vel_size; /* ... its size, and where its steer[], speed[] and twist[] are */
    unsigned short vel_steer;
    unsigned short vel_speed;
    unsigned short vel_twist;
    unsigned short last_pos; /* wl_real_t[n]: drive positions at the last step */
    unsigned short odo_u; /* wl_real_t[2 n]: scratch of the odometry fit (the wheels' rolling vectors) */
    unsigned short meas; /* wl_wheel_state_t[n]: the last readings */
    unsigned short steer; /* wl_real_t[n]: measured steer angles, contiguous */
    unsigned short odo_cs; /* wl_real_t[2 n]: cos and sin of steer[i] (odometry: no sin/cos per tick while they hold) */
} wl_rt_vehicle_t;

/* The continuous velocity transition (control.velocity_transition: continuous) of a vehicle that has it: the
 * member blend of its <name>_runtime_t.  Treat as opaque. */
typedef struct {
    wl_real_t budget; /* s: the time bound of the transition, from its start */
    uint32_t start_ms; /* clock_ms when the transition began */
    wl_time_t last; /* the clock at the transition's last tick */
    int phase; /* 0: none, 1: moving the driven twist to the goal, 2: slowing to rest to steer in place */
    int pair[2]; /* the way's two wheels steering linearly (pair[1] < 0: the straight way in twist space) */
} wl_rt_blend_t;

/* Where a vehicle with the continuous transition keeps its members: the runtime's layout, then (offsetof)
 * its wl_rt_blend_t, the <name>_wheel_cmd_t of the command approached and two of scratch (one after the other). */
typedef struct {
    const wl_rt_vehicle_t *rt;
    unsigned short blend;
    unsigned short goal;
    unsigned short trial;
} wl_rt_blend_vehicle_t;

/* rt: a <name>_runtime_t (its first member a wl_rt_t).  Contracts: <name>_runtime.h. */
WL_CHECK_RESULT wl_status_t wl_rt_init(const wl_rt_vehicle_t *d, void *rt, const wl_hal_t *hal, wl_time_t now);
#ifndef WL_NO_POSITION
WL_CHECK_RESULT wl_status_t wl_rt_position(const wl_rt_vehicle_t *d, void *rt, const void *seq, wl_time_t now);
#endif
/* cmd: the <name>_wheel_cmd_t the vehicle's velocity IK computed, with its status ik. */
WL_CHECK_RESULT wl_status_t wl_rt_velocity(const wl_rt_vehicle_t *d, void *rt, wl_status_t ik, const void *cmd,
    wl_time_t now);
/* wl_rt_velocity with the continuous transition (control.velocity_transition: continuous). */
WL_CHECK_RESULT wl_status_t wl_rt_velocity_blend(const wl_rt_blend_vehicle_t *bd, void *rt, wl_status_t ik,
    const void *cmd, wl_time_t now);
WL_CHECK_RESULT wl_status_t wl_rt_stop(const wl_rt_vehicle_t *d, void *rt, wl_time_t now);
WL_CHECK_RESULT wl_status_t wl_rt_clear_fault(const wl_rt_vehicle_t *d, void *rt, wl_time_t now);
unsigned wl_rt_step(const wl_rt_vehicle_t *d, void *rt, wl_time_t now);
/* wl_rt_step, then a tick of the continuous transition while one runs; the blend's state set up. */
unsigned wl_rt_step_blend(const wl_rt_blend_vehicle_t *bd, void *rt, wl_time_t now);
void wl_rt_blend_init(const wl_rt_blend_vehicle_t *bd, void *rt);
wl_state_t wl_rt_state(const void *rt);
WL_CHECK_RESULT wl_status_t wl_rt_error(const void *rt);
const wl_real_t *wl_rt_steer(const wl_rt_vehicle_t *d, const void *rt);
void wl_rt_pose(const wl_rt_vehicle_t *d, const void *rt, wl_real_t crude[3], wl_real_t odom[3], wl_real_t *slip);
void wl_rt_set_pose(void *rt, const wl_real_t pose[3]);
void wl_rt_gyro(void *rt, wl_real_t heading);
/* A vehicle with an odometry covariance (o: its descriptor), as its <name>_runtime.c calls them: wl_rt_odo_reset
 * after wl_rt_init (known: it succeeded) and wl_rt_set_pose (known: a pose was given) sets a zero covariance at the
 * odometry pose; wl_rt_odo_book after each wl_rt_step books the step's covariance (from the rolling vectors the
 * step left in the runtime's odo_u and the pose it reached); wl_rt_pose_cov copies it (row-major 3 x 3).  A NULL
 * rt (or cov) does nothing. */
void wl_rt_odo_reset(const wl_rt_odo_vehicle_t *o, void *rt, int known);
void wl_rt_odo_book(const wl_rt_vehicle_t *d, const wl_rt_odo_vehicle_t *o, void *rt);
void wl_rt_pose_cov(const wl_rt_odo_vehicle_t *o, const void *rt, wl_real_t cov[9]);

#ifdef __cplusplus
}
#endif

#endif /* WL_RUNTIME_H */
