"""Where a linear FE is the lattice's reference, and what the lattice's own finite-strain response
predicts at each compared point.

A linear FE solves the contact in the undeformed configuration with a vertical contact normal; the
lattice's springs and its ball act at the deformed positions. Both measure the surface strain of a
contact by a/R (Hertz: p0/E* = 2a/(pi R) for a sphere, a/(2R) for a cylinder), so a point is
``linear`` up to a/R = :data:`LINEAR_A_OVER_R` and ``large-strain`` above; there the FE is no
reference within the tolerances the built-ins check (docs/compare.md).

At every point (:func:`assess`):

- ``surface_strain``: p0/E*, p0 the FE's largest surface pressure (its centre's) and E* = E/(1 - nu^2)
  the FE solid's (dimensionless, > 0 in compression);
- the Cauchy-Born prediction (:mod:`adhesion.cauchy_born`): the vertical strain the linear contact
  has at its surface centre, e_zz = -(1 - 2 nu)(1 + nu) p0/E (:func:`hertz_centre_strain`), with the
  lateral strain that goes with it (e_rr = e_zz/2 under a sphere, e_xx = e_zz under a cylinder:
  :data:`adhesion.cauchy_born.PATHS`), and the lattice's nominal stress there against the linear
  one: ``predicted_centre_shortfall`` = 1 - secant ratio, beside ``measured_centre_shortfall`` =
  -(lattice - FE)/FE of the centre bin's pressure; ``accounts`` when they differ by at most a third
  of the measured one;
- the same from the lattice's own deformation (``lattice_*``): the strain of the cell under the axis
  between the surface layer and the one below (from the run's final state, ``checkpoint.npz``, when
  it is the compared snapshot's) and the lattice's secant ratio at that strain;
- the lateral contraction of the surface under the axis: the lattice's (its surface layer's
  e_rr) over the linear contact's, beside what the horizontal part of the ball's push predicts
  (:func:`tilt_lateral_ratio`).
"""

from __future__ import annotations

import math
from typing import Any

#: the largest a/R at which the linear FE is the lattice's reference
LINEAR_A_OVER_R = 0.2
#: the predicted shortfall accounts for the measured one within this fraction of it
ACCOUNTS_WITHIN = 1.0 / 3.0


def regime(a_over_R: float) -> str:
    """``linear`` for a/R <= :data:`LINEAR_A_OVER_R`, ``large-strain`` above."""
    return "linear" if a_over_R <= LINEAR_A_OVER_R else "large-strain"


def hertz_centre_strain(p0: float, E: float, nu: float) -> float:
    """The vertical strain e_zz (< 0 in compression) at the surface centre of a linear, frictionless
    Hertz contact of centre pressure ``p0`` on a solid of Young's modulus ``E`` (the same units) and
    Poisson ratio ``nu``: -(1 - 2 nu)(1 + nu) p0/E, for a sphere (sigma_rr = -(1 + 2 nu) p0/2) and for
    a cylinder in plane strain (sigma_xx = -p0) alike."""
    return -(1.0 - 2.0 * nu) * (1.0 + nu) * p0 / E


def linear_lateral_strain(e_zz: float, indenter: str) -> float:
    """The lateral strain that goes with :func:`hertz_centre_strain`: e_zz/2 (sphere), e_zz (cylinder)."""
    return e_zz if indenter == "cylinder" else 0.5 * e_zz


def tilt_lateral_ratio(a_over_R: float, nu: float) -> float:
    """The surface's lateral contraction under the centre of a sphere's frictionless contact when the
    ball pushes along its normal, over the linear contact's (vertical push; dimensionless).

    The normal's horizontal part is an outward traction q = p r/R; on a half-space (Cerruti) it
    stretches the surface centre by e_rr = (pi/4)(p0/E*)(a/R), against the contraction
    -(1 - 2 nu)/(2 (1 - nu)) p0/E* of the pressure, so the ratio is
    1 - (pi/2)(1 - nu)/(1 - 2 nu) a/R (0.69 at a/R = 0.13 for nu = 1/4)."""
    return 1.0 - 0.5 * math.pi * (1.0 - nu) / (1.0 - 2.0 * nu) * a_over_R


def _finite(x: Any) -> bool:
    return x is not None and isinstance(x, int | float) and math.isfinite(x)


