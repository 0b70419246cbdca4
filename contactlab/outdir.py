"""The output directory's safety rules: never lose a file contactlab did not write.

- An ``--out`` that equals, contains or lies inside one of the command's inputs is refused
  before anything is touched (:func:`refuse_inputs_inside`).
- A run directory records the files contactlab wrote there (``owned_files`` in ``run.json``,
  :class:`Ownership`); ``--force`` removes only those (:func:`clear_owned`). A directory without
  that record is never cleared, and a file there that contactlab did not write is never replaced
  (:func:`guard_foreign`, checked by every atomic write of :mod:`contactlab.rundir`).
- One run at a time writes into a directory (:class:`OutLock`): a second is refused while the
  first runs; the lock of a killed run is released by the system with its process, so a stale
  lock file is detected and taken over.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import glob as _glob
import json
import os
import socket
import tempfile
from collections.abc import Iterable, Sequence
from pathlib import Path

from contactlab.errors import InputError, RunFailure

#: the lock file of a run directory while a run writes there
LOCK_NAME = ".contactlab.lock"
#: the run.json key listing the files (and folders, ending in "/") a run wrote, relative POSIX paths
MANIFEST_KEY = "owned_files"
#: the same list, appended to as each file is written (so a run killed between two rewrites of
#: run.json still has a record of every file it wrote)
LEDGER_NAME = ".contactlab-owned"


# ------------------------------------------------------------------------------ inputs vs --out
def _input_root(path: str | Path) -> Path:
    """The file or folder an input names; a glob's folder before its first wildcard."""
    text = str(path)
    if _glob.has_magic(text):
        parts = Path(text).parts
        head = [p for p in parts[: next(i for i, p in enumerate(parts) if _glob.has_magic(p))]]
        return Path(*head) if head else Path(".")
    return Path(text)


def refuse_inputs_inside(out: str | Path, inputs: Iterable[tuple[str, str | Path]], allow: Sequence[Path] = ()) -> None:
    """Refuse (InputError, exit 2) an ``out`` that equals, contains or lies inside an input.

    inputs: (the option that names it, e.g. ``--forces``, its path) pairs; a None or empty path is
    skipped. allow: inputs that may equal ``out`` (a run that goes on in its own directory:
    ``slide --resume DIR --out DIR``); they may still not contain it or lie inside it.
    """
    target = Path(out).expanduser().resolve()
    allowed = {Path(p).expanduser().resolve() for p in allow}
    for flag, given in inputs:
        if given is None or str(given) == "":
            continue
        src = _input_root(given).expanduser().resolve()
        where = None
        if src == target:
            if src in allowed:
                continue
            where = "is the input"
        elif target in src.parents:
            where = "contains the input"
        elif src in target.parents and not src.is_file():
            where = "lies inside the input"
        if where:
            raise InputError(
                f"--out {out}: {where} {flag} {given}; a run would overwrite or, with --force, clear it; "
                "choose an output directory outside the command's inputs"
            )


# ------------------------------------------------------------------------------------- ownership
def read_manifest(run_json: Path) -> set[str] | None:
    """The owned files recorded in a run.json (or sweep.json) and in the ledger beside it; None
    when the JSON has no such record."""
    try:
        info = json.loads(run_json.read_text())
    except (OSError, ValueError):
        return None
    owned = info.get(MANIFEST_KEY) if isinstance(info, dict) else None
    if not isinstance(owned, list) or not all(isinstance(p, str) for p in owned):
        return None
    try:
        ledger = (run_json.parent / LEDGER_NAME).read_text().splitlines()
    except OSError:
        ledger = []
    return set(owned) | {line for line in ledger if line and not line.startswith(("/", "../"))}


def _tree(root: Path) -> set[str]:
    """Every file and folder under root as relative POSIX paths (folders end in "/")."""
    found: set[str] = set()
    for here, dirs, files in os.walk(root):
        rel = Path(here).relative_to(root)
        for d in dirs:
            found.add((rel / d).as_posix() + "/")
        for f in files:
            found.add((rel / f).as_posix())
    found.discard(LOCK_NAME)
    found.discard(LEDGER_NAME)
    return found


