"""The built-in problems of ``contactlab compare --out DIR``, each run both ways.

Every problem is a :class:`Problem` in :data:`PROBLEMS`: its ``run(work_dir, quiet)`` makes the
run directories it needs under ``work_dir`` (ordinary ``indent`` and ``slide`` run directories,
read back through :mod:`contactlab.compare.runs` like any pair a user gives) and returns a
:class:`ProblemResult`. A problem whose lattice side does not exist yet is listed with
``available = False`` and what it waits for; ``--problems`` refuses it naming that.

- ``sphere-block``: the rigid ball (R = 80 a) on the isotropic central block (k2 = k1) on its
  fixed base, frictionless and non-adhesive, at d = 2 and 4 a; the FE's axisymmetric layer of
  the lattice's E and nu and the same thickness, ten thicknesses wide; the bonded-layer Hertz.
  The lattice's discreteness: R = 80 on a block of 24 and R = 320 on one of 48 at d = 2, the
  same a/h, with the contact twice as many spacings across.
- ``lab-sphere``: the lab's steel sphere into its rubber layer (FE, B-bar), beside Hertz and the
  sample experiment's loading branch (no lattice: the central lattice's nu is 1/4, the rubber's
  0.48).
- ``cylinder-block`` (:mod:`contactlab.compare.cylinder`): a cylinder along y on the same block, periodic
  in y (plane strain), against the plane-strain FE of the lattice's E and nu, frictionless and in
  full stick, at two sizes (the contact's half-width in spacings doubled at the same a/h).
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from contactlab.compare.discrepancy import bonded_layer_hertz, compare_curves, hertz
from contactlab.compare.runs import Curves, fe_curves, fe_profile_radius, lattice_curves, read_fe_run, read_lattice_run

log = logging.getLogger("contactlab.compare")

#: the sphere-block's mapping: mm per lattice spacing and the target Young's modulus (MPa)
BLOCK_LENGTH_MM = 0.1
BLOCK_MODULUS_MPA = 1.0
#: FE model radius in layer thicknesses (the side does not matter: 10 h)
FE_WIDTH_THICKNESSES = 10.0
#: increments of the FE's penetration ramp
FE_INCREMENTS = 150


@dataclass
class Case:
    """One lattice block and ball and the depths it is pressed to (a)."""

    label: str
    radius: float
    nx: int
    nz: int
    depths: tuple[float, ...]


@dataclass
class ProblemResult:
    """What one problem gives the report: its CSV rows, its summary, and what its figure row draws
    (the FE's and the lattice's curves per case, the reference, the experiment)."""

    name: str
    rows: list[dict[str, Any]]
    summary: dict[str, Any]
    panels: list[dict[str, Any]] = field(default_factory=list)


@dataclass(frozen=True)
class Problem:
    """A built-in problem: name, title, ``run(work_dir, quiet) -> ProblemResult``; a problem whose
    lattice side is missing has ``available = False`` and ``waits_for`` saying what it needs."""

    name: str
    title: str
    run: Callable[[Path, bool], ProblemResult] | None
    available: bool = True
    waits_for: str = ""


# ------------------------------------------------------------------------------------- runs
def _fe_run(cfg: Any, out: Path, quiet: bool) -> Path:
    """One ``indent`` run directory (config.toml, run.json, history.csv, surface.csv, ...)."""
    from contactlab.rundir import RunDir
    from fem_indent import run_indent

    out.mkdir(parents=True, exist_ok=True)
    rd = RunDir(out, command="indent", argv=["indent", "(compare built-in)"])
    rd.write_text("config.toml", cfg.to_toml())
    with rd.stage("simulate"):
        res = run_indent(cfg)
    with rd.stage("outputs"):
        res.save(out, figures=False)
    rd.record(dof=res.dof, steps=res.steps, contact_events=res.events)
    rd.finish(0)
    return out


def _lattice_run(cfg: Any, out: Path, quiet: bool) -> Path:
    """One ``slide`` run directory (config.toml, run.json, timeseries.csv, snapshots.npz, ...)."""
    from adhesion import run_slide
    from contactlab.rundir import RunDir

    out.mkdir(parents=True, exist_ok=True)
    rd = RunDir(out, command="slide", argv=["slide", "(compare built-in)"])
    rd.write_text("config.toml", cfg.to_toml())
    with rd.stage("simulate"):
        res = run_slide(cfg, quiet=quiet)
    with rd.stage("outputs"):
        res.save(out, figures=False)
    rd.finish(0)
    return out


def block_indentation_config(case: Case, d: float) -> Any:
    """The relaxed, frictionless, non-adhesive indentation of the isotropic central block
    (:func:`adhesion.hertz.indentation_overrides`: the quarter under the ball, the slowest
    thickness mode damped critically, a hold of 3.75 of its decay times) with one snapshot, at
    the end of the hold."""
    from adhesion.hertz import indentation_overrides

    ov = indentation_overrides(case.nx, case.nz, d)
    ov["ball.radius"] = case.radius
    return relaxed_indentation_config(ov)


def relaxed_indentation_config(ov: dict[str, Any]) -> Any:
    """The slide configuration of the overrides ``ov`` (an approach and a hold, no slide) with
    one snapshot, at the end of the hold, no checkpoints and no return."""
    from adhesion import default_config
    from adhesion.hertz import RELAX_DT

    steps = max(round(ov["protocol.approach_time"] / RELAX_DT), 1) + round(ov["protocol.hold_time"] / RELAX_DT)
    ov = {**ov, "run.snapshot_every": steps, "run.sample_every": math.gcd(steps, 20), "run.checkpoint_every": 0,
          "protocol.return": False}  # fmt: skip
    return default_config().replace(ov)


def fe_twin_config(
    mode: str,
    indenter: str,
    radius_mm: float,
    depth_mm: float,
    E: float,
    nu: float,
    depths_mm: list[float],
    mu: float = 0.0,
) -> Any:
    """The FE twin of a lattice block: ``mode`` (axisymmetric or plane-strain) under a rigid
    ``indenter`` (sphere or cylinder) of ``radius_mm``, the lattice's E and nu, thickness
    ``depth_mm``, FE_WIDTH_THICKNESSES thicknesses wide, B-bar; friction ``mu`` with eps = 0
    (0: frictionless; large: full stick); a penetration ramp to 1.05 of the deepest lattice depth
    (mm) in FE_INCREMENTS increments, with output times at the lattice's depths."""
    from fem_indent import default_config

    dmax = 1.05 * max(depths_mm)
    rate = 1.0  # mm/s: the solid is elastic, the time only orders the increments
    return default_config().replace(
        {
            "geometry.mode": mode,
            "geometry.indenter": indenter,
            "geometry.indenter_radius": radius_mm,
            "geometry.layer_thickness": 0.0,
            "geometry.depth": depth_mm,
            "geometry.half_width": FE_WIDTH_THICKNESSES * depth_mm,
            "substrate.C_inf": E,
            "substrate.nu": nu,
            "substrate.prony": [],
            "mesh.integration": "bbar",
            "contact.mu": mu,
            "contact.eps": 0.0,
            "load.control": "penetration",
            "load.penetration_history": "ramp",
            "load.penetration": dmax,
            "load.penetration_rate": rate,
            "time.end": dmax / rate,
            "time.dt": dmax / rate / FE_INCREMENTS,
            "time.output_times": [0.0, *sorted(d / rate for d in depths_mm)],
        }
    )


