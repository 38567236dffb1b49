/*
 * Kinematics harness, one vehicle: the input is a stream of up to 24 calls of the public kinematics
 * (arc, turn, crab, move, move_pose, two_arc, velocity, twist_to_wheels, twist_pose, wheels_to_twist,
 * odometry_step) with decoded arguments and previous steer angles (none, decoded, or the last
 * sequence's angles as a firmware chains them).  After every call (docs/reliability.md):
 * the status is a wl_status_t the function documents, WL_EINVAL exactly when an argument is bad,
 * never WL_ENUMERIC; on failure the outputs are zeroed; on success every number is finite, every
 * steer set-point inside the limits (fixed wheels 0), every drive within VEH_RT_DRIVE_MAX, wheel
 * speeds within wheel_speed, modes valid, and the sequence is one rt_position accepts.
 */
#include "fuzz.h"

static void check_seq(wl_status_t st, const F(sequence_t) *s, int args_ok)
{
    unsigned k;
    int i;
    FZ_CHECK(fz_valid_status(st), "a sequence function returned a value outside wl_status_t");
    FZ_CHECK(st == WL_OK || st == WL_EINVAL || st == WL_EUNSUPPORTED || st == WL_ESTEER_LIMIT
        || st == WL_ENO_SOLUTION, "a sequence function returned a status it does not document (WL_ENUMERIC: a non-finite result)");
    FZ_CHECK((st == WL_EINVAL) == !args_ok, "WL_EINVAL must mean exactly: a bad argument");
    if (st != WL_OK) {
        FZ_CHECK(s->count == 0u && s->pose[0] == WL_C(0.0) && s->pose[1] == WL_C(0.0) && s->pose[2] == WL_C(0.0)
            && s->cost == WL_C(0.0), "outputs not zeroed on failure");
        return;
    }
    FZ_CHECK(s->count <= (unsigned)WL_MAX_SEGMENTS, "count above WL_MAX_SEGMENTS");
    FZ_CHECK(isfinite(s->pose[0]) && isfinite(s->pose[1]) && isfinite(s->pose[2]) && isfinite(s->cost), "pose or cost not finite");
    FZ_CHECK(s->pose[2] > -WL_PI - WL_C(1e-6) && s->pose[2] <= WL_PI + WL_C(1e-6), "pose heading not wrapped");
    FZ_CHECK(s->cost >= WL_C(0.0), "negative cost");
    for (k = 0; k < s->count; k++) {
        const F(segment_t) *g = &s->segment[k];
        FZ_CHECK((int)g->mode >= (int)WL_STEERING_IN_PLACE && (int)g->mode <= (int)WL_TURNING_IN_PLACE, "mode outside wl_mode_t");
        for (i = 0; i < VEH_N; i++) {
            wl_real_t a = g->steer[i];
#if FUZZ_INJECT == 3
            if (k == s->count - 1u && F(wheel_steered)[i]) {
                a = U(STEER_MAX) + WL_C(0.25); /* planted defect: a steer set-point past the limit */
            }
#endif
            FZ_CHECK(fz_steer_ok(i, a), "steer set-point outside the limits (or a fixed wheel steered)");
            FZ_CHECK(isfinite(g->drive[i]) && WL_FABS(g->drive[i]) <= U(RT_DRIVE_MAX), "drive not finite or beyond RT_DRIVE_MAX");
            FZ_CHECK(g->mode != WL_STEERING_IN_PLACE || g->drive[i] == WL_C(0.0), "a steer segment that drives");
        }
        for (i = 0; i < 3; i++) {
            FZ_CHECK(isfinite(g->twist[i]) && WL_FABS(g->twist[i]) <= U(RT_DRIVE_MAX), "twist not finite or beyond the bound");
        }
        FZ_CHECK(isfinite(g->length) && isfinite(g->heading) && isfinite(g->icr[0]) && isfinite(g->icr[1]), "geometry not finite");
        FZ_CHECK(g->icr_valid == 0 || g->icr_valid == 1, "icr_valid not 0 or 1");
        FZ_CHECK(g->mode != WL_DRIVING_ARC || WL_FABS(g->heading) > WL_STRAIGHT_HEADING, "an arc below the straight threshold");
    }
}

