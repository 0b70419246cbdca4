"""One run into one directory, owned from start to end: the protocol every caller goes through.

:class:`RunSession` checks ``--out`` against the inputs, locks it, clears what an earlier run
there owned (``--force``), writes ``config.toml`` and ``run.json`` (stages, the files written,
the outcome), turns SIGTERM into an interruption like Ctrl-C, sends the libraries' warnings to
``log.txt`` and counts the numba compile time. The ``contactlab`` command runs every writing
command in one; :func:`execute` runs a :class:`~contactlab.protocol.Simulation` in one for
compare, the sweep, the studies, the demo and a Python user.
"""

from __future__ import annotations

import contextlib
import logging
import signal
import threading
from collections.abc import Iterable, Iterator, Sequence
from pathlib import Path
from types import TracebackType
from typing import Any

from contactlab.config import Config
from contactlab.errors import InputError, Interrupted, RunFailure
from contactlab.outdir import OutLock, lock_out_dir, prepare_out_dir, refuse_inputs_inside
from contactlab.progress import library_warnings_to, numba_compile_time
from contactlab.protocol import Result, Simulation
from contactlab.rundir import RunDir

log = logging.getLogger("contactlab")

#: the files every run directory has (besides run.json)
ALWAYS_WRITTEN = ("config.toml", "log.txt")


def outcome(exc: BaseException | None) -> tuple[int, str]:
    """The exit code and run.json message of a run that ended with ``exc`` (None: it ended well).

    0 ok, 1 a failure during the run (RunFailure, or an internal error), 2 bad input, 128 + N a
    signal (SIGINT, SIGTERM)."""
    if exc is None:
        return 0, "ok"
    if isinstance(exc, InputError):
        return 2, str(exc)
    if isinstance(exc, RunFailure):
        return 1, str(exc)
    if isinstance(exc, KeyboardInterrupt):
        signum = exc.signum if isinstance(exc, Interrupted) else signal.SIGINT
        name = signal.Signals(signum).name
        detail = str(exc) if str(exc) and str(exc) != name else ""
        return 128 + int(signum), f"interrupted ({name})" + (f": {detail}" if detail else "")
    return 1, f"{type(exc).__name__}: {exc}"