class Ownership:
    """Which files of a directory this run wrote: what appears after the start, and what an earlier
    run there owned and this one keeps (a resumed run). Everything else is the user's.

    A directory inside one whose run is open in this process (a study's sweep) inherits that
    run's view: only what is the user's there is foreign, not the enclosing run's own files.
    """

    def __init__(self, root: str | Path, manifest: str = "run.json") -> None:
        self.root = Path(root)
        before = _tree(self.root) if self.root.is_dir() else set()
        base = self.root.resolve()
        enclosing = [o for o in _OPEN if o.base == base or o.base in base.parents]
        if enclosing:
            self.foreign = {p for p in before if str(base / p.rstrip("/")) in enclosing[-1].foreign_abs}
        else:
            inherited = read_manifest(self.root / manifest) or set()
            self.foreign = before - inherited - {manifest}
        self.base = base
        self.foreign_abs = {str(base / p.rstrip("/")) for p in self.foreign}
        _OPEN.append(self)

    def owned(self) -> list[str]:
        """The files and folders under the root that contactlab wrote (sorted, relative)."""
        return sorted(_tree(self.root) - self.foreign) if self.root.is_dir() else []

    def note(self, path: Path) -> None:
        """Append a file about to be written (and its folders) to the ledger."""
        try:
            rel = path.resolve().relative_to(self.base)
        except ValueError:
            return
        lines = [rel.as_posix()] + [p.as_posix() + "/" for p in rel.parents if p != Path(".")]
        with contextlib.suppress(OSError), open(self.base / LEDGER_NAME, "a") as fh:
            fh.write("\n".join(lines) + "\n")

    def release(self, recorded: bool = False) -> None:
        """Stop guarding the user's files of this directory (the run is over); ``recorded``: the
        final list is written (run.json), so the ledger is no longer needed."""
        if self in _OPEN:
            _OPEN.remove(self)
        if recorded:
            with contextlib.suppress(OSError):
                (self.base / LEDGER_NAME).unlink()


#: the ownership records of the run directories open in this process (innermost last)
_OPEN: list[Ownership] = []


def guard_foreign(target: Path) -> None:
    """Refuse (RunFailure, exit 1) to replace a file that contactlab did not write."""
    if _OPEN and any(str(target.resolve()) in o.foreign_abs for o in _OPEN):
        raise RunFailure(f"{target}: not written by contactlab, so it is not replaced; move it or choose another --out")


def note_written(*paths: Path) -> None:
    """Record files about to be written in the ledger of the innermost open run that holds them."""
    for path in paths:
        full = path.resolve()
        for o in reversed(_OPEN):
            if o.base in full.parents:
                o.note(full)
                break


def clear_owned(root: Path, manifest: str = "run.json") -> None:
    """Remove the files and then the emptied folders that the run recorded in ``root/manifest``
    wrote; nothing else. A run directory nested in an owned folder is cleared by its own record."""
    owned = read_manifest(root / manifest)
    if owned is None:
        return
    owned |= {manifest, LEDGER_NAME}
    for rel in sorted(owned, key=lambda p: len(Path(p.rstrip("/")).parts), reverse=True):  # the deepest first
        path = root / rel.rstrip("/")
        if rel.endswith("/"):
            if path.is_dir() and not path.is_symlink():
                if (path / "run.json").is_file():
                    clear_owned(path)
                with contextlib.suppress(OSError):  # not empty: it holds the user's files
                    path.rmdir()
        elif path.is_symlink() or path.is_file():
            path.unlink()


