"""One run of a sweep, as a dask task: the ordinary command, in the worker's process.

Running in-process (not in a subprocess) keeps the numba kernels compiled in the worker from one
run to the next. The run directory is cleared first, so a run redone after a worker died never
mixes its files with the dead attempt's.
"""

from __future__ import annotations

import contextlib
import io
import json
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any


def command_argv(command: str, base: str | None, overrides: Sequence[str], run_dir: str | Path) -> list[str]:
    """The ``contactlab`` arguments that repeat one run of a sweep by hand."""
    argv = [command, *([str(base)] if base else [])]
    for item in overrides:
        argv += ["--set", item]
    return [*argv, "--out", str(run_dir), "--quiet"]


def run_point(
    command: str, base: str | None, overrides: Sequence[str], run_dir: str, threads: int | None = None
) -> dict[str, Any]:
    """Run one point into ``run_dir``; returns its exit code, message and wall seconds.

    threads: the numba threads this run may use (None: the worker's default). Never raises for
    a failed run: the outcome is in the returned dict and in the run's ``run.json``.
    """
    from contactlab.cli import main
    from contactlab.outdir import remove_run_dir

    if threads:
        import numba

        numba.set_num_threads(max(1, min(threads, numba.config.NUMBA_NUM_THREADS)))
    out = Path(run_dir)
    remove_run_dir(out)
    t = time.perf_counter()
    try:
        with contextlib.redirect_stdout(io.StringIO()):  # the run's own report line: run.json has the outcome
            code = main(command_argv(command, base, overrides, out))
    except SystemExit as exc:  # argparse: cannot happen for a validated point, but must not kill the worker
        code = exc.code if isinstance(exc.code, int) else 2
    wall = time.perf_counter() - t
    message = ""
    info = out / "run.json"
    if info.is_file():
        message = json.loads(info.read_text()).get("message", "")
    return {"exit_code": int(code), "message": message if code else "", "wall_s": wall}
