"""Vectorised Q4 element matrices (2 x 2 Gauss), sparse assembly and Gauss-point kernels.

Degrees of freedom: node n has (u_x, u_y) at dofs (2n, 2n+1), in mm. Strain vectors at Gauss
points are (e_xx, e_yy, gamma_xy, e_zz) with e_zz = 0 in plane strain and the hoop strain u_r / r
in axisymmetric mode. Integration weights include the thickness (1 mm, plane strain: forces in
N/mm) or the ring 2 pi r (axisymmetric: forces in N).

No Python loop over elements: element quantities are built with array broadcasting; the
per-step Gauss-point work is done by the numba kernels :func:`gauss_strain` and
:func:`relaxation_force`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba as nb
import numpy as np
import scipy.sparse as sp

from contactlab import numba_cache
from fem_indent.mesh import Mesh

numba_cache.install()  # processes that compile side by side (contactlab/numba_cache.py)

_G = 1.0 / np.sqrt(3.0)
#: natural coordinates of the 2 x 2 Gauss points (weights 1)
GAUSS = np.array([[-_G, -_G], [_G, -_G], [_G, _G], [-_G, _G]])
_CORNERS = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])


def shape_functions(xi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Q4 shape functions N (q, 4) and natural derivatives dN (q, 4, 2) at points xi (q, 2)."""
    s = xi[:, None, 0] * _CORNERS[None, :, 0]
    t = xi[:, None, 1] * _CORNERS[None, :, 1]
    N = 0.25 * (1.0 + s) * (1.0 + t)
    dN = np.empty(N.shape + (2,))
    dN[..., 0] = 0.25 * _CORNERS[None, :, 0] * (1.0 + t)
    dN[..., 1] = 0.25 * _CORNERS[None, :, 1] * (1.0 + s)
    return N, dN


@dataclass(frozen=True)
class GaussData:
    """Gauss-point data of a mesh: B (G, 4, 8) strain-displacement matrices, w (G,) weights
    (detJ x thickness or 2 pi r, mm^2 or mm^3), xy (G, 2) coordinates, element (G,) owner, and
    edofs (ne, 8) element dofs. G = 4 ne; the Gauss points of element e are 4e..4e+3."""

    B: np.ndarray
    w: np.ndarray
    xy: np.ndarray
    element: np.ndarray
    edofs: np.ndarray


def gauss_data(mesh: Mesh, axisymmetric: bool = False, bbar: bool = False) -> GaussData:
    """Strain-displacement matrices and weights at the 2 x 2 Gauss points of every element.

    bbar: replace the volumetric part of B by its element mean (Hughes' B-bar), which removes the
    volumetric locking of full integration as nu -> 0.5; False is plain 2 x 2 Gauss (the seed's).
    """
    xe = mesh.nodes[mesh.elements]  # (ne, 4, 2)
    N, dN = shape_functions(GAUSS)  # (4q, 4n), (4q, 4n, 2)
    J = np.einsum("qna,enb->eqab", dN, xe)  # J[a, b] = d x_b / d xi_a
    det = J[..., 0, 0] * J[..., 1, 1] - J[..., 0, 1] * J[..., 1, 0]
    if np.any(det <= 0.0):
        raise ValueError("mesh has an inverted or degenerate element")
    inv = np.empty_like(J)
    inv[..., 0, 0] = J[..., 1, 1] / det
    inv[..., 1, 1] = J[..., 0, 0] / det
    inv[..., 0, 1] = -J[..., 0, 1] / det
    inv[..., 1, 0] = -J[..., 1, 0] / det
    dNx = np.einsum("eqab,qnb->eqna", inv, dN)  # d N_n / d x_a
    xy = np.einsum("qn,enb->eqb", N, xe)
    ne = mesh.n_elements
    B = np.zeros((ne, 4, 4, 8))
    B[:, :, 0, 0::2] = dNx[..., 0]
    B[:, :, 1, 1::2] = dNx[..., 1]
    B[:, :, 2, 0::2] = dNx[..., 1]
    B[:, :, 2, 1::2] = dNx[..., 0]
    w = det.copy()
    if axisymmetric:
        r = xy[..., 0]
        B[:, :, 3, 0::2] = N[None, :, :] / r[..., None]
        w = w * 2.0 * np.pi * r
    if bbar:
        # volumetric row b = B_xx + B_yy + B_zz; B_bar = B + (1/3) (mean_e(b) - b) on the normal rows
        b = B[:, :, 0] + B[:, :, 1] + B[:, :, 3]  # (ne, 4q, 8)
        mean = np.einsum("eq,eqj->ej", w, b) / w.sum(axis=1)[:, None]
        corr = (mean[:, None, :] - b) / 3.0
        for k in (0, 1, 3):
            B[:, :, k] += corr
    edofs = np.empty((ne, 8), dtype=np.int64)
    edofs[:, 0::2] = 2 * mesh.elements
    edofs[:, 1::2] = 2 * mesh.elements + 1
    return GaussData(
        B=B.reshape(ne * 4, 4, 8),
        w=w.reshape(ne * 4),
        xy=xy.reshape(ne * 4, 2),
        element=np.repeat(np.arange(ne), 4),
        edofs=edofs,
    )


