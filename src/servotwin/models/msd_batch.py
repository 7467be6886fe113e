"""The two-input mass-spring-damper over many runs at once, each by its exact matrices.

States, inputs and outputs are those of msd.py: x [m], v [m/s]; y [m], dy [m/s], F [N].
Each run r has its own discrete matrices (Ad, B0, B1 and the kick Crel/M), held as
columns of one coefficient array G (COEFS x runs): runs lie side by side in memory, so
the inner loop, over the runs of a block at one time step, is what the compiler
vectorises. Blocks of BLOCK runs stay in the L1 cache and go to the cores in parallel.

What a run keeps: its samples every `stride` steps (trajectory), its final state, and
the metrics (METRICS), reduced as the run goes so that nothing per step is stored.
"""

import numpy as np
from numba import njit, prange

from .expm import expm

COEFS = 17  # Ad (4), B0 (2x3), B1 (2x3), kick
METRICS = ("final", "peak", "t_peak", "overshoot")
BLOCK = 256  # runs per block: 17 coefficients, 2 states and 4 extremes in 47 kB (L1)


@njit(cache=True, parallel=True)
def coefficients(M, Kass, Krel, Crel, Cass, dt):
    """G (COEFS x runs) from arrays of the coefficients, one value per run. The force
    input is taken as F = -FR, so the kernels read the load FR as the full models do.

    Every column of B is the velocity row e2 times (Krel, Crel, 1)/M, so one 4x4
    exponential per run, [[A dt, e2 dt, 0], [0, 0, 1], [0, 0, 0]], gives Ad and the
    first-order-hold responses G0, G1 to e2; B0 = G0 (Krel, Crel, -1)/M, likewise B1.
    """
    runs = M.shape[0]
    G = np.empty((COEFS, runs))
    for r in prange(runs):
        block = np.zeros((4, 4))
        block[0, 1] = dt
        block[1, 0] = -(Kass[r] + Krel[r]) / M[r] * dt
        block[1, 1] = -(Cass[r] + Crel[r]) / M[r] * dt
        block[1, 2] = dt
        block[2, 3] = 1.0
        e = expm(block)
        G[0, r], G[1, r], G[2, r], G[3, r] = e[0, 0], e[0, 1], e[1, 0], e[1, 1]
        gains = (Krel[r] / M[r], Crel[r] / M[r], -1.0 / M[r])
        for j in range(3):
            for row in range(2):
                g1 = e[row, 3]
                G[4 + 3 * row + j, r] = (e[row, 2] - g1) * gains[j]
                G[10 + 3 * row + j, r] = g1 * gains[j]
        G[16, r] = Crel[r] / M[r]
    return G


