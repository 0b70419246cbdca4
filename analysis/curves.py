"""Forces + contact area -> p, tau, mu curves, the protocol phases and the friction landmarks.

Input conventions (the force log of docs/outputs.md): ``t_s`` (s), ``Fx_N`` (> 0 resists sliding
in +x, the first sliding direction), ``Fy_N``, ``Fz_N`` (> 0 compressive; F_N = Fz); the area log
``t_s, area_mm2`` (what ``contactlab frames`` writes). Output ``curves.csv``: ``t_s, Fx_N, Fy_N,
FN_N, A_mm2, p_MPa = FN/A, tau_MPa = Fx/A, mu = |Fx|/FN, phase`` (N/mm^2 = MPa). A lattice run is
mapped onto these units by a length scale and a modulus, or its files name the lattice units
(:mod:`analysis.lattice_run`).

The steps, one module each: reading and merging the logs (:mod:`analysis.logs`), the phases and
reversals (:mod:`analysis.phases`), the landmarks (:mod:`analysis.landmarks`: tau0 of every
sliding phase from its stationary plateau, the stiction spike, stick-slip, reversal times,
pull-off, A against Hertz pi R d during indentation, and mu from the lattice seed's eq. (11) with
tau0). This module is the driver: :func:`read_inputs` (the logs read and checked: bad cells
counted, logs that do not overlap in time refused), :func:`check_parameters` (R, E, nu, d0),
:func:`compute_curves`, :func:`curves_of` and :func:`analyse_curves` (all of them in turn).
summary.json's ``input_quality`` says what was wrong in the logs (:func:`analysis.logs.quality`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from analysis.landmarks import SLIDING, landmarks
from analysis.lattice_run import LATTICE_UNITS_NOTE, lattice_units_for, map_to_physical, mapping_account
from analysis.logs import (
    align_clocks,
    check_overlap,
    check_sign,
    merge_forces_area,
    parse_columns,
    quality,
    read_area,
    read_forces,
    read_lattice_run,
)
from analysis.phases import detect_phases, noise_sigma, reversal_time
from contactlab.errors import InputError

__all__ = [
    "CURVES_COLUMNS",
    "SLIDING",
    "parse_columns",
    "read_forces",
    "read_area",
    "read_lattice_run",
    "merge_forces_area",
    "detect_phases",
    "reversal_time",
    "landmarks",
    "compute_curves",
    "CurvesResult",
    "CurvesInput",
    "read_inputs",
    "check_parameters",
    "curves_of",
    "analyse_curves",
]

CURVES_COLUMNS = ["t_s", "Fx_N", "Fy_N", "FN_N", "A_mm2", "p_MPa", "tau_MPa", "mu", "phase"]


# ------------------------------------------------------------------------------------ driver
def compute_curves(
    forces: pd.DataFrame,
    area: pd.DataFrame | None = None,
    radius: float | None = None,
    modulus: float | None = None,
    poisson: float = 0.5,
    depth: float | None = None,
    phases: pd.Series | np.ndarray | None = None,
    tolerance: float | None = None,
    velocity: float | None = None,
) -> tuple[pd.DataFrame, dict]:
    """Merge forces and area, compute p, tau, mu, find the phases and the landmarks.

    forces: ``t_s, Fx_N, Fy_N`` and ``FN_N`` or ``Fz_N`` (N; see :func:`read_forces`); area:
    ``t_s, area_mm2`` (mm^2) or None (then the force log may carry ``A_mm2``); phases: labels
    aligned with ``forces`` to use instead of detecting them. Returns (curves, summary): curves
    with ``CURVES_COLUMNS`` (+ ``d_mm`` when the force log had a depth column), summary as
    :func:`landmarks`. p and tau are NaN where A <= 0; mu NaN where |F_N| is within noise of 0.
    """
    f = forces.copy()
    if "FN_N" not in f.columns:
        if "Fz_N" not in f.columns:
            raise InputError(f"forces: need FN_N or Fz_N; columns found: {', '.join(map(str, f.columns))}")
        f["FN_N"] = f["Fz_N"]
    if "Fy_N" not in f.columns:
        f["Fy_N"] = 0.0
    if phases is not None:
        f["phase_given"] = np.asarray(phases, dtype=object)
    if area is not None:
        m = merge_forces_area(f.drop(columns=[c for c in ("A_mm2",) if c in f.columns]), area, tolerance)
    else:
        m = f.sort_values("t_s", kind="stable").reset_index(drop=True)
        if "A_mm2" not in m.columns:
            m["A_mm2"] = np.nan
    A = m["A_mm2"].to_numpy(float)
    FN = m["FN_N"].to_numpy(float)
    Fx = m["Fx_N"].to_numpy(float)
    with np.errstate(divide="ignore", invalid="ignore"):
        good_A = np.isfinite(A) & (A > 0)
        m["p_MPa"] = np.where(good_A, FN / A, np.nan)
        m["tau_MPa"] = np.where(good_A, Fx / A, np.nan)
        fn_thr = max(5 * noise_sigma(FN), 1e-3 * float(np.nanmax(np.abs(FN))) if np.isfinite(FN).any() else 0.0, 1e-300)
        m["mu"] = np.where(np.abs(FN) > fn_thr, np.abs(Fx) / FN, np.nan)
    if "phase_given" in m.columns:
        m["phase"] = m.pop("phase_given").astype(str)
    else:
        m["phase"] = detect_phases(m["t_s"].to_numpy(float), Fx, FN, A)
    cols = CURVES_COLUMNS + [c for c in ("d_mm",) if c in m.columns]
    curves = m[cols].copy()
    summary = landmarks(curves, radius=radius, modulus=modulus, poisson=poisson, depth=depth, velocity=velocity)
    return curves, summary


class CurvesResult:
    """Curves of one or more runs and their landmarks; ``save`` writes curves.csv and summary.json."""

    def __init__(self, curves: pd.DataFrame, summary: dict, label: str = "") -> None:
        self.curves = curves
        self.summary = summary
        self.label = label

    def save(self, out_dir: str | Path) -> list[Path]:
        # contactlab.rundir (subprocess, platform, ...): 45 ms to import, not wanted by `import analysis.curves`
        from contactlab.rundir import write_csv, write_json

        out = Path(out_dir)
        return [write_csv(out / "curves.csv", self.curves), write_json(out / "summary.json", self.summary)]


def check_parameters(
    radius: float | None,
    modulus: float | None,
    poisson: float | None,
    depth: float | None | list = None,
    length_scale: float | None = None,
) -> None:
    """Refuse impossible material and geometry (InputError naming the option): R > 0 (mm), E > 0
    (MPa), 0 <= nu <= 0.5 (0.5: incompressible, the elastomer's default), d0 >= 0 (mm), a length
    scale > 0 (mm per a), all finite."""
    depths = depth if isinstance(depth, list | tuple) else [depth]
    checks = [("--radius", radius, "a finite number > 0 (mm)", lambda v: v > 0),
              ("--modulus", modulus, "a finite number > 0 (MPa)", lambda v: v > 0),
              ("--poisson", poisson, "a number in [0, 0.5]", lambda v: 0 <= v <= 0.5),
              ("--length-scale", length_scale, "a finite number > 0 (mm per a)", lambda v: v > 0)]  # fmt: skip
    checks += [("--depth", d, "a finite number >= 0 (mm)", lambda v: v >= 0) for d in depths]
    for flag, value, allowed, ok in checks:
        if value is not None and not (math.isfinite(value) and ok(value)):
            raise InputError(f"{flag} {value:g}: must be {allowed}")


@dataclass
class CurvesInput:
    """One run's inputs, read and checked: forces (``t_s, Fx_N, Fy_N, FN_N``), area (``t_s,
    area_mm2``; None for a lattice run's forces that carry it), the phases a lattice run labelled,
    facts (radius, depth from a lattice run's config), source (the files), label, quality
    (``input_quality`` of summary.json), tolerance of the merge in time (s; None: from the sampling)."""

    forces: pd.DataFrame
    area: pd.DataFrame | None
    phases: pd.Series | None = None
    facts: dict = field(default_factory=dict)
    source: dict = field(default_factory=dict)
    label: str = ""
    quality: dict = field(default_factory=dict)
    tolerance: float | None = None
    lattice: bool = False
    units: Any = None


def read_inputs(
    forces: str | Path | pd.DataFrame | None = None,
    area: str | Path | pd.DataFrame | None = None,
    run: str | Path | None = None,
    columns: Mapping[str, str] | None = None,
    fz_sign: float = 1.0,
    length_scale: float | None = None,
    modulus: float | None = None,
) -> CurvesInput:
    """Read a force and an area log (files or DataFrames), or a lattice run directory, and check
    them: bad cells counted (:func:`analysis.logs.quality`), logs that do not overlap (or barely:
    ms beside s) refused, two logs of time stamps put on one clock (:func:`analysis.logs.align_clocks`),
    compression logged as negative refused unless ``fz_sign`` = -1 (:func:`analysis.logs.check_sign`).

    A lattice run is in lattice units, or, given ``length_scale`` (mm per a) and ``modulus`` (MPa),
    mapped onto s, N, mm^2 (:mod:`analysis.lattice_run`)."""
    if run is not None:
        fdf, adf, phases, facts = read_lattice_run(run)
        inp = CurvesInput(fdf, adf, phases, facts, {"run": str(run)}, Path(run).name, tolerance=1e-9, lattice=True)
        if length_scale is None:
            return inp
        if modulus is None:
            raise InputError("--length-scale: give --modulus too (the Young's modulus, MPa, the lattice maps onto)")
        return map_to_physical(inp, lattice_units_for(run, length_scale, modulus))
    if forces is None:
        raise InputError("curves: give --forces F.csv (with --area A.csv) or --run DIR")
    if area is None:
        raise InputError("curves: --area A.csv is required with --forces (the contact area log)")
    fdf = read_forces(forces, columns, fz_sign=fz_sign)
    adf = align_clocks(fdf, read_area(area, columns))  # two logs of time stamps: one clock
    wf = f"--forces {forces}" if not isinstance(forces, pd.DataFrame) else "forces"
    wa = f"--area {area}" if not isinstance(area, pd.DataFrame) else "area"
    q = {"forces": quality(fdf), "area": quality(adf), "forces_without_area": check_overlap(fdf, adf, wf, wa)}
    check_sign(fdf, adf, wf, fz_sign)  # compression logged as negative without --fz-sign -1
    label = Path(str(forces)).stem if not isinstance(forces, pd.DataFrame) else ""
    return CurvesInput(fdf, adf, source={"forces": str(forces), "area": str(area)}, label=label, quality=q)


def curves_of(
    inp: CurvesInput,
    radius: float | None = None,
    modulus: float | None = None,
    poisson: float | None = None,
    depth: float | None = None,
    velocity: float | None = None,
) -> CurvesResult:
    """The curves and landmarks of one run's checked inputs (R and d0 from a lattice run unless
    given, and its sliding velocity, mapped with the run; nu: 0.5, or a mapped lattice run's own)."""
    if poisson is None:
        poisson = inp.units.nu if inp.units is not None else 0.5
    if inp.lattice:
        radius = radius if radius is not None else inp.facts.get("radius")
        depth = depth if depth is not None else inp.facts.get("depth")
        velocity = velocity if velocity is not None else inp.facts.get("velocity")
    curves, summary = compute_curves(
        inp.forces, inp.area, radius=radius, modulus=modulus, poisson=poisson, depth=depth, phases=inp.phases,
        tolerance=inp.tolerance, velocity=velocity,
    )  # fmt: skip
    if inp.units is not None:
        u = inp.units
        summary["units"] = (
            f"SI: s, N, mm^2, MPa (a lattice run mapped: {u.length_mm:g} mm per a, E = {u.modulus_MPa:g} MPa)"
        )
        summary["lattice_units"] = u.to_dict()
    else:
        summary["units"] = LATTICE_UNITS_NOTE if inp.lattice else "SI: s, N, mm^2, MPa"
    if inp.units is not None:
        summary["lattice_units"].update(mapping_account(inp.units, inp.facts.get("lattice_velocity")))
    summary["dimensionless"] = dimensionless(summary, inp, radius, modulus, poisson)
    summary["source"] = inp.source
    if inp.quality:
        summary["input_quality"] = inp.quality
    return CurvesResult(curves, summary, label=inp.label)


#: |mu| above which the report says why (mu = |F_x| / F_N grows without bound as F_N -> 0)
MU_LARGE = 5.0


def dimensionless(summary: dict, inp: CurvesInput, radius: float | None, modulus: float | None,
                  poisson: float) -> dict:  # fmt: skip
    """The numbers an experiment and a lattice run can be compared by, whatever their units: per
    sliding phase tau0/E* (E* = E/(1 - nu^2): a lattice run's own E and nu unless mapped or
    given), A/R^2 (the plateau's mean area) and mu (kinetic); and, where |mu| > MU_LARGE, why."""
    E_star = math.nan
    if inp.lattice and modulus is None and inp.units is None and inp.source.get("run"):
        try:  # the lattice's own modulus, in k1/a like its tau0
            u = lattice_units_for(inp.source["run"], 1.0, 1.0)
            E_star = u.E_lattice / (1.0 - u.nu**2)
        except InputError:
            pass
    elif modulus is not None:
        E_star = modulus / (1.0 - poisson**2)
    phases = summary.get("phases", [])
    R = radius if radius else math.nan
    out: dict[str, Any] = {
        "E_star": E_star,
        "tau0_over_E_star": [abs(p["tau0_MPa"]) / E_star for p in phases],
        "A_over_R2": [p["A_mean_mm2"] / R**2 for p in phases],
        "mu": [p.get("mu_kinetic", math.nan) for p in phases],
    }
    big = [p for p in phases if abs(p.get("mu_kinetic", 0.0)) > MU_LARGE]
    if big:
        mus = ", ".join(format(p["mu_kinetic"], ".3g") for p in big)
        fns = ", ".join(format(p["kinetic_friction_N"] / p["mu_kinetic"], ".3g") for p in big)
        fxs = ", ".join(format(p["kinetic_friction_N"], ".3g") for p in big)
        out["mu_note"] = (
            f"mu = |F_x|/F_N reads {mus} because the net normal force is small ({fns} against F_x {fxs}): "
            "the adhesion pulls the ball in about as hard as the substrate pushes it out, so F_N is a small "
            "difference and mu has a pole where it changes sign (the lattice paper's d_c; below it F_N < 0 "
            "and mu < 0). This is physics, not a unit error: the mapping scales F_x and F_N alike and leaves "
            "mu as it is. tau0/E* does not have the pole: compare it instead."
        )
    return out


def analyse_curves(
    forces: str | Path | pd.DataFrame | None = None,
    area: str | Path | pd.DataFrame | None = None,
    run: str | Path | None = None,
    columns: Mapping[str, str] | None = None,
    radius: float | None = None,
    modulus: float | None = None,
    poisson: float | None = None,
    depth: float | None = None,
    fz_sign: float = 1.0,
    length_scale: float | None = None,
    velocity: float | None = None,
) -> CurvesResult:
    """Read the inputs (files or DataFrames, or a lattice run directory) and compute the curves.

    A lattice run with ``length_scale`` (mm per a) maps onto ``modulus`` (MPa); see :func:`read_inputs`."""
    check_parameters(radius, modulus, poisson, depth, length_scale)
    inp = read_inputs(
        forces, area, run=run, columns=columns, fz_sign=fz_sign, length_scale=length_scale, modulus=modulus
    )
    return curves_of(inp, radius=radius, modulus=modulus, poisson=poisson, depth=depth, velocity=velocity)
