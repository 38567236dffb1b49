/*
 * Runtime harness, one vehicle: the input is a stream of events for one <vehicle>_runtime_t driving
 * simulated motors: ticks at decoded times (on time, late, repeated, backwards, jumps of 2^31 us and
 * more), position commands from the kinematics (decoded arguments, the measured angles as prev_steer),
 * tampered sequences, velocity commands, stop, clear_fault, and motor feedback (noise, NaN readings,
 * angles outside the limits, stuck steer and drive motors, runaway speed readings, faults).
 * After every call (docs/reliability.md): statuses and states are named values; every set-point
 * the runtime sends (steer_to, drive_to, drive_at, stop_all) is finite and inside the limits; a refused
 * sequence sends nothing; no drive is commanded away from rest after a stop until a new motion is
 * accepted, and the stop ends (WL_IDLE or WL_FAULT) within its stated time-out; the watchdog stops
 * velocity driving within control.command_timeout; each call does at most the stated HAL work.
 */
#include "fuzz.h"

typedef struct {
    double steer, pos, vel;  /* the truth */
    double steer_target;
    int pos_mode;            /* 1: driving to pos_target at vmax, 0: to vel_target at amax */
    double pos_target, vmax, vel_target, amax;
    /* feedback abuse */
    double steer_offset, pos_noise;
    int nan_steer, nan_pos, nan_vel, stuck_steer, stuck_drive, fault;
    double vel_reading; /* NAN: the true speed */
} fz_motor_t;

typedef struct {
    fz_motor_t m[VEH_N];
    long reads, motor_calls;
    int stop_hold;   /* a stop was commanded and no motion accepted since: no drive away from rest */
    double moving;   /* the largest |speed| or |distance| commanded during the current call */
} fz_world_t;

#define W ((fz_world_t *)u)

static void fz_steer_to(void *u, int i, wl_real_t a)
{
#if FUZZ_INJECT == 1
    if (W->motor_calls == 7) {
        a = U(STEER_MAX) + WL_C(0.5); /* planted defect: a steer set-point past the limit */
    }
#endif
    W->motor_calls++;
    FZ_TRACE("  steer_to(%d, %.9g)\n", i, (double)a);
    FZ_CHECK(i >= 0 && i < VEH_N, "steer_to: wheel index out of range");
    FZ_CHECK(isfinite(a) && fz_steer_ok(i, a), "steer_to: set-point not finite or outside the limits");
    W->m[i].steer_target = a;
}

static void fz_drive_to(void *u, int i, wl_real_t p, wl_real_t v, wl_real_t a)
{
    W->motor_calls++;
    FZ_TRACE("  drive_to(%d, %.9g, %.9g, %.9g)\n", i, (double)p, (double)v, (double)a);
    FZ_CHECK(i >= 0 && i < VEH_N, "drive_to: wheel index out of range");
    FZ_CHECK(isfinite(p) && WL_FABS(p) <= U(RT_DRIVE_MAX), "drive_to: distance not finite or beyond RT_DRIVE_MAX");
    FZ_CHECK(isfinite(v) && v >= WL_C(0.0) && v <= U(RT_WHEEL_SPEED) * (WL_C(1.0) + WL_C(1e-5)), "drive_to: speed outside [0, wheel_speed]");
    FZ_CHECK(isfinite(a) && a >= WL_C(0.0) && a <= U(RT_WHEEL_ACCEL) * (WL_C(1.0) + WL_C(1e-5)), "drive_to: acceleration outside [0, wheel_accel]");
    FZ_CHECK(!W->stop_hold || p == WL_C(0.0), "drive_to: a drive commanded after a stop");
    W->moving = fabs((double)p) > W->moving ? fabs((double)p) : W->moving;
    W->m[i].pos_mode = 1;
    W->m[i].pos_target = p;
    W->m[i].vmax = v;
}

