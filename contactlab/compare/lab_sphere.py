"""``lab-sphere``: the lab's steel sphere into its rubber layer (FE, B-bar), beside Hertz and the sample
experiment's loading branch (no lattice: the central lattice's nu is 1/4, the rubber's 0.48)."""

from __future__ import annotations

import logging
import math
import time
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from contactlab.compare.discrepancy import bonded_layer_hertz, hertz
from contactlab.compare.problem import (
    ProblemResult,
    fe_run,
)
from contactlab.compare.runs import fe_curves, fe_profile_radius, read_fe_run

log = logging.getLogger("contactlab.compare")


def sample_loading_branch() -> dict[str, Any]:
    """The sample experiment's loading branch (``data_samples``): the depth of every frame and
    force sample from the contact to the end of the hold, d = v (t - t_contact) capped at d0
    (velocity, contact time and d0 from truth.json), the frames' spot area (truth_area.csv,
    area_mm2: what the camera shows) as a = sqrt(A / pi), and Fz (forces.csv, > 0 compressive)."""
    import json

    from contactlab.samples import sample_dir

    base = sample_dir()
    truth = json.loads((base / "truth.json").read_text())
    par = truth["parameters"]
    v, d0 = float(par["velocity"]), float(par["depth"])
    t_c = float(truth["phase_start_s"]["indentation"])
    t_end = float(truth["phase_start_s"]["slide"])
    frames = pd.read_csv(base / "truth_area.csv")
    fr = frames[(frames["t_s"] > t_c) & (frames["t_s"] < t_end)]
    forces = pd.read_csv(base / "forces.csv")
    fo = forces[(forces["t_s"] >= t_c) & (forces["t_s"] <= t_c + d0 / v)]

    def depth(t: np.ndarray) -> np.ndarray:
        return np.minimum((np.asarray(t, dtype=float) - t_c) * v, d0)

    return {
        "frame_depth_mm": depth(fr["t_s"].to_numpy()),
        "frame_radius_mm": np.sqrt(fr["area_mm2"].to_numpy(dtype=float) / np.pi),
        "frame_names": fr["frame"].tolist(),
        "force_depth_mm": depth(fo["t_s"].to_numpy()),
        "force_N": fo["Fz_N"].to_numpy(dtype=float),
        "velocity_mm_s": v,
        "depth_mm": d0,
        "w_truth_N_per_mm": float(par["w_loading"]),
    }


def jkr_work_of_adhesion(a: float, d: float, d_nonadhesive: float, E_star: float) -> float:
    """w (N/mm) that JKR gives a contact of radius a at depth d, where the non-adhesive contact of
    that radius needs the depth d_nonadhesive (a^2/R for Hertz): d = d_na - sqrt(2 pi w a / E*),
    so w = E* (d_na - d)^2 / (2 pi a)."""
    return float(E_star * (d_nonadhesive - d) ** 2 / (2.0 * math.pi * a))