static void check_cmd(wl_status_t st, const F(wheel_cmd_t) *c, int args_ok)
{
    int i;
    FZ_CHECK(fz_valid_status(st), "velocity returned a value outside wl_status_t");
    FZ_CHECK(st == WL_OK || st == WL_EINVAL || st == WL_EUNSUPPORTED || st == WL_ESTEER_LIMIT, "velocity: undocumented status");
    FZ_CHECK((st == WL_EINVAL) == !args_ok, "velocity: WL_EINVAL must mean exactly a bad argument");
    if (st != WL_OK) {
        for (i = 0; i < VEH_N; i++) {
            FZ_CHECK(c->steer[i] == WL_C(0.0) && c->speed[i] == WL_C(0.0), "velocity outputs not zeroed on failure");
        }
        FZ_CHECK(c->scale == WL_C(0.0) && c->twist[0] == WL_C(0.0) && c->twist[1] == WL_C(0.0) && c->twist[2] == WL_C(0.0)
            && c->limited == 0, "velocity outputs not zeroed on failure");
        return;
    }
    for (i = 0; i < VEH_N; i++) {
        FZ_CHECK(fz_steer_ok(i, c->steer[i]), "velocity steer outside the limits");
        FZ_CHECK(isfinite(c->speed[i]) && WL_FABS(c->speed[i]) <= U(RT_WHEEL_SPEED) * (WL_C(1.0) + WL_C(1e-5)),
            "velocity wheel speed not finite or above wheel_speed");
    }
    FZ_CHECK(c->scale >= WL_C(0.0) && c->scale <= WL_C(1.0), "scale outside [0, 1]");
    FZ_CHECK(isfinite(c->twist[0]) && isfinite(c->twist[1]) && isfinite(c->twist[2]), "velocity twist not finite");
    FZ_CHECK(c->limited == 0 || c->limited == 1, "limited not 0 or 1");
}

