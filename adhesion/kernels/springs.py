"""Spring forces on the nodes: the central (geometrically exact) and componentwise (Hooke on
relative displacements) laws, the unrolled stencil of a node, and the central block's forces from
tensions computed once per spring (:func:`_spring_row`, :func:`central_block_force`)."""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from adhesion.kernels.cpu import INNER
from adhesion.kernels.params import _like

SQRT2 = math.sqrt(2.0)
# the nine forward springs of a block node (flat offset > 0): rest vector, rest length, nearest?
# The force on node n is the sum over its forward springs and over the forward springs of the
# nodes n - offset that end at n, so each spring's length (a square root and a division) is
# computed once per step, in _spring_row, instead of once from each end.
N_FORWARD = 9


@nb.njit(inline="always", cache=True)
def spring_force(dx: float, dy: float, dz: float, l0: float, k: float, central: bool) -> tuple:
    """Force on a node from one spring to a neighbour at separation ``d = r_nb - r`` (rest ``e``).

    central: ``k (|d| - l0) d/|d|`` (geometrically exact central force); componentwise
    (the seed's Hooke law on relative displacements): ``k (d - e)``. For componentwise the
    caller passes ``d - e`` (the relative displacement) and ``l0`` is unused.
    """
    if central:
        r = math.sqrt(dx * dx + dy * dy + dz * dz)
        s = k * (r - l0) / r
        return s * dx, s * dy, s * dz
    return k * dx, k * dy, k * dz


@nb.njit(**INNER, error_model="numpy")
def _bond(ux, uy, uz, w, n, m, ex, ey, ez, l0, k, central):
    """Force on node ``n`` from its spring to node ``m`` (rest vector ``e``, length ``l0``, weight
    ``w[m]``). A function of its own, not inlined by numba: typing 26 inlined copies per
    :func:`node_force` made the first compilation much longer; LLVM inlines the calls (no call is left in
    the machine code of the kernels). error_model="numpy": a zero-length central spring gives
    inf/nan, caught by the non-finite checks, with no exception branch."""
    kk = k * w[m]
    if central:
        return spring_force(ex + (ux[m] - ux[n]), ey + (uy[m] - uy[n]), ez + (uz[m] - uz[n]), l0, kk, True)
    return spring_force(ux[m] - ux[n], uy[m] - uy[n], uz[m] - uz[n], l0, kk, False)


