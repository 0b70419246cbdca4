"""Structured Q4 meshes of the layered half model, graded towards the indenter edge and the top.

The domain is x in [0, W] (x = 0 the symmetry plane or axis), y in [-H, 0] (y = 0 the top
surface). A layer of thickness h (if h > 0) occupies y in [-h, 0] and is bonded to the substrate
(the interface nodes are shared). Element sizes in x shrink geometrically towards x = x_f (the
indenter edge for a flat punch) from both sides; in y they grow geometrically from the top.

At ``refinement = 1`` the mesh has 60 x 30 = 1800 elements (1891 nodes), the seed's size
(1800 elements, 1879 nodes); ``refinement = r`` multiplies the element count per direction by r.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

#: elements per direction at refinement 1 (x inside the focus, x outside, y)
NX_IN, NX_OUT, NY = 30, 30, 30
#: default size of the element at the focus relative to a uniform spacing of [0, x_f]
EDGE_RATIO = 1.0


@dataclass(frozen=True)
class Mesh:
    """A Q4 mesh.

    nodes: (n, 2) coordinates in mm; elements: (ne, 4) node indices counter-clockwise;
    material: (ne,) 0 for the layer, 1 for the substrate; top: indices of the y = 0 nodes sorted
    by x; bottom, axis (x = 0), right (x = W): node indices; nx, ny: elements per direction.
    """

    nodes: np.ndarray
    elements: np.ndarray
    material: np.ndarray
    top: np.ndarray
    bottom: np.ndarray
    axis: np.ndarray
    right: np.ndarray
    nx: int
    ny: int

    @property
    def n_nodes(self) -> int:
        return int(self.nodes.shape[0])

    @property
    def n_elements(self) -> int:
        return int(self.elements.shape[0])


def geometric_sizes(length: float, n: int, first: float) -> np.ndarray:
    """n element sizes summing to ``length``, the first equal to ``first``, growing geometrically."""
    if n <= 0:
        return np.zeros(0)
    if abs(first * n - length) <= 1e-12 * length:
        return np.full(n, length / n)

    def total(q: float) -> float:
        return first * (q**n - 1.0) / (q - 1.0) - length if abs(q - 1.0) > 1e-12 else first * n - length

    if first * n < length:
        hi = 2.0
        while total(hi) < 0.0:
            hi *= 2.0
        q = brentq(total, 1.0 + 1e-12, hi)
    else:
        q = brentq(total, 1e-6, 1.0 - 1e-12)
    sizes = first * q ** np.arange(n)
    return sizes * (length / sizes.sum())


def _graded_towards_end(length: float, n: int, end_size: float) -> np.ndarray:
    """Node coordinates on [0, length] with n elements shrinking towards ``length`` (last size end_size)."""
    sizes = geometric_sizes(length, n, min(end_size, length / n))[::-1]
    return np.concatenate(([0.0], np.cumsum(sizes)))


def x_coordinates(width: float, focus: float, refinement: float, edge_ratio: float = EDGE_RATIO) -> np.ndarray:
    """Node x coordinates on [0, width] with a node at ``focus`` and the finest elements beside it.

    edge_ratio: size of the elements beside the focus over the uniform size focus / n_in (1: uniform
    on [0, focus]; outside, the sizes grow from the same size to the side).
    """
    n_in = max(2, round(NX_IN * refinement))
    n_out = max(2, round(NX_OUT * refinement))
    h_edge = edge_ratio * focus / n_in
    inner = _graded_towards_end(focus, n_in, h_edge)
    inner[-1] = focus
    outer_sizes = geometric_sizes(width - focus, n_out, min(h_edge, (width - focus) / n_out))
    outer = focus + np.cumsum(outer_sizes)
    x = np.concatenate((inner, outer))
    x[-1] = width
    return x


def y_coordinates(depth: float, layer: float, refinement: float, top_size: float) -> tuple[np.ndarray, int]:
    """Node y coordinates from 0 down to -depth; the layer interface is a node row.

    Returns (y descending from 0, number of element rows in the layer).
    """
    ny = max(2, round(NY * refinement))
    if layer > 0.0:
        n_layer = int(np.clip(np.ceil(layer / top_size - 1e-9), max(1, round(2 * refinement)), ny - 2))
        layer_sizes = np.full(n_layer, layer / n_layer)
        sub = geometric_sizes(depth - layer, ny - n_layer, min(layer / n_layer, (depth - layer) / (ny - n_layer)))
        sizes = np.concatenate((layer_sizes, sub))
    else:
        n_layer = 0
        sizes = geometric_sizes(depth, ny, min(top_size, depth / ny))
    y = -np.concatenate(([0.0], np.cumsum(sizes)))
    y[-1] = -depth
    return y, n_layer


def layered_strip(
    width: float, depth: float, layer: float, focus: float, refinement: float = 1.0, edge_ratio: float = EDGE_RATIO
) -> Mesh:
    """Build the graded Q4 mesh of the half model (see module docstring).

    width, depth, layer, focus in mm (0 < focus < width, 0 <= layer < depth); edge_ratio as in
    :func:`x_coordinates`.
    """
    x = x_coordinates(width, focus, refinement, edge_ratio)
    top_size = (x[1:] - x[:-1]).min() * 1.5
    y, n_layer = y_coordinates(depth, layer, refinement, top_size)
    nxn, nyn = x.size, y.size
    X, Y = np.meshgrid(x, y)  # (nyn, nxn): row j is depth level j (j = 0 top)
    nodes = np.column_stack((X.ravel(), Y.ravel()))
    idx = np.arange(nxn * nyn).reshape(nyn, nxn)
    # counter-clockwise in (x, y): lower-left, lower-right, upper-right, upper-left
    ll = idx[1:, :-1]
    lr = idx[1:, 1:]
    ur = idx[:-1, 1:]
    ul = idx[:-1, :-1]
    elements = np.column_stack((ll.ravel(), lr.ravel(), ur.ravel(), ul.ravel())).astype(np.int64)
    row = np.repeat(np.arange(nyn - 1), nxn - 1)
    material = np.where(row < n_layer, 0, 1).astype(np.int64)
    return Mesh(
        nodes=nodes,
        elements=elements,
        material=material,
        top=idx[0, :].copy(),
        bottom=idx[-1, :].copy(),
        axis=idx[:, 0].copy(),
        right=idx[:, -1].copy(),
        nx=nxn - 1,
        ny=nyn - 1,
    )


def nested_dissection(nx_nodes: int, ny_nodes: int, last: np.ndarray | None = None, leaf: int = 8) -> np.ndarray:
    """Fill-reducing elimination order of the nodes of a structured nx_nodes x ny_nodes grid.

    Recursive bisection along the longer side, each separator line ordered after its two halves
    (George's nested dissection); nodes in ``last`` (e.g. the contact nodes) are moved to the end
    in the given order, so the trailing block of the factors is their Schur complement.
    Node index = row * nx_nodes + column, as in :func:`layered_strip`.
    """
    out: list[np.ndarray] = []
    stack: list[tuple[int, int, int, int, bool]] = [(0, nx_nodes, 0, ny_nodes, False)]
    # iterative post-order: a box is pushed as (box, expanded?)
    while stack:
        i0, i1, j0, j1, expanded = stack.pop()
        w, h = i1 - i0, j1 - j0
        if w <= 0 or h <= 0:
            continue
        if expanded:  # emit the separator of this box
            if w >= h:
                m = (i0 + i1) // 2
                out.append(np.arange(j0, j1) * nx_nodes + m)
            else:
                m = (j0 + j1) // 2
                out.append(m * nx_nodes + np.arange(i0, i1))
            continue
        if w * h <= leaf * leaf or min(w, h) <= 2:
            jj, ii = np.mgrid[j0:j1, i0:i1]
            out.append((jj * nx_nodes + ii).ravel())
            continue
        stack.append((i0, i1, j0, j1, True))
        if w >= h:
            m = (i0 + i1) // 2
            stack.append((m + 1, i1, j0, j1, False))
            stack.append((i0, m, j0, j1, False))
        else:
            m = (j0 + j1) // 2
            stack.append((i0, i1, m + 1, j1, False))
            stack.append((i0, i1, j0, m, False))
    order = np.concatenate(out)
    if last is not None and len(last):
        moved = np.zeros(nx_nodes * ny_nodes, dtype=bool)
        moved[last] = True
        order = np.concatenate((order[~moved[order]], np.asarray(last)))
    return order.astype(np.int64)
