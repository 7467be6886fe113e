"""One run of an EMA batch (batches.py spreads the runs over the cores): ema.step from
X0[r] (I, XM, VM, XJ, DXJ) with the parameters P[r] (EMA.to_array order), its
equivalent beside it; what it keeps is what ehsa_batch's run keeps, for ema.CHANNELS
and ema.LIMITS. A run in a batch gives what it gives alone.
"""

from numba import njit

from . import ema, full_batch


@njit(cache=True)
def one(r, P, X0, G, h, u_right, u_mid, u_left, stride, traj, final, counts, metrics):
    ur, um, ul, x, v, s = full_batch.start(G, r, X0, u_right, u_mid, u_left)
    p = P[r]
    C = ema.coefficients(p)
    borello = p[ema.FRICTION] != ema.KARNOPP and (p[ema.FSJ] > 0.0 or p[ema.FDJ] > 0.0)
    I, XM, VM, XJ, DXJ = X0[r, 0], X0[r, 1], X0[r, 2], X0[r, 3], X0[r, 4]
    row, rows, n = 0, traj.shape[1], um.shape[0]
    for k in range(n):
        I, VM, DXJ = ema.kick(I, VM, DXJ, ur[k, 0] - ul[k, 0], p, C)
        I, XM1, VM1, XJ1, DXJ1, r1, stuck = ema.step(I, XM, VM, XJ, DXJ, ur, um, ul, k, h,
                                                     p, C, borello)
        if row < rows and k == row * stride:  # no division per step
            ema._record(traj[r], row, C, ur[k, 0], XM, VM, XJ, DXJ, r1[6], r1[8], ur[k, 2])
            row += 1
        ema._count(counts[r], p, r1, XM, XJ, DXJ, stuck)
        XM, VM, XJ, DXJ = XM1, VM1, XJ1, DXJ1
        x, v, s = full_batch.advance(G, r, x, v, ur, ul, k, XJ, s)
    a = ur[n]
    rn = ema._rates(I, XM, VM, XJ, DXJ, a[0], a[1], a[2], p, C, False, ema.sign(DXJ))
    if row < rows:
        ema._record(traj[r], row, C, a[0], XM, VM, XJ, DXJ, rn[6], rn[8], a[2])
    ema._record(final, r, C, a[0], XM, VM, XJ, DXJ, rn[6], rn[8], a[2])
    full_batch.finish(metrics[r], s, XJ, h)
