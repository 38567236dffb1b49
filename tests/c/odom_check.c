/* The runtime's per-step odometry pose update (wl_odom_advance in wl_runtime.c: Taylor series of
 * sin(w)/w and (1 - cos w)/w, one sincos, the heading wrapped by one 2 pi) against a double
 * reference written from the SE(2) exponential with libm (sin, cos, atan2), densely over the
 * turns of one step (|w| <= 0.5 rad: the series; up to 3 rad: the fallback) and headings in
 * [-pi, pi].  Prints "POS <max position error, m>", "HEAD <max heading error, rad>" and
 * "RANGE <headings outside [-pi, pi]>", and "GENERAL <pos> <head>": the same of wl_advance_pose.  Built by tests/test_odom_step.py, float and WL_DOUBLE. */
#include "wl_runtime.c"

#include <math.h>
#include <stdio.h>

#define PI_D 3.14159265358979323846

static double wrap(double a)
{
    return atan2(sin(a), cos(a));
}

int main(void)
{
    static const double vel[][2] = { { 1.0, 0.0 }, { 0.3, -0.7 }, { -0.8, 0.2 }, { 0.0, 0.0 }, { 1e-3, 1.0 } };
    static const double start[][2] = { { 0.0, 0.0 }, { 0.5, -2.0 }, { -1.5, 1.25 } };
    double pos = 0.0, head = 0.0, pos0 = 0.0, head0 = 0.0;
    long range = 0;
    int iw, ih, iv, ip;
    const int nw = 8000, nh = 61;
    for (iw = -nw; iw <= nw; iw++) {
        const double w = 3.0 * iw / nw; /* |w| <= 3: series below 0.5, fallback above */
        for (ih = 0; ih < nh; ih++) {
            const double h = -PI_D + 2.0 * PI_D * ih / (nh - 1);
            for (iv = 0; iv < 5; iv++) {
                for (ip = 0; ip < 3; ip++) {
                    wl_real_t pose[3], tw[3];
                    double a, b, dx, dy, rx, ry, rh, e;
                    pose[0] = (wl_real_t)start[ip][0];
                    pose[1] = (wl_real_t)start[ip][1];
                    pose[2] = (wl_real_t)h;
                    tw[0] = (wl_real_t)vel[iv][0];
                    tw[1] = (wl_real_t)vel[iv][1];
                    tw[2] = (wl_real_t)w;
                    /* the reference from the rounded inputs, in double */
                    {
                        const double W = (double)tw[2], H = (double)pose[2];
                        a = W == 0.0 ? 1.0 : sin(W) / W;
                        b = W == 0.0 ? 0.0 : 2.0 * sin(0.5 * W) * sin(0.5 * W) / W; /* (1 - cos W) / W without the cancellation */
                        dx = a * (double)tw[0] - b * (double)tw[1];
                        dy = b * (double)tw[0] + a * (double)tw[1];
                        rx = (double)pose[0] + cos(H) * dx - sin(H) * dy;
                        ry = (double)pose[1] + sin(H) * dx + cos(H) * dy;
                        rh = wrap(H + W);
                    }
                    {
                        wl_real_t old[3];
                        old[0] = pose[0];
                        old[1] = pose[1];
                        old[2] = pose[2];
                        wl_advance_pose(old, tw, WL_C(1.0)); /* the general path, for comparison */
                        e = hypot((double)old[0] - rx, (double)old[1] - ry);
                        pos0 = e > pos0 ? e : pos0;
                        e = fabs(wrap((double)old[2] - rh));
                        head0 = e > head0 ? e : head0;
                    }
                    wl_odom_advance(pose, tw);
                    e = hypot((double)pose[0] - rx, (double)pose[1] - ry);
                    pos = e > pos ? e : pos;
                    e = fabs(wrap((double)pose[2] - rh));
                    head = e > head ? e : head;
                    if (!(fabs((double)pose[2]) <= (double)WL_PI)) {
                        range++;
                    }
                }
            }
        }
    }
    printf("POS %.3e\nHEAD %.3e\nRANGE %ld\nGENERAL %.3e %.3e\n", pos, head, range, pos0, head0);
    return 0;
}
