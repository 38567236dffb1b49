/*
 * The kinematics of one generated vehicle at their edges (csrc/wl_kinematics.h, .c):
 *   - <name>_twist: a NaN vx, vy or wz, or a NaN previous steer angle, gives WL_EINVAL with every output zeroed
 *     (limited 0, scale 0) on a vehicle with steering (prev_steer is not read by one without);
 *   - <name>_twist on a vehicle that is not fully steered, with a vy off its reference line: saturated (its
 *     sideways part at R dropped: the same set-points as <name>_velocity(vx, wz), limited 1), or, on a vehicle
 *     with control.velocity_limit: refuse (CASE_REFUSE), WL_ESTEER_LIMIT with every output zeroed; a velocity
 *     command whose curvature the limits do not admit refused the same way;
 *   - the steer choice from prev_steer NULL with limits beyond (-pi, pi) (CASE_WIDE): a line of travel in the
 *     thin band between the first test's range and the fast range is taken as it is (no clamp), and so is its
 *     flip (drive negated);
 *   - the steer choice from a previous angle with limits beyond -pi but inside pi (CASE_WIDE_HI), or the mirror
 *     (CASE_WIDE_LO): a flip within WL_LIMIT_EPS past the limit inside (-pi, pi) and near the previous angle is
 *     clamped onto the limit, drive negated, every wheel alike; a flip just inside that limit (beyond the first
 *     test's range) is taken as it is; a flip well past it leaves the angle itself, driven forward;
 *   - a fully steered move_pose whose twist has vx exactly 0 with a turn and R moving sideways: one segment,
 *     an arc (WL_DRIVING_ARC), not a turn in place;
 *   - a turn of 3 pi: the final heading is pi, in (-pi, pi] (in float the pose map gives -WL_PI, turned to pi).
 * Written for issue 22 point 11 (tests/coverage/run.py: branches no other test took; CASE_*: the vehicles of
 * tests/coverage/ it is built for).  Compiled once per vehicle:
 *     cc -DVEH=rocky8 -DVEH_U=ROCKY8 -I generated/rocky8 -I generated/wl -I targets ...
 * Prints "ok" (exit 0), or each failed check and exits 1.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "wl_veh.h"

static int failures;

#define CHECK(cond)                                                         \
    do {                                                                    \
        if (!(cond)) {                                                      \
            printf("%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond); \
            failures++;                                                     \
        }                                                                   \
    } while (0)

/* Every output of a wheel command zero (the refusal's contract). */
static int cmd_zeroed(const F(wheel_cmd_t) * c)
{
    int i;
    for (i = 0; i < VEH_N; i++) {
        if (c->steer[i] != WL_C(0.0) || c->speed[i] != WL_C(0.0)) {
            return 0;
        }
    }
    return c->scale == WL_C(0.0) && c->limited == 0 && c->twist[0] == WL_C(0.0) && c->twist[1] == WL_C(0.0)
        && c->twist[2] == WL_C(0.0);
}

static void fill(F(wheel_cmd_t) * c)
{
    memset(c, 0x5a, sizeof *c); /* not zero: a refusal must zero it */
}

static void twist_arguments(void)
{
    const wl_real_t nan = (wl_real_t)NAN;
    wl_real_t prev_bad[VEH_N];
    F(wheel_cmd_t) c;
    int i;
    for (i = 0; i < VEH_N; i++) {
        prev_bad[i] = i == VEH_N - 1 ? nan : WL_C(0.0);
    }
    fill(&c);
    CHECK(F(twist)(nan, WL_C(0.0), WL_C(0.1), NULL, &c) == WL_EINVAL && cmd_zeroed(&c));
    fill(&c);
    CHECK(F(twist)(WL_C(0.3), nan, WL_C(0.1), NULL, &c) == WL_EINVAL && cmd_zeroed(&c));
    fill(&c);
    CHECK(F(twist)(WL_C(0.3), WL_C(0.0), nan, NULL, &c) == WL_EINVAL && cmd_zeroed(&c));
    fill(&c);
    CHECK(F(twist)(WL_C(0.3), WL_C(0.0), WL_C(2.0) * WL_INPUT_MAX, NULL, &c) == WL_EINVAL && cmd_zeroed(&c));
    fill(&c); /* read only by a vehicle with steering */
    if (U(HAS_STEERING)) {
        CHECK(F(twist)(WL_C(0.3), WL_C(0.0), WL_C(0.1), prev_bad, &c) == WL_EINVAL && cmd_zeroed(&c));
    } else {
        CHECK(F(twist)(WL_C(0.3), WL_C(0.0), WL_C(0.1), prev_bad, &c) == WL_OK && c.limited == 0);
    }
}

