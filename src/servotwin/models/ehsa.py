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
current and pressure limits as saturations, the spool limit switch and the end stops as
saturating integrators, stick-slip friction by Karnopp's law inside the rates or by the
four-case (Borello) algorithm deciding at each step whether the surface sticks.
"""

import math

import numpy as np
from numba import njit

from ..params.ehsa import EHSA
from .components import clip, gate, karnopp, sign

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
GQ, GP, PSR, CLK, COMPRESSIBLE, BE, VJ = (_i[n] for n in ("GQ", "GP", "PSR", "CLK",
                                                          "compressible", "BE", "VJ"))
AJ, MJ, CJ, Kaer, XJM, FSJ, FDJ, FRICTION, DV = (_i[n] for n in ("AJ", "MJ", "CJ", "Kaer",
                                                                 "XJM", "FSJ", "FDJ", "friction",
                                                                 "DV"))
KARNOPP = 1.0  # position of "karnopp" among the friction choices
SECOND_ORDER = 1.0  # position of 2 among the valve_order choices


@njit(cache=True)
def rates(XS, VS, PJ, XJ, DXJ, comc, dcomc, fr, P, stuck, fdir):
    """Time derivatives of the states, and the algebraic signals (Cor before and after
    its limit, effective XS, PJ, P* before its limit, active force on the piston)."""
    cor_raw = P[GAP] * (comc - XJ) + P[GAD] * (dcomc - DXJ) - P[GAS] * DXJ
    cor = clip(cor_raw, P[CorM])
    target = P[GM] / P[KSF] * cor
    dXS = 0.0
    dVS = 0.0
    if P[ORDER] == SECOND_ORDER:
        if P[WSV] == math.inf:
            xs = clip(target, P[XSM])
        else:
            xs = clip(XS, P[XSM])
            acc = P[WSV] ** 2 * (target - xs) - 2.0 * P[ZSV] * P[WSV] * VS
            if not ((xs >= P[XSM] and VS >= 0.0 and acc > 0.0)
                    or (xs <= -P[XSM] and VS <= 0.0 and acc < 0.0)):
                dXS = VS
                dVS = acc
    elif P[TSV] == 0.0:
        xs = clip(target, P[XSM])
    else:
        xs = clip(XS, P[XSM])
        dXS = gate(xs, (target - xs) / P[TSV], P[XSM])
    if P[COMPRESSIBLE] == 1.0:
        pj = clip(PJ, P[PSR])
        pstar = pj
        flow = P[GQ] * xs - (P[GQ] / P[GP] + P[CLK]) * pj - P[AJ] * DXJ
        dPJ = gate(pj, 2.0 * P[BE] / P[VJ] * flow, P[PSR])
    else:
        lam = 1.0 + P[GP] * P[CLK] / P[GQ]
        pstar = (P[GP] * xs - P[GP] / P[GQ] * P[AJ] * DXJ) / lam
        pj = clip(pstar, P[PSR])
        dPJ = 0.0
    active = P[AJ] * pj - P[CJ] * DXJ - P[Kaer] * XJ - fr
    if stuck:
        return dXS, dVS, dPJ, 0.0, 0.0, cor_raw, cor, xs, pj, pstar, active
    if P[FRICTION] == KARNOPP:
        ff = karnopp(active, DXJ, P[FSJ], P[FDJ], P[DV])
    else:
        ff = P[FDJ] * fdir
    return dXS, dVS, dPJ, DXJ, (active - ff) / P[MJ], cor_raw, cor, xs, pj, pstar, active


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
def _count(counts, P, r, XJ, stuck):
    if abs(r[5]) > P[CorM]:
        counts[0] += 1
    if abs(r[7]) >= P[XSM]:
        counts[1] += 1
    if abs(r[9]) >= P[PSR]:
        counts[2] += 1
    if abs(XJ) >= P[XJM]:
        counts[3] += 1
    if P[FSJ] > 0.0 and (stuck or (P[FRICTION] == KARNOPP and abs(r[3]) < P[DV]
                                   and abs(r[10]) <= P[FSJ])):
        counts[4] += 1


@njit(cache=True)
def run(P, x0, h, u_right, u_mid, u_left, stride, out, counts):
    """Integrate from state `x0` over len(u_mid) steps of `h`; the inputs (ComC, dComC,
    FR) are sampled at each step's start (right limit), middle and end (left limit).
    Every `stride`-th sample goes to `out`; `counts` gets the steps at each limit."""
    XS, VS, PJ, XJ, DXJ = x0[0], x0[1], x0[2], x0[3], x0[4]
    borello = P[FRICTION] != KARNOPP and (P[FSJ] > 0.0 or P[FDJ] > 0.0)
    n = u_mid.shape[0]
    for k in range(n):
        a, b, c = u_right[k], u_mid[k], u_left[k + 1]
        stuck = False
        fdir = sign(DXJ)
        if borello and DXJ == 0.0:
            # Four-case algorithm: at rest the surface sticks unless the active force
            # overcomes static friction; then it breaks away in the force's direction.
            probe = rates(XS, VS, PJ, XJ, DXJ, a[0], a[1], a[2], P, True, 0.0)
            stuck = abs(probe[10]) <= P[FSJ]
            fdir = 0.0 if stuck else sign(probe[10])
        r1 = rates(XS, VS, PJ, XJ, DXJ, a[0], a[1], a[2], P, stuck, fdir)
        if k % stride == 0:
            _record(out, k // stride, a[0], XJ, r1[6], r1[7], r1[8], DXJ, a[2])
        _count(counts, P, r1, XJ, stuck)
        g = 0.5 * h
        r2 = rates(XS + g * r1[0], VS + g * r1[1], PJ + g * r1[2], XJ + g * r1[3],
                   DXJ + g * r1[4], b[0], b[1], b[2], P, stuck, fdir)
        r3 = rates(XS + g * r2[0], VS + g * r2[1], PJ + g * r2[2], XJ + g * r2[3],
                   DXJ + g * r2[4], b[0], b[1], b[2], P, stuck, fdir)
        r4 = rates(XS + h * r3[0], VS + h * r3[1], PJ + h * r3[2], XJ + h * r3[3],
                   DXJ + h * r3[4], c[0], c[1], c[2], P, stuck, fdir)
        w = h / 6.0
        XS += w * (r1[0] + 2.0 * r2[0] + 2.0 * r3[0] + r4[0])
        VS += w * (r1[1] + 2.0 * r2[1] + 2.0 * r3[1] + r4[1])
        PJ += w * (r1[2] + 2.0 * r2[2] + 2.0 * r3[2] + r4[2])
        XJ += w * (r1[3] + 2.0 * r2[3] + 2.0 * r3[3] + r4[3])
        DXJ += w * (r1[4] + 2.0 * r2[4] + 2.0 * r3[4] + r4[4])
        XS, VS = _stop(XS, VS, P[XSM])
        PJ = clip(PJ, P[PSR])
        XJ, DXJ = _stop(XJ, DXJ, P[XJM])
        if borello and fdir != 0.0 and DXJ * fdir < 0.0:
            DXJ = 0.0  # the rate changed sign within the step: the surface stopped
    if n % stride == 0:
        a = u_right[n]
        r = rates(XS, VS, PJ, XJ, DXJ, a[0], a[1], a[2], P, False, sign(DXJ))
        _record(out, n // stride, a[0], XJ, r[6], r[7], r[8], DXJ, a[2])


@njit(cache=True, inline="always")
def _stop(x, v, limit):
    """An ideal stop: a state past its limit is put back on it, its rate into it is lost."""
    if x > limit:
        return limit, min(v, 0.0)
    if x < -limit:
        return -limit, max(v, 0.0)
    return x, v


def initial_state(p, XJ=0.0):
    """Rest at XJ: spool centred, no pressure, no motion."""
    return np.array([0.0, 0.0, 0.0, XJ, 0.0])


# Typical sizes of the states, for a well-conditioned numerical Jacobian.
STATE_SCALES = np.array([1e-4, 1.0, 1e6, 1e-3, 1e-2])
