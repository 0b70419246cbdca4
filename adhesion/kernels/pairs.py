"""Temporal blocking of the componentwise block without the ball: two time steps per sweep
(:func:`_pair_band`), bit for bit those of two single sweeps."""

from __future__ import annotations

import numba as nb
import numpy as np

from adhesion.kernels.cpu import INNER
from adhesion.kernels.integrator import _langevin_range
from adhesion.kernels.params import Noise
from adhesion.kernels.sweeps import _row_w_block_at


@nb.njit(inline="always", cache=True)
def _row_range_langevin(src, dst, dst6, diag, therm, rb, db, wb, i0, i1, rstrides, coef, noise):
    """:func:`_row_w_block_at` from src = (u, v, component stride) into dst = (u', v', component
    stride), then the Langevin O step of the thermostatted nodes among ``db + i0 .. db + i1 - 1``
    on dst6, the six component arrays of dst; noise: :class:`~adhesion.kernels.params.Noise`. Returns
    the first non-finite written index or -1."""
    u, v, cr = src
    tu, tv, cw = dst
    bad = _row_w_block_at(u, v, tu, tv, diag, rb, db, wb, i0, i1, cr, cw, rstrides, coef)
    if therm.size > 0:
        q0 = np.searchsorted(therm, db + i0)
        q1 = np.searchsorted(therm, db + i1)
        tx, ty, tz, wx, wy, wz = dst6
        _langevin_range(
            therm,
            q0,
            q1,
            tx,
            ty,
            tz,
            wx,
            wy,
            wz,
            db - wb,
            noise.step,
            noise.ntot,
            noise.seed,
            noise.c1,
            noise.c2,
            noise.c1i,
            noise.h,
        )
    return bad


@nb.njit(inline="always", cache=True)
def _copy_nodes(src, dst, s0, d0, count):
    """dst[d0 + i] = src[f][s0 + i] for the six state fields, i < count (src, dst: 6-tuples)."""
    for f in range(6):
        a = src[f]
        b = dst[f]
        for i in range(count):
            b[d0 + i] = a[s0 + i]


@nb.njit(inline="always", cache=True)
def _ring_row_halo(ring, rn, nx, periodic, mirror_x):
    """The x halo of the ring row starting at ``rn``: the periodic image or the mirror image of
    its own row, as :func:`_periodic_halo` then :func:`_mirror_halo` fill it (u only)."""
    for f in range(3):
        r = ring[f]
        if periodic:
            r[rn] = r[rn + nx - 2]
            r[rn + nx - 1] = r[rn + 1]
        if mirror_x:
            r[rn] = -r[rn + 1] if f == 0 else r[rn + 1]