@njit(cache=True, parallel=True)
def run_parallel(G, h, u_right, u_left, stride, traj, final, metrics):
    """All runs, their blocks spread over the cores. u_* are (1 or runs, n+1, 3) arrays
    of (ComC, dComC, FR) as right and left limits; traj is (runs, samples, 2) or has no
    samples; final (runs, 2); metrics (runs, len(METRICS))."""
    runs = G.shape[1]
    size = 1 if u_right.shape[0] > 1 else BLOCK  # one command per run: a block per run
    for b in prange((runs + size - 1) // size):
        lo = np.int64(b) * size
        q = lo if size == 1 else 0
        _block(lo, min(runs, lo + size), G, h, u_right[q], u_left[q], stride, traj, final,
               metrics)


@njit(cache=True, nogil=True)
def run_serial(G, h, u_right, u_left, stride, traj, final, metrics):
    """As run_parallel on one thread, the GIL released: for a worker that runs tasks
    in threads of its own (Dask)."""
    runs = G.shape[1]
    size = 1 if u_right.shape[0] > 1 else BLOCK
    for b in range((runs + size - 1) // size):
        lo = b * size
        q = lo if size == 1 else 0
        _block(lo, min(runs, lo + size), G, h, u_right[q], u_left[q], stride, traj, final,
               metrics)


# "contract" lets a*b + c be one fused multiply-add (one rounding, not two): ~20% more
# run-steps per second here; no other fast-math liberty is taken.
@njit(cache=True, fastmath={"contract"})
def _block(lo, hi, G, h, ur, ul, stride, traj, final, metrics):
    """Runs lo..hi-1 on the inputs ur, ul ((n+1, 3) each), all at one step at a time."""
    m = hi - lo
    # The block's own contiguous copy: 17 short rows side by side in the L1 cache
    # rather than 17 strided streams (a ~3x faster inner loop).
    g = np.ascontiguousarray(G[:, lo:hi])
    n = ur.shape[0] - 1
    x = np.zeros(m)
    v = g[16] * (ur[0, 0] - ul[0, 0])
    top = np.zeros(m)
    bottom = np.zeros(m)
    peak = np.zeros(m)
    at = np.zeros(m)
    keep = traj.shape[1] > 0
    for k in range(n):
        if keep and k % stride == 0:
            for i in range(m):
                traj[lo + i, k // stride, 0] = x[i]
                traj[lo + i, k // stride, 1] = v[i]
        r0, r1, r2 = ur[k, 0], ur[k, 1], ur[k, 2]
        l0, l1, l2 = ul[k + 1, 0], ul[k + 1, 1], ul[k + 1, 2]
        jump = ur[k + 1, 0] - l0
        for i in range(m):
            top[i], bottom[i], peak[i], at[i] = _observe(k, x[i], top[i], bottom[i], peak[i],
                                                         at[i])
        for i in range(m):
            x[i], v[i] = advance(g, i, x[i], v[i], r0, r1, r2, l0, l1, l2, jump)
    if keep and n % stride == 0:
        for i in range(m):
            traj[lo + i, n // stride, 0] = x[i]
            traj[lo + i, n // stride, 1] = v[i]
    for i in range(m):
        top[i], bottom[i], peak[i], at[i] = _observe(n, x[i], top[i], bottom[i], peak[i], at[i])
    for i in range(m):
        final[lo + i, 0] = x[i]
        final[lo + i, 1] = v[i]
        metrics[lo + i, 0] = x[i]
        metrics[lo + i, 1] = peak[i]
        metrics[lo + i, 2] = at[i] * h
        metrics[lo + i, 3] = overshoot(x[i], top[i], bottom[i])


@njit(cache=True, inline="always", fastmath={"contract"})
def advance(g, i, x, v, r0, r1, r2, l0, l1, l2, jump):
    """One exact step of run i: x[k+1] = Ad x[k] + B0 u[k] + B1 u[k+1], then the kick
    of a jump of the wall at the new sample."""
    xn = (g[0, i] * x + g[1, i] * v + g[4, i] * r0 + g[5, i] * r1 + g[6, i] * r2
          + g[10, i] * l0 + g[11, i] * l1 + g[12, i] * l2)
    vn = (g[2, i] * x + g[3, i] * v + g[7, i] * r0 + g[8, i] * r1 + g[9, i] * r2
          + g[13, i] * l0 + g[14, i] * l1 + g[15, i] * l2 + g[16, i] * jump)
    return xn, vn


@njit(cache=True, inline="always")
def _observe(k, x, top, bottom, peak, at):
    """Sample k folded into a run's extremes; scalars in and out, branch-free, so that
    the loop over the runs vectorises."""
    bigger = abs(x) > abs(peak)
    return (max(top, x), min(bottom, x), x if bigger else peak,
            k if bigger else at)


@njit(cache=True, inline="always")
def overshoot(final, top, bottom):
    """How far the position went past its final value, as a fraction of it (0 when the
    final value is 0 or never passed)."""
    if final > 0.0:
        return max(top - final, 0.0) / final
    if final < 0.0:
        return max(final - bottom, 0.0) / -final
    return 0.0
