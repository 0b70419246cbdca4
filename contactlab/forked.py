"""Independent jobs (a run's figures) on the idle cores once a run has finished computing.

Drawing a figure is single-threaded Python inside matplotlib, so threads do not help. A forked
child starts in microseconds with everything the parent imported and holds (the run's arrays
are not copied until written, nor pickled), so each job runs in its own child, at most one per
core at a time. Where fork is not available (Windows, or ``CONTACTLAB_FORK=0``), or for a
single job, the jobs run one after the other in the calling process.

:class:`Standby` forks its child before the run instead: the child imports what the job will need
(pandas and matplotlib: 0.6 s) on the idle core while the run computes, then receives the job, and
can start jobs in the background before it (a run's figures that its first phases decide).

A job must only write its own files: what it returns or changes in memory is lost with the
child, except the value it returns, which :func:`run_each` hands back (pickled). A job that
raises makes :func:`run_all` raise RunFailure naming it, after the others have finished.
"""

from __future__ import annotations

import importlib
import multiprocessing
import multiprocessing.connection as mp_connection
import os
import pickle
import signal
import sys
import threading
import traceback
from collections.abc import Callable, Iterator, Sequence
from typing import Any, TypeVar

from contactlab.errors import RunFailure

__all__ = ["Standby", "can_fork", "cores", "run_all", "run_each"]

T = TypeVar("T")


def can_fork(parallel_kernels: bool = False) -> bool:
    """True where jobs can run in forked children (POSIX, unless CONTACTLAB_FORK=0 or this is a
    daemonic process, such as a sweep's dask worker).

    parallel_kernels: the jobs run numba's parallel kernels, which a child cannot once this
    process has started numba's GNU OpenMP pool (:func:`_numba_pool_forbids_fork`).
    """
    if os.environ.get("CONTACTLAB_FORK", "1") == "0" or "fork" not in multiprocessing.get_all_start_methods():
        return False
    if multiprocessing.current_process().daemon:  # a dask worker's process may not have children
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


def cores() -> int:
    """The cores this process may run on."""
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
    workers = max(1, workers or cores())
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


def _exit_on_sigterm(signum: int, frame: object) -> None:
    sys.exit(128 + signum)  # unwinds run_each, which stops the children it forked


def _standby(modules: Sequence[str], jobs, results, parents_ends: tuple) -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.signal(signal.SIGTERM, _exit_on_sigterm)
    for end in parents_ends:  # else the pipe of jobs never reads as closed here
        end.close()
    for name in modules:
        try:
            importlib.import_module(name)
        except Exception:  # the job itself will raise it, with its traceback
            pass
    background: list[tuple[str, Any, Any]] = []  # (name, receiving end, process) of the jobs started early
    ctx = multiprocessing.get_context("fork")
    try:
        while True:
            try:
                func, args, early = jobs.recv()
            except EOFError:  # the parent closed without its call (the run failed or was interrupted)
                return
            if early:  # a grandchild of its own; its outcome goes with the call's
                recv, send = ctx.Pipe(duplex=False)
                proc = ctx.Process(target=_child, args=(_Call(func, args), send), name="contactlab-early")
                proc.start()
                send.close()
                background.append((getattr(func, "__name__", str(func)), recv, proc))
                continue
            try:
                value, error = func(*args), None
            except Exception as exc:
                value, error = None, f"{type(exc).__name__}: {exc}\n{traceback.format_exc()}"
            failed = [f"{name} failed: {err.splitlines()[0]}" for name, err in _finish(background)]
            if failed and error is None:
                value, error = None, "RunFailure: " + "; ".join(failed)
            try:
                results.send((value, error))
            except Exception as exc:  # a value that cannot be pickled
                results.send((None, f"{type(exc).__name__}: {exc}\n{traceback.format_exc()}"))
            return
    finally:
        for _, _, proc in background:  # interrupted: stop what is still running
            proc.terminate()
            proc.join()
        results.close()


class _Call:
    """func(*args) as the job of a forked :func:`_child`."""

    def __init__(self, func: Callable[..., object], args: tuple) -> None:
        self.func, self.args = func, args

    def __call__(self) -> object:
        return self.func(*self.args)


def _finish(background: list[tuple[str, Any, Any]]) -> list[tuple[str, str]]:
    """Wait for the jobs started early; (name, error) of those that failed. Empties the list."""
    failed = []
    while background:
        name, recv, proc = background.pop(0)
        try:
            _, error = recv.recv()
        except EOFError:
            error = "ended without reporting"
        proc.join()
        recv.close()
        if error is None and proc.exitcode != 0:
            error = f"exit code {proc.exitcode}"
        if error is not None:
            failed.append((name, error))
    return failed


