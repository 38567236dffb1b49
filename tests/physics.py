"""Independent physical checks of wheel commands (tests only).

Nothing here uses wlgen's formulas: a least-squares rigid-body fit of the
wheel motions recovers the body twist, and a scaled-and-squared Taylor matrix
exponential turns it into a pose.
"""
import math

import numpy as np

from wlgen.model import SKID


def fit_twist(v, steer, drive):
    """Least-squares body twist (vx, vy, w) at the origin from the wheels' rolling vectors.

    Steered and fixed wheels of steered vehicles give both velocity components
    (a fixed wheel cannot move sideways); skid-steered wheels only their
    longitudinal one (lateral slip is not modelled), and vy = 0 is added.
    Returns (twist, rms residual).
    """
    rows, rhs = [], []
    for wh, s, d in zip(v.wheels, steer, drive):
        ux, uy = d * math.cos(s), d * math.sin(s)
        rows.append([1.0, 0.0, -wh.y]); rhs.append(ux)
        if v.kind != SKID:
            rows.append([0.0, 1.0, wh.x]); rhs.append(uy)
    if v.kind == SKID:
        rows.append([0.0, 1.0, 0.0]); rhs.append(0.0)
    A, b = np.array(rows), np.array(rhs)
    sol, *_ = np.linalg.lstsq(A, b, rcond=None)
    res = A @ sol - b
    return sol, float(np.sqrt(np.mean(res ** 2)))


def expm_twist(t):
    """exp of the se(2) matrix of twist t, by scaling and squaring a Taylor series."""
    M = np.array([[0.0, -t[2], t[0]], [t[2], 0.0, t[1]], [0.0, 0.0, 0.0]])
    norm = max(1.0, np.abs(M).max())
    k = int(math.ceil(math.log2(norm))) + 4
    A = M / 2.0 ** k
    E, term = np.eye(3), np.eye(3)
    for i in range(1, 20):
        term = term @ A / i
        E = E + term
    for _ in range(k):
        E = E @ E
    return E


def pose_of(E):
    return np.array([E[0, 2], E[1, 2], math.atan2(E[1, 0], E[0, 0])])


def wrap(h):
    return (h + math.pi) % (2 * math.pi) - math.pi


def angle_diff(a, b):
    return abs(wrap(a - b))
