"""What a run needs of this machine, checked before it starts.

The number of steps, increments and the memory a run needs follow from its configuration, so a
configuration that cannot run here (an allowed but enormous lattice, a time step of 1e-300) is
refused as bad input (exit 2) with how much it needs and the limit, instead of allocating until
a MemoryError or overflowing a counter hours later. Each package's schema check estimates its
own needs and calls :func:`check_memory` and :func:`check_steps`.
"""

from __future__ import annotations

import os

from contactlab.errors import InputError

#: the most time steps of one run: the kernels count steps in 64-bit integers, but far fewer than
#: this would already take years; the limit catches a mistyped time step, not a long run
MAX_STEPS = 10**10

#: the share of the available memory a run may plan to use (the rest is the interpreter, numba,
#: figures and whatever else the machine runs)
MEMORY_SHARE = 0.8


def available_memory_bytes() -> int | None:
    """Memory available to a new allocation now (Linux MemAvailable; else total RAM; None if unknown)."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return int(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        return None


def _gib(n: float) -> str:
    return f"{n / 2**30:.3g} GiB"


def check_memory(need_bytes: float, what: str, keys: str) -> None:
    """Refuse a run that needs more than MEMORY_SHARE of the available memory.

    what: what needs it (e.g. "a 8192 x 8192 x 4096 block"); keys: the keys that set it.
    """
    avail = available_memory_bytes()
    if avail is None:
        return
    if need_bytes > MEMORY_SHARE * avail:
        raise InputError(
            f"{keys}: {what} needs about {_gib(need_bytes)} of memory; this machine has {_gib(avail)} "
            f"available and a run may plan {MEMORY_SHARE:.0%} of it"
        )


def check_steps(steps: float, what: str, keys: str) -> None:
    """Refuse a run of more than MAX_STEPS steps (or of a number of steps that is not finite)."""
    if not steps < MAX_STEPS:  # also catches inf and nan
        raise InputError(f"{keys}: {what} takes {steps:.3g} steps; the most a run may take is {MAX_STEPS:.0e}")
