"""``contactlab indent``: a thin layer over :mod:`fem_indent` (``contactlab study`` runs its studies
through the sweep engine: :mod:`contactlab.sweep.studies`)."""

from __future__ import annotations

from contactlab.commands import Command, Context
from fem_indent.config import schema

#: the names ``contactlab study`` takes (:data:`fem_indent.study.NAMES`, kept here for a light --help)
STUDY_NAMES = ("layer-thickness", "layer-stiffness", "micro-slip", "friction", "all")


def _simulation():
    from fem_indent.simulation import INDENT

    return INDENT


def _indent(ctx: Context) -> int:
    from fem_indent.simulation import INDENT

    assert ctx.run_dir is not None and ctx.config is not None
    res = INDENT.run(ctx.config, ctx.run_dir, quiet=ctx.quiet)
    s = res.summary
    print(
        f"t = {s['time_s']:g} s: depth {s['depth_mm']:.4f} mm, max pressure {s['sigma_n_max_MPa']:.2f} MPa, "
        f"max |u_t| {s['u_t_max_mm']:.4f} mm ({int(s['n_stick'])} stick, {int(s['n_slip'])} slip); "
        f"{res.timings['total_s']:.2f} s, {res.dof} dof -> {ctx.run_dir.path}"
    )
    return 0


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
