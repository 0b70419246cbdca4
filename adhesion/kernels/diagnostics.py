"""Kernels that read the state: non-finite checks of the row loops, forces and energy of the
springs, the surface's highest point and the ball's contact observables."""

from __future__ import annotations

import math

import numba as nb

from adhesion.kernels.ball import ball_node_force
from adhesion.kernels.springs import lattice_node_force


def forces(ux, uy, uz, w, nx, ny, nz, k1, k2, kf, central, block, out) -> None:
    """Spring and foundation forces on every mobile node (no ball), into ``out`` (3, N).

    The kernel compiled for the lattice (:func:`_forces_kernel`) computes them, so a run compiles
    only its own lattice's stencil (the same compiled one as the rows under the ball)."""
    _FORCES[(bool(central), bool(block))](ux, uy, uz, w, nx, ny, nz, k1, k2, kf, out)


def _forces_kernel(central: bool, block: bool):
    """:func:`forces` of one spring model and geometry (the flags constants of the closure). A
    serial loop: it runs at snapshots only, and a parallel one took seconds to compile."""

    @nb.njit(cache=True)
    def forces_of(ux, uy, uz, w, nx, ny, nz, k1, k2, kf, out):
        sx = 1
        sy = nx
        sz = nx * ny
        kmin = 1 if block else 0
        nzm = nz - 2 if block else 1
        for k in range(kmin, kmin + nzm):
            for j in range(1, ny - 1):
                base = (k * ny + j) * nx
                for i in range(1, nx - 1):
                    n = base + i
                    fx, fy, fz = lattice_node_force(ux, uy, uz, w, n, sx, sy, sz, k1, k2, kf, central, block)
                    out[0, n] = fx
                    out[1, n] = fy
                    out[2, n] = fz

    return forces_of


_FORCES = {(central, block): _forces_kernel(central, block) for central in (False, True) for block in (False, True)}


@nb.njit(cache=True)
def potential_energy(ux, uy, uz, kind, nx, ny, nz, k1, k2, kf, central, block):
    """Elastic energy of the springs and foundation (each spring once), lattice units.

    Springs between mobile nodes are counted half from each end; springs to fixed nodes fully.
    """
    kmin = 1 if block else 0
    nzm = nz - 2 if block else 1
    if block:
        offs = (
            (1, 0, 0, 1.0),
            (-1, 0, 0, 1.0),
            (0, 1, 0, 1.0),
            (0, -1, 0, 1.0),
            (0, 0, 1, 1.0),
            (0, 0, -1, 1.0),
            (1, 1, 0, 0.0),
            (-1, -1, 0, 0.0),
            (1, -1, 0, 0.0),
            (-1, 1, 0, 0.0),
            (1, 0, 1, 0.0),
            (-1, 0, -1, 0.0),
            (1, 0, -1, 0.0),
            (-1, 0, 1, 0.0),
            (0, 1, 1, 0.0),
            (0, -1, -1, 0.0),
            (0, 1, -1, 0.0),
            (0, -1, 1, 0.0),
        )
    else:
        offs = (
            (1, 0, 0, 1.0),
            (-1, 0, 0, 1.0),
            (0, 1, 0, 1.0),
            (0, -1, 0, 1.0),
            (1, 1, 0, 0.0),
            (-1, -1, 0, 0.0),
            (1, -1, 0, 0.0),
            (-1, 1, 0, 0.0),
            (0, 0, 0, 0.0),
            (0, 0, 0, 0.0),
            (0, 0, 0, 0.0),
            (0, 0, 0, 0.0),
            (0, 0, 0, 0.0),
            (0, 0, 0, 0.0),
            (0, 0, 0, 0.0),
            (0, 0, 0, 0.0),
            (0, 0, 0, 0.0),
            (0, 0, 0, 0.0),
        )
    nb_count = 18 if block else 8
    e = 0.0
    for k in range(kmin, kmin + nzm):
        for j in range(1, ny - 1):
            for i in range(1, nx - 1):
                n = (k * ny + j) * nx + i
                if kf != 0.0:
                    e += 0.5 * kf * (ux[n] ** 2 + uy[n] ** 2 + uz[n] ** 2)
                for b in range(nb_count):
                    di, dj, dk, nn = offs[b]
                    m = n + di + dj * nx + dk * nx * ny
                    if kind[m] == 0:
                        continue
                    weight = 1.0 if kind[m] == 1 else 0.5
                    kk = k1 if nn == 1.0 else k2
                    ddx = ux[m] - ux[n]
                    ddy = uy[m] - uy[n]
                    ddz = uz[m] - uz[n]
                    if central:
                        l0 = math.sqrt(di * di + dj * dj + dk * dk)
                        rr_ = math.sqrt((di + ddx) ** 2 + (dj + ddy) ** 2 + (dk + ddz) ** 2)
                        e += weight * 0.5 * kk * (rr_ - l0) ** 2
                    else:
                        e += weight * 0.5 * kk * (ddx * ddx + ddy * ddy + ddz * ddz)
    return e


@nb.njit(cache=True)
def surface_max_uz(uz, nx, ny, ksurf):
    """Largest upward displacement of the surface plane (for the ball's interaction box). A serial
    loop: a surface is read in microseconds, and a parallel one took seconds to compile."""
    mx = -1e300
    for j in range(1, ny - 1):
        b = (ksurf * ny + j) * nx
        for i in range(1, nx - 1):
            mx = max(mx, uz[b + i])
    return mx


@nb.njit(cache=True)
def ball_contact(
    ux, uy, uz, glue, nx, ny, ksurf, xb, yb, zb, R, u0r, rr, ua, ra, cut, dcontact, i0, i1, j0, j1, fmap, cylinder=False
):
    """Contact observables over the box: (contact count, glued count); per-node ball forces.

    fmap (3, NY*NX) receives the force of each surface node on the ball (for glued nodes, not
    known here: left 0; the caller adds their spring reactions). A node is in contact when its
    distance to the sphere is below ``dcontact`` or it is glued. cylinder: the ball is a cylinder
    along y (``ball.shape``), the distance is that to its axis (a serial diagnostic: a run-time flag).
    """
    nc = 0
    ng = 0
    for j in range(j0, j1):
        for i in range(i0, i1):
            ns = j * nx + i
            n = (ksurf * ny + j) * nx + i
            rx = (i - 1) + ux[n] - xb
            ry = 0.0 if cylinder else (j - 1) + uy[n] - yb
            rz = uz[n] - zb
            if glue[ns] != 0:
                ng += 1
                nc += 1
                continue
            gx, gy, gz = ball_node_force(rx, ry, rz, R, u0r, rr, ua, ra, cut)
            fmap[0, ns] = -gx
            fmap[1, ns] = -gy
            fmap[2, ns] = -gz
            if math.sqrt(rx * rx + ry * ry + rz * rz) - R < dcontact:
                nc += 1
    return nc, ng
