"""EMA full nonlinear model (paper Fig. 8, DESIGN §2.3) as a compiled fixed-step kernel.

Drive and motor:
    Uc = GAP*Err + GAD*dErr/dt - GAS*DXJ                   controller demand [V]
    U  = sat(Uc + KI*(Uc/R - I), ±VSAT)                    drive voltage [V]
    L dI/dt = U - R*I - KE*wM,  |I| <= ISAT                saturating integrator
With KI = 0 the drive applies the demand (voltage drive). With KI > 0 an inner current
loop acts on the error between the demand current Uc/R (what Uc drives into the stalled
motor) and I; it keeps the stiffness GAP*GM/(R*TG) and divides the back-EMF damping by
(R + KI)/R. With L = 0 the current is algebraic: the root of the relation above with
dI/dt = 0, then limited to ISAT.

Mechanics at the output (positions in m, a rotor angle thetaM seen as XM = TG*thetaM):
    rigid (KT = inf):  (JM/TG² + MJ) dDXJ/dt = GM*I/TG - (CM/TG² + CJ)*DXJ - Kaer*XJ - FR - FF
                       (the paper's (JM + MJ*TG²) dwM/dt = TM - CM*wM - TG*(...) over TG)
    two-mass (KT finite, play BL):
        (JM/TG²) dVM/dt = GM*I/TG - (CM/TG²)*VM - FT
        MJ dDXJ/dt      = FT - CJ*DXJ - Kaer*XJ - FR - FF
        FT = contact force of KT, CT across the play BL on XM - XJ (components.backlash)

States (SI):
    I   [A]    motor current (unused with L = 0)
    XM  [m]    rotor position at the output, TG*thetaM (equal to XJ when rigid)
    VM  [m/s]  its rate, TG*wM (equal to DXJ when rigid)
    XJ  [m]    surface position
    DXJ [m/s]  surface rate
Inputs:
    ComC [m] position command, dComC [m/s] its rate, FR [N] external load
    (positive FR opposes positive XJ)
Outputs (one row per sample):
    ComC [m], Err [m] = ComC - XJ, U [V] motor terminal voltage (R*I + L*dI/dt + KE*wM:
    the drive's voltage, or less while the current limit holds I), I [A] motor current,
    wM [rad/s] motor speed, XM [m], XJ [m], DXJ [m/s], FR [N]

Each step is a classical Runge-Kutta 4 step with the nonlinearities inside it, as in
the EHSA kernel: the voltage limit as a saturation, the current limit as a saturating
integrator, the end stops as ideal stops, stick-slip friction by Karnopp's law inside the
rates or by the four-case (Borello) algorithm deciding at each step whether the surface
sticks.
"""

import math

import numpy as np
from numba import njit

from ..params.ema import EMA
from .components import backlash, clip, end_stop, gate, halt, hold, karnopp, sign
from .rk4 import rk4

CHANNELS = (("ComC", "m", "position command"), ("Err", "m", "position error ComC - XJ"),
            ("U", "V", "motor terminal voltage"), ("I", "A", "motor current"),
            ("wM", "rad/s", "motor speed"), ("XM", "m", "rotor position at the output"),
            ("XJ", "m", "surface position"), ("DXJ", "m/s", "surface rate"),
            ("FR", "N", "external load"))
STATES = ("I", "XM", "VM", "XJ", "DXJ")
# What the kernel counts, one step at a time, for the validity report; "backlash" is a
# step with the transmission inside its play (the surface not driven).
LIMITS = ("voltage", "current", "backlash", "end_stop", "sticking")

_i = {name: k for k, name in enumerate(EMA.names())}
GAP, GAD, GAS, VSAT, KI = (_i[n] for n in ("GAP", "GAD", "GAS", "VSAT", "KI"))
R, L, KE, GM, ISAT, JM, CM = (_i[n] for n in ("R", "L", "KE", "GM", "ISAT", "JM", "CM"))
TG, KT, CT, BL = (_i[n] for n in ("TG", "KT", "CT", "BL"))
MJ, CJ, Kaer, XJM, FSJ, FDJ, FRICTION, DV = (_i[n] for n in ("MJ", "CJ", "Kaer", "XJM", "FSJ",
                                                             "FDJ", "friction", "DV"))
KARNOPP = float(EMA.spec("friction").choices.index("karnopp"))  # as to_array codes it

# The kernels read these products and reciprocals of the parameters, computed once per
# run, so that the rates divide nowhere: a division sits on the step's critical path.
N_COEF = 10
C_ITG, C_FORCE, C_LOSS, C_IROTOR, C_IMASS, C_IMJ, C_IL, C_GAIN, C_IRKI, C_IR = range(N_COEF)


