"""numba's on-disk cache, safe for processes that compile at the same time.

numba 0.68 saves a compiled kernel (``numba.core.caching.IndexDataCacheFile.save``) by reading
the function's index file, picking the first free data-file number, writing the index and then
the data file, with no lock. Two processes that compile variants of the same function at once
(the lattice's kernels are closures over the lattice's flags, one variant per lattice; test
workers, a sweep's dask workers, the demo's stages side by side) can pick the same number: the
index then names one variant's key beside the other's code, and a later process loads the wrong
kernel and computes another lattice without an error (on a clean clone the suite's JKR and
cylinder tests read forces 40 % to 4x off; a race of 8 processes over one closure loaded 2 of 8
variants wrong). :func:`install` makes each save one step under an exclusive ``flock`` on a
lock file beside the index, so that every process reads the index that the one before it wrote.

Where ``fcntl`` is missing (Windows) the save is left as numba has it.

Second, numba names a compiled function by its qualified name and a per-process counter
(``FunctionIdentity._unique_ids``, numba issue #10486). Processes that import the same modules in
the same order (test workers, a sweep's workers) count alike, so two variants of one closure
compiled in two processes get the same symbol; a process that then loads both from the cache
links one body for both, and a kernel calls the other lattice's code (on a clean clone the
cylinder's tests read the sphere's forces beside a float32 block run on another worker; with a
cache per worker they passed). :func:`install` draws each id at random instead (63 bits), as
numba's own counter is only ever read with ``next()``.
"""

from __future__ import annotations

import functools
import os
import secrets
from typing import Any

try:
    import fcntl
except ImportError:  # pragma: no cover - not POSIX
    fcntl = None  # type: ignore[assignment]

_MARK = "_contactlab_locked"


class _RandomIds:
    """An endless iterator of random 63-bit ids: a symbol no other process draws."""

    def __iter__(self) -> _RandomIds:
        return self

    def __next__(self) -> int:
        return secrets.randbits(63) | 1


def install() -> bool:
    """Put numba's cache saves under a lock and draw its function ids at random (idempotent; call
    before any kernel compiles); False where the lock is not possible."""
    from numba.core import bytecode, caching

    if hasattr(bytecode.FunctionIdentity, "_unique_ids") and not isinstance(
        bytecode.FunctionIdentity._unique_ids, _RandomIds
    ):
        bytecode.FunctionIdentity._unique_ids = _RandomIds()

    cls = getattr(caching, "IndexDataCacheFile", None)
    save = getattr(cls, "save", None)
    if fcntl is None or save is None:
        return False
    if getattr(save, _MARK, False):
        return True

    @functools.wraps(save)
    def locked_save(self: Any, key: Any, data: Any) -> None:
        lock_path = os.path.join(self._cache_path, self._index_name + ".lock")
        try:
            fd = os.open(lock_path, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError:  # a cache folder this process cannot write: numba will say so itself
            return save(self, key, data)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX)
            return save(self, key, data)
        finally:
            os.close(fd)  # releases the lock

    setattr(locked_save, _MARK, True)
    cls.save = locked_save
    return True
