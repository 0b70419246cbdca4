"""One run of a sweep, as a dask task: the ordinary command, in the worker's process.

Running in-process (not in a subprocess) keeps the numba kernels compiled in the worker from one
run to the next. The run directory is cleared first, so a run redone after a worker died never
mixes its files with the dead attempt's.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from contactlab.outdir import remove_run_dir


def command_argv(command: str, base: str | None, overrides: Sequence[str], run_dir: str | Path) -> list[str]:
    """The ``contactlab`` arguments that repeat one run of a sweep by hand."""
    argv = [command, *([str(base)] if base else [])]
    for item in overrides:
        argv += ["--set", item]
    return [*argv, "--out", str(run_dir), "--quiet"]


def run_point(
    command: str, base: str | None, overrides: Sequence[str], run_dir: str, threads: int | None = None
) -> dict[str, Any]:
    """Run one point into ``run_dir`` through :func:`contactlab.session.execute` (the run directory
    exactly as the command writes it); returns its exit code, message and wall seconds.

    threads: the numba threads this run may use (None: the worker's default). Never raises for
    a failed run: the outcome is in the returned dict and in the run's ``run.json``.
    """
    # every registration (50-90 ms) and the run session with tqdm (0.1 s): not wanted by the engine that imports this
    from contactlab.registry import simulation_named
    from contactlab.session import execute, outcome

    if threads:
        import numba

        numba.set_num_threads(max(1, min(threads, numba.config.NUMBA_NUM_THREADS)))
    out = Path(run_dir)
    remove_run_dir(out)
    t = time.perf_counter()
    try:
        simulation = simulation_named(command)
        config = simulation.schema().load(base, list(overrides))
        execute(simulation, config, out, argv=command_argv(command, base, overrides, out), quiet=True)
        code, message = 0, ""
    except Exception as exc:  # a failed run is a row of results.csv, never a dead worker
        code, message = outcome(exc)
    except KeyboardInterrupt as exc:
        code, message = outcome(exc)
    return {"exit_code": int(code), "message": message, "wall_s": time.perf_counter() - t}
