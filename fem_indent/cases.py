"""Named FE cases shared by the bench and the comparisons with the lattice.

:func:`lab_sphere_config`: the lab's indentation (docs/analysis.md, the sample experiment): a
rigid steel sphere, R = 22 mm, pressed at 1 um/s to 1 mm into a 25 mm rubber layer
(E = 0.324 MPa, nu = 0.48, elastic) bonded to a rigid plate, frictionless, axisymmetric, with
B-bar elements (nu = 0.48 is nearly incompressible: plain 2 x 2 Gauss Q4 locks in volume).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from contactlab.config import Config
from fem_indent.config import default_config

#: the lab sphere: geometry [mm], rubber [MPa], indenter speed [mm/s], time grid [s]
LAB_SPHERE: dict[str, Any] = {
    "geometry.mode": "axisymmetric",
    "geometry.indenter": "sphere",
    "geometry.indenter_radius": 22.0,
    # the rubber is the whole solid (no separate top layer); its bottom is bonded to the plate
    "geometry.layer_thickness": 0.0,
    "geometry.depth": 25.0,
    # 4 layer thicknesses: the side is far from a contact of radius sqrt(R d) <= 4.7 mm
    "geometry.half_width": 100.0,
    "geometry.right_boundary": "free",
    "substrate.C_inf": 0.324,
    "substrate.nu": 0.48,
    "substrate.prony": [],
    "mesh.integration": "bbar",
    "contact.mu": 0.0,
    "load.control": "penetration",
    "load.penetration_history": "ramp",
    "load.penetration": 1.0,
    "load.penetration_rate": 0.001,
    # 200 increments of 5 um (5 s each) to 1 mm
    "time.end": 1000.0,
    "time.dt": 5.0,
    "time.output_times": [0.0, 1000.0],
}


def lab_sphere_config(changes: Mapping[str, Any] | None = None) -> Config:
    """The lab sphere (module docstring) as a validated ``indent`` configuration; ``changes``
    ({"section.key": value}) are applied on top, e.g. ``{"load.penetration_history": "ramp-unload",
    "time.end": 2000.0}`` for the way back up."""
    cfg = default_config().replace(LAB_SPHERE)
    return cfg.replace(dict(changes)) if changes else cfg
