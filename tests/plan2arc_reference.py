"""Brute-force reference for the 2-arc planner (tests only; numpy, vectorised over goals).

Independent of wlgen.backends.plan2arc's candidate logic and closed forms:

* the goal of R is obtained by composing SE(2) matrices;
* for each branch Theta (theta1 + theta2 = Theta, Theta in {H, H +- 2 pi}) theta1 is
  sampled on a uniform grid over its whole domain, (L1, L2) come from a numerical
  solve of the 2x2 position equations p = L1 v(theta1) + L2 R(theta1) v(theta2),
  v(th) = (sin th / th, (1 - cos th) / th);
* admissibility is tested wheel by wheel on the steer angle atan2(dx, rho - y) (mod pi)
  against [lo, hi] (not through the interval list);
* for |H| small the cost varies on the scale |H| where both chords are nearly parallel
  to the goal direction; extra samples are put there (_valley_grid);
* polishing: the best few sampled local minima of each branch are zoomed into
  (grid of M points over +-1 grid step, repeated), which handles kinks and feasibility
  boundaries alike;
* the coarse default (1024 samples per branch) can miss a narrow admissible window; the
  tests re-run every goal on which it disagrees with the planner with 200k samples per
  branch.  Its own cost error is about eps * r / |sin(H/2)| (Cramer's rule on a nearly
  singular system), i.e. ~1e-6 relative at |H| ~ 1e-10;
* H == 0 (singular equations) is handled by a dense search over rho1 along the only
  admissible chord directions (theta2 = -theta1 with theta1 = 2 atan(y/x), or the two
  half turns when the goal is on the reference line).
"""

from __future__ import annotations

import math

import numpy as np

PI = math.pi
TWO_PI = 2.0 * math.pi


class Vehicle:
    """x_ref, steered wheels (dx, y) relative to R, steer limits."""

    def __init__(self, x_ref, wheels_body, lo, hi):
        self.x_ref = float(x_ref)
        self.wheels = [(float(wx) - self.x_ref, float(wy)) for wx, wy in wheels_body]
        self.lo = float(lo)
        self.hi = float(hi)

    def widened(self, d):
        """Same vehicle with steer limits [lo - d, hi + d] (d < 0 narrows)."""
        v = Vehicle(self.x_ref, [], self.lo - d, self.hi + d)
        v.wheels = list(self.wheels)
        return v


def wrap_pi(a):
    a = np.asarray(a, dtype=float)
    w = np.mod(a + PI, TWO_PI) - PI
    return np.where(w <= -PI, w + TWO_PI, w)


def se2(x, y, th):
    c, s = np.cos(th), np.sin(th)
    return np.array([[c, -s, x], [s, c, y], [0.0, 0.0, 1.0]])


def se2_exp(vx, vy, w):
    """exp of the twist (vx, vy, w) applied for unit time, as a 3x3 matrix."""
    if abs(w) < 1e-9:
        a, b = 1.0 - w * w / 6.0, w / 2.0
    else:
        a, b = math.sin(w) / w, (1.0 - math.cos(w)) / w
    V = np.array([[a, -b], [b, a]])
    t = V @ np.array([vx, vy])
    return se2(t[0], t[1], w)


def goal_of_R(x, y, H, x_ref):
    """Pose of R at the goal in R's start frame: T_R^-1 G T_R."""
    TR = se2(x_ref, 0.0, 0.0)
    M = np.linalg.inv(TR) @ se2(x, y, H) @ TR
    return M[0, 2], M[1, 2]


def origin_pose_after(arcs, x_ref):
    """Origin pose (x, y, heading) after the arcs [(theta, L), ...] (twists at R)."""
    TR = se2(x_ref, 0.0, 0.0)
    M = TR.copy()
    for th, L in arcs:
        M = M @ se2_exp(L, 0.0, th)
    M = M @ np.linalg.inv(TR)
    return M[0, 2], M[1, 2], math.atan2(M[1, 0], M[0, 0])


