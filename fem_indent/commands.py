"""``contactlab indent``: a thin layer over :mod:`fem_indent` (``contactlab study`` runs its studies
through the sweep engine: :mod:`contactlab.sweep.studies`)."""

from __future__ import annotations

import signal

from contactlab.commands import Command, Context
from contactlab.errors import Interrupted
from fem_indent.config import schema

#: the names ``contactlab study`` takes (:data:`fem_indent.study.NAMES`, kept here for a light --help)
STUDY_NAMES = ("layer-thickness", "layer-stiffness", "micro-slip", "friction", "all")


def _signum(exc: KeyboardInterrupt) -> int:
    return exc.signum if isinstance(exc, Interrupted) else int(signal.SIGINT)


def _stopped_at(rows: list, done: list, cfg, out) -> str:
    """Where an interrupted indent stopped (the last step end, the output times written) and how
    to go on (an FE run has no checkpoint: the same command again, with --force)."""
    t = rows[-1]["time_s"] if rows else 0.0
    outs = ", ".join(f"{s.time:g}" for s in done) or "none"
    return (
        f"stopped after step {len(rows)} (t = {t:g} s of {cfg.time.end:g} s); output times written: {outs}; "
        f"history.csv holds the step ends; run again with --out {out} --force to redo it"
    )


def _indent(ctx: Context) -> int:
    from contactlab.progress import log, progress
    from fem_indent import run_indent
    from fem_indent.results import fields_name, write_history, write_tables, write_vtu

    assert ctx.run_dir is not None and ctx.config is not None
    rd = ctx.run_dir
    cfg = ctx.config
    done: list = []
    rows: list = []

    def on_output(snap, model) -> None:
        done.append(snap)
        write_tables(rd.path, done, model)
        write_history(rd.path, rows)
        write_vtu(rd.path / fields_name(snap.time), snap, model)
        log.info("t = %g s: depth %.4f mm, written", snap.time, snap.depth)

    bar = progress(total=cfg.time.end, desc="indent", unit="s")
    last = [0.0]

    def tick(t: float) -> None:
        bar.update(t - last[0])
        last[0] = t

    try:
        with rd.stage("solve"):
            res = run_indent(cfg, on_output=on_output, progress=tick, on_step=rows.append)
    except KeyboardInterrupt as exc:  # SIGINT or SIGTERM: say where it stopped and how to go on
        raise Interrupted(_signum(exc), _stopped_at(rows, done, cfg, rd.path)) from None
    finally:
        bar.close()
        if rows:
            write_history(rd.path, rows)  # every step end reached, also when a later step failed
    with rd.stage("figures"):
        res.plot(rd.path / "surface.png")
    rd.record(dof=res.dof, steps=res.steps, contact_events=res.events, timings=res.timings)
    s = res.summary.iloc[-1]
    print(
        f"t = {s['time_s']:g} s: depth {s['depth_mm']:.4f} mm, max pressure {s['sigma_n_max_MPa']:.2f} MPa, "
        f"max |u_t| {s['u_t_max_mm']:.4f} mm ({int(s['n_stick'])} stick, {int(s['n_slip'])} slip); "
        f"{res.timings['total_s']:.2f} s, {res.dof} dof -> {rd.path}"
    )
    return 0


COMMANDS = [
    Command(
        "indent",
        "one FE indentation run (frictional, layered viscoelastic solid; defaults: the FE seed's case)",
        _indent,
        schema=schema,
        sweepable=True,
        description=(
            "Frictional indentation of an elastically layered viscoelastic solid by a rigid indenter "
            "(plane strain or axisymmetric FE), under force or penetration control. Writes surface.csv, "
            "summary.csv, history.csv, fields_<t>.vtu and surface.png."
        ),
    ),
]