@nb.njit(inline="always", cache=True)
def node_force(ux, uy, uz, w, n, sx, sy, sz, k1, k2, kf, central, block):
    """Total spring (and foundation) force on node ``n``; the stencil unrolled.

    numba retypes inlined IR at every inlined call, untaken branches included, so this is inlined
    only into :func:`_node_force_kernel` (the rows under the ball, gluing and :func:`forces` call
    its variant of the lattice, :func:`lattice_node_force`), :func:`holding_force` and
    :func:`_central_layer_force` (the central layer's row loop). Inlined into :func:`run_chunk`
    and every row kernel, with its 26 springs inlined too, it made the first compilation minutes
    long.
    """
    q = SQRT2
    if block:
        a0, a1, a2 = _bond(ux, uy, uz, w, n, n + sx, 1.0, 0.0, 0.0, 1.0, k1, central)
        b0, b1, b2 = _bond(ux, uy, uz, w, n, n - sx, -1.0, 0.0, 0.0, 1.0, k1, central)
        c0, c1, c2 = _bond(ux, uy, uz, w, n, n + sy, 0.0, 1.0, 0.0, 1.0, k1, central)
        d0, d1, d2 = _bond(ux, uy, uz, w, n, n - sy, 0.0, -1.0, 0.0, 1.0, k1, central)
        e0, e1, e2 = _bond(ux, uy, uz, w, n, n + sz, 0.0, 0.0, 1.0, 1.0, k1, central)
        f0, f1, f2 = _bond(ux, uy, uz, w, n, n - sz, 0.0, 0.0, -1.0, 1.0, k1, central)
        fx = a0 + b0 + c0 + d0 + e0 + f0
        fy = a1 + b1 + c1 + d1 + e1 + f1
        fz = a2 + b2 + c2 + d2 + e2 + f2
        # 12 face diagonals
        a0, a1, a2 = _bond(ux, uy, uz, w, n, n + sx + sy, 1.0, 1.0, 0.0, q, k2, central)
        b0, b1, b2 = _bond(ux, uy, uz, w, n, n - sx - sy, -1.0, -1.0, 0.0, q, k2, central)
        c0, c1, c2 = _bond(ux, uy, uz, w, n, n + sx - sy, 1.0, -1.0, 0.0, q, k2, central)
        d0, d1, d2 = _bond(ux, uy, uz, w, n, n - sx + sy, -1.0, 1.0, 0.0, q, k2, central)
        fx += a0 + b0 + c0 + d0
        fy += a1 + b1 + c1 + d1
        fz += a2 + b2 + c2 + d2
        a0, a1, a2 = _bond(ux, uy, uz, w, n, n + sx + sz, 1.0, 0.0, 1.0, q, k2, central)
        b0, b1, b2 = _bond(ux, uy, uz, w, n, n - sx - sz, -1.0, 0.0, -1.0, q, k2, central)
        c0, c1, c2 = _bond(ux, uy, uz, w, n, n + sx - sz, 1.0, 0.0, -1.0, q, k2, central)
        d0, d1, d2 = _bond(ux, uy, uz, w, n, n - sx + sz, -1.0, 0.0, 1.0, q, k2, central)
        fx += a0 + b0 + c0 + d0
        fy += a1 + b1 + c1 + d1
        fz += a2 + b2 + c2 + d2
        a0, a1, a2 = _bond(ux, uy, uz, w, n, n + sy + sz, 0.0, 1.0, 1.0, q, k2, central)
        b0, b1, b2 = _bond(ux, uy, uz, w, n, n - sy - sz, 0.0, -1.0, -1.0, q, k2, central)
        c0, c1, c2 = _bond(ux, uy, uz, w, n, n + sy - sz, 0.0, 1.0, -1.0, q, k2, central)
        d0, d1, d2 = _bond(ux, uy, uz, w, n, n - sy + sz, 0.0, -1.0, 1.0, q, k2, central)
        fx += a0 + b0 + c0 + d0
        fy += a1 + b1 + c1 + d1
        fz += a2 + b2 + c2 + d2
        return fx, fy, fz
    a0, a1, a2 = _bond(ux, uy, uz, w, n, n + sx, 1.0, 0.0, 0.0, 1.0, k1, central)
    b0, b1, b2 = _bond(ux, uy, uz, w, n, n - sx, -1.0, 0.0, 0.0, 1.0, k1, central)
    c0, c1, c2 = _bond(ux, uy, uz, w, n, n + sy, 0.0, 1.0, 0.0, 1.0, k1, central)
    d0, d1, d2 = _bond(ux, uy, uz, w, n, n - sy, 0.0, -1.0, 0.0, 1.0, k1, central)
    fx = a0 + b0 + c0 + d0 - kf * ux[n]
    fy = a1 + b1 + c1 + d1 - kf * uy[n]
    fz = a2 + b2 + c2 + d2 - kf * uz[n]
    a0, a1, a2 = _bond(ux, uy, uz, w, n, n + sx + sy, 1.0, 1.0, 0.0, q, k2, central)
    b0, b1, b2 = _bond(ux, uy, uz, w, n, n - sx - sy, -1.0, -1.0, 0.0, q, k2, central)
    c0, c1, c2 = _bond(ux, uy, uz, w, n, n + sx - sy, 1.0, -1.0, 0.0, q, k2, central)
    d0, d1, d2 = _bond(ux, uy, uz, w, n, n - sx + sy, -1.0, 1.0, 0.0, q, k2, central)
    fx += a0 + b0 + c0 + d0
    fy += a1 + b1 + c1 + d1
    fz += a2 + b2 + c2 + d2
    return fx, fy, fz