static void fz_drive_at(void *u, int i, wl_real_t v, wl_real_t a)
{
#if FUZZ_INJECT == 2
    if (W->motor_calls == 9) {
        v = (wl_real_t)NAN; /* planted defect: a NaN speed */
    }
#endif
#if FUZZ_INJECT == 5
    if (W->stop_hold) {
        v = WL_C(0.1) * U(RT_WHEEL_SPEED); /* planted defect: a stop not honoured */
    }
#endif
    W->motor_calls++;
    FZ_TRACE("  drive_at(%d, %.9g, %.9g)\n", i, (double)v, (double)a);
    FZ_CHECK(i >= 0 && i < VEH_N, "drive_at: wheel index out of range");
    FZ_CHECK(isfinite(v) && WL_FABS(v) <= U(RT_WHEEL_SPEED) * (WL_C(1.0) + WL_C(1e-5)), "drive_at: speed not finite or above wheel_speed");
    FZ_CHECK(isfinite(a) && a > WL_C(0.0) && a <= U(RT_WHEEL_ACCEL) * (WL_C(1.0) + WL_C(1e-5)), "drive_at: acceleration outside (0, wheel_accel]");
    FZ_CHECK(!W->stop_hold || v == WL_C(0.0), "drive_at: a wheel driven away from rest after a stop");
    W->moving = fabs((double)v) > W->moving ? fabs((double)v) : W->moving;
    W->m[i].pos_mode = 0;
    W->m[i].vel_target = v;
    W->m[i].amax = a;
}

static void fz_read(void *u, int i, wl_wheel_state_t *s)
{
    const fz_motor_t *m = &W->m[i];
    W->reads++;
    FZ_CHECK(i >= 0 && i < VEH_N && s != NULL, "read: wheel index out of range");
    s->steer = m->nan_steer ? (wl_real_t)NAN : (wl_real_t)(m->steer + m->steer_offset);
    s->position = m->nan_pos ? (wl_real_t)NAN : (wl_real_t)(m->pos + m->pos_noise);
    s->velocity = m->nan_vel ? (wl_real_t)NAN : (wl_real_t)(isnan(m->vel_reading) ? m->vel : m->vel_reading);
    s->fault = m->fault;
}

static void fz_set_home(void *u, int i)
{
    W->motor_calls++;
    FZ_CHECK(i >= 0 && i < VEH_N, "set_home: wheel index out of range");
    W->m[i].pos = 0.0;
}

static void fz_stop_all(void *u, wl_real_t a)
{
    int i;
    W->motor_calls++;
    FZ_CHECK(isfinite(a) && a > WL_C(0.0), "stop_all: acceleration not finite and positive");
    for (i = 0; i < VEH_N; i++) {
        W->m[i].pos_mode = 0;
        W->m[i].vel_target = 0.0;
        W->m[i].amax = a;
    }
}

#undef W

/* The motors over dt seconds: steer at steer_rate, drives to their targets (stuck ones do not move). */
static void fz_physics(fz_world_t *w, double dt)
{
    int i;
    if (dt > 2.0) {
        dt = 2.0;
    }
    for (i = 0; i < VEH_N; i++) {
        fz_motor_t *m = &w->m[i];
        const double ds = m->steer_target - m->steer, smax = U(STEER_RATE) * dt;
        if (!m->stuck_steer) {
            m->steer += ds > smax ? smax : (ds < -smax ? -smax : ds);
        }
        if (m->stuck_drive) {
            m->vel = 0.0;
            continue;
        }
        if (m->pos_mode) {
            const double dp = m->pos_target - m->pos, pmax = m->vmax * dt;
            const double step = dp > pmax ? pmax : (dp < -pmax ? -pmax : dp);
            m->pos += step;
            m->vel = dt > 0.0 && fabs(dp) > 1e-9 ? step / dt : 0.0;
        } else {
            const double dv = m->vel_target - m->vel, vmax = m->amax * dt;
            m->vel += dv > vmax ? vmax : (dv < -vmax ? -vmax : dv);
            m->pos += m->vel * dt;
        }
    }
}