@njit(cache=True)
def coefficients(P):
    """The per-run constants of `_rates`, from the parameter array `P`."""
    C = np.empty(N_COEF)
    rotor = P[JM] / P[TG] ** 2  # rotor inertia seen at the output [kg]
    C[C_ITG] = 1.0 / P[TG]
    C[C_FORCE] = P[GM] / P[TG]  # motor force at the output per ampere [N/A]
    C[C_LOSS] = P[CM] / P[TG] ** 2  # rotor viscous loss seen at the output [N*s/m]
    C[C_IROTOR] = 1.0 / rotor if rotor > 0.0 else 0.0
    C[C_IMASS] = 1.0 / (rotor + P[MJ])
    C[C_IMJ] = 1.0 / P[MJ]
    C[C_IL] = 1.0 / P[L] if P[L] > 0.0 else 0.0
    C[C_GAIN] = 1.0 + P[KI] / P[R]  # drive voltage per volt of demand at zero current
    C[C_IRKI] = 1.0 / (P[R] + P[KI])
    C[C_IR] = 1.0 / P[R]
    return C


@njit(cache=True, inline="always")
def _drive(I, uc, wm, P, C):
    """(U before its limit, the terminal voltage U, I before its limit, I, dI/dt) for the
    demand `uc` [V] at motor speed `wm` [rad/s]. Both laws are evaluated and one is picked: a branch
    between them costs more than the few operations of the other."""
    emf = P[KE] * wm
    a = uc * C[C_GAIN]  # drive voltage at zero current [V]
    # L = 0: I = (U - emf)/R with U = sat(a - KI*I). The residual falls strictly with I,
    # so the unlimited root holds if its U is inside the limit, the root on it if not.
    i0 = (a - emf) * C[C_IRKI]
    u0_raw = a - P[KI] * i0
    u0 = clip(u0_raw, P[VSAT])
    i0 = i0 if u0 == u0_raw else (u0 - emf) * C[C_IR]
    i0_lim = clip(i0, P[ISAT])
    # L > 0: L dI/dt = U - R*I - emf, |I| <= ISAT as a saturating integrator.
    i = clip(I, P[ISAT])
    u_raw = a - P[KI] * i
    u = clip(u_raw, P[VSAT])
    free = (u - P[R] * i - emf) * C[C_IL]
    dI = gate(i, free, P[ISAT])
    # What reaches the motor's terminals: the drive's voltage while the current follows
    # it, R*I + KE*wM while the current limit holds I (the drive then gives no more).
    if P[L] == 0.0:
        return u0_raw, u0 if i0_lim == i0 else P[R] * i0_lim + emf, i0, i0_lim, 0.0
    return u_raw, u if dI == free else P[R] * i + emf, I, i, dI


@njit(cache=True)
def rates(I, XM, VM, XJ, DXJ, comc, dcomc, fr, P, stuck, fdir):
    """Time derivatives of the states, and the algebraic signals (U before and after its
    limit, I before and after its limit, active force on the surface)."""
    return _rates(I, XM, VM, XJ, DXJ, comc, dcomc, fr, P, coefficients(P), stuck, fdir)


@njit(cache=True, inline="always")
def _rates(I, XM, VM, XJ, DXJ, comc, dcomc, fr, P, C, stuck, fdir):
    """`rates` with the per-run coefficients `C` given."""
    rigid = P[KT] == math.inf
    vm = DXJ if rigid else VM
    uc = P[GAP] * (comc - XJ) + P[GAD] * (dcomc - DXJ) - P[GAS] * DXJ
    u_raw, u, i_raw, i, dI = _drive(I, uc, vm * C[C_ITG], P, C)
    force = C[C_FORCE] * i
    if rigid:
        # The rotor rides on the surface: XM, VM follow XJ, DXJ.
        active = force - (C[C_LOSS] + P[CJ]) * DXJ - P[Kaer] * XJ - fr
        imass = C[C_IMASS]
        dVM = 0.0
    else:
        ft = backlash(XM - XJ, VM - DXJ, 0.5 * P[BL], P[KT], P[CT])
        active = ft - P[CJ] * DXJ - P[Kaer] * XJ - fr
        imass = C[C_IMJ]
        dVM = (force - C[C_LOSS] * VM - ft) * C[C_IROTOR]
    if stuck:
        return dI, vm, dVM, 0.0, 0.0, u_raw, u, i_raw, i, active
    if P[FRICTION] == KARNOPP:
        ff = karnopp(active, DXJ, P[FSJ], P[FDJ], P[DV])
    else:
        ff = P[FDJ] * fdir
    acc = (active - ff) * imass
    return dI, vm, acc if rigid else dVM, DXJ, acc, u_raw, u, i_raw, i, active


@njit(cache=True)
def _record(out, row, C, comc, XM, VM, XJ, DXJ, u, i, fr):
    out[row, 0] = comc
    out[row, 1] = comc - XJ
    out[row, 2] = u
    out[row, 3] = i
    out[row, 4] = VM * C[C_ITG]
    out[row, 5] = XM
    out[row, 6] = XJ
    out[row, 7] = DXJ
    out[row, 8] = fr


@njit(cache=True)
def _count(counts, P, r, XM, XJ, DXJ, stuck):
    if abs(r[5]) > P[VSAT]:
        counts[0] += 1
    if abs(r[7]) >= P[ISAT]:
        counts[1] += 1
    if P[BL] > 0.0 and abs(XM - XJ) < 0.5 * P[BL]:
        counts[2] += 1
    if abs(XJ) >= P[XJM]:
        counts[3] += 1
    if P[FSJ] > 0.0 and (stuck or (P[FRICTION] == KARNOPP and abs(DXJ) < P[DV]
                                   and abs(r[9]) <= P[FSJ])):
        counts[4] += 1