# ------------------------------------------------------------------------------------------ lock
class OutLock:
    """An exclusive lock on a directory for one run (``flock`` on ``.contactlab.lock``).

    The system drops the lock when its process ends, however it ends, so a lock file left by a
    killed run is stale, and taken over. ``acquire`` refuses (InputError) while another run holds it.
    """

    def __init__(self, root: str | Path, created: bool = False) -> None:
        self.root = Path(root)
        self.path = self.root / LOCK_NAME
        self.created = created  # the directory did not exist before this run
        self._fd: int | None = None

    def acquire(self) -> None:
        fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            os.close(fd)
            if exc.errno not in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                raise
            holder = self.path.read_text(errors="replace").strip() or "another run"
            raise InputError(
                f"--out {self.root}: another contactlab run is writing there ({holder}); "
                "wait for it to end or choose another directory"
            ) from None
        os.ftruncate(fd, 0)
        os.write(fd, f"pid {os.getpid()} on {socket.gethostname()}".encode())
        self._fd = fd

    def release(self, drop_if_created: bool = False) -> None:
        """Remove the lock file and let go of the lock; with ``drop_if_created``, also remove the
        directory if this run created it and it is empty (a run refused before it wrote)."""
        if self._fd is None:
            return
        with contextlib.suppress(OSError):
            self.path.unlink()
        os.close(self._fd)
        self._fd = None
        if drop_if_created and self.created:
            with contextlib.suppress(OSError):
                self.root.rmdir()


# ---------------------------------------------------------------------------------- preparation
def _is_empty(root: Path) -> bool:
    return not any(p.name != LOCK_NAME for p in root.iterdir())


def prepare_out_dir(path: str | Path, force: bool = False, continues: bool = False) -> Path:
    """Create ``path``, writable; refuse a non-empty directory unless ``force`` (InputError, exit 2).

    With ``force``, the files an earlier run recorded as its own in ``run.json`` are removed first
    (none of its files stay beside the new run's) unless the new run ``continues`` it (``slide
    --resume DIR --out DIR``); the user's files there stay, and are never replaced. A run
    directory with no record of its files (an older contactlab's, or a foreign run.json) is
    refused: contactlab cannot tell its files from the user's there.
    """
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise InputError(f"--out {out}: exists and is not a directory")
    if out.is_dir() and not _is_empty(out):
        if not force:
            raise InputError(f"--out {out}: directory is not empty; pass --force to write into it")
        if (out / "run.json").is_file() and not continues:
            if read_manifest(out / "run.json") is None:
                raise InputError(
                    f"--out {out}: its run.json lists no files written by contactlab (an older version's run, "
                    "or not contactlab's), so --force cannot tell them from yours; choose another directory"
                )
            clear_owned(out)
    try:
        out.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=out):
            pass
    except OSError as exc:
        raise InputError(f"--out {out}: cannot write there ({exc.strerror or exc})") from None
    return out


def lock_out_dir(path: str | Path) -> OutLock:
    """Take the run lock of ``path``, creating the directory if it is missing (InputError, exit 2,
    when another run holds it or it cannot be created). ``release(drop_if_created=True)`` removes
    a directory that was created only to be refused and is still empty."""
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise InputError(f"--out {out}: exists and is not a directory")
    created = not out.exists()
    try:
        out.mkdir(parents=True, exist_ok=True)
        lock = OutLock(out, created=created)
        lock.acquire()
    except InputError:
        if created:
            with contextlib.suppress(OSError):
                out.rmdir()
        raise
    except OSError as exc:
        raise InputError(f"--out {out}: cannot write there ({exc.strerror or exc})") from None
    return lock


def remove_run_dir(path: Path) -> bool:
    """Remove a run directory's own files (by its run.json's record) and the folder when nothing
    else is left in it; True when it is gone. A folder without a record is left as it is."""
    if not path.exists():
        return True
    if (path / LOCK_NAME).exists():  # left by a killed run (one still running refuses: InputError)
        stale = OutLock(path)
        stale.acquire()
        stale.release()
    clear_owned(path)
    with contextlib.suppress(OSError):
        path.rmdir()
    return not path.exists()


def record_owned(json_path: Path, ownership: Ownership) -> None:
    """Rewrite the ownership record of an existing JSON file (sweep.json) with what its directory
    holds now that contactlab wrote (files written after its last rewrite included)."""
    # import cycle: contactlab.rundir imports this module at its top
    from contactlab.rundir import write_json

    info = json.loads(json_path.read_text())
    info[MANIFEST_KEY] = ownership.owned()
    write_json(json_path, info)
