"""``contactlab indent``: a thin layer over :mod:`fem_indent` (``contactlab study`` runs its studies
through the sweep engine: :mod:`contactlab.sweep.studies`)."""

from __future__ import annotations

import sys
from typing import Any

from contactlab import rates
from contactlab.commands import Command, Context
from fem_indent.config import DOF_AT_REFINEMENT_1, schema

#: the names ``contactlab study`` takes (:data:`fem_indent.study.NAMES`, kept here for a light --help)
STUDY_NAMES = ("layer-thickness", "layer-stiffness", "micro-slip", "friction", "all")


def _simulation():
    from fem_indent.simulation import INDENT

    return INDENT


def _indent(ctx: Context) -> int:
    from fem_indent.simulation import INDENT

    assert ctx.run_dir is not None and ctx.config is not None
    work, key = indent_work(ctx.config)
    known = rates.measured(key)
    line = rates.estimate_line("indent", work, "dof-steps", known or TYPICAL_RATE, known is not None)
    if line:
        print(line, file=sys.stderr)
    res = INDENT.run(ctx.config, ctx.run_dir, quiet=ctx.quiet)
    total_s = res.timings.get("total_s", 0.0)
    if work >= REMEMBER_ABOVE and total_s > 0:
        rates.remember(key, res.dof * (res.steps + FACTOR_STEPS) / total_s)
    s = res.summary
    print(
        f"t = {s['time_s']:g} s: depth {s['depth_mm']:.4f} mm, max pressure {s['sigma_n_max_MPa']:.2f} MPa, "
        f"max |u_t| {s['u_t_max_mm']:.4f} mm ({int(s['n_stick'])} stick, {int(s['n_slip'])} slip); "
        f"{res.timings['total_s']:.2f} s, {res.dof} dof -> {ctx.run_dir.path}"
    )
    return 0


#: an FE run's two factorizations cost about as much as this many time steps (the refined case of
#: ``contactlab bench fem``: 7.3-9.1 s of factoring beside 121 steps in 21-22 s, docs/fem_indent.md)
FACTOR_STEPS = 45
#: dof-steps per second where this machine has measured none (that refined case: 231,842 dof x
#: (121 + 45) steps in 33 s on a 2-core machine)
TYPICAL_RATE = 1.2e6
#: runs this large measure a rate worth keeping (dof-steps; smaller ones are mostly start-up)
REMEMBER_ABOVE = 1.0e7


def indent_work(cfg: Any) -> tuple[float, str]:
    """An indent run's size in dof-steps, dof x (time steps + the factorizations' equivalent), and
    the key its rate is kept under (a decade of dof). The dof is the mesh's at refinement 1 times
    refinement^2; the adaptive procedure's extra increments at contact events are not foreseen, so
    the estimate is a lower bound where many nodes change state."""
    dof = DOF_AT_REFINEMENT_1 * cfg.mesh.refinement**2
    steps = cfg.time.end / cfg.time.dt + 1
    return float(dof * (steps + FACTOR_STEPS)), f"indent:1e{len(str(int(dof))) - 1}"


#: the columns of an indent run's summary.csv (docs/outputs.md; :data:`fem_indent.results.SUMMARY_COLUMNS`
#: and the extra columns of :func:`fem_indent.results.summary_frame`): what a sweep's ``[collect] keys``
#: may name
SUMMARY_KEYS = (
    "time_s", "depth_mm", "load", "sigma_n_max_MPa", "sigma_t_max_MPa", "u_n_max_mm", "u_t_max_mm",
    "contact_width_mm", "n_stick", "n_slip", "contact_force", "events",
)  # fmt: skip

COMMANDS = [
    Command(
        "indent",
        "one FE indentation run (frictional, layered viscoelastic solid; defaults: the FE seed's case)",
        _indent,
        schema=schema,
        sweepable=True,
        figures=True,
        simulation=_simulation,
        summary_keys=SUMMARY_KEYS,
        description=(
            "Frictional indentation of an elastically layered viscoelastic solid by a rigid indenter "
            "(plane strain or axisymmetric FE), under force or penetration control. Writes surface.csv, "
            "summary.csv, history.csv, fields_<t>.vtu and surface.png."
        ),
    ),
]
