"""The ``indent`` configuration (a run's config.toml, docs/outputs.md): every key with unit, range and doc.

Defaults are the FE seed's case study (El-Shafei, sections V): half model 500 mm x 500 mm, flat
indenter 2a = 400 mm, hard elastic layer h = 10 mm (h/H = 0.02) with Cl = 3 (C_inf + C1), a
Wiechert substrate with one Maxwell arm, F = 10.5 kN/mm, mu = 0.3, eps = 0.75 mm, t = 0..60 s.
``load.control = "penetration"`` prescribes the indenter's penetration instead (step, ramp, or
ramp and back up: ``load.penetration_history``) and makes the force the outcome.

Coordinates: x from the symmetry plane (x = 0) to ``half_width``; y = 0 at the top surface,
y = -depth at the fixed bottom. In ``axisymmetric`` mode x is the radius r.

Beyond each key's range, cross-key checks of the geometry and of the time grid.
"""

from __future__ import annotations

import math

from contactlab.config import Config, Key, Schema
from contactlab.errors import InputError
from contactlab.limits import check_memory, check_steps

_PRONY_FIELDS = (
    Key("", "C", "float", 528.0, "Maxwell arm modulus", "MPa", low=0.0, low_open=True),
    Key("", "tau", "float", 5.278, "Maxwell arm relaxation time", "s", low=0.0, low_open=True),
)

