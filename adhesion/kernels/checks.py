"""The row loops' non-finite checks."""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from adhesion.kernels.cpu import INNER


@nb.njit(inline="always", cache=True)
def _not_finite(x):
    """Whether ``x`` is inf or nan (``inf - inf`` and ``nan - nan`` are nan), for the row loops'
    non-finite checks: they add these up as an integer count, a reduction that vectorizes
    without fastmath reassoc (a float sum of the values would need it)."""
    return x - x != 0.0


@nb.njit(**INNER)
def _first_nonfinite(tx, ty, tz, wx, wy, wz, base, i0, i1):
    """Flat index of the first node in base+i0..base+i1-1 with a non-finite new state, or -1."""
    nonfinite = 0
    ub = np.uint64(base)
    for i in range(i0, i1):
        n = ub + np.uint64(i)
        nonfinite += _not_finite((tx[n] + ty[n] + tz[n]) + (wx[n] + wy[n] + wz[n]))
    if nonfinite == 0:
        return -1
    for i in range(i0, i1):
        n = base + i
        if not math.isfinite(tx[n] + ty[n] + tz[n] + wx[n] + wy[n] + wz[n]):
            return n
    return -1
