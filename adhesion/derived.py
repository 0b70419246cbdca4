"""What a slide configuration implies, computed in one place (:func:`derive`): the ball's pair law
as the run uses it (the adhesive belt's range and depth, the cutoff), the mirror planes and how
many images of the modelled part make the whole lattice, and the ball's footprint.

Read by the configuration checks (:mod:`adhesion.config`), the model (:mod:`adhesion.model`), the
driver and its figures, and compare (:mod:`contactlab.compare.field`). Lattice units (a, k1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Any


@dataclass(frozen=True)
class Derived:
    """The derived quantities of one configuration.

    repulsion_energy, repulsion_length: U0_rep (k1 a^2) and R_rep (a) of eq. (7);
    adhesion_energy: |U0_adh| (k1 a^2): ``ball.adhesion_energy``, or the depth that gives
    ``ball.work_of_adhesion`` w when it is set; adhesion_range: R_adh (a): ``ball.interaction_range``
    when > 0, else ``ball.adhesion_length``; cutoff: the distance from the ball's surface beyond
    which the pair force is negligible (a); mirror_x, mirror_y: mirror planes at x = -1/2 and
    y = -1/2 (``lattice.symmetry``); images: copies of the modelled part in the whole lattice
    (1, 2 or 4); footprint_radius: where the ball acts at the interaction height (a; for the
    cylinder the half-width of its strip).
    """

    repulsion_energy: float
    repulsion_length: float
    adhesion_energy: float
    adhesion_range: float
    cutoff: float
    mirror_x: bool
    mirror_y: bool
    images: int
    footprint_radius: float

    @property
    def pair_parameters(self) -> tuple[float, float, float, float, float]:
        """(u0r, rr, ua, ra, cutoff) of the pair law."""
        return self.repulsion_energy, self.repulsion_length, self.adhesion_energy, self.adhesion_range, self.cutoff


def mirror_planes(symmetry: str) -> tuple[bool, bool]:
    """(mirror plane x = -1/2, mirror plane y = -1/2) of a ``lattice.symmetry`` value."""
    return symmetry == "xy", symmetry in ("y", "xy")


def derive(cfg: Any) -> Derived:
    """The :class:`Derived` record of a slide configuration (computed once per set of values)."""
    b = cfg.ball
    return _derive(
        float(b.repulsion_energy), float(b.repulsion_length), float(b.adhesion_energy), float(b.adhesion_length),
        float(b.interaction_range), float(b.work_of_adhesion), float(b.radius), float(cfg.protocol.indentation),
        str(cfg.lattice.symmetry),
    )  # fmt: skip


@lru_cache(maxsize=64)
def _derive(
    u0r: float, rr: float, u0a: float, ra0: float, range_: float, w: float, radius: float, depth: float, symmetry: str
) -> Derived:
    # the pair law needs numpy and scipy (0.2 s and more to import): here, not when the schema loads
    from adhesion.ball import adhesion_energy_for_w, interaction_cutoff

    ra = range_ if range_ > 0 else ra0
    ua = adhesion_energy_for_w(w, u0r, rr, ra) if w > 0 else u0a
    cutoff = interaction_cutoff(u0r, rr, ua, ra)
    mx, my = mirror_planes(symmetry)
    h = min(depth + cutoff, radius)
    footprint = math.sqrt(max(2 * radius * h - h * h, 0.0))
    return Derived(u0r, rr, ua, ra, cutoff, mx, my, (2 if mx else 1) * (2 if my else 1), footprint)
