"""The ``cylinder-block`` built-in: a rigid cylinder along y on the isotropic central block,
periodic in y (plane strain), against the plane-strain FE, frictionless and in full stick.

The lattice (:func:`cylinder_indentation_config`): the block of :func:`adhesion.hertz.
indentation_overrides` (central springs, k2 = k1: E = 5/2, nu = 1/4; fixed base; the slowest
thickness mode critically damped, a hold of 3.75 of its decay times; the stiff wall R_rep =
0.02), the whole width with ``lattice.sides = "periodic"`` (x and y; CYLINDER_ROWS rows along the
axis, the fewest the lattice takes: the problem does not vary along y, so F/L does not depend on
ny), ``ball.shape = "cylinder"``, pressed to a depth and held. Two contacts: frictionless and
non-adhesive, and full stick (``ball.release = "never"``: a node glues where it comes within
``ball.contact_distance``, 0.5 a, of the cylinder and is carried with it). A glued node sits at
that offset from the cylinder for good, so the bonded lattice is indented by a cylinder of R +
0.5 (0.16 % of the built-in's R = 320); its depth is measured the same way as the frictionless one's, R - Z plus
the central node's gap.

The FE twin (:func:`cylinder_fe_config`): ``geometry.mode = "plane-strain"``, ``geometry.indenter
= "cylinder"``, the lattice's E and nu, the same thickness, a half width of FE_WIDTH_THICKNESSES
thicknesses (the lattice's periodic width is CYLINDER_WIDTH_THICKNESSES; 8 moved F/L by 4e-5),
B-bar, a penetration ramp; ``contact.mu = 0`` for frictionless and ``contact.mu =
STICK_MU`` with ``contact.eps = 0`` (classical Coulomb: a node that touches sticks at its u_x at
contact and never slips) for full stick.

Compared: force per unit length (N/mm: the lattice's FN / ny in S L N/mm per k1), the contact's
half-width, p(x) for |x| <= 0.8 a (a the FE's half-width) and u_z(x). The discreteness: the
same problem at two sizes, the contact about twice as many spacings wide at the same a/h and a/R
(the surface strain p0/E* ~ a/R, which the built-in keeps at 0.06: at 0.12 the lattice's central
pressure is 5 % below the FE's at either size, docs/compare.md).
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from contactlab.compare.discrepancy import compare_curves
from contactlab.compare.problem import (
    BLOCK_LENGTH_MM,
    BLOCK_MODULUS_MPA,
    FE_WIDTH_THICKNESSES,
    ProblemResult,
    fe_run,
    fe_twin_config,
    lattice_run,
    merge_curves,
    relaxed_indentation_config,
)

log = logging.getLogger("contactlab.compare")

#: rows of the lattice along the cylinder's axis (periodic in y; the lattice's smallest ny)
CYLINDER_ROWS = 4
#: the lattice's periodic width in thicknesses
CYLINDER_WIDTH_THICKNESSES = 6
#: the FE's friction coefficient for full stick (with eps = 0: no node ever reaches slip)
STICK_MU = 1.0e3
CONTACTS = ("frictionless", "stick")
#: full stick: the approach's travel in one step (a) and its starting gap (a, above the contact
#: distance 0.5 at which a node glues)
STICK_APPROACH_STEP = 1.0e-3
STICK_START_GAP = 0.6


@dataclass
class CylinderCase:
    """One lattice block and cylinder (radius R, block nx wide and nz thick, a) and its depths."""

    label: str
    radius: float
    nz: int
    depths: tuple[float, ...]

    @property
    def nx(self) -> int:
        return CYLINDER_WIDTH_THICKNESSES * self.nz


def cylinder_indentation_config(case: CylinderCase, d: float, contact: str) -> Any:
    """The relaxed indentation of the periodic block by the cylinder to drive depth d (module
    docstring), with one snapshot at the end of the hold; contact: 'frictionless' or 'stick'."""
    from adhesion.hertz import RELAX_DT, indentation_overrides

    if contact not in CONTACTS:
        raise ValueError(f"contact = {contact!r}: must be one of {CONTACTS}")
    ov = indentation_overrides(case.nx, case.nz, d, quarter=False)
    ov.update(
        {
            "lattice.ny": CYLINDER_ROWS,
            "lattice.sides": "periodic",
            "ball.shape": "cylinder",
            "ball.radius": case.radius,
        }
    )
    if contact == "stick":
        # a node glues at its offset when it comes within contact_distance: the offsets scatter by
        # the approach's travel in one step, which a slow approach keeps at STICK_APPROACH_STEP
        ov["ball.release"] = "never"
        ov["protocol.start_gap"] = STICK_START_GAP
        ov["protocol.approach_time"] = (STICK_START_GAP + d) / STICK_APPROACH_STEP * RELAX_DT
    return relaxed_indentation_config(ov)


def cylinder_fe_config(case: CylinderCase, E: float, nu: float, L: float, depths_mm: list[float], contact: str) -> Any:
    """The plane-strain FE twin (module docstring; :func:`contactlab.compare.problem.fe_twin_config`)."""
    mu = STICK_MU if contact == "stick" else 0.0
    return fe_twin_config("plane-strain", "cylinder", case.radius * L, case.nz * L, E, nu, depths_mm, mu)


def run_cylinder_case(
    case: CylinderCase, contact: str, work: Path, quiet: bool, L: float = BLOCK_LENGTH_MM, E: float = BLOCK_MODULUS_MPA
):
    """Lattice runs of one case and contact (one per depth), their FE twin, and the comparison:
    (rows, summary, fe curves, lattice curves)."""
    from adhesion.units import units_for
    from contactlab.compare.runs import fe_curves, lattice_curves, read_fe_run, read_lattice_run

    lat_curves, lat_wall = [], 0.0
    tag = f"R{case.radius:g}_h{case.nz}_{contact}"
    for d in case.depths:
        cfg = cylinder_indentation_config(case, d, contact)
        t = time.perf_counter()
        run = read_lattice_run(lattice_run(cfg, work / f"lattice_{tag}_d{d:g}", quiet))
        lat_wall += time.perf_counter() - t
        units = units_for(run.config, L, E)
        lat_curves.append(lattice_curves(run, units))
        log.info("compare %s %s: lattice d = %g done (%.1f s)", case.label, contact, d, time.perf_counter() - t)
    lat = merge_curves(lat_curves)
    t = time.perf_counter()
    fe_dir = fe_run(cylinder_fe_config(case, E, units.nu, L, list(lat.depth_mm), contact), work / f"fe_{tag}", quiet)
    fe = fe_curves(read_fe_run(fe_dir))
    fe_wall = time.perf_counter() - t
    label = f"{case.label} {contact}"
    rows, summ = compare_curves(label, fe, lat)
    first = lat_curves[0].extra
    summ.update(
        {
            "contact": contact,
            "cylinder_radius_a": case.radius,
            "lattice_size": {**first["size"], "periodic": True},
            "fe_mesh": {"dof": fe.extra["dof"], "half_width_mm": FE_WIDTH_THICKNESSES * case.nz * L},
            "lattice_wall_s": lat_wall,
            "fe_wall_s": fe_wall,
            "units": first["units"],
            "contact_half_width_a": [p.get("contact_radius_a") for p in summ["points"]],
            "fe_contact_half_width_a": [p["radius_fe_mm"] / L for p in summ["points"]],
            "a_over_h": [p["radius_fe_mm"] / L / case.nz for p in summ["points"]],
            "contact_half_width_excess_a": [(p["radius_lattice_mm"] - p["radius_fe_mm"]) / L for p in summ["points"]],
        }
    )
    return rows, summ, fe, lat


def _brief(s: dict) -> dict:
    keys = ("force_rel_error", "radius_rel_error", "pressure_rel_error", "deflection_rel_error")
    return {
        **{k: s[k] for k in keys},
        "force_rel_error_signed": [p["force_rel_error"] for p in s["points"]],
        "pressure_rel_error_at_centre": [p.get("pressure_rel_error_at_centre") for p in s["points"]],
        **{
            k: s[k]
            for k in (
                "cylinder_radius_a",
                "lattice_size",
                "fe_contact_half_width_a",
                "a_over_h",
                "contact_half_width_excess_a",
                "lattice_wall_s",
                "fe_wall_s",
            )
        },
    }


def default_cases() -> tuple[CylinderCase, ...]:
    """The main case first, then the discreteness pair (smaller, larger; the main case may be one)."""
    return (
        CylinderCase("cylinder-block", 320.0, 64, (1.0,)),
        CylinderCase("cylinder-block R160 h32", 160.0, 32, (0.5,)),
    )


def cylinder_block(work: Path, quiet: bool, cases: tuple[CylinderCase, ...] | None = None) -> ProblemResult:
    """The ``cylinder-block`` problem (module docstring): every case in both contacts; the
    summary holds the main case's comparison per contact (``frictionless``, ``stick``), the
    headline errors the largest of the two, and ``discreteness``: every case in brief."""
    cases = cases or default_cases()
    t0 = time.perf_counter()
    rows: list[dict] = []
    panels = []
    out: dict[str, Any] = {}
    disc: dict[str, Any] = {}
    for k, case in enumerate(cases):
        for contact in CONTACTS:
            r, s, fe, lat = run_cylinder_case(case, contact, work, quiet)
            rows += r
            label = f"{case.label} {contact}"
            panels.append({"label": label, "fe": fe, "lattice": lat, "reference": None, "points": s["points"]})
            if k == 0:
                out[contact] = s
            disc[label] = _brief(s)
    for key in ("force_rel_error", "radius_rel_error", "pressure_rel_error", "deflection_rel_error"):
        vals = [out[c][key] for c in CONTACTS if out[c].get(key) is not None]
        out[key] = max(vals) if vals else None
    out["pressure_checked_within"] = out[CONTACTS[0]]["pressure_checked_within"]
    out["discreteness"] = disc
    out["wall_s"] = time.perf_counter() - t0
    return ProblemResult("cylinder-block", rows, out, panels)
