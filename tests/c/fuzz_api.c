/*
 * libFuzzer target over the public kinematics and planner of one generated
 * vehicle: the input bytes become a command selector, arguments (any bit
 * pattern: NaN, inf, subnormals, huge values) and previous steer angles.
 * Every call must return a status, never crash, and never hand back a
 * non-finite number with WL_OK.  Build (see tests/test_fuzz.py):
 *     clang -fsanitize=fuzzer,address,undefined -DVEH=rocky8 -DVEH_U=ROCKY8 (targets/wl_veh.h) ...
 */
#include "wl_veh.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>


static wl_real_t take(const uint8_t **d, size_t *n)
{
    wl_real_t x = WL_C(0.0);
    if (*n >= sizeof x) {
        memcpy(&x, *d, sizeof x);
        *d += sizeof x;
        *n -= sizeof x;
    }
    return x;
}

static void must_be_finite(const wl_real_t *x, int n)
{
    int i;
    for (i = 0; i < n; i++) {
        if (!isfinite(x[i])) {
            abort();
        }
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    F(sequence_t) seq;
    F(wheel_cmd_t) cmd;
    wl_real_t prev[VEH_N], a, b, c;
    wl_status_t st;
    unsigned sel, k;
    int i, use_prev;
    if (size < 1) {
        return 0;
    }
    sel = data[0] % 8u;
    use_prev = data[0] & 8;
    data++;
    size--;
    a = take(&data, &size);
    b = take(&data, &size);
    c = take(&data, &size);
    for (i = 0; i < VEH_N; i++) {
        prev[i] = take(&data, &size);
    }
    switch (sel) {
    case 0: st = F(arc)(a, b, use_prev ? prev : NULL, &seq); break;
    case 1: st = F(turn)(a, use_prev ? prev : NULL, &seq); break;
    case 2: st = F(crab)(a, b, use_prev ? prev : NULL, &seq); break;
    case 3: st = F(move)(a, b, use_prev ? prev : NULL, &seq); break;
    case 4: st = F(move_pose)(a, b, c, use_prev ? prev : NULL, &seq); break;
    case 5: st = F(two_arc)(a, b, c, use_prev ? prev : NULL, &seq); break;
    default:
        st = F(velocity)(a, b, c, use_prev ? prev : NULL, &cmd);
        must_be_finite(cmd.steer, VEH_N);
        must_be_finite(cmd.speed, VEH_N);
        if (!isfinite(cmd.scale)) {
            abort();
        }
        return 0;
    }
    if (seq.count > 4u || (st != WL_OK && seq.count != 0u)) {
        abort();
    }
    must_be_finite(seq.pose, 3);
    for (k = 0; k < seq.count; k++) {
        must_be_finite(seq.segment[k].steer, VEH_N);
        must_be_finite(seq.segment[k].drive, VEH_N);
        must_be_finite(seq.segment[k].twist, 3);
    }
    return 0;
}