def wheels_ok(rho, veh, tol=1e-12):
    """Every steered wheel can take the line of travel of the ICR offset rho (array).

    Wheel (dx, y) from R, ICR at (0, rho): it rolls along the line of angle
    atan2(dx, rho - y) (mod pi) = atan(dx / (rho - y)); some representative of it must
    lie in [lo, hi] (+- tol).
    """
    rho = np.asarray(rho, dtype=float)
    ok = ~np.isnan(rho)
    if veh.hi - veh.lo >= PI:
        return ok
    lo, hi = veh.lo - tol, veh.hi + tol
    wrap = lo < -PI / 2 or hi > PI / 2
    for dx, yw in veh.wheels:
        if dx == 0.0:
            continue
        with np.errstate(invalid="ignore", divide="ignore"):
            ang = np.arctan(dx / (rho - yw))  # in [-pi/2, pi/2]
            hit = (ang >= lo) & (ang <= hi)
            if wrap:
                hit |= ((ang + PI >= lo) & (ang + PI <= hi)) | ((ang - PI >= lo) & (ang - PI <= hi))
        ok &= hit
    return ok


def _sc(th):
    """(sin th / th, (1 - cos th) / th), safe at 0."""
    small = np.abs(th) < 1e-6
    ths = np.where(small, 1.0, th)
    s = np.where(small, 1.0 - th * th / 6.0, np.sin(ths) / ths)
    c = np.where(small, th / 2.0, 2.0 * np.sin(ths / 2.0) ** 2 / ths)
    return s, c


def family_cost(th1, Theta, px, py, veh):
    """Cost (inf if inadmissible) and (L1, L2) of the pair (th1, Theta - th1).

    p = L1 v(th1) + L2 R(th1) v(th2) with v(th) = (sin th / th, (1 - cos th) / th)
      = sinc(th/2) (cos th/2, sin th/2), solved by Cramer's rule.
    """
    th2 = Theta - th1
    k1 = np.sinc(th1 / TWO_PI)  # sin(th/2) / (th/2)
    k2 = np.sinc(th2 / TWO_PI)
    v1x, v1y = k1 * np.cos(th1 / 2.0), k1 * np.sin(th1 / 2.0)
    wx, wy = k2 * np.cos(th1 + th2 / 2.0), k2 * np.sin(th1 + th2 / 2.0)
    det = v1x * wy - v1y * wx
    with np.errstate(divide="ignore", invalid="ignore"):
        L1 = (px * wy - py * wx) / det
        L2 = (v1x * py - v1y * px) / det
        rho1 = np.where(th1 == 0.0, np.inf, L1 / np.where(th1 == 0.0, 1.0, th1))
        rho2 = np.where(th2 == 0.0, np.inf, L2 / np.where(th2 == 0.0, 1.0, th2))
    cost = 2.0 * np.maximum(np.abs(L1), np.abs(L2))
    ok = wheels_ok(rho1, veh) & wheels_ok(rho2, veh) & np.isfinite(cost)
    return np.where(ok, cost, np.inf), L1, L2


def _branches(Hm):
    """Theta and theta1 domain of the (<= 2) branches, arrays of shape (G,)."""
    T0 = Hm
    T1 = np.where(Hm > 0.0, Hm - TWO_PI, Hm + TWO_PI)
    out = []
    for T in (T0, T1):
        lo = np.maximum(-PI, T - PI)
        hi = np.minimum(PI, T + PI)
        out.append((T, lo, hi))
    return out


