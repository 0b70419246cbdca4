"""``contactlab bench sweep``: what the engine costs beside the runs, and the built-in's throughput.

Figures:

- ``task_roundtrip_ms``: the median time from submitting one trivial task to having its result,
  one task at a time, on a LocalCluster of 2 workers (the latency a run pays to dask);
- ``task_overhead_ms``: the wall time per trivial task of a batch of them spread over the same
  cluster (what each run of a large sweep pays, amortized);
- ``cluster_start_s``: starting and stopping that LocalCluster;
- ``mu_vs_depth_runs_per_hour_1w`` / ``_2w``: the ``mu-vs-depth`` built-in end to end with 1 and
  with 2 workers (kernels already in numba's cache), and ``mu_vs_depth_overhead_s_per_run_2w``:
  the sweep's wall x workers minus the runs' own wall times, per run (cluster start, scheduling,
  collecting, results.csv). Skipped with ``--quick``.
"""

from __future__ import annotations

import dataclasses
import statistics
import tempfile
import time
from pathlib import Path

#: trivial tasks timed one at a time, and in one batch
ROUNDTRIPS, BATCH = 30, 400


def _noop(i: int) -> int:
    return i


def task_figures(workers: int = 2, roundtrips: int = ROUNDTRIPS, batch: int = BATCH) -> dict[str, float]:
    """Dask's own cost per task on a LocalCluster of ``workers`` processes (see the module docstring)."""
    # dask and pandas: 0.65 s to import, not wanted by `import contactlab.sweep.bench`
    from contactlab.sweep.engine import open_cluster

    t0 = time.perf_counter()
    with open_cluster(None, workers) as (client, _):
        started = time.perf_counter() - t0
        client.submit(_noop, -1, pure=False).result()  # the workers have imported the task's module
        trips = []
        for i in range(roundtrips):
            t = time.perf_counter()
            client.submit(_noop, i, pure=False).result()
            trips.append(time.perf_counter() - t)
        t = time.perf_counter()
        client.gather(client.map(_noop, range(batch), pure=False))
        per_task = (time.perf_counter() - t) / batch
        t = time.perf_counter()
    stopped = time.perf_counter() - t
    return {
        "task_roundtrip_ms": 1e3 * statistics.median(trips),
        "task_overhead_ms": 1e3 * per_task,
        "cluster_start_s": started + stopped,
    }


def builtin_figures(name: str = "mu-vs-depth", workers: tuple[int, ...] = (1, 2)) -> dict[str, float]:
    """Runs per hour of a built-in sweep with each worker count, and its overhead per run."""
    # the registrations, the built-in sweeps (numpy), dask and pandas: 0.1, 0.2 and 0.65 s to import,
    # not wanted by `import contactlab.sweep.bench` nor by task_figures
    from contactlab.registry import registered_commands
    from contactlab.sweep.builtins import builtin_spec
    from contactlab.sweep.engine import run_sweep
    from contactlab.sweep.spec import sweepable

    key = name.replace("-", "_")
    spec = builtin_spec(name, sweepable(registered_commands()))
    figures: dict[str, float] = {}
    with tempfile.TemporaryDirectory(prefix="bench-sweep-") as tmp:
        # one run first, so that every timed sweep finds the kernels in numba's cache
        run_sweep(dataclasses.replace(spec, points=spec.points[:1]), Path(tmp) / "fill", workers=1, quiet=True)
        for n in workers:
            outcome = run_sweep(spec, Path(tmp) / f"w{n}", workers=n, quiet=True)
            runs = len(outcome.rows)
            figures[f"{key}_runs_per_hour_{n}w"] = 3600.0 * runs / outcome.wall_s
            own = sum(float(r["wall_s"]) for r in outcome.rows.values())
            figures[f"{key}_overhead_s_per_run_{n}w"] = (outcome.wall_s * n - own) / runs
    return figures


def run_bench(quick: bool = False) -> dict[str, float]:
    """The figures of ``contactlab bench sweep`` (``quick``: the task figures only, few tasks)."""
    if quick:
        return task_figures(roundtrips=5, batch=20)
    return {**task_figures(), **builtin_figures()}
