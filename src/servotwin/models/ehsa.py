"""EHSA full nonlinear model (paper Fig. 4, DESIGN §2.2, §7.2), stepped by the C core
(core/ehsa.h, which documents the equations, parameters and options).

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
the end stops act as ideal stops; stick-slip friction by Karnopp's law inside the rates
or by the four-case (Borello) algorithm deciding at each step whether the surface sticks.
"""

import numpy as np

from ..params.ehsa import EHSA
from . import full
from .core import check_layout, lib

CHANNELS = (("ComC", "m", "position command"), ("Err", "m", "position error ComC - XJ"),
            ("Cor", "A", "servovalve current"), ("XS", "m", "spool position"),
            ("PJ", "Pa", "differential pressure"), ("XJ", "m", "surface position"),
            ("DXJ", "m/s", "surface rate"), ("FR", "N", "external load"))
STATES = ("XS", "VS", "PJ", "XJ", "DXJ")
# What the kernel counts, one step at a time, for the validity report.
LIMITS = ("current", "spool", "pressure", "end_stop", "sticking")
# The signals `rates` gives after the five rates, the active force last.
SIGNALS = ("Cor_raw", "Cor", "XS", "PJ", "Pstar", "active")

check_layout("ehsa", EHSA)


def rates(XS, VS, PJ, XJ, DXJ, comc, dcomc, fr, P, stuck, fdir):
    """Time derivatives of the states, and the algebraic signals (Cor before and after
    its limit, effective XS, PJ, P* before its limit, active force on the piston)."""
    return full.rates(lib.st_ehsa_rates, (XS, VS, PJ, XJ, DXJ), (comc, dcomc, fr), P, stuck,
                      fdir, len(SIGNALS))


def run(P, x0, h, u_right, u_mid, u_left, stride, out, counts):
    """Integrate from state `x0` over len(u_mid) steps of `h`; the inputs (ComC, dComC,
    FR) are sampled at each step's start (right limit), middle and end (left limit).
    Every `stride`-th sample goes to `out`; `counts` gets the steps at each limit; the
    final state goes back into `x0`, so that a run can continue in segments."""
    full.run(lib.st_ehsa_run, P, x0, h, u_right, u_mid, u_left, stride, out, counts,
             len(CHANNELS), len(LIMITS))


def initial_state(p, XJ=0.0):
    """Rest at XJ: spool centred, no pressure, no motion."""
    return np.array([0.0, 0.0, 0.0, XJ, 0.0])


# Typical sizes of the states, for a well-conditioned numerical Jacobian.
STATE_SCALES = np.array([1e-4, 1.0, 1e6, 1e-3, 1e-2])
