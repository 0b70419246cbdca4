"""What every built-in compare problem shares: the :class:`Problem` and :class:`ProblemResult` records,
the ordinary ``indent`` and ``slide`` run directories a problem makes (:func:`fe_run`,
:func:`lattice_run`, through :func:`contactlab.execute`), the relaxed lattice indentation and the FE
twin of a lattice block, and the merging of per-depth curves."""

from __future__ import annotations

import logging
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from contactlab.compare.runs import Curves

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
def fe_run(cfg: Any, out: Path, quiet: bool) -> Path:
    """One ``indent`` run directory (config.toml, run.json, history.csv, surface.csv, ...), no figure."""
    from contactlab.session import execute
    from fem_indent.simulation import INDENT

    execute(INDENT, cfg, out, argv=["indent", "(compare built-in)"], quiet=quiet, figures=False)
    return out


def lattice_run(cfg: Any, out: Path, quiet: bool) -> Path:
    """One ``slide`` run directory (config.toml, run.json, timeseries.csv, snapshots.npz, ...), no figure."""
    from adhesion.simulation import SLIDE
    from contactlab.session import execute

    execute(SLIDE, cfg, out, argv=["slide", "(compare built-in)"], quiet=quiet, figures=False)
    return out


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


def merge_curves(curves: list[Curves]) -> Curves:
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
