"""Machine heuristics of the kernels: how many threads a lattice runs on, the CPU's last-level
cache, and whether (and in what bands) the componentwise block steps two at a time.

The measurements behind the thresholds are in the project's docs (performance notes); none of
these choices changes a result: the kernels give the same numbers for any thread count, and two
steps a sweep the same numbers as one.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numba as nb
import numpy as np

from adhesion import kernels as K
from adhesion import lattice as L

#: below this many mobile nodes the compiled kernels run on one thread. Each step ends in a
#: barrier; when another process holds a core, that barrier waits for the scheduler at every step,
#: and a small lattice's steps collapse to a few per cent of their idle speed. Small lattices
#: (tests, quick looks) give up a little idle speed for never collapsing; bigger ones keep all
#: threads (set NUMBA_NUM_THREADS=1 on a loaded machine).
SERIAL_BELOW = 8192


def run_threads(grid: L.Grid, threads: int = 0) -> int:
    """The kernels' thread count for ``grid``: one below SERIAL_BELOW nodes, else ``threads``
    (``run.threads``; 0 = all numba threads, more than those = all of them)."""
    if grid.mobile_nodes < SERIAL_BELOW:
        return 1
    return min(threads or nb.get_num_threads(), nb.config.NUMBA_NUM_THREADS)


#: the most bytes of one band's window in the two-step sweep: wider lattices get narrower bands
#: (two windows larger than the cache overflow it; bands of unequal shares cost more)
PAIR_WINDOW_BYTES = 4_400_000


def last_level_cache_bytes() -> int | None:
    """Size of the CPU's largest cache (Linux sysfs), or None where it cannot be read."""
    sizes = []
    for f in Path("/sys/devices/system/cpu/cpu0/cache").glob("index*/size"):
        try:
            text = f.read_text().strip().upper()
        except OSError:
            continue
        scale = {"K": 1 << 10, "M": 1 << 20, "G": 1 << 30}.get(text[-1:], 1)
        digits = text.rstrip("KMG")
        if digits.isdigit():
            sizes.append(int(digits) * scale)
    return max(sizes) if sizes else None


#: two steps a sweep once the block's state is this many times the last-level cache (below, one
#: step a sweep, flat fields, keeps up with them or wins; see :func:`pairs_pay`)
PAIRS_ABOVE_CACHE = 2.0


def pairs_pay(grid: L.Grid, dtype: Any) -> bool:
    """Whether the componentwise block should step two at a time: when its state (u, v twice and
    the diagonal, 13 words a node) is over PAIRS_ABOVE_CACHE times the last-level cache, or that
    is not known (below, one step a sweep keeps up with two or wins)."""
    llc = last_level_cache_bytes()
    return llc is None or 13 * grid.size * np.dtype(dtype).itemsize > PAIRS_ABOVE_CACHE * llc


def pair_rings(grid: L.Grid, threads: int, dtype: Any) -> np.ndarray:
    """Scratch of the componentwise block's two-step sweep (:func:`adhesion.kernels.run_chunk`):
    bands of rows, one per thread or more (a multiple of the threads) so that each band's window
    (``PAIR_SLOTS`` planes of its rows and one more row on either side, six state fields) stays
    within PAIR_WINDOW_BYTES. A model without the sweep gets (1, 6, 1) instead (build_model)."""
    _, NY, NX = grid.shape
    fit = max(PAIR_WINDOW_BYTES // (K.PAIR_SLOTS * NX * 6 * np.dtype(dtype).itemsize) - 2, 8)
    # a multiple of the thread count, of equal heights: the threads take the bands in equal shares
    nth = max(1, run_threads(grid, threads))
    needed = math.ceil((NY - 2) / fit)
    bands = min(nth * math.ceil(needed / nth), NY - 2)
    rows = math.ceil((NY - 2) / bands)
    bands = math.ceil((NY - 2) / rows)  # no empty band where the rows do not divide
    return np.zeros((bands, 6, K.PAIR_SLOTS * (rows + 2) * NX), dtype=dtype)


@contextmanager
def kernel_threads(grid: L.Grid, threads: int = 0) -> Iterator[None]:
    """Run the enclosed kernel calls on one thread for small lattices, else on ``threads``.

    threads: ``run.threads``; 0 = all numba threads, more than those = all of them. The results
    do not depend on it (the kernels are deterministic for any thread count).
    """
    n = nb.get_num_threads()
    want = run_threads(grid, threads)
    if want != n:
        nb.set_num_threads(want)
    try:
        yield
    finally:
        if want != n:
            nb.set_num_threads(n)
