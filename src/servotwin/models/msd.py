"""The two-input mass-spring-damper (paper eqs. 1-3), stepped exactly by the C core
(core/msd.h).

    M x'' + Cass x' + Kass x + Crel (x' - y') + Krel (x - y) = F

States: x [m] position, v [m/s] velocity.
Inputs: y [m] the moving wall (the command), dy [m/s] its rate, F [N] external force.
Outputs: t, y, F, x, v.

The system is linear and time-invariant, so each step uses its exact discrete matrices
with a first-order hold on the inputs: exact for steps and ramps at any dt. A jump of
the wall by Δy gives the damper Crel an impulse: v jumps by Crel·Δy/M.
"""

import numpy as np

from . import signal_spec
from .core import address, lib

CHANNELS = (("y", "m", "wall position (command)"), ("F", "N", "external force (= -FR)"),
            ("x", "m", "mass position"), ("v", "m/s", "mass velocity"))


def matrices(p):
    """Continuous-time A [2x2] and B [2x3] for states (x, v) and inputs (y, dy, F)."""
    a = np.array([[0.0, 1.0], [-(p.Kass + p.Krel) / p.M, -(p.Cass + p.Crel) / p.M]])
    b = np.array([[0.0, 0.0, 0.0], [p.Krel / p.M, p.Crel / p.M, 1.0 / p.M]])
    return a, b


def discretise(a, b, dt):
    """Exact first-order-hold matrices: x[k+1] = Ad x[k] + B0 u[k] + B1 u[k+1]."""
    a = np.ascontiguousarray(a, dtype=float)
    b = np.ascontiguousarray(b, dtype=float)
    if a.shape != (2, 2) or b.shape != (2, 3):
        raise ValueError(f"discretise takes A 2x2 and B 2x3, not {a.shape} and {b.shape}")
    ad, b0, b1 = np.empty((2, 2)), np.empty((2, 3)), np.empty((2, 3))
    lib.st_msd_discretise(address(a), address(b), dt, address(ad), address(b0), address(b1))
    return ad, b0, b1


def run(p, dt, u_right, u_left, x0=(0.0, 0.0)):
    """Simulate on a uniform grid; `u_*` are (n+1, 3) arrays of (ComC, dComC, FR) (the
    wall y, its rate and the load, F = -FR) sampled as right and left limits. Returns an
    (n+1, 2) array of (x, v): the numbers `simulate` gives on the same samples."""
    u_right = np.ascontiguousarray(u_right, dtype=float)
    u_left = np.ascontiguousarray(u_left, dtype=float)
    out = np.empty((u_right.shape[0], 2))
    lib.st_msd_steps(address(_coefficients(p)), dt, u_right.shape[0] - 1, address(u_right),
                     address(u_left), float(x0[0]), float(x0[1]), address(out))
    return out


def simulate(p, dt, n, every, command, load, x0=(0.0, 0.0)):
    """n steps of dt from x0 with the command and the load FR (a Signal each) sampled
    inside the core, every `every`-th sample kept: ({t, y, F, x, v} as arrays, whether
    every value is finite), or None when a signal is one the core cannot sample (then
    `run` on sampled inputs)."""
    t_last = n * dt
    c, f = signal_spec.encode(command, t_last), signal_spec.encode(load, t_last)
    if c is None or f is None:
        return None
    out = np.empty((5, n // every + 1))
    finite = lib.st_msd_simulate(_coefficients(p).ctypes.data, dt, n, every, c.address,
                                 c.parts, f.address, f.parts, float(x0[0]), float(x0[1]),
                                 out.ctypes.data)
    return dict(zip(("t", "y", "F", "x", "v"), out)), bool(finite)


def _coefficients(p):
    return np.array([p.M, p.Kass, p.Krel, p.Crel, p.Cass])
