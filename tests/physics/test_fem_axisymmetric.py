"""Axisymmetric mode: Boussinesq flat punch and Hertz sphere on a large elastic cylinder (20a x 20a).

References (contactlab.theory): p(r) = F / (2 pi a sqrt(a^2 - r^2)); Hertz a = (3FR/4E*)^(1/3),
d = a^2 / R. Compared on r <= 0.9a (pressure) and within 2 % (sphere depth, radius within 1.5 elements).
"""

from __future__ import annotations

import numpy as np

from contactlab.theory import flat_punch_axisymmetric_pressure, hertz_depth, hertz_radius_from_force
from fem_indent import default_config, run_indent

E, NU, F = 2404.0, 0.33, 1.0e6


def big_cylinder(**changes):
    base = {
        "geometry.mode": "axisymmetric",
        "geometry.half_width": 4000.0,
        "geometry.depth": 4000.0,
        "geometry.layer_thickness": 0.0,
        "substrate.C_inf": E,
        "substrate.prony": [],
        "contact.mu": 0.0,
        "load.force": F,
        "time.end": 0.0,
        "time.output_times": [0.0],
        "mesh.edge_grading": 0.35,
    }
    base.update(changes)
    return default_config().replace(base)


def test_boussinesq_flat_punch_pressure():
    res = run_indent(big_cylinder())
    s = res.surface
    m = s["x_mm"] <= 0.9 * 200.0
    err = np.abs(s["sigma_n_MPa"][m] / flat_punch_axisymmetric_pressure(s["x_mm"][m], 200.0, F) - 1.0).max()
    assert err < 0.03, f"axisymmetric punch pressure off by {err:.4f} on r <= 0.9a"
    assert abs(res.summary_table["contact_force"].iloc[0] / F - 1.0) < 1e-10


def test_hertz_sphere_radius_and_depth():
    R = 2000.0
    res = run_indent(big_cylinder(**{"geometry.indenter": "sphere", "geometry.indenter_radius": R}))
    Es = E / (1.0 - NU**2)
    a = float(hertz_radius_from_force(F, R, Es))
    d = float(hertz_depth(F, R, Es))
    row = res.summary_table.iloc[0]
    h_el = np.diff(res.model.cx).max()
    assert abs(row["contact_width_mm"] / 2.0 - a) < 1.5 * h_el, f"contact radius {row['contact_width_mm'] / 2} vs {a}"
    assert abs(row["depth_mm"] / d - 1.0) < 0.02, f"depth {row['depth_mm']} vs Hertz {d}"
    assert res.events > 0
