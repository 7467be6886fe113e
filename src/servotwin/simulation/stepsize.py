"""The step-size guard of the fixed-step (Runge-Kutta 4) kernels.

The fastest modes are the eigenvalues of the model linearised about rest. The guard
judges the integrator, not the servo: a step is unstable when RK4 cannot follow a mode
as fast as one of them, i.e. when its amplification |R(h·λ)| exceeds 1 on a decaying
mode or on the decaying mirror -|Re λ| + i·Im λ of a growing one: refused. A servo whose
linear loop grows (Re λ > 0) is simulated; it gets an UnstableLoopWarning saying its
response is the motion its limits bound (a limit cycle), not a settling one. A step
with h·|λ| above ACCURATE is stable but loses accuracy on that mode: a warning, with the
step that would be accurate.
"""

import warnings

import numpy as np

from ..errors import StepSizeError

ACCURATE = 0.5  # h·|λ| up to which RK4's error on a mode stays below ~1e-3 per step


class StepSizeWarning(UserWarning):
    """The time step is stable but coarse for the model's fastest mode."""


class UnstableLoopWarning(UserWarning):
    """The servo's loop linearised at rest is unstable: only its limits bound the motion."""


def amplification(z):
    """RK4's growth factor per step for the mode exp(λt), z = h·λ."""
    return 1.0 + z + z**2 / 2.0 + z**3 / 6.0 + z**4 / 24.0


def jacobian(rates, x0, scales, eps=1e-6):
    """Central-difference Jacobian of `rates(x)` at `x0`, each variable stepped by eps
    times its typical size (or its own size, when larger) so that all columns are
    equally well conditioned."""
    x0 = np.asarray(x0, dtype=float)
    cols = []
    for j in range(len(x0)):
        dx = np.zeros(len(x0))
        dx[j] = eps * max(scales[j], abs(x0[j]))
        cols.append((np.asarray(rates(x0 + dx)) - np.asarray(rates(x0 - dx))) / (2 * dx[j]))
    return np.column_stack(cols)


def check(eigenvalues, dt, model):
    """Refuse an unstable `dt`, warn on an inaccurate one; return the fastest |λ|."""
    lam = np.asarray(eigenvalues, dtype=complex)
    fastest = float(np.max(np.abs(lam))) if lam.size else 0.0
    if fastest == 0.0:
        return fastest
    suggested = ACCURATE / fastest
    # A growing mode is judged by its decaying mirror: RK4 follows exp(λt) as well as
    # it follows exp(-|Re λ|t + i Im λ t), and needs no more than that.
    judged = np.where(lam.real > 0.0, -lam.real + 1j * lam.imag, lam)
    with np.errstate(over="ignore", invalid="ignore"):
        amp = np.abs(amplification(dt * judged))
    # not (<=): an amplification that overflows to NaN (TSV = 1e-300 s) is unstable too.
    if not np.all(amp <= 1.0 + 1e-12):
        raise StepSizeError(
            f"dt = {dt:g} s is unstable for the {model} model: its fastest mode is "
            f"{fastest:.4g} rad/s; use dt <= {suggested:.3g} s"
        )
    growing = lam[lam.real > 1e-9 * fastest]
    if growing.size:
        worst = growing[np.argmax(growing.real)]
        warnings.warn(
            f"the {model} loop linearised at rest is unstable (a mode grows at "
            f"{worst.real:.4g} 1/s, {abs(worst.imag) / (2 * np.pi):.4g} Hz): the run shows the "
            "motion its limits bound (a limit cycle), not a settling response",
            UnstableLoopWarning, stacklevel=3)
    if dt * fastest > ACCURATE:
        warnings.warn(
            f"dt = {dt:g} s is coarse for the {model} model's fastest mode "
            f"({fastest:.4g} rad/s); dt <= {suggested:.3g} s keeps it accurate",
            StepSizeWarning, stacklevel=3)
    return fastest
