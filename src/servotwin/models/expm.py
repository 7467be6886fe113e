"""The matrix exponential of a small matrix, by the C core (core/expm.h).

The exact discretisations need exp of a small block: 8 x 8 for a single MSD's
first-order hold (msd.discretise), 4 x 4 per run in a batch (msd_batch.coefficients),
3 x 3 per step of the prognostics' model. scipy.linalg.expm gives it in ~20 us on an
idle machine but goes through multithreaded BLAS, which stalls for milliseconds when the
cores are busy; this one does not (both uses tested against scipy in tests/test_batch.py).
"""

import numpy as np

from .core import address, lib

LARGEST = 8  # core/expm.h ST_EXPM_MAX


def expm(X):
    """exp(X) of a square matrix of at most LARGEST rows: Taylor series of degree 18 on
    X / 2^s, |X / 2^s| <= 1/2, squared s times (truncation error below 1e-22 relative)."""
    X = np.ascontiguousarray(X, dtype=np.float64)
    n = X.shape[0]
    if X.shape != (n, n) or not 0 < n <= LARGEST:
        raise ValueError(f"expm takes a square matrix of 1 to {LARGEST} rows, not {X.shape}")
    E = np.empty((n, n))
    lib.st_expm(n, address(X), address(E))
    return E
