"""Run a sweep's points on dask.distributed: a LocalCluster here, or any cluster by address.

The driver skips every run whose directory is complete, submits the rest as tasks
(:func:`contactlab.sweep.task.run_point`), and rewrites ``results.csv`` atomically as each result arrives,
so a sweep killed at any moment resumes from what it has. A worker that dies mid-run loses
only that run: the scheduler gives the task to another worker.
"""

from __future__ import annotations

import contextlib
import logging
import os
import signal
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from contactlab.errors import InputError, Interrupted, RunFailure
from contactlab.outdir import MANIFEST_KEY, Ownership, remove_run_dir
from contactlab.progress import progress
from contactlab.rundir import write_json
from contactlab.sweep.results import collect_figures, is_complete, result_row, run_info, write_results
from contactlab.sweep.spec import SweepSpec

log = logging.getLogger("contactlab.sweep")

#: how long to wait for a scheduler given by address before calling it unreachable (s)
CONNECT_TIMEOUT_S = 10


@dataclass
class SweepOutcome:
    """What a sweep did: the rows of results.csv by id, and how many runs were reused or failed."""

    rows: dict[str, dict] = field(default_factory=dict)
    reused: int = 0
    failed: list[str] = field(default_factory=list)
    cluster: dict[str, Any] = field(default_factory=dict)
    wall_s: float = 0.0
    ownership: Ownership | None = None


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


def _existing(spec: SweepSpec, runs_dir: Path, outcome: SweepOutcome) -> list:
    """Collect the complete runs; clear the rest. Returns the points still to run."""
    pending = []
    for point in spec.points:
        rd = runs_dir / point.id
        if is_complete(rd):
            info = run_info(rd) or {}
            done = {"exit_code": 0, "wall_s": info.get("wall_s")}
            outcome.rows[point.id] = result_row(spec, point, done, collect_figures(rd, spec.collect))
            outcome.reused += 1
        else:
            if not remove_run_dir(rd):
                left = ", ".join(sorted(p.name for p in rd.iterdir())[:5])
                raise InputError(f"{rd}: an incomplete run holds files contactlab did not write ({left}); move them")
            pending.append(point)
    return pending


def run_sweep(
    spec: SweepSpec,
    out_dir: str | Path,
    scheduler: str | None = None,
    workers: int | None = None,
    quiet: bool = False,
) -> SweepOutcome:
    """Run every point of ``spec`` not already complete under ``out_dir/runs/``.

    Writes ``results.csv`` after every result and ``sweep.json`` at the start and the end. Raises
    RunFailure (exit 1) at the end when a run failed, naming them; the others are kept. On SIGINT
    or SIGTERM, sweep.json says ``interrupted`` and the signal, and the Interrupted raised says how
    many runs are done (the same command again goes on from them).
    """
    out = Path(out_dir)
    runs_dir = out / "runs"
    t0 = time.perf_counter()
    outcome = SweepOutcome(ownership=Ownership(out, manifest="sweep.json"))
    try:
        runs_dir.mkdir(parents=True, exist_ok=True)
        pending = _existing(spec, runs_dir, outcome)
        results_csv = out / "results.csv"
        write_results(results_csv, spec, outcome.rows)
        _write_sweep_json(out, spec, outcome, pending=len(pending), status="running")
        try:
            if pending:
                _run_pending(spec, pending, runs_dir, results_csv, outcome, scheduler, workers, quiet)
        except KeyboardInterrupt as exc:
            signum = exc.signum if isinstance(exc, Interrupted) else int(signal.SIGINT)
            outcome.wall_s = time.perf_counter() - t0
            name = signal.Signals(signum).name
            left = len(spec.points) - len(outcome.rows)
            _write_sweep_json(out, spec, outcome, pending=left, status="interrupted", signal=name)
            done = sum(1 for r in outcome.rows.values() if r["status"] == "ok")
            raise Interrupted(
                signum,
                f"{done} of {len(spec.points)} runs done ({outcome.reused} reused, {left} not), in {results_csv}",
            ) from None
        outcome.failed = [pid for pid, row in outcome.rows.items() if row["status"] != "ok"]
        outcome.wall_s = time.perf_counter() - t0
        _write_sweep_json(out, spec, outcome, pending=0, status="failed" if outcome.failed else "ok")
        if outcome.failed:
            lines = [f"{pid} ({outcome.rows[pid]['error']})" for pid in outcome.failed]
            raise RunFailure(f"{len(lines)} of {len(spec.points)} runs failed: " + "; ".join(lines))
        return outcome
    finally:
        outcome.ownership.release()  # its record is written; the user's files need no guard now


def _run_pending(
    spec: SweepSpec,
    pending: list,
    runs_dir: Path,
    results_csv: Path,
    outcome: SweepOutcome,
    scheduler: str | None,
    workers: int | None,
    quiet: bool,
) -> None:
    """Run the pending points on a cluster; each result goes into ``outcome`` and results.csv."""
    from distributed import as_completed

    from contactlab.sweep.task import run_point

    with open_cluster(scheduler, workers) as (client, described):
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