@nb.njit(inline="always", cache=True)
def lattice_node_force(ux, uy, uz, w, n, sx, sy, sz, k1, k2, kf, central, block):
    """:func:`node_force` compiled for the lattice as a function of its own
    (:func:`_node_force_kernel`): central and block are the caller's constants, so only that
    lattice's stencil is typed and compiled, once for all the kernels that evaluate it node by
    node."""
    if central:
        if block:
            return _node_force_central_block(ux, uy, uz, w, n, sx, sy, sz, k1, k2, kf)
        return _node_force_central_layer(ux, uy, uz, w, n, sx, sy, sz, k1, k2, kf)
    if block:
        return _node_force_componentwise_block(ux, uy, uz, w, n, sx, sy, sz, k1, k2, kf)
    return _node_force_componentwise_layer(ux, uy, uz, w, n, sx, sy, sz, k1, k2, kf)


def _node_force_kernel(central: bool, block: bool):
    """:func:`node_force` of one spring model and geometry (the flags constants of the closure)."""

    @nb.njit(**INNER)
    def node_force_of(ux, uy, uz, w, n, sx, sy, sz, k1, k2, kf):
        return node_force(ux, uy, uz, w, n, sx, sy, sz, k1, k2, kf, central, block)

    return node_force_of


_node_force_componentwise_layer = _node_force_kernel(False, False)
_node_force_componentwise_block = _node_force_kernel(False, True)
_node_force_central_layer = _node_force_kernel(True, False)
_node_force_central_block = _node_force_kernel(True, True)


@nb.njit(**INNER, error_model="numpy", fastmath={"contract", "nsz"})
def _central_layer_force(ux, uy, uz, w, n, sx, sy, sz, k1, k2, kf):
    """:func:`node_force` of the central layer, a function of its own for its row loop (LLVM inlines
    it there); the constant flags leave numba only that branch to type. error_model="numpy": a
    zero-length central spring gives inf/nan (caught by the row's non-finite check), with no
    exception branch."""
    return node_force(ux, uy, uz, w, n, sx, sy, sz, k1, k2, kf, True, False)


@nb.njit(inline="always", cache=True)
def _cross(u, n, sy, sz):
    """Sum of ``u`` over the four neighbours of node ``n`` in its y-z plane (block)."""
    return (u[n + sy] + u[n - sy]) + (u[n + sz] + u[n - sz])


@nb.njit(inline="always", cache=True)
def _diagonals(u, n, sy, sz):
    """Sum of ``u`` over the four face-diagonal neighbours of node ``n`` in its y-z plane (block)."""
    return (u[n + sy + sz] + u[n - sy - sz]) + (u[n + sy - sz] + u[n - sy + sz])


@nb.njit(inline="always", cache=True)
def _length(u, n, m, cs, ex, ey, ez):
    """Length ``|e + u_m - u_n|`` of the spring n -> m with rest vector e (u flat, the components
    ``cs`` apart)."""
    dx = _like(ex, u) + (u[m] - u[n])
    dy = _like(ey, u) + (u[m + cs] - u[n + cs])
    dz = _like(ez, u) + (u[m + cs + cs] - u[n + cs + cs])
    return math.sqrt(dx * dx + dy * dy + dz * dz)


@nb.njit(inline="always", cache=True)
def _recip3(a, b, c, scale):
    """``1/a, 1/b, 1/c`` given ``scale = 1/(a b c)``, by multiplications."""
    return scale * (b * c), scale * (a * c), scale * (a * b)


