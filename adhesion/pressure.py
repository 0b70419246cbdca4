"""The surface pressure field of a lattice run and its profile about the indenter: pure functions
over arrays (the snapshot fields of ``snapshots.npz``), for the lattice's own checks and for the
comparison with the FE (``compare``).

Units and signs (lattice units, a = k1 = 1): ``pz`` is each surface node's normal (z) force on
the ball over its area a^2, in k1/a, compressive > 0 (the node pushes the ball up); the snapshot
writes it (``adhesion.simulate.snapshot``), and ``sum(pz) a^2`` over the modelled surface times
its mirror images is the time series' FN. Positions are in a: surface node (i, j) of a snapshot
rests at x = i, y = j (the lattice's rest positions; the ball's centre ``ball_xyz`` is in the
same frame). For the sphere the profile is p(r), r the distance from the ball's axis (the
vertical through its centre); for the cylinder along y (``ball.shape = 'cylinder'``) it is p(x),
x the distance from the axis' trace along x, averaged over the rows.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike


def pressure_from_force(fz: ArrayLike, a: float = 1.0) -> np.ndarray:
    """The pressure pz = fz / a^2 (k1/a) of nodal normal forces fz (k1 a; > 0 compressive)."""
    return np.asarray(fz, dtype=float) / (a * a)


def total_force(pz: ArrayLike, a: float = 1.0, images: int = 1) -> float:
    """The normal force sum(pz) a^2 of a field over the modelled surface, times ``images`` (the
    mirror images that make the whole lattice, 1, 2 or 4): FN of the whole lattice (k1 a)."""
    return float(np.sum(np.asarray(pz, dtype=float))) * a * a * images


def axis_distance(
    shape: str, nx: int, ny: int, centre: tuple[float, float], positions: tuple[ArrayLike, ArrayLike] | None = None
) -> np.ndarray:
    """The (ny, nx) distance (a) of every surface node from the indenter's axis.

    shape: 'sphere' (r = |(x, y) - (X, Y)|, the distance from the vertical through the centre) or
    'cylinder' (|x - X|, the distance from the axis along y). centre = (X, Y) of the ball (a).
    positions: (x, y) of the nodes, each (ny, nx), e.g. rest plus ux, uy; None: the rest
    positions x = i, y = j.
    """
    if positions is None:
        y, x = np.mgrid[0:ny, 0:nx].astype(float)
    else:
        x, y = (np.asarray(p, dtype=float) for p in positions)
    X, Y = (float(c) for c in centre)
    if shape == "cylinder":
        return np.abs(x - X)
    if shape == "sphere":
        return np.hypot(x - X, y - Y)
    raise ValueError(f"shape {shape!r}: must be 'sphere' or 'cylinder'")


def binned_profile(
    values: ArrayLike, distance: ArrayLike, edges: ArrayLike
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The mean of ``values`` over the nodes in each bin of ``distance`` (bins [edges[k],
    edges[k+1])): returns (mean distance of the bin's nodes, mean value, node count), NaN where a
    bin holds no node. Each node stands for its a^2, so a bin's mean pressure is its force over its
    nodes' area."""
    v = np.asarray(values, dtype=float).ravel()
    r = np.asarray(distance, dtype=float).ravel()
    e = np.asarray(edges, dtype=float)
    if e.ndim != 1 or e.size < 2 or np.any(np.diff(e) <= 0):
        raise ValueError("edges: must be increasing, at least two")
    k = np.searchsorted(e, r, side="right") - 1
    inside = (k >= 0) & (k < e.size - 1) & np.isfinite(v)
    k, v, r = k[inside], v[inside], r[inside]
    nb = e.size - 1
    count = np.bincount(k, minlength=nb).astype(float)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean_v = np.bincount(k, weights=v, minlength=nb) / count
        mean_r = np.bincount(k, weights=r, minlength=nb) / count
    return mean_r, mean_v, count.astype(np.int64)


def pressure_profile(
    pz: ArrayLike,
    shape: str,
    centre: tuple[float, float],
    width: float = 1.0,
    r_max: float | None = None,
    positions: tuple[ArrayLike, ArrayLike] | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """p(r) about the ball's axis (sphere) or p(x) along x (cylinder) of a (ny, nx) field pz (k1/a).

    Bins of ``width`` (a) from 0 to ``r_max`` (default: the farthest node); returns (r, p, count)
    as :func:`binned_profile`: r the mean distance of each bin's nodes (a), p their mean pressure.
    centre, positions: as :func:`axis_distance`. With a mirror plane the field is the modelled
    part's and the profile that of the whole (the images add the same distances).
    """
    p = np.asarray(pz, dtype=float)
    if p.ndim != 2:
        raise ValueError(f"pz: must be a (ny, nx) field, not of shape {p.shape}")
    dist = axis_distance(shape, p.shape[1], p.shape[0], centre, positions)
    top = float(dist.max()) if r_max is None else float(r_max)
    edges = np.arange(0.0, top + width, width)
    if edges.size < 2:
        edges = np.array([0.0, width])
    return binned_profile(p, dist, edges)


def contact_half_width(x: ArrayLike, p: ArrayLike) -> float:
    """The Hertzian half-width (a) of a line contact from its nodes' distances x from the axis and
    pressures p (all nodes, not bins): a = 2 sqrt(<x^2>_p), as Hertz's elliptic p(x) has
    <x^2>_p = a^2/4 (the sphere's p(r) over the area would have 2 a^2/5). NaN where the force is
    not positive."""
    x = np.asarray(x, dtype=float).ravel()
    p = np.asarray(p, dtype=float).ravel()
    F = float(np.sum(p))
    if not F > 0:
        return float("nan")
    return 2.0 * float(np.sqrt(np.sum(p * x * x) / F))
