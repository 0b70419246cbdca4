"""The BAOAB update (Leimkuhler & Matthews 2013) in its one-force-evaluation form.

The stored velocity is the one after the O step; one step is ``v += dt f(u)/m`` (the two half
kicks), ``u += dt/2 v``, ``v = c1 v + c2 xi`` (O: exact Ornstein-Uhlenbeck for damping gamma and
noise D = 2 gamma kB T on thermostatted nodes; ``c1 = exp(-gamma dt/m)``,
``c2 = sqrt((1-c1^2) kB T/m)``; damping only, ``c1i``, on the other nodes), ``u += dt/2 v``.
Without damping it is velocity Verlet. The row loops take the step with damping only
(:func:`_step_component`); the Langevin sources then replace the O step of the thermostatted
nodes (:func:`_langevin`).
"""

from __future__ import annotations

import numba as nb
import numpy as np

from adhesion.kernels.noise import gauss


@nb.njit(inline="always", cache=True)
def _step_component(u, v, f, dtm, c1i, h):
    """One BAOAB step of one displacement component without the noise: (new u, new v).

    B: v + dt/m f; A: half a drift; O: v scaled by c1i (the thermostat's noise, where there is one,
    is added later by _langevin); A: the other half drift with the scaled velocity.
    """
    a = v + dtm * f
    b = c1i * a
    return u + h * (a + b), b


@nb.njit(inline="always", cache=True)
def _kick_drift(uc, vc, tc, wc, base, i0, i1, dtm, c1i, h):
    """BAOAB update of one component with the force stored in wc (the new velocity buffer)."""
    ub = np.uint64(base)
    for i in range(i0, i1):
        n = ub + np.uint64(i)
        a = vc[n] + dtm * wc[n]
        b = c1i * a
        tc[n] = uc[n] + h * (a + b)
        wc[n] = b


@nb.njit(cache=True)
def _langevin(therm, tx, ty, tz, wx, wy, wz, step, ntot, seed, c1, c2, c1i, h):
    """O step of the thermostatted nodes after the sweep: their c1i a becomes c1 a + c2 xi (u follows)."""
    _langevin_range(therm, 0, therm.size, tx, ty, tz, wx, wy, wz, 0, step, ntot, seed, c1, c2, c1i, h)


@nb.njit(inline="always", cache=True)
def _langevin_range(therm, q0, q1, tx, ty, tz, wx, wy, wz, shift, step, ntot, seed, c1, c2, c1i, h):
    """:func:`_langevin` for the thermostatted nodes therm[q0:q1], whose new state lies at
    ``n - shift`` of (tx, ..., wz) (a band's ring in the two-step sweep); the noise is that of node n."""
    for q in range(q0, q1):
        n = therm[q]
        m = n - shift
        cnt = (step * ntot + n) * 3
        ax = wx[m] / c1i
        ay = wy[m] / c1i
        az = wz[m] / c1i
        bx = c1 * ax + c2 * gauss(seed, cnt)
        by = c1 * ay + c2 * gauss(seed, cnt + 1)
        bz = c1 * az + c2 * gauss(seed, cnt + 2)
        tx[m] += h * (bx - wx[m])
        ty[m] += h * (by - wy[m])
        tz[m] += h * (bz - wz[m])
        wx[m] = bx
        wy[m] = by
        wz[m] = bz