def assess(
    point: dict[str, Any],
    *,
    indenter: str,
    radius_mm: float,
    E: float,
    nu: float,
    p0_fe: float | None,
    lattice: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """The validity keys of one compared point (module docstring): ``a_over_R``, ``surface_strain``,
    ``regime`` and ``cauchy_born``. ``point``: the point so far (``radius_fe_mm``,
    ``pressure_rel_error_at_centre``); ``radius_mm``: the indenter's radius; ``E`` (MPa), ``nu``: the
    FE solid's; ``p0_fe``: the FE's centre pressure (MPa); ``lattice``: the lattice run's extra
    (``springs``, ``surface_strain_lateral``, ``centre_cell_strain``, ``stick``)."""
    from adhesion import cauchy_born as cb

    a_over_R = float(point["radius_fe_mm"]) / radius_mm if radius_mm > 0 else float("nan")
    out: dict[str, Any] = {"a_over_R": a_over_R, "regime": regime(a_over_R) if math.isfinite(a_over_R) else None}
    if not _finite(p0_fe) or p0_fe <= 0:
        out.update({"surface_strain": None, "cauchy_born": None})
        return out
    Es = E / (1.0 - nu * nu)
    out["surface_strain"] = p0_fe / Es
    lat = lattice or {}
    spr = lat.get("springs") or {"springs": "central", "k1": 1.0, "k2": 1.0}
    k1, k2, kind = float(spr["k1"]), float(spr["k2"]), str(spr["springs"])
    stick = bool(lat.get("stick", False))
    # under full stick the glued surface keeps its lateral strain: uniaxial strain under the centre
    path = "uniaxial-strain" if stick else ("hertz-cylinder" if indenter == "cylinder" else "hertz-sphere")
    e_zz = hertz_centre_strain(p0_fe, E, nu)
    measured = point.get("pressure_rel_error_at_centre")
    measured = -float(measured) if _finite(measured) else None
    predicted = cb.shortfall(e_zz, path, k1, k2, kind)
    res: dict[str, Any] = {
        "path": path,
        "strain_zz": e_zz,
        "secant_ratio": 1.0 - predicted,
        "predicted_centre_shortfall": predicted,
        "measured_centre_shortfall": measured,
        "accounts": bool(abs(predicted - measured) <= ACCOUNTS_WITHIN * abs(measured))
        if measured is not None
        else None,
    }
    cell = lat.get("centre_cell_strain")
    if cell:
        import numpy as np

        F = np.diag([1.0 + cell["xx"], 1.0 + cell["yy"], 1.0 + cell["zz"]])
        C = cb.small_strain_constants(k1, k2, kind)
        lin = C["C11"] * cell["zz"] + C["C12"] * (cell["xx"] + cell["yy"])
        ratio = float(cb.piola_stress(F, k1, k2, kind)[2, 2]) / lin if lin != 0 else float("nan")
        res["lattice_strain"] = dict(cell)
        res["lattice_secant_ratio"] = ratio
        res["lattice_predicted_centre_shortfall"] = 1.0 - ratio
    else:
        res["lattice_strain"] = None
        res["lattice_secant_ratio"] = None
        res["lattice_predicted_centre_shortfall"] = None
    e_lat = lat.get("surface_strain_lateral")
    if _finite(e_lat) and not stick:
        e_lin = linear_lateral_strain(e_zz, indenter)
        res["lateral_contraction"] = {
            "lattice_surface_strain": e_lat,
            "linear_surface_strain": e_lin,
            "lattice_over_linear": e_lat / e_lin if e_lin != 0 else None,
            "tilt_prediction": tilt_lateral_ratio(a_over_R, nu) if indenter == "sphere" else None,
        }
    out["cauchy_born"] = res
    return out


def summary_line_part(points: list[dict[str, Any]]) -> str:
    """The one-line summary's part for the points: per depth the centre pressure's discrepancy with
    the Cauchy-Born prediction beside it, a large-strain point marked with its a/R."""
    parts = []
    for p in points:
        cbp = p.get("cauchy_born") or {}
        meas, pred = cbp.get("measured_centre_shortfall"), cbp.get("predicted_centre_shortfall")
        if meas is None or pred is None:
            continue
        mark = f" LARGE-STRAIN a/R {p['a_over_R']:.2f}" if p.get("regime") == "large-strain" else ""
        parts.append(f"d {p['depth_mm']:.3g} mm{mark}: centre p {-meas:+.1%} (Cauchy-Born {-pred:+.1%})")
    return "; ".join(parts)
