"""``sphere-block``: the rigid ball (R = 80 a) on the isotropic central block (k2 = k1) on its fixed
base, frictionless and non-adhesive, at d = 1, 2 and 4 a (a/R 0.13, 0.18, 0.25: d = 4 is past the
linear FE's validity, a/R = 0.2, and marked ``large-strain``); the FE's axisymmetric layer of the
lattice's E and nu and the same thickness, ten thicknesses wide; the bonded-layer Hertz. The
lattice's discreteness: R = 80 on a block of 24 and R = 320 on one of 48 at d = 2, the same a/h,
with the contact twice as many spacings across."""

from __future__ import annotations

import logging
import time
from pathlib import Path
from typing import Any

from contactlab.compare.discrepancy import bonded_layer_hertz, compare_curves
from contactlab.compare.problem import (
    BLOCK_LENGTH_MM,
    BLOCK_MODULUS_MPA,
    FE_WIDTH_THICKNESSES,
    Case,
    ProblemResult,
    fe_run,
    fe_twin_config,
    lattice_run,
    merge_curves,
    relaxed_indentation_config,
)
from contactlab.compare.runs import fe_curves, lattice_curves, read_fe_run, read_lattice_run

log = logging.getLogger("contactlab.compare")


def block_indentation_config(case: Case, d: float) -> Any:
    """The relaxed, frictionless, non-adhesive indentation of the isotropic central block
    (:func:`adhesion.hertz.indentation_overrides`: the quarter under the ball, the slowest
    thickness mode damped critically, a hold of 3.75 of its decay times) with one snapshot, at
    the end of the hold."""
    from adhesion.hertz import indentation_overrides

    ov = indentation_overrides(case.nx, case.nz, d)
    ov["ball.radius"] = case.radius
    return relaxed_indentation_config(ov)


def block_fe_config(case: Case, E: float, nu: float, L: float, depths_mm: list[float]) -> Any:
    """The axisymmetric, frictionless FE twin of a sphere on a block (:func:`fe_twin_config`)."""
    return fe_twin_config("axisymmetric", "sphere", case.radius * L, case.nz * L, E, nu, depths_mm)


def run_block_case(case: Case, work: Path, quiet: bool, L: float = BLOCK_LENGTH_MM, E: float = BLOCK_MODULUS_MPA):
    """Lattice runs of one case (one per depth), their FE twin, and the comparison:
    (rows, summary, fe curves, lattice curves, reference)."""
    from adhesion.units import units_for

    lat_curves, lat_wall = [], 0.0
    for d in case.depths:
        cfg = block_indentation_config(case, d)
        t = time.perf_counter()
        run = read_lattice_run(lattice_run(cfg, work / f"lattice_R{case.radius:g}_h{case.nz}_d{d:g}", quiet))
        lat_wall += time.perf_counter() - t
        units = units_for(run.config, L, E)
        lat_curves.append(lattice_curves(run, units))
        log.info("compare %s: lattice d = %g done (%.1f s)", case.label, d, time.perf_counter() - t)
    lat = merge_curves(lat_curves)
    nu = units.nu
    t = time.perf_counter()
    fe_dir = fe_run(
        block_fe_config(case, E, nu, L, list(lat.depth_mm)), work / f"fe_R{case.radius:g}_h{case.nz}", quiet
    )
    fe = fe_curves(read_fe_run(fe_dir))
    fe_wall = time.perf_counter() - t
    ref = bonded_layer_hertz(case.radius * L, E, nu, case.nz * L)
    rows, summ = compare_curves(case.label, fe, lat, ref)
    first = lat_curves[0].extra
    summ.update(
        {
            "ball_radius_a": case.radius,
            "lattice_size": {**first["size"], "nodes_whole": case.nx * case.nx * case.nz},
            "fe_mesh": {"dof": fe.extra["dof"], "half_width_mm": FE_WIDTH_THICKNESSES * case.nz * L},
            "lattice_wall_s": lat_wall,
            "fe_wall_s": fe_wall,
            "units": first["units"],
            "contact_radius_excess_a": [(p["radius_lattice_mm"] - p["radius_fe_mm"]) / L for p in summ["points"]],
        }
    )
    return rows, summ, fe, lat, ref


def sphere_block(work: Path, quiet: bool, cases: tuple[Case, ...] | None = None) -> ProblemResult:
    """The ``sphere-block`` problem (module docstring); ``cases``: (main, smaller pair member,
    larger pair member), by default R = 80 on 192 x 192 x 48 at d = 1, 2, 4; R = 80 on 128 x 128 x 24
    and R = 320 on 256 x 256 x 48 at d = 2."""
    cases = cases or (
        Case("sphere-block", 80.0, 192, 48, (1.0, 2.0, 4.0)),
        Case("sphere-block R80 h24", 80.0, 128, 24, (2.0,)),
        Case("sphere-block R320 h48", 320.0, 256, 48, (2.0,)),
    )
    t0 = time.perf_counter()
    rows: list[dict] = []
    panels = []
    out: dict[str, Any] = {}
    pair = {}
    for k, case in enumerate(cases):
        r, s, fe, lat, ref = run_block_case(case, work, quiet)
        rows += r
        panels.append({"label": case.label, "fe": fe, "lattice": lat, "reference": ref, "points": s["points"]})
        if k == 0:
            out.update(s)
        else:
            pair[case.label] = s
    if pair:
        (small, s_small), (large, s_large) = list(pair.items())[:2]
        out["discreteness"] = {
            "same_a_over_h": [small, large],
            small: _brief(s_small),
            large: _brief(s_large),
        }
    out["wall_s"] = time.perf_counter() - t0
    return ProblemResult("sphere-block", rows, out, panels)


def _brief(s: dict) -> dict:
    keys = ("force_rel_error", "radius_rel_error", "pressure_rel_error", "deflection_rel_error", "ball_radius_a")
    p = s["points"]
    return {
        **{k: s[k] for k in keys},
        "lattice_size": s["lattice_size"],
        "contact_radius_a": [q.get("contact_radius_a") for q in p],
        "a_over_h": [q["radius_fe_mm"] / BLOCK_LENGTH_MM / s["lattice_size"]["nz"] for q in p],
        "a_over_R": [q.get("a_over_R") for q in p],
        "regime": [q.get("regime") for q in p],
        "pressure_rel_error_at_centre": [q.get("pressure_rel_error_at_centre") for q in p],
        "cauchy_born_predicted_centre_shortfall": [
            (q.get("cauchy_born") or {}).get("predicted_centre_shortfall") for q in p
        ],
        "contact_radius_excess_a": s["contact_radius_excess_a"],
        "lattice_wall_s": s["lattice_wall_s"],
        "fe_wall_s": s["fe_wall_s"],
    }


# ---------------------------------------------------------------------------------- the lab
