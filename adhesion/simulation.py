"""The lattice as a :class:`~contactlab.protocol.Simulation` (:data:`SLIDE`): one sliding run, into a
run directory as ``contactlab slide`` writes it, or in memory (:func:`run_slide`)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from adhesion.config import schema
from adhesion.result import SlideResult, slide_result
from contactlab.config import Config, Schema
from contactlab.errors import NothingToDo, RunFailure
from contactlab.rundir import RunDir


class SlideSimulation:
    """``slide``: approach, hold, slide, return and pull-off of an adhesive ball on the lattice."""

    name = "slide"

    def schema(self) -> Schema:
        return schema()

    def resumed_config(self, run_dir: Path) -> Config:
        """The configuration saved in ``run_dir/checkpoint.npz`` (InputError when there is none that
        can be read), checked before the output directory is touched."""
        import json

        import numpy as np

        # numba kernels: 1 s to import, not wanted by `import adhesion`
        from adhesion.checkpoint import read_checkpoint_config

        config = read_checkpoint_config(Path(run_dir) / "checkpoint.npz")
        try:
            status = json.loads((Path(run_dir) / "run.json").read_text()).get("status")
            with np.load(Path(run_dir) / "checkpoint.npz") as ck:
                done = bool(ck["state_done"])
        except (OSError, ValueError, KeyError):
            status, done = None, False
        if done and status == "ok":
            raise NothingToDo(
                f"--resume {run_dir}: the run there is complete (run.json: status ok; the checkpoint is at its "
                "last step); nothing to go on with, its files are left as they are"
            )
        return config

    def run(
        self,
        config: Config,
        rundir: RunDir | None = None,
        *,
        quiet: bool = True,
        resume: Path | None = None,
        figures: bool | None = None,
        stop_after_steps: int | None = None,
    ) -> SlideResult:
        """One run of ``config``. With ``rundir``: checkpoints, the series so far on a failure or a
        signal (timeseries.csv from the checkpoint), then every file of the run (figures: default
        run.figures), written by a child forked before the run while this process writes the
        .npz files. resume: the run directory to go on from (its checkpoint)."""
        if rundir is None:
            return run_slide(config, resume=resume, quiet=quiet, stop_after_steps=stop_after_steps)
        # numba kernels: 1 s; adhesion.outputs: 2 ms; multiprocessing: 15 ms to import, not wanted by `import adhesion`
        from adhesion import simulate
        from adhesion.outputs import (
            SNAPSHOT_FIGURES,
            draw_snapshot_figures,
            snapshot_figures_decided,
            write_arrays,
            write_partial,
        )
        from contactlab.forked import Standby

        rd = rundir
        draw = config.run.figures if figures is None else figures
        # pandas and matplotlib take 0.6 s to import: a child forked now does it on the idle core
        # during the run, then turns the run into its files
        modules = ("adhesion.render",) if draw or config.run.movie else ()
        drawn: tuple[str, ...] = ()
        with Standby(("adhesion.observe", *modules)) as writer:

            def phase_ended(name: str, rows: list[dict], snaps: list[dict]) -> None:
                # the maps and the sequence are decided once the slide ends: drawn on the idle
                # core while the return and the pull-off run (0.2 s off the warm 40 x 40 run's 3.1 s)
                nonlocal drawn
                if name == "slide" and draw and snapshot_figures_decided(rows, snaps):
                    writer.submit_early(draw_snapshot_figures, config, rows, snaps, rd.path)
                    drawn = SNAPSHOT_FIGURES

            try:
                with rd.stage("simulate"):
                    out = simulate.run(
                        config,
                        out_dir=rd.path,
                        resume=resume,
                        quiet=quiet,
                        stop_after_steps=stop_after_steps,
                        phase_ended=phase_ended,
                    )
            except (RunFailure, KeyboardInterrupt):
                write_partial(rd)
                raise
            if resume is not None:
                rd.write_text("config.toml", out["config"].to_toml())
            rd.record(
                steps=out["steps"],
                node_steps_per_s=out["node_steps_per_s"],
                numba_compile_s=out["compile_s"],
                resumed_from=str(resume) if resume else None,
            )
            with rd.stage("outputs"):
                light = {k: v for k, v in out.items() if k not in ("model", "state")}  # not pickled
                writer.submit(_write_run, light, rd.path, draw, drawn)
                write_arrays(out["snapshots"], out["probe"], rd.path)  # meanwhile: numpy only
                writer.result()
        return SlideResult(out["config"], light)


def _write_run(out: dict[str, Any], path: Path, figures: bool, drawn: tuple[str, ...] = ()) -> list[Path]:
    """The run's files from :func:`adhesion.simulate.run`'s ``out`` but the two .npz and the figures
    ``drawn`` already: the result and its summary, then :func:`adhesion.outputs.write_outputs`."""
    # adhesion.outputs: 2 ms to import, not wanted by `import adhesion`
    from adhesion.outputs import write_outputs

    return write_outputs(slide_result(out), path, figures=figures, arrays=False, drawn=drawn)


#: the lattice's Simulation
SLIDE = SlideSimulation()


def run_slide(
    cfg: Any,
    out_dir: str | Path | None = None,
    resume: str | Path | None = None,
    quiet: bool = True,
    stop_after_steps: int | None = None,
) -> SlideResult:
    """Run one sliding simulation in memory and return its :class:`SlideResult`
    (``contactlab.execute(SLIDE, cfg, out)`` writes the run directory as the command does).

    out_dir: checkpoints go there (checkpoint.npz); resume: a run directory to continue from
    (its saved configuration is used and ``cfg`` may be None); stop_after_steps: stop early, as
    an interruption would, after this many steps (the checkpoint lets a later call resume).
    Raises contactlab.RunFailure on a non-finite state (series and last good state kept).
    """
    # numba kernels: 1 s to import, not wanted by `import adhesion`
    from adhesion import simulate

    out = simulate.run(
        cfg,
        out_dir=Path(out_dir) if out_dir else None,
        resume=Path(resume) if resume else None,
        quiet=quiet,
        stop_after_steps=stop_after_steps,
    )
    return slide_result(out)