@contextlib.contextmanager
def terminate_like_interrupt() -> Iterator[None]:
    """SIGTERM unwinds the run as Ctrl-C does (raising Interrupted), so every run keeps its
    results on either signal. Only the main thread can take signals; elsewhere nothing changes."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum: int, frame: object) -> None:
        raise Interrupted(signum)

    old = {s: signal.signal(s, handler) for s in (signal.SIGTERM, signal.SIGINT)}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)


def open_out_dir(out: str | Path, force: bool, continues: bool) -> OutLock:
    """Lock ``out`` and clear what an earlier run there owned (``force``); nothing is touched when
    any of it is refused (InputError)."""
    lock = lock_out_dir(out)
    try:
        prepare_out_dir(out, force=force, continues=continues)
        if not continues:  # left after clearing an earlier run's files: the user's, never replaced
            for name in ALWAYS_WRITTEN:
                if (Path(out) / name).exists():
                    raise InputError(
                        f"--out {out}: holds a {name} that contactlab did not write, and every run writes "
                        f"one; move it or choose another directory"
                    )
    except InputError:
        lock.release(drop_if_created=True)
        raise
    return lock


class RunSession:
    """``with RunSession(...) as rundir:`` one run in ``out``; see the module docstring.

    command: the run's command (run.json's ``command``); config: written to config.toml (None:
    none); argv: run.json's ``argv``; force: clear an earlier run's own files first; continues:
    the run goes on with the one in ``out`` (its files are kept and stay its own); inputs:
    (name, path) pairs ``out`` may not equal, contain or lie inside; stages: timings measured
    before the session (``{"inputs": s}``). Set ``code`` to a non-zero exit code a run returned
    without raising. On leaving, run.json holds the outcome (:func:`outcome`) and the exception,
    if any, goes on; ``rundir`` is None when the directory was refused before it was opened.
    """

    def __init__(
        self,
        command: str,
        out: str | Path,
        *,
        config: Config | None = None,
        argv: Sequence[str] | None = None,
        force: bool = False,
        continues: bool = False,
        inputs: Iterable[tuple[str, str | Path]] = (),
        stages: dict[str, float] | None = None,
    ) -> None:
        refuse_inputs_inside(out, inputs, allow=[Path(out)] if continues else [])
        self.command, self.out, self.config, self.argv = command, Path(out), config, list(argv or [])
        self.force, self.continues, self.stages = force, continues, dict(stages or {})
        self.rundir: RunDir | None = None
        self.code = 0
        self._lock: OutLock | None = None
        self._stack = contextlib.ExitStack()

    def __enter__(self) -> RunDir:
        self._lock = open_out_dir(self.out, self.force, self.continues)
        try:
            rd = self.rundir = RunDir(self.out, command=self.command, argv=self.argv)
            rd.info["stages"].update(self.stages)
            if self.config is not None:
                rd.write_text("config.toml", self.config.to_toml())
            self._stack.enter_context(terminate_like_interrupt())
            self.warned = self._stack.enter_context(library_warnings_to(rd.path / "log.txt"))
            self.compiled = self._stack.enter_context(numba_compile_time())
        except BaseException:
            self._end(*outcome(RunFailure("the run directory could not be opened")))
            raise
        return rd

    def __exit__(self, kind: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None) -> None:
        self._stack.close()
        assert self.rundir is not None
        code, message = outcome(exc)
        if exc is None and self.code:
            code, message = self.code, f"exit code {self.code}"
        if isinstance(exc, KeyboardInterrupt):
            self.rundir.record(signal=signal.Signals(code - 128).name)
        # a run whose stages compiled in forked children (the demo) records theirs; run here, they are seen here too
        children = float(self.rundir.info.get("numba_compile_s_children") or 0.0)
        self.rundir.record(
            numba_compile_s=max(self.compiled.seconds, children),
            numba_functions_compiled=self.compiled.functions,
            warnings=self.warned.count,
        )
        if self.warned.count:
            log.warning("%d warnings from the libraries, in %s", self.warned.count, self.rundir.path / "log.txt")
        self._end(code, message)

    def _end(self, code: int, message: str) -> None:
        try:
            if self.rundir is not None:
                self.rundir.finish(code, message)
        finally:
            if self._lock is not None:
                self._lock.release()


def execute(
    simulation: Simulation,
    config: Config | None,
    out: str | Path,
    *,
    force: bool = False,
    resume: str | Path | None = None,
    argv: Sequence[str] | None = None,
    **options: Any,
) -> Result:
    """Run ``simulation`` on ``config`` (None: its defaults) into the run directory ``out``, as
    ``contactlab <simulation.name> --out OUT`` does; returns its Result.

    force: clear an earlier run's own files there first (never the user's); resume: a run
    directory to go on from (``slide``; ``out`` may be it); argv: run.json's ``argv`` (default:
    the equivalent command line). options go to ``simulation.run`` (``quiet``, ``figures``).
    Raises what the run raises, after run.json has recorded it.
    """
    if config is None:
        resumed = getattr(simulation, "resumed_config", None)
        config = resumed(Path(resume)) if resume is not None and resumed else simulation.schema().defaults()
    continues = resume is not None and Path(resume).resolve() == Path(out).resolve()
    if argv is None:
        argv = [simulation.name, "--out", str(out), *(["--force"] if force else [])]
        argv += ["--resume", str(resume)] if resume is not None else []
    inputs = [("--resume", resume)] if resume is not None else []
    if resume is not None:
        options["resume"] = Path(resume)
    with RunSession(
        simulation.name, out, config=config, argv=argv, force=force, continues=continues, inputs=inputs
    ) as rundir:
        return simulation.run(config, rundir, **options)