@nb.njit(**INNER, error_model="numpy", fastmath={"contract", "nsz"})
def _spring_row(u, cs, w, S, n0, n1, off, sx, sy, sz, k1, k2):
    """Tensions ``S[b, n - off] = k w_n w_m (1 - l0/r)`` of the nine forward central springs of
    nodes n0 .. n1-1 (block; r the spring's length, l0 its rest length; S a tile of rows: the band
    loop of :func:`run_chunk`).

    Forward directions b: +x, +y, +z, +x+y, -x+y, +x+z, -x+z, +y+z, -y+z (all positive flat
    offsets, so any node but those of the top plane can be swept without bounds checks). The
    nine reciprocal lengths come from one division (batch inversion: the divider also serves
    the square roots and bounds this loop); a zero length gives inf/nan, which the row's
    non-finite check catches.
    """
    # every constant in u's precision: a float32 block then computes its tensions in float32
    q = _like(SQRT2, u)
    one = _like(1.0, u)
    k1 = _like(k1, u)
    k2 = _like(k2, u)
    usx = np.uint64(sx)
    usy = np.uint64(sy)
    usz = np.uint64(sz)
    uoff = np.uint64(off)
    ucs = np.uint64(cs)
    s0, s1, s2, s3, s4, s5, s6, s7, s8 = S[0], S[1], S[2], S[3], S[4], S[5], S[6], S[7], S[8]
    for i in range(n0, n1):
        n = np.uint64(i)
        t = n - uoff
        r0 = _length(u, n, n + usx, ucs, 1.0, 0.0, 0.0)
        r1 = _length(u, n, n + usy, ucs, 0.0, 1.0, 0.0)
        r2 = _length(u, n, n + usz, ucs, 0.0, 0.0, 1.0)
        r3 = _length(u, n, n + usy + usx, ucs, 1.0, 1.0, 0.0)
        r4 = _length(u, n, n + usy - usx, ucs, -1.0, 1.0, 0.0)
        r5 = _length(u, n, n + usz + usx, ucs, 1.0, 0.0, 1.0)
        r6 = _length(u, n, n + usz - usx, ucs, -1.0, 0.0, 1.0)
        r7 = _length(u, n, n + usz + usy, ucs, 0.0, 1.0, 1.0)
        r8 = _length(u, n, n + usz - usy, ucs, 0.0, -1.0, 1.0)
        pa = r0 * r1 * r2
        pb = r3 * r4 * r5
        pc = r6 * r7 * r8
        inv = one / (pa * pb * pc)
        i0, i1, i2 = _recip3(r0, r1, r2, inv * (pb * pc))
        i3, i4, i5 = _recip3(r3, r4, r5, inv * (pa * pc))
        i6, i7, i8 = _recip3(r6, r7, r8, inv * (pa * pb))
        wn = w[n]
        s0[t] = (k1 * (wn * w[n + usx])) * (one - i0)
        s1[t] = (k1 * (wn * w[n + usy])) * (one - i1)
        s2[t] = (k1 * (wn * w[n + usz])) * (one - i2)
        s3[t] = (k2 * (wn * w[n + usy + usx])) * (one - q * i3)
        s4[t] = (k2 * (wn * w[n + usy - usx])) * (one - q * i4)
        s5[t] = (k2 * (wn * w[n + usz + usx])) * (one - q * i5)
        s6[t] = (k2 * (wn * w[n + usz - usx])) * (one - q * i6)
        s7[t] = (k2 * (wn * w[n + usz + usy])) * (one - q * i7)
        s8[t] = (k2 * (wn * w[n + usz - usy])) * (one - q * i8)


@nb.njit(inline="always", cache=True)
def _ends(u, sf, sb, n, off):
    """``s_f u_(n+off) + s_b u_(n-off)``, ``s_f + s_b`` and ``s_f - s_b`` of one spring direction at
    node n (s_f the forward spring's tension, s_b the backward one's, from n - off)."""
    return sf * u[n + off] + sb * u[n - off], sf + sb, sf - sb