def _search_branch(th, T, lo, hi, px, py, veh, k, m, z):
    """Best cost over a sorted theta1 grid th (G, N), polished around the k best local minima."""
    G, n = th.shape
    cost, _, _ = family_cost(th, T[:, None], px[:, None], py[:, None], veh)
    pad = np.full((G, 1), np.inf)
    left = np.concatenate([pad, cost[:, :-1]], axis=1)
    right = np.concatenate([cost[:, 1:], pad], axis=1)
    locmin = np.isfinite(cost) & (cost <= left) & (cost <= right)
    cand = np.where(locmin, cost, np.inf)
    kk = min(k, n)
    idx = np.argpartition(cand, kk - 1, axis=1)[:, :kk]
    best = np.take_along_axis(cand, idx, axis=1)  # (G, k)
    best_th = np.take_along_axis(th, idx, axis=1)
    live = np.isfinite(best)
    # first zoom window: the neighbouring grid points
    a = np.take_along_axis(th, np.maximum(idx - 1, 0), axis=1)
    b = np.take_along_axis(th, np.minimum(idx + 1, n - 1), axis=1)
    g = np.linspace(0.0, 1.0, m)
    for _ in range(z):
        grid = a[..., None] + (b - a)[..., None] * g[None, None, :]
        c, _, _ = family_cost(grid, T[:, None, None], px[:, None, None], py[:, None, None], veh)
        c = np.where(live[..., None], c, np.inf)
        j = np.argmin(c, axis=-1)
        cj = np.take_along_axis(c, j[..., None], axis=-1)[..., 0]
        tj = np.take_along_axis(grid, j[..., None], axis=-1)[..., 0]
        improve = cj < best
        best = np.where(improve, cj, best)
        best_th = np.where(improve, tj, best_th)
        w = (b - a) / (m - 1)
        a = np.maximum(best_th - w, lo[:, None])
        b = np.minimum(best_th + w, hi[:, None])
    jj = np.argmin(best, axis=1)
    return best[np.arange(G), jj], best_th[np.arange(G), jj]


def _valley_grid(T, lo, hi, phi, n):
    """Extra theta1 samples where both chords are nearly parallel to the goal direction.

    For |H| small the cost varies on the scale |H| there (chord lengths ~ r sin(.)/sin(H/2)),
    far below a uniform grid's spacing.  Chord 1 has direction theta1/2, chord 2
    theta1 + theta2/2 = theta1/2 + T/2; both near the goal direction phi (mod pi) means
    theta1/2 = phi - T/2 + mu * H/2 + j pi with mu in ~[0, 1]; sample mu in [-8, 9].
    """
    Hh = 0.5 * wrap_pi(T)
    mu = np.linspace(-8.0, 9.0, n)
    rows = []
    for j in (-2, -1, 0, 1, 2):
        t = phi[:, None] - 0.5 * T[:, None] + j * PI + mu[None, :] * Hh[:, None]
        rows.append(2.0 * t)
    th = np.concatenate(rows + [lo[:, None], hi[:, None]], axis=1)
    th = np.clip(th, lo[:, None], hi[:, None])
    return np.sort(th, axis=1)