@njit(cache=True)
def run(P, x0, h, u_right, u_mid, u_left, stride, out, counts):
    """Integrate from state `x0` over len(u_mid) steps of `h`; the inputs (ComC, dComC,
    FR) are sampled at each step's start (right limit), middle and end (left limit).
    Every `stride`-th sample goes to `out`; `counts` gets the steps at each limit."""
    C = coefficients(P)
    I, XM, VM, XJ, DXJ = x0[0], x0[1], x0[2], x0[3], x0[4]
    borello = P[FRICTION] != KARNOPP and (P[FSJ] > 0.0 or P[FDJ] > 0.0)
    n = u_mid.shape[0]
    row = 0
    for k in range(n):
        I, VM, DXJ = kick(I, VM, DXJ, u_right[k, 0] - u_left[k, 0], P, C)
        I1, XM1, VM1, XJ1, DXJ1, r1, stuck = step(I, XM, VM, XJ, DXJ, u_right,
                                                  u_mid, u_left, k, h, P, C, borello)
        if k == row * stride:  # no division per step
            _record(out, row, C, u_right[k, 0], XM, VM, XJ, DXJ, r1[6], r1[8],
                    u_right[k, 2])
            row += 1
        _count(counts, P, r1, XM, XJ, DXJ, stuck)
        I, XM, VM, XJ, DXJ = I1, XM1, VM1, XJ1, DXJ1
    # The final state goes back into x0 so that a run can continue in segments.
    x0[0], x0[1], x0[2], x0[3], x0[4] = I, XM, VM, XJ, DXJ
    if n % stride == 0:
        a = u_right[n]
        r = _rates(I, XM, VM, XJ, DXJ, a[0], a[1], a[2], P, C, False, sign(DXJ))
        _record(out, n // stride, C, a[0], XM, VM, XJ, DXJ, r[6], r[8], a[2])


@njit(cache=True, inline="always")
def _rates_at(x, u, PC, stuck, fdir):
    """`_rates` of the state and input tuples, `PC` = (P, C), as `rk4` calls it."""
    return _rates(x[0], x[1], x[2], x[3], x[4], u[0], u[1], u[2], PC[0], PC[1], stuck, fdir)


@njit(cache=True, inline="always")
def kick(I, VM, DXJ, jump, P, C):
    """The states just after a jump `jump` [m] of the command: the derivative term
    GAD·dErr/dt carries the impulse GAD·jump [V·s] (as the mass-spring-damper's damper
    Crel does) into the drive, which moves the first integrator it reaches: the current
    (L > 0) or, with L = 0, the motion. A finite VSAT passes none of it, nor, with L = 0,
    a finite ISAT."""
    if jump == 0.0 or P[GAD] == 0.0 or P[VSAT] != math.inf:
        return I, VM, DXJ
    volts = C[C_GAIN] * P[GAD] * jump  # the drive's impulse at zero current [V·s]
    if P[L] > 0.0:
        return clip(I + volts * C[C_IL], P[ISAT]), VM, DXJ
    if P[ISAT] != math.inf:
        return I, VM, DXJ
    push = C[C_FORCE] * volts * C[C_IRKI]  # the motor's force impulse at the output [N·s]
    if P[KT] == math.inf:
        return I, VM + push * C[C_IMASS], DXJ + push * C[C_IMASS]
    return I, VM + push * C[C_IROTOR], DXJ


@njit(cache=True, inline="always")
def step(I, XM, VM, XJ, DXJ, u_right, u_mid, u_left, k, h, P, C, borello):
    """Step k: one Runge-Kutta 4 step of `h` from the states, the inputs taken at its
    start, middle and end, then the limits and stops. Returns the new states, the rates
    at the start (what a record of sample k shows) and whether the surface stuck."""
    x, r1, stuck, fdir = rk4(_rates_at, (I, XM, VM, XJ, DXJ), u_right, u_mid, u_left, k, h,
                             (P, C), borello, P[FSJ])
    I, XM, VM, XJ, DXJ = x
    I = clip(I, P[ISAT])
    XJ, DXJ = end_stop(XJ, DXJ, P[XJM])
    if borello:
        DXJ = halt(DXJ, fdir)
    elif P[FRICTION] == KARNOPP:
        DXJ = hold(DXJ, r1[9], P[FSJ], P[DV])
    if P[KT] == math.inf:
        XM, VM = XJ, DXJ  # rigid: the rotor is where the surface is
    return I, XM, VM, XJ, DXJ, r1, stuck


def initial_state(p, XJ=0.0):
    """Rest at XJ: no current, rotor at the middle of the play, no motion."""
    return np.array([0.0, XJ, 0.0, XJ, 0.0])


# Typical sizes of the states, for a well-conditioned numerical Jacobian.
STATE_SCALES = np.array([10.0, 1e-3, 1e-2, 1e-3, 1e-2])
