/*
 * The steer choice of one generated vehicle's twist_to_wheels against an independent reference, from previous
 * steer angles anywhere in (and just beyond) the limits: for each steered wheel rolling at speed, the wheel's
 * velocity at its contact point (vx - w y, vy + w x) is computed here in double; its line of travel has the
 * representations a + k pi; the reference keeps those inside the limits and takes the one nearest the previous
 * angle, with the drive signed along it.  The C's (steer, drive) must be that choice, and drive * (cos, sin)
 * of steer must be the wheel's velocity.  Cases where two representations are about as near (a tie) or an
 * angle sits on a limit are left out (either answer is right there).  Run on the example vehicles and on
 * tests/coverage/wide.yaml (limits wider than pi, where a line of travel has up to three representations
 * inside them).  Written for issue 22 point 11 (tests/coverage/run.py: the steer choice's slow path).
 *     cc -DVEH=rocky8 -DVEH_U=ROCKY8 -I generated/rocky8 -I generated/wl -I targets ...
 * Prints "ok <checked>" (exit 0), or each disagreement and exits 1.
 */
#include <math.h>
#include <stdio.h>

#include "wl_veh.h"

#define PI_D 3.14159265358979323846

static unsigned long long rng = 88172645463325252ull;

static double uniform(double lo, double hi)
{
    rng = rng * 6364136223846793005ull + 1442695040888963407ull;
    return lo + (hi - lo) * ((double)(rng >> 11) / 9007199254740992.0);
}

int main(void)
{
    const wl_vehicle_t *veh = &F(vehicle);
    const double lo = (double)veh->steer_min, hi = (double)veh->steer_max;
    const double tol = sizeof(wl_real_t) == sizeof(float) ? 2e-4 : 1e-9;
    long checked = 0, bad = 0, trial;
    for (trial = 0; trial < 20000; trial++) {
        wl_real_t tw[3], prev[VEH_N], steer[VEH_N], drive[VEH_N];
        int i;
        tw[0] = (wl_real_t)uniform(-1.0, 1.0);
        tw[1] = (wl_real_t)(veh->kind == WL_FULLY_STEERED ? uniform(-1.0, 1.0) : 0.0);
        tw[2] = (wl_real_t)uniform(-1.5, 1.5);
        for (i = 0; i < VEH_N; i++) {
            prev[i] = (wl_real_t)uniform(lo - 0.5, hi + 0.5);
        }
        if (F(twist_to_wheels)(tw, prev, steer, drive) != WL_OK) {
            continue;
        }
        for (i = 0; i < VEH_N; i++) {
            const double x = (double)veh->wheel_x[i], y = (double)veh->wheel_y[i];
            const double vx = (double)tw[0] - (double)tw[2] * y, vy = (double)tw[1] + (double)tw[2] * x;
            const double mag = sqrt(vx * vx + vy * vy), a = atan2(vy, vx), p = (double)prev[i];
            double best = 0.0, best_d = 1e9, second_d = 1e9, best_sign = 1.0;
            int k, edge = 0;
            if (!veh->steered[i] || mag < 1e-2) {
                continue;
            }
            for (k = -3; k <= 3; k++) {
                const double c = a + k * PI_D;
                double d;
                if (fabs(c - lo) < 1e-3 || fabs(c - hi) < 1e-3) {
                    edge = 1;
                }
                if (c < lo || c > hi) {
                    continue;
                }
                d = fabs(c - p);
                if (d < best_d) {
                    second_d = best_d;
                    best_d = d;
                    best = c;
                    best_sign = (k % 2 == 0) ? 1.0 : -1.0;
                } else if (d < second_d) {
                    second_d = d;
                }
            }
            if (edge || best_d > 1e8 || second_d - best_d < 1e-3) {
                continue; /* on a limit, no representation inside, or a tie */
            }
            checked++;
            if (fabs((double)steer[i] - best) > tol || fabs((double)drive[i] - best_sign * mag) > tol * (1.0 + mag)
                || fabs((double)drive[i] * cos((double)steer[i]) - vx) > tol * (1.0 + mag)
                || fabs((double)drive[i] * sin((double)steer[i]) - vy) > tol * (1.0 + mag)) {
                if (bad < 10) {
                    printf("wheel %d twist (%g, %g, %g) prev %g: C (%g, %g), reference (%g, %g)\n", i, (double)tw[0],
                        (double)tw[1], (double)tw[2], p, (double)steer[i], (double)drive[i], best, best_sign * mag);
                }
                bad++;
            }
        }
    }
    if (bad != 0 || (U(N_WHEELS) > 0 && veh->has_steering && checked == 0)) {
        printf("FAILED %ld of %ld\n", bad, checked);
        return 1;
    }
    printf("ok %ld\n", checked);
    return 0;
}