static void twist_off_the_line(void)
{
    const wl_real_t vx = WL_C(0.3), vy = WL_C(0.2), wz = WL_C(0.05);
    F(wheel_cmd_t) c, v;
    if (U(KIND) == WL_FULLY_STEERED) {
        return; /* any vy is on its own ICR */
    }
    fill(&c);
#ifdef CASE_REFUSE
    CHECK(F(twist)(vx, vy, wz, NULL, &c) == WL_ESTEER_LIMIT && cmd_zeroed(&c));
    /* a curvature beyond the tightest turn the limits admit: refused, not saturated */
    fill(&v);
    CHECK(F(velocity)(WL_C(0.3), WL_C(3.0), WL_C(0.0), NULL, &v) == WL_ESTEER_LIMIT && cmd_zeroed(&v));
    /* on the line: driven as the velocity command */
    CHECK(F(twist)(vx, -wz * U(X_REF), wz, NULL, &c) == WL_OK && c.limited == 0);
#else
    int i;
    CHECK(F(twist)(vx, vy, wz, NULL, &c) == WL_OK);
    CHECK(F(velocity)(vx, wz, WL_C(0.0), NULL, &v) == WL_OK);
    CHECK(c.limited == 1 && c.scale == v.scale);
    for (i = 0; i < VEH_N; i++) {
        CHECK(c.steer[i] == v.steer[i] && c.speed[i] == v.speed[i]);
    }
    CHECK(c.twist[0] == v.twist[0] && c.twist[2] == v.twist[2] && c.twist[1] == v.twist[1]);
#endif
}

#if defined(CASE_WIDE) || defined(CASE_WIDE_HI) || defined(CASE_WIDE_LO)
/* A crab at angle a, speed 1: every wheel's line of travel is a (within atan2's rounding). */
static wl_status_t crab_at(wl_real_t a, const wl_real_t *prev, wl_real_t *steer, wl_real_t *drive)
{
    const wl_real_t tw[3] = { WL_COS(a), WL_SIN(a), WL_C(0.0) };
    return F(twist_to_wheels)(tw, prev, steer, drive);
}
#endif

