"""Independent jobs (a run's figures) on the idle cores once a run has finished computing.

Drawing a figure is single-threaded Python inside matplotlib, so threads do not help. A forked
child starts in microseconds with everything the parent imported and holds (the run's arrays
are not copied until written, nor pickled), so each job runs in its own child, at most one per
core at a time. Where fork is not available (Windows, or ``CONTACTLAB_FORK=0``), or for a
single job, the jobs run one after the other in the calling process.

A job must only write its own files: what it returns or changes in memory is lost with the
child. A job that raises makes :func:`run_all` raise RunFailure naming it, after the others have
finished.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import traceback
from collections.abc import Callable, Sequence

from contactlab.errors import RunFailure

__all__ = ["can_fork", "run_all"]


def can_fork() -> bool:
    """True where jobs can run in forked children (POSIX, unless CONTACTLAB_FORK=0)."""
    return os.environ.get("CONTACTLAB_FORK", "1") != "0" and "fork" in multiprocessing.get_all_start_methods()


def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def _child(job: Callable[[], object], conn) -> None:
    # the parent handles Ctrl-C and SIGTERM (and stops the children); a child just ends
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    try:
        job()
        conn.send(None)
    except BaseException as exc:  # reported by the parent, which names the job
        conn.send(f"{type(exc).__name__}: {exc}\n{traceback.format_exc()}")
    finally:
        conn.close()


def run_all(jobs: Sequence[tuple[str, Callable[[], object]]], workers: int | None = None) -> None:
    """Run every (name, job) to its end, in forked children where possible (module docstring).

    workers: most children at a time (default: the cores this process may use).
    """
    workers = max(1, workers or _cores())
    if len(jobs) <= 1 or workers == 1 or not can_fork():
        for _, job in jobs:
            job()
        return
    ctx = multiprocessing.get_context("fork")
    waiting = list(jobs)
    running: list[tuple[str, object, object]] = []
    failed: list[str] = []
    try:
        while waiting or running:
            while waiting and len(running) < workers:
                name, job = waiting.pop(0)
                recv, send = ctx.Pipe(duplex=False)
                proc = ctx.Process(target=_child, args=(job, send), name=f"contactlab-{name}", daemon=True)
                proc.start()
                send.close()
                running.append((name, proc, recv))
            name, proc, recv = running.pop(0)
            try:
                error = recv.recv()
            except EOFError:  # the child died without a word (killed, out of memory)
                error = "ended without reporting"
            proc.join()
            recv.close()
            if error is not None or proc.exitcode != 0:
                failed.append(f"{name} ({(error or f'exit code {proc.exitcode}').splitlines()[0]})")
    finally:
        for _, proc, _ in running:  # interrupted: stop what is still drawing
            proc.terminate()
            proc.join()
    if failed:
        raise RunFailure("could not write " + "; ".join(failed))