@nb.njit(inline="always", cache=True)
def central_block_force(u, cs, Sc, Sp, n, t, sx, sy, sz):
    """Central-force block force on node ``n`` from the spring tensions of :func:`_spring_row`.

    Sc holds the tensions of node n's plane and Sp those of the plane below, both tiles with the
    row length of the lattice; ``t`` is node n's index in them. ``f = sum_b s_b (e_b + u_m - u_n)
    = sum_b s_b u_m - u_n sum_b s_b + sum_b s_b e_b``: the same forces as :func:`node_force`
    (central, block) to rounding, in three multiply-adds a spring. A forward spring has rest
    vector e, the backward one (from n - off) -e, so the e-terms take the difference ``sf - sb``
    of each direction. u is flat, the components ``cs`` apart (as in :func:`_row_w_block_at`).
    """
    ny_ = n + cs
    nz_ = ny_ + cs
    # unrolled by hand: written as a loop over the nine directions the row stayed scalar (measured)
    x0, s0, d0 = _ends(u, Sc[0, t], Sc[0, t - sx], n, sx)  # +x
    y0 = _ends(u, Sc[0, t], Sc[0, t - sx], ny_, sx)[0]
    z0 = _ends(u, Sc[0, t], Sc[0, t - sx], nz_, sx)[0]
    x1, s1, d1 = _ends(u, Sc[1, t], Sc[1, t - sy], n, sy)  # +y
    y1 = _ends(u, Sc[1, t], Sc[1, t - sy], ny_, sy)[0]
    z1 = _ends(u, Sc[1, t], Sc[1, t - sy], nz_, sy)[0]
    x2, s2, d2 = _ends(u, Sc[2, t], Sp[2, t], n, sz)  # +z
    y2 = _ends(u, Sc[2, t], Sp[2, t], ny_, sz)[0]
    z2 = _ends(u, Sc[2, t], Sp[2, t], nz_, sz)[0]
    x3, s3, d3 = _ends(u, Sc[3, t], Sc[3, t - sy - sx], n, sy + sx)  # +x+y
    y3 = _ends(u, Sc[3, t], Sc[3, t - sy - sx], ny_, sy + sx)[0]
    z3 = _ends(u, Sc[3, t], Sc[3, t - sy - sx], nz_, sy + sx)[0]
    x4, s4, d4 = _ends(u, Sc[4, t], Sc[4, t - sy + sx], n, sy - sx)  # -x+y
    y4 = _ends(u, Sc[4, t], Sc[4, t - sy + sx], ny_, sy - sx)[0]
    z4 = _ends(u, Sc[4, t], Sc[4, t - sy + sx], nz_, sy - sx)[0]
    x5, s5, d5 = _ends(u, Sc[5, t], Sp[5, t - sx], n, sz + sx)  # +x+z
    y5 = _ends(u, Sc[5, t], Sp[5, t - sx], ny_, sz + sx)[0]
    z5 = _ends(u, Sc[5, t], Sp[5, t - sx], nz_, sz + sx)[0]
    x6, s6, d6 = _ends(u, Sc[6, t], Sp[6, t + sx], n, sz - sx)  # -x+z
    y6 = _ends(u, Sc[6, t], Sp[6, t + sx], ny_, sz - sx)[0]
    z6 = _ends(u, Sc[6, t], Sp[6, t + sx], nz_, sz - sx)[0]
    x7, s7, d7 = _ends(u, Sc[7, t], Sp[7, t - sy], n, sz + sy)  # +y+z
    y7 = _ends(u, Sc[7, t], Sp[7, t - sy], ny_, sz + sy)[0]
    z7 = _ends(u, Sc[7, t], Sp[7, t - sy], nz_, sz + sy)[0]
    x8, s8, d8 = _ends(u, Sc[8, t], Sp[8, t + sy], n, sz - sy)  # -y+z
    y8 = _ends(u, Sc[8, t], Sp[8, t + sy], ny_, sz - sy)[0]
    z8 = _ends(u, Sc[8, t], Sp[8, t + sy], nz_, sz - sy)[0]
    ssum = ((s0 + s1) + (s2 + s3)) + ((s4 + s5) + (s6 + s7)) + s8
    fx = ((x0 + x1) + (x2 + x3)) + ((x4 + x5) + (x6 + x7)) + x8 + (((d0 + d3) + (d5 - d4)) - d6)
    fy = ((y0 + y1) + (y2 + y3)) + ((y4 + y5) + (y6 + y7)) + y8 + (((d1 + d3) + (d4 + d7)) - d8)
    fz = ((z0 + z1) + (z2 + z3)) + ((z4 + z5) + (z6 + z7)) + z8 + (((d2 + d5) + (d6 + d7)) + d8)
    return fx - ssum * u[n], fy - ssum * u[ny_], fz - ssum * u[nz_]
