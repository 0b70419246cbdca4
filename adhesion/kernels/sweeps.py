"""Row sweeps: force and BAOAB update of a range of nodes, one branch-free loop per spring model
and geometry (:func:`_plain_row`), and the rows of a plane around the ball (:func:`_plane_rows`)."""

from __future__ import annotations

import numba as nb
import numpy as np

from adhesion.kernels.ball import _ball_row
from adhesion.kernels.checks import _first_nonfinite, _not_finite
from adhesion.kernels.cpu import INNER
from adhesion.kernels.integrator import _baoab_range, baoab_step
from adhesion.kernels.springs import _central_layer_force, _cross, _diagonals, central_block_force


@nb.njit(inline="always", cache=True)
def _row(fields, w, diag, tension, base, i0, i1, strides, coef, flat, block):
    """Central-force row: force and BAOAB update (damping c1i, no noise) of nodes base+i0 .. base+i1-1
    of the block or the layer; a branch-free loop.

    Returns the flat index of the first node whose new state is not finite, or -1. The callers
    compile with error_model="numpy": a zero-length central spring gives inf/nan (caught by the
    non-finite check) instead of an exception branch that would keep the loop scalar.
    fields = (ux, uy, uz, vx, vy, vz, tx, ty, tz, wx, wy, wz): the present displacement and
    velocity and the buffers of the new ones; strides = (sx, sy, sz); coef:
    :class:`~adhesion.kernels.params.Coefficients`;
    tension = (Sc, Sp, t0): the central block's tension tiles of this plane and the one below, and
    the flat node index at tile index 0 (the other kernels ignore it: run_chunk passes them its
    (1, 2, 9, 1) scratch).
    """
    ux, uy, uz, vx, vy, vz, tx, ty, tz, wx, wy, wz = fields
    sx, sy, sz = strides
    k1, k2, kf, dtm, c1i, h = coef.k1, coef.k2, coef.kf, coef.dtm, coef.c1i, coef.h
    sc, sp, t0 = tension
    ut0 = np.uint64(t0)
    ucs = np.uint64(flat[0].size // 3)
    # unsigned indices: numba then emits no negative-index wraparound, so the loads stay
    # contiguous (packed) instead of becoming gathers
    ub = np.uint64(base)
    usx = np.uint64(sx)
    usy = np.uint64(sy)
    usz = np.uint64(sz)
    nonfinite = 0
    for i in range(i0, i1):
        n = ub + np.uint64(i)
        if block:
            fx, fy, fz = central_block_force(flat[0], ucs, sc, sp, n, n - ut0, usx, usy, usz)
        else:
            # the central layer (the componentwise ones have _row_w_layer, _row_w_block_at)
            fx, fy, fz = _central_layer_force(ux, uy, uz, w, n, usx, usy, usz, k1, k2, kf)
        nux, bx = baoab_step(ux[n], vx[n], fx, dtm, c1i, h)
        nuy, by = baoab_step(uy[n], vy[n], fy, dtm, c1i, h)
        nuz, bz = baoab_step(uz[n], vz[n], fz, dtm, c1i, h)
        if block:
            # a block range may span whole rows, side halo nodes included: those (diag = 0) keep
            # their state (a select, so the loop stays branch-free)
            mobile = diag[n] != 0.0
            nux = nux if mobile else ux[n]
            nuy = nuy if mobile else uy[n]
            nuz = nuz if mobile else uz[n]
            bx = bx if mobile else vx[n]
            by = by if mobile else vy[n]
            bz = bz if mobile else vz[n]
        tx[n] = nux
        ty[n] = nuy
        tz[n] = nuz
        wx[n] = bx
        wy[n] = by
        wz[n] = bz
        nonfinite += _not_finite((nux + nuy + nuz) + (bx + by + bz))
    if nonfinite == 0:
        return -1
    return _first_nonfinite(tx, ty, tz, wx, wy, wz, base, i0, i1)


@nb.njit(**INNER, error_model="numpy", fastmath={"contract", "nsz"})
def _row_c_block(fields, w, diag, tension, base, i0, i1, strides, coef, flat):
    """Central block row (see _row): the forces from the spring tensions of _spring_row."""
    return _row(fields, w, diag, tension, base, i0, i1, strides, coef, flat, True)


@nb.njit(**INNER, error_model="numpy", fastmath={"contract", "nsz"})
def _row_c_layer(fields, w, diag, tension, base, i0, i1, strides, coef, flat):
    """Central layer row (see _row)."""
    return _row(fields, w, diag, tension, base, i0, i1, strides, coef, flat, False)


@nb.njit(**INNER, error_model="numpy", fastmath={"contract", "nsz"})
def _row_w_block(fields, w, diag, tension, base, i0, i1, strides, coef, flat):
    """Componentwise block row: :func:`_row_w_block_at` over the lattice's own buffers
    (vectorized, weight-free, one pass a component). flat = (u, v, u', v'): the present and the
    new state as flat (3 N) arrays, which it uses."""
    u, v, tu, tv = flat
    n3 = u.size // 3
    return _row_w_block_at(u, v, tu, tv, diag, base, base, base, i0, i1, n3, n3, strides, coef)


@nb.njit(**INNER, error_model="numpy", fastmath={"contract", "nsz"})
def _row_w_block_at(u, v, tu, tv, diag, rb, db, wb, i0, i1, cr, cw, rstrides, coef):
    """Componentwise block step of nodes i0 .. i1-1 with the state read, the diagonal read and
    the new state written at three different places: node i is read at ``rb + i`` of u and v
    (component c at ``c cr`` further), its neighbours at the strides ``rstrides`` of that layout,
    its diagonal stiffness at ``db + i`` (the lattice's flat index) and its new state written at
    ``wb + i`` of tu, tv (component c at ``c cw`` further). :func:`_row_w_block` is the case
    rb = db = wb over the lattice's own buffers; the two-step sweep (:func:`_pair_band`) reads or
    writes a band's cache-resident window instead.

    One flat array per field, not one per component, and one pass over the row per component.
    x is the unit stride of every layout (rstrides[0] must be 1), so the loads at x +- 1 share the
    address register of their row, and a component's loads come from 9 row pointers, which stay
    in registers (one loop over all three components reloaded 37-66 spilled pointers from the
    stack every vector iteration, counted in its assembly). The force is
    ``k1 sum_nn u + k2 sum_nnn u - diag u_n``, equal to the sum of ``k w_m (u_m - u_n)`` over the
    18 springs because an absent node keeps ``u = 0`` (the halo is never written) and
    ``diag = k1 sum_nn w + k2 sum_nnn w``
    (:func:`adhesion.lattice.diagonal_stiffness`), with no weights. The four nearest neighbours
    in node i's y-z plane, summed (:func:`_cross`), are also the face-diagonal neighbours of
    nodes i - 1 and i + 1, so each sum is made once and carried for two nodes: 11 loads a
    component-node instead of 19 (faster than one loop over the three components, in one step a
    sweep and in two). No reassoc: with it, LLVM
    reassociated the carried sums differently in a fresh and in a cached compilation, and pairs
    then differed from single steps at 6e-17; the non-finite check is an integer count instead.
    Nodes with diag = 0 (the side halo inside a range of whole rows) keep their state. Returns
    the first written index whose new state is not finite, or -1.
    """
    _, sy, sz = rstrides
    k1, k2, dtm, c1i, h = coef.k1, coef.k2, coef.dtm, coef.c1i, coef.h
    urb = np.uint64(rb)
    udb = np.uint64(db)
    uwb = np.uint64(wb)
    usx = np.uint64(1)  # a constant, not rstrides[0]: then x +- 1 need no registers of their own
    usy = np.uint64(sy)
    usz = np.uint64(sz)
    nonfinite = 0
    for c in range(3):
        ur = urb + np.uint64(c * cr)
        uw = uwb + np.uint64(c * cw)
        # the y-z cross sums at x = i - 1 and i, carried from node to node
        c0 = ur + np.uint64(i0)
        pm = _cross(u, c0 - usx, usy, usz)
        p0 = _cross(u, c0, usy, usz)
        for i in range(i0, i1):
            ui = np.uint64(i)
            n = ur + ui
            d = diag[udb + ui]
            pp = _cross(u, n + usx, usy, usz)
            f = k1 * ((u[n + usx] + u[n - usx]) + p0) + k2 * ((pm + pp) + _diagonals(u, n, usy, usz)) - d * u[n]
            pm, p0 = p0, pp
            nu, b = baoab_step(u[n], v[n], f, dtm, c1i, h)
            mobile = d != 0.0
            nu = nu if mobile else u[n]
            b = b if mobile else v[n]
            tu[uw + ui] = nu
            tv[uw + ui] = b
            nonfinite += _not_finite(nu + b)
    if nonfinite == 0:
        return -1
    return _first_nonfinite(tu, tu[cw:], tu[2 * cw :], tv, tv[cw:], tv[2 * cw :], wb, i0, i1)


@nb.njit(**INNER)
def _lap_layer(uc, w, out, base, i0, i1, sx, sy, k1, k2, kf):
    """Componentwise spring and foundation force on one component (layer stencil) into out."""
    ub = np.uint64(base)
    sx = np.uint64(sx)
    sy = np.uint64(sy)
    for i in range(i0, i1):
        n = ub + np.uint64(i)
        u = uc[n]
        f1 = (
            w[n + sx] * (uc[n + sx] - u)
            + w[n - sx] * (uc[n - sx] - u)
            + w[n + sy] * (uc[n + sy] - u)
            + w[n - sy] * (uc[n - sy] - u)
        )
        f2 = (
            w[n + sx + sy] * (uc[n + sx + sy] - u)
            + w[n - sx - sy] * (uc[n - sx - sy] - u)
            + w[n + sx - sy] * (uc[n + sx - sy] - u)
            + w[n - sx + sy] * (uc[n - sx + sy] - u)
        )
        out[n] = k1 * f1 + k2 * f2 - kf * u


@nb.njit(**INNER)
def _row_w_layer(fields, w, diag, tension, base, i0, i1, strides, coef, flat):
    """Componentwise layer row: the components decouple, so each is a stencil loop (force into the
    new-velocity buffer) and a pointwise update: short loops over few arrays that LLVM vectorizes
    (kept from when the fused 13-array loop was scalar: numba gives no noalias on arguments). The
    two loops are functions called once per component, compiled once (LLVM inlines them)."""
    ux, uy, uz, vx, vy, vz, tx, ty, tz, wx, wy, wz = fields
    sx, sy, sz = strides
    k1, k2, kf, dtm, c1i, h = coef.k1, coef.k2, coef.kf, coef.dtm, coef.c1i, coef.h
    _lap_layer(ux, w, wx, base, i0, i1, sx, sy, k1, k2, kf)
    _baoab_range(ux, vx, tx, wx, base, i0, i1, dtm, c1i, h)
    _lap_layer(uy, w, wy, base, i0, i1, sx, sy, k1, k2, kf)
    _baoab_range(uy, vy, ty, wy, base, i0, i1, dtm, c1i, h)
    _lap_layer(uz, w, wz, base, i0, i1, sx, sy, k1, k2, kf)
    _baoab_range(uz, vz, tz, wz, base, i0, i1, dtm, c1i, h)
    return _first_nonfinite(tx, ty, tz, wx, wy, wz, base, i0, i1)


@nb.njit(inline="always", cache=True)
def _plain_row(fields, w, diag, tension, base, i0, i1, strides, coef, flat, central, block):
    """The branch-free row kernel for the spring model and geometry, over nodes base+i0 .. base+i1-1."""
    if central:
        if block:
            return _row_c_block(fields, w, diag, tension, base, i0, i1, strides, coef, flat)
        return _row_c_layer(fields, w, diag, tension, base, i0, i1, strides, coef, flat)
    if block:
        return _row_w_block(fields, w, diag, tension, base, i0, i1, strides, coef, flat)
    return _row_w_layer(fields, w, diag, tension, base, i0, i1, strides, coef, flat)


@nb.njit(inline="always", cache=True)
def _plane_rows(
    fields, w, diag, tension, glue, fbrow, k, j0, j1, strides, coef, flat, sphere, box, central, block, cylinder
):
    """Step rows j0 .. j1-1 of plane k; returns the first non-finite node or -1.

    box (:class:`~adhesion.kernels.params.Box`): the surface nodes that interact with the ball
    (:func:`_ball_row`, for the indenter shape ``cylinder``, a constant as central and block);
    tension as in :func:`_row`. A block's rows away from the ball run as one
    range (fewer loop set-ups; the side halo between them is masked), the others row by row
    around the ball's nodes. (The prange bodies of :func:`adhesion.kernels.run._node_sweep` pass
    these one by one: a tuple holding the fields tuple did not pass into numba's parallel loop.)
    """
    ball_on, ksurf, bi0, bi1, bj0, bj1 = box.ball_on, box.ksurf, box.i0, box.i1, box.j0, box.j1
    z0 = k - ksurf  # the rest z of plane k
    nx = strides[1]
    ny = strides[2] // nx
    # the first mobile column, typed int64: a literal 1 would compile every row kernel a second
    # time, for the argument type Literal[int](1)
    i_first = np.int64(1)
    badi = -1
    if block and not (ball_on and k == ksurf and j0 < bj1 and j1 > bj0):
        base = (k * ny + j0) * nx
        return _plain_row(
            fields, w, diag, tension, base, i_first, (j1 - j0 - 1) * nx + nx - 1, strides, coef, flat, central, block
        )
    for j in range(j0, j1):
        with_ball = ball_on and k == ksurf and j >= bj0 and j < bj1
        base = (k * ny + j) * nx
        lo = bi0 if with_ball else nx - 1
        hi = bi1 if with_ball else nx - 1
        # the plain nodes: one branch-free loop per spring model and geometry
        b1 = _plain_row(fields, w, diag, tension, base, i_first, lo, strides, coef, flat, central, block)
        b2 = _plain_row(fields, w, diag, tension, base, hi, nx - 1, strides, coef, flat, central, block)
        if b1 < 0:
            b1 = b2
        if with_ball:
            # the nodes under the ball: ball forces, glued nodes
            bb = _ball_row(fields, w, glue, fbrow, base, j, z0, lo, hi, strides, coef, sphere, central, block, cylinder)
            if b1 < 0:
                b1 = bb
        if badi < 0:
            badi = b1
    return badi