@nb.njit(**INNER)
def _pair_band(state, window, diag, therm, j0, j1, dims, sides, coef, noise):
    """Two time steps of the componentwise block's rows j0 .. j1-1 (all mobile planes), no ball.

    state = (U[cur], V[cur], U[nxt], V[nxt]), each (3, N): A, the state at step s (read only: a
    failed pair redoes its steps one by one from it), and B, the buffers that get step s + 2;
    window (6, M * (rows + 2) * nx): this band's window (the ring) of step s + 1, planes side by
    side, each holding rows j0 - 1 .. j1 (one more row on either side, computed here too: no
    other band's step s + 1 is needed). Plane k of step s + 1 is made
    (with its Langevin sources and its x halo), then plane k - 1 of step s + 2 from the three
    ring planes k - 2 .. k, so that each band reads A and writes B once for two steps while
    step s + 1 stays in cache. The window keeps M planes: when it is full the last two planes
    move to its start. Halo rows of step s + 1 (j = 0, ny - 1) are the periodic image (that row
    computed again), the mirror image of row 1, or the constant halo of A.

    The row kernel takes each field flat (:func:`_row_w_block_at`), the copies and the Langevin
    sources its six component arrays. dims = (nx, ny, nz, M); sides = (periodic, mirror_x,
    mirror_y); coef as in :func:`_row`;
    noise (:class:`~adhesion.kernels.params.Noise`) that of step s. Returns -1, or the index (in the ring or in B)
    of a new value that is not finite: the caller then redoes the pair one step at a time, which
    stops at the exact step and names the node.
    """
    nx, ny, nz, nslots = dims
    periodic, mirror_x, mirror_y = sides
    noise2 = Noise(noise.step + 1, noise.ntot, noise.seed, noise.c1, noise.c2, noise.c1i, noise.h)
    rows = window.shape[1] // (nslots * nx)  # ring rows per plane (band rows + 2)
    sp = rows * nx  # ring plane stride
    # the first mobile column, typed int64 like the other callers' (a literal 1 would compile
    # _row_w_block_at a second time)
    one = np.int64(1)
    gstr = (1, nx, nx * ny)
    rstr = (1, nx, sp)
    g0 = j0 - 1  # the global row of ring row 0
    ksurf = nz - 2
    Uc, Vc, Un, Vn = state
    A = (Uc[0], Uc[1], Uc[2], Vc[0], Vc[1], Vc[2])
    B = (Un[0], Un[1], Un[2], Vn[0], Vn[1], Vn[2])
    ring = (window[0], window[1], window[2], window[3], window[4], window[5])
    n3 = Uc.size
    rs = window.shape[1]
    fromA = (Uc.reshape(n3), Vc.reshape(n3), Uc.shape[1])
    toB = (Un.reshape(n3), Vn.reshape(n3), Un.shape[1])
    inring = (window[:3].reshape(3 * rs), window[3:].reshape(3 * rs), rs)
    nr = j1 - g0 + 1  # this band's ring rows (the last band may have fewer than the ring holds)
    bad = -1
    # plane 0 (the fixed bottom) of step s + 1 is that of step s
    _copy_nodes(A, ring, g0 * nx, 0, nr * nx)
    kb = 0  # the plane in ring slot 0
    for k in range(1, ksurf + 2):
        if k - kb == nslots:
            # the window is full: its last two planes go to its start
            _copy_nodes(ring, ring, (nslots - 2) * sp, 0, 2 * sp)
            kb += nslots - 2
        r0 = (k - kb) * sp  # ring index of (plane k, row g0, i = 0)
        gk = k * ny * nx
        if k > ksurf:
            # the open halo above the surface
            _copy_nodes(A, ring, gk + g0 * nx, r0, nr * nx)
        else:
            # step s + 1 of plane k: the mobile rows as one range, then the halo rows
            ja = max(g0, 1)
            jb = min(j1, ny - 2)
            rb = gk + ja * nx
            wb = r0 + (ja - g0) * nx
            # the range's first and last nodes are halo nodes it does not write
            _copy_nodes(A, ring, rb, wb, 1)
            _copy_nodes(A, ring, rb + (jb - ja + 1) * nx - 1, wb + (jb - ja + 1) * nx - 1, 1)
            b = _row_range_langevin(
                fromA, inring, ring, diag, therm, rb, rb, wb, one, (jb - ja) * nx + nx - 1, gstr, coef, noise
            )
            if bad < 0:
                bad = b
            for jg in (g0, j1):
                if jg != 0 and jg != ny - 1:
                    continue
                wg = r0 + (jg - g0) * nx
                _copy_nodes(A, ring, gk + jg * nx, wg, nx)
                if periodic:
                    js = ny - 2 if jg == 0 else 1
                    image = gk + js * nx  # the row whose periodic image this halo row is
                    b = _row_range_langevin(
                        fromA, inring, ring, diag, therm, image, image, wg, one, nx - 1, gstr, coef, noise
                    )
                    if bad < 0:
                        bad = b
            if periodic or mirror_x:
                for j in range(g0, j1 + 1):
                    # a halo row that is no periodic image is A's constant row, its x halo included
                    if periodic or (j != 0 and j != ny - 1):
                        _ring_row_halo(ring, r0 + (j - g0) * nx, nx, periodic, mirror_x)
            if mirror_y and g0 == 0:
                for i in range(nx):
                    ring[0][r0 + i] = ring[0][r0 + nx + i]
                    ring[1][r0 + i] = -ring[1][r0 + nx + i]
                    ring[2][r0 + i] = ring[2][r0 + nx + i]
        if k >= 2:
            # step s + 2 of plane k - 1 from ring planes k - 2 .. k
            kk = k - 1
            rb = (kk - kb) * sp + nx
            db = (kk * ny + j0) * nx
            b = _row_range_langevin(
                inring, toB, B, diag, therm, rb, db, db, one, (j1 - 1 - j0) * nx + nx - 1, rstr, coef, noise2
            )
            if bad < 0:
                bad = b
    return bad
