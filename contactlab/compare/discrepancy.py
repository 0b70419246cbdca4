"""FE against lattice, and both against a reference, on the common curves of :mod:`contactlab.compare.runs`.

At every lattice state (depth d): the FE's force interpolated at d on its loading branch, the
FE's contact radius at its profile nearest d (or interpolated from its history), and the
profiles at the lattice's bin centres: the pressure for r <= ``R_CHECK`` a (a the FE's contact
radius), the deflection for r <= 2 a. Relative discrepancies are (lattice - FE) / FE; the
deflection's is over the FE's central deflection |u_z(0)|. The headline errors are the largest
magnitudes over the states. Every point also says whether the linear FE is its reference
(``a_over_R``, ``surface_strain``, ``regime``) and what the lattice's Cauchy-Born response predicts
for its centre pressure (``cauchy_born``; :mod:`contactlab.compare.validity`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from contactlab.compare import validity
from contactlab.compare.runs import Curves, fe_profile_radius

#: the pressure is compared for r <= R_CHECK a (the edge samples a square-root fall)
R_CHECK = 0.8


@dataclass(frozen=True)
class Reference:
    """A closed form: force(d) [N], radius(d) [mm], pressure(r, d) [MPa]; name for the figures."""

    name: str
    force: Callable[[np.ndarray], np.ndarray]
    radius: Callable[[np.ndarray], np.ndarray]
    pressure: Callable[[np.ndarray, float], np.ndarray] | None = None


def bonded_layer_hertz(R: float, E: float, nu: float, h: float) -> Reference:
    """Hertz with the bonded-layer factor of :func:`contactlab.theory.bonded_layer_hertz_factor`
    (chi = sqrt(R d)/h) on the force; a = sqrt(R d); the pressure Hertz's shape at that force."""
    from contactlab import theory

    Es = theory.reduced_modulus(E, nu)

    def force(d: np.ndarray) -> np.ndarray:
        d = np.asarray(d, dtype=float)
        return theory.hertz_force(d, R, Es) * theory.bonded_layer_hertz_factor(np.sqrt(R * np.clip(d, 0, None)) / h, nu)

    def pressure(r: np.ndarray, d: float) -> np.ndarray:
        return theory.hertz_pressure(r, float(theory.hertz_radius(d, R)), float(force(np.array([d]))[0]))

    return Reference("bonded-layer Hertz", force, lambda d: theory.hertz_radius(d, R), pressure)


def hertz(R: float, E: float, nu: float) -> Reference:
    """Hertz on a half-space (force, a = sqrt(R d), pressure)."""
    from contactlab import theory

    Es = theory.reduced_modulus(E, nu)

    def pressure(r: np.ndarray, d: float) -> np.ndarray:
        return theory.hertz_pressure(r, float(theory.hertz_radius(d, R)), float(theory.hertz_force(d, R, Es)))

    return Reference("Hertz", lambda d: theory.hertz_force(d, R, Es), lambda d: theory.hertz_radius(d, R), pressure)


def _nearest_profile(fe: Curves, d: float):
    if not fe.profiles:
        return None
    return min(fe.profiles, key=lambda p: abs(p.depth_mm - d))


def _rel(a: float, b: float) -> float:
    return float(a / b - 1.0) if b != 0 else float("nan")


def _max_abs(values: list[float]) -> float | None:
    v = [abs(x) for x in values if np.isfinite(x)]
    return max(v) if v else None


