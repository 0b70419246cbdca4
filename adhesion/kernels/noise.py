"""The thermostat's noise: a counter-based hash of (seed, counter) to a standard normal number,
so a run is the same for any thread count and on resume."""

from __future__ import annotations

import math

import numba as nb
import numpy as np

_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)
_G = np.uint64(0x9E3779B97F4A7C15)
_S30, _S27, _S31, _S11 = np.uint64(30), np.uint64(27), np.uint64(31), np.uint64(11)
_TWO53 = 1.0 / 9007199254740992.0


@nb.njit(inline="always", cache=True)
def _mix(z: np.uint64) -> np.uint64:
    """splitmix64 finaliser: a bijective hash of a 64-bit word."""
    z = (z ^ (z >> _S30)) * _M1
    z = (z ^ (z >> _S27)) * _M2
    return z ^ (z >> _S31)


@nb.njit(cache=True)
def gauss(seed: int, counter: int) -> float:
    """A standard normal number, a pure function of (seed, counter) (Box-Muller on two hashes).

    Called, not inlined by numba (LLVM inlines it): inlined three times into each Langevin loop it
    made their first compilation seconds longer."""
    base = _mix(np.uint64(seed) * _G + np.uint64(counter) * np.uint64(2))
    h1 = _mix(base ^ np.uint64(0x632BE59BD9B4E019))
    h2 = _mix(base + _G)
    u1 = (float(h1 >> _S11) + 1.0) * _TWO53
    u2 = float(h2 >> _S11) * _TWO53
    return math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)
