"""Run directories: every file written atomically, and a ``run.json`` that says what happened.

A file appears under its final name only once complete (written to a temporary name in the
same directory, then renamed), so an interrupted run never leaves a file that looks complete
but is not. ``run.json`` records versions, the git commit when available, cores, start and end
time, wall time per stage and the exit status with its message.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import errno
import importlib.metadata
import json
import math
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import contactlab
from contactlab import figures
from contactlab.errors import RunFailure
from contactlab.outdir import MANIFEST_KEY, Ownership, guard_foreign, note_written


def _current_umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


_UMASK = _current_umask()


@contextlib.contextmanager
def atomic_path(target: str | Path) -> Iterator[Path]:
    """Yield a temporary path beside ``target``; rename it onto ``target`` on success.

    For libraries that write by file name (``savefig``, ``np.savez``, ``meshio.write``). The
    temporary name keeps the suffix so that writers choosing a format by extension still work.
    """
    target = Path(target)
    guard_foreign(target)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{target.stem}.", suffix=f".part{target.suffix}", dir=target.parent)
    except OSError as exc:
        raise WriteFailure(target, exc) from None
    os.close(fd)
    tmp_path = Path(tmp)
    note_written(tmp_path, target)
    try:
        try:
            yield tmp_path
        except OSError as exc:
            raise WriteFailure(target, exc) from None
        except Exception as exc:  # a library that wraps the OSError (matplotlib, meshio)
            cause = _os_error_in(exc)
            if cause is None:
                raise
            raise WriteFailure(target, cause) from None
        if not tmp_path.is_file():  # a writer that failed without saying so removed its file
            raise WriteFailure(target, OSError(errno.EIO, "the writer left no file"))
        try:
            os.chmod(tmp_path, 0o666 & ~_UMASK)  # mkstemp makes 0600; give the file the user's usual mode
            os.replace(tmp_path, target)
        except OSError as exc:
            raise WriteFailure(target, exc) from None
    finally:
        with contextlib.suppress(OSError):
            tmp_path.unlink()


_WHY = {
    errno.ENOSPC: "the disk is full",
    errno.EFBIG: "the file would exceed the size limit of this process (ulimit -f) or the file system",
    errno.EDQUOT: "the disk quota is exceeded",
    errno.EACCES: "permission denied",
    errno.EPERM: "permission denied",
    errno.EROFS: "the file system is read-only",
    errno.ENOENT: "its folder has gone",
}


class WriteFailure(RunFailure):
    """A file of the run could not be written (exit 1): the message names the file and why (the
    disk is full, the size limit, permissions); what was written before it is kept."""

    def __init__(self, target: Path, cause: OSError) -> None:
        why = _WHY.get(cause.errno or 0, cause.strerror or str(cause))
        super().__init__(f"cannot write {target}: {why}")
        self.target = target
        self.errno = cause.errno


def _os_error_in(exc: BaseException) -> OSError | None:
    """The OSError an exception was raised from, if any (followed through __cause__/__context__)."""
    seen: set[int] = set()
    cur: BaseException | None = exc
    while cur is not None and id(cur) not in seen:
        if isinstance(cur, OSError):
            return cur
        seen.add(id(cur))
        cur = cur.__cause__ or cur.__context__
    return None


def check_written(ok: bool, target: str | Path) -> None:
    """Raise an OSError (WriteFailure inside :func:`atomic_path`) when a writer that reports failure
    only by its return value (``cv2.imwrite``) returned False, with the likely cause: a full disk,
    the process's file-size limit, or a folder that cannot be written."""
    if ok:
        return
    folder = Path(target).parent
    if _free_bytes(folder) < 1 << 20:
        raise OSError(errno.ENOSPC, "no space left")
    if resource.getrlimit(resource.RLIMIT_FSIZE)[0] != resource.RLIM_INFINITY:
        raise OSError(errno.EFBIG, "file too large")
    if not os.access(folder, os.W_OK):
        raise OSError(errno.EACCES, "permission denied")
    raise OSError(errno.EIO, "the image writer failed")


def _free_bytes(folder: Path) -> int:
    try:
        st = os.statvfs(folder)
    except OSError:
        return 1 << 62
    return st.f_bavail * st.f_frsize


def write_text(target: str | Path, text: str) -> Path:
    with atomic_path(target) as tmp:
        tmp.write_text(text)
    return Path(target)


def write_bytes(target: str | Path, data: bytes) -> Path:
    with atomic_path(target) as tmp:
        tmp.write_bytes(data)
    return Path(target)


def write_json(target: str | Path, obj: Any) -> Path:
    """Write ``obj`` as JSON atomically; a NaN or infinite number is written ``null`` (JSON has
    neither), so every command's summary.json and run.json is valid JSON for any reader."""
    return write_text(target, json.dumps(json_safe(obj), indent=2, allow_nan=False) + "\n")


