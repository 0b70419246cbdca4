"""The Cauchy-Born response of the block lattice: the stress of the infinite lattice under a uniform
deformation, computed from its springs.

Under a uniform deformation gradient F (x = F X, 3 x 3) every spring of the simple-cubic block
(:func:`adhesion.lattice.stencil`: k1 to the 6 nearest, k2 to the 12 next-nearest neighbours) of
rest vector r0 (length L0) has the deformed vector r = F r0 and carries the tension
t = k (|r| - L0) along r (``central``; ``componentwise``: the force k (r - r0), linear in F). Each
spring joins two nodes, so per node (one cell of volume V0 = a^3) the first Piola (nominal) stress,
force per undeformed area, is

    P = (1 / (2 V0)) sum_n f_n (x) r0_n,

and the Cauchy (true) stress is sigma = P F^T / det F. Units: lattice units (a = k1 = 1), stress in
k1/a; tension positive, so a compression (strain < 0) gives a negative stress. The lattice's surface
pressure (:mod:`contactlab.compare.field`: a node's normal force over a^2, its rest area) is a
nominal stress, -P_zz.

The small-strain limit of P is C_iJkL (F - I)_kL with the constants of
:func:`adhesion.lattice.analytic_constants` (``tests/physics/test_adhesion_cauchy_born.py``).
Beyond it the central springs soften or stiffen with the strain path; :func:`secant_ratio` gives
sigma_zz's secant over its small-strain slope along a path of :data:`PATHS`:

- ``uniaxial-strain``: F = diag(1, 1, 1 + e), the lateral strain held at zero;
- ``uniaxial-stress``: F = diag(s, s, 1 + e) with s such that P_xx = P_yy = 0 (lateral strain free);
- ``hertz-sphere``: F = diag(1 + e/2, 1 + e/2, 1 + e), the surface centre of a Hertz contact of a
  sphere, where linear elasticity gives e_rr = e_thth = e_zz / 2 at every Poisson ratio
  (sigma_zz = -p0, sigma_rr = -(1 + 2 nu) p0 / 2);
- ``hertz-cylinder``: F = diag(1 + e, 1, 1 + e), the centre of a plane-strain Hertz contact of a
  cylinder along y (sigma_xx = sigma_zz = -p0, e_xx = e_zz).
"""

from __future__ import annotations

import numpy as np

from adhesion.lattice import stencil

PATHS = ("uniaxial-strain", "uniaxial-stress", "hertz-sphere", "hertz-cylinder")
#: the strain step of the small-strain slopes (central differences)
SLOPE_STEP = 1e-6


def _springs(k1: float, k2: float) -> tuple[np.ndarray, np.ndarray]:
    rest, nearest = stencil("block")
    return rest, np.where(nearest, k1, k2)


def piola_stress(F: np.ndarray, k1: float = 1.0, k2: float = 1.0, springs: str = "central") -> np.ndarray:
    """The first Piola (nominal) stress P (3 x 3, k1/a; row: the force's component, column: the
    undeformed normal) of the block lattice under the uniform deformation gradient ``F``."""
    F = np.asarray(F, dtype=float)
    rest, k = _springs(k1, k2)
    r = rest @ F.T
    if springs == "central":
        length = np.linalg.norm(r, axis=1)
        f = (k * (length - np.linalg.norm(rest, axis=1)) / length)[:, None] * r
    elif springs == "componentwise":
        f = k[:, None] * (r - rest)
    else:
        raise ValueError(f"springs {springs!r}: central or componentwise")
    return 0.5 * (f.T @ rest)


def cauchy_stress(F: np.ndarray, k1: float = 1.0, k2: float = 1.0, springs: str = "central") -> np.ndarray:
    """The Cauchy (true) stress sigma = P F^T / det F (3 x 3, k1/a, tension positive)."""
    F = np.asarray(F, dtype=float)
    return piola_stress(F, k1, k2, springs) @ F.T / float(np.linalg.det(F))


