"""Independent jobs (a run's figures) on the idle cores once a run has finished computing.

Drawing a figure is single-threaded Python inside matplotlib, so threads do not help. A forked
child starts in microseconds with everything the parent imported and holds (the run's arrays
are not copied until written, nor pickled), so each job runs in its own child, at most one per
core at a time. Where fork is not available (Windows, or ``CONTACTLAB_FORK=0``), or for a
single job, the jobs run one after the other in the calling process.

A job must only write its own files: what it returns or changes in memory is lost with the
child, except the value it returns, which :func:`run_each` hands back (pickled). A job that
raises makes :func:`run_all` raise RunFailure naming it, after the others have finished.
"""

from __future__ import annotations

import multiprocessing
import multiprocessing.connection as mp_connection
import os
import signal
import sys
import traceback
from collections.abc import Callable, Iterator, Sequence
from typing import Any, TypeVar

from contactlab.errors import RunFailure

__all__ = ["can_fork", "run_all", "run_each"]

T = TypeVar("T")


def can_fork(parallel_kernels: bool = False) -> bool:
    """True where jobs can run in forked children (POSIX, unless CONTACTLAB_FORK=0).

    parallel_kernels: the jobs run numba's parallel kernels, which a child cannot once this
    process has started numba's GNU OpenMP pool (:func:`_numba_pool_forbids_fork`).
    """
    if os.environ.get("CONTACTLAB_FORK", "1") == "0" or "fork" not in multiprocessing.get_all_start_methods():
        return False
    return not (parallel_kernels and _numba_pool_forbids_fork())


def _numba_pool_forbids_fork() -> bool:
    """True when this process has started numba's GNU OpenMP thread pool: a forked child that
    runs a parallel kernel then kills itself ("fork() called from a process already using GNU
    OpenMP"). A pool not started yet, or the workqueue and TBB pools, fork safely."""
    nb = sys.modules.get("numba")
    if nb is None:
        return False
    try:
        return nb.threading_layer() == "omp"
    except ValueError:  # no parallel kernel has run, nor a thread count been asked for
        return False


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
        result = job()
        try:
            conn.send((result, None))
        except Exception:  # a result that cannot be pickled: the job's files are what counts
            conn.send((None, None))
    except BaseException as exc:  # reported by the parent, which names the job
        conn.send((None, f"{type(exc).__name__}: {exc}\n{traceback.format_exc()}"))
    finally:
        conn.close()


def run_each(
    jobs: Sequence[tuple[str, Callable[[], T]]],
    workers: int | None = None,
    parallel_kernels: bool = False,
    meanwhile: Callable[[], object] | None = None,
) -> Iterator[tuple[str, T | None, str | None]]:
    """Run every (name, job); yield (name, result, error) as each ends, in the order they end.

    result: what the job returned (pickled back from the child; None when it failed); error:
    None, or the exception's type and message followed by its traceback. workers: most children
    at a time (default: the cores this process may use). parallel_kernels: the jobs run numba's
    parallel kernels (see :func:`can_fork`; where they cannot fork, they run here one after the
    other). meanwhile: work of this process that the jobs do not need, done here once the first
    children have started (first of all where the jobs run here); what it raises stops the
    children and propagates. Closing the generator early (or a signal in the parent) stops the
    children still running.
    """
    workers = max(1, workers or _cores())
    if len(jobs) <= 1 or workers == 1 or not can_fork(parallel_kernels):
        if meanwhile is not None:
            meanwhile()
        for name, job in jobs:
            try:
                yield name, job(), None
            except Exception as exc:
                yield name, None, f"{type(exc).__name__}: {exc}\n{traceback.format_exc()}"
        return
    ctx = multiprocessing.get_context("fork")
    waiting = list(jobs)
    running: dict[Any, tuple[str, Any]] = {}  # receiving end -> (name, process)
    try:
        while waiting or running:
            while waiting and len(running) < workers:
                name, job = waiting.pop(0)
                recv, send = ctx.Pipe(duplex=False)
                proc = ctx.Process(target=_child, args=(job, send), name=f"contactlab-{name}")
                proc.start()
                send.close()
                running[recv] = (name, proc)
            if meanwhile is not None:
                meanwhile, work = None, meanwhile
                work()
            for recv in mp_connection.wait(list(running)):
                name, proc = running.pop(recv)
                try:
                    result, error = recv.recv()
                except EOFError:  # the child died without a word (killed, out of memory)
                    result, error = None, "ended without reporting"
                proc.join()
                recv.close()
                if error is None and proc.exitcode != 0:
                    error = f"exit code {proc.exitcode}"
                yield name, result, error
    finally:
        for _, proc in running.values():  # interrupted: stop what is still running
            proc.terminate()
            proc.join()


def run_all(
    jobs: Sequence[tuple[str, Callable[[], object]]],
    workers: int | None = None,
    meanwhile: Callable[[], object] | None = None,
) -> None:
    """Run every (name, job) to its end (:func:`run_each`, with its ``meanwhile``); RunFailure
    naming those that failed."""
    done = run_each(jobs, workers, meanwhile=meanwhile)
    failed = [f"{name} ({error.splitlines()[0]})" for name, _, error in done if error]
    if failed:
        raise RunFailure("could not write " + "; ".join(failed))
