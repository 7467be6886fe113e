"""EHSA full nonlinear model (paper Fig. 4, DESIGN §2.2) as a compiled fixed-step kernel.

States (SI):
    XS  [m]    spool position (absent with an instant valve)
    VS  [m/s]  spool velocity (second-order valve only)
    PJ  [Pa]   differential pressure (a state only when compressible; else algebraic)
    XJ  [m]    surface (piston) position
    DXJ [m/s]  surface rate
Inputs:
    ComC [m] position command, dComC [m/s] its rate, FR [N] external load
    (positive FR opposes positive XJ)
Outputs (one row per sample):
    ComC [m], Err [m] = ComC - XJ, Cor [A] servovalve current, XS [m], PJ [Pa],
    XJ [m], DXJ [m/s], FR [N]

Each step is a classical Runge-Kutta 4 step. The nonlinearities act inside it: the
current and pressure limits as saturations, the first-order spool (and the compressible
pressure) as saturating integrators; after the step the second-order spool's limit and
the end stops act as ideal stops (components.end_stop); stick-slip friction by Karnopp's law inside the rates or by the
four-case (Borello) algorithm deciding at each step whether the surface sticks.
"""

import math

import numpy as np
from numba import njit

from ..params.ehsa import EHSA
from .components import clip, end_stop, gate, halt, hold, karnopp, sign
from .rk4 import rk4

CHANNELS = (("ComC", "m", "position command"), ("Err", "m", "position error ComC - XJ"),
            ("Cor", "A", "servovalve current"), ("XS", "m", "spool position"),
            ("PJ", "Pa", "differential pressure"), ("XJ", "m", "surface position"),
            ("DXJ", "m/s", "surface rate"), ("FR", "N", "external load"))
STATES = ("XS", "VS", "PJ", "XJ", "DXJ")
# What the kernel counts, one step at a time, for the validity report.
LIMITS = ("current", "spool", "pressure", "end_stop", "sticking")

_i = {name: k for k, name in enumerate(EHSA.names())}
GAP, GAD, GAS, CorM = _i["GAP"], _i["GAD"], _i["GAS"], _i["CorM"]
GM, KSF, ORDER, TSV, WSV, ZSV, XSM = (_i[n] for n in ("GM", "KSF", "valve_order", "TSV", "WSV",
                                                       "ZSV", "XSM"))
GQ, GP, PSR, CLK, LAW, COMPRESSIBLE, BE, VJ = (_i[n] for n in ("GQ", "GP", "PSR", "CLK",
                                                               "valve_law", "compressible",
                                                               "BE", "VJ"))
AJ, MJ, CJ, Kaer, XJM, FSJ, FDJ, FRICTION, DV = (_i[n] for n in ("AJ", "MJ", "CJ", "Kaer",
                                                                 "XJM", "FSJ", "FDJ", "friction",
                                                                 "DV"))
KARNOPP = float(EHSA.spec("friction").choices.index("karnopp"))  # as to_array codes it
SECOND_ORDER = float(EHSA.spec("valve_order").choices.index(2))
ORIFICE = float(EHSA.spec("valve_law").choices.index("orifice"))


# What the kernels read of a parameter set: a tuple of plain floats, held in registers
# through the step loop (an array would be reloaded after every store to the output),
# with the products and reciprocals computed once so that the rates divide nowhere.
(K_GAP, K_GAD, K_GAS, K_CORM, K_ORDER, K_TSV, K_WSV, K_XSM, K_COMPRESSIBLE, K_GQ, K_PSR,
 K_AJ, K_CJ, K_KAER, K_XJM, K_FSJ, K_FDJ, K_FRICTION, K_DV, K_TARGET, K_ITSV, K_W2, K_2ZW,
 K_PX, K_PV, K_LEAK, K_CAP, K_IMJ, K_LAW, K_ILEAK, K_BLOCK) = range(31)


@njit(cache=True)
def constants(P):
    """The constants of `_rates` (indices K_*), from the parameter array `P`."""
    lam = 1.0 + P[GP] * P[CLK] / P[GQ]
    return (P[GAP], P[GAD], P[GAS], P[CorM], P[ORDER], P[TSV], P[WSV], P[XSM],
            P[COMPRESSIBLE], P[GQ], P[PSR], P[AJ], P[CJ], P[Kaer], P[XJM], P[FSJ], P[FDJ],
            P[FRICTION], P[DV], P[GM] / P[KSF], 1.0 / P[TSV] if P[TSV] > 0.0 else 0.0,
            P[WSV] ** 2, 2.0 * P[ZSV] * P[WSV], P[GP] / lam, P[GP] / P[GQ] * P[AJ] / lam,
            P[GQ] / P[GP] + P[CLK], 2.0 * P[BE] / P[VJ], 1.0 / P[MJ]) + _orifice_constants(P)