def block_fe_config(case: Case, E: float, nu: float, L: float, depths_mm: list[float]) -> Any:
    """The axisymmetric, frictionless FE twin of a sphere on a block (:func:`fe_twin_config`)."""
    return fe_twin_config("axisymmetric", "sphere", case.radius * L, case.nz * L, E, nu, depths_mm)


def _merge(curves: list[Curves]) -> Curves:
    """The lattice states of several runs as one set of points."""
    first = curves[0]
    return Curves(
        first.source,
        first.indenter,
        np.concatenate([c.depth_mm for c in curves]),
        np.concatenate([c.force_N for c in curves]),
        np.concatenate([c.radius_mm for c in curves]),
        [p for c in curves for p in c.profiles],
        {"runs": [c.extra for c in curves]},
    )


def run_block_case(case: Case, work: Path, quiet: bool, L: float = BLOCK_LENGTH_MM, E: float = BLOCK_MODULUS_MPA):
    """Lattice runs of one case (one per depth), their FE twin, and the comparison:
    (rows, summary, fe curves, lattice curves, reference)."""
    from adhesion.units import units_for

    lat_curves, lat_wall = [], 0.0
    for d in case.depths:
        cfg = block_indentation_config(case, d)
        t = time.perf_counter()
        run = read_lattice_run(_lattice_run(cfg, work / f"lattice_R{case.radius:g}_h{case.nz}_d{d:g}", quiet))
        lat_wall += time.perf_counter() - t
        units = units_for(run.config, L, E)
        lat_curves.append(lattice_curves(run, units))
        log.info("compare %s: lattice d = %g done (%.1f s)", case.label, d, time.perf_counter() - t)
    lat = _merge(lat_curves)
    nu = units.nu
    t = time.perf_counter()
    fe_dir = _fe_run(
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
    larger pair member), by default R = 80 on 192 x 192 x 48 at d = 2, 4; R = 80 on 128 x 128 x 24
    and R = 320 on 256 x 256 x 48 at d = 2."""
    cases = cases or (
        Case("sphere-block", 80.0, 192, 48, (2.0, 4.0)),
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
        panels.append({"label": case.label, "fe": fe, "lattice": lat, "reference": ref})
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
        "contact_radius_excess_a": s["contact_radius_excess_a"],
        "lattice_wall_s": s["lattice_wall_s"],
        "fe_wall_s": s["fe_wall_s"],
    }


# ---------------------------------------------------------------------------------- the lab
def sample_loading_branch() -> dict[str, Any]:
    """The sample experiment's loading branch (``data_samples``): the depth of every frame and
    force sample from the contact to the end of the hold, d = v (t - t_contact) capped at d0
    (velocity, contact time and d0 from truth.json), the frames' spot area (truth_area.csv,
    area_mm2: what the camera shows) as a = sqrt(A / pi), and Fz (forces.csv, > 0 compressive)."""
    import json

    from data_samples import sample_dir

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
    fe_run = read_fe_run(_fe_run(cfg, work / "fe_lab_sphere", quiet))
    fe = fe_curves(fe_run)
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
        "force_vs_reference": {"fe": float(np.abs(ratio - 1).max())},
        "fe_exceeds_hertz": bool(np.all(fe.force_N[checked] > F_h)),
        "fe_over_hertz_at_1mm": float(np.interp(1.0, fe.depth_mm[checked], ratio)),
        "fe_over_bonded_layer_hertz_max": float(np.abs(fe.force_N[checked] / F_layer - 1).max()),
        "radius_vs_reference": {"fe": float(np.abs(prof_a / theory.hertz_radius(prof_d, R) - 1).max())},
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


def _cylinder_block(work: Path, quiet: bool) -> ProblemResult:
    """The ``cylinder-block`` problem (:mod:`contactlab.compare.cylinder`, which builds on this module)."""
    from contactlab.compare.cylinder import cylinder_block

    return cylinder_block(work, quiet)


PROBLEMS: dict[str, Problem] = {
    p.name: p
    for p in (
        Problem(
            "sphere-block",
            "Sphere on the isotropic block: lattice, FE and the bonded-layer Hertz",
            sphere_block,
        ),
        Problem(
            "cylinder-block",
            "Cylinder on the block, periodic in y: lattice and plane-strain FE, frictionless and full stick",
            _cylinder_block,
        ),
        Problem(
            "lab-sphere",
            "The lab's sphere into its rubber layer: FE (B-bar), Hertz and the sample experiment",
            lab_sphere,
        ),
    )
}


def available() -> list[str]:
    """The problems that can run now, in order."""
    return [n for n, p in PROBLEMS.items() if p.available]