class Standby:
    """One child forked now, importing ``modules`` while this process goes on, that later runs one
    call: ``submit(func, *args)`` (a module-level function; it and its arguments are pickled to
    the child), ``result()`` waits for its value. ``submit_early(func, *args)`` before it starts
    a job at once, in a child of the standby's own, beside this process; the call's ``result()``
    waits for those too and raises RunFailure naming the ones that failed.

    For a run's files on 2 cores: pandas and matplotlib are imported on the idle core during the
    run instead of after it (or in a thread, where they take the GIL from the run's Python side).
    Where fork is not available, or the child is gone (killed), the call runs here in
    ``result()``. Use as a context manager: leaving it ends a child still waiting.
    """

    def __init__(self, modules: Sequence[str]) -> None:
        self._call: tuple[Callable[..., Any], tuple] | None = None
        self._early: list[tuple[Callable[..., Any], tuple]] = []  # run in result() where no child does
        self._senders: list[threading.Thread] = []
        self._proc = None
        if can_fork():
            ctx = multiprocessing.get_context("fork")
            jobs_recv, self._jobs = ctx.Pipe(duplex=False)
            self._results, results_send = ctx.Pipe(duplex=False)
            # not a daemon: the child forks children of its own (run_all) for the figures
            self._proc = ctx.Process(
                target=_standby,
                args=(modules, jobs_recv, results_send, (self._jobs, self._results)),
                name="contactlab-standby",
            )
            self._proc.start()
            jobs_recv.close()
            results_send.close()

    def submit(self, func: Callable[..., T], *args: Any) -> None:
        """Hand ``func(*args)`` to the child; returns at once (the bytes go over in a thread)."""
        self._call = (func, args)
        self._send(func, args, early=False)

    def submit_early(self, func: Callable[..., object], *args: Any) -> None:
        """Start ``func(*args)`` now, in a child of the standby's own, beside this process (its
        files are what counts: its value is dropped); only before :meth:`submit`. Where there is
        no standby child, it runs in ``result()``, before the call."""
        if self._call is not None:
            raise RuntimeError("Standby.submit_early() after submit()")
        self._early.append((func, args))
        self._send(func, args, early=True)

    def _send(self, func: Callable[..., object], args: tuple, early: bool) -> None:
        if self._proc is None:
            return
        blob = pickle.dumps((func, args, early), protocol=pickle.HIGHEST_PROTOCOL)
        before = self._senders[-1] if self._senders else None

        def send() -> None:
            if before is not None:  # in the order submitted
                before.join()
            try:
                self._jobs.send_bytes(blob)
            except OSError:  # the child is gone: result() runs the call here
                pass

        sender = threading.Thread(target=send, daemon=True)
        self._senders.append(sender)
        sender.start()

    def result(self) -> Any:
        """The submitted call's value; RunFailure when it raised (in the child or here)."""
        if self._call is None:
            raise RuntimeError("Standby.result() before submit()")
        func, args = self._call
        if self._proc is not None:
            self._senders[-1].join()
            try:
                value, error = self._results.recv()
            except EOFError:  # the child died (killed, out of memory): do it here
                self.close(wait=False)
            else:
                if error is not None:
                    first = error.splitlines()[0]
                    if first.startswith("RunFailure: "):  # already says what failed
                        raise RunFailure(first.removeprefix("RunFailure: "))
                    raise RunFailure(f"{getattr(func, '__name__', func)} failed: {first}")
                return value
        try:
            for early, early_args in self._early:
                early(*early_args)
            return func(*args)
        except RunFailure:
            raise
        except Exception as exc:
            raise RunFailure(f"{getattr(func, '__name__', func)} failed: {type(exc).__name__}: {exc}") from exc

    def close(self, wait: bool = True) -> None:
        """End the child: at once if it still waits for a call or ``wait`` is False (an error or
        a signal here), after the call otherwise."""
        if self._proc is None:
            return
        if wait and self._senders:
            self._senders[-1].join()
        self._jobs.close()  # a child still waiting reads EOF and ends
        if wait:
            self._proc.join(timeout=60)
        if self._proc.exitcode is None:
            self._proc.terminate()
            self._proc.join()
        self._results.close()
        self._proc = None

    def __enter__(self) -> Standby:
        return self

    def __exit__(self, exc_type: object, *exc: object) -> None:
        self.close(wait=exc_type is None)
