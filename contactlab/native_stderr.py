"""What C libraries write to the process's stderr (file descriptor 2), kept off the terminal.

libjpeg ("Premature end of JPEG file", "Corrupt JPEG data: ..."), libpng, libtiff, ffmpeg's
``av_log`` and OpenCV's own warnings write straight to file descriptor 2, below Python, so
:func:`contactlab.progress.library_warnings_to` cannot see them. Inside
:func:`native_stderr_to` descriptor 2 points at a temporary file, while Python's ``sys.stderr``
(and the logging handlers and progress bars that write to it) keeps the original stderr, so the
command's own one-line messages still reach the user. At the end the captured text goes into the
run's log (or, without one, back onto stderr, so a library caller loses nothing) and is counted.

A decoder can ask what was written while it decoded one frame (:meth:`NativeStderr.mark` before,
:meth:`NativeStderr.since` after): libjpeg only warns about a truncated or damaged file and still
returns an image, so its messages are how a frame that decoded with errors is told from a good one.
"""

from __future__ import annotations

import contextlib
import io
import logging
import os
import sys
import tempfile
import threading
from collections.abc import Iterator
from pathlib import Path

__all__ = ["NativeStderr", "native_stderr_to", "active"]

_lock = threading.Lock()
_active: NativeStderr | None = None


class NativeStderr:
    """Descriptor 2 redirected into a temporary file (see the module docstring).

    lines: the lines captured, counted when the capture ends.
    """

    def __init__(self, fd: int) -> None:
        self._fd = fd
        self.lines = 0

    def mark(self) -> int:
        """The number of bytes captured so far (a position for :meth:`since`)."""
        return os.fstat(self._fd).st_size

    def since(self, mark: int) -> list[str]:
        """The non-empty lines captured after ``mark``."""
        size = os.fstat(self._fd).st_size
        if size <= mark:
            return []
        text = os.pread(self._fd, size - mark, mark).decode("utf-8", errors="replace")
        return [line.strip() for line in text.splitlines() if line.strip()]


def active() -> NativeStderr | None:
    """The capture in force in this process, or None."""
    return _active


def _retarget_handlers(old: object, new: object) -> list[logging.StreamHandler]:
    """Point every logging StreamHandler that writes to ``old`` at ``new``; returns those changed."""
    changed = []
    loggers = [logging.getLogger()] + [
        lg for lg in logging.Logger.manager.loggerDict.values() if isinstance(lg, logging.Logger)
    ]
    for lg in loggers:
        for h in lg.handlers:
            if isinstance(h, logging.StreamHandler) and getattr(h, "stream", None) is old:
                h.setStream(new)  # type: ignore[arg-type]
                changed.append(h)
    return changed


@contextlib.contextmanager
def native_stderr_to(log_file: str | Path | None, replay: bool = True) -> Iterator[NativeStderr]:
    """Capture what C libraries write to descriptor 2 inside the block; see the module docstring.

    log_file: where the captured lines go at the end (appended, under a header line); None: back
    onto stderr, unless not ``replay`` (then they are dropped: a probe whose findings the caller
    reports itself). Nested blocks share the outermost capture. Where descriptor 2 cannot be
    redirected (no such descriptor), the block captures nothing.
    """
    global _active
    with _lock:
        outer = _active
    if outer is not None:
        yield outer
        return
    try:
        sys.stderr.flush()
        saved = os.dup(2)
    except (OSError, ValueError, AttributeError):
        yield NativeStderr(os.open(os.devnull, os.O_RDONLY))
        return
    cap = tempfile.TemporaryFile(prefix="contactlab-stderr-")
    os.dup2(cap.fileno(), 2)
    old_stderr = sys.stderr
    new_stderr = io.TextIOWrapper(
        os.fdopen(os.dup(saved), "wb", buffering=0), encoding=getattr(old_stderr, "encoding", None) or "utf-8",
        errors="backslashreplace", line_buffering=True, write_through=True,
    )  # fmt: skip
    sys.stderr = new_stderr
    handlers = _retarget_handlers(old_stderr, new_stderr)
    state = NativeStderr(cap.fileno())
    with _lock:
        _active = state
    try:
        yield state
    finally:
        with _lock:
            _active = None
        for h in handlers:
            h.setStream(old_stderr)  # type: ignore[arg-type]
        sys.stderr = old_stderr
        new_stderr.flush()
        os.dup2(saved, 2)
        os.close(saved)
        captured = os.pread(cap.fileno(), state.mark(), 0) if state.mark() else b""
        cap.close()
        new_stderr.close()
        text = captured.decode("utf-8", errors="replace")
        state.lines = sum(1 for line in text.splitlines() if line.strip())
        if state.lines:
            if log_file is not None:
                with open(log_file, "a", encoding="utf-8") as f:
                    f.write(f"--- {state.lines} line(s) the libraries wrote to stderr ---\n{text}")
                    if not text.endswith("\n"):
                        f.write("\n")
            elif replay:
                old_stderr.write(text)
                old_stderr.flush()
