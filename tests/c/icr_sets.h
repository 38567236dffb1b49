/*
 * icr_sets.h: an admissible ICR set (wl_icr_set_t) built interval by interval, for the C tests
 * of the 2-arc planner (tests/c/test_plan2arc.c) and its fuzz harness (tests/fuzz/plan2arc.c,
 * built with -I tests/c by tests/fuzz/build.py).
 *
 *     icr_set_buf_t buf;
 *     icr_set_begin(&buf);
 *     icr_set_add(&buf, lo, lo_fin, hi, hi_fin);   (in increasing order, at most WL_P2A_MAX_INTERVALS)
 *     ... wl_plan2arc(&buf.S, ...)
 *
 * The set's endpoints are the finite ends in order, a single-point interval's once (its two ends
 * compared as given, before the conversion to wl_real_t).
 */
#ifndef TESTS_ICR_SETS_H
#define TESTS_ICR_SETS_H

#include "wl_plan2arc.h"

typedef struct {
    wl_real_t lo[WL_P2A_MAX_INTERVALS], hi[WL_P2A_MAX_INTERVALS], ends[WL_P2A_MAX_ENDPOINTS];
    unsigned char lo_fin[WL_P2A_MAX_INTERVALS], hi_fin[WL_P2A_MAX_INTERVALS];
    wl_icr_set_t S; /* over the arrays above */
} icr_set_buf_t;

/* An empty set over buf's arrays. */
static void icr_set_begin(icr_set_buf_t *buf)
{
    buf->S.n = 0;
    buf->S.lo = buf->lo;
    buf->S.hi = buf->hi;
    buf->S.lo_fin = buf->lo_fin;
    buf->S.hi_fin = buf->hi_fin;
    buf->S.n_end = 0;
    buf->S.ends = buf->ends;
}

/* Append the interval [lo, hi] (lo_fin / hi_fin 0: that end unbounded, its value kept but unused). */
static void icr_set_add(icr_set_buf_t *buf, double lo, int lo_fin, double hi, int hi_fin)
{
    const int k = buf->S.n;
    buf->lo[k] = (wl_real_t)lo;
    buf->hi[k] = (wl_real_t)hi;
    buf->lo_fin[k] = (unsigned char)(lo_fin != 0);
    buf->hi_fin[k] = (unsigned char)(hi_fin != 0);
    if (lo_fin) {
        buf->ends[buf->S.n_end++] = buf->lo[k];
    }
    if (hi_fin && !(lo_fin && hi == lo)) { /* a single-point interval counts once */
        buf->ends[buf->S.n_end++] = buf->hi[k];
    }
    buf->S.n = k + 1;
}

#endif /* TESTS_ICR_SETS_H */