static void steer_choice(void)
{
#if defined(CASE_WIDE)
    /* limits [-3.5, 3.5]: the first test takes |a| <= 1.570699, the fast range |a| <= 1.5707 (no clamp) */
    const wl_real_t band = WL_C(1.5706995);
    wl_real_t steer[VEH_N], drive[VEH_N];
    int i;
    CHECK(crab_at(band, NULL, steer, drive) == WL_OK);
    for (i = 0; i < VEH_N; i++) {
        CHECK(WL_FABS(steer[i] - band) <= WL_C(2e-7) && steer[i] > WL_C(1.570699) && steer[i] <= WL_C(1.5707));
        CHECK(WL_FABS(drive[i] - WL_C(1.0)) <= WL_C(1e-5));
    }
    /* the line of travel band - pi: its flip is in the band, driven backwards */
    CHECK(crab_at(band - WL_PI, NULL, steer, drive) == WL_OK);
    for (i = 0; i < VEH_N; i++) {
        CHECK(steer[i] > WL_C(1.570699) && steer[i] <= WL_C(1.5707));
        CHECK(WL_FABS(drive[i] + WL_C(1.0)) <= WL_C(1e-5));
    }
#elif defined(CASE_WIDE_HI) || defined(CASE_WIDE_LO)
#if defined(CASE_WIDE_HI)
    const wl_real_t lim = U(STEER_MAX), s = WL_C(1.0); /* the limit inside (-pi, pi), and outwards from it */
#else
    const wl_real_t lim = U(STEER_MIN), s = WL_C(-1.0);
#endif
    /* the line of travel whose flip (a -/+ pi) is lim + s d */
    const wl_real_t past = lim + s * WL_C(5e-7) - s * WL_PI, inside = lim - s * WL_C(5e-7) - s * WL_PI;
    const wl_real_t far = lim + s * WL_C(0.5) - s * WL_PI;
    wl_real_t prev[VEH_N], steer[VEH_N], drive[VEH_N];
    int i;
    for (i = 0; i < VEH_N; i++) {
        prev[i] = lim;
    }
    /* within WL_LIMIT_EPS past the limit: clamped onto it, every wheel alike */
    CHECK(crab_at(past, prev, steer, drive) == WL_OK);
    for (i = 0; i < VEH_N; i++) {
        CHECK(steer[i] == lim && WL_FABS(drive[i] + WL_C(1.0)) <= WL_C(1e-5) && drive[i] == drive[0]);
    }
    /* just inside the limit, beyond the first test's range: the flip as it is */
    CHECK(crab_at(inside, prev, steer, drive) == WL_OK);
    for (i = 0; i < VEH_N; i++) {
        CHECK(s * (lim - steer[i]) > WL_C(0.0) && s * (lim - steer[i]) <= WL_C(1e-6));
        CHECK(WL_FABS(drive[i] + WL_C(1.0)) <= WL_C(1e-5));
    }
    /* the flip well past the limit: the angle itself (pi from prev, the only candidate), forward */
    CHECK(crab_at(far, prev, steer, drive) == WL_OK);
    for (i = 0; i < VEH_N; i++) {
        CHECK(WL_FABS(steer[i] - far) <= WL_C(1e-5) && WL_FABS(drive[i] - WL_C(1.0)) <= WL_C(1e-5));
    }
#endif
}

/* A fully steered move_pose whose twist has vx exactly 0 while turning, R moving sideways: an arc, not a turn in
 * place (goal (1, y, 2), y found by a search of the values next to -cot(1)). */
static void turning_with_no_forward_motion(void)
{
#ifdef WL_DOUBLE
    const wl_real_t y = -0.64209261593433076;
#else
    const wl_real_t y = -0.642092586f;
#endif
    F(sequence_t) seq;
    unsigned s, hits = 0u;
    if (U(KIND) != WL_FULLY_STEERED) {
        return;
    }
    CHECK(F(move_pose)(WL_C(1.0), y, WL_C(2.0), NULL, &seq) == WL_OK);
    for (s = 0u; s < seq.count; s++) {
        if (seq.segment[s].mode != WL_STEERING_IN_PLACE) {
            CHECK(seq.segment[s].twist[0] == WL_C(0.0) && seq.segment[s].twist[1] != WL_C(0.0));
            CHECK(seq.segment[s].twist[2] == WL_C(2.0) && seq.segment[s].mode == WL_DRIVING_ARC);
            hits++;
        }
    }
    CHECK(hits == 1u);
}

/* A turn of 3 pi: the final heading is pi, given in (-pi, pi] (float: the pose map gives -WL_PI, turned to +WL_PI). */
static void heading_after_three_half_turns(void)
{
    F(sequence_t) seq;
    const wl_status_t st = F(turn)(WL_C(3.0) * WL_PI, NULL, &seq);
    CHECK(st == WL_OK || (st == WL_ESTEER_LIMIT && U(KIND) == WL_PARTIALLY_STEERED));
    if (st == WL_OK) {
        CHECK(seq.pose[2] > -WL_PI && seq.pose[2] <= WL_PI && WL_FABS(seq.pose[2]) >= WL_PI - WL_C(1e-5));
        CHECK(seq.pose[0] == WL_C(0.0) || WL_FABS(seq.pose[0]) <= WL_C(1e-5));
    }
}

int main(void)
{
    heading_after_three_half_turns();
    turning_with_no_forward_motion();
    twist_arguments();
    twist_off_the_line();
    steer_choice();
    if (failures != 0) {
        printf("%d failed\n", failures);
        return 1;
    }
    printf("ok\n");
    return 0;
}
