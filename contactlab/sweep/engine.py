"""Run a sweep's points on dask.distributed: a LocalCluster here, or any cluster by address.

The driver connects to the cluster first (a scheduler that does not answer leaves nothing
written), skips every run whose directory is complete, submits the rest as tasks
(:func:`contactlab.sweep.task.run_point`), and rewrites ``results.csv`` atomically as each result arrives,
so a sweep killed at any moment resumes from what it has. A worker that dies mid-run loses
only that run: the scheduler gives the task to another worker.

:func:`time_one_run` runs one point alone first (into a staging folder of the sweep's directory,
``STAGING``) and estimates the whole sweep's wall time from it; ``run_sweep(staged=...)`` then
moves that run into ``runs/<id>/``, where it counts as done.
"""

from __future__ import annotations

import contextlib
import logging
import math
import os
import signal
import sys
import time
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from contactlab.errors import InputError, Interrupted, RunFailure
from contactlab.outdir import MANIFEST_KEY, Ownership, remove_run_dir
from contactlab.progress import progress
from contactlab.rundir import write_json
from contactlab.sweep.results import collect_figures, is_complete, result_row, run_info, write_results
from contactlab.sweep.spec import Point, SweepSpec
from contactlab.sweep.task import run_point

log = logging.getLogger("contactlab.sweep")

#: the warning filter (a -W option) that keeps the resource tracker's leak report off stderr
RESOURCE_TRACKER_QUIET = "ignore::UserWarning:multiprocessing.resource_tracker"

#: how long to wait for a scheduler given by address before calling it unreachable (s)
CONNECT_TIMEOUT_S = 10
#: a sweep expected to take longer than this (s) starts only when asked to (``sweep --yes``)
CONFIRM_ABOVE_S = 3600.0
#: the folder of the sweep's directory where the timed run is written before the sweep starts
STAGING = ".contactlab-timing"
#: an open cluster: the dask Client and its description (for sweep.json), as open_cluster yields
Cluster = tuple[Any, dict[str, Any]]


@dataclass
class SweepOutcome:
    """What a sweep did: the rows of results.csv by id, and how many runs were reused or failed."""

    rows: dict[str, dict] = field(default_factory=dict)
    reused: int = 0
    failed: list[str] = field(default_factory=list)
    cluster: dict[str, Any] = field(default_factory=dict)
    wall_s: float = 0.0
    ownership: Ownership | None = None


@dataclass
class Estimate:
    """What one run timed alone says of the whole sweep.

    per_run_s: the timed run's own work (its stages, numba's compilation left out: a worker
    compiles once), s; runs: the runs to do, the timed one included; workers: the cluster's;
    total_s: the expected wall time of the sweep, the timed run included (s); ok: the timed run
    succeeded; staged: {point id: its run directory} for ``run_sweep(staged=...)`` (empty when
    it failed: the sweep redoes it and records its error).
    """

    per_run_s: float
    runs: int
    workers: int
    total_s: float
    ok: bool
    staged: dict[str, Path] = field(default_factory=dict)


def duration(seconds: float) -> str:
    """A wall time for a person: ``45 s``, ``17 min``, ``2.8 h``."""
    if not math.isfinite(seconds):
        return "an unknown time"
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 5400:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"


def default_workers() -> int:
    """One worker per core (each with one numba thread): the runs of a sweep are independent."""
    return max(1, os.cpu_count() or 1)


