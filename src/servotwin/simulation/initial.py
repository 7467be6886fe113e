"""Initial conditions of a run (`simulate(..., x0=...)`): the state array the C kernels
start from, built from a user's {state name: value} or from "trim".

A state a configuration does not have (the spool of an instant valve, the pressure of
incompressible fluid, the rotor of a rigid transmission, the current with L = 0) is
refused by name: it would be set and then ignored.
"""

import math

import numpy as np

from ..base import units
from ..errors import ParameterError

UNITS = {"XS": "m", "VS": "m/s", "PJ": "Pa", "I": "A", "XM": "m", "VM": "m/s", "XJ": "m",
         "DXJ": "m/s", "x": "m", "v": "m/s"}
MSD_STATES = ("x", "v")
TRIM_TIME_CONSTANTS = 40  # a trim run lasts this many of the slowest time constants
TRIM_TOLERANCE = 1e-6  # change over the trim run's last quarter, in STATE_SCALES


def inactive(p):
    """{state: why it is no state here} for the full model set `p`."""
    if p.MODEL == "ehsa":
        out = {}
        if p.valve_order == 1 and p.TSV == 0:
            out["XS"] = "the valve is instant (TSV = 0): XS follows the current"
        if p.valve_order == 1:
            out["VS"] = "the valve is first order (valve_order = 1)"
        if not p.compressible:
            out["PJ"] = "the fluid is incompressible (compressible = false): PJ follows the flow"
        return out
    out = {} if p.L > 0 else {"I": "L = 0: the current follows the voltage"}
    if math.isinf(p.KT):
        why = "the transmission is rigid (KT = inf): the rotor moves with the surface"
        out.update(XM=why, VM=why)
    return out


def from_names(p, states, given):
    """The initial state array of `p` (state names `states`, in the kernel's order) from
    {name: value} (SI or text with a unit); a rigid rotor or a state not given follows
    rest at the given surface position."""
    if not isinstance(given, dict):
        raise ParameterError(f"x0: a {type(given).__name__} is not allowed; give a dict of "
                             f"state values by name ({', '.join(states)}) or 'trim'")
    unknown = [n for n in given if n not in states]
    if unknown:
        raise ParameterError(f"x0: {unknown[0]!r} is not a state of the {p.MODEL} model; its "
                             f"states are {', '.join(f'{n} [{UNITS[n]}]' for n in states)}")
    skip = inactive(p) if p.MODEL != "msd" else {}
    for name in given:
        if name in skip:
            raise ParameterError(f"x0: {name} is no state of this {p.MODEL.upper()}: "
                                 f"{skip[name]}")
    values = {n: units.to_si(f"x0 {n}", v, UNITS[n]) for n, v in given.items()}
    if p.MODEL == "msd":
        return np.array([values.get("x", 0.0), values.get("v", 0.0)])
    XJ = values.get("XJ", 0.0)
    if abs(XJ) > p.XJM:
        raise ParameterError(f"x0: XJ = {XJ:g} m is beyond the end stop XJM = {p.XJM:g} m")
    rest = {"XM": XJ, "VM": values.get("DXJ", 0.0)}  # a rigid rotor moves with the surface
    return np.array([values.get(n, rest.get(n, 0.0)) for n in states], dtype=float)


def msd_trim(p, y0, F0):
    """The mass-spring-damper at rest under the wall y0 [m] and force F0 [N]."""
    k = p.Kass + p.Krel
    if k == 0:
        raise ParameterError("x0='trim': with Kass = Krel = 0 the mass has no rest position")
    return np.array([(p.Krel * y0 + F0) / k, 0.0])


def trim_time(p):
    """How long a full model takes to settle [s]: TRIM_TIME_CONSTANTS of the slowest
    mode of its equivalent (the position loop, slower than the valve and the fluid)."""
    from ..equivalence.derive import equivalent

    m = equivalent(p).msd
    poles = np.roots([m.M, m.Cass + m.Crel, m.Kass + m.Krel])
    slowest = float(np.min(-poles.real))
    if not slowest > 0:
        raise ParameterError(f"x0='trim': the {p.MODEL.upper()}'s loop does not settle "
                             f"(slowest pole {slowest:.3g} 1/s); it has no trim to start from")
    return TRIM_TIME_CONSTANTS / slowest


def full_trim(module, p, P, dt, comc, fr, max_steps):
    """The state the full model settles to with the command held at `comc` [m] and the
    load at `fr` [N]: the kernel run with those constant inputs until it stops moving
    (checked over the last quarter of the run, of at most `max_steps` steps)."""
    n = min(max(4, math.ceil(trim_time(p) / dt)), max_steps) // 4
    x = module.initial_state(p, XJ=float(np.clip(comc, -p.XJM, p.XJM)))
    u = np.tile([comc, 0.0, fr], (n + 1, 1))
    out = np.empty((2, len(module.CHANNELS)))
    counts = np.zeros(len(module.LIMITS), dtype=np.int64)
    for _ in range(3):
        module.run(P, x, dt, u, u[:-1], u, n, out, counts)
    before = x.copy()
    module.run(P, x, dt, u, u[:-1], u, n, out, counts)
    change = np.abs(x - before) / module.STATE_SCALES
    if not np.all(np.isfinite(x)) or np.max(change) > TRIM_TOLERANCE:
        raise ParameterError(f"x0='trim': the {p.MODEL.upper()} does not settle under the "
                             f"command {comc:g} m and the load {fr:g} N (it is still moving "
                             f"after {TRIM_TIME_CONSTANTS} time constants of its loop: it hunts or holds at a limit)")
    return x
