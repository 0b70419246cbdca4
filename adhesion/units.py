"""Lattice units onto physical ones (mm, MPa, N, s): used by ``contactlab compare`` and by
``contactlab curves --run DIR --length-scale MM_PER_A --modulus MPA``.

A lattice run is in units of its spacing a, its nearest-neighbour stiffness k1 and its node
mass m. Three choices fix the physical scale:

- the length scale L (mm per a);
- a target Young's modulus E (MPa): the lattice's own Young's modulus E_lat (in k1/a, from its
  elastic constants, :func:`adhesion.lattice.isotropic_moduli`) maps onto it, so the stress
  scale is S = E / E_lat (MPa per k1/a);
- a density rho (kg/m^3): a node carries the mass of its cell, rho L^3.

Then a force in k1 a is S L^2 N (MPa mm^2 = N), a stiffness in k1 is S L N/mm, a force per
length (a cylinder) in k1 is S L N/mm, and a time in sqrt(m/k1) is
T = sqrt(rho L^3 / (m S L)) s (with SI units inside the root). Poisson's ratio carries over
unchanged: the FE side of a comparison uses the lattice's nu.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

#: a rubber-like density [kg/m^3] for the time scale when none is given
DEFAULT_DENSITY = 1000.0


def lattice_moduli(geometry: str, springs: str, k1: float, k2: float) -> tuple[float, float]:
    """(E, nu) of the lattice in k1/a from its elastic constants (exact for an isotropic lattice,
    the central block with k2 = k1; otherwise the Voigt estimate of :func:`adhesion.lattice.isotropic_moduli`)."""
    # numba kernels: 1 s to import, not wanted by `import adhesion.units`
    from adhesion import lattice as L

    E, nu = L.isotropic_moduli(geometry, springs, k1, k2)
    return float(E), float(nu)


def is_isotropic(geometry: str, springs: str, k1: float, k2: float) -> bool:
    """True where E and nu describe the lattice exactly (C11 - C12 = 2 C44)."""
    # numba kernels: 1 s to import, not wanted by `import adhesion.units`
    from adhesion import lattice as L

    c = L.analytic_constants(geometry, springs, k1, k2)
    return math.isclose(c["C11"] - c["C12"], 2.0 * c["C44"], rel_tol=1e-12)


@dataclass(frozen=True)
class Units:
    """The mapping of one lattice onto physical units.

    length_mm: L, mm per a; modulus_MPa: the target E; E_lattice, nu: the lattice's E (k1/a)
    and Poisson's ratio; mass: the node mass m (lattice units); density: rho (kg/m^3).
    """

    length_mm: float
    modulus_MPa: float
    E_lattice: float
    nu: float
    mass: float = 1.0
    density: float = DEFAULT_DENSITY

    @property
    def stress_MPa(self) -> float:
        """S: MPa per k1/a."""
        return self.modulus_MPa / self.E_lattice

    @property
    def force_N(self) -> float:
        """N per k1 a: S L^2."""
        return self.stress_MPa * self.length_mm**2

    @property
    def stiffness_N_per_mm(self) -> float:
        """N/mm per k1 (also N/mm of force per length per k1 of a cylinder's force per a)."""
        return self.stress_MPa * self.length_mm

    @property
    def time_s(self) -> float:
        """s per sqrt(m/k1): sqrt(rho L^3 / (m S L)), in SI inside the root."""
        L_m = self.length_mm * 1e-3
        node_mass_kg = self.density * L_m**3
        k_N_per_m = self.stiffness_N_per_mm * 1e3
        return math.sqrt(node_mass_kg / (self.mass * k_N_per_m))

    def to_dict(self) -> dict[str, Any]:
        """The mapping and its derived scales (summary.json)."""
        return {
            **asdict(self),
            "stress_MPa_per_k1_a": self.stress_MPa,
            "force_N_per_k1a": self.force_N,
            "stiffness_N_per_mm_per_k1": self.stiffness_N_per_mm,
            "time_s_per_unit": self.time_s,
        }


def units_for(cfg: Any, length_mm: float, modulus_MPa: float, density: float = DEFAULT_DENSITY) -> Units:
    """The mapping of the lattice of a ``slide`` configuration (its ``[lattice]`` section) onto
    ``length_mm`` mm per a and the Young's modulus ``modulus_MPa``."""
    lat = cfg.lattice
    E, nu = lattice_moduli(lat.geometry, lat.springs, lat.k1, lat.k2)
    return Units(float(length_mm), float(modulus_MPa), E, nu, float(lat.mass), float(density))