def element_stiffness(gd: GaussData, D: np.ndarray) -> np.ndarray:
    """Element stiffness matrices (ne, 8, 8) = sum_q B^T D_e B w for per-element D (ne, 4, 4)."""
    ne = gd.edofs.shape[0]
    B = gd.B.reshape(ne, 4, 4, 8)
    w = gd.w.reshape(ne, 4)
    DB = np.einsum("eij,eqjk->eqik", D, B)
    return np.einsum("eqij,eqik,eq->ejk", B, DB, w)


def assemble(edofs: np.ndarray, ke: np.ndarray, n_dof: int) -> sp.csr_matrix:
    """Sparse global matrix from element matrices ke (ne, 8, 8) on dofs edofs (ne, 8)."""
    rows = np.broadcast_to(edofs[:, :, None], ke.shape).ravel()
    cols = np.broadcast_to(edofs[:, None, :], ke.shape).ravel()
    return sp.coo_matrix((ke.ravel(), (rows, cols)), shape=(n_dof, n_dof)).tocsr()


@nb.njit(cache=True)
def gauss_strain(B: np.ndarray, edofs: np.ndarray, u: np.ndarray, out: np.ndarray) -> None:
    """out[g, :] = B[g] @ u[edofs[g // 4]] for every Gauss point g (strain from displacements)."""
    G = B.shape[0]
    for g in range(G):
        e = g // 4
        for k in range(4):
            acc = 0.0
            for j in range(8):
                acc += B[g, k, j] * u[edofs[e, j]]
            out[g, k] = acc


@nb.njit(cache=True)
def relaxation_force(
    B: np.ndarray,
    w: np.ndarray,
    edofs: np.ndarray,
    gp: np.ndarray,
    h: np.ndarray,
    coef: np.ndarray,
    D: np.ndarray,
    out: np.ndarray,
) -> None:
    """out += sum over Gauss points gp[i] of B^T D (sum_m coef[m] h[m, i, :]) w  (nodal forces).

    gp: (P,) global Gauss-point indices of the viscoelastic points; h: (M, P, 4) arm stresses;
    coef: (M,) weights (1 - a_m: the stress each arm relaxes over the step); D: (4, 4) unit
    elasticity of the viscoelastic material; out: (n_dof,) accumulated in place.
    """
    M = h.shape[0]
    s = np.zeros(4)
    t = np.zeros(4)
    for i in range(gp.shape[0]):
        g = gp[i]
        e = g // 4
        for k in range(4):
            acc = 0.0
            for m in range(M):
                acc += coef[m] * h[m, i, k]
            s[k] = acc
        for k in range(4):
            acc = 0.0
            for j in range(4):
                acc += D[k, j] * s[j]
            t[k] = acc * w[g]
        for j in range(8):
            acc = 0.0
            for k in range(4):
                acc += B[g, k, j] * t[k]
            out[edofs[e, j]] += acc


def internal_force(gd: GaussData, stress: np.ndarray, n_dof: int) -> np.ndarray:
    """Nodal internal forces sum_g B_g^T sigma_g w_g (n_dof,) from Gauss-point stresses (G, 4)."""
    fe = np.einsum("gkj,gk,g->gj", gd.B, stress, gd.w).reshape(-1, 4, 8).sum(axis=1)
    return np.bincount(gd.edofs.ravel(), weights=fe.ravel(), minlength=n_dof)