int F(fuzz_kinematics)(const uint8_t *data, size_t size);
int F(fuzz_kinematics)(const uint8_t *data, size_t size)
{
    fz_in_t in;
    F(sequence_t) seq;
    F(wheel_cmd_t) cmd;
    wl_real_t prev_buf[VEH_N], chain[VEH_N], pose[3] = { WL_C(0.0), WL_C(0.0), WL_C(0.0) };
    int calls, i, have_chain = 0;
    in.d = data;
    in.n = size;
    for (calls = 0; calls < 24 && in.n > 0; calls++) {
        const unsigned op = fz_byte(&in) % 11u, pk = fz_byte(&in) % 4u;
        const wl_real_t a = fz_real(&in), b = fz_real(&in), c = fz_real(&in);
        const wl_real_t *prev = NULL;
        wl_status_t st;
        int ok = fz_arg_ok(a) && fz_arg_ok(b) && fz_arg_ok(c);
        if (pk == 1) {
            for (i = 0; i < VEH_N; i++) {
                prev_buf[i] = fz_real(&in);
            }
            prev = prev_buf;
        } else if (pk == 2 && have_chain) {
            prev = chain;
        }
        fz_stats.calls++;
        memset(&seq, 0x5a, sizeof seq); /* the outputs are written whatever the status: garbage in them is caught */
        memset(&cmd, 0x5a, sizeof cmd);
        switch (op) {
        case 0: st = F(arc)(a, b, prev, &seq); ok = fz_arg_ok(a) && fz_arg_ok(b); break;
        case 1: st = F(turn)(a, prev, &seq); ok = fz_arg_ok(a); break;
        case 2: st = F(crab)(a, b, prev, &seq); ok = fz_arg_ok(a) && fz_arg_ok(b); break;
        case 3: st = F(move)(a, b, prev, &seq); ok = fz_arg_ok(a) && fz_arg_ok(b); break;
        case 4: st = F(move_pose)(a, b, c, prev, &seq); break;
        case 5: st = F(two_arc)(a, b, c, prev, &seq); break;
        case 6:
            st = F(velocity)(a, b, c, prev, &cmd);
            FZ_TRACE("%s velocity prev %u: %.17g %.17g %.17g -> status %d\n", WL_VEH_STR(VEH), pk, (double)a, (double)b,
                (double)c, (int)st);
            check_cmd(st, &cmd, ok && fz_prev_ok(prev));
            continue;
        case 7: {
            const wl_real_t tw[3] = { a, b, c };
            wl_real_t steer[VEH_N], drive[VEH_N];
            st = F(twist_to_wheels)(tw, prev, steer, drive);
            FZ_CHECK(fz_valid_status(st), "twist_to_wheels: status outside wl_status_t");
            FZ_CHECK(st == WL_OK || st == WL_EINVAL || st == WL_ESTEER_LIMIT, "twist_to_wheels: undocumented status");
            for (i = 0; i < VEH_N; i++) {
                if (st == WL_OK) {
                    FZ_CHECK(fz_steer_ok(i, steer[i]) && isfinite(drive[i]), "twist_to_wheels: bad set-point");
                } else {
                    FZ_CHECK(steer[i] == WL_C(0.0) && drive[i] == WL_C(0.0), "twist_to_wheels: outputs not zeroed");
                }
            }
            continue;
        }
        case 8: {
            const wl_real_t tw[3] = { a, b, c };
            wl_real_t p[3];
            st = F(twist_pose)(tw, p);
            FZ_CHECK(fz_valid_status(st) && (st == WL_OK || st == WL_EINVAL), "twist_pose: undocumented status");
            FZ_CHECK(st != WL_OK || (isfinite(p[0]) && isfinite(p[1]) && isfinite(p[2])), "twist_pose: not finite");
            continue;
        }
        default: {
            wl_real_t steer[VEH_N], drive[VEH_N], tw[3], res[VEH_N], before[3];
            for (i = 0; i < VEH_N; i++) {
                steer[i] = i == 0 ? a : (i == 1 ? b : fz_real(&in));
                drive[i] = i == 0 ? c : fz_real(&in);
            }
            if (op == 9) {
                st = F(wheels_to_twist)(steer, drive, tw, res);
            } else {
                const wl_real_t yaw = fz_real(&in);
                memcpy(before, pose, sizeof before);
                st = F(odometry_step)(pose, steer, drive, (fz_byte(&in) & 1u) ? &yaw : NULL, tw, res);
                if (st != WL_OK) {
                    FZ_CHECK(memcmp(before, pose, sizeof pose) == 0, "odometry_step: pose changed on failure");
                    pose[0] = pose[1] = pose[2] = WL_C(0.0); /* past WL_INPUT_MAX (refused): start again */
                } else if (!(isfinite(pose[0]) && isfinite(pose[1]) && isfinite(pose[2]))) {
                    pose[0] = pose[1] = pose[2] = WL_C(0.0); /* a pose summed past the float range: start again */
                }
            }
            FZ_TRACE("%s forward op %u -> status %d\n", WL_VEH_STR(VEH), op, (int)st);
            for (i = 0; i < VEH_N; i++) {
                FZ_TRACE("  wheel %d steer %.9g drive %.9g residual %.9g\n", i, (double)steer[i], (double)drive[i], (double)res[i]);
            }
            FZ_CHECK(fz_valid_status(st) && (st == WL_OK || st == WL_EINVAL), "forward kinematics: undocumented status");
            for (i = 0; i < 3; i++) {
                FZ_CHECK(st == WL_OK ? isfinite(tw[i]) : tw[i] == WL_C(0.0), "forward kinematics: twist not finite / not zeroed");
            }
            for (i = 0; i < VEH_N; i++) {
                FZ_CHECK(st == WL_OK ? isfinite(res[i]) && res[i] >= WL_C(0.0) : res[i] == WL_C(0.0),
                    "forward kinematics: residual not finite / not zeroed");
            }
            continue;
        }
        }
        FZ_TRACE("%s op %u prev %u: %.17g %.17g %.17g -> status %d count %u\n", WL_VEH_STR(VEH), op, pk, (double)a,
            (double)b, (double)c, (int)st, seq.count);
        check_seq(st, &seq, ok && fz_prev_ok(prev));
        if (st == WL_OK && seq.count > 0u) {
            memcpy(chain, seq.segment[seq.count - 1u].steer, sizeof chain);
            have_chain = 1;
        }
    }
    return 0;
}