def reference_costs(goals, veh, n=1024, k=4, m=33, z=10, batch=256, small_h=0.1, n_valley=2048):
    """Reference optimal cost per goal (inf: no admissible pair found).

    goals: array (G, 3) of origin goals (x, y, H).  Returns (cost, theta1, Theta).
    Per branch: a uniform grid of n samples of theta1 over its domain; for |H| < small_h
    also the near-parallel-chords grid (_valley_grid); polishing as described above.
    Goals with H == 0 (mod 2 pi) go through reference_cost_h0.
    """
    goals = np.asarray(goals, dtype=float)
    G = goals.shape[0]
    out_c = np.full(G, np.inf)
    out_t = np.full(G, np.nan)
    out_T = np.full(G, np.nan)
    Hm = wrap_pi(goals[:, 2])
    sh = np.sin(Hm / 2.0)
    px = goals[:, 0] - 2.0 * veh.x_ref * sh * sh
    py = goals[:, 1] + veh.x_ref * np.sin(Hm)
    zero = np.abs(Hm) < 1e-12
    for i in np.nonzero(zero)[0]:
        out_c[i], out_t[i] = reference_cost_h0(px[i], py[i], veh)
        out_T[i] = 0.0
    s = np.linspace(0.0, 1.0, n)

    def run(ids, grid_of):
        for T, lo, hi in _branches(Hm[ids]):
            th = grid_of(T, lo, hi)
            c, t = _search_branch(th, T, lo, hi, px[ids], py[ids], veh, k, m, z)
            better = c < out_c[ids]
            out_c[ids] = np.where(better, c, out_c[ids])
            out_t[ids] = np.where(better, t, out_t[ids])
            out_T[ids] = np.where(better, T, out_T[ids])

    idx_all = np.nonzero(~zero)[0]
    for s0 in range(0, idx_all.size, batch):
        ids = idx_all[s0 : s0 + batch]
        run(ids, lambda T, lo, hi: lo[:, None] + (hi - lo)[:, None] * s[None, :])
    idx_small = np.nonzero(~zero & (np.abs(Hm) < small_h))[0]
    phi = np.arctan2(py, px)
    for s0 in range(0, idx_small.size, batch):
        ids = idx_small[s0 : s0 + batch]
        run(ids, lambda T, lo, hi, ids=ids: _valley_grid(T, lo, hi, phi[ids], n_valley))
    return out_c, out_t, out_T


def reference_cost_h0(px, py, veh, n=400001):
    """H == 0: dense search over rho1 along the admissible chord directions."""
    r = math.hypot(px, py)
    if r == 0.0:
        return 0.0, 0.0
    dirs = []
    if px != 0.0:
        dirs.append(2.0 * math.atan(py / px))
    else:
        dirs += [PI, -PI]
    best, best_t = np.inf, np.nan
    if py == 0.0:
        best, best_t = abs(px), 0.0  # both arcs straight, equal halves
    # rho1 grid: symmetric, logarithmic from 1e-9 to 1e12 plus zero
    mag = np.logspace(-9, 12, n // 2)
    rho1 = np.concatenate([-mag[::-1], [0.0], mag])
    for th1 in dirs:
        if th1 == 0.0:
            continue
        for th2 in [-th1] + ([th1] if abs(th1) == PI else []):
            c = _h0_cost(rho1, th1, th2, px, py, veh)
            j = int(np.argmin(c))
            if not np.isfinite(c[j]):
                continue
            # zoom
            lo_i, hi_i = max(j - 1, 0), min(j + 1, rho1.size - 1)
            a, b = rho1[lo_i], rho1[hi_i]
            cb, rb = c[j], rho1[j]
            for _ in range(30):
                g = np.linspace(a, b, 65)
                cg = _h0_cost(g, th1, th2, px, py, veh)
                jj = int(np.argmin(cg))
                if cg[jj] < cb:
                    cb, rb = cg[jj], g[jj]
                w = (b - a) / 64
                a, b = rb - w, rb + w
            if cb < best:
                best, best_t = cb, th1
    return best, best_t


def _h0_cost(rho1, th1, th2, px, py, veh):
    """Arc 1 (th1, rho1) fixed; arc 2 of angle th2 must cover the rest: least squares L2."""
    L1 = rho1 * th1
    s1, c1 = _sc(np.array(th1))
    d1x, d1y = L1 * s1, L1 * c1
    C, S = math.cos(th1), math.sin(th1)
    qx, qy = C * (px - d1x) + S * (py - d1y), -S * (px - d1x) + C * (py - d1y)
    s2, c2 = _sc(np.array(th2))
    nn = s2 * s2 + c2 * c2
    L2 = (qx * s2 + qy * c2) / nn
    res = np.hypot(qx - L2 * s2, qy - L2 * c2)
    rho2 = L2 / th2
    cost = 2.0 * np.maximum(np.abs(L1), np.abs(L2))
    ok = wheels_ok(rho1, veh) & wheels_ok(rho2, veh) & (res <= 1e-9 * (1.0 + np.abs(L1) + np.abs(L2)))
    return np.where(ok, cost, np.inf)