@njit(cache=True, inline="always")
def _orifice_constants(P):
    """K_LAW, K_ILEAK, K_BLOCK: a tuple of its own (numba builds no longer literal one)."""
    leak = P[GQ] / P[GP] + P[CLK]  # flow per pascal at null: valve's plus leakage
    return (P[LAW], 1.0 / leak, leak * P[PSR])


@njit(cache=True)
def rates(XS, VS, PJ, XJ, DXJ, comc, dcomc, fr, P, stuck, fdir):
    """Time derivatives of the states, and the algebraic signals (Cor before and after
    its limit, effective XS, PJ, P* before its limit, active force on the piston)."""
    return _rates(XS, VS, PJ, XJ, DXJ, comc, dcomc, fr, constants(P), stuck, fdir)


@njit(cache=True, inline="always")
def _rates(XS, VS, PJ, XJ, DXJ, comc, dcomc, fr, K, stuck, fdir):
    cor_raw = K[K_GAP] * (comc - XJ) + K[K_GAD] * (dcomc - DXJ) - K[K_GAS] * DXJ
    cor = clip(cor_raw, K[K_CORM])
    target = K[K_TARGET] * cor
    dXS = 0.0
    dVS = 0.0
    if K[K_ORDER] == SECOND_ORDER:
        if K[K_WSV] == math.inf:
            xs = clip(target, K[K_XSM])
        else:
            xs = clip(XS, K[K_XSM])
            acc = K[K_W2] * (target - xs) - K[K_2ZW] * VS
            if not ((xs >= K[K_XSM] and VS >= 0.0 and acc > 0.0)
                    or (xs <= -K[K_XSM] and VS <= 0.0 and acc < 0.0)):
                dXS = VS
                dVS = acc
    elif K[K_TSV] == 0.0:
        xs = clip(target, K[K_XSM])
    else:
        xs = clip(XS, K[K_XSM])
        dXS = gate(xs, (target - xs) * K[K_ITSV], K[K_XSM])
    if K[K_LAW] == ORIFICE:
        pj, dPJ = _orifice(xs, PJ, DXJ, K)
        pstar = pj
    elif K[K_COMPRESSIBLE] == 1.0:
        pj, dPJ = _linear_capacity(xs, PJ, DXJ, K)
        pstar = pj
    else:
        pstar = K[K_PX] * xs - K[K_PV] * DXJ
        pj = _linear_pressure(xs, pstar, DXJ, K)
        dPJ = 0.0
    active = K[K_AJ] * pj - K[K_CJ] * DXJ - K[K_KAER] * XJ - fr
    if stuck:
        return dXS, dVS, dPJ, 0.0, 0.0, cor_raw, cor, xs, pj, pstar, active
    if K[K_FRICTION] == KARNOPP:
        ff = karnopp(active, DXJ, K[K_FSJ], K[K_FDJ], K[K_DV])
    else:
        ff = K[K_FDJ] * fdir
    return dXS, dVS, dPJ, DXJ, (active - ff) * K[K_IMJ], cor_raw, cor, xs, pj, pstar, active


@njit(cache=True, inline="always")
def _linear_pressure(xs, pstar, DXJ, K):
    """PJ of the linear law, incompressible, with the supply's limit (docs/models.md).

    On the spool's side (s = sgn XS) the supply cannot push PJ past PSR: a P* beyond
    it rests on PSR, as in the paper. But the supply bounds only the valve's source, the
    blocked-port pressure GP·XS: a load that back-drives the surface pushes the fluid
    back through the valve's resistance GP/GQ, at a pressure above PSR. So when P*
    passes PSR, PJ is the pressure with the source limited to PSR if that stays above
    PSR, else PSR. The opposite side is not limited (no supply pushes there)."""
    s = sign(xs)
    if not s * pstar > K[K_PSR]:  # (not >: a P* that overflows goes on, to be caught)
        return pstar
    above = clip(K[K_PX] * xs, K[K_PSR]) - K[K_PV] * DXJ
    return above if s * above >= K[K_PSR] else s * K[K_PSR]