def compare_curves(
    problem: str, fe: Curves, lat: Curves, ref: Reference | None = None
) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    """Rows of compare.csv and the problem's summary (module docstring)."""
    rows: list[dict[str, Any]] = []
    for d, F, a in zip(fe.depth_mm, fe.force_N, fe.radius_mm, strict=True):
        rf = float(ref.force(np.array([d]))[0]) if ref else np.nan
        ra = float(ref.radius(np.array([d]))[0]) if ref else np.nan
        rows.append(_row(problem, "force", d, F, np.nan, rf, d))
        rows.append(_row(problem, "contact_radius", d, a, np.nan, ra, d))
    points, p_err, u_err = [], [], []
    for k, d in enumerate(lat.depth_mm):
        d = float(d)
        F_fe = float(np.interp(d, fe.depth_mm, fe.force_N))
        prof = _nearest_profile(fe, d)
        near = prof is not None and abs(prof.depth_mm - d) <= 1e-6 * max(abs(d), 1e-12) + 1e-12
        a_fe = fe_profile_radius(prof) if near else float(np.interp(d, fe.depth_mm, fe.radius_mm))
        F_l, a_l = float(lat.force_N[k]), float(lat.radius_mm[k])
        rf = float(ref.force(np.array([d]))[0]) if ref else np.nan
        ra = float(ref.radius(np.array([d]))[0]) if ref else np.nan
        rows.append(_row(problem, "force", d, F_fe, F_l, rf, d))
        rows.append(_row(problem, "contact_radius", d, a_fe, a_l, ra, d))
        point = {
            "depth_mm": d,
            "force_fe_N": F_fe,
            "force_lattice_N": F_l,
            "force_reference_N": rf,
            "force_rel_error": _rel(F_l, F_fe),
            "radius_fe_mm": a_fe,
            "radius_lattice_mm": a_l,
            "radius_reference_mm": ra,
            "radius_rel_error": _rel(a_l, a_fe),
            "fe_force_vs_reference": _rel(F_fe, rf) if ref else None,
            "lattice_force_vs_reference": _rel(F_l, rf) if ref else None,
            "fe_radius_vs_reference": _rel(a_fe, ra) if ref else None,
            "lattice_radius_vs_reference": _rel(a_l, ra) if ref else None,
        }
        lp = lat.profiles[k]
        if prof is not None:
            r = lp.r_mm
            p_fe = np.interp(r, prof.r_mm, prof.pressure_MPa, right=0.0)
            u_fe = np.interp(r, prof.r_mm, prof.deflection_mm)
            p_ref = ref.pressure(r, d) if (ref and ref.pressure) else np.full(r.shape, np.nan)
            for j in range(r.size):
                rows.append(_row(problem, "pressure", r[j], p_fe[j], lp.pressure_MPa[j], p_ref[j], d))
                rows.append(_row(problem, "deflection", r[j], u_fe[j], lp.deflection_mm[j], np.nan, d))
            inner = (r <= R_CHECK * a_fe) & (p_fe > 0)
            pe = (lp.pressure_MPa[inner] - p_fe[inner]) / p_fe[inner]
            u0 = abs(float(prof.deflection_mm[0])) or 1.0
            ue = (lp.deflection_mm - u_fe)[r <= 2 * a_fe] / u0
            point["fe_profile_depth_mm"] = prof.depth_mm
            point["pressure_rel_error"] = float(np.abs(pe).max()) if pe.size else None
            point["pressure_rel_error_at_centre"] = float(pe[0]) if pe.size else None
            point["deflection_rel_error"] = float(np.abs(ue).max()) if ue.size else None
            if ref and ref.pressure and pe.size:
                point["fe_pressure_vs_reference"] = float(np.abs(p_fe[inner] / p_ref[inner] - 1).max())
                point["lattice_pressure_vs_reference"] = float(np.abs(lp.pressure_MPa[inner] / p_ref[inner] - 1).max())
            p_err.append(point["pressure_rel_error"] if point["pressure_rel_error"] is not None else np.nan)
            u_err.append(point["deflection_rel_error"] if point["deflection_rel_error"] is not None else np.nan)
        ex = lat.extra["runs"][k] if "runs" in lat.extra else lat.extra
        point.update({k2: ex[k2] for k2 in ("d_a", "contact_radius_a") if k2 in ex})
        p0_fe = float(np.max(prof.pressure_MPa)) if prof is not None and near else None
        point.update(
            validity.assess(
                point,
                indenter=fe.indenter,
                radius_mm=float(fe.extra.get("radius_mm", np.nan)),
                E=float(fe.extra.get("E_MPa", np.nan)),
                nu=float(fe.extra.get("nu", np.nan)),
                p0_fe=p0_fe,
                lattice=ex,
            )
        )
        points.append(point)
    summary: dict[str, Any] = {
        "force_rel_error": _max_abs([p["force_rel_error"] for p in points]),
        "radius_rel_error": _max_abs([p["radius_rel_error"] for p in points]),
        "pressure_rel_error": _max_abs(p_err),
        "deflection_rel_error": _max_abs(u_err),
        "pressure_checked_within": f"r <= {R_CHECK} a",
        "points": points,
    }
    if ref is not None:
        summary["reference"] = ref.name
        for q, key in (("force", "force"), ("radius", "radius")):
            summary[f"{q}_vs_reference"] = {
                "fe": _max_abs([p[f"fe_{key}_vs_reference"] for p in points]),
                "lattice": _max_abs([p[f"lattice_{key}_vs_reference"] for p in points]),
            }
        summary["pressure_vs_reference"] = {
            who: _max_abs(
                [p[f"{who}_pressure_vs_reference"] for p in points if p.get(f"{who}_pressure_vs_reference") is not None]
            )
            for who in ("fe", "lattice")
        }
    summary["validity"] = {
        "linear_up_to_a_over_R": validity.LINEAR_A_OVER_R,
        "large_strain_depths_mm": [p["depth_mm"] for p in points if p.get("regime") == "large-strain"],
    }
    return rows, summary


def _row(problem: str, quantity: str, x: float, fe: float, lattice: float, reference: float, depth: float) -> dict:
    return {
        "problem": problem,
        "quantity": quantity,
        "x": float(x),
        "fe": float(fe),
        "lattice": float(lattice),
        "reference": float(reference),
        "depth_mm": float(depth),
    }
