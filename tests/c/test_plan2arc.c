/*
 * The library's 2-arc planner (csrc/wl_plan2arc.c) on one admissible set, for a run under
 * AddressSanitizer + UndefinedBehaviorSanitizer.  Built by tests/test_plan2arc.py with the
 * whole library:
 *     cc -std=c99 ... -fsanitize=address,undefined -fno-sanitize-recover=all -I csrc \
 *         tests/c/test_plan2arc.c csrc/(all .c files) -lm      (-DWL_DOUBLE for double)
 * Usage: test_plan2arc X_REF N_GOALS LO_1 HI_1 [LO_2 HI_2 ...]   (ends may be -inf / inf)
 * Plans N_GOALS pseudo-random goals, |x|, |y|, |heading| < 10 (zero headings, goals at the
 * start, goals on the x-axis and 1 km goals included), every other call with a stats
 * pointer.  Each status must be WL_OK or WL_ENO_SOLUTION, every output finite, the cost
 * non-negative, no arc longer than WL_P2A_LENGTH_MAX and the outputs zero unless WL_OK; in a -DWL_P2A_STATS build the work must
 * be within WL_P2A_MAX_EVAL(n_end) and WL_P2A_MAX_STAT.  Prints "ok <feasible goals>"
 * (exit 0) or "bad <failures>" (exit 1).
 */
#include "icr_sets.h"
#include "wl_plan2arc.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

static unsigned long long rng_state = 12345u;

/* Uniform in [-10, 10) (a 64-bit LCG's top bits). */
static wl_real_t next_uniform(void)
{
    rng_state = rng_state * 6364136223846793005ull + 1442695040888963407ull;
    return (wl_real_t)((double)(rng_state >> 11) / 9007199254740992.0 * 20.0 - 10.0);
}

int main(int argc, char **argv)
{
    icr_set_buf_t buf;
    const wl_icr_set_t *S = &buf.S;
    wl_real_t x_ref;
    long i, n_goals, bad = 0, ok = 0;
    int k;
    if (argc < 5 || (argc - 3) % 2 != 0 || (argc - 3) / 2 > WL_P2A_MAX_INTERVALS) {
        fprintf(stderr, "usage: %s X_REF N_GOALS LO_1 HI_1 [LO_2 HI_2 ...]\n", argv[0]);
        return 2;
    }
    x_ref = (wl_real_t)strtod(argv[1], NULL);
    n_goals = strtol(argv[2], NULL, 10);
    icr_set_begin(&buf);
    for (k = 3; k + 1 < argc; k += 2) {
        const double a = strtod(argv[k], NULL), b = strtod(argv[k + 1], NULL);
        const int lo_fin = isfinite(a) != 0, hi_fin = isfinite(b) != 0;
        icr_set_add(&buf, lo_fin ? a : 0.0, lo_fin, hi_fin ? b : 0.0, hi_fin); /* an open end's value: 0 */
    }
    for (i = 0; i < n_goals; i++) {
        wl_real_t g[3], arcs[4], cost;
        wl_p2a_stats_t stats;
        wl_status_t st;
        for (k = 0; k < 3; k++) {
            g[k] = next_uniform();
        }
        if (i % 7 == 0) {
            g[2] = WL_C(0.0);
        }
        if (i % 11 == 0) {
            g[0] = g[1] = WL_C(0.0);
        }
        if (i % 13 == 0) {
            g[1] = WL_C(0.0);
        }
        if (i % 17 == 0) {
            g[0] *= WL_C(100.0);
            g[1] *= WL_C(100.0);
        }
        st = wl_plan2arc(S, x_ref, g, arcs, &cost, i % 2 ? &stats : NULL);
        if (st != WL_OK && st != WL_ENO_SOLUTION) {
            bad++;
        }
        for (k = 0; k < 4; k++) {
            if (!isfinite(arcs[k]) || (st != WL_OK && arcs[k] != WL_C(0.0))) {
                bad++;
            }
        }
        if (!isfinite(cost) || cost < WL_C(0.0) || (st != WL_OK && cost != WL_C(0.0))) {
            bad++;
        }
        if (!(fabs((double)arcs[1]) <= (double)WL_P2A_LENGTH_MAX
                && fabs((double)arcs[3]) <= (double)WL_P2A_LENGTH_MAX)) {
            bad++;
        }
#ifdef WL_P2A_STATS
        if (i % 2 && (stats.n_eval > WL_P2A_MAX_EVAL(S->n_end) || stats.n_stat > WL_P2A_MAX_STAT)) {
            bad++;
        }
#endif
        ok += st == WL_OK;
    }
    printf("%s %ld\n", bad ? "bad" : "ok", bad ? bad : ok);
    return bad != 0;
}
