"""The search for the next contact event along a step (the adaptive incremental procedure, seed section IV).

Within a step the external change is applied proportionally to the fraction s in [0, 1] of the
step. At fixed contact statuses the condensed equations are solved for an end fraction s1, and
the event measures of the statuses (:class:`fem_indent.contact.CondensedContact`: relative
distances to the next status change, >= 0 while the statuses are valid) are evaluated there.
:func:`next_event` cuts the increment back to the first measure that crosses zero: each violated
measure is interpolated linearly between the start of the increment and s1, the earliest
crossing becomes the new s1, and the search repeats until no measure is violated. A measure that
sits on its bound at the start is first probed just past the start to see which way it leaves
it; one that is violated at once gives a zero-length increment ending on its event.

The search only needs the solve at a fraction and the measures of a solution, passed in as
callables, so it is independent of how the contact equations are written.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

#: a measure below -VIOLATED is a violated condition (relative to the measure's scale; above it
#: the round-off of the dense solves must not count as a violation)
VIOLATED = 1e-10
#: a measure within EVENT_REACHED of zero marks its event reached at the end of the increment
EVENT_REACHED = 1e-8
#: where a condition on its bound at s0 is probed: this fraction of the rest of the step past s0,
#: far enough from s0 that the measure's change outweighs the round-off of the solve
PROBE_FRACTION = 1e-7
#: increments shorter than this fraction of a step are not halved again when Newton fails
MIN_INCREMENT = 1e-9
#: cuts of one increment before the search gives up (it usually settles in a few)
MAX_CUTS = 200

#: target of an increment that ends at s = 1 without an event
NO_EVENT = -1
#: target of an increment that was halved because the solve did not converge
SHORTENED = -2

Solution = tuple[np.ndarray, np.ndarray, np.ndarray]  # z = [lam_t, lam_n, delta], u_x, u_y


class ContactNotSettled(RuntimeError):
    """The contact procedure did not settle within a step (too many events or no convergence)."""


class NoConvergence(Exception):
    """Newton iteration of one increment did not converge (the increment is then shortened)."""


@dataclass
class Increment:
    """One increment of a step: its end fraction s, the solution and measures there, and the
    measure index of the event at its end (or :data:`NO_EVENT`, :data:`SHORTENED`)."""

    s: float
    z: np.ndarray
    ux: np.ndarray
    uy: np.ndarray
    measures: np.ndarray
    target: int


def next_event(
    solve: Callable[[float], Solution],
    measures: Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray],
    s0: float,
    start: Solution,
    m0: np.ndarray,
    t_start: float,
    increment: int,
) -> Increment:
    """The increment from s0 to the first event (or the end of the step) at the current statuses.

    solve(s): the solution at the fraction s (raises :class:`NoConvergence`); measures(z, ux, uy):
    the event measures of a solution; start: the solution at s0, m0 its measures clipped at 0;
    t_start [s] and increment only label the errors. The returned increment's target is the
    measure whose zero crossing ends it; the caller checks that the measure is within
    :data:`EVENT_REACHED` of zero (a nonlinear path can stop short of it) before switching the
    status. Raises :class:`ContactNotSettled` if the solve fails on a tiny increment or the cuts
    do not settle.
    """
    z0, ux0, uy0 = start
    probe: tuple | None = None
    s1 = 1.0
    target = NO_EVENT
    for _ in range(MAX_CUTS):
        try:
            z1, ux1, uy1 = solve(s1)
        except NoConvergence:
            if s1 - s0 < MIN_INCREMENT:
                raise ContactNotSettled(
                    f"Newton iteration did not converge at t = {t_start:.6g} s (increment {increment})"
                ) from None
            s1 = s0 + 0.5 * (s1 - s0)  # a shorter increment, from a closer start
            target = SHORTENED
            continue
        m1 = measures(z1, ux1, uy1)
        viol = np.flatnonzero(m1 < -VIOLATED)
        if viol.size == 0:
            break
        base_s = np.full(viol.size, s0)
        base_m = m0[viol]
        at_bound = base_m <= EVENT_REACHED
        if at_bound.any():
            # a condition that sits on its bound at s0: which way does it leave it?
            if probe is None:
                sp = s0 + PROBE_FRACTION * (1.0 - s0)
                try:
                    zp, uxp, uyp = solve(sp)
                except NoConvergence:
                    raise ContactNotSettled(f"no convergence at t = {t_start:.6g} s") from None
                probe = (sp, measures(zp, uxp, uyp))
            mp = probe[1][viol]
            now = at_bound & (mp < -VIOLATED)
            if now.any():  # violated at once: a zero-length increment with this event
                target = int(viol[np.flatnonzero(now)[0]])
                return Increment(s0, z0.copy(), ux0.copy(), uy0.copy(), np.zeros_like(m1), target)
            base_s = np.where(at_bound, probe[0], base_s)
            base_m = np.where(at_bound, mp, base_m)
        cand = base_s + (s1 - base_s) * base_m / (base_m - m1[viol])
        k = int(np.argmin(cand))
        target = int(viol[k])
        s1 = max(float(cand[k]), s0)
    else:
        raise ContactNotSettled(f"event location did not converge at t = {t_start:.6g} s")
    return Increment(s1, z1, ux1, uy1, m1, target)
