"""A lattice run's curves in its own units, named so, or mapped onto physical units.

``contactlab curves --run DIR`` reads a ``contactlab slide`` run. Its numbers are in lattice units
(spacing a, stiffness k1, node mass m; time in sqrt(m/k1)):

- without a mapping, the columns of curves.csv and the keys of summary.json name those units
  (:func:`lattice_named`: ``t``, ``Fx_k1a``, ``A_a2``, ``tau_k1_per_a``, ``tau0_k1_per_a``, ...);
- with ``--length-scale L`` (mm per a) and ``--modulus E`` (MPa, the Young's modulus the
  lattice's own maps onto), :func:`map_to_physical` turns the run into s, N, mm^2 and MPa through
  :class:`adhesion.units.Units` (stress S = E / E_lattice, force S L^2, time from the node mass),
  so the usual SI names are true.
"""

from __future__ import annotations

import dataclasses
import math
import re
from pathlib import Path
from typing import Any

import pandas as pd

from contactlab.errors import InputError

__all__ = ["LATTICE_SUFFIXES", "lattice_named", "lattice_units_for", "map_to_physical"]

#: an SI name's unit suffix -> the lattice unit's (the time column ``t_s`` becomes ``t``)
LATTICE_SUFFIXES = {"_s": "_t", "_N": "_k1a", "_mm2": "_a2", "_MPa": "_k1_per_a", "_mm": "_a"}
_SUFFIX = re.compile(r"(_s|_N|_mm2|_MPa|_mm)(?=$|_)")

#: what the lattice-named files say of their units (summary.json ``units``)
LATTICE_UNITS_NOTE = (
    "lattice: times in sqrt(m/k1) (suffix _t; the column t), forces in k1 a (_k1a), areas in a^2 (_a2), "
    "stresses in k1/a (_k1_per_a), lengths in a (_a); give --length-scale and --modulus for SI"
)


def _renamed(name: str) -> str:
    if name == "t_s":
        return "t"
    return _SUFFIX.sub(lambda m: LATTICE_SUFFIXES[m.group(1)], name)


def lattice_named(obj: Any) -> Any:
    """A copy of a curves DataFrame or a summary (nested dicts and lists) with every SI unit
    suffix of a name replaced by the lattice unit's (:data:`LATTICE_SUFFIXES`)."""
    if isinstance(obj, pd.DataFrame):
        return obj.rename(columns=_renamed)
    if isinstance(obj, dict):
        return {_renamed(k) if isinstance(k, str) else k: lattice_named(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [lattice_named(v) for v in obj]
    return obj


def lattice_units_for(run_dir: str | Path, length_mm: float, modulus_MPa: float) -> Any:
    """The :class:`adhesion.units.Units` of the lattice of a slide run (from its config.toml)."""
    # the adhesion package: 0.1 s to import, not wanted by `import analysis.lattice_run`
    from adhesion.config import schema
    from adhesion.units import units_for

    cfg_path = Path(run_dir) / "config.toml"
    if not cfg_path.is_file():
        raise InputError(f"--run {run_dir}: no config.toml, so its lattice (and --length-scale) cannot be mapped")
    return units_for(schema().load(cfg_path), length_mm, modulus_MPa)


def map_to_physical(inp: Any, units: Any) -> Any:
    """A lattice run's CurvesInput in s, N, mm^2 (its radius and depth in mm), through ``units``."""
    forces = inp.forces.copy()
    forces["t_s"] = forces["t_s"] * units.time_s
    for col in ("Fx_N", "Fy_N", "FN_N"):
        forces[col] = forces[col] * units.force_N
    if "Z" in forces.columns:
        forces["Z"] = forces["Z"] * units.length_mm
    area = inp.area.copy()
    area["t_s"] = area["t_s"] * units.time_s
    area["area_mm2"] = area["area_mm2"] * units.length_mm**2
    facts = {
        k: (v * units.length_mm if k in ("radius", "depth") and v is not None else v) for k, v in inp.facts.items()
    }
    if facts.get("velocity") is not None:  # a per time unit -> mm/s
        facts["velocity"] = inp.facts["velocity"] * units.length_mm / units.time_s
    return dataclasses.replace(
        inp, forces=forces, area=area, facts=facts, tolerance=(inp.tolerance or 0.0) * units.time_s or None,
        units=units,
    )  # fmt: skip


#: the sample experiment's sliding speed (mm/s), what a mapped lattice run is set beside
EXPERIMENT_VELOCITY_MM_PER_S = 1e-3


def mapping_account(units: Any, lattice_velocity: float | None) -> dict[str, Any]:
    """What a lattice run mapped onto lab units maps, and what cannot match (summary.json's
    ``lattice_units``): the lengths, forces and stresses are scaled, but the time scale is fixed
    by the lattice's own inertia (its node mass, rho L^3), so its sliding speed maps onto one far
    above an experiment's (a time unit of microseconds: sound crosses a spacing in it); so does its
    waiting time at each contact. Which dimensionless numbers to compare instead: tau0/E*, A/R^2, mu."""
    v_mm_s = lattice_velocity * units.length_mm / units.time_s if lattice_velocity is not None else math.nan
    return {
        "mapped": "lengths (x L), forces (x S L^2), stresses (x S), times (x T from the node mass rho L^3)",
        "mapped_sliding_velocity_mm_per_s": v_mm_s,
        "mapped_sliding_velocity_m_per_s": v_mm_s * 1e-3,
        "experiment_sliding_velocity_mm_per_s": EXPERIMENT_VELOCITY_MM_PER_S,
        "velocity_over_experiment": v_mm_s / EXPERIMENT_VELOCITY_MM_PER_S,
        "cannot_match": (
            f"the sliding speed: the lattice slides at {v_mm_s * 1e-3:.3g} m/s mapped, the experiment at "
            f"{EXPERIMENT_VELOCITY_MM_PER_S * 1e3:g} um/s ({v_mm_s / EXPERIMENT_VELOCITY_MM_PER_S:.2g} times faster): "
            "the lattice's time unit is set by its node mass, not by the rubber's viscoelastic times, so "
            "rate-dependent friction (and the time a contact ages) cannot match; compare the dimensionless "
            "numbers tau0/E*, A/R^2 and mu instead"
        ),
    }
