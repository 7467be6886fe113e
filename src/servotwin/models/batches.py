"""The full models' batch kernels behind one entry: all runs of a batch of either model
in one compiled call, spread over the cores or on one thread.

`model` picks the per-run driver: EHSA (ehsa_batch.one) or EMA (ema_batch.one); the
arguments are theirs (P, X0, G, h, the inputs, stride and the outputs traj, final,
counts, metrics). u_* are (1 or runs, samples, 3) arrays of (ComC, dComC, FR): one
command and load for all runs, or one each.
"""

import numpy as np
from numba import njit, prange

from . import ehsa_batch, ema_batch

EHSA, EMA = 0, 1


@njit(cache=True, parallel=True)
def run_parallel(model, P, X0, G, h, u_right, u_mid, u_left, stride, traj, final, counts,
                 metrics):
    """All runs, spread over the cores."""
    for r in prange(P.shape[0]):
        _one(model, np.int64(r), P, X0, G, h, u_right, u_mid, u_left, stride, traj, final,
             counts, metrics)


@njit(cache=True, nogil=True)
def run_serial(model, P, X0, G, h, u_right, u_mid, u_left, stride, traj, final, counts,
               metrics):
    """As run_parallel on one thread, the GIL released: for a worker that runs tasks
    in threads of its own (Dask)."""
    for r in range(P.shape[0]):
        _one(model, r, P, X0, G, h, u_right, u_mid, u_left, stride, traj, final, counts,
             metrics)


@njit(cache=True, inline="always")
def _one(model, r, P, X0, G, h, u_right, u_mid, u_left, stride, traj, final, counts,
         metrics):
    if model == EMA:
        ema_batch.one(r, P, X0, G, h, u_right, u_mid, u_left, stride, traj, final, counts,
                      metrics)
    else:
        ehsa_batch.one(r, P, X0, G, h, u_right, u_mid, u_left, stride, traj, final, counts,
                       metrics)