def small_strain_constants(
    k1: float = 1.0, k2: float = 1.0, springs: str = "central", h: float = SLOPE_STEP
) -> dict[str, float]:
    """C11, C12, C44 (k1/a) of the Cauchy-Born stress's slope at F = I (central differences in
    the displacement gradient, step ``h``): dP_xx/dG_xx, dP_xx/dG_yy, dP_xy/dG_xy."""

    def slope(i: int, j: int, k: int, m: int) -> float:
        G = np.zeros((3, 3))
        G[k, m] = h
        I3 = np.eye(3)
        return float((piola_stress(I3 + G, k1, k2, springs) - piola_stress(I3 - G, k1, k2, springs))[i, j] / (2 * h))

    return {"C11": slope(0, 0, 0, 0), "C12": slope(0, 0, 1, 1), "C44": slope(0, 1, 0, 1)}


def _lateral_free(e: float, k1: float, k2: float, springs: str) -> float:
    """The lateral stretch s of F = diag(s, s, 1 + e) with P_xx = 0 (bisection on [0.5, 2])."""
    from scipy.optimize import brentq

    def pxx(s: float) -> float:
        return float(piola_stress(np.diag([s, s, 1.0 + e]), k1, k2, springs)[0, 0])

    return float(brentq(pxx, 0.5, 2.0, xtol=1e-14, rtol=1e-14))


def deformation(
    e: float, path: str = "hertz-sphere", k1: float = 1.0, k2: float = 1.0, springs: str = "central"
) -> np.ndarray:
    """The deformation gradient (3 x 3) of the vertical strain ``e`` = F_zz - 1 (< 0 compressive)
    along ``path`` (module docstring, :data:`PATHS`)."""
    if path == "uniaxial-strain":
        return np.diag([1.0, 1.0, 1.0 + e])
    if path == "uniaxial-stress":
        s = _lateral_free(e, k1, k2, springs)
        return np.diag([s, s, 1.0 + e])
    if path == "hertz-sphere":
        return np.diag([1.0 + e / 2, 1.0 + e / 2, 1.0 + e])
    if path == "hertz-cylinder":
        return np.diag([1.0 + e, 1.0, 1.0 + e])
    raise ValueError(f"path {path!r} not in {PATHS}")


def vertical_stress(
    e: float,
    path: str = "hertz-sphere",
    k1: float = 1.0,
    k2: float = 1.0,
    springs: str = "central",
    measure: str = "piola",
) -> float:
    """P_zz (``measure = 'piola'``, force per undeformed area) or sigma_zz (``'cauchy'``) in k1/a
    at the vertical strain ``e`` along ``path``; < 0 in compression."""
    F = deformation(e, path, k1, k2, springs)
    s = piola_stress(F, k1, k2, springs) if measure == "piola" else cauchy_stress(F, k1, k2, springs)
    return float(s[2, 2])


def small_strain_modulus(
    path: str = "hertz-sphere", k1: float = 1.0, k2: float = 1.0, springs: str = "central"
) -> float:
    """dP_zz/de at e = 0 along ``path`` (k1/a): C11 + 2 C12 r for a lateral strain r e (r = 0, 1/2,
    1/2 per direction for the Hertz sphere, x only for the cylinder) and E for uniaxial stress."""
    h = SLOPE_STEP
    return (vertical_stress(h, path, k1, k2, springs) - vertical_stress(-h, path, k1, k2, springs)) / (2 * h)


def secant_ratio(
    e: float,
    path: str = "hertz-sphere",
    k1: float = 1.0,
    k2: float = 1.0,
    springs: str = "central",
    measure: str = "piola",
) -> float:
    """The secant modulus P_zz(e)/e over the small-strain one (dimensionless; 1 for a linear
    lattice, < 1 where it softens): the lattice's stress at the strain ``e`` over the stress a
    linear solid of the lattice's small-strain constants has there."""
    if e == 0:
        return 1.0
    return vertical_stress(e, path, k1, k2, springs, measure) / (small_strain_modulus(path, k1, k2, springs) * e)


def shortfall(
    e: float,
    path: str = "hertz-sphere",
    k1: float = 1.0,
    k2: float = 1.0,
    springs: str = "central",
    measure: str = "piola",
) -> float:
    """1 - :func:`secant_ratio`: how much less (> 0) the lattice's stress is than the linear one's
    at the strain ``e``, as a fraction of it."""
    return 1.0 - secant_ratio(e, path, k1, k2, springs, measure)
