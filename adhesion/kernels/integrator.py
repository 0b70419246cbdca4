"""The BAOAB update (Leimkuhler & Matthews 2013) in its one-force-evaluation form.

The stored velocity is the one after the O step; one step is ``v += dt f(u)/m`` (the two half
kicks), ``u += dt/2 v``, ``v = c1 v + c2 xi`` (O: exact Ornstein-Uhlenbeck for damping gamma and
noise D = 2 gamma kB T on thermostatted nodes; ``c1 = exp(-gamma dt/m)``,
``c2 = sqrt((1-c1^2) kB T/m)``; damping only, ``c1i``, on the other nodes), ``u += dt/2 v``.
Without damping it is velocity Verlet.

The half-steps are written once here, as inlined functions (named like JAX MD's): :func:`kick`
(B, both half kicks), :func:`ornstein_uhlenbeck` (O) and :func:`drift` (the two half drifts A,
before and after O, in one update ``u + dt/2 (v_before + v_after)``); every update of the lattice
and of the ball is made of them, so the row loops still vectorize and round the same way. The row
loops take the step with damping only (:func:`baoab_step`); the Langevin sources then replace the
O step of the thermostatted nodes (:func:`_langevin`, :func:`redrift`).
"""

from __future__ import annotations

import numba as nb
import numpy as np

from adhesion.kernels.cpu import INNER
from adhesion.kernels.noise import gauss


@nb.njit(inline="always", cache=True)
def kick(v, f, dtm):
    """B (both half kicks of the one-force-evaluation form): ``v + dt/m f``, dtm = dt/m."""
    return v + dtm * f


@nb.njit(inline="always", cache=True)
def ornstein_uhlenbeck(v, c1):
    """O without noise: the velocity damped by ``c1 = exp(-gamma dt/m)``."""
    return c1 * v


@nb.njit(inline="always", cache=True)
def ornstein_uhlenbeck_noise(v, c1, c2, xi):
    """O of a thermostatted node: ``c1 v + c2 xi``, xi a standard normal number."""
    return c1 * v + c2 * xi


@nb.njit(inline="always", cache=True)
def ornstein_uhlenbeck_about(v, c1, vd):
    """O relative to a moving frame of velocity vd (the ball's drive): ``vd + c1 (v - vd)``."""
    return vd + c1 * (v - vd)


@nb.njit(inline="always", cache=True)
def drift(u, a, b, h):
    """The two half drifts A of A O A: ``u + h a`` with the velocity a before O, then ``+ h b`` with
    b after it, as ``u + h (a + b)`` (h = dt/2)."""
    return u + h * (a + b)


@nb.njit(inline="always", cache=True)
def redrift(u, b_old, b_new, h):
    """The second half drift taken again with the velocity b_new of another O step instead of
    b_old: ``u + h (b_new - b_old)``."""
    return u + h * (b_new - b_old)


@nb.njit(inline="always", cache=True)
def baoab_step(u, v, f, dtm, c1i, h):
    """One BAOAB step of one displacement component without the noise: (new u, new v).

    The thermostat's noise, where there is one, replaces the O step afterwards (:func:`_langevin`).
    """
    a = kick(v, f, dtm)
    b = ornstein_uhlenbeck(a, c1i)
    return drift(u, a, b, h), b


@nb.njit(**INNER)
def _baoab_range(uc, vc, tc, wc, base, i0, i1, dtm, c1i, h):
    """:func:`baoab_step` of one component of nodes base+i0 .. base+i1-1 with the force stored in wc
    (the new velocity buffer)."""
    ub = np.uint64(base)
    for i in range(i0, i1):
        n = ub + np.uint64(i)
        tc[n], wc[n] = baoab_step(uc[n], vc[n], wc[n], dtm, c1i, h)


@nb.njit(**INNER)
def _langevin(therm, tx, ty, tz, wx, wy, wz, step, ntot, seed, c1, c2, c1i, h):
    """O step of the thermostatted nodes after the sweep: their c1i a becomes c1 a + c2 xi (u follows)."""
    _langevin_range(therm, 0, therm.size, tx, ty, tz, wx, wy, wz, 0, step, ntot, seed, c1, c2, c1i, h)


@nb.njit(inline="always", cache=True)
def _langevin_range(therm, q0, q1, tx, ty, tz, wx, wy, wz, shift, step, ntot, seed, c1, c2, c1i, h):
    """:func:`_langevin` for the thermostatted nodes therm[q0:q1], whose new state lies at
    ``n - shift`` of (tx, ..., wz) (a band's ring in the two-step sweep); the noise is that of node n.
    The row loop stored ``b = c1i a``: a is recovered, takes the noisy O step, and u its drift again."""
    for q in range(q0, q1):
        n = therm[q]
        m = n - shift
        cnt = (step * ntot + n) * 3
        bx = ornstein_uhlenbeck_noise(wx[m] / c1i, c1, c2, gauss(seed, cnt))
        by = ornstein_uhlenbeck_noise(wy[m] / c1i, c1, c2, gauss(seed, cnt + 1))
        bz = ornstein_uhlenbeck_noise(wz[m] / c1i, c1, c2, gauss(seed, cnt + 2))
        tx[m] = redrift(tx[m], wx[m], bx, h)
        ty[m] = redrift(ty[m], wy[m], by, h)
        tz[m] = redrift(tz[m], wz[m], bz, h)
        wx[m] = bx
        wy[m] = by
        wz[m] = bz
