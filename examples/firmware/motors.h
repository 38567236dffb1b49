/*
 * motors.h: stand-ins for the motor drivers of a real rover, so the firmware runs on a desk (host) or in
 * an emulator (QEMU) with nothing attached.  Each wheel has a steer motor and a drive motor, both
 * modelled as first-order systems (time constant MOTOR_TAU_S) inside a rate limit: the steer motor
 * turns at most at its rated speed, the drive motor accelerates at most at the commanded acceleration.
 * The drive follows either a position profile (drive_to) or a velocity (drive_at), as a motor
 * controller in position or velocity mode would.
 *
 * On hardware, motors.c is replaced by the code that talks to the motor controllers (CAN, UART, PWM and
 * encoders); the HAL in main.c stays the same.
 */
#ifndef MOTORS_H
#define MOTORS_H

#define MOTORS_MAX_WHEELS 16
#define MOTOR_TAU_S 0.005f /* s: response time of a motor's own control loop */

typedef struct {
    float steer, steer_target, steer_rate;  /* rad, rad, rad/s */
    float position, home, velocity;         /* m at the rim (absolute), m, m/s */
    int position_mode;                      /* 1: drive to target (m from home); 0: drive at target (m/s) */
    float target, speed_limit, accel_limit; /* m or m/s, m/s, m/s^2 */
} motor_wheel_t;

typedef struct {
    int n;
    motor_wheel_t wheel[MOTORS_MAX_WHEELS];
} motors_t;

void motors_init(motors_t *m, int n_wheels, float steer_rate);
/* Advance every motor by dt seconds (the firmware's tick). */
void motors_advance(motors_t *m, float dt);

#endif
