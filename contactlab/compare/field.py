"""The lattice's surface pressure from a snapshot, and profiles binned about the indenter's axis.

A snapshot (``snapshots.npz``) holds the surface displacements (ux, uy, uz) of the modelled
nodes, (ny, nx) in a; with the ball's position (X, Y, Z) from ``timeseries.csv`` at the same
step the pair force of every node follows from :func:`adhesion.ball.pair_force` (the kernel's
own law, cut off at the interaction range). Its vertical part, the node's normal force, over
the node's area a^2 is the surface pressure (k1/a, > 0 pressing the surface down). A glued node
passes on its spring reaction instead (the snapshot's ``fz_local``), so a full-stick contact
reads the same way.

Profiles are binned on the nodes' rest positions: radially about the ball's vertical axis
(sphere), or along x about the axis line (a cylinder along y, when the lattice has one).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from adhesion.derived import derive


@dataclass(frozen=True)
class SurfaceField:
    """The modelled surface at one snapshot (lattice units; arrays (ny, nx)).

    coord: the nodes' distance from the indenter's axis at rest (a); pressure: normal force over
    a^2 (k1/a, > 0 compressive); uz: vertical displacement (a, < 0 down); gap: distance from the
    indenter's surface (a); images: how many copies of the modelled part make the whole lattice
    (mirror planes).
    """

    coord: np.ndarray
    pressure: np.ndarray
    uz: np.ndarray
    gap: np.ndarray
    images: int

    @property
    def force(self) -> float:
        """The whole lattice's normal force on the indenter (k1 a)."""
        return float(self.pressure.sum()) * self.images


def ball_shape(cfg: Any) -> str:
    """``ball.shape`` of a slide configuration ("sphere" where the key does not exist yet)."""
    return str(cfg.to_dict().get("ball", {}).get("shape", "sphere"))


def pair_parameters(cfg: Any) -> tuple[float, float, float, float, float]:
    """(u0r, rr, ua, ra, cutoff) of the ball's pair law, as the run's model builds them."""
    return derive(cfg).pair_parameters


def images(cfg: Any) -> int:
    """Copies of the modelled part in the whole lattice (1, 2 or 4 with mirror planes)."""
    return derive(cfg).images


def surface_field(cfg: Any, snap: dict[str, np.ndarray], ball: tuple[float, float, float]) -> SurfaceField:
    """The surface pressure of one snapshot (its ux, uy, uz, glued, fz_local) with the ball at
    ``ball`` = (X, Y, Z) (a)."""
    from adhesion.ball import pair_force

    X, Y, Z = (float(v) for v in ball)
    ux, uy, uz = (np.asarray(snap[k], dtype=float) for k in ("ux", "uy", "uz"))
    ny, nx = uz.shape
    j, i = np.mgrid[0:ny, 0:nx].astype(float)
    x, y, z = i + ux, j + uy, uz  # the surface is z = 0 at rest
    shape = ball_shape(cfg)
    if shape == "cylinder":
        dist = np.hypot(x - X, z - Z)
        coord = np.abs(i - X)
    else:
        dist = np.sqrt((x - X) ** 2 + (y - Y) ** 2 + (z - Z) ** 2)
        coord = np.hypot(i - X, j - Y)
    u0r, rr, ua, ra, cut = pair_parameters(cfg)
    h = dist - cfg.ball.radius
    with np.errstate(over="ignore"):
        f = np.where(h < cut, pair_force(h, u0r, rr, ua, ra), 0.0)
    fn = f * (Z - z) / dist  # the node's push on the indenter, vertical part (> 0 up on the ball)
    glued = np.asarray(snap.get("glued", np.zeros_like(uz)), dtype=bool)
    if glued.any():
        fn = np.where(glued, np.asarray(snap["fz_local"], dtype=float), fn)
    return SurfaceField(coord, fn, uz, h, images(cfg))


def contact_radius(field: SurfaceField, shape: str = "sphere", fraction: float = 0.05) -> float:
    """The contact's radius (a) from the nodes whose pressure exceeds ``fraction`` of the largest:
    sqrt(A/pi) with A their count (a^2) in the whole lattice (sphere); half their extent along x
    (cylinder: count / rows / 2). A Hertzian profile is above 5 % of its peak out to 0.9987 a."""
    on = field.pressure > fraction * float(field.pressure.max()) if field.pressure.size else np.zeros(0, bool)
    n = int(on.sum())
    if n == 0:
        return 0.0
    if shape == "cylinder":
        per_row = n / field.pressure.shape[0]  # nodes in contact along x in one row of the modelled part
        return per_row * (2 if field.images == 4 else 1) / 2.0  # the mirror plane x = -1/2 halves x
    return math.sqrt(n * field.images / math.pi)


@dataclass(frozen=True)
class Binned:
    """A profile in bins of ``width`` from the axis: centre (the mean coordinate of each bin's
    nodes), mean value and node count; empty bins left out."""

    centre: np.ndarray
    value: np.ndarray
    count: np.ndarray


def binned(coord: np.ndarray, value: np.ndarray, width: float = 1.0, upto: float | None = None) -> Binned:
    """Mean of ``value`` in bins [k w, (k + 1) w) of ``coord`` (up to ``upto``)."""
    c = np.asarray(coord, dtype=float).ravel()
    v = np.asarray(value, dtype=float).ravel()
    keep = np.isfinite(v) & (c <= upto if upto is not None else True)
    c, v = c[keep], v[keep]
    k = np.floor(c / width).astype(np.int64)
    if k.size == 0:
        return Binned(np.zeros(0), np.zeros(0), np.zeros(0, dtype=np.int64))
    n = np.bincount(k)
    sc = np.bincount(k, weights=c)
    sv = np.bincount(k, weights=v)
    ok = n > 0
    return Binned(sc[ok] / n[ok], sv[ok] / n[ok], n[ok])
