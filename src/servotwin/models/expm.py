"""The matrix exponential of a small matrix, compiled.

The exact discretisations need exp of a small block: 8 x 8 for a single MSD's
first-order hold (msd.discretise), 4 x 4 per run in a batch (msd_batch.coefficients).
scipy.linalg.expm gives it in ~20 us on an idle machine but goes through multithreaded
BLAS, which stalls for milliseconds when the cores are busy; this one does not (both
uses tested against scipy in tests/test_batch.py).
"""

import numpy as np
from numba import njit


@njit(cache=True)
def expm(X):
    """exp(X) of a small matrix: Taylor series of degree 18 on X / 2^s, |X / 2^s| <= 1/2,
    squared s times (truncation error below 1e-22 relative)."""
    n = X.shape[0]
    norm = 0.0
    for i in range(n):
        norm = max(norm, np.sum(np.abs(X[i])))
    s = max(0, int(np.ceil(np.log2(norm / 0.5)))) if norm > 0.5 else 0
    Y = X / 2.0 ** s
    E = np.eye(n) + Y
    term = Y.copy()
    for j in range(2, 19):
        term = _matmul(term, Y) / j
        E += term
    for _ in range(s):
        E = _matmul(E, E)
    return E


@njit(cache=True, inline="always")
def _matmul(a, b):
    n = a.shape[0]
    c = np.zeros((n, n))
    for i in range(n):
        for k in range(n):
            for j in range(n):
                c[i, j] += a[i, k] * b[k, j]
    return c
