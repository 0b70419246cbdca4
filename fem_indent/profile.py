"""The contact radius of an FE surface profile, read between its nodes (the fit and compare both
read it)."""

from __future__ import annotations

import numpy as np


def edge_radius(x: np.ndarray, p: np.ndarray) -> float:
    """Contact radius (mm) of a surface profile, node positions x (mm, increasing) and contact
    pressure p (MPa, > 0 compressive): p^2 extrapolated linearly in x^2 from the two outermost
    loaded nodes to zero (exact for a Hertzian edge, p ~ sqrt(a^2 - r^2)), kept between the
    outermost loaded node and the next one out; 0 without contact."""
    on = np.flatnonzero(p > 0)
    if on.size == 0:
        return 0.0
    i = int(on.max())
    if i + 1 >= x.size or i == 0:
        return float(x[i])
    r1, r2, p1, p2 = x[i - 1], x[i], p[i - 1], p[i]
    a2 = r2**2 + p2**2 * (r2**2 - r1**2) / (p1**2 - p2**2) if p1 > p2 else x[i + 1] ** 2
    return float(np.clip(np.sqrt(a2), x[i], x[i + 1]))