/* The runtime's own rule for time: a step counts only if less than 2^31 us ahead of the latest call. */
static uint32_t fz_counted(uint32_t *last, uint32_t now)
{
    const uint32_t d = now - *last;
    *last = now;
    return d < 0x80000000u ? d : 0u;
}

int F(fuzz_runtime)(const uint8_t *data, size_t size);
int F(fuzz_runtime)(const uint8_t *data, size_t size)
{
    static F(runtime_t) rt; /* large on small stacks; the harness is single-threaded */
    fz_in_t in;
    fz_world_t world;
    wl_hal_t hal = { 0, fz_steer_to, fz_drive_to, fz_drive_at, fz_read, fz_set_home, fz_stop_all };
    F(sequence_t) last_seq;
    uint32_t now, last;
    uint64_t clock_us = 0, stop_at = 0, vel_at = 0; /* counted time, as the runtime counts it */
    int stop_pending = 0, vel_active = 0, have_seq = 0, ops, i;
    const uint64_t stop_limit_us = (uint64_t)(1e6 * (2.0 * U(RT_WHEEL_SPEED) / U(RT_WHEEL_ACCEL) + WL_RT_MARGIN)) + 3000u;
    const uint64_t watchdog_us = (uint64_t)(1e6 * U(COMMAND_TIMEOUT)) + 3000u;
    in.d = data;
    in.n = size;
    memset(&world, 0, sizeof world);
    for (i = 0; i < VEH_N; i++) {
        world.m[i].vel_reading = NAN;
        world.m[i].amax = U(RT_WHEEL_ACCEL);
    }
    hal.user = &world;
    now = last = fz_u32(&in);
    FZ_CHECK(F(rt_init)(&rt, &hal, now) == WL_OK, "rt_init refused a complete HAL");
    for (ops = 0; ops < 400 && in.n > 0; ops++) {
        const unsigned op = fz_byte(&in) % 16u;
        const long calls_before = world.motor_calls, reads_before = world.reads;
        const wl_state_t state_before = F(rt_state)(&rt);
        wl_status_t st = WL_OK;
        uint32_t d = 0;
        int accepted = 0; /* a position or velocity motion was accepted by this call */
        const int hold = world.stop_hold;
        if (op >= 7 && op <= 10) {
            world.stop_hold = 0; /* a motion command may start driving; if refused, checked below */
        }
        world.moving = 0.0;
        fz_stats.calls++;
        FZ_TRACE("op %u state %d now %u clock %llu\n", op, (int)state_before, (unsigned)now, (unsigned long long)clock_us);
        if (op <= 6) { /* a tick */
            static const uint32_t dts[] = { 10000u, 10000u, 10000u, 1000u, 0u, 20000u, 100000u, 1500000u, 30000000u,
                (uint32_t)-5000, (uint32_t)-10000000, 0x80000000u, 0xffffffffu, 0x7fffffffu };
            const unsigned k = fz_byte(&in) % 15u;
            unsigned ev;
            now += k < 14u ? dts[k] : fz_u32(&in);
            fz_stats.time_abuse += k >= 6u;
            d = fz_counted(&last, now);
            fz_physics(&world, (double)d * 1e-6);
            ev = F(rt_step)(&rt, now);
            FZ_TRACE("  step d=%u us -> events %u state %d (clock %u ms, phase %u + %u ms)\n", (unsigned)d, ev, (int)F(rt_state)(&rt), (unsigned)rt.core.clock_ms, (unsigned)rt.core.phase_start_ms, (unsigned)rt.core.phase_limit_ms);
            FZ_CHECK(ev <= (unsigned)(WL_EV_STATE | WL_EV_DONE | WL_EV_TIMEOUT | WL_EV_FAILED | WL_EV_FAULT), "rt_step: unknown event bits");
            FZ_CHECK(world.reads - reads_before <= VEH_N, "rt_step: more than N_WHEELS reads");
        } else if (op == 7 || op == 8) { /* a position command from the kinematics, as firmware makes one */
            F(sequence_t) seq;
            const unsigned k = fz_byte(&in) % 6u;
            const wl_real_t a = fz_real(&in), b = fz_real(&in), c = fz_real(&in);
            const wl_real_t *prev = F(rt_steer)(&rt);
            wl_status_t ks;
            switch (k) {
            case 0: ks = F(arc)(a, b, prev, &seq); break;
            case 1: ks = F(turn)(a, prev, &seq); break;
            case 2: ks = F(crab)(a, b, prev, &seq); break;
            case 3: ks = F(move)(a, b, prev, &seq); break;
            case 4: ks = F(move_pose)(a, b, c, prev, &seq); break;
            default: ks = F(two_arc)(a, b, c, prev, &seq); break;
            }
            now += fz_byte(&in) & 1u ? 0u : 1000u;
            if (ks == WL_OK) {
                d = fz_counted(&last, now); /* the runtime sees this time only if it is called */
                st = F(rt_position)(&rt, &seq, now);
                FZ_CHECK(st == WL_OK || (st == WL_EFAULT && state_before == WL_FAULT),
                    "rt_position refused a sequence the kinematics made");
                accepted = st == WL_OK;
                memcpy(&last_seq, &seq, sizeof seq);
                have_seq = 1;
            } else {
                st = WL_OK;
            }
        } else if (op == 9 && have_seq) { /* a tampered sequence: some bytes overwritten */
            F(sequence_t) seq;
            unsigned char *p = (unsigned char *)&seq;
            const unsigned at = fz_u32(&in) % (unsigned)sizeof seq, len = 1u + fz_byte(&in) % 8u;
            unsigned j;
            memcpy(&seq, &last_seq, sizeof seq);
            for (j = 0; j < len && at + j < sizeof seq; j++) {
                p[at + j] = (unsigned char)fz_byte(&in);
            }
            fz_stats.tampered++;
            d = fz_counted(&last, now);
            st = F(rt_position)(&rt, &seq, now);
            FZ_CHECK(st == WL_OK || st == WL_EINVAL || st == WL_EFAULT, "rt_position: undocumented status");
            accepted = st == WL_OK;
            if (st != WL_OK) {
                FZ_CHECK(world.motor_calls == calls_before && F(rt_state)(&rt) == state_before,
                    "rt_position: a refused sequence reached a motor or changed the state");
                fz_stats.refused++;
            }
        } else if (op == 10) { /* velocity */
            const wl_real_t v = fz_real(&in), w = fz_real(&in), c = fz_real(&in);
            d = fz_counted(&last, now);
            st = F(rt_velocity)(&rt, v, w, c, now);
            FZ_CHECK(st == WL_OK || st == WL_EINVAL || st == WL_EUNSUPPORTED || st == WL_ESTEER_LIMIT || st == WL_EFAULT,
                "rt_velocity: undocumented status");
            accepted = st == WL_OK;
            if (st == WL_OK) {
                const wl_state_t s = F(rt_state)(&rt);
                FZ_CHECK(s == WL_VELOCITY_STEERING || s == WL_VELOCITY_DRIVING, "rt_velocity: accepted but not driving");
            }
        } else if (op == 11) { /* stop */
            d = fz_counted(&last, now);
            world.stop_hold = 1; /* the stop itself commands only zero speeds */
            st = F(rt_stop)(&rt, now);
            FZ_CHECK(st == WL_OK, "rt_stop refused");
            fz_stats.stops++;
        } else if (op == 12) { /* clear a fault (the HAL's flags first, sometimes) */
            if (fz_byte(&in) & 1u) {
                for (i = 0; i < VEH_N; i++) {
                    world.m[i].fault = 0;
                }
            }
            d = fz_counted(&last, now);
            st = F(rt_clear_fault)(&rt, now);
            FZ_CHECK(st == WL_OK || st == WL_EFAULT, "rt_clear_fault: undocumented status");
        } else { /* feedback abuse on one wheel */
            fz_motor_t *m = &world.m[fz_byte(&in) % (unsigned)VEH_N];
            const unsigned k = fz_byte(&in) % 12u;
            fz_stats.faults_injected++;
            switch (k) {
            case 0: m->steer_offset = (double)fz_real(&in); if (!isfinite(m->steer_offset)) m->steer_offset = 0.0; break;
            case 1: m->steer_offset = (fz_byte(&in) & 1u ? 1.0 : -1.0) * (fabs((double)U(STEER_MAX)) + 1.0); fz_stats.out_of_limit++; break;
            case 2: m->nan_steer = !m->nan_steer; fz_stats.nan_readings++; break;
            case 3: m->nan_pos = !m->nan_pos; fz_stats.nan_readings++; break;
            case 4: m->nan_vel = !m->nan_vel; fz_stats.nan_readings++; break;
            case 5: m->stuck_steer = !m->stuck_steer; fz_stats.stuck++; break;
            case 6: m->stuck_drive = !m->stuck_drive; fz_stats.stuck++; break;
            case 7: m->vel_reading = isnan(m->vel_reading) ? (double)fz_real(&in) : NAN; break; /* runaway, noise */
            case 8: m->fault = !m->fault; break;
            case 9: m->pos_noise = ((double)(fz_byte(&in)) - 128.0) * 1e-4; break;
            case 10: m->steer_offset = (double)((int)fz_byte(&in) - 128) * 1e-3; break;
            default: /* everything back to normal */
                m->steer_offset = m->pos_noise = 0.0;
                m->nan_steer = m->nan_pos = m->nan_vel = m->stuck_steer = m->stuck_drive = m->fault = 0;
                m->vel_reading = NAN;
                break;
            }
            continue;
        }
        clock_us += d;
        if (op >= 7 && op <= 10 && !accepted) {
            FZ_CHECK(!hold || world.moving == 0.0, "a refused command drove a wheel after a stop");
            world.stop_hold = hold;
        }
        /* invariants after every call */
        {
            const wl_state_t s = F(rt_state)(&rt);
            FZ_CHECK((int)s >= (int)WL_IDLE && (int)s <= (int)WL_FAULT, "the runtime is not in a named state");
            FZ_CHECK(fz_valid_status(F(rt_error)(&rt)), "rt_error: not a wl_status_t");
            /* the header's work bounds: a step or rt_position at most 3 N motor calls, the others 2 N */
            FZ_CHECK(world.motor_calls - calls_before <= (op <= 9 ? 3 : 2) * VEH_N, "a call sent more motor commands than the header states");
            FZ_CHECK(world.reads - reads_before <= VEH_N, "a call read the wheels more than once");
            if (op == 11 || (op == 10 && st != WL_OK && st != WL_EFAULT)) { /* a stop, or a refused velocity command */
                stop_pending = 1;
                stop_at = clock_us;
                world.stop_hold = 1;
                vel_active = 0;
            }
            if (accepted) {
                stop_pending = 0;
                world.stop_hold = 0;
                vel_active = op == 10;
                vel_at = clock_us;
            }
            if (s == WL_IDLE || s == WL_FAULT) {
                stop_pending = 0;
            }
            if (s != WL_VELOCITY_STEERING && s != WL_VELOCITY_DRIVING) {
                vel_active = 0;
            }
            if (op <= 6) { /* the time-outs act in rt_step */
                FZ_CHECK(!stop_pending || clock_us - stop_at <= stop_limit_us, "a stop did not end within its time-out");
                FZ_CHECK(!vel_active || clock_us - vel_at <= watchdog_us, "the watchdog did not stop velocity driving");
            }
        }
    }
    return 0;
}
