"""EMA full nonlinear model (paper Fig. 8, DESIGN §2.3) stepped by the C core
(core/ema.h).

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
    ComC [m], Err [m] = ComC - XJ, U [V] drive voltage, I [A] motor current,
    wM [rad/s] motor speed, XM [m], XJ [m], DXJ [m/s], FR [N]

Each step is a classical Runge-Kutta 4 step with the nonlinearities inside it, as in
the EHSA kernel: the voltage limit as a saturation, the current limit as a saturating
integrator, the end stops as ideal stops, stick-slip friction by Karnopp's law inside the
rates or by the four-case (Borello) algorithm deciding at each step whether the surface
sticks.
"""

import numpy as np

from ..params.ema import EMA
from . import full
from .core import check_layout, lib

CHANNELS = (("ComC", "m", "position command"), ("Err", "m", "position error ComC - XJ"),
            ("U", "V", "drive voltage"), ("I", "A", "motor current"),
            ("wM", "rad/s", "motor speed"), ("XM", "m", "rotor position at the output"),
            ("XJ", "m", "surface position"), ("DXJ", "m/s", "surface rate"),
            ("FR", "N", "external load"))
STATES = ("I", "XM", "VM", "XJ", "DXJ")
# What the kernel counts, one step at a time, for the validity report; "backlash" is a
# step with the transmission inside its play (the surface not driven).
LIMITS = ("voltage", "current", "backlash", "end_stop", "sticking")
# The signals `rates` gives after the five rates, the active force last.
SIGNALS = ("U_raw", "U", "I_raw", "I", "active")

check_layout("ema", EMA)


def rates(I, XM, VM, XJ, DXJ, comc, dcomc, fr, P, stuck, fdir):
    """Time derivatives of the states, and the algebraic signals (U before and after its
    limit, I before and after its limit, active force on the surface)."""
    return full.rates(lib.st_ema_rates, (I, XM, VM, XJ, DXJ), (comc, dcomc, fr), P, stuck,
                      fdir, len(SIGNALS))


def run(P, x0, h, u_right, u_mid, u_left, stride, out, counts):
    """Integrate from state `x0` over len(u_mid) steps of `h`; the inputs (ComC, dComC,
    FR) are sampled at each step's start (right limit), middle and end (left limit).
    Every `stride`-th sample goes to `out`; `counts` gets the steps at each limit; the
    final state goes back into `x0`, so that a run can continue in segments."""
    full.run(lib.st_ema_run, P, x0, h, u_right, u_mid, u_left, stride, out, counts,
             len(CHANNELS), len(LIMITS))


def initial_state(p, XJ=0.0):
    """Rest at XJ: no current, rotor at the middle of the play, no motion."""
    return np.array([0.0, XJ, 0.0, XJ, 0.0])


# Typical sizes of the states, for a well-conditioned numerical Jacobian.
STATE_SCALES = np.array([10.0, 1e-3, 1e-2, 1e-3, 1e-2])
