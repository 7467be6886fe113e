"""What the full models' batch kernels share: each run's equivalent mass-spring-damper
stepped beside it on the same inputs, and the metrics reduced as the run goes, so that
a run keeps a few numbers and nothing per step.

The equivalent of run r steps by its exact matrices, the columns G[:, r] of
msd_batch.coefficients, from the full model's XJ at rest. The metrics (METRICS):
    final [m] XJ at t_end;  peak [m] the XJ of largest magnitude;  t_peak [s] its time;
    overshoot [-] past the final value, relative to it;  max_diff [m] max|XJ - x_eq|;
    max_rel_diff [-] max_diff / max|x_eq| (as compare.Comparison defines it).
"""

from numba import njit

from . import msd_batch
from .msd_batch import overshoot

METRICS = ("final", "peak", "t_peak", "overshoot", "max_diff", "max_rel_diff")


@njit(cache=True, inline="always")
def start(G, r, X0, u_right, u_mid, u_left):
    """Run r's inputs (its own, or the batch's one command and load), its equivalent's
    state (x, v) at rest at the full model's XJ (X0[r, 3]) with the kick of a command
    that jumps at t = 0, and the tracked extremes (top, bottom, peak, its step,
    max|XJ - x|, max|x|)."""
    q = 0 if u_right.shape[0] == 1 else r
    ur, um, ul = u_right[q], u_mid[q], u_left[q]
    XJ = X0[r, 3]
    v = G[16, r] * (ur[0, 0] - ul[0, 0])
    return ur, um, ul, XJ, v, (XJ, XJ, XJ, 0, 0.0, abs(XJ))


@njit(cache=True, inline="always")
def advance(G, r, x, v, ur, ul, k, XJ, s):
    """Step k of the equivalent of run r, then sample k + 1 of the full model's XJ and
    of the equivalent's x folded into the extremes `s`."""
    xn, vn = msd_batch.advance(G, r, x, v, ur[k, 0], ur[k, 1], ur[k, 2], ul[k + 1, 0],
                               ul[k + 1, 1], ul[k + 1, 2], ur[k + 1, 0] - ul[k + 1, 0])
    top, bottom, peak, at, diff, scale = s
    if abs(XJ) > abs(peak):
        peak, at = XJ, k + 1
    return xn, vn, (max(top, XJ), min(bottom, XJ), peak, at, max(diff, abs(XJ - xn)),
                    max(scale, abs(xn)))


@njit(cache=True)
def finish(m, s, XJ, h):
    """The metrics of a run into its row `m`, from its final XJ and extremes `s`."""
    top, bottom, peak, at, diff, scale = s
    m[0] = XJ
    m[1] = peak
    m[2] = at * h
    m[3] = overshoot(XJ, top, bottom)
    m[4] = diff
    m[5] = diff / scale if scale > 0.0 else diff
