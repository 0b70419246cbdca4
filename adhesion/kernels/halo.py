"""The side halo after a step: the periodic image or the mirror image of the lattice's edge."""

from __future__ import annotations

import numba as nb


@nb.njit(cache=True)
def _periodic_halo(tx, ty, tz, nx, ny, nz):
    """Copy the opposite edges into the side halo (x first, then y rows including corners)."""
    for k in range(nz):
        for j in range(ny):
            b = (k * ny + j) * nx
            tx[b] = tx[b + nx - 2]
            ty[b] = ty[b + nx - 2]
            tz[b] = tz[b + nx - 2]
            tx[b + nx - 1] = tx[b + 1]
            ty[b + nx - 1] = ty[b + 1]
            tz[b + nx - 1] = tz[b + 1]
        for i in range(nx):
            lo = (k * ny) * nx + i
            hi = (k * ny + ny - 1) * nx + i
            tx[lo] = tx[lo + (ny - 2) * nx]
            ty[lo] = ty[lo + (ny - 2) * nx]
            tz[lo] = tz[lo + (ny - 2) * nx]
            tx[hi] = tx[lo + nx]
            ty[hi] = ty[lo + nx]
            tz[hi] = tz[lo + nx]


@nb.njit(cache=True)
def _mirror_halo(tx, ty, tz, nx, ny, nz, mirror_x, mirror_y):
    """Fill the low-x / low-y halo with the mirror image of the first column / row.

    The plane x = -1/2 (y = -1/2) lies midway between the halo and the first mobile column (row),
    so the image of node i = 1 is the halo node i = 0 with u_x negated (u_y for y). x first, then
    whole rows, so the corner halo is the image in both planes.
    """
    if mirror_x:
        for k in range(nz):
            for j in range(ny):
                b = (k * ny + j) * nx
                tx[b] = -tx[b + 1]
                ty[b] = ty[b + 1]
                tz[b] = tz[b + 1]
    if mirror_y:
        for k in range(nz):
            lo = (k * ny) * nx
            for i in range(nx):
                tx[lo + i] = tx[lo + nx + i]
                ty[lo + i] = -ty[lo + nx + i]
                tz[lo + i] = tz[lo + nx + i]