KEYS: tuple[Key, ...] = (
    # geometry
    Key(
        "geometry",
        "mode",
        "str",
        "plane-strain",
        "kinematics of the 2D model",
        choices=("plane-strain", "axisymmetric"),
    ),
    Key(
        "geometry",
        "half_width",
        "float",
        500.0,
        "half width of the model (x from the symmetry plane)",
        "mm",
        low=0.0,
        low_open=True,
    ),
    Key(
        "geometry",
        "depth",
        "float",
        500.0,
        "depth H of the solid; the bottom is fully fixed",
        "mm",
        low=0.0,
        low_open=True,
    ),
    Key(
        "geometry",
        "indenter",
        "str",
        "flat",
        "rigid indenter profile (sphere: axisymmetric; cylinder: plane strain)",
        choices=("flat", "sphere", "cylinder"),
    ),
    Key(
        "geometry",
        "indenter_half_width",
        "float",
        200.0,
        "half width a of the flat indenter",
        "mm",
        low=0.0,
        low_open=True,
    ),
    Key("geometry", "indenter_radius", "float", 0.0, "radius of the sphere / cylinder indenter", "mm", low=0.0),
    Key(
        "geometry",
        "layer_thickness",
        "float",
        10.0,
        "thickness h of the elastic top layer; 0 = no layer",
        "mm",
        low=0.0,
    ),
    Key(
        "geometry", "right_boundary", "str", "free", "condition on the side x = half_width", choices=("free", "roller")
    ),
    # mesh
    Key(
        "mesh",
        "refinement",
        "float",
        1.0,
        "mesh density factor: 1 = about the seed's 1800 Q4 elements, 2 = twice as many per direction",
        low=0.25,
        high=16.0,
    ),
    Key(
        "mesh",
        "edge_grading",
        "float",
        1.0,
        "size of the surface elements at the indenter edge over the uniform size a / (30 refinement); "
        "1 = uniform under the indenter (the seed's magnitudes), < 1 finer at the edge",
        low=0.05,
        high=1.0,
    ),
    Key(
        "mesh",
        "integration",
        "str",
        "full",
        "element integration: full 2 x 2 Gauss (the seed's) or B-bar (no volumetric locking as nu -> 0.5)",
        choices=("full", "bbar"),
    ),
    # layer
    Key(
        "layer",
        "E",
        "float",
        7212.0,
        "Young's modulus of the elastic layer (3 x (C_inf + sum C_m))",
        "MPa",
        low=0.0,
        low_open=True,
    ),
    Key("layer", "nu", "float", 0.3, "Poisson's ratio of the layer", low=-1.0, high=0.5, low_open=True, high_open=True),
    # substrate
    Key(
        "substrate",
        "C_inf",
        "float",
        1876.0,
        "equilibrium (long-time) modulus of the Wiechert substrate",
        "MPa",
        low=0.0,
        low_open=True,
    ),
    Key(
        "substrate",
        "nu",
        "float",
        0.33,
        "Poisson's ratio of the substrate (the same for all times)",
        low=-1.0,
        high=0.5,
        low_open=True,
        high_open=True,
    ),
    Key(
        "substrate",
        "prony",
        "records",
        ({"C": 528.0, "tau": 5.278},),
        "Maxwell arms of the Wiechert model (modulus C, relaxation time tau); [] = elastic",
        fields=_PRONY_FIELDS,
    ),
    # contact
    Key("contact", "mu", "float", 0.3, "coefficient of friction; 0 = frictionless", low=0.0),
    Key(
        "contact",
        "eps",
        "float",
        0.75,
        "micro-slip parameter of the local-nonlinear law; 0 = classical Coulomb",
        "mm",
        low=0.0,
    ),
    # load
    Key(
        "load",
        "force",
        "float",
        10500.0,
        "force on the whole indenter (control = force; N/mm in plane strain, N axisymmetric)",
        "N/mm or N",
        low=0.0,
        low_open=True,
    ),
    Key(
        "load",
        "history",
        "str",
        "step",
        "force history (control = force): applied at t = 0, or ramped over ramp_time",
        choices=("step", "ramp"),
    ),
    Key(
        "load",
        "ramp_time",
        "float",
        1.0,
        "duration of the linear load ramp (history = ramp)",
        "s",
        low=0.0,
        low_open=True,
    ),
    Key(
        "load",
        "control",
        "str",
        "force",
        "what the history prescribes: the force on the indenter (force, history) or its penetration "
        "(penetration, penetration_history); the other one is the outcome",
        choices=("force", "penetration"),
    ),
    Key(
        "load",
        "penetration_history",
        "str",
        "ramp",
        "penetration history (control = penetration): step = penetration at t = 0; ramp = down at "
        "penetration_rate to penetration, then held; ramp-unload = the ramp, then back up at the same rate "
        "to penetration_final, then held",
        choices=("step", "ramp", "ramp-unload"),
    ),
    Key(
        "load",
        "penetration",
        "float",
        1.0,
        "largest penetration of the indenter below the undeformed surface (control = penetration)",
        "mm",
        low=0.0,
        low_open=True,
    ),
    Key(
        "load",
        "penetration_rate",
        "float",
        0.001,
        "speed of the indenter on the ramps (control = penetration; 0.001 mm/s = 1 um/s)",
        "mm/s",
        low=0.0,
        low_open=True,
    ),
    Key(
        "load",
        "penetration_final",
        "float",
        0.0,
        "penetration the ramp-unload history returns to; < 0 lifts the indenter above the undeformed "
        "surface (must be < penetration)",
        "mm",
    ),
    # time
    Key("time", "end", "float", 60.0, "end time of the run", "s", low=0.0),
    Key("time", "dt", "float", 0.5, "time step", "s", low=0.0, low_open=True),
    Key(
        "time",
        "output_times",
        "floats",
        (0.0, 60.0),
        "times at which surface/fields are written, in [0, end]",
        "s",
        low=0.0,
    ),
    # solver
    Key(
        "solver",
        "max_events",
        "int",
        2000,
        "most contact events (contact, separation, stick/slip changes) allowed in one time step",
        low=1,
    ),
)


def _check_geometry(cfg: Config) -> None:
    g = cfg.geometry
    if g.layer_thickness >= g.depth:
        raise InputError(
            f"geometry.layer_thickness = {g.layer_thickness:g}: must be in [0, geometry.depth) = [0, {g.depth:g}) mm"
        )
    if g.indenter == "flat" and g.indenter_half_width >= g.half_width:
        raise InputError(
            f"geometry.indenter_half_width = {g.indenter_half_width:g}: must be in (0, geometry.half_width) "
            f"= (0, {g.half_width:g}) mm"
        )
    if g.indenter in ("sphere", "cylinder") and g.indenter_radius <= 0.0:
        raise InputError(
            f"geometry.indenter_radius = {g.indenter_radius:g}: must be > 0 mm for indenter = {g.indenter!r}"
        )
    if g.indenter == "sphere" and g.mode != "axisymmetric":
        raise InputError('geometry.indenter = "sphere": needs geometry.mode = "axisymmetric" (use "cylinder")')
    if g.indenter == "cylinder" and g.mode != "plane-strain":
        raise InputError('geometry.indenter = "cylinder": needs geometry.mode = "plane-strain" (use "sphere")')