@njit(cache=True, inline="always")
def _linear_capacity(xs, PJ, DXJ, K):
    """(PJ, dPJ/dt) of the linear law, compressible: PJ a saturating integrator within
    ±PSR (docs/models.md: a load past stall is the orifice law's to model)."""
    pj = clip(PJ, K[K_PSR])
    flow = K[K_GQ] * xs - K[K_LEAK] * pj - K[K_AJ] * DXJ
    return pj, gate(pj, K[K_CAP] * flow, K[K_PSR])


@njit(cache=True, inline="always")
def _orifice(xs, PJ, DXJ, K):
    """(PJ, dPJ/dt) of the orifice law (DESIGN §7.2), no clip: the law bounds PJ.
        QV = GQ·XS·ssqrt(1 - sgn(XS)·PJ/PSR) - (GQ/GP)·PJ
    Compressible: PJ' = CAP·(QV - AJ·DXJ - CLK·PJ). Incompressible: PJ solves
    QV = AJ·DXJ + CLK·PJ; `_orifice_pressure` gives its root in closed form."""
    q = K[K_AJ] * DXJ
    if K[K_COMPRESSIBLE] == 1.0:
        u = 1.0 - sign(xs) * PJ / K[K_PSR]
        root = math.sqrt(abs(u))
        flow = K[K_GQ] * xs * (root if u >= 0.0 else -root) - K[K_LEAK] * PJ - q
        return PJ, K[K_CAP] * flow
    return _orifice_pressure(xs, q, K), 0.0


@njit(cache=True, inline="always")
def _orifice_pressure(xs, q, K):
    """The PJ at which the orifice law passes the flow q + CLK·PJ (q = AJ·DXJ).

    With s = sgn(XS), a = GQ·|XS|, c = GQ/GP + CLK, b = c·PSR and w = ssqrt(1 - s·PJ/PSR)
    the balance a·w - c·s·PJ = s·q is the quadratic b·w² ± a·w - (b + s·q) = 0 in |w|
    (sign + where w >= 0, i.e. s·PJ <= PSR, which holds exactly when b + s·q >= 0).
    Its non-negative root, written without cancellation, gives s·PJ = (a·w - s·q)/c."""
    if K[K_PSR] == math.inf:  # ssqrt(1) = 1: the linear law, unlimited
        return (K[K_GQ] * xs - q) * K[K_ILEAK]
    s = 1.0 if xs >= 0.0 else -1.0
    a = K[K_GQ] * abs(xs)
    b = K[K_BLOCK]
    d = b + s * q
    den = a + math.sqrt(a * a + 4.0 * b * abs(d))
    w = 2.0 * abs(d) / den if den > 0.0 else 0.0
    if d < 0.0:
        w = -w
    return s * (a * w - s * q) * K[K_ILEAK]


@njit(cache=True)
def _record(out, row, comc, XJ, cor, xs, pj, DXJ, fr):
    out[row, 0] = comc
    out[row, 1] = comc - XJ
    out[row, 2] = cor
    out[row, 3] = xs
    out[row, 4] = pj
    out[row, 5] = XJ
    out[row, 6] = DXJ
    out[row, 7] = fr


@njit(cache=True)
def _count(counts, K, r, XJ, stuck):
    if abs(r[5]) > K[K_CORM]:
        counts[0] += 1
    if abs(r[7]) >= K[K_XSM]:
        counts[1] += 1
    if abs(r[9]) >= K[K_PSR]:
        counts[2] += 1
    if abs(XJ) >= K[K_XJM]:
        counts[3] += 1
    if K[K_FSJ] > 0.0 and (stuck or (K[K_FRICTION] == KARNOPP and abs(r[3]) < K[K_DV]
                                   and abs(r[10]) <= K[K_FSJ])):
        counts[4] += 1


