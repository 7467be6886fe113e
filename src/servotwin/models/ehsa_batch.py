"""The EHSA full model over many runs at once: one compiled call, the runs spread over
the cores.

States, inputs and outputs are those of ehsa.py; each run takes the same step
(`ehsa.step`), so a run in a batch gives what it gives alone. Per run r:
    P[r]      the parameter array (EHSA.to_array order)
    X0[r]     the initial state (XS, VS, PJ, XJ, DXJ)
    G[:, r]   the discrete matrices of its equivalent mass-spring-damper (msd_batch),
              stepped beside it on the same inputs for `max_diff`
Kept: every `stride`-th sample of the CHANNELS (when traj has samples), the channels at
t_end (final), the steps at each limit (counts) and the metrics, reduced as the run goes:
    final [m] XJ at t_end;  peak [m] the XJ of largest magnitude;  t_peak [s] its time;
    overshoot [-] past the final value, relative to it;  max_diff [m] max|XJ - x_eq|;
    max_rel_diff [-] max_diff / max|x_eq| (as compare.Comparison defines it).
"""

import numpy as np
from numba import njit, prange

from . import ehsa
from .msd_batch import overshoot

METRICS = ("final", "peak", "t_peak", "overshoot", "max_diff", "max_rel_diff")


@njit(cache=True)
def equivalent_coefficients(P):
    """(M, Kass, Krel, Crel, Cass) of each run's equivalent (paper eqs. 4-8 with the
    leakage factor, as equivalence.ehsa_to_msd) from parameter arrays P (runs x params)."""
    runs = P.shape[0]
    out = np.empty((5, runs))
    for r in range(runs):
        p = P[r]
        lam = 1.0 + p[ehsa.GP] * p[ehsa.CLK] / p[ehsa.GQ]
        gain = p[ehsa.GM] / p[ehsa.KSF] * p[ehsa.GP] * p[ehsa.AJ] / lam
        out[0, r] = p[ehsa.MJ]
        out[1, r] = p[ehsa.Kaer]
        out[2, r] = p[ehsa.GAP] * gain
        out[3, r] = p[ehsa.GAD] * gain
        out[4, r] = (p[ehsa.CJ] + p[ehsa.GP] / p[ehsa.GQ] * p[ehsa.AJ] ** 2 / lam
                     + p[ehsa.GAS] * gain)
    return out


@njit(cache=True, parallel=True)
def run_parallel(P, X0, G, h, u_right, u_mid, u_left, stride, traj, final, counts, metrics):
    """All runs, spread over the cores. u_* are (1 or runs, samples, 3) arrays of
    (ComC, dComC, FR): one command and load for all runs, or one each."""
    for r in prange(P.shape[0]):
        _one(np.int64(r), P, X0, G, h, u_right, u_mid, u_left, stride, traj, final, counts, metrics)


@njit(cache=True, nogil=True)
def run_serial(P, X0, G, h, u_right, u_mid, u_left, stride, traj, final, counts, metrics):
    """As run_parallel on one thread, the GIL released: for a worker that runs tasks
    in threads of its own (Dask)."""
    for r in range(P.shape[0]):
        _one(r, P, X0, G, h, u_right, u_mid, u_left, stride, traj, final, counts, metrics)


@njit(cache=True)
def _one(r, P, X0, G, h, u_right, u_mid, u_left, stride, traj, final, counts, metrics):
    q = 0 if u_right.shape[0] == 1 else r
    ur, um, ul = u_right[q], u_mid[q], u_left[q]
    K = ehsa.constants(P[r])
    cnt = counts[r]
    XS, VS, PJ, XJ, DXJ = X0[r, 0], X0[r, 1], X0[r, 2], X0[r, 3], X0[r, 4]
    borello = K[ehsa.K_FRICTION] != ehsa.KARNOPP and (K[ehsa.K_FSJ] > 0.0
                                                      or K[ehsa.K_FDJ] > 0.0)
    keep = traj.shape[1] > 0
    n = um.shape[0]
    x = XJ
    v = G[16, r] * (ur[0, 0] - ul[0, 0])
    top = bottom = peak = XJ
    at = 0
    diff = abs(XJ - x)
    scale = abs(x)
    for k in range(n):
        XS, VS, PJ, XJ1, DXJ1, r1, stuck = ehsa.step(XS, VS, PJ, XJ, DXJ, ur, um, ul, k, h,
                                                     K, borello)
        if keep and k % stride == 0:
            ehsa._record(traj[r], k // stride, ur[k, 0], XJ, r1[6], r1[7], r1[8], DXJ,
                         ur[k, 2])
        ehsa._count(cnt, K, r1, XJ, stuck)
        XJ, DXJ = XJ1, DXJ1
        x, v = _msd_step(G, r, x, v, ur, ul, k)
        top, bottom = max(top, XJ), min(bottom, XJ)
        if abs(XJ) > abs(peak):
            peak, at = XJ, k + 1
        diff = max(diff, abs(XJ - x))
        scale = max(scale, abs(x))
    a = ur[n]
    rn = ehsa._rates(XS, VS, PJ, XJ, DXJ, a[0], a[1], a[2], K, False, ehsa.sign(DXJ))
    if keep and n % stride == 0:
        ehsa._record(traj[r], n // stride, a[0], XJ, rn[6], rn[7], rn[8], DXJ, a[2])
    ehsa._record(final, r, a[0], XJ, rn[6], rn[7], rn[8], DXJ, a[2])
    m = metrics[r]
    m[0] = XJ
    m[1] = peak
    m[2] = at * h
    m[3] = overshoot(XJ, top, bottom)
    m[4] = diff
    m[5] = diff / scale if scale > 0.0 else diff


@njit(cache=True, inline="always")
def _msd_step(G, r, x, v, ur, ul, k):
    """Step k of the equivalent of run r (exact matrices, msd_batch's coefficients)."""
    xn = G[0, r] * x + G[1, r] * v
    vn = G[2, r] * x + G[3, r] * v
    for j in range(3):
        xn += G[4 + j, r] * ur[k, j] + G[10 + j, r] * ul[k + 1, j]
        vn += G[7 + j, r] * ur[k, j] + G[13 + j, r] * ul[k + 1, j]
    return xn, vn + G[16, r] * (ur[k + 1, 0] - ul[k + 1, 0])