@contextlib.contextmanager
def open_cluster(scheduler: str | None, workers: int | None) -> Iterator[tuple[Any, dict[str, Any]]]:
    """A dask Client and a description of its cluster (for sweep.json).

    scheduler: ``tcp://HOST:PORT`` of a running scheduler (exit 2 when none answers within
    CONNECT_TIMEOUT_S), or None for a LocalCluster of ``workers`` processes with
    cores // workers numba threads each, so that workers x threads = cores.
    """
    from distributed import Client, LocalCluster

    if scheduler:
        try:
            client = Client(scheduler, timeout=f"{CONNECT_TIMEOUT_S}s")
        except (OSError, TimeoutError, ValueError) as exc:
            raise InputError(f"--scheduler {scheduler}: no dask scheduler answers there ({exc})") from None
        with client:
            info = client.scheduler_info()
            yield (
                client,
                {
                    "kind": "external",
                    "address": scheduler,
                    "workers": len(info.get("workers", {})),
                    "dashboard": client.dashboard_link,
                },
            )
        return
    cores = os.cpu_count() or 1
    n = workers or default_workers()
    threads = max(1, cores // n)
    env = {"NUMBA_NUM_THREADS": str(threads), "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
    # a worker process stopped by a signal leaves a semaphore that multiprocessing's resource
    # tracker (a process of its own, started with this interpreter's -W options) reports as
    # "leaked" on stderr at the end: nothing a user can act on, and the tracker frees it anyway
    if RESOURCE_TRACKER_QUIET not in sys.warnoptions:
        sys.warnoptions.append(RESOURCE_TRACKER_QUIET)
    with (
        LocalCluster(
            n_workers=n,
            threads_per_worker=1,
            processes=True,
            env=env,
            dashboard_address=":0",
            # A task's own error comes back through its future and lands in results.csv; what
            # the workers log at ERROR is the shutdown race of a heartbeat sent to a scheduler
            # that has just closed (after a signal), a traceback that says nothing to the user.
            silence_logs=logging.CRITICAL,
        ) as cluster,
        Client(cluster) as client,
    ):
        yield (
            client,
            {
                "kind": "local",
                "address": cluster.scheduler_address,
                "workers": n,
                "threads_per_worker": threads,
                "dashboard": client.dashboard_link,
            },
        )


def _existing(spec: SweepSpec, runs_dir: Path, outcome: SweepOutcome, adopted: set[str] | None = None) -> list:
    """Collect the complete runs (those in ``adopted``, run just before, are not counted as
    reused); clear the rest. Returns the points still to run."""
    pending = []
    for point in spec.points:
        rd = runs_dir / point.id
        if is_complete(rd):
            info = run_info(rd) or {}
            done = {"exit_code": 0, "wall_s": info.get("wall_s")}
            outcome.rows[point.id] = result_row(spec, point, done, collect_figures(rd, spec.collect))
            outcome.reused += point.id not in (adopted or set())
        else:
            if not remove_run_dir(rd):
                left = ", ".join(sorted(p.name for p in rd.iterdir())[:5])
                raise InputError(f"{rd}: an incomplete run holds files contactlab did not write ({left}); move them")
            pending.append(point)
    return pending


def pending_points(spec: SweepSpec, runs_dir: Path) -> list[Point]:
    """The points whose run directory is not complete (read only: nothing is cleared here)."""
    return [p for p in spec.points if not is_complete(runs_dir / p.id)]


def _run_seconds(run_dir: Path, wall_s: float) -> float:
    """One run's own work (s): the sum of its run.json stages less numba's compile time (a worker
    compiles its kernels once), or ``wall_s`` (the task's wall time) without stages."""
    info = run_info(run_dir) or {}
    stages = info.get("stages") if isinstance(info.get("stages"), dict) else {}
    work = sum(v for v in stages.values() if isinstance(v, int | float)) if stages else wall_s
    compiled = info.get("numba_compile_s")
    if isinstance(compiled, int | float) and 0 < compiled < work:
        work -= compiled
    return float(work) if math.isfinite(work) and work > 0 else float(wall_s)


def time_one_run(spec: SweepSpec, pending: Sequence[Point], out_dir: str | Path, cluster: Cluster) -> Estimate:
    """Run ``pending[0]`` alone on ``cluster`` into ``out_dir/STAGING/<id>`` and estimate the wall
    time of all ``pending`` runs from it: per run x (1 + ceil((n - 1) / workers)) seconds.

    Nothing else of the sweep is written; the caller removes the staging folder (:func:`drop_staging`)
    when the sweep does not go on, or hands ``staged`` to :func:`run_sweep`, which keeps the run.
    """
    client, described = cluster
    point = pending[0]
    run_dir = Path(out_dir) / STAGING / point.id
    run_dir.parent.mkdir(parents=True, exist_ok=True)
    base = str(spec.base) if spec.base else None
    threads = described.get("threads_per_worker")
    future = client.submit(run_point, spec.command, base, point.overrides, str(run_dir), threads,
                           key=f"{spec.command}-timing-{point.id}", pure=False)  # fmt: skip
    try:
        result = future.result()
    except Exception as exc:  # the task itself broke (e.g. its worker died)
        result = {"exit_code": 1, "message": f"{type(exc).__name__}: {exc}", "wall_s": math.nan}
    ok = result.get("exit_code") == 0 and is_complete(run_dir)
    per = _run_seconds(run_dir, float(result.get("wall_s", math.nan)))
    workers = max(1, int(described.get("workers") or 1))
    total = per * (1 + math.ceil((len(pending) - 1) / workers))
    return Estimate(per, len(pending), workers, total, ok, {point.id: run_dir} if ok else {})


def drop_staging(out_dir: str | Path) -> None:
    """Remove the staging folder of a timed run (one not kept, or left by a killed sweep): each
    run's own files by its record, then the folder if nothing else is left."""
    staging = Path(out_dir) / STAGING
    if not staging.is_dir():
        return
    for run_dir in staging.iterdir():
        if run_dir.is_dir() and not run_dir.is_symlink():
            remove_run_dir(run_dir)
    with contextlib.suppress(OSError):
        staging.rmdir()


def _adopt(staged: Mapping[str, Path], runs_dir: Path) -> set[str]:
    """Move the runs done before the sweep started (the timed one) into ``runs/<id>/``; their ids."""
    adopted = set()
    for pid, run_dir in staged.items():
        target = runs_dir / pid
        if not is_complete(run_dir) or not remove_run_dir(target):
            continue
        run_dir.rename(target)
        adopted.add(pid)
    drop_staging(runs_dir.parent)  # what is left there: a timed run that failed
    return adopted


def run_sweep(
    spec: SweepSpec,
    out_dir: str | Path,
    scheduler: str | None = None,
    workers: int | None = None,
    quiet: bool = False,
    cluster: Cluster | None = None,
    staged: Mapping[str, Path] | None = None,
) -> SweepOutcome:
    """Run every point of ``spec`` not already complete under ``out_dir/runs/``.

    cluster: an open cluster (:func:`open_cluster`) to run on; without one, the scheduler at
    ``scheduler`` is connected to before any file is written (InputError, exit 2, and nothing
    written, when it does not answer), or a LocalCluster of ``workers`` is started when there is
    a run to do. staged: {point id: a complete run directory} of runs done before (the timed run
    of :func:`time_one_run`): moved into ``runs/<id>/`` and counted as done, not as reused.

    Writes ``results.csv`` after every result and ``sweep.json`` at the start and the end. Raises
    RunFailure (exit 1) at the end when a run failed, naming them; the others are kept. On SIGINT
    or SIGTERM, sweep.json says ``interrupted`` and the signal, and the Interrupted raised says how
    many runs are done (the same command again goes on from them).
    """
    out = Path(out_dir)
    runs_dir = out / "runs"
    t0 = time.perf_counter()
    with contextlib.ExitStack() as stack:
        if cluster is None and scheduler:  # the cluster answers before anything is written
            cluster = stack.enter_context(open_cluster(scheduler, workers))
        return _sweep(spec, out, runs_dir, t0, cluster, staged or {}, workers, quiet)


def _sweep(
    spec: SweepSpec,
    out: Path,
    runs_dir: Path,
    t0: float,
    cluster: Cluster | None,
    staged: Mapping[str, Path],
    workers: int | None,
    quiet: bool,
) -> SweepOutcome:
    outcome = SweepOutcome(ownership=Ownership(out, manifest="sweep.json"))
    final = [False]  # sweep.json's last record (every file written) is on disk
    if cluster is not None:
        outcome.cluster = cluster[1]
    try:
        runs_dir.mkdir(parents=True, exist_ok=True)
        adopted = _adopt(staged, runs_dir)
        pending = _existing(spec, runs_dir, outcome, adopted)
        results_csv = out / "results.csv"
        write_results(results_csv, spec, outcome.rows)
        _write_sweep_json(out, spec, outcome, pending=len(pending), status="running")
        try:
            if pending:
                _run_pending(spec, pending, runs_dir, results_csv, outcome, cluster, workers, quiet)
        except KeyboardInterrupt as exc:
            signum = exc.signum if isinstance(exc, Interrupted) else int(signal.SIGINT)
            outcome.wall_s = time.perf_counter() - t0
            name = signal.Signals(signum).name
            left = len(spec.points) - len(outcome.rows)
            _write_sweep_json(out, spec, outcome, pending=left, status="interrupted", signal=name)
            final[0] = True
            done = sum(1 for r in outcome.rows.values() if r["status"] == "ok")
            raise Interrupted(
                signum,
                f"{done} of {len(spec.points)} runs done ({outcome.reused} reused, {left} not), in {results_csv}",
            ) from None
        outcome.failed = [pid for pid, row in outcome.rows.items() if row["status"] != "ok"]
        outcome.wall_s = time.perf_counter() - t0
        _write_sweep_json(out, spec, outcome, pending=0, status="failed" if outcome.failed else "ok")
        final[0] = True
        if outcome.failed:
            lines = [f"{pid} ({outcome.rows[pid]['error']})" for pid in outcome.failed]
            raise RunFailure(f"{len(lines)} of {len(spec.points)} runs failed: " + "; ".join(lines))
        return outcome
    finally:  # the user's files need no guard now; the ledger only where sweep.json's last record is not written
        outcome.ownership.release(recorded=final[0])


def _run_pending(
    spec: SweepSpec,
    pending: list,
    runs_dir: Path,
    results_csv: Path,
    outcome: SweepOutcome,
    cluster: Cluster | None,
    workers: int | None,
    quiet: bool,
) -> None:
    """Run the pending points on ``cluster`` (None: a LocalCluster of ``workers``); each result
    goes into ``outcome`` and results.csv."""
    from distributed import as_completed

    opened = contextlib.nullcontext(cluster) if cluster is not None else open_cluster(None, workers)
    with opened as (client, described):
        outcome.cluster = described
        if not quiet:
            print(f"sweep: {len(pending)} runs on {described['address']}; dashboard {described.get('dashboard')}",
                  file=sys.stderr)  # fmt: skip
        threads = described.get("threads_per_worker")
        base = str(spec.base) if spec.base else None
        futures = {
            client.submit(
                run_point, spec.command, base, p.overrides, str(runs_dir / p.id), threads,
                key=f"{spec.command}-{p.id}", pure=False,
            ): p
            for p in pending
        }  # fmt: skip
        bar = progress(total=len(futures), desc=f"sweep {spec.command}")
        try:
            for fut in as_completed(futures):
                point = futures[fut]
                try:
                    result = fut.result()
                except Exception as exc:  # the task itself broke (e.g. the worker died too often)
                    result = {"exit_code": 1, "message": f"{type(exc).__name__}: {exc}", "wall_s": float("nan")}
                figures = collect_figures(runs_dir / point.id, spec.collect) if result["exit_code"] == 0 else {}
                outcome.rows[point.id] = result_row(spec, point, result, figures)
                write_results(results_csv, spec, outcome.rows)
                bar.update(1)
        finally:
            bar.close()


def _write_sweep_json(
    out: Path, spec: SweepSpec, outcome: SweepOutcome, pending: int, status: str, signal: str | None = None
) -> None:
    ok = sum(1 for r in outcome.rows.values() if r["status"] == "ok")
    write_json(
        out / "sweep.json",
        {
            **spec.to_dict(),
            "status": status,
            **({"signal": signal} if signal else {}),
            "cluster": outcome.cluster,
            MANIFEST_KEY: outcome.ownership.owned() if outcome.ownership is not None else [],
            "totals": {
                "runs": len(spec.points),
                "ok": ok,
                "failed": len(outcome.rows) - ok,
                "reused": outcome.reused,
                "pending": pending,
                "wall_s": outcome.wall_s,
            },
        },
    )