def json_safe(obj: Any) -> Any:
    """``obj`` with numpy scalars and arrays as Python numbers and lists, paths as strings, tuples
    as lists and every NaN or infinite float as None."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: json_safe(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [json_safe(v) for v in obj]
    if obj is None or isinstance(obj, bool | int | str):
        return obj
    return json_safe(_json_default(obj))


def write_csv(target: str | Path, frame: Any, **kwargs: Any) -> Path:
    """Write a pandas DataFrame as CSV atomically (index off unless asked)."""
    kwargs.setdefault("index", False)
    with atomic_path(target) as tmp:
        frame.to_csv(tmp, **kwargs)
    return Path(target)


def save_figure(fig: Any, target: str | Path, dpi: int = 110, **kwargs: Any) -> Path:
    """Save a matplotlib Figure atomically in the formats ``--figure-format`` chose (PNG by
    default, then under exactly the name given): :func:`contactlab.figures.save`."""
    return figures.save(fig, target, dpi=dpi, **kwargs)


def _json_default(o: Any) -> Any:
    try:
        import numpy as np

        if isinstance(o, np.generic):
            return o.item()
        if isinstance(o, np.ndarray):
            return o.tolist()
    except ImportError:  # pragma: no cover
        pass
    if isinstance(o, Path):
        return str(o)
    raise TypeError(f"cannot write {type(o).__name__} to JSON")


def git_commit() -> str | None:
    """The commit of the source tree this package was imported from, if it is a git clone."""
    here = Path(__file__).resolve().parent.parent
    try:
        res = subprocess.run(
            ["git", "-C", str(here), "rev-parse", "HEAD"], capture_output=True, text=True, timeout=5, check=False
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return res.stdout.strip() or None if res.returncode == 0 else None


def environment() -> dict[str, Any]:
    """Versions and machine facts recorded in every run.json."""
    info: dict[str, Any] = {
        "contactlab_version": contactlab.__version__,
        "git_commit": git_commit(),
        "python": platform.python_version(),
        "platform": platform.platform(),
        "cores_available": os.cpu_count(),
    }
    for dist in ("numpy", "numba", "scipy", "pandas"):
        try:  # from the installed metadata: importing scipy and pandas to ask would take 0.3 s
            info[f"{dist}_version"] = importlib.metadata.version(dist)
        except importlib.metadata.PackageNotFoundError:
            continue
    try:
        import numba

        # the configured count: numba.get_num_threads() would start numba's thread pool here,
        # and a process whose GNU OpenMP pool has started cannot fork workers that use it
        info["cores_used"] = numba.config.NUMBA_NUM_THREADS
    except ImportError:  # pragma: no cover
        info["cores_used"] = 1
    return info


class RunDir:
    """One run's output directory: atomic writers, per-stage timing and ``run.json``.

    Use as a context manager, or call :meth:`finish` yourself. ``run.json`` is rewritten at
    every stage end, so an interrupted run still says how far it got.
    """

    def __init__(self, path: str | Path, command: str = "", argv: list[str] | None = None) -> None:
        self.path = Path(path)
        self.path.mkdir(parents=True, exist_ok=True)
        self.ownership = Ownership(self.path)
        self._t0 = time.perf_counter()
        self.info: dict[str, Any] = {
            "command": command,
            "argv": argv if argv is not None else sys.argv[1:],
            **environment(),
            "start_time": _now(),
            "end_time": None,
            "wall_s": None,
            "stages": {},
            "status": "running",
            "exit_code": None,
            "message": "",
        }
        self._flush()

    def file(self, name: str) -> Path:
        return self.path / name

    def write_text(self, name: str, text: str) -> Path:
        return write_text(self.path / name, text)

    def write_json(self, name: str, obj: Any) -> Path:
        return write_json(self.path / name, obj)

    def write_csv(self, name: str, frame: Any, **kwargs: Any) -> Path:
        return write_csv(self.path / name, frame, **kwargs)

    def atomic(self, name: str) -> contextlib.AbstractContextManager[Path]:
        return atomic_path(self.path / name)

    @contextlib.contextmanager
    def stage(self, name: str) -> Iterator[None]:
        """Time a stage; its wall time lands in run.json even if the stage fails."""
        t = time.perf_counter()
        try:
            yield
        finally:
            self.info["stages"][name] = self.info["stages"].get(name, 0.0) + time.perf_counter() - t
            self._flush()

    def record(self, **items: Any) -> None:
        """Add facts to run.json (e.g. ``numba_compile_s``, ``steps``)."""
        self.info.update(items)
        self._flush()

    def finish(self, exit_code: int, message: str = "") -> None:
        self.info["end_time"] = _now()
        self.info["wall_s"] = time.perf_counter() - self._t0
        self.info["exit_code"] = exit_code
        self.info["status"] = {0: "ok", 1: "failed", 2: "bad input"}.get(exit_code, "interrupted")
        self.info["message"] = message
        self._flush()
        self.ownership.release(recorded=True)

    def _flush(self) -> None:
        """Rewrite run.json, with the list of the files this run wrote so far (``owned_files``:
        what a later ``--force`` may remove)."""
        self.info[MANIFEST_KEY] = self.ownership.owned()
        write_json(self.path / "run.json", self.info)


def _now() -> str:
    return _dt.datetime.now(_dt.UTC).astimezone().isoformat(timespec="seconds")
