"""The calls into the C core that the full models (ehsa.py, ema.py) share: their rates
at one state, and one run over sampled inputs."""

import numpy as np

from .core import ACTIVE, SLOTS, address


def rates(kernel, x, u, P, stuck, fdir, signals):
    """The tuple of the five rates, the `signals` - 1 algebraic signals after them and
    the active force, from the core's `kernel` (st_*_rates)."""
    P = np.ascontiguousarray(P, dtype=float)
    x = np.array(x, dtype=float)
    u = np.array(u, dtype=float)
    r = np.empty(SLOTS)
    kernel(address(P), address(x), address(u), bool(stuck), float(fdir), address(r))
    return (*r[:4 + signals].tolist(), float(r[ACTIVE]))


def run(kernel, P, x0, h, u_right, u_mid, u_left, stride, out, counts, channels, limits):
    """One run by the core's `kernel` (st_*_run): the arrays as the models' `run` takes
    them, `x0` float64 (written back), `out` (rows x `channels`) and `counts` (int64,
    `limits` of them) filled in place."""
    n = u_mid.shape[0]
    if not (u_right.shape == u_left.shape == (n + 1, 3) and u_mid.shape == (n, 3)):
        raise ValueError(f"inputs of {n + 1}, {n}, {n + 1} rows of 3 expected, not "
                         f"{u_right.shape}, {u_mid.shape}, {u_left.shape}")
    if out.ndim != 2 or out.shape[0] < n // stride + 1 or out.shape[1] != channels \
            or counts.shape != (limits,) or x0.shape != (5,):
        raise ValueError(f"out needs {n // stride + 1} rows of {channels}, counts {limits} "
                         "entries and x0 5 states")
    kernel(address(np.ascontiguousarray(P, dtype=float)), address(x0), float(h), n,
           address(np.ascontiguousarray(u_right)), address(np.ascontiguousarray(u_mid)),
           address(np.ascontiguousarray(u_left)), int(stride), address(out),
           address(counts, np.int64))