#: the largest ratio of the model's lengths the graded mesh can span (the default case spans 50:
#: 500 mm of depth over a 10 mm layer); beyond it the element sizes' geometric series overflows
MAX_LENGTH_RATIO = 1e5


def _check_scales(cfg: Config) -> None:
    g = cfg.geometry
    lengths = {"geometry.half_width": g.half_width, "geometry.depth": g.depth}
    if g.indenter == "flat":
        lengths["geometry.indenter_half_width"] = g.indenter_half_width
    else:
        lengths["geometry.indenter_radius"] = g.indenter_radius
    if g.layer_thickness > 0:
        lengths["geometry.layer_thickness"] = g.layer_thickness
    big = max(lengths, key=lengths.get)
    small = min(lengths, key=lengths.get)
    ratio = lengths[big] / lengths[small]
    if not ratio <= MAX_LENGTH_RATIO:
        raise InputError(
            f"{big} = {lengths[big]:g} and {small} = {lengths[small]:g}: the model's lengths span a ratio of "
            f"{ratio:.3g}; the mesh can span at most {MAX_LENGTH_RATIO:g}"
        )


def _check_load(cfg: Config) -> None:
    ld = cfg.load
    if ld.control == "penetration" and ld.penetration_final >= ld.penetration:
        raise InputError(
            f"load.penetration_final = {ld.penetration_final:g}: must be < load.penetration = {ld.penetration:g} mm"
        )


def _check_time(cfg: Config) -> None:
    t = cfg.time
    for v in t.output_times:
        if v < 0.0 or v > t.end:
            raise InputError(f"time.output_times contains {v:g}: each must be in [0, time.end] = [0, {t.end:g}] s")
    if len(t.output_times) == 0:
        raise InputError("time.output_times = []: give at least one time in [0, time.end]")


#: the default mesh's degrees of freedom (1891 nodes at refinement 1) and the factor's nonzeros of
#: the refined case (refinement 8: 231,842 dof, nnz(L+U) = 45.6 M), which scale the estimate below
DOF_AT_REFINEMENT_1 = 3782
NNZ_PER_DOF_REFINED = 45.6e6 / 231_842
#: planned bytes per factor nonzero (value and index, with the assembly's copies) and per step of
#: the history (a row of history.csv while the run lasts)
FACTOR_BYTES = 24
STEP_BYTES = 200


def _check_resources(cfg: Config) -> None:
    steps = cfg.time.end / cfg.time.dt
    check_steps(steps, "the time history", "time.end / time.dt")
    dof = DOF_AT_REFINEMENT_1 * cfg.mesh.refinement**2
    need = dof * NNZ_PER_DOF_REFINED * FACTOR_BYTES * max(1.0, math.log(dof) / math.log(231_842)) + steps * STEP_BYTES
    check_memory(need, f"a mesh of about {dof:.3g} dof over {steps:.3g} steps", "mesh.refinement, time.dt")


SCHEMA = Schema(
    name="indent",
    keys=KEYS,
    checks=(_check_geometry, _check_scales, _check_load, _check_time, _check_resources),
    title="FE frictional indentation of an elastically layered viscoelastic solid (defaults: the FE seed's case)",
)

#: A validated ``indent`` configuration (``contactlab.config.Config`` over :data:`SCHEMA`).
IndentConfig = Config


def schema() -> Schema:
    """The ``indent`` schema (what ``contactlab indent`` and ``contactlab config indent`` use)."""
    return SCHEMA


def default_config() -> Config:
    """The seed's case study as a validated configuration."""
    return SCHEMA.defaults()


def load_config(path: str | None = None, overrides: tuple[str, ...] | list[str] = ()) -> Config:
    """Defaults, then the TOML file, then ``section.key=value`` overrides; InputError on bad input."""
    return SCHEMA.load(path, overrides)
