"""The two-input mass-spring-damper (paper eqs. 1-3), stepped exactly.

    M x'' + Cass x' + Kass x + Crel (x' - y') + Krel (x - y) = F

States: x [m] position, v [m/s] velocity.
Inputs: y [m] the moving wall (the command), dy [m/s] its rate, F [N] external force.
Outputs: t, y, F, x, v.

The system is linear and time-invariant, so each step uses its exact discrete matrices
with a first-order hold on the inputs: exact for steps and ramps at any dt. A jump of
the wall by Δy gives the damper Crel an impulse: v jumps by Crel·Δy/M.
"""

import numpy as np
from numba import njit

from .expm import expm

CHANNELS = (("y", "m", "wall position (command)"), ("F", "N", "external force (= -FR)"),
            ("x", "m", "mass position"), ("v", "m/s", "mass velocity"))


def matrices(p):
    """Continuous-time A [2x2] and B [2x3] for states (x, v) and inputs (y, dy, F)."""
    a = np.array([[0.0, 1.0], [-(p.Kass + p.Krel) / p.M, -(p.Cass + p.Crel) / p.M]])
    b = np.array([[0.0, 0.0, 0.0], [p.Krel / p.M, p.Crel / p.M, 1.0 / p.M]])
    return a, b


def discretise(a, b, dt):
    """Exact first-order-hold matrices: x[k+1] = Ad x[k] + B0 u[k] + B1 u[k+1]."""
    n, m = b.shape
    block = np.zeros((n + 2 * m, n + 2 * m))
    block[:n, :n] = a * dt
    block[:n, n:n + m] = b * dt
    block[n:n + m, n + m:] = np.eye(m)
    e = expm(block)  # compiled: no BLAS threads, which stall on a busy machine
    b1 = e[:n, n + m:]
    return e[:n, :n], e[:n, n:n + m] - b1, b1


@njit(cache=True)
def _run(ad, b0, b1, kick, u_right, u_left, x0, out):
    """Step the recurrence; `kick` is the velocity jump per unit jump of y (Crel/M)."""
    x = x0[0]
    v = x0[1] + kick * (u_right[0, 0] - u_left[0, 0])
    out[0, 0] = x
    out[0, 1] = v
    for k in range(u_right.shape[0] - 1):
        ur = u_right[k]
        ul = u_left[k + 1]
        xn = ad[0, 0] * x + ad[0, 1] * v
        vn = ad[1, 0] * x + ad[1, 1] * v
        for j in range(3):
            xn += b0[0, j] * ur[j] + b1[0, j] * ul[j]
            vn += b0[1, j] * ur[j] + b1[1, j] * ul[j]
        x = xn
        v = vn + kick * (u_right[k + 1, 0] - ul[0])
        out[k + 1, 0] = x
        out[k + 1, 1] = v


def run(p, dt, u_right, u_left, x0=(0.0, 0.0)):
    """Simulate on a uniform grid; `u_*` are (n+1, 3) arrays of (y, dy, F) sampled as
    right and left limits. Returns an (n+1, 2) array of (x, v)."""
    ad, b0, b1 = discretise(*matrices(p), dt)
    out = np.empty((u_right.shape[0], 2))
    _run(ad, b0, b1, p.Crel / p.M, np.ascontiguousarray(u_right),
         np.ascontiguousarray(u_left), np.asarray(x0, float), out)
    return out
