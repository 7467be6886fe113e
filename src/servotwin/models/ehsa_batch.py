"""One run of an EHSA batch (batches.py spreads the runs over the cores).

States, inputs and outputs are those of ehsa.py; each run takes the same step
(`ehsa.step`), so a run in a batch gives what it gives alone. Per run r:
    P[r]      the parameter array (EHSA.to_array order)
    X0[r]     the initial state (XS, VS, PJ, XJ, DXJ)
    G[:, r]   the discrete matrices of its equivalent mass-spring-damper (msd_batch),
              stepped beside it on the same inputs for `max_diff` (full_batch)
Kept: every `stride`-th sample of the CHANNELS (when traj has samples), the channels at
t_end (final), the steps at each limit (counts) and full_batch.METRICS.
"""

from numba import njit

from . import ehsa, full_batch


@njit(cache=True)
def one(r, P, X0, G, h, u_right, u_mid, u_left, stride, traj, final, counts, metrics):
    ur, um, ul, x, v, s = full_batch.start(G, r, X0, u_right, u_mid, u_left)
    K = ehsa.constants(P[r])
    borello = K[ehsa.K_FRICTION] != ehsa.KARNOPP and (K[ehsa.K_FSJ] > 0.0
                                                      or K[ehsa.K_FDJ] > 0.0)
    XS, VS, PJ, XJ, DXJ = X0[r, 0], X0[r, 1], X0[r, 2], X0[r, 3], X0[r, 4]
    row, rows, n = 0, traj.shape[1], um.shape[0]
    for k in range(n):
        XS, VS, PJ, DXJ = ehsa.kick(XS, VS, PJ, DXJ, ur[k, 0] - ul[k, 0], K)
        XS, VS, PJ, XJ1, DXJ1, r1, stuck = ehsa.step(XS, VS, PJ, XJ, DXJ, ur, um, ul, k, h,
                                                     K, borello)
        if row < rows and k == row * stride:  # no division per step
            ehsa._record(traj[r], row, ur[k, 0], XJ, r1[6], r1[7], r1[8], DXJ, ur[k, 2])
            row += 1
        ehsa._count(counts[r], K, r1, XJ, stuck)
        XJ, DXJ = XJ1, DXJ1
        x, v, s = full_batch.advance(G, r, x, v, ur, ul, k, XJ, s)
    a = ur[n]
    rn = ehsa._rates(XS, VS, PJ, XJ, DXJ, a[0], a[1], a[2], K, False, ehsa.sign(DXJ))
    if row < rows:
        ehsa._record(traj[r], row, a[0], XJ, rn[6], rn[7], rn[8], DXJ, a[2])
    ehsa._record(final, r, a[0], XJ, rn[6], rn[7], rn[8], DXJ, a[2])
    full_batch.finish(metrics[r], s, XJ, h)