@njit(cache=True)
def run(P, x0, h, u_right, u_mid, u_left, stride, out, counts):
    """Integrate from state `x0` over len(u_mid) steps of `h`; the inputs (ComC, dComC,
    FR) are sampled at each step's start (right limit), middle and end (left limit).
    Every `stride`-th sample goes to `out`; `counts` gets the steps at each limit."""
    K = constants(P)
    XS, VS, PJ, XJ, DXJ = x0[0], x0[1], x0[2], x0[3], x0[4]
    borello = K[K_FRICTION] != KARNOPP and (K[K_FSJ] > 0.0 or K[K_FDJ] > 0.0)
    n = u_mid.shape[0]
    row = 0
    for k in range(n):
        XS, VS, PJ, DXJ = kick(XS, VS, PJ, DXJ, u_right[k, 0] - u_left[k, 0], K)
        XS, VS, PJ, XJ1, DXJ1, r1, stuck = step(XS, VS, PJ, XJ, DXJ, u_right, u_mid,
                                                 u_left, k, h, K, borello)
        if k == row * stride:  # no division per step
            _record(out, row, u_right[k, 0], XJ, r1[6], r1[7], r1[8], DXJ, u_right[k, 2])
            row += 1
        _count(counts, K, r1, XJ, stuck)
        XJ, DXJ = XJ1, DXJ1
    # The final state goes back into x0 so that a run can continue in segments.
    x0[0], x0[1], x0[2], x0[3], x0[4] = XS, VS, PJ, XJ, DXJ
    if n % stride == 0:
        a = u_right[n]
        r = _rates(XS, VS, PJ, XJ, DXJ, a[0], a[1], a[2], K, False, sign(DXJ))
        _record(out, n // stride, a[0], XJ, r[6], r[7], r[8], DXJ, a[2])


@njit(cache=True, inline="always")
def _rates_at(x, u, K, stuck, fdir):
    """`_rates` of the state and input tuples, as `rk4` calls it."""
    return _rates(x[0], x[1], x[2], x[3], x[4], u[0], u[1], u[2], K, stuck, fdir)


@njit(cache=True, inline="always")
def kick(XS, VS, PJ, DXJ, jump, K):
    """The states just after a jump `jump` [m] of the command: the derivative term
    GAD·dErr/dt carries the impulse GAD·jump [A·s] (as the mass-spring-damper's damper
    Crel does), which moves the first integrator it reaches: the spool (XS or VS), or
    with an instant valve PJ (compressible) or DXJ. A finite CorM passes none of it, nor,
    with an instant valve, a finite XSM or PSR."""
    if jump == 0.0 or K[K_GAD] == 0.0 or K[K_CORM] != math.inf:
        return XS, VS, PJ, DXJ
    m = K[K_TARGET] * K[K_GAD] * jump  # impulse of the spool's target [m·s]
    if K[K_ORDER] == SECOND_ORDER and K[K_WSV] != math.inf:
        return XS, VS + K[K_W2] * m, PJ, DXJ
    if K[K_ORDER] != SECOND_ORDER and K[K_TSV] > 0.0:
        return clip(XS + m * K[K_ITSV], K[K_XSM]), VS, PJ, DXJ
    if K[K_XSM] != math.inf or K[K_PSR] != math.inf:  # an instant spool's impulse: clipped
        return XS, VS, PJ, DXJ
    if K[K_COMPRESSIBLE] == 1.0:
        return XS, VS, PJ + K[K_CAP] * K[K_GQ] * m, DXJ
    return XS, VS, PJ, DXJ + K[K_AJ] * K[K_PX] * m * K[K_IMJ]


@njit(cache=True, inline="always")
def step(XS, VS, PJ, XJ, DXJ, u_right, u_mid, u_left, k, h, K, borello):
    """Step k: one Runge-Kutta 4 step of `h` from the states, the inputs taken at its
    start, middle and end, then the stops. Returns the new states, the rates at the
    start (what a record of sample k shows) and whether the surface stuck."""
    x, r1, stuck, fdir = rk4(_rates_at, (XS, VS, PJ, XJ, DXJ), u_right, u_mid, u_left, k, h,
                             K, borello, K[K_FSJ])
    XS, VS, PJ, XJ, DXJ = x
    XS, VS = end_stop(XS, VS, K[K_XSM])
    if K[K_LAW] != ORIFICE:
        PJ = clip(PJ, K[K_PSR])
    XJ, DXJ = end_stop(XJ, DXJ, K[K_XJM])
    if borello:
        DXJ = halt(DXJ, fdir)
    elif K[K_FRICTION] == KARNOPP:
        DXJ = hold(DXJ, r1[10], K[K_FSJ], K[K_DV])
    return XS, VS, PJ, XJ, DXJ, r1, stuck


def initial_state(p, XJ=0.0):
    """Rest at XJ: spool centred, no pressure, no motion."""
    return np.array([0.0, 0.0, 0.0, XJ, 0.0])


# Typical sizes of the states, for a well-conditioned numerical Jacobian.
STATE_SCALES = np.array([1e-4, 1.0, 1e6, 1e-3, 1e-2])