def lab_sphere(work: Path, quiet: bool, coarse: bool = False) -> ProblemResult:
    """The ``lab-sphere`` problem (module docstring) at mesh refinement 2 (the contact radius at
    0.2 mm moves 1.6 % from refinement 1 to 2); coarse: the default mesh (for the demo)."""
    from contactlab import theory
    from fem_indent import lab_sphere_config

    t0 = time.perf_counter()
    exp = sample_loading_branch()
    rate = 0.001
    out_depths = sorted({round(float(x), 6) for x in np.arange(0.02, 0.32, 0.02)} | {0.5, 1.0})
    out_depths += [float(x) for x in exp["frame_depth_mm"]]
    changes = {"time.output_times": [0.0, *sorted({d / rate for d in out_depths})]}
    changes["mesh.refinement"] = 1.0 if coarse else 2.0
    cfg = lab_sphere_config(changes)
    t = time.perf_counter()
    fe_dir = read_fe_run(fe_run(cfg, work / "fe_lab_sphere", quiet))
    fe = fe_curves(fe_dir)
    fe_wall = time.perf_counter() - t
    R, E, nu, h = 22.0, float(cfg.substrate.C_inf), float(cfg.substrate.nu), float(cfg.geometry.depth)
    Es = theory.reduced_modulus(E, nu)
    ref = hertz(R, E, nu)
    layer = bonded_layer_hertz(R, E, nu, h)
    # the FE's contact radius at each profile depth (finer than the history's node radius)
    prof_d = np.array([p.depth_mm for p in fe.profiles])
    prof_a = np.array([fe_profile_radius(p) for p in fe.profiles])
    rows: list[dict] = []
    name = "lab-sphere"
    for d, F, a in zip(fe.depth_mm, fe.force_N, fe.radius_mm, strict=True):
        rows.append(_lab_row(name, "force", d, F, ref.force(np.array([d]))[0], np.nan))
        rows.append(_lab_row(name, "contact_radius", d, a, ref.radius(np.array([d]))[0], np.nan))
    pts = []
    for d, a_exp, frame in zip(exp["frame_depth_mm"], exp["frame_radius_mm"], exp["frame_names"], strict=True):
        a_fe = float(np.interp(d, prof_d, prof_a))
        a_h = float(theory.hertz_radius(d, R))
        d_fe_at_a = float(np.interp(a_exp, prof_a, prof_d))  # the FE's depth for the experiment's radius
        rows.append(_lab_row(name, "contact_radius", d, a_fe, a_h, a_exp))
        pts.append(
            {
                "frame": frame,
                "depth_mm": float(d),
                "radius_experiment_mm": float(a_exp),
                "radius_fe_mm": a_fe,
                "radius_hertz_mm": a_h,
                "area_excess_over_fe": float((a_exp / a_fe) ** 2 - 1),
                "radius_excess_over_fe": float(a_exp / a_fe - 1),
                "w_jkr_half_space_N_per_mm": jkr_work_of_adhesion(a_exp, d, a_exp**2 / R, Es),
                "w_jkr_fe_N_per_mm": jkr_work_of_adhesion(a_exp, d, d_fe_at_a, Es),
            }
        )
    step = max(1, len(exp["force_depth_mm"]) // 40)
    for d, F in zip(exp["force_depth_mm"][::step], exp["force_N"][::step], strict=True):
        if d > 0:
            rows.append(
                _lab_row(name, "force", d, float(np.interp(d, fe.depth_mm, fe.force_N)), ref.force(np.array([d]))[0], F)
            )
    last = max(fe.profiles, key=lambda p: p.depth_mm)
    p_h = ref.pressure(last.r_mm, last.depth_mm)
    for r, p, u, ph in zip(last.r_mm, last.pressure_MPa, last.deflection_mm, p_h, strict=True):
        rows.append({**_lab_row(name, "pressure", r, p, ph, np.nan), "depth_mm": last.depth_mm})
        rows.append({**_lab_row(name, "deflection", r, u, np.nan, np.nan), "depth_mm": last.depth_mm})
    checked = fe.depth_mm > 0
    F_h = ref.force(fe.depth_mm[checked])
    F_layer = layer.force(fe.depth_mm[checked])
    ratio = fe.force_N[checked] / F_h
    summ = {
        "force_rel_error": None,
        "radius_rel_error": None,
        "pressure_rel_error": None,
        "lattice": "none: the central lattice's Poisson ratio is 1/4, the rubber's 0.48",
        "reference": "Hertz (half-space)",
        "force_vs_reference": {"fe": float(np.abs(ratio - 1).max()), "lattice": None},
        "fe_exceeds_hertz": bool(np.all(fe.force_N[checked] > F_h)),
        "fe_over_hertz_at_1mm": float(np.interp(1.0, fe.depth_mm[checked], ratio)),
        "fe_over_bonded_layer_hertz_max": float(np.abs(fe.force_N[checked] / F_layer - 1).max()),
        "radius_vs_reference": {
            "fe": float(np.abs(prof_a / theory.hertz_radius(prof_d, R) - 1).max()),
            "lattice": None,
        },
        "experiment": {
            "points": pts,
            "area_excess_over_fe": [p["area_excess_over_fe"] for p in pts],
            "w_jkr_half_space_N_per_mm": [p["w_jkr_half_space_N_per_mm"] for p in pts],
            "w_jkr_fe_N_per_mm": [p["w_jkr_fe_N_per_mm"] for p in pts],
            "w_sample_truth_N_per_mm": exp["w_truth_N_per_mm"],
        },
        "fe_mesh": {"dof": fe.extra["dof"], "refinement": float(cfg.mesh.refinement), "integration": "bbar"},
        "fe_wall_s": fe_wall,
        "wall_s": time.perf_counter() - t0,
    }
    panels = [{"label": name, "fe": fe, "lattice": None, "reference": ref, "layer": layer, "experiment": exp}]
    return ProblemResult(name, rows, summ, panels)


def _lab_row(problem: str, quantity: str, x: float, fe: float, reference: float, experiment: float) -> dict:
    return {
        "problem": problem,
        "quantity": quantity,
        "x": float(x),
        "fe": float(fe),
        "lattice": np.nan,
        "reference": float(reference),
        "depth_mm": float(x) if quantity in ("force", "contact_radius") else np.nan,
        "experiment": float(experiment),
    }
