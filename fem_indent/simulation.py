"""The FE solver as a :class:`~contactlab.protocol.Simulation` (:data:`INDENT`): one indentation,
into a run directory as ``contactlab indent`` writes it, or in memory (:func:`run_indent`)."""

from __future__ import annotations

import signal
from collections.abc import Callable
from typing import Any

from contactlab.config import Schema
from contactlab.errors import Interrupted, RunFailure
from contactlab.rundir import RunDir
from fem_indent.config import IndentConfig, default_config, schema
from fem_indent.result import IndentResult


class IndentSimulation:
    """``indent``: a rigid indenter into an elastically layered viscoelastic solid."""

    name = "indent"

    def schema(self) -> Schema:
        return schema()

    def run(
        self, config: IndentConfig, rundir: RunDir | None = None, *, quiet: bool = True, figures: bool = True
    ) -> IndentResult:
        """One run of ``config``. With ``rundir``: surface.csv, summary.csv and fields_<t>.vtu as each
        output time is reached, history.csv at every output and at the end (also after a failure
        or a signal, which says where the run stopped), then (``figures``) surface.png."""
        if rundir is None:
            return run_indent(config)
        # tqdm: 0.1 s; numba kernels, scipy and pandas: over 1 s to import, not wanted by `import fem_indent`
        from contactlab.progress import log, progress
        from fem_indent.results import fields_name, write_history, write_tables, write_vtu

        rd = rundir
        done: list = []
        rows: list = []

        def on_output(snap: Any, model: Any) -> None:
            done.append(snap)
            write_tables(rd.path, done, model)
            write_history(rd.path, rows)
            write_vtu(rd.path / fields_name(snap.time), snap, model)
            log.info("t = %g s: depth %.4f mm, written", snap.time, snap.depth)

        bar = progress(total=config.time.end, desc="indent", unit="s")
        last = [0.0]

        def tick(t: float) -> None:
            bar.update(t - last[0])
            last[0] = t

        try:
            with rd.stage("solve"):
                res = run_indent(config, on_output=on_output, progress=tick, on_step=rows.append)
        except KeyboardInterrupt as exc:  # SIGINT or SIGTERM: say where it stopped and how to go on
            raise Interrupted(_signum(exc), _stopped_at(rows, done, config, rd.path)) from None
        finally:
            bar.close()
            if rows:
                write_history(rd.path, rows)  # every step end reached, also when a later step failed
        if figures:
            with rd.stage("figures"):
                res.plot(rd.path / "surface.png")
        rd.record(dof=res.dof, steps=res.steps, contact_events=res.events, timings=res.timings)
        return res


def _signum(exc: KeyboardInterrupt) -> int:
    return exc.signum if isinstance(exc, Interrupted) else int(signal.SIGINT)


def _stopped_at(rows: list, done: list, cfg: IndentConfig, out: Any) -> str:
    """Where an interrupted indent stopped (the last step end, the output times written) and how
    to go on (an FE run has no checkpoint: the same command again, with --force)."""
    t = rows[-1]["time_s"] if rows else 0.0
    outs = ", ".join(f"{s.time:g}" for s in done) or "none"
    return (
        f"stopped after step {len(rows)} (t = {t:g} s of {cfg.time.end:g} s); output times written: {outs}; "
        f"history.csv holds the step ends; run again with --out {out} --force to redo it"
    )


#: the FE solver's Simulation
INDENT = IndentSimulation()


def run_indent(
    cfg: IndentConfig | None = None,
    on_output: Callable[[Any, Any], None] | None = None,
    progress: Callable[[float], None] | None = None,
    on_step: Callable[[dict[str, float]], None] | None = None,
) -> IndentResult:
    """Run one indentation (defaults: the seed's case study).

    on_output(snapshot, model) is called at each output time when it is reached, on_step(row)
    with each history row (time_s, depth_mm, load, contact_width_mm) at every step end. Raises
    :class:`contactlab.errors.RunFailure` naming the time and increment if the contact procedure
    does not settle (snapshots reached so far have been passed to ``on_output``).
    """
    # scipy: 0.2 s; numba kernels: 1 s to import, not wanted by `import fem_indent`
    from fem_indent.contact import ContactNotSettled
    from fem_indent.solver import simulate

    cfg = cfg if cfg is not None else default_config()
    try:
        out = simulate(cfg, on_output=on_output, progress=progress, on_step=on_step)
    except ContactNotSettled as exc:
        raise RunFailure(f"contact procedure did not settle: {exc}") from None
    return IndentResult(cfg, out.model, out.snapshots, out.timings, out.steps, out.events, out.history)
