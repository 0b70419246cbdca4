"""Progress bars and logging shared by every subcommand.

Progress bars (tqdm) show only when stderr is a terminal and ``--quiet`` was not given.
Messages go through :mod:`logging` under the ``contactlab`` logger; ``-v`` shows debug.
"""

from __future__ import annotations

import contextlib
import logging
import sys
import time
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from typing import Any, TypeVar

from tqdm.auto import tqdm

log = logging.getLogger("contactlab")

_quiet = False
T = TypeVar("T")


class _StderrHandler(logging.StreamHandler):
    """Writes to ``sys.stderr`` as it is when a record is emitted, not as it was when the handler
    was made: a caller (a test, a notebook, :mod:`contactlab.native_stderr`) that swaps stderr
    between two commands in one process must not leave the log writing to a closed stream."""

    def __init__(self) -> None:
        super().__init__(sys.stderr)

    @property  # type: ignore[override]
    def stream(self):  # noqa: D401 - the current stderr
        return sys.stderr

    @stream.setter
    def stream(self, value) -> None:  # StreamHandler.__init__ and setStream assign it
        pass


def configure(quiet: bool = False, verbose: int = 0) -> None:
    """Set up logging to stderr and whether progress bars may show."""
    global _quiet
    _quiet = quiet
    level = logging.DEBUG if verbose > 0 else (logging.WARNING if quiet else logging.INFO)
    root = logging.getLogger("contactlab")
    root.setLevel(level)
    if not root.handlers:
        handler = _StderrHandler()
        handler.setFormatter(logging.Formatter("%(levelname)s %(name)s: %(message)s"))
        root.addHandler(handler)
    for h in root.handlers:
        h.setLevel(level)


def bars_enabled() -> bool:
    return not _quiet and sys.stderr.isatty()


def progress(iterable: Iterable[T] | None = None, total: float | None = None, desc: str = "", **kw: Any) -> tqdm:
    """A tqdm bar, disabled under ``--quiet`` or when stderr is not a terminal."""
    return tqdm(iterable, total=total, desc=desc, disable=not bars_enabled(), leave=False, **kw)


_compiled: set[str] = set()


def timed_first_call(name: str, fn: Callable[..., T], *args: Any, **kwargs: Any) -> tuple[T, float]:
    """Call ``fn``; the first time ``name`` is seen in this process, log how long it took.

    Wrap the first call of a numba kernel with it so users see the compile (or cache load)
    time once. Returns the result and the seconds taken.
    """
    first = name not in _compiled
    t = time.perf_counter()
    with compile_lock() if first else contextlib.nullcontext():
        out = fn(*args, **kwargs)
    dt = time.perf_counter() - t
    if first:
        _compiled.add(name)
        log.info("numba: %s compiled/loaded in %.2f s (first call)", name, dt)
    return out, dt


@contextlib.contextmanager
def compile_lock() -> Iterator[None]:
    """Hold the machine's numba compile lock (``flock`` on a file beside numba's cache, or in the
    temporary folder): processes that compile or load kernels at once into one cache directory
    (the workers of a sweep) take turns, since numba's cache index written by two at once once
    gave one of them another variant's kernel."""
    import fcntl
    import os
    import tempfile

    folder = os.environ.get("NUMBA_CACHE_DIR") or tempfile.gettempdir()
    try:
        os.makedirs(folder, exist_ok=True)
        fd = os.open(os.path.join(folder, ".contactlab-numba-compile.lock"), os.O_RDWR | os.O_CREAT, 0o666)
    except OSError:  # no lock where none can be made: compiling alone is the usual case
        yield
        return
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)


@dataclass
class CompileTime:
    """Numba compilation seen inside a :func:`numba_compile_time` block (filled in at its end)."""

    seconds: float = 0.0
    functions: int = 0


#: what the progress bars say while numba compiles
COMPILE_NOTE = "compiling kernels (first run only)"


def _compile_notice() -> Any:
    """A numba event listener that, while the outermost compilation lasts, relabels every open
    progress bar with COMPILE_NOTE (or shows a bar of its own when none is open), so a user knows
    why the first run waits."""
    from numba.core import event

    class CompileNotice(event.Listener):
        def __init__(self) -> None:
            self.depth = 0
            self.saved: dict[Any, str] = {}
            self.own: tqdm | None = None

        def on_start(self, ev: Any) -> None:
            self.depth += 1
            if self.depth != 1 or not bars_enabled():
                return
            bars = [b for b in list(getattr(tqdm, "_instances", ())) if not b.disable]
            for bar in bars:
                self.saved[bar] = bar.desc
                bar.set_description_str(COMPILE_NOTE)
            if not bars:
                self.own = tqdm(total=None, desc=COMPILE_NOTE, bar_format="{desc}: {elapsed}", leave=False)

        def on_end(self, ev: Any) -> None:
            self.depth = max(0, self.depth - 1)
            if self.depth:
                return
            for bar, desc in self.saved.items():
                bar.set_description_str(desc)
            self.saved.clear()
            if self.own is not None:
                self.own.close()
                self.own = None

    return CompileNotice()


@contextlib.contextmanager
def numba_compile_time() -> Iterator[CompileTime]:
    """Measure the wall time numba spends compiling inside the block (loading from cache is not
    compiling, so a second run of the same code shows 0) and log it when there was any; while
    numba compiles, the progress bars say so (COMPILE_NOTE)."""
    from numba.core import event

    result = CompileTime()
    with (
        event.install_recorder("numba:compile") as recorder,
        event.install_listener("numba:compile", _compile_notice()),
    ):
        try:
            yield result
        finally:
            depth, start = 0, 0.0
            # compile events nest (a kernel compiles the functions it calls): count the outermost
            for stamp, ev in sorted(recorder.buffer, key=lambda item: item[0]):
                if ev.is_start:
                    if depth == 0:
                        start = stamp
                    depth += 1
                elif ev.is_end and depth > 0:
                    depth -= 1
                    if depth == 0:
                        result.seconds += stamp - start
                        result.functions += 1
    if result.functions:
        log.info(
            "numba: compiled %d function(s) in %.1f s (first run; later runs load them from the cache)",
            result.functions,
            result.seconds,
        )


class _Counter(logging.Handler):
    def __init__(self) -> None:
        super().__init__(logging.WARNING)
        self.count = 0

    def emit(self, record: logging.LogRecord) -> None:
        self.count += 1


@contextlib.contextmanager
def library_warnings_to(log_file: Any) -> Iterator[_Counter]:
    """Route Python warnings (numpy's RuntimeWarnings and the like) raised inside the block into
    ``log_file`` instead of stderr, and count them (``.count``); the block's own ``contactlab``
    messages are written there too. Without a file (a command that writes no run directory) the
    block changes nothing."""
    import warnings

    counter = _Counter()
    if log_file is None:
        yield counter
        return
    handler = logging.FileHandler(log_file, encoding="utf-8", delay=True)
    handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(name)s: %(message)s"))
    py = logging.getLogger("py.warnings")
    ours = logging.getLogger("contactlab")
    old_propagate = py.propagate
    py.addHandler(handler)
    py.addHandler(counter)
    py.propagate = False
    ours.addHandler(handler)
    with warnings.catch_warnings():
        warnings.simplefilter("default")
        logging.captureWarnings(True)
        try:
            yield counter
        finally:
            logging.captureWarnings(False)
            py.removeHandler(handler)
            py.removeHandler(counter)
            py.propagate = old_propagate
            ours.removeHandler(handler)
            handler.close()
